//! Conversion between [`BvhFile`] (Euler degrees per channel) and [`Motion`] (local quaternions
//! and translations), keeping the file's layout and choosing Euler angles continuous in time.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use glam::{DQuat, DVec3};
use mosum_motion::rotation::axis_rotation;
use mosum_motion::{Axis, Joint, Motion, MotionError, Skeleton, SkeletonError};

use crate::euler::channel_angles;
use crate::model::{BvhFile, BvhJoint, Channel, FileError, is_writable_name};

/// Why a file and a motion cannot be converted into each other.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConvertError {
    /// The file's hierarchy is not a valid skeleton.
    #[error("the hierarchy is not a valid skeleton")]
    Skeleton(#[from] SkeletonError),
    /// The frames are not a valid motion.
    #[error("the frames are not a valid motion")]
    Motion(#[from] MotionError),
    /// The converted values do not form a valid file (for example an angle overflowed).
    #[error("the converted values are not a valid BVH file")]
    File(#[from] FileError),
    /// The motion's skeleton has other joints or parents than the file.
    #[error("the motion's skeleton differs from the file's: {0}")]
    Topology(String),
}

/// Where one joint's channels sit in a frame and what they mean.
#[derive(Debug)]
struct ChannelPlan {
    /// Frame index of each rotation channel, and its axis, in `CHANNELS` order.
    rotation_slots: Vec<usize>,
    rotation_axes: Vec<Axis>,
    /// Frame index of each position channel and the component it sets.
    position_slots: Vec<(usize, usize)>,
}

fn plans(file: &BvhFile) -> Vec<ChannelPlan> {
    let mut plans = Vec::with_capacity(file.num_joints());
    for (index, joint) in file.joints().iter().enumerate() {
        let start = file.first_channel(index);
        let mut plan = ChannelPlan {
            rotation_slots: Vec::new(),
            rotation_axes: Vec::new(),
            position_slots: Vec::new(),
        };
        for (offset, channel) in joint.channels.iter().enumerate() {
            if channel.is_rotation() {
                plan.rotation_slots.push(start + offset);
                plan.rotation_axes.push(channel.axis());
            } else {
                plan.position_slots.push((start + offset, channel.axis().index()));
            }
        }
        plans.push(plan);
    }
    plans
}

impl BvhFile {
    /// The frames as a [`Motion`]: degrees become radians; a joint's rotation is the product
    /// of its rotation channels' axis rotations in listed order (`euler_to_quat` for three
    /// distinct axes); position channels give the joint's local translation and replace its
    /// offset (missing components come from the offset) and set `Joint::has_translation`; the
    /// root always has a per-frame translation (its offset when it has no position channels).
    pub fn to_motion(&self) -> Result<Motion, ConvertError> {
        let joints: Vec<Joint> = self
            .joints()
            .iter()
            .map(|joint| Joint {
                name: joint.name.clone(),
                parent: joint.parent,
                offset: joint.offset,
                end_site: joint.end_site,
                has_translation: joint.has_position_channels(),
            })
            .collect();
        let skeleton = Arc::new(Skeleton::new(joints)?);
        let plans = plans(self);
        let translated: Vec<usize> = (0..self.num_joints())
            .filter(|&j| j == 0 || self.joints()[j].has_position_channels())
            .collect();
        let mut rotations = Vec::with_capacity(self.num_frames() * self.num_joints());
        let mut translations = Vec::with_capacity(self.num_frames() * translated.len());
        for frame in 0..self.num_frames() {
            let values = self.frame(frame);
            for plan in &plans {
                let rotation = plan
                    .rotation_slots
                    .iter()
                    .zip(&plan.rotation_axes)
                    .fold(DQuat::IDENTITY, |q, (&slot, &axis)| {
                        q * axis_rotation(axis, values[slot].to_radians())
                    });
                rotations.push(rotation);
            }
            for &joint in &translated {
                let mut translation = self.joints()[joint].offset.to_array();
                for &(slot, component) in &plans[joint].position_slots {
                    translation[component] = values[slot];
                }
                translations.push(DVec3::from_array(translation));
            }
        }
        Ok(Motion::new(skeleton, self.frame_time_secs(), rotations, translations)?)
    }

    /// A file with this file's hierarchy and channel lists and the frames and frame time of
    /// `motion`, whose skeleton must have the same joint names and parents (matched by name).
    ///
    /// Euler angles are continuous in time: each frame takes, of the equivalent angle sets
    /// (the two Euler branches, +-360 degrees, the free angle at gimbal lock), the one nearest
    /// the previous frame; frame 0 is compared with this file's frame 0 (zeros without frames).
    ///
    /// Joints with fewer than three rotation channels cannot hold every rotation; they get:
    /// - one axis: the twist of the rotation about that axis (exact when the motion turns
    ///   only about it);
    /// - two axes `A B`: the Euler angles in order `A B C` (C the remaining axis) of the branch
    ///   with the smaller C angle, with C dropped (exact when the rotation is `R_A(a) R_B(b)`);
    /// - none: the rotation is lost;
    /// - a repeated axis (`Xrotation Yrotation Xrotation`): the first occurrence of each axis is
    ///   solved as above and the repeats get 0.
    ///
    /// Position channels take the motion's local translation of the joint; components the
    /// joint has no channel for, and every joint without position channels (the root
    /// included), keep the file's offset, so a per-frame translation there is lost.
    pub fn with_motion(&self, motion: &Motion) -> Result<BvhFile, ConvertError> {
        self.with_motion_copying(motion, &[])
    }

    /// Like [`BvhFile::with_motion`], but output frame `i` is a verbatim copy of this file's
    /// frame `j` wherever `copies[i] == Some(j)` (and `j` is in range): the caller asserts that
    /// the motion's frame `i` is this file's frame `j` unchanged, so the written values are the
    /// source's own numbers, bit for bit. Frames after a copy stay continuous with it.
    /// `copies` may be shorter than the motion; missing entries mean "convert".
    pub fn with_motion_copying(
        &self,
        motion: &Motion,
        copies: &[Option<usize>],
    ) -> Result<BvhFile, ConvertError> {
        let mapping = match_joints(self, motion.skeleton())?;
        let mut reference = vec![0.0; self.num_channels()];
        if self.num_frames() > 0 {
            reference.copy_from_slice(self.frame(0));
            reference.iter_mut().for_each(|value| *value = value.to_radians());
        }
        let values = frames_from_motion(self, motion, &mapping, reference, copies);
        let file = BvhFile::new(
            self.joints().to_vec(),
            motion.frame_time_secs(),
            motion.num_frames(),
            values,
        )?;
        Ok(file)
    }

    /// A file in the default layout for a motion without a source file: the root and every
    /// joint with its own translation get `Xposition Yposition Zposition Zrotation Xrotation
    /// Yrotation`, the other joints `Zrotation Xrotation Yrotation`; End Sites come from the
    /// skeleton. Joints are written depth-first (reordered if the skeleton is not); names that
    /// a BVH file cannot hold (line breaks, surrounding spaces) are cleaned up and kept unique.
    pub fn from_motion(motion: &Motion) -> BvhFile {
        let skeleton = motion.skeleton();
        let order = depth_first(skeleton);
        let mut new_index = vec![0; skeleton.num_joints()];
        for (position, &joint) in order.iter().enumerate() {
            new_index[joint] = position;
        }
        let mut used = HashSet::new();
        let joints: Vec<BvhJoint> = order
            .iter()
            .map(|&index| {
                let joint = skeleton.joint(index);
                let translated = index == 0 || joint.has_translation;
                let channels = if translated {
                    vec![
                        Channel::Xposition,
                        Channel::Yposition,
                        Channel::Zposition,
                        Channel::Zrotation,
                        Channel::Xrotation,
                        Channel::Yrotation,
                    ]
                } else {
                    vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
                };
                BvhJoint {
                    name: writable_name(&joint.name, index, &mut used),
                    parent: joint.parent.map(|parent| new_index[parent]),
                    offset: joint.offset,
                    channels,
                    end_site: joint.end_site,
                }
            })
            .collect();
        let layout = BvhFile::new_unchecked(joints, motion.frame_time_secs(), 0, Vec::new());
        let reference = vec![0.0; layout.num_channels()];
        let values = frames_from_motion(&layout, motion, &order, reference, &[]);
        debug_assert!(values.iter().all(|value| value.is_finite()));
        let (joints, num_frames) = (layout.joints().to_vec(), motion.num_frames());
        BvhFile::new_unchecked(joints, motion.frame_time_secs(), num_frames, values)
    }
}

/// Channel values (num_frames, num_channels) of `motion` in `layout`; `mapping[file joint]` is
/// the motion joint; `reference` holds the angles (radians) frame 0 should stay near.
fn frames_from_motion(
    layout: &BvhFile,
    motion: &Motion,
    mapping: &[usize],
    mut reference: Vec<f64>,
    copies: &[Option<usize>],
) -> Vec<f64> {
    let plans = plans(layout);
    let num_channels = layout.num_channels();
    let mut values = vec![0.0; motion.num_frames() * num_channels];
    let mut previous = Vec::new();
    let mut angles = Vec::new();
    for frame in 0..motion.num_frames() {
        let row = &mut values[frame * num_channels..(frame + 1) * num_channels];
        if let Some(Some(source_frame)) = copies.get(frame)
            && *source_frame < layout.num_frames()
        {
            row.copy_from_slice(layout.frame(*source_frame));
            for (r, &value) in reference.iter_mut().zip(row.iter()) {
                *r = value.to_radians();
            }
            continue;
        }
        for (joint, plan) in plans.iter().enumerate() {
            let source = mapping[joint];
            if !plan.position_slots.is_empty() {
                let translation = motion.translation(frame, source).to_array();
                for &(slot, component) in &plan.position_slots {
                    row[slot] = translation[component];
                }
            }
            if plan.rotation_slots.is_empty() {
                continue;
            }
            previous.clear();
            previous.extend(plan.rotation_slots.iter().map(|&slot| reference[slot]));
            angles.clear();
            angles.resize(plan.rotation_slots.len(), 0.0);
            let rotation = motion.rotation(frame, source);
            channel_angles(&plan.rotation_axes, rotation, &previous, &mut angles);
            for (&slot, &angle) in plan.rotation_slots.iter().zip(&angles) {
                reference[slot] = angle;
                row[slot] = angle.to_degrees();
            }
        }
    }
    values
}

/// For each file joint, the motion joint with the same name; errors unless the parents agree.
fn match_joints(file: &BvhFile, skeleton: &Skeleton) -> Result<Vec<usize>, ConvertError> {
    if file.num_joints() != skeleton.num_joints() {
        return Err(ConvertError::Topology(format!(
            "the file has {} joints, the motion {}",
            file.num_joints(),
            skeleton.num_joints()
        )));
    }
    let by_name: HashMap<&str, usize> =
        skeleton.joints().iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
    let mut mapping = Vec::with_capacity(file.num_joints());
    for joint in file.joints() {
        let Some(&index) = by_name.get(joint.name.as_str()) else {
            return Err(ConvertError::Topology(format!("no joint '{}' in the motion", joint.name)));
        };
        let parent_matches = match (joint.parent, skeleton.parent(index)) {
            (None, None) => true,
            (Some(file_parent), Some(motion_parent)) => mapping[file_parent] == motion_parent,
            _ => false,
        };
        if !parent_matches {
            return Err(ConvertError::Topology(format!(
                "joint '{}' has another parent in the motion",
                joint.name
            )));
        }
        mapping.push(index);
    }
    Ok(mapping)
}

/// Joint indices of `skeleton` in depth-first order, children in their listed order.
fn depth_first(skeleton: &Skeleton) -> Vec<usize> {
    let mut order = Vec::with_capacity(skeleton.num_joints());
    let mut pending = vec![0];
    while let Some(joint) = pending.pop() {
        order.push(joint);
        pending.extend(skeleton.children(joint).iter().rev());
    }
    order
}

/// `name` made writable in a BVH file and unique among `used`.
fn writable_name(name: &str, index: usize, used: &mut HashSet<String>) -> String {
    let mut clean: String =
        name.chars().map(|c| if c == '\n' || c == '\r' { ' ' } else { c }).collect();
    clean = clean.trim_matches(crate::lines::is_space).trim_end_matches('{').to_string();
    clean = clean.trim_matches(crate::lines::is_space).to_string();
    if !is_writable_name(&clean) {
        clean = format!("joint{index}");
    }
    let mut candidate = clean.clone();
    let mut suffix = 1;
    while used.contains(&candidate) {
        candidate = format!("{clean}_{suffix}");
        suffix += 1;
    }
    used.insert(candidate.clone());
    candidate
}
