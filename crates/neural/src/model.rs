//! A trained model: its settings, the training clip's skeleton, layout and normalization, the
//! networks (on the plain, non-autodiff device), and sampling at any length.

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device, Tensor};
use mosum_features::{BodyFrame, ChannelLayout, FeatureMatrix, FootJoints, Normalization};
use mosum_motion::Skeleton;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::backend::{default_device, rows_to_tensor, tensor_to_rows};
use crate::train::TrainReport;
use crate::{ModelConfig, ModelKind, NeuralError, ganimator, ingan, sinddm};

/// What a model knows of the clip it was trained on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceInfo {
    /// Frames of the training clip, at the synthesis rate.
    pub num_frames: usize,
    /// Seconds per frame of the training features.
    pub frame_time_secs: f64,
    /// The skeleton.
    pub skeleton: Skeleton,
    /// The feature layout.
    pub layout: ChannelLayout,
    /// The normalization the networks work in.
    pub normalization: Normalization,
    /// Up axis, body height and floor.
    pub body: BodyFrame,
    /// The foot joints of the contact channels.
    pub feet: FootJoints,
    /// Per-channel standard deviation of the normalized training features; (channels,). The
    /// models work on the features divided by it ([`SourceInfo::whiten`]).
    pub channel_std: Vec<f32>,
}

impl SourceInfo {
    /// The description of `source`.
    pub(crate) fn of(source: &FeatureMatrix) -> SourceInfo {
        let meta = source.meta();
        let channels = source.num_channels();
        let frames = source.num_frames().max(1);
        let mut mean = vec![0.0f64; channels];
        let mut var = vec![0.0f64; channels];
        for row in source.data().chunks_exact(channels) {
            mean.iter_mut().zip(row).for_each(|(m, &v)| *m += f64::from(v));
        }
        mean.iter_mut().for_each(|m| *m /= frames as f64);
        for row in source.data().chunks_exact(channels) {
            var.iter_mut().zip(row).zip(&mean).for_each(|((s, &v), m)| {
                *s += (f64::from(v) - m).powi(2);
            });
        }
        // Near-constant channels still get a little noise (a tenth of the median deviation).
        let mut sorted: Vec<f64> = var.iter().map(|v| (v / frames as f64).sqrt()).collect();
        let std = sorted.clone();
        sorted.sort_by(f64::total_cmp);
        let floor = sorted.get(sorted.len() / 2).copied().unwrap_or(1.0).max(1e-6) * 0.1;
        SourceInfo {
            num_frames: source.num_frames(),
            frame_time_secs: meta.frame_time_secs,
            skeleton: (*meta.skeleton).clone(),
            layout: source.layout().clone(),
            normalization: source.normalization().clone(),
            body: meta.body,
            feet: meta.feet.clone(),
            channel_std: std.iter().map(|&s| s.max(floor) as f32).collect(),
        }
    }

    /// Normalized features `[batch, channels, frames]` divided by their channel deviations:
    /// the space every model works in, where every channel varies about as much (the feature
    /// normalization scales whole groups, so single rotation channels are far smaller than
    /// the root's) and unit Gaussian noise has the clip's spread.
    pub(crate) fn whiten(&self, x: Tensor<3>) -> Tensor<3> {
        let std = self.std_tensor(&x.device());
        x / std
    }

    /// The inverse of [`SourceInfo::whiten`].
    pub(crate) fn unwhiten(&self, x: Tensor<3>) -> Tensor<3> {
        let std = self.std_tensor(&x.device());
        x * std
    }

    /// The channel deviations as a tensor `[1, channels, 1]`.
    fn std_tensor(&self, device: &Device) -> Tensor<3> {
        let c = self.channel_std.len();
        Tensor::from_data(
            burn::tensor::TensorData::new(self.channel_std.clone(), [1, c, 1]),
            device,
        )
    }
}

/// How sampling starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleInit {
    /// From the input clip rearranged to the target length at its own speed (played in order
    /// with a few jumps back or ahead at the most similar windows, see `arrange.rs`), at the
    /// coarsest scale for the pyramids, then refined along the reconstruction path: keeps the
    /// order and the speed of the content (what summaries and expansions need).
    #[default]
    Source,
    /// From noise at the coarsest scale (the papers' random generation; InGAN: a time map with
    /// the jumps at random places): a new arrangement.
    Noise,
}

/// How to sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleOptions {
    /// Seed of the sampling noise.
    pub seed: u64,
    /// Where the coarsest scale comes from.
    pub init: SampleInit,
}

/// The trained networks of one model, with what sampling needs besides the weights.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // One per model; never moved in a hot loop.
pub(crate) enum Nets {
    Ingan(ingan::Trained),
    Sinddm(sinddm::Trained),
    Ganimator(ganimator::Trained),
}

