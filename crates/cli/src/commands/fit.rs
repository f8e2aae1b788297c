//! `mosum fit`: retimes a clip to an exact length with the chosen method and writes it in the
//! input's own layout (skeleton, channel lists, frame time).

use std::time::Instant;

use anyhow::{Context, Result};
use mosum_synth::seam::SeamConfig;
use mosum_synth::{Method, RetimeConfig, TargetLength, retime};
use serde_json::json;

use crate::args::{FitArgs, LengthArgs, MethodArg};
use crate::commands::Ui;
use crate::input::load;
use crate::output::OutputPlan;

/// The one length the user gave (clap guarantees exactly one).
fn target(length: &LengthArgs) -> TargetLength {
    match (length.frames, length.seconds, length.scale) {
        (Some(frames), _, _) => TargetLength::Frames(frames),
        (_, Some(seconds), _) => TargetLength::Seconds(seconds),
        (_, _, Some(scale)) => TargetLength::Scale(scale),
        (None, None, None) => TargetLength::Scale(1.0),
    }
}

fn method(arg: MethodArg) -> Method {
    match arg {
        MethodArg::Resample => Method::Resample,
        MethodArg::Seam => Method::Seam(SeamConfig::default()),
    }
}

pub(crate) fn run(args: &FitArgs, ui: &Ui) -> Result<()> {
    let started = Instant::now();
    let inputs: Vec<&std::path::Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    let out = OutputPlan::check(&args.output.output, &inputs, args.output.force)?;
    let report_out = match &args.report {
        Some(path) => {
            let mut taken = inputs.clone();
            taken.push(&args.output.output);
            Some(OutputPlan::check(path, &taken, args.output.force)?)
        }
        None => None,
    };
    let loaded = load(&args.input, &args.read, ui)?;
    let read_secs = started.elapsed().as_secs_f64();
    let config = RetimeConfig {
        target: target(&args.length),
        method: method(args.method),
        features: Default::default(),
    };
    let retimed = retime(&loaded.motion, &config)
        .with_context(|| format!("{}: cannot retime", loaded.name))?;
    let file =
        loaded.file.with_motion_copying(&retimed.motion, &retimed.copies).with_context(|| {
            format!("{}: cannot write the result in the input's layout", loaded.name)
        })?;
    let write_started = Instant::now();
    out.write(mosum_bvh::write(&file).as_bytes())?;
    let write_secs = write_started.elapsed().as_secs_f64();
    ui.note(&format!(
        "wrote {} ({} -> {} frames, {:.2} s -> {:.2} s, method {})",
        out.path().display(),
        loaded.motion.num_frames(),
        retimed.motion.num_frames(),
        loaded.motion.duration_secs(),
        retimed.motion.duration_secs(),
        config.method.name()
    ));
    if let Some(plan) = report_out {
        let report = json!({
            "mosum_version": env!("CARGO_PKG_VERSION"),
            "input": loaded.name,
            "output": out.path().display().to_string(),
            "config": config,
            "seed": null,
            "input_frames": loaded.motion.num_frames(),
            "output_frames": retimed.motion.num_frames(),
            "frame_time_secs": loaded.motion.frame_time_secs(),
            "timings_secs": {
                "read": read_secs,
                "stages": retimed.timings,
                "write": write_secs,
                "total": started.elapsed().as_secs_f64(),
            },
            "source_times": retimed.time_map.times(),
        });
        plan.write(&serde_json::to_vec_pretty(&report)?)?;
        ui.note(&format!("wrote {}", plan.path().display()));
    }
    Ok(())
}
