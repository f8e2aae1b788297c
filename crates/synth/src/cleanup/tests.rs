//! Clean-up on the demo motion and distortions of it (foot sliding, slow drift, slowed travel),
//! on legged rigs without a humanoid chain, and on degenerate input.

use std::sync::Arc;

use mosum_features::{BodyConfig, BodyFrame, ContactConfig, Contacts, FootJoints, FootSelection};
use mosum_motion::demo::{DemoConfig, demo};
use mosum_motion::{DQuat, DVec3, Joint, Motion, Skeleton};

use super::*;

/// A source and what the clean-up needs about it.
struct Setup {
    motion: Motion,
    body: BodyFrame,
    feet: FootJoints,
    contacts: Contacts,
    stats: SourceStats,
}

impl Setup {
    fn new(motion: Motion) -> Setup {
        let body = BodyFrame::detect(&motion, &BodyConfig::default()).unwrap();
        let feet = FootJoints::detect(&motion, &FootSelection::Auto).unwrap();
        let contacts = Contacts::compute(&motion, &body, &feet, &ContactConfig::default()).unwrap();
        let stats = SourceStats::measure(&motion, &body, &feet, &contacts);
        Setup { motion, body, feet, contacts, stats }
    }

    /// The demo with its ground-truth contacts (the detected labels mark 98% of its frames as
    /// contacts, its steps being slow): a toe touches when its foot is planted, an ankle when
    /// its foot is planted and the heel is down (within 0.5 cm of its 8 cm flat height).
    fn demo() -> Setup {
        let demo = demo(&DemoConfig::default());
        let mut setup = Setup::new(demo.motion);
        let positions = JointPositions::compute(&setup.motion);
        let skeleton = setup.motion.skeleton();
        let mut labels = Vec::new();
        for (frame, planted) in demo.labels.contacts.iter().enumerate() {
            for foot in &setup.feet.joints {
                let name = &skeleton.joint(foot.joint).name;
                let side = usize::from(name.starts_with("Right"));
                let heel_down = setup.body.height(positions.at(frame, foot.joint)) < 8.5;
                labels.push(planted[side] && (name.ends_with("Toe") || heel_down));
            }
        }
        let num_frames = setup.motion.num_frames();
        setup.contacts =
            Contacts::from_labels(num_frames, setup.feet.joints.len(), labels).unwrap();
        setup.stats =
            SourceStats::measure(&setup.motion, &setup.body, &setup.feet, &setup.contacts);
        setup
    }

    /// The demo's first pose held for as many frames as the demo has: its feet stand in
    /// contact throughout, as the labels of the tests that mark every frame a contact say.
    fn still() -> Setup {
        let motion = demo(&DemoConfig::default()).motion;
        let frames = vec![0; motion.num_frames()];
        Setup::new(motion.select_frames(&frames))
    }

    fn clean(&self, result: &mut Motion, config: &CleanupConfig) -> CleanupReport {
        clean_up(result, &self.contacts, &self.body, &self.feet, &self.stats, config).unwrap()
    }

    /// Every foot joint's height is at least its source floor.
    fn assert_above_floor(&self, motion: &Motion) {
        let positions = JointPositions::compute(motion);
        for frame in 0..motion.num_frames() {
            for (foot, floor) in self.feet.joints.iter().zip(&self.stats.foot_floors) {
                let height = self.body.height(positions.at(frame, foot.joint));
                assert!(height >= floor - 1e-9 * self.body.body_height, "frame {frame}");
            }
        }
    }
}

/// The motion with `offset(frame)` added to the root position.
fn shift_root(motion: &Motion, offset: impl Fn(usize) -> DVec3) -> Motion {
    let mut out = motion.clone();
    for frame in 0..motion.num_frames() {
        out.set_root_position(frame, motion.root_position(frame) + offset(frame));
    }
    out
}

