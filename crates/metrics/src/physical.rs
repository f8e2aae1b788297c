//! Physical measures of a result against its source (algorithms.md section 7): foot sliding,
//! smoothness (mean jerk, largest frame-to-frame jump), mean joint speed and root drift, each
//! as the source's value, the result's and their ratio.
//!
//! Foot sliding, the largest jump, joint speed and the root path come from
//! `mosum_synth::cleanup::measure`, the same functions the clean-up reports with; the jerk is
//! defined here. Everything is scale-free: body heights, seconds.

use mosum_features::{BodyFrame, ContactConfig, Contacts, FootJoints};
use mosum_motion::Motion;
use mosum_synth::cleanup::JointPositions;
use mosum_synth::cleanup::measure::{
    foot_sliding, largest_jump, largest_jump_from, largest_turns_from, max_distance,
    mean_joint_speed, mean_joint_speed_from, mean_point, root_path, turn, turn_floor,
};
use mosum_synth::reference::lead_in;
use serde::{Deserialize, Serialize};

use crate::error::MetricsError;

/// One measure on the source and on the result, and result over source (all `None` by
/// default, as for a measure a report written before it was added lacks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// The source's value (`None` when it is undefined, e.g. no foot contact at all).
    pub source: Option<f64>,
    /// The result's value.
    pub result: Option<f64>,
    /// `result / source`; 1 when both are (nearly) zero, `None` when only the source is, or
    /// either value is undefined.
    pub ratio: Option<f64>,
}

impl Comparison {
    /// Both values and their ratio.
    pub fn new(source: Option<f64>, result: Option<f64>) -> Comparison {
        const TINY: f64 = 1e-12;
        let ratio = match (source, result) {
            (Some(s), Some(r)) if s.abs() > TINY => Some(r / s),
            (Some(_), Some(r)) if r.abs() <= TINY => Some(1.0),
            _ => None,
        };
        Comparison { source, result, ratio }
    }
}

/// The joint, root aside, whose largest one-frame turn of its local rotation in the result is
/// the most times its largest in the source, each motion's steps out of a leading reference
/// pose and its settle left out ([`lead_in`]). It sees a limb that snaps or flips where a pin
/// or a seam needs it to, which the largest jump can miss: a twist about a bone moves no joint
/// (*measured here*: an IK twist, since fixed, turned a thigh of cmu_12_01_walk at 2x by 1.85
/// rad in one frame, 28 times its largest, while the largest jump stayed within the source's). The root is left out: the clean-up turns it
/// on purpose (headings), and its pops move every joint, which the jumps see. A joint the source
/// hardly turns counts as turning at least `mosum_synth::cleanup::measure::turn_floor` (1 rad/s)
/// for the ratio. All `None` when either motion has no step left or no joint but the root.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FastestTurn {
    /// The joint's name.
    pub joint: Option<String>,
    /// Its largest turn in the source, radians per frame.
    pub source: Option<f64>,
    /// Its largest turn in the result, radians per frame.
    pub result: Option<f64>,
    /// `result / max(source, floor)`.
    pub ratio: Option<f64>,
    /// Where the result turns it that far: the time of the step's second frame, seconds.
    #[serde(default)]
    pub at_secs: Option<f64>,
}

