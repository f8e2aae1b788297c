//! Round trips and invariants on synthetic motions built with the mosum-motion API.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::Arc;

use mosum_features::{
    ChannelGroup, EncodeConfig, FeatureError, FeatureMatrix, FootMethod, FootSelection, Side,
    UpAxis, decode, decode_contacts, encode,
};
use mosum_motion::rotation::angle_between;
use mosum_motion::{DQuat, DVec3, Joint, Motion, Skeleton};

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], end: Option<[f64; 3]>) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset: DVec3::from_array(offset),
        end_site: end.map(DVec3::from_array),
        has_translation: false,
    }
}

/// A 12-joint biped about 1.8 tall (Y up); `names` false gives unnamed joints j0, j1, ...;
/// `frame` maps every rest offset (e.g. to make it Z-up).
fn biped(names: bool, frame: DQuat) -> Arc<Skeleton> {
    type Spec = (&'static str, Option<usize>, [f64; 3], Option<[f64; 3]>);
    let specs: [Spec; 12] = [
        ("Hips", None, [0.0, 0.0, 0.0], None),
        ("LeftUpLeg", Some(0), [0.1, -0.05, 0.0], None),
        ("LeftLeg", Some(1), [0.0, -0.42, 0.0], None),
        ("LeftFoot", Some(2), [0.0, -0.42, 0.0], None),
        ("LeftToeBase", Some(3), [0.0, -0.06, 0.12], Some([0.0, 0.0, 0.05])),
        ("RightUpLeg", Some(0), [-0.1, -0.05, 0.0], None),
        ("RightLeg", Some(5), [0.0, -0.42, 0.0], None),
        ("RightFoot", Some(6), [0.0, -0.42, 0.0], None),
        ("RightToeBase", Some(7), [0.0, -0.06, 0.12], Some([0.0, 0.0, 0.05])),
        ("Spine", Some(0), [0.0, 0.2, 0.0], None),
        ("Neck", Some(9), [0.0, 0.4, 0.0], None),
        ("Head", Some(10), [0.0, 0.1, 0.0], Some([0.0, 0.2, 0.0])),
    ];
    let joints = specs
        .iter()
        .enumerate()
        .map(|(i, (name, parent, offset, end))| {
            let name = if names { name.to_string() } else { format!("j{i}") };
            let mut j = joint(&name, *parent, *offset, *end);
            j.offset = frame * j.offset;
            j.end_site = j.end_site.map(|e| frame * e);
            // The spine carries its own translation, to exercise the translation group.
            j.has_translation = i == 9;
            j
        })
        .collect();
    Arc::new(Skeleton::new(joints).unwrap())
}

/// A walk along a curve: the root turns `turn_rate` rad/s, bobs, sways; the legs swing.
/// `frame` maps the world (Y-up) to the skeleton's world.
fn walk(
    skeleton: Arc<Skeleton>,
    num_frames: usize,
    fps: f64,
    turn_rate: f64,
    frame: DQuat,
) -> Motion {
    let dt = 1.0 / fps;
    let rest = Motion::rest(skeleton, dt, 1);
    let speed = 1.3;
    rest.from_fn(num_frames, |f, rotations, translations| {
        let t = f as f64 * dt;
        let heading = 0.4 + turn_rate * t;
        let phase = TAU * 0.9 * t;
        // Position: integrate a curve analytically (circle of radius speed / turn_rate).
        let (x, z) = if turn_rate.abs() < 1e-9 {
            (speed * t * heading.sin(), speed * t * heading.cos())
        } else {
            let r = speed / turn_rate;
            (r * (1.0 - (turn_rate * t).cos()), r * (turn_rate * t).sin())
        };
        let root = DVec3::new(x + 0.3, 0.94 + 0.02 * (2.0 * phase).sin(), z - 0.7);
        translations[0] = frame * root;
        let sway = DQuat::from_rotation_z(0.05 * phase.sin())
            * DQuat::from_rotation_x(0.1 * (2.0 * phase).cos());
        rotations[0] = frame * DQuat::from_rotation_y(heading) * sway * frame.inverse();
        let swing = 0.5 * phase.sin();
        rotations[1] = frame * DQuat::from_rotation_x(swing) * frame.inverse();
        rotations[2] = frame * DQuat::from_rotation_x(0.3 * (1.0 + phase.cos())) * frame.inverse();
        rotations[5] = frame * DQuat::from_rotation_x(-swing) * frame.inverse();
        rotations[6] = frame * DQuat::from_rotation_x(0.3 * (1.0 - phase.cos())) * frame.inverse();
        rotations[9] = frame * DQuat::from_rotation_y(0.2 * phase.sin()) * frame.inverse();
        rotations[11] = frame
            * DQuat::from_euler(glam::EulerRot::XYZ, 0.1 * t.sin(), 0.5 * t.cos(), 0.05)
            * frame.inverse();
        translations[1] = frame * DVec3::new(0.01 * phase.cos(), 0.2, 0.0);
    })
    .unwrap()
}

/// Largest rotation angle (rad) and root distance over all frames.
fn errors(a: &Motion, b: &Motion) -> (f64, f64) {
    assert_eq!(a.num_frames(), b.num_frames());
    let mut rotation = 0.0f64;
    let mut position = 0.0f64;
    for frame in 0..a.num_frames() {
        for joint in 0..a.num_joints() {
            rotation =
                rotation.max(angle_between(a.rotation(frame, joint), b.rotation(frame, joint)));
            let slots = a.translated_joints();
            if slots.contains(&joint) {
                position = position
                    .max((a.translation(frame, joint) - b.translation(frame, joint)).length());
            }
        }
    }
    (rotation, position)
}

fn assert_round_trip(motion: &Motion) -> FeatureMatrix {
    let features = encode(motion, &EncodeConfig::default()).unwrap();
    let back = decode(&features).unwrap();
    let (rotation, position) = errors(motion, &back);
    let height = features.meta().body.body_height;
    assert!(rotation < 1e-5, "rotation error {rotation}");
    assert!(position < 1e-4 * height, "position error {position} (body height {height})");
    features
}

#[test]
fn long_turning_walk_round_trips_without_drift() {
    // 6000 frames at 120 fps (50 s, eight full turns): closed-loop rounding keeps the path exact.
    let motion = walk(biped(true, DQuat::IDENTITY), 6000, 120.0, 1.0, DQuat::IDENTITY);
    let features = assert_round_trip(&motion);
    let meta = features.meta();
    assert_eq!(meta.body.up, UpAxis::Y);
    assert!((meta.body.body_height - 1.8).abs() < 0.1, "{}", meta.body.body_height);
    assert_eq!(meta.feet.method, FootMethod::Names);
    let names: Vec<&str> =
        meta.feet.joints.iter().map(|f| meta.skeleton.joint(f.joint).name.as_str()).collect();
    assert_eq!(names, ["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"]);
    assert_eq!(meta.feet.joints[0].side, Some(Side::Left));
    let layout = features.layout();
    assert_eq!(layout.num_channels(), 4 + 6 * 12 + 3 + 4);
    // Yaw rate averages 1 rad/s = 1/120 rad per frame (the sway adds a small periodic twist).
    let n = features.num_frames() - 1;
    let yaw = (0..n).map(|f| features.raw_value(f, layout.yaw_rate())).sum::<f64>() / n as f64;
    assert!((yaw - 1.0 / 120.0).abs() < 1e-6, "{yaw}");
}

#[test]
fn z_up_clip_is_detected_and_round_trips() {
    let to_z_up = DQuat::from_rotation_x(FRAC_PI_2);
    let motion = walk(biped(true, to_z_up), 900, 30.0, -0.5, to_z_up);
    let features = assert_round_trip(&motion);
    assert_eq!(features.meta().body.up, UpAxis::Z);
}

#[test]
fn features_do_not_depend_on_where_the_clip_starts_or_faces() {
    let motion = walk(biped(true, DQuat::IDENTITY), 300, 60.0, 0.3, DQuat::IDENTITY);
    let turn = DQuat::from_rotation_y(2.0);
    let moved = motion
        .from_fn(motion.num_frames(), |f, rotations, translations| {
            rotations.copy_from_slice(motion.frame_rotations(f));
            rotations[0] = turn * rotations[0];
            translations[0] = turn * motion.root_position(f) + DVec3::new(5.0, 0.0, -3.0);
            translations[1] = motion.translation(f, 9);
        })
        .unwrap();
    let a = encode(&motion, &EncodeConfig::default()).unwrap();
    let b = encode(&moved, &EncodeConfig::default()).unwrap();
    for frame in 0..a.num_frames() {
        for channel in 0..a.num_channels() {
            let (x, y) = (a.raw_value(frame, channel), b.raw_value(frame, channel));
            assert!((x - y).abs() < 1e-5, "frame {frame} channel {channel}: {x} vs {y}");
        }
    }
}

#[test]
fn tiny_clips_round_trip() {
    let skeleton = biped(true, DQuat::IDENTITY);
    for num_frames in [0, 1, 2, 3] {
        let motion = walk(skeleton.clone(), num_frames, 30.0, 0.7, DQuat::IDENTITY);
        let features = assert_round_trip(&motion);
        assert_eq!(features.num_frames(), num_frames);
        assert_eq!(decode_contacts(&features).num_frames(), num_frames);
    }
}

#[test]
fn zero_length_bones_and_no_feet_do_not_panic() {
    let joints = vec![
        joint("a", None, [0.0; 3], None),
        joint("b", Some(0), [0.0; 3], None),
        joint("c", Some(1), [0.0; 3], Some([0.0; 3])),
    ];
    let skeleton = Arc::new(Skeleton::new(joints).unwrap());
    let motion = Motion::rest(skeleton, 0.1, 5);
    let features = assert_round_trip(&motion);
    assert_eq!(features.meta().feet.method, FootMethod::NotFound);
    assert!(features.layout().group_range(ChannelGroup::Contacts).is_empty());
    assert_eq!(features.meta().body.body_height, 1.0);
}

#[test]
fn feet_by_geometry_when_names_do_not_tell() {
    let motion = walk(biped(false, DQuat::IDENTITY), 120, 30.0, 0.0, DQuat::IDENTITY);
    let features = assert_round_trip(&motion);
    let feet = &features.meta().feet;
    assert_eq!(feet.method, FootMethod::Geometry);
    // The toes (leaves) and the ankles above them, one pair per leg.
    assert_eq!(feet.indices(), [3, 4, 7, 8]);
    let none = EncodeConfig { feet: FootSelection::NoFeet, ..EncodeConfig::default() };
    assert_eq!(encode(&motion, &none).unwrap().layout().foot_joints().len(), 0);
    let named =
        EncodeConfig { feet: FootSelection::Joints(vec!["j4".into()]), ..EncodeConfig::default() };
    assert_eq!(encode(&motion, &named).unwrap().meta().feet.method, FootMethod::Configured);
    let unknown = EncodeConfig {
        feet: FootSelection::Joints(vec!["nope".into()]),
        ..EncodeConfig::default()
    };
    assert!(matches!(encode(&motion, &unknown), Err(FeatureError::UnknownFootJoint(_))));
}

#[test]
fn root_flipping_through_a_half_turn_round_trips() {
    // The root tumbles about a horizontal axis, passing the undefined-heading pose.
    let skeleton = biped(true, DQuat::IDENTITY);
    let motion = Motion::rest(skeleton, 1.0 / 30.0, 1)
        .from_fn(61, |f, rotations, translations| {
            rotations[0] = DQuat::from_rotation_x(PI * f as f64 / 30.0)
                * DQuat::from_rotation_y(0.1 * f as f64);
            translations[0] = DVec3::new(0.01 * f as f64, 1.0, 0.0);
        })
        .unwrap();
    assert_round_trip(&motion);
}

#[test]
fn synthesized_values_off_the_manifold_decode() {
    let motion = walk(biped(true, DQuat::IDENTITY), 100, 30.0, 0.2, DQuat::IDENTITY);
    let features = encode(&motion, &EncodeConfig::default()).unwrap();
    // Reverse the rows and perturb every value: still decodes to a valid motion.
    let channels = features.num_channels();
    let mut data = Vec::new();
    for frame in (0..features.num_frames()).rev().chain(0..50) {
        data.extend(
            features
                .row(frame)
                .iter()
                .enumerate()
                .map(|(c, v)| v + 0.3 * ((c * 7 + frame) % 5) as f32 - 0.6),
        );
    }
    let synthesized = features.with_data(data.len() / channels, data).unwrap();
    let decoded = decode(&synthesized).unwrap();
    assert_eq!(decoded.num_frames(), 150);
    let mut broken = synthesized.clone();
    broken.data_mut()[7] = f32::NAN;
    assert!(matches!(decode(&broken), Err(FeatureError::NonFinite { frame: 0, channel: 7 })));
    assert!(matches!(features.with_data(2, vec![0.0; 3]), Err(FeatureError::Shape { .. })));
}

#[test]
fn decoded_contacts_match_the_labels() {
    let motion = walk(biped(true, DQuat::IDENTITY), 240, 60.0, 0.0, DQuat::IDENTITY);
    let features = encode(&motion, &EncodeConfig::default()).unwrap();
    let contacts = decode_contacts(&features);
    let layout = features.layout();
    for frame in 0..features.num_frames() {
        for foot in 0..contacts.num_feet() {
            let raw = features.raw_value(frame, layout.contact(foot));
            assert!(raw.abs() < 1e-5 || (raw - 1.0).abs() < 1e-5, "{raw}");
            assert_eq!(contacts.get(frame, foot), raw > 0.5);
        }
    }
}

#[test]
fn config_serde_round_trips_and_rejects_unknown_fields() {
    let config = EncodeConfig::default();
    let json = serde_json::to_string(&config).unwrap();
    let back: EncodeConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, config);
    let partial: EncodeConfig =
        serde_json::from_str(r#"{"contacts": {"height_threshold": 0.1}}"#).unwrap();
    assert_eq!(partial.contacts.height_threshold, 0.1);
    assert!(serde_json::from_str::<EncodeConfig>(r#"{"contact": {}}"#).is_err());
    let mut bad = EncodeConfig::default();
    bad.normalization.rotations.weight = 0.0;
    assert!(matches!(
        encode(&Motion::rest(biped(true, DQuat::IDENTITY), 0.1, 2), &bad),
        Err(FeatureError::Config { .. })
    ));
}

#[test]
fn public_detectors_agree_with_encode() {
    use mosum_features::{BodyConfig, BodyFrame, ContactConfig, Contacts, FootJoints};
    let motion = walk(biped(true, DQuat::IDENTITY), 200, 50.0, 0.4, DQuat::IDENTITY);
    let features = encode(&motion, &EncodeConfig::default()).unwrap();
    let body = BodyFrame::detect(&motion, &BodyConfig::default()).unwrap();
    assert_eq!(body, features.meta().body);
    let feet = FootJoints::detect(&motion, &FootSelection::Auto).unwrap();
    assert_eq!(feet, features.meta().feet);
    assert_eq!(feet.on_side(Side::Right).count(), 2);
    let contacts = Contacts::compute(&motion, &body, &feet, &ContactConfig::default()).unwrap();
    assert_eq!(contacts, decode_contacts(&features));
}

/// A nameless crab: a flat body with `legs` legs spread around it, each reaching 3.5 out and
/// 1.1 down, so that the body is six times wider than it is tall.
fn crab(legs: usize) -> Arc<Skeleton> {
    let mut joints = vec![joint("b0", None, [0.0, 0.0, 0.0], None)];
    for leg in 0..legs {
        let angle = TAU * (leg as f64 + 0.5) / legs as f64;
        let (x, z) = (angle.cos(), angle.sin());
        let upper = joints.len();
        joints.push(joint(&format!("s{leg}a"), Some(0), [0.8 * x, 0.0, 0.8 * z], None));
        joints.push(joint(&format!("s{leg}b"), Some(upper), [1.4 * x, 0.6, 1.4 * z], None));
        let end = Some([0.0, -0.1, 0.0]);
        joints.push(joint(&format!("s{leg}c"), Some(upper + 1), [1.3 * x, -1.6, 1.3 * z], end));
    }
    Arc::new(Skeleton::new(joints).unwrap())
}

#[test]
fn a_nameless_crab_stands_on_its_legs() {
    for legs in [6, 8] {
        let rest = Motion::rest(crab(legs), 1.0 / 30.0, 60);
        let motion = rest
            .from_fn(60, |f, rotations, translations| {
                rotations.fill(DQuat::IDENTITY);
                rotations[0] = DQuat::from_rotation_y(0.02 * f as f64);
                translations[0] = DVec3::new(0.01 * f as f64, 1.1, 0.0);
            })
            .unwrap();
        let features = encode(&motion, &EncodeConfig::default()).unwrap();
        let meta = features.meta();
        // The larger extent (Z, 7 wide) would have laid it on its side.
        assert_eq!(meta.body.up, UpAxis { axis: mosum_motion::Axis::Y, negative: false });
        assert_eq!(meta.feet.method, FootMethod::Geometry);
        assert_eq!(meta.feet.joints.len(), legs, "{legs} legs: one foot each");
    }
}

/// A dog-like rig, Y up, facing +Z, longer (1.7) than tall (1.0): hind legs named as legs and
/// feet, front legs as arms and hands, as quadruped rigs retargeted from humanoids often are.
fn quadruped() -> Arc<Skeleton> {
    type Spec = (&'static str, Option<usize>, [f64; 3], Option<[f64; 3]>);
    let end = Some([0.0, -0.03, 0.0]);
    let specs: [Spec; 18] = [
        ("Hips", None, [0.0, 0.0, 0.0], None),
        ("Spine", Some(0), [0.0, 0.02, 0.25], None),
        ("Chest", Some(1), [0.0, 0.02, 0.3], None),
        ("Neck", Some(2), [0.0, 0.15, 0.15], None),
        ("Head", Some(3), [0.0, 0.2, 0.2], Some([0.0, 0.05, 0.2])),
        ("LeftShoulder", Some(2), [0.12, -0.05, 0.0], None),
        ("LeftArm", Some(5), [0.0, -0.2, 0.0], None),
        ("LeftForeArm", Some(6), [0.0, -0.2, 0.0], None),
        ("LeftHand", Some(7), [0.0, -0.17, 0.02], end),
        ("RightShoulder", Some(2), [-0.12, -0.05, 0.0], None),
        ("RightArm", Some(9), [0.0, -0.2, 0.0], None),
        ("RightForeArm", Some(10), [0.0, -0.2, 0.0], None),
        ("RightHand", Some(11), [0.0, -0.17, 0.02], end),
        ("LeftUpLeg", Some(0), [0.12, -0.05, -0.05], None),
        ("LeftFoot", Some(13), [0.0, -0.5, 0.0], end),
        ("RightUpLeg", Some(0), [-0.12, -0.05, -0.05], None),
        ("RightFoot", Some(15), [0.0, -0.5, 0.0], end),
        ("Tail", Some(0), [0.0, 0.0, -0.5], Some([0.0, 0.1, -0.2])),
    ];
    let joints =
        specs.iter().map(|(name, parent, offset, end)| joint(name, *parent, *offset, *end));
    Arc::new(Skeleton::new(joints.collect()).unwrap())
}

#[test]
fn a_quadruped_stands_on_all_four_feet() {
    let rest = Motion::rest(quadruped(), 1.0 / 30.0, 30);
    let motion = rest
        .from_fn(30, |f, rotations, translations| {
            rotations.fill(DQuat::IDENTITY);
            translations[0] = DVec3::new(0.0, 0.58, 0.02 * f as f64);
        })
        .unwrap();
    let features = encode(&motion, &EncodeConfig::default()).unwrap();
    let meta = features.meta();
    // Its head lies further ahead of its feet than above them.
    assert_eq!(meta.body.up, UpAxis { axis: mosum_motion::Axis::Y, negative: false });
    assert_eq!(meta.feet.method, FootMethod::Names);
    let names: Vec<&str> =
        meta.feet.joints.iter().map(|f| motion.skeleton().joint(f.joint).name.as_str()).collect();
    for foot in ["LeftFoot", "RightFoot", "LeftHand", "RightHand"] {
        assert!(names.contains(&foot), "{foot} is a foot: {names:?}");
    }
    let legs: std::collections::BTreeSet<usize> = meta.feet.joints.iter().map(|f| f.leg).collect();
    assert_eq!(legs.len(), 4, "{names:?}");
}
