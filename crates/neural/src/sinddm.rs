//! SinDDM-based retiming (Kulikov, Yadin, Kleiner, Michaeli, "SinDDM: A Single Image Denoising
//! Diffusion Model", ICML 2023), in time instead of space.
//!
//! - **Pyramid**: `levels` lengths from `coarsest_fraction * frames` to `frames`, about
//!   `sqrt 2` apart by default; level `s` of the clip is the clip resized to its length.
//! - **Forward process** at level `s` and step `t` of `T`: with `m = t / T`,
//!   `x_t = (1 - m) x + m b + sigma_s m eps`, where `b` is the blurred level (the level
//!   below, resized up; zero, the mean, at the coarsest level), on whitened features
//!   ([`SourceInfo::whiten`], so unit noise has the clip's spread) and `sigma_s` the noise of
//!   the level (`coarse_noise` at the coarsest, where
//!   `x_T` is pure noise; `fine_noise` above). Blur and noise are mixed as SinDDM does.
//! - **Denoiser**: a small fully convolutional network over time (kernel 3, so a receptive
//!   field of `2 * (blocks + 2) + 1` frames: narrow, so it cannot memorize the clip) that
//!   predicts `x` from `x_t`, conditioned on the step and the level through sinusoidal
//!   embeddings and an MLP, added to every hidden block. `[batch, channels, frames]` in and out.
//! - **Sampling** coarse to fine at any length: the level lengths scale with the requested
//!   length; each level starts from its `b` plus noise and runs the deterministic (DDIM-like,
//!   Song et al. 2021) update `x_{t-1} = (1 - m') x0 + m' b + sigma m' eps_hat` with
//!   `eps_hat` the noise implied by the prediction, plus `eta` of fresh noise. With
//!   [`SampleInit::Noise`] every level starts at step `T` (SinDDM's generation). With
//!   [`SampleInit::Source`] (retiming, the default) sampling starts at the level
//!   `source_depth` below the finest (by default the finest, at full rate): the input at that
//!   level, rearranged to the new length at its own speed ([`crate::arrange`]), noised as
//!   training noises that level to step `source_start * T` and denoised (SDEdit, Meng et al.,
//!   ICLR 2022), which smooths the seams of the rearrangement; each finer level, if any, starts
//!   at step `fine_start * T` from the level below. Started at coarser levels, the narrow
//!   denoiser has to restore the fine detail and invents it (see
//!   [`SinddmConfig::source_depth`]).
//!
//! Training draws a level and a step per window, on random windows of `crop_frames` frames.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::{leaky_relu, silu};
use burn::tensor::{Device, Tensor, TensorData};
use mosum_features::FeatureMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::arrange::{best_map, warp_time};
use crate::backend::{
    default_device, noise, pyramid_lengths, random_windows, resize_time, scalar, scaled_lengths,
};
use crate::layers::{Conv, LEAK, Linear, sinusoidal};
use crate::model::{Nets, NeuralModel, SampleInit, SourceInfo, load_module, module_bytes};
use crate::train::{MIN_FRAMES, Prepared, Session, prepare};
use crate::{NeuralError, check};

/// Width of each sinusoidal embedding.
const EMBED: usize = 32;

/// Settings of the SinDDM-based model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SinddmConfig {
    /// Pyramid levels.
    pub levels: usize,
    /// Length of the coarsest level over the clip's.
    pub coarsest_fraction: f64,
    /// Hidden channels of the denoiser.
    pub hidden: usize,
    /// Hidden blocks (kernel 3 each) between the input and output convolutions.
    pub blocks: usize,
    /// Diffusion steps per level.
    pub diffusion_steps: usize,
    /// Noise at the end of the forward process at the coarsest level, in channel deviations.
    pub coarse_noise: f32,
    /// The same at the finer levels.
    pub fine_noise: f32,
    /// Share of fresh noise in each sampling update (0: deterministic).
    pub eta: f32,
    /// Where sampling from [`SampleInit::Source`] starts at its first level, as a share of the
    /// steps (1: from pure noise around the rearranged input). *Measured here* (ballet's first
    /// 20 s, sampled at full rate; local diversity polished / raw, and the share of distinctive
    /// windows the raw result leaves intact): at 2x, 0.15 gave 0.0100 / 0.0113 and 0.96, 0.3
    /// gives 0.0103 / 0.0118 and 0.61 (the denoiser reworks more of the rearrangement), 0.5 gave
    /// 0.0105 / 0.0122; at 0.5x, 0.15 gave 0.0071 polished, 0.3 gives 0.0065 / 0.0084.
    pub source_start: f32,
    /// The same at the finer levels, each from the level below resized (1: from the full noise
    /// of the forward process, as SinDDM samples).
    pub fine_start: f32,
    /// How many levels below the finest sampling from [`SampleInit::Source`] takes the
    /// rearranged input (0: the finest, at full rate; `levels - 1`: the coarsest); the levels
    /// below it are not sampled. *Measured here* (ballet's first 20 s, 2x, local diversity of
    /// the polished result; `patch` 0.0062): depth 5 (the coarsest, the earlier default) 0.0157,
    /// 4 0.0150, 3 0.0149, 2 0.0134, 1 0.0136, 0 0.0100 (raw 0.0113; at 0.5x 0.0071 against
    /// 0.0076), all with `source_start` 0.15. From coarser levels the narrow denoiser invents fine detail that the clip does
    /// not have.
    pub source_depth: usize,
    /// Training steps.
    pub steps: usize,
    /// Frames of each training window.
    pub crop_frames: usize,
    /// Windows per step.
    pub batch: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
}

