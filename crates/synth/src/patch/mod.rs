//! Patch-based synthesis (GenMM: Li et al., Example-based Motion Synthesis via Generative Motion
//! Matching, SIGGRAPH 2023): coarse-to-fine pyramid, nearest-patch search with the completeness
//! term, blending; on a plain frames x channels feature matrix.
//!
//! # Algorithm
//! For a source S (frames x channels, normalized features) and a target length N:
//! 1. Pyramids (module `pyramid`): source levels from coarse to fine by linear resampling in time (ratio
//!    0.75 per level, coarsest about 5 x patch frames); target levels of the same relative sizes at
//!    length N, clamped to at least one patch, so both pyramids have the same number of levels.
//! 2. Initialization: the coarsest source level resampled to the coarsest target length (keeps the
//!    order of the content), plus seeded Gaussian noise for [`PatchInit::Noisy`].
//! 3. At each level: upsample the previous result and its source-time map (linear in time), then
//!    `iterations_per_level` times: cut the target into all patches of p frames (stride 1), pick
//!    for each the source patch minimizing `D(i, j) / (alpha + min_i' D(i', j))` with
//!    `D = ||x_i - y_j||^2 / (p * channels)` (`search`), and rebuild every frame as the
//!    average of the overlapping chosen patches (`blend`). With [`PatchConfig::keep_ends`] (the
//!    default; not in GenMM) the first and last target patches are pinned to the first and last
//!    source patches, so summaries span the whole clip instead of cropping its middle.
//!
//! # Search modes
//! [`SearchMode::Exact`] compares every target patch with every source patch: quadratic, as one
//! GEMM of frames (see `search`). [`SearchMode::Band`] compares each target patch only with
//! the `2r + 1` source patches around the start that the current source-time map expects (so it
//! follows whatever arrangement the coarser levels found, shuffled or not); its completeness
//! minimum runs only over the target patches whose band holds a source patch. [`SearchMode::Auto`]
//! (the default) is exact at every level with at most 4,000,000 patch pairs (about 2,000 x 2,000:
//! every level of a 274-frame clip at any length up to 10x, and the coarse levels of any clip) and
//! a band of 32 frames beyond.
//!
//! The band is centred on each frame's *anchor*, the source frame that the patch centred on it
//! put there (within a level: the patch's own previous match; across levels: upsampled by nearest
//! frame, so jumps stay sharp). Centring it on the blended mean time instead (which sits between
//! the two sides of every seam) made the band's loss 2.5x the exact search's on a 600 -> 1200
//! test; with anchors it is no worse than exact there.
//!
//! # Quality cost of the band
//! *Measured here* (`cargo bench -p mosum-synth`, 2 cores, synthetic 3,000 x 250 smooth
//! random-phase sinusoid mixture with a slow drift per channel): `out->src` is
//! [`mean_nearest_patch_distance`] of the result against the source (0 = every output patch is a
//! source patch; a random matrix scores about 0.3), `src->out` the same the other way round (how
//! much of the source is missing: necessarily large for a summary).
//!
//! | target | search | time | out->src | src->out |
//! |---|---|---|---|---|
//! | 1,500 (0.5x) | exact, 14 levels | 0.59 s | 0.0031 | 0.148 |
//! | 1,500 | auto (band at the finest level) | 0.32 s | 0.0038 | 0.141 |
//! | 1,500 | band 32 at every level | 0.09 s | 0.0045 | 0.132 |
//! | 6,000 (2x) | exact | 2.1 s | 0.036 | 0.00075 |
//! | 6,000 | auto (band at the 3 finest) | 0.47 s | 0.035 | 0.00066 |
//! | 6,000 | band 32 at every level | 0.30 s | 0.0085 | 0.00013 |
//!
//! So the restriction costs about 20% (auto) to 45% (band everywhere) of nearest-patch distance
//! on a summary, and nothing on an expansion, where staying near the order-keeping arrangement
//! avoids seams that the exact search makes (on this data, which has no good seams). A 20,000 x
//! 250 input expanded to 40,000 frames (auto: 11 exact levels, 10 band) takes 2.4 to 3.2 s
//! (runs on a machine shared with builds) and 250 to 265 MiB peak resident memory; 274 x 270 to
//! 137 or 548 frames takes 4 to 25 ms.
//!
//! # Known limit: freezing at large expansion factors
//! When many consecutive target patches choose the same source patch, the blend averages one
//! patch into a still pose, which then matches the calmest source patch again (a fixed point).
//! *Measured here* on 6 distinct 50-frame segments x 20 channels, the share of output frames whose
//! source time moves by less than 0.25 frame is 0.04 at 1.5x, 0.11 at 2x, 0.15 at 4x, 0.27 at 5x
//! and 0.46 at 10x. A speed-preserving "looped" initialization (each window of two patches
//! repeated in place) gave 0.00 at 2x, 3x and 5x but 0.17 to 0.52 at 4x, 7x and 10x, so it was
//! not kept; long expansions are better planned first (algorithms.md section 5) and polished here.
//!
//! # Edge cases
//! - The patch is shortened to the source or target length when either is shorter than
//!   `patch_size`; below 3 frames the result is the plain linear resample of the source
//!   ([`PatchStats::linear_resample_fallback`]).
//! - 0 target frames give an empty result; 0 channels give N empty rows with a linear time map;
//!   an empty source with N > 0, a non-finite input value or wrongly sized channel weights give a
//!   [`PatchError`].
//!
//! # Cost
//! Patch distances come from one GEMM of *frames* (inner dimension = channels) summed along
//! diagonals, p times fewer flops than a product of flattened patches (see `search`). The GEMM is
//! faer's safe `matmul`, which picks AVX-512, AVX2+FMA or scalar kernels at run time (the
//! workspace forbids `unsafe`, and `gemm::gemm` is an `unsafe fn`). Memory: distances are kept
//! between the two passes only up to 64 Mi values (256 MiB) and recomputed beyond; Gram blocks
//! are at most 16 MiB each; an exact 40,000 x 20,000 search therefore never allocates its 3.2 GB
//! matrix (but takes minutes: use the band).

