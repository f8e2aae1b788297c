//! The clean-up on real captures (the CMU walk, a CMU dance): perturb, clean, measure. Skips
//! (and passes) when the shared BVH folder is absent. Run with `--nocapture` for the figures.

use std::path::Path;
use std::time::Instant;

use mosum_features::{BodyConfig, BodyFrame, ContactConfig, Contacts, FootJoints, FootSelection};
use mosum_motion::{DQuat, DVec3, Motion};
use mosum_synth::cleanup::{
    CleanupConfig, CleanupReport, JointPositions, MotionKind, SourceStats, clean_up,
};

fn load(path: &Path) -> Motion {
    let bytes = std::fs::read(path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap();
    parsed.file.to_motion().unwrap()
}

struct Source {
    motion: Motion,
    body: BodyFrame,
    feet: FootJoints,
    contacts: Contacts,
    stats: SourceStats,
}

fn source(test: &str, relative: &str) -> Option<Source> {
    let motion = load(&mosum_testdata::bvh_file(test, relative)?);
    let body = BodyFrame::detect(&motion, &BodyConfig::default()).unwrap();
    let feet = FootJoints::detect(&motion, &FootSelection::Auto).unwrap();
    let contacts = Contacts::compute(&motion, &body, &feet, &ContactConfig::default()).unwrap();
    let stats = SourceStats::measure(&motion, &body, &feet, &contacts);
    eprintln!(
        "{relative}: {} frames, {}",
        motion.num_frames(),
        serde_json::to_string(&stats).unwrap()
    );
    Some(Source { motion, body, feet, contacts, stats })
}

/// Root planar offset `offset(frame)` (file units) plus a sway of every thigh: the feet slide.
fn perturb(source: &Source, offset: impl Fn(usize) -> DVec3) -> Motion {
    let mut out = source.motion.clone();
    let skeleton = source.motion.skeleton();
    let thighs: Vec<usize> = source
        .feet
        .joints
        .iter()
        .filter_map(|f| skeleton.parent(f.joint).and_then(|p| skeleton.parent(p)))
        .collect();
    for frame in 0..out.num_frames() {
        out.set_root_position(frame, source.motion.root_position(frame) + offset(frame));
        for &thigh in &thighs {
            let sway = DQuat::from_rotation_x(0.05 * (frame as f64 * 0.11).sin());
            out.set_rotation(frame, thigh, sway * out.rotation(frame, thigh));
        }
    }
    out
}

fn clean(source: &Source, result: &mut Motion) -> CleanupReport {
    let start = Instant::now();
    let report = clean_up(
        result,
        &source.contacts,
        &source.body,
        &source.feet,
        &source.stats,
        &CleanupConfig::default(),
    )
    .unwrap();
    eprintln!(
        "{} frames x {} joints cleaned in {:.1} ms: {}",
        result.num_frames(),
        result.num_joints(),
        start.elapsed().as_secs_f64() * 1e3,
        serde_json::to_string(&report).unwrap()
    );
    report
}

/// Sliding within 1.1x of the source's, jumps not above the larger of before and the source's,
/// every foot joint at or above its source floor.
fn check_common(source: &Source, result: &Motion, report: &CleanupReport) {
    let sliding = report.foot_sliding_ratio_after.unwrap();
    assert!(sliding <= 1.1, "sliding {sliding}x the source's");
    // 1% more allowed: restoring the walk's travel adds its root speed to the largest jump.
    let jump_limit = report.largest_jump_before.max(source.stats.largest_jump) * 1.01;
    assert!(report.largest_jump_after <= jump_limit, "{report:?}");
    let speed = report.mean_speed_ratio_after.unwrap();
    assert!((0.9..=1.1).contains(&speed), "mean joint speed {speed}x the source's");
    let positions = JointPositions::compute(result);
    let tolerance = 1e-9 * source.body.body_height;
    for frame in 0..result.num_frames() {
        for (foot, floor) in source.feet.joints.iter().zip(&source.stats.foot_floors) {
            let height = source.body.height(positions.at(frame, foot.joint));
            assert!(height >= floor - tolerance, "frame {frame}: {height} < {floor}");
        }
    }
}

/// The walk with its travel slowed to 70% gets its travel per second back within 5%, and its
/// feet planted.
#[test]
fn cmu_walk_slowed_and_sliding() {
    let Some(source) = source("cmu_walk_slowed_and_sliding", "cmu/cmu_12_01_walk.bvh") else {
        return;
    };
    assert_eq!(source.stats.kind, MotionKind::Locomotion);
    let start = source.motion.root_position(0);
    let up = source.body.up.unit();
    let mut result = perturb(&source, |frame| {
        let travelled = source.motion.root_position(frame) - start;
        -0.3 * (travelled - up * up.dot(travelled))
    });
    let report = clean(&source, &mut result);
    let want = source.stats.travel;
    assert!(report.travel_before.net_speed < 0.75 * want.net_speed, "{report:?}");
    for (got, want) in [
        (report.travel_after.net_speed, want.net_speed),
        (report.travel_after.path_speed, want.path_speed),
    ] {
        assert!((got / want - 1.0).abs() <= 0.05, "travel {got} vs {want}");
    }
    assert!(report.foot_sliding_ratio_before.unwrap() > 1.5, "{report:?}");
    check_common(&source, &result, &report);
}

/// The dance with a slow drift of 3 body heights and sliding feet: drift within 1.2x of the
/// source's range, sliding within 1.1x.
#[test]
fn cmu_dance_drifting_and_sliding() {
    let Some(source) = source("cmu_dance_drifting_and_sliding", "dance/cmu_05_20_daz.bvh") else {
        return;
    };
    assert_eq!(source.stats.kind, MotionKind::InPlace);
    let (a, _) = source.body.up.plane_axes();
    let last = (source.motion.num_frames() - 1) as f64;
    let height = source.body.body_height;
    let mut result = perturb(&source, |frame| a * (3.0 * height * frame as f64 / last));
    let report = clean(&source, &mut result);
    assert!(report.root_drift_before.unwrap() > 2.0, "{report:?}");
    assert!(report.root_drift_after.unwrap() <= 1.2, "{report:?}");
    check_common(&source, &result, &report);
}

/// Speed: the dance played forward then backward (2,192 frames, 43 joints), perturbed as above.
/// *Measured here* with `cargo test --release`: see the printed time (a few ms).
#[test]
fn cleanup_speed_on_a_long_clip() {
    let Some(short) = source("cleanup_speed_on_a_long_clip", "dance/cmu_05_20_daz.bvh") else {
        return;
    };
    let n = short.motion.num_frames();
    let frames: Vec<usize> = (0..n).chain((0..n).rev()).collect();
    let motion = short.motion.select_frames(&frames);
    let labels: Vec<bool> = frames.iter().flat_map(|&f| short.contacts.frame(f).to_vec()).collect();
    let contacts = Contacts::from_labels(frames.len(), short.feet.joints.len(), labels).unwrap();
    let stats = SourceStats::measure(&motion, &short.body, &short.feet, &contacts);
    let source = Source { motion, contacts, stats, ..short };
    let mut result = perturb(&source, |frame| DVec3::X * (frame as f64 * 0.1));
    let report = clean(&source, &mut result);
    assert_eq!(result.num_frames(), 2 * n);
    assert!(report.root_drift_after.unwrap() <= 1.2);
}
