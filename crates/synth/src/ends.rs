//! Lining up the ends of a result made at the synthesis rate with the input's frames: which
//! synthesized time every output frame shows (see [`Ends::output_times`]).

use std::ops::Range;

use crate::plan;

/// Where [`Ends::output_times`] may move on the copy that ends a result that plays `plan`:
/// its last seam (synthesized frames), or an empty range at 0 for a plan without cuts whose
/// first frames are not protected (they may go).
pub(crate) fn phase_room(plan: &plan::Plan) -> Option<Range<usize>> {
    match plan.seams().pop() {
        Some(seam) => Some(seam),
        None => plan.pieces.first().filter(|p| !p.protected).map(|_| 0..0),
    }
}

/// The two rates' lengths that [`Ends::output_times`] lines up.
pub(crate) struct Ends {
    /// Input frames per internal frame.
    pub(crate) stride: f64,
    /// Output frames (input rate).
    pub(crate) target: usize,
    /// Synthesized frames (internal rate).
    pub(crate) internal_target: usize,
    /// Frames of the source at the internal rate.
    pub(crate) source_frames: usize,
    /// Frames of the input.
    pub(crate) input_frames: usize,
}

impl Ends {
    /// Largest change of the playing speed over the seam that [`Ends::output_times`] moves the
    /// copy across (a share: 0.5 plays it up to one and a half times as fast).
    const MAX_SEAM_WARP: f64 = 0.5;

