//! What the page draws, computed here once: every clip's joint and End Site world positions in
//! a Y-up frame in body heights (floor at 0, each clip centred on its mean root position), its
//! bones as a parent list, the source's analysis timeline and, from a fit report, the source
//! time of every result frame.

use anyhow::{Context, Result};
use mosum_analysis::{SegmentLabel, Timeline};
use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::Motion;
use mosum_motion::kinematics::pose;
use mosum_render::{LimbSide, limb_sides};
use serde::Serialize;

/// Positions are sent as integers in steps of this many body heights.
pub(crate) const POSITION_STEP: f64 = 1e-4;

/// One clip, ready to draw.
#[derive(Debug, Serialize)]
pub(crate) struct ClipData {
    /// Label shown above the figure: the file name, or `demo`.
    pub(crate) name: String,
    /// `source` or `result`.
    pub(crate) role: &'static str,
    /// Seconds per frame.
    pub(crate) frame_time_secs: f64,
    /// Frames.
    pub(crate) num_frames: usize,
    /// Names of the points: every joint, then one `NAME (end)` per End Site.
    pub(crate) point_names: Vec<String>,
    /// Parent point of every point; -1 for the root.
    pub(crate) parents: Vec<i64>,
    /// Side of every point: `l`, `r` or `c`.
    pub(crate) sides: Vec<&'static str>,
    /// Positions, (num_frames, points, 3) row-major, in steps of `position_step` body heights:
    /// x and z along the floor, y up from the floor.
    pub(crate) positions: Vec<i32>,
    /// The step of `positions`, body heights.
    pub(crate) position_step: f64,
    /// Body height, file units.
    pub(crate) body_height: f64,
    /// For results with a report: the (fractional) source frame of every frame.
    pub(crate) source_times: Option<Vec<f64>>,
    /// Which report run the source times came from, for the page's legend.
    pub(crate) mapping_note: Option<String>,
}

/// A segment of the source's timeline.
#[derive(Debug, Serialize)]
pub(crate) struct SegmentData {
    pub(crate) start: usize,
    pub(crate) end: usize,
    pub(crate) kind: &'static str,
    pub(crate) score: f32,
}

/// The source's unique and common segments and its per-frame uniqueness score.
#[derive(Debug, Serialize)]
pub(crate) struct TimelineData {
    pub(crate) num_frames: usize,
    pub(crate) segments: Vec<SegmentData>,
    /// Per-frame score scaled to 0..1.
    pub(crate) scores: Vec<f32>,
}

impl TimelineData {
    pub(crate) fn of(timeline: &Timeline) -> TimelineData {
        let segments = timeline
            .segments
            .iter()
            .map(|s| SegmentData {
                start: s.start_frame,
                end: s.end_frame,
                kind: match s.kind {
                    SegmentLabel::Unique => "unique",
                    SegmentLabel::Common => "common",
                    SegmentLabel::Neutral => "neutral",
                },
                score: s.score,
            })
            .collect();
        let finite = timeline.scores.iter().copied().filter(|s| s.is_finite());
        let (low, high) =
            finite.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), s| (lo.min(s), hi.max(s)));
        let span = if high > low { high - low } else { 1.0 };
        let scores = timeline
            .scores
            .iter()
            .map(
                |&s| if s.is_finite() { ((s - low) / span * 1000.0).round() / 1000.0 } else { 0.0 },
            )
            .collect();
        TimelineData { num_frames: timeline.num_frames, segments, scores }
    }
}

/// Everything `/motions.json` sends.
#[derive(Debug, Serialize)]
pub(crate) struct ViewData {
    pub(crate) mosum_version: &'static str,
    /// The source first, then the results.
    pub(crate) clips: Vec<ClipData>,
    /// The source's analysis; `None` when it could not run (with the reason in `timeline_note`).
    pub(crate) timeline: Option<TimelineData>,
    pub(crate) timeline_note: Option<String>,
}

