//! Learned retiming models from the thesis, trained in minutes on a CPU with burn (the `flex`
//! backend; `cuda` with the feature of that name). Every network convolves over **time** with
//! the feature channels as channels (1-D), never 2-D over the motion matrix.
//!
//! - [`ingan`]: InGAN-based (Shocher, Bagon, Isola, Irani, "InGAN: Capturing and Retargeting
//!   the DNA of a Natural Image", ICCV 2019): a generator conditioned on the target length,
//!   inverted for a reconstruction loss, a multi-scale patch discriminator;
//! - [`sinddm`]: SinDDM-based (Kulikov, Yadin, Kleiner, Michaeli, "SinDDM: A Single Image
//!   Denoising Diffusion Model", ICML 2023): multi-scale diffusion with blur and noise, a
//!   narrow denoiser conditioned on step and scale, sampled coarse to fine at any length;
//! - [`ganimator`]: GANimator (Li, Aberman, Lin, Sorkine-Hornung, Wang, "GANimator: Neural
//!   Motion Synthesis from a Single Sequence", SIGGRAPH 2022): a pyramid of small generators
//!   trained coarse to fine.
//!
//! The adversarial models use the Wasserstein loss (Arjovsky et al. 2017). WGAN-GP (Gulrajani
//! et al., "Improved Training of Wasserstein GANs", 2017) needs the gradient of a gradient,
//! which burn's autodiff does not provide (first order only); the discriminators are kept
//! Lipschitz by spectral normalization instead (Miyato et al. 2018, [`layers::Conv`]).
//! Foot-contact and root-translation losses ([`body`]) act on the generated features.
//!
//! [`train`] fits a model to one clip's features (at the synthesis rate, about 30 fps) and
//! reports progress through a [`TrainObserver`]; [`NeuralModel`] holds the trained networks with
//! the clip's skeleton, layout and normalization, saves to and loads from bytes ([`file`]), and
//! synthesizes features of any length ([`NeuralModel::synthesize`]). Randomness comes from seeds
//! only. This crate never prints, writes files or exits.
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub(crate) mod arrange;
pub mod backend;
pub(crate) mod body;
pub mod file;
pub mod ganimator;
pub mod ingan;
pub(crate) mod layers;
mod model;
pub mod sinddm;
mod train;

pub use backend::default_device;
pub use model::{NeuralModel, SampleInit, SampleOptions, SourceInfo};
pub use train::{LossHistory, TrainObserver, TrainOptions, TrainProgress, TrainReport, train};

use serde::{Deserialize, Serialize};

pub use ganimator::GanimatorConfig;
pub use ingan::InganConfig;
pub use sinddm::SinddmConfig;

/// Which learned model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// [`ingan`].
    Ingan,
    /// [`sinddm`].
    Sinddm,
    /// [`ganimator`].
    Ganimator,
}

impl ModelKind {
    /// The name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Ingan => "ingan",
            ModelKind::Sinddm => "sinddm",
            ModelKind::Ganimator => "ganimator",
        }
    }
}

/// A model and its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelConfig {
    /// [`ingan`].
    Ingan(InganConfig),
    /// [`sinddm`].
    Sinddm(SinddmConfig),
    /// [`ganimator`].
    Ganimator(GanimatorConfig),
}

impl ModelConfig {
    /// The default settings of `kind` (sized to train on a 600-frame clip in a few minutes on
    /// two CPU cores).
    pub fn default_for(kind: ModelKind) -> ModelConfig {
        match kind {
            ModelKind::Ingan => ModelConfig::Ingan(InganConfig::default()),
            ModelKind::Sinddm => ModelConfig::Sinddm(SinddmConfig::default()),
            ModelKind::Ganimator => ModelConfig::Ganimator(GanimatorConfig::default()),
        }
    }

    /// Very small settings of `kind` for tests: seconds of training.
    pub fn tiny(kind: ModelKind) -> ModelConfig {
        match kind {
            ModelKind::Ingan => ModelConfig::Ingan(InganConfig::tiny()),
            ModelKind::Sinddm => ModelConfig::Sinddm(SinddmConfig::tiny()),
            ModelKind::Ganimator => ModelConfig::Ganimator(GanimatorConfig::tiny()),
        }
    }

    /// Which model.
    pub fn kind(&self) -> ModelKind {
        match self {
            ModelConfig::Ingan(_) => ModelKind::Ingan,
            ModelConfig::Sinddm(_) => ModelKind::Sinddm,
            ModelConfig::Ganimator(_) => ModelKind::Ganimator,
        }
    }

    /// The number of training steps (over all levels).
    pub fn steps(&self) -> usize {
        match self {
            ModelConfig::Ingan(c) => c.steps,
            ModelConfig::Sinddm(c) => c.steps,
            ModelConfig::Ganimator(c) => c.steps_per_level * c.levels,
        }
    }

    /// Sets the number of training steps (over all levels; GANimator splits them evenly).
    pub fn set_steps(&mut self, steps: usize) {
        match self {
            ModelConfig::Ingan(c) => c.steps = steps,
            ModelConfig::Sinddm(c) => c.steps = steps,
            ModelConfig::Ganimator(c) => c.steps_per_level = steps.div_ceil(c.levels.max(1)),
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), NeuralError> {
        match self {
            ModelConfig::Ingan(c) => c.validate(),
            ModelConfig::Sinddm(c) => c.validate(),
            ModelConfig::Ganimator(c) => c.validate(),
        }
    }
}

/// Why training, sampling or loading failed.
#[derive(Debug, thiserror::Error)]
pub enum NeuralError {
    /// A setting is out of range.
    #[error("{field}: {reason}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The clip is too short for the model.
    #[error("the clip has {frames} frames; the model needs at least {needed}")]
    TooShort {
        /// Frames of the clip (at the synthesis rate).
        frames: usize,
        /// Frames needed.
        needed: usize,
    },
    /// The clip's skeleton or feature layout differs from the one the model was trained on.
    #[error("{0}")]
    Mismatch(String),
    /// The model file is not valid.
    #[error("not a valid model file: {0}")]
    Format(String),
    /// A tensor could not be read back.
    #[error("tensor: {0}")]
    Tensor(String),
    /// The features could not be rebuilt.
    #[error("features")]
    Features(#[from] mosum_features::FeatureError),
    /// Training diverged (a loss became NaN or infinite).
    #[error("training diverged at step {step}: {loss} is {value}")]
    Diverged {
        /// The step.
        step: usize,
        /// Which loss.
        loss: &'static str,
        /// Its value.
        value: f32,
    },
}

/// Returns a [`NeuralError::Config`] unless `ok`.
pub(crate) fn check(
    ok: bool,
    field: &'static str,
    reason: impl FnOnce() -> String,
) -> Result<(), NeuralError> {
    if ok { Ok(()) } else { Err(NeuralError::Config { field, reason: reason() }) }
}
