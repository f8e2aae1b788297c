//! Analytic two-bone inverse kinematics (hip-knee-ankle, shoulder-elbow-wrist): the law of
//! cosines on world positions, with reach clamping and a bend plane kept from the current pose.
//!
//! [`solve_two_bone`] works on three world positions and returns world-space rotation deltas;
//! [`apply_two_bone_ik`] turns them into new local rotations of one [`Motion`] frame, leaving
//! every other joint's local rotation (and so the rest of the body) unchanged.

use glam::{DMat3, DQuat, DVec3};

use crate::kinematics::{Pose, pose};
use crate::motion::Motion;
use crate::skeleton::Skeleton;

/// Relative tolerance (of the chain length) below which a length counts as zero.
const DEGENERATE: f64 = 1e-12;
/// The current bend plane is kept when the mid joint sits at least this share of the upper bone
/// length off the root-end line (a bend of about 0.06 degrees); straighter chains use the pole.
const MIN_BEND: f64 = 1e-3;

/// Why three joints do not form a two-bone chain.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IkError {
    /// A joint name is not in the skeleton.
    #[error("no joint named '{0}'")]
    UnknownJoint(String),
    /// A joint index is out of range.
    #[error("joint index {index} is out of range (skeleton has {num_joints} joints)")]
    OutOfRange {
        /// The index given.
        index: usize,
        /// Joints in the skeleton.
        num_joints: usize,
    },
    /// The mid joint does not descend from the root joint, or the end from the mid.
    #[error("joint {child} does not descend from joint {ancestor}")]
    NotAChain {
        /// The expected ancestor.
        ancestor: usize,
        /// The joint that should descend from it.
        child: usize,
    },
}

/// Three joints `root -> mid -> end` (for example `LeftUpLeg -> LeftLeg -> LeftFoot`), each a
/// descendant of the previous one; checked once at construction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TwoBoneChain {
    root: usize,
    mid: usize,
    end: usize,
}

fn descends(skeleton: &Skeleton, ancestor: usize, child: usize) -> bool {
    let mut current = skeleton.parent(child);
    while let Some(joint) = current {
        if joint == ancestor {
            return true;
        }
        current = skeleton.parent(joint);
    }
    false
}

impl TwoBoneChain {
    /// Checks that `mid` descends from `root` and `end` from `mid`.
    pub fn new(
        skeleton: &Skeleton,
        root: usize,
        mid: usize,
        end: usize,
    ) -> Result<TwoBoneChain, IkError> {
        let num_joints = skeleton.num_joints();
        if let Some(&index) = [root, mid, end].iter().find(|&&j| j >= num_joints) {
            return Err(IkError::OutOfRange { index, num_joints });
        }
        for (ancestor, child) in [(root, mid), (mid, end)] {
            if !descends(skeleton, ancestor, child) {
                return Err(IkError::NotAChain { ancestor, child });
            }
        }
        Ok(TwoBoneChain { root, mid, end })
    }

    /// The chain of the joints with these names, root first.
    pub fn by_names(skeleton: &Skeleton, names: [&str; 3]) -> Result<TwoBoneChain, IkError> {
        let find = |name: &str| skeleton.find(name).ok_or(IkError::UnknownJoint(name.into()));
        TwoBoneChain::new(skeleton, find(names[0])?, find(names[1])?, find(names[2])?)
    }

    /// The joints, `[root, mid, end]`.
    pub fn joints(&self) -> [usize; 3] {
        [self.root, self.mid, self.end]
    }
}

/// What a two-bone solve moves, in world space.
///
/// Applying it: `mid' = root + upper * (mid - root)` and `end' = mid' + lower * (end - mid)`;
/// `upper` is the world rotation delta of the upper bone (about the root joint) and `lower` the
/// total world rotation delta of the lower bone (it includes `upper`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneSolution {
    /// World rotation delta of the upper bone.
    pub upper: DQuat,
    /// World rotation delta of the lower bone (including `upper`).
    pub lower: DQuat,
    /// New world position of the mid joint.
    pub mid: DVec3,
    /// New world position of the end joint (the target, or its clamped stand-in).
    pub end: DVec3,
    /// Whether the end joint reaches the target (false when it was out of reach and clamped).
    pub reached: bool,
}

/// How the end joint's orientation is set by [`apply_two_bone_ik`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndOrientation {
    /// Keep its local rotation: it turns with the lower bone.
    FollowLower,
    /// Keep its world rotation as it was before the solve.
    KeepWorld,
    /// Give it this world rotation.
    World(DQuat),
}

