//! Local and global diversity (GANimator, Li et al., SIGGRAPH 2022; algorithms.md section 7):
//! how far the result's short windows are from their nearest source windows, and how well the
//! result is tiled by long source segments.
//!
//! - Local: the mean over every result window of `n` frames (0.5 s) of its best window cost
//!   against the source (0 = copied, large = invented or broken).
//! - Global: the result is cut into consecutive pieces of at least `m` frames (1 s), each
//!   matched frame by frame to a contiguous source segment of the same length; the cheapest
//!   such tiling by dynamic programming, reported per frame. With
//!   `F(t, k)` = cheapest tiling of result frames `0..=t` whose last piece ends with source frame
//!   `k` and is at least `m` long, and `B(t) = min_k F(t, k)` (`B(-1) = 0`):
//!   `F(t, k) = min(F(t - 1, k - 1) + c(t, k), B(t - m) + m W(t - m + 1, k - m + 1, m))`;
//!   the metric is `B(R - 1) / R`. O(R x S) time, O(S) memory beside the scan.

use crate::grid::DiagonalScan;

/// Best window cost of every result window of `n` frames, filled row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalDiversity {
    n: usize,
    /// Per result start: min over source starts of W(i, k, n), body heights.
    best: Vec<f64>,
}

impl LocalDiversity {
    /// For result windows of `n` frames.
    pub fn new(n: usize) -> LocalDiversity {
        LocalDiversity { n, best: Vec::new() }
    }

    /// Takes in the current row of `scan` (which must serve windows of `n` frames).
    pub fn row(&mut self, scan: &DiagonalScan<'_>) {
        if let Some(costs) = scan.window_costs(self.n) {
            self.best.push(costs.iter().copied().fold(f64::INFINITY, f64::min));
        }
    }

    /// The mean best window cost, body heights; `None` without any window.
    pub fn mean(&self) -> Option<f64> {
        (!self.best.is_empty()).then(|| self.best.iter().sum::<f64>() / self.best.len() as f64)
    }
}

/// A fresh piece must beat continuing the current one by this much (body heights x frames),
/// so rounding noise on exact copies does not split them into many pieces.
const TIE: f64 = 1e-9;

/// The global-diversity dynamic programme, filled row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct GlobalDiversity {
    m: usize,
    /// F(t - 1, ·) and the pieces of its tiling; (num_source,).
    previous: Vec<(f64, u32)>,
    current: Vec<(f64, u32)>,
    /// B(t) and its pieces, for every row so far.
    complete: Vec<(f64, u32)>,
}

impl GlobalDiversity {
    /// For pieces of at least `m` frames against a source of `num_source` frames.
    pub fn new(m: usize, num_source: usize) -> GlobalDiversity {
        let empty = vec![(f64::INFINITY, 0); num_source];
        GlobalDiversity { m, previous: empty.clone(), current: empty, complete: Vec::new() }
    }

    /// Takes in the current row `t` of `scan` (which must serve windows of `m` frames).
    pub fn row(&mut self, t: usize, scan: &DiagonalScan<'_>) {
        let costs = scan.costs();
        let m = self.m;
        self.current.iter_mut().for_each(|f| *f = (f64::INFINITY, 0));
        for ((slot, &(cost, pieces)), &c) in
            self.current[1..].iter_mut().zip(&self.previous).zip(&costs[1..])
        {
            *slot = (cost + f64::from(c), pieces);
        }
        if let Some(windows) = scan.window_costs(m) {
            let base = if t + 1 == m { (0.0, 0) } else { self.complete[t - m] };
            for (start, &w) in windows.iter().enumerate() {
                let fresh = base.0 + m as f64 * w;
                let slot = &mut self.current[start + m - 1];
                if fresh < slot.0 - TIE {
                    *slot = (fresh, base.1 + 1);
                }
            }
        }
        let best = self
            .current
            .iter()
            .copied()
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        self.complete.push(best);
        std::mem::swap(&mut self.previous, &mut self.current);
    }

    /// (cost per result frame in body heights, number of pieces) of the cheapest tiling of
    /// every row scanned; `None` when no tiling exists (fewer than `m` rows or source frames).
    pub fn result(&self) -> Option<(f64, usize)> {
        let &(cost, pieces) = self.complete.last()?;
        cost.is_finite().then(|| (cost / self.complete.len() as f64, pieces as usize))
    }
}