mod blend;
mod config;
mod pyramid;
mod search;
#[cfg(test)]
mod tests;

use std::time::Instant;

use serde::Serialize;
use thiserror::Error;

pub use config::{ConfigError, PatchConfig, PatchInit, SearchMode};

use crate::matrix::MatrixRef;
use crate::timemap::TimeMap;
use blend::Blended;
use pyramid::{
    add_noise, level_sizes, resample_rows, scaled_time, source_pyramid, upsample_anchors,
    upsample_times,
};
use search::{
    Candidates, ChannelTransform, Matches, PatchSpace, nearest, nearest_distances, pair_distance,
};

/// Shortest patch (frames) that synthesis uses; below it the result is a linear resample.
pub const MIN_PATCH: usize = 3;

/// Why [`synthesize`] could not run.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum PatchError {
    /// A setting is out of range.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The source has no frames but frames were asked for.
    #[error("the source has no frames; cannot synthesize {target_frames} frames")]
    EmptySource {
        /// The requested length.
        target_frames: usize,
    },
    /// The source holds NaN or an infinity.
    #[error("source frame {frame}, channel {channel}: value {value} is not finite")]
    NonFinite {
        /// Frame (row) of the first bad value.
        frame: usize,
        /// Channel (column) of the first bad value.
        channel: usize,
        /// The value.
        value: f32,
    },
    /// `channel_weights` does not have one weight per channel.
    #[error("channel_weights has {found} weights but the source has {expected} channels")]
    ChannelWeights {
        /// The source's channel count.
        expected: usize,
        /// The number of weights given.
        found: usize,
    },
    /// The initial matrix of [`refine`] does not match the source's channels or its time list.
    #[error(
        "the initial matrix has {cols} channels and {times} times for {rows} frames; the source has {expected} channels"
    )]
    InitialShape {
        /// The source's channel count.
        expected: usize,
        /// Channels of the initial matrix.
        cols: usize,
        /// Frames of the initial matrix.
        rows: usize,
        /// Length of the time list.
        times: usize,
    },
}

/// The search used at one level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelSearch {
    /// Every source patch.
    Exact,
    /// Source patches within `radius_frames` of the expected start.
    Band {
        /// Band radius in frames of the level.
        radius_frames: usize,
    },
}

/// What happened at one pyramid level.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelStats {
    /// Source frames at this level.
    pub source_frames: usize,
    /// Target frames at this level.
    pub target_frames: usize,
    /// The search used.
    pub search: LevelSearch,
    /// (target patch, source patch) distances computed per iteration.
    pub pairs: u64,
    /// Mean over target patches of `||x_i - y_j||^2 / d` to the chosen source patch, last
    /// iteration (before that iteration's blend).
    pub mean_match_distance: f32,
    /// Wall time of the level, seconds.
    pub elapsed_secs: f64,
}

