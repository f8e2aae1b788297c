//! Tests of the demo motion's invariants: labels, timing, figures, smoothness, planted feet,
//! the jump, the spin, drift and determinism.

use std::sync::OnceLock;

use super::*;
use crate::kinematics::{Pose, pose};
use crate::rotation::angle_between;

/// The default demo and its world poses, built once for all tests.
fn default_demo() -> &'static (Demo, Vec<Pose>) {
    static DEMO: OnceLock<(Demo, Vec<Pose>)> = OnceLock::new();
    DEMO.get_or_init(|| {
        let demo = demo(&DemoConfig::default());
        let poses = (0..demo.motion.num_frames()).map(|f| pose(&demo.motion, f)).collect();
        (demo, poses)
    })
}

fn joint(demo: &Demo, name: &str) -> usize {
    demo.motion.skeleton().find(name).unwrap_or_else(|| panic!("no joint {name}"))
}

/// Indices of the LeftToe and RightToe joints.
fn toes(demo: &Demo) -> [usize; 2] {
    [joint(demo, "LeftToe"), joint(demo, "RightToe")]
}

fn segment(demo: &Demo, figure: Figure) -> &Segment {
    demo.labels.segments.iter().find(|s| s.figure == figure).unwrap()
}

/// Heading of the hips (radians about +Y, 0 facing +Z) at one frame.
fn heading(pose: &Pose) -> f64 {
    let forward = pose.rotations[0] * DVec3::Z;
    forward.x.atan2(forward.z)
}

