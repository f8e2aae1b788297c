//! Metrics on the procedural demo (38 s at 30 fps; unique figures: spin 270..390, jump 570..660,
//! kneel 870..990): each test states the invariant a metric must show for a result built from
//! the source by hand.

use mosum_metrics::{Evaluation, MetricsConfig, MetricsError, evaluate};
use mosum_motion::demo::{DemoConfig, demo};
use mosum_motion::{DVec3, Motion};

fn source() -> Motion {
    demo(&DemoConfig::default()).motion
}

fn eval(source: &Motion, result: &Motion) -> Evaluation {
    evaluate(source, result, &MetricsConfig::default()).unwrap()
}

/// The motion with `offset(frame)` (file units) added to the root position.
fn shifted(motion: &Motion, offset: impl Fn(usize) -> DVec3) -> Motion {
    motion
        .from_fn(motion.num_frames(), |f, rotations, translations| {
            rotations.copy_from_slice(motion.frame_rotations(f));
            for (slot, t) in translations.iter_mut().enumerate() {
                *t = motion.translation(f, motion.translated_joints()[slot]);
            }
            translations[0] += offset(f);
        })
        .unwrap()
}

fn ratio(value: Option<f64>) -> f64 {
    value.expect("ratio defined")
}

#[test]
fn identity_scores_perfectly() {
    let s = source();
    let e = eval(&s, &s);
    assert_eq!(e.coverage, 1.0);
    assert_eq!(e.unique_coverage, Some(1.0));
    assert_eq!(e.distinctive.intact, Some(1.0));
    assert_eq!(e.distinctive.max_appearances, 1);
    assert_eq!(e.distinctive.source_mean_appearances, Some(1.0));
    assert!(e.distinctive.windows.len() > 100, "{} windows", e.distinctive.windows.len());
    assert!(e.local_diversity < 1e-6, "{}", e.local_diversity);
    assert!(e.global_diversity.cost < 1e-6 && e.global_diversity.pieces == 1);
    let p = &e.physical;
    for (name, r) in [
        ("speed", p.joint_speed.ratio),
        ("matched speed", p.matched_speed.ratio),
        ("sliding", p.foot_sliding.ratio),
        ("drift", p.drift.ratio),
        ("jerk", p.jerk.ratio),
        ("jump", p.largest_jump.ratio),
    ] {
        assert!((ratio(r) - 1.0).abs() < 1e-9, "{name}: {r:?}");
    }
    assert!(ratio(e.order) > 0.9999);
    assert_eq!(e.quick_replays.ratio, Some(1.0));
    assert!(e.same_frame_time && e.length_ratio == 1.0);
    assert!(e.table().lines().count() >= 16);
    let json = serde_json::to_value(&e).unwrap();
    assert_eq!(json["coverage"], 1.0);
}

/// Every other frame at the same frame time plays twice as fast: the speed doubles, the order
/// stays.
#[test]
fn double_speed_doubles_speed() {
    let s = source();
    let frames: Vec<usize> = (0..s.num_frames()).step_by(2).collect();
    let e = eval(&s, &s.select_frames(&frames));
    let speed = ratio(e.physical.joint_speed.ratio);
    let matched = ratio(e.physical.matched_speed.ratio);
    assert!((1.9..2.05).contains(&speed), "speed {speed}");
    assert!((1.9..2.05).contains(&matched), "matched speed {matched}");
    assert!(ratio(e.order) > 0.99);
    assert!(e.coverage < 0.5, "a 2x clip does not cover the source: {}", e.coverage);
}

#[test]
fn reversed_order_is_minus_one() {
    let s = source();
    let frames: Vec<usize> = (0..s.num_frames()).rev().collect();
    let e = eval(&s, &s.select_frames(&frames));
    assert!(ratio(e.order) < -0.99, "{:?}", e.order);
    assert!((ratio(e.physical.joint_speed.ratio) - 1.0).abs() < 1e-6);
}

/// A motion that is not the source (the rest pose held for 10 s) covers nothing.
#[test]
fn unrelated_motion_has_low_coverage() {
    let s = source();
    let rest = Motion::rest(s.skeleton_arc().clone(), s.frame_time_secs(), 300);
    let e = eval(&s, &rest);
    assert!(e.coverage < 0.05, "{}", e.coverage);
    assert!(e.unique_coverage.unwrap() < 0.05);
    assert!(e.local_diversity > 0.1, "{}", e.local_diversity);
}

