//! Retiming real captures at the source's speed: the content-aware default gives up
//! protection for speed, the patch method checks its summaries' speed. Skips (and passes) when
//! the shared BVH folder is absent.

use mosum_analysis::{DistinctiveConfig, distinctive_windows};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;
use mosum_synth::cleanup::JointPositions;
use mosum_synth::cleanup::measure::mean_joint_speed;
use mosum_synth::content::ContentConfig;
use mosum_synth::patch::PatchConfig;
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
    windows.iter().filter(|&&window| plays_whole(times, window) > 0).count()
}

/// How often the source frames `start..end` play in a row, each at speed 1, in `times`.
fn plays_whole(times: &[f64], (start, end): (usize, usize)) -> usize {
    times
        .windows(end - start)
        .filter(|run| run.iter().enumerate().all(|(k, &t)| (t - (start + k) as f64).abs() < 1e-6))
        .count()
}

/// How often `times` plays through the source frames `start..end` without a cut, at any speed
/// within 0.9-1.1 (a replay whose speed the plan's slack moved plays them too).
fn plays_through(times: &[f64], (start, end): (usize, usize)) -> usize {
    let mut plays = 0;
    let mut i = 0;
    while i < times.len() {
        if (times[i] - start as f64).abs() > 1.0 {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < times.len() && (0.9..=1.1).contains(&(times[j + 1] - times[j])) {
            j += 1;
        }
        if times[j] >= (end - 1) as f64 - 1e-6 {
            plays += 1;
        }
        i = j + 1;
    }
    plays
}

/// The plan of `content` plays each of `windows` (frames of its synthesis rate) through exactly
/// once.
fn assert_each_plays_once(
    content: &mosum_synth::content::ContentReport,
    windows: &[(usize, usize)],
) {
    let map = content.plan.time_map();
    let plays: Vec<usize> = windows.iter().map(|&w| plays_through(map.times(), w)).collect();
    assert!(plays.iter().all(|&p| p == 1), "{plays:?}");
}

/// The distinctive 1 s windows of `motion`, (start, end) frames.
fn window_ranges(motion: &Motion) -> Vec<(usize, usize)> {
    distinctive_windows(motion, &DistinctiveConfig::default())
        .unwrap()
        .iter()
        .map(|w| (w.start_frame, w.end_frame))
        .collect()
}

/// The distinctive 1 s windows of `motion` resampled to the synthesis rate, (start, end) frames.
fn windows_at_synthesis_rate(motion: &Motion) -> Vec<(usize, usize)> {
    window_ranges(&resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS).unwrap())
}

/// Every distinctive window of `motion` (synthesized at its own rate) plays whole in the plan
/// of `content`.
fn assert_every_window_whole(motion: &Motion, content: &mosum_synth::content::ContentReport) {
    assert!(motion.fps() <= MAX_NATIVE_FPS, "synthesized at its own rate");
    let windows = window_ranges(motion);
    assert_eq!(whole_windows(content.plan.time_map().times(), &windows), windows.len());
}

/// cmu/01_03.bvh (120 fps) at 2x: with every unique segment protected, only calm common
/// material is left to loop, and the plan plays slowly; giving up the protection outside the
/// distinctive windows brings it nearer the source's speed, every window still whole. (It was
/// cmu_martial_04 until its T-pose settle was set aside, `mosum_synth::reference`: its plans
/// changed, and it no longer needs this.)
#[test]
fn an_expansion_gives_up_protection_outside_the_distinctive_windows_for_speed() {
    let test = "an_expansion_gives_up_protection_outside_the_distinctive_windows_for_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_03.bvh") else { return };
    let motion = load(&path);
    assert!(motion.fps() > MAX_NATIVE_FPS, "the clip is resampled for synthesis");
    let windows = windows_at_synthesis_rate(&motion);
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

/// Mean joint speed of `motion` resampled to the synthesis rate, in body heights per second
/// of `body_height` file units.
fn speed_at_synthesis_rate(motion: &Motion) -> f64 {
    let resampled = resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS).unwrap();
    let body = mosum_features::BodyFrame::detect(&resampled, &Default::default()).unwrap();
    let positions = JointPositions::compute(&resampled);
    mean_joint_speed(&positions, &body, resampled.frame_time_secs()).unwrap()
}

/// Mean joint speed of `motion` at its own rate, in body heights per second.
fn speed_at_own_rate(motion: &Motion) -> f64 {
    let body = mosum_features::BodyFrame::detect(motion, &Default::default()).unwrap();
    let positions = JointPositions::compute(motion);
    mean_joint_speed(&positions, &body, motion.frame_time_secs()).unwrap()
}

/// formats/A_test.bvh (40 fps, synthesized at its own rate, a T-pose first frame) at 0.5x:
/// measured here, the patch method's first candidate plays at 1.15 of the source's speed, and
/// the check replaces it with one at 1.00 (two excerpts of the source).
#[test]
fn a_patch_summary_that_plays_too_fast_is_replaced_by_one_at_the_source_speed() {
    let test = "a_patch_summary_that_plays_too_fast_is_replaced_by_one_at_the_source_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = load(&path);
    assert!(motion.fps() <= MAX_NATIVE_FPS, "synthesized at its own rate");
    // The methods, and their speed check, work without the T-pose (mosum_synth::reference),
    // so the figures are measured against the clip without it too.
    let (working, _) = mosum_synth::reference::without_reference_pose(&motion).expect("a T-pose");
    let source = speed_at_own_rate(&working);
    let run = |speed_check: f64| {
        let patch = PatchConfig { speed_check, ..PatchConfig::default() };
        let config = RetimeConfig::new(TargetLength::Scale(0.5), Method::Patch(patch));
        let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
        let expected = (motion.num_frames() as f64 * 0.5).round() as usize;
        assert_eq!(result.motion.num_frames(), expected);
        result
    };
    let (off, on) = (run(0.0), run(PatchConfig::default().speed_check));
    assert!(off.speed_check.is_none());
    let check = on.speed_check.as_ref().expect("the check ran");
    eprintln!("{}", serde_json::to_string(check).unwrap());
    let first = &check.candidates[0];
    assert!((first.speed_ratio - 1.0).abs() > PatchConfig::default().speed_check);
    assert!(check.candidates.len() >= 2 && check.chosen > 0, "{check:?}");
    let chosen = &check.candidates[check.chosen];
    assert!((chosen.speed_ratio - 1.0).abs() <= PatchConfig::default().speed_check, "{chosen:?}");
    // The unchecked run is the first candidate, and the figures are the output's own.
    let ratio = |m: &Motion| speed_at_own_rate(m) / source;
    let (was, now) = (ratio(&off.motion), ratio(&on.motion));
    eprintln!("speed: {was:.3} -> {now:.3}");
    assert!((now - 1.0).abs() < (was - 1.0).abs(), "{was} -> {now}");
    assert!((now - chosen.speed_ratio).abs() < 1e-9, "{now} against {}", chosen.speed_ratio);
    assert!((was - first.speed_ratio).abs() < 1e-9, "{was} against {}", first.speed_ratio);
}