/// The smooth step from 0 before `range` to 1 after it, `x^2 (3 - 2x)` across it.
fn smooth_across(frame: usize, range: &std::ops::Range<usize>) -> f64 {
    let x = ((frame as f64 - range.start as f64) / range.len() as f64).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The setup's motion with its root turned about up by `angle` radians, smoothly across
/// `range` ([`smooth_across`]).
fn turned_root(setup: &Setup, range: &std::ops::Range<usize>, angle: f64) -> Motion {
    let up = setup.body.up.unit();
    let mut out = setup.motion.clone();
    for frame in 0..out.num_frames() {
        let turn = DQuat::from_axis_angle(up, angle * smooth_across(frame, range));
        out.set_rotation(frame, 0, turn * setup.motion.rotation(frame, 0));
    }
    out
}

/// The clean-up with its foot pins alone (no translation control, evening or guard).
fn pins_only() -> CleanupConfig {
    CleanupConfig {
        translation: TranslationMode::Off,
        even_pops: false,
        guard_pops: false,
        ..CleanupConfig::default()
    }
}

/// The (ankle, toe) joint indices of every pinnable leg of `setup` with a toe; at least two.
fn toed_feet(setup: &Setup) -> Vec<(usize, usize)> {
    let (legs, _) = feet::legs(setup.motion.skeleton(), &setup.feet);
    let toed: Vec<(usize, usize)> = legs
        .iter()
        .filter_map(|leg| {
            let toe = leg.toe?;
            Some((setup.feet.joints[leg.ankle].joint, setup.feet.joints[toe].joint))
        })
        .collect();
    assert!(toed.len() >= 2, "{} feet with toes", toed.len());
    toed
}

/// Cleans `result` up with every foot in contact throughout and every frame but those of
/// `gap` kept (copies of the source), pins only (no translation, evening or guard); returns
/// the config used.
fn pin_across_gap(
    setup: &Setup,
    result: &mut Motion,
    gap: &std::ops::Range<usize>,
) -> CleanupConfig {
    let n = setup.motion.num_frames();
    let feet = setup.feet.joints.len();
    let contacts = Contacts::from_labels(n, feet, vec![true; n * feet]).unwrap();
    let keep: Vec<bool> = (0..n).map(|f| !gap.contains(&f)).collect();
    let config = pins_only();
    let (body, feet_joints, stats) = (&setup.body, &setup.feet, &setup.stats);
    clean_up_keeping(result, &contacts, body, feet_joints, stats, &config, &keep).unwrap();
    config
}

/// A root wobble (planar, 0.03 body heights, 0.7 s period) and a 0.08 rad sway of the left
/// thigh: the feet slide during contacts.
fn with_sliding(setup: &Setup) -> Motion {
    let height = setup.body.body_height;
    let fps = setup.motion.fps();
    let mut out = shift_root(&setup.motion, |frame| {
        let phase = std::f64::consts::TAU * frame as f64 / (0.7 * fps);
        DVec3::new(phase.sin(), 0.0, phase.cos()) * 0.03 * height
    });
    let thigh = setup.motion.skeleton().find("LeftUpLeg").unwrap();
    for frame in 0..out.num_frames() {
        let angle = 0.08 * (frame as f64 * 0.21).sin();
        let rotation = DQuat::from_rotation_x(angle) * out.rotation(frame, thigh);
        out.set_rotation(frame, thigh, rotation);
    }
    out
}

#[test]
fn demo_is_an_in_place_motion_with_four_feet() {
    let setup = Setup::demo();
    assert_eq!(setup.stats.kind, MotionKind::InPlace);
    assert_eq!(setup.feet.joints.len(), 4);
    let (legs, skipped) = feet::legs(setup.motion.skeleton(), &setup.feet);
    assert_eq!((legs.len(), skipped), (2, 0));
    // An unchanged source is left (nearly) unchanged.
    let mut same = setup.motion.clone();
    let report = setup.clean(&mut same, &CleanupConfig::default());
    assert_eq!(report.frames_translated, 0);
    assert!(report.root_drift_after.unwrap() <= 1.0 + 1e-12);
}

/// Issue: sliding comes down to within 1.1x of the source's, jumps are not increased, no foot
/// ends below its floor.
#[test]
fn pinning_removes_added_foot_sliding() {
    let setup = Setup::demo();
    let source_sliding = setup.stats.foot_sliding.unwrap();
    let mut result = with_sliding(&setup);
    let report = setup.clean(&mut result, &CleanupConfig::default());
    let before = report.foot_sliding_before.unwrap();
    let after = report.foot_sliding_after.unwrap();
    assert!(before > 3.0 * source_sliding + 0.01, "{before} vs source {source_sliding}");
    assert!(after <= 1.1 * source_sliding + 1e-6, "{after} vs source {source_sliding}");
    assert!(report.contact_runs_pinned > 10, "{report:?}");
    assert!(
        report.largest_jump_after <= report.largest_jump_before.max(setup.stats.largest_jump),
        "{report:?}"
    );
    // The wobble adds speed to every joint; the clean-up brings it closer to the source's.
    let (speed_before, speed_after) =
        (report.mean_speed_ratio_before.unwrap(), report.mean_speed_ratio_after.unwrap());
    assert!((speed_after - 1.0).abs() <= (speed_before - 1.0).abs(), "{report:?}");
    setup.assert_above_floor(&result);
}

/// Issue: a pinned joint stands still (to 1e-6 body heights) inside each contact run, unless
/// out of reach.
#[test]
fn pinned_ankles_are_constant_within_runs() {
    let setup = Setup::demo();
    let mut result = with_sliding(&setup);
    let report = setup.clean(&mut result, &CleanupConfig::default());
    let positions = JointPositions::compute(&result);
    let height = setup.body.body_height;
    let (mut worst_ankle, mut worst_toe, mut moved, mut steps) = (0.0f64, 0.0f64, [0, 0], 0);
    for (foot, joint) in setup.feet.joints.iter().enumerate() {
        let is_toe = setup.motion.skeleton().joint(joint.joint).name.contains("Toe");
        for frame in 1..result.num_frames() {
            if setup.contacts.get(frame - 1, foot) && setup.contacts.get(frame, foot) {
                let step = (positions.at(frame, joint.joint)
                    - positions.at(frame - 1, joint.joint))
                .length()
                    / height;
                steps += 1;
                let worst = if is_toe { &mut worst_toe } else { &mut worst_ankle };
                let limit = if is_toe { 2e-3 } else { 1e-6 };
                moved[usize::from(is_toe)] += usize::from(step > limit);
                *worst = worst.max(step);
            }
        }
    }
    // A joint may move inside its run only where the target is out of reach (the demo's jump
    // takes off from contacts that the labels stretch), and, by a consistency error of the two
    // means, where the toe's run starts or ends inside the ankle's.
    for (moved, worst) in moved.into_iter().zip([worst_ankle, worst_toe]) {
        assert!(moved <= report.unreached + 2, "{moved} of {steps} steps moved (up to {worst})");
        assert!(worst < 0.01, "moved {worst} body heights in one frame");
    }
}

/// Issue: a slow drift of 3 body heights over the clip is taken out: drift within 1.2x of the
/// source's range.
#[test]
fn in_place_control_removes_a_slow_drift() {
    let setup = Setup::demo();
    let height = setup.body.body_height;
    let last = (setup.motion.num_frames() - 1) as f64;
    let mut result =
        shift_root(&setup.motion, |frame| DVec3::new(3.0 * height * frame as f64 / last, 0.0, 0.0));
    let report = setup.clean(&mut result, &CleanupConfig::default());
    assert_eq!(report.translation, TranslationMode::InPlace);
    let (before, after) = (report.root_drift_before.unwrap(), report.root_drift_after.unwrap());
    assert!(before > 3.0, "{before}");
    assert!(after <= 1.2, "{after}");
    let speed = report.mean_speed_ratio_after.unwrap();
    assert!((0.9..=1.1).contains(&speed), "{speed}");
    assert!(report.largest_jump_after <= report.largest_jump_before.max(setup.stats.largest_jump));
    let sliding = report.foot_sliding_after.unwrap();
    assert!(sliding <= 1.1 * setup.stats.foot_sliding.unwrap() + 1e-6, "{sliding}");
    setup.assert_above_floor(&result);
}

/// The demo walking forward at `speed` body heights per second.
fn walking(setup: &Setup, speed: f64) -> Motion {
    let step = speed * setup.body.body_height * setup.motion.frame_time_secs();
    shift_root(&setup.motion, |frame| DVec3::new(0.0, 0.0, step * frame as f64))
}

fn assert_travel_matches(travel: Travel, want: Travel) {
    let net = travel.net_speed / want.net_speed;
    let path = travel.path_speed / want.path_speed;
    assert!((0.95..=1.05).contains(&net), "net speed ratio {net}");
    assert!((0.95..=1.05).contains(&path), "path speed ratio {path}");
}

/// Issue: locomotion slowed or sped up in travel gets the source's travel per second back
/// within 5%.
#[test]
fn locomotion_control_restores_travel_per_second() {
    let demo = Setup::demo();
    let source = Setup::new(walking(&demo, 0.4));
    assert_eq!(source.stats.kind, MotionKind::Locomotion);
    let want = source.stats.travel;
    // Slowed to half the forward speed.
    let mut slowed = walking(&demo, 0.2);
    let report = source.clean(&mut slowed, &CleanupConfig::default());
    assert_eq!(report.translation, TranslationMode::Locomotion);
    assert!(report.travel_before.net_speed < 0.6 * want.net_speed);
    assert_travel_matches(report.travel_after, want);
    // Every other frame: twice the travel per second.
    let frames: Vec<usize> = (0..source.motion.num_frames()).step_by(2).collect();
    let mut fast = source.motion.select_frames(&frames);
    let labels: Vec<bool> =
        frames.iter().flat_map(|&f| source.contacts.frame(f).to_vec()).collect();
    let contacts = Contacts::from_labels(frames.len(), source.feet.joints.len(), labels).unwrap();
    let report = clean_up(
        &mut fast,
        &contacts,
        &source.body,
        &source.feet,
        &source.stats,
        &CleanupConfig::default(),
    )
    .unwrap();
    assert!(report.travel_before.net_speed > 1.8 * want.net_speed);
    assert_travel_matches(report.travel_after, want);
}

#[test]
fn translation_off_leaves_the_root_alone() {
    let setup = Setup::demo();
    let mut result = shift_root(&setup.motion, |frame| DVec3::X * frame as f64);
    let config = CleanupConfig { translation: TranslationMode::Off, ..CleanupConfig::default() };
    let report = setup.clean(&mut result, &config);
    assert_eq!((report.translation, report.frames_translated), (TranslationMode::Off, 0));
}

/// Issue: no foot below the source's floor after; the root lowered into the floor for a while
/// is fixed by bending the legs.
#[test]
fn feet_pushed_into_the_floor_come_back_up() {
    let setup = Setup::demo();
    let height = setup.body.body_height;
    let mut result = shift_root(&setup.motion, |frame| {
        let dip = if (200..260).contains(&frame) { 0.04 } else { 0.0 };
        DVec3::new(0.0, -dip * height, 0.0)
    });
    let config = CleanupConfig { pin_feet: false, ..CleanupConfig::default() };
    let report = setup.clean(&mut result, &config);
    setup.assert_above_floor(&result);
    assert_eq!(report.frames_lifted, 0, "the legs can bend: no lift needed");
}

fn joint(name: &str, parent: Option<usize>, offset: DVec3) -> Joint {
    Joint { name: name.into(), parent, offset, end_site: None, has_translation: parent.is_none() }
}

/// A body with `legs` three-joint legs around it, plus one foot straight under the root.
fn legged(legs: usize) -> Arc<Skeleton> {
    let mut joints = vec![joint("Body", None, DVec3::ZERO)];
    for leg in 0..legs {
        let angle = std::f64::consts::TAU * leg as f64 / legs as f64;
        let out = DVec3::new(angle.cos(), 0.0, angle.sin());
        let hip = joints.len();
        joints.push(joint(&format!("Hip{leg}"), Some(0), out * 10.0));
        joints.push(joint(&format!("Knee{leg}"), Some(hip), out * 20.0 + DVec3::Y * 5.0));
        joints.push(joint(&format!("Foot{leg}"), Some(hip + 1), out * 5.0 - DVec3::Y * 30.0));
    }
    joints.push(joint("PegFoot", Some(0), DVec3::new(0.0, -25.0, 0.0)));
    Arc::new(Skeleton::new(joints).unwrap())
}

/// Quadruped and crab rigs: every foot with a chain is pinned, the one hanging off the root is
/// skipped and counted; sliding goes down.
#[test]
fn pins_every_leg_of_quadruped_and_crab_rigs() {
    for legs in [4, 8] {
        let skeleton = legged(legs);
        let rest = Motion::rest(skeleton, 1.0 / 30.0, 90);
        let source = rest.from_fn(90, |_, rotations, translations| {
            rotations.fill(DQuat::IDENTITY);
            translations[0] = DVec3::new(0.0, 30.0, 0.0);
        });
        let source = source.unwrap();
        let body =
            BodyFrame { up: mosum_features::UpAxis::Y, body_height: 40.0, floor_height: 0.0 };
        let feet = FootJoints::detect(&source, &FootSelection::Auto).unwrap();
        assert_eq!(feet.joints.len(), legs + 1);
        let contacts = Contacts::from_labels(90, legs + 1, vec![true; 90 * (legs + 1)]).unwrap();
        let stats = SourceStats::measure(&source, &body, &feet, &contacts);
        let mut result =
            shift_root(&source, |f| DVec3::new((f as f64 * 0.3).sin() * 2.0, 0.0, 0.0));
        let config =
            CleanupConfig { translation: TranslationMode::Off, ..CleanupConfig::default() };
        let report = clean_up(&mut result, &contacts, &body, &feet, &stats, &config).unwrap();
        assert_eq!((report.feet_skipped, report.contact_runs_pinned), (1, legs), "{legs} legs");
        // The peg foot keeps sliding with the body; the others stand: 1 of legs + 1 slides.
        let before = report.foot_sliding_before.unwrap();
        let after = report.foot_sliding_after.unwrap();
        assert!(after < before / (legs as f64) * 1.01, "{legs} legs: {before} -> {after}");
    }
}

/// Issue: no NaN on 0 and 1 frames, no feet, zero-length bones.
#[test]
fn degenerate_inputs_give_finite_results() {
    let setup = Setup::demo();
    for frames in [Vec::new(), vec![0], vec![5, 5, 5]] {
        let mut result = setup.motion.select_frames(&frames);
        let labels = vec![true; frames.len() * setup.feet.joints.len()];
        let contacts =
            Contacts::from_labels(frames.len(), setup.feet.joints.len(), labels).unwrap();
        let report = clean_up(
            &mut result,
            &contacts,
            &setup.body,
            &setup.feet,
            &setup.stats,
            &CleanupConfig::default(),
        )
        .unwrap();
        assert!(result.rotations().iter().all(|q| q.is_finite()), "{frames:?}");
        assert!(result.translations().iter().all(|t| t.is_finite()), "{frames:?}");
        assert!(report.largest_jump_after.is_finite());
    }
    // No feet at all.
    let no_feet = FootJoints { joints: Vec::new(), method: mosum_features::FootMethod::NotFound };
    let contacts = Contacts::from_labels(setup.motion.num_frames(), 0, Vec::new()).unwrap();
    let stats = SourceStats::measure(&setup.motion, &setup.body, &no_feet, &contacts);
    let mut result = setup.motion.clone();
    let report =
        clean_up(&mut result, &contacts, &setup.body, &no_feet, &stats, &CleanupConfig::default())
            .unwrap();
    assert_eq!((report.contact_runs_pinned, report.foot_sliding_after), (0, None));
    // Zero-length bones: every joint at the root.
    let skeleton = Arc::new(
        Skeleton::new(vec![
            joint("Hips", None, DVec3::ZERO),
            joint("LeftUpLeg", Some(0), DVec3::ZERO),
            joint("LeftLeg", Some(1), DVec3::ZERO),
            joint("LeftFoot", Some(2), DVec3::ZERO),
        ])
        .unwrap(),
    );
    let motion = Motion::rest(skeleton, 1.0 / 30.0, 20);
    let motion = shift_root(&motion, |f| DVec3::new(f as f64, 0.0, 0.0));
    let zero = Setup::new(motion.clone());
    let mut result = shift_root(&motion, |f| DVec3::new(0.0, -(f as f64), 0.0));
    zero.clean(&mut result, &CleanupConfig::default());
    assert!(result.rotations().iter().all(|q| q.is_finite()));
    assert!(result.translations().iter().all(|t| t.is_finite()));
}

#[test]
fn rejects_mismatched_contacts() {
    let setup = Setup::demo();
    let mut result = setup.motion.select_frames(&[0, 1, 2]);
    let error = clean_up(
        &mut result,
        &setup.contacts,
        &setup.body,
        &setup.feet,
        &setup.stats,
        &CleanupConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(error, CleanupError::Shape { what: "contact frames", expected: 3, .. }));
}

#[test]
fn report_serializes() {
    let setup = Setup::demo();
    let mut result = with_sliding(&setup);
    let report = setup.clean(&mut result, &CleanupConfig::default());
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["translation"], "in_place");
    assert!(json["foot_sliding_ratio_after"].is_number());
}