/// Two summaries to 810 frames: dropping the unique figures loses unique coverage, dropping
/// as much common material keeps it.
#[test]
fn dropping_unique_figures_lowers_unique_coverage() {
    let s = source();
    let unique = [270..390, 570..660, 870..990];
    let common = [0..110, 400..510, 700..810];
    let without = |ranges: &[std::ops::Range<usize>]| {
        let frames: Vec<usize> =
            (0..s.num_frames()).filter(|f| !ranges.iter().any(|r| r.contains(f))).collect();
        s.select_frames(&frames)
    };
    let dropped = eval(&s, &without(&unique));
    let kept = eval(&s, &without(&common));
    let (d, k) = (dropped.unique_coverage.unwrap(), kept.unique_coverage.unwrap());
    assert!(k > 0.95 && d < 0.3, "kept {k}, dropped {d}");
    assert!(kept.distinctive.intact.unwrap() > 0.95);
    assert!(dropped.distinctive.intact.unwrap() < 0.1);
    // Both keep the order of the source.
    assert!(ratio(dropped.order) > 0.99 && ratio(kept.order) > 0.99);
    // Two cuts (the first common stretch opens the clip).
    assert_eq!(kept.global_diversity.pieces, 3);
}

/// An expansion that replays arm-wave-2 and step-touch-3 (660..870) once: every source window
/// appears, the distinctive windows of the unique figures exactly once. The seam (step-touch-3
/// into arm-wave-2) recreates the step-touch -> arm-wave transition at 5.4..6.5 s, which is
/// distinctive because the source has it once, so those windows rightly appear twice. Playing
/// the clip twice shows every distinctive window twice.
#[test]
fn expansions_count_appearances() {
    let s = source();
    let frames: Vec<usize> = (0..870).chain(660..s.num_frames()).collect();
    let e = eval(&s, &s.select_frames(&frames));
    assert_eq!(e.coverage, 1.0);
    assert_eq!(e.distinctive.intact, Some(1.0));
    let fps = s.fps();
    for w in &e.distinctive.windows {
        let start = (w.start_secs * fps).round() as usize;
        let end = (w.end_secs * fps).round() as usize;
        let in_unique = [270..390, 570..660, 870..990]
            .iter()
            .any(|figure| figure.start <= start && end <= figure.end);
        let transition = (150..200).contains(&start);
        match (in_unique, transition) {
            (true, _) => assert_eq!(w.appearances, 1, "{w:?}"),
            (false, true) => assert!((1..=2).contains(&w.appearances), "{w:?}"),
            (false, false) => assert_eq!(w.appearances, 1, "{w:?}"),
        }
    }
    let twice: Vec<usize> = (0..s.num_frames()).chain(0..s.num_frames()).collect();
    let e = eval(&s, &s.select_frames(&twice));
    assert_eq!(e.distinctive.mean_appearances, Some(2.0));
    assert_eq!(e.distinctive.source_mean_appearances, Some(1.0));
    assert!((e.length_ratio - 2.0).abs() < 1e-12);
}

/// The jump figure's second 600..630 played five times in a row: about 3 s of windows copy the
/// one a second before, above what the demo shows of that on its own (its common phrases
/// repeat); the clip played twice over adds none (each frame comes back 38 s later).
#[test]
fn a_short_loop_played_over_and_over_is_a_quick_replay() {
    let s = source();
    let n = s.num_frames();
    let looped: Vec<usize> = (0..600).chain((0..5).flat_map(|_| 600..630)).chain(630..n).collect();
    let e = eval(&s, &s.select_frames(&looped));
    let (own, result) = (e.quick_replays.source.unwrap(), e.quick_replays.result.unwrap());
    assert!(result > own + 0.05, "{result} vs the source's {own}");
    let twice: Vec<usize> = (0..n).chain(0..n).collect();
    let e = eval(&s, &s.select_frames(&twice));
    assert!((ratio(e.quick_replays.ratio) - 1.0).abs() < 0.05, "{:?}", e.quick_replays);
}

