//! Benchmark of patch-based synthesis (GenMM, Li et al. 2023) on synthetic feature matrices:
//! prints a table of (source frames, channels, target frames, search) -> time, peak memory and the
//! mean nearest-patch distance of the result against the source.
//!
//! Every case runs in a child process of this binary (so its peak resident memory, VmHWM from
//! /proc/self/status, is its own; it includes the input, the output and the binary itself).
//! `cargo bench -p mosum-synth` runs it; `-- quick` skips the 20,000-frame case.

use std::process::Command;
use std::time::Instant;

use mosum_synth::MatrixRef;
use mosum_synth::patch::{PatchConfig, SearchMode, mean_nearest_patch_distance, synthesize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CASE_VARIABLE: &str = "MOSUM_PATCH_BENCH_CASE";

/// (source frames, channels, target frames, search, repeats, measure quality).
type Case = (usize, usize, usize, SearchMode, usize, bool);

fn cases() -> Vec<Case> {
    let auto = SearchMode::default();
    let band = SearchMode::Band { radius_frames: 32 };
    vec![
        (274, 270, 137, auto.clone(), 5, true),
        (274, 270, 548, auto.clone(), 5, true),
        (274, 270, 27, auto.clone(), 5, true),
        (274, 270, 2740, auto.clone(), 3, true),
        (3000, 250, 1500, SearchMode::Exact, 1, true),
        (3000, 250, 1500, auto.clone(), 1, true),
        (3000, 250, 1500, band.clone(), 1, true),
        (3000, 250, 6000, SearchMode::Exact, 1, true),
        (3000, 250, 6000, auto.clone(), 1, true),
        (3000, 250, 6000, band, 1, true),
        (20_000, 250, 10_000, auto.clone(), 1, false),
        (20_000, 250, 40_000, auto, 1, false),
    ]
}

/// A smooth random-phase sinusoid mixture, (frames, cols) row-major, values about within [-1, 1],
/// with a slow drift per channel so that content differs along the clip.
fn synthetic(frames: usize, cols: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let waves: Vec<[f32; 8]> = (0..cols)
        .map(|_| {
            std::array::from_fn(|k| {
                if k % 2 == 0 { rng.random_range(0.005..0.08) } else { rng.random_range(0.0..6.3) }
            })
        })
        .collect();
    let drift: Vec<f32> = (0..cols).map(|_| rng.random_range(0.0005..0.002)).collect();
    let mut out = Vec::with_capacity(frames * cols);
    for t in 0..frames {
        for (w, d) in waves.iter().zip(&drift) {
            let waves: f32 = w
                .chunks_exact(2)
                .map(|p| (std::f32::consts::TAU * p[0] * t as f32 + p[1]).sin() / 4.0)
                .sum();
            out.push(waves + (std::f32::consts::TAU * d * t as f32).sin() * 0.5);
        }
    }
    out
}

fn peak_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Runs one case and prints `first_ms best_ms peak_kib distance levels`.
fn child(index: usize) {
    let (frames, cols, target, search, repeats, quality) = cases()[index].clone();
    let data = synthetic(frames, cols, 1);
    let source = MatrixRef::new(&data, cols).expect("whole rows");
    let config = PatchConfig { search, ..PatchConfig::default() };
    let mut times = Vec::new();
    let mut result = None;
    for _ in 0..repeats {
        let started = Instant::now();
        let out = synthesize(source, target, &config, None, &mut |_| {}).expect("synthesis");
        times.push(started.elapsed().as_secs_f64() * 1e3);
        result = Some(out);
    }
    let peak = peak_kib().unwrap_or(0);
    let result = result.expect("one repeat");
    let distance = |a, b| {
        if quality { mean_nearest_patch_distance(a, b, 11).unwrap_or(f64::NAN) } else { f64::NAN }
    };
    let (forward, backward) =
        (distance(result.matrix(), source), distance(source, result.matrix()));
    let mut steps: Vec<f64> =
        result.source_times.times().windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    steps.sort_by(f64::total_cmp);
    let median_step = steps.get(steps.len() / 2).copied().unwrap_or(f64::NAN);
    let best = times.iter().copied().fold(f64::INFINITY, f64::min);
    let bands = result
        .stats
        .levels
        .iter()
        .filter(|l| l.search != mosum_synth::patch::LevelSearch::Exact)
        .count();
    println!(
        "{:.1} {best:.1} {peak} {forward:.5} {backward:.5} {median_step:.2} {}/{}",
        times[0],
        bands,
        result.stats.levels.len()
    );
}

fn main() {
    if let Ok(index) = std::env::var(CASE_VARIABLE) {
        child(index.parse().expect("case index"));
        return;
    }
    let quick = std::env::args().any(|a| a == "quick");
    let exe = std::env::current_exe().expect("own path");
    println!(
        "patch synthesis (GenMM), synthetic sinusoid mixtures, rayon threads: {}",
        rayon_threads()
    );
    println!(
        "| source x ch | target | search | first ms | best ms | peak RSS MiB | out->src NN | src->out NN | median step | band levels |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (index, (frames, cols, target, search, _, _)) in cases().into_iter().enumerate() {
        if quick && frames > 5000 {
            continue;
        }
        let output =
            Command::new(&exe).env(CASE_VARIABLE, index.to_string()).output().expect("child");
        let text = String::from_utf8_lossy(&output.stdout);
        let fields: Vec<&str> = text.split_whitespace().collect();
        if !output.status.success() || fields.len() < 7 {
            println!(
                "| {frames} x {cols} | {target} | {search:?} | failed: {} |",
                String::from_utf8_lossy(&output.stderr)
            );
            continue;
        }
        let peak_mib = fields[2].parse::<f64>().unwrap_or(0.0) / 1024.0;
        let search = match search {
            SearchMode::Auto { .. } => "auto".to_string(),
            SearchMode::Exact => "exact".to_string(),
            SearchMode::Band { radius_frames } => format!("band {radius_frames}"),
        };
        println!(
            "| {frames} x {cols} | {target} | {search} | {} | {} | {peak_mib:.0} | {} | {} | {} | {} |",
            fields[0], fields[1], fields[3], fields[4], fields[5], fields[6]
        );
    }
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
