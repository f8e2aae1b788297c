//! Benchmark of the pictures (issue target: about 1 ms per GIF frame per panel in release):
//! prints a table of case -> GIF frames, panels, bytes, median wall time and time per frame per
//! panel, and the times of a 6-column contact sheet and of the timeline plot. Uses the demo and,
//! when the shared folder is present, CMU 05_20 (1096 frames at 120 fps, shown at 30 fps).
//! `cargo bench -p mosum-render`.
#![allow(clippy::print_stdout)]

use std::time::{Duration, Instant};

use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, demo};
use mosum_render::{PlotConfig, RenderConfig, plot_timeline, render_gif, render_sheet};

fn load(relative: &str) -> Option<Motion> {
    let path = mosum_testdata::bvh_file("bench", relative)?;
    let bytes = std::fs::read(path).ok()?;
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).ok()?;
    parsed.file.to_motion().ok()
}

/// Median wall time of `repeats` runs of `run`, and its last result.
fn median<T>(repeats: usize, mut run: impl FnMut() -> T) -> (Duration, T) {
    let mut last = None;
    let mut times: Vec<Duration> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            last = Some(run());
            start.elapsed()
        })
        .collect();
    times.sort();
    (times[times.len() / 2], last.expect("at least one run"))
}

/// Frames of a GIF, counted with the decoder.
fn gif_frames(bytes: &[u8]) -> usize {
    let mut decoder = gif::DecodeOptions::new().read_info(bytes).expect("valid GIF");
    let mut count = 0;
    while decoder.read_next_frame().expect("valid frame").is_some() {
        count += 1;
    }
    count
}

fn main() {
    let demo_motion = demo(&DemoConfig::default()).motion;
    let cmu = load("dance/cmu_05_20_daz.bvh");
    let mut cases: Vec<(String, Vec<(&str, &Motion)>)> =
        vec![("demo (1140 frames, 30 fps)".into(), vec![("demo", &demo_motion)])];
    if let Some(cmu) = &cmu {
        cases.push(("cmu 05_20 (1096 frames, 120 fps)".into(), vec![("cmu", cmu)]));
        cases.push((
            "demo + cmu 05_20 side by side".into(),
            vec![("demo", &demo_motion), ("cmu", cmu)],
        ));
    }
    let config = RenderConfig::default();
    println!(
        "GIF, {} x {} pixels a panel, at most {} fps",
        config.width, config.height, config.fps
    );
    println!("| case | GIF frames | panels | KiB | median time | per frame per panel |");
    println!("|---|---:|---:|---:|---:|---:|");
    for (name, motions) in &cases {
        let (time, bytes) = median(3, || render_gif(motions, &config).expect("renders"));
        let frames = gif_frames(&bytes);
        let per = time.as_secs_f64() * 1e3 / (frames * motions.len()) as f64;
        println!(
            "| {name} | {frames} | {} | {} | {:.0} ms | {per:.2} ms |",
            motions.len(),
            bytes.len() / 1024,
            time.as_secs_f64() * 1e3
        );
    }
    println!();
    println!("| picture | median time |");
    println!("|---|---:|");
    let (time, _) =
        median(5, || render_sheet(&[("demo", &demo_motion)], 6, &config).expect("renders"));
    println!("| contact sheet, demo, 6 columns | {:.1} ms |", time.as_secs_f64() * 1e3);
    let timeline =
        mosum_analysis::analyze(&demo_motion, &Default::default(), None).expect("analysis");
    let (time, _) = median(5, || plot_timeline(&timeline, &PlotConfig::default()).expect("plots"));
    println!("| timeline plot, demo, 1200 x 420 | {:.1} ms |", time.as_secs_f64() * 1e3);
}
