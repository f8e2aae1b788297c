//! Euler angles <-> unit quaternions for the six Tait-Bryan orders that BVH files use.
//!
//! An order `ABC` (as in a BVH `CHANNELS` line `Arot Brot Crot`) means the rotation matrix
//! `R = R_A(a) * R_B(b) * R_C(c)`: intrinsic rotations applied in the listed order, acting on
//! column vectors. Angles are radians here; degrees exist only at the BVH boundary.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// Index of the axis: x = 0, y = 1, z = 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Unit vector along the axis.
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// The axis with the given index (0, 1 or 2); `None` otherwise.
    pub fn from_index(index: usize) -> Option<Axis> {
        match index {
            0 => Some(Axis::X),
            1 => Some(Axis::Y),
            2 => Some(Axis::Z),
            _ => None,
        }
    }
}

/// One of the six Tait-Bryan rotation orders, named in BVH channel order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EulerOrder {
    /// `Xrot Yrot Zrot`: R = Rx Ry Rz.
    Xyz,
    /// `Xrot Zrot Yrot`: R = Rx Rz Ry.
    Xzy,
    /// `Yrot Xrot Zrot`: R = Ry Rx Rz.
    Yxz,
    /// `Yrot Zrot Xrot`: R = Ry Rz Rx.
    Yzx,
    /// `Zrot Xrot Yrot`: R = Rz Rx Ry.
    Zxy,
    /// `Zrot Yrot Xrot`: R = Rz Ry Rx.
    Zyx,
}

impl EulerOrder {
    /// All six orders.
    pub const ALL: [EulerOrder; 6] = [
        EulerOrder::Xyz,
        EulerOrder::Xzy,
        EulerOrder::Yxz,
        EulerOrder::Yzx,
        EulerOrder::Zxy,
        EulerOrder::Zyx,
    ];

    /// The three axes in the order they are listed (and multiplied).
    pub fn axes(self) -> [Axis; 3] {
        use Axis::*;
        match self {
            EulerOrder::Xyz => [X, Y, Z],
            EulerOrder::Xzy => [X, Z, Y],
            EulerOrder::Yxz => [Y, X, Z],
            EulerOrder::Yzx => [Y, Z, X],
            EulerOrder::Zxy => [Z, X, Y],
            EulerOrder::Zyx => [Z, Y, X],
        }
    }

    /// The order whose listed axes are `axes`, if they are three distinct axes.
    pub fn from_axes(axes: [Axis; 3]) -> Option<EulerOrder> {
        EulerOrder::ALL.into_iter().find(|order| order.axes() == axes)
    }

    /// +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others.
    fn parity(self) -> f64 {
        match self {
            EulerOrder::Xyz | EulerOrder::Yzx | EulerOrder::Zxy => 1.0,
            _ => -1.0,
        }
    }
}

/// Rotation about one axis by `angle` radians.
pub fn axis_rotation(axis: Axis, angle: f64) -> DQuat {
    DQuat::from_axis_angle(axis.unit(), angle)
}

/// Euler angles (radians, in the order's listed sequence) to a unit quaternion:
/// `q = q_A(a) * q_B(b) * q_C(c)`.
pub fn euler_to_quat(order: EulerOrder, angles: [f64; 3]) -> DQuat {
    let [a, b, c] = order.axes();
    axis_rotation(a, angles[0]) * axis_rotation(b, angles[1]) * axis_rotation(c, angles[2])
}

/// A unit quaternion to Euler angles (radians) in the given order, such that
/// `euler_to_quat(order, quat_to_euler(order, q))` is the same rotation as `q`.
///
/// The middle angle lies in [-pi/2, pi/2], the others in (-pi, pi]. At gimbal lock (middle angle
/// of +-pi/2) the last angle is set to zero.
pub fn quat_to_euler(order: EulerOrder, q: DQuat) -> [f64; 3] {
    let m = DMat3::from_quat(q.normalize());
    // glam matrices are column-major; r(row, col).
    let r = |row: usize, col: usize| m.col(col)[row];
    let [a, b, c] = order.axes();
    let (i, j, k) = (a.index(), b.index(), c.index());
    let s = order.parity();
    let sin_middle = (s * r(i, k)).clamp(-1.0, 1.0);
    let middle = sin_middle.asin();
    // cos(middle) from the two entries that carry it, so the test for lock is well conditioned.
    let cos_middle = r(i, i).hypot(r(i, j));
    if cos_middle > 1e-9 {
        let first = (-s * r(j, k)).atan2(r(k, k));
        let last = (-s * r(i, j)).atan2(r(i, i));
        [first, middle, last]
    } else {
        let first = (s * r(k, j)).atan2(r(j, j));
        [first, middle, 0.0]
    }
}