/// A trained model (see the crate documentation).
#[derive(Debug)]
pub struct NeuralModel {
    pub(crate) config: ModelConfig,
    pub(crate) source: SourceInfo,
    pub(crate) report: TrainReport,
    pub(crate) nets: Nets,
}

impl NeuralModel {
    /// Which model.
    pub fn kind(&self) -> ModelKind {
        self.config.kind()
    }

    /// Its settings.
    pub fn config(&self) -> &ModelConfig {
        &self.config
    }

    /// The clip it was trained on.
    pub fn source(&self) -> &SourceInfo {
        &self.source
    }

    /// How it was trained.
    pub fn report(&self) -> &TrainReport {
        &self.report
    }

    /// Checks that `skeleton` has the joint names and parents of the model's.
    pub fn check_skeleton(&self, skeleton: &Skeleton) -> Result<(), NeuralError> {
        if self.source.skeleton.same_topology(skeleton) {
            return Ok(());
        }
        let first = self
            .source
            .skeleton
            .joints()
            .iter()
            .zip(skeleton.joints())
            .position(|(a, b)| a.name != b.name || a.parent != b.parent);
        let detail = match first {
            Some(j) => format!(
                "joint {j} is {:?} in the model and {:?} in the clip",
                self.source.skeleton.joint(j).name,
                skeleton.joint(j).name
            ),
            None => format!(
                "the model has {} joints, the clip {}",
                self.source.skeleton.num_joints(),
                skeleton.num_joints()
            ),
        };
        Err(NeuralError::Mismatch(format!(
            "the clip's skeleton differs from the one the model was trained on ({detail})"
        )))
    }

    /// Checks that `features` has the skeleton (joint names and parents) and feature layout
    /// the model was trained on.
    pub fn check_compatible(&self, features: &FeatureMatrix) -> Result<(), NeuralError> {
        self.check_skeleton(&features.meta().skeleton)?;
        if features.layout() != &self.source.layout {
            return Err(NeuralError::Mismatch(format!(
                "the clip's feature layout ({} channels, feet {:?}) differs from the model's \
                 ({} channels, feet {:?})",
                features.num_channels(),
                features.layout().foot_joints(),
                self.source.layout.num_channels(),
                self.source.layout.foot_joints()
            )));
        }
        Ok(())
    }

    /// Synthesizes `frames` frames from the input clip `input` (features at the synthesis rate,
    /// any normalization: they are brought into the model's and back). Returns rows in
    /// `input`'s layout and normalization; the same seed gives the same rows.
    pub fn synthesize(
        &self,
        input: &FeatureMatrix,
        frames: usize,
        options: &SampleOptions,
    ) -> Result<FeatureMatrix, NeuralError> {
        self.check_compatible(input)?;
        crate::check(frames >= 1, "frames", || "must be at least 1".into())?;
        let channels = input.num_channels();
        let from = input.normalization();
        let to = &self.source.normalization;
        let converted: Vec<f32> = input
            .data()
            .iter()
            .enumerate()
            .map(|(i, &v)| to.normalize(i % channels, from.denormalize(i % channels, v)))
            .collect();
        let device = default_device();
        let x =
            self.source.whiten(rows_to_tensor(&converted, input.num_frames(), channels, &device));
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let y = match &self.nets {
            Nets::Ingan(nets) => nets.sample(x, frames, options.init, &mut rng)?,
            Nets::Sinddm(nets) => nets.sample(x, frames, options.init, &mut rng)?,
            Nets::Ganimator(nets) => nets.sample(x, frames, options.init, &mut rng)?,
        };
        let rows = tensor_to_rows(self.source.unwhiten(y))?;
        let back: Vec<f32> = rows
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let value = from.normalize(i % channels, to.denormalize(i % channels, v));
                if value.is_finite() { value } else { 0.0 }
            })
            .collect();
        Ok(input.with_data(frames, back)?)
    }
}

/// The weights of `module` as burnpack bytes.
pub(crate) fn module_bytes<M: Module>(module: M) -> Result<Vec<u8>, NeuralError> {
    let bytes =
        module.into_record().into_bytes().map_err(|e| NeuralError::Format(format!("{e}")))?;
    Ok(bytes.to_vec())
}

/// `module` with the weights of `bytes` (from [`module_bytes`] of a module of the same shape).
pub(crate) fn load_module<M: Module>(module: M, bytes: &[u8]) -> Result<M, NeuralError> {
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| NeuralError::Format(format!("{e}")))?;
    module.try_load_record(record).map_err(|e| NeuralError::Format(format!("{e}")))
}
