//! GANimator (Li, Aberman, Lin, Sorkine-Hornung, Wang, "GANimator: Neural Motion Synthesis from
//! a Single Sequence", SIGGRAPH 2022): a pyramid of small 1-D convolutional generators over
//! time, trained coarse to fine.
//!
//! - **Pyramid**: `levels` lengths from `coarsest_fraction * frames` (GANimator: 1/5) to
//!   `frames`; level `i` of the clip is the clip resized to its length.
//! - **Generators** (`layers` convolutions of kernel `kernel`, GANimator: 4 and 5): the coarsest
//!   maps noise `z_0` to a clip; level `i > 0` refines the resized result of the level
//!   below, `x_i = up(x_{i-1}) + G_i(up(x_{i-1}) + a_i z_i)`, where `a_i` is the noise
//!   amplitude of the level (a tenth of the reconstruction error of the level below, as in
//!   SinGAN). Features are whitened ([`SourceInfo::whiten`]), so unit noise has the clip's
//!   spread. `[batch, channels, frames]`.
//! - **Losses** per level: Wasserstein with a spectrally normalized patch discriminator
//!   (GANimator uses WGAN-GP, Gulrajani et al. 2017, whose penalty needs second-order gradients
//!   that burn's autodiff lacks), reconstruction (L1) and foot-contact consistency (weight 5,
//!   [`crate::body`]). The reconstruction is of the clip from a fixed noise `z*` at the
//!   coarsest level, and above it of each level from the resized reconstruction below, whose
//!   path starts from the clip's own coarsest level (not from `G_0(z*)`): the finer
//!   generators learn to restore the detail of the clip from its coarse version, which is
//!   where sampling from the input starts. Its weight is 1000 (GANimator: 50 with WGAN-GP;
//!   with 400 steps a level and spectral normalization, 50 leaves the finer levels unable to
//!   reconstruct at all).
//! - **Training**: level by level with the levels below frozen (SinGAN's schedule; GANimator
//!   trains levels in pairs), `steps_per_level` steps each.
//! - **Sampling** at any length: the level lengths scale with the requested length; the
//!   coarsest level is generated from noise ([`SampleInit::Noise`], GANimator's generation) or
//!   is the input clip at the coarsest level, rearranged to the new length at its own speed
//!   ([`crate::arrange`]) and refined without noise ([`SampleInit::Source`]: the
//!   reconstruction path on an edited coarse input, as in SinGAN's editing and harmonization,
//!   Shaham, Dekel, Michaeli, ICCV 2019, sect. 4).

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor};
use mosum_features::FeatureMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::arrange::{best_map, warp_time};
use crate::backend::{
    default_device, gaussian, noise, pyramid_lengths, resize_time, scalar, scaled_lengths, values,
};
use crate::body::BodyTerms;
use crate::layers::ConvStack;
use crate::model::{Nets, NeuralModel, SampleInit, SourceInfo, load_module, module_bytes};
use crate::train::{MIN_FRAMES, Prepared, Session, prepare};
use crate::{NeuralError, check};

/// Settings of GANimator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GanimatorConfig {
    /// Pyramid levels.
    pub levels: usize,
    /// Length of the coarsest level over the clip's.
    pub coarsest_fraction: f64,
    /// Hidden channels of each generator.
    pub hidden: usize,
    /// Convolutions per generator.
    pub layers: usize,
    /// Kernel size (frames, odd).
    pub kernel: usize,
    /// Hidden channels of each discriminator.
    pub disc_hidden: usize,
    /// Convolutions per discriminator.
    pub disc_layers: usize,
    /// Training steps of each level.
    pub steps_per_level: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Weight of the reconstruction loss.
    pub reconstruction_weight: f32,
    /// Weight of the foot-contact loss.
    pub contact_weight: f32,
    /// Noise amplitude of a level over the reconstruction error of the level below.
    pub noise_ratio: f32,
}

impl Default for GanimatorConfig {
    fn default() -> Self {
        GanimatorConfig {
            levels: 5,
            coarsest_fraction: 0.2,
            hidden: 64,
            layers: 4,
            kernel: 5,
            disc_hidden: 64,
            disc_layers: 4,
            steps_per_level: 400,
            learning_rate: 1e-3,
            reconstruction_weight: 1000.0,
            contact_weight: 5.0,
            noise_ratio: 0.1,
        }
    }
}

