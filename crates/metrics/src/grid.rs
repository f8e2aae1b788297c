//! Window costs on the frame-distance grid of a result R against its source S (GANimator, Li et
//! al., SIGGRAPH 2022; algorithms.md section 7), by prefix sums along the grid's diagonals,
//! scanned one result frame (one row) at a time.
//!
//! `c(t, s) = ||R_t - S_s||` ([`frame_distance`]); `P(t, s) = c(t, s) + P(t - 1, s - 1)` (0
//! outside the grid) sums a diagonal up to `(t, s)`; the window cost
//! `W(i, k, n) = (1 / n) * sum over u < n of c(i + u, k + u)` is
//! `(P(i + n - 1, k + n - 1) - P(i - 1, k - 1)) / n`. The scan keeps the last `max_window + 1`
//! rows of P (f64, so long diagonals lose no precision), never the R x S matrix or a 3-D
//! tensor: memory is O(max_window x S) and time O(R x S x (dims + window lengths)), whatever
//! the clip lengths. The window costs of every length asked for at construction are computed
//! once per row and shared by all the metrics that read them.

use crate::pose::{PoseFeatures, frame_distance};

/// A row-by-row scan of the frame-distance grid; row t is result frame t.
#[derive(Debug)]
pub struct DiagonalScan<'a> {
    result: &'a PoseFeatures,
    source: &'a PoseFeatures,
    /// Rows of P kept: the longest window plus one.
    history: usize,
    /// (history, num_source) ring buffer of prefix rows; row t lives at `t % history`.
    prefix: Vec<f64>,
    /// c(t, ·) of the current row; (num_source,).
    costs: Vec<f32>,
    /// The window lengths served, and per length the window costs ending on the current row.
    windows: Vec<(usize, Vec<f64>)>,
    /// The current row, `None` before the first [`DiagonalScan::advance`].
    row: Option<usize>,
}

impl<'a> DiagonalScan<'a> {
    /// A scan of `result` (rows) against `source` (columns) that serves the window costs of
    /// the given `lengths` (frames, each at least 1; duplicates are served once).
    pub fn new(
        result: &'a PoseFeatures,
        source: &'a PoseFeatures,
        lengths: &[usize],
    ) -> DiagonalScan<'a> {
        let mut windows: Vec<(usize, Vec<f64>)> = Vec::new();
        for &n in lengths {
            assert!(n > 0, "window lengths must be at least 1 frame");
            if !windows.iter().any(|(m, _)| *m == n) {
                windows.push((n, Vec::new()));
            }
        }
        let max_window = windows.iter().map(|(n, _)| *n).max().unwrap_or(1);
        let history = max_window + 1;
        let columns = source.num_frames();
        DiagonalScan {
            result,
            source,
            history,
            prefix: vec![0.0; history * columns],
            costs: vec![0.0; columns],
            windows,
            row: None,
        }
    }

    /// Result frames (rows).
    pub fn num_rows(&self) -> usize {
        self.result.num_frames()
    }

    /// Source frames (columns).
    pub fn num_columns(&self) -> usize {
        self.source.num_frames()
    }

    /// Moves to the next row and computes its distances and prefix sums; returns the row, or
    /// `None` when every row has been scanned.
    pub fn advance(&mut self) -> Option<usize> {
        let t = self.row.map_or(0, |r| r + 1);
        if t >= self.num_rows() {
            return None;
        }
        let columns = self.num_columns();
        let frame = self.result.frame(t);
        for (s, cost) in self.costs.iter_mut().enumerate() {
            *cost = frame_distance(frame, self.source.frame(s));
        }
        let current = (t % self.history) * columns;
        if t == 0 {
            for (p, &c) in self.prefix[..columns].iter_mut().zip(&self.costs) {
                *p = f64::from(c);
            }
        } else {
            let previous = ((t - 1) % self.history) * columns;
            self.prefix[current] = f64::from(self.costs[0]);
            for s in 1..columns {
                self.prefix[current + s] = self.prefix[previous + s - 1] + f64::from(self.costs[s]);
            }
        }
        self.row = Some(t);
        let mut windows = std::mem::take(&mut self.windows);
        for (n, out) in &mut windows {
            self.fill_window_costs(*n, out);
        }
        self.windows = windows;
        Some(t)
    }

    /// c(t, ·) of the current row: (num_columns,), body heights.
    pub fn costs(&self) -> &[f32] {
        &self.costs
    }

    /// The costs `W(t - n + 1, k, n)` of the windows of `n` frames that end on the current row
    /// t, for every source start `k` in `0..=num_columns - n`, body heights; `None` when the row
    /// or the source is shorter than `n`. Panics if `n` was not among the lengths given to
    /// [`DiagonalScan::new`].
    pub fn window_costs(&self, n: usize) -> Option<&[f64]> {
        let (_, costs) = self
            .windows
            .iter()
            .find(|(m, _)| *m == n)
            .unwrap_or_else(|| panic!("window length {n} was not requested from the scan"));
        (!costs.is_empty()).then_some(costs.as_slice())
    }

    fn fill_window_costs(&self, n: usize, out: &mut Vec<f64>) {
        out.clear();
        let columns = self.num_columns();
        let Some(t) = self.row else { return };
        if t + 1 < n || columns < n {
            return;
        }
        let current = &self.prefix[(t % self.history) * columns..][..columns];
        let scale = 1.0 / n as f64;
        if t < n {
            out.extend(current[n - 1..].iter().map(|p| p * scale));
        } else {
            let before = &self.prefix[((t - n) % self.history) * columns..][..columns];
            out.push(current[n - 1] * scale);
            out.extend(current[n..].iter().zip(before).map(|(p, q)| (p - q) * scale));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::DemoClips;

    /// The running window costs equal the direct sums along the diagonals.
    #[test]
    fn window_costs_match_direct_sums() {
        let demo = DemoClips::new();
        let source_frames: Vec<usize> = (100..160).collect();
        let result_frames: Vec<usize> = (0..40).map(|i| 300 + (i * 7) % 50).collect();
        let features = |frames: &[usize]| demo.poses(frames);
        let (source, result) = (features(&source_frames), features(&result_frames));
        let n = 9;
        let mut scan = DiagonalScan::new(&result, &source, &[12, n, 12]);
        while let Some(t) = scan.advance() {
            let out = scan.window_costs(n).unwrap_or_default();
            let valid = !out.is_empty();
            assert_eq!(valid, t + 1 >= n);
            for (k, &w) in out.iter().enumerate() {
                let i = t + 1 - n;
                let direct: f64 = (0..n)
                    .map(|u| f64::from(frame_distance(result.frame(i + u), source.frame(k + u))))
                    .sum::<f64>()
                    / n as f64;
                assert!((w - direct).abs() < 1e-6, "({i}, {k}): {w} vs {direct}");
            }
            assert_eq!(out.len(), if valid { 60 - n + 1 } else { 0 });
        }
    }
}
