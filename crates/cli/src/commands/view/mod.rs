//! `mosum view SOURCE RESULT...`: a local web viewer. Computes every clip's joint world
//! positions and the source's analysis timeline once, then serves the page (embedded in the
//! binary, plain JavaScript on a 2-D canvas) and that data on 127.0.0.1 until Ctrl-C.

mod data;
mod report;
mod server;

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use mosum_analysis::{AnalysisConfig, analyze};
use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::demo::DemoConfig;

use crate::args::ViewArgs;
use crate::commands::Ui;
use crate::input::{Loaded, load_demo, load_path};
use data::{TimelineData, ViewData, clip_data};

/// The label of a clip: its file name, or `demo`.
fn label(loaded: &Loaded) -> String {
    Path::new(&loaded.name)
        .file_name()
        .map_or(loaded.name.clone(), |n| n.to_string_lossy().into_owned())
}

/// The source and result files the user named (with `--demo`, every path is a result).
fn paths(args: &ViewArgs) -> (Option<&Path>, Vec<&Path>) {
    let mut results: Vec<&Path> = Vec::new();
    let source = if args.demo {
        results.extend(args.source.as_deref());
        None
    } else {
        args.source.as_deref()
    };
    results.extend(args.results.iter().map(PathBuf::as_path));
    (source, results)
}

/// Builds what `/motions.json` sends.
fn build(args: &ViewArgs, ui: &Ui) -> Result<ViewData> {
    let (source_path, result_paths) = paths(args);
    let source = match source_path {
        Some(path) => load_path(path, &args.read, ui)?,
        None => load_demo(&DemoConfig::default())?,
    };
    let results: Vec<Loaded> =
        result_paths.iter().map(|p| load_path(p, &args.read, ui)).collect::<Result<_>>()?;
    let fit_report = match &args.report {
        Some(path) => {
            let bytes =
                std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
            Some(report::parse(&bytes, path)?)
        }
        None => None,
    };
    let body = BodyFrame::detect(&source.motion, &BodyConfig::default())
        .with_context(|| format!("{}: cannot find the up axis and body height", source.name))?;
    let mut clips = vec![clip_data(&label(&source), "source", &source.motion, Some(&body))?];
    let source_frames = source.motion.num_frames();
    for (path, result) in result_paths.iter().zip(&results) {
        let same_rig = result.motion.skeleton().same_topology(source.motion.skeleton());
        let mut clip =
            clip_data(&label(result), "result", &result.motion, same_rig.then_some(&body))?;
        if let (Some(fit), Some(report_path)) = (&fit_report, &args.report) {
            match report::match_run(fit, report_path, path, result_paths.len()) {
                None => ui.warn(&format!(
                    "{}: no run in {} wrote this file; its source frames are not shown",
                    result.name,
                    report_path.display()
                )),
                Some(run) if run.source_times.len() != result.motion.num_frames() => {
                    ui.warn(&format!(
                        "{}: has {} frames but its run in {} has {}; its source frames are not \
                         shown",
                        result.name,
                        result.motion.num_frames(),
                        report_path.display(),
                        run.source_times.len()
                    ))
                }
                Some(run) if run.source_times.iter().any(|&t| t > source_frames as f64) => {
                    ui.warn(&format!(
                        "{}: its run in {} plays source frames past the source's {}; was it made \
                         from {}?",
                        result.name,
                        report_path.display(),
                        source_frames,
                        source.name
                    ))
                }
                Some(run) => {
                    clip.source_times = Some(
                        run.source_times.iter().map(|t| (t * 100.0).round() / 100.0).collect(),
                    );
                    clip.mapping_note = Some(format!("from {}", run.output.display()));
                }
            }
        }
        clips.push(clip);
    }
    if let (Some(fit), Some(report_path)) = (&fit_report, &args.report)
        && let Some(input) = &fit.input
        && Path::new(input).file_name() != Path::new(&source.name).file_name()
    {
        ui.warn(&format!(
            "{}: was made from {input}, not {}; the source frames it shows may not match",
            report_path.display(),
            source.name
        ));
    }
    let (timeline, timeline_note) = match analyze(&source.motion, &AnalysisConfig::default(), None)
    {
        Ok(timeline) => (Some(TimelineData::of(&timeline)), None),
        Err(error) => {
            let note = format!("{}: no analysis timeline: {error}", source.name);
            ui.warn(&note);
            (None, Some(note))
        }
    };
    Ok(ViewData { mosum_version: env!("CARGO_PKG_VERSION"), clips, timeline, timeline_note })
}

/// Asks the desktop to open `url`; failure is a warning only.
fn open_browser(url: &str, ui: &Ui) {
    let (program, args): (&str, Vec<&str>) = if cfg!(target_os = "macos") {
        ("open", vec![url])
    } else if cfg!(windows) {
        ("cmd", vec!["/C", "start", "", url])
    } else {
        ("xdg-open", vec![url])
    };
    let spawned = std::process::Command::new(program)
        .args(&args)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    match spawned {
        Err(error) => ui.warn(&format!("cannot open a browser ({program}: {error}); open {url}")),
        Ok(mut child) => {
            let quiet = ui.quiet;
            let url = url.to_string();
            std::thread::spawn(move || {
                let failed = !matches!(child.wait(), Ok(status) if status.success());
                if failed {
                    Ui { quiet }.warn(&format!("{program} could not open a browser; open {url}"));
                }
            });
        }
    }
}

pub(crate) fn run(args: &ViewArgs, ui: &Ui) -> Result<()> {
    let data = build(args, ui)?;
    let body = serde_json::to_vec(&data)?;
    let listening = server::listen(args.port)?;
    let url = format!("http://127.0.0.1:{}/", listening.port);
    // The address goes to stdout (for scripts and tests), even when quiet.
    let clips = match data.clips.len() {
        1 => "1 clip".to_string(),
        n => format!("{n} clips"),
    };
    println!("mosum view: serving {clips} at {url}");
    std::io::stdout().flush().context("cannot write to stdout")?;
    ui.note("press Ctrl-C to stop");
    if args.open {
        open_browser(&url, ui);
    }
    listening.serve(&body);
    Ok(())
}
