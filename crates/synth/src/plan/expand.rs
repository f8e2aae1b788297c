//! Expansions to an exact length (video textures, Schodl, Szeliski, Salesin, Essa, SIGGRAPH
//! 2000): loops are backward jumps over common material at good cut points; the clip plays once
//! in order and each chosen loop replays where it occurs.
//!
//! Loop selection: candidate loops `i..j` (play up to j - 1, jump back to i) lie entirely in
//! common, playable material (or run at most `loop_overlap_secs` into a protected segment's
//! end, see [`loop_blocked`]) and last at least `min_loop` frames. A disjoint set is chosen by
//! weighted interval scheduling (largest total `len / (1 + cost)`), so every replayed region is
//! replayed by one loop and the loops cover as much common material as possible. How often each plays is a bounded
//! knapsack over the extra frames e: loop l played m <= cap times adds m * len_l frames at cost
//! `c_l * m (m + 1) / 2` (each replay dearer than the last, so many loops play once before one
//! plays twice); e must land within the speed slack of the target (a loop's protected edge
//! frames replay at speed 1, so the replays' other frames take the slack: [`Fit`]). Loops that
//! cannot land on it give way, with `fill_loops`, to the cheapest loop in each stretch whose
//! replays alone can. The cap starts at `max_replays`, or at the least that lets the loops reach
//! the target, and rises only when they cannot (large factors).
//! Complexity: O(loops * E * cap) for E extra frames (10x of 1100 frames: about 5 M steps).

use std::ops::Range;

use super::balance;
use super::config::PlanConfig;
use super::segments::{Protection, SegmentFate, SegmentOrigin};
use super::summarize::Route;
use super::{Context, PlanError};
use crate::runs::runs_where;

/// How many caps above the first that fits the wide bounds the expansion tries for the narrow
/// ones (the replays alone taking the slack).
const NARROW_EXTRA_CAPS: usize = 2;

