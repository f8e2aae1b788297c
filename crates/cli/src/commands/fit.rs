//! `mosum fit`: retimes a clip to an exact length with the chosen method and writes it in the
//! input's own layout (skeleton, channel lists, frame time).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use mosum_analysis::Codebook;
use mosum_metrics::{MetricsConfig, evaluate};
use mosum_motion::Motion;
use mosum_synth::cleanup::CleanupConfig;
use mosum_synth::content::ContentConfig;
use mosum_synth::patch::{PatchConfig, PatchInit, SearchMode};
use mosum_synth::pipeline::Progress;
use mosum_synth::plan::UserRange;
use mosum_synth::seam::SeamConfig;
use mosum_synth::{
    Method, RetimeConfig, RetimeError, Retimed, TargetLength, retime, retime_in_place,
};
use serde_json::json;

use crate::args::{ContentArgs, FitArgs, LengthArgs, MethodArg, PatchArgs, SearchArg};
use crate::commands::Ui;
use crate::commands::analyze::read_codebook;
use crate::input::{Loaded, load};
use crate::output::OutputPlan;

/// Largest comparison (source frames x result frames, at the metrics' rate) that a report
/// measures: above it the `eval` record says it was skipped. *Measured here*: 20,000 frames of
/// daz (5,000 at 30 fps) against their 2x expansion, 50 M cells, took 5 s.
const REPORT_EVAL_MAX_CELLS: f64 = 16e6;

/// Retimes one loaded motion and writes it through `plan`, warning through `ui` (above `bar`)
/// of what it settled for ([`settled_for`]); returns the run's report record and the number of
/// frames written. With `measure`, the record's `eval` holds the written file
/// measured against the input as `mosum eval --json` measures it.
pub(crate) fn fit_one(
    loaded: &mut Loaded,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    plan: &OutputPlan,
    bar: &ProgressBar,
    measure: bool,
    ui: &Ui,
) -> Result<(serde_json::Value, usize)> {
    let run_started = Instant::now();
    let retimed = retime_in_place_with_bar(loaded, config, codebook, bar)?;
    for warning in settled_for(&retimed, loaded.motion.fps()) {
        bar.suspend(|| ui.warn(&format!("{}: {warning}", loaded.name)));
    }
    let layout_started = Instant::now();
    let bytes = to_input_layout(loaded, &retimed.motion, &retimed.copies)?;
    let layout_secs = layout_started.elapsed().as_secs_f64();
    let write_started = Instant::now();
    plan.write(bytes.as_bytes())?;
    let write_secs = write_started.elapsed().as_secs_f64();
    let eval_started = Instant::now();
    let eval = measure.then(|| evaluation(loaded, bytes.as_bytes()));
    let eval_secs = measure.then(|| eval_started.elapsed().as_secs_f64());
    let record = json!({
        "output": plan.path().display().to_string(),
        "config": config,
        "seed": config.seed,
        "input_frames": loaded.motion.num_frames(),
        "output_frames": retimed.motion.num_frames(),
        "frame_time_secs": loaded.motion.frame_time_secs(),
        "synthesis_fps": retimed.synthesis_fps,
        "patch": retimed.patch_stats,
        "fallback": retimed.fallback,
        "speed_check": retimed.speed_check,
        "cleanup": retimed.cleanup,
        "content": retimed.content,
        "reference_pose": retimed.reference_pose,
        "timings_secs": {
            "stages": retimed.timings,
            "to_layout": layout_secs,
            "write": write_secs,
            "eval": eval_secs,
            "run": run_started.elapsed().as_secs_f64(),
        },
        "eval": eval,
        "source_times": retimed.time_map.times(),
    });
    Ok((record, retimed.motion.num_frames()))
}

