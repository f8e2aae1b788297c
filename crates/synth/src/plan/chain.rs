//! The fallback expansion for clips whose cut points allow no loop plan (a few seconds long,
//! or one long gesture): one loop `b..=t` of at least a third of the clip, every frame at
//! speed 1, the seam smoothed by the caller (patch synthesis). A loop chain of video textures
//! (Schodl et al., SIGGRAPH 2000) with one loop, in one of two forms:
//! - **inserted**: the clip plays up to `t`, replays `b..=t` a whole number of times, then
//!   plays on from `t + 1` to a frame `e` that makes the length exact; the clip's end after
//!   `e` is left out (nothing when `e` is the last frame);
//! - **trailing**, when no whole number of replays fits: the clip plays up to a frame `t` of
//!   its second half, then replays `b..=t` as often as the target needs, the last replay cut
//!   short; the clip's end after `t` is left out.
//!
//! `(t, b)` and the form minimize the transition's cost (1 = the median over the pairs, at
//! least the cut threshold) plus
//! [`SPEED_WEIGHT`] times how far the result's mean joint speed lies from the clip's, plus
//! [`LEFT_OUT_WEIGHT`] times the share of the clip left out, whatever the cost against the cut
//! threshold.

use super::summarize::Route;
use super::{Context, PlanError};

/// Weight of the played speed's distance from the clip's (1 = 0.05 off) against the cut cost
/// (1 = the cut threshold): a calm loop replayed slows the whole result.
pub(super) const SPEED_WEIGHT: f64 = 20.0;

/// Shortest loop as a share of the clip.
const MIN_LOOP_SHARE: f64 = 1.0 / 3.0;

/// Every how many pairs one is sampled for the median cut cost.
const MEDIAN_STRIDE: usize = 7;

/// Weight of the share of the clip left out (1 = all of it) against the cut cost.
const LEFT_OUT_WEIGHT: f64 = 10.0;

/// The route of `target` frames (`target >= context.num_frames`), or an error for a clip too
/// short for any loop. `excursion` weighs [`Context::excursion`] of the replayed loop.
pub(super) fn chain(context: &Context, target: usize, excursion: f64) -> Result<Route, PlanError> {
    let s = context.num_frames;
    if target == s {
        return Ok(std::iter::once(0..s).collect());
    }
    let min_loop = ((s as f64 * MIN_LOOP_SHARE).ceil() as usize).max(context.frames.min_run);
    let costs = &context.costs;
    let speeds = SpeedSums::new(&context.energy);
    let sum = |range: std::ops::Range<usize>| speeds.sum(range);
    let pairs = || {
        (min_loop.saturating_sub(1)..s.saturating_sub(1))
            .flat_map(|t| (0..=t.saturating_sub(min_loop)).map(move |b| (t, b)))
            .filter(|&(t, b)| t >= b + min_loop)
    };
    // Jump from t (played last) back to b: the cost of playing b after t is cost(t + 1, b),
    // against the median over the pairs (at least the cut threshold): on a clip that is still
    // most of the time the threshold is tiny, and every cut near its one lively stretch would
    // outweigh any speed.
    let scale = median_cost(pairs().map(|(t, b)| costs.cost(t + 1, b)))
        .max(f64::from(costs.threshold()).max(1e-12));
    let score = |shape: &Shape| {
        let (t, b) = (shape.t, shape.b);
        let speed = speeds.ratio(shape.played(target, &sum), target);
        f64::from(costs.cost(t + 1, b)) / scale
            + SPEED_WEIGHT * (speed - 1.0).abs()
            + LEFT_OUT_WEIGHT * shape.left_out(s) as f64 / s as f64
            + excursion * context.excursion(b, t + 1, b..t + 1)
    };
    let best = pairs()
        .filter_map(|(t, b)| Shape::new(t, b, s, target))
        .min_by(|x, y| score(x).total_cmp(&score(y)));
    let Some(best) = best else {
        return Err(PlanError::TooShort { frames: s, needed: 2 * min_loop });
    };
    Ok(best.route(target))
}

