//! The expansion that repeats every part of the clip alike: the clip split into phrases of
//! [`MIN_PHRASE_SECS`] to [`MAX_PHRASE_SECS`], each played `k` or `k + 1` times (`k` the whole
//! number of times the target holds the clip), in a row or, where phrases that follow each other
//! close into a cycle at a cheap jump, in rounds of that cycle (see [`cycles`]), so that the result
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
    let mut counts = counts.into_iter();
    let plays: Vec<Play> = all
        .iter()
        .map(|&phrase| {
            let count = if once(&phrase) { 1 } else { counts.next().unwrap_or(1) };
            Play { phrase, count, free: !once(&phrase) }
        })
        .collect();
    // Runs of free phrases that follow each other in the clip play as cycles.
    let mut route: Route = Vec::new();
    let mut start = 0;
    while start < plays.len() {
        let mut end = start + 1;
        if plays[start].free {
            while end < plays.len()
                && plays[end].free
                && plays[end].phrase.0 == plays[end - 1].phrase.1
            {
                end += 1;
            }
        }
        route.extend(cycles(&plays[start..end], &seam));
        start = end;
    }
    Ok(route)
}

/// A phrase of the clip (`p..q` as `(p, q)`) and how often it plays.
#[derive(Clone, Copy, Debug)]
struct Play {
    phrase: (usize, usize),
    count: usize,
    /// Not protected and not too short to replay.
    free: bool,
}

/// The route of `run` (phrases that follow each other in the clip), cut into cycles: a
/// cycle of phrases `i..=j` plays in rounds, each round its phrases in clip order and then a
/// jump back from the end of `j` to the start of `i`, as often as the least count among them
/// (a phrase that plays once more repeats in a row in the first round); a cycle of one phrase
/// is that phrase's replays in a row. The cut minimizes the summed `seam` of every jump back
/// (the one that closes a cycle no dearer than the dearest jump of a phrase in it, so no jump
/// is worse than the phrases in a row would make, nor than a jump of median cost, 1: *measured
/// here*, test_mocapbank's 7-15 s closed a 4.4 s cycle at 3.8 that way, and its patch fit at
/// 2x played 1.30x faster in pose space, its speed check choosing a plan of coverage 0.37),
/// the longer cycle on a tie: the replays
/// spread over the run instead of one short phrase over and over (a stutter at large
/// factors), and fewer jumps where a cycle closes about as cheaply as a phrase.
fn cycles(run: &[Play], seam: &impl Fn(usize, usize) -> f64) -> Route {
    let m = run.len();
    let own = |x: &Play| seam(x.phrase.0, x.phrase.1);
    // The summed seam of the cycle i..=j, or None where it may not close.
    let cycle = |i: usize, j: usize| -> Option<f64> {
        let members = &run[i..=j];
        let rounds = members.iter().map(|x| x.count).min().unwrap_or(1);
        let extras: f64 = members.iter().map(|x| (x.count - rounds) as f64 * own(x)).sum();
        if i == j {
            return Some(rounds.saturating_sub(1) as f64 * own(&run[i]) + extras);
        }
        let close = seam(run[i].phrase.0, run[j].phrase.1);
        let dearest = members.iter().map(own).fold(f64::NEG_INFINITY, f64::max);
        (close <= dearest.min(1.0)).then(|| rounds.saturating_sub(1) as f64 * close + extras)
    };
    // best[j]: least summed seam of the first j phrases, with the start of the last cycle.
    let mut best: Vec<(f64, usize)> = vec![(0.0, 0); m + 1];
    for j in 1..=m {
        best[j] = (0..j)
            .filter_map(|i| cycle(i, j - 1).map(|c| (best[i].0 + c, i)))
            .fold((f64::INFINITY, j - 1), |a, b| if b.0 < a.0 - 1e-9 { b } else { a });
    }
    let mut bounds = vec![m];
    while let Some(&j) = bounds.last().filter(|&&j| j > 0) {
        bounds.push(best[j].1);
    }
    bounds.reverse();
    let mut route = Route::new();
    for w in bounds.windows(2) {
        let members = &run[w[0]..w[1]];
        let rounds = members.iter().map(|x| x.count).min().unwrap_or(1);
        for round in 0..rounds {
            for x in members {
                let plays = if round == 0 { x.count - rounds + 1 } else { 1 };
                route.extend(std::iter::repeat_n(x.phrase.0..x.phrase.1, plays));
            }
        }
    }
    route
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

#[cfg(test)]
mod tests {
    use super::*;

    fn run(counts: &[usize]) -> Vec<Play> {
        counts
            .iter()
            .enumerate()
            .map(|(i, &count)| Play { phrase: (10 * i, 10 * (i + 1)), count, free: true })
            .collect()
    }

    fn starts(route: &Route) -> Vec<usize> {
        route.iter().map(|r| r.start).collect()
    }

    /// A run whose end jumps back to its start as cheaply as its phrases jump back to theirs
    /// plays in rounds (a phrase's extra play in a row in the first); one whose end jumps back
    /// dearer than any phrase, or than a median jump, plays each phrase's replays in a row; a
    /// cheap close over part of the run makes a cycle of that part only.
    #[test]
    fn phrases_that_follow_each_other_play_in_rounds_where_the_run_closes_cheaply() {
        let plays = run(&[3, 4, 3]);
        let cheap = |p: usize, q: usize| if (p, q) == (0, 30) { 0.5 } else { 1.0 };
        assert_eq!(starts(&cycles(&plays, &cheap)), [0, 10, 10, 20, 0, 10, 20, 0, 10, 20]);
        let dear = |p: usize, q: usize| if q - p > 10 { 1.5 } else { 1.0 };
        assert_eq!(starts(&cycles(&plays, &dear)), [0, 0, 0, 10, 10, 10, 10, 20, 20, 20]);
        // Only the first two close within the dearest of their own jumps.
        let part = |p: usize, q: usize| match (p, q) {
            (0, 20) => 0.8,
            (0, 30) | (10, 30) => 5.0,
            _ => 1.0,
        };
        assert_eq!(starts(&cycles(&run(&[2, 2, 2]), &part)), [0, 10, 0, 10, 20, 20]);
        // A close cheaper than the phrases' own jumps but dearer than a median jump (1).
        let poor = |p: usize, q: usize| if q - p > 10 { 2.0 } else { 3.0 };
        assert_eq!(starts(&cycles(&run(&[2, 2]), &poor)), [0, 0, 10, 10]);
        // Played once each: nothing jumps back.
        assert_eq!(starts(&cycles(&run(&[1, 1]), &cheap)), [0, 10]);
    }
}