/// Kept frames (copies a content plan chose): their contact runs are left alone while their
/// feet slide no faster than the source's on average, and slowed to that pace when they do;
/// without translation control nothing else moves.
#[test]
fn kept_frames_keep_their_feet_unless_they_slide_too_fast() {
    let setup = Setup::demo();
    let keep = vec![true; setup.motion.num_frames()];
    let config = CleanupConfig { translation: TranslationMode::Off, ..CleanupConfig::default() };
    let clean_keeping = |result: &mut Motion, stats: &SourceStats| {
        clean_up_keeping(result, &setup.contacts, &setup.body, &setup.feet, stats, &config, &keep)
            .unwrap()
    };
    // No sliding cap (the source's is unknown): a kept copy stays exactly as it is.
    let uncapped = SourceStats { foot_sliding: None, ..setup.stats.clone() };
    let mut same = setup.motion.clone();
    let report = clean_keeping(&mut same, &uncapped);
    assert_eq!(report.contact_runs_pinned, 0);
    assert_eq!(same.rotations(), setup.motion.rotations());
    assert_eq!(same.translations(), setup.motion.translations());
    // A kept copy that slides much more than the source (the demo's feet are planted, 1e-5 body
    // heights per second): slowed towards the source's pace, here by more than 50 times.
    let mut sliding = with_sliding(&setup);
    let report = clean_keeping(&mut sliding, &setup.stats);
    let (before, after) = (report.foot_sliding_before.unwrap(), report.foot_sliding_after.unwrap());
    assert!(report.contact_runs_pinned > 0);
    assert!(after < before / 50.0, "{before} -> {after}");
    // The same when the contact runs are only partly kept (every 7th frame synthesized): the
    // kept frames of a run are slowed too, not only the frames pinned between them.
    let partly: Vec<bool> = (0..setup.motion.num_frames()).map(|f| f % 7 != 3).collect();
    let mut sliding = with_sliding(&setup);
    let report = clean_up_keeping(
        &mut sliding,
        &setup.contacts,
        &setup.body,
        &setup.feet,
        &setup.stats,
        &config,
        &partly,
    )
    .unwrap();
    let (before, after) = (report.foot_sliding_before.unwrap(), report.foot_sliding_after.unwrap());
    assert!(after < before / 20.0, "partly kept: {before} -> {after}");
    // The wrong number of kept flags is an error, not a panic.
    let mut result = setup.motion.clone();
    let error = clean_up_keeping(
        &mut result,
        &setup.contacts,
        &setup.body,
        &setup.feet,
        &setup.stats,
        &config,
        &keep[1..],
    );
    assert!(matches!(error, Err(CleanupError::Shape { what: "kept frames", .. })));
}

