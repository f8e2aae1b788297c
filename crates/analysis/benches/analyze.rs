//! Benchmark of the analysis (issue item 7: analysis of an 1100-frame clip well under 100 ms):
//! prints a table of clip -> frames, words, motifs and the median wall time of `analyze`, of
//! `distinctive_windows` and of learning a codebook. Uses the demo and, when the shared folder
//! is present, CMU 05_20 (1096 frames at 120 fps) and CMU 01_03 (4511 frames at 120 fps).
//! `cargo bench -p mosum-analysis`.
#![allow(clippy::print_stdout)]

use mosum_analysis::{
    AnalysisConfig, Codebook, CodebookConfig, DistinctiveConfig, analyze, distinctive_windows,
};
use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, demo};

fn load(relative: &str) -> Option<Motion> {
    let path = mosum_testdata::bvh_file("bench", relative)?;
    let bytes = std::fs::read(path).ok()?;
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).ok()?;
    parsed.file.to_motion().ok()
}

use mosum_testdata::median;

fn main() {
    let mut clips = vec![("demo (30 fps)".to_string(), demo(&DemoConfig::default()).motion)];
    for relative in ["dance/cmu_05_20_daz.bvh", "cmu/01_03.bvh"] {
        if let Some(motion) = load(relative) {
            clips.push((relative.to_string(), motion));
        }
    }
    let config = AnalysisConfig::default();
    println!("| clip | frames | fps | words | motifs | analyze (ms) | distinctive windows (ms) |");
    println!("|---|---|---|---|---|---|---|");
    for (name, motion) in &clips {
        let timeline = analyze(motion, &config, None).expect("analysis");
        let analysis = median(11, || {
            analyze(motion, &config, None).expect("analysis");
        });
        let windows = median(5, || {
            distinctive_windows(motion, &DistinctiveConfig::default()).expect("windows");
        });
        println!(
            "| {name} | {} | {:.0} | {} | {} | {:.1} | {:.1} |",
            motion.num_frames(),
            motion.fps(),
            timeline.words.len(),
            timeline.num_motifs,
            analysis.as_secs_f64() * 1e3,
            windows.as_secs_f64() * 1e3
        );
    }
    let corpus: Vec<Motion> = clips.iter().map(|(_, m)| m.clone()).collect();
    let learn = median(3, || {
        Codebook::learn(&corpus, &CodebookConfig::default()).expect("codebook");
    });
    let codebook = Codebook::learn(&corpus, &CodebookConfig::default()).expect("codebook");
    let weighted = median(11, || {
        analyze(&clips[0].1, &config, Some(&codebook)).expect("analysis");
    });
    println!();
    println!("| codebook | clips | words | motifs | learn (ms) | analyze demo with it (ms) |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| default | {} | {} | {} | {:.1} | {:.1} |",
        codebook.num_clips,
        codebook.num_words,
        codebook.num_motifs(),
        learn.as_secs_f64() * 1e3,
        weighted.as_secs_f64() * 1e3
    );
}
