//! `mosum compare`: runs every method on one clip to the same length, measures each result
//! against the clip with mosum-metrics and prints one table (or JSON) of metrics and wall times.
//!
//! The methods are a list of named [`Runner`]s, so other ways of retiming (trained models) are
//! one more entry in the list.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::ProgressBar;
use mosum_analysis::Codebook;
use mosum_metrics::{Evaluation, MetricsConfig, evaluate};
use mosum_motion::Motion;
use serde_json::json;

use crate::args::{CompareArgs, MethodArg};
use crate::commands::Ui;
use crate::commands::analyze::read_codebook;
use crate::commands::fit::{
    method_config, progress_bar, retime_config, retime_with_bar, settled_for, target,
    to_input_layout,
};
use crate::input::{Loaded, load};
use crate::output::OutputPlan;

/// What a runner hands back: the result at the input's frame time.
#[derive(Debug)]
pub(crate) struct Produced {
    /// The result.
    pub(crate) motion: Motion,
    /// For each output frame, the source frame it copies unchanged, if it does (written
    /// bit-exactly in the input's layout); all `None` when unknown.
    pub(crate) copies: Vec<Option<usize>>,
    /// Something the user should know about the run, such as a fallback to another method.
    pub(crate) note: Option<String>,
}

/// The signature of a runner: retime this clip, driving this progress bar.
type RunFn<'a> = dyn Fn(&Loaded, &ProgressBar) -> Result<Produced> + 'a;

/// One named way of retiming a clip to the requested length.
pub(crate) struct Runner<'a> {
    /// Its name in the table and in output file names (`[a-z0-9-]`).
    pub(crate) name: String,
    run: Box<RunFn<'a>>,
}

impl std::fmt::Debug for Runner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runner").field("name", &self.name).finish_non_exhaustive()
    }
}

impl<'a> Runner<'a> {
    /// A runner called `name` that runs `run`.
    pub(crate) fn new(
        name: impl Into<String>,
        run: impl Fn(&Loaded, &ProgressBar) -> Result<Produced> + 'a,
    ) -> Runner<'a> {
        Runner { name: name.into(), run: Box::new(run) }
    }
}

/// The built-in methods, in the order of the table: the two baselines, then patch synthesis and
/// the content-aware default. Each uses exactly the config that `mosum fit --method NAME` would.
fn builtin_runners<'a>(
    args: &'a CompareArgs,
    codebook: Option<&'a Codebook>,
) -> Result<Vec<Runner<'a>>> {
    let mut runners = Vec::new();
    for kind in [MethodArg::Resample, MethodArg::Seam, MethodArg::Patch, MethodArg::Content] {
        let method = method_config(kind, &args.patch, &args.content)?;
        let config = retime_config(&args.length, method, args.seed);
        let name = config.method.name();
        runners.push(Runner::new(name, move |loaded: &Loaded, bar: &ProgressBar| {
            let retimed = retime_with_bar(loaded, &config, codebook, bar)?;
            let settled = settled_for(&retimed, loaded.motion.fps());
            let note = (!settled.is_empty()).then(|| settled.join("; "));
            Ok(Produced { motion: retimed.motion, copies: retimed.copies, note })
        }));
    }
    Ok(runners)
}

/// One runner per `--model`: the trained model read once, its skeleton checked against the
/// clip's, then sampled from the resized input with `--seed` through the patch pipeline.
#[cfg(feature = "neural")]
fn model_runners(args: &CompareArgs) -> Result<Vec<Runner<'_>>> {
    use mosum_neural::{SampleInit, SampleOptions};

    use crate::commands::fit_model::retime_with_model;
    use crate::commands::train::read_model;

    let mut runners = Vec::new();
    for path in &args.models {
        let model = read_model(path)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().to_lowercase()).unwrap_or_default();
        let stem: String =
            stem.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect();
        let name = format!("{}-{}", model.kind().name(), stem);
        let config = retime_config(&args.length, mosum_synth::Method::Resample, args.seed);
        let options = SampleOptions { seed: args.seed, init: SampleInit::Source };
        runners.push(Runner::new(name, move |loaded: &Loaded, _bar: &ProgressBar| {
            model.check_skeleton(loaded.motion.skeleton()).with_context(|| {
                format!("{}: cannot be retimed with the model {}", loaded.name, path.display())
            })?;
            let retimed = retime_with_model(&loaded.motion, &model, &config, &options)?;
            Ok(Produced { motion: retimed.motion, copies: retimed.copies, note: None })
        }));
    }
    Ok(runners)
}

