//! Training: options, progress reports, the loss history and the loop bookkeeping that the three
//! models share (time limit, checkpoints, stopping, divergence checks).

use std::time::Instant;

use burn::tensor::{Device, Tensor};
use mosum_features::FeatureMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::backend::{default_device, rows_to_tensor};
use crate::model::{NeuralModel, SourceInfo};
use crate::{ModelConfig, NeuralError, ganimator, ingan, sinddm};

/// Fewest frames at any scale of any model (a clip must have twice as many to train on).
pub(crate) const MIN_FRAMES: usize = 12;

/// What every model's training starts from: the clip's shape and normalization, the autodiff
/// device, the seeded generator and the clip as a tensor `[1, channels, frames]`, whitened
/// ([`SourceInfo::whiten`]).
pub(crate) struct Prepared {
    pub(crate) frames: usize,
    pub(crate) channels: usize,
    pub(crate) info: SourceInfo,
    pub(crate) device: Device,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) clip: Tensor<3>,
}

/// Checks that `source` is long enough to train on and prepares it (see [`Prepared`]).
pub(crate) fn prepare(source: &FeatureMatrix, seed: u64) -> Result<Prepared, NeuralError> {
    let frames = source.num_frames();
    if frames < MIN_FRAMES * 2 {
        return Err(NeuralError::TooShort { frames, needed: MIN_FRAMES * 2 });
    }
    let channels = source.num_channels();
    let info = SourceInfo::of(source);
    let device = default_device().autodiff();
    let rng = ChaCha8Rng::seed_from_u64(seed);
    let clip = info.whiten(rows_to_tensor(source.data(), frames, channels, &device));
    Ok(Prepared { frames, channels, info, device, rng, clip })
}

/// How long and how reproducibly to train.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainOptions {
    /// Seed of the weights, the crops and the noise.
    pub seed: u64,
    /// Stop after this many seconds of training even if steps remain (GANimator gives each
    /// level an equal share).
    pub max_secs: Option<f64>,
    /// Hand a snapshot of the model to [`TrainObserver::checkpoint`] every this many steps
    /// (0: never).
    pub checkpoint_every: usize,
}

/// Where training stands, after each step.
#[derive(Clone, Debug)]
pub struct TrainProgress<'a> {
    /// Steps done so far (all levels).
    pub step: usize,
    /// Steps planned (all levels).
    pub total_steps: usize,
    /// Seconds since training started.
    pub elapsed_secs: f64,
    /// What is being trained (for example `level 2/5`).
    pub stage: &'a str,
    /// This step's losses, by name.
    pub losses: &'a [(&'static str, f32)],
}

/// Receives progress and checkpoints during [`train`]; every method has a default that does
/// nothing.
pub trait TrainObserver {
    /// Called after every step.
    fn progress(&mut self, progress: &TrainProgress<'_>) {
        let _ = progress;
    }
    /// Called with a snapshot every [`TrainOptions::checkpoint_every`] steps.
    fn checkpoint(&mut self, model: &NeuralModel) {
        let _ = model;
    }
    /// Polled after every step; `true` ends training early (the model so far is returned).
    fn should_stop(&mut self) -> bool {
        false
    }
}

impl TrainObserver for () {}

/// Losses recorded during training: `values[i][k]` is loss `names[k]` at step `steps[i]`,
/// averaged over the steps since the previous record.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LossHistory {
    /// Loss names.
    pub names: Vec<String>,
    /// Steps of the records.
    pub steps: Vec<usize>,
    /// One row per record, one value per name.
    pub values: Vec<Vec<f32>>,
}

/// What training did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// The seed used.
    pub seed: u64,
    /// Steps planned.
    pub steps_planned: usize,
    /// Steps done.
    pub steps_done: usize,
    /// Wall time of training, seconds.
    pub secs: f64,
    /// Why training ended before the planned steps (time limit, a stop request), if it did.
    pub stopped_early: Option<String>,
    /// Frames of the training clip (at the synthesis rate).
    pub frames: usize,
    /// The recorded losses.
    pub history: LossHistory,
}

