//! Nearest-patch search of patch-based synthesis (GenMM, Li et al. 2023) with the completeness
//! term, computed as a matrix product of frames and summed along diagonals.
//!
//! A patch is `p` consecutive frames flattened (`p * cols` values). The inner product of target
//! patch `i` and source patch `j` is the sum of the frame inner products `G[i + k][j + k]`,
//! k < p, where `G = T S^T` is the (target frames x source frames) Gram matrix: one GEMM with an
//! inner dimension of `cols` instead of `p * cols` (p = 11 times fewer flops than a product of
//! flattened patches), then p slice additions per computed distance. Squared distances are
//! `||x||^2 + ||y||^2 - 2 x.y`, divided by `d = p * cols`, with the norms from frame norms.
//!
//! The work is cut into blocks of consecutive target patches, each against the range of source
//! patches its candidates span, so no full distance matrix is ever formed unless it is small.
//! Two passes: the first finds for every source patch `j` the smallest distance over the target
//! patches that saw it (`min_i' D(i', j)`; in band mode only over the target patches whose band
//! holds `j`, an approximation); the second picks for every target patch the source patch
//! minimizing `D(i, j) / (alpha + min_i' D(i', j))`. Distances are kept between the passes when
//! they fit in [`STORE_LIMIT`] values and computed again otherwise.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

use crate::matrix::MatrixRef;

/// Most distances (f32) kept between the two passes (64 Mi values, 256 MiB).
pub(crate) const STORE_LIMIT: usize = 1 << 26;
/// Gram-block budget for exact search, in f32 values (16 MiB per block).
const GRAM_BLOCK_VALUES: usize = 1 << 22;
/// Target patches per block in band mode.
const BAND_BLOCK: usize = 128;

/// A matrix prepared for search: channels centred on the source's means and scaled by the square
/// root of their weights, with the squared norm of every patch.
#[derive(Debug)]
pub(crate) struct PatchSpace {
    /// (frames, cols), row-major.
    frames: Vec<f32>,
    cols: usize,
    /// (frames - patch + 1,): squared L2 norm of each flattened patch.
    norms: Vec<f32>,
}

/// Per-channel offset and scale applied before searching.
#[derive(Debug)]
pub(crate) struct ChannelTransform {
    mean: Vec<f32>,
    scale: Vec<f32>,
}

impl ChannelTransform {
    /// Centres on the per-channel mean of `source` and scales by `sqrt(weight)` (1 without weights).
    pub(crate) fn new(source: MatrixRef<'_>, weights: Option<&[f32]>) -> ChannelTransform {
        let (rows, cols) = (source.rows(), source.cols());
        let mut sum = vec![0.0f64; cols];
        for r in 0..rows {
            for (s, &x) in sum.iter_mut().zip(source.row(r)) {
                *s += f64::from(x);
            }
        }
        let mean = sum.iter().map(|s| (s / rows.max(1) as f64) as f32).collect();
        let scale = match weights {
            Some(w) => w.iter().map(|w| w.sqrt()).collect(),
            None => vec![1.0; cols],
        };
        ChannelTransform { mean, scale }
    }
}

impl PatchSpace {
    /// Prepares `matrix` (frames x cols) for patches of `patch` frames (needs frames >= patch).
    pub(crate) fn new(matrix: MatrixRef<'_>, patch: usize, transform: &ChannelTransform) -> Self {
        let cols = matrix.cols();
        let mut frames = matrix.data().to_vec();
        let mut frame_norms = Vec::with_capacity(matrix.rows());
        for row in frames.chunks_exact_mut(cols.max(1)) {
            let mut norm = 0.0f64;
            for ((x, m), s) in row.iter_mut().zip(&transform.mean).zip(&transform.scale) {
                *x = (*x - m) * s;
                norm += f64::from(*x) * f64::from(*x);
            }
            frame_norms.push(norm);
        }
        let count = matrix.rows() + 1 - patch;
        let mut norms = Vec::with_capacity(count);
        let mut window: f64 = frame_norms[..patch].iter().sum();
        for i in 0..count {
            if i > 0 {
                window += frame_norms[i + patch - 1] - frame_norms[i - 1];
            }
            norms.push(window.max(0.0) as f32);
        }
        PatchSpace { frames, cols, norms }
    }

