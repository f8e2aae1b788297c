//! Every shared real BVH file: lenient parse with the README's counts, write -> read bit-identity,
//! to_motion -> with_motion equality, and each file's documented quirk.

mod common;

use std::path::Path;

use common::{assert_bit_identical, motion_difference};
use mosum_bvh::{BvhFile, ErrorKind, Parsed, ReadOptions, parse, write};

const LENIENT: ReadOptions = ReadOptions { strict: false };
const STRICT: ReadOptions = ReadOptions { strict: true };

/// (file, joints, channels, frames read) from ../shared/bvh/README.md; where the README gives a
/// declared count and a line count ("3069 (3070 lines)") the reader keeps every complete line.
const EXPECTED: &[(&str, usize, usize, usize)] = &[
    ("cmu/002_05.bvh", 100, 303, 927),
    ("cmu/01_01.bvh", 31, 96, 2752),
    ("cmu/01_03.bvh", 31, 96, 4511),
    ("cmu/cmu_12_01_walk.bvh", 31, 96, 524),
    ("cmu/cmu_martial_04.bvh", 43, 132, 1317),
    ("dance/ballet.bvh", 18, 57, 1057),
    ("dance/cmu_05_20_daz.bvh", 43, 132, 1096),
    ("dance/cmu_salsa_10.bvh", 43, 132, 1198),
    ("dance/dancing41-1.bvh", 19, 60, 1321),
    ("dance/pirouette.bvh", 43, 132, 592),
    ("formats/A_test.bvh", 23, 72, 1300),
    ("formats/Boxing_Toes.bvh", 21, 66, 3070),
    ("formats/Brekel_03_11_2016_15_47_42_body1.bvh", 49, 294, 120),
    ("formats/Jackson.bvh", 49, 294, 513),
    ("formats/bvh_example.bvh", 24, 75, 75),
    ("formats/bvh_test2.bvh", 23, 72, 61),
    ("formats/bvh_test3.bvh", 60, 183, 100),
    ("formats/full_precision_frame_time.bvh", 2, 9, 3),
    ("formats/pfnn_hierarchy.bvh", 31, 96, 60),
    ("formats/rest.bvh", 31, 96, 1),
    ("formats/root.bvh", 18, 57, 2),
    ("formats/rotation_first_root.bvh", 4, 15, 4),
    ("formats/sinusoidal.bvh", 4, 15, 120),
    ("formats/standard_skeleton.bvh", 24, 75, 1),
    ("formats/test_freebvh.bvh", 55, 168, 69),
    ("formats/test_mocapbank.bvh", 19, 60, 455),
    ("formats/test_simple.bvh", 2, 9, 2),
    ("formats/walk-cycle.bvh", 19, 114, 42),
    ("formats/walk-cycle43.bvh", 19, 114, 43),
    ("formats/walk01.bvh", 19, 60, 101),
    ("hands/hand1.bvh", 17, 57, 19),
    ("hands/header-only.bvh", 17, 54, 1),
    // 184 data lines, `Frames: 183`.
    ("hands/hello-world.bvh", 17, 54, 184),
    // `Frames: 243`, 243 lines, the last with 53 of 54 values: dropped.
    ("hands/leapmotion.bvh", 17, 54, 242),
    ("hands/thumbelina.bvh", 17, 54, 530),
];

fn relative(path: &Path) -> String {
    let dir = mosum_testdata::bvh_dir().unwrap_or_default();
    path.strip_prefix(&dir).unwrap_or(path).to_string_lossy().replace('\\', "/")
}

fn read(path: &Path, options: &ReadOptions) -> Result<Parsed, mosum_bvh::BvhError> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse(&bytes, options)
}

/// Rewrites `file` and reads it back.
fn rewritten(file: &BvhFile) -> BvhFile {
    let text = write(file);
    let again = parse(text.as_bytes(), &STRICT).expect("written files parse strictly");
    assert!(again.warnings.is_empty());
    again.file
}

