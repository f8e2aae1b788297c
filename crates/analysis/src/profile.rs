//! The matrix profile of a clip's motion words (Yeh et al., Matrix Profile I, ICDM 2016): for
//! every word, the distance to its nearest neighbour among the words that do not overlap it in
//! time (an exclusion zone of one word), i.e. how far its nearest repeat elsewhere in the clip
//! is. All pairwise distances come from one matrix product.

use crate::matrix::Matrix;

/// Distance (Euclidean, in the rows' space) from every row of `words` (n x dims) to its nearest
/// row `j` with `|starts[i] - starts[j]| >= exclusion`; (n,). `None` where no word lies outside
/// the exclusion zone.
pub fn nearest_repeat(words: &Matrix, starts: &[usize], exclusion: usize) -> Vec<Option<f64>> {
    let distances = words.squared_distances(words);
    (0..words.rows())
        .map(|i| {
            distances
                .row(i)
                .iter()
                .zip(starts)
                .filter(|&(_, &s)| s.abs_diff(starts[i]) >= exclusion)
                .map(|(&d, _)| d)
                .min_by(f64::total_cmp)
                .map(f64::sqrt)
        })
        .collect()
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
    fn standardize_and_quantile() {
        let z = standardize(&[1.0, 2.0, 3.0]);
        assert!((z[0] + z[2]).abs() < 1e-12 && z[1].abs() < 1e-12 && z[2] > 1.2);
        assert_eq!(standardize(&[4.0, 4.0]), vec![0.0, 0.0]);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), Some(2.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