/// Keeps a sequence of quaternions on one hemisphere: flips `q` to `-q` when that is closer to
/// `previous`, so that interpolation between neighbours takes the short way.
pub fn continuous(previous: DQuat, q: DQuat) -> DQuat {
    if previous.dot(q) < 0.0 { -q } else { q }
}

/// Rotation angle (radians, in [0, pi]) between two rotations.
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = a.dot(b).abs().min(1.0);
    2.0 * d.acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Elementary rotation matrices written out by hand (column vectors, right-handed).
    fn rx(t: f64) -> DMat3 {
        let (s, c) = t.sin_cos();
        DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c])
    }
    fn ry(t: f64) -> DMat3 {
        let (s, c) = t.sin_cos();
        DMat3::from_cols_array(&[c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c])
    }
    fn rz(t: f64) -> DMat3 {
        let (s, c) = t.sin_cos();
        DMat3::from_cols_array(&[c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0])
    }
    fn by_hand(axis: Axis, t: f64) -> DMat3 {
        match axis {
            Axis::X => rx(t),
            Axis::Y => ry(t),
            Axis::Z => rz(t),
        }
    }

    fn max_abs_diff(a: DMat3, b: DMat3) -> f64 {
        (a - b).to_cols_array().iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn hand_matrices_match_known_values() {
        // Rz(90 deg) maps x to y; Rx(90 deg) maps y to z; Ry(90 deg) maps z to x.
        let h = std::f64::consts::FRAC_PI_2;
        assert!((rz(h) * DVec3::X - DVec3::Y).length() < 1e-15);
        assert!((rx(h) * DVec3::Y - DVec3::Z).length() < 1e-15);
        assert!((ry(h) * DVec3::Z - DVec3::X).length() < 1e-15);
    }

    #[test]
    fn euler_to_quat_matches_hand_matrices_for_all_orders() {
        let angles = [0.3, -1.1, 2.4];
        for order in EulerOrder::ALL {
            let [a, b, c] = order.axes();
            let expected = by_hand(a, angles[0]) * by_hand(b, angles[1]) * by_hand(c, angles[2]);
            let got = DMat3::from_quat(euler_to_quat(order, angles));
            assert!(max_abs_diff(expected, got) < 1e-12, "{order:?}");
        }
    }

    #[test]
    fn quat_to_euler_inverts_euler_to_quat_for_all_orders() {
        let samples = [
            [0.0, 0.0, 0.0],
            [0.3, -1.1, 2.4],
            [-3.0, 1.5, -0.2],
            [1.0, 0.0, -1.0],
            [2.9, -0.7, 3.1],
        ];
        for order in EulerOrder::ALL {
            for angles in samples {
                let q = euler_to_quat(order, angles);
                let back = quat_to_euler(order, q);
                for (x, y) in angles.iter().zip(back) {
                    assert!((x - y).abs() < 1e-10, "{order:?} {angles:?} -> {back:?}");
                }
            }
        }
    }

    #[test]
    fn gimbal_lock_gives_the_same_rotation() {
        let h = std::f64::consts::FRAC_PI_2;
        for order in EulerOrder::ALL {
            for middle in [h, -h] {
                let q = euler_to_quat(order, [0.7, middle, -0.4]);
                let back = quat_to_euler(order, q);
                assert!((back[1] - middle).abs() < 1e-6, "{order:?}");
                assert!(angle_between(q, euler_to_quat(order, back)) < 1e-6, "{order:?}");
            }
        }
    }

    #[test]
    fn from_axes_round_trips_and_rejects_repeats() {
        for order in EulerOrder::ALL {
            assert_eq!(EulerOrder::from_axes(order.axes()), Some(order));
        }
        assert_eq!(EulerOrder::from_axes([Axis::X, Axis::X, Axis::Y]), None);
    }
}
