//! Distinctive 1-second windows, as the retiming checks define them: the share (20%) of a clip's
//! 1 s windows that lie furthest from their nearest repeat elsewhere in the clip, on a per-frame
//! pose descriptor (the "unique coverage" windows of algorithms.md section 7; the nearest repeat
//! is a matrix-profile distance, Yeh et al., ICDM 2016).
//!
//! Pose descriptor of frame t: every joint's position relative to the frame's own root on the
//! floor plane, in its own heading frame, height above the floor, all in body heights (3 values
//! per joint); so it ignores where the character stands and faces. Per-frame distance
//! `c(t, s) = ||F_t - F_s||`, window cost `W(i, k) = mean over u < L of c(i + u, k + u)` (along
//! diagonals, with running sums; no n x n matrix is stored). A window's nearest repeat is the
//! smallest `W(i, k)` over the windows `k` that do not overlap it (`|i - k| >= L`). The clip is
//! first resampled like the analysis (to 30 fps above 40 fps); windows start at every frame of
//! that rate and are reported in input frames. Clips shorter than two windows have none.
//!
//! The comparison is quadratic in the clip's length, so clips longer than
//! [`MAX_COMPARED_FRAMES`] analysis frames (over 2 minutes at 30 fps) are compared on a grid of
//! every g-th frame, g the smallest stride that fits: the window cost is the mean over the grid
//! frames of the window, and each window takes the nearest-repeat distance of the grid window
//! nearest its start. Time stays at about `MAX_COMPARED_FRAMES^2 / 2` pose distances and memory
//! linear; a 55-minute clip takes seconds instead of hours.

use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use crate::config::{DescriptorChoice, WordConfig};
use crate::error::{AnalysisError, config_error};
use crate::words::Prepared;

/// Settings of [`distinctive_windows`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DistinctiveConfig {
    /// Window length, seconds (1).
    pub window_secs: f64,
    /// Share of the windows that are distinctive (0.2).
    pub share: f64,
    /// Clips above this frame rate are resampled to `analysis_fps` first.
    pub max_fps: f64,
    /// Frame rate of the comparison for clips above `max_fps`.
    pub analysis_fps: f64,
}

impl Default for DistinctiveConfig {
    fn default() -> Self {
        DistinctiveConfig { window_secs: 1.0, share: 0.2, max_fps: 40.0, analysis_fps: 30.0 }
    }
}

impl DistinctiveConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if !(self.window_secs > 0.0 && self.window_secs.is_finite()) {
            return Err(config_error("window_secs", "must be a positive finite number"));
        }
        if !(0.0..=1.0).contains(&self.share) {
            return Err(config_error("share", format!("must lie in [0, 1], got {}", self.share)));
        }
        self.words().validate()
    }

    fn words(&self) -> WordConfig {
        WordConfig {
            max_fps: self.max_fps,
            analysis_fps: self.analysis_fps,
            ..WordConfig::default()
        }
    }
}

/// One window of the source, in input frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceWindow {
    /// First frame.
    pub start_frame: usize,
    /// One past the last frame.
    pub end_frame: usize,
    /// Window cost to its nearest non-overlapping repeat (mean per-frame pose distance, body
    /// heights).
    pub nearest_repeat: f32,
}

/// Clips with more analysis frames than this are compared on a coarser grid (module docs).
pub const MAX_COMPARED_FRAMES: usize = 4000;

/// Every window of the clip (one per analysis frame) with its nearest-repeat distance, in time
/// order; empty when the clip is shorter than two windows.
pub fn window_repeats(
    motion: &Motion,
    config: &DistinctiveConfig,
) -> Result<Vec<SourceWindow>, AnalysisError> {
    window_repeats_within(motion, config, MAX_COMPARED_FRAMES)
}

