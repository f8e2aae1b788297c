//! The seam-carving baseline along time (Avidan and Shamir, Seam Carving for Content-Aware Image
//! Resizing, SIGGRAPH 2007, applied to whole frames of the feature matrix as in the thesis):
//! shrinking removes, one at a time, the frame of lowest energy; growing inserts, after each of
//! the lowest-energy frames, a frame halfway to the next one.
//!
//! The energy of frame t is the change around it, `||x_t - x_{t-1}|| + ||x_{t+1} - x_t||`
//! (L2 over channels, one-sided at the ends): calm frames go first. Removing frames speeds the
//! motion up where it was calm; this is the baseline's known weakness.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use crate::matrix::{MatrixRef, squared_distance};
use crate::timemap::TimeMap;

/// Settings of the seam-carving baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SeamConfig {
    /// Never remove the first or the last frame (when at least two frames remain).
    pub keep_ends: bool,
}

impl Default for SeamConfig {
    fn default() -> Self {
        SeamConfig { keep_ends: true }
    }
}

/// Total-order wrapper for f64 energies in a heap.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Energy(f64);
impl Eq for Energy {}
impl PartialOrd for Energy {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Energy {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Source times of the result of carving `source` (frames x channels) to `target_frames`.
pub fn frame_map(source: MatrixRef<'_>, target_frames: usize, config: &SeamConfig) -> TimeMap {
    let frames = source.rows();
    if frames == 0 || target_frames == 0 {
        return TimeMap::new(Vec::new());
    }
    if target_frames <= frames {
        remove(source, target_frames, config)
    } else {
        insert(source, target_frames)
    }
}

fn distance(source: MatrixRef<'_>, a: usize, b: usize) -> f64 {
    source.row_distance_squared(a, b).sqrt()
}

/// Energy of `frame` given its current neighbours (`None` at an end).
fn energy(
    source: MatrixRef<'_>,
    previous: Option<usize>,
    frame: usize,
    next: Option<usize>,
) -> f64 {
    let before = previous.map_or(0.0, |p| distance(source, p, frame));
    let after = next.map_or(0.0, |n| distance(source, frame, n));
    match (previous, next) {
        (Some(_), Some(_)) => before + after,
        // One-sided at the ends, doubled so ends are not removed merely for being ends.
        _ => 2.0 * (before + after),
    }
}

/// Greedy removal with a linked list of surviving frames and a heap with lazy invalidation:
/// O(S log S) for S source frames.
fn remove(source: MatrixRef<'_>, target_frames: usize, config: &SeamConfig) -> TimeMap {
    let frames = source.rows();
    let mut previous: Vec<Option<usize>> = (0..frames).map(|t| t.checked_sub(1)).collect();
    let mut next: Vec<Option<usize>> =
        (0..frames).map(|t| (t + 1 < frames).then_some(t + 1)).collect();
    let mut alive = vec![true; frames];
    let mut version = vec![0u32; frames];
    let mut heap = BinaryHeap::with_capacity(frames);
    for t in 0..frames {
        heap.push(Reverse((Energy(energy(source, previous[t], t, next[t])), t, 0u32)));
    }
    let mut remaining = frames;
    while remaining > target_frames {
        let Some(Reverse((_, t, stamp))) = heap.pop() else { break };
        if !alive[t] || stamp != version[t] {
            continue;
        }
        let is_end = previous[t].is_none() || next[t].is_none();
        if config.keep_ends && is_end && remaining > 2 {
            continue;
        }
        alive[t] = false;
        remaining -= 1;
        let (p, n) = (previous[t], next[t]);
        if let Some(p) = p {
            next[p] = n;
        }
        if let Some(n) = n {
            previous[n] = p;
        }
        for neighbour in [p, n].into_iter().flatten() {
            version[neighbour] += 1;
            let e = energy(source, previous[neighbour], neighbour, next[neighbour]);
            heap.push(Reverse((Energy(e), neighbour, version[neighbour])));
        }
    }
    TimeMap::new((0..frames).filter(|&t| alive[t]).map(|t| t as f64).collect())
}

/// Insertion in rounds: each round inserts, after each of the lowest-energy frames of the
/// current result (at most one per frame, never after the last), a frame halfway to the next.
fn insert(source: MatrixRef<'_>, target_frames: usize) -> TimeMap {
    let mut times: Vec<f64> = (0..source.rows()).map(|t| t as f64).collect();
    if times.len() == 1 {
        return TimeMap::new(vec![0.0; target_frames]);
    }
    while times.len() < target_frames {
        let current_map = TimeMap::new(times.clone());
        let current = current_map.apply(source);
        let view = match MatrixRef::new(&current, source.cols()) {
            Some(view) => view,
            None => break,
        };
        let len = times.len();
        let step = |a: usize, b: usize| squared_distance(view.row(a), view.row(b)).sqrt();
        let mut order: Vec<(f64, usize)> = (0..len - 1)
            .map(|i| {
                let before = if i > 0 { step(i - 1, i) } else { 0.0 };
                (before + step(i, i + 1), i)
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let count = (target_frames - len).min(len - 1);
        let mut chosen = vec![false; len];
        for &(_, i) in order.iter().take(count) {
            chosen[i] = true;
        }
        let mut grown = Vec::with_capacity(len + count);
        for i in 0..len {
            grown.push(times[i]);
            if chosen[i] {
                grown.push(0.5 * (times[i] + times[i + 1]));
            }
        }
        times = grown;
    }
    TimeMap::new(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One channel: still for frames 0..10, then moving fast for 10..20.
    fn still_then_fast() -> Vec<f32> {
        (0..20).map(|t| if t < 10 { 0.0 } else { (t - 9) as f32 * 5.0 }).collect()
    }

    #[test]
    fn removal_takes_calm_frames_first_and_keeps_order_and_ends() {
        let data = still_then_fast();
        let source = MatrixRef::new(&data, 1).unwrap();
        let map = frame_map(source, 12, &SeamConfig::default());
        assert_eq!(map.len(), 12);
        assert_eq!(map.times()[0], 0.0);
        assert_eq!(*map.times().last().unwrap(), 19.0);
        assert!(map.times().windows(2).all(|w| w[1] > w[0]));
        // Eight frames were removed, all from the still part.
        let kept_still = map.times().iter().filter(|&&t| t < 10.0).count();
        assert_eq!(kept_still, 2, "{:?}", map.times());
    }

    #[test]
    fn insertion_goes_to_calm_frames_and_reaches_any_length() {
        let data: Vec<f32> =
            (0..20).map(|t| if t < 10 { t as f32 * 0.1 } else { t as f32 * 5.0 }).collect();
        let source = MatrixRef::new(&data, 1).unwrap();
        let map = frame_map(source, 25, &SeamConfig::default());
        assert_eq!(map.len(), 25);
        let inserted: Vec<f64> = map.times().iter().copied().filter(|t| t.fract() != 0.0).collect();
        assert_eq!(inserted.len(), 5);
        assert!(inserted.iter().all(|&t| t < 10.0), "{inserted:?}");
        for target in [39, 40, 100, 200] {
            let map = frame_map(source, target, &SeamConfig::default());
            assert_eq!(map.len(), target);
            assert!(map.times().windows(2).all(|w| w[1] >= w[0]));
        }
    }

    #[test]
    fn degenerate_inputs_give_exact_lengths() {
        let one = [1.0f32, 2.0];
        let source = MatrixRef::new(&one, 2).unwrap();
        assert_eq!(frame_map(source, 4, &SeamConfig::default()).times(), &[0.0; 4]);
        assert_eq!(frame_map(source, 1, &SeamConfig::default()).len(), 1);
        let data = still_then_fast();
        let source = MatrixRef::new(&data, 1).unwrap();
        assert_eq!(frame_map(source, 1, &SeamConfig::default()).len(), 1);
        assert_eq!(frame_map(source, 2, &SeamConfig::default()).times(), &[0.0, 19.0]);
    }
}