/// Frames `frames` of the file at `path` (those it has).
/// The first `secs` seconds of the clip at `path` (the frames it has).
fn first_secs(path: &std::path::Path, secs: f64) -> Motion {
    let whole = load(path);
    let frames = ((secs * whole.fps()).round() as usize).min(whole.num_frames());
    whole.select_frames(&(0..frames).collect::<Vec<_>>())
}

fn sub_clip(path: &std::path::Path, frames: std::ops::Range<usize>) -> Motion {
    let whole = load(path);
    let frames: Vec<usize> = frames.take_while(|&f| f < whole.num_frames()).collect();
    whole.select_frames(&frames)
}

/// The patch method's result at `scale` of `motion` with the speed check on, and the check.
fn checked_patch(motion: &Motion, scale: f64) -> mosum_synth::speed_check::SpeedCheck {
    let config = RetimeConfig::new(TargetLength::Scale(scale), Method::Patch(Default::default()));
    let result = retime(motion, &config, None, &mut |_| {}).unwrap();
    let expected = (motion.num_frames() as f64 * scale).round() as usize;
    assert_eq!(result.motion.num_frames(), expected);
    let check = result.speed_check.expect("the check ran");
    eprintln!("{}", serde_json::to_string(&check).unwrap());
    check
}

#[test]
fn a_summary_that_every_synthesis_plays_too_fast_keeps_a_balanced_plan() {
    let test = "a_summary_that_every_synthesis_plays_too_fast_keeps_a_balanced_plan";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/ballet.bvh") else { return };
    // Seconds 15-27 of the ballet (24 fps): measured here, every synthesis of its 0.5x summary
    // plays at 1.13-1.17 of its speed, the plan at 0.96.
    let motion = sub_clip(&path, 360..648);
    let check = checked_patch(&motion, 0.5);
    let chosen = &check.candidates[check.chosen].name;
    let unsynthesized = ["speed-balanced plan,", "two excerpts"];
    assert!(unsynthesized.iter().any(|w| chosen.contains(w)), "{check:?}");
    let (first, chosen) = (&check.candidates[0], &check.candidates[check.chosen]);
    assert!(first.speed_ratio > 1.1, "{first:?}");
    assert!((chosen.speed_ratio - 1.0).abs() < 0.08, "{chosen:?}");
    assert!(chosen.jump_ratio <= first.jump_ratio.max(1.0));
}

#[test]
fn an_expansion_that_plays_too_slowly_is_checked_too() {
    let test = "an_expansion_that_plays_too_slowly_is_checked_too";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_martial_04.bvh") else { return };
    // Seconds 5-11 (its end) of the martial arts clip (120 fps): measured here, its 2x
    // expansion plays at 0.59 of its speed, from 1 s chunks at 0.79, the plan at 0.94.
    let motion = sub_clip(&path, 600..usize::MAX);
    let check = checked_patch(&motion, 2.0);
    // Expansions try only the alternatives that play every part of the clip.
    let plays_all =
        |name: &str| ["chunks", "plan", "loop", "phrase"].iter().any(|w| name.contains(w));
    assert!(check.candidates[1..].iter().all(|c| plays_all(&c.name)), "{check:?}");
    let (first, chosen) = (&check.candidates[0], &check.candidates[check.chosen]);
    assert!(first.speed_ratio < 0.9 && check.chosen > 0, "{check:?}");
    assert!(chosen.speed_ratio > first.speed_ratio + 0.1, "{chosen:?}");
}

#[test]
fn the_content_methods_patch_fallback_is_checked_for_speed_too() {
    let test = "the_content_methods_patch_fallback_is_checked_for_speed_too";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/bvh_test3.bvh") else { return };
    // 25 frames: no loop over its common material has a good cut point, and none of the
    // clip is long enough to fill the target (formats/bvh_example, 2.5 s, now has one).
    let motion = load(&path);
    let config = RetimeConfig::new(TargetLength::Scale(2.0), Method::default());
    let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
    assert_eq!(result.motion.num_frames(), motion.num_frames() * 2);
    assert!(result.fallback.as_deref().is_some_and(|f| f.starts_with("patch synthesis")));
    let check = result.speed_check.expect("the fallback's speed was measured");
    assert!(!check.candidates.is_empty());
}

