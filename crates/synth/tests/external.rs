//! External (learned) methods through `retime_external`: the patch polish brings a noisy result
//! back onto the clip's own poses, and turning it off keeps the raw result.

use mosum_features::FeatureMatrix;
use mosum_motion::demo::{DemoConfig, demo};
use mosum_synth::{Method, RetimeConfig, TargetLength, retime_external};

/// An "external method" that plays the source features in order (resampled to `frames`) with
/// deterministic noise of `amplitude` normalized units added to every channel.
fn noisy(features: &FeatureMatrix, frames: usize, amplitude: f32) -> FeatureMatrix {
    let (rows, cols) = (features.num_frames(), features.num_channels());
    let mut data = Vec::with_capacity(frames * cols);
    for i in 0..frames {
        let source = (i * rows / frames.max(1)).min(rows - 1);
        for c in 0..cols {
            let noise = amplitude * ((i * 31 + c * 17) as f32 * 0.7).sin();
            data.push(features.data()[source * cols + c] + noise);
        }
    }
    features.with_data(frames, data).unwrap()
}

/// Mean over every 10th result frame of the distance (mean non-root joint rotation angle,
/// radians) to the nearest source pose.
fn mean_pose_error(source: &mosum_motion::Motion, result: &mosum_motion::Motion) -> f64 {
    let joints = source.num_joints();
    let distance = |f: usize, s: usize| -> f64 {
        (1..joints).map(|j| result.rotation(f, j).angle_between(source.rotation(s, j))).sum::<f64>()
            / (joints - 1) as f64
    };
    let frames: Vec<usize> = (0..result.num_frames()).step_by(10).collect();
    let total: f64 = frames
        .iter()
        .map(|&f| (0..source.num_frames()).map(|s| distance(f, s)).fold(f64::INFINITY, f64::min))
        .sum();
    total / frames.len() as f64
}

#[test]
fn the_polish_pulls_a_noisy_external_result_back_to_the_clips_poses() {
    let demo = demo(&DemoConfig::default());
    let mut config = RetimeConfig::new(TargetLength::Scale(1.0), Method::Resample);
    let mut run = |features: &FeatureMatrix, frames: usize| Ok(noisy(features, frames, 0.4));
    let polished = retime_external(&demo.motion, &config, "noisy", &mut run).unwrap();
    config.external_polish.enabled = false;
    let raw = retime_external(&demo.motion, &config, "noisy", &mut run).unwrap();
    assert_eq!(polished.motion.num_frames(), demo.motion.num_frames());
    assert_eq!(raw.motion.num_frames(), demo.motion.num_frames());
    let (polished_error, raw_error) = (
        mean_pose_error(&demo.motion, &polished.motion),
        mean_pose_error(&demo.motion, &raw.motion),
    );
    // Measured: 0.005 against 0.41 radians.
    assert!(polished_error < 0.1 * raw_error, "polished {polished_error}, raw {raw_error}");
    assert!(polished.patch_stats.is_some() && raw.patch_stats.is_none());
}
