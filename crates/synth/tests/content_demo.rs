//! The content-aware default on the demo's ground truth (issue: content-aware summarize and
//! expand): a summary to 40% keeps every unique figure intact, an expansion to 250% plays each
//! unique figure exactly once, and both have exactly the requested length.

use mosum_motion::demo::{DemoConfig, SegmentKind, demo};
use mosum_synth::{Method, RetimeConfig, TargetLength, retime};

/// How many times each source frame of `range` is shown (source times rounded to frames).
fn plays(times: &[f64], range: std::ops::Range<usize>) -> Vec<usize> {
    let mut counts = vec![0; range.len()];
    for &t in times {
        let frame = t.round() as usize;
        if range.contains(&frame) {
            counts[frame - range.start] += 1;
        }
    }
    counts
}

/// Source times of runs that play forward one frame at a time: each unique figure must appear
/// as one such run (intact, at its own speed).
fn longest_forward_run(times: &[f64], range: &std::ops::Range<usize>) -> usize {
    let (mut best, mut current) = (0, 0);
    let mut previous: Option<usize> = None;
    for &t in times {
        let frame = t.round() as usize;
        if range.contains(&frame) && previous.is_some_and(|p| frame == p + 1) {
            current += 1;
        } else {
            current = usize::from(range.contains(&frame));
        }
        best = best.max(current);
        previous = Some(frame);
    }
    best
}

fn run(scale: f64) -> (mosum_motion::demo::Demo, mosum_synth::Retimed) {
    let demo = demo(&DemoConfig::default());
    let config = RetimeConfig::new(TargetLength::Scale(scale), Method::default());
    let result = retime(&demo.motion, &config, None, &mut |_| {}).unwrap();
    (demo, result)
}

#[test]
fn a_summary_to_40_percent_keeps_every_unique_figure() {
    let (demo, result) = run(0.4);
    let expected = (demo.motion.num_frames() as f64 * 0.4).round() as usize;
    assert_eq!(result.motion.num_frames(), expected);
    let times = result.time_map.times();
    assert!(times.windows(2).all(|w| w[1] >= w[0]), "a summary keeps the order");
    for segment in demo.labels.segments.iter().filter(|s| s.kind == SegmentKind::Unique) {
        let range = segment.start_frame..segment.end_frame;
        let counts = plays(times, range.clone());
        let missing = counts.iter().filter(|&&c| c == 0).count();
        assert_eq!(missing, 0, "{}: {missing} of {} frames missing", segment.name, range.len());
        let run = longest_forward_run(times, &range);
        assert!(
            run + 1 >= range.len(),
            "{} plays intact: longest run {run} of {}",
            segment.name,
            range.len()
        );
    }
}

#[test]
fn an_expansion_to_250_percent_plays_each_unique_figure_once() {
    let (demo, result) = run(2.5);
    let expected = (demo.motion.num_frames() as f64 * 2.5).round() as usize;
    assert_eq!(result.motion.num_frames(), expected);
    let times = result.time_map.times();
    for segment in demo.labels.segments.iter().filter(|s| s.kind == SegmentKind::Unique) {
        let counts = plays(times, segment.start_frame..segment.end_frame);
        let once = counts.iter().filter(|&&c| c == 1).count();
        assert!(
            once as f64 >= 0.95 * counts.len() as f64 && counts.iter().all(|&c| c <= 1),
            "{}: plays {:?}",
            segment.name,
            counts.iter().fold([0; 4], |mut h, &c| {
                h[c.min(3)] += 1;
                h
            })
        );
    }
    let common_repeated = demo
        .labels
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Common)
        .map(|s| plays(times, s.start_frame..s.end_frame).iter().filter(|&&c| c > 1).count())
        .sum::<usize>();
    assert!(common_repeated > 300, "common material is what repeats: {common_repeated} frames");
}

#[test]
fn every_length_is_exact() {
    let demo = demo(&DemoConfig::default());
    for frames in [114, 300, 1139, 1141, 2000, 5000] {
        let config = RetimeConfig::new(TargetLength::Frames(frames), Method::default());
        let result = retime(&demo.motion, &config, None, &mut |_| {}).unwrap();
        assert_eq!(result.motion.num_frames(), frames);
        assert_eq!(result.motion.frame_time_secs(), demo.motion.frame_time_secs());
    }
}

/// The report says which unique segments the result plays whole, as the result's time map
/// shows, and how much of each it plays: all of them at 40%; at 20% (7.6 s for 11 s of
/// figures) not all, and the shortfall sentence names the ones it cut, in seconds.
#[test]
fn the_report_says_which_unique_segments_are_played_whole() {
    for (scale, all_kept) in [(0.4, true), (0.2, false)] {
        let (demo, result) = run(scale);
        let content = result.content.as_ref().expect("a content report");
        assert!(!content.unique_segments.is_empty());
        let times = result.time_map.times();
        for s in &content.unique_segments {
            let counts = plays(times, s.frames.clone());
            let whole = counts.iter().all(|&c| c > 0);
            assert_eq!(s.kept, whole, "scale {scale}: {s:?}");
            // The demo is planned at its own rate, so the shares agree exactly.
            let share = counts.iter().filter(|&&c| c > 0).count() as f64 / counts.len() as f64;
            assert_eq!(s.played, share, "scale {scale}: {s:?}");
        }
        let fps = demo.motion.fps();
        let shortfall = content.shortfall(fps, result.motion.duration_secs());
        assert_eq!(content.unique_segments.iter().all(|s| s.kept), all_kept, "scale {scale}");
        assert_eq!(shortfall.is_none(), all_kept, "scale {scale}: {shortfall:?}");
        if let Some(sentence) = shortfall {
            let cut = content.unique_segments.iter().find(|s| !s.kept).unwrap();
            let start = format!("{:.2}-", cut.frames.start as f64 / fps);
            assert!(sentence.contains(&start) && sentence.contains("7.60 s"), "{sentence}");
        }
    }
}