#[test]
fn a_plan_rendered_in_pose_space_plays_a_too_fast_summary_at_the_source_speed() {
    let test = "a_plan_rendered_in_pose_space_plays_a_too_fast_summary_at_the_source_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_03.bvh") else { return };
    // The first 12 s of cmu/01_03 (120 fps): measured here, the syntheses of its 0.5x summary
    // play at 1.18-1.26 of its speed at 30 fps, the balanced plan rendered in pose space at
    // 1.03. (Before its T-pose frame was set aside, `mosum_synth::reference`, the same plan
    // polished in feature space played at 0.87: its root wandered off over the crossfades and
    // the in-place clamp shortened it; now both play at 1.03.)
    let motion = sub_clip(&path, 0..1440);
    let check = checked_patch(&motion, 0.5);
    let named = |part: &str| check.candidates.iter().find(|c| c.name.contains(part)).unwrap();
    let rendered = named("plan, rendered");
    let error = |c: &mosum_synth::speed_check::Candidate| {
        (c.speed_ratio - 1.0).abs().max((c.speed_ratio_resampled.unwrap() - 1.0).abs())
    };
    assert!(error(rendered) < 0.06, "{check:?}");
    assert!(error(&check.candidates[0]) > 0.1, "{check:?}");
    // Kept: the rendered plan, or another candidate nearer the source's speed.
    assert!(error(&check.candidates[check.chosen]) <= error(rendered), "{check:?}");
}

#[test]
fn an_expansion_tries_looser_cut_points_for_speed() {
    let test = "an_expansion_tries_looser_cut_points_for_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/ballet.bvh") else { return };
    // The first 12 s of the ballet (24 fps): measured here, its 2x plan played at 0.72 of its
    // speed with the default and loose cut points, 0.85 with the looser ones (cut percentile
    // 60, runs of 0.3 s, 4 replays).
    let motion = sub_clip(&path, 0..288);
    let config = RetimeConfig::new(TargetLength::Scale(2.0), Method::default());
    let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
    assert_eq!(result.motion.num_frames(), 576);
    let content = result.content.expect("a content-aware plan");
    assert!(content.plan.played_speed > 0.8, "{}", content.plan.played_speed);
    assert!(content.relaxed.iter().any(|r| r.contains("distinctive windows given up")));
}

/// Issue 3: a walk expanded to 2x keeps its travel per second and stays within 1.2x of the
/// source's root range (section 7's drift), by both methods: it turns round where it would
/// walk out (drift 2.99 walking on, `turn_back` off, when measured).
#[test]
fn a_walk_expanded_turns_round_on_the_sources_floor_at_its_pace() {
    let test = "a_walk_expanded_turns_round_on_the_sources_floor_at_its_pace";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_12_01_walk.bvh") else { return };
    let motion = load(&path);
    let methods = [Method::Content(Box::default()), Method::Patch(PatchConfig::default())];
    for method in methods {
        let name = method.name();
        let mut config = RetimeConfig::new(TargetLength::Scale(2.0), method);
        let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
        let report = result.cleanup.expect("a clean-up report");
        let drift = report.root_drift_after.unwrap();
        let source_pace = {
            config.cleanup.turn_back = false;
            let free = retime(&motion, &config, None, &mut |_| {}).unwrap().cleanup.unwrap();
            assert!(free.root_drift_after.unwrap() > 2.0, "{name}: walking on goes far");
            free.travel_after.path_speed
        };
        let pace = report.travel_after.path_speed / source_pace;
        let speed = report.mean_speed_ratio_after.unwrap();
        eprintln!("{name}: drift {drift:.2}, pace {pace:.3} of walking on, joint speed {speed:.3}");
        assert!(drift <= 1.2, "{name}: drift {drift}");
        assert!((0.93..=1.05).contains(&pace), "{name}: path speed {pace} of walking on");
        assert!((0.9..=1.1).contains(&speed), "{name}: joint speed {speed}");
    }
}

/// Seconds 15-20 of cmu/01_01 (120 fps) move about but come back too little to count as
/// locomotion: at 2x the in-place control of every patch candidate squeezes the replayed
/// travel out (measured here: 0.81-0.93 of the source's joint speed). The check then finishes
/// its candidates again turning round at the edge of the source's range, and one of those
/// plays nearer the source's speed with its root in range (0.95). Seconds 5-10 and then
/// 6.5-10.5 of cmu/cmu_martial_04 had shown it until the plans' loops got better (the last
/// passes' blends, loops of at least 1 s) and their plans played at 0.98.
#[test]
fn an_in_place_expansion_that_travels_turns_round_for_speed() {
    let test = "an_in_place_expansion_that_travels_turns_round_for_speed";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_01.bvh") else { return };
    let motion = sub_clip(&path, 1800..2400);
    let check = checked_patch(&motion, 2.0);
    let turned = check.candidates.iter().position(|c| c.name.contains("turned round"));
    let turned = turned.expect("candidates turned round");
    assert!(check.chosen >= turned, "a turned candidate is kept: {check:?}");
    let chosen = &check.candidates[check.chosen];
    for speed in [chosen.speed_ratio, chosen.speed_ratio_resampled.unwrap()] {
        assert!((0.9..=1.1).contains(&speed), "joint speed {speed}");
    }
    assert!(chosen.drift_ratio.unwrap() <= 1.2, "drift {:?}", chosen.drift_ratio);
    assert!(chosen.sliding_ratio.unwrap() <= 1.1, "sliding {:?}", chosen.sliding_ratio);
    assert!(chosen.jump_ratio <= 1.0 + 1e-3, "jump {}", chosen.jump_ratio);
}

/// A short clip that is calm but for one burst (formats/test_mocapbank, seconds 7-15: a burst
/// of 3.6x the clip's mean joint speed over 2 s): its 0.5x summary must keep about half of the
/// burst. Every synthesis keeps all of it (measured here: 1.68-1.73 of the clip's speed) and the
/// summary plan too much of it (1.27); two excerpts joined by one cut play at 0.94.
#[test]
fn a_short_clips_summary_keeps_its_one_burst_in_proportion() {
    let test = "a_short_clips_summary_keeps_its_one_burst_in_proportion";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/test_mocapbank.bvh") else { return };
    let motion = sub_clip(&path, 210..450);
    let check = checked_patch(&motion, 0.5);
    let (first, chosen) = (&check.candidates[0], &check.candidates[check.chosen]);
    assert!(first.speed_ratio > 1.15, "{first:?}");
    assert!(chosen.name.contains("two excerpts"), "{check:?}");
    assert!((chosen.speed_ratio - 1.0).abs() <= 0.1, "{chosen:?}");
    assert!(chosen.jump_ratio <= 1.0, "{chosen:?}");
}

