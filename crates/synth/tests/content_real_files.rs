//! The content-aware default on real captures: protection given up for speed. Skips (and
//! passes) when the shared BVH folder is absent.

use mosum_analysis::{DistinctiveConfig, distinctive_windows};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;
use mosum_synth::content::ContentConfig;
use mosum_synth::pipeline::{MAX_NATIVE_FPS, SYNTHESIS_FPS};
use mosum_synth::{Method, RetimeConfig, TargetLength, retime};

fn load(path: &std::path::Path) -> Motion {
    let bytes = std::fs::read(path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap();
    parsed.file.to_motion().unwrap()
}

/// The distinctive 1 s windows (frames of the synthesis rate) that `times` plays whole: every
/// frame of the window on consecutive output frames.
fn whole_windows(times: &[f64], windows: &[(usize, usize)]) -> usize {
    windows
        .iter()
        .filter(|&&(start, end)| {
            times.windows(end - start).any(|run| {
                run.iter().enumerate().all(|(k, &t)| (t - (start + k) as f64).abs() < 1e-6)
            })
        })
        .count()
}

#[test]
fn an_expansion_gives_up_protection_outside_the_distinctive_windows_for_speed() {
    let test = "an_expansion_gives_up_protection_outside_the_distinctive_windows_for_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_martial_04.bvh") else { return };
    let motion = load(&path);
    assert!(motion.fps() > MAX_NATIVE_FPS, "the clip is resampled for synthesis");
    let internal = resample_to_frame_time(&motion, 1.0 / SYNTHESIS_FPS).unwrap();
    let windows: Vec<(usize, usize)> =
        distinctive_windows(&internal, &DistinctiveConfig::default())
            .unwrap()
            .iter()
            .map(|w| (w.start_frame, w.end_frame))
            .collect();
    assert!(!windows.is_empty());
    let run = |speed_goal: f64| {
        let content = ContentConfig { speed_goal, ..ContentConfig::default() };
        let config =
            RetimeConfig::new(TargetLength::Scale(2.0), Method::Content(Box::new(content)));
        let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
        let expected = (motion.num_frames() as f64 * 2.0).round() as usize;
        assert_eq!(result.motion.num_frames(), expected);
        result.content.expect("a content-aware plan")
    };
    let (strict, relaxed) = (run(0.0), run(ContentConfig::default().speed_goal));
    // Its unique segments cover most of its lively half: protected whole, only calm material
    // is left to repeat (played speed 0.60 of the source's when measured).
    let (before, after) = (strict.plan.played_speed, relaxed.plan.played_speed);
    eprintln!("played speed {before:.3} -> {after:.3}; relaxed: {:?}", relaxed.relaxed);
    assert!((after - 1.0).abs() + 0.05 < (before - 1.0).abs(), "{before} -> {after}");
    assert!(relaxed.relaxed.iter().any(|r| r.contains("distinctive windows given up")));
    assert!(strict.relaxed.is_empty(), "{:?}", strict.relaxed);
    let whole = |report: &mosum_synth::content::ContentReport| {
        whole_windows(report.plan.time_map().times(), &windows)
    };
    assert!(whole(&relaxed) >= whole(&strict), "every distinctive window stays whole");
    assert!(whole(&strict) as f64 >= 0.95 * windows.len() as f64);
}
