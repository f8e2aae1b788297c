//! Analysis of the shared real BVH files: no file fails, tiny files give a trivial timeline, and
//! on CMU 05_20 the distinctive 1 s windows lie in Unique segments. Skips (and passes) when the
//! shared folder is absent.

use std::path::Path;

use mosum_analysis::{
    AnalysisConfig, DistinctiveConfig, SegmentLabel, Timeline, analyze, distinctive_windows,
    window_repeats,
};
use mosum_motion::Motion;

fn load(path: &Path) -> Motion {
    let bytes = std::fs::read(path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parsed.file.to_motion().unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// (share of distinctive windows entirely inside Unique segments, share with at least half of
/// their frames inside, number of windows, share of frames Unique).
fn hit_rates(motion: &Motion, timeline: &Timeline) -> (f64, f64, usize, f64) {
    let unique = timeline.unique_mask();
    let windows = distinctive_windows(motion, &DistinctiveConfig::default()).unwrap();
    let (mut inside, mut half) = (0, 0);
    for w in &windows {
        let hits = unique[w.start_frame..w.end_frame].iter().filter(|&&u| u).count();
        inside += usize::from(hits == w.end_frame - w.start_frame);
        half += usize::from(2 * hits >= w.end_frame - w.start_frame);
    }
    let count = windows.len().max(1) as f64;
    let share = unique.iter().filter(|&&u| u).count() as f64 / unique.len().max(1) as f64;
    (inside as f64 / count, half as f64 / count, windows.len(), share)
}

/// Every shared file analyses without error; files shorter than one word (1, 2, 3 and 4 frames)
/// give one neutral segment with zero scores.
#[test]
fn every_shared_file_analyses() {
    let Some(files) = mosum_testdata::bvh_files("every_shared_file_analyses") else { return };
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let motion = load(path);
        let timeline = analyze(&motion, &AnalysisConfig::default(), None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(timeline.scores.len(), motion.num_frames(), "{name}");
        assert_eq!(timeline.motifs.len(), motion.num_frames(), "{name}");
        let covered: usize = timeline.segments.iter().map(|s| s.num_frames()).sum();
        assert_eq!(covered, motion.num_frames(), "{name}");
        let (inside, half, windows, share) = hit_rates(&motion, &timeline);
        eprintln!(
            "{name:40} {:5} frames {:?} motifs {:3} words {:4} unique {share:.2} distinctive {windows:3} inside {inside:.2} half {half:.2}",
            motion.num_frames(),
            timeline.descriptor,
            timeline.num_motifs,
            timeline.words.len()
        );
        if motion.num_frames() <= 4 {
            assert_eq!(timeline.words.len(), 1, "{name}");
            assert_eq!(timeline.segments.len(), 1, "{name}");
            assert_eq!(timeline.segments[0].kind, SegmentLabel::Neutral, "{name}");
            assert!(timeline.scores.iter().all(|&s| s == 0.0), "{name}");
        }
    }
}

/// Issue item 1 check: on CMU 05_20 (1096 frames at 120 fps) at least 80% of the distinctive
/// 1 s windows (checker definition) lie entirely inside Unique segments (measured: 0.86 inside,
/// 0.86 at least half inside, 49 windows, 0.39 of the frames Unique).
#[test]
fn distinctive_windows_of_cmu_05_20_fall_in_unique_segments() {
    let test = "distinctive_windows_of_cmu_05_20_fall_in_unique_segments";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_05_20_daz.bvh") else { return };
    let motion = load(&path);
    let timeline = analyze(&motion, &AnalysisConfig::default(), None).unwrap();
    let (inside, half, windows, share) = hit_rates(&motion, &timeline);
    eprintln!(
        "cmu_05_20: {windows} distinctive windows, inside {inside:.2}, half {half:.2}, unique share {share:.2}"
    );
    assert!(
        inside >= 0.8,
        "only {inside:.2} of the distinctive windows lie inside Unique segments"
    );
    assert!(share <= 0.5, "{share:.2} of the frames are Unique");
}

/// The distinctive windows are the top 20% of all 1 s windows by nearest-repeat distance.
#[test]
fn distinctive_windows_are_the_top_share() {
    let test = "distinctive_windows_are_the_top_share";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_05_20_daz.bvh") else { return };
    let motion = load(&path);
    let config = DistinctiveConfig::default();
    let all = window_repeats(&motion, &config).unwrap();
    let top = distinctive_windows(&motion, &config).unwrap();
    assert_eq!(top.len(), (all.len() as f64 * 0.2).ceil() as usize);
    let threshold = top.iter().map(|w| w.nearest_repeat).fold(f32::INFINITY, f32::min);
    let above = all.iter().filter(|w| w.nearest_repeat > threshold).count();
    assert!(above < top.len());
    // 1 s at 120 fps, reported in input frames.
    assert!(
        top.iter()
            .all(|w| w.end_frame - w.start_frame == 120 && w.end_frame <= motion.num_frames())
    );
}