/// A distinctive window's nearest repeat is in the units of its best cost: a result made of the
/// source's first 20 s holds no window overlapping a distinctive window that starts after 22 s,
/// so none can match it closer than its nearest repeat inside the source, and the nearest repeat
/// of the last windows lies within the first 20 s at least once.
#[test]
fn a_nearest_repeat_is_in_the_units_of_the_best_cost() {
    let s = source();
    let prefix: Vec<usize> = (0..600).collect();
    let e = eval(&s, &s.select_frames(&prefix));
    let late: Vec<_> = e.distinctive.windows.iter().filter(|w| w.start_secs >= 22.0).collect();
    assert!(late.len() > 10, "{} late windows", late.len());
    for w in &late {
        assert!(w.best_cost >= w.nearest_repeat * (1.0 - 1e-4), "{w:?}");
    }
    let reached = late.iter().filter(|w| w.best_cost <= w.nearest_repeat * 1.01).count();
    assert!(reached > 0, "no late window has its nearest repeat in the first 20 s: {late:?}");
    assert!(late.iter().all(|w| w.nearest_repeat < 0.2), "RMS joint distances: {late:?}");
}

/// A root that wanders off (1 body height over the clip) raises the drift; the poses, and so
/// coverage, are unchanged.
#[test]
fn added_drift_raises_drift() {
    let s = source();
    let height = eval(&s, &s).body_height;
    let n = s.num_frames() as f64;
    let e = eval(&s, &shifted(&s, |f| DVec3::new(height * f as f64 / n, 0.0, 0.0)));
    let drift = ratio(e.physical.drift.ratio);
    assert!(drift > 3.0, "drift {drift}");
    assert_eq!(e.coverage, 1.0);
}

/// A root that shakes sideways (1% of the body height at 1 Hz) slides the planted feet.
#[test]
fn added_sliding_raises_sliding() {
    let s = source();
    let height = eval(&s, &s).body_height;
    let fps = s.fps();
    let shake = |f: usize| {
        let phase = std::f64::consts::TAU * f as f64 / fps;
        DVec3::new(0.01 * height * phase.sin(), 0.0, 0.0)
    };
    let e = eval(&s, &shifted(&s, shake));
    let sliding = ratio(e.physical.foot_sliding.ratio);
    assert!(sliding > 3.0, "sliding {sliding}: {:?}", e.physical.foot_sliding);
    assert!(ratio(e.physical.drift.ratio) < 1.2);
}

/// A result at another frame rate is compared at the source's: the same motion at 60 fps
/// matches it.
#[test]
fn other_frame_rates_are_resampled() {
    let s = source();
    let fast = mosum_motion::resample::resample_to_frame_time(&s, 1.0 / 60.0).unwrap();
    let e = eval(&s, &fast);
    assert!(!e.same_frame_time);
    assert!(e.coverage > 0.99, "{}", e.coverage);
    assert!((ratio(e.physical.joint_speed.ratio) - 1.0).abs() < 0.02);
    assert!(e.table().contains("DIFFERENT"));
}

#[test]
fn mismatched_or_short_motions_are_errors() {
    let s = source();
    let other = mosum_motion::Skeleton::new(vec![mosum_motion::Joint {
        name: "Hips".into(),
        parent: None,
        offset: DVec3::ZERO,
        end_site: None,
        has_translation: true,
    }])
    .unwrap();
    let stranger = Motion::rest(std::sync::Arc::new(other), s.frame_time_secs(), 100);
    let error = evaluate(&s, &stranger, &MetricsConfig::default()).unwrap_err();
    assert!(matches!(error, MetricsError::Topology(_)), "{error}");
    let short = s.select_frames(&(0..10).collect::<Vec<_>>());
    let error = evaluate(&s, &short, &MetricsConfig::default()).unwrap_err();
    assert!(matches!(error, MetricsError::TooShort { frames: 10, needed: 30, .. }), "{error}");
    let bad = MetricsConfig { window_secs: 0.0, ..MetricsConfig::default() };
    assert!(matches!(evaluate(&s, &s, &bad), Err(MetricsError::Config { .. })));
}

#[test]
fn a_fast_input_is_also_measured_at_its_own_rate() {
    let s = source();
    assert!(eval(&s, &s).physical.own_rate.is_none(), "30 fps is the comparison rate");
    let fine = mosum_motion::resample::resample_to_frame_time(&s, 1.0 / 120.0).unwrap();
    // A result that shakes between the 30 fps samples: every other 120 fps frame nudged.
    let shaken =
        shifted(&fine, |f| if f % 2 == 1 { DVec3::new(0.05, 0.0, 0.0) } else { DVec3::ZERO });
    let e = eval(&fine, &shaken);
    let own = e.physical.own_rate.as_ref().expect("measured at 120 fps");
    assert!((own.fps - 120.0).abs() < 1e-6);
    let (at_30, at_120) = (ratio(e.physical.joint_speed.ratio), ratio(own.joint_speed.ratio));
    assert!(at_120 > at_30 + 0.05, "the shake shows at 120 fps: {at_30} vs {at_120}");
    let same = eval(&fine, &fine).physical.own_rate.unwrap();
    assert!((ratio(same.joint_speed.ratio) - 1.0).abs() < 1e-9);
    assert!((ratio(same.largest_jump.ratio) - 1.0).abs() < 1e-9);
    assert!(e.table().contains("at 120 fps"));
}

