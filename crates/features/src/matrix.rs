//! The feature matrix: (num_frames, num_channels) normalized f32 rows with the layout, the
//! normalization statistics and the f64 metadata that decoding needs.

use std::sync::Arc;

use mosum_motion::Skeleton;

use crate::body::BodyFrame;
use crate::error::FeatureError;
use crate::feet::FootJoints;
use crate::layout::ChannelLayout;
use crate::normalize::Normalization;

/// What decoding needs beside the rows, kept in f64.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureMeta {
    /// The skeleton of the encoded motion.
    pub skeleton: Arc<Skeleton>,
    /// Seconds per frame, exactly as the source gave it.
    pub frame_time_secs: f64,
    /// Up axis, body height and floor used for the root channels.
    pub body: BodyFrame,
    /// The foot joints of the contact channels.
    pub feet: FootJoints,
    /// Root position of the first frame on the floor plane ([`BodyFrame::plane`]), file units.
    pub start_plane: [f64; 2],
    /// Root heading of the first frame, radians ([`BodyFrame::heading`]).
    pub start_heading: f64,
}

/// Normalized features of a motion: (num_frames, num_channels) f32, row-major; see
/// [`crate::layout`] for the channels and [`crate::normalize`] for the normalization.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureMatrix {
    num_frames: usize,
    data: Vec<f32>,
    layout: ChannelLayout,
    normalization: Normalization,
    meta: FeatureMeta,
}

impl FeatureMatrix {
    /// Assembles a matrix; `data` must hold `num_frames * layout.num_channels()` values,
    /// `normalization` one entry per channel, and the layout must match the skeleton (one
    /// rotation block per joint, the joints with their own translation) and the feet.
    pub fn new(
        num_frames: usize,
        data: Vec<f32>,
        layout: ChannelLayout,
        normalization: Normalization,
        meta: FeatureMeta,
    ) -> Result<FeatureMatrix, FeatureError> {
        let num_channels = layout.num_channels();
        let expected = num_frames * num_channels;
        if data.len() != expected || normalization.num_channels() != num_channels {
            return Err(FeatureError::Shape {
                num_frames,
                num_channels,
                expected,
                found: if data.len() != expected {
                    data.len()
                } else {
                    normalization.num_channels()
                },
            });
        }
        let skeleton = &meta.skeleton;
        let translated: Vec<usize> =
            (1..skeleton.num_joints()).filter(|&j| skeleton.joint(j).has_translation).collect();
        if layout.num_joints() != skeleton.num_joints() || layout.translated_joints() != translated
        {
            return Err(FeatureError::Mismatch(format!(
                "layout has {} joints and translations {:?}; skeleton has {} joints and {:?}",
                layout.num_joints(),
                layout.translated_joints(),
                skeleton.num_joints(),
                translated
            )));
        }
        if layout.foot_joints() != meta.feet.indices() {
            return Err(FeatureError::Mismatch("contact channels and foot joints differ".into()));
        }
        if !(meta.body.body_height.is_finite() && meta.body.body_height > 0.0) {
            return Err(FeatureError::Mismatch(format!("body height {}", meta.body.body_height)));
        }
        Ok(FeatureMatrix { num_frames, data, layout, normalization, meta })
    }

    /// A matrix with other rows (for example synthesized ones, any number of frames) and this
    /// matrix's layout, statistics and metadata. `data`: (num_frames, num_channels).
    pub fn with_data(
        &self,
        num_frames: usize,
        data: Vec<f32>,
    ) -> Result<FeatureMatrix, FeatureError> {
        FeatureMatrix::new(
            num_frames,
            data,
            self.layout.clone(),
            self.normalization.clone(),
            self.meta.clone(),
        )
    }

    /// The given frames, in the given order (repeats allowed). Panics if a frame is out of
    /// range.
    pub fn select_frames(&self, frames: &[usize]) -> FeatureMatrix {
        let mut data = Vec::with_capacity(frames.len() * self.num_channels());
        for &frame in frames {
            data.extend_from_slice(self.row(frame));
        }
        FeatureMatrix {
            num_frames: frames.len(),
            data,
            layout: self.layout.clone(),
            normalization: self.normalization.clone(),
            meta: self.meta.clone(),
        }
    }

    /// Number of frames (rows).
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Number of channels (columns).
    pub fn num_channels(&self) -> usize {
        self.layout.num_channels()
    }

    /// All values, (num_frames, num_channels) row-major.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// All values, mutable (any finite values decode).
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// One row; (num_channels,). Panics if `frame` is out of range.
    pub fn row(&self, frame: usize) -> &[f32] {
        let c = self.num_channels();
        &self.data[frame * c..(frame + 1) * c]
    }

    /// The stored (normalized) value at `frame`, `channel`.
    pub fn value(&self, frame: usize, channel: usize) -> f32 {
        self.data[frame * self.num_channels() + channel]
    }

    /// The raw (de-normalized) value at `frame`, `channel`, in the units of [`crate::layout`].
    pub fn raw_value(&self, frame: usize, channel: usize) -> f64 {
        self.normalization.denormalize(channel, self.value(frame, channel))
    }

    /// The channel layout.
    pub fn layout(&self) -> &ChannelLayout {
        &self.layout
    }

    /// The normalization statistics.
    pub fn normalization(&self) -> &Normalization {
        &self.normalization
    }

    /// Skeleton, frame time, body frame, feet, start position and heading.
    pub fn meta(&self) -> &FeatureMeta {
        &self.meta
    }
}