/// `motion` retimed to `scale` of its length by the default (content-aware) fit, at exact
/// length.
fn content_at(motion: &Motion, scale: f64) -> mosum_synth::Retimed {
    let config = RetimeConfig::new(TargetLength::Scale(scale), Method::default());
    let result = retime(motion, &config, None, &mut |_| {}).unwrap();
    let frames = (motion.num_frames() as f64 * scale).round() as usize;
    assert_eq!(result.motion.num_frames(), frames);
    result
}

/// `motion` expanded to 2x by the default (content-aware) fit, at exact length.
fn content_at_2x(motion: &Motion) -> mosum_synth::Retimed {
    content_at(motion, 2.0)
}

/// At least 95% of `motion`'s distinctive windows (at the synthesis rate) play whole in the
/// plan of `content`.
fn assert_windows_whole(motion: &Motion, content: &mosum_synth::content::ContentReport) {
    let windows = windows_at_synthesis_rate(motion);
    let whole = whole_windows(content.plan.time_map().times(), &windows);
    assert!(whole as f64 >= 0.95 * windows.len() as f64, "{whole} of {}", windows.len());
}

/// The first 5 s of the martial arts clip at 2x: its unique segments (the lively second half)
/// and distinctive windows leave only calm loops. The expansion plays its unique half once
/// however slow that leaves it (deliverable 3: never repeat a unique segment), every
/// distinctive window whole. Before the clip's T-pose settle was set aside
/// (`mosum_synth::reference`), no plan there protected the unique half, and the common
/// phrases, replayed in a row for speed, replayed it.
#[test]
fn a_content_expansion_whose_loops_are_calm_still_plays_its_unique_half_once() {
    let test = "a_content_expansion_whose_loops_are_calm_still_plays_its_unique_half_once";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_martial_04.bvh") else { return };
    let motion = sub_clip(&path, 0..600);
    let result = content_at_2x(&motion);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    assert!(content.unique_segments.iter().all(|s| s.kept), "{:?}", content.unique_segments);
    let pieces = &content.plan.pieces;
    assert!(pieces.iter().any(|p| p.protected), "the unique half is protected");
    for (i, a) in pieces.iter().enumerate().filter(|(_, p)| p.protected) {
        for b in pieces.iter().skip(i + 1).filter(|p| p.protected) {
            let overlap = a.source.start.max(b.source.start) < a.source.end.min(b.source.end);
            assert!(!overlap, "protected frames replayed: {a:?} and {b:?}");
        }
    }
    // Measured against the clip without its lead-in (what the methods work on): 0.80.
    let (working, _) = mosum_synth::reference::without_reference_pose(&motion).expect("a T-pose");
    let speed = speed_at_synthesis_rate(&result.motion) / speed_at_synthesis_rate(&working);
    eprintln!("speed {speed:.3}");
    assert!(speed > 0.7, "speed {speed}");
    assert_windows_whole(&motion, &content);
}

/// The first 5 s of the martial arts clip at 0.5x: its distinctive windows (two runs after
/// the T-pose, 72 of the summary's 76 frames at 30 fps) fit only played in one stretch, which
/// plays livelier than the clip (1.28 of its joint speed). A plan keeping one run (windows
/// intact 0.04, speed 0.93) had ranked above it by speed; a plan that plays 95% of the windows
/// whole now ranks above every plan that does not.
#[test]
fn a_summary_that_holds_its_windows_ranks_above_a_calmer_one_that_does_not() {
    let test = "a_summary_that_holds_its_windows_ranks_above_a_calmer_one_that_does_not";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_martial_04.bvh") else { return };
    let motion = sub_clip(&path, 0..600);
    let result = content_at(&motion, 0.5);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    assert_windows_whole(&motion, &content);
}

/// The whole `file` summarized by the default fit to `scale` plays at least `share` of its
/// distinctive windows (at the synthesis rate) whole in its plan; skipped without test data.
fn assert_summary_keeps(test: &str, file: &str, scale: f64, share: f64) {
    let Some(path) = mosum_testdata::bvh_file(test, file) else { return };
    let motion = load(&path);
    let result = content_at(&motion, scale);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    let windows = windows_at_synthesis_rate(&motion);
    let whole = whole_windows(content.plan.time_map().times(), &windows);
    assert!(whole as f64 >= share * windows.len() as f64, "{whole} of {}", windows.len());
}

/// The whole daz clip at 0.33x (92 frames at 30 fps; its distinctive windows span 137): no
/// plan holds all the windows and none plays near the clip's speed. The first plan found, the
/// lead-in and calm steps at 0.45 of the speed by its estimate, had ranked above the plans
/// holding most of the windows (1.73-1.87) by its distance from 1, and the summary held no
/// window at all; speeds now rank as factors (measured here: 0.82 of the windows intact).
#[test]
fn a_short_summary_keeps_the_windows_rather_than_a_plan_as_slow_as_they_are_fast() {
    assert_summary_keeps(
        "a_short_summary_keeps_the_windows_rather_than_a_plan_as_slow_as_they_are_fast",
        "dance/cmu_05_20_daz.bvh",
        0.33,
        0.75,
    );
}