    /// Number of patches.
    pub(crate) fn patches(&self) -> usize {
        self.norms.len()
    }
}

/// Candidate source patches of every target patch: `lo[i]..lo[i] + width`.
#[derive(Debug)]
pub(crate) struct Candidates {
    lo: Vec<usize>,
    width: usize,
}

impl Candidates {
    /// Every source patch for each of `targets` target patches.
    pub(crate) fn exact(targets: usize, sources: usize) -> Candidates {
        Candidates { lo: vec![0; targets], width: sources }
    }

    /// The `2 * radius + 1` source patches around each expected start (shifted inside the source
    /// at its ends); `expected` holds one fractional source patch start per target patch.
    pub(crate) fn band(expected: &[f64], sources: usize, radius: usize) -> Candidates {
        let width = (2 * radius + 1).min(sources);
        let last = (sources - width) as f64;
        let lo = expected.iter().map(|&e| (e.round() - radius as f64).clamp(0.0, last) as usize);
        Candidates { lo: lo.collect(), width }
    }

    /// Number of (target, source) pairs searched.
    pub(crate) fn pairs(&self) -> usize {
        self.lo.len() * self.width
    }
}

/// Consecutive target patches `start..start + len` whose candidates lie in `src_lo..src_hi`.
#[derive(Clone, Copy, Debug)]
struct Block {
    start: usize,
    len: usize,
    src_lo: usize,
    src_hi: usize,
}

/// Groups target patches into blocks: at most `max_len` patches and a source span of at most
/// `max_span` patches (a single patch's span is always allowed).
fn blocks(candidates: &Candidates, max_len: usize, max_span: usize) -> Vec<Block> {
    let mut out = Vec::new();
    let width = candidates.width;
    for (i, &lo) in candidates.lo.iter().enumerate() {
        if let Some(block) = out.last_mut().filter(|b: &&mut Block| {
            b.len < max_len && b.src_hi.max(lo + width) - b.src_lo.min(lo) <= max_span
        }) {
            block.len += 1;
            block.src_lo = block.src_lo.min(lo);
            block.src_hi = block.src_hi.max(lo + width);
        } else {
            out.push(Block { start: i, len: 1, src_lo: lo, src_hi: lo + width });
        }
    }
    out
}

/// Blocks for a search: exact rows sized to the Gram budget, band rows of [`BAND_BLOCK`].
fn plan(candidates: &Candidates, patch: usize, sources: usize) -> Vec<Block> {
    if candidates.width == sources {
        let rows = (GRAM_BLOCK_VALUES / (sources + patch)).clamp(16, 512);
        blocks(candidates, rows, sources)
    } else {
        blocks(candidates, BAND_BLOCK, candidates.width + 2 * BAND_BLOCK)
    }
}

/// Writes into `out` (block.len x width, row-major) the distances `||x_i - y_j||^2 / d` of the
/// block's target patches to their candidates.
fn block_distances(
    target: &PatchSpace,
    source: &PatchSpace,
    candidates: &Candidates,
    patch: usize,
    block: Block,
    out: &mut [f32],
) {
    let cols = target.cols;
    let width = candidates.width;
    let (rows, span) = (block.len + patch - 1, block.src_hi - block.src_lo + patch - 1);
    let mut gram = vec![0.0f32; rows * span];
    if cols > 0 {
        let lhs = &target.frames[block.start * cols..(block.start + rows) * cols];
        let rhs = &source.frames[block.src_lo * cols..(block.src_lo + span) * cols];
        matmul(
            MatMut::from_row_major_slice_mut(&mut gram, rows, span),
            Accum::Replace,
            MatRef::from_row_major_slice(lhs, rows, cols),
            MatRef::from_row_major_slice(rhs, span, cols).transpose(),
            1.0f32,
            Par::Seq,
        );
    }
    let inverse_dim = 1.0 / (patch * cols.max(1)) as f32;
    for (a, row) in out.chunks_exact_mut(width).enumerate() {
        let i = block.start + a;
        let lo = candidates.lo[i];
        let offset = lo - block.src_lo;
        row.fill(0.0);
        for k in 0..patch {
            let start = (a + k) * span + offset + k;
            for (acc, &g) in row.iter_mut().zip(&gram[start..start + width]) {
                *acc += g;
            }
        }
        let target_norm = target.norms[i];
        for (value, &source_norm) in row.iter_mut().zip(&source.norms[lo..lo + width]) {
            *value = ((target_norm + source_norm - 2.0 * *value) * inverse_dim).max(0.0);
        }
    }
}