impl Default for SinddmConfig {
    fn default() -> Self {
        SinddmConfig {
            levels: 6,
            coarsest_fraction: 0.18,
            hidden: 96,
            blocks: 3,
            diffusion_steps: 20,
            coarse_noise: 1.0,
            fine_noise: 0.5,
            eta: 0.0,
            source_start: 0.3,
            fine_start: 0.1,
            source_depth: 0,
            steps: 10000,
            crop_frames: 96,
            batch: 8,
            learning_rate: 1e-3,
        }
    }
}

impl SinddmConfig {
    /// Seconds-long settings for tests.
    pub fn tiny() -> SinddmConfig {
        SinddmConfig {
            levels: 2,
            coarsest_fraction: 0.5,
            hidden: 8,
            blocks: 1,
            diffusion_steps: 4,
            steps: 30,
            crop_frames: 32,
            batch: 2,
            learning_rate: 2e-3,
            ..SinddmConfig::default()
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), NeuralError> {
        check(self.levels >= 1, "sinddm.levels", || "must be at least 1".into())?;
        check(
            self.coarsest_fraction > 0.0 && self.coarsest_fraction <= 1.0,
            "sinddm.coarsest_fraction",
            || "must be in (0, 1]".into(),
        )?;
        check(self.hidden >= 1 && self.diffusion_steps >= 1, "sinddm.hidden", || {
            "hidden and diffusion_steps must be at least 1".into()
        })?;
        check(self.coarse_noise > 0.0 && self.fine_noise > 0.0, "sinddm.noise", || {
            "must be positive".into()
        })?;
        check(
            (0.0..=1.0).contains(&self.eta)
                && self.source_start > 0.0
                && self.source_start <= 1.0
                && self.fine_start > 0.0
                && self.fine_start <= 1.0,
            "sinddm.eta",
            || "eta in [0, 1], source_start and fine_start in (0, 1]".into(),
        )?;
        check(self.steps >= 1 && self.batch >= 1, "sinddm.steps", || {
            "steps and batch must be at least 1".into()
        })?;
        check(self.crop_frames >= MIN_FRAMES, "sinddm.crop_frames", || {
            format!("must be at least {MIN_FRAMES}")
        })?;
        check(self.learning_rate > 0.0, "sinddm.learning_rate", || "must be positive".into())?;
        Ok(())
    }

    fn sigma(&self, level: usize) -> f32 {
        if level == 0 { self.coarse_noise } else { self.fine_noise }
    }
}

/// The denoiser `D(x_t, t, s) -> x`.
#[derive(Module, Debug)]
pub(crate) struct Denoiser {
    input: Conv,
    blocks: Vec<Conv>,
    conditions: Vec<Linear>,
    embed_in: Linear,
    embed_out: Linear,
    output: Conv,
}

impl Denoiser {
    fn new(
        channels: usize,
        config: &SinddmConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Denoiser {
        let h = config.hidden;
        Denoiser {
            input: Conv::new(channels, h, 3, 1, false, 1.0, rng, device),
            blocks: (0..config.blocks)
                .map(|_| Conv::new(h, h, 3, 1, false, 1.0, rng, device))
                .collect(),
            conditions: (0..config.blocks).map(|_| Linear::new(h, h, rng, device)).collect(),
            embed_in: Linear::new(2 * EMBED, h, rng, device),
            embed_out: Linear::new(h, h, rng, device),
            output: Conv::new(h, channels, 3, 1, false, 0.5, rng, device),
        }
    }

    /// `x`: `[batch, channels, frames]`; `steps`, `levels`: one each per batch item.
    fn forward(&self, x: Tensor<3>, steps: &[f32], levels: &[f32]) -> Tensor<3> {
        let device = x.device();
        let batch = x.dims()[0];
        let embedding = Tensor::cat(
            vec![sinusoidal(steps, EMBED, &device), sinusoidal(levels, EMBED, &device)],
            1,
        );
        let embedding = silu(self.embed_out.forward(silu(self.embed_in.forward(embedding))));
        let mut h = leaky_relu(self.input.forward(x), LEAK);
        for (block, condition) in self.blocks.iter().zip(&self.conditions) {
            let c = condition.forward(embedding.clone());
            let width = c.dims()[1];
            h = h.clone() + leaky_relu(block.forward(h) + c.reshape([batch, width, 1]), LEAK);
        }
        self.output.forward(h)
    }
}

/// What sampling needs besides the weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct State {
    /// Level lengths at training, coarsest first.
    lengths: Vec<usize>,
}

/// The trained denoiser, on the plain device.
#[derive(Debug)]
pub(crate) struct Trained {
    config: SinddmConfig,
    state: State,
    denoiser: Denoiser,
}

impl Trained {
    fn empty(channels: usize, config: &SinddmConfig) -> Denoiser {
        Denoiser::new(channels, config, &mut ChaCha8Rng::seed_from_u64(0), &default_device())
    }