fn wrap(angle: f64) -> f64 {
    (angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

#[test]
fn labels_cover_every_frame_contiguously() {
    let (demo, _) = default_demo();
    let labels = &demo.labels;
    assert_eq!(labels.num_frames, demo.motion.num_frames());
    assert_eq!(labels.contacts.len(), labels.num_frames);
    assert_eq!(labels.segments.first().map(|s| s.start_frame), Some(0));
    assert_eq!(labels.segments.last().map(|s| s.end_frame), Some(labels.num_frames));
    for pair in labels.segments.windows(2) {
        assert_eq!(pair[0].end_frame, pair[1].start_frame, "{pair:?}");
    }
    for s in &labels.segments {
        assert!(s.num_frames() > 0 && s.kind == s.figure.kind());
        assert_eq!(labels.segment_at(s.start_frame), Some(s));
        assert_eq!(labels.segment_at(s.end_frame - 1), Some(s));
    }
    assert_eq!(labels.segment_at(labels.num_frames), None);
    assert_eq!(labels.foot_joints, ["LeftFoot".to_string(), "RightFoot".to_string()]);
}

#[test]
fn lasts_30_to_40_seconds_at_30_fps() {
    let (demo, _) = default_demo();
    assert_eq!(demo.labels.fps, 30.0);
    assert!((demo.motion.fps() - 30.0).abs() < 1e-9);
    let seconds = demo.motion.duration_secs();
    assert!((30.0..=40.0).contains(&seconds), "{seconds} s");
}

#[test]
fn skeleton_is_a_170_cm_humanoid_of_about_20_joints() {
    let (demo, poses) = default_demo();
    let skeleton = demo.motion.skeleton();
    assert!((18..=24).contains(&skeleton.num_joints()), "{}", skeleton.num_joints());
    for side in ["Left", "Right"] {
        for part in ["Shoulder", "UpperArm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "Toe"] {
            joint(demo, &format!("{side}{part}"));
        }
        for end in ["Hand", "Toe"] {
            assert!(skeleton.joint(joint(demo, &format!("{side}{end}"))).end_site.is_some());
        }
    }
    let head = joint(demo, "Head");
    let top = poses[0].end_site(&demo.motion, head).unwrap();
    // Frame 0 is the neutral stance, knees slightly bent.
    assert!((160.0..180.0).contains(&top.y), "head top at {top}");
    let rest_top = skeleton.rest_positions()[head].y + 96.0 + 17.0;
    assert!((165.0..175.0).contains(&rest_top), "{rest_top}");
}

#[test]
fn unique_figures_occur_once_and_common_moves_three_times() {
    let (demo, _) = default_demo();
    let segments = &demo.labels.segments;
    for figure in [Figure::Spin, Figure::Jump, Figure::Kneel] {
        assert_eq!(segments.iter().filter(|s| s.figure == figure).count(), 1, "{figure:?}");
    }
    for figure in [Figure::StepTouch, Figure::Sway, Figure::ArmWave] {
        let repeats: Vec<_> = segments.iter().filter(|s| s.figure == figure).collect();
        assert!(repeats.len() >= 3, "{figure:?}");
        assert!(repeats.iter().all(|s| s.num_frames() as f64 / 30.0 >= 1.5), "{figure:?}");
    }
    assert_eq!(segments[0].kind, SegmentKind::Common);
    assert_eq!(segments[segments.len() - 1].kind, SegmentKind::Common);
    let names: std::collections::HashSet<_> = segments.iter().map(|s| &s.name).collect();
    assert_eq!(names.len(), segments.len(), "segment names are unique");
}

/// Root-relative joint positions in the hips' heading frame; shape (num_joints,).
fn local_shape(pose: &Pose) -> Vec<DVec3> {
    let turn = DQuat::from_rotation_y(-heading(pose));
    pose.positions.iter().map(|&p| turn * (p - pose.positions[0])).collect()
}

#[test]
fn unique_figures_differ_in_pose_from_everything_else() {
    let (demo, poses) = default_demo();
    let shapes: Vec<_> = poses.iter().map(local_shape).collect();
    let distance = |a: usize, b: usize| -> f64 {
        shapes[a]
            .iter()
            .zip(&shapes[b])
            .map(|(p, q)| (*p - *q).length_squared())
            .sum::<f64>()
            .sqrt()
    };
    // For each segment: the 80th percentile over its frames of the distance to the nearest
    // frame outside it. Common moves have close repeats; unique figures do not.
    let novelty = |s: &Segment| {
        let mut nearest: Vec<f64> = (s.start_frame..s.end_frame)
            .map(|f| {
                (0..poses.len())
                    .filter(|g| !(s.start_frame..s.end_frame).contains(g))
                    .map(|g| distance(f, g))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        nearest.sort_by(f64::total_cmp);
        nearest[nearest.len() * 4 / 5]
    };
    let segments = &demo.labels.segments;
    let common = segments.iter().filter(|s| s.kind == SegmentKind::Common).map(novelty);
    let most_novel_common = common.fold(0.0, f64::max);
    for s in segments.iter().filter(|s| s.kind == SegmentKind::Unique) {
        let score = novelty(s);
        // Measured: spin 64, jump 49, kneel 94 against at most 4.2 for a common move.
        assert!(
            score > 4.0 * most_novel_common,
            "{}: {score} vs common {most_novel_common}",
            s.name
        );
    }
}

#[test]
fn motion_is_smooth_with_no_pops() {
    let (demo, poses) = default_demo();
    let motion = &demo.motion;
    let jump = segment(demo, Figure::Jump);
    for frame in 1..poses.len() {
        let in_jump = (jump.start_frame..jump.end_frame).contains(&frame);
        // cm per frame: 9 is 2.7 m/s; the jump's arm swing and landing go up to 20.
        let max_step = if in_jump { 20.0 } else { 9.0 };
        let max_turn = if in_jump { 0.4 } else { 0.25 };
        for j in 0..motion.num_joints() {
            let step = (poses[frame].positions[j] - poses[frame - 1].positions[j]).length();
            assert!(step < max_step, "frame {frame} joint {j} moved {step} cm");
            let turn = angle_between(motion.rotation(frame, j), motion.rotation(frame - 1, j));
            assert!(turn < max_turn, "frame {frame} joint {j} turned {turn} rad");
        }
    }
}

/// Largest second difference of any joint position (cm/frame^2) over `frames`.
fn max_acceleration(poses: &[Pose], frames: std::ops::Range<usize>) -> f64 {
    let mut max: f64 = 0.0;
    for f in frames.start.max(1)..frames.end.min(poses.len() - 1) {
        for j in 0..poses[f].positions.len() {
            let p = &poses;
            let a = p[f + 1].positions[j] - 2.0 * p[f].positions[j] + p[f - 1].positions[j];
            max = max.max(a.length());
        }
    }
    max
}

#[test]
fn no_acceleration_spikes_at_segment_boundaries() {
    let (demo, poses) = default_demo();
    let segments = &demo.labels.segments;
    for pair in segments.windows(2) {
        let boundary = pair[1].start_frame;
        let near = max_acceleration(poses, boundary - 3..boundary + 4);
        // A velocity jump of a few cm/frame (a pop) would show as a spike here; measured peak
        // near boundaries is about 2.4 cm/frame^2 (hands finishing a cross-fade).
        assert!(near < 3.0, "{} -> {}: {near}", pair[0].name, pair[1].name);
        let inside = max_acceleration(poses, pair[0].start_frame..pair[1].end_frame);
        assert!(near <= inside, "the boundary is the roughest part of {}", pair[0].name);
    }
}

#[test]
fn planted_feet_stay_still_on_the_floor() {
    let (demo, poses) = default_demo();
    let kneel = segment(demo, Figure::Kneel);
    let fps = demo.labels.fps;
    for side in 0..2 {
        let prefix = ["Left", "Right"][side];
        let foot = joint(demo, &format!("{prefix}Foot"));
        let toe = joint(demo, &format!("{prefix}Toe"));
        let planted = demo.labels.contacts.iter().filter(|c| c[side]).count();
        assert!(planted > poses.len() / 2, "{prefix} foot planted only {planted} frames");
        for frame in 1..poses.len() {
            let (now, before) = (&poses[frame].positions, &poses[frame - 1].positions);
            let flat_speed = |j: usize| (now[j] - before[j]).with_y(0.0).length() * fps;
            if demo.labels.contacts[frame][side] {
                assert!((now[toe].y - 2.0).abs() < 1e-6, "{prefix} toe at {}", now[toe].y);
                if demo.labels.contacts[frame - 1][side] {
                    assert!(flat_speed(toe) < 0.5, "{prefix} toe slides at frame {frame}");
                    let heel_up = (kneel.start_frame..kneel.end_frame).contains(&frame);
                    if !heel_up {
                        assert!(flat_speed(foot) < 0.5, "{prefix} foot slides at frame {frame}");
                        assert!((now[foot].y - 8.0).abs() < 1e-6);
                    }
                }
            }
        }
    }
}

#[test]
fn nothing_goes_below_the_floor() {
    let (demo, poses) = default_demo();
    let toes = toes(demo);
    for (frame, pose) in poses.iter().enumerate() {
        for j in 0..pose.positions.len() {
            // Only the toes come below the flat ankle height (8 cm); the kneeling knee stays
            // above it.
            assert!(
                pose.positions[j].y > 8.0 - 1e-6 || toes.contains(&j),
                "frame {frame} joint {j}"
            );
            if let Some(end) = pose.end_site(&demo.motion, j) {
                assert!(end.y > -1e-6, "frame {frame}: End Site of {j} at {}", end.y);
            }
        }
        for toe in toes {
            assert!(pose.positions[toe].y > 2.0 - 1e-6);
        }
    }
}

#[test]
fn every_planned_ankle_position_is_reached() {
    let config = DemoConfig::default();
    let (_, poses) = default_demo();
    let beat = 60.0 / config.tempo_bpm;
    let placed = place(beat, config.variation, config.seed);
    let mut feet = [FootPlan::new(HOME[0], 0.0), FootPlan::new(HOME[1], 0.0)];
    placed.iter().for_each(|p| p.plan_feet(&mut feet));
    for (frame, pose) in poses.iter().enumerate() {
        for (side, plan) in feet.iter().enumerate() {
            let planned = plan.sample(frame as f64 / config.fps).ankle;
            let got = pose.positions[joints::LEG[side] + 2];
            assert!((got - planned).length() < 1e-6, "frame {frame}: {got} vs {planned}");
        }
    }
}

#[test]
fn the_jump_has_both_feet_off_the_floor() {
    let (demo, poses) = default_demo();
    let jump = segment(demo, Figure::Jump);
    let toes = toes(demo);
    let airborne: Vec<usize> = (jump.start_frame..jump.end_frame)
        .filter(|&f| toes.iter().all(|&t| poses[f].positions[t].y > 2.0 + 3.0))
        .collect();
    assert!(airborne.len() >= 6, "airborne frames: {airborne:?}");
    assert!(airborne.iter().all(|&f| demo.labels.contacts[f] == [false, false]));
    let peak = airborne.iter().map(|&f| poses[f].positions[toes[0]].y).fold(0.0, f64::max);
    assert!(peak > 15.0, "feet only {peak} cm up");
    // Elsewhere a foot is always planted.
    for (frame, contact) in demo.labels.contacts.iter().enumerate() {
        if !(jump.start_frame..jump.end_frame).contains(&frame) {
            assert!(contact[0] || contact[1], "both feet up at frame {frame}");
        }
    }
}

#[test]
fn the_spin_turns_the_hips_a_full_circle() {
    let (demo, poses) = default_demo();
    let spin = segment(demo, Figure::Spin);
    let mut turned = 0.0;
    for f in spin.start_frame + 1..spin.end_frame {
        turned += wrap(heading(&poses[f]) - heading(&poses[f - 1]));
    }
    assert!((turned - std::f64::consts::TAU).abs() < 0.05, "turned {turned} rad");
    // Same facing before and after, and no other turning worth the name.
    // Both ends are neutral once the neighbours' cross-fades are over (0.4 beats in).
    let (before, after) = (&poses[spin.start_frame + 6], &poses[spin.end_frame - 6]);
    assert!(wrap(heading(after) - heading(before)).abs() < 1e-9);
    for (frame, pose) in poses.iter().enumerate() {
        if !(spin.start_frame..spin.end_frame).contains(&frame) {
            assert!(wrap(heading(pose)).abs() < 0.2, "frame {frame} faces {}", heading(pose));
        }
    }
}

#[test]
fn the_root_stays_in_place_and_returns() {
    let (demo, _) = default_demo();
    let motion = &demo.motion;
    let first = motion.root_position(0);
    let last = motion.root_position(motion.num_frames() - 1);
    assert!((last - first).length() < 1.0, "{first} -> {last}");
    for frame in 0..motion.num_frames() {
        let away = (motion.root_position(frame) - first).with_y(0.0).length();
        assert!(away < 40.0, "frame {frame}: {away} cm from the start");
    }
}

#[test]
fn is_deterministic_and_repeats_vary_slightly() {
    let (demo_a, _) = default_demo();
    let again = demo(&DemoConfig::default());
    assert_eq!(demo_a, &again);
    let reseeded = demo(&DemoConfig { seed: 7, ..DemoConfig::default() });
    assert_eq!(reseeded.labels.segments, demo_a.labels.segments);
    assert_ne!(reseeded.motion, demo_a.motion);
    // Two step-touch repetitions: similar, not identical.
    let reps: Vec<_> =
        demo_a.labels.segments.iter().filter(|s| s.figure == Figure::StepTouch).collect();
    let m = &demo_a.motion;
    let (mut max_diff, mut span): (f64, f64) = (0.0, 0.0);
    for k in 10..reps[0].num_frames() - 10 {
        let a = m.root_position(reps[0].start_frame + k);
        let b = m.root_position(reps[1].start_frame + k);
        max_diff = max_diff.max((a - b).length());
        span = span.max((a - m.root_position(reps[0].start_frame)).length());
    }
    assert!(max_diff > 1e-3 && max_diff < 0.15 * span, "{max_diff} of {span}");
}

#[test]
fn other_rates_and_tempos_keep_the_invariants() {
    let config = DemoConfig { fps: 24.0, tempo_bpm: 140.0, ..DemoConfig::default() };
    config.validate().unwrap();
    let demo = demo(&config);
    assert_eq!(demo.labels.num_frames, demo.motion.num_frames());
    assert_eq!(demo.labels.segments.last().unwrap().end_frame, demo.motion.num_frames());
    let poses: Vec<_> = (0..demo.motion.num_frames()).map(|f| pose(&demo.motion, f)).collect();
    for frame in 1..poses.len() {
        for (side, toe) in toes(&demo).into_iter().enumerate() {
            if demo.labels.contacts[frame][side] && demo.labels.contacts[frame - 1][side] {
                let moved = poses[frame].positions[toe] - poses[frame - 1].positions[toe];
                assert!(moved.length() < 1e-6, "frame {frame}");
            }
        }
    }
}

#[test]
fn config_validates_and_round_trips() {
    let config = DemoConfig::default();
    assert_eq!(config.validate(), Ok(()));
    let bad = DemoConfig { fps: 0.0, ..DemoConfig::default() };
    assert!(matches!(bad.validate(), Err(DemoConfigError::OutOfRange { name: "fps", .. })));
    let nan = DemoConfig { variation: f64::NAN, ..DemoConfig::default() };
    assert!(nan.validate().is_err());
    // Out-of-range settings are clamped, never a panic or NaN.
    assert_eq!(nan.clamped().variation, DemoConfig::default().variation);
    assert_eq!(bad.clamped().fps, 10.0);
    let json = serde_json::to_string(&config).unwrap();
    assert_eq!(serde_json::from_str::<DemoConfig>(&json).unwrap(), config);
    assert_eq!(serde_json::from_str::<DemoConfig>("{\"seed\": 3}").unwrap().seed, 3);
    assert!(serde_json::from_str::<DemoConfig>("{\"speed\": 3}").is_err());
}

#[test]
fn labels_serialize_with_readable_names() {
    let (demo, _) = default_demo();
    let json = serde_json::to_value(&demo.labels).unwrap();
    let spin = json["segments"].as_array().unwrap().iter().find(|s| s["name"] == "spin").unwrap();
    assert_eq!(spin["kind"], "unique");
    assert_eq!(spin["figure"], "spin");
    assert_eq!(json["segments"][1]["figure"], "step-touch");
    assert_eq!(json["segments"][1]["kind"], "common");
    let back: DemoLabels = serde_json::from_value(json).unwrap();
    assert_eq!(&back, &demo.labels);
}