#[test]
fn every_shared_file_reads_with_the_readme_counts_and_round_trips_bit_identically() {
    let Some(files) = mosum_testdata::bvh_files("every_shared_file_round_trips") else { return };
    assert!(files.len() >= EXPECTED.len(), "found {} files", files.len());
    for path in &files {
        let name = relative(path);
        let parsed = read(path, &LENIENT).unwrap_or_else(|e| panic!("{name}: {e}"));
        let file = &parsed.file;
        if let Some(&(_, joints, channels, frames)) = EXPECTED.iter().find(|e| e.0 == name) {
            assert_eq!(
                (file.num_joints(), file.num_channels(), file.num_frames()),
                (joints, channels, frames),
                "{name}"
            );
        }
        assert_bit_identical(file, &rewritten(file), &name);
    }
}

#[test]
fn every_shared_file_survives_to_motion_and_with_motion() {
    let Some(files) = mosum_testdata::bvh_files("every_shared_file_to_motion") else { return };
    for path in &files {
        let name = relative(path);
        let file = read(path, &LENIENT).unwrap().file;
        let motion = file.to_motion().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(motion.num_frames(), file.num_frames());
        let back = file.with_motion(&motion).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(back.joints(), file.joints(), "{name}: layout kept");
        assert_eq!(back.frame_time_secs().to_bits(), file.frame_time_secs().to_bits());
        let (angle, distance) = motion_difference(&motion, &back.to_motion().unwrap());
        assert!(angle < 1e-9, "{name}: rotations differ by {angle} rad");
        assert!(distance < 1e-9, "{name}: positions differ by {distance}");
        // Position channels are copied, not recomputed: exactly equal.
        for (joint, bvh_joint) in file.joints().iter().enumerate() {
            for (k, channel) in bvh_joint.channels.iter().enumerate() {
                if !channel.is_rotation() {
                    let slot = file.first_channel(joint) + k;
                    for frame in 0..file.num_frames() {
                        assert_eq!(back.frame(frame)[slot], file.frame(frame)[slot], "{name}");
                    }
                }
            }
        }
    }
}

/// Loads a named shared file; `None` (test passes) when the folder is missing.
fn shared(test: &str, name: &str) -> Option<std::path::PathBuf> {
    mosum_testdata::bvh_file(test, name)
}

#[test]
fn boxing_toes_declares_3069_frames_but_has_3070() {
    let Some(path) = shared("boxing_toes", "formats/Boxing_Toes.bvh") else { return };
    let parsed = read(&path, &LENIENT).unwrap();
    assert_eq!(parsed.file.num_frames(), 3070);
    assert_eq!(parsed.warnings.len(), 1, "{:?}", parsed.warnings);
    assert!(parsed.warnings[0].message.contains("3069"), "{}", parsed.warnings[0]);
    let error = read(&path, &STRICT).unwrap_err();
    assert_eq!(error.kind, ErrorKind::FrameCount { declared: 3069, found: 3070 });
    assert!(error.to_string().starts_with(&format!("line {}: ", error.line)));
}

#[test]
fn leapmotion_drops_its_truncated_last_line_with_a_warning() {
    let Some(path) = shared("leapmotion", "hands/leapmotion.bvh") else { return };
    let parsed = read(&path, &LENIENT).unwrap();
    assert_eq!(parsed.file.num_frames(), 242);
    let messages: Vec<String> = parsed.warnings.iter().map(ToString::to_string).collect();
    assert!(messages.iter().any(|m| m.contains("truncated")), "{messages:?}");
    assert!(messages.iter().any(|m| m.contains("243")), "{messages:?}");
    let error = read(&path, &STRICT).unwrap_err();
    assert_eq!(error.kind, ErrorKind::ValueCount { expected: 54, found: 53 });
}

