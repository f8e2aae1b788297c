//! Helpers shared by the integration tests: bit-exact comparison of two files and rotation /
//! position comparison of two motions.
#![allow(dead_code)]

use glam::DQuat;
use mosum_bvh::BvhFile;
use mosum_motion::Motion;

/// Asserts that two files have the same hierarchy and bit-identical numbers.
pub(crate) fn assert_bit_identical(a: &BvhFile, b: &BvhFile, what: &str) {
    assert_eq!(a.num_joints(), b.num_joints(), "{what}: joint count");
    for (ja, jb) in a.joints().iter().zip(b.joints()) {
        assert_eq!(ja.name, jb.name, "{what}: name");
        assert_eq!(ja.parent, jb.parent, "{what}: parent of {}", ja.name);
        assert_eq!(ja.channels, jb.channels, "{what}: channels of {}", ja.name);
        let bits = |v: glam::DVec3| v.to_array().map(f64::to_bits);
        assert_eq!(bits(ja.offset), bits(jb.offset), "{what}: offset of {}", ja.name);
        assert_eq!(ja.end_site.map(bits), jb.end_site.map(bits), "{what}: End Site of {}", ja.name);
    }
    assert_eq!(a.frame_time_secs().to_bits(), b.frame_time_secs().to_bits(), "{what}: frame time");
    assert_eq!(a.num_frames(), b.num_frames(), "{what}: frames");
    assert_eq!(a.num_channels(), b.num_channels(), "{what}: channels");
    for (index, (x, y)) in a.values().iter().zip(b.values()).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{what}: value {index}: {x} vs {y}");
    }
}

/// Rotation angle (rad) between two rotations, accurate near zero (unlike acos of the dot
/// product, which cannot resolve angles below about 1e-8).
pub(crate) fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = a.inverse() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

/// Largest rotation angle (rad) and translation distance between two motions' frames.
pub(crate) fn motion_difference(a: &Motion, b: &Motion) -> (f64, f64) {
    assert_eq!(a.num_frames(), b.num_frames());
    assert_eq!(a.num_joints(), b.num_joints());
    let (mut angle, mut distance) = (0.0f64, 0.0f64);
    for frame in 0..a.num_frames() {
        for joint in 0..a.num_joints() {
            angle = angle.max(angle_between(a.rotation(frame, joint), b.rotation(frame, joint)));
            let d = (a.translation(frame, joint) - b.translation(frame, joint)).length();
            distance = distance.max(d);
        }
    }
    (angle, distance)
}