/// Replays per loop and the replay cap they needed.
type Counts = (Vec<usize>, usize);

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
    let blocked = loop_blocked(protection, context.frames.loop_overlap);
    // Whether replays of `range` alone can land on the target within the slack (see `Fit`).
    let fills = |range: &Range<usize>| {
        let q = protected[range.clone()].iter().filter(|p| **p).count();
        let fit = Fit { lengths: &[range.len()], protected: &[q], common, base_common, slack };
        (1..=high / range.len().max(1)).any(|m| fit.fits(&[m], false))
    };
    let mut loops =
        if high > 0 { choose_loops(context, &blocked, forbidden, config) } else { vec![] };
    if low > 0 && loops.is_empty() {
        return Err(PlanError::Infeasible {
            target,
            reason: "no loop over common material has a good cut point".into(),
        });
    }
    // Replay counts of `loops` (balanced for speed) and the replay cap they needed.
    let replays = |loops: &[Loop]| -> Result<Option<Counts>, PlanError> {
        let shortest = loops.iter().map(|l| l.range.len()).min().unwrap_or(1);
        // The clip plays once (its energy) and each replay adds its loop's energy: the speed
        // balance (see `balance`) prices that energy so that the mean stays near the source's.
        let energy = &context.energy;
        let once: f64 =
            energy.iter().zip(forbidden).filter(|(_, gone)| !**gone).map(|(e, _)| e).sum();
        let loop_energy: Vec<f64> =
            loops.iter().map(|l| energy[l.range.clone()].iter().sum()).collect();
        // Protected frames of each loop (a loop into a protected segment's edge): they replay at
        // speed 1, so the slack falls on the replays' other frames only (see `fitted`).
        let loop_protected: Vec<usize> = loops
            .iter()
            .map(|l| protected[l.range.clone()].iter().filter(|p| **p).count())
            .collect();
        let lengths: Vec<usize> = loops.iter().map(|l| l.range.len()).collect();
        let fit = Fit { lengths: &lengths, protected: &loop_protected, common, base_common, slack };
        let mean_energy = energy.iter().map(|e| e.abs()).sum::<f64>() / energy.len().max(1) as f64;
        let solve = |lambda: f64| -> Result<Option<(Counts, f64)>, PlanError> {
            // Extra frames collect or avoid energy too: slack away from the wanted count costs
            // the mean energy a frame could bring.
            let prices = Prices {
                lambda,
                energy: &loop_energy,
                slack: config.weights.slack + lambda.abs() * mean_energy,
            };
            let mean_of = |counts: &[usize]| {
                let (mut sum, mut frames) = (once, playable as f64);
                for ((l, &m), e) in loops.iter().zip(counts).zip(&loop_energy) {
                    sum += m as f64 * e;
                    frames += (m * l.range.len()) as f64;
                }
                sum / frames.max(1.0) - (config.speed_target - 1.0)
            };
            // Replays that can take the slack alone leave the first pass at speed 1 (every source
            // window then plays once exactly; see `slack`): their tighter bounds are preferred
            // unless the wider ones balance the speed better by more than half the tolerance.
            // *Measured here* (2x content): cmu/01_03 coverage 0.96 -> 1.00 and joint speed 0.88
            // -> 0.95, formats/Jackson coverage 0.93 -> 0.95; 2x patch: cmu_salsa_10 coverage 0.92
            // -> 1.00.
            let tight = (
                ((wanted as f64 / (1.0 + slack)).ceil() as usize).max(low),
                ((wanted as f64 / (1.0 - slack)).floor() as usize).min(high),
            );
            // Below this cap even every loop replayed as often as allowed adds fewer than
            // `low` frames: no solve can succeed (a 10x expansion of ballet solved 17 such
            // tables per plan).
            let all_loops: usize = loops.iter().map(|l| l.range.len()).sum();
            let mut cap = config.max_replays.max(low.div_ceil(all_loops.max(1)));
            // A cap that allows only the wide bounds is raised a few times more for the narrow
            // ones: a loop replayed once more may land within the replays' own slack (cmu/01_03
            // 12-24 s at 2x: ten replays of its only loop stretched the first pass 4 %, eleven
            // take the slack alone).
            let mut first_wide: Option<(Vec<usize>, f64, usize)> = None;
            loop {
                let table = Replays::solve(loops, &prices, cap, high);
                if first_wide.is_none() {
                    first_wide = fit.fitted(&table, (low, high), wanted, false).map(|c| {
                        let mean = mean_of(&c);
                        (c, mean, cap)
                    });
                }
                let narrow = (tight.0 <= tight.1)
                    .then(|| fit.fitted(&table, tight, wanted, true))
                    .flatten()
                    .map(|c| {
                        let mean = mean_of(&c);
                        (c, mean)
                    });
                let wide = |(counts, mean, at): (Vec<usize>, f64, usize)| ((counts, at), mean);
                match (narrow, &first_wide) {
                    (Some(n), Some(w)) if n.1.abs() > w.1.abs() + 0.5 * config.speed_tolerance => {
                        return Ok(first_wide.map(wide));
                    }
                    (Some((counts, mean)), _) => return Ok(Some(((counts, cap), mean))),
                    (None, Some(w)) if cap >= w.2 + NARROW_EXTRA_CAPS => {
                        return Ok(first_wide.map(wide));
                    }
                    _ => {}
                }
                if cap * shortest > high + shortest {
                    return Ok(first_wide.map(wide));
                }
                cap += 1;
            }
        };
        balance::balanced(0.0, config.speed_tolerance, solve)
    };
    let mut found = replays(&loops)?;
    // Loops that cannot land on the target within the slack (a short clip has one or two, and
    // the cheapest one's length rarely fits: formats/test_freebvh, 69 frames at 2x, had loops of
    // 30, 32 and 39 frames, a third of them protected edge frames that replay at speed 1, and
    // fell back to patch synthesis) give way, with `fill_loops`, to the cheapest in each
    // stretch whose replays alone can.
    if found.is_none() && high > 0 && config.fill_loops {
        let filling = filling_loops(context, &blocked, forbidden, config, &fills);
        if !filling.is_empty() {
            found = replays(&filling)?;
            loops = filling;
        }
    }
    let Some((counts, cap)) = found else {
        return Err(PlanError::Infeasible {
            target,
            reason: "the loops cannot add up to the target".into(),
        });
    };
    Ok((route(forbidden, &loops, &counts), cap))
}

