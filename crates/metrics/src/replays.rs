//! Quick replays: how much of a motion shows again, soon after, what it has just shown (a short
//! loop played over and over reads as a stutter, however clean its seams). A window of the
//! motion (1 s) is a quick replay when it is a near-copy (mean per-frame pose distance below the
//! intact threshold) of a window that starts [`QUICK_REPLAY_SECS`] earlier in the same motion.
//! A motion can repeat itself that way on its own (a walk cycle, a steady spin), so a result's
//! share is read against its source's: the retiming added what lies above the source's.
//!
//! Cost: for each lag in the range, one pass of running window sums over the frames (about
//! `frames x lags` pose distances: 45 lags at 30 fps).

use crate::pose::{PoseFeatures, frame_distance};

/// The range of lags, seconds, at which a window that copies an earlier one counts as a quick
/// replay: from half a second (below, holds and slowed or reversed steps) to two (a loop of at
/// most about two seconds played again at once).
pub const QUICK_REPLAY_SECS: (f64, f64) = (0.5, 2.0);

/// Share of the windows of `window` frames of `poses` (motion at `fps`) that lie within
/// `threshold` (mean per-frame pose distance, body heights) of the window starting a lag of
/// [`QUICK_REPLAY_SECS`] earlier (at least its first, less than its second); 0 when no window
/// has such a lag.
pub fn quick_replays(poses: &PoseFeatures, fps: f64, window: usize, threshold: f64) -> f64 {
    let n = poses.num_frames();
    let window = window.max(1);
    let low = ((QUICK_REPLAY_SECS.0 * fps).round() as usize).max(1);
    let high = (QUICK_REPLAY_SECS.1 * fps).round() as usize;
    if n < window + low {
        return 0.0;
    }
    let starts = n - window + 1;
    let mut replayed = vec![false; starts];
    let mut costs = vec![0.0f64; n];
    for lag in low..high.min(starts) {
        // costs[t]: distance of frame t to frame t - lag, for t >= lag.
        for (t, cost) in costs.iter_mut().enumerate().skip(lag) {
            *cost = f64::from(frame_distance(poses.frame(t), poses.frame(t - lag)));
        }
        let mut sum: f64 = costs[lag..lag + window].iter().sum();
        for start in lag..starts {
            if start > lag {
                sum += costs[start + window - 1] - costs[start - 1];
            }
            if sum / window as f64 <= threshold {
                replayed[start] = true;
            }
        }
    }
    replayed.iter().filter(|r| **r).count() as f64 / starts as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::DemoClips;

    #[test]
    fn a_short_loop_played_over_and_over_is_a_quick_replay_and_a_copy_is_not() {
        let demo = DemoClips::new();
        let share =
            |frames: &[usize]| quick_replays(&demo.poses(frames), demo.motion.fps(), 30, 0.015);
        let n = demo.motion.num_frames();
        let own = share(&(0..n).collect::<Vec<_>>());
        // The jump figure's second 600..630 five times in a row: the windows wholly inside the
        // last four passes, about 3 s of the 42 s, copy the one a second before.
        let looped: Vec<usize> =
            (0..600).chain((0..5).flat_map(|_| 600..630)).chain(630..n).collect();
        let added = share(&looped) - own * n as f64 / looped.len() as f64;
        let expected = 90.0 / looped.len() as f64;
        assert!((added - expected).abs() < 0.3 * expected, "{added} vs {expected} (own {own})");
        // Played twice over, each frame comes back 38 s later: no more than the clip's own.
        let twice: Vec<usize> = (0..n).chain(0..n).collect();
        assert!((share(&twice) - own).abs() < 0.01, "{} vs {own}", share(&twice));
        assert_eq!(share(&[0, 1, 2]), 0.0);
    }
}
