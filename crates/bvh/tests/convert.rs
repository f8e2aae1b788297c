//! BvhFile <-> Motion: degrees and channel products, position channels replacing offsets,
//! continuous Euler curves from with_motion, the default layout of from_motion, topology checks.

mod common;

use std::f64::consts::PI;
use std::sync::Arc;

use common::{angle_between, motion_difference};
use glam::{DQuat, DVec3};
use mosum_bvh::{BvhFile, Channel, ConvertError, ReadOptions, parse, write};
use mosum_motion::{EulerOrder, Joint, Motion, Skeleton, euler_to_quat};

fn read(text: &str) -> BvhFile {
    parse(text.as_bytes(), &ReadOptions { strict: true }).unwrap().file
}

/// Root with `root_channels`, one child `Arm` with `arm_channels`, and the given frames.
fn two_joints(root_channels: &str, arm_channels: &str, frames: &[&str]) -> BvhFile {
    let count = |list: &str| list.split_whitespace().count();
    read(&format!(
        "HIERARCHY\nROOT Hips\n{{\nOFFSET 1 2 3\nCHANNELS {} {root_channels}\nJOINT Arm\n{{\n\
         OFFSET 0 10 0\nCHANNELS {} {arm_channels}\nEnd Site\n{{\nOFFSET 0 4 0\n}}\n}}\n}}\n\
         MOTION\nFrames: {}\nFrame Time: 0.04\n{}\n",
        count(root_channels),
        count(arm_channels),
        frames.len(),
        frames.join("\n")
    ))
}

#[test]
fn rotations_are_the_product_of_the_listed_channels_in_degrees() {
    let file =
        two_joints("Zrotation Xrotation Yrotation", "Yrotation Xrotation", &["30 -45 60 90 10"]);
    let motion = file.to_motion().unwrap();
    let expected = euler_to_quat(EulerOrder::Zxy, [30f64, -45.0, 60.0].map(f64::to_radians));
    assert!(angle_between(motion.rotation(0, 0), expected) < 1e-12);
    let arm =
        DQuat::from_rotation_y(90f64.to_radians()) * DQuat::from_rotation_x(10f64.to_radians());
    assert!(angle_between(motion.rotation(0, 1), arm) < 1e-12);
    // No position channels: the root still moves, by its offset; the arm uses its offset.
    assert_eq!(motion.root_position(0), DVec3::new(1.0, 2.0, 3.0));
    assert!(!motion.skeleton().joint(1).has_translation);
    assert_eq!(motion.skeleton().joint(1).end_site, Some(DVec3::new(0.0, 4.0, 0.0)));
}

#[test]
fn position_channels_replace_the_offset_components_they_list() {
    let file = two_joints("Yposition Xrotation", "Zposition Xposition Zrotation", &["5 0 7 8 0"]);
    let motion = file.to_motion().unwrap();
    assert_eq!(motion.root_position(0), DVec3::new(1.0, 5.0, 3.0));
    assert!(motion.skeleton().joint(1).has_translation);
    assert_eq!(motion.translation(0, 1), DVec3::new(8.0, 10.0, 7.0));
}

/// A motion on `file`'s skeleton whose arm turns `angles_deg[f]` about `axis` at frame f.
fn spinning(file: &BvhFile, axis: DVec3, angles_deg: &[f64]) -> Motion {
    let base = file.to_motion().unwrap();
    let rest = Motion::rest(Arc::clone(base.skeleton_arc()), 0.04, 1);
    rest.from_fn(angles_deg.len(), |frame, rotations, translations| {
        rotations[1] = DQuat::from_axis_angle(axis, angles_deg[frame].to_radians());
        translations[0] = DVec3::new(frame as f64, 0.0, 0.0);
    })
    .unwrap()
}

#[test]
fn with_motion_unwraps_full_turns_so_curves_never_jump() {
    let file = two_joints(
        "Xposition Yposition Zposition",
        "Zrotation Xrotation Yrotation",
        &["0 0 0 0 0 0"],
    );
    let angles: Vec<f64> = (0..100).map(|f| f as f64 * 9.0).collect(); // 0 .. 891 degrees
    let motion = spinning(&file, DVec3::Z, &angles);
    let out = file.with_motion(&motion).unwrap();
    assert_eq!(out.num_frames(), angles.len());
    for (frame, expected) in angles.iter().enumerate() {
        let z = out.joint_values(frame, 1)[0];
        assert!((z - expected).abs() < 1e-9, "frame {frame}: {z} vs {expected}");
        assert!(out.joint_values(frame, 1)[1].abs() < 1e-9);
    }
    let (angle, distance) = motion_difference(&motion, &out.to_motion().unwrap());
    assert!(angle < 1e-9 && distance < 1e-9);
}

#[test]
fn with_motion_stays_on_one_euler_branch_through_large_middle_angles() {
    // The middle (X) angle of ZXY order swings through 90 degrees and beyond: the plain
    // decomposition would flip the other two by 180 degrees there.
    let file = two_joints(
        "Xposition Yposition Zposition",
        "Zrotation Xrotation Yrotation",
        &["0 0 0 0 0 0"],
    );
    let frames: Vec<[f64; 3]> = (0..60).map(|f| [20.0 + f as f64, f as f64 * 3.0, -10.0]).collect();
    let base = file.to_motion().unwrap();
    let motion = Motion::rest(Arc::clone(base.skeleton_arc()), 0.04, 1)
        .from_fn(frames.len(), |frame, rotations, _| {
            rotations[1] = euler_to_quat(EulerOrder::Zxy, frames[frame].map(f64::to_radians));
        })
        .unwrap();
    let out = file.with_motion(&motion).unwrap();
    for frame in 1..out.num_frames() {
        let (a, b) = (out.joint_values(frame - 1, 1), out.joint_values(frame, 1));
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 5.0, "frame {frame}: {a:?} -> {b:?}");
        }
    }
    let last = out.joint_values(59, 1);
    assert!((last[1] - 177.0).abs() < 1e-9, "{last:?}");
    let (angle, _) = motion_difference(&motion, &out.to_motion().unwrap());
    assert!(angle < 1e-9);
}

