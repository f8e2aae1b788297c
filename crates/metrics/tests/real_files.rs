//! Metrics on CMU 05_20 (1096 frames at 120 fps, compared at 30 fps) and the CMU 12_01 walk
//! from the shared folder; skips (and passes) when a file is absent.

use mosum_metrics::{MetricsConfig, evaluate};
use mosum_motion::Motion;

fn load(relative: &str) -> Option<Motion> {
    let path = mosum_testdata::bvh_file("metrics real files", relative)?;
    let bytes = std::fs::read(path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap();
    Some(parsed.file.to_motion().unwrap())
}

#[test]
fn cmu_05_20_against_itself_and_a_frame_removal_summary() {
    let Some(source) = load("dance/cmu_05_20_daz.bvh") else { return };
    let config = MetricsConfig::default();
    let same = evaluate(&source, &source, &config).unwrap();
    assert_eq!(same.comparison_fps, 30.0);
    assert_eq!(same.coverage, 1.0);
    assert_eq!(same.unique_coverage, Some(1.0));
    assert!(same.local_diversity < 1e-6);
    for ratio in [
        same.physical.joint_speed.ratio,
        same.physical.foot_sliding.ratio,
        same.physical.drift.ratio,
    ] {
        assert!((ratio.unwrap() - 1.0).abs() < 1e-9, "{ratio:?}");
    }
    assert!(same.order.unwrap() > 0.9999);

    // 0.5x by frame removal: every other frame, same frame time, so it plays at twice the speed.
    let frames: Vec<usize> = (0..source.num_frames()).step_by(2).collect();
    let half = evaluate(&source, &source.select_frames(&frames), &config).unwrap();
    let speed = half.physical.joint_speed.ratio.unwrap();
    assert!((1.9..2.05).contains(&speed), "speed {speed}");
    assert!(half.order.unwrap() > 0.99);
    assert!(half.coverage < 0.5 && half.unique_coverage.unwrap() < 0.2, "{}", half.table());
    assert!(half.local_diversity > 10.0 * same.local_diversity.max(1e-3));
}

/// Another dance on the same rig (salsa 10) is unrelated: it covers none of 05_20.
#[test]
fn another_dance_covers_nothing() {
    let (Some(source), Some(other)) =
        (load("dance/cmu_05_20_daz.bvh"), load("dance/cmu_salsa_10.bvh"))
    else {
        return;
    };
    let e = evaluate(&source, &other, &MetricsConfig::default()).unwrap();
    assert!(e.coverage < 0.05, "{}", e.table());
    assert!(e.local_diversity > 0.05);
    let reversed: Vec<usize> = (0..source.num_frames()).rev().collect();
    let e = evaluate(&source, &source.select_frames(&reversed), &MetricsConfig::default()).unwrap();
    assert!(e.order.unwrap() < -0.9, "{:?}", e.order);
}

/// A walk repeats its gait cycle, so its "distinctive" windows lie about as far from their
/// nearest repeat as the intact threshold (0.014-0.016 bh against 0.015): the walk compared
/// with itself shows them 1.5 times each, and an expansion is measured against that count.
#[test]
fn a_walk_shows_its_distinctive_windows_more_than_once_in_itself() {
    let Some(source) = load("cmu/cmu_12_01_walk.bvh") else { return };
    let config = MetricsConfig::default();
    let same = evaluate(&source, &source, &config).unwrap();
    let d = &same.distinctive;
    for w in &d.windows {
        assert_eq!(w.appearances, w.source_appearances, "{w:?}");
        if w.nearest_repeat < config.intact_threshold {
            assert!(w.source_appearances >= 2, "{w:?}");
        }
    }
    let own = d.source_mean_appearances.unwrap();
    assert!(own > 1.2, "{own}");
    assert_eq!(d.mean_appearances, Some(own));
    // Played twice in a row: every window shows twice as often as in the source.
    let twice: Vec<usize> = (0..source.num_frames()).chain(0..source.num_frames()).collect();
    let e = evaluate(&source, &source.select_frames(&twice), &config).unwrap();
    for w in &e.distinctive.windows {
        assert!(w.appearances >= 2 * w.source_appearances - 1, "{w:?}");
    }
    assert_eq!(e.distinctive.source_mean_appearances, Some(own));
}
