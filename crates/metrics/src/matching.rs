//! Coverage (GANimator, Li et al., SIGGRAPH 2022; algorithms.md section 7): for every source
//! window of `n` frames its best window in the result, and how often each distinctive source
//! window appears in the result as a near-copy.
//!
//! Appearances of a source window k: the result starts `i` with `W(i, k, n)` below the intact
//! threshold, counted greedily in time order, a new appearance at least `n` frames after the
//! start of the previous one (appearances do not overlap).

use crate::grid::DiagonalScan;

/// One distinctive source window followed through the scan.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tracked {
    /// Source start frame (comparison rate).
    start: usize,
    /// Appearances counted so far.
    appearances: usize,
    /// Result start frame from which the next appearance may be counted.
    next_free: usize,
}

/// Best matches of the source's `n`-frame windows, filled row by row from a scan.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowMatches {
    n: usize,
    intact_threshold: f64,
    /// Per source start k: min over result starts of W(i, k, n); (num_source - n + 1,).
    source_best: Vec<f64>,
    /// Result windows seen so far.
    result_windows: usize,
    tracked: Vec<Tracked>,
}

impl WindowMatches {
    /// Matches of `n`-frame windows between a result of `num_result` and a source of
    /// `num_source` frames; `distinctive` lists source window starts whose near-copies (cost
    /// below `intact_threshold`, body heights) are counted.
    pub fn new(
        n: usize,
        num_source: usize,
        distinctive: &[usize],
        intact_threshold: f64,
    ) -> WindowMatches {
        let windows = (num_source + 1).saturating_sub(n);
        WindowMatches {
            n,
            intact_threshold,
            source_best: vec![f64::INFINITY; windows],
            result_windows: 0,
            tracked: distinctive
                .iter()
                .filter(|&&start| start < windows)
                .map(|&start| Tracked { start, appearances: 0, next_free: 0 })
                .collect(),
        }
    }

    /// Takes in the current row of `scan` (which must serve windows of `n` frames).
    pub fn row(&mut self, scan: &DiagonalScan<'_>) {
        let Some(costs) = scan.window_costs(self.n) else { return };
        let result_start = self.result_windows;
        self.result_windows += 1;
        for (&w, source) in costs.iter().zip(&mut self.source_best) {
            *source = source.min(w);
        }
        for tracked in &mut self.tracked {
            if costs[tracked.start] < self.intact_threshold && result_start >= tracked.next_free {
                tracked.appearances += 1;
                tracked.next_free = result_start + self.n;
            }
        }
    }

    /// Per source start: the cost of its best result window, body heights.
    pub fn source_best(&self) -> &[f64] {
        &self.source_best
    }

    /// (source start, appearances) of every distinctive window, in the order given.
    pub fn appearances(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.tracked.iter().map(|t| (t.start, t.appearances))
    }

    /// The source frames of the windows whose best result window costs `threshold` or more,
    /// as merged frame ranges in source order (a window starting at k spans k..k + n): the
    /// parts of the source the result leaves out, at the comparison rate.
    pub fn uncovered(&self, threshold: f64) -> Vec<std::ops::Range<usize>> {
        let mut spans: Vec<std::ops::Range<usize>> = Vec::new();
        for (k, _) in self.source_best.iter().enumerate().filter(|&(_, &c)| c >= threshold) {
            match spans.last_mut() {
                Some(last) if k <= last.end => last.end = k + self.n,
                _ => spans.push(k..k + self.n),
            }
        }
        spans
    }

    /// Share of the source windows at `starts` (all windows when `None`) whose best result
    /// window costs less than `threshold`; `None` when there are none.
    pub fn coverage(&self, starts: Option<&[usize]>, threshold: f64) -> Option<f64> {
        let covered = |k: &usize| self.source_best.get(*k).is_some_and(|&c| c < threshold);
        let (hits, total) = match starts {
            Some(starts) => (starts.iter().filter(|k| covered(k)).count(), starts.len()),
            None => {
                let hits = self.source_best.iter().filter(|&&c| c < threshold).count();
                (hits, self.source_best.len())
            }
        };
        (total > 0).then(|| hits as f64 / total as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncovered_windows_merge_into_the_source_spans_they_cover() {
        let mut matches = WindowMatches::new(3, 12, &[], 0.01);
        // Ten windows of 3 frames over 12 frames: 2, 3 and 4 touch, 8 stands alone.
        let costs = [0.0, 0.0, 0.5, 0.5, 0.2, 0.0, 0.0, 0.0, 0.9, 0.0];
        matches.source_best = costs.to_vec();
        assert_eq!(matches.uncovered(0.1), vec![2..7, 8..11]);
        assert_eq!(matches.uncovered(0.3), vec![2..6, 8..11]);
        assert!(matches.uncovered(1.0).is_empty());
        assert_eq!(matches.coverage(None, 0.1), Some(0.6));
    }
}