impl GanimatorConfig {
    /// Seconds-long settings for tests.
    pub fn tiny() -> GanimatorConfig {
        GanimatorConfig {
            levels: 2,
            coarsest_fraction: 0.5,
            hidden: 8,
            layers: 2,
            disc_hidden: 8,
            disc_layers: 2,
            steps_per_level: 10,
            learning_rate: 1e-3,
            ..GanimatorConfig::default()
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), NeuralError> {
        check(self.levels >= 1, "ganimator.levels", || "must be at least 1".into())?;
        check(
            self.coarsest_fraction > 0.0 && self.coarsest_fraction <= 1.0,
            "ganimator.coarsest_fraction",
            || "must be in (0, 1]".into(),
        )?;
        check(
            self.hidden >= 1 && self.disc_hidden >= 1 && self.layers >= 1 && self.disc_layers >= 1,
            "ganimator.hidden",
            || "sizes must be at least 1".into(),
        )?;
        check(self.kernel % 2 == 1, "ganimator.kernel", || {
            format!("must be odd, got {}", self.kernel)
        })?;
        check(self.steps_per_level >= 1, "ganimator.steps_per_level", || {
            "must be at least 1".into()
        })?;
        check(
            self.learning_rate > 0.0 && self.noise_ratio >= 0.0,
            "ganimator.learning_rate",
            || "must be positive".into(),
        )?;
        Ok(())
    }
}

/// One level's generator.
#[derive(Module, Debug)]
pub(crate) struct Generator {
    net: ConvStack,
}

impl Generator {
    fn new(
        channels: usize,
        config: &GanimatorConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Generator {
        Generator {
            net: ConvStack::new(
                channels,
                config.hidden,
                channels,
                config.layers,
                config.kernel,
                false,
                0.5,
                rng,
                device,
            ),
        }
    }
}

/// What sampling needs besides the weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct State {
    /// Level lengths at training, coarsest first.
    lengths: Vec<usize>,
    /// Noise amplitude of each level (1 at the coarsest), in channel deviations.
    amplitudes: Vec<f32>,
    /// The fixed reconstruction noise of the coarsest level, `[channels, lengths[0]]`.
    reconstruction_noise: Vec<f32>,
}

/// Runs the pyramid `generators` (coarsest first) from `start` (the coarsest level's input:
/// noise times `std`, or a resized clip with `from_clip`) through the given lengths, with
/// fresh noise from `rng` at the finer levels (none when `rng` is `None`).
fn run_pyramid(
    generators: &[Generator],
    amplitudes: &[f32],
    lengths: &[usize],
    start: Tensor<3>,
    from_clip: bool,
    mut rng: Option<&mut ChaCha8Rng>,
) -> Tensor<3> {
    let device = start.device();
    let [batch, channels, _] = start.dims();
    let mut x = if from_clip { start } else { generators[0].net.forward(start) };
    for (level, generator) in generators.iter().enumerate().skip(1) {
        let up = resize_time(x, lengths[level]);
        let input = match rng.as_deref_mut() {
            Some(rng) => {
                let z = noise(rng, [batch, channels, lengths[level]], &device);
                up.clone() + z * amplitudes[level]
            }
            None => up.clone(),
        };
        x = up + generator.net.forward(input);
    }
    x
}

/// The trained pyramid, on the plain device.
#[derive(Debug)]
pub(crate) struct Trained {
    state: State,
    generators: Vec<Generator>,
}

impl Trained {
    fn empty(channels: usize, config: &GanimatorConfig) -> Generator {
        Generator::new(channels, config, &mut ChaCha8Rng::seed_from_u64(0), &default_device())
    }

    /// `(state, weight records)` for the model file.
    pub(crate) fn parts(&self) -> Result<(serde_json::Value, Vec<Vec<u8>>), NeuralError> {
        let state =
            serde_json::to_value(&self.state).map_err(|e| NeuralError::Format(e.to_string()))?;
        let records =
            self.generators.iter().map(|g| module_bytes(g.clone())).collect::<Result<_, _>>()?;
        Ok((state, records))
    }

