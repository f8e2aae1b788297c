//! Benchmark of `evaluate` (target: a 1100-frame source against a 2200-frame result well under
//! 1 s in release): prints a table of source frames, result frames and the median wall time.
//! Uses the demo (1140 frames at 30 fps) against itself, a 0.5x and a 2x result, and, when the
//! shared folder is present, CMU 05_20 (1096 frames at 120 fps, compared at 30 fps).
//! `cargo bench -p mosum-metrics`.
#![allow(clippy::print_stdout)]

use mosum_metrics::{MetricsConfig, evaluate};
use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, demo};

fn load(relative: &str) -> Option<Motion> {
    let path = mosum_testdata::bvh_file("bench", relative)?;
    let bytes = std::fs::read(path).ok()?;
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).ok()?;
    parsed.file.to_motion().ok()
}

use mosum_testdata::median;

/// (name, source, result) cases built from `source`: itself, every other frame, played twice.
fn cases(name: &str, source: &Motion) -> Vec<(String, Motion, Motion)> {
    let n = source.num_frames();
    let half: Vec<usize> = (0..n).step_by(2).collect();
    let twice: Vec<usize> = (0..n).chain(0..n).collect();
    vec![
        (format!("{name} vs itself"), source.clone(), source.clone()),
        (format!("{name} vs 0.5x"), source.clone(), source.select_frames(&half)),
        (format!("{name} vs 2x"), source.clone(), source.select_frames(&twice)),
    ]
}

fn main() {
    let mut all = cases("demo", &demo(&DemoConfig::default()).motion);
    if let Some(motion) = load("dance/cmu_05_20_daz.bvh") {
        all.extend(cases("cmu 05_20 (120 fps)", &motion));
    }
    let config = MetricsConfig::default();
    println!("| case | source frames | result frames | coverage | evaluate (ms) |");
    println!("|---|---|---|---|---|");
    for (name, source, result) in &all {
        let evaluation = evaluate(source, result, &config).expect("evaluation");
        let time = median(5, || {
            evaluate(source, result, &config).expect("evaluation");
        });
        println!(
            "| {name} | {} | {} | {:.3} | {:.1} |",
            source.num_frames(),
            result.num_frames(),
            evaluation.coverage,
            time.as_secs_f64() * 1e3
        );
    }
}