/// The whole salsa clip at 0.25x (76 frames at 30 fps; its distinctive windows span 142): the
/// first plan, common material at the clip's speed, held no window; a plan holding 40 of the
/// 54 plays at 1.27 by its estimate, further off than the first by more than the rank's margin
/// but by less than the windows it gains allow (`WINDOWS_SPEED_ALLOWANCE`): measured here,
/// 0.74 of the windows intact instead of none.
#[test]
fn a_summary_far_shorter_than_its_windows_trades_some_speed_for_many_windows() {
    assert_summary_keeps(
        "a_summary_far_shorter_than_its_windows_trades_some_speed_for_many_windows",
        "dance/cmu_salsa_10.bvh",
        0.25,
        0.6,
    );
}

/// The pirouette at 0.33x (50 frames at 30 fps; its 24 distinctive windows span 112): the
/// subsets of the windows that trim their run's ends kept the last 36 frames, 7 windows; the
/// densest stretch that fits (`Greedy::Densest`) holds 15 (measured here: windows intact 0.29
/// -> 0.62, joint speed 0.30 -> 1.46 of the source's: the last stretch is its calm end).
#[test]
fn a_short_summary_keeps_the_densest_stretch_of_windows_that_fits() {
    assert_summary_keeps(
        "a_short_summary_keeps_the_densest_stretch_of_windows_that_fits",
        "dance/pirouette.bvh",
        0.33,
        0.5,
    );
}

/// formats/A_test at 3.5x: its left knee, in seconds 17-21, is bent against the knee hinge
/// that the pins read from the result, and the pins (their goals within 0.005 body heights of
/// the foot there, frames copied from the source) swung it round to the hinge's side, up to
/// 2.5 rad off the source (measured here: distinctive windows intact 0.73). A leg clearly bent
/// keeps its own side now: no joint of a protected frame turns further than 1 rad from the
/// source's (measured: 0.60, the pins' own small corrections).
#[test]
fn pins_on_copied_frames_do_not_swing_a_knee_bent_against_its_hinge() {
    let test = "pins_on_copied_frames_do_not_swing_a_knee_bent_against_its_hinge";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = load(&path);
    let result = content_at(&motion, 3.5);
    let content = result.content.expect("a content-aware plan");
    let protected: Vec<_> = content.plan.pieces.iter().filter(|p| p.protected).collect();
    assert!(!protected.is_empty(), "the windows are protected");
    // The plan counts frames of the clip without its leading reference pose, which the
    // result plays first: try both alignments, keep the nearer.
    let largest_turn = |offset: usize| -> f64 {
        let mut largest = 0.0f64;
        for piece in &protected {
            for i in 0..piece.source.len() {
                let (s, o) = (piece.source.start + i + offset, piece.output_start + i + offset);
                if s >= motion.num_frames() || o >= result.motion.num_frames() {
                    continue;
                }
                for joint in 1..motion.num_joints() {
                    let (a, b) = (motion.rotation(s, joint), result.motion.rotation(o, joint));
                    largest = largest.max(a.angle_between(b));
                }
            }
        }
        largest
    };
    let turned = largest_turn(0).min(largest_turn(1));
    assert!(turned < 1.0, "a joint of a protected frame turned {turned} rad off the source");
}

/// Seconds 5-10 of the salsa clip (120 fps) at 2x: measured here, its content plan plays at
/// 1.01 of the source's speed by the plan's estimate, but the seam polish and the clean-up
/// bring the finished result to 0.90, further off than the content method's speed goal (0.05);
/// the same plan rendered in pose space plays at 1.02 and is kept, with every distinctive
/// window still whole.
#[test]
fn a_content_result_is_checked_for_speed_after_its_polish() {
    let test = "a_content_result_is_checked_for_speed_after_its_polish";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_salsa_10.bvh") else { return };
    let motion = sub_clip(&path, 600..1200);
    let result = content_at_2x(&motion);
    let check = result.speed_check.expect("the content result's speed was measured");
    eprintln!("{}", serde_json::to_string(&check).unwrap());
    let (first, chosen) = (&check.candidates[0], &check.candidates[check.chosen]);
    assert!(chosen.name.contains("rendered in pose space"), "{check:?}");
    assert!(first.speed_ratio_resampled.is_some_and(|s| s < 0.95), "{first:?}");
    let speed = speed_at_synthesis_rate(&result.motion) / speed_at_synthesis_rate(&motion);
    assert!((speed - 1.0).abs() < 0.05, "speed {speed}");
    let content = result.content.expect("a content-aware plan");
    assert!(content.polish.is_none(), "the rendered plan is not polished");
    assert_windows_whole(&motion, &content);
}

/// The first 12 s of the ballet (24 fps) at 2x: its polished content plan plays at 0.83 of
/// the source's speed, and the same plan rendered in pose space at 0.96 (measured here); the
/// render's drift correction had moved the frames of its last protected piece by a hair, so a
/// capture step replayed there stepped 1.006 times the source's largest and the rendered plan
/// was refused. Protected frames now move rigidly, and it is kept.
#[test]
fn a_rendered_content_plan_replays_its_protected_steps_exactly() {
    let test = "a_rendered_content_plan_replays_its_protected_steps_exactly";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/ballet.bvh") else { return };
    let motion = sub_clip(&path, 0..288);
    let result = content_at_2x(&motion);
    let check = result.speed_check.expect("the content result's speed was measured");
    eprintln!("{}", serde_json::to_string(&check).unwrap());
    let rendered = check.candidates.iter().find(|c| c.name.contains("rendered in pose space"));
    let rendered = rendered.expect("the plan was rendered too");
    assert!(rendered.jump_ratio <= 1.0 + 1e-9, "{rendered:?}");
    let chosen = &check.candidates[check.chosen];
    assert_eq!(chosen.name, rendered.name);
    assert!((chosen.speed_ratio - 1.0).abs() <= 0.1, "{chosen:?}");
    // Synthesized at its own 24 fps: the windows of the clip itself, every one whole.
    assert_every_window_whole(&motion, &result.content.expect("a content-aware plan"));
}

