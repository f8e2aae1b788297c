//! `mosum fit DIR ... -o OUTDIR`: every BVH file under a folder, in parallel, keeping relative
//! paths, going on past bad files, skipping outputs that exist (so a stopped run resumes), and
//! a summary table at the end.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde_json::json;

use crate::args::FitArgs;
use crate::commands::Ui;
use crate::commands::analyze::read_codebook;
use crate::commands::fit::{cleanup_config, fit_one, method, peak_rss_mib, target};
use crate::input::load_path;
use crate::output::OutputPlan;
use mosum_analysis::Codebook;
use mosum_synth::RetimeConfig;

/// What happened to one input file.
#[derive(Debug)]
enum Status {
    Done,
    Skipped,
    Failed(String),
}

/// One row of the summary.
#[derive(Debug)]
struct Row {
    relative: PathBuf,
    frames_in: Option<usize>,
    frames_out: Option<usize>,
    secs: f64,
    status: Status,
}

/// Every `.bvh` file under `folder` (iteratively, no recursion), sorted, leaving out anything
/// under `exclude` (the output folder, when it lies inside the input folder).
pub(crate) fn bvh_files(folder: &Path, exclude: Option<&Path>) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![folder.to_path_buf()];
    while let Some(dir) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            if exclude.is_some_and(|e| path.canonicalize().is_ok_and(|p| p.starts_with(e))) {
                continue;
            }
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")) {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn process(
    args: &FitArgs,
    codebook: Option<&Codebook>,
    input: &Path,
    output: &Path,
    ui: &Ui,
) -> (Option<usize>, Option<usize>, Status) {
    if output.exists() && !args.output.force {
        return (None, None, Status::Skipped);
    }
    let work = || -> Result<(usize, usize)> {
        if let Some(parent) = output.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let plan = OutputPlan::check(output, &[input], args.output.force)?;
        let mut loaded = load_path(input, &args.read, ui)?;
        let config = RetimeConfig {
            target: target(&args.length),
            method: method(args)?,
            features: Default::default(),
            cleanup: cleanup_config(args),
            seed: args.seed,
            external_polish: Default::default(),
        };
        let (_, frames) =
            fit_one(&mut loaded, &config, codebook, &plan, &ProgressBar::hidden(), false, ui)?;
        Ok((loaded.motion.num_frames(), frames))
    };
    // A bug must not stop the other files: a panic is reported as this file's failure.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)) {
        Ok(Ok((frames_in, frames_out))) => (Some(frames_in), Some(frames_out), Status::Done),
        Ok(Err(error)) => (None, None, Status::Failed(format!("{error:#}"))),
        Err(_) => (None, None, Status::Failed("internal error (please report it)".into())),
    }
}

pub(crate) fn run(args: &FitArgs, folder: &Path, ui: &Ui) -> Result<()> {
    let started = Instant::now();
    if args.patch.variations.is_some() {
        bail!("--variations works on one file at a time, not on a folder");
    }
    method(args)?;
    let out_dir = &args.output.output;
    if out_dir.exists() && !out_dir.is_dir() {
        bail!("{}: the input is a folder, so the output must be a folder too", out_dir.display());
    }
    std::fs::create_dir_all(out_dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", out_dir.display()))?;
    let out_full = out_dir.canonicalize()?;
    if folder.canonicalize()? == out_full {
        bail!("{}: the output folder must differ from the input folder", out_dir.display());
    }
    let files = bvh_files(folder, Some(&out_full));
    if files.is_empty() {
        bail!("{}: no .bvh files found", folder.display());
    }
    // Read once for every file, and fail early on a bad codebook rather than once per file.
    let codebook = args.content.codebook.as_deref().map(read_codebook).transpose()?;
    let bar = crate::commands::fit::progress_bar(ui, "files");
    bar.set_length(files.len() as u64);
    let rows: Vec<Row> = files
        .par_iter()
        .map(|input| {
            let file_started = Instant::now();
            let relative = input.strip_prefix(folder).unwrap_or(input).to_path_buf();
            let output = out_dir.join(&relative);
            let (frames_in, frames_out, status) =
                process(args, codebook.as_ref(), input, &output, ui);
            bar.inc(1);
            Row {
                relative,
                frames_in,
                frames_out,
                secs: file_started.elapsed().as_secs_f64(),
                status,
            }
        })
        .collect();
    bar.finish_and_clear();
    let width =
        rows.iter().map(|r| r.relative.display().to_string().len()).max().unwrap_or(4).max(4);
    println!(
        "{:width$}  {:>9}  {:>10}  {:>7}  status",
        "file", "frames in", "frames out", "time s"
    );
    let (mut done, mut skipped, mut failed) = (0, 0, 0);
    for row in &rows {
        let frames = |f: Option<usize>| f.map_or("-".to_string(), |f| f.to_string());
        let status = match &row.status {
            Status::Done => {
                done += 1;
                "ok".to_string()
            }
            Status::Skipped => {
                skipped += 1;
                "skipped: output exists (--force replaces it)".to_string()
            }
            Status::Failed(message) => {
                failed += 1;
                format!("FAILED: {message}")
            }
        };
        println!(
            "{:width$}  {:>9}  {:>10}  {:>7.2}  {status}",
            row.relative.display(),
            frames(row.frames_in),
            frames(row.frames_out),
            row.secs
        );
    }
    println!(
        "{} files: {done} done, {skipped} skipped, {failed} failed in {:.1} s",
        rows.len(),
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.report {
        let plan = OutputPlan::check(path, &[], args.output.force)?;
        let report = json!({
            "mosum_version": env!("CARGO_PKG_VERSION"),
            "input_folder": folder.display().to_string(),
            "output_folder": out_dir.display().to_string(),
            "peak_rss_mib": peak_rss_mib(),
            "total_secs": started.elapsed().as_secs_f64(),
            "files": rows.iter().map(|r| json!({
                "file": r.relative.display().to_string(),
                "frames_in": r.frames_in,
                "frames_out": r.frames_out,
                "secs": r.secs,
                "status": match &r.status {
                    Status::Done => "ok".to_string(),
                    Status::Skipped => "skipped".to_string(),
                    Status::Failed(m) => format!("failed: {m}"),
                },
            })).collect::<Vec<_>>(),
        });
        plan.write(&serde_json::to_vec_pretty(&report)?)?;
    }
    if failed > 0 {
        bail!("{failed} of {} files failed", rows.len());
    }
    Ok(())
}
