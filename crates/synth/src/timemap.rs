//! A retiming result expressed as source times: output frame `i` shows the source at fractional
//! frame `times[i]` (interpolated between neighbouring source frames).

use serde::{Deserialize, Serialize};

use crate::matrix::MatrixRef;

/// Source time (in source frames, fractional) of every output frame; shape (num_output_frames,).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeMap {
    times: Vec<f64>,
}

impl TimeMap {
    /// Wraps a list of source times; non-finite times are replaced by 0 and negatives clamped.
    pub fn new(mut times: Vec<f64>) -> TimeMap {
        for t in &mut times {
            if !t.is_finite() || *t < 0.0 {
                *t = 0.0;
            }
        }
        TimeMap { times }
    }

    /// The source times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Number of output frames.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there are no output frames.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The output matrix: every output row interpolated from `source` at its time;
    /// shape (len, source.cols()), row-major.
    pub fn apply(&self, source: MatrixRef<'_>) -> Vec<f32> {
        let cols = source.cols();
        let mut out = vec![0.0f32; self.times.len() * cols];
        if cols == 0 {
            return out;
        }
        for (row, &time) in out.chunks_exact_mut(cols).zip(&self.times) {
            source.interpolate_into(time, row);
        }
        out
    }

    /// Number of output frames whose source time is the same as, or earlier than, the previous
    /// output frame's (0 for an order-keeping result without repeats).
    pub fn backward_steps(&self) -> usize {
        self.times.windows(2).filter(|w| w[1] <= w[0]).count()
    }
}

/// The motion that plays `motion` at the map's source times: whole-number times copy the source
/// frame exactly; fractional times slerp rotations and interpolate translations between the
/// neighbouring frames. Same skeleton and frame time as `motion`.
pub fn apply_to_motion(
    map: &TimeMap,
    motion: &mosum_motion::Motion,
) -> Result<mosum_motion::Motion, mosum_motion::MotionError> {
    motion.from_fn(map.len(), |frame, rotations, translations| {
        mosum_motion::resample::sample(motion, map.times()[frame], rotations, translations)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn applies_fractional_times() {
        let data = [0.0f32, 1.0, 2.0, 3.0];
        let map = TimeMap::new(vec![0.0, 1.5, 3.0, f64::NAN]);
        assert_eq!(map.apply(MatrixRef::new(&data, 1).unwrap()), vec![0.0, 1.5, 3.0, 0.0]);
        assert_eq!(map.backward_steps(), 1);
    }
}