#[test]
fn far_apart_kept_stretches_of_one_contact_run_are_capped_each_on_its_own() {
    // Every foot counts as in contact throughout (as on a boxing clip), the root drifts steadily,
    // and two stretches 10 s apart are kept copies: each stretch's foot path may be slowed
    // about its own place, never pulled toward the other stretch's.
    let setup = Setup::demo();
    let n = setup.motion.num_frames();
    let height = setup.body.body_height;
    let fps = setup.motion.fps();
    let mut drifting =
        shift_root(&setup.motion, |frame| DVec3::new(0.3 * height * frame as f64 / fps, 0.0, 0.0));
    let feet = setup.feet.joints.len();
    let contacts = Contacts::from_labels(n, feet, vec![true; n * feet]).unwrap();
    let stretch = (2.0 * fps) as usize;
    let far = (10.0 * fps) as usize;
    let keep: Vec<bool> =
        (0..n).map(|f| f < stretch || (far..far + stretch).contains(&f)).collect();
    let before = JointPositions::compute(&drifting);
    let config = CleanupConfig { translation: TranslationMode::Off, ..CleanupConfig::default() };
    clean_up_keeping(
        &mut drifting,
        &contacts,
        &setup.body,
        &setup.feet,
        &setup.stats,
        &config,
        &keep,
    )
    .unwrap();
    let after = JointPositions::compute(&drifting);
    // A stretch's own wander is about half its length of drift (0.3 body heights per second
    // for 2 s): 0.3 body heights; the other stretch lies 3 body heights away.
    for joint in setup.feet.joints.iter().map(|f| f.joint) {
        for frame in (0..n).filter(|&f| keep[f]) {
            let moved = (after.at(frame, joint) - before.at(frame, joint)).length() / height;
            assert!(moved <= 0.4, "frame {frame}: foot moved {moved} body heights");
        }
    }
}