/// Elementwise minimum over the block's rows, placed at `lo[i] - block.src_lo`.
fn column_minima(candidates: &Candidates, block: Block, distances: &[f32]) -> Vec<f32> {
    let mut minima = vec![f32::INFINITY; block.src_hi - block.src_lo];
    for (a, row) in distances.chunks_exact(candidates.width).enumerate() {
        let offset = candidates.lo[block.start + a] - block.src_lo;
        for (m, &d) in minima[offset..offset + row.len()].iter_mut().zip(row) {
            *m = m.min(d);
        }
    }
    minima
}

/// The chosen source patch of every target patch, with its plain distance `D(i, j)`.
#[derive(Debug)]
pub(crate) struct Matches {
    /// (target patches,): the chosen source patch start.
    pub(crate) source: Vec<usize>,
    /// (target patches,): `||x_i - y_j||^2 / d` of the chosen pair.
    pub(crate) distance: Vec<f32>,
}

/// For each row, the candidate minimizing `D / (alpha + minima[j])` (first on ties).
fn choose(
    candidates: &Candidates,
    block: Block,
    distances: &[f32],
    minima: &[f32],
    alpha: f32,
) -> Vec<(usize, f32)> {
    let mut scores = vec![0.0f32; candidates.width];
    let rows = distances.chunks_exact(candidates.width).enumerate();
    rows.map(|(a, row)| {
        let lo = candidates.lo[block.start + a];
        // The scores first, then their least and its first place: each pass vectorizes, which
        // the running argmin did not (*measured here*, user time, median of 5: ballet content 2x
        // 0.58 -> 0.48 s, patch 0.5x 0.44 -> 0.36 s; same choices, first on ties).
        for (score, (&d, &m)) in scores.iter_mut().zip(row.iter().zip(&minima[lo..])) {
            *score = d / (alpha + m);
        }
        match least(&scores) {
            Some(least) => {
                let c = scores.iter().position(|&s| s == least).unwrap_or(0);
                (lo + c, row[c])
            }
            None => (lo, f32::INFINITY),
        }
    })
    .collect()
}

/// The least of `values` below infinity (NaN skipped), `None` where there is none; min is
/// exact, so the order the lanes take it in does not change it.
fn least(values: &[f32]) -> Option<f32> {
    const LANES: usize = 8;
    let mut lanes = [f32::INFINITY; LANES];
    let chunks = values.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, &v) in lanes.iter_mut().zip(chunk) {
            *lane = lane.min(v);
        }
    }
    let least = lanes.iter().chain(rest).copied().fold(f32::INFINITY, f32::min);
    (least < f32::INFINITY).then_some(least)
}

