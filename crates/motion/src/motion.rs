//! A motion clip: per-frame local joint rotations and translations on a shared [`Skeleton`], with
//! an exact frame time.

use std::sync::Arc;

use glam::{DQuat, DVec3};

use crate::rotation::continuous;
use crate::skeleton::Skeleton;

/// Why a set of arrays is not a valid motion.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The frame time is zero, negative, NaN or infinite.
    #[error("frame time must be a positive finite number of seconds, got {0}")]
    BadFrameTime(f64),
    /// An array has the wrong length for the number of frames and joints.
    #[error("{what}: expected {expected} values, found {found}")]
    Shape {
        /// Which array.
        what: &'static str,
        /// Length implied by the frame and joint counts.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A value is NaN or infinite, or a rotation has zero length.
    #[error("frame {frame}, joint {joint}: {what} is not finite")]
    NonFinite {
        /// Frame index.
        frame: usize,
        /// Joint index.
        joint: usize,
        /// Which quantity.
        what: &'static str,
    },
}

/// A clip of `num_frames` poses of one skeleton.
///
/// Storage (row-major by frame):
/// - `rotations`: (num_frames, num_joints) local rotations, unit quaternions, each joint's sequence
///   kept on one hemisphere (consecutive quaternions have a non-negative dot product);
/// - `translations`: (num_frames, num_translated) local translations, file units, for the joints
///   in [`Motion::translated_joints`] (the root first, then every joint with its own translation);
///   every other joint uses its rest offset.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    skeleton: Arc<Skeleton>,
    frame_time_secs: f64,
    num_frames: usize,
    rotations: Vec<DQuat>,
    translations: Vec<DVec3>,
    translated: Vec<usize>,
    slot_of: Vec<Option<usize>>,
}

/// The joints that carry a per-frame translation: the root, then those with `has_translation`.
fn translated_joints(skeleton: &Skeleton) -> Vec<usize> {
    (0..skeleton.num_joints()).filter(|&j| j == 0 || skeleton.joint(j).has_translation).collect()
}

impl Motion {
    /// Builds a motion, checking shapes and values and normalizing the quaternions.
    ///
    /// `rotations`: (num_frames, num_joints); `translations`: (num_frames, num_translated) for
    /// the joints that [`Motion::translated_joints`] will report (root first).
    pub fn new(
        skeleton: Arc<Skeleton>,
        frame_time_secs: f64,
        mut rotations: Vec<DQuat>,
        translations: Vec<DVec3>,
    ) -> Result<Motion, MotionError> {
        if !(frame_time_secs.is_finite() && frame_time_secs > 0.0) {
            return Err(MotionError::BadFrameTime(frame_time_secs));
        }
        let num_joints = skeleton.num_joints();
        let translated = translated_joints(&skeleton);
        if rotations.len() % num_joints != 0 {
            return Err(MotionError::Shape {
                what: "rotations",
                expected: rotations.len().div_ceil(num_joints) * num_joints,
                found: rotations.len(),
            });
        }
        let num_frames = rotations.len() / num_joints;
        if translations.len() != num_frames * translated.len() {
            return Err(MotionError::Shape {
                what: "translations",
                expected: num_frames * translated.len(),
                found: translations.len(),
            });
        }
        for (index, q) in rotations.iter_mut().enumerate() {
            let length = q.length();
            if !(q.is_finite() && length > 1e-12) {
                return Err(MotionError::NonFinite {
                    frame: index / num_joints,
                    joint: index % num_joints,
                    what: "rotation",
                });
            }
            *q /= length;
        }
        for frame in 1..num_frames {
            for joint in 0..num_joints {
                let previous = rotations[(frame - 1) * num_joints + joint];
                let current = &mut rotations[frame * num_joints + joint];
                *current = continuous(previous, *current);
            }
        }
        for (index, t) in translations.iter().enumerate() {
            if !t.is_finite() {
                return Err(MotionError::NonFinite {
                    frame: index / translated.len(),
                    joint: translated[index % translated.len()],
                    what: "translation",
                });
            }
        }
        let mut slot_of = vec![None; num_joints];
        for (slot, &joint) in translated.iter().enumerate() {
            slot_of[joint] = Some(slot);
        }
        Ok(Motion {
            skeleton,
            frame_time_secs,
            num_frames,
            rotations,
            translations,
            translated,
            slot_of,
        })
    }

    /// A motion of `num_frames` copies of the rest pose (identity rotations, rest offsets, root at
    /// its offset).
    pub fn rest(skeleton: Arc<Skeleton>, frame_time_secs: f64, num_frames: usize) -> Motion {
        let translated = translated_joints(&skeleton);
        let rotations = vec![DQuat::IDENTITY; num_frames * skeleton.num_joints()];
        let pose: Vec<DVec3> = translated.iter().map(|&j| skeleton.joint(j).offset).collect();
        let translations = pose.repeat(num_frames);
        let frame_time = if frame_time_secs.is_finite() && frame_time_secs > 0.0 {
            frame_time_secs
        } else {
            1.0 / 30.0
        };
        match Motion::new(skeleton, frame_time, rotations, translations) {
            Ok(motion) => motion,
            Err(_) => unreachable!("the rest pose is finite and correctly shaped"),
        }
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The shared skeleton handle.
    pub fn skeleton_arc(&self) -> &Arc<Skeleton> {
        &self.skeleton
    }

    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Number of joints.
    pub fn num_joints(&self) -> usize {
        self.skeleton.num_joints()
    }

    /// Seconds per frame, exactly as the source gave it.
    pub fn frame_time_secs(&self) -> f64 {
        self.frame_time_secs
    }

    /// Frames per second (1 / frame time).
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time_secs
    }

