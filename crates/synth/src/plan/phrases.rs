//! The expansion that repeats every part of the clip alike: the clip split into phrases of
//! [`MIN_PHRASE_SECS`] to [`MAX_PHRASE_SECS`], each played `k` or `k + 1` times in a row before
//! the next one (`k` the whole number of times the target holds the clip), so that the result
//! plays every frame about equally often and, unlike a plan that can loop only where the good
//! cut points are (often the calm stretches), at the clip's own mean speed. A loop chain of
//! video textures (Schodl et al., SIGGRAPH 2000) with one loop per phrase.
//!
//! The phrase boundaries minimize the summed cost of the jumps back (a phrase `p..q` replayed
//! jumps from `q - 1` to `p`; 1 = the median over the lengths allowed, at least the cut
//! threshold), plus the loop's excursion from the floor range as the planner weighs it. Which
//! phrases play once more (when the target is not a whole multiple of the clip) is a knapsack
//! over their lengths and speeds that lands within [`LENGTH_SLACK`] of the target (the plan's
//! slack takes the rest) at the clip's mean speed, and, for `k = 1`, with cheap jumps.

use super::chain::{SPEED_WEIGHT, SpeedSums, median_cost};
use super::summarize::Route;
use super::{Context, PlanError};

/// Shortest phrase, seconds.
const MIN_PHRASE_SECS: f64 = 1.0;

/// Longest phrase, seconds.
const MAX_PHRASE_SECS: f64 = 3.0;

/// Share of the target by which the route may be shorter or longer than it (the plan's common
/// speed takes it up).
const LENGTH_SLACK: f64 = 0.03;

/// Weight of the route's length off the target (1 = all of [`LENGTH_SLACK`]) against a jump of
/// median cost.
const LENGTH_WEIGHT: f64 = 1.0;

/// Finest bin of the extra phrases' summed speed excess, as a share of the target (a bin of
/// 0.5 % of the played speed).
const SPEED_BIN: f64 = 0.005;

/// Most bins of the summed speed excess (coarser bins for a clip whose phrases differ more).
const MAX_BINS: usize = 256;

/// Most cells of the knapsack's choice table (phrases times extra lengths times bins, a byte
/// each): 16 Mi, coarser bins past it.
const MAX_CELLS: usize = 1 << 24;

/// The route of about `target` frames (`target > context.num_frames`), or an error for a clip
/// too short to repeat or a target the phrases cannot reach. A phrase with a frame of
/// `protected` (shape (num_frames,)) plays once; the others fill the rest of the target.
pub(super) fn phrases(
    context: &Context,
    target: usize,
    excursion: f64,
    protected: &[bool],
) -> Result<Route, PlanError> {
    let s = context.num_frames;
    if target <= s {
        return Err(PlanError::Infeasible { target, reason: "phrases only lengthen".into() });
    }
    let min_len = ((MIN_PHRASE_SECS * context.fps).round() as usize).max(context.frames.min_run);
    let max_len = ((MAX_PHRASE_SECS * context.fps).round() as usize).max(2 * min_len);
    if s < min_len {
        return Err(PlanError::TooShort { frames: s, needed: min_len });
    }
    // Replaying p..q jumps from q - 1 to p: the cost of playing p after q - 1 (the clip's last
    // frame stands for the one after it).
    let jump = |p: usize, q: usize| f64::from(context.cut_cost(q.min(s - 1), p));
    let lengths = |q: usize| (q.saturating_sub(max_len)..=q.saturating_sub(min_len)).rev();
    let scale = median_cost(
        (min_len..=s).flat_map(|q| lengths(q).map(move |p| context.cut_cost(q.min(s - 1), p))),
    )
    .max(f64::from(context.costs.threshold()).max(1e-12));
    let seam = |p: usize, q: usize| jump(p, q) / scale + excursion * context.excursion(p, q, p..q);
    // The phrases of a..b: best[q - a], the least summed seam cost of phrases covering a..q,
    // with the last phrase's start; a run shorter than two phrases but longer than the
    // longest is one phrase.
    let split = |a: usize, b: usize| -> Vec<(usize, usize)> {
        let mut best: Vec<Option<(f64, usize)>> = vec![None; b - a + 1];
        best[0] = Some((0.0, a));
        for q in a + min_len..=b {
            // The shortest phrase of equal cost: finer pieces for the knapsack.
            best[q - a] = (q.saturating_sub(max_len).max(a)..=q - min_len)
                .rev()
                .filter_map(|p| best[p - a].map(|(c, _)| (c + seam(p, q), p)))
                .min_by(|x, y| x.0.total_cmp(&y.0));
        }
        let mut bounds = vec![b];
        if best[b - a].is_none() {
            bounds.push(a);
        }
        while let Some(&q) = bounds.last().filter(|&&q| q > a) {
            let Some((_, p)) = best[q - a] else { break };
            bounds.push(p);
        }
        bounds.reverse();
        bounds.windows(2).map(|w| (w[0], w[1])).collect()
    };
    // The clip in runs of protected frames, each one phrase played once, and free runs split
    // into phrases (one shorter than the shortest phrase plays once too).
    let is_protected = |f: usize| protected.get(f).copied().unwrap_or(false);
    let mut all: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    while start < s {
        let flag = is_protected(start);
        let end = (start..s).find(|&f| is_protected(f) != flag).unwrap_or(s);
        if flag {
            all.push((start, end));
        } else {
            all.extend(split(start, end));
        }
        start = end;
    }
    let once = |&(p, q): &(usize, usize)| q - p < min_len || is_protected(p);
    let free: Vec<(usize, usize)> = all.iter().filter(|p| !once(p)).copied().collect();
    let fixed: usize = all.iter().filter(|p| once(p)).map(|(p, q)| q - p).sum();
    let Some(rest) = target.checked_sub(fixed).filter(|_| !free.is_empty()) else {
        return Err(PlanError::Infeasible { target, reason: "every phrase is protected".into() });
    };
    let counts = counts(context, &free, rest, target, &seam)?;
    let mut route: Route = Vec::new();
    let mut counts = counts.into_iter();
    for phrase in &all {
        let count = if once(phrase) { 1 } else { counts.next().unwrap_or(1) };
        route.extend(std::iter::repeat_n(phrase.0..phrase.1, count));
    }
    Ok(route)
}