/// Two kept stretches of one contact run (of a still pose) with a gap between them whose feet
/// stand apart (the copies on either side of a seam): the pinned foot stays where it stands at
/// the last kept frame, then moves to where it stands at the next about the gap's middle, over
/// the ease's frames; pinned to the nearer stretch, it jumped the whole way in one frame.
#[test]
fn a_foot_between_kept_stretches_moves_over_the_ease_not_in_one_frame() {
    let setup = Setup::still();
    let height = setup.body.body_height;
    let gap = 300..360;
    let (gap_start, gap_end) = (gap.start, gap.end);
    // The root slides 0.15 body heights across the gap (the feet with it), smoothly.
    let apart = 0.15 * height;
    let mut result =
        shift_root(&setup.motion, |frame| DVec3::new(apart * smooth_across(frame, &gap), 0.0, 0.0));
    let config = pin_across_gap(&setup, &mut result, &gap);
    let (feet_joints, stats) = (&setup.feet, &setup.stats);
    let after = JointPositions::compute(&result);
    let ease = config.ease_frames(setup.motion.frame_time_secs()) as f64;
    for joint in feet_joints.joints.iter().map(|f| f.joint) {
        // Where the clean-up leaves the foot at the kept frames (slowed where it slides).
        let (from, to) = (after.at(gap_start - 1, joint), after.at(gap_end, joint));
        let moved = (to - from).length();
        assert!(moved > 0.1 * height, "the feet stand apart: {moved}");
        // Still at the last kept frame's place over the gap's first part, at the next's over
        // its last part.
        let held = (after.at(gap_start + 5, joint) - from).length() / height;
        assert!(held < 1e-3, "joint {joint}: held {held} body heights off");
        let landed = (after.at(gap_end - 5, joint) - to).length() / height;
        assert!(landed < 1e-3, "joint {joint}: landed {landed} body heights off");
        // The move's steepest step is within the source's largest step (when the ease's frames
        // allow it), and no single frame makes most of it.
        let largest = (gap_start..=gap_end)
            .map(|f| (after.at(f, joint) - after.at(f - 1, joint)).length())
            .fold(0.0, f64::max);
        let allowed = (stats.largest_jump * height).max(1.5 * moved / (ease + 1.0));
        assert!(largest <= 1.05 * allowed, "joint {joint}: {largest} against {allowed}");
        assert!(largest < 0.75 * moved, "joint {joint}: {largest} of {moved} in one frame");
    }
}

/// The same with the body turned 0.6 rad about up across the gap: the feet at the two kept
/// stretches point apart, and the pinned foot turns from the one direction to the other no
/// faster than its ankle's largest turn in the source (taken as 0.02 rad per frame, below the
/// 1 rad/s floor, so the floor holds; *measured here*, cmu/002_05's first 7 s at 2x: a foot
/// pinned through a 9 s gap turned 0.65 rad in 4 frames at 60 fps, 2.5 times the source's
/// largest, because the move's frames counted only its steps).
#[test]
fn a_foot_between_kept_stretches_turns_no_faster_than_its_source() {
    let mut setup = Setup::still();
    setup.stats.largest_turns = vec![0.02; setup.motion.num_joints()];
    let gap = 300..420;
    let (gap_start, gap_end) = (gap.start, gap.end);
    let mut result = turned_root(&setup, &gap, 0.6);
    pin_across_gap(&setup, &mut result, &gap);
    let after = JointPositions::compute(&result);
    let floor = measure::turn_floor(result.frame_time_secs());
    for (ankle, toe) in toed_feet(&setup) {
        let direction = |f: usize| after.at(f, toe) - after.at(f, ankle);
        let apart = direction(gap_start - 1).angle_between(direction(gap_end));
        assert!(apart > 0.3, "the feet point apart: {apart} rad");
        let fastest = (gap_start..=gap_end)
            .map(|f| direction(f - 1).angle_between(direction(f)))
            .fold(0.0, f64::max);
        let allowed = setup.stats.largest_turns[ankle].max(floor);
        assert!(fastest <= 1.1 * allowed, "ankle {ankle}: {fastest} rad against {allowed}");
    }
}