/// Prefix sums of the per-frame joint speed over the clip's mean (`1 + energy`), for the mean
/// speed of any set of played runs against the clip's.
pub(super) struct SpeedSums {
    prefix: Vec<f64>,
    mean: f64,
}

impl SpeedSums {
    pub(super) fn new(energy: &[f64]) -> SpeedSums {
        let mut prefix = vec![0.0f64; energy.len() + 1];
        for (f, e) in energy.iter().enumerate() {
            prefix[f + 1] = prefix[f] + 1.0 + e;
        }
        let mean = prefix[energy.len()] / energy.len().max(1) as f64;
        SpeedSums { prefix, mean }
    }

    /// The sum over frames `range`.
    pub(super) fn sum(&self, range: std::ops::Range<usize>) -> f64 {
        self.prefix[range.end] - self.prefix[range.start]
    }

    /// The mean speed of `frames` played frames whose sum is `played`, over the clip's (1 when
    /// the clip does not move).
    pub(super) fn ratio(&self, played: f64, frames: usize) -> f64 {
        if self.mean > 0.0 { played / frames.max(1) as f64 / self.mean } else { 1.0 }
    }
}

/// The median of `costs` (every [`MEDIAN_STRIDE`]th kept), 0 when there are none.
pub(super) fn median_cost(costs: impl Iterator<Item = f32>) -> f64 {
    let mut kept: Vec<f32> = costs.step_by(MEDIAN_STRIDE).filter(|c| c.is_finite()).collect();
    if kept.is_empty() {
        return 0.0;
    }
    let middle = kept.len() / 2;
    let (_, median, _) = kept.select_nth_unstable_by(middle, f32::total_cmp);
    f64::from(*median)
}

/// One loop `b..=t` in one of the module's two forms: `end` is `Some(e)` for the inserted form
/// (`replays` whole replays, then `t + 1..e`), `None` for the trailing one.
#[derive(Clone, Copy, Debug)]
struct Shape {
    t: usize,
    b: usize,
    replays: usize,
    end: Option<usize>,
}

impl Shape {
    /// The inserted form when a whole number of replays fits `target` for a clip of `s`
    /// frames, else the trailing form when `t` lies in the clip's second half, else `None`.
    fn new(t: usize, b: usize, s: usize, target: usize) -> Option<Shape> {
        let cycle = t + 1 - b;
        // target = e + replays * cycle with t + 1 <= e <= s: the fewest replays, the most of
        // the clip's end.
        let replays = target.saturating_sub(s).div_ceil(cycle).max(1);
        let end = target.checked_sub(replays * cycle).filter(|&e| e > t && e <= s);
        if let Some(end) = end {
            return Some(Shape { t, b, replays, end: Some(end) });
        }
        (t >= s / 2).then_some(Shape { t, b, replays: 0, end: None })
    }

    /// The sum of `sum` over the frames the route plays, without building it.
    fn played(&self, target: usize, sum: &impl Fn(std::ops::Range<usize>) -> f64) -> f64 {
        let (t, b) = (self.t, self.b);
        let cycle = t + 1 - b;
        match self.end {
            Some(end) => sum(0..t + 1) + self.replays as f64 * sum(b..t + 1) + sum(t + 1..end),
            None => {
                let extra = target.saturating_sub(t + 1);
                let (full, rest) = (extra / cycle, extra % cycle);
                sum(0..t + 1) + full as f64 * sum(b..t + 1) + sum(b..b + rest)
            }
        }
    }

    /// Frames of the clip that never play.
    fn left_out(&self, s: usize) -> usize {
        s - self.end.unwrap_or(self.t + 1)
    }

    fn route(&self, target: usize) -> Route {
        let (t, b) = (self.t, self.b);
        let cycle = t + 1 - b;
        let mut route: Route = Vec::with_capacity(3 + self.replays.max(target / cycle));
        route.push(0..t + 1);
        match self.end {
            Some(end) => {
                route.extend(std::iter::repeat_n(b..t + 1, self.replays));
                if end > t + 1 {
                    route.push(t + 1..end);
                }
            }
            None => {
                let mut played = t + 1;
                while played < target {
                    let take = (target - played).min(cycle);
                    route.push(b..b + take);
                    played += take;
                }
            }
        }
        route
    }
}