/// cmu_05_20_daz at 2x: its distinctive windows hold the lively figures, the common material
/// between them is calm, and every plan whose loops lie in common material played at 0.62-0.64
/// of the source's speed (measured here). Loops that run up to 0.6 of a window into the
/// windows' spans (no window replayed whole) finish at 0.74-1.07, and the nearest is kept,
/// every window still whole.
#[test]
fn a_content_expansion_may_loop_into_the_edges_of_its_windows() {
    let test = "a_content_expansion_may_loop_into_the_edges_of_its_windows";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_05_20_daz.bvh") else { return };
    let motion = load(&path);
    let result = content_at_2x(&motion);
    let check = result.speed_check.expect("the content result's speed was measured");
    eprintln!("{}", serde_json::to_string(&check).unwrap());
    let (first, chosen) = (&check.candidates[0], &check.candidates[check.chosen]);
    assert!(chosen.name.contains("distinctive windows' edges"), "{check:?}");
    assert!(chosen.speed_ratio > first.speed_ratio + 0.1, "{check:?}");
    let speed = speed_at_synthesis_rate(&result.motion) / speed_at_synthesis_rate(&motion);
    assert!((speed - 1.0).abs() < 0.1, "speed {speed}");
    let content = result.content.expect("a content-aware plan");
    assert!(content.relaxed.iter().any(|r| r.contains("edges of the distinctive")), "{content:?}");
    assert_windows_whole(&motion, &content);
}

/// The pirouette (4.9 s at 120 fps) at 2x: its distinctive windows span 3.6 s, and the common
/// material left (0.47 s before them, 0.73 s after) holds no loop, so that every protected plan
/// failed and the plan without protection played each window 1.67 times on average (measured
/// here). Loops into the windows' edges, at least a window long, replay no window: each plays
/// whole once.
#[test]
fn an_expansion_without_common_loops_loops_into_the_window_edges_and_plays_each_once() {
    let test = "an_expansion_without_common_loops_loops_into_the_window_edges_and_plays_each_once";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/pirouette.bvh") else { return };
    let motion = load(&path);
    let result = content_at_2x(&motion);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    assert_each_plays_once(&content, &windows_at_synthesis_rate(&motion));
    assert_windows_whole(&motion, &content);
}

/// The content method's speed check finishes its candidates a few at a time in parallel and
/// takes them in order: the pirouette at 2x (three candidates, the kept one a plan looping
/// into the windows' edges) gives the same motion and the same check on one thread as on
/// three, where the batch also makes a candidate past the goal and drops it.
#[test]
fn the_content_speed_check_gives_the_same_result_on_any_number_of_threads() {
    let test = "the_content_speed_check_gives_the_same_result_on_any_number_of_threads";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/pirouette.bvh") else { return };
    let motion = load(&path);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| content_at_2x(&motion))
    };
    let (one, three) = (on(1), on(3));
    let check = one.speed_check.as_ref().expect("the content result's speed was measured");
    assert!(check.candidates.len() >= 3 && check.chosen >= 2, "{check:?}");
    assert_eq!(one.speed_check, three.speed_check);
    assert!(one.motion == three.motion, "the motions differ");
}

/// formats/test_freebvh (69 frames at 30 fps, a walk out and back) at 2x: its loops, in the
/// common material and into the windows' edges, are of 30, 32 and 39 frames, and no number of
/// replays of any lands on the 138 frames within the 5% slack (measured here), so the clip went
/// to patch synthesis, which showed each distinctive window 3 times. Planned again with loops
/// chosen to fill it, it keeps its content plan and plays each window whole once.
#[test]
fn a_short_expansion_whose_loops_miss_the_length_fills_it_with_other_loops() {
    let test = "a_short_expansion_whose_loops_miss_the_length_fills_it_with_other_loops";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/test_freebvh.bvh") else { return };
    let motion = load(&path);
    let result = content_at_2x(&motion);
    assert!(result.fallback.is_none(), "{:?}", result.fallback);
    let content = result.content.expect("a content-aware plan");
    let windows = window_ranges(&motion);
    assert!(!windows.is_empty());
    assert_each_plays_once(&content, &windows);
}

/// Seconds 24-36 of cmu/01_03 (120 fps) at 0.5x: its summary plan's estimate is 1.03 of the
/// source's speed, but its seams' blends bring the polished result to 1.11 at the synthesis
/// rate (measured here). Planned again aiming at 0.92 it plays at 1.06, every distinctive
/// window still whole.
#[test]
fn a_content_plan_whose_seams_move_its_speed_is_planned_again_aiming_off() {
    let test = "a_content_plan_whose_seams_move_its_speed_is_planned_again_aiming_off";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_03.bvh") else { return };
    let motion = sub_clip(&path, 2880..4320);
    let result = content_at(&motion, 0.5);
    assert_eq!(result.motion.num_frames(), 720);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    assert!(content.relaxed.iter().any(|r| r.contains("planned again aiming")), "{content:?}");
    let speed = speed_at_synthesis_rate(&result.motion) / speed_at_synthesis_rate(&motion);
    assert!((speed - 1.0).abs() < 0.1, "speed {speed}");
    assert_windows_whole(&motion, &content);
}

/// Seconds 22-32 of formats/A_test (40 fps) at 0.5x: its distinctive windows fill the last
/// 3.75 s, the calm middle or the lively opening fill the rest, and the summary's speed
/// balance finds only those two (measured here: 1.24 of the source's speed, the windows
/// whole). Two excerpts holding the windows mix both: the source's speed, every window whole.
#[test]
fn a_content_summary_that_plays_off_tries_two_excerpts_holding_its_windows() {
    let test = "a_content_summary_that_plays_off_tries_two_excerpts_holding_its_windows";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = sub_clip(&path, 880..1280);
    assert!(motion.fps() <= MAX_NATIVE_FPS);
    let result = content_at(&motion, 0.5);
    assert_eq!(result.motion.num_frames(), 200);
    let content = result.content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    assert!(content.relaxed.iter().any(|r| r.contains("two excerpts")), "{content:?}");
    let body = mosum_features::BodyFrame::detect(&motion, &Default::default()).unwrap();
    let speed = |m: &Motion| {
        mean_joint_speed(&JointPositions::compute(m), &body, m.frame_time_secs()).unwrap()
    };
    let ratio = speed(&result.motion) / speed(&motion);
    assert!((ratio - 1.0).abs() <= 0.1, "speed {ratio}");
    assert_every_window_whole(&motion, &content);
}