#[test]
fn hello_world_keeps_the_rest_frame_that_frames_leaves_out() {
    let Some(path) = shared("hello_world", "hands/hello-world.bvh") else { return };
    let parsed = read(&path, &LENIENT).unwrap();
    assert_eq!(parsed.file.num_frames(), 184);
    assert!(parsed.file.frame(0).iter().all(|&v| v == 0.0));
    assert_eq!(parsed.warnings.len(), 1);
    assert!(read(&path, &STRICT).is_err());
}

#[test]
fn full_precision_frame_time_is_kept_exactly() {
    let Some(path) = shared("frame_time", "formats/full_precision_frame_time.bvh") else { return };
    let file = read(&path, &STRICT).unwrap().file;
    assert_eq!(file.frame_time_secs(), 0.0417083750417);
    assert!(write(&file).contains("\nFrame Time: 0.0417083750417\n"));
    assert_eq!(file.to_motion().unwrap().frame_time_secs(), 0.0417083750417);
}

#[test]
fn rotation_first_root_keeps_its_channel_order() {
    use mosum_bvh::Channel::*;
    let Some(path) = shared("rotation_first", "formats/rotation_first_root.bvh") else { return };
    let file = read(&path, &STRICT).unwrap().file;
    let root = &file.joints()[0];
    assert_eq!(root.channels, [Zrotation, Xrotation, Yrotation, Xposition, Yposition, Zposition]);
    let motion = file.to_motion().unwrap();
    let frame = file.frame(0);
    let position = motion.root_position(0);
    assert_eq!(position.to_array(), [frame[3], frame[4], frame[5]]);
    assert!(write(&file).contains("CHANNELS 6 Zrotation Xrotation Yrotation Xposition"));
}

#[test]
fn sinusoidal_has_no_end_sites() {
    let Some(path) = shared("sinusoidal", "formats/sinusoidal.bvh") else { return };
    let file = read(&path, &STRICT).unwrap().file;
    assert!(file.joints().iter().all(|joint| joint.end_site.is_none()));
    assert!(!write(&file).to_ascii_lowercase().contains("end site"));
}

#[test]
fn test_freebvh_keeps_mixamorig_names() {
    let Some(path) = shared("freebvh", "formats/test_freebvh.bvh") else { return };
    let file = read(&path, &STRICT).unwrap().file;
    assert!(file.joints()[0].name.starts_with("mixamorig:"), "{}", file.joints()[0].name);
    assert!(file.joints().iter().all(|joint| joint.name.starts_with("mixamorig:")));
    let motion = file.to_motion().unwrap();
    assert_eq!(motion.skeleton().joint(0).name, file.joints()[0].name);
}

/// Brekel files give every joint position channels. Their values are per-frame bone vectors
/// that stay near the OFFSET (Kinect bone lengths vary by a few units), so they replace the
/// offset; adding them to it would roughly double every bone.
#[test]
fn brekel_position_channels_replace_the_offset() {
    let name = "formats/Brekel_03_11_2016_15_47_42_body1.bvh";
    let Some(path) = shared("brekel", name) else { return };
    let file = read(&path, &STRICT).unwrap().file;
    let motion = file.to_motion().unwrap();
    assert!(motion.skeleton().joints().iter().all(|joint| joint.has_translation));
    let (mut replaced_error, mut added_error, mut exact) = (0.0, 0.0, 0);
    for (index, joint) in file.joints().iter().enumerate().skip(1) {
        let values = file.joint_values(0, index);
        let position = glam::DVec3::new(values[0], values[1], values[2]);
        assert_eq!(motion.translation(0, index), position, "{}", joint.name);
        // Distance of the local bone vector from the rest offset under each reading.
        replaced_error += (position - joint.offset).length();
        added_error += ((joint.offset + position) - joint.offset).length();
        exact += usize::from((position - joint.offset).length() < 1e-4);
    }
    // Golden numbers from this file (frame 0): the values differ from the offsets by
    // about 1/10 of the bone lengths in total, and the finger joints match them to 1e-5.
    assert!(replaced_error < 0.2 * added_error, "{replaced_error} vs {added_error}");
    assert!(exact >= 10, "{exact} joints equal their offset");
}
