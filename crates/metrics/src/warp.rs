//! The source time each result frame shows, for the order metric (algorithms.md section 7): the
//! cheapest path through the frame-distance grid that advances the source by -2..=+2 frames per
//! result frame or jumps anywhere, a dynamic-time-warping path (Sakoe and Chiba, 1978) with the
//! free transitions of motion graphs (Kovar, Gleicher and Pighin, SIGGRAPH 2002).
//!
//! A path `k_0 .. k_{R-1}` costs `sum_t c(t, k_t) + sum_t step(k_t - k_{t-1})`, with
//! `step(+1) = 0` (playing on), `step(0) = step(+2) =` [`SPEED_STEP`] (slowed or sped up),
//! `step(-1) =` [`REVERSE_STEP`], `step(-2) = REVERSE_STEP + SPEED_STEP` and [`JUMP`] for any
//! other move (a cut). Unlike the nearest frame, the path stays on one repetition of a repeated
//! move instead of hopping between repetitions that look alike; unlike the global-diversity
//! tiling it follows reversed and re-timed material. Viterbi over the rows: O(R x S) time, one
//! byte per grid cell for the trace-back.

use crate::grid::DiagonalScan;

/// Cost of holding or skipping a source frame, body heights (RMS joint distance).
pub const SPEED_STEP: f64 = 0.004;
/// Cost of stepping one source frame back, body heights.
pub const REVERSE_STEP: f64 = 0.004;
/// Cost of a jump (any other move), body heights.
pub const JUMP: f64 = 0.25;

/// Source moves per result frame that the path can take without a jump, with their costs.
const STEPS: [(isize, f64); 5] = [
    (1, 0.0),
    (0, SPEED_STEP),
    (2, SPEED_STEP),
    (-1, REVERSE_STEP),
    (-2, REVERSE_STEP + SPEED_STEP),
];
/// Infinite cells on either side of a row: the largest step.
const PAD: usize = 2;
/// Choice code of a jump (the codes below it index [`STEPS`]).
const JUMPED: u8 = STEPS.len() as u8;

/// The time-warping path, filled row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeWarp {
    num_source: usize,
    /// Path cost ending at (t - 1, k), at index `k + PAD`, with [`PAD`] infinite cells on
    /// either side so every step reads inside; (num_source + 2 PAD,).
    previous: Vec<f64>,
    current: Vec<f64>,
    /// Per row, the choice code of every cell; (rows, num_source).
    choices: Vec<u8>,
    /// Per row, the cheapest cell (where jumps leave from).
    row_best: Vec<usize>,
}

impl TimeWarp {
    /// For a source of `num_source` frames.
    pub fn new(num_source: usize) -> TimeWarp {
        TimeWarp {
            num_source,
            previous: vec![f64::INFINITY; num_source + 2 * PAD],
            current: vec![f64::INFINITY; num_source + 2 * PAD],
            choices: Vec::new(),
            row_best: Vec::new(),
        }
    }

    /// Takes in the current row `t` of `scan`.
    pub fn row(&mut self, t: usize, scan: &DiagonalScan<'_>) {
        let costs = scan.costs();
        let s = self.num_source;
        let offset = self.choices.len();
        self.choices.resize(offset + s, JUMPED);
        let current = &mut self.current[PAD..PAD + s];
        if t == 0 {
            for (slot, &c) in current.iter_mut().zip(costs) {
                *slot = f64::from(c);
            }
        } else {
            let jump = self.previous[PAD + self.row_best[t - 1]] + JUMP;
            let choices = &mut self.choices[offset..offset + s];
            for (k, ((slot, choice), &here)) in
                current.iter_mut().zip(choices.iter_mut()).zip(costs).enumerate()
            {
                let (mut best, mut code) = (jump, JUMPED);
                for (index, &(step, cost)) in STEPS.iter().enumerate() {
                    // Padded index of k - step, always inside the row.
                    let candidate = self.previous[(k + PAD).wrapping_add_signed(-step)] + cost;
                    if candidate < best {
                        (best, code) = (candidate, index as u8);
                    }
                }
                *slot = best + f64::from(here);
                *choice = code;
            }
        }
        let best = (0..s).min_by(|&a, &b| current[a].total_cmp(&current[b]));
        self.row_best.push(best.unwrap_or(0));
        std::mem::swap(&mut self.previous, &mut self.current);
    }

    /// The matched source frame of every row scanned, traced back; (rows,). Empty before the
    /// first row or without source frames.
    pub fn path(&self) -> Vec<usize> {
        let rows = self.row_best.len();
        if rows == 0 || self.num_source == 0 {
            return Vec::new();
        }
        let mut path = vec![0; rows];
        let mut k = self.row_best[rows - 1];
        for t in (0..rows).rev() {
            path[t] = k;
            if t == 0 {
                break;
            }
            let choice = self.choices[t * self.num_source + k];
            k = match STEPS.get(usize::from(choice)) {
                Some(&(step, _)) => k.wrapping_add_signed(-step),
                None => self.row_best[t - 1],
            };
        }
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::DemoClips;

    /// A copy follows the diagonal, a reversed clip the anti-diagonal, a clip with a cut jumps
    /// once.
    #[test]
    fn path_follows_copies_reversals_and_cuts() {
        let demo = DemoClips::new();
        let features = |frames: &[usize]| demo.poses(frames);
        let source_frames: Vec<usize> = (200..500).collect();
        let source = features(&source_frames);
        let path_of = |frames: Vec<usize>| {
            let result = features(&frames.iter().map(|f| f + 200).collect::<Vec<_>>());
            let mut scan = DiagonalScan::new(&result, &source, &[1]);
            let mut warp = TimeWarp::new(source.num_frames());
            while let Some(t) = scan.advance() {
                warp.row(t, &scan);
            }
            (warp.path(), frames)
        };
        for frames in [
            (0..300).collect::<Vec<_>>(),
            (0..300).rev().collect(),
            (0..100).chain(200..300).collect(),
        ] {
            let (path, expected) = path_of(frames);
            assert_eq!(path, expected);
        }
    }
}
