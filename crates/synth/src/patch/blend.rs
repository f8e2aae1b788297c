//! The blending step of patch-based synthesis (GenMM, Li et al. 2023): every output frame is the
//! average of the frames that the overlapping chosen source patches put there, and its source time
//! is the average of those frames' source positions; its anchor is the source frame that the patch
//! centred on it puts there (a map with sharp jumps, which centres the band search).

use rayon::prelude::*;

use crate::matrix::MatrixRef;

/// Output rows per parallel chunk.
const CHUNK_ROWS: usize = 64;

/// A target rebuilt from its chosen patches.
#[derive(Debug)]
pub(crate) struct Blended {
    /// (frames, cols), row-major.
    pub(crate) frames: Vec<f32>,
    /// (frames,): mean source frame over the patches covering each frame (level source frames).
    pub(crate) times: Vec<f64>,
    /// (frames,): source frame given by the patch centred on each frame (clamped at the ends).
    pub(crate) anchors: Vec<f64>,
}

/// Rebuilds a target of `frames` frames from `chosen` (the source patch start of each of the
/// `frames - patch + 1` target patches) over `source` (level frames x cols).
pub(crate) fn blend(
    source: MatrixRef<'_>,
    chosen: &[usize],
    patch: usize,
    frames: usize,
) -> Blended {
    let cols = source.cols();
    let mut out = vec![0.0f32; frames * cols];
    let mut times = vec![0.0f64; frames];
    let fill = |first: usize, rows: &mut [f32], row_times: &mut [f64]| {
        for (offset, time) in row_times.iter_mut().enumerate() {
            let frame = first + offset;
            let row = &mut rows[offset * cols..(offset + 1) * cols];
            // Target patches i with i <= frame < i + patch.
            let (lo, hi) = (frame.saturating_sub(patch - 1), frame.min(chosen.len() - 1));
            let mut time_sum = 0.0f64;
            for (i, &start) in chosen.iter().enumerate().take(hi + 1).skip(lo) {
                let source_frame = start + frame - i;
                time_sum += source_frame as f64;
                for (o, &x) in row.iter_mut().zip(source.row(source_frame)) {
                    *o += x;
                }
            }
            let votes = (hi + 1 - lo) as f32;
            row.iter_mut().for_each(|o| *o /= votes);
            *time = time_sum / f64::from(votes);
        }
    };
    let row_chunk = (CHUNK_ROWS * cols).max(1);
    out.par_chunks_mut(row_chunk)
        .zip(times.par_chunks_mut(CHUNK_ROWS))
        .enumerate()
        .for_each(|(chunk, (rows, row_times))| fill(chunk * CHUNK_ROWS, rows, row_times));
    let half = (patch - 1) / 2;
    let anchors = (0..frames)
        .map(|frame| {
            let i = frame.saturating_sub(half).min(chosen.len() - 1);
            (chosen[i] + frame - i) as f64
        })
        .collect();
    Blended { frames: out, times, anchors }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averages_overlapping_patches() {
        // Source frames 0..6 with value = frame index; patches of 3 frames.
        let data: Vec<f32> = (0..6).map(|t| t as f32).collect();
        let source = MatrixRef::new(&data, 1).unwrap();
        // Target of 4 frames = 2 patches: starts 0 and 3 (a jump).
        let blended = blend(source, &[0, 3], 3, 4);
        // Frame 0: only patch 0 (0); frame 1: patch 0 (1) and patch 1 (3); frame 2: 2 and 4;
        // frame 3: only patch 1 (5).
        assert_eq!(blended.frames, vec![0.0, 2.0, 3.0, 5.0]);
        assert_eq!(blended.times, vec![0.0, 2.0, 3.0, 5.0]);
        // Frame 1 is centred in patch 0 (source 1), frame 2 in patch 1 (source 4).
        assert_eq!(blended.anchors, vec![0.0, 1.0, 4.0, 5.0]);
    }
}
