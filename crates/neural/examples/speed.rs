//! Times a few training steps of each model with its default settings on a real clip cut to
//! 600 frames at 30 fps: `cargo run --release -p mosum-neural --example speed [STEPS]`.
#![allow(clippy::print_stdout)]

use mosum_features::{EncodeConfig, encode};
use mosum_motion::resample::resample_to_frame_time;
use mosum_neural::{ModelConfig, ModelKind, TrainOptions, train};

fn main() -> anyhow::Result<()> {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let Some(path) = mosum_testdata::bvh_file("speed", "dance/cmu_05_20_daz.bvh") else {
        return Ok(());
    };
    let parsed = mosum_bvh::parse(&std::fs::read(path)?, &Default::default())?;
    let motion = resample_to_frame_time(&parsed.file.to_motion()?, 1.0 / 30.0)?;
    let frames: Vec<usize> = (0..600.min(motion.num_frames())).collect();
    let motion = motion.select_frames(&frames);
    let features = encode(&motion, &EncodeConfig::default())?;
    println!("clip: {} frames x {} channels", features.num_frames(), features.num_channels());
    let kinds: Vec<ModelKind> = match std::env::args().nth(2).as_deref() {
        Some("ingan") => vec![ModelKind::Ingan],
        Some("sinddm") => vec![ModelKind::Sinddm],
        Some("ganimator") => vec![ModelKind::Ganimator],
        _ => vec![ModelKind::Ingan, ModelKind::Sinddm, ModelKind::Ganimator],
    };
    for kind in kinds {
        let mut config = ModelConfig::default_for(kind);
        let planned = config.steps();
        config.set_steps(steps);
        let started = std::time::Instant::now();
        let model = train(&features, &config, &TrainOptions::default(), &mut ())?;
        let secs = started.elapsed().as_secs_f64();
        let per_step = secs / model.report().steps_done.max(1) as f64;
        println!(
            "{}: {} steps in {secs:.1} s = {per_step:.3} s/step; default {planned} steps = {:.0} s",
            kind.name(),
            model.report().steps_done,
            per_step * planned as f64
        );
    }
    Ok(())
}
