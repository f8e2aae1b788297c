//! Continuous Euler angles: a quaternion to the angles of a joint's rotation channels, choosing
//! among the equivalent solutions (the two Euler branches, +-360 degrees, gimbal lock) the one
//! closest to the previous frame.

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DQuat};
use mosum_motion::rotation::axis_rotation;
use mosum_motion::{Axis, EulerOrder};

/// Below this cos(middle angle) a rotation is treated as gimbal locked: the first angle is free
/// and kept at its previous value, the last one absorbs the rest. Small enough that the rotation
/// error of this choice stays below 1e-12 rad.
const LOCK_COS: f64 = 1e-12;

/// Above this cos(middle angle) the last angle is read from the matrix directly; below it (near
/// lock, where the matrix entries lose relative precision) it is solved from the residual
/// rotation so that errors in the first two angles are compensated.
const DIRECT_COS: f64 = 1e-3;

/// Angles (radians) for rotation channels about `axes` (in `CHANNELS` order) whose product
/// `R_axes[0](out[0]) * R_axes[1](out[1]) * ...` is `q`, each as close as possible to
/// `reference` (the previous frame's angles). All three slices have the same length.
///
/// - 3 distinct axes: exact; of the two Euler solutions (and, at gimbal lock, the whole family)
///   the one nearest `reference`, each angle unwrapped by multiples of 360 degrees.
/// - 1 axis: the twist of `q` about it; exact when `q` turns only about that axis.
/// - 2 distinct axes `A B`: the Euler decomposition in order `A B C` (C the third axis) with the
///   branch whose C angle is smallest, C dropped; exact when `q = R_A(a) R_B(b)`.
/// - A repeated axis: its later channels get 0 and the first occurrences are solved as above.
pub(crate) fn channel_angles(axes: &[Axis], q: DQuat, reference: &[f64], out: &mut [f64]) {
    debug_assert!(axes.len() == reference.len() && axes.len() == out.len());
    out.fill(0.0);
    let mut firsts = [0usize; 3];
    let mut distinct = 0;
    for (index, axis) in axes.iter().enumerate() {
        if !axes[..index].contains(axis) {
            firsts[distinct] = index;
            distinct += 1;
        }
    }
    let q = q.normalize();
    match distinct {
        0 => {}
        1 => {
            let axis = axes[firsts[0]];
            let twist = 2.0 * q.xyz().dot(axis.unit()).atan2(q.w);
            out[firsts[0]] = nearest_turn(twist, reference[firsts[0]]);
        }
        2 => {
            let (a, b) = (axes[firsts[0]], axes[firsts[1]]);
            let order = order_with_third(a, b);
            let angles = two_axis_angles(order, q, reference[firsts[0]]);
            out[firsts[0]] = nearest_turn(angles[0], reference[firsts[0]]);
            out[firsts[1]] = nearest_turn(angles[1], reference[firsts[1]]);
        }
        _ => {
            let order = EulerOrder::from_axes([axes[firsts[0]], axes[firsts[1]], axes[firsts[2]]])
                .unwrap_or(EulerOrder::Xyz);
            let previous = [reference[firsts[0]], reference[firsts[1]], reference[firsts[2]]];
            let angles = closest_euler(order, q, previous);
            for (slot, angle) in firsts.into_iter().zip(angles) {
                out[slot] = angle;
            }
        }
    }
}

/// The Euler angles of `q` in `order` nearest `previous` (all radians).
pub(crate) fn closest_euler(order: EulerOrder, q: DQuat, previous: [f64; 3]) -> [f64; 3] {
    let mut best = [0.0; 3];
    let mut best_distance = f64::INFINITY;
    for candidate in euler_solutions(order, q, previous[0]) {
        let unwrapped: [f64; 3] = std::array::from_fn(|i| nearest_turn(candidate[i], previous[i]));
        let distance: f64 = (0..3).map(|i| (unwrapped[i] - previous[i]).powi(2)).sum();
        if distance < best_distance {
            best_distance = distance;
            best = unwrapped;
        }
    }
    best
}

/// The two Euler solutions `(a, b, c)` and `(a + pi, pi - b, c')` of `q` in `order`; at gimbal
/// lock both use `locked_first` as the free first angle.
fn euler_solutions(order: EulerOrder, q: DQuat, locked_first: f64) -> [[f64; 3]; 2] {
    let m = DMat3::from_quat(q);
    let r = |row: usize, col: usize| m.col(col)[row];
    let [axis_a, axis_b, axis_c] = order.axes();
    let (i, j, k) = (axis_a.index(), axis_b.index(), axis_c.index());
    let s = parity(order);
    // atan2 keeps the middle angle accurate near +-90 degrees, where asin loses half the digits.
    let cos_b = r(i, i).hypot(r(i, j));
    let b = (s * r(i, k)).atan2(cos_b);
    if cos_b > DIRECT_COS {
        // Well away from lock the matrix gives every angle to full precision, and the second
        // branch is (a + pi, pi - b, c + pi).
        let a = (-s * r(j, k)).atan2(r(k, k));
        let c = (-s * r(i, j)).atan2(r(i, i));
        return [[a, b, c], [a + PI, PI - b, c + PI]];
    }
    let a = if cos_b > LOCK_COS { (-s * r(j, k)).atan2(r(k, k)) } else { locked_first };
    let a2 = if cos_b > LOCK_COS { a + PI } else { locked_first };
    let b2 = if cos_b > LOCK_COS { PI - b } else { b };
    [[a, b, last_angle(order, q, a, b)], [a2, b2, last_angle(order, q, a2, b2)]]
}

