//! The frame removal / duplication baseline (the thesis's first baseline): output frame `i`
//! shows the source frame nearest to `i * (S - 1) / (N - 1)`, so removed or repeated frames are
//! spread evenly. It keeps the first and last frame and the order, and changes the speed by S / N.

use crate::timemap::TimeMap;

/// Source frame of every output frame for an input of `source_frames` and an output of
/// `target_frames` (both > 0 for a useful result; an empty input gives an empty map).
pub fn frame_map(source_frames: usize, target_frames: usize) -> TimeMap {
    if source_frames == 0 {
        return TimeMap::new(Vec::new());
    }
    let last = (source_frames - 1) as f64;
    let times = (0..target_frames)
        .map(|i| {
            if target_frames == 1 {
                0.0
            } else {
                (i as f64 * last / (target_frames - 1) as f64).round()
            }
        })
        .collect();
    TimeMap::new(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_removals_and_duplications_evenly() {
        assert_eq!(frame_map(5, 3).times(), &[0.0, 2.0, 4.0]);
        assert_eq!(frame_map(3, 5).times(), &[0.0, 1.0, 1.0, 2.0, 2.0]);
        assert_eq!(frame_map(4, 4).times(), &[0.0, 1.0, 2.0, 3.0]);
        assert_eq!(frame_map(10, 1).times(), &[0.0]);
        assert!(frame_map(0, 3).is_empty());
    }

    #[test]
    fn every_output_frame_is_a_whole_source_frame_in_order() {
        let map = frame_map(1096, 548);
        assert_eq!(map.len(), 548);
        assert!(map.times().iter().all(|t| t.fract() == 0.0 && *t <= 1095.0));
        assert!(map.times().windows(2).all(|w| w[1] > w[0]));
        assert_eq!(map.times()[547], 1095.0);
    }
}
