//! InGAN-based retiming (Shocher, Bagon, Isola, Irani, "InGAN: Capturing and Retargeting the
//! DNA of a Natural Image", ICCV 2019), in time instead of space.
//!
//! - **Generator** `G(x, T)`: an encoder (1-D convolutions over time) on the input clip, a
//!   resize of its features and of the clip itself to `T` frames inside the network, and a
//!   decoder that adds a correction to the resized clip. `x`: `[batch, channels, frames]`,
//!   output `[batch, channels, T]`.
//! - **Time maps**: besides the resize, `G(x, M)` plays the features and the clip along a time
//!   map `M` ([`crate::arrange`]: speed 1 with a few jumps), which keeps the speed of the
//!   content where a resize would change it; a share `map_share` of the training steps uses a
//!   map with jumps at random places, and sampling uses one with the jumps at the most
//!   similar windows, so the decoder learns to hide the seams.
//! - **Inverse pass**: `G(G(x, T), frames)` must give `x` back (L1 reconstruction loss); for a
//!   map, `G(G(x, M), M^-1)` must give back the source frames `M` shows.
//! - **Multi-scale patch discriminator**: the same small network design at scales `x`,
//!   `x / sqrt 2`, `x / 2`, ... in time, one score per frame, averaged.
//! - **Loss**: Wasserstein (Arjovsky et al. 2017). InGAN uses WGAN-GP (Gulrajani et al. 2017),
//!   whose gradient penalty needs second-order gradients that burn's autodiff does not have;
//!   the discriminator is spectrally normalized instead (see [`crate::layers::Conv`]).
//!   Plus a foot-contact loss and a root-translation loss ([`crate::body`]).
//! - **Curriculum**: target lengths `T = s * frames` with `s` log-uniform in a range that widens
//!   from about 1 to `[min_scale, max_scale]` over the first `widen_fraction` of the steps
//!   (InGAN widens from 1 to 0.15..2.25 over 10k iterations).
//!
//! Training runs on random windows of `crop_frames` frames (the networks are fully
//! convolutional); sampling maps the whole clip to the requested length along a time map,
//! without noise.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::leaky_relu;
use burn::tensor::{Device, Tensor};
use mosum_features::FeatureMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::arrange::{best_map, inverse_map, random_map, warp_time};
use crate::backend::{default_device, random_windows, resize_time, scalar};
use crate::body::BodyTerms;
use crate::layers::{ConvStack, LEAK};
use crate::model::{Nets, NeuralModel, SampleInit, SourceInfo, load_module, module_bytes};
use crate::train::{MIN_FRAMES, Prepared, Session, prepare};
use crate::{NeuralError, check};

/// Settings of the InGAN-based model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InganConfig {
    /// Hidden channels of the generator.
    pub hidden: usize,
    /// Kernel size (frames, odd) of every convolution.
    pub kernel: usize,
    /// Convolutions of the encoder.
    pub encoder_layers: usize,
    /// Convolutions of the decoder.
    pub decoder_layers: usize,
    /// Hidden channels of the discriminator.
    pub disc_hidden: usize,
    /// Convolutions of the discriminator at each scale.
    pub disc_layers: usize,
    /// Scales of the discriminator (factor sqrt 2 apart).
    pub disc_scales: usize,
    /// Training steps (one discriminator and one generator update each).
    pub steps: usize,
    /// Frames of each training window.
    pub crop_frames: usize,
    /// Windows per step.
    pub batch: usize,
    /// Smallest length factor of the curriculum.
    pub min_scale: f64,
    /// Largest length factor of the curriculum.
    pub max_scale: f64,
    /// Share of the steps over which the factor range widens to its full size.
    pub widen_fraction: f64,
    /// Share of the steps whose transform is a time map with jumps at random places
    /// ([`crate::arrange`], what sampling uses) instead of InGAN's resize.
    pub map_share: f64,
    /// Adam learning rate of both networks.
    pub learning_rate: f64,
    /// Weight of the L1 reconstruction (inverse pass) loss.
    pub reconstruction_weight: f32,
    /// Weight of the foot-contact loss.
    pub contact_weight: f32,
    /// Weight of the root-translation loss.
    pub root_weight: f32,
}