/// Trains the model `config` on `source` (features at the synthesis rate; at least a few
/// dozen frames), reporting through `observer`.
pub fn train(
    source: &FeatureMatrix,
    config: &ModelConfig,
    options: &TrainOptions,
    observer: &mut dyn TrainObserver,
) -> Result<NeuralModel, NeuralError> {
    config.validate()?;
    if let Some(secs) = options.max_secs {
        crate::check(secs.is_finite() && secs > 0.0, "max_secs", || {
            format!("must be positive, got {secs}")
        })?;
    }
    let mut session = Session::new(config, options, source.num_frames(), observer);
    match config {
        ModelConfig::Ingan(c) => ingan::train(source, c, &mut session),
        ModelConfig::Sinddm(c) => sinddm::train(source, c, &mut session),
        ModelConfig::Ganimator(c) => ganimator::train(source, c, &mut session),
    }
}

/// The bookkeeping of one training run.
pub(crate) struct Session<'a> {
    pub(crate) config: ModelConfig,
    pub(crate) options: TrainOptions,
    started: Instant,
    observer: &'a mut dyn TrainObserver,
    step: usize,
    total: usize,
    frames: usize,
    history: LossHistory,
    record_every: usize,
    pending: Vec<f32>,
    pending_count: usize,
    stopped: Option<String>,
}

impl<'a> Session<'a> {
    fn new(
        config: &ModelConfig,
        options: &TrainOptions,
        frames: usize,
        observer: &'a mut dyn TrainObserver,
    ) -> Session<'a> {
        let total = config.steps();
        Session {
            config: config.clone(),
            options: options.clone(),
            started: Instant::now(),
            observer,
            step: 0,
            total,
            frames,
            history: LossHistory::default(),
            record_every: (total / 300).max(1),
            pending: Vec::new(),
            pending_count: 0,
            stopped: None,
        }
    }

    /// Seconds since the start.
    pub(crate) fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Whether the share `fraction` (0..=1) of the time limit is used up.
    pub(crate) fn out_of_time(&mut self, fraction: f64) -> bool {
        match self.options.max_secs {
            Some(limit) if self.elapsed() >= limit * fraction => {
                if fraction >= 1.0 || self.stopped.is_none() {
                    self.stopped.get_or_insert_with(|| format!("time limit of {limit:.0} s"));
                }
                true
            }
            _ => false,
        }
    }

    /// Whether training should end now (a stop request, or the time limit).
    pub(crate) fn should_stop(&mut self) -> bool {
        if self.observer.should_stop() {
            self.stopped = Some("stopped on request".into());
            return true;
        }
        self.stopped.is_some() && self.options.max_secs.is_some_and(|l| self.elapsed() >= l)
    }

    /// Ends one step: checks the losses, records them and reports progress.
    pub(crate) fn step_done(
        &mut self,
        stage: &str,
        losses: &[(&'static str, f32)],
    ) -> Result<(), NeuralError> {
        if let Some(&(loss, value)) = losses.iter().find(|(_, v)| !v.is_finite()) {
            return Err(NeuralError::Diverged { step: self.step, loss, value });
        }
        self.step += 1;
        if self.history.names.is_empty() {
            self.history.names = losses.iter().map(|(n, _)| n.to_string()).collect();
        }
        if self.pending.len() != losses.len() {
            self.pending = vec![0.0; losses.len()];
            self.pending_count = 0;
        }
        for (p, (_, v)) in self.pending.iter_mut().zip(losses) {
            *p += v;
        }
        self.pending_count += 1;
        if self.step.is_multiple_of(self.record_every) && losses.len() == self.history.names.len() {
            let n = self.pending_count as f32;
            self.history.steps.push(self.step);
            self.history.values.push(self.pending.iter().map(|v| v / n).collect());
            self.pending.iter_mut().for_each(|v| *v = 0.0);
            self.pending_count = 0;
        }
        let progress = TrainProgress {
            step: self.step,
            total_steps: self.total,
            elapsed_secs: self.elapsed(),
            stage,
            losses,
        };
        self.observer.progress(&progress);
        Ok(())
    }

    /// Whether this step is a checkpoint step.
    pub(crate) fn checkpoint_due(&self) -> bool {
        let every = self.options.checkpoint_every;
        every > 0 && self.step > 0 && self.step.is_multiple_of(every)
    }

    /// Hands `model` to the observer as a checkpoint.
    pub(crate) fn checkpoint(&mut self, model: &NeuralModel) {
        self.observer.checkpoint(model);
    }

    /// The report so far.
    pub(crate) fn report(&self) -> TrainReport {
        TrainReport {
            seed: self.options.seed,
            steps_planned: self.total,
            steps_done: self.step,
            secs: self.elapsed(),
            stopped_early: (self.step < self.total)
                .then(|| self.stopped.clone().unwrap_or_else(|| "stopped early".into())),
            frames: self.frames,
            history: self.history.clone(),
        }
    }
}