/// The demo with a rest pose (every joint unrotated) as its first frame, as CMU conversions
/// start: the step out of it is the source's largest jump by far, so the largest jump after it
/// is what shows a pop the result adds, and the joint speed after it the result's own speed.
#[test]
fn the_steps_out_of_a_leading_rest_pose_are_measured_apart() {
    let plain = source();
    let mut rest = plain.clone();
    for joint in 0..plain.num_joints() {
        rest.set_rotation(0, joint, mosum_motion::DQuat::IDENTITY);
    }
    let same = eval(&rest, &rest).physical;
    let (jump, after) = (same.largest_jump.source.unwrap(), same.motion_jump.source.unwrap());
    assert!(after < 0.5 * jump, "the rest pose's step: {jump} against {after} after it");
    assert!((ratio(same.motion_jump.ratio) - 1.0).abs() < 1e-9);
    let speed = same.joint_speed.source.unwrap();
    assert!(same.motion_speed.source.unwrap() < speed);
    // The clip without the rest frame, against the clip with it: by the plain jump it adds no
    // pop and plays slower; after the rest pose, it is the same motion.
    let without: Vec<usize> = (1..plain.num_frames()).collect();
    let e = eval(&rest, &plain.select_frames(&without)).physical;
    assert!(ratio(e.largest_jump.ratio) < 0.5);
    assert!(ratio(e.joint_speed.ratio) < 1.0);
    assert!((ratio(e.motion_jump.ratio) - 1.0).abs() < 1e-9);
    assert!((ratio(e.motion_speed.ratio) - 1.0).abs() < 1e-9);
    // A pop in the middle shows in both.
    let mut popped = rest.clone();
    popped.set_rotation(600, 1, mosum_motion::DQuat::from_rotation_x(1.0) * rest.rotation(600, 1));
    let e = eval(&rest, &popped).physical;
    assert!(ratio(e.motion_jump.ratio) > 1.5, "{:?}", e.motion_jump);
}

/// A twist about a bone moves no joint, so the largest jump cannot see it; the fastest joint
/// turn does and names the joint.
#[test]
fn a_limb_twisted_in_one_frame_shows_in_the_fastest_turn_and_not_in_the_jump() {
    let s = source();
    let same = eval(&s, &s).physical.fastest_turn;
    assert!((ratio(same.ratio) - 1.0).abs() < 1e-9, "{same:?}");
    // A joint whose one child is a leaf, twisted by 0.6 rad at one frame about the bone to that
    // child: no joint position changes.
    let skeleton = s.skeleton();
    let children =
        |j: usize| (0..s.num_joints()).filter(move |&c| skeleton.joint(c).parent == Some(j));
    let (joint, child) = (1..s.num_joints())
        .find_map(|j| {
            let mut kids = children(j);
            let (first, second) = (kids.next()?, kids.next());
            (second.is_none() && children(first).next().is_none()).then_some((j, first))
        })
        .expect("a joint with one leaf child");
    let axis = skeleton.joint(child).offset.normalize();
    let mut twisted = s.clone();
    let twist = mosum_motion::DQuat::from_axis_angle(axis, 0.6);
    twisted.set_rotation(600, joint, s.rotation(600, joint) * twist);
    let e = eval(&s, &twisted);
    let turn = &e.physical.fastest_turn;
    let name = skeleton.joint(joint).name.as_str();
    assert_eq!(turn.joint.as_deref(), Some(name), "{turn:?}");
    assert!(ratio(turn.ratio) > 2.0, "{turn:?}");
    // The step into the twisted frame, at 30 fps.
    assert!((turn.at_secs.expect("where") - 600.0 / 30.0).abs() < 1e-9, "{turn:?}");
    assert!((ratio(e.physical.largest_jump.ratio) - 1.0).abs() < 1e-6, "no joint moved");
    let table = e.table();
    let line = table.lines().find(|l| l.contains("fastest joint turn")).expect("a turn row");
    assert!(line.contains(name), "{line}");
}