/// Nearest source patch of every target patch under the completeness-normalized distance.
pub(crate) fn nearest(
    target: &PatchSpace,
    source: &PatchSpace,
    patch: usize,
    candidates: &Candidates,
    alpha: f32,
) -> Matches {
    let plan = plan(candidates, patch, source.patches());
    let width = candidates.width;
    let store = candidates.pairs() <= STORE_LIMIT;
    let mut stored = vec![0.0f32; if store { candidates.pairs() } else { 0 }];
    let partial: Vec<Vec<f32>> = if store {
        let mut chunks = Vec::with_capacity(plan.len());
        let mut rest = stored.as_mut_slice();
        for block in &plan {
            let (chunk, tail) = rest.split_at_mut(block.len * width);
            chunks.push(chunk);
            rest = tail;
        }
        (plan.par_iter().zip(chunks.into_par_iter()))
            .map(|(&block, chunk)| {
                block_distances(target, source, candidates, patch, block, chunk);
                column_minima(candidates, block, chunk)
            })
            .collect()
    } else {
        plan.par_iter()
            .map(|&block| {
                let mut buffer = vec![0.0f32; block.len * width];
                block_distances(target, source, candidates, patch, block, &mut buffer);
                column_minima(candidates, block, &buffer)
            })
            .collect()
    };
    let mut minima = vec![f32::INFINITY; source.patches()];
    for (block, part) in plan.iter().zip(&partial) {
        for (m, &p) in minima[block.src_lo..block.src_hi].iter_mut().zip(part) {
            *m = m.min(p);
        }
    }
    let chosen: Vec<Vec<(usize, f32)>> = plan
        .par_iter()
        .map(|&block| {
            if store {
                let offset = block.start * width;
                let distances = &stored[offset..offset + block.len * width];
                choose(candidates, block, distances, &minima, alpha)
            } else {
                let mut buffer = vec![0.0f32; block.len * width];
                block_distances(target, source, candidates, patch, block, &mut buffer);
                choose(candidates, block, &buffer, &minima, alpha)
            }
        })
        .collect();
    let (source, distance) = chosen.into_iter().flatten().unzip();
    Matches { source, distance }
}

/// For every target patch, the plain distance `min_j ||x_i - y_j||^2 / d` to its nearest source
/// patch (exact search, no completeness term); shape (target patches,).
pub(crate) fn nearest_distances(
    target: &PatchSpace,
    source: &PatchSpace,
    patch: usize,
) -> Vec<f32> {
    let candidates = Candidates::exact(target.patches(), source.patches());
    let plan = plan(&candidates, patch, source.patches());
    let minima: Vec<Vec<f32>> = plan
        .par_iter()
        .map(|&block| {
            let mut buffer = vec![0.0f32; block.len * candidates.width];
            block_distances(target, source, &candidates, patch, block, &mut buffer);
            let rows = buffer.chunks_exact(candidates.width);
            rows.map(|row| row.iter().copied().fold(f32::INFINITY, f32::min)).collect()
        })
        .collect();
    minima.concat()
}

