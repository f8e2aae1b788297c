//! Motion measures shared by the clean-up and the metrics (algorithms.md section 7): foot
//! sliding, root drift and travel, largest frame-to-frame jump, mean joint speed.
//!
//! Everything is scale-free where it can be: lengths in body heights, speeds in body heights per
//! second. Planar quantities live on the floor plane of a [`BodyFrame`] (its
//! [`BodyFrame::plane`] coordinates, file units).

use mosum_features::{BodyFrame, Contacts, FootJoints};
use mosum_motion::for_each_pose;
use mosum_motion::{DVec3, Motion, world_positions_all};
use serde::{Deserialize, Serialize};

/// World positions of every joint at every frame of a motion.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPositions {
    num_frames: usize,
    num_joints: usize,
    /// (num_frames, num_joints) row-major, file units.
    positions: Vec<DVec3>,
}

impl JointPositions {
    /// Runs forward kinematics over the whole motion.
    pub fn compute(motion: &Motion) -> JointPositions {
        JointPositions {
            num_frames: motion.num_frames(),
            num_joints: motion.num_joints(),
            positions: world_positions_all(motion),
        }
    }

    /// Forward kinematics with the End Sites of `tips` (joint indices; those without an End
    /// Site add nothing) as more points after the joints: for steps, where a turned foot's toe
    /// tip counts.
    pub fn compute_with_end_sites(motion: &Motion, tips: &[usize]) -> JointPositions {
        let sites: Vec<usize> = tips
            .iter()
            .copied()
            .filter(|&j| j < motion.num_joints() && motion.skeleton().joint(j).end_site.is_some())
            .collect();
        let num_joints = motion.num_joints() + sites.len();
        let mut positions = Vec::with_capacity(motion.num_frames() * num_joints);
        for_each_pose(motion, |_, pose| {
            positions.extend_from_slice(&pose.positions);
            positions.extend(sites.iter().filter_map(|&j| pose.end_site(motion, j)));
        });
        JointPositions { num_frames: motion.num_frames(), num_joints, positions }
    }

    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Number of joints.
    pub fn num_joints(&self) -> usize {
        self.num_joints
    }

    /// World position of `joint` at `frame`, file units.
    pub fn at(&self, frame: usize, joint: usize) -> DVec3 {
        self.positions[frame * self.num_joints + joint]
    }

    /// The positions of one frame; (num_joints,).
    pub fn frame(&self, frame: usize) -> &[DVec3] {
        &self.positions[frame * self.num_joints..(frame + 1) * self.num_joints]
    }
}

/// Every joint that ends in an End Site (the tips of the fingers, toes and head), ascending.
pub fn end_site_joints(motion: &Motion) -> Vec<usize> {
    (0..motion.num_joints()).filter(|&j| motion.skeleton().joint(j).end_site.is_some()).collect()
}

/// The joints in the subtrees of the foot joints (themselves included) that end in an End Site:
/// the toe tips whose steps the pop guard also watches.
pub fn foot_tips(motion: &Motion, feet: &FootJoints) -> Vec<usize> {
    let skeleton = motion.skeleton();
    let mut tips = Vec::new();
    let mut stack: Vec<usize> = feet.joints.iter().map(|f| f.joint).collect();
    while let Some(joint) = stack.pop() {
        if joint >= motion.num_joints() || tips.contains(&joint) {
            continue;
        }
        if skeleton.joint(joint).end_site.is_some() {
            tips.push(joint);
        }
        stack.extend_from_slice(skeleton.children(joint));
    }
    tips.sort_unstable();
    tips
}

/// Foot sliding: the mean horizontal speed of the foot joints over the frame steps `t -> t + 1`
/// where the foot is in contact at both frames, in body heights per second. `contacts` is
/// (num_frames, num_feet) in `feet` order and must match `positions`' frames (extra frames or
/// feet on either side are ignored). `None` when no foot is in contact at two consecutive frames.
pub fn foot_sliding(
    positions: &JointPositions,
    body: &BodyFrame,
    feet: &FootJoints,
    contacts: &Contacts,
    frame_time_secs: f64,
) -> Option<f64> {
    let num_frames = positions.num_frames().min(contacts.num_frames());
    let num_feet = feet.joints.len().min(contacts.num_feet());
    let (mut sum, mut count) = (0.0, 0usize);
    for frame in 1..num_frames {
        for (foot, joint) in feet.joints.iter().take(num_feet).enumerate() {
            if contacts.get(frame - 1, foot) && contacts.get(frame, foot) {
                let a = body.plane(positions.at(frame - 1, joint.joint));
                let b = body.plane(positions.at(frame, joint.joint));
                sum += (b[0] - a[0]).hypot(b[1] - a[1]);
                count += 1;
            }
        }
    }
    (count > 0).then(|| sum / count as f64 / (frame_time_secs * body.body_height))
}

