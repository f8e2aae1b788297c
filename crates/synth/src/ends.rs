//! Lining up the ends of a result made at the synthesis rate with the input's frames: which
//! synthesized time every output frame shows (see [`Ends::output_times`]).

use crate::plan;

/// Per synthesized frame of a result that plays `plan`, whether [`Ends::output_times`] may play
/// it a little faster: frames of common pieces and of seams (every frame but the protected
/// pieces' unblended ones).
pub(crate) fn free_frames(plan: &plan::Plan) -> Vec<bool> {
    let mut free = vec![false; plan.target_frames];
    for piece in plan.pieces.iter().filter(|p| !p.protected) {
        let end = (piece.output_start + piece.frames).min(free.len());
        free[piece.output_start.min(end)..end].fill(true);
    }
    for seam in plan.seams() {
        let end = seam.end.min(free.len());
        free[seam.start.min(end)..end].fill(true);
    }
    free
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
    /// Largest speed-up of the free frames that [`Ends::output_times`] plays faster (a share:
    /// 0.5 plays them up to one and a half times as fast).
    const MAX_WARP: f64 = 0.5;
    /// Synthesized frames that play faster (1 s at 30 fps; fewer where fewer are free): few,
    /// so that only they step further than planned, and the calmest such stretch among
    /// [`Ends::SEARCHED`] free frames before the copy. Spread over all of a clip's free frames,
    /// a 0.4% speed-up raised the largest frame-to-frame step of every frame with it
    /// (*measured here*: cmu_martial_04 0-5 s at 2x, 1.0013 of the source's largest).
    const WARP_FRAMES: usize = 30;
    /// Free frames before the copy searched for the calmest [`Ends::WARP_FRAMES`].
    const SEARCHED: usize = 300;

    /// Synthesized time (internal frames, fractional) of every output frame: `j / stride`,
    /// so that the output plays at the input's speed and its kept stretches are the input's
    /// frames. A result that ends on a copy of the source's end (`times`, the source time of
    /// each synthesized frame, steps by one frame from some frame k to the source's last
    /// frame) would end up to two internal frames before the input's last frame that way: the
    /// internal frames reach the output's last frame late (their count is rounded up) and the
    /// source at the internal rate stops before the input's last frame. There the calmest of
    /// the `free` frames before k (common material or seams; `step(k)`, the synthesized
    /// motion's largest joint step from frame k to k + 1) play a little faster, so that the
    /// copy ends as near the input's last frame as whole internal frames allow (a result that
    /// is one copy drops its first frames instead, when they are free), read past the
    /// synthesized end along the copy (see [`crate::detail::restore`]). Whole frames keep the
    /// output's frames on the internal grid's phase, so the result compared at the internal
    /// rate (as `mosum eval` compares clips above 40 fps) still shows the source's own
    /// samples. *Measured here* (content, cmu_salsa_10, 120 fps; distinctive windows intact
    /// at 120 / 30 fps): at 2x the output ended 6 input frames early, 0.98 / 0.98 -> 1.00 /
    /// 1.00 (2 frames early); at 0.5x 0.977 / 0.98 -> 0.995 / 1.00.
    pub(crate) fn output_times(
        &self,
        times: &[f64],
        free: Option<&[bool]>,
        step: &dyn Fn(usize) -> f64,
    ) -> Vec<f64> {
        let Ends { stride, target, internal_target, source_frames, input_frames } = *self;
        let last = internal_target.saturating_sub(1) as f64;
        let plain = (0..target).map(|j| (j as f64 / stride).min(last)).collect();
        let n = times.len().min(internal_target);
        let Some(free) = free.filter(|f| f.len() >= n && n > 0 && stride > 1.0 + 1e-9) else {
            return plain;
        };
        if (times[n - 1] - (source_frames as f64 - 1.0)).abs() > 1e-6 || input_frames < 2 {
            return plain;
        }
        // The copy that ends the result starts at synthesized frame `copy`.
        let unit = |k: usize| (times[k] - times[k - 1] - 1.0).abs() < 1e-6;
        let copy = (1..n).rev().find(|&k| !unit(k)).unwrap_or(0);
        // Source time of the last output frame along the copy, and the whole internal frames
        // it can move on by before passing the input's last frame.
        let end = (target.saturating_sub(1)) as f64 / stride;
        let shown = times[copy] + (end - copy as f64);
        let input_end = (input_frames - 1) as f64 / stride;
        let shift = (input_end - shown + 1e-9).floor();
        if shift < 1.0 {
            return plain;
        }
        if copy == 0 {
            // One copy: its first frames go, when they are free.
            let dropped = (shift as usize).min(n);
            if !free[..dropped].iter().all(|&f| f) || shift > Self::MAX_WARP * n as f64 {
                return plain;
            }
            return (0..target).map(|j| j as f64 / stride + shift).collect();
        }
        let room = free[..copy].iter().rev().take_while(|&&f| f).count().min(Self::SEARCHED);
        let width = Self::WARP_FRAMES.min(room);
        if shift > Self::MAX_WARP * width as f64 {
            return plain;
        }
        // The calmest `width` free frames: the least largest step among them.
        let steps: Vec<f64> = (copy - room..copy).map(step).collect();
        let start = (0..=room - width)
            .min_by(|&x, &y| {
                let most = |s: usize| steps[s..s + width].iter().copied().fold(0.0, f64::max);
                most(x).total_cmp(&most(y))
            })
            .unwrap_or(0);
        let a = (copy - room + start) as f64;
        let b = a + width as f64;
        let (warp_start, copy_start) = (stride * a, stride * (b - shift));
        (0..target)
            .map(|j| {
                let j = j as f64;
                if j < warp_start {
                    j / stride
                } else if j < copy_start {
                    a + (b - a) * (j - warp_start) / (copy_start - warp_start)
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

    /// Free synthesized frames `range` of 600.
    fn free(range: std::ops::Range<usize>) -> Vec<bool> {
        (0..600).map(|k| range.contains(&k)).collect()
    }

    fn plain(ends: &Ends) -> Vec<f64> {
        let last = (ends.internal_target - 1) as f64;
        (0..ends.target).map(|j| (j as f64 / ends.stride).min(last)).collect()
    }

    #[test]
    fn the_final_copy_moves_on_by_whole_frames_to_near_the_inputs_end() {
        let times = looped();
        // The final copy starts at synthesized frame 301; 280..301 is common material.
        let t = ENDS.output_times(&times, Some(&free(280..301)), &|_| 1.0);
        assert_eq!(t.len(), ENDS.target);
        // Up to the free frames as before.
        assert!((0..1120).all(|j| t[j] == j as f64 / 4.0));
        // They play on, a little faster (21 frames in 80 output frames, not 84).
        let warp = &t[1120..1200];
        assert!(warp.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] < 0.27));
        // After them, one whole synthesized frame on: the output's frames still fall on the
        // internal grid every 4 frames.
        assert!((1200..ENDS.target).all(|j| t[j] == j as f64 / 4.0 + 1.0));
        // The last frame reads 0.75 past the synthesized end: source 300.75, input frame 1203
        // of 1205 (without the move 1199; a second frame would pass the input's end).
        let shown = |t: f64| times[599] + (t - 599.0);
        assert_eq!(4.0 * shown(t[ENDS.target - 1]), 1203.0);
        assert_eq!(4.0 * shown(plain(&ENDS)[ENDS.target - 1]), 1199.0);
    }

    #[test]
    fn the_calmest_free_second_plays_faster() {
        let times = looped();
        // 100..301 free; frames 150..180 barely move, the others do.
        let step = |k: usize| if (150..180).contains(&k) { 0.1 } else { 1.0 };
        let t = ENDS.output_times(&times, Some(&free(100..301)), &step);
        assert!((0..600).all(|j| t[j] == j as f64 / 4.0));
        // 30 synthesized frames in 116 output frames, then one frame on.
        let warp = &t[600..716];
        assert!(warp.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] < 0.27));
        assert!((716..ENDS.target).all(|j| t[j] == j as f64 / 4.0 + 1.0));
    }

    #[test]
    fn one_copy_drops_its_first_frames_instead() {
        // A summary playing source 151..=300 (150 synthesized frames) in 598 output frames.
        let ends = Ends { target: 598, internal_target: 150, ..ENDS };
        let times: Vec<f64> = (151..=300).map(f64::from).collect();
        let t = ends.output_times(&times, Some(&free(0..10)), &|_| 1.0);
        assert!(t.iter().enumerate().all(|(j, &t)| t == j as f64 / 4.0 + 1.0));
        // Its last frame shows the input's last frame: 4 * (300 + 1.25) = 1205.
        assert_eq!(4.0 * (times[149] + (t[597] - 149.0)), 1205.0);
        // Not when those first frames are protected.
        assert_eq!(ends.output_times(&times, Some(&free(10..20)), &|_| 1.0), plain(&ends));
    }

    #[test]
    fn results_that_do_not_end_on_a_copy_of_the_source_end_keep_their_times() {
        let times = looped();
        let plain = plain(&ENDS);
        // No plan, too few free frames before the copy (a protected piece ends there), an end
        // that is not the source's.
        assert_eq!(ENDS.output_times(&times, None, &|_| 1.0), plain);
        assert_eq!(ENDS.output_times(&times, Some(&free(300..301)), &|_| 1.0), plain);
        assert_eq!(ENDS.output_times(&times, Some(&free(250..290)), &|_| 1.0), plain);
        let mut early = times.clone();
        early[599] = 299.5;
        assert_eq!(ENDS.output_times(&early, Some(&free(280..301)), &|_| 1.0), plain);
        // At the input's own rate nothing is resampled.
        let same = Ends { stride: 1.0, target: 600, input_frames: 301, ..ENDS };
        let t = same.output_times(&times, Some(&free(280..301)), &|_| 1.0);
        assert!(t.iter().enumerate().all(|(j, &t)| t == j as f64));
    }
}