/// The written result (`bytes`, read back as `mosum eval` reads it) measured against the input,
/// as JSON; `{"skipped": reason}` when it cannot be measured or the comparison is larger than
/// [`REPORT_EVAL_MAX_CELLS`].
fn evaluation(loaded: &Loaded, bytes: &[u8]) -> serde_json::Value {
    let skipped = |reason: String| json!({ "skipped": reason });
    let result = match mosum_bvh::parse(bytes, &Default::default())
        .map_err(|e| e.to_string())
        .and_then(|parsed| parsed.file.to_motion().map_err(|e| e.to_string()))
    {
        Ok(result) => result,
        Err(error) => return skipped(format!("cannot read the result back: {error}")),
    };
    let config = MetricsConfig::default();
    let rate = config.rate_for(loaded.motion.fps());
    let cells = loaded.motion.duration_secs() * rate * result.duration_secs() * rate;
    if cells > REPORT_EVAL_MAX_CELLS {
        return skipped(format!(
            "{cells:.0} comparison cells (source x result frames at {rate:.0} fps) exceed \
             {REPORT_EVAL_MAX_CELLS:.0}; run `mosum eval` on the files"
        ));
    }
    match evaluate(&loaded.motion, &result, &config) {
        Ok(evaluation) => serde_json::to_value(evaluation)
            .unwrap_or_else(|error| skipped(format!("cannot serialize the evaluation: {error}"))),
        Err(error) => skipped(error.to_string()),
    }
}

/// Retimes one loaded motion, driving `bar`.
pub(crate) fn retime_with_bar(
    loaded: &Loaded,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    bar: &ProgressBar,
) -> Result<Retimed> {
    let run =
        |progress: &mut dyn FnMut(Progress)| retime(&loaded.motion, config, codebook, progress);
    with_bar(&loaded.name, bar, run)
}

/// [`retime_with_bar`] with the motion lent mutably ([`retime_in_place`]: no copy of the clip
/// to set a leading reference pose aside); `loaded` is as it was afterwards.
fn retime_in_place_with_bar(
    loaded: &mut Loaded,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    bar: &ProgressBar,
) -> Result<Retimed> {
    let motion = &mut loaded.motion;
    let run =
        |progress: &mut dyn FnMut(Progress)| retime_in_place(motion, config, codebook, progress);
    with_bar(&loaded.name, bar, run)
}

/// Runs `run` with progress on `bar`, naming `name` in its error.
fn with_bar(
    name: &str,
    bar: &ProgressBar,
    run: impl FnOnce(&mut dyn FnMut(Progress)) -> Result<Retimed, RetimeError>,
) -> Result<Retimed> {
    let retimed = run(&mut |p| {
        bar.set_message(p.stage);
        bar.set_position((p.fraction * 1000.0) as u64);
    })
    .with_context(|| format!("{name}: cannot retime"))?;
    Ok(retimed)
}

/// What a run had to settle for, as sentences for the user: the method it fell back to, and
/// the unique segments a content result does not play whole (seconds of a clip at
/// `input_fps`).
pub(crate) fn settled_for(retimed: &Retimed, input_fps: f64) -> Vec<String> {
    let fallback = retimed.fallback.as_ref().map(|reason| format!("used {reason}"));
    let result_secs = retimed.motion.duration_secs();
    let cut = retimed.content.as_ref().and_then(|c| c.shortfall(input_fps, result_secs));
    fallback.into_iter().chain(cut).collect()
}

/// A result as BVH text in the input's own layout (skeleton, channel lists, frame time);
/// `copies` names the output frames that copy a source frame unchanged (written bit-exactly).
pub(crate) fn to_input_layout(
    loaded: &Loaded,
    motion: &Motion,
    copies: &[Option<usize>],
) -> Result<String> {
    let file = loaded.file.with_motion_copying(motion, copies).with_context(|| {
        format!("{}: cannot write the result in the input's layout", loaded.name)
    })?;
    Ok(mosum_bvh::write(&file))
}

/// The retiming config of one run: the user's length, a method and a seed, default features
/// and clean-up.
pub(crate) fn retime_config(length: &LengthArgs, method: Method, seed: u64) -> RetimeConfig {
    RetimeConfig {
        target: target(length),
        method,
        features: Default::default(),
        cleanup: Default::default(),
        seed,
        external_polish: Default::default(),
    }
}