/// cmu_salsa_10 (120 fps, synthesized at 30) ends on a distinctive figure that its 2x
/// expansion and its 0.5x summary both keep: each result ends on a copy of the input's last
/// frames, less than one synthesis frame (4 input frames) short of its last one. Measured here
/// before the ends were lined up: 6 and 7 frames short, its last distinctive windows broken.
#[test]
fn a_kept_end_plays_on_to_the_inputs_last_frames() {
    let test = "a_kept_end_plays_on_to_the_inputs_last_frames";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_salsa_10.bvh") else { return };
    let motion = load(&path);
    let end = (motion.num_frames() - 1) as f64;
    for scale in [2.0, 0.5] {
        let result = content_at(&motion, scale);
        let times = result.time_map.times();
        let last = *times.last().unwrap();
        assert!(last <= end && end - last < 4.0, "{scale}x: ends on input frame {last} of {end}");
        let frames = result.motion.num_frames();
        // Its frames (the file's frame time, 0.00833333 s, is not quite a quarter of the
        // synthesis rate's: the source times drift by a few thousandths of a frame), up to
        // the foot clean-up's pinning (measured here: the right leg by up to 0.009 rad).
        for (out, &time) in times.iter().enumerate().skip(frames - 60) {
            let source = time.round() as usize;
            assert!((time - source as f64).abs() < 0.01, "{scale}x: frame {out}");
            for joint in 1..motion.num_joints() {
                let (a, b) = (result.motion.rotation(out, joint), motion.rotation(source, joint));
                assert!(a.angle_between(b) < 0.02, "{scale}x: frame {out}, joint {joint}");
            }
        }
    }
}

/// cmu/01_03 12-24 s (120 fps) at 0.5x: no plan keeps every protected frame, and the report's
/// list of what was given up ends with the kept plan's own shortfall, not with those of the
/// attempts it beat (measured here on 0-12 s at 2x, before its T-pose frame was set aside: it
/// said "0 of 218 protected frames kept" of a last resort while its plan kept 179).
#[test]
fn the_report_says_what_the_kept_plan_gave_up() {
    let test = "the_report_says_what_the_kept_plan_gave_up";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_03.bvh") else { return };
    let motion = sub_clip(&path, 1440..2880);
    let content = content_at(&motion, 0.5).content.expect("a content-aware plan");
    eprintln!("relaxed: {:?}", content.relaxed);
    let kept: usize = content
        .plan
        .segments
        .iter()
        .filter(|s| s.fate == mosum_synth::plan::SegmentFate::Kept)
        .map(|s| s.range.len())
        .sum();
    let claims: Vec<usize> =
        content.relaxed.iter().filter_map(|r| r.split(" of ").next()?.parse().ok()).collect();
    assert!(!claims.is_empty(), "{:?}", content.relaxed);
    assert!(claims.iter().all(|&c| c <= kept), "{claims:?} against {kept} kept");
    assert_eq!(claims.last(), Some(&kept), "{:?}", content.relaxed);
}

/// cmu/01_03 12-24 s (120 fps) at 2x: its only loop over common material (1.1 s) replayed ten
/// times reached the length only with the first pass stretched 4% (coverage 0.976: two 1 s
/// windows unmatched); eleven replays take the slack alone, so every first pass plays at speed 1
/// and every distinctive window plays whole.
#[test]
fn an_expansion_replays_once_more_for_the_replays_to_take_the_slack() {
    let test = "an_expansion_replays_once_more_for_the_replays_to_take_the_slack";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/01_03.bvh") else { return };
    let motion = sub_clip(&path, 1440..2880);
    let content = content_at_2x(&motion).content.expect("a content-aware plan");
    let mut reach = 0;
    for piece in &content.plan.pieces {
        if piece.source.start >= reach {
            assert_eq!(piece.speed, 1.0, "a first pass sped up or slowed: {piece:?}");
        }
        reach = reach.max(piece.source.end);
    }
    let windows = windows_at_synthesis_rate(&motion);
    assert_eq!(whole_windows(content.plan.time_map().times(), &windows), windows.len());
}

/// cmu/cmu_12_01_walk.bvh (120 fps) at 2x, content: the feet are pinned on every step.
/// *Measured here* before: a thigh and a foot turned by 1.85 rad in one frame (28 times their
/// largest turn in the input) where the pins' IK twisted a nearly straight leg about itself,
/// and with that fixed a foot still turned 3.2 times its largest. Now no joint but the root
/// (which the clean-up turns on purpose) turns in one frame more than the evening of pops
/// allows (`EVEN_TURN_MARGIN` times its largest in the input; `mosum eval`'s fastest turn at
/// the input's rate, 1.26 times here, 1.84 with the margin at 3).
#[test]
fn a_pinned_walk_turns_no_joint_faster_than_the_clean_up_allows() {
    let test = "a_pinned_walk_turns_no_joint_faster_than_the_clean_up_allows";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_12_01_walk.bvh") else { return };
    let motion = load(&path);
    assert_turns_within_the_evening_margin(&motion, &content_at_2x(&motion).motion);
}

/// No joint of `result` but the root (which the clean-up turns on purpose) turns in one frame,
/// after the one-frame lead-in of `motion` (a clip that starts with a T-pose frame), more than
/// `EVEN_TURN_MARGIN` times its largest turn in `motion` without the lead-in.
fn assert_turns_within_the_evening_margin(motion: &Motion, result: &Motion) {
    assert_turns_within(motion, result, mosum_synth::cleanup::measure::EVEN_TURN_MARGIN);
}