/// How one runner fared.
#[derive(Debug)]
struct Outcome {
    name: String,
    frames: usize,
    wall_secs: f64,
    eval_secs: f64,
    note: Option<String>,
    output: Option<PathBuf>,
    result: Result<Evaluation, String>,
}

pub(crate) fn run(args: &CompareArgs, ui: &Ui) -> Result<()> {
    if args.patch.variations.is_some() {
        bail!("compare runs each method once; --variations needs `mosum fit --method patch`");
    }
    let codebook = args.content.codebook.as_deref().map(read_codebook).transpose()?;
    // More ways of retiming are more entries: `Runner::new(name, f)` with `f` retiming a loaded
    // clip to the same length.
    #[allow(unused_mut)]
    let mut runners = builtin_runners(args, codebook.as_ref())?;
    #[cfg(feature = "neural")]
    runners.extend(model_runners(args)?);
    let inputs: Vec<&Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    let plans = match &args.output {
        Some(dir) => Some(output_plans(dir, &inputs, &runners, args.force)?),
        None => None,
    };
    let loaded = load(&args.input, &args.read, ui)?;
    let source = &loaded.motion;
    let target_frames = target(&args.length)
        .resolve(source.num_frames(), source.frame_time_secs())
        .with_context(|| format!("{}: invalid length", loaded.name))?;
    let metrics = MetricsConfig::default();
    let mut outcomes = Vec::with_capacity(runners.len());
    for (index, runner) in runners.iter().enumerate() {
        let bar = progress_bar(ui, &runner.name);
        let started = Instant::now();
        let produced = (runner.run)(&loaded, &bar);
        let wall_secs = started.elapsed().as_secs_f64();
        bar.finish_and_clear();
        let produced = match produced {
            Ok(produced) => produced,
            Err(error) => {
                ui.warn(&format!("{}: {error:#}", runner.name));
                outcomes.push(Outcome {
                    name: runner.name.clone(),
                    frames: 0,
                    wall_secs,
                    eval_secs: 0.0,
                    note: None,
                    output: None,
                    result: Err(format!("{error:#}")),
                });
                continue;
            }
        };
        if let Some(note) = &produced.note {
            ui.note(&format!("{}: {note}", runner.name));
        }
        let output = match plans.as_ref().map(|p| &p[index]) {
            Some(plan) => {
                let text = to_input_layout(&loaded, &produced.motion, &produced.copies)?;
                plan.write(text.as_bytes())?;
                ui.note(&format!("wrote {}", plan.path().display()));
                Some(plan.path().to_path_buf())
            }
            None => None,
        };
        let eval_started = Instant::now();
        let result = evaluate(source, &produced.motion, &metrics)
            .with_context(|| format!("{}: cannot measure the result", runner.name))
            .map_err(|error| format!("{error:#}"));
        if let Err(error) = &result {
            ui.warn(error);
        }
        outcomes.push(Outcome {
            name: runner.name.clone(),
            frames: produced.motion.num_frames(),
            wall_secs,
            eval_secs: eval_started.elapsed().as_secs_f64(),
            note: produced.note,
            output,
            result,
        });
    }
    if args.json {
        let report = json!({
            "mosum_version": env!("CARGO_PKG_VERSION"),
            "input": loaded.name,
            "input_frames": source.num_frames(),
            "frame_time_secs": source.frame_time_secs(),
            "target_frames": target_frames,
            "seed": args.seed,
            "methods": outcomes.iter().map(|o| json!({
                "method": o.name,
                "frames": o.frames,
                "wall_secs": o.wall_secs,
                "eval_secs": o.eval_secs,
                "note": o.note,
                "output": o.output.as_ref().map(|p| p.display().to_string()),
                "evaluation": o.result.as_ref().ok(),
                "error": o.result.as_ref().err(),
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{}: {} -> {} frames ({:.2} s -> {:.2} s), seed {}\n",
            loaded.name,
            source.num_frames(),
            target_frames,
            source.duration_secs(),
            target_frames as f64 * source.frame_time_secs(),
            args.seed
        );
        println!("{}", table(&outcomes));
    }
    let failed: Vec<&str> =
        outcomes.iter().filter(|o| o.result.is_err()).map(|o| o.name.as_str()).collect();
    if !failed.is_empty() {
        bail!("{} of {} methods failed: {}", failed.len(), outcomes.len(), failed.join(", "));
    }
    Ok(())
}

/// Checks, before any work, that every result file may be written into `dir` (created when
/// missing): `NAME-METHOD.bvh`, NAME the input's file stem or `demo`.
fn output_plans(
    dir: &Path,
    inputs: &[&Path],
    runners: &[Runner<'_>],
    force: bool,
) -> Result<Vec<OutputPlan>> {
    if dir.exists() && !dir.is_dir() {
        bail!("{}: is not a folder; -o takes the folder for the results", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    let stem = inputs
        .first()
        .and_then(|p| p.file_stem())
        .map_or("demo".to_string(), |s| s.to_string_lossy().into_owned());
    runners
        .iter()
        .map(|r| OutputPlan::check(&dir.join(format!("{stem}-{}.bvh", r.name)), inputs, force))
        .collect()
}

/// The Markdown table: one row per method, one column per headline metric.
fn table(outcomes: &[Outcome]) -> String {
    let header = [
        "method",
        "frames",
        "wall s",
        "coverage",
        "unique cov",
        "intact",
        "appears",
        "local div",
        "global div",
        "sliding",
        "jerk",
        "jump",
        "speed",
        "matched",
        "drift",
        "order",
    ];
    let opt = |v: Option<f64>, digits: usize| v.map_or("n/a".into(), |v| format!("{v:.digits$}"));
    let mut rows: Vec<Vec<String>> = Vec::with_capacity(outcomes.len());
    let mut notes = Vec::new();
    for o in outcomes {
        let mut row = vec![o.name.clone(), o.frames.to_string(), format!("{:.4}", o.wall_secs)];
        match &o.result {
            Ok(e) => {
                let p = &e.physical;
                row.extend([
                    format!("{:.3}", e.coverage),
                    opt(e.unique_coverage, 3),
                    opt(e.distinctive.intact, 2),
                    opt(e.distinctive.mean_appearances, 2),
                    format!("{:.4}", e.local_diversity),
                    format!("{:.4}", e.global_diversity.cost),
                    opt(p.foot_sliding.ratio, 2),
                    opt(p.jerk.ratio, 2),
                    opt(p.largest_jump.ratio, 2),
                    opt(p.joint_speed.ratio, 2),
                    opt(p.matched_speed.ratio, 2),
                    opt(p.drift.ratio, 2),
                    opt(e.order, 2),
                ]);
            }
            Err(error) => {
                row.extend((3..header.len()).map(|_| "-".to_string()));
                notes.push(format!("{}: failed: {error}", o.name));
            }
        }
        if let Some(note) = &o.note {
            notes.push(format!("{}: {note}", o.name));
        }
        rows.push(row);
    }
    let widths: Vec<usize> = (0..header.len())
        .map(|c| rows.iter().map(|r| r[c].len()).chain([header[c].len()]).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    let line = |out: &mut String, cells: &[&str]| {
        out.push('|');
        for (c, cell) in cells.iter().enumerate() {
            let _ = write!(out, " {cell:<w$} |", w = widths[c]);
        }
        out.push('\n');
    };
    line(&mut out, &header);
    let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
    line(&mut out, &rule.iter().map(String::as_str).collect::<Vec<_>>());
    for row in &rows {
        line(&mut out, &row.iter().map(String::as_str).collect::<Vec<_>>());
    }
    out.push_str(
        "\ncoverage, unique cov: share of source 1 s windows (all, most distinctive) found in the \
         result; intact, appears: distinctive windows copied nearly exactly, and how often; \
         local/global div: body heights (0 = copied); sliding, jerk, jump, speed, matched, \
         drift: ratios to the source (speed 1 = not sped up); order: rank correlation of output \
         and source time; wall s: the method alone.",
    );
    for note in notes {
        out.push('\n');
        out.push_str(&note);
    }
    out
}