/// The clean-up that `fit`'s flags ask for.
pub(crate) fn cleanup_config(args: &FitArgs) -> CleanupConfig {
    CleanupConfig { turn_back: !args.walk_on, ..CleanupConfig::default() }
}

/// The one length the user gave (clap guarantees exactly one).
pub(crate) fn target(length: &LengthArgs) -> TargetLength {
    match (length.frames, length.seconds, length.scale) {
        (Some(frames), _, _) => TargetLength::Frames(frames),
        (_, Some(seconds), _) => TargetLength::Seconds(seconds),
        (_, _, Some(scale)) => TargetLength::Scale(scale),
        (None, None, None) => TargetLength::Scale(1.0),
    }
}

/// Parses `--keep`/`--drop` values.
fn ranges(values: &[String], flag: &str) -> Result<Vec<UserRange>> {
    values
        .iter()
        .map(|v| {
            v.parse::<UserRange>().with_context(|| format!("{flag} {v}: expected A-B or As-Bs"))
        })
        .collect()
}

/// Maps the content flags onto the library's config, checked.
fn content_config(args: &ContentArgs) -> Result<ContentConfig> {
    let mut config = ContentConfig {
        keep: ranges(&args.keep, "--keep")?,
        drop: ranges(&args.drop, "--drop")?,
        protect_distinctive: !args.unique_only,
        ..ContentConfig::default()
    };
    config.polish.enabled = !args.no_polish;
    Ok(config)
}

/// Maps the patch flags onto the library's config, checked.
fn patch_config(args: &PatchArgs) -> Result<PatchConfig> {
    let search = match args.search {
        SearchArg::Auto => match SearchMode::default() {
            SearchMode::Auto { max_exact_pairs, .. } => {
                SearchMode::Auto { max_exact_pairs, band_radius_frames: args.band_radius }
            }
            other => other,
        },
        SearchArg::Exact => SearchMode::Exact,
        SearchArg::Band => SearchMode::Band { radius_frames: args.band_radius },
    };
    let init = match args.variations {
        Some(_) => PatchInit::Noisy { noise_scale: args.noise },
        None if args.plain_init => PatchInit::OrderKeeping,
        None if args.chunk == 0 => PatchInit::Planned,
        None => PatchInit::SpeedKeeping { chunk_frames: args.chunk },
    };
    let config = PatchConfig {
        patch_size: args.patch_size,
        alpha: args.alpha,
        iterations_per_level: args.iterations,
        pyramid_ratio: args.pyramid_ratio,
        init,
        search,
        coherence: args.coherence,
        speed_check: args.speed_check,
        // Variations are free to start and end elsewhere; pinned ends pull them back together.
        keep_ends: args.variations.is_none(),
        ..PatchConfig::default()
    };
    config.validate().context("invalid patch settings")?;
    Ok(config)
}

pub(crate) fn method(args: &FitArgs) -> Result<Method> {
    if args.method != MethodArg::Patch && args.patch.variations.is_some() {
        bail!("--variations needs --method patch");
    }
    let content = &args.content;
    let content_flags = !content.keep.is_empty()
        || !content.drop.is_empty()
        || content.codebook.is_some()
        || content.no_polish
        || content.unique_only;
    if args.method != MethodArg::Content && content_flags {
        bail!("--keep, --drop, --codebook, --no-polish and --unique-only need --method content");
    }
    method_config(args.method, &args.patch, content)
}

/// Maps one method and its flags onto the library's config (shared by `fit` and `compare`).
pub(crate) fn method_config(
    method: MethodArg,
    patch: &PatchArgs,
    content: &ContentArgs,
) -> Result<Method> {
    Ok(match method {
        MethodArg::Content => Method::Content(Box::new(content_config(content)?)),
        MethodArg::Resample => Method::Resample,
        MethodArg::Seam => Method::Seam(SeamConfig::default()),
        MethodArg::Patch => Method::Patch(patch_config(patch)?),
    })
}