/// The largest world displacement of any joint between two consecutive frames, in body heights;
/// 0 for fewer than 2 frames.
pub fn largest_jump(positions: &JointPositions, body: &BodyFrame) -> f64 {
    largest_jump_from(positions, body, 0)
}

/// [`largest_jump`] over the steps from frame `first` on (the steps `first -> first + 1`, ...);
/// 0 where there are none.
pub fn largest_jump_from(positions: &JointPositions, body: &BodyFrame, first: usize) -> f64 {
    largest_move(positions, first, 1) / body.body_height
}

/// The largest distance any joint moves over `span` frames (at least 1), from frame `first`
/// on (the moves `first -> first + span`, ...), file units; 0 where there are none.
fn largest_move(positions: &JointPositions, first: usize, span: usize) -> f64 {
    let span = span.max(1);
    let mut largest = 0.0f64;
    for frame in first + span..positions.num_frames() {
        for (a, b) in positions.frame(frame - span).iter().zip(positions.frame(frame)) {
            largest = largest.max((*b - *a).length());
        }
    }
    largest
}

/// Frames of a clip at `frame_time_secs` that make one frame at [`COARSE_FPS`], where that is
/// at least 2 (a clip above 40 fps); `None` otherwise.
pub fn coarse_frames(frame_time_secs: f64) -> Option<usize> {
    let frames = (1.0 / (COARSE_FPS * frame_time_secs)).round();
    let fast = frame_time_secs > 0.0 && 1.0 / frame_time_secs > 40.0;
    (fast && frames.is_finite() && frames >= 2.0).then_some(frames as usize)
}

/// The rate a game engine or a viewer often plays a clip at, frames per second: a clip
/// captured faster whose result moves further in one of its frames than the source ever does
/// pops there, however even its own steps (*measured here*: cmu/01_03 at 0.25x moved a leg
/// 2.2 times the source's largest 30 fps step over four 120 fps frames that each stayed
/// within the source's largest 120 fps step, a one-frame capture glitch).
pub const COARSE_FPS: f64 = 30.0;

/// The largest distance any joint moves over `frames` consecutive frames (from every frame
/// on), body heights; 0 where there are none.
pub fn largest_jump_over(positions: &JointPositions, body: &BodyFrame, frames: usize) -> f64 {
    largest_move(positions, 0, frames) / body.body_height
}

/// Per joint, the largest change of its local rotation from one frame to the next, radians
/// (0 for fewer than 2 frames).
pub fn largest_turns(motion: &Motion) -> Vec<f64> {
    largest_turns_from(motion, 0)
}

