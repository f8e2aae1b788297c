//! `mosum eval SOURCE RESULT [--own-rate]`: the metrics of a result against its source, as a
//! table or JSON.

use anyhow::{Context, Result};
use mosum_metrics::{MetricsConfig, evaluate};

use crate::args::EvalArgs;
use crate::commands::Ui;
use crate::input::load_path;

pub(crate) fn run(args: &EvalArgs, ui: &Ui) -> Result<()> {
    let source = load_path(&args.source, &args.read, ui)?;
    let result = load_path(&args.result, &args.read, ui)?;
    let config = if args.own_rate {
        MetricsConfig { max_fps: f64::MAX, ..MetricsConfig::default() }
    } else {
        MetricsConfig::default()
    };
    let evaluation = evaluate(&source.motion, &result.motion, &config)
        .with_context(|| format!("cannot compare {} with {}", result.name, source.name))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&evaluation)?);
    } else {
        println!("source {}\nresult {}\n", source.name, result.name);
        println!("{}", evaluation.table());
    }
    Ok(())
}