/// Sizes and timings of a synthesis run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatchStats {
    /// Patch length actually used (frames).
    pub patch_size: usize,
    /// True when the source or target was shorter than [`MIN_PATCH`] frames (or had no channels)
    /// and the result is the linear resample of the source.
    pub linear_resample_fallback: bool,
    /// One entry per level, coarse to fine.
    pub levels: Vec<LevelStats>,
    /// Wall time of the whole run, seconds.
    pub elapsed_secs: f64,
}

/// The result of [`synthesize`].
#[derive(Clone, Debug, PartialEq)]
pub struct PatchResult {
    /// (target_frames, cols), row-major.
    pub data: Vec<f32>,
    /// Number of channels (cols), as in the source.
    pub cols: usize,
    /// Per output frame, the mean source frame (fractional, in input frames) over the patches that
    /// voted for it; shape (target_frames,).
    pub source_times: TimeMap,
    /// Sizes and timings.
    pub stats: PatchStats,
}

impl PatchResult {
    /// The output as a matrix view.
    pub fn matrix(&self) -> MatrixRef<'_> {
        MatrixRef::new(&self.data, self.cols).unwrap_or_else(|| unreachable!("shape is kept"))
    }
}

/// Where a run stands; sent after every search-and-blend iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Level index, 0 = coarsest.
    pub level: usize,
    /// Number of levels.
    pub levels: usize,
    /// Iteration index within the level.
    pub iteration: usize,
    /// Iterations per level.
    pub iterations: usize,
    /// Target frames at this level.
    pub target_frames: usize,
}

/// Synthesizes exactly `target_frames` frames from `source` (frames x channels, normalized
/// features) by multi-scale match-and-blend. `rng_seed` seeds the noise of [`PatchInit::Noisy`]
/// (`None` means seed 0; the order-keeping init uses no randomness): the same inputs and seed give
/// bit-identical output. `progress` is called after each iteration.
pub fn synthesize(
    source: MatrixRef<'_>,
    target_frames: usize,
    config: &PatchConfig,
    rng_seed: Option<u64>,
    progress: &mut dyn FnMut(&Progress),
) -> Result<PatchResult, PatchError> {
    synthesize_from(source, target_frames, config, rng_seed, None, progress)
}