impl Default for InganConfig {
    fn default() -> Self {
        InganConfig {
            hidden: 64,
            kernel: 5,
            encoder_layers: 2,
            decoder_layers: 3,
            disc_hidden: 64,
            disc_layers: 3,
            disc_scales: 3,
            steps: 1000,
            crop_frames: 160,
            batch: 2,
            min_scale: 0.5,
            max_scale: 2.0,
            widen_fraction: 0.5,
            map_share: 0.75,
            learning_rate: 2e-4,
            reconstruction_weight: 10.0,
            contact_weight: 1.0,
            root_weight: 1.0,
        }
    }
}

impl InganConfig {
    /// Seconds-long settings for tests.
    pub fn tiny() -> InganConfig {
        InganConfig {
            hidden: 8,
            encoder_layers: 1,
            decoder_layers: 1,
            disc_hidden: 8,
            disc_layers: 2,
            disc_scales: 2,
            steps: 16,
            crop_frames: 48,
            batch: 1,
            learning_rate: 1e-3,
            ..InganConfig::default()
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), NeuralError> {
        check(self.hidden >= 1 && self.disc_hidden >= 1, "ingan.hidden", || {
            "must be at least 1".into()
        })?;
        check(self.kernel % 2 == 1, "ingan.kernel", || {
            format!("must be odd, got {}", self.kernel)
        })?;
        check(
            self.encoder_layers >= 1 && self.decoder_layers >= 1 && self.disc_layers >= 1,
            "ingan.layers",
            || "must be at least 1".into(),
        )?;
        check(self.disc_scales >= 1, "ingan.disc_scales", || "must be at least 1".into())?;
        check(self.steps >= 1 && self.batch >= 1, "ingan.steps", || {
            "steps and batch must be at least 1".into()
        })?;
        check(self.crop_frames >= MIN_FRAMES, "ingan.crop_frames", || {
            format!("must be at least {MIN_FRAMES}")
        })?;
        check(
            self.min_scale > 0.0
                && self.min_scale <= 1.0
                && self.max_scale >= 1.0
                && self.max_scale.is_finite(),
            "ingan.min_scale",
            || "need 0 < min_scale <= 1 <= max_scale".into(),
        )?;
        check(
            self.widen_fraction > 0.0 && self.widen_fraction <= 1.0,
            "ingan.widen_fraction",
            || "must be in (0, 1]".into(),
        )?;
        check((0.0..=1.0).contains(&self.map_share), "ingan.map_share", || {
            "must be in [0, 1]".into()
        })?;
        check(self.learning_rate > 0.0, "ingan.learning_rate", || "must be positive".into())?;
        Ok(())
    }
}

/// The generator `G(x, T)`.
#[derive(Module, Debug)]
pub(crate) struct Generator {
    encoder: ConvStack,
    decoder: ConvStack,
}

impl Generator {
    fn new(
        channels: usize,
        config: &InganConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Generator {
        let (h, k) = (config.hidden, config.kernel);
        Generator {
            encoder: ConvStack::new(
                channels,
                h,
                h,
                config.encoder_layers,
                k,
                false,
                1.0,
                rng,
                device,
            ),
            decoder: ConvStack::new(
                h + channels,
                h,
                channels,
                config.decoder_layers,
                k,
                false,
                0.1,
                rng,
                device,
            ),
        }
    }

    /// `x`: `[batch, channels, frames]` -> `[batch, channels, to]` (InGAN's geometric
    /// retarget: the features resized in time).
    pub(crate) fn forward(&self, x: Tensor<3>, to: usize) -> Tensor<3> {
        self.transform(x, |t| resize_time(t, to))
    }

    /// `x`: `[batch, channels, frames]` -> `[batch, channels, map.len()]`, the features played
    /// along the time map `map` ([`crate::arrange`]) instead of resized.
    pub(crate) fn forward_map(&self, x: Tensor<3>, map: &[usize]) -> Tensor<3> {
        self.transform(x, |t| warp_time(t, map))
    }

    fn transform(&self, x: Tensor<3>, retarget: impl Fn(Tensor<3>) -> Tensor<3>) -> Tensor<3> {
        let features = leaky_relu(self.encoder.forward(x.clone()), LEAK);
        let moved = retarget(x);
        let features = retarget(features);
        moved.clone() + self.decoder.forward(Tensor::cat(vec![features, moved], 1))
    }
}

/// The multi-scale patch discriminator.
#[derive(Module, Debug)]
struct Discriminator {
    scales: Vec<ConvStack>,
}

impl Discriminator {
    fn new(
        channels: usize,
        config: &InganConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Discriminator {
        let scales = (0..config.disc_scales)
            .map(|_| {
                ConvStack::new(
                    channels,
                    config.disc_hidden,
                    1,
                    config.disc_layers + 1,
                    config.kernel,
                    true,
                    1.0,
                    rng,
                    device,
                )
            })
            .collect();
        Discriminator { scales }
    }

    /// Mean patch score over the scales; `x`: `[batch, channels, frames]`.
    fn score(&self, x: Tensor<3>) -> Tensor<1> {
        let frames = x.dims()[2];
        let count = self.scales.len() as f32;
        let mut total: Option<Tensor<1>> = None;
        for (k, net) in self.scales.iter().enumerate() {
            let len =
                ((frames as f64 / 2f64.sqrt().powi(k as i32)).round() as usize).max(MIN_FRAMES);
            let score = net.forward(resize_time(x.clone(), len)).mean();
            total = Some(match total {
                Some(t) => t + score,
                None => score,
            });
        }
        total.unwrap_or_else(|| Tensor::zeros([1], &x.device())) / count
    }
}

/// The trained generator, on the plain device.
#[derive(Debug)]
pub(crate) struct Trained {
    generator: Generator,
}

impl Trained {
    fn empty(channels: usize, config: &InganConfig) -> Generator {
        Generator::new(channels, config, &mut ChaCha8Rng::seed_from_u64(0), &default_device())
    }