/// How often each of `phrases` plays: `k` or `k + 1` times, together `length` frames within
/// [`LENGTH_SLACK`] of `target` (the whole route's length). A knapsack over the extra length (0/1 per phrase) and the extra phrases' summed
/// speed excess (each phrase's mean joint speed over the clip's, minus 1, times its length;
/// in bins of [`SPEED_BIN`] of the target, at most [`MAX_BINS`]), minimizing
/// [`SPEED_WEIGHT`] times the route's speed off the clip's, plus each extra phrase's `seam`
/// when `k` is 1 (where the other phrases do not jump), plus the length left off: a calm
/// phrase and a lively one replayed together play at the clip's speed.
fn counts(
    context: &Context,
    phrases: &[(usize, usize)],
    length: usize,
    target: usize,
    seam: &impl Fn(usize, usize) -> f64,
) -> Result<Vec<usize>, PlanError> {
    let s: usize = phrases.iter().map(|(p, q)| q - p).sum();
    let k = length / s.max(1);
    if k == 0 {
        return Err(PlanError::Infeasible { target, reason: "phrases only lengthen".into() });
    }
    let extra = length - k * s;
    let slack = (LENGTH_SLACK * target as f64).floor() as usize;
    let top = extra + slack;
    let speeds = SpeedSums::new(&context.energy);
    let excess: Vec<f64> = phrases
        .iter()
        .map(|&(p, q)| (speeds.ratio(speeds.sum(p..q), q - p) - 1.0) * (q - p) as f64)
        .collect();
    let reach: f64 = excess.iter().map(|x| x.abs()).sum();
    let cells = phrases.len().max(1) * (top + 1);
    let max_bins = MAX_BINS.min(MAX_CELLS / cells).max(1);
    let width = (SPEED_BIN * target as f64).max(2.0 * reach / max_bins as f64).max(1e-9);
    let steps: Vec<i64> = excess.iter().map(|x| (x / width).round() as i64).collect();
    let below: i64 = steps.iter().filter(|&&d| d < 0).sum();
    let bins = (steps.iter().map(|d| d.abs()).sum::<i64>() + 1) as usize;
    let origin = (-below) as usize;
    let price = |&(p, q): &(usize, usize)| if k == 1 { seam(p, q) } else { 0.0 };
    // cost[e * bins + b]: least price of extra phrases among the first i with extra length e
    // and summed excess bin b - origin; taken[i]: whether phrase i is one of them there.
    let at = |e: usize, b: usize| e * bins + b;
    let mut cost = vec![f64::INFINITY; (top + 1) * bins];
    cost[at(0, origin)] = 0.0;
    let mut taken = vec![Vec::new(); phrases.len()];
    for (i, phrase) in phrases.iter().enumerate() {
        let (len, price, step) = (phrase.1 - phrase.0, price(phrase), steps[i]);
        let mut next = cost.clone();
        let mut took = vec![false; cost.len()];
        for e in len..=top {
            for b in 0..bins {
                let Some(from) = b.checked_add_signed(-step as isize).filter(|&f| f < bins) else {
                    continue;
                };
                let take = cost[at(e - len, from)] + price;
                if take < next[at(e, b)] {
                    next[at(e, b)] = take;
                    took[at(e, b)] = true;
                }
            }
        }
        cost = next;
        taken[i] = took;
    }
    let score = |e: usize, b: usize| {
        let speed_off = (b as f64 - origin as f64).abs() * width / target as f64;
        cost[at(e, b)]
            + SPEED_WEIGHT * speed_off
            + LENGTH_WEIGHT * e.abs_diff(extra) as f64 / slack.max(1) as f64
    };
    let ends = (extra.saturating_sub(slack)..=top)
        .filter(|&e| k > 1 || e > 0)
        .flat_map(|e| (0..bins).map(move |b| (e, b)))
        .filter(|&(e, b)| cost[at(e, b)].is_finite());
    let Some((mut e, mut b)) = ends.min_by(|&x, &y| score(x.0, x.1).total_cmp(&score(y.0, y.1)))
    else {
        return Err(PlanError::Infeasible {
            target,
            reason: "no set of phrases repeated lands on the target".into(),
        });
    };
    let mut counts = vec![k; phrases.len()];
    for i in (0..phrases.len()).rev() {
        if taken[i][at(e, b)] {
            counts[i] += 1;
            e -= phrases[i].1 - phrases[i].0;
            b = b.checked_add_signed(-steps[i] as isize).unwrap_or(b);
        }
    }
    Ok(counts)
}