/// [`window_repeats`] comparing at most about `max_frames` frames.
fn window_repeats_within(
    motion: &Motion,
    config: &DistinctiveConfig,
    max_frames: usize,
) -> Result<Vec<SourceWindow>, AnalysisError> {
    config.validate()?;
    if motion.num_frames() == 0 {
        return Ok(Vec::new());
    }
    let prepared = Prepared::new(motion, &config.words(), DescriptorChoice::AllJoints, None)?;
    let n = prepared.num_frames;
    let length = ((config.window_secs * prepared.fps).round() as usize).max(1);
    if n < 2 * length {
        return Ok(Vec::new());
    }
    let num_windows = n - length + 1;
    // The comparison grid: every `stride`-th analysis frame, windows of `span` grid frames.
    let stride = n.div_ceil(max_frames.max(1)).max(1);
    let grid = n.div_ceil(stride);
    let span = ((length as f64 / stride as f64).round() as usize).max(1);
    if grid < 2 * span {
        return Ok(Vec::new());
    }
    let dims = prepared.num_joints * 3;
    let mut poses = vec![0.0f64; grid * dims];
    for (g, pose) in poses.chunks_exact_mut(dims).enumerate() {
        let f = g * stride;
        for j in 0..prepared.num_joints {
            pose[3 * j..3 * j + 3].copy_from_slice(&prepared.local(prepared.at(f, j), f));
        }
    }
    let best = grid_repeats(&poses, dims, grid, span);
    Ok((0..num_windows)
        .map(|i| SourceWindow {
            start_frame: prepared.to_input(i).min(prepared.input_frames - 1),
            end_frame: prepared.to_input(i + length).max(prepared.to_input(i) + 1),
            nearest_repeat: best[((i + stride / 2) / stride).min(best.len() - 1)] as f32,
        })
        .collect())
}

/// Nearest-repeat window cost of every window of `length` frames of `poses` ((n, dims)
/// row-major) among the windows that do not overlap it; (n - length + 1,).
fn grid_repeats(poses: &[f64], dims: usize, n: usize, length: usize) -> Vec<f64> {
    let frame = |t: usize| &poses[t * dims..(t + 1) * dims];
    let num_windows = n - length + 1;
    let mut best = vec![f64::INFINITY; num_windows];
    let mut costs = vec![0.0f64; n];
    for delta in length..num_windows {
        let pairs = n - delta;
        for (t, cost) in costs[..pairs].iter_mut().enumerate() {
            *cost = frame(t)
                .iter()
                .zip(frame(t + delta))
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
        }
        let mut sum: f64 = costs[..length].iter().sum();
        for i in 0..=pairs - length {
            if i > 0 {
                sum += costs[i + length - 1] - costs[i - 1];
            }
            let mean = sum / length as f64;
            best[i] = best[i].min(mean);
            best[i + delta] = best[i + delta].min(mean);
        }
    }
    best
}

/// The distinctive windows: the `share` of [`window_repeats`] with the largest nearest-repeat
/// distance (at least one when any window exists and `share > 0`), in time order.
pub fn distinctive_windows(
    motion: &Motion,
    config: &DistinctiveConfig,
) -> Result<Vec<SourceWindow>, AnalysisError> {
    let mut windows = window_repeats(motion, config)?;
    let keep = ((windows.len() as f64 * config.share).ceil() as usize).min(windows.len());
    windows.sort_by(|a, b| {
        b.nearest_repeat.total_cmp(&a.nearest_repeat).then(a.start_frame.cmp(&b.start_frame))
    });
    windows.truncate(keep);
    windows.sort_by_key(|w| w.start_frame);
    Ok(windows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_motion::demo::{DemoConfig, demo};

    #[test]
    fn long_clips_are_compared_on_a_grid_that_finds_the_same_windows() {
        // The demo (1140 frames at 30 fps) compared on every 3rd frame (at most 400 frames).
        let motion = demo(&DemoConfig::default()).motion;
        let config = DistinctiveConfig::default();
        let full = window_repeats_within(&motion, &config, usize::MAX).unwrap();
        let coarse = window_repeats_within(&motion, &config, 400).unwrap();
        assert_eq!(full.len(), coarse.len());
        assert_eq!(full, window_repeats(&motion, &config).unwrap(), "short clips: every frame");
        assert!(coarse.iter().all(|w| w.nearest_repeat.is_finite()));
        let top = |windows: &[SourceWindow]| -> Vec<bool> {
            let mut order: Vec<usize> = (0..windows.len()).collect();
            order.sort_by(|&a, &b| windows[b].nearest_repeat.total_cmp(&windows[a].nearest_repeat));
            let mut chosen = vec![false; windows.len()];
            for &i in &order[..windows.len() / 5] {
                chosen[i] = true;
            }
            chosen
        };
        let (a, b) = (top(&full), top(&coarse));
        let shared = a.iter().zip(&b).filter(|(x, y)| **x && **y).count();
        let chosen = a.iter().filter(|x| **x).count();
        assert!(shared * 10 >= chosen * 7, "{shared} of {chosen} distinctive windows agree");
    }
}
