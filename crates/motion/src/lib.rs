//! The motion data model of mosum: a validated [`Skeleton`], a [`Motion`] of local joint rotations
//! (unit quaternions, f64) and translations with an exact frame time, Euler conversions for every
//! BVH rotation order, forward kinematics and frame-rate resampling.
//!
//! Conventions (see `docs/conventions.md`): lengths are in the units of the source file, angles are
//! radians, rotations act on column vectors (`v_parent = R * v_local`), and a joint's local
//! transform is `T(translation) * R(rotation)`.
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod demo;
pub mod ik;
pub mod kinematics;
pub mod motion;
pub mod resample;
pub mod rotation;
pub mod skeleton;

pub use glam::{DMat3, DQuat, DVec3};
pub use ik::{
    BendHint, EndOrientation, IkError, TwoBoneChain, TwoBoneSolution, apply_two_bone_ik,
    soft_target, solve_two_bone, solve_two_bone_with,
};
pub use kinematics::{Pose, for_each_pose, pose_into, world_positions, world_positions_all};
pub use motion::{Motion, MotionError};
pub use rotation::{Axis, EulerOrder, euler_to_quat, quat_to_euler};
pub use skeleton::{Joint, Skeleton, SkeletonError};
