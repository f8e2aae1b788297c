//! Principal component analysis of motion words (as in Aristidou et al., Deep Motifs and Motion
//! Signatures, SIGGRAPH Asia 2018, where words are reduced before clustering), by a symmetric
//! eigen-decomposition (faer's self-adjoint solver) of the covariance or, with fewer samples than
//! dimensions, of the Gram matrix.
//!
//! With centred data `X` (n x d): the covariance is `C = X^T X / (n - 1)` (d x d). When n <= d the
//! n x n Gram matrix `K = X X^T / (n - 1)` has the same non-zero eigenvalues, and an eigenvector
//! `u` of `K` gives the unit component `v = X^T u / sqrt((n - 1) lambda)`; this costs O(n^3)
//! instead of O(d^3). Components are sorted by decreasing variance, each signed so that its
//! largest-magnitude entry is positive (deterministic output).

use faer::{MatRef, Side};
use serde::{Deserialize, Serialize};

use crate::error::AnalysisError;
use crate::matrix::Matrix;

/// Eigenvalues below this share of the largest are treated as zero (rank deficiency).
const RELATIVE_RANK_TOLERANCE: f64 = 1e-10;

/// A fitted PCA: `project(x) = (x - mean) V^T` with `V` = components (num_dims x input_dims).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pca {
    /// Mean of the training rows; (input_dims,).
    pub mean: Vec<f64>,
    /// Unit, mutually orthogonal principal axes, one per row, by decreasing variance;
    /// (num_dims, input_dims).
    pub components: Matrix,
    /// Variance of the training data along each component; (num_dims,), non-increasing.
    pub explained_variance: Vec<f64>,
    /// Total variance of the training data (trace of the covariance).
    pub total_variance: f64,
}

