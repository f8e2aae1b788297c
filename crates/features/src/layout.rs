//! Channel layout of a feature row: which channels hold the root, each joint's rotation, the
//! joint translations and the foot contacts.
//!
//! One row (frame) is, in this order:
//!
//! | group | channels | content |
//! |---|---|---|
//! | root | 4 | velocity on the floor plane in the heading frame of this frame, from this frame to the next (body heights per frame, 2); yaw rate to the next frame (radians per frame); root height above the floor (body heights) |
//! | rotations | 6 per joint, joints in skeleton order | 6-D rotation (first two matrix columns, [`crate::rotation6d`]); the root's relative to its heading |
//! | translations | 3 per non-root joint with its own translation | local translation, body heights |
//! | contacts | 1 per foot joint, [`crate::FootJoints`] order | 1 = touching, 0 = not |
//!
//! The last frame has no next frame; its velocity and yaw rate repeat the previous frame's.

use std::ops::Range;

use serde::{Deserialize, Serialize};

/// Channels of the root group.
pub const ROOT_CHANNELS: usize = 4;

/// A group of channels that is normalized together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ChannelGroup {
    /// Root velocity (2), yaw rate, height.
    Root,
    /// 6-D rotations of all joints.
    Rotations,
    /// Local translations of non-root joints that have their own.
    Translations,
    /// Foot contacts.
    Contacts,
}

impl ChannelGroup {
    /// All groups, in row order.
    pub const ALL: [ChannelGroup; 4] = [
        ChannelGroup::Root,
        ChannelGroup::Rotations,
        ChannelGroup::Translations,
        ChannelGroup::Contacts,
    ];
}

/// Where each quantity lives in a feature row.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChannelLayout {
    num_joints: usize,
    translated: Vec<usize>,
    feet: Vec<usize>,
    translation_slot: Vec<Option<usize>>,
}

impl ChannelLayout {
    /// The layout for `num_joints` joints, the non-root joints with their own translation
    /// (`translated`, in skeleton order) and the foot joints (contact order). Indices at or
    /// beyond `num_joints`, and the root in `translated`, are ignored.
    pub fn new(num_joints: usize, translated: &[usize], feet: &[usize]) -> ChannelLayout {
        let translated: Vec<usize> =
            translated.iter().copied().filter(|&j| j > 0 && j < num_joints).collect();
        let feet: Vec<usize> = feet.iter().copied().filter(|&j| j < num_joints).collect();
        let mut translation_slot = vec![None; num_joints];
        for (slot, &joint) in translated.iter().enumerate() {
            translation_slot[joint] = Some(slot);
        }
        ChannelLayout { num_joints, translated, feet, translation_slot }
    }

    /// Channels per row.
    pub fn num_channels(&self) -> usize {
        self.group_range(ChannelGroup::Contacts).end
    }

    /// Number of joints (6-D rotation blocks).
    pub fn num_joints(&self) -> usize {
        self.num_joints
    }

    /// Non-root joints with translation channels, in channel order.
    pub fn translated_joints(&self) -> &[usize] {
        &self.translated
    }

    /// Foot joints, in contact-channel order.
    pub fn foot_joints(&self) -> &[usize] {
        &self.feet
    }

    /// The channels of a group.
    pub fn group_range(&self, group: ChannelGroup) -> Range<usize> {
        let rotations = ROOT_CHANNELS + 6 * self.num_joints;
        let translations = rotations + 3 * self.translated.len();
        match group {
            ChannelGroup::Root => 0..ROOT_CHANNELS,
            ChannelGroup::Rotations => ROOT_CHANNELS..rotations,
            ChannelGroup::Translations => rotations..translations,
            ChannelGroup::Contacts => translations..translations + self.feet.len(),
        }
    }

    /// The group a channel belongs to; `None` past the end.
    pub fn group_of(&self, channel: usize) -> Option<ChannelGroup> {
        ChannelGroup::ALL.into_iter().find(|&g| self.group_range(g).contains(&channel))
    }

    /// Root velocity on the floor plane in the heading frame (2 channels).
    pub fn root_velocity(&self) -> Range<usize> {
        0..2
    }

    /// Yaw rate (radians per frame).
    pub fn yaw_rate(&self) -> usize {
        2
    }

    /// Root height above the floor (body heights).
    pub fn root_height(&self) -> usize {
        3
    }

    /// The 6 rotation channels of `joint`. Panics if `joint` is out of range.
    pub fn rotation(&self, joint: usize) -> Range<usize> {
        assert!(joint < self.num_joints, "joint {joint} out of range");
        let start = ROOT_CHANNELS + 6 * joint;
        start..start + 6
    }

    /// The 3 translation channels of `joint`, if it has its own translation (never the root).
    pub fn translation(&self, joint: usize) -> Option<Range<usize>> {
        let slot = (*self.translation_slot.get(joint)?)?;
        let start = self.group_range(ChannelGroup::Translations).start + 3 * slot;
        Some(start..start + 3)
    }

    /// The contact channel of the `foot`-th foot joint. Panics if out of range.
    pub fn contact(&self, foot: usize) -> usize {
        assert!(foot < self.feet.len(), "foot {foot} out of range");
        self.group_range(ChannelGroup::Contacts).start + foot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_tile_the_row() {
        let layout = ChannelLayout::new(5, &[0, 2, 9], &[3, 4]);
        assert_eq!(layout.translated_joints(), &[2]);
        assert_eq!(layout.num_channels(), 4 + 30 + 3 + 2);
        let mut next = 0;
        for group in ChannelGroup::ALL {
            let range = layout.group_range(group);
            assert_eq!(range.start, next);
            next = range.end;
        }
        assert_eq!(layout.rotation(1), 10..16);
        assert_eq!(layout.translation(2), Some(34..37));
        assert_eq!(layout.translation(1), None);
        assert_eq!(layout.contact(1), 38);
        assert_eq!(layout.group_of(37), Some(ChannelGroup::Contacts));
        assert_eq!(layout.group_of(39), None);
    }
}
