//! k-means clustering of motion words into motifs (Aristidou et al., Deep Motifs and Motion
//! Signatures, SIGGRAPH Asia 2018): k-means++ seeding (Arthur & Vassilvitskii, SODA 2007) from a
//! seeded generator, then Lloyd iterations whose point-to-centroid distances are one matrix
//! product, `||x||^2 + ||c||^2 - 2 X C^T`.
//!
//! Several restarts with seeds drawn from the given one; the run with the lowest inertia wins.
//! An emptied cluster is re-seeded with the point furthest from its centroid.

use serde::{Deserialize, Serialize};

use crate::error::{AnalysisError, config_error};
use crate::matrix::Matrix;
use crate::rng::SplitMix64;

/// Settings of k-means.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KMeansConfig {
    /// At most this many Lloyd iterations per run (>= 1); a run stops earlier when no point
    /// changes cluster.
    pub max_iterations: usize,
    /// Independent k-means++ starts (>= 1); the lowest inertia wins.
    pub restarts: usize,
}

impl Default for KMeansConfig {
    fn default() -> Self {
        KMeansConfig { max_iterations: 100, restarts: 3 }
    }
}

impl KMeansConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if self.max_iterations == 0 {
            return Err(config_error("kmeans.max_iterations", "must be at least 1"));
        }
        if self.restarts == 0 {
            return Err(config_error("kmeans.restarts", "must be at least 1"));
        }
        Ok(())
    }
}

/// The result of k-means.
#[derive(Clone, Debug, PartialEq)]
pub struct KMeans {
    /// Cluster centres, one per row; (k, dims).
    pub centroids: Matrix,
    /// Cluster of every point; (num_points,), values < k.
    pub assignments: Vec<u32>,
    /// Sum of squared distances of the points to their centroids.
    pub inertia: f64,
    /// Lloyd iterations of the winning run.
    pub iterations: usize,
}

/// The nearest centroid of every row of `data` and the squared distance to it; (rows,) each.
/// `centroids` must have at least one row and as many columns as `data`.
pub fn assign(data: &Matrix, centroids: &Matrix) -> (Vec<u32>, Vec<f64>) {
    let distances = data.squared_distances(centroids);
    (0..data.rows())
        .map(|i| {
            let row = distances.row(i);
            let (best, &value) =
                row.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
            (best as u32, value)
        })
        .unzip()
}

/// Clusters the rows of `data` (n x dims) into `k` clusters; `k` is clamped to 1..=n. Fails only
/// for an empty `data` or a bad config. Deterministic for a given seed.
pub fn kmeans(
    data: &Matrix,
    k: usize,
    config: &KMeansConfig,
    seed: u64,
) -> Result<KMeans, AnalysisError> {
    config.validate()?;
    let n = data.rows();
    if n == 0 {
        return Err(AnalysisError::Shape("k-means needs at least one point".into()));
    }
    let k = k.clamp(1, n);
    let mut seeds = SplitMix64::new(seed);
    let mut best: Option<KMeans> = None;
    for _ in 0..config.restarts {
        let mut rng = SplitMix64::new(seeds.next_u64());
        let run = lloyd(data, plus_plus(data, k, &mut rng), config.max_iterations);
        if best.as_ref().is_none_or(|b| run.inertia < b.inertia) {
            best = Some(run);
        }
    }
    best.ok_or_else(|| AnalysisError::Shape("k-means made no run".into()))
}

/// k-means++ seeding: the first centre uniformly, each next one with probability proportional to
/// the squared distance to the nearest centre chosen so far.
fn plus_plus(data: &Matrix, k: usize, rng: &mut SplitMix64) -> Matrix {
    let (n, dims) = (data.rows(), data.cols());
    let mut centroids = Matrix::zeros(k, dims);
    let squared = |i: usize, j: usize| -> f64 {
        data.row(i).iter().zip(data.row(j)).map(|(a, b)| (a - b) * (a - b)).sum()
    };
    let first = rng.index(n);
    centroids.row_mut(0).copy_from_slice(data.row(first));
    let mut nearest: Vec<f64> = (0..n).map(|i| squared(i, first)).collect();
    for c in 1..k {
        let total: f64 = nearest.iter().sum();
        let pick = if total > 0.0 {
            let mut target = rng.next_f64() * total;
            let mut pick = n - 1;
            for (i, &d) in nearest.iter().enumerate() {
                if target < d {
                    pick = i;
                    break;
                }
                target -= d;
            }
            pick
        } else {
            rng.index(n)
        };
        centroids.row_mut(c).copy_from_slice(data.row(pick));
        for (i, value) in nearest.iter_mut().enumerate() {
            *value = value.min(squared(i, pick));
        }
    }
    centroids
}

