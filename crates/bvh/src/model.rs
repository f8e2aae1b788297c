//! The BVH data model: joints in file order with their channels and End Sites, the exact frame
//! time and the channel values, everything needed to write the file back unchanged.

use glam::DVec3;
use mosum_motion::Axis;

use crate::lines::is_space;

/// One BVH channel: a position or rotation about one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along x, file units.
    Xposition,
    /// Translation along y, file units.
    Yposition,
    /// Translation along z, file units.
    Zposition,
    /// Rotation about x, degrees.
    Xrotation,
    /// Rotation about y, degrees.
    Yrotation,
    /// Rotation about z, degrees.
    Zrotation,
}

impl Channel {
    /// All six channels.
    pub const ALL: [Channel; 6] = [
        Channel::Xposition,
        Channel::Yposition,
        Channel::Zposition,
        Channel::Xrotation,
        Channel::Yrotation,
        Channel::Zrotation,
    ];

    /// The name as BVH writes it (`Xposition`, ..., `Zrotation`).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// The channel with this name, ignoring ASCII case; `None` for anything else.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|channel| channel.name().eq_ignore_ascii_case(name))
    }

    /// The axis the channel moves along or turns about.
    pub fn axis(self) -> Axis {
        match self {
            Channel::Xposition | Channel::Xrotation => Axis::X,
            Channel::Yposition | Channel::Yrotation => Axis::Y,
            Channel::Zposition | Channel::Zrotation => Axis::Z,
        }
    }

    /// Whether this is a rotation channel (degrees) rather than a position channel.
    pub fn is_rotation(self) -> bool {
        matches!(self, Channel::Xrotation | Channel::Yrotation | Channel::Zrotation)
    }
}

/// One joint as the file declares it.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// The name, the rest of the `ROOT`/`JOINT` line trimmed (may contain `:`, `#`, spaces).
    pub name: String,
    /// Index of the parent joint; `None` for the root.
    pub parent: Option<usize>,
    /// `OFFSET` from the parent, file units.
    pub offset: DVec3,
    /// The `CHANNELS` list in file order.
    pub channels: Vec<Channel>,
    /// The `End Site` offset, if the joint has one.
    pub end_site: Option<DVec3>,
}

impl BvhJoint {
    /// Whether the joint has at least one position channel.
    pub fn has_position_channels(&self) -> bool {
        self.channels.iter().any(|channel| !channel.is_rotation())
    }
}

/// Why a [`BvhFile`] cannot be built from the given parts.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FileError {
    /// There are no joints.
    #[error("a BVH file needs at least one joint")]
    NoJoints,
    /// Joint `index` is not in depth-first file order (the root first, each joint right after
    /// its parent's previous subtree).
    #[error("joint {index} ('{name}') is not in depth-first file order")]
    NotFileOrder {
        /// Index of the joint.
        index: usize,
        /// Its name.
        name: String,
    },
    /// A name that is empty, has leading or trailing white space, a line break, or ends in `{`.
    #[error("joint {index}: the name '{name}' cannot be written to a BVH file")]
    BadName {
        /// Index of the joint.
        index: usize,
        /// The name.
        name: String,
    },
    /// Two joints share a name.
    #[error("joints {first} and {second} are both named '{name}'")]
    DuplicateName {
        /// First index.
        first: usize,
        /// Second index.
        second: usize,
        /// The shared name.
        name: String,
    },
    /// An offset or End Site offset is NaN or infinite.
    #[error("joint {index}: offset is not finite")]
    NonFiniteOffset {
        /// Index of the joint.
        index: usize,
    },
    /// The frame time is zero, negative or not finite.
    #[error("frame time must be a positive finite number of seconds, got {0}")]
    BadFrameTime(f64),
    /// `values` does not hold `num_frames * num_channels` numbers.
    #[error("expected {expected} channel values, found {found}")]
    ValuesShape {
        /// `num_frames * num_channels`.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A channel value is NaN or infinite.
    #[error("frame {frame}, channel {channel}: value is not finite")]
    NonFiniteValue {
        /// Frame index.
        frame: usize,
        /// Channel index within the frame.
        channel: usize,
    },
}

/// A whole BVH file: hierarchy, frame time and channel values.
///
/// Invariants (checked by [`BvhFile::new`]): at least one joint; joints in depth-first file order
/// (joint 0 is the root, every parent comes before its children and each subtree is contiguous);
/// names unique and writable; offsets, frame time and values finite; frame time > 0;
/// `values` is (num_frames, num_channels) row-major, channels in joint order then each joint's
/// `CHANNELS` order.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhFile {
    joints: Vec<BvhJoint>,
    frame_time_secs: f64,
    num_frames: usize,
    num_channels: usize,
    values: Vec<f64>,
    first_channel: Vec<usize>,
}

impl BvhFile {
    /// Validates and builds a file. `num_frames` is given separately so that a file whose
    /// joints have no channels at all can still have frames.
    pub fn new(
        joints: Vec<BvhJoint>,
        frame_time_secs: f64,
        num_frames: usize,
        values: Vec<f64>,
    ) -> Result<BvhFile, FileError> {
        check_hierarchy(&joints)?;
        if !(frame_time_secs.is_finite() && frame_time_secs > 0.0) {
            return Err(FileError::BadFrameTime(frame_time_secs));
        }
        let num_channels: usize = joints.iter().map(|joint| joint.channels.len()).sum();
        let expected = num_frames.checked_mul(num_channels);
        if expected != Some(values.len()) {
            return Err(FileError::ValuesShape {
                expected: expected.unwrap_or(usize::MAX),
                found: values.len(),
            });
        }
        if let Some(index) = values.iter().position(|value| !value.is_finite()) {
            return Err(FileError::NonFiniteValue {
                frame: index / num_channels,
                channel: index % num_channels,
            });
        }
        Ok(BvhFile::new_unchecked(joints, frame_time_secs, num_frames, values))
    }

