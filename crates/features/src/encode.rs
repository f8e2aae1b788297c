//! Encoding a motion into a [`FeatureMatrix`]: body frame, feet and contacts, raw features,
//! normalization, then quantization to f32 with the root path integrated in closed loop.

use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use crate::body::{self, BodyConfig, BodyFrame, rotate_plane, wrap_angle};
use crate::contacts::{self, ContactConfig, Contacts};
use crate::decode::RootPath;
use crate::error::FeatureError;
use crate::feet::{self, FootSelection};
use crate::fk::WorldPositions;
use crate::layout::{ChannelGroup, ChannelLayout};
use crate::matrix::{FeatureMatrix, FeatureMeta};
use crate::normalize::{Normalization, NormalizationConfig};
use crate::rotation6d::to_6d;

/// Everything that shapes the features of a clip.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncodeConfig {
    /// Up axis, body height and floor detection.
    pub body: BodyConfig,
    /// Which joints are feet.
    pub feet: FootSelection,
    /// Contact thresholds.
    pub contacts: ContactConfig,
    /// Channel normalization.
    pub normalization: NormalizationConfig,
}

impl EncodeConfig {
    /// Checks every part.
    pub fn validate(&self) -> Result<(), FeatureError> {
        self.body.validate()?;
        self.contacts.validate()?;
        self.normalization.validate()
    }
}

/// Encodes `motion` (any number of frames, including 0) into normalized features; see
/// [`crate::layout`] for the channels. Cost: one forward-kinematics pass and a few passes over
/// the (num_frames, num_channels) matrix.
pub fn encode(motion: &Motion, config: &EncodeConfig) -> Result<FeatureMatrix, FeatureError> {
    config.validate()?;
    let skeleton = motion.skeleton();
    let world = WorldPositions::compute_or_rest(motion);
    let (up, body_height) = body::up_and_height(skeleton, &world, &config.body);
    let feet = feet::detect(skeleton, &world, up, body_height, &config.feet)?;
    let body = BodyFrame::with_floor(up, body_height, &world, &feet, &config.body);
    let num_frames = motion.num_frames();
    let contacts = if num_frames > 0 {
        contacts::label(&world, &body, &feet, &config.contacts, motion.frame_time_secs())
    } else {
        Contacts::empty(feet.joints.len())
    };
    let layout =
        ChannelLayout::new(motion.num_joints(), &motion.translated_joints()[1..], &feet.indices());
    let headings = unwrapped_headings(motion, &body);
    let raw = raw_features(motion, &body, &layout, &headings, &contacts);
    let normalization = Normalization::fit(&raw, &layout, &config.normalization);
    let start_plane = if num_frames > 0 { body.plane(motion.root_position(0)) } else { [0.0; 2] };
    let start_heading = headings.first().copied().unwrap_or(0.0);
    let data = quantize(motion, &body, &layout, &normalization, &headings, &raw, start_plane);
    let meta = FeatureMeta {
        skeleton: motion.skeleton_arc().clone(),
        frame_time_secs: motion.frame_time_secs(),
        body,
        feet,
        start_plane,
        start_heading,
    };
    FeatureMatrix::new(num_frames, data, layout, normalization, meta)
}

/// Root heading per frame, unwrapped to be continuous; a frame without a defined heading keeps
/// the previous one. (num_frames,), radians.
fn unwrapped_headings(motion: &Motion, body: &BodyFrame) -> Vec<f64> {
    let mut headings = Vec::with_capacity(motion.num_frames());
    let mut previous: Option<f64> = None;
    for frame in 0..motion.num_frames() {
        let heading = body.heading(motion.rotation(frame, 0));
        let value = match (previous, heading) {
            (Some(p), Some(h)) => p + wrap_angle(h - p),
            (Some(p), None) => p,
            (None, h) => h.map_or(0.0, wrap_angle),
        };
        headings.push(value);
        previous = Some(value);
    }
    headings
}