/// Frames that no loop may hold; shape (num_frames,): the kept protected segments, less up to
/// `overlap` frames at each end of those of the analysis, but never the middle frame (so a
/// loop, which cannot jump over a blocked frame, never holds a segment whole, nor more than
/// `overlap` frames of one). A `--keep` range is blocked whole: the user's frames never replay.
fn loop_blocked(protection: &Protection, overlap: usize) -> Vec<bool> {
    let mut blocked = vec![false; protection.user_drop.len()];
    for s in protection.segments.iter().filter(|s| s.fate == SegmentFate::Kept) {
        let overlap = if s.origin == SegmentOrigin::Analysis { overlap } else { 0 };
        let edge = overlap.min(s.range.len().saturating_sub(1) / 2);
        blocked[s.range.start + edge..s.range.end - edge].fill(true);
    }
    blocked
}

/// Disjoint loops, cheapest first; `protected` marks the frames they may not hold.
fn choose_loops(
    context: &Context,
    protected: &[bool],
    forbidden: &[bool],
    config: &PlanConfig,
) -> Vec<Loop> {
    let costs = &context.costs;
    let blocked = blocked_prefix(context, protected, forbidden);
    let mut all: Vec<Loop> = costs
        .candidates()
        .iter()
        .filter(|c| c.to - c.from >= context.frames.min_loop && blocked[c.to] == blocked[c.from])
        .map(|c| Loop {
            range: c.from..c.to,
            cost: loop_cost(context, config, &(c.from..c.to), c.cost),
        })
        .collect();
    // Stretches without a good cut point get their cheapest loop: any loop when the clip has
    // no other, else only one within FALLBACK_MAX_NORMALIZED of the threshold.
    let none_yet = all.is_empty();
    for stretch in free_stretches(&blocked) {
        if all.iter().any(|l| l.range.start >= stretch.start && l.range.end <= stretch.end) {
            continue;
        }
        let Some(range) = cheapest_loop(context, &stretch, &|_| true) else { continue };
        let cut = context.cut_cost(range.start, range.end);
        if none_yet || costs.normalized(cut) <= FALLBACK_MAX_NORMALIZED {
            all.push(Loop { cost: loop_cost(context, config, &range, cut), range });
        }
    }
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

/// For loops whose replays cannot land on the target within the slack: in each stretch that
/// no loop may leave, the cheapest loop whose replays alone can (`fills`), whatever its cost.
fn filling_loops(
    context: &Context,
    protected: &[bool],
    forbidden: &[bool],
    config: &PlanConfig,
    fills: &dyn Fn(&Range<usize>) -> bool,
) -> Vec<Loop> {
    let blocked = blocked_prefix(context, protected, forbidden);
    free_stretches(&blocked)
        .iter()
        .filter_map(|stretch| cheapest_loop(context, stretch, fills))
        .map(|range| {
            let cut = context.cut_cost(range.start, range.end);
            Loop { cost: loop_cost(context, config, &range, cut), range }
        })
        .collect()
}

/// Prefix count of the frames that are `protected` (no loop may hold them) or `forbidden`;
/// length num_frames + 1.
fn blocked_prefix(context: &Context, protected: &[bool], forbidden: &[bool]) -> Vec<usize> {
    let mut blocked = vec![0usize; context.num_frames + 1];
    for f in 0..context.num_frames {
        blocked[f + 1] = blocked[f] + usize::from(protected[f] || forbidden[f]);
    }
    blocked
}

/// Cost of one replay of `range`, whose cut (from its end back to its start) costs `cut`.
fn loop_cost(context: &Context, config: &PlanConfig, range: &Range<usize>, cut: f32) -> f64 {
    let w = &config.weights;
    w.transition * context.costs.normalized(cut)
        + w.seam
        + w.stage * context.stage_distance(range.end, range.start)
        + w.excursion * context.excursion(range.start, range.end, range.clone())
}

/// Maximal stretches of frames that are neither protected nor forbidden, from the prefix count
/// `blocked` of those that are.
fn free_stretches(blocked: &[usize]) -> Vec<Range<usize>> {
    runs_where(blocked.len().saturating_sub(1), |f| blocked[f + 1] == blocked[f])
}

/// Largest cost (over the cut threshold) of a stretch's cheapest loop when the clip has loops
/// at good cut points elsewhere (a worse seam blends dissimilar poses).
const FALLBACK_MAX_NORMALIZED: f64 = 2.0;

/// Pairs examined per side of the search in [`cheapest_loop`]: stretches longer than this are
/// searched on a grid (at most `MAX_LOOP_GRID^2` costs).
const MAX_LOOP_GRID: usize = 400;

/// The loop `i..j` inside `stretch` (at least twice `min_run`, `min_loop` and 1 s long) of least transition cost, for a
/// stretch of common material without a good cut point (a local minimum of the cost below the
/// threshold): short clips and stretches between unique figures often have none, and without
/// a loop of their own they are never repeated, which left the whole expansion to replay one
/// calm stretch many times (cmu_martial_04 at 2x: one 1 s loop played 10 times) or, with no
/// loop at all, fell back to patch synthesis. The knapsack still prices the loop by its cost.
fn cheapest_loop(
    context: &Context,
    stretch: &Range<usize>,
    allowed: &dyn Fn(&Range<usize>) -> bool,
) -> Option<Range<usize>> {
    let run = context.frames.min_run;
    // Twice the shortest run and at least 1 s: a loop is mostly its own blend below that
    // (pirouette at 2x: a 0.5 s loop replayed 11 times, every frame of it blended).
    let shortest = (2 * run).max(context.fps.round() as usize).max(context.frames.min_loop);
    if stretch.len() < shortest {
        return None;
    }
    let step = stretch.len().div_ceil(MAX_LOOP_GRID).max(1);
    let mut best: Option<(f32, Range<usize>)> = None;
    for i in (stretch.start..=stretch.end - shortest).step_by(step) {
        for j in (i + shortest..=stretch.end).step_by(step).filter(|&j| allowed(&(i..j))) {
            let cost = context.cut_cost(i, j.min(context.num_frames - 1));
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, i..j));
            }
        }
    }
    best.map(|(_, range)| range)
}