/// A body that turns 1.5 rad about up over its planted feet within a second (a pivot): each
/// foot pivots about its planted toe as far as it must to stay within `MAX_FOOT_TWIST` of the
/// direction the body gives it, instead of holding its first direction and twisting the leg.
#[test]
fn a_body_turning_over_a_planted_foot_pivots_it_about_the_toe() {
    let setup = Setup::demo();
    let n = setup.motion.num_frames();
    let (start, end) = (300, 330);
    let mut result = turned_root(&setup, &(start..end), 1.5);
    let before = JointPositions::compute(&result);
    let feet = setup.feet.joints.len();
    // Both joints of every foot in contact from 0.5 s before the turn to 0.5 s after it.
    let planted = start - 15..end + 15;
    let labels = (0..n).flat_map(|f| vec![planted.contains(&f); feet]).collect();
    let contacts = Contacts::from_labels(n, feet, labels).unwrap();
    let (body, feet_joints, stats) = (&setup.body, &setup.feet, &setup.stats);
    clean_up(&mut result, &contacts, body, feet_joints, stats, &pins_only()).unwrap();
    let after = JointPositions::compute(&result);
    for (ankle, toe) in toed_feet(&setup) {
        let direction = |p: &JointPositions, f: usize| p.at(f, toe) - p.at(f, ankle);
        let mut widest: f64 = 0.0;
        for f in planted.clone() {
            widest = widest.max(direction(&after, f).angle_between(direction(&before, f)));
            let drift = (after.at(f, toe) - after.at(planted.start, toe)).length();
            assert!(drift < 1e-3 * setup.body.body_height, "frame {f}: toe moved {drift}");
        }
        assert!(widest <= feet::MAX_FOOT_TWIST + 0.02, "ankle {ankle}: {widest} rad off");
        assert!(widest >= feet::MAX_FOOT_TWIST - 0.05, "ankle {ankle}: pivots only as needed");
    }
}

/// A locomotion summary that cut the source's turn away and walks on out of its range is held
/// inside it (the soft clamp's 1.1x).
#[test]
fn a_locomotion_summary_stays_inside_the_source_range() {
    let demo = Setup::demo();
    let n = demo.motion.num_frames();
    let step = 0.4 * demo.body.body_height * demo.motion.frame_time_secs();
    // Out for the first 15%, back for the rest (straight enough to count as locomotion).
    let turn = n * 15 / 100;
    let path = |frame: usize| {
        let along = if frame < turn { frame as f64 } else { 2.0 * turn as f64 - frame as f64 };
        DVec3::new(0.0, 0.0, step * along)
    };
    let source = Setup::new(shift_root(&demo.motion, path));
    assert_eq!(source.stats.kind, MotionKind::Locomotion);
    // Half as long, walking out all the way: twice as far out as the source ever went.
    let frames: Vec<usize> = (0..n / 2).collect();
    let labels: Vec<bool> =
        frames.iter().flat_map(|&f| source.contacts.frame(f).to_vec()).collect();
    let contacts = Contacts::from_labels(frames.len(), source.feet.joints.len(), labels).unwrap();
    let out = demo.motion.select_frames(&frames);
    let mut summary = shift_root(&out, |frame| DVec3::new(0.0, 0.0, step * frame as f64));
    let config = CleanupConfig::default();
    let clean = |m: &mut Motion| {
        clean_up(m, &contacts, &source.body, &source.feet, &source.stats, &config).unwrap()
    };
    let report = clean(&mut summary);
    assert_eq!(report.translation, TranslationMode::Locomotion);
    let (before, after) = (report.root_drift_before.unwrap(), report.root_drift_after.unwrap());
    assert!(before > 1.3, "the summary should leave the range: {before}");
    assert!(after <= 1.1 + 1e-6, "drift {before} -> {after}");
}

/// Issue: a locomotion expansion keeps the source's travel per second and stays within 1.2x
/// of its root range (section 7's drift): it turns round instead of walking on, unless
/// `turn_back` is off.
#[test]
fn a_locomotion_expansion_turns_round_and_keeps_its_pace() {
    let demo = Setup::demo();
    let source = Setup::new(walking(&demo, 0.4));
    assert_eq!(source.stats.kind, MotionKind::Locomotion);
    let n = demo.motion.num_frames();
    // Twice as long: every pose twice, walking on at the source's pace.
    let frames: Vec<usize> = (0..2 * n).map(|f| f / 2).collect();
    let labels: Vec<bool> =
        frames.iter().flat_map(|&f| source.contacts.frame(f).to_vec()).collect();
    let contacts = Contacts::from_labels(frames.len(), source.feet.joints.len(), labels).unwrap();
    let step = 0.4 * demo.body.body_height * demo.motion.frame_time_secs();
    let long = shift_root(&demo.motion.select_frames(&frames), |frame| {
        DVec3::new(0.0, 0.0, step * frame as f64)
    });
    let clean_keeping = |config: &CleanupConfig, keep: &[bool]| {
        let mut result = long.clone();
        let (body, feet, stats) = (&source.body, &source.feet, &source.stats);
        let report =
            clean_up_keeping(&mut result, &contacts, body, feet, stats, config, keep).unwrap();
        (result, report)
    };
    let clean = |config: &CleanupConfig| clean_keeping(config, &[]);
    // Every frame marked as a kept copy (as a content plan marks its pieces): the turn goes
    // through them and their feet are pinned where they turn.
    let (_, kept) = clean_keeping(&CleanupConfig::default(), &vec![true; long.num_frames()]);
    assert!(kept.root_drift_after.unwrap() <= 1.2, "kept: drift {:?}", kept.root_drift_after);
    let sliding = kept.foot_sliding_ratio_after.unwrap();
    assert!(sliding <= 1.1, "kept: foot sliding {sliding}x the source's");
    let (result, report) = clean(&CleanupConfig::default());
    let (before, after) = (report.root_drift_before.unwrap(), report.root_drift_after.unwrap());
    assert!(before > 2.5, "the expansion should walk out of the range: {before}");
    assert!(after <= 1.2, "drift {before} -> {after}");
    let pace = report.travel_after.path_speed / source.stats.travel.path_speed;
    assert!((0.95..=1.05).contains(&pace), "path speed ratio {pace}");
    let sliding = report.foot_sliding_ratio_after.unwrap();
    assert!(sliding <= 1.1, "foot sliding {sliding}x the source's");
    let jump = report.largest_jump_after / source.stats.largest_jump;
    assert!(jump <= 1.0 + 1e-6, "largest jump {jump}x the source's");
    // The root turned round: its heading at the end differs from the start's by about half a
    // turn or more at some point.
    let heading = |f: usize| source.body.heading(result.rotation(f, 0)).unwrap();
    let turned = (0..result.num_frames())
        .map(|f| mosum_features::body::wrap_angle(heading(f) - heading(0)).abs())
        .fold(0.0, f64::max);
    assert!(turned > 2.5, "largest turn {turned} rad");
    let (_, free) = clean(&CleanupConfig { turn_back: false, ..CleanupConfig::default() });
    assert!(free.root_drift_after.unwrap() > 2.5);
}