    /// Builds a file from parts the parser has already validated.
    pub(crate) fn new_unchecked(
        joints: Vec<BvhJoint>,
        frame_time_secs: f64,
        num_frames: usize,
        values: Vec<f64>,
    ) -> BvhFile {
        let mut first_channel = Vec::with_capacity(joints.len());
        let mut num_channels = 0;
        for joint in &joints {
            first_channel.push(num_channels);
            num_channels += joint.channels.len();
        }
        debug_assert_eq!(values.len(), num_frames * num_channels);
        BvhFile { joints, frame_time_secs, num_frames, num_channels, values, first_channel }
    }

    /// The joints in file order (parents first, depth-first).
    pub fn joints(&self) -> &[BvhJoint] {
        &self.joints
    }

    /// Number of joints (End Sites are not joints).
    pub fn num_joints(&self) -> usize {
        self.joints.len()
    }

    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Number of channels per frame (the sum of every joint's `CHANNELS` count).
    pub fn num_channels(&self) -> usize {
        self.num_channels
    }

    /// Seconds per frame, exactly as the file gave it.
    pub fn frame_time_secs(&self) -> f64 {
        self.frame_time_secs
    }

    /// The values of frame `index`: (num_channels,). Panics if `index >= num_frames()`.
    pub fn frame(&self, index: usize) -> &[f64] {
        assert!(index < self.num_frames, "frame {index} of {}", self.num_frames);
        &self.values[index * self.num_channels..(index + 1) * self.num_channels]
    }

    /// All values: (num_frames, num_channels), row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Index within a frame of the first channel of `joint`.
    pub fn first_channel(&self, joint: usize) -> usize {
        self.first_channel[joint]
    }

    /// The values of `joint`'s channels at `frame`, in its `CHANNELS` order.
    pub fn joint_values(&self, frame: usize, joint: usize) -> &[f64] {
        let start = self.first_channel[joint];
        &self.frame(frame)[start..start + self.joints[joint].channels.len()]
    }

    /// Index of the joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|joint| joint.name == name)
    }
}

/// Whether `name` reads back unchanged from a `JOINT name` line.
pub(crate) fn is_writable_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with(is_space)
        && !name.ends_with(is_space)
        && !name.ends_with('{')
        && !name.contains(['\n', '\r'])
}

/// Checks the hierarchy invariants of [`BvhFile`].
fn check_hierarchy(joints: &[BvhJoint]) -> Result<(), FileError> {
    if joints.is_empty() {
        return Err(FileError::NoJoints);
    }
    let mut names = std::collections::HashMap::with_capacity(joints.len());
    // The chain from the root to the previous joint: a new joint's parent must be on it.
    let mut chain: Vec<usize> = Vec::new();
    for (index, joint) in joints.iter().enumerate() {
        if !is_writable_name(&joint.name) {
            return Err(FileError::BadName { index, name: joint.name.clone() });
        }
        if let Some(first) = names.insert(joint.name.as_str(), index) {
            return Err(FileError::DuplicateName {
                first,
                second: index,
                name: joint.name.clone(),
            });
        }
        let finite = joint.offset.is_finite() && joint.end_site.is_none_or(|e| e.is_finite());
        if !finite {
            return Err(FileError::NonFiniteOffset { index });
        }
        let in_order = match joint.parent {
            None => index == 0,
            Some(parent) => {
                while chain.last().is_some_and(|&last| last != parent) {
                    chain.pop();
                }
                !chain.is_empty()
            }
        };
        if !in_order {
            return Err(FileError::NotFileOrder { index, name: joint.name.clone() });
        }
        chain.push(index);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>) -> BvhJoint {
        BvhJoint {
            name: name.into(),
            parent,
            offset: DVec3::ZERO,
            channels: vec![Channel::Zrotation],
            end_site: None,
        }
    }

    #[test]
    fn channel_names_round_trip_ignoring_case() {
        for channel in Channel::ALL {
            assert_eq!(Channel::from_name(&channel.name().to_uppercase()), Some(channel));
        }
        assert_eq!(Channel::from_name("Wrotation"), None);
    }

    #[test]
    fn constructor_checks_file_order_names_and_shape() {
        let ok =
            vec![joint("a", None), joint("b", Some(0)), joint("c", Some(1)), joint("d", Some(0))];
        let file = BvhFile::new(ok.clone(), 0.1, 2, vec![0.0; 8]).unwrap();
        assert_eq!(file.joint_values(1, 2), &[0.0]);
        let out_of_order =
            vec![joint("a", None), joint("b", Some(0)), joint("d", Some(0)), joint("c", Some(1))];
        assert!(matches!(
            BvhFile::new(out_of_order, 0.1, 0, vec![]),
            Err(FileError::NotFileOrder { index: 3, .. })
        ));
        let mut bad_name = ok.clone();
        bad_name[1].name = "b {".into();
        assert!(matches!(BvhFile::new(bad_name, 0.1, 0, vec![]), Err(FileError::BadName { .. })));
        assert!(matches!(
            BvhFile::new(ok.clone(), 0.0, 0, vec![]),
            Err(FileError::BadFrameTime(_))
        ));
        assert!(matches!(
            BvhFile::new(ok.clone(), 0.1, 1, vec![0.0; 3]),
            Err(FileError::ValuesShape { expected: 4, found: 3 })
        ));
        assert!(matches!(
            BvhFile::new(ok, 0.1, 1, vec![0.0, 1.0, f64::NAN, 0.0]),
            Err(FileError::NonFiniteValue { frame: 0, channel: 2 })
        ));
    }
}
