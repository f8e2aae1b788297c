//! The continuous 6-D rotation representation (Zhou, Barnes, Lu, Yang, Li, "On the Continuity
//! of Rotation Representations in Neural Networks", CVPR 2019): the first two columns of the
//! rotation matrix, decoded by Gram-Schmidt.

use glam::{DMat3, DQuat, DVec3};

/// The first two columns of the rotation matrix of `q`: `[R x, R y]` flattened as
/// `[c0x, c0y, c0z, c1x, c1y, c1z]`.
pub fn to_6d(q: DQuat) -> [f64; 6] {
    let c0 = q * DVec3::X;
    let c1 = q * DVec3::Y;
    [c0.x, c0.y, c0.z, c1.x, c1.y, c1.z]
}

/// The rotation nearest in spirit to any 6 numbers: Gram-Schmidt of the two columns,
/// `b0 = a0 / |a0|`, `b1 = normalize(a1 - (b0 . a1) b0)`, `b2 = b0 x b1`.
///
/// Values need not lie on the manifold (synthesized features); degenerate inputs (a zero first
/// column, parallel columns) fall back to the nearest valid choice and never panic. Non-finite
/// inputs give the identity.
pub fn from_6d(v: [f64; 6]) -> DQuat {
    let a0 = DVec3::new(v[0], v[1], v[2]);
    let a1 = DVec3::new(v[3], v[4], v[5]);
    if !(a0.is_finite() && a1.is_finite()) {
        return DQuat::IDENTITY;
    }
    let b0 = a0.try_normalize().unwrap_or(DVec3::X);
    let b1 = (a1 - b0 * b0.dot(a1)).try_normalize().unwrap_or_else(|| b0.any_orthonormal_vector());
    let b2 = b0.cross(b1);
    DQuat::from_mat3(&DMat3::from_cols(b0, b1, b2)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_motion::rotation::angle_between;

    #[test]
    fn round_trips_rotations() {
        for (axis, angle) in [(DVec3::X, 0.3), (DVec3::new(1.0, 2.0, -0.5), 2.9), (DVec3::Z, 3.1)] {
            let q = DQuat::from_axis_angle(axis.normalize(), angle);
            assert!(angle_between(q, from_6d(to_6d(q))) < 1e-12);
        }
    }

    #[test]
    fn off_manifold_and_degenerate_inputs_give_rotations() {
        let q = DQuat::from_rotation_y(0.8);
        let mut v = to_6d(q);
        v.iter_mut().for_each(|x| *x *= 2.5);
        v[3] += 0.01;
        assert!(angle_between(q, from_6d(v)) < 0.02);
        for v in [[0.0; 6], [1.0, 0.0, 0.0, 2.0, 0.0, 0.0], [f64::NAN; 6]] {
            let r = from_6d(v);
            assert!(r.is_finite() && (r.length() - 1.0).abs() < 1e-12);
        }
    }
}