/// Which side a two-bone chain's mid joint bends to in a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BendHint {
    /// Its current side where the chain is bent (the new bend plane as close as possible to
    /// the current one); this world direction where it is (nearly) straight.
    Pole(DVec3),
    /// A world axis the mid joint turns about like a hinge (a knee's, as its thigh carries it),
    /// signed so that the mid joint bends towards `axis x (target - root)`. The chain keeps its
    /// current side and plane where it is about as bent as the solve bends it
    /// ([`own_bend_share`]) and that side is on the hinge's; else it bends about the hinge, so
    /// a nearly straight chain's noisy side and plane give way to the hinge's.
    Hinge(DVec3),
}

/// A chain bent at most this share as far as the solve bends it follows the hinge alone
/// ([`own_bend_share`]).
const OWN_BEND_FROM: f64 = 0.1;
/// A chain bent at least this share as far as the solve bends it keeps its own side alone.
const OWN_BEND_FULL: f64 = 0.5;
/// A chain bent at least this far (the sine of the upper bone's angle off the root-end line,
/// about 11.5 degrees) on the side opposite its [`BendHint::Hinge`] keeps its own side where
/// [`own_bend_share`] keeps any of it: its side is no noise, and the hinge's would swing the
/// mid joint round to the other side of the line. *Measured here*: formats/A_test at 3.5x and
/// 4.5x, whose left knee is bent against the hinge read from the result in seconds 17-21, had
/// its pins (goals within 0.005 body heights of the foot) swing the knee by up to 2.5 rad in
/// frames copied from the source (distinctive windows intact 0.73 -> 1.00, coverage 0.96 ->
/// 1.00); no 0.5x or 2x result of the quality bench moved.
const OWN_SIDE_CLEAR: f64 = 0.2;

