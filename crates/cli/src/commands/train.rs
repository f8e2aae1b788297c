//! `mosum train`: trains a learned model (InGAN-based, SinDDM-based or GANimator) on one clip
//! at the synthesis rate and writes a model file, with periodic checkpoints, a progress bar of
//! the losses and a PNG of the loss curves.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mosum_features::{EncodeConfig, FeatureMatrix, encode};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;
use mosum_neural::{
    ModelConfig, ModelKind, NeuralModel, TrainObserver, TrainOptions, TrainProgress, TrainReport,
};
use mosum_render::{Curve, plot_curves};
use mosum_synth::pipeline::{MAX_NATIVE_FPS, SYNTHESIS_FPS};

use crate::args::{ModelArg, TrainArgs};
use crate::commands::Ui;
use crate::input::load;
use crate::output::OutputPlan;

impl From<ModelArg> for ModelKind {
    fn from(model: ModelArg) -> ModelKind {
        match model {
            ModelArg::Ingan => ModelKind::Ingan,
            ModelArg::Sinddm => ModelKind::Sinddm,
            ModelArg::Ganimator => ModelKind::Ganimator,
        }
    }
}

/// `motion` at the rate the models run at (resampled to about 30 fps above 40 fps, like the
/// synthesis pipeline) and its features.
pub(crate) fn training_features(motion: &Motion) -> Result<FeatureMatrix> {
    let internal = if motion.fps() > MAX_NATIVE_FPS {
        resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS)
            .context("cannot resample to the synthesis rate")?
    } else {
        motion.clone()
    };
    encode(&internal, &EncodeConfig::default()).context("cannot encode the clip")
}

/// Reads a model file.
pub(crate) fn read_model(path: &Path) -> Result<NeuralModel> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    NeuralModel::from_bytes(&bytes)
        .with_context(|| format!("{}: cannot load the model", path.display()))
}

/// The loss curves of a training report as a PNG.
pub(crate) fn loss_plot(kind: ModelKind, report: &TrainReport) -> Result<Vec<u8>> {
    let history = &report.history;
    let curves: Vec<Curve> = history
        .names
        .iter()
        .enumerate()
        .map(|(k, name)| Curve {
            name: name.clone(),
            points: history
                .steps
                .iter()
                .zip(&history.values)
                .map(|(&step, row)| (step as f64, row.get(k).copied().map_or(f64::NAN, f64::from)))
                .collect(),
        })
        .collect();
    let title = format!(
        "{} losses: {} steps in {:.0} s, seed {}",
        kind.name(),
        report.steps_done,
        report.secs,
        report.seed
    );
    plot_curves(&title, "step", &curves, 720, 110).context("cannot draw the loss curves")
}

/// The bar and the checkpoints of one training run.
struct Observer<'a> {
    bar: &'a ProgressBar,
    checkpoint: &'a OutputPlan,
    checkpoints: usize,
    failure: Option<String>,
}

impl TrainObserver for Observer<'_> {
    fn progress(&mut self, p: &TrainProgress<'_>) {
        self.bar.set_length(p.total_steps as u64);
        self.bar.set_position(p.step as u64);
        let losses: Vec<String> = p.losses.iter().map(|(n, v)| format!("{n} {v:.4}")).collect();
        self.bar.set_message(format!("{} {}", p.stage, losses.join(" ")));
    }

    fn checkpoint(&mut self, model: &NeuralModel) {
        let written = model
            .to_bytes()
            .map_err(anyhow::Error::from)
            .and_then(|bytes| self.checkpoint.write(&bytes));
        match written {
            Ok(()) => self.checkpoints += 1,
            Err(error) => self.failure = Some(format!("{error:#}")),
        }
    }

    fn should_stop(&mut self) -> bool {
        self.failure.is_some()
    }
}

/// A progress bar of steps on a terminal; hidden when stderr is piped or the user asked for quiet.
fn train_bar(ui: &Ui, label: &str) -> ProgressBar {
    if ui.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1);
    let style = ProgressStyle::with_template("{prefix} [{bar:24}] {pos}/{len} {elapsed} {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    bar
}

/// The default loss-plot path: `OUT` with `-loss.png` in place of its extension.
fn default_plot_path(out: &Path) -> PathBuf {
    let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    out.with_file_name(format!("{stem}-loss.png"))
}

pub(crate) fn run(args: &TrainArgs, ui: &Ui) -> Result<()> {
    let kind = ModelKind::from(args.model);
    let mut config = ModelConfig::default_for(kind);
    if let Some(steps) = args.steps {
        config.set_steps(steps);
    }
    config.validate().context("invalid model settings")?;
    let inputs: Vec<&Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    let plan = OutputPlan::check(&args.output, &inputs, args.force)?;
    let plot_path = args.loss_plot.clone().unwrap_or_else(|| default_plot_path(&args.output));
    let mut taken = inputs.clone();
    taken.push(&args.output);
    let plot_plan = OutputPlan::check(&plot_path, &taken, args.force)?;
    let loaded = load(&args.input, &args.read, ui)?;
    let features = training_features(&loaded.motion)
        .with_context(|| format!("{}: cannot prepare the clip", loaded.name))?;
    let options = TrainOptions {
        seed: args.seed,
        max_secs: args.minutes.map(|m| m * 60.0),
        checkpoint_every: args.checkpoint_every,
    };
    ui.note(&format!(
        "training {} on {} ({} frames x {} channels at {:.1} fps), {} steps{}, seed {}",
        kind.name(),
        loaded.name,
        features.num_frames(),
        features.num_channels(),
        1.0 / features.meta().frame_time_secs,
        config.steps(),
        args.minutes.map_or(String::new(), |m| format!(" or {m} min")),
        args.seed
    ));
    let bar = train_bar(ui, kind.name());
    let started = Instant::now();
    let mut observer = Observer { bar: &bar, checkpoint: &plan, checkpoints: 0, failure: None };
    let trained = mosum_neural::train(&features, &config, &options, &mut observer);
    bar.finish_and_clear();
    if let Some(failure) = observer.failure {
        anyhow::bail!("{}: cannot write a checkpoint: {failure}", args.output.display());
    }
    let model = trained.with_context(|| format!("{}: training failed", loaded.name))?;
    plan.write(&model.to_bytes()?)?;
    let report = model.report();
    plot_plan.write(&loss_plot(kind, report)?)?;
    let last: Vec<String> = report
        .history
        .names
        .iter()
        .zip(report.history.values.last().into_iter().flatten())
        .map(|(n, v)| format!("{n} {v:.4}"))
        .collect();
    ui.note(&format!(
        "wrote {} ({} {} steps in {:.1} s{}, {} checkpoints; last losses: {}) and {}",
        args.output.display(),
        kind.name(),
        report.steps_done,
        started.elapsed().as_secs_f64(),
        report.stopped_early.as_ref().map_or(String::new(), |why| format!(", ended early: {why}")),
        observer.checkpoints,
        last.join(", "),
        plot_path.display()
    ));
    Ok(())
}
