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

/// Spherical interpolation from `a` (`t` = 0) to `b` (`t` = 1) along the arc the two
/// quaternions span as given, without the flip of `b` to `-b` that takes the short way: with
/// `a.dot(b) < 0` this turns the long way round. Nearly equal or opposite quaternions are
/// interpolated linearly and normalized.
pub fn slerp_as_given(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let dot = a.dot(b).clamp(-1.0, 1.0);
    if dot.abs() > 0.9995 {
        // Too close to one arc (or to the opposite quaternion, a whole turn) to divide by its
        // sine: the chord, which for the opposite lies on no rotation, keeps the short way.
        let b = if dot < 0.0 { -b } else { b };
        return (a * (1.0 - t) + b * t).normalize();
    }
    let theta = dot.acos();
    let sin = theta.sin();
    (a * (((1.0 - t) * theta).sin() / sin) + b * ((t * theta).sin() / sin)).normalize()
}

/// A crossfade of one joint between two rotation sequences, frame by frame, that stays
/// continuous in time. Each frame's pair is blended by [`slerp_as_given`] after both are put on
/// the hemisphere of the frame before ([`continuous`]); the first frame takes the short way.
/// A plain slerp per frame takes the short way on every frame, and where the two rotations lie
/// about half a turn apart the short way changes side from one frame to the next, and the
/// blend jumps to the other side (*measured here*: a hand twisted 2.7 rad apart across a seam
/// of a plan of cmu_05_20_daz turned 2.7 rad in one frame).
#[derive(Clone, Copy, Debug, Default)]
pub struct Crossfade {
    previous: Option<(DQuat, DQuat)>,
}

impl Crossfade {
    /// A crossfade before its first frame.
    pub fn new() -> Crossfade {
        Crossfade::default()
    }

    /// This frame's blend from `from` (`weight` 0) to `to` (`weight` 1).
    pub fn blend(&mut self, from: DQuat, to: DQuat, weight: f64) -> DQuat {
        let (from, to) = match self.previous {
            None => (from, continuous(from, to)),
            Some((a, b)) => (continuous(a, from), continuous(b, to)),
        };
        self.previous = Some((from, to));
        slerp_as_given(from, to, weight)
    }
}

/// Rotation angle (radians, in [0, pi]) between two rotations.
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = a.dot(b).abs().min(1.0);
    2.0 * d.acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crossfade_across_half_a_turn_stays_continuous() {
        // From a hand twisted 2.6 rad to one twisted 2.6 -> 3.7 rad about the same axis while
        // the blend runs: the two pass half a turn apart midway.
        let axis = DVec3::X;
        let frames = 20;
        let twist = |frame: usize| 2.6 + 1.1 * frame as f64 / (frames - 1) as f64;
        let mut fade = Crossfade::new();
        let mut plain = Vec::new();
        let mut tracked = Vec::new();
        for frame in 0..frames {
            let from = DQuat::IDENTITY;
            let to = DQuat::from_axis_angle(axis, twist(frame));
            let w = (frame + 1) as f64 / (frames + 1) as f64;
            plain.push(from.slerp(to, w));
            tracked.push(fade.blend(from, to, w));
        }
        let largest =
            |q: &[DQuat]| q.windows(2).map(|p| angle_between(p[0], p[1])).fold(0.0, f64::max);
        assert!(largest(&plain) > 1.0, "the plain slerp jumps: {}", largest(&plain));
        assert!(largest(&tracked) < 0.35, "{}", largest(&tracked));
        // The ends are the two sequences' ends.
        let end = DQuat::from_axis_angle(axis, twist(frames - 1));
        let mut fade = Crossfade::new();
        assert!(angle_between(fade.blend(DQuat::IDENTITY, end, 0.0), DQuat::IDENTITY) < 1e-9);
        assert!(angle_between(fade.blend(DQuat::IDENTITY, end, 1.0), end) < 1e-9);
    }

    #[test]
    fn slerp_as_given_matches_slerp_on_the_short_way() {
        let a = DQuat::from_axis_angle(DVec3::Y, 0.3);
        let b = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 1.9);
        for t in [0.0, 0.25, 0.5, 0.9, 1.0] {
            assert!(angle_between(slerp_as_given(a, b, t), a.slerp(b, t)) < 1e-9, "{t}");
        }
        // Given -b (the same rotation as b), it turns the long way round: halfway lies far
        // from the short way's halfway.
        let long = slerp_as_given(a, -b, 0.5);
        let short = a.slerp(b, 0.5);
        assert!(angle_between(long, short) > 1.0);
        assert!(angle_between(slerp_as_given(a, a, 0.5), a) < 1e-12);
    }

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