/// How much of its own bend side and plane a chain keeps against a [`BendHint::Hinge`] when a
/// solve bends it from `bend` to `new_bend` (each the sine of the upper bone's angle off the
/// root-end line): 0 up to [`MIN_BEND`], else rising with the cubic ease from 0 where `bend` is
/// [`OWN_BEND_FROM`] of `new_bend` to 1 where it is [`OWN_BEND_FULL`] of it (1 where the solve
/// bends it no further). A nearly straight chain's side is noise that swings fast as it passes
/// straight (*measured here*: a standing leg of formats/A_test, bent 0.002, turned its side 1.7
/// rad in one frame); a solve that bends it much further, as a foot pin does (0.047), turned
/// the knee with it (0.14 rad in one frame, 5.4 times the leg's largest turn).
pub fn own_bend_share(bend: f64, new_bend: f64) -> f64 {
    if bend <= MIN_BEND {
        return 0.0;
    }
    if new_bend <= bend {
        return 1.0;
    }
    let x = ((bend / new_bend - OWN_BEND_FROM) / (OWN_BEND_FULL - OWN_BEND_FROM)).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Unit vector along `v`, or `None` when `v` is shorter than `min_length`.
fn unit(v: DVec3, min_length: f64) -> Option<DVec3> {
    let length = v.length();
    (length > min_length && length.is_finite()).then(|| v / length)
}

/// Component of `v` perpendicular to the unit vector `axis`.
fn perpendicular(v: DVec3, axis: DVec3) -> DVec3 {
    v - axis * axis.dot(v)
}

/// Rotation taking the orthonormal pair (`from_dir`, `from_normal`) onto (`to_dir`, `to_normal`).
fn frame_rotation(from_dir: DVec3, from_normal: DVec3, to_dir: DVec3, to_normal: DVec3) -> DQuat {
    let from = DMat3::from_cols(from_dir, from_normal, from_dir.cross(from_normal));
    let to = DMat3::from_cols(to_dir, to_normal, to_dir.cross(to_normal));
    DQuat::from_mat3(&(to * from.transpose())).normalize()
}

/// Solves a two-bone chain on world positions.
///
/// `root`, `mid`, `end`: current world positions of the three joints; `target`: where `end`
/// should go; `pole`: a world direction the mid joint should bend towards (knees forward, elbows
/// back), used when the chain is (nearly) straight. A bent chain keeps its current bend side:
/// the new bend plane contains the root-target line and is as close as possible to the current
/// one (exactly the current plane when the target lies in it), and the mid joint turns about the
/// plane's normal like a hinge.
///
/// Law of cosines: with bone lengths `l1 = |mid - root|`, `l2 = |end - mid|` and the target
/// distance `d` clamped to `[|l1 - l2|, l1 + l2]`, the upper bone makes the angle
/// `acos((l1^2 + d^2 - l2^2) / (2 l1 d))` with the root-target line. Unreachable targets give the
/// nearest reachable point on that line (`reached` is false); zero-length bones, a target at the
/// root and a zero pole give finite results, never NaN.
pub fn solve_two_bone(
    root: DVec3,
    mid: DVec3,
    end: DVec3,
    target: DVec3,
    pole: DVec3,
) -> TwoBoneSolution {
    solve_two_bone_with(root, mid, end, target, BendHint::Pole(pole))
}

/// `target` drawn in towards `root` so that a chain of `length` (its bones' summed lengths)
/// approaches straight without reaching it: distances up to `start` are kept, and the part
/// past it eases into the `length - start` left, `d' = start + w (1 - exp(-(d - start) / w))`
/// with `w = length - start` (the "soft IK" of animation rigs: the law of cosines turns the
/// mid joint ever faster as its chain nears straight, so a target that leaves and re-enters
/// the reach snaps the chain straight and bent again; eased, the bend follows the distance at a
/// bounded rate). The eased distance is continuous, with slope 1 at `start`, and below
/// `length` for every target; `start >= length` keeps `target` as it is.
pub fn soft_target(root: DVec3, target: DVec3, start: f64, length: f64) -> DVec3 {
    let width = length - start;
    let offset = target - root;
    let distance = offset.length();
    if width.is_nan() || width <= DEGENERATE * length.abs() || distance <= start {
        return target;
    }
    let eased = start + width * (1.0 - (-(distance - start) / width).exp());
    root + offset * (eased / distance)
}

/// [`solve_two_bone`] with the bend side given by `hint` ([`BendHint::Pole`] is
/// [`solve_two_bone`]).
pub fn solve_two_bone_with(
    root: DVec3,
    mid: DVec3,
    end: DVec3,
    target: DVec3,
    hint: BendHint,
) -> TwoBoneSolution {
    let upper_vec = mid - root;
    let lower_vec = end - mid;
    let l1 = upper_vec.length();
    let l2 = lower_vec.length();
    let scale = l1 + l2 + (target - root).length();
    let tiny = DEGENERATE * scale.max(1.0);
    let fallback_dir = unit(end - root, tiny)
        .or_else(|| unit(upper_vec, tiny))
        .or_else(|| match hint {
            BendHint::Pole(pole) => unit(pole, 0.0),
            BendHint::Hinge(_) => None,
        })
        .unwrap_or(DVec3::Y);
    let to_target = target - root;
    let distance = to_target.length();
    let dir = unit(to_target, tiny).unwrap_or(fallback_dir);
    let reach = distance.clamp((l1 - l2).abs(), l1 + l2);
    let cos_root = if l1 > tiny && reach > tiny {
        ((l1 * l1 + reach * reach - l2 * l2) / (2.0 * l1 * reach)).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let sin_root = (1.0 - cos_root * cos_root).max(0.0).sqrt();
    // The hinge's side, and how much of its own side the chain keeps against it.
    let hinged = match hint {
        BendHint::Hinge(axis) => unit(axis.cross(dir), 1e-9 * axis.length()).map(|side| {
            let current = current_side(dir, upper_vec, end - root, l1, tiny);
            let bent = current.map_or(0.0, |(_, bent)| bent);
            let agrees = current.is_some_and(|(own, _)| own.dot(side) > 0.0);
            let share = match (agrees, own_bend_share(bent, sin_root)) {
                (true, share) => share,
                // Clearly bent against the hinge: its own side, not a flip to the hinge's.
                (false, share) if bent >= OWN_SIDE_CLEAR && share > 0.0 => 1.0,
                (false, _) => 0.0,
            };
            (axis, side, current.map(|(own, _)| own), share)
        }),
        BendHint::Pole(_) => None,
    };
    let bend = match (hint, hinged) {
        (_, Some((_, side, Some(own), share))) if share > 0.0 => {
            unit(share * own + (1.0 - share) * side, tiny).unwrap_or(side)
        }
        (_, Some((_, side, _, _))) => side,
        (BendHint::Pole(pole), None) => bend_direction(dir, upper_vec, end - root, pole, l1, tiny),
        (BendHint::Hinge(_), None) => {
            bend_direction(dir, upper_vec, end - root, DVec3::ZERO, l1, tiny)
        }
    };
    let new_mid = root + l1 * (cos_root * dir + sin_root * bend);
    let new_end = root + reach * dir;

    let new_upper = new_mid - root;
    let new_lower = new_end - new_mid;
    let upper = match (unit(upper_vec, tiny), unit(new_upper, tiny)) {
        (Some(from), Some(to)) => {
            // The bend plane's normal only where the chain is bent as far as `bend_direction`
            // keeps its bend (MIN_BEND): a nearly straight chain's normal is noise, and turning
            // it onto the new plane's twisted the upper bone about itself by up to half a turn
            // in one frame (a pinned walk's thigh by 1.85 rad, *measured here*).
            let normal_min = (l1 * l2 * MIN_BEND).max(tiny * tiny);
            let old_normal = unit(upper_vec.cross(lower_vec), normal_min);
            let new_normal = unit(new_upper.cross(new_lower), normal_min);
            let least = DQuat::from_rotation_arc(from, to);
            // A plane's normal either way round: the one that the least rotation brings nearer
            // the new plane's.
            let turned = |n0: DVec3, n1: DVec3| {
                let n0 = if (least * n0).dot(n1) < 0.0 { -n0 } else { n0 };
                frame_rotation(from, n0, to, n1)
            };
            match (hinged, old_normal, new_normal) {
                // About a hinge: its plane onto the new one, blended towards the chain's own
                // plane's turn as far as the chain keeps its own side.
                (Some((axis, _, _, share)), old, Some(n1)) => {
                    let about = unit(perpendicular(axis, from), 1e-9 * axis.length())
                        .map_or(least, |n0| turned(n0, n1));
                    match old {
                        Some(n0) if share >= 1.0 => turned(n0, n1),
                        Some(n0) if share > 0.0 => about.slerp(turned(n0, n1), share).normalize(),
                        _ => about,
                    }
                }
                (Some(_), _, None) => least,
                (None, Some(n0), Some(n1)) => frame_rotation(from, n0, to, n1),
                (None, _, _) => least,
            }
        }
        _ => DQuat::IDENTITY,
    };
    let lower = match (unit(upper * lower_vec, tiny), unit(new_lower, tiny)) {
        (Some(from), Some(to)) => (DQuat::from_rotation_arc(from, to) * upper).normalize(),
        _ => upper,
    };
    let mid = root + upper * upper_vec;
    let end = mid + lower * lower_vec;
    let reached = (end - target).length() <= 1e-9 * scale.max(1.0);
    TwoBoneSolution { upper, lower, mid, end, reached }
}

/// Unit direction, perpendicular to `dir`, towards which the mid joint bends: the current bend
/// (`upper_vec` off the root-end line `root_to_end`) when the chain is bent, else the pole, else
/// any perpendicular.
fn bend_direction(
    dir: DVec3,
    upper_vec: DVec3,
    root_to_end: DVec3,
    pole: DVec3,
    l1: f64,
    tiny: f64,
) -> DVec3 {
    current_side(dir, upper_vec, root_to_end, l1, tiny)
        .map(|(side, _)| side)
        .or_else(|| unit(perpendicular(pole, dir), 1e-9 * pole.length()))
        .unwrap_or_else(|| dir.any_orthonormal_vector())
}

/// The chain's current bend side (unit, perpendicular to `dir`) and how far it is bent (the
/// sine of the upper bone's angle off the root-end line `root_to_end`), where it is bent more
/// than [`MIN_BEND`].
fn current_side(
    dir: DVec3,
    upper_vec: DVec3,
    root_to_end: DVec3,
    l1: f64,
    tiny: f64,
) -> Option<(DVec3, f64)> {
    let line = unit(root_to_end, tiny)?;
    let offset = perpendicular(upper_vec, line);
    let bent = offset.length() / l1.max(tiny);
    if bent <= MIN_BEND || l1 <= tiny {
        return None;
    }
    Some((unit(perpendicular(offset, dir), tiny)?, bent))
}

/// Moves `chain`'s end joint to `target` (world position) at `frame` by changing the local
/// rotations of the chain's root and mid joints (and of the end joint, per `end_orientation`).
/// All other local rotations and every translation stay as they were, so joints outside the
/// chain's subtree do not move.
///
/// `pole` is the bend hint of [`solve_two_bone`]. Returns the solution (`reached` says whether
/// the target was within reach). If there are joints between root and mid (or mid and end) they
/// keep their local rotations.
pub fn apply_two_bone_ik(
    motion: &mut Motion,
    frame: usize,
    chain: &TwoBoneChain,
    target: DVec3,
    pole: DVec3,
    end_orientation: EndOrientation,
) -> TwoBoneSolution {
    let world = pose(motion, frame);
    let hint = BendHint::Pole(pole);
    apply_two_bone_ik_with_pose(motion, frame, &world, chain, target, hint, end_orientation)
}

/// [`apply_two_bone_ik`] with the frame's world pose already computed (`world` must be
/// [`pose`]`(motion, frame)`, or agree with it on the chain's joints and their parents), so
/// that several disjoint chains of one frame (the legs) share one forward-kinematics pass.
pub fn apply_two_bone_ik_with_pose(
    motion: &mut Motion,
    frame: usize,
    world: &Pose,
    chain: &TwoBoneChain,
    target: DVec3,
    hint: BendHint,
    end_orientation: EndOrientation,
) -> TwoBoneSolution {
    let [root, mid, end] = chain.joints();
    let solution = solve_two_bone_with(
        world.positions[root],
        world.positions[mid],
        world.positions[end],
        target,
        hint,
    );
    let parent_world = |joint: usize| {
        motion.skeleton().parent(joint).map_or(DQuat::IDENTITY, |p| world.rotations[p])
    };
    let root_parent = parent_world(root);
    let mid_parent = parent_world(mid);
    let end_parent = parent_world(end);
    let old_end_world = world.rotations[end];

    // World rotations after the solve: the root subtree turns by `upper`, the mid subtree by
    // `lower`; local = parent_world' ^-1 * world'.
    let root_local = root_parent.inverse() * solution.upper * world.rotations[root];
    let mid_local = (solution.upper * mid_parent).inverse() * solution.lower * world.rotations[mid];
    motion.set_rotation(frame, root, keep_sign(motion.rotation(frame, root), root_local));
    motion.set_rotation(frame, mid, keep_sign(motion.rotation(frame, mid), mid_local));
    let end_world = match end_orientation {
        EndOrientation::FollowLower => None,
        EndOrientation::KeepWorld => Some(old_end_world),
        EndOrientation::World(rotation) => Some(rotation),
    };
    if let Some(end_world) = end_world {
        let end_local = (solution.lower * end_parent).inverse() * end_world;
        motion.set_rotation(frame, end, keep_sign(motion.rotation(frame, end), end_local));
    }
    solution
}

/// `q` on the same hemisphere as `reference`, so a joint's sequence stays continuous.
fn keep_sign(reference: DQuat, q: DQuat) -> DQuat {
    if reference.dot(q) < 0.0 { -q } else { q }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::skeleton::Joint;

    fn assert_close(a: DVec3, b: DVec3, tolerance: f64) {
        assert!((a - b).length() <= tolerance, "{a} vs {b}");
    }

    /// Applies a solution to the old positions, as its doc comment says.
    fn applied(root: DVec3, mid: DVec3, end: DVec3, s: &TwoBoneSolution) -> (DVec3, DVec3) {
        let new_mid = root + s.upper * (mid - root);
        (new_mid, new_mid + s.lower * (end - mid))
    }

    /// A deterministic spread of chains and targets (no RNG needed).
    fn cases() -> Vec<[DVec3; 5]> {
        let mut out = Vec::new();
        for i in 0..40 {
            let f = i as f64;
            let root = DVec3::new((f * 0.7).sin() * 30.0, 90.0 + (f * 1.3).cos() * 5.0, f);
            let upper =
                DVec3::new((f * 0.31).sin(), -1.0, (f * 0.17).cos() * 0.5).normalize() * (30.0 + f);
            let lower = DVec3::new((f * 0.53).cos() * 0.4, -1.0, (f * 0.29).sin()).normalize()
                * (25.0 + 0.5 * f);
            let mid = root + upper;
            let end = mid + lower;
            // Targets inside the reachable shell |l1 - l2| < d < l1 + l2.
            let (l1, l2) = (upper.length(), lower.length());
            let d =
                (l1 - l2).abs() + (0.05 + 0.9 * ((f * 0.37).sin() * 0.5 + 0.5)) * 2.0 * l1.min(l2);
            let direction = DVec3::new((f * 0.9).cos(), -1.5, (f * 0.4).sin()).normalize();
            let pole = DVec3::new(0.0, 0.0, 1.0);
            out.push([root, mid, end, root + direction * d, pole]);
        }
        out
    }

    #[test]
    fn a_nearly_straight_chain_is_not_twisted_about_its_upper_bone() {
        // A leg all but straight, its knee off the hip-ankle line by a hair sideways (x): the
        // bend plane's normal is noise (along z). Solved towards a nearer target with the
        // pole forward (z), the knee bends forward and the thigh turns by the least rotation
        // that points it (before: it turned the noise normal onto the new plane's, a quarter
        // turn about itself).
        let (root, mid, end) =
            (DVec3::ZERO, DVec3::new(1e-6, -1.0, 0.0), DVec3::new(0.0, -2.0, 0.0));
        let target = DVec3::new(0.0, -1.8, 0.1);
        let s = solve_two_bone(root, mid, end, target, DVec3::Z);
        assert!(s.reached);
        assert!(s.mid.z > 0.0, "the knee bends towards the pole: {}", s.mid);
        let least = (mid - root).angle_between(s.mid - root);
        let turned = s.upper.angle_between(DQuat::IDENTITY);
        assert!(turned <= least + 1e-6, "the thigh turned {turned} rad where {least} points it");
    }

    #[test]
    fn a_chain_clearly_bent_against_its_hinge_keeps_its_own_side() {
        // A leg bent forward (+z) by 0.3 of its thigh, its hinge saying it bends backward
        // (about +x: +x cross down = -z). Solved towards a target a hair nearer, it keeps its
        // knee forward instead of swinging it round to the back.
        let (root, end) = (DVec3::ZERO, DVec3::new(0.0, -1.9, 0.0));
        let mid = DVec3::new(0.0, -0.954, 0.3);
        let target = DVec3::new(0.0, -1.89, 0.0);
        let s = solve_two_bone_with(root, mid, end, target, BendHint::Hinge(DVec3::X));
        assert!(s.reached);
        assert!(s.mid.z > 0.25, "the knee stays forward: {}", s.mid);
        let turned = s.upper.angle_between(DQuat::IDENTITY);
        assert!(turned < 0.05, "the thigh turned {turned} rad");
        // Barely bent against it, the hinge wins (see the next test).
        let mid = DVec3::new(0.0, -0.95, 0.01);
        let s = solve_two_bone_with(
            root,
            mid,
            end,
            DVec3::new(0.0, -1.7, 0.0),
            BendHint::Hinge(DVec3::X),
        );
        assert!(s.mid.z < 0.0, "the knee bends back about its hinge: {}", s.mid);
    }

    #[test]
    fn a_barely_bent_chain_bends_about_its_hinge_whatever_its_own_side() {
        // A leg bent by 0.003 of its thigh whose own side swings half round, as a standing
        // leg's does when it passes straight; its knee hinges about -x (bending it forward,
        // towards -x cross down = +z). Solved towards a nearer target, it bends forward
        // whatever that side, and the thigh turns by about the least rotation that points it.
        let (root, end) = (DVec3::ZERO, DVec3::new(0.0, -2.0, 0.0));
        let target = DVec3::new(0.0, -1.8, 0.0);
        for step in 0..=8 {
            let angle = std::f64::consts::PI * step as f64 / 8.0;
            let side = DVec3::new(angle.cos(), 0.0, angle.sin());
            let mid = DVec3::new(0.0, -1.0, 0.0) + 0.003 * side;
            let s = solve_two_bone_with(root, mid, end, target, BendHint::Hinge(DVec3::NEG_X));
            assert!(s.reached);
            let knee = DVec3::new(s.mid.x, 0.0, s.mid.z).normalize();
            assert!(knee.dot(DVec3::Z) > 1.0 - 1e-3, "side {angle}: knee towards {knee}");
            let least = (mid - root).angle_between(s.mid - root);
            let turned = s.upper.angle_between(DQuat::IDENTITY);
            assert!(turned <= least + 0.01, "side {angle}: thigh turned {turned}, least {least}");
        }
        // With a pole instead, the knee follows the chain's own side.
        let mid = DVec3::new(0.003, -1.0, 0.0);
        let s = solve_two_bone(root, mid, end, target, DVec3::Z);
        assert!(s.mid.x > s.mid.z.abs(), "{}", s.mid);
    }

    #[test]
    fn a_chain_about_as_bent_as_the_solve_leaves_it_keeps_its_own_side_against_a_hinge() {
        // Bent forward in the yz plane, and solved to a slightly nearer target: its own side
        // and plane, as with a pole, though the hinge given would bend it forward and to the
        // side (towards (0.5, 0, 1)).
        let root = DVec3::new(0.0, 90.0, 0.0);
        let mid = DVec3::new(0.0, 50.0, 10.0);
        let end = DVec3::new(0.0, 10.0, 0.0);
        let target = DVec3::new(0.0, 12.0, 1.0);
        let own = solve_two_bone(root, mid, end, target, DVec3::Z);
        let hinge = BendHint::Hinge(DVec3::new(-1.0, 0.0, 0.5));
        let hinged = solve_two_bone_with(root, mid, end, target, hinge);
        assert_close(hinged.mid, own.mid, 1e-9);
        assert!(hinged.upper.angle_between(own.upper) < 1e-6);
    }

    #[test]
    fn reaches_reachable_targets_to_1e_9() {
        for [root, mid, end, target, pole] in cases() {
            let s = solve_two_bone(root, mid, end, target, pole);
            assert!(s.reached);
            assert_close(s.end, target, 1e-9);
            let (new_mid, new_end) = applied(root, mid, end, &s);
            assert_close(new_mid, s.mid, 1e-9);
            assert_close(new_end, target, 1e-9);
            assert!(((new_mid - root).length() - (mid - root).length()).abs() < 1e-9);
            assert!(((new_end - new_mid).length() - (end - mid).length()).abs() < 1e-9);
        }
    }

    #[test]
    fn keeps_the_bend_plane_and_side_of_a_bent_chain() {
        // Knee bent forward (+z) in the yz plane; target lower, still in that plane.
        let root = DVec3::new(0.0, 90.0, 0.0);
        let mid = DVec3::new(0.0, 50.0, 10.0);
        let end = DVec3::new(0.0, 10.0, 0.0);
        let target = DVec3::new(0.0, 30.0, 8.0);
        // The pole points backwards: a bent chain ignores it.
        let s = solve_two_bone(root, mid, end, target, DVec3::NEG_Z);
        assert_close(s.end, target, 1e-9);
        assert!(s.mid.x.abs() < 1e-9, "left the plane: {}", s.mid);
        let line = (target - root).normalize();
        let side = (s.mid - root) - line * line.dot(s.mid - root);
        assert!(side.z > 0.0, "flipped the knee: {}", s.mid);
        // The knee is a hinge: the lower bone's delta differs from the upper's only about the
        // plane normal (x).
        let hinge = s.upper.inverse() * s.lower;
        let (axis, angle) = hinge.to_axis_angle();
        assert!(angle < 1e-12 || axis.cross(DVec3::X).length() < 1e-9, "{axis} {angle}");
    }

    #[test]
    fn a_straight_chain_bends_towards_the_pole() {
        let root = DVec3::new(0.0, 90.0, 0.0);
        let mid = DVec3::new(0.0, 50.0, 0.0);
        let end = DVec3::new(0.0, 10.0, 0.0);
        for pole in [DVec3::Z, DVec3::NEG_X, DVec3::new(1.0, 0.5, 1.0)] {
            let s = solve_two_bone(root, mid, end, DVec3::new(0.0, 30.0, 0.0), pole);
            assert_close(s.end, DVec3::new(0.0, 30.0, 0.0), 1e-9);
            let flat_pole = DVec3::new(pole.x, 0.0, pole.z).normalize();
            let knee = DVec3::new(s.mid.x, 0.0, s.mid.z);
            assert!(knee.normalize().dot(flat_pole) > 1.0 - 1e-9, "{knee} vs {pole}");
        }
    }

    #[test]
    fn clamps_unreachable_targets_without_nan() {
        let root = DVec3::ZERO;
        let mid = DVec3::new(0.0, -40.0, 0.0);
        let end = DVec3::new(0.0, -40.0, 30.0);
        // Too far: the chain straightens towards the target.
        let far = DVec3::new(100.0, -100.0, 0.0);
        let s = solve_two_bone(root, mid, end, far, DVec3::Z);
        assert!(!s.reached && s.end.is_finite() && s.mid.is_finite());
        assert_close(s.end, far.normalize() * 70.0, 1e-9);
        assert_close(s.mid, far.normalize() * 40.0, 1e-9);
        // Too close: folded to |l1 - l2| = 10 along the target line.
        let near = DVec3::new(0.0, -1.0, 0.0);
        let s = solve_two_bone(root, mid, end, near, DVec3::Z);
        assert!(!s.reached && s.upper.is_finite() && s.lower.is_finite());
        assert_close(s.end, DVec3::new(0.0, -10.0, 0.0), 1e-9);
    }

    #[test]
    fn a_soft_target_keeps_near_ones_and_eases_far_ones_short_of_straight() {
        let root = DVec3::new(1.0, 2.0, 3.0);
        let along = |d: f64| root + DVec3::new(0.6, 0.0, 0.8) * d;
        let (start, length) = (0.94, 1.0);
        assert_eq!(soft_target(root, along(0.5), start, length), along(0.5));
        assert_eq!(soft_target(root, along(start), start, length), along(start));
        let eased = |d: f64| (soft_target(root, along(d), start, length) - root).length();
        // Slope 1 at the start, then flatter, rising, and never at the chain's length.
        assert!((eased(start + 1e-6) - (start + 1e-6)).abs() < 1e-9);
        let mut last = start;
        for d in [0.95, 0.97, 1.0, 1.1, 1.2] {
            let e = eased(d);
            assert!(e > last && e < length && e < d, "{d}: {e}");
            last = e;
        }
        assert!(eased(10.0) <= length && eased(10.0) > length - 1e-6);
        // The direction is kept; no zone (start at or past the length) keeps the target.
        let far = soft_target(root, along(3.0), start, length) - root;
        assert!(far.normalize().abs_diff_eq(DVec3::new(0.6, 0.0, 0.8), 1e-12));
        assert_eq!(soft_target(root, along(3.0), 1.0, 1.0), along(3.0));
        assert!(soft_target(root, root, start, length).is_finite());
    }

    #[test]
    fn degenerate_inputs_stay_finite() {
        let a = DVec3::new(1.0, 2.0, 3.0);
        let b = a + DVec3::new(0.0, -40.0, 0.0);
        let c = b + DVec3::new(0.0, -40.0, 0.0);
        let finite = |s: TwoBoneSolution| {
            assert!(s.upper.is_finite() && s.lower.is_finite(), "{s:?}");
            assert!(s.mid.is_finite() && s.end.is_finite(), "{s:?}");
            assert!(
                (s.upper.length() - 1.0).abs() < 1e-12 && (s.lower.length() - 1.0).abs() < 1e-12
            );
            s
        };
        // Target at the root with equal bones: folds completely, towards the pole.
        let s = finite(solve_two_bone(a, b, c, a, DVec3::Z));
        assert_close(s.end, a, 1e-9);
        assert!(s.mid.z - a.z > 39.0);
        // Zero pole and a target on the straight chain's line.
        finite(solve_two_bone(a, b, c, a + DVec3::new(0.0, -50.0, 0.0), DVec3::ZERO));
        // Pole parallel to the target direction.
        finite(solve_two_bone(a, b, c, a + DVec3::new(0.0, -50.0, 0.0), DVec3::Y));
        // Zero-length upper bone: only the lower bone turns, towards the target.
        let s = finite(solve_two_bone(a, a, c, a + DVec3::new(80.0, 0.0, 0.0), DVec3::Z));
        assert_close(s.end, a + DVec3::new(80.0, 0.0, 0.0), 1e-9);
        // Zero-length lower bone.
        let s = finite(solve_two_bone(a, b, b, a + DVec3::new(0.0, 0.0, 40.0), DVec3::Z));
        assert_close(s.end, a + DVec3::new(0.0, 0.0, 40.0), 1e-9);
        // Everything at one point, and non-finite-free output for a NaN-free zero chain.
        finite(solve_two_bone(a, a, a, a, DVec3::ZERO));
        finite(solve_two_bone(a, a, a, a + DVec3::X, DVec3::ZERO));
    }

    fn leg_skeleton() -> Arc<Skeleton> {
        let joint = |name: &str, parent: Option<usize>, offset: DVec3| Joint {
            name: name.into(),
            parent,
            offset,
            end_site: None,
            has_translation: parent.is_none(),
        };
        Arc::new(
            Skeleton::new(vec![
                joint("Hips", None, DVec3::ZERO),
                joint("Spine", Some(0), DVec3::new(0.0, 10.0, 0.0)),
                joint("LeftUpLeg", Some(0), DVec3::new(9.0, -6.0, 0.0)),
                joint("LeftLeg", Some(2), DVec3::new(0.0, -42.0, 0.0)),
                joint("LeftFoot", Some(3), DVec3::new(0.0, -40.0, 0.0)),
                joint("LeftToe", Some(4), DVec3::new(0.0, -6.0, 13.0)),
            ])
            .unwrap(),
        )
    }

    #[test]
    fn apply_moves_only_the_chain() {
        let skeleton = leg_skeleton();
        let rotations = vec![
            DQuat::from_rotation_y(0.7) * DQuat::from_rotation_x(0.2),
            DQuat::from_rotation_z(0.3),
            DQuat::from_rotation_x(-0.4),
            DQuat::from_rotation_x(0.9),
            DQuat::from_rotation_z(0.1),
            DQuat::IDENTITY,
        ];
        let mut motion =
            Motion::new(skeleton.clone(), 1.0 / 30.0, rotations, vec![DVec3::new(5.0, 90.0, 2.0)])
                .unwrap();
        let before = pose(&motion, 0);
        let chain =
            TwoBoneChain::by_names(&skeleton, ["LeftUpLeg", "LeftLeg", "LeftFoot"]).unwrap();
        let target = DVec3::new(20.0, 12.0, 15.0);
        let foot = DQuat::from_rotation_y(0.5);
        let s = apply_two_bone_ik(
            &mut motion,
            0,
            &chain,
            target,
            DVec3::Z,
            EndOrientation::World(foot),
        );
        assert!(s.reached);
        let after = pose(&motion, 0);
        assert_close(after.positions[4], target, 1e-9);
        assert_close(after.positions[3], s.mid, 1e-9);
        assert!(after.rotations[4].angle_between(foot) < 1e-9);
        for joint in [0, 1, 2] {
            assert_close(after.positions[joint], before.positions[joint], 1e-12);
        }
        assert!(after.rotations[1].angle_between(before.rotations[1]) < 1e-12);
        assert_close(after.positions[5], target + foot * DVec3::new(0.0, -6.0, 13.0), 1e-9);
        // KeepWorld leaves the end joint's world rotation alone.
        let end_world = after.rotations[4];
        let target = DVec3::new(0.0, 20.0, 25.0);
        apply_two_bone_ik(&mut motion, 0, &chain, target, DVec3::Z, EndOrientation::KeepWorld);
        let again = pose(&motion, 0);
        assert_close(again.positions[4], target, 1e-9);
        assert!(again.rotations[4].angle_between(end_world) < 1e-9);
    }

    #[test]
    fn rejects_joints_that_are_not_a_chain() {
        let skeleton = leg_skeleton();
        assert!(matches!(
            TwoBoneChain::new(&skeleton, 2, 1, 4),
            Err(IkError::NotAChain { ancestor: 2, child: 1 })
        ));
        assert!(matches!(TwoBoneChain::new(&skeleton, 0, 3, 9), Err(IkError::OutOfRange { .. })));
        assert!(matches!(
            TwoBoneChain::by_names(&skeleton, ["LeftUpLeg", "Knee", "LeftFoot"]),
            Err(IkError::UnknownJoint(_))
        ));
        // Joints between the three are allowed: Hips -> LeftLeg -> LeftToe.
        assert!(TwoBoneChain::new(&skeleton, 0, 3, 5).is_ok());
    }
}