/// [`assert_turns_within_the_evening_margin`] with `margin` times the largest turn instead.
fn assert_turns_within(motion: &Motion, result: &Motion, margin: f64) {
    use mosum_synth::cleanup::measure::{largest_turns, turn};
    let working = mosum_synth::reference::without_reference_pose(motion);
    let largest = largest_turns(working.as_ref().map_or(motion, |(working, _)| working));
    let floor = motion.frame_time_secs();
    for (joint, &largest) in largest.iter().enumerate().skip(1) {
        let allowed = (margin * largest).max(floor) * (1.0 + 1e-6);
        for frame in 2..result.num_frames() {
            let turned = turn(result, frame, joint);
            assert!(turned <= allowed, "frame {frame} joint {joint}: {turned} against {allowed}");
        }
    }
}

/// formats/A_test.bvh's first 11 s (40 fps) at 2x, content: a standing leg all but straight
/// (its knee 0.002 of the thigh off the hip-ankle line) whose knee side swings round as it
/// passes straight, pinned where the pin bends it further (0.047). *Measured here* before the
/// pins bent legs about the knee's hinge: the pinned knee swung round with that side, turning
/// 0.14 rad in one frame, 5.4 times its largest in the input. Now no joint but the root turns
/// in one frame more than the evening of pops allows (`mosum eval`: 1.45 times its largest
/// here, 2.72 with the margin at 3).
#[test]
fn a_pinned_leg_that_passes_straight_bends_about_its_knee() {
    let test = "a_pinned_leg_that_passes_straight_bends_about_its_knee";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = first_secs(&path, 11.0);
    assert_turns_within_the_evening_margin(&motion, &content_at_2x(&motion).motion);
}

/// formats/A_test.bvh's first 11 s (40 fps) at 2x, patch method: its standing feet count as in
/// contact all 22 s, and the synthesized body shifts about over them. Pinned to the whole
/// stance's mean, the feet lay out of the legs' reach on 864 leg-frames and a nearly straight
/// knee, eased towards straight, twisted 3.49 times its largest turn in the input (`mosum
/// eval`); following the stance's moving mean where its one place is out of reach
/// (`CleanupConfig::long_stance_secs`), no joint but the root turns in one frame more than the
/// evening of pops allows (`mosum eval`: 1.47).
#[test]
fn a_long_stance_out_of_reach_follows_the_body_without_twisting_the_knee() {
    let test = "a_long_stance_out_of_reach_follows_the_body_without_twisting_the_knee";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = first_secs(&path, 11.0);
    let config = RetimeConfig::new(TargetLength::Scale(2.0), Method::Patch(Default::default()));
    let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
    assert_eq!(result.motion.num_frames(), 2 * motion.num_frames());
    assert_turns_within_the_evening_margin(&motion, &result.motion);
}

/// formats/A_test.bvh's first 10 s (40 fps) at 4.5x, content (a 10 s idle filling 45 s): its
/// last second loops seven times, and where each loop's pinned foot moves between the copied
/// stretches, a knee that stands nearly straight in the clip bent 0.3 rad about another axis
/// and back, turning 4.97 times its largest turn in the input (`mosum eval`). The pop guard
/// now fades pins whose turn stays above 3 times (`GUARD_TURN_MARGIN`, 6 before): 2.32 (2.03
/// with the first plan, which the speed check now keeps).
#[test]
fn a_long_idle_expansion_does_not_snap_a_straight_knee_at_its_loops() {
    let test = "a_long_idle_expansion_does_not_snap_a_straight_knee_at_its_loops";
    let Some(path) = mosum_testdata::bvh_file(test, "formats/A_test.bvh") else { return };
    let motion = first_secs(&path, 10.0);
    let result = content_at(&motion, 4.5);
    assert_turns_within(&motion, &result.motion, 3.0);
    // Nor does it keep a plan looping into its windows' edges for a hair of speed: where a clip
    // is nearly still, a replayed edge is a near-copy of its window (`mosum eval`: one
    // distinctive window 7 times, for 0.49 -> 0.50 of the source's speed).
    let check = result.speed_check.as_ref().expect("the check ran");
    let chosen = &check.candidates[check.chosen].name;
    assert!(!chosen.starts_with("a plan looping into"), "{check:?}");
}

/// Seconds 4-9 of dance/cmu_05_20_daz (120 fps) at 3x, patch method: the speed check had kept a
/// speed-balanced plan rendered in pose space (0.98 of the source's speed, 0.87 first) whose
/// cut joined two poses of a hand twisted about half a turn apart; the crossfade's slerp took
/// the short way on each frame, which changed side midway, and the hand turned 4.8 times its
/// largest turn in the source in one frame (a twist moves no joint's point, so the jump check
/// passed it). The crossfade now stays continuous (`mosum_motion::rotation::Crossfade`): no
/// candidate turns a joint above 3 times, and the check would pass over one that did.
#[test]
fn a_crossfade_across_a_hand_twisted_half_a_turn_does_not_snap_it() {
    let test = "a_crossfade_across_a_hand_twisted_half_a_turn_does_not_snap_it";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/cmu_05_20_daz.bvh") else { return };
    let fps = load(&path).fps();
    let motion = sub_clip(&path, (4.0 * fps).round() as usize..(9.0 * fps).round() as usize);
    let config = RetimeConfig::new(TargetLength::Scale(3.0), Method::Patch(Default::default()));
    let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
    let check = result.speed_check.as_ref().expect("the check ran");
    let chosen = &check.candidates[check.chosen];
    assert!(check.candidates.iter().all(|c| c.turn_ratio <= 3.0), "{check:?}");
    assert!((chosen.speed_ratio - 1.0).abs() < 0.1, "{chosen:?}");
    assert_turns_within(&motion, &result.motion, 3.0);
}