impl FastestTurn {
    /// Measures `source` and `result` (same skeleton topology and frame time).
    pub fn measure(source: &Motion, result: &Motion) -> FastestTurn {
        let (first_source, first_result) = (lead_in(source), lead_in(result));
        if source.num_frames() <= first_source + 1 || result.num_frames() <= first_result + 1 {
            return FastestTurn::default();
        }
        let floor = turn_floor(source.frame_time_secs());
        let before = largest_turns_from(source, first_source);
        let after = largest_turns_from(result, first_result);
        let fastest = (1..before.len().min(after.len()))
            .map(|joint| (joint, after[joint] / before[joint].max(floor)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((joint, ratio)) = fastest else {
            return FastestTurn::default();
        };
        let at = (first_result + 1..result.num_frames())
            .find(|&f| turn(result, f, joint) >= after[joint])
            .map(|f| f as f64 * result.frame_time_secs());
        FastestTurn {
            joint: Some(source.skeleton().joint(joint).name.clone()),
            source: Some(before[joint]),
            result: Some(after[joint]),
            ratio: Some(ratio),
            at_secs: at,
        }
    }
}

/// A motion at the comparison rate with its world positions.
#[derive(Debug)]
pub(crate) struct Measured<'a> {
    pub(crate) motion: &'a Motion,
    pub(crate) positions: &'a JointPositions,
}

/// The physical measures of a result against its source.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalMeasures {
    /// Mean horizontal speed of the foot joints while in contact (labels computed on each
    /// motion), body heights per second.
    pub foot_sliding: Comparison,
    /// Mean jerk of all joints (the third difference of world positions), body heights per
    /// second cubed.
    pub jerk: Comparison,
    /// Largest displacement of any joint between two consecutive frames, body heights.
    pub largest_jump: Comparison,
    /// [`PhysicalMeasures::largest_jump`] without the steps out of a leading reference pose
    /// (a T-pose frame before the motion and the settle after it, `mosum_synth::reference`), on
    /// each motion that starts with one: those steps are the source's largest jumps on such a
    /// clip (2 to 19 times any later one at 120 fps) and hide seams. The same as the largest
    /// jump on other clips.
    #[serde(default)]
    pub motion_jump: Comparison,
    /// Mean speed of all joints, body heights per second.
    pub joint_speed: Comparison,
    /// [`PhysicalMeasures::joint_speed`] without the steps out of a leading reference pose
    /// and its settle, as [`PhysicalMeasures::motion_jump`]: on cmu_martial_04's first 5 s they
    /// are 17% of the clip's mean joint speed, so a result without them measures slower than
    /// it plays.
    #[serde(default)]
    pub motion_speed: Comparison,
    /// Mean joint speed of the result against that of the source frames it shows (the
    /// time-warping path of [`crate::warp`]), body heights per second: separates playing faster
    /// or slower from keeping the livelier or calmer parts of the source.
    pub matched_speed: Comparison,
    /// Furthest planar root distance from the source's mean root position, body heights.
    pub drift: Comparison,
    /// The joint that turns fastest against its source's turns.
    #[serde(default)]
    pub fastest_turn: FastestTurn,
    /// The largest jump and the joint speed again at the input's own frame rate, when the
    /// comparison ran at another (inputs above `max_fps`): a check at the file's own rate also
    /// sees the capture's motion between the comparison's samples, which a result synthesized
    /// at 30 fps may lack (or add).
    #[serde(default)]
    pub own_rate: Option<OwnRate>,
}

/// [`PhysicalMeasures::own_rate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OwnRate {
    /// The input's frame rate, frames per second.
    pub fps: f64,
    /// Largest displacement of any joint between two consecutive frames, body heights.
    pub largest_jump: Comparison,
    /// [`PhysicalMeasures::motion_jump`] at this rate.
    #[serde(default)]
    pub motion_jump: Comparison,
    /// Mean speed of all joints, body heights per second.
    pub joint_speed: Comparison,
    /// [`PhysicalMeasures::motion_speed`] at this rate.
    #[serde(default)]
    pub motion_speed: Comparison,
    /// [`PhysicalMeasures::fastest_turn`] at this rate.
    #[serde(default)]
    pub fastest_turn: FastestTurn,
}

impl OwnRate {
    /// Measures `source` and `result` (same skeleton topology, same frame time) at their own
    /// frame rate in the body frame `body`.
    pub(crate) fn measure(source: &Motion, result: &Motion, body: &BodyFrame) -> OwnRate {
        let frame_time = source.frame_time_secs();
        let (a, b) = (JointPositions::compute(source), JointPositions::compute(result));
        let jump = |p: &JointPositions| (p.num_frames() > 1).then(|| largest_jump(p, body));
        OwnRate {
            fps: source.fps(),
            largest_jump: Comparison::new(jump(&a), jump(&b)),
            motion_jump: Comparison::new(
                motion_jump(source, &a, body),
                motion_jump(result, &b, body),
            ),
            joint_speed: Comparison::new(
                mean_joint_speed(&a, body, frame_time),
                mean_joint_speed(&b, body, frame_time),
            ),
            motion_speed: Comparison::new(
                motion_speed(source, &a, body),
                motion_speed(result, &b, body),
            ),
            fastest_turn: FastestTurn::measure(source, result),
        }
    }
}