/// Lloyd iterations from `centroids` until no point moves or `max_iterations` pass.
fn lloyd(data: &Matrix, mut centroids: Matrix, max_iterations: usize) -> KMeans {
    let (n, dims, k) = (data.rows(), data.cols(), centroids.rows());
    let mut assignments = vec![u32::MAX; n];
    let mut iterations = 0;
    let mut inertia = 0.0;
    for _ in 0..max_iterations {
        iterations += 1;
        let (new, distances) = assign(data, &centroids);
        inertia = distances.iter().sum();
        let changed = new != assignments;
        assignments = new;
        if !changed {
            break;
        }
        let mut sums = Matrix::zeros(k, dims);
        let mut counts = vec![0usize; k];
        for (i, &a) in assignments.iter().enumerate() {
            counts[a as usize] += 1;
            for (s, &x) in sums.row_mut(a as usize).iter_mut().zip(data.row(i)) {
                *s += x;
            }
        }
        let mut taken = vec![false; n];
        for (c, &count) in counts.iter().enumerate() {
            if count > 0 {
                let inverse = 1.0 / count as f64;
                for (dst, &s) in centroids.row_mut(c).iter_mut().zip(sums.row(c)) {
                    *dst = s * inverse;
                }
            } else {
                // Re-seed an empty cluster with the point furthest from its centroid.
                let far = (0..n)
                    .filter(|&i| !taken[i])
                    .max_by(|&a, &b| distances[a].total_cmp(&distances[b]))
                    .unwrap_or(0);
                taken[far] = true;
                centroids.row_mut(c).copy_from_slice(data.row(far));
            }
        }
    }
    KMeans { centroids, assignments, inertia, iterations }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four tight blobs at the corners of a square (spread 0.05, distance 10), 50 points each.
    fn blobs(seed: u64) -> (Matrix, Vec<usize>) {
        let centres = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]];
        let mut rng = SplitMix64::new(seed);
        let (mut data, mut truth) = (Vec::new(), Vec::new());
        for i in 0..200 {
            let c = i % 4;
            data.push(centres[c][0] + 0.1 * (rng.next_f64() - 0.5));
            data.push(centres[c][1] + 0.1 * (rng.next_f64() - 0.5));
            truth.push(c);
        }
        (Matrix::new(200, 2, data).unwrap(), truth)
    }

    #[test]
    fn recovers_well_separated_clusters() {
        let (data, truth) = blobs(1);
        let result = kmeans(&data, 4, &KMeansConfig::default(), 42).unwrap();
        // Same partition up to relabelling: points share a cluster iff they share a blob.
        for i in 0..200 {
            for j in 0..200 {
                let same = result.assignments[i] == result.assignments[j];
                assert_eq!(same, truth[i] == truth[j], "points {i} and {j}");
            }
        }
        assert!(result.inertia < 200.0 * 0.01, "inertia {}", result.inertia);
        for c in 0..4 {
            let row = result.centroids.row(c);
            assert!(row.iter().all(|&x| x.abs() < 0.1 || (x - 10.0).abs() < 0.1), "{row:?}");
        }
    }

    #[test]
    fn deterministic_for_a_seed() {
        let (data, _) = blobs(2);
        let config = KMeansConfig { restarts: 2, ..KMeansConfig::default() };
        let a = kmeans(&data, 7, &config, 5).unwrap();
        let b = kmeans(&data, 7, &config, 5).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn clamps_k_to_the_number_of_points() {
        let data = Matrix::new(3, 1, vec![0.0, 1.0, 5.0]).unwrap();
        let result = kmeans(&data, 10, &KMeansConfig::default(), 0).unwrap();
        assert_eq!(result.centroids.rows(), 3);
        assert_eq!(result.inertia, 0.0);
        let one = kmeans(&data, 0, &KMeansConfig::default(), 0).unwrap();
        assert_eq!(one.centroids.rows(), 1);
        assert!(kmeans(&Matrix::zeros(0, 1), 2, &KMeansConfig::default(), 0).is_err());
        // Identical points: k-means++ falls back to uniform picks and nothing breaks.
        let same = Matrix::new(4, 2, vec![1.0; 8]).unwrap();
        assert_eq!(kmeans(&same, 3, &KMeansConfig::default(), 0).unwrap().inertia, 0.0);
    }
}
