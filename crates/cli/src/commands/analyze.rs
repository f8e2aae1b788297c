//! `mosum analyze` (a clip's unique and common parts) and `mosum codebook` (motifs over a corpus).

use std::path::Path;

use anyhow::{Context, Result, bail};
use mosum_analysis::{AnalysisConfig, Codebook, CodebookConfig, SegmentLabel, analyze};

use crate::args::{AnalyzeArgs, CodebookArgs};
use crate::commands::Ui;
use crate::input::{load, load_path};
use crate::output::OutputPlan;

/// Reads a codebook written by `mosum codebook`.
pub(crate) fn read_codebook(path: &Path) -> Result<Codebook> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let codebook: Codebook = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a mosum codebook", path.display()))?;
    codebook.check().with_context(|| format!("{}: damaged codebook", path.display()))?;
    Ok(codebook)
}

pub(crate) fn run(args: &AnalyzeArgs, ui: &Ui) -> Result<()> {
    let inputs: Vec<&Path> = args.input.input.iter().map(|p| p.as_path()).collect();
    let json_out =
        args.output.as_deref().map(|p| OutputPlan::check(p, &inputs, args.force)).transpose()?;
    let plot_out =
        args.plot.as_deref().map(|p| OutputPlan::check(p, &inputs, args.force)).transpose()?;
    if let (Some(a), Some(b)) = (&args.output, &args.plot)
        && a == b
    {
        bail!("{}: the timeline and the plot need different files", a.display());
    }
    let codebook = args.codebook.as_deref().map(read_codebook).transpose()?;
    let loaded = load(&args.input, &args.read, ui)?;
    let mut config = AnalysisConfig::default();
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let timeline = analyze(&loaded.motion, &config, codebook.as_ref())
        .with_context(|| format!("{}: analysis failed", loaded.name))?;
    let fps = loaded.motion.fps();
    println!(
        "{}: {} frames, {} motifs, weighting {:?}, seed {}",
        loaded.name, timeline.num_frames, timeline.num_motifs, timeline.weighting, timeline.seed
    );
    println!(
        "{:>7}  {:>7}  {:>8}  {:>8}  {:7}  {:>6}  motifs",
        "start", "end", "start s", "length s", "kind", "score"
    );
    for segment in &timeline.segments {
        let kind = match segment.kind {
            SegmentLabel::Unique => "unique",
            SegmentLabel::Common => "common",
            SegmentLabel::Neutral => "neutral",
        };
        let motifs: Vec<String> = segment.motifs.iter().take(4).map(|m| m.to_string()).collect();
        println!(
            "{:>7}  {:>7}  {:>8.2}  {:>8.2}  {:7}  {:>6.2}  {}",
            segment.start_frame,
            segment.end_frame,
            segment.start_frame as f64 / fps,
            segment.num_frames() as f64 / fps,
            kind,
            segment.score,
            motifs.join(" ")
        );
    }
    if let Some(plan) = json_out {
        plan.write(&serde_json::to_vec_pretty(&timeline)?)?;
        ui.note(&format!("wrote {}", plan.path().display()));
    }
    if let Some(plan) = plot_out {
        let png = mosum_render::plot_timeline(&timeline, &Default::default())
            .with_context(|| format!("{}: cannot draw the timeline", loaded.name))?;
        plan.write(&png)?;
        ui.note(&format!("wrote {}", plan.path().display()));
    }
    Ok(())
}

pub(crate) fn codebook(args: &CodebookArgs, ui: &Ui) -> Result<()> {
    let plan = OutputPlan::check(&args.output, &[], args.force)?;
    let files = super::batch::bvh_files(&args.folder, None);
    if files.is_empty() {
        bail!("{}: no .bvh files found", args.folder.display());
    }
    let mut clips = Vec::with_capacity(files.len());
    let mut names = Vec::with_capacity(files.len());
    for file in &files {
        match load_path(file, &args.read, ui) {
            Ok(loaded) if mosum_analysis::has_landmarks(&loaded.motion) => {
                clips.push(loaded.motion);
                names.push(file.display().to_string());
            }
            Ok(_) => ui.warn(&format!(
                "{}: skipped, no head, hands and feet found to compare with other clips",
                file.display()
            )),
            Err(error) => ui.warn(&format!("skipped: {error:#}")),
        }
    }
    if clips.is_empty() {
        bail!("{}: no usable clips", args.folder.display());
    }
    let config = CodebookConfig { num_motifs: args.motifs, ..CodebookConfig::default() };
    let codebook = Codebook::learn(&clips, &config).context("cannot learn the codebook")?;
    plan.write(&serde_json::to_vec(&codebook)?)?;
    ui.note(&format!(
        "wrote {} ({} clips, {} motifs)",
        plan.path().display(),
        clips.len(),
        codebook.num_motifs()
    ));
    Ok(())
}
