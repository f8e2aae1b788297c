//! Expansions to an exact length (video textures, Schodl, Szeliski, Salesin, Essa, SIGGRAPH
//! 2000): loops are backward jumps over common material at good cut points; the clip plays once
//! in order and each chosen loop replays where it occurs.
//!
//! Loop selection: candidate loops `i..j` (play up to j - 1, jump back to i) lie entirely in
//! common, playable material and last at least `min_run` frames. A disjoint set is chosen by
//! weighted interval scheduling (largest total `len / (1 + cost)`), so every replayed region is
//! replayed by one loop and the loops cover as much common material as possible. How often each plays is a bounded
//! knapsack over the extra frames e: loop l played m <= cap times adds m * len_l frames at cost
//! `c_l * m (m + 1) / 2` (each replay dearer than the last, so many loops play once before one
//! plays twice); e must land within the speed slack of the target. The cap starts at
//! `max_replays` and rises only when the disjoint loops cannot reach the target (large factors).
//! Complexity: O(loops * E * cap) for E extra frames (10x of 1100 frames: about 5 M steps).

use std::ops::Range;

use super::config::PlanConfig;
use super::segments::Protection;
use super::summarize::Route;
use super::{Context, PlanError};

/// A chosen loop: replays `range`; `cost` is the cost of one replay.
#[derive(Clone, Debug)]
struct Loop {
    range: Range<usize>,
    cost: f64,
}

/// The route and the replay cap used.
pub(crate) fn expand(
    context: &Context,
    protection: &Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<(Route, usize), PlanError> {
    let protected = protection.protected_mask();
    let forbidden = &protection.user_drop;
    let playable: usize = forbidden.iter().filter(|f| !**f).count();
    let kept = protected.iter().filter(|p| **p).count();
    let base_common = playable - kept;
    let common = target - kept;
    let slack = config.max_speed_slack;
    let low = ((common as f64 * (1.0 - slack)).ceil() as usize).saturating_sub(base_common);
    let high = ((common as f64 * (1.0 + slack)).floor() as usize).saturating_sub(base_common);
    let wanted = common - base_common;
    let loops =
        if high > 0 { choose_loops(context, &protected, forbidden, config) } else { vec![] };
    if low > 0 && loops.is_empty() {
        return Err(PlanError::Infeasible {
            target,
            reason: "no loop over common material has a good cut point".into(),
        });
    }
    let mut cap = config.max_replays;
    let shortest = loops.iter().map(|l| l.range.len()).min().unwrap_or(1);
    let counts = loop {
        if let Some(counts) = knapsack(&loops, cap, low, high, wanted, config.weights.slack) {
            break counts;
        }
        if cap * shortest > high + shortest {
            return Err(PlanError::Infeasible {
                target,
                reason: "the loops cannot add up to the target".into(),
            });
        }
        cap += 1;
    };
    Ok((route(forbidden, &loops, &counts), cap))
}

/// Disjoint loops, cheapest first.
fn choose_loops(
    context: &Context,
    protected: &[bool],
    forbidden: &[bool],
    config: &PlanConfig,
) -> Vec<Loop> {
    let w = &config.weights;
    let costs = &context.costs;
    let mut blocked = vec![0usize; context.num_frames + 1];
    for f in 0..context.num_frames {
        blocked[f + 1] = blocked[f] + usize::from(protected[f] || forbidden[f]);
    }
    let mut all: Vec<Loop> = costs
        .candidates()
        .iter()
        .filter(|c| c.to - c.from >= context.frames.min_run && blocked[c.to] == blocked[c.from])
        .map(|c| Loop {
            range: c.from..c.to,
            cost: w.transition * costs.normalized(c.cost)
                + w.seam
                + w.stage * context.stage_distance(c.to, c.from),
        })
        .collect();
    // Weighted interval scheduling: the disjoint set of largest total len / (1 + cost), so the
    // loops cover as much common material as they can, cheap ones counting most.
    all.sort_by_key(|l| (l.range.end, l.range.start));
    let value = |l: &Loop| l.range.len() as f64 / (1.0 + l.cost);
    let mut best = vec![0.0f64; all.len() + 1];
    let mut take = vec![false; all.len()];
    for (i, l) in all.iter().enumerate() {
        let before = all[..i].partition_point(|o| o.range.end <= l.range.start);
        let with = best[before] + value(l);
        take[i] = with > best[i];
        best[i + 1] = if take[i] { with } else { best[i] };
    }
    let mut taken = Vec::new();
    let mut i = all.len();
    while i > 0 {
        if take[i - 1] {
            let l = &all[i - 1];
            taken.push(l.clone());
            i = all[..i - 1].partition_point(|o| o.range.end <= l.range.start);
        } else {
            i -= 1;
        }
    }
    taken.reverse();
    taken
}

/// Replay counts reaching `low..=high` extra frames at least cost, or `None`.
fn knapsack(
    loops: &[Loop],
    cap: usize,
    low: usize,
    high: usize,
    wanted: usize,
    slack_weight: f64,
) -> Option<Vec<usize>> {
    let width = high + 1;
    let mut best = vec![f64::INFINITY; width];
    best[0] = 0.0;
    let mut choice = vec![0u16; loops.len() * width];
    for (index, l) in loops.iter().enumerate() {
        let len = l.range.len();
        let previous = best.clone();
        for e in 0..width {
            for m in 1..=cap.min(e / len) {
                let value = previous[e - m * len] + l.cost * (m * (m + 1) / 2) as f64;
                if value < best[e] {
                    best[e] = value;
                    choice[index * width + e] = m as u16;
                }
            }
        }
    }
    let score = |e: usize| best[e] + slack_weight * e.abs_diff(wanted) as f64;
    let mut e = (low..=high)
        .filter(|&e| best[e].is_finite())
        .min_by(|&a, &b| score(a).total_cmp(&score(b)))?;
    let mut counts = vec![0; loops.len()];
    for index in (0..loops.len()).rev() {
        let m = usize::from(choice[index * width + e]);
        counts[index] = m;
        e -= m * loops[index].range.len();
    }
    Some(counts)
}

/// The source once in order (skipping forbidden frames), each loop replayed `counts` times.
fn route(forbidden: &[bool], loops: &[Loop], counts: &[usize]) -> Route {
    let mut runs = Vec::new();
    let mut playable: Vec<Range<usize>> = Vec::new();
    for (f, &gone) in forbidden.iter().enumerate() {
        if gone {
            continue;
        }
        match playable.last_mut() {
            Some(r) if r.end == f => r.end = f + 1,
            _ => playable.push(f..f + 1),
        }
    }
    for stretch in playable {
        let mut current = stretch.start;
        for (l, &m) in loops.iter().zip(counts) {
            if m == 0 || l.range.start < stretch.start || l.range.end > stretch.end {
                continue;
            }
            runs.push(current..l.range.end);
            for _ in 1..m {
                runs.push(l.range.clone());
            }
            current = l.range.start;
        }
        runs.push(current..stretch.end);
    }
    runs
}
