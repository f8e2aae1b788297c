//! Decoding a [`FeatureMatrix`] (encoded or synthesized) back into a [`Motion`]: Gram-Schmidt
//! of the 6-D rotations, the root path integrated from the start position and heading.

use std::sync::Arc;

use glam::DVec3;
use mosum_motion::Motion;

use crate::body::rotate_plane;
use crate::contacts::Contacts;
use crate::error::FeatureError;
use crate::matrix::FeatureMatrix;
use crate::rotation6d::from_6d;

/// The root's floor position and heading, integrated frame by frame. Encoder and decoder run
/// the same arithmetic, so the encoder can correct for rounding in closed loop.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RootPath {
    /// Floor-plane position, file units.
    pub(crate) plane: [f64; 2],
    /// Heading, radians.
    pub(crate) heading: f64,
}

impl RootPath {
    pub(crate) fn new(plane: [f64; 2], heading: f64) -> RootPath {
        RootPath { plane, heading }
    }

    /// Moves by `velocity` (body heights, in the current heading frame) and turns by
    /// `yaw_rate` radians.
    pub(crate) fn step(&mut self, velocity: [f64; 2], yaw_rate: f64, body_height: f64) {
        let world =
            rotate_plane([velocity[0] * body_height, velocity[1] * body_height], self.heading);
        self.plane = [self.plane[0] + world[0], self.plane[1] + world[1]];
        self.heading += yaw_rate;
    }
}

/// Decodes features into a motion on the matrix's skeleton and frame time.
///
/// Rotations: Gram-Schmidt of each 6-D block (values need not be on the manifold); the root's is
/// composed with the integrated heading. Root: floor position and heading integrated from
/// [`crate::FeatureMeta::start_plane`] and `start_heading` with frame t's velocity and yaw rate
/// taking frame t to t + 1; height from the height channel. Other translations from their
/// channels. Errors on NaN or infinite values.
pub fn decode(features: &FeatureMatrix) -> Result<Motion, FeatureError> {
    if let Some(index) = features.data().iter().position(|v| !v.is_finite()) {
        let channels = features.num_channels().max(1);
        return Err(FeatureError::NonFinite { frame: index / channels, channel: index % channels });
    }
    let meta = features.meta();
    let layout = features.layout();
    let norm = features.normalization();
    let body = &meta.body;
    let num_frames = features.num_frames();
    let num_joints = layout.num_joints();
    let translated = layout.translated_joints();
    let mut rotations = Vec::with_capacity(num_frames * num_joints);
    let mut translations = Vec::with_capacity(num_frames * (1 + translated.len()));
    let mut path = RootPath::new(meta.start_plane, meta.start_heading);
    let raw =
        |frame: usize, channel: usize| norm.denormalize(channel, features.value(frame, channel));
    for frame in 0..num_frames {
        for joint in 0..num_joints {
            let mut block = [0.0; 6];
            for (value, channel) in block.iter_mut().zip(layout.rotation(joint)) {
                *value = raw(frame, channel);
            }
            let mut rotation = from_6d(block);
            if joint == 0 {
                rotation = body.yaw_rotation(path.heading) * rotation;
            }
            rotations.push(rotation);
        }
        let height = raw(frame, layout.root_height()) * body.body_height + body.floor_height;
        translations.push(body.point(path.plane, height));
        for &joint in translated {
            let t = match layout.translation(joint) {
                Some(range) => {
                    DVec3::new(
                        raw(frame, range.start),
                        raw(frame, range.start + 1),
                        raw(frame, range.start + 2),
                    ) * body.body_height
                }
                None => meta.skeleton.joint(joint).offset,
            };
            translations.push(t);
        }
        let velocity = [raw(frame, 0), raw(frame, 1)];
        path.step(velocity, raw(frame, layout.yaw_rate()), body.body_height);
    }
    Ok(Motion::new(Arc::clone(&meta.skeleton), meta.frame_time_secs, rotations, translations)?)
}

/// Contact labels from the contact channels: raw value above 0.5 (NaN counts as no contact).
/// (num_frames, num_feet), feet in [`crate::FootJoints`] order.
pub fn decode_contacts(features: &FeatureMatrix) -> Contacts {
    let layout = features.layout();
    let num_feet = layout.foot_joints().len();
    let num_frames = features.num_frames();
    let mut labels = Vec::with_capacity(num_frames * num_feet);
    for frame in 0..num_frames {
        for foot in 0..num_feet {
            labels.push(features.raw_value(frame, layout.contact(foot)) > 0.5);
        }
    }
    Contacts::from_labels(num_frames, num_feet, labels).unwrap_or_else(|| Contacts::empty(num_feet))
}