/// A walk cycle of under 2 s that walks straight on (formats/walk-cycle.bvh is 1.75 s) covers
/// less than a body height: it is still locomotion, and the same poses without the travel, or
/// travelling slower than a slow walk, stay in place.
#[test]
fn a_short_straight_walk_is_locomotion() {
    let demo = Setup::demo();
    let frames: Vec<usize> = (0..(1.75 * demo.motion.fps()).round() as usize).collect();
    let short = Setup::new(demo.motion.select_frames(&frames));
    let walk = Setup::new(walking(&short, 0.45));
    let travel = walk.stats.travel;
    assert!(travel.net_speed * 1.75 < 1.0, "net {} body heights", travel.net_speed * 1.75);
    assert_eq!(walk.stats.kind, MotionKind::Locomotion);
    assert_eq!(short.stats.kind, MotionKind::InPlace);
    assert_eq!(Setup::new(walking(&short, 0.15)).stats.kind, MotionKind::InPlace);
}

/// An in-place clip that steps forward as it moves, by less than locomotion's net travel, and
/// an expansion that plays it twice on from where it ended: the in-place control holds the
/// root by squeezing the travel out of every frame, which slows the whole body; with
/// `turn_in_place` the result turns round at the edge of the range instead and keeps more of
/// its pace, its root in range and its feet on the floor.
#[test]
fn an_in_place_expansion_that_travels_turns_round_when_asked() {
    let demo = Setup::demo();
    let n = (3.0 * demo.motion.fps()).round() as usize;
    let piece = demo.motion.select_frames(&(0..n).collect::<Vec<_>>());
    let height = demo.body.body_height;
    let forward = |frame: usize| DVec3::new(0.0, 0.0, 0.45 * height * frame as f64 / n as f64);
    let source = Setup::new(shift_root(&piece, forward));
    assert_eq!(source.stats.kind, MotionKind::InPlace);
    let frames: Vec<usize> = (0..2 * n).map(|f| f % n).collect();
    let long = shift_root(&piece.select_frames(&frames), forward);
    let labels: Vec<bool> =
        frames.iter().flat_map(|&f| source.contacts.frame(f).to_vec()).collect();
    let contacts = Contacts::from_labels(frames.len(), source.feet.joints.len(), labels).unwrap();
    let clean = |config: &CleanupConfig| {
        let mut result = long.clone();
        let (body, feet, stats) = (&source.body, &source.feet, &source.stats);
        clean_up(&mut result, &contacts, body, feet, stats, config).unwrap()
    };
    let squeezed = clean(&CleanupConfig::default());
    assert_eq!((squeezed.translation, squeezed.frames_turned), (TranslationMode::InPlace, 0));
    let turned = clean(&CleanupConfig { turn_in_place: true, ..CleanupConfig::default() });
    assert!(turned.frames_turned > 0);
    let drift = turned.root_drift_after.unwrap();
    assert!(turned.root_drift_before.unwrap() > 2.0 && drift <= 1.2, "drift {drift}");
    let speed = |report: &CleanupReport| report.mean_speed_ratio_after.unwrap();
    assert!(speed(&turned) > speed(&squeezed) + 0.05, "{} {}", speed(&turned), speed(&squeezed));
    assert!((0.9..=1.1).contains(&speed(&turned)), "joint speed {}", speed(&turned));
    let sliding = turned.foot_sliding_ratio_after.unwrap();
    assert!(sliding <= 1.1, "foot sliding {sliding}x the source's");
    let jump = turned.largest_jump_after;
    assert!(jump <= turned.largest_jump_before.max(source.stats.largest_jump) + 1e-9);
}

/// A knee that turns about its thigh's x axis (bending forward: a positive turn swings the
/// shin back) has that hinge, signed so that it bends towards `axis x (ankle - hip)`; one that
/// turns about changing axes has none.
#[test]
fn a_knee_that_turns_about_one_axis_has_that_hinge() {
    let skeleton = Arc::new(
        Skeleton::new(vec![
            joint("Hips", None, DVec3::ZERO),
            joint("UpLeg", Some(0), DVec3::new(10.0, -5.0, 0.0)),
            joint("Leg", Some(1), DVec3::new(0.0, -40.0, 0.0)),
            joint("Foot", Some(2), DVec3::new(0.0, -40.0, 0.0)),
        ])
        .unwrap(),
    );
    let chain = mosum_motion::TwoBoneChain::new(&skeleton, 1, 2, 3).unwrap();
    let clip = |axis: &dyn Fn(usize) -> DVec3| {
        let frames = 60;
        let mut rotations = Vec::new();
        for f in 0..frames {
            let bend = 0.3 + 0.9 * (f as f64 * 0.2).sin().abs();
            let hip = DQuat::from_rotation_y(0.4 * (f as f64 * 0.1).sin())
                * DQuat::from_rotation_x(-0.5 * bend);
            rotations.extend([
                DQuat::IDENTITY,
                hip,
                DQuat::from_axis_angle(axis(f), bend),
                DQuat::IDENTITY,
            ]);
        }
        let translations = vec![DVec3::new(0.0, 90.0, 0.0); frames];
        Motion::new(skeleton.clone(), 1.0 / 30.0, rotations, translations).unwrap()
    };
    let hinge = feet::Hinge::of(&clip(&|_| DVec3::X), &chain).expect("a hinge");
    assert!(hinge.local.dot(DVec3::NEG_X) > 1.0 - 1e-9, "{}", hinge.local);
    let wobbly = |f: usize| if f % 2 == 0 { DVec3::X } else { DVec3::Z };
    assert!(feet::Hinge::of(&clip(&wobbly), &chain).is_none());
}

