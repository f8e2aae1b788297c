//! The fallback expansion for clips whose cut points allow no loop plan (a few seconds long,
//! or one long gesture): the clip plays once up to a frame `t` of its second half, then replays
//! `b..=t` as often as the target needs, the last replay cut short. `(t, b)`, with a loop of at
//! least a third of the clip, minimizes the transition's cost plus [`SPEED_WEIGHT`] times how
//! far the result's mean joint speed lies from the clip's, whatever the cost against the cut
//! threshold: every frame plays at speed 1, and the caller (patch synthesis) smooths the seams. A loop chain of video textures (Schodl et al., SIGGRAPH 2000)
//! with one loop.

use super::summarize::Route;
use super::{Context, PlanError};

/// Weight of the played speed's distance from the clip's (1 = 0.05 off) against the cut cost
/// (1 = the cut threshold): a calm loop replayed slows the whole result.
const SPEED_WEIGHT: f64 = 20.0;

/// Shortest loop as a share of the clip.
const MIN_LOOP_SHARE: f64 = 1.0 / 3.0;

/// The route of `target` frames (`target >= context.num_frames`), or an error for a clip too
/// short for any loop. `excursion` weighs [`Context::excursion`] of the replayed loop.
pub(super) fn chain(context: &Context, target: usize, excursion: f64) -> Result<Route, PlanError> {
    let s = context.num_frames;
    let min_loop = ((s as f64 * MIN_LOOP_SHARE).ceil() as usize).max(context.frames.min_run);
    let costs = &context.costs;
    // Mean joint speed of the played frames against the clip's, from the per-frame energy.
    let mut prefix = vec![0.0f64; s + 1];
    for (f, e) in context.energy.iter().enumerate() {
        prefix[f + 1] = prefix[f] + e;
    }
    let mean = prefix[s] / s as f64;
    let speed = |t: usize, b: usize| -> f64 {
        let (once, cycle) = (t + 1, t + 1 - b);
        let extra = target.saturating_sub(once);
        let (full, rest) = (extra / cycle, extra % cycle);
        let sum = prefix[t + 1]
            + full as f64 * (prefix[t + 1] - prefix[b])
            + (prefix[b + rest] - prefix[b]);
        if mean > 0.0 { sum / target as f64 / mean } else { 1.0 }
    };
    // Jump from t (played last) back to b: the cost of playing b after t is cost(t + 1, b).
    let score = |&(t, b): &(usize, usize)| {
        costs.normalized(costs.cost(t + 1, b))
            + SPEED_WEIGHT * (speed(t, b) - 1.0).abs()
            + excursion * context.excursion(b, t + 1, b..t + 1)
    };
    let best = (s / 2..s.saturating_sub(1))
        .flat_map(|t| (0..=t.saturating_sub(min_loop)).map(move |b| (t, b)))
        .filter(|&(t, b)| t >= b + min_loop)
        .min_by(|x, y| score(x).total_cmp(&score(y)));
    let Some((t, b)) = best else {
        return Err(PlanError::TooShort { frames: s, needed: 2 * min_loop });
    };
    let mut route: Route = Vec::with_capacity(2 + target / (t + 1 - b));
    route.push(0..t + 1);
    let mut played = t + 1;
    while played < target {
        let take = (target - played).min(t + 1 - b);
        route.push(b..b + take);
        played += take;
    }
    Ok(route)
}