/// What the knapsack charges besides the loops' own costs: `lambda` times each replayed loop's
/// energy (`energy`, one per loop) and `slack` per extra frame away from the wanted count.
struct Prices<'a> {
    lambda: f64,
    energy: &'a [f64],
    slack: f64,
}

/// The loops of an expansion with what bounds their replays: `common` output frames (the
/// target less the protected frames that play once) are played from `base_common` common frames
/// of the first pass and the replays, within `slack` of speed 1.
struct Fit<'a> {
    /// Frames per loop.
    lengths: &'a [usize],
    /// Protected frames per loop.
    protected: &'a [usize],
    common: usize,
    base_common: usize,
    slack: f64,
}

impl Fit<'_> {
    /// The cheapest replay counts of `table` (solved for these loops) whose extra frames lie
    /// in `bounds` and whose common frames can fill the target within the slack (with
    /// `replays_only`, the replays' common frames alone, so that the first pass plays at speed
    /// 1): a loop's protected frames replay at speed 1, so q of them leave q fewer output frames
    /// to q fewer common ones. Loops without protected frames fit at every count in the bounds.
    fn fitted(
        &self,
        table: &Replays,
        bounds: (usize, usize),
        wanted: usize,
        replays_only: bool,
    ) -> Option<Vec<usize>> {
        table.cheapest(bounds, wanted, |counts| self.fits(counts, replays_only))
    }

    /// Whether the loops replayed `counts` times land on the target within the slack, all
    /// common frames sharing it or, with `replays_only`, the replays' alone.
    fn fits(&self, counts: &[usize], replays_only: bool) -> bool {
        let sum = |per: &dyn Fn(usize) -> usize| -> usize {
            counts.iter().enumerate().map(|(l, &m)| m * per(l)).sum()
        };
        let extra = sum(&|l| self.lengths[l]);
        let replayed_protected = sum(&|l| self.protected[l]);
        let first_pass = if replays_only { 0 } else { self.base_common };
        let output = (first_pass + self.common - self.base_common).checked_sub(replayed_protected);
        let input = (first_pass + extra).checked_sub(replayed_protected);
        match (input, output) {
            (Some(input), Some(output)) if output > 0 => {
                (input as f64 / output as f64 - 1.0).abs() <= self.slack + 1e-9
            }
            _ => false,
        }
    }
}

/// The knapsack over the loops' replays: for every count of extra frames up to `high`, the
/// least cost of reaching it and how often each loop replays for it.
struct Replays<'a> {
    loops: &'a [Loop],
    /// Least cost per extra frames, `0..=high`.
    best: Vec<f64>,
    /// (loops, high + 1): replays of loop l in the cheapest way to e extra frames over loops
    /// `0..=l`.
    choice: Vec<u16>,
    /// What each extra frame away from the wanted count costs.
    slack_price: f64,
}

