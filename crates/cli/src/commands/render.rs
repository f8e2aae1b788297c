//! `mosum render`: stick figures of one or more clips, side by side and in sync, as an animated
//! GIF or a PNG contact sheet.

use std::path::Path;

use anyhow::{Context, Result, bail};
use mosum_motion::demo::DemoConfig;
use mosum_render::{RenderConfig, render_gif, render_sheet};

use crate::args::RenderArgs;
use crate::commands::Ui;
use crate::input::{Loaded, load_demo, load_path};
use crate::output::OutputPlan;

pub(crate) fn run(args: &RenderArgs, ui: &Ui) -> Result<()> {
    let extension = args
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if extension != "gif" && extension != "png" {
        bail!("{}: the output must end in .gif or .png", args.output.display());
    }
    if args.inputs.is_empty() && !args.demo {
        bail!("give at least one clip to draw (or --demo)");
    }
    let inputs: Vec<&Path> = args.inputs.iter().map(|p| p.as_path()).collect();
    let plan = OutputPlan::check(&args.output, &inputs, args.force)?;
    let mut loaded: Vec<Loaded> = Vec::new();
    if args.demo {
        loaded.push(load_demo(&DemoConfig::default())?);
    }
    for path in &args.inputs {
        loaded.push(load_path(path, &args.read, ui)?);
    }
    let labels: Vec<String> = loaded
        .iter()
        .map(|l| {
            Path::new(&l.name)
                .file_name()
                .map_or(l.name.clone(), |n| n.to_string_lossy().into_owned())
        })
        .collect();
    let motions: Vec<(&str, &mosum_motion::Motion)> =
        labels.iter().zip(&loaded).map(|(label, l)| (label.as_str(), &l.motion)).collect();
    let config = RenderConfig::default();
    let bytes = if extension == "gif" {
        render_gif(&motions, &config).context("cannot draw the animation")?
    } else {
        render_sheet(&motions, args.columns, &config).context("cannot draw the contact sheet")?
    };
    plan.write(&bytes)?;
    ui.note(&format!("wrote {}", plan.path().display()));
    Ok(())
}