/// The output files and their seeds: OUT itself, or OUT-1 ... OUT-K for K variations.
fn outputs(out: &Path, variations: Option<usize>, seed: u64) -> Result<Vec<(PathBuf, u64)>> {
    match variations {
        None | Some(1) => Ok(vec![(out.to_path_buf(), seed)]),
        Some(0) => bail!("--variations must be at least 1"),
        Some(count) => {
            let stem =
                out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let extension = out.extension().map(|e| e.to_string_lossy().into_owned());
            Ok((1..=count)
                .map(|i| {
                    let name = match &extension {
                        Some(ext) => format!("{stem}-{i}.{ext}"),
                        None => format!("{stem}-{i}"),
                    };
                    (out.with_file_name(name), seed.wrapping_add(i as u64 - 1))
                })
                .collect())
        }
    }
}

/// A progress bar on a terminal; hidden when stderr is piped or the user asked for quiet.
pub(crate) fn progress_bar(ui: &Ui, label: &str) -> ProgressBar {
    if ui.quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    let style = ProgressStyle::with_template("{prefix} [{bar:30}] {percent:>3}% {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    bar
}

pub(crate) fn run(args: &FitArgs, ui: &Ui) -> Result<()> {
    #[cfg(feature = "neural")]
    if let Some(model) = &args.model {
        return super::fit_model::run(args, model, ui);
    }
    if let Some(folder) = args.input.input.as_deref().filter(|p| p.is_dir()) {
        return super::batch::run(args, folder, ui);
    }
    let started = Instant::now();
    let method = method(args)?;
    let inputs: Vec<&Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    let targets = outputs(&args.output.output, args.patch.variations, args.seed)?;
    let mut plans = Vec::with_capacity(targets.len());
    for (path, seed) in &targets {
        plans.push((OutputPlan::check(path, &inputs, args.output.force)?, *seed));
    }
    let report_out = match &args.report {
        Some(path) => {
            let mut taken = inputs.clone();
            taken.extend(targets.iter().map(|(p, _)| p.as_path()));
            Some(OutputPlan::check(path, &taken, args.output.force)?)
        }
        None => None,
    };
    let codebook = args.content.codebook.as_deref().map(read_codebook).transpose()?;
    let mut loaded = load(&args.input, &args.read, ui)?;
    let read_secs = started.elapsed().as_secs_f64();
    let mut runs = Vec::with_capacity(plans.len());
    for (plan, seed) in &plans {
        let mut config = retime_config(&args.length, method.clone(), *seed);
        config.cleanup = cleanup_config(args);
        let bar = progress_bar(ui, method.name());
        let measure = report_out.is_some();
        let (record, frames) =
            fit_one(&mut loaded, &config, codebook.as_ref(), plan, &bar, measure, ui)?;
        bar.finish_and_clear();
        ui.note(&format!(
            "wrote {} ({} -> {} frames, {:.2} s -> {:.2} s, method {}, seed {})",
            plan.path().display(),
            loaded.motion.num_frames(),
            frames,
            loaded.motion.duration_secs(),
            frames as f64 * loaded.motion.frame_time_secs(),
            method.name(),
            seed
        ));
        runs.push(record);
    }
    if let Some(plan) = report_out {
        let report = json!({
            "mosum_version": env!("CARGO_PKG_VERSION"),
            "command": std::env::args().collect::<Vec<_>>(),
            "input": loaded.name,
            "read_secs": read_secs,
            "total_secs": started.elapsed().as_secs_f64(),
            "peak_rss_mib": peak_rss_mib(),
            "runs": runs,
        });
        plan.write(&serde_json::to_vec_pretty(&report)?)?;
        ui.note(&format!("wrote {}", plan.path().display()));
    }
    Ok(())
}

/// Peak resident memory of this process so far, in MiB (Linux `VmHWM`); `None` elsewhere.
pub(crate) fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