/// Prepares one clip. `body` is the body frame to use (the source's, so figures compare); the
/// clip's own is detected when `None`.
pub(crate) fn clip_data(
    name: &str,
    role: &'static str,
    motion: &Motion,
    body: Option<&BodyFrame>,
) -> Result<ClipData> {
    let own;
    let body = match body {
        Some(body) => body,
        None => {
            own = BodyFrame::detect(motion, &BodyConfig::default())
                .with_context(|| format!("{name}: cannot find the up axis and body height"))?;
            &own
        }
    };
    let skeleton = motion.skeleton();
    let num_joints = skeleton.num_joints();
    let tips: Vec<usize> =
        (0..num_joints).filter(|&j| skeleton.joint(j).end_site.is_some()).collect();
    let mut point_names: Vec<String> = skeleton.joints().iter().map(|j| j.name.clone()).collect();
    point_names.extend(tips.iter().map(|&j| format!("{} (end)", skeleton.joint(j).name)));
    let mut parents: Vec<i64> =
        (0..num_joints).map(|j| skeleton.parent(j).map_or(-1, |p| p as i64)).collect();
    parents.extend(tips.iter().map(|&j| j as i64));
    let joint_sides = limb_sides(skeleton);
    let side = |s: LimbSide| match s {
        LimbSide::Left => "l",
        LimbSide::Right => "r",
        LimbSide::Center => "c",
    };
    let mut sides: Vec<&'static str> = joint_sides.iter().map(|&s| side(s)).collect();
    sides.extend(tips.iter().map(|&j| side(joint_sides[j])));

    let num_points = num_joints + tips.len();
    let num_frames = motion.num_frames();
    // Mean floor-plane position of the root, so the figure stays in its lane.
    let mut centre = [0.0f64; 2];
    for frame in 0..num_frames {
        let plane = body.plane(motion.root_position(frame));
        centre[0] += plane[0];
        centre[1] += plane[1];
    }
    if num_frames > 0 {
        centre = [centre[0] / num_frames as f64, centre[1] / num_frames as f64];
    }
    let scale = 1.0 / (body.body_height * POSITION_STEP);
    let quantize = |v: f64| (v * scale).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
    let mut positions = Vec::with_capacity(num_frames * num_points * 3);
    for frame in 0..num_frames {
        let world = pose(motion, frame);
        let points = world
            .positions
            .iter()
            .copied()
            .chain(tips.iter().filter_map(|&j| world.end_site(motion, j)));
        for point in points {
            let plane = body.plane(point);
            let height = body.height(point) - body.floor_height;
            // (b, up, a) is right-handed with y up (see UpAxis::plane_axes).
            positions.push(quantize(plane[1] - centre[1]));
            positions.push(quantize(height));
            positions.push(quantize(plane[0] - centre[0]));
        }
    }
    Ok(ClipData {
        name: name.to_string(),
        role,
        frame_time_secs: motion.frame_time_secs(),
        num_frames,
        point_names,
        parents,
        sides,
        positions,
        position_step: POSITION_STEP,
        body_height: body.body_height,
        source_times: None,
        mapping_note: None,
    })
}

#[cfg(test)]
mod tests {
    use mosum_motion::demo::{DemoConfig, demo};

    use super::*;

    #[test]
    fn demo_points_stand_on_the_floor_and_have_parents_before_children() {
        let motion = demo(&DemoConfig::default()).motion;
        let data = clip_data("demo", "source", &motion, None).unwrap();
        let points = data.point_names.len();
        assert!(points > motion.num_joints(), "End Sites are points too");
        assert_eq!(data.positions.len(), motion.num_frames() * points * 3);
        for (i, &p) in data.parents.iter().enumerate() {
            assert!(p < i as i64, "point {i} has parent {p}");
        }
        // Heights in body heights: the lowest point near the floor, the highest near 1.
        let heights: Vec<f64> =
            data.positions.iter().skip(1).step_by(3).map(|&h| h as f64 * POSITION_STEP).collect();
        let low = heights.iter().copied().fold(f64::INFINITY, f64::min);
        let high = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(low > -0.2 && low < 0.1, "lowest point {low}");
        assert!(high > 0.7 && high < 1.6, "highest point {high}");
    }
}
