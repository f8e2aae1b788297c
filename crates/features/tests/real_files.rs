//! Encode -> decode on every shared BVH file, foot detection on four rigs, and contact
//! alternation on the CMU walk. Skips (and passes) when the shared folder is absent.

use std::path::Path;

use mosum_features::{
    EncodeConfig, FeatureMatrix, FootMethod, Side, UpAxis, decode, decode_contacts, encode,
};
use mosum_motion::Motion;
use mosum_motion::rotation::angle_between;

fn load(path: &Path) -> Motion {
    let bytes = std::fs::read(path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parsed.file.to_motion().unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn load_named(test: &str, relative: &str) -> Option<(Motion, FeatureMatrix)> {
    let path = mosum_testdata::bvh_file(test, relative)?;
    let motion = load(&path);
    let features = encode(&motion, &EncodeConfig::default()).unwrap();
    Some((motion, features))
}

fn foot_names(features: &FeatureMatrix) -> Vec<String> {
    let meta = features.meta();
    meta.feet.joints.iter().map(|f| meta.skeleton.joint(f.joint).name.clone()).collect()
}

/// Issue item 4: decoding an encoded real clip gives it back (rotations within 1e-5 rad, root
/// path within 1e-4 of body height) for every file in ../shared/bvh.
#[test]
fn every_shared_file_round_trips() {
    let Some(files) = mosum_testdata::bvh_files("every_shared_file_round_trips") else { return };
    let mut worst_rotation = (0.0f64, String::new());
    let mut worst_path = (0.0f64, String::new());
    for path in &files {
        let name = path.display().to_string();
        let motion = load(path);
        let features = encode(&motion, &EncodeConfig::default()).unwrap();
        let back = decode(&features).unwrap();
        assert_eq!(back.num_frames(), motion.num_frames(), "{name}");
        let height = features.meta().body.body_height;
        let (mut rotation, mut root, mut other) = (0.0f64, 0.0f64, 0.0f64);
        for frame in 0..motion.num_frames() {
            for joint in 0..motion.num_joints() {
                rotation = rotation
                    .max(angle_between(motion.rotation(frame, joint), back.rotation(frame, joint)));
            }
            root = root
                .max((motion.root_position(frame) - back.root_position(frame)).length() / height);
            for &joint in &motion.translated_joints()[1..] {
                let d =
                    (motion.translation(frame, joint) - back.translation(frame, joint)).length();
                other = other.max(d / height);
            }
        }
        eprintln!(
            "{name}: {} frames, up {:?}, height {height:.3}, feet {:?} {:?}, rotation {rotation:.2e} rad, root {root:.2e}, translations {other:.2e} body heights",
            motion.num_frames(),
            features.meta().body.up,
            features.meta().feet.method,
            foot_names(&features),
        );
        assert!(rotation < 1e-5, "{name}: rotation error {rotation} rad");
        assert!(root < 1e-4, "{name}: root path error {root} body heights");
        assert!(other < 1e-4, "{name}: translation error {other} body heights");
        if rotation > worst_rotation.0 {
            worst_rotation = (rotation, name.clone());
        }
        if root > worst_path.0 {
            worst_path = (root, name.clone());
        }
    }
    eprintln!(
        "worst rotation error {:.3e} rad ({}); worst root path error {:.3e} body heights ({})",
        worst_rotation.0, worst_rotation.1, worst_path.0, worst_path.1
    );
}

#[test]
fn feet_on_cmu_daz_mixamo_and_z_up_rigs() {
    let test = "feet_on_cmu_daz_mixamo_and_z_up_rigs";
    let cases: [(&str, &[&str], UpAxis); 4] = [
        (
            "cmu/cmu_12_01_walk.bvh",
            &["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"],
            UpAxis::Y,
        ),
        ("dance/cmu_05_20_daz.bvh", &["lFoot", "rFoot"], UpAxis::Y),
        (
            "formats/test_freebvh.bvh",
            &[
                "mixamorig:LeftFoot",
                "mixamorig:LeftToeBase",
                "mixamorig:RightFoot",
                "mixamorig:RightToeBase",
            ],
            UpAxis::Y,
        ),
        (
            "formats/bvh_example.bvh",
            &["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"],
            UpAxis::Z,
        ),
    ];
    for (file, expected, up) in cases {
        let Some((_, features)) = load_named(test, file) else { continue };
        let meta = features.meta();
        assert_eq!(meta.feet.method, FootMethod::Names, "{file}");
        assert_eq!(foot_names(&features), expected, "{file}");
        assert_eq!(meta.feet.joints[0].side, Some(Side::Left), "{file}");
        assert_eq!(meta.body.up, up, "{file}");
    }
}

#[test]
fn hand_rigs_have_no_feet() {
    let Some((_, features)) = load_named("hand_rigs_have_no_feet", "hands/thumbelina.bvh") else {
        return;
    };
    assert_eq!(features.meta().feet.method, FootMethod::NotFound, "{:?}", foot_names(&features));
}

/// Issue item 4: on the CMU walk the contacts alternate left/right. Single-support phases
/// (exactly one side touching) must alternate sides, there must be several steps, and each foot
/// must both touch and swing.
#[test]
fn cmu_walk_contacts_alternate_left_right() {
    let Some((motion, features)) =
        load_named("cmu_walk_contacts_alternate_left_right", "cmu/cmu_12_01_walk.bvh")
    else {
        return;
    };
    let contacts = decode_contacts(&features);
    let feet = &features.meta().feet;
    let side_touching = |frame: usize, side: Side| {
        feet.joints.iter().enumerate().any(|(i, f)| f.side == Some(side) && contacts.get(frame, i))
    };
    let mut phases: Vec<(Side, usize)> = Vec::new();
    let mut previous: Option<Side> = None;
    let (mut left_frames, mut right_frames) = (0, 0);
    for frame in 0..motion.num_frames() {
        let (left, right) = (side_touching(frame, Side::Left), side_touching(frame, Side::Right));
        left_frames += usize::from(left);
        right_frames += usize::from(right);
        let single = match (left, right) {
            (true, false) => Some(Side::Left),
            (false, true) => Some(Side::Right),
            _ => None,
        };
        if single.is_some() && single != previous {
            phases.push((single.unwrap_or(Side::Left), frame));
        }
        previous = single;
    }
    eprintln!(
        "single-support phases (side, first frame): {phases:?}; left {left_frames}, right {right_frames} of {} frames",
        motion.num_frames()
    );
    assert!(phases.len() >= 4, "{phases:?}");
    for pair in phases.windows(2) {
        assert_ne!(
            pair[0].0, pair[1].0,
            "two single-support phases on one side in a row: {phases:?}"
        );
    }
    let n = motion.num_frames();
    for frames in [left_frames, right_frames] {
        assert!(frames > n / 5 && frames < n * 9 / 10, "{frames} of {n}");
    }
}