impl<'a> Replays<'a> {
    fn solve(loops: &'a [Loop], prices: &Prices<'_>, cap: usize, high: usize) -> Replays<'a> {
        let width = high + 1;
        let mut best = vec![f64::INFINITY; width];
        best[0] = 0.0;
        let mut choice = vec![0u16; loops.len() * width];
        for (index, l) in loops.iter().enumerate() {
            let len = l.range.len();
            let previous = best.clone();
            for e in 0..width {
                for m in 1..=cap.min(e / len) {
                    let value = previous[e - m * len]
                        + l.cost * (m * (m + 1) / 2) as f64
                        + prices.lambda * prices.energy[index] * m as f64;
                    if value < best[e] {
                        best[e] = value;
                        choice[index * width + e] = m as u16;
                    }
                }
            }
        }
        Replays { loops, best, choice, slack_price: prices.slack }
    }

    /// Replays per loop of the cheapest way to `e` extra frames.
    fn counts(&self, mut e: usize) -> Vec<usize> {
        let width = self.best.len();
        let mut counts = vec![0; self.loops.len()];
        for index in (0..self.loops.len()).rev() {
            let m = usize::from(self.choice[index * width + e]);
            counts[index] = m;
            e -= m * self.loops[index].range.len();
        }
        counts
    }

    /// The replay counts of least cost (plus the slack price away from `wanted`) with extra
    /// frames in `low..=high` that `accept` takes, or `None`.
    fn cheapest(
        &self,
        (low, high): (usize, usize),
        wanted: usize,
        accept: impl Fn(&[usize]) -> bool,
    ) -> Option<Vec<usize>> {
        let score = |e: usize| self.best[e] + self.slack_price * e.abs_diff(wanted) as f64;
        let mut order: Vec<usize> =
            (low..=high.min(self.best.len() - 1)).filter(|&e| self.best[e].is_finite()).collect();
        // Stable: of equal scores the fewest extra frames first.
        order.sort_by(|&a, &b| score(a).total_cmp(&score(b)));
        order.into_iter().map(|e| self.counts(e)).find(|counts| accept(counts))
    }
}