    /// Duration in seconds: num_frames * frame time.
    pub fn duration_secs(&self) -> f64 {
        self.num_frames as f64 * self.frame_time_secs
    }

    /// Joints with a per-frame translation, root first.
    pub fn translated_joints(&self) -> &[usize] {
        &self.translated
    }

    /// Local rotation of `joint` at `frame`.
    pub fn rotation(&self, frame: usize, joint: usize) -> DQuat {
        self.rotations[frame * self.num_joints() + joint]
    }

    /// Local rotations of every joint at `frame`; shape (num_joints,).
    pub fn frame_rotations(&self, frame: usize) -> &[DQuat] {
        let n = self.num_joints();
        &self.rotations[frame * n..(frame + 1) * n]
    }

    /// All rotations, (num_frames, num_joints) row-major.
    pub fn rotations(&self) -> &[DQuat] {
        &self.rotations
    }

    /// All stored translations, (num_frames, num_translated) row-major.
    pub fn translations(&self) -> &[DVec3] {
        &self.translations
    }

    /// Local translation of `joint` at `frame`: the stored one, or the rest offset.
    pub fn translation(&self, frame: usize, joint: usize) -> DVec3 {
        match self.slot_of[joint] {
            Some(slot) => self.translations[frame * self.translated.len() + slot],
            None => self.skeleton.joint(joint).offset,
        }
    }

    /// Root position at `frame` (the root's local translation).
    pub fn root_position(&self, frame: usize) -> DVec3 {
        self.translations[frame * self.translated.len()]
    }

    /// Sets the local rotation of `joint` at `frame` (normalized; kept as given, not re-signed).
    pub fn set_rotation(&mut self, frame: usize, joint: usize, rotation: DQuat) {
        let n = self.num_joints();
        self.rotations[frame * n + joint] = rotation.normalize();
    }

    /// Sets the translation of a translated joint at `frame`; ignored for joints that use their
    /// rest offset. Returns whether it was stored.
    pub fn set_translation(&mut self, frame: usize, joint: usize, translation: DVec3) -> bool {
        match self.slot_of[joint] {
            Some(slot) => {
                self.translations[frame * self.translated.len() + slot] = translation;
                true
            }
            None => false,
        }
    }

    /// Sets the root position at `frame`.
    pub fn set_root_position(&mut self, frame: usize, position: DVec3) {
        self.translations[frame * self.translated.len()] = position;
    }

    /// Overwrites this motion's frames from `start` on with `other`'s frames exactly as stored
    /// (no renormalization: they are a motion's, so normalized already), as many as both have;
    /// nothing when the skeletons' joint or translated-joint counts differ. Returns how many
    /// frames were written.
    pub fn overwrite_frames(&mut self, start: usize, other: &Motion) -> usize {
        let (n, t) = (self.num_joints(), self.translated.len());
        if other.num_joints() != n || other.translated.len() != t || start >= self.num_frames {
            return 0;
        }
        let frames = other.num_frames.min(self.num_frames - start);
        self.rotations[start * n..(start + frames) * n]
            .copy_from_slice(&other.rotations[..frames * n]);
        self.translations[start * t..(start + frames) * t]
            .copy_from_slice(&other.translations[..frames * t]);
        frames
    }

    /// A new motion made of the given source frames, in the given order (repeats allowed).
    /// Panics if an index is out of range.
    pub fn select_frames(&self, frames: &[usize]) -> Motion {
        let n = self.num_joints();
        let t = self.translated.len();
        let mut rotations = Vec::with_capacity(frames.len() * n);
        let mut translations = Vec::with_capacity(frames.len() * t);
        for &frame in frames {
            rotations.extend_from_slice(&self.rotations[frame * n..(frame + 1) * n]);
            translations.extend_from_slice(&self.translations[frame * t..(frame + 1) * t]);
        }
        self.with_frames(rotations, translations)
    }

    /// A motion on the same skeleton and frame time from already validated-shape arrays.
    fn with_frames(&self, mut rotations: Vec<DQuat>, translations: Vec<DVec3>) -> Motion {
        let n = self.num_joints();
        let num_frames = rotations.len() / n;
        for frame in 1..num_frames {
            for joint in 0..n {
                let previous = rotations[(frame - 1) * n + joint];
                rotations[frame * n + joint] = continuous(previous, rotations[frame * n + joint]);
            }
        }
        Motion {
            skeleton: Arc::clone(&self.skeleton),
            frame_time_secs: self.frame_time_secs,
            num_frames,
            rotations,
            translations,
            translated: self.translated.clone(),
            slot_of: self.slot_of.clone(),
        }
    }