    fn from_training(
        channels: usize,
        config: &InganConfig,
        generator: &Generator,
    ) -> Result<Trained, NeuralError> {
        let bytes = module_bytes(generator.clone())?;
        Ok(Trained { generator: load_module(Trained::empty(channels, config), &bytes)? })
    }

    /// `(state, weight records)` for the model file.
    pub(crate) fn parts(&self) -> Result<(serde_json::Value, Vec<Vec<u8>>), NeuralError> {
        Ok((serde_json::Value::Null, vec![module_bytes(self.generator.clone())?]))
    }

    /// Rebuilds the networks from [`Trained::parts`].
    pub(crate) fn from_parts(
        channels: usize,
        config: &InganConfig,
        records: &[Vec<u8>],
    ) -> Result<Trained, NeuralError> {
        let [generator] = records else {
            return Err(NeuralError::Format(format!(
                "InGAN needs 1 weight record, found {}",
                records.len()
            )));
        };
        Ok(Trained { generator: load_module(Trained::empty(channels, config), generator)? })
    }

    /// The whole clip `x` (`[1, channels, frames]`) mapped to `frames` frames along a time map
    /// ([`crate::arrange`]): the jumps at the most similar windows with [`SampleInit::Source`],
    /// at random places with [`SampleInit::Noise`].
    pub(crate) fn sample(
        &self,
        x: Tensor<3>,
        frames: usize,
        init: SampleInit,
        rng: &mut ChaCha8Rng,
    ) -> Result<Tensor<3>, NeuralError> {
        let map = match init {
            SampleInit::Source => best_map(&x, frames.max(1))?,
            SampleInit::Noise => random_map(rng, x.dims()[2], frames.max(1)),
        };
        Ok(self.generator.forward_map(x, &map))
    }
}

fn snapshot(
    session: &Session<'_>,
    info: &SourceInfo,
    config: &InganConfig,
    generator: &Generator,
) -> Result<NeuralModel, NeuralError> {
    Ok(NeuralModel {
        config: session.config.clone(),
        source: info.clone(),
        report: session.report(),
        nets: Nets::Ingan(Trained::from_training(info.channel_std.len(), config, generator)?),
    })
}

/// Trains the model on `source`.
pub(crate) fn train(
    source: &FeatureMatrix,
    config: &InganConfig,
    session: &mut Session<'_>,
) -> Result<NeuralModel, NeuralError> {
    let Prepared { frames: _, channels, info, device, mut rng, clip } =
        prepare(source, session.options.seed)?;
    let body = BodyTerms::new(source, &info.channel_std, &device)?;
    let mut generator = Generator::new(channels, config, &mut rng, &device);
    let mut discriminator = Discriminator::new(channels, config, &mut rng, &device);
    let adam = AdamConfig::new().with_beta_1(0.5).with_beta_2(0.99);
    let (mut opt_g, mut opt_d) = (adam.init(), adam.init());
    let lr = config.learning_rate;
    let widen_steps = (config.steps as f64 * config.widen_fraction).max(1.0);
    for step in 0..config.steps {
        if session.should_stop() || session.out_of_time(1.0) {
            break;
        }
        let width = (0.1 + 0.9 * step as f64 / widen_steps).min(1.0);
        let (lo, hi) = (config.min_scale.ln() * width, config.max_scale.ln() * width);
        let factor = rng.random_range(lo..=hi).exp();
        let real =
            random_windows(&mut rng, std::slice::from_ref(&clip), config.crop_frames, config.batch)
                .remove(0);
        let len = real.dims()[2];
        let to = ((len as f64 * factor).round() as usize).max(MIN_FRAMES);

        // The transform: a time map with random jumps, or InGAN's resize; the inverse pass
        // maps the result back (for a map, to the source frames it shows).
        let map = rng.random_bool(config.map_share).then(|| random_map(&mut rng, len, to));
        let forward = |g: &Generator, x: Tensor<3>| match &map {
            Some(map) => g.forward_map(x, map),
            None => g.forward(x, to),
        };
        // Without autodiff: burn keeps graphs alive that no backward pass consumes.
        let fake = forward(&generator.valid(), real.clone().inner()).autodiff();
        let loss_d = discriminator.score(fake) - discriminator.score(real.clone());
        let d_value = scalar(loss_d.clone());
        let grads = GradientsParams::from_grads(loss_d.backward(), &discriminator);
        discriminator = opt_d.step(lr, discriminator, grads);

        let fake = forward(&generator, real.clone());
        let adversarial = -discriminator.score(fake.clone());
        let reconstruction = match &map {
            Some(map) => {
                let (inverse, present) = inverse_map(map, len);
                (generator.forward_map(fake.clone(), &inverse) - warp_time(real.clone(), &present))
                    .abs()
                    .mean()
            }
            None => (generator.forward(fake.clone(), len) - real.clone()).abs().mean(),
        };
        let contact = body.contact_loss(fake.clone());
        let root = body.root_loss(fake, real);
        let losses = [
            ("d", d_value),
            ("adv", scalar(adversarial.clone())),
            ("rec", scalar(reconstruction.clone())),
            ("contact", scalar(contact.clone())),
            ("root", scalar(root.clone())),
        ];
        let total = adversarial
            + reconstruction * config.reconstruction_weight
            + contact * config.contact_weight
            + root * config.root_weight;
        let grads = GradientsParams::from_grads(total.backward(), &generator);
        generator = opt_g.step(lr, generator, grads);
        session.step_done("ingan", &losses)?;
        if session.checkpoint_due() {
            let model = snapshot(session, &info, config, &generator)?;
            session.checkpoint(&model);
        }
    }
    snapshot(session, &info, config, &generator)
}
