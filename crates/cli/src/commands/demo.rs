//! `mosum demo`: writes the built-in procedural demo motion and, optionally, its labels.

use anyhow::{Context, Result};
use mosum_motion::demo::DemoConfig;

use crate::args::DemoArgs;
use crate::commands::Ui;
use crate::input::load_demo;
use crate::output::OutputPlan;

pub(crate) fn run(args: &DemoArgs, ui: &Ui) -> Result<()> {
    let out = OutputPlan::check(&args.output.output, &[], args.output.force)?;
    let labels_out = match &args.labels {
        Some(path) => {
            if path == &args.output.output {
                anyhow::bail!("{}: the labels and the motion need different files", path.display());
            }
            Some(OutputPlan::check(path, &[], args.output.force)?)
        }
        None => None,
    };
    let mut config = DemoConfig::default();
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let loaded = load_demo(&config)?;
    out.write(mosum_bvh::write(&loaded.file).as_bytes())?;
    if let (Some(plan), Some(labels)) = (labels_out, &loaded.labels) {
        let json = serde_json::to_vec_pretty(labels).context("cannot encode the labels")?;
        plan.write(&json)?;
        ui.note(&format!("wrote {}", plan.path().display()));
    }
    ui.note(&format!(
        "wrote {} ({} frames, {:.1} s at {} fps, seed {})",
        out.path().display(),
        loaded.motion.num_frames(),
        loaded.motion.duration_secs(),
        loaded.motion.fps(),
        config.seed
    ));
    Ok(())
}