/// Raw (f64, unnormalized) features with the root path in open loop; (num_frames,
/// num_channels) row-major.
fn raw_features(
    motion: &Motion,
    body: &BodyFrame,
    layout: &ChannelLayout,
    headings: &[f64],
    contacts: &Contacts,
) -> Vec<f64> {
    let num_frames = motion.num_frames();
    let channels = layout.num_channels();
    let mut raw = vec![0.0; num_frames * channels];
    let inverse_height = 1.0 / body.body_height;
    for frame in 0..num_frames {
        let row = &mut raw[frame * channels..(frame + 1) * channels];
        let position = motion.root_position(frame);
        // The last frame repeats the motion into it.
        let (from, to) = match frame + 1 < num_frames {
            true => (frame, frame + 1),
            false => (frame.saturating_sub(1), frame),
        };
        let a = body.plane(motion.root_position(from));
        let b = body.plane(motion.root_position(to));
        let velocity = rotate_plane([b[0] - a[0], b[1] - a[1]], -headings[from]);
        row[0] = velocity[0] * inverse_height;
        row[1] = velocity[1] * inverse_height;
        row[layout.yaw_rate()] = headings[to] - headings[from];
        row[layout.root_height()] = (body.height(position) - body.floor_height) * inverse_height;
        for joint in 0..motion.num_joints() {
            let mut rotation = motion.rotation(frame, joint);
            if joint == 0 {
                rotation = body.yaw_rotation(headings[frame]).inverse() * rotation;
            }
            row[layout.rotation(joint)].copy_from_slice(&to_6d(rotation));
        }
        for &joint in layout.translated_joints() {
            if let Some(range) = layout.translation(joint) {
                let t = motion.translation(frame, joint) * inverse_height;
                row[range].copy_from_slice(&t.to_array());
            }
        }
        let start = layout.group_range(ChannelGroup::Contacts).start;
        for (foot, &on) in contacts.frame(frame).iter().enumerate() {
            row[start + foot] = if on { 1.0 } else { 0.0 };
        }
    }
    raw
}

/// Normalizes and rounds to f32. The root velocity, yaw rate and root rotation are recomputed
/// against the path that [`RootPath`] integrates from the rounded values, so the decoded path
/// stays within one rounding step of the source at every frame (no drift over long clips).
fn quantize(
    motion: &Motion,
    body: &BodyFrame,
    layout: &ChannelLayout,
    normalization: &Normalization,
    headings: &[f64],
    raw: &[f64],
    start_plane: [f64; 2],
) -> Vec<f32> {
    let num_frames = motion.num_frames();
    let channels = layout.num_channels();
    let mut data: Vec<f32> =
        raw.iter().enumerate().map(|(i, &x)| normalization.normalize(i % channels, x)).collect();
    let mut path = RootPath::new(start_plane, headings.first().copied().unwrap_or(0.0));
    let inverse_height = 1.0 / body.body_height;
    let yaw = layout.yaw_rate();
    for frame in 0..num_frames {
        let row = &mut data[frame * channels..(frame + 1) * channels];
        let root = body.yaw_rotation(path.heading).inverse() * motion.rotation(frame, 0);
        for (channel, value) in layout.rotation(0).zip(to_6d(root)) {
            row[channel] = normalization.normalize(channel, value);
        }
        if frame + 1 < num_frames {
            let target = body.plane(motion.root_position(frame + 1));
            let offset = [target[0] - path.plane[0], target[1] - path.plane[1]];
            let local = rotate_plane(offset, -path.heading);
            row[0] = normalization.normalize(0, local[0] * inverse_height);
            row[1] = normalization.normalize(1, local[1] * inverse_height);
            row[yaw] = normalization.normalize(yaw, headings[frame + 1] - path.heading);
            path.step(
                [normalization.denormalize(0, row[0]), normalization.denormalize(1, row[1])],
                normalization.denormalize(yaw, row[yaw]),
                body.body_height,
            );
        } else if frame > 0 {
            let (previous, current) = data.split_at_mut(frame * channels);
            let previous = &previous[(frame - 1) * channels..];
            current[0] = previous[0];
            current[1] = previous[1];
            current[yaw] = previous[yaw];
        }
    }
    data
}