    /// Synthesized time (internal frames, fractional) of every output frame: `j / stride`,
    /// so that the output plays at the input's speed and its kept stretches are the input's
    /// frames. A result that ends on a copy of the source's end (`times`, the source time of
    /// each synthesized frame, steps by one frame from the end of `room` to the source's last
    /// frame) would end up to two internal frames before the input's last frame that way: the
    /// internal frames reach the output's last frame late (their count is rounded up) and the
    /// source at the internal rate stops before the input's last frame. There the seam's
    /// frames (`room`), a blend already, play a little faster, so that the copy after them
    /// ends as near the input's last frame as whole internal frames allow (a plan without cuts
    /// drops its first frames instead, when they are not protected), read past the synthesized
    /// end along the copy (see [`crate::detail::restore`]). Whole frames keep the output's
    /// frames on the internal grid's phase, so the result compared at the internal rate (as
    /// `mosum eval` compares clips above 40 fps) still shows the source's own samples.
    /// *Measured here* (content, cmu_salsa_10, 120 fps; distinctive windows intact at 120 /
    /// 30 fps): at 2x the output ended 6 input frames early, 0.98 / 0.98 -> 1.00 / 1.00 (2
    /// frames early); at 0.5x 0.977 / 0.98 -> 0.995 / 1.00.
    pub(crate) fn output_times(&self, times: &[f64], room: Option<Range<usize>>) -> Vec<f64> {
        let Ends { stride, target, internal_target, source_frames, input_frames } = *self;
        let last = internal_target.saturating_sub(1) as f64;
        let plain = (0..target).map(|j| (j as f64 / stride).min(last)).collect();
        let n = times.len().min(internal_target);
        let Some(seam) = room.filter(|s| stride > 1.0 + 1e-9 && s.end < n) else {
            return plain;
        };
        let ends_on_source_end = (times[n - 1] - (source_frames as f64 - 1.0)).abs() < 1e-6;
        let copies = times[seam.end..n].windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-6);
        if !ends_on_source_end || !copies || target < 2 || input_frames < 2 {
            return plain;
        }
        // Source time of the last output frame along the copy, and the whole internal frames
        // it can move on by before passing the input's last frame.
        let end = (target - 1) as f64 / stride;
        let shown = times[seam.end] + (end - seam.end as f64);
        let input_end = (input_frames - 1) as f64 / stride;
        let shift = (input_end - shown + 1e-9).floor();
        let room_for = if seam.is_empty() { n as f64 / 2.0 } else { seam.len() as f64 };
        if shift < 1.0 || shift > Self::MAX_SEAM_WARP * room_for {
            return plain;
        }
        let (a, b) = (seam.start as f64, seam.end as f64);
        let seam_start = stride * a;
        let copy_start = stride * (b - shift);
        (0..target)
            .map(|j| {
                let j = j as f64;
                if j < seam_start {
                    j / stride
                } else if j < copy_start && !seam.is_empty() {
                    a + (b - a) * (j - seam_start) / (copy_start - seam_start)
                } else {
                    j / stride + shift
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 120 fps input of 1206 frames (301 at 30 fps), output of 2396 frames (600 synthesized).
    const ENDS: Ends = Ends {
        stride: 4.0,
        target: 2396,
        internal_target: 600,
        source_frames: 301,
        input_frames: 1206,
    };

    /// A 2x plan's source times: 0..=300, then a cut back to 2 and on to 300 (600 frames).
    fn looped() -> Vec<f64> {
        (0..=300).chain(2..=300).map(f64::from).collect()
    }

    fn plain(ends: &Ends) -> Vec<f64> {
        let last = (ends.internal_target - 1) as f64;
        (0..ends.target).map(|j| (j as f64 / ends.stride).min(last)).collect()
    }

    #[test]
    fn the_copy_after_the_last_seam_moves_on_by_whole_frames_to_near_the_inputs_end() {
        let times = looped();
        // Blended after the cut over synthesized frames 301..321.
        let t = ENDS.output_times(&times, Some(301..321));
        assert_eq!(t.len(), ENDS.target);
        // Up to the seam as before.
        assert!((0..1204).all(|j| t[j] == j as f64 / 4.0));
        // The seam's frames play on, a little faster (20 frames in 76 output frames, not 80).
        let seam = &t[1204..1280];
        assert!(seam.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] < 0.3));
        // After it, one whole synthesized frame on: the output's frames still fall on the
        // internal grid every 4 frames.
        assert!((1280..ENDS.target).all(|j| t[j] == j as f64 / 4.0 + 1.0));
        // The last frame reads 0.75 past the synthesized end: source 300.75, input frame 1203
        // of 1205 (without the move: 1199; a second frame would pass the input's end).
        let shown = |t: f64| times[599] + (t - 599.0);
        assert_eq!(4.0 * shown(t[ENDS.target - 1]), 1203.0);
        assert_eq!(4.0 * shown(plain(&ENDS)[ENDS.target - 1]), 1199.0);
    }

    #[test]
    fn a_plan_without_cuts_drops_its_first_frames_instead() {
        // A summary playing source 151..=300 (150 synthesized frames) in 598 output frames.
        let ends = Ends { target: 598, internal_target: 150, ..ENDS };
        let times: Vec<f64> = (151..=300).map(f64::from).collect();
        let t = ends.output_times(&times, Some(0..0));
        assert!(t.iter().enumerate().all(|(j, &t)| t == j as f64 / 4.0 + 1.0));
        // Its last frame shows the input's last frame: 4 * (300 + 1.25) = 1205.
        assert_eq!(4.0 * (times[149] + (t[597] - 149.0)), 1205.0);
    }

    #[test]
    fn results_that_do_not_end_on_a_copy_of_the_source_end_keep_their_times() {
        let times = looped();
        let plain = plain(&ENDS);
        // No room, a seam too short for the move, an end that is not the source's, or a
        // stretch after the seam that does not copy the source frame by frame.
        assert_eq!(ENDS.output_times(&times, None), plain);
        assert_eq!(ENDS.output_times(&times, Some(301..302)), plain);
        let mut early = times.clone();
        early[599] = 299.5;
        assert_eq!(ENDS.output_times(&early, Some(301..321)), plain);
        let mut slowed = times.clone();
        slowed[400] -= 0.5;
        assert_eq!(ENDS.output_times(&slowed, Some(301..321)), plain);
        // At the input's own rate nothing is resampled.
        let same = Ends { stride: 1.0, target: 600, input_frames: 301, ..ENDS };
        let t = same.output_times(&times, Some(301..321));
        assert!(t.iter().enumerate().all(|(j, &t)| t == j as f64));
    }
}
