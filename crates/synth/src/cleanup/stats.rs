//! What the clean-up needs to know about the source clip: per-foot floors, the root's planar
//! range and travel, whether it stays in place or travels, and its reference measures.

use mosum_features::{BodyFrame, Contacts, FootJoints};
use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use super::measure::{
    self, JointPositions, TRAVEL_SMOOTH_SECS, Travel, half_window, max_distance, mean_point,
    moving_average, path_length,
};

/// A source whose low-pass root path ends at least this many body heights from where it started
/// may be locomotion (see [`MotionKind`]). Half a body height: with the net speed rule below it
/// decides only clips under 4 s, such as a walk cycle of 1.75 s (formats/walk-cycle.bvh, 0.6
/// body heights net), which at 1 body height counted as in place, so that its 2x expansion
/// was held to the source's range and played at 0.66x its joint speed (1.04x as locomotion).
pub const LOCOMOTION_MIN_NET_BODY_HEIGHTS: f64 = 0.5;
/// ... whose net displacement is at least this share of the low-pass path length ...
pub const LOCOMOTION_MIN_STRAIGHTNESS: f64 = 0.6;
/// ... and whose net speed is at least this many body heights per second (a slow walk of
/// 0.5 m/s for a 1.7 m body is 0.3; a dance that crosses the floor, CMU 05_20, is 0.16).
pub const LOCOMOTION_MIN_NET_SPEED: f64 = 0.25;
/// Window of the root's slow trend, seconds: in-place translation control keeps the result's
/// trend inside the source's trend range.
pub const TREND_SECS: f64 = 2.0;

/// Whether a clip stays in place or travels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Stays around one spot (dances, fights, idles, and walks that come back): the result's
    /// root is kept inside the source's range.
    InPlace,
    /// Goes somewhere: the low-pass root path (moving average over [`TRAVEL_SMOOTH_SECS`]) ends
    /// at least [`LOCOMOTION_MIN_NET_BODY_HEIGHTS`] from its start, that net displacement is at
    /// least [`LOCOMOTION_MIN_STRAIGHTNESS`] of the path's length (a mostly one-way trip), and
    /// it is covered at [`LOCOMOTION_MIN_NET_SPEED`] or faster. The result's travel per second
    /// is matched to the source's.
    Locomotion,
}

/// The root's planar range in the source, on the floor plane ([`BodyFrame::plane`]
/// coordinates, file units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanarRange {
    /// Lower corner of the bounding box.
    pub min: [f64; 2],
    /// Upper corner of the bounding box.
    pub max: [f64; 2],
    /// Mean root position.
    pub mean: [f64; 2],
    /// Furthest distance of the root from `mean`, file units (the denominator of root drift).
    pub max_distance: f64,
    /// Furthest distance of the root's slow trend (moving average over [`TREND_SECS`]) from
    /// `mean`, file units.
    pub trend_max_distance: f64,
}

/// What the clean-up needs from the source clip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceStats {
    /// Frames in the source.
    pub num_frames: usize,
    /// Seconds per frame of the source.
    pub frame_time_secs: f64,
    /// Body height, file units (from the [`BodyFrame`]).
    pub body_height: f64,
    /// Per foot joint ([`FootJoints`] order): its lowest height along up over the source, file
    /// units; the body's floor height when the source has no frames.
    pub foot_floors: Vec<f64>,
    /// The root's planar range.
    pub root_range: PlanarRange,
    /// The root's travel per second.
    pub travel: Travel,
    /// In place or locomotion.
    pub kind: MotionKind,
    /// [`measure::foot_sliding`] of the source with its contacts, body heights per second.
    pub foot_sliding: Option<f64>,
    /// [`measure::largest_jump`] of the source, body heights.
    pub largest_jump: f64,
    /// The same with the End Sites of the feet counted too ([`measure::foot_tips`]), body
    /// heights: the limit of the clean-up's pop guard (0 when read from a report written
    /// before it existed).
    #[serde(default)]
    pub largest_tip_jump: f64,
    /// The same with every End Site counted ([`measure::end_site_joints`]), body heights: the
    /// limit of the clean-up's evening of pops (0 when read from a report written before it
    /// existed, and the joints' limit is used).
    #[serde(default)]
    pub largest_point_jump: f64,
    /// The largest distance any joint moves over [`measure::coarse_frames`] consecutive
    /// frames of the source (a frame at 30 fps), body heights; 0 for a clip at 40 fps or less
    /// (or read from a report written before it existed): the limit of the clean-up's evening
    /// at that rate.
    #[serde(default)]
    pub largest_coarse_jump: f64,
    /// [`measure::mean_joint_speed`] of the source, body heights per second.
    pub mean_joint_speed: Option<f64>,
    /// Per joint, the largest change of its local rotation between two consecutive frames,
    /// radians: what the pop guard and the evening allow a turn (empty when read from a
    /// report written before it existed: no turn is watched).
    #[serde(default)]
    pub largest_turns: Vec<f64>,
    /// For a clip above 40 fps, per joint, the largest change of its local rotation over the
    /// frames of one frame at [`measure::COARSE_FPS`] ([`measure::coarse_frames`]), radians;
    /// empty otherwise. A capture's jitter inflates the one-frame turns, not these.
    #[serde(default)]
    pub largest_coarse_turns: Vec<f64>,
}