    /// The same frames with another frame time (the motion plays faster or slower).
    pub fn with_frame_time(&self, frame_time_secs: f64) -> Result<Motion, MotionError> {
        Motion::new(
            Arc::clone(&self.skeleton),
            frame_time_secs,
            self.rotations.clone(),
            self.translations.clone(),
        )
    }

    /// Builds a motion on this motion's skeleton and frame time from per-frame poses produced
    /// by `pose(frame) -> (rotations: (num_joints,), translations: (num_translated,))`.
    pub fn from_fn(
        &self,
        num_frames: usize,
        mut pose: impl FnMut(usize, &mut [DQuat], &mut [DVec3]),
    ) -> Result<Motion, MotionError> {
        let n = self.num_joints();
        let t = self.translated.len();
        let mut rotations = vec![DQuat::IDENTITY; num_frames * n];
        let mut translations = vec![DVec3::ZERO; num_frames * t];
        for frame in 0..num_frames {
            pose(
                frame,
                &mut rotations[frame * n..(frame + 1) * n],
                &mut translations[frame * t..(frame + 1) * t],
            );
        }
        Motion::new(Arc::clone(&self.skeleton), self.frame_time_secs, rotations, translations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    pub(crate) fn two_joint_skeleton() -> Arc<Skeleton> {
        Arc::new(
            Skeleton::new(vec![
                Joint {
                    name: "root".into(),
                    parent: None,
                    offset: DVec3::ZERO,
                    end_site: None,
                    has_translation: true,
                },
                Joint {
                    name: "child".into(),
                    parent: Some(0),
                    offset: DVec3::new(0.0, 1.0, 0.0),
                    end_site: Some(DVec3::new(0.0, 0.5, 0.0)),
                    has_translation: false,
                },
            ])
            .unwrap(),
        )
    }

    #[test]
    fn overwriting_frames_copies_them_exactly_and_only_where_both_have_them() {
        let demo = crate::demo::demo(&crate::demo::DemoConfig::default()).motion;
        let mut target = demo.select_frames(&(0..10).collect::<Vec<_>>());
        let head = demo.select_frames(&(100..104).collect::<Vec<_>>());
        assert_eq!(target.overwrite_frames(8, &head), 2, "two frames left from 8");
        assert_eq!(target.frame_rotations(8), head.frame_rotations(0));
        assert_eq!(target.frame_rotations(9), head.frame_rotations(1));
        assert_eq!(target.root_position(9), head.root_position(1));
        assert_eq!(target.frame_rotations(7), demo.frame_rotations(7));
        assert_eq!(target.overwrite_frames(10, &head), 0);
    }

    #[test]
    fn validates_shapes_and_values() {
        let skeleton = two_joint_skeleton();
        let ok = Motion::new(skeleton.clone(), 0.5, vec![DQuat::IDENTITY; 4], vec![DVec3::ZERO; 2])
            .unwrap();
        assert_eq!(ok.num_frames(), 2);
        assert_eq!(ok.translation(1, 1), DVec3::new(0.0, 1.0, 0.0));
        assert!(matches!(
            Motion::new(skeleton.clone(), 0.0, vec![], vec![]),
            Err(MotionError::BadFrameTime(_))
        ));
        assert!(matches!(
            Motion::new(skeleton.clone(), 0.1, vec![DQuat::IDENTITY; 4], vec![DVec3::ZERO; 3]),
            Err(MotionError::Shape { what: "translations", .. })
        ));
        let mut nan = vec![DQuat::IDENTITY; 2];
        nan[1].x = f64::NAN;
        assert!(matches!(
            Motion::new(skeleton, 0.1, nan, vec![DVec3::ZERO]),
            Err(MotionError::NonFinite { frame: 0, joint: 1, .. })
        ));
    }

    #[test]
    fn keeps_quaternions_on_one_hemisphere() {
        let skeleton = two_joint_skeleton();
        let q = DQuat::from_rotation_y(0.3);
        let motion =
            Motion::new(skeleton, 0.1, vec![q, q, -q, -q], vec![DVec3::ZERO, DVec3::ZERO]).unwrap();
        assert!(motion.rotation(1, 0).dot(motion.rotation(0, 0)) > 0.0);
        assert!(motion.rotation(1, 1).dot(motion.rotation(0, 1)) > 0.0);
    }

    #[test]
    fn select_frames_repeats_and_reorders() {
        let skeleton = two_joint_skeleton();
        let motion = Motion::new(
            skeleton,
            0.1,
            vec![DQuat::IDENTITY; 6],
            vec![DVec3::X, DVec3::Y, DVec3::Z],
        )
        .unwrap();
        let picked = motion.select_frames(&[2, 0, 0]);
        assert_eq!(picked.num_frames(), 3);
        assert_eq!(picked.root_position(0), DVec3::Z);
        assert_eq!(picked.root_position(2), DVec3::X);
        assert_eq!(picked.frame_time_secs(), 0.1);
    }
}