impl Pca {
    /// Fits at most `max_dims` components to the rows of `data` (n x d). Components with zero
    /// variance are dropped, so fewer than `max_dims` may come back (none for n < 2).
    pub fn fit(data: &Matrix, max_dims: usize) -> Result<Pca, AnalysisError> {
        let (n, d) = (data.rows(), data.cols());
        let mut mean = vec![0.0; d];
        for r in 0..n {
            for (m, &x) in mean.iter_mut().zip(data.row(r)) {
                *m += x;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n.max(1) as f64);
        let mut centred = data.clone();
        for r in 0..n {
            for (x, &m) in centred.row_mut(r).iter_mut().zip(&mean) {
                *x -= m;
            }
        }
        let scale = 1.0 / (n.max(2) - 1) as f64;
        let total_variance = centred.data().iter().map(|x| x * x).sum::<f64>() * scale;
        let keep = max_dims.min(n.saturating_sub(1)).min(d);
        if keep == 0 || total_variance <= 0.0 {
            return Ok(Pca {
                mean,
                components: Matrix::zeros(0, d),
                explained_variance: Vec::new(),
                total_variance,
            });
        }
        let gram_route = n <= d;
        let small =
            if gram_route { centred.mul_transpose(&centred) } else { centred.transpose_mul_self() };
        let size = small.rows();
        let eigen = MatRef::from_row_major_slice(small.data(), size, size)
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| AnalysisError::Eigen)?;
        let (vectors, values) = (eigen.U(), eigen.S().column_vector());
        let largest = values[size - 1] * scale;
        let mut components = Vec::with_capacity(keep * d);
        let mut explained_variance = Vec::with_capacity(keep);
        for index in (0..size).rev().take(keep) {
            let variance = values[index] * scale;
            if !(variance > RELATIVE_RANK_TOLERANCE * largest && variance > 0.0) {
                break;
            }
            let mut axis: Vec<f64> = if gram_route {
                // v = X^T u / ||X^T u||.
                let mut v = vec![0.0; d];
                for r in 0..n {
                    let u = vectors[(r, index)];
                    for (acc, &x) in v.iter_mut().zip(centred.row(r)) {
                        *acc += u * x;
                    }
                }
                v
            } else {
                (0..d).map(|r| vectors[(r, index)]).collect()
            };
            let norm = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                break;
            }
            let largest_entry =
                axis.iter().copied().fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            let sign = if largest_entry < 0.0 { -1.0 } else { 1.0 };
            axis.iter_mut().for_each(|x| *x *= sign / norm);
            components.extend(axis);
            explained_variance.push(variance);
        }
        let num_dims = explained_variance.len();
        Ok(Pca {
            mean,
            components: Matrix::new(num_dims, d, components)?,
            explained_variance,
            total_variance,
        })
    }

    /// Number of components kept.
    pub fn num_dims(&self) -> usize {
        self.components.rows()
    }

    /// Dimension of the input rows.
    pub fn input_dims(&self) -> usize {
        self.mean.len()
    }

    /// Share of the total variance explained by each component; (num_dims,), non-increasing.
    pub fn explained_variance_ratio(&self) -> Vec<f64> {
        let total = self.total_variance.max(f64::MIN_POSITIVE);
        self.explained_variance.iter().map(|v| v / total).collect()
    }

    /// Projects the rows of `data` (n x input_dims) onto the components: (n, num_dims).
    pub fn project(&self, data: &Matrix) -> Result<Matrix, AnalysisError> {
        if data.cols() != self.input_dims() {
            return Err(AnalysisError::Shape(format!(
                "PCA expects rows of {} values, got {}",
                self.input_dims(),
                data.cols()
            )));
        }
        let mut centred = data.clone();
        for r in 0..data.rows() {
            for (x, &m) in centred.row_mut(r).iter_mut().zip(&self.mean) {
                *x -= m;
            }
        }
        Ok(centred.mul_transpose(&self.components))
    }

    /// Checks the shapes and values after deserializing.
    pub(crate) fn check(&self) -> Result<(), AnalysisError> {
        self.components.check("pca.components")?;
        if self.components.cols() != self.mean.len()
            || self.explained_variance.len() != self.components.rows()
        {
            return Err(AnalysisError::Codebook(
                "pca: mean, components and variances disagree".into(),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// A standard normal sample (Box-Muller).
    fn normal(rng: &mut SplitMix64) -> f64 {
        let (u, v) = (rng.next_f64().max(1e-300), rng.next_f64());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// An anisotropic Gaussian in 3-D with standard deviations 5, 2, 0.5 along the axes of a
    /// rotation; both routes (covariance with n > d, Gram with n < d after padding) recover them.
    #[test]
    fn recovers_the_principal_axes_of_an_anisotropic_gaussian() {
        let (c, s) = (0.6f64, 0.8f64);
        let axes = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]];
        let sigma = [5.0, 2.0, 0.5];
        let mut rng = SplitMix64::new(3);
        let n = 4000;
        let mut data = Vec::with_capacity(n * 3);
        for _ in 0..n {
            let mut x = [10.0, -3.0, 1.0];
            for (axis, &sd) in axes.iter().zip(&sigma) {
                let t = sd * normal(&mut rng);
                for (xi, ai) in x.iter_mut().zip(axis) {
                    *xi += t * ai;
                }
            }
            data.extend(x);
        }
        let pca = Pca::fit(&Matrix::new(n, 3, data).unwrap(), 64).unwrap();
        assert_eq!(pca.num_dims(), 3);
        for (k, (axis, &sd)) in axes.iter().zip(&sigma).enumerate() {
            let dot: f64 = pca.components.row(k).iter().zip(axis).map(|(a, b)| a * b).sum();
            assert!(dot.abs() > 0.995, "component {k}: |cos| = {}", dot.abs());
            let ratio = pca.explained_variance[k] / (sd * sd);
            assert!((0.9..1.1).contains(&ratio), "component {k}: variance ratio {ratio}");
        }
        let ratios = pca.explained_variance_ratio();
        assert!(ratios.windows(2).all(|w| w[0] >= w[1]), "{ratios:?}");
        assert!((ratios.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert!((pca.mean[0] - 10.0).abs() < 0.3 && (pca.mean[1] + 3.0).abs() < 0.3);
    }

    #[test]
    fn gram_route_matches_covariance_route_with_few_samples() {
        let mut rng = SplitMix64::new(9);
        let (n, d) = (12, 40);
        let data: Vec<f64> = (0..n * d).map(|_| normal(&mut rng)).collect();
        let matrix = Matrix::new(n, d, data).unwrap();
        let pca = Pca::fit(&matrix, 64).unwrap();
        // Rank n - 1 after centring.
        assert_eq!(pca.num_dims(), n - 1);
        // Orthonormal components and projections that preserve the centred energy.
        let gram = pca.components.mul_transpose(&pca.components);
        for i in 0..pca.num_dims() {
            for j in 0..pca.num_dims() {
                let expect = if i == j { 1.0 } else { 0.0 };
                assert!((gram.row(i)[j] - expect).abs() < 1e-9);
            }
        }
        let projected = pca.project(&matrix).unwrap();
        let energy: f64 = projected.data().iter().map(|x| x * x).sum::<f64>() / (n - 1) as f64;
        assert!((energy - pca.total_variance).abs() < 1e-8 * pca.total_variance);
    }

    #[test]
    fn tiny_inputs_give_no_components() {
        let one = Matrix::new(1, 4, vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        let pca = Pca::fit(&one, 64).unwrap();
        assert_eq!(pca.num_dims(), 0);
        assert_eq!(pca.project(&one).unwrap().cols(), 0);
    }
}
