//! The coarse-to-fine pyramids of patch-based synthesis (GenMM, Li et al. 2023): level lengths for
//! source and target, linear resampling in time, and the order-keeping or noisy initialization.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::matrix::MatrixRef;

/// Frame counts of one pyramid level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LevelSize {
    pub(crate) source: usize,
    pub(crate) target: usize,
}

/// Level lengths from coarse to fine for a source of `source` frames and a target of `target`
/// frames: the finest level is (source, target); each coarser level is `ratio` times the next;
/// the coarsest source level is the first at or below `coarsest_patches * patch` frames (one level
/// when the source is already that short). Every level is clamped to at least `patch` frames,
/// which is what lets shrinking to N < S / 5 work.
pub(crate) fn level_sizes(
    source: usize,
    target: usize,
    patch: usize,
    ratio: f64,
    coarsest_patches: f64,
) -> Vec<LevelSize> {
    let coarsest = coarsest_patches * patch as f64;
    let levels = if source as f64 > coarsest {
        1 + ((source as f64 / coarsest).ln() / (1.0 / ratio).ln()).floor() as usize
    } else {
        1
    };
    (0..levels)
        .map(|level| {
            let scale = ratio.powi((levels - 1 - level) as i32);
            let size = |frames: usize| {
                if level + 1 == levels {
                    frames
                } else {
                    ((frames as f64 * scale).round() as usize).max(patch).min(frames)
                }
            };
            LevelSize { source: size(source), target: size(target) }
        })
        .collect()
}

/// The time, in frames of a length-`from` sequence, of frame `index` of the same span sampled with
/// `to` frames (first and last frames aligned; 0 when either has one frame).
pub(crate) fn scaled_time(index: usize, from: usize, to: usize) -> f64 {
    if from <= 1 || to <= 1 { 0.0 } else { index as f64 * (from - 1) as f64 / (to - 1) as f64 }
}

/// `matrix` linearly resampled in time to `rows` rows (first and last rows aligned); shape
/// (rows, matrix.cols()), row-major.
pub(crate) fn resample_rows(matrix: MatrixRef<'_>, rows: usize) -> Vec<f32> {
    let cols = matrix.cols();
    let mut out = vec![0.0f32; rows * cols];
    if cols == 0 || matrix.rows() == 0 {
        return out;
    }
    for (index, row) in out.chunks_exact_mut(cols).enumerate() {
        matrix.interpolate_into(scaled_time(index, matrix.rows(), rows), row);
    }
    out
}

/// A per-frame source-time map (level source frames) resampled to `frames` target frames and
/// rescaled from a source level of `from_source` frames to one of `to_source` frames.
pub(crate) fn upsample_times(
    times: &[f64],
    frames: usize,
    from_source: usize,
    to_source: usize,
) -> Vec<f64> {
    if times.is_empty() {
        return vec![0.0; frames];
    }
    let scale =
        if from_source <= 1 { 0.0 } else { (to_source - 1) as f64 / (from_source - 1) as f64 };
    (0..frames)
        .map(|index| {
            let time = scaled_time(index, times.len(), frames);
            let lower = (time.floor() as usize).min(times.len().saturating_sub(1));
            let upper = (lower + 1).min(times.len() - 1);
            let weight = time - lower as f64;
            (times[lower] + (times[upper] - times[lower]) * weight) * scale
        })
        .collect()
}

/// Like [`upsample_times`] but taking the nearest frame instead of interpolating, so jumps stay
/// sharp (for the band search's anchors).
pub(crate) fn upsample_anchors(
    anchors: &[f64],
    frames: usize,
    from_source: usize,
    to_source: usize,
) -> Vec<f64> {
    if anchors.is_empty() {
        return vec![0.0; frames];
    }
    let scale =
        if from_source <= 1 { 0.0 } else { (to_source - 1) as f64 / (from_source - 1) as f64 };
    (0..frames)
        .map(|index| {
            let nearest = scaled_time(index, anchors.len(), frames).round() as usize;
            let offset = scaled_time(index, anchors.len(), frames) - nearest as f64;
            (anchors[nearest.min(anchors.len() - 1)] + offset) * scale
        })
        .collect()
}