/// A body lifted off its planted feet until they are out of reach, held, and let down again
/// (0.1 body heights over 1 s each way): each knee eases towards straight and back instead of
/// locking straight while its pin is out of reach and snapping bent when it comes back within
/// it ([`feet::SOFT_REACH_ZONE`]).
#[test]
fn a_knee_pulled_out_of_reach_eases_instead_of_snapping_straight() {
    let setup = Setup::still();
    let n = setup.motion.num_frames();
    let fps = setup.motion.fps();
    let second = fps.round() as usize;
    let (up, down) = (100..100 + second, 100 + 2 * second..100 + 3 * second);
    let lift = 0.1 * setup.body.body_height;
    let axis = setup.body.up.unit();
    let mut result = shift_root(&setup.motion, |f| {
        axis * lift * (smooth_across(f, &up) - smooth_across(f, &down))
    });
    let feet = setup.feet.joints.len();
    let contacts = Contacts::from_labels(n, feet, vec![true; n * feet]).unwrap();
    let (body, feet_joints, stats) = (&setup.body, &setup.feet, &setup.stats);
    // One pin for the whole clip's stance (a long stance's moving mean would rise with the
    // body and stay within reach).
    let config = CleanupConfig { long_stance_secs: 0.0, ..pins_only() };
    clean_up(&mut result, &contacts, body, feet_joints, stats, &config).unwrap();
    let after = JointPositions::compute(&result);
    let (legs, _) = feet::legs(result.skeleton(), feet_joints);
    assert!(legs.len() >= 2, "{} legs", legs.len());
    for leg in &legs {
        let [hip, knee, ankle] = leg.chain.joints();
        let bend = |f: usize| {
            let thigh = after.at(f, knee) - after.at(f, hip);
            thigh.angle_between(after.at(f, ankle) - after.at(f, knee))
        };
        // Within reach the pins hold exactly; out of it the knee stays bent (it locked
        // straight, 0, before) and bends back at most 0.05 rad a frame (0.22 before).
        for f in 1..up.start {
            let off = (after.at(f, ankle) - after.at(0, ankle)).length();
            assert!(off < 1e-6 * setup.body.body_height, "frame {f}: ankle moved {off}");
        }
        let least = (up.start..down.end).map(bend).fold(f64::INFINITY, f64::min);
        let fastest = (1..n).map(|f| (bend(f) - bend(f - 1)).abs()).fold(0.0, f64::max);
        assert!(bend(0) > 0.5, "knee {knee} bent {} of its own", bend(0));
        assert!(least > 0.02, "knee {knee}: {least} rad at its straightest");
        assert!(fastest < 0.05, "knee {knee}: {fastest} rad in one frame");
    }
}

/// A stance of 4 s or more (all synthesized) whose one place lies out of the leg's reach follows
/// its foot's moving mean: under a body that creeps one body height across the floor over the
/// clip (38 s), each pinned ankle stays near where the body puts it and at one height, moving
/// at the creep's pace; a shorter stance stands at one place.
#[test]
fn a_long_stance_creeps_with_the_body_and_a_short_one_stands_still() {
    let setup = Setup::still();
    let n = setup.motion.num_frames();
    let second = setup.motion.fps().round() as usize;
    assert!(n > 20 * second, "{n} frames");
    let height = setup.body.body_height;
    let (across, _) = setup.body.up.plane_axes();
    let drift = |f: usize| across * (height * f as f64 / (n - 1) as f64);
    let drifted = shift_root(&setup.motion, drift);
    let before = JointPositions::compute(&drifted);
    let (legs, _) = feet::legs(drifted.skeleton(), &setup.feet);
    assert!(legs.len() >= 2, "{} legs", legs.len());
    let feet = setup.feet.joints.len();
    let short = 100..100 + 3 * second;
    for (labels, long) in [(vec![true; n * feet], true), (vec![false; n * feet], false)] {
        let mut labels = labels;
        if !long {
            for frame in short.clone() {
                labels[frame * feet..(frame + 1) * feet].fill(true);
            }
        }
        let contacts = Contacts::from_labels(n, feet, labels).unwrap();
        let mut result = drifted.clone();
        let (body, feet_joints, stats) = (&setup.body, &setup.feet, &setup.stats);
        let report =
            clean_up(&mut result, &contacts, body, feet_joints, stats, &pins_only()).unwrap();
        assert_eq!(report.unreached, 0, "{report:?}");
        if long {
            // Held at one place, the stance is out of the legs' reach.
            let mut held = drifted.clone();
            let config = CleanupConfig { long_stance_secs: 0.0, ..pins_only() };
            let report = clean_up(&mut held, &contacts, body, feet_joints, stats, &config);
            assert!(report.unwrap().unreached > n / 2);
        }
        let after = JointPositions::compute(&result);
        for leg in &legs {
            let ankle = leg.chain.joints()[2];
            let frames = if long { 0..n } else { short.clone() };
            let at = |f: usize| after.at(f, ankle);
            let (mut off, mut rise, mut step) = (0.0f64, 0.0f64, 0.0f64);
            for f in frames.clone() {
                let planar = |p: DVec3| p - setup.body.up.unit() * setup.body.height(p);
                off = off.max((planar(at(f)) - planar(before.at(f, ankle))).length() / height);
                rise = rise
                    .max((setup.body.height(at(f)) - setup.body.height(at(frames.start))).abs());
                if f > frames.start {
                    step = step.max((at(f) - at(f - 1)).length() / height);
                }
            }
            assert!(rise < 1e-6 * height, "ankle {ankle}: height moved {rise}");
            if long {
                // The moving mean lags the creep by half its window's clipped half at the
                // clip's ends (1 s of 38: 0.026 body heights), and steps at its pace (half of
                // it there); the whole stance's mean lay 0.5 body heights off at the ends.
                let pace = 1.0 / (n - 1) as f64;
                assert!(off < 0.03, "ankle {ankle}: {off} body heights off the body's");
                assert!(step > 0.9 * pace && step < 1.1 * pace, "ankle {ankle}: step {step}");
            } else {
                assert!(step < 1e-9, "ankle {ankle}: moved {step} body heights in a frame");
            }
        }
    }
}
