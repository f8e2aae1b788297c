//! The summary for clips whose summary plan cannot play at the clip's speed: one or two
//! excerpts of the clip, in order, joined by one cut, every frame at speed 1. The summary's
//! dynamic programme (`summarize`) prices the played energy with a Lagrangian weight
//! (`balance`), which finds only plans on the lower convex hull of cost against energy; on a
//! short clip that is calm but for one burst those are a calm excerpt and a lively one, and a
//! plan that keeps half of each (one cut inside the burst) is never the optimum at any weight.
//! Here every split is tried: `a..b` then `c..d` (`b <= c`, `(b - a) + (d - c)` the target)
//! minimizing the cut's cost against the median over the cuts weighed, plus
//! [`SPEED_WEIGHT`] times how far the played mean joint speed lies from the clip's. Pieces are at
//! least `min_run` long, a cut skips at least `min_run` frames. On long clips the frames are
//! tried on a grid of [`GRID`] positions. With protected frames, only the pairs that hold them
//! all are tried (for content summaries whose plan plays off the clip's speed).

use super::chain::{SPEED_WEIGHT, SpeedSums, median_cost};
use super::summarize::Route;
use super::{Context, PlanError};

/// Positions per frame index tried (a, b and c each step by `frames / GRID`, at least 1).
const GRID: usize = 160;

/// The route of `target` frames (`0 < target < context.num_frames`) whose excerpts hold every
/// frame of `protected` (one flag per frame; empty: none), or an error for a clip too short
/// for pieces of `min_run` or when no two excerpts of the target hold them.
pub(super) fn two_excerpts(
    context: &Context,
    target: usize,
    protected: &[bool],
) -> Result<Route, PlanError> {
    let s = context.num_frames;
    let min_run = context.frames.min_run.max(1);
    if target == 0 || target >= s {
        return Err(PlanError::Infeasible { target, reason: "excerpts only shorten".into() });
    }
    // held[f]: protected frames before f; an excerpt pair holds them all when its two
    // counts add up to the whole.
    let mut held = vec![0usize; s + 1];
    for f in 0..s {
        held[f + 1] = held[f] + usize::from(protected.get(f).copied().unwrap_or(false));
    }
    let within = |r: std::ops::Range<usize>| held[r.end] - held[r.start];
    let holds = |first: std::ops::Range<usize>, second: std::ops::Range<usize>| {
        within(first) + within(second) == held[s]
    };
    let speeds = SpeedSums::new(&context.energy);
    let costs = &context.costs;
    let step = s.div_ceil(GRID).max(1);
    // (a, b, c): a..b, then c..c + target - (b - a).
    let splits = || {
        (0..s).step_by(step).flat_map(move |a| {
            (a + min_run..=(a + target).saturating_sub(min_run)).step_by(step).flat_map(move |b| {
                let rest = target - (b - a);
                (b + min_run..=s.saturating_sub(rest)).step_by(step).map(move |c| (a, b, c))
            })
        })
    };
    let scale = median_cost(splits().map(|(_, b, c)| costs.cost(b, c)))
        .max(f64::from(costs.threshold()).max(1e-12));
    let speed_error = |played: f64| SPEED_WEIGHT * (speeds.ratio(played, target) - 1.0).abs();
    let single = (0..=s - target)
        .filter(|&a| holds(a..a + target, 0..0))
        .map(|a| {
            (
                speed_error(speeds.sum(a..a + target)),
                std::iter::once(a..a + target).collect::<Route>(),
            )
        })
        .min_by(|x, y| x.0.total_cmp(&y.0));
    let split = splits()
        .filter(|&(a, b, c)| holds(a..b, c..c + target - (b - a)))
        .map(|(a, b, c)| {
            let d = c + target - (b - a);
            let played = speeds.sum(a..b) + speeds.sum(c..d);
            // Playing c after b - 1 costs cost(b, c).
            (f64::from(costs.cost(b, c)) / scale + speed_error(played), vec![a..b, c..d])
        })
        .min_by(|x, y| x.0.total_cmp(&y.0));
    let best = match (single, split) {
        (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
        (x, y) => x.or(y),
    };
    match best {
        Some((_, route)) => Ok(route),
        None if held[s] > 0 => Err(PlanError::Infeasible {
            target,
            reason: "no two excerpts of this length hold every protected frame".into(),
        }),
        None => Err(PlanError::TooShort { frames: s, needed: min_run }),
    }
}