/// The source pyramid from coarse to fine: the finest level is `source` itself; each coarser level
/// is the next finer one resampled (a cascade, which low-passes a little at each step).
pub(crate) fn source_pyramid(source: MatrixRef<'_>, sizes: &[LevelSize]) -> Vec<Vec<f32>> {
    let mut levels = vec![source.data().to_vec()];
    for size in sizes.iter().rev().skip(1) {
        let finer = MatrixRef::new(levels.last().map_or(&[][..], Vec::as_slice), source.cols());
        let coarser = finer.map_or_else(Vec::new, |finer| resample_rows(finer, size.source));
        levels.push(coarser);
    }
    levels.reverse();
    levels
}

/// Adds seeded Gaussian noise to `init` (rows x cols, row-major): standard deviation `scale` times
/// each channel's standard deviation over the rows of `reference` (same cols). The same seed gives
/// the same noise, bit for bit.
pub(crate) fn add_noise(init: &mut [f32], reference: MatrixRef<'_>, scale: f32, seed: u64) {
    let cols = reference.cols();
    if cols == 0 || reference.rows() == 0 || scale == 0.0 {
        return;
    }
    let rows = reference.rows() as f64;
    let std: Vec<f32> = (0..cols)
        .map(|c| {
            let mean =
                (0..reference.rows()).map(|r| f64::from(reference.row(r)[c])).sum::<f64>() / rows;
            let var = (0..reference.rows())
                .map(|r| (f64::from(reference.row(r)[c]) - mean).powi(2))
                .sum::<f64>()
                / rows;
            var.sqrt() as f32 * scale
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for row in init.chunks_exact_mut(cols) {
        for (value, &sigma) in row.iter_mut().zip(&std) {
            *value += sigma * standard_normal(&mut rng);
        }
    }
}

/// One standard normal sample (Box-Muller).
fn standard_normal(rng: &mut ChaCha8Rng) -> f32 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_sizes_follow_the_ratio_and_clamp_to_the_patch() {
        let sizes = level_sizes(274, 548, 11, 0.75, 5.0);
        assert_eq!(sizes.len(), 6);
        assert_eq!(sizes[5], LevelSize { source: 274, target: 548 });
        assert_eq!(sizes[0], LevelSize { source: 65, target: 130 });
        let shrink = level_sizes(1000, 30, 11, 0.75, 5.0);
        assert!(shrink.iter().all(|s| s.target >= 11 && s.source >= 11));
        assert_eq!(shrink.last().unwrap().target, 30);
        assert_eq!(
            level_sizes(40, 400, 11, 0.75, 5.0),
            vec![LevelSize { source: 40, target: 400 }]
        );
    }

    #[test]
    fn resampling_aligns_ends_and_times_rescale() {
        let data = [0.0f32, 1.0, 2.0, 3.0];
        let out = resample_rows(MatrixRef::new(&data, 1).unwrap(), 7);
        assert_eq!(out, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
        let times = upsample_times(&[0.0, 2.0, 4.0], 5, 5, 9);
        assert_eq!(times, vec![0.0, 2.0, 4.0, 6.0, 8.0]);
    }

    #[test]
    fn noise_is_seeded() {
        let reference: Vec<f32> = (0..20).map(|i| (i as f32).sin()).collect();
        let reference = MatrixRef::new(&reference, 2).unwrap();
        let noisy = |seed| {
            let mut init = vec![0.0f32; 8];
            add_noise(&mut init, reference, 1.0, seed);
            init
        };
        assert_eq!(noisy(3), noisy(3));
        assert_ne!(noisy(3), noisy(4));
    }
}