/// [`synthesize`] with the source times that [`PatchInit::Planned`] starts from:
/// `planned_times[i]` is the source frame (fractional) shown at target frame `i`, one per
/// target frame; ignored by the other initializations, and `None` makes `Planned` order-keeping.
pub fn synthesize_from(
    source: MatrixRef<'_>,
    target_frames: usize,
    config: &PatchConfig,
    rng_seed: Option<u64>,
    planned_times: Option<&[f64]>,
    progress: &mut dyn FnMut(&Progress),
) -> Result<PatchResult, PatchError> {
    let started = Instant::now();
    check_inputs(source, target_frames, config)?;
    let cols = source.cols();
    let patch = config.patch_size.min(source.rows()).min(target_frames);
    if target_frames == 0 || patch < MIN_PATCH || cols == 0 {
        return Ok(linear_resample(source, target_frames, patch, started));
    }
    let sizes = level_sizes(
        source.rows(),
        target_frames,
        patch,
        config.pyramid_ratio,
        config.coarsest_patches,
    );
    let pyramid = source_pyramid(source, &sizes);
    let first = sizes[0];
    let planned = planned_times.filter(|t| {
        config.init == PatchInit::Planned
            && t.len() == target_frames
            && t.iter().all(|x| x.is_finite())
    });
    let (frames, times) = match config.init {
        PatchInit::Planned if planned.is_some() => {
            let planned = planned.unwrap_or_default();
            let scale = first.source as f64 / source.rows().max(1) as f64;
            let last = first.source.saturating_sub(1) as f64;
            let times: Vec<f64> = (0..first.target)
                .map(|i| {
                    let at = scaled_time(i, target_frames, first.target).round() as usize;
                    (planned[at.min(target_frames - 1)] * scale).clamp(0.0, last)
                })
                .collect();
            let coarse = view(&pyramid[0], cols);
            let mut frames = vec![0.0f32; first.target * cols];
            for (row, &time) in frames.chunks_exact_mut(cols).zip(&times) {
                coarse.interpolate_into(time, row);
            }
            (frames, times)
        }
        PatchInit::SpeedKeeping { chunk_frames } => {
            let scale = first.source as f64 / source.rows().max(1) as f64;
            let chunk = ((chunk_frames as f64 * scale).round() as usize).max(2);
            let times = chunked_times(first.source, first.target, chunk);
            let coarse = view(&pyramid[0], cols);
            let mut frames = vec![0.0f32; first.target * cols];
            for (row, &time) in frames.chunks_exact_mut(cols).zip(&times) {
                coarse.interpolate_into(time, row);
            }
            (frames, times)
        }
        _ => {
            let times: Vec<f64> =
                (0..first.target).map(|i| scaled_time(i, first.source, first.target)).collect();
            (resample_rows(view(&pyramid[0], cols), first.target), times)
        }
    };
    let mut state = Blended { frames, anchors: times.clone(), times };
    if let PatchInit::Noisy { noise_scale } = config.init {
        add_noise(&mut state.frames, view(&pyramid[0], cols), noise_scale, rng_seed.unwrap_or(0));
    }
    let mut levels = Vec::with_capacity(sizes.len());
    for (level, size) in sizes.iter().enumerate() {
        let level_started = Instant::now();
        if level > 0 {
            let (from, to) = (sizes[level - 1].source, size.source);
            state = Blended {
                frames: resample_rows(view(&state.frames, cols), size.target),
                times: upsample_times(&state.times, size.target, from, to),
                anchors: upsample_anchors(&state.anchors, size.target, from, to),
            };
        }
        let report = &mut |iteration| {
            let levels = sizes.len();
            let iterations = config.iterations_per_level;
            progress(&Progress { level, levels, iteration, iterations, target_frames: size.target })
        };
        let mut stats = run_level(&mut state, view(&pyramid[level], cols), patch, config, report);
        stats.elapsed_secs = level_started.elapsed().as_secs_f64();
        levels.push(stats);
    }
    let Blended { frames: current, times, .. } = state;
    Ok(PatchResult {
        data: current,
        cols,
        source_times: TimeMap::new(times),
        stats: PatchStats {
            patch_size: patch,
            linear_resample_fallback: false,
            levels,
            elapsed_secs: started.elapsed().as_secs_f64(),
        },
    })
}

/// Polishes `initial` (frames x channels, the same channels as `source`) by the search-and-blend
/// iterations of the finest level only, with `initial_times[i]` the source frame that output
/// frame `i` was taken from (it centres the band search and seeds the returned time map). No
/// pyramid and no initialization: the arrangement of `initial` is kept and only the patches are
/// re-matched and blended, which smooths seams (used to polish a content-aware plan).
pub fn refine(
    source: MatrixRef<'_>,
    initial: MatrixRef<'_>,
    initial_times: &[f64],
    config: &PatchConfig,
    progress: &mut dyn FnMut(&Progress),
) -> Result<PatchResult, PatchError> {
    let started = Instant::now();
    let target_frames = initial.rows();
    check_inputs(source, target_frames, config)?;
    if initial.cols() != source.cols() || initial_times.len() != target_frames {
        return Err(PatchError::InitialShape {
            expected: source.cols(),
            cols: initial.cols(),
            rows: target_frames,
            times: initial_times.len(),
        });
    }
    if let Some(index) = initial.data().iter().position(|x| !x.is_finite()) {
        let cols = initial.cols().max(1);
        let (frame, channel) = (index / cols, index % cols);
        return Err(PatchError::NonFinite { frame, channel, value: initial.data()[index] });
    }
    let cols = source.cols();
    let patch = config.patch_size.min(source.rows()).min(target_frames);
    let times = initial_times.to_vec();
    if patch < MIN_PATCH || cols == 0 {
        return Ok(PatchResult {
            data: initial.data().to_vec(),
            cols,
            source_times: TimeMap::new(times),
            stats: PatchStats {
                patch_size: patch,
                linear_resample_fallback: true,
                levels: Vec::new(),
                elapsed_secs: started.elapsed().as_secs_f64(),
            },
        });
    }
    let mut state = Blended { frames: initial.data().to_vec(), anchors: times.clone(), times };
    let report = &mut |iteration| {
        let iterations = config.iterations_per_level;
        progress(&Progress { level: 0, levels: 1, iteration, iterations, target_frames })
    };
    let mut stats = run_level(&mut state, source, patch, config, report);
    stats.elapsed_secs = started.elapsed().as_secs_f64();
    let Blended { frames, times, .. } = state;
    Ok(PatchResult {
        data: frames,
        cols,
        source_times: TimeMap::new(times),
        stats: PatchStats {
            patch_size: patch,
            linear_resample_fallback: false,
            levels: vec![stats],
            elapsed_secs: started.elapsed().as_secs_f64(),
        },
    })
}

