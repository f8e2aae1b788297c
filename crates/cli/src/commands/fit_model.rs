//! `mosum fit --model MODEL`: retimes a clip with a trained model (from `mosum train`) through
//! the same pipeline as patch synthesis: about 30 fps inside, the model's synthesis, decoding,
//! the input's frame rate and the clean-up (feet, floor, translation).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use mosum_motion::Motion;
use mosum_neural::{NeuralModel, SampleInit, SampleOptions};
use mosum_synth::{RetimeConfig, Retimed, retime_external};
use serde_json::json;

use crate::args::{FitArgs, InitArg};
use crate::commands::Ui;
use crate::commands::fit::{cleanup_config, retime_config, to_input_layout};
use crate::commands::train::read_model;
use crate::input::load;
use crate::output::OutputPlan;

impl From<InitArg> for SampleInit {
    fn from(init: InitArg) -> SampleInit {
        match init {
            InitArg::Source => SampleInit::Source,
            InitArg::Noise => SampleInit::Noise,
        }
    }
}

/// Retimes `motion` to `config.target` with `model` (sampling with `options`), cleaned up.
pub(crate) fn retime_with_model(
    motion: &Motion,
    model: &NeuralModel,
    config: &RetimeConfig,
    options: &SampleOptions,
) -> Result<Retimed> {
    let retimed = retime_external(motion, config, model.kind().name(), &mut |features, frames| {
        model.synthesize(features, frames, options).map_err(|e| Box::new(e) as Box<_>)
    })?;
    Ok(retimed)
}

pub(crate) fn run(args: &FitArgs, model_path: &Path, ui: &Ui) -> Result<()> {
    let started = Instant::now();
    if args.patch.variations.is_some()
        || !args.content.keep.is_empty()
        || !args.content.drop.is_empty()
    {
        bail!("--model retimes with a trained model; --variations, --keep and --drop do not apply");
    }
    if let Some(input) = args.input.input.as_deref()
        && input.is_dir()
    {
        bail!("{}: --model retimes one clip at a time; give a file", input.display());
    }
    run_loaded(args, model_path, ui, started)
}

fn run_loaded(args: &FitArgs, model_path: &Path, ui: &Ui, started: Instant) -> Result<()> {
    let mut inputs: Vec<&Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    inputs.push(model_path);
    let plan = OutputPlan::check(&args.output.output, &inputs, args.output.force)?;
    let report_plan = match &args.report {
        Some(path) => {
            let mut taken = inputs.clone();
            taken.push(&args.output.output);
            Some(OutputPlan::check(path, &taken, args.output.force)?)
        }
        None => None,
    };
    let model = read_model(model_path)?;
    let loaded = load(&args.input, &args.read, ui)?;
    model.check_skeleton(loaded.motion.skeleton()).with_context(|| {
        format!("{}: cannot be retimed with the model {}", loaded.name, model_path.display())
    })?;
    let mut config = retime_config(&args.length, mosum_synth::Method::Resample, args.seed);
    config.external_polish.enabled = !args.content.no_polish;
    config.cleanup = cleanup_config(args);
    let options = SampleOptions { seed: args.seed, init: args.init.into() };
    let run_started = Instant::now();
    let retimed =
        retime_with_model(&loaded.motion, &model, &config, &options).with_context(|| {
            format!("{}: cannot retime with the model {}", loaded.name, model_path.display())
        })?;
    let run_secs = run_started.elapsed().as_secs_f64();
    let bytes = to_input_layout(&loaded, &retimed.motion, &retimed.copies)?;
    plan.write(bytes.as_bytes())?;
    let frames = retimed.motion.num_frames();
    ui.note(&format!(
        "wrote {} ({} -> {} frames, {:.2} s -> {:.2} s, model {} from {}, init {:?}, seed {})",
        plan.path().display(),
        loaded.motion.num_frames(),
        frames,
        loaded.motion.duration_secs(),
        frames as f64 * loaded.motion.frame_time_secs(),
        model.kind().name(),
        model_path.display(),
        options.init,
        args.seed
    ));
    if let Some(report_plan) = report_plan {
        let report = json!({
            "mosum_version": env!("CARGO_PKG_VERSION"),
            "command": std::env::args().collect::<Vec<_>>(),
            "input": loaded.name,
            "model": model_path.display().to_string(),
            "model_config": model.config(),
            "model_training": model.report(),
            "sample": options,
            "config": config,
            "seed": args.seed,
            "input_frames": loaded.motion.num_frames(),
            "output_frames": frames,
            "synthesis_fps": retimed.synthesis_fps,
            "cleanup": retimed.cleanup,
            "reference_pose": retimed.reference_pose,
            "timings_secs": { "stages": retimed.timings, "run": run_secs, "total": started.elapsed().as_secs_f64() },
            "source_times": retimed.time_map.times(),
        });
        report_plan.write(&serde_json::to_vec_pretty(&report)?)?;
        ui.note(&format!("wrote {}", report_plan.path().display()));
    }
    Ok(())
}