/// The plain distance `||x_i - y_j||^2 / d` of target patch `i` and source patch `j`.
pub(crate) fn pair_distance(
    target: &PatchSpace,
    source: &PatchSpace,
    patch: usize,
    i: usize,
    j: usize,
) -> f32 {
    let cols = target.cols;
    let a = &target.frames[i * cols..(i + patch) * cols];
    let b = &source.frames[j * cols..(j + patch) * cols];
    let sum: f64 = a.iter().zip(b).map(|(&x, &y)| f64::from(x - y).powi(2)).sum();
    (sum / (patch * cols.max(1)) as f64) as f32
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Every candidate distance, (target patches, width), through the blocked Gram path.
    fn all_distances(t: &PatchSpace, s: &PatchSpace, patch: usize, c: &Candidates) -> Vec<f32> {
        let mut out = vec![0.0f32; c.pairs()];
        for block in plan(c, patch, s.patches()) {
            let start = block.start * c.width;
            block_distances(t, s, c, patch, block, &mut out[start..start + block.len * c.width]);
        }
        out
    }

    #[test]
    fn gram_diagonal_distances_match_direct_ones_in_exact_and_band_blocks() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (cols, patch) = (5, 11);
        let target: Vec<f32> = (0..600 * cols).map(|_| rng.random_range(-1.0..1.0)).collect();
        let source: Vec<f32> = (0..300 * cols).map(|_| rng.random_range(-1.0..1.0)).collect();
        let (target, source) =
            (MatrixRef::new(&target, cols).unwrap(), MatrixRef::new(&source, cols).unwrap());
        let transform = ChannelTransform::new(source, None);
        let t = PatchSpace::new(target, patch, &transform);
        let s = PatchSpace::new(source, patch, &transform);
        // Expected starts with jumps, so band blocks split.
        let expected: Vec<f64> =
            (0..t.patches()).map(|i| ((i * 7) % 290) as f64 + (i / 100) as f64).collect();
        for candidates in [
            Candidates::exact(t.patches(), s.patches()),
            Candidates::band(&expected, s.patches(), 6),
        ] {
            let distances = all_distances(&t, &s, patch, &candidates);
            for (i, row) in distances.chunks_exact(candidates.width).enumerate() {
                for (c, &d) in row.iter().enumerate() {
                    let direct = pair_distance(&t, &s, patch, i, candidates.lo[i] + c);
                    assert!((d - direct).abs() < 1e-4, "({i}, {c}): {d} vs {direct}");
                }
            }
        }
        assert!(plan(&Candidates::band(&expected, s.patches(), 6), patch, s.patches()).len() > 5);
    }

    #[test]
    fn completeness_prefers_unused_source_patches() {
        // Two target patches, both nearest to source patch 0; source patch 1 is a little further
        // from the second. With a small alpha the completeness term sends one of them to 1.
        let data = [0.0f32, 0.0, 0.0, 0.1, 0.0, 0.0];
        let source = MatrixRef::new(&[0.0f32, 0.0, 0.3], 1).unwrap();
        let target = MatrixRef::new(&data[..4], 1).unwrap();
        let transform = ChannelTransform::new(source, None);
        let (t, s) =
            (PatchSpace::new(target, 2, &transform), PatchSpace::new(source, 2, &transform));
        let exact = Candidates::exact(t.patches(), s.patches());
        let plain = nearest(&t, &s, 2, &exact, 1e6);
        assert_eq!(plain.source, vec![0, 0, 0]);
        let complete = nearest(&t, &s, 2, &exact, 1e-3);
        assert!(complete.source.contains(&1), "{:?}", complete.source);
    }

    #[test]
    fn choose_takes_the_first_least_score_of_each_row() {
        // The running argmin it replaced, for reference: first on ties, NaN skipped.
        let reference = |row: &[f32], minima: &[f32], lo: usize, alpha: f32| {
            let mut best = (lo, f32::INFINITY, f32::INFINITY);
            for (c, (&d, &m)) in row.iter().zip(&minima[lo..]).enumerate() {
                let score = d / (alpha + m);
                if score < best.2 {
                    best = (lo + c, d, score);
                }
            }
            (best.0, best.1)
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (rows, width, sources) = (40, 21, 60);
        let candidates = Candidates {
            lo: (0..rows).map(|_| rng.random_range(0..=sources - width)).collect(),
            width,
        };
        // Few distinct values, so that rows tie; a NaN and a row of infinities.
        let mut distances: Vec<f32> =
            (0..rows * width).map(|_| rng.random_range(0..4) as f32).collect();
        distances[5] = f32::NAN;
        distances[width..2 * width].fill(f32::INFINITY);
        let minima: Vec<f32> = (0..sources).map(|_| rng.random_range(0..3) as f32).collect();
        let block = Block { start: 0, len: rows, src_lo: 0, src_hi: sources };
        let chosen = choose(&candidates, block, &distances, &minima, 0.5);
        for (a, row) in distances.chunks_exact(width).enumerate() {
            let want = reference(row, &minima, candidates.lo[a], 0.5);
            assert_eq!(chosen[a].0, want.0, "row {a}");
            assert_eq!(chosen[a].1.to_bits(), want.1.to_bits(), "row {a}");
        }
        assert_eq!(chosen[1], (candidates.lo[1], f32::INFINITY));
        assert_eq!(least(&[3.0, f32::NAN, 2.0, 2.0]), Some(2.0));
        assert_eq!(least(&[f32::NAN, f32::INFINITY]), None);
        assert_eq!(least(&[]), None);
    }
}