/// Source times (frames of a `source`-frame level) for `target` frames that play chunks of
/// `chunk` frames at their own speed, in order, each chunk skipped or repeated as the ratio asks:
/// output chunk `c` shows source chunk `floor(c * S / N)`.
fn chunked_times(source: usize, target: usize, chunk: usize) -> Vec<f64> {
    let last = source.saturating_sub(1) as f64;
    let ratio = source as f64 / target.max(1) as f64;
    (0..target)
        .map(|i| {
            let (c, offset) = (i / chunk, i % chunk);
            let source_chunk = (c as f64 * ratio).floor() as usize;
            ((source_chunk * chunk + offset) as f64).min(last)
        })
        .collect()
}

/// The search-and-blend iterations of one level on `state` (the upsampled target, `size.target`
/// frames) against `level_source` (the level's source frames); calls `report(iteration)`.
fn run_level(
    state: &mut Blended,
    level_source: MatrixRef<'_>,
    patch: usize,
    config: &PatchConfig,
    report: &mut dyn FnMut(usize),
) -> LevelStats {
    let (cols, target_frames) = (level_source.cols(), state.times.len());
    let transform = ChannelTransform::new(level_source, config.channel_weights.as_deref());
    let source_space = PatchSpace::new(level_source, patch, &transform);
    let (sources, targets) = (source_space.patches(), target_frames + 1 - patch);
    let search = resolve(&config.search, targets, sources);
    let mut stats = LevelStats {
        source_frames: level_source.rows(),
        target_frames,
        search,
        pairs: 0,
        mean_match_distance: 0.0,
        elapsed_secs: 0.0,
    };
    for iteration in 0..config.iterations_per_level {
        let target_space = PatchSpace::new(view(&state.frames, cols), patch, &transform);
        let candidates = match search {
            LevelSearch::Exact => Candidates::exact(targets, sources),
            LevelSearch::Band { radius_frames } => {
                Candidates::band(&expected_starts(&state.anchors, patch), sources, radius_frames)
            }
        };
        let mut matches = nearest(&target_space, &source_space, patch, &candidates, config.alpha);
        if config.coherence > 0.0 {
            unstall(&mut matches, &target_space, &source_space, patch, config.coherence);
        }
        if config.keep_ends {
            pin_ends(&mut matches, &target_space, &source_space, patch);
        }
        *state = blend::blend(level_source, &matches.source, patch, target_frames);
        stats.pairs = candidates.pairs() as u64;
        stats.mean_match_distance = mean(&matches.distance);
        report(iteration);
    }
    stats
}

/// `data` as a (len / cols, cols) matrix; `data` always comes from this module with whole rows.
fn view(data: &[f32], cols: usize) -> MatrixRef<'_> {
    MatrixRef::new(data, cols).unwrap_or_else(|| unreachable!("whole rows"))
}

/// Validates the config, the channel weights' length and that every source value is finite.
fn check_inputs(
    source: MatrixRef<'_>,
    target_frames: usize,
    config: &PatchConfig,
) -> Result<(), PatchError> {
    config.validate()?;
    let weights = config.channel_weights.as_ref().map_or(source.cols(), Vec::len);
    if weights != source.cols() {
        return Err(PatchError::ChannelWeights { expected: source.cols(), found: weights });
    }
    if let Some(index) = source.data().iter().position(|x| !x.is_finite()) {
        let cols = source.cols();
        let (frame, channel) = (index / cols, index % cols);
        return Err(PatchError::NonFinite { frame, channel, value: source.data()[index] });
    }
    if source.rows() == 0 && target_frames > 0 {
        return Err(PatchError::EmptySource { target_frames });
    }
    Ok(())
}

/// The level's search under `mode` for `targets` x `sources` patches.
fn resolve(mode: &SearchMode, targets: usize, sources: usize) -> LevelSearch {
    match *mode {
        SearchMode::Exact => LevelSearch::Exact,
        SearchMode::Band { radius_frames } => LevelSearch::Band { radius_frames },
        SearchMode::Auto { max_exact_pairs, band_radius_frames } => {
            if (targets as u64).saturating_mul(sources as u64) <= max_exact_pairs {
                LevelSearch::Exact
            } else {
                LevelSearch::Band { radius_frames: band_radius_frames }
            }
        }
    }
}