impl PhysicalMeasures {
    /// Measures both motions (same skeleton topology, same frame time) in the source's body
    /// frame `body`, with the source's foot joints `feet`.
    pub(crate) fn measure(
        source: &Measured<'_>,
        result: &Measured<'_>,
        body: &BodyFrame,
        feet: &FootJoints,
        matched: &[usize],
        contacts: &ContactConfig,
    ) -> Result<PhysicalMeasures, MetricsError> {
        let frame_time = source.motion.frame_time_secs();
        let sliding = |m: &Measured<'_>| -> Result<Option<f64>, MetricsError> {
            let labels = Contacts::compute(m.motion, body, feet, contacts)?;
            Ok(foot_sliding(m.positions, body, feet, &labels, frame_time))
        };
        let center = mean_point(&root_path(source.motion, body));
        let drift = |m: &Measured<'_>| {
            Some(max_distance(&root_path(m.motion, body), center) / body.body_height)
        };
        let both = |f: &dyn Fn(&Measured<'_>) -> Option<f64>| Comparison::new(f(source), f(result));
        let every_frame: Vec<usize> = (0..result.positions.num_frames()).collect();
        Ok(PhysicalMeasures {
            foot_sliding: Comparison::new(sliding(source)?, sliding(result)?),
            jerk: both(&|m| mean_jerk(m.positions, body, frame_time)),
            largest_jump: both(&|m| {
                (m.positions.num_frames() > 1).then(|| largest_jump(m.positions, body))
            }),
            motion_jump: both(&|m| motion_jump(m.motion, m.positions, body)),
            joint_speed: both(&|m| mean_joint_speed(m.positions, body, frame_time)),
            motion_speed: both(&|m| motion_speed(m.motion, m.positions, body)),
            matched_speed: Comparison::new(
                matched_speed(source.positions, matched, body, frame_time),
                matched_speed(result.positions, &every_frame, body, frame_time),
            ),
            drift: both(&drift),
            fastest_turn: FastestTurn::measure(source.motion, result.motion),
            own_rate: None,
        })
    }
}

/// The largest jump of `motion` (world positions `positions`) after the steps out of a leading
/// reference pose and its settle ([`lead_in`]), body heights; `None` when no step is left.
pub fn motion_jump(motion: &Motion, positions: &JointPositions, body: &BodyFrame) -> Option<f64> {
    let first = lead_in(motion);
    (positions.num_frames() > first + 1).then(|| largest_jump_from(positions, body, first))
}

/// The mean joint speed of `motion` (world positions `positions`) after the steps out of a
/// leading reference pose and its settle ([`lead_in`]), body heights per second; `None` when no
/// step is left.
pub fn motion_speed(motion: &Motion, positions: &JointPositions, body: &BodyFrame) -> Option<f64> {
    mean_joint_speed_from(positions, body, motion.frame_time_secs(), lead_in(motion))
}

/// Mean jerk: the mean over joints and frames of `|p(t+3) - 3 p(t+2) + 3 p(t+1) - p(t)|`
/// divided by `frame_time^3`, body heights per second cubed; `None` below 4 frames.
pub fn mean_jerk(
    positions: &JointPositions,
    body: &BodyFrame,
    frame_time_secs: f64,
) -> Option<f64> {
    let frames = positions.num_frames();
    let count = frames.saturating_sub(3) * positions.num_joints();
    if count == 0 {
        return None;
    }
    let mut sum = 0.0;
    for t in 0..frames - 3 {
        let rows = [t, t + 1, t + 2, t + 3].map(|f| positions.frame(f));
        for joint in 0..positions.num_joints() {
            let [a, b, c, d] = rows.map(|row| row[joint]);
            sum += (d - 3.0 * c + 3.0 * b - a).length();
        }
    }
    Some(sum / count as f64 / (frame_time_secs.powi(3) * body.body_height))
}

/// Mean over the frames `matched` of a motion's joint speed there (the mean over joints of
/// the displacement to the next frame, or from the previous one at the last frame), body heights
/// per second; `None` when `matched` is empty or the source has fewer than 2 frames.
pub fn matched_speed(
    positions: &JointPositions,
    matched: &[usize],
    body: &BodyFrame,
    frame_time_secs: f64,
) -> Option<f64> {
    let frames = positions.num_frames();
    if matched.is_empty() || frames < 2 || positions.num_joints() == 0 {
        return None;
    }
    let speeds: Vec<f64> = (0..frames)
        .map(|k| {
            let (a, b) = if k + 1 < frames { (k, k + 1) } else { (k - 1, k) };
            let moved: f64 = positions
                .frame(a)
                .iter()
                .zip(positions.frame(b))
                .map(|(p, q)| (*q - *p).length())
                .sum();
            moved / positions.num_joints() as f64
        })
        .collect();
    let sum: f64 = matched.iter().map(|&k| speeds[k.min(frames - 1)]).sum();
    Some(sum / matched.len() as f64 / (frame_time_secs * body.body_height))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_handle_zero_sources() {
        assert_eq!(Comparison::new(Some(2.0), Some(3.0)).ratio, Some(1.5));
        assert_eq!(Comparison::new(Some(0.0), Some(0.0)).ratio, Some(1.0));
        assert_eq!(Comparison::new(Some(0.0), Some(1.0)).ratio, None);
        assert_eq!(Comparison::new(None, Some(1.0)).ratio, None);
    }
}
