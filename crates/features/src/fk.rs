//! Forward kinematics ([`mosum_motion::for_each_pose`]) into one flat buffer: world positions
//! of every joint at every frame, the input of body-frame detection, foot detection and
//! contact labels.

use std::sync::Arc;

use glam::DVec3;
use mosum_motion::{Motion, for_each_pose};

/// World positions of all joints at all frames; (num_frames, num_joints) row-major, file units.
#[derive(Clone, Debug)]
pub(crate) struct WorldPositions {
    pub(crate) num_frames: usize,
    pub(crate) num_joints: usize,
    pub(crate) positions: Vec<DVec3>,
    /// World position of each joint's End Site (the joint position when it has none);
    /// (num_frames, num_joints).
    pub(crate) tips: Vec<DVec3>,
}

impl WorldPositions {
    /// Runs forward kinematics over the whole motion.
    pub(crate) fn compute(motion: &Motion) -> WorldPositions {
        let num_frames = motion.num_frames();
        let num_joints = motion.num_joints();
        let skeleton = motion.skeleton();
        let mut positions = Vec::with_capacity(num_frames * num_joints);
        let mut tips = Vec::with_capacity(num_frames * num_joints);
        for_each_pose(motion, |_, world| {
            positions.extend_from_slice(&world.positions);
            tips.extend(world.positions.iter().zip(&world.rotations).enumerate().map(
                |(joint, (&position, &rotation))| match skeleton.joint(joint).end_site {
                    Some(offset) => position + rotation * offset,
                    None => position,
                },
            ));
        });
        WorldPositions { num_frames, num_joints, positions, tips }
    }

    /// Like [`WorldPositions::compute`], but a clip without frames gives its rest pose as one
    /// frame, so that the body frame and the feet can still be found.
    pub(crate) fn compute_or_rest(motion: &Motion) -> WorldPositions {
        if motion.num_frames() > 0 {
            return WorldPositions::compute(motion);
        }
        let rest = Motion::rest(Arc::clone(motion.skeleton_arc()), motion.frame_time_secs(), 1);
        WorldPositions::compute(&rest)
    }

    /// Position of `joint` at `frame`.
    pub(crate) fn at(&self, frame: usize, joint: usize) -> DVec3 {
        self.positions[frame * self.num_joints + joint]
    }

    /// Joint positions of one frame; (num_joints,).
    pub(crate) fn frame(&self, frame: usize) -> &[DVec3] {
        &self.positions[frame * self.num_joints..(frame + 1) * self.num_joints]
    }

    /// End Site (or joint) positions of one frame; (num_joints,).
    pub(crate) fn frame_tips(&self, frame: usize) -> &[DVec3] {
        &self.tips[frame * self.num_joints..(frame + 1) * self.num_joints]
    }

    /// At most `max` frame indices spread evenly over the clip (all frames when fewer).
    pub(crate) fn sample_frames(&self, max: usize) -> impl Iterator<Item = usize> + '_ {
        let step = self.num_frames.div_ceil(max.max(1)).max(1);
        (0..self.num_frames).step_by(step)
    }
}

/// The `fraction` quantile (0..=1) of `values` by nearest rank; `None` when empty. Reorders
/// `values`.
pub(crate) fn quantile(values: &mut [f64], fraction: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let rank = ((values.len() - 1) as f64 * fraction.clamp(0.0, 1.0)).round() as usize;
    let (_, value, _) = values.select_nth_unstable_by(rank, f64::total_cmp);
    Some(*value)
}
