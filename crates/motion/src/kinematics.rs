//! Forward kinematics: local joint transforms to world positions and rotations.
//!
//! `world_rotation[j] = world_rotation[parent] * local_rotation[j]` and
//! `world_position[j] = world_position[parent] + world_rotation[parent] * local_translation[j]`;
//! the root's world transform is its local one.

use glam::{DQuat, DVec3};

use crate::motion::Motion;

/// World transforms of every joint at one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// World positions, (num_joints,), file units.
    pub positions: Vec<DVec3>,
    /// World rotations, (num_joints,).
    pub rotations: Vec<DQuat>,
}

impl Pose {
    /// A pose without joints, to be filled by [`pose_into`] (whose buffers it then reuses).
    pub fn empty() -> Pose {
        Pose { positions: Vec::new(), rotations: Vec::new() }
    }

    /// World position of `joint`'s End Site, if it has one.
    pub fn end_site(&self, motion: &Motion, joint: usize) -> Option<DVec3> {
        let offset = motion.skeleton().joint(joint).end_site?;
        Some(self.positions[joint] + self.rotations[joint] * offset)
    }
}

/// World transforms of every joint at `frame`.
pub fn pose(motion: &Motion, frame: usize) -> Pose {
    let mut out = Pose::empty();
    pose_into(motion, frame, &mut out);
    out
}

/// [`pose`] into `out`, reusing its buffers: per-frame passes over long clips spent about a
/// quarter of their forward kinematics allocating two vectors a frame (*measured here*: 2,192
/// frames of 43 joints, 2.2 -> 1.7 ms a pass).
pub fn pose_into(motion: &Motion, frame: usize, out: &mut Pose) {
    let n = motion.num_joints();
    let skeleton = motion.skeleton();
    out.positions.resize(n, DVec3::ZERO);
    out.rotations.resize(n, DQuat::IDENTITY);
    let Pose { positions, rotations } = out;
    for joint in 0..n {
        let local_rotation = motion.rotation(frame, joint);
        let local_translation = motion.translation(frame, joint);
        match skeleton.parent(joint) {
            None => {
                positions[joint] = local_translation;
                rotations[joint] = local_rotation;
            }
            Some(parent) => {
                let parent_rotation = rotations[parent];
                positions[joint] = positions[parent] + parent_rotation * local_translation;
                rotations[joint] = parent_rotation * local_rotation;
            }
        }
    }
}

/// Forward kinematics over every frame in order: `visit(frame, pose)` with one pose reused
/// from frame to frame.
pub fn for_each_pose(motion: &Motion, mut visit: impl FnMut(usize, &Pose)) {
    let mut world = Pose::empty();
    for frame in 0..motion.num_frames() {
        pose_into(motion, frame, &mut world);
        visit(frame, &world);
    }
}

/// World positions of every joint at `frame`; shape (num_joints,), file units.
pub fn world_positions(motion: &Motion, frame: usize) -> Vec<DVec3> {
    pose(motion, frame).positions
}

/// World positions of every joint at every frame; shape (num_frames, num_joints) row-major.
pub fn world_positions_all(motion: &Motion) -> Vec<DVec3> {
    let mut all = Vec::with_capacity(motion.num_frames() * motion.num_joints());
    for_each_pose(motion, |_, world| all.extend_from_slice(&world.positions));
    all
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::skeleton::{Joint, Skeleton};

    #[test]
    fn chain_rotates_children_about_parents() {
        // root at (1,0,0) -> a (offset +y 1) -> b (offset +y 1, End Site +y 0.5).
        let skeleton = Arc::new(
            Skeleton::new(vec![
                Joint {
                    name: "root".into(),
                    parent: None,
                    offset: DVec3::ZERO,
                    end_site: None,
                    has_translation: true,
                },
                Joint {
                    name: "a".into(),
                    parent: Some(0),
                    offset: DVec3::Y,
                    end_site: None,
                    has_translation: false,
                },
                Joint {
                    name: "b".into(),
                    parent: Some(1),
                    offset: DVec3::Y,
                    end_site: Some(DVec3::new(0.0, 0.5, 0.0)),
                    has_translation: false,
                },
            ])
            .unwrap(),
        );
        let quarter = std::f64::consts::FRAC_PI_2;
        // Root turns 90 deg about z (y -> -x), joint a another 90 deg about z.
        let rotations =
            vec![DQuat::from_rotation_z(quarter), DQuat::from_rotation_z(quarter), DQuat::IDENTITY];
        let motion =
            Motion::new(skeleton, 1.0 / 30.0, rotations, vec![DVec3::new(1.0, 0.0, 0.0)]).unwrap();
        let pose = pose(&motion, 0);
        let expect =
            [DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0)];
        for (got, want) in pose.positions.iter().zip(expect) {
            assert!((*got - want).length() < 1e-12, "{got} vs {want}");
        }
        let tip = pose.end_site(&motion, 2).unwrap();
        assert!((tip - DVec3::new(0.0, -1.5, 0.0)).length() < 1e-12);
    }

    #[test]
    fn the_reused_pose_of_every_frame_is_each_frame_own() {
        let motion = crate::demo::demo(&crate::demo::DemoConfig::default()).motion;
        let mut frames = 0;
        for_each_pose(&motion, |frame, world| {
            assert_eq!(*world, pose(&motion, frame), "frame {frame}");
            frames += 1;
        });
        assert_eq!(frames, motion.num_frames());
        // A buffer filled for a larger skeleton is cut to this one.
        let mut reused = Pose {
            positions: vec![DVec3::ONE; 100],
            rotations: vec![DQuat::from_rotation_x(1.0); 100],
        };
        pose_into(&motion, 3, &mut reused);
        assert_eq!(reused, pose(&motion, 3));
        assert_eq!(world_positions_all(&motion).len(), motion.num_frames() * motion.num_joints());
    }
}