/// The last angle that completes `R_A(a) R_B(b)` to `q`, from the residual rotation, so that
/// errors in `a` and `b` are compensated rather than added.
fn last_angle(order: EulerOrder, q: DQuat, a: f64, b: f64) -> f64 {
    let [axis_a, axis_b, axis_c] = order.axes();
    let residual = (axis_rotation(axis_a, a) * axis_rotation(axis_b, b)).inverse() * q;
    2.0 * residual.xyz().dot(axis_c.unit()).atan2(residual.w)
}

/// Angles for two channels `A B`: the Euler branch in order `A B C` whose `C` is nearest zero.
fn two_axis_angles(order: EulerOrder, q: DQuat, locked_first: f64) -> [f64; 2] {
    let [first, second] = euler_solutions(order, q, locked_first);
    let c_size = |angles: [f64; 3]| nearest_turn(angles[2], 0.0).abs();
    let best = if c_size(second) < c_size(first) { second } else { first };
    [best[0], best[1]]
}

/// The order `A B C` for two distinct axes `A B`.
fn order_with_third(a: Axis, b: Axis) -> EulerOrder {
    let c = [Axis::X, Axis::Y, Axis::Z].into_iter().find(|axis| *axis != a && *axis != b);
    EulerOrder::from_axes([a, b, c.unwrap_or(Axis::Z)]).unwrap_or(EulerOrder::Xyz)
}

/// +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others.
fn parity(order: EulerOrder) -> f64 {
    match order {
        EulerOrder::Xyz | EulerOrder::Yzx | EulerOrder::Zxy => 1.0,
        _ => -1.0,
    }
}

/// `angle` plus the multiple of a full turn that brings it nearest `reference`.
pub(crate) fn nearest_turn(angle: f64, reference: f64) -> f64 {
    let difference = angle - reference;
    let turns = (difference / TAU).round();
    let result = angle - turns * TAU;
    if result.is_finite() { result } else { angle }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_motion::euler_to_quat;

    /// Rotation angle between two rotations, accurate near zero (acos of the dot product is
    /// not: it bottoms out near 1e-8 rad).
    fn angle_between(a: DQuat, b: DQuat) -> f64 {
        let d = a.inverse() * b;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    fn product(axes: &[Axis], angles: &[f64]) -> DQuat {
        axes.iter()
            .zip(angles)
            .fold(DQuat::IDENTITY, |q, (&axis, &angle)| q * axis_rotation(axis, angle))
    }

    #[test]
    fn three_axes_are_exact_for_every_order_and_at_gimbal_lock() {
        let samples =
            [[0.3, -1.1, 2.4], [2.9, -0.7, 3.1], [0.7, PI / 2.0, -0.4], [0.0, -PI / 2.0, 1.0]];
        for order in EulerOrder::ALL {
            for angles in samples {
                let q = euler_to_quat(order, angles);
                let got = closest_euler(order, q, angles);
                assert!(
                    angle_between(q, euler_to_quat(order, got)) < 1e-12,
                    "{order:?} {angles:?}"
                );
            }
        }
    }

    #[test]
    fn picks_the_branch_and_turn_nearest_the_previous_frame() {
        let order = EulerOrder::Zxy;
        // 170 degrees about the first axis, then 200 degrees: continuous, not -160.
        let previous = [170f64.to_radians(), 0.1, 0.2];
        let q = euler_to_quat(order, [200f64.to_radians(), 0.1, 0.2]);
        let got = closest_euler(order, q, previous);
        assert!((got[0] - 200f64.to_radians()).abs() < 1e-12, "{got:?}");
        // The other branch: (a + pi, pi - b, c + pi) is nearer when the previous frame was there.
        let other = [0.3 + PI, PI - 0.5, -0.2 + PI];
        let q = euler_to_quat(order, [0.3, 0.5, -0.2]);
        let got = closest_euler(order, q, other);
        for (g, o) in got.iter().zip(other) {
            assert!((g - o).abs() < 1e-12, "{got:?}");
        }
    }

    #[test]
    fn gimbal_lock_keeps_the_first_angle() {
        let order = EulerOrder::Zyx;
        let q = euler_to_quat(order, [0.0, PI / 2.0, 0.0]);
        let got = closest_euler(order, q, [0.25, 1.5, -0.25]);
        assert!((got[0] - 0.25).abs() < 1e-12, "{got:?}");
        assert!(angle_between(q, euler_to_quat(order, got)) < 1e-12);
    }

    #[test]
    fn fewer_axes_are_exact_for_rotations_about_them() {
        let cases: [(&[Axis], &[f64]); 4] = [
            (&[Axis::Y], &[2.5]),
            (&[Axis::Z, Axis::X], &[-1.2, 0.4]),
            (&[Axis::X, Axis::Y], &[3.0, -1.5]),
            (&[Axis::Z, Axis::X, Axis::Z, Axis::Y], &[0.5, 0.2, 0.0, -0.3]),
        ];
        for (axes, angles) in cases {
            let q = product(axes, angles);
            let mut out = vec![0.0; axes.len()];
            channel_angles(axes, q, angles, &mut out);
            assert!(angle_between(q, product(axes, &out)) < 1e-12, "{axes:?} {out:?}");
        }
    }

    #[test]
    fn nearest_turn_unwraps() {
        assert!((nearest_turn(-3.0, 3.0) - (TAU - 3.0)).abs() < 1e-15);
        assert_eq!(nearest_turn(1.0, 1.0), 1.0);
    }
}