impl SourceStats {
    /// Measures `source`. `contacts` are the source's, (num_frames, num_feet) in `feet` order.
    pub fn measure(
        source: &Motion,
        body: &BodyFrame,
        feet: &FootJoints,
        contacts: &Contacts,
    ) -> SourceStats {
        let frame_time_secs = source.frame_time_secs();
        let positions = JointPositions::compute(source);
        let foot_floors = feet
            .joints
            .iter()
            .map(|foot| {
                let lowest = (0..positions.num_frames())
                    .map(|frame| body.height(positions.at(frame, foot.joint)))
                    .filter(|h| h.is_finite())
                    .fold(f64::INFINITY, f64::min);
                if lowest.is_finite() { lowest } else { body.floor_height }
            })
            .collect();
        let path = measure::root_path(source, body);
        let root_range = planar_range(&path, frame_time_secs);
        let smooth = moving_average(&path, half_window(TRAVEL_SMOOTH_SECS, frame_time_secs));
        let travel = measure::travel_of_smooth(&smooth, frame_time_secs, body.body_height);
        let kind = classify(&smooth, frame_time_secs, body.body_height);
        SourceStats {
            num_frames: source.num_frames(),
            frame_time_secs,
            body_height: body.body_height,
            foot_floors,
            root_range,
            travel,
            kind,
            foot_sliding: measure::foot_sliding(&positions, body, feet, contacts, frame_time_secs),
            largest_jump: measure::largest_jump(&positions, body),
            largest_tip_jump: measure::largest_jump(
                &JointPositions::compute_with_end_sites(source, &measure::foot_tips(source, feet)),
                body,
            ),
            largest_point_jump: measure::largest_jump(
                &JointPositions::compute_with_end_sites(source, &measure::end_site_joints(source)),
                body,
            ),
            largest_coarse_jump: measure::coarse_frames(frame_time_secs)
                .map_or(0.0, |frames| measure::largest_jump_over(&positions, body, frames)),
            mean_joint_speed: measure::mean_joint_speed(&positions, body, frame_time_secs),
            largest_turns: measure::largest_turns(source),
            largest_coarse_turns: measure::coarse_frames(frame_time_secs)
                .map_or_else(Vec::new, |frames| measure::largest_turns_over(source, frames)),
        }
    }
}

/// The rule of [`MotionKind`] on a low-pass planar path (file units).
pub(crate) fn classify(smooth: &[[f64; 2]], frame_time_secs: f64, body_height: f64) -> MotionKind {
    let (Some(first), Some(last)) = (smooth.first(), smooth.last()) else {
        return MotionKind::InPlace;
    };
    let net = measure::distance(*first, *last);
    let length = path_length(smooth);
    let duration = (smooth.len() - 1) as f64 * frame_time_secs;
    if net >= LOCOMOTION_MIN_NET_BODY_HEIGHTS * body_height
        && net >= LOCOMOTION_MIN_STRAIGHTNESS * length
        && net >= LOCOMOTION_MIN_NET_SPEED * body_height * duration
    {
        MotionKind::Locomotion
    } else {
        MotionKind::InPlace
    }
}

/// Bounding box, mean and radii of a planar path.
fn planar_range(path: &[[f64; 2]], frame_time_secs: f64) -> PlanarRange {
    let mean = mean_point(path);
    let (mut min, mut max) = (mean, mean);
    for p in path {
        for axis in 0..2 {
            min[axis] = min[axis].min(p[axis]);
            max[axis] = max[axis].max(p[axis]);
        }
    }
    let trend = moving_average(path, half_window(TREND_SECS, frame_time_secs));
    PlanarRange {
        min,
        max,
        mean,
        max_distance: max_distance(path, mean),
        trend_max_distance: max_distance(&trend, mean),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_one_way_trips_as_locomotion() {
        // 0.05 body heights per frame at 10 fps: 0.5 body heights per second.
        let line: Vec<[f64; 2]> = (0..100).map(|i| [0.0, i as f64 * 0.05]).collect();
        assert_eq!(classify(&line, 0.1, 1.0), MotionKind::Locomotion);
        // Too short a trip: 0.4 body heights.
        assert_eq!(classify(&line[..9], 0.1, 1.0), MotionKind::InPlace);
        // Half a body height (a walk cycle's) is enough.
        assert_eq!(classify(&line[..25], 0.1, 1.0), MotionKind::Locomotion);
        // Too slow: 0.1 body heights per second.
        assert_eq!(classify(&line, 0.5, 1.0), MotionKind::InPlace);
        // Out and back: long path, no net displacement.
        let back: Vec<[f64; 2]> = line.iter().chain(line.iter().rev()).copied().collect();
        assert_eq!(classify(&back, 0.1, 1.0), MotionKind::InPlace);
        assert_eq!(classify(&[], 0.1, 1.0), MotionKind::InPlace);
    }
}