/// Assigns the first target patch to the first source patch and the last to the last (when
/// there are at least two target patches), with their distances.
fn pin_ends(matches: &mut Matches, target: &PatchSpace, source: &PatchSpace, patch: usize) {
    let (last_target, last_source) = (target.patches() - 1, source.patches() - 1);
    if last_target == 0 {
        return;
    }
    // Pin a run of consecutive patches at each end, not only the end patch: a lone pinned patch
    // disagrees with its freely matched neighbours and their average pops (*measured here* on
    // dance/ballet.bvh at 0.5x: the hands moved 10-20 cm between the first two and the last two
    // frames, 5-8x the source's largest step).
    let run = patch.min((last_target + 1) / 4).min((last_source + 1) / 4).max(1);
    for k in 0..run {
        for (i, j) in [(k, k), (last_target - k, last_source - k)] {
            matches.source[i] = j;
            matches.distance[i] = pair_distance(target, source, patch, i, j);
        }
    }
}

/// Left to right, a target patch that chose the same source patch as its left neighbour, or one
/// a little before it, takes the neighbour's successor instead when that costs at most
/// `1 + tolerance` times as much: runs of target patches then advance through the source like
/// the motion itself instead of standing on one patch, whose blend is a still pose (the
/// freezing of large expansions). Not in GenMM.
fn unstall(
    matches: &mut Matches,
    target: &PatchSpace,
    source: &PatchSpace,
    patch: usize,
    tolerance: f32,
) {
    let sources = source.patches();
    for i in 1..matches.source.len() {
        let (previous, current) = (matches.source[i - 1], matches.source[i]);
        let stalled = current <= previous && previous - current < patch;
        let successor = previous + 1;
        if !stalled || successor >= sources {
            continue;
        }
        let distance = pair_distance(target, source, patch, i, successor);
        if distance <= matches.distance[i] * (1.0 + tolerance) + 1e-12 {
            matches.source[i] = successor;
            matches.distance[i] = distance;
        }
    }
}

/// Expected source patch start of every target patch: the anchor of its centre frame minus the
/// half patch (its own previous match within a level); shape (frames - patch + 1,).
fn expected_starts(anchors: &[f64], patch: usize) -> Vec<f64> {
    let half = (patch - 1) / 2;
    (0..anchors.len() + 1 - patch).map(|i| anchors[i + half] - half as f64).collect()
}

fn mean(values: &[f32]) -> f32 {
    (values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len().max(1) as f64) as f32
}

/// The fallback for inputs too short for patches: the source linearly resampled to the target.
fn linear_resample(
    source: MatrixRef<'_>,
    target_frames: usize,
    patch: usize,
    started: Instant,
) -> PatchResult {
    let times = (0..target_frames).map(|i| scaled_time(i, source.rows(), target_frames)).collect();
    PatchResult {
        data: resample_rows(source, target_frames),
        cols: source.cols(),
        source_times: TimeMap::new(times),
        stats: PatchStats {
            patch_size: patch,
            linear_resample_fallback: target_frames > 0,
            levels: Vec::new(),
            elapsed_secs: started.elapsed().as_secs_f64(),
        },
    }
}

/// Quality measure: the mean over the patches of `result` of the plain distance
/// `min_j ||x_i - y_j||^2 / (patch * cols)` to the nearest patch of `source` (exact search; both
/// (frames, cols) with the same cols; 0 means every result patch is a copy of a source patch).
/// `None` when either is shorter than `patch`, `patch` is 0 or the channel counts differ.
pub fn mean_nearest_patch_distance(
    result: MatrixRef<'_>,
    source: MatrixRef<'_>,
    patch: usize,
) -> Option<f64> {
    if patch == 0
        || result.rows() < patch
        || source.rows() < patch
        || result.cols() != source.cols()
    {
        return None;
    }
    if result.cols() == 0 {
        return Some(0.0);
    }
    let transform = ChannelTransform::new(source, None);
    let target = PatchSpace::new(result, patch, &transform);
    let source = PatchSpace::new(source, patch, &transform);
    let distances = nearest_distances(&target, &source, patch);
    Some(distances.iter().map(|&d| f64::from(d)).sum::<f64>() / distances.len() as f64)
}
