//! Reading the motion a command works on: a BVH file (with errors that name the file and line)
//! or the built-in demo.

use std::path::Path;

use anyhow::{Context, Result};
use mosum_bvh::{BvhFile, ReadOptions};
use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, DemoLabels, demo};

use crate::args::{InputArgs, ReadArgs};
use crate::commands::Ui;

/// A motion ready to work on, with the file layout to write results in.
#[derive(Debug)]
pub(crate) struct Loaded {
    /// Where it came from, for messages: the path, or `demo`.
    pub(crate) name: String,
    /// The parsed file (for the demo: the default layout), the template for outputs.
    pub(crate) file: BvhFile,
    /// The motion.
    pub(crate) motion: Motion,
    /// Ground-truth labels, for the demo.
    pub(crate) labels: Option<DemoLabels>,
}

/// Reads a BVH file, printing its warnings (unless quiet) with the file name.
pub(crate) fn read_bvh(path: &Path, options: &ReadOptions, ui: &Ui) -> Result<BvhFile> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let parsed = mosum_bvh::parse(&bytes, options)
        .with_context(|| format!("{}: not a valid BVH file", path.display()))?;
    for warning in &parsed.warnings {
        ui.warn(&format!("{}: {warning}", path.display()));
    }
    Ok(parsed.file)
}

/// The demo motion, its default file layout and its labels.
pub(crate) fn load_demo(config: &DemoConfig) -> Result<Loaded> {
    config.validate().context("invalid demo settings")?;
    let demo = demo(config);
    let file = BvhFile::from_motion(&demo.motion);
    Ok(Loaded { name: "demo".into(), file, motion: demo.motion, labels: Some(demo.labels) })
}

/// Loads the input the user named.
pub(crate) fn load(input: &InputArgs, read: &ReadArgs, ui: &Ui) -> Result<Loaded> {
    match &input.input {
        Some(path) => load_path(path, read, ui),
        None => load_demo(&DemoConfig::default()),
    }
}

/// Loads one BVH file and builds its motion.
pub(crate) fn load_path(path: &Path, read: &ReadArgs, ui: &Ui) -> Result<Loaded> {
    let options = ReadOptions { strict: read.strict };
    let file = read_bvh(path, &options, ui)?;
    let motion = file
        .to_motion()
        .with_context(|| format!("{}: cannot build a motion from it", path.display()))?;
    Ok(Loaded { name: path.display().to_string(), file, motion, labels: None })
}