    /// `(state, weight records)` for the model file.
    pub(crate) fn parts(&self) -> Result<(serde_json::Value, Vec<Vec<u8>>), NeuralError> {
        let state =
            serde_json::to_value(&self.state).map_err(|e| NeuralError::Format(e.to_string()))?;
        Ok((state, vec![module_bytes(self.denoiser.clone())?]))
    }

    /// Rebuilds the networks from [`Trained::parts`].
    pub(crate) fn from_parts(
        channels: usize,
        config: &SinddmConfig,
        state: serde_json::Value,
        records: &[Vec<u8>],
    ) -> Result<Trained, NeuralError> {
        let state: State = serde_json::from_value(state)
            .map_err(|e| NeuralError::Format(format!("SinDDM state: {e}")))?;
        let [denoiser] = records else {
            return Err(NeuralError::Format(format!(
                "SinDDM needs 1 weight record, found {}",
                records.len()
            )));
        };
        if state.lengths.len() != config.levels {
            return Err(NeuralError::Format("SinDDM state does not match its levels".into()));
        }
        let denoiser = load_module(Trained::empty(channels, config), denoiser)?;
        Ok(Trained { config: config.clone(), state, denoiser })
    }

    /// Samples `frames` frames coarse to fine; `x`: the input clip `[1, channels, frames_in]`.
    pub(crate) fn sample(
        &self,
        x: Tensor<3>,
        frames: usize,
        init: SampleInit,
        rng: &mut ChaCha8Rng,
    ) -> Result<Tensor<3>, NeuralError> {
        let device = x.device();
        let [_, channels, frames_in] = x.dims();
        let lengths =
            scaled_lengths(&self.state.lengths, frames.max(1), MIN_FRAMES.min(frames.max(1)));
        let config = &self.config;
        let total = config.diffusion_steps;
        let mut current: Option<Tensor<3>> = None;
        let first = match init {
            SampleInit::Source => {
                lengths.len().saturating_sub(1).saturating_sub(config.source_depth)
            }
            SampleInit::Noise => 0,
        };
        for (level, &len) in lengths.iter().enumerate().skip(first) {
            let sigma = config.sigma(level);
            let (base, start) = match (&current, init) {
                (Some(previous), SampleInit::Source) => {
                    let start =
                        ((config.fine_start * total as f32).round() as usize).clamp(1, total);
                    (resize_time(previous.clone(), len), start)
                }
                (Some(previous), SampleInit::Noise) => (resize_time(previous.clone(), len), total),
                (None, SampleInit::Noise) => (Tensor::zeros([1, channels, len], &device), total),
                (None, SampleInit::Source) => {
                    let start =
                        ((config.source_start * total as f32).round() as usize).clamp(1, total);
                    // The input at the first sampled level, rearranged at its own speed.
                    let floor = MIN_FRAMES.min(frames.max(1));
                    let level_len = scaled_lengths(&self.state.lengths, frames_in, floor)[level];
                    let at_level = resize_time(x.clone(), level_len);
                    (warp_time(at_level.clone(), &best_map(&at_level, len)?), start)
                }
            };
            // At the first level from the input, the base is the signal itself (SDEdit-like),
            // noised as training noised that level: mixed with its blur (the level below,
            // resized up), or with zero at the coarsest level.
            let from_source = current.is_none() && init == SampleInit::Source;
            let m_start = start as f32 / total as f32;
            let base_for_mix = match (from_source, level) {
                (true, 0) => Tensor::zeros([1, channels, len], &device),
                (true, _) => resize_time(resize_time(base.clone(), lengths[level - 1]), len),
                (false, _) => base.clone(),
            };
            let mut y = if from_source {
                base.clone() * (1.0 - m_start)
                    + base_for_mix.clone() * m_start
                    + noise(rng, [1, channels, len], &device) * (sigma * m_start)
            } else {
                base.clone() + noise(rng, [1, channels, len], &device) * (sigma * m_start)
            };
            for t in (1..=start).rev() {
                let m = t as f32 / total as f32;
                let predicted = self.denoiser.forward(y.clone(), &[t as f32], &[level as f32]);
                if t == 1 {
                    y = predicted;
                    break;
                }
                let m_next = (t - 1) as f32 / total as f32;
                let mean_now = predicted.clone() * (1.0 - m) + base_for_mix.clone() * m;
                let eps = (y - mean_now) / (sigma * m);
                let fresh = noise(rng, [1, channels, len], &device);
                let eta = config.eta;
                let eps = eps * (1.0 - eta * eta).sqrt() + fresh * eta;
                y = predicted * (1.0 - m_next)
                    + base_for_mix.clone() * m_next
                    + eps * (sigma * m_next);
            }
            current = Some(y);
        }
        Ok(current.unwrap_or_else(|| Tensor::zeros([1, channels, frames.max(1)], &device)))
    }
}

fn snapshot(
    session: &Session<'_>,
    info: &SourceInfo,
    config: &SinddmConfig,
    state: &State,
    denoiser: &Denoiser,
) -> Result<NeuralModel, NeuralError> {
    let channels = info.channel_std.len();
    let bytes = module_bytes(denoiser.clone())?;
    let denoiser = load_module(Trained::empty(channels, config), &bytes)?;
    Ok(NeuralModel {
        config: session.config.clone(),
        source: info.clone(),
        report: session.report(),
        nets: Nets::Sinddm(Trained { config: config.clone(), state: state.clone(), denoiser }),
    })
}

/// Trains the model on `source`.
pub(crate) fn train(
    source: &FeatureMatrix,
    config: &SinddmConfig,
    session: &mut Session<'_>,
) -> Result<NeuralModel, NeuralError> {
    let Prepared { frames, channels, info, device, mut rng, clip } =
        prepare(source, session.options.seed)?;
    let state = State {
        lengths: pyramid_lengths(frames, config.levels, config.coarsest_fraction, MIN_FRAMES),
    };
    // Each level and its blurred version (the level below, resized up; zero at the coarsest).
    let levels: Vec<Tensor<3>> =
        state.lengths.iter().map(|&len| resize_time(clip.clone(), len)).collect();
    let blurred: Vec<Tensor<3>> = (0..levels.len())
        .map(|s| match s {
            0 => Tensor::zeros([1, channels, state.lengths[0]], &device),
            _ => resize_time(levels[s - 1].clone(), state.lengths[s]),
        })
        .collect();
    let mut denoiser = Denoiser::new(channels, config, &mut rng, &device);
    let mut optimizer = AdamConfig::new().with_beta_1(0.9).with_beta_2(0.99).init();
    let total = config.diffusion_steps;
    for _ in 0..config.steps {
        if session.should_stop() || session.out_of_time(1.0) {
            break;
        }
        let level = rng.random_range(0..levels.len());
        let windows = random_windows(
            &mut rng,
            &[levels[level].clone(), blurred[level].clone()],
            config.crop_frames,
            config.batch,
        );
        let (x, b) = (windows[0].clone(), windows[1].clone());
        let [batch, _, len] = x.dims();
        let steps: Vec<f32> = (0..batch).map(|_| rng.random_range(1..=total) as f32).collect();
        let m: Vec<f32> = steps.iter().map(|t| t / total as f32).collect();
        let m_tensor = Tensor::<3>::from_data(TensorData::new(m.clone(), [batch, 1, 1]), &device);
        let eps = noise(&mut rng, [batch, channels, len], &device);
        let noisy = x.clone() * (m_tensor.clone().neg() + 1.0)
            + b * m_tensor.clone()
            + eps * m_tensor * config.sigma(level);
        let predicted = denoiser.forward(noisy, &steps, &vec![level as f32; batch]);
        let loss = (predicted - x).powf_scalar(2.0).mean();
        let value = scalar(loss.clone());
        let grads = GradientsParams::from_grads(loss.backward(), &denoiser);
        denoiser = optimizer.step(config.learning_rate, denoiser, grads);
        session.step_done("sinddm", &[("denoise", value)])?;
        if session.checkpoint_due() {
            let model = snapshot(session, &info, config, &state, &denoiser)?;
            session.checkpoint(&model);
        }
    }
    snapshot(session, &info, config, &state, &denoiser)
}
