//! `mosum bench-models`: trains each learned model on each clip (resampled to 30 fps and cut to
//! `--frames` frames), retimes the clip to a 0.5x summary and a 2x expansion with it, measures
//! the results with mosum-metrics (as `mosum eval` does) beside the training-free `patch` and
//! `content` methods on the same cut clip, and prints one Markdown table.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use mosum_metrics::{Evaluation, MetricsConfig, evaluate};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;
use mosum_neural::{ModelConfig, ModelKind, SampleOptions, TrainOptions};
use mosum_synth::{Method, RetimeConfig, TargetLength, retime};

use crate::args::BenchModelsArgs;
use crate::commands::Ui;
use crate::commands::fit_model::retime_with_model;
use crate::commands::train::training_features;
use crate::input::load_path;

/// One row of the table.
struct Row {
    clip: String,
    method: String,
    scale: f64,
    train_secs: Option<f64>,
    steps: Option<usize>,
    fit_secs: f64,
    result: Result<Evaluation, String>,
}

fn table(rows: &[Row]) -> String {
    let header = "| clip | method | length | train s | steps | fit s | coverage | unique cov | intact | local div | global div | sliding | jerk | jump | speed | drift | order |";
    let mut out = String::from(header);
    out.push('\n');
    out.push_str(&"|---".repeat(17));
    out.push_str("|\n");
    let opt = |v: Option<f64>, digits: usize| v.map_or("n/a".into(), |v| format!("{v:.digits$}"));
    for r in rows {
        let _ = write!(
            out,
            "| {} | {} | {}x | {} | {} | {:.2} |",
            r.clip,
            r.method,
            r.scale,
            r.train_secs.map_or("-".into(), |s| format!("{s:.0}")),
            r.steps.map_or("-".into(), |s| s.to_string()),
            r.fit_secs
        );
        match &r.result {
            Ok(e) => {
                let p = &e.physical;
                let _ = writeln!(
                    out,
                    " {:.3} | {} | {} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} |",
                    e.coverage,
                    opt(e.unique_coverage, 3),
                    opt(e.distinctive.intact, 2),
                    e.local_diversity,
                    e.global_diversity.cost,
                    opt(p.foot_sliding.ratio, 2),
                    opt(p.jerk.ratio, 2),
                    opt(p.largest_jump.ratio, 2),
                    opt(p.joint_speed.ratio, 2),
                    opt(p.drift.ratio, 2),
                    opt(e.order, 2)
                );
            }
            Err(error) => {
                let _ = writeln!(out, " failed: {error} |{}", " |".repeat(10));
            }
        }
    }
    out
}

/// The clip resampled to exactly 30 fps and cut to its first `frames` frames.
fn prepare(motion: &Motion, frames: usize) -> Result<Motion> {
    let at30 = resample_to_frame_time(motion, 1.0 / 30.0)?;
    let keep: Vec<usize> = (0..frames.min(at30.num_frames())).collect();
    Ok(at30.select_frames(&keep))
}

pub(crate) fn run(args: &BenchModelsArgs, ui: &Ui) -> Result<()> {
    if args.clips.is_empty() {
        bail!("give one or more BVH clips to train on");
    }
    let kinds: Vec<ModelKind> = args.models.iter().map(|&m| m.into()).collect();
    let scales = [0.5, 2.0];
    let metrics = MetricsConfig::default();
    let mut rows = Vec::new();
    for path in &args.clips {
        let loaded = load_path(path, &args.read, ui)?;
        let clip = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let source = prepare(&loaded.motion, args.frames)
            .with_context(|| format!("{}: cannot prepare", path.display()))?;
        ui.note(&format!("{clip}: {} frames at 30 fps", source.num_frames()));
        for method in [Method::Patch(Default::default()), Method::Content(Box::default())] {
            for scale in scales {
                let config = RetimeConfig::new(TargetLength::Scale(scale), method.clone());
                let started = Instant::now();
                let result = retime(&source, &config, None, &mut |_| {});
                let fit_secs = started.elapsed().as_secs_f64();
                let result = result.map_err(|e| format!("{e:#}")).and_then(|r| {
                    evaluate(&source, &r.motion, &metrics).map_err(|e| e.to_string())
                });
                rows.push(Row {
                    clip: clip.clone(),
                    method: method.name().into(),
                    scale,
                    train_secs: None,
                    steps: None,
                    fit_secs,
                    result,
                });
            }
        }
        let features = training_features(&source)?;
        for &kind in &kinds {
            let mut config = ModelConfig::default_for(kind);
            if let Some(steps) = args.steps {
                config.set_steps(steps);
            }
            let options = TrainOptions {
                seed: args.seed,
                max_secs: args.minutes.map(|m| m * 60.0),
                checkpoint_every: 0,
            };
            ui.note(&format!("{clip}: training {} ({} steps)", kind.name(), config.steps()));
            let model = mosum_neural::train(&features, &config, &options, &mut ())
                .with_context(|| format!("{clip}: training {} failed", kind.name()))?;
            let report = model.report();
            ui.note(&format!(
                "{clip}: {} trained, {} steps in {:.0} s",
                kind.name(),
                report.steps_done,
                report.secs
            ));
            // Each model as `fit --model` runs it (its result polished by patch matching), and
            // its raw output (`--no-polish`).
            for (scale, polish) in scales.iter().flat_map(|&s| [(s, true), (s, false)]) {
                let mut config = RetimeConfig {
                    seed: args.seed,
                    ..RetimeConfig::new(TargetLength::Scale(scale), Method::Resample)
                };
                config.external_polish.enabled = polish;
                let sample = SampleOptions { seed: args.seed, init: args.init.into() };
                let started = Instant::now();
                let result = retime_with_model(&source, &model, &config, &sample);
                let fit_secs = started.elapsed().as_secs_f64();
                let result = result.map_err(|e| format!("{e:#}")).and_then(|r| {
                    evaluate(&source, &r.motion, &metrics).map_err(|e| e.to_string())
                });
                let name =
                    if polish { kind.name().to_string() } else { format!("{} raw", kind.name()) };
                rows.push(Row {
                    clip: clip.clone(),
                    method: name,
                    scale,
                    train_secs: Some(report.secs),
                    steps: Some(report.steps_done),
                    fit_secs,
                    result,
                });
            }
        }
    }
    print!("{}", table(&rows));
    println!(
        "\nseed {}, init {:?}, {} frames at 30 fps per clip; train s and fit s are wall seconds",
        args.seed, args.init, args.frames
    );
    Ok(())
}