#[test]
fn joints_with_fewer_rotation_channels_are_exact_about_their_axes() {
    let file = two_joints("Xposition Yposition Zposition", "Yrotation", &["0 0 0 0"]);
    let angles: Vec<f64> = (0..50).map(|f| 170.0 + f as f64 * 2.0).collect();
    let motion = spinning(&file, DVec3::Y, &angles);
    let out = file.with_motion(&motion).unwrap();
    assert!((out.joint_values(49, 1)[0] - angles[49]).abs() < 1e-9);
    let (angle, _) = motion_difference(&motion, &out.to_motion().unwrap());
    assert!(angle < 1e-9);
    let two = two_joints("Xposition Yposition Zposition", "Xrotation Zrotation", &["0 0 0 0 0"]);
    let base = two.to_motion().unwrap();
    let motion = Motion::rest(Arc::clone(base.skeleton_arc()), 0.04, 1)
        .from_fn(20, |frame, rotations, _| {
            let (x, z) = ((frame as f64 * 0.3).sin(), frame as f64 * 0.2);
            rotations[1] = DQuat::from_rotation_x(x) * DQuat::from_rotation_z(z);
        })
        .unwrap();
    let (angle, _) =
        motion_difference(&motion, &two.with_motion(&motion).unwrap().to_motion().unwrap());
    assert!(angle < 1e-9);
}

#[test]
fn with_motion_rejects_another_skeleton_and_matches_joints_by_name() {
    let file = two_joints("Xposition Yposition Zposition", "Zrotation", &["0 0 0 0"]);
    let other = two_joints("Xposition Yposition Zposition", "Zrotation", &["0 0 0 0"]);
    let renamed = read(&write(&other).replace("JOINT Arm", "JOINT Leg"));
    let error = file.with_motion(&renamed.to_motion().unwrap()).unwrap_err();
    assert!(matches!(error, ConvertError::Topology(_)), "{error}");
    let single = read(
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 1\n\n",
    );
    assert!(matches!(
        file.with_motion(&single.to_motion().unwrap()),
        Err(ConvertError::Topology(_))
    ));
}

fn skeleton_joint(name: &str, parent: Option<usize>, translated: bool) -> Joint {
    Joint {
        name: name.into(),
        parent,
        offset: DVec3::new(0.0, 1.0, 0.0),
        end_site: (name == "c").then_some(DVec3::new(0.0, 0.5, 0.0)),
        has_translation: translated,
    }
}

#[test]
fn from_motion_uses_the_default_layout_and_reproduces_the_motion() {
    use Channel::*;
    // Not depth-first: b and d are children of the root, c of b, listed after d.
    let skeleton = Skeleton::new(vec![
        skeleton_joint("root", None, false),
        skeleton_joint("b", Some(0), true),
        skeleton_joint("d", Some(0), false),
        skeleton_joint("c", Some(1), false),
    ])
    .unwrap();
    let motion = Motion::rest(Arc::new(skeleton), 1.0 / 60.0, 1)
        .from_fn(30, |frame, rotations, translations| {
            let t = frame as f64 * 0.25;
            for (joint, rotation) in rotations.iter_mut().enumerate() {
                *rotation = euler_to_quat(EulerOrder::Xyz, [t, joint as f64 - t, PI * t.sin()]);
            }
            translations[0] = DVec3::new(t, 2.0, -t);
            translations[1] = DVec3::new(0.0, 1.0 + t, 0.0);
        })
        .unwrap();
    let file = BvhFile::from_motion(&motion);
    let names: Vec<&str> = file.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["root", "b", "c", "d"]);
    let six = [Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation];
    assert_eq!(file.joints()[0].channels, six);
    assert_eq!(file.joints()[1].channels, six);
    assert_eq!(file.joints()[2].channels, [Zrotation, Xrotation, Yrotation]);
    assert_eq!(file.joints()[2].end_site, Some(DVec3::new(0.0, 0.5, 0.0)));
    assert_eq!(file.frame_time_secs(), 1.0 / 60.0);
    let again = read(&write(&file));
    assert_eq!(again, file);
    // Same rotations and translations, joint by joint (matched by name).
    let back = again.to_motion().unwrap();
    for frame in 0..motion.num_frames() {
        for (index, joint) in motion.skeleton().joints().iter().enumerate() {
            let other = back.skeleton().find(&joint.name).unwrap();
            let angle = angle_between(motion.rotation(frame, index), back.rotation(frame, other));
            assert!(angle < 1e-9, "{}: {angle}", joint.name);
            let distance =
                (motion.translation(frame, index) - back.translation(frame, other)).length();
            assert!(distance < 1e-12);
        }
    }
    // with_motion on the written layout accepts the original (differently ordered) skeleton.
    assert!(again.with_motion(&motion).is_ok());
}