    /// Rebuilds the networks from [`Trained::parts`].
    pub(crate) fn from_parts(
        channels: usize,
        config: &GanimatorConfig,
        state: serde_json::Value,
        records: &[Vec<u8>],
    ) -> Result<Trained, NeuralError> {
        let state: State = serde_json::from_value(state)
            .map_err(|e| NeuralError::Format(format!("GANimator state: {e}")))?;
        if records.is_empty()
            || records.len() != state.lengths.len()
            || state.amplitudes.len() != records.len()
        {
            return Err(NeuralError::Format(format!(
                "GANimator has {} levels, {} amplitudes and {} weight records",
                state.lengths.len(),
                state.amplitudes.len(),
                records.len()
            )));
        }
        let generators = records
            .iter()
            .map(|r| load_module(Trained::empty(channels, config), r))
            .collect::<Result<_, _>>()?;
        Ok(Trained { state, generators })
    }

    /// Samples `frames` frames; `x`: the input clip `[1, channels, frames_in]`.
    ///
    /// [`SampleInit::Source`] follows the reconstruction path the finer levels were trained on:
    /// the input resized to the coarsest level, rearranged to the coarsest length at its own
    /// speed ([`crate::arrange`]), then refined without noise. [`SampleInit::Noise`] is
    /// GANimator's random generation.
    pub(crate) fn sample(
        &self,
        x: Tensor<3>,
        frames: usize,
        init: SampleInit,
        rng: &mut ChaCha8Rng,
    ) -> Result<Tensor<3>, NeuralError> {
        let device = x.device();
        let [_, channels, frames_in] = x.dims();
        let floor = MIN_FRAMES.min(frames.max(1));
        let lengths = scaled_lengths(&self.state.lengths, frames.max(1), floor);
        let (start, from_clip, rng) = match init {
            SampleInit::Source => {
                let coarse_len = scaled_lengths(&self.state.lengths, frames_in, floor)[0];
                let coarse = resize_time(x, coarse_len);
                let map = best_map(&coarse, lengths[0])?;
                (warp_time(coarse, &map), true, None)
            }
            SampleInit::Noise => (noise(rng, [1, channels, lengths[0]], &device), false, Some(rng)),
        };
        Ok(run_pyramid(&self.generators, &self.state.amplitudes, &lengths, start, from_clip, rng))
    }
}

fn snapshot(
    session: &Session<'_>,
    info: &SourceInfo,
    config: &GanimatorConfig,
    state: &State,
    generators: &[Generator],
) -> Result<NeuralModel, NeuralError> {
    let channels = info.channel_std.len();
    let generators = generators
        .iter()
        .map(|g| load_module(Trained::empty(channels, config), &module_bytes(g.clone())?))
        .collect::<Result<Vec<_>, _>>()?;
    let state = State {
        amplitudes: state.amplitudes[..generators.len()].to_vec(),
        lengths: state.lengths[..generators.len()].to_vec(),
        ..state.clone()
    };
    Ok(NeuralModel {
        config: session.config.clone(),
        source: info.clone(),
        report: session.report(),
        nets: Nets::Ganimator(Trained { state, generators }),
    })
}

/// Trains the model on `source`, level by level.
pub(crate) fn train(
    source: &FeatureMatrix,
    config: &GanimatorConfig,
    session: &mut Session<'_>,
) -> Result<NeuralModel, NeuralError> {
    let Prepared { frames, channels, info, device, mut rng, clip } =
        prepare(source, session.options.seed)?;
    let lengths = pyramid_lengths(frames, config.levels, config.coarsest_fraction, MIN_FRAMES);
    let mut state = State {
        lengths: lengths.clone(),
        amplitudes: vec![1.0; lengths.len()],
        reconstruction_noise: gaussian(&mut rng, channels * lengths[0]),
    };
    let z_star = Tensor::<3>::from_data(
        burn::tensor::TensorData::new(
            state.reconstruction_noise.clone(),
            [1, channels, lengths[0]],
        ),
        &device,
    );
    let mut generators: Vec<Generator> = Vec::with_capacity(lengths.len());
    // The finished levels without autodiff: forward passes whose graph no backward pass would
    // consume stay off the autodiff device (burn keeps such graphs alive).
    let mut frozen: Vec<Generator> = Vec::with_capacity(lengths.len());
    let plain = device.clone().inner();
    let mut reconstruction: Option<Tensor<3>> = None;
    for (level, &len) in lengths.iter().enumerate() {
        let real = resize_time(clip.clone(), len);
        let level_features = source.with_data(
            len,
            crate::backend::tensor_to_rows(info.unwhiten(real.clone().detach()))?,
        )?;
        let body = BodyTerms::new(&level_features, &info.channel_std, &device)?;
        // Noise amplitude from the reconstruction error of the level below.
        let up_rec = reconstruction.as_ref().map(|r| resize_time(r.clone(), len).detach());
        if let Some(up) = &up_rec {
            let mse = values((up.clone() - real.clone()).powf_scalar(2.0).mean())?[0];
            state.amplitudes[level] = config.noise_ratio * mse.sqrt();
        }
        let mut generator = Generator::new(channels, config, &mut rng, &device);
        let mut discriminator = ConvStack::new(
            channels,
            config.disc_hidden,
            1,
            config.disc_layers,
            config.kernel,
            true,
            1.0,
            &mut rng,
            &device,
        );
        let adam = AdamConfig::new().with_beta_1(0.5).with_beta_2(0.99);
        let (mut opt_g, mut opt_d) = (adam.init(), adam.init());
        let stage = format!("level {}/{}", level + 1, lengths.len());
        let share = (level + 1) as f64 / lengths.len() as f64;
        for _ in 0..config.steps_per_level {
            if session.should_stop() || session.out_of_time(share) {
                break;
            }
            // A sample of the frozen levels below (resized, `base`), then this level on it.
            let (input, base) = if level == 0 {
                (noise(&mut rng, [1, channels, len], &device), None)
            } else {
                let start = noise(&mut rng, [1, channels, lengths[0]], &plain);
                let x =
                    run_pyramid(&frozen, &state.amplitudes, &lengths, start, false, Some(&mut rng));
                let up = resize_time(x.autodiff(), len);
                let z = noise(&mut rng, [1, channels, len], &device);
                (up.clone() + z * state.amplitudes[level], Some(up))
            };
            let generate = |g: &Generator| match &base {
                Some(base) => base.clone() + g.net.forward(input.clone()),
                None => g.net.forward(input.clone()),
            };
            let fake = match &base {
                Some(base) => {
                    base.clone() + generator.valid().net.forward(input.clone().inner()).autodiff()
                }
                None => generator.valid().net.forward(input.clone().inner()).autodiff(),
            };
            let loss_d =
                discriminator.forward(fake).mean() - discriminator.forward(real.clone()).mean();
            let d_value = scalar(loss_d.clone());
            let grads = GradientsParams::from_grads(loss_d.backward(), &discriminator);
            discriminator = opt_d.step(config.learning_rate, discriminator, grads);

            let fake = generate(&generator);
            let adversarial = -discriminator.forward(fake.clone()).mean();
            let rec = match &up_rec {
                None => generator.net.forward(z_star.clone()),
                Some(up) => up.clone() + generator.net.forward(up.clone()),
            };
            let reconstruction_loss = (rec - real.clone()).abs().mean();
            let contact = body.contact_loss(fake);
            let losses = [
                ("d", d_value),
                ("adv", scalar(adversarial.clone())),
                ("rec", scalar(reconstruction_loss.clone())),
                ("contact", scalar(contact.clone())),
            ];
            let total = adversarial
                + reconstruction_loss * config.reconstruction_weight
                + contact * config.contact_weight;
            let grads = GradientsParams::from_grads(total.backward(), &generator);
            generator = opt_g.step(config.learning_rate, generator, grads);
            session.step_done(&stage, &losses)?;
            if session.checkpoint_due() {
                let mut all: Vec<Generator> = generators.clone();
                all.push(generator.clone());
                let model = snapshot(session, &info, config, &state, &all)?;
                session.checkpoint(&model);
            }
        }
        // The reconstruction path the next level learns to refine (and whose error sets its
        // noise amplitude): the clip itself at the coarsest level, where sampling from the
        // input starts, then each level's refinement of it.
        let rec = match &up_rec {
            None => real.clone(),
            Some(up) => up.clone() + generator.net.forward(up.clone()),
        };
        reconstruction = Some(rec.detach());
        frozen.push(generator.valid());
        generators.push(generator);
        if session.should_stop() {
            break;
        }
    }
    snapshot(session, &info, config, &state, &generators)
}