/// Per joint, the largest change of its local rotation over `frames` consecutive frame steps
/// (frame `f - frames` to `f`), radians; shape (num_joints,), 0 where the motion is shorter.
pub fn largest_turns_over(motion: &Motion, frames: usize) -> Vec<f64> {
    let frames = frames.max(1);
    (0..motion.num_joints())
        .map(|joint| {
            (frames..motion.num_frames())
                .map(|f| {
                    motion.rotation(f - frames, joint).angle_between(motion.rotation(f, joint))
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

/// [`largest_turns`] over the steps from frame `first` on (0 for a joint without one).
pub fn largest_turns_from(motion: &Motion, first: usize) -> Vec<f64> {
    let steps = first + 1..motion.num_frames();
    (0..motion.num_joints())
        .map(|joint| steps.clone().map(|f| turn(motion, f, joint)).fold(0.0, f64::max))
        .collect()
}

/// The smallest largest turn (radians) that a joint of a clip at frame time `frame_time_secs`
/// is taken to have, for the allowance of [`turn_allowance`] and for turn ratios: a joint its
/// source hardly turns may still turn this fast.
pub fn turn_floor(frame_time_secs: f64) -> f64 {
    MIN_TURN_SPEED * frame_time_secs
}

/// The change of joint `joint`'s local rotation from frame `frame - 1` to `frame`, radians.
pub fn turn(motion: &Motion, frame: usize, joint: usize) -> f64 {
    motion.rotation(frame - 1, joint).angle_between(motion.rotation(frame, joint))
}

/// Smallest turn allowance of a joint, radians per second: a joint the source hardly turns may
/// still be turned this fast by the clean-up.
const MIN_TURN_SPEED: f64 = 1.0;
/// How many times its source's largest turn the evening of pops lets a joint turn in one frame
/// (`even`): a pin needs its leg to turn somewhat faster than the source did to reach it.
/// *Measured here* (quality bench, fastest joint turn over the source's, margin 3 -> 1.5, means
/// over the results): whole clips, content 1.35 -> 1.23 (largest 2.42 -> 2.14) and at the
/// input's rate 1.61 -> 1.28 (2.69 -> 1.89), patch 1.33 -> 1.25 and 1.71 -> 1.36; the short
/// pieces, content 1.41 -> 1.32 (2.77 -> 2.41), patch 1.54 -> 1.40, but two patch pieces above
/// 3x (3.45 and 3.49, none before: a nearly straight knee twisting where its pin is out of
/// reach); foot sliding within 0.004 of the source's, nothing else moved by 0.03. At 2 a short
/// patch piece's thigh swung 5.15x.
pub const EVEN_TURN_MARGIN: f64 = 1.5;
/// The same for the pop guard, which trades foot sliding for it (`guard`): only a snap or a flip
/// (cmu_12_01_walk at 2x had turned a thigh by 1.85 rad, 28 times its largest). 6 until session
/// 22, when at 3 the quality bench's 152 results (whole clips and short pieces, 0.5x and 2x)
/// measured the same, and so did 24 content fits of eight clips at 0.33x, 3x and 4.5x and the
/// 54 of the short pieces at 3x and 4.5x (but one sliding 0.40 instead of 0.38 times the
/// source's: A_test 11-22 s at 4.5x), but for the first 10 s of formats/A_test at 4.5x (an
/// idle whose last second loops seven times, a nearly straight knee bent and unbent at each
/// loop): fastest turn 4.97 -> 2.32 times its source's, foot sliding 0.57 -> 0.59. In session
/// 21, before long stances followed their feet (`CleanupConfig::long_stance_secs`), 3 had let
/// the first 11 s of A_test at 2x (patch) slide 1.13 times the source's.
pub const GUARD_TURN_MARGIN: f64 = 3.0;

/// Per joint, how far (radians) its local rotation may change in one frame of `motion` after
/// the clean-up: `max(margin * largest[joint], MIN_TURN_SPEED * frame time)`, unbounded for the
/// root (the clean-up turns it on purpose: headings, turns round); empty when `largest` (the
/// source's [`largest_turns`]) does not match the skeleton.
pub fn turn_allowance(motion: &Motion, largest: &[f64], margin: f64) -> Vec<f64> {
    if largest.len() != motion.num_joints() {
        return Vec::new();
    }
    let floor = turn_floor(motion.frame_time_secs());
    let allowed = |(joint, &limit): (usize, &f64)| {
        if joint == 0 { f64::INFINITY } else { (margin * limit).max(floor) }
    };
    largest.iter().enumerate().map(allowed).collect()
}

/// The mean speed of all joints over all frame steps, in body heights per second; `None` for
/// fewer than 2 frames or no joints.
pub fn mean_joint_speed(
    positions: &JointPositions,
    body: &BodyFrame,
    frame_time_secs: f64,
) -> Option<f64> {
    mean_joint_speed_from(positions, body, frame_time_secs, 0)
}

/// [`mean_joint_speed`] over the steps from frame `first` on; `None` where there are none.
pub fn mean_joint_speed_from(
    positions: &JointPositions,
    body: &BodyFrame,
    frame_time_secs: f64,
    first: usize,
) -> Option<f64> {
    let steps = positions.num_frames().saturating_sub(first + 1) * positions.num_joints();
    if steps == 0 {
        return None;
    }
    let mut sum = 0.0;
    for frame in first + 1..positions.num_frames() {
        for (a, b) in positions.frame(frame - 1).iter().zip(positions.frame(frame)) {
            sum += (*b - *a).length();
        }
    }
    Some(sum / steps as f64 / (frame_time_secs * body.body_height))
}

/// The root's path on the floor plane: (num_frames,) plane coordinates, file units.
pub fn root_path(motion: &Motion, body: &BodyFrame) -> Vec<[f64; 2]> {
    (0..motion.num_frames()).map(|frame| body.plane(motion.root_position(frame))).collect()
}

/// Mean point of a planar path; `[0, 0]` when it is empty.
pub fn mean_point(path: &[[f64; 2]]) -> [f64; 2] {
    let n = path.len().max(1) as f64;
    let sum = path.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
    [sum[0] / n, sum[1] / n]
}

/// The furthest distance of a path's points from `center`, in the path's units; 0 when empty.
/// Root drift (algorithms.md section 7) is this for the result over this for the source, both
/// about the source's [`mean_point`].
pub fn max_distance(path: &[[f64; 2]], center: [f64; 2]) -> f64 {
    path.iter().map(|p| distance(*p, center)).fold(0.0, f64::max)
}

/// Length of a planar polyline, in its units.
pub fn path_length(path: &[[f64; 2]]) -> f64 {
    path.windows(2).map(|w| distance(w[0], w[1])).sum()
}

/// Euclidean distance of two plane points.
pub(crate) fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Centred moving average over `2 * half + 1` points, the window shrunk symmetrically at the
/// ends (so the first and last points are kept); (len,).
pub fn moving_average(path: &[[f64; 2]], half: usize) -> Vec<[f64; 2]> {
    let n = path.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push([0.0, 0.0]);
    for p in path {
        let last: [f64; 2] = prefix[prefix.len() - 1];
        prefix.push([last[0] + p[0], last[1] + p[1]]);
    }
    (0..n)
        .map(|i| {
            let reach = half.min(i).min(n - 1 - i);
            let (start, end) = (i - reach, i + reach + 1);
            let count = (end - start) as f64;
            [
                (prefix[end][0] - prefix[start][0]) / count,
                (prefix[end][1] - prefix[start][1]) / count,
            ]
        })
        .collect()
}

/// How fast a root path travels, measured on its low-pass version (a centred moving average of
/// [`TRAVEL_SMOOTH_SECS`], which removes the sway of the steps).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Travel {
    /// Straight-line distance from the first to the last point over the duration, body heights
    /// per second.
    pub net_speed: f64,
    /// Length of the low-pass path over the duration, body heights per second.
    pub path_speed: f64,
    /// Unit direction of the net displacement on the floor plane (`[0, 0]` when there is none).
    pub direction: [f64; 2],
}

/// Window of the low-pass root path that travel is measured on, seconds.
pub const TRAVEL_SMOOTH_SECS: f64 = 1.0;

/// Half-width in frames of a centred window of `secs` seconds.
pub(crate) fn half_window(secs: f64, frame_time_secs: f64) -> usize {
    let half = 0.5 * secs / frame_time_secs;
    if half.is_finite() && half > 0.0 { half.round() as usize } else { 0 }
}

/// The travel of a planar root path (file units) sampled every `frame_time_secs`; all zero for
/// fewer than 2 points.
pub fn travel(path: &[[f64; 2]], frame_time_secs: f64, body_height: f64) -> Travel {
    let smooth = moving_average(path, half_window(TRAVEL_SMOOTH_SECS, frame_time_secs));
    travel_of_smooth(&smooth, frame_time_secs, body_height)
}

/// [`travel`] of an already low-passed path.
pub(crate) fn travel_of_smooth(
    smooth: &[[f64; 2]],
    frame_time_secs: f64,
    body_height: f64,
) -> Travel {
    let zero = Travel { net_speed: 0.0, path_speed: 0.0, direction: [0.0, 0.0] };
    let (Some(first), Some(last)) = (smooth.first(), smooth.last()) else { return zero };
    let duration = (smooth.len() - 1) as f64 * frame_time_secs;
    if duration <= 0.0 {
        return zero;
    }
    let net = distance(*first, *last);
    let direction = if net > 0.0 {
        [(last[0] - first[0]) / net, (last[1] - first[1]) / net]
    } else {
        [0.0, 0.0]
    };
    let scale = duration * body_height;
    Travel { net_speed: net / scale, path_speed: path_length(smooth) / scale, direction }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_over_several_frames_are_the_largest_rotation_change_across_them() {
        let motion = mosum_motion::demo::demo(&Default::default()).motion;
        assert_eq!(largest_turns_over(&motion, 1), largest_turns(&motion));
        let over = largest_turns_over(&motion, 4);
        for (joint, (&one, &four)) in largest_turns(&motion).iter().zip(&over).enumerate() {
            // Four frames turn at most four one-frame turns, and at least the largest step.
            assert!(four <= 4.0 * one + 1e-12, "joint {joint}: {four} over 4 vs {one}");
        }
        let frame = 200;
        let manual = motion.rotation(frame - 4, 3).angle_between(motion.rotation(frame, 3));
        assert!(over[3] >= manual);
    }

    #[test]
    fn moving_average_keeps_lines_and_ends() {
        let line: Vec<[f64; 2]> = (0..20).map(|i| [i as f64, 2.0 * i as f64]).collect();
        let smooth = moving_average(&line, 4);
        for (a, b) in line.iter().zip(&smooth) {
            assert!(distance(*a, *b) < 1e-12);
        }
        assert!(moving_average(&[], 3).is_empty());
    }

    #[test]
    fn travel_of_a_straight_line() {
        // 1 unit per frame at 10 fps on a body 2 tall: 5 body heights per second.
        let line: Vec<[f64; 2]> = (0..50).map(|i| [0.0, i as f64]).collect();
        let t = travel(&line, 0.1, 2.0);
        assert!((t.net_speed - 5.0).abs() < 1e-12 && (t.path_speed - 5.0).abs() < 1e-12);
        assert_eq!(t.direction, [0.0, 1.0]);
        assert_eq!(travel(&line[..1], 0.1, 2.0).net_speed, 0.0);
    }
}