/// Replay counts reaching `low..=high` extra frames at least cost, or `None`.
#[cfg(test)]
fn knapsack(
    loops: &[Loop],
    prices: &Prices<'_>,
    cap: usize,
    low: usize,
    high: usize,
    wanted: usize,
) -> Option<Vec<usize>> {
    Replays::solve(loops, prices, cap, high).cheapest((low, high), wanted, |_| true)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::tests::fixture;
    use crate::plan::{PlanConfig, PlanInput, ScoredRange};

    #[test]
    fn loop_blocked_frees_the_edges_and_keeps_the_middle() {
        let protected =
            [ScoredRange { range: 10..30, score: 1.0 }, ScoredRange { range: 40..43, score: 1.0 }];
        let protection = Protection::new(50, &protected, &[], &[]).unwrap();
        let blocked = loop_blocked(&protection, 5);
        let frames: Vec<usize> = (0..50).filter(|&f| blocked[f]).collect();
        assert_eq!(frames, [(15..25).collect::<Vec<_>>(), vec![41]].concat());
        assert_eq!(loop_blocked(&protection, 0), protection.protected_mask());
        // A --keep range never opens its edges.
        let keep = [Range { start: 44, end: 50 }];
        let kept = Protection::new(50, &protected, &keep, &[]).unwrap();
        let blocked = loop_blocked(&kept, 5);
        assert!((44..50).all(|f| blocked[f]));
    }

    /// The fixture (the demo, its figures protected) and its plan context at the defaults.
    fn demo_context() -> (&'static crate::plan::tests::Fixture, Context) {
        let f = fixture();
        let input = PlanInput {
            motion: &f.motion,
            uniqueness: &f.uniqueness,
            protected: &f.protected,
            keep: &[],
            drop: &[],
            body: &f.body,
            costs: None,
        };
        (f, Context::new(&input, &PlanConfig::default()).unwrap())
    }

    #[test]
    fn replays_of_protected_edges_leave_the_slack_to_the_common_frames() {
        // 100 common output frames from 50 of the first pass and the replays, within 5%: a
        // 15-frame loop with 10 protected frames replayed 3 times reaches the knapsack's lower
        // bound (45 extra frames), but its 30 protected frames play at speed 1 and leave 65
        // common frames for 70 output frames (0.93). A dear 5-frame loop makes 50 extra frames.
        let loops = [Loop { range: 0..15, cost: 0.1 }, Loop { range: 20..25, cost: 10.0 }];
        let energy = [0.0, 0.0];
        let prices = Prices { lambda: 0.0, energy: &energy, slack: 0.1 };
        let edges = Fit {
            lengths: &[15, 5],
            protected: &[10, 0],
            common: 100,
            base_common: 50,
            slack: 0.05,
        };
        assert_eq!(knapsack(&loops, &prices, 3, 45, 55, 50), Some(vec![3, 0]));
        let table = Replays::solve(&loops, &prices, 3, 55);
        assert_eq!(edges.fitted(&table, (45, 55), 50, false), Some(vec![3, 1]));
        // Without the dear loop nothing fits.
        let fit = Fit { lengths: &[15], protected: &[10], ..edges };
        let table = Replays::solve(&loops[..1], &prices, 3, 55);
        assert_eq!(fit.fitted(&table, (45, 55), 50, false), None);
        // Replays without protected frames fit as the knapsack found them.
        let fit = Fit { protected: &[0, 0], ..edges };
        let table = Replays::solve(&loops, &prices, 3, 55);
        assert_eq!(fit.fitted(&table, (45, 55), 50, false), Some(vec![3, 0]));
    }

    #[test]
    fn filling_loops_are_the_cheapest_that_fill_in_each_free_stretch() {
        let (f, context) = demo_context();
        let protection = Protection::new(context.num_frames, &f.protected, &[], &[]).unwrap();
        let blocked = protection.protected_mask();
        let forbidden = vec![false; context.num_frames];
        // Lengths that are multiples of 45 frames (1.5 s) fill, say.
        let fills = |r: &Range<usize>| r.len() % 45 == 0;
        let loops = filling_loops(&context, &blocked, &forbidden, &PlanConfig::default(), &fills);
        let stretches = free_stretches(&blocked_prefix(&context, &blocked, &forbidden));
        assert!(!loops.is_empty());
        for l in &loops {
            assert!(fills(&l.range), "{:?}", l.range);
            let stretch = stretches.iter().find(|s| s.contains(&l.range.start)).unwrap();
            assert!(l.range.end <= stretch.end && !blocked[l.range.clone()].contains(&true));
            let best = cheapest_loop(&context, stretch, &fills).unwrap();
            assert_eq!(best, l.range);
        }
    }

    #[test]
    fn cheapest_loop_is_the_least_cost_pair_of_at_least_a_second() {
        let (_, context) = demo_context();
        let shortest = (2 * context.frames.min_run).max(context.fps.round() as usize);
        let stretch = 100..100 + 3 * shortest;
        let found = cheapest_loop(&context, &stretch, &|_| true).unwrap();
        assert!(found.start >= stretch.start && found.end <= stretch.end, "{found:?}");
        assert!(found.len() >= shortest, "{found:?}");
        let cost = context.cut_cost(found.start, found.end);
        for i in stretch.start..=stretch.end - shortest {
            for j in i + shortest..=stretch.end {
                assert!(cost <= context.cut_cost(i, j), "{i}..{j} is cheaper than {found:?}");
            }
        }
        assert!(cheapest_loop(&context, &(100..100 + shortest - 1), &|_| true).is_none());
        // Restricted to lengths that are multiples of 7, it is the least cost pair of those.
        let sevens = cheapest_loop(&context, &stretch, &|r| r.len() % 7 == 0).unwrap();
        assert_eq!(sevens.len() % 7, 0, "{sevens:?}");
        for i in stretch.start..=stretch.end - shortest {
            for j in (i + shortest..=stretch.end).filter(|j| (j - i) % 7 == 0) {
                assert!(context.cut_cost(sevens.start, sevens.end) <= context.cut_cost(i, j));
            }
        }
        let blocked: Vec<usize> = [0, 0, 1, 1, 1, 2, 2, 2, 2].to_vec();
        assert_eq!(free_stretches(&blocked), vec![0..1, 2..4, 5..8]);
    }
}
