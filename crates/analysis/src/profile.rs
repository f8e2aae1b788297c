//! The matrix profile of a clip's motion words (Yeh et al., Matrix Profile I, ICDM 2016): for
//! every word, the distance to its nearest neighbour among the words that do not overlap it in
//! time (an exclusion zone of one word), i.e. how far its nearest repeat elsewhere in the clip
//! is. The pairwise distances come from matrix products, a block of rows at a time, so memory
//! stays at about [`BLOCK_ENTRIES`] distances however long the clip (a 55-minute clip at 30 fps
//! has 20 000 words: 3.2 GB for the whole matrix, 32 MB per block).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

use crate::matrix::Matrix;

/// Distances held at once by [`nearest_repeat`] (rows per block times words).
pub const BLOCK_ENTRIES: usize = 1 << 22;

/// Distance (Euclidean, in the rows' space) from every row of `words` (n x dims) to its nearest
/// row `j` with `|starts[i] - starts[j]| >= exclusion`; (n,). `None` where no word lies outside
/// the exclusion zone. Squared distances are `|a|^2 + |b|^2 - 2 <a, b>`, clamped at 0.
pub fn nearest_repeat(words: &Matrix, starts: &[usize], exclusion: usize) -> Vec<Option<f64>> {
    let (n, dims) = (words.rows(), words.cols());
    let norms = words.row_norms_squared();
    let block = (BLOCK_ENTRIES / n.max(1)).clamp(1, n.max(1));
    let mut products = vec![0.0f64; block.min(n) * n];
    let mut out = Vec::with_capacity(n);
    for first in (0..n).step_by(block) {
        let rows = block.min(n - first);
        let products = &mut products[..rows * n];
        if dims > 0 {
            matmul(
                MatMut::from_row_major_slice_mut(products, rows, n),
                Accum::Replace,
                MatRef::from_row_major_slice(
                    &words.data()[first * dims..(first + rows) * dims],
                    rows,
                    dims,
                ),
                MatRef::from_row_major_slice(words.data(), n, dims).transpose(),
                1.0f64,
                Par::rayon(0),
            );
        } else {
            products.fill(0.0);
        }
        for (r, row) in products.chunks_exact(n).enumerate() {
            let i = first + r;
            let nearest = row
                .iter()
                .zip(&norms)
                .zip(starts)
                .filter(|&(_, &s)| s.abs_diff(starts[i]) >= exclusion)
                .map(|((&p, &norm), _)| (norms[i] + norm - 2.0 * p).max(0.0))
                .min_by(f64::total_cmp)
                .map(f64::sqrt);
            out.push(nearest);
        }
    }
    out
}

/// `(x - mean) / std` of every value; all zeros when the spread is (nearly) zero.
pub fn standardize(values: &[f64]) -> Vec<f64> {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    let std = variance.sqrt();
    if std <= 1e-12 * mean.abs().max(1.0) {
        return vec![0.0; values.len()];
    }
    values.iter().map(|v| (v - mean) / std).collect()
}

/// The `fraction` quantile (0..=1) of `values` by nearest rank; `None` when empty.
pub fn quantile(values: &[f64], fraction: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((sorted.len() - 1) as f64 * fraction.clamp(0.0, 1.0)).round() as usize;
    Some(sorted[rank])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_repeat_skips_the_exclusion_zone() {
        // Words 0 and 2 repeat; word 1 is between them and unlike both.
        let words = Matrix::new(3, 1, vec![0.0, 5.0, 0.1]).unwrap();
        let profile = nearest_repeat(&words, &[0, 10, 20], 10);
        assert!((profile[0].unwrap() - 0.1).abs() < 1e-9);
        assert!((profile[1].unwrap() - 4.9).abs() < 1e-9);
        // With a zone of 15 frames, word 1 has no neighbour outside it.
        let profile = nearest_repeat(&words, &[0, 10, 20], 15);
        assert_eq!(profile[1], None);
    }

    #[test]
    fn blocks_give_the_distances_of_the_whole_matrix() {
        // More words than one block holds (BLOCK_ENTRIES / n rows per block).
        let n = 2100;
        let data: Vec<f64> = (0..n * 3).map(|i| ((i * 7919) % 1000) as f64 * 0.01).collect();
        let words = Matrix::new(n, 3, data).unwrap();
        let starts: Vec<usize> = (0..n).map(|i| i * 5).collect();
        let profile = nearest_repeat(&words, &starts, 20);
        let full = words.squared_distances(&words);
        for i in [0, 1, 997, 1998, 2099] {
            let expected = (0..n)
                .filter(|&j| starts[j].abs_diff(starts[i]) >= 20)
                .map(|j| full.row(i)[j])
                .min_by(f64::total_cmp)
                .map(f64::sqrt)
                .unwrap();
            assert!((profile[i].unwrap() - expected).abs() < 1e-9, "word {i}");
        }
        assert!(nearest_repeat(&Matrix::zeros(0, 3), &[], 1).is_empty());
    }

    #[test]
    fn standardize_and_quantile() {
        let z = standardize(&[1.0, 2.0, 3.0]);
        assert!((z[0] + z[2]).abs() < 1e-12 && z[1].abs() < 1e-12 && z[2] > 1.2);
        assert_eq!(standardize(&[4.0, 4.0]), vec![0.0, 0.0]);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), Some(2.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
