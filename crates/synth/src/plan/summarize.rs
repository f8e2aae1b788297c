//! Summaries to an exact length: dynamic programming over (source frame, output frames so far)
//! with forward jumps, temporal seam carving with graph jumps (cf. Bennett and McMillan,
//! Computational Time-Lapse Video, SIGGRAPH 2007).
//!
//! State (t, n): frame t was just played and n frames have been played, the current run being
//! at least `min_run` long. Moves: play t + 1 (cost: the calm term of a common frame); or jump
//! from t to a good cut point b > t + 1 and play b..b + min_run (cost: transition, seam, stage
//! and the skipped frames' uniqueness and duration). Protected frames are never skipped,
//! forbidden frames never played, and a jump lands far enough before a protected frame to blend
//! its mismatch ([`LANDING_MISMATCH_FACTOR`]). A summary may start after frame 0 and end before the last frame (paying for the
//! skipped frames). The played count n ends within the speed slack of the target.
//!
//! Complexity: O(S * N' * (1 + c)) time and 8 S N' bytes at most, with S source frames, N' <=
//! (1 + slack) N output frames and c the good cut points per frame (0.4 on the demo); S = N =
//! 1100 is about 1.3 M relaxations (a few ms). Only the [`Band`] of counts that can still end
//! on the target is stored and visited (the protected frames bound it from both sides). Tables
//! above `max_dp_cells` (S N', unbanded) are refused.

use std::ops::Range;

use super::balance;
use super::config::PlanConfig;
use super::segments::Protection;
use super::{Context, PlanError};
use crate::runs::runs_where;

const PLAY: u32 = u32::MAX;
const START: u32 = u32::MAX - 1;

/// A route: the source runs played, in output order.
pub(crate) type Route = Vec<Range<usize>>;

/// Share of a long clip's summary kept for common material before spans are planned.
const COMMON_RESERVE: f64 = 0.2;

/// How much faster than the render's blend rate (`blend_mismatch_per_sec`) a jump that lands
/// just before a kept run may blend its mismatch: the common frames between the landing and the
/// run are all the blend gets. *Measured here* (0.5x summaries, after clean-up): on ballet a
/// bridge blended at 3.3 times the rate left a step of 1.5 times the source's largest, one at
/// 2.5 times 1.1 times; at 2 times neither ballet nor dancing41-1 steps above the source's
/// largest, while the render's own rate (1) cost dancing41-1 7% of its distinctive windows.
const LANDING_MISMATCH_FACTOR: f64 = 2.0;

/// Largest summary table (source frames x output frames) that the speed balance re-plans: it
/// costs up to 15 tables (see `balance`).
const BALANCE_MAX_CELLS: usize = 4_000_000;

/// Dropped segments a span tries to restore, most unique first (each try is one table).
const MAX_RESTORES_PER_SPAN: usize = 8;

/// Which ends of a span the summary must play: a span that continues a previous one starts at
/// its first frame, one that a later span continues ends at its last frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Pins {
    start: bool,
    end: bool,
}

/// The summary, dropping the least unique segments while the target cannot hold them. Clips
/// whose whole table would exceed `max_dp_cells` are summarized span by span
/// ([`summarize_spans`]).
pub(crate) fn summarize_dropping(
    context: &Context,
    protection: &mut Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<Route, PlanError> {
    let route = summarize_dropping_with_tables(context, protection, target, config);
    // The tables are kept between the solves of one summary only.
    TABLES.with_borrow_mut(|tables| *tables = Tables::default());
    route
}

/// The DP tables of [`summarize`] (costs and back pointers, one cell per (source frame,
/// output count)), kept on the thread between the solves of one summary: a long summary solves
/// up to 15 tables per span, and each fresh table of tens of MiB paid its page faults again
/// (about a third of the time of a 20,000-frame summary, by `perf`).
#[derive(Default)]
struct Tables {
    cost: Vec<f32>,
    back: Vec<u32>,
}

thread_local! {
    static TABLES: std::cell::RefCell<Tables> = std::cell::RefCell::new(Tables::default());
}

fn summarize_dropping_with_tables(
    context: &Context,
    protection: &mut Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<Route, PlanError> {
    let s = context.num_frames;
    let high = ((target as f64 * (1.0 + config.max_speed_slack)).floor() as usize).min(s);
    let cells = s.saturating_mul(high + 1);
    if cells > config.max_dp_cells {
        return summarize_spans(context, protection, target, config, cells);
    }
    let route = loop {
        if protection.kept_frames() <= target
            && let Some(route) = try_summary(context, protection, target, config)?
        {
            break route;
        }
        if !protection.drop_least_unique() {
            return Err(PlanError::Infeasible {
                target,
                reason: "the --keep ranges, or the clip's cut points, do not allow it".into(),
            });
        }
    };
    // Dropping least unique first may have freed room for a shorter, less unique segment.
    let mut route = route;
    for index in protection.dropped_by_score() {
        protection.set_kept(index, true);
        match (protection.kept_frames() <= target)
            .then(|| try_summary(context, protection, target, config))
            .transpose()?
            .flatten()
        {
            Some(better) => route = better,
            None => protection.set_kept(index, false),
        }
    }
    if cells > BALANCE_MAX_CELLS || config.speed_tolerance <= 0.0 {
        return Ok(route);
    }
    // The speed balance (see `balance`) on the common frames, with the protection now settled.
    let (protected, forbidden) = (protection.protected_mask(), protection.forbidden_mask());
    let base = config.weights.calm;
    // Mean played energy off the aim (`speed_target` - 1).
    let off_aim =
        |r: &Route| balance::played_energy(&context.energy, r) - (config.speed_target - 1.0);
    let solve = |lambda: f64| -> Result<Option<(Route, f64)>, PlanError> {
        if lambda == base {
            return Ok(Some((route.clone(), off_aim(&route))));
        }
        let found =
            summarize(context, &protected, &forbidden, target, Pins::default(), config, lambda)?;
        Ok(found.map(|r| {
            let energy = off_aim(&r);
            (r, energy)
        }))
    };
    Ok(balance::balanced(base, config.speed_tolerance, solve)?.unwrap_or(route))
}

fn try_summary(
    context: &Context,
    protection: &Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<Option<Route>, PlanError> {
    let (protected, forbidden) = (protection.protected_mask(), protection.forbidden_mask());
    summarize(context, &protected, &forbidden, target, Pins::default(), config, config.weights.calm)
}

/// Summaries of long clips in bounded memory and linear time: the clip is cut into spans of
/// about `max_cost_frames / 2` frames (fewer when `max_dp_cells` is small) at boundaries in common,
/// playable material; each span gets its share of the target (its protected frames plus its
/// share of the common frames, by the common frames it has) and is summarized on its own, with
/// per-frame transition costs of its own (the whole clip's lie on a coarse grid), dropping and
/// restoring its own least unique segments. Consecutive spans join without a cut: the frames
/// on both sides of a boundary are played. Cuts stay inside spans, so no jump skips more than
/// about one span; order, protection and the speed slack hold as in the one-table summary.
///
/// Cost: O(S * L) time and O(L^2) memory for S frames and spans of L frames, against
/// O(S * N) for the one table. `cells` is the size of that one table, for the error when no
/// span length fits the limit.
fn summarize_spans(
    context: &Context,
    protection: &mut Protection,
    target: usize,
    config: &PlanConfig,
    cells: usize,
) -> Result<Route, PlanError> {
    let run = context.frames.min_run;
    // Spans end up to 1.5 nominal lengths long; their tables stay within the limit, and their
    // per-frame costs (quadratic in the span) within the cost grid. Half the grid: the costs of
    // all spans take time linear in the clip, `S * max_cost_frames / 2` pairs.
    let by_cells = ((config.max_dp_cells as f64).sqrt() / 1.5).floor() as usize;
    let nominal = (config.max_cost_frames / 2).min(by_cells);
    if nominal < 8 * run.max(context.frames.window) {
        return Err(PlanError::TooLarge { cells, limit: config.max_dp_cells });
    }
    let infeasible = |reason: String| PlanError::Infeasible { target, reason };
    // Leave every span room for common material (landing runs, blends): protected frames take
    // at most `1 - COMMON_RESERVE` of the target, the least unique segments dropped first
    // (the spans restore the most unique of them where they fit).
    let room = target - (target as f64 * COMMON_RESERVE).ceil() as usize;
    while protection.kept_frames() > room {
        if !protection.drop_least_unique() {
            break;
        }
    }
    if protection.kept_frames() > target {
        return Err(infeasible("the --keep ranges are longer than the target".into()));
    }
    let (protected, forbidden) = (protection.protected_mask(), protection.forbidden_mask());
    let mut spans = span_bounds(&protected, &forbidden, run, nominal);
    let mut shares = span_shares(&protected, &forbidden, &spans, target);
    // A span without a summary of its share is merged with its neighbour (more cut points,
    // room to shift frames between them) and planned again.
    let longest = 3 * nominal;
    let mut done: Vec<Route> = Vec::with_capacity(spans.len());
    let mut index = 0;
    while index < spans.len() {
        let span = spans[index].clone();
        let pins = Pins { start: index > 0, end: index + 1 < spans.len() };
        let sub = context.span(span.clone(), config);
        // Dropping a unique segment is the last resort: first merge with a neighbour while the
        // merged span stays within `longest` frames and its table within the limit.
        let neighbour =
            if index + 1 < spans.len() { Some(index + 1) } else { index.checked_sub(1) };
        let can_grow = neighbour.is_some_and(|other| {
            let frames = span.len() + spans[other].len();
            let share = shares[index] + shares[other];
            let high = ((share as f64 * (1.0 + config.max_speed_slack)) as usize).min(frames);
            frames <= longest && frames.saturating_mul(high + 1) <= config.max_dp_cells
        });
        let mut result =
            summarize_span(&sub, protection, &span, shares[index], pins, false, config)?;
        if result.is_none() && !can_grow {
            result = summarize_span(&sub, protection, &span, shares[index], pins, true, config)?;
        }
        let merge_with = match result {
            // Frames a span gave up (dropped segments) go to the next span, so the shares
            // still sum to the target.
            Some((runs, played)) if played == shares[index] || index + 1 < spans.len() => {
                let given_up = shares[index] - played;
                shares[index] = played;
                if let Some(next) = shares.get_mut(index + 1) {
                    *next += given_up;
                }
                done.push(
                    runs.into_iter().map(|r| r.start + span.start..r.end + span.start).collect(),
                );
                index += 1;
                continue;
            }
            // The last span gave frames up: plan it again together with the one before.
            Some(_) if index > 0 => {
                done.pop();
                index -= 1;
                index + 1
            }
            Some(_) => {
                return Err(infeasible(
                    "the --keep ranges, or the clip's cut points, do not allow it".into(),
                ));
            }
            None if !can_grow => {
                return Err(infeasible(
                    "the --keep ranges, or the clip's cut points, do not allow it".into(),
                ));
            }
            None if index + 1 < spans.len() => index + 1,
            None if index > 0 => {
                done.pop();
                index -= 1;
                index + 1
            }
            None => {
                return Err(infeasible(
                    "the --keep ranges, or the clip's cut points, do not allow it".into(),
                ));
            }
        };
        spans[index].end = spans[merge_with].end;
        shares[index] += shares[merge_with];
        spans.remove(merge_with);
        shares.remove(merge_with);
    }
    let mut route: Route = Vec::new();
    for run in done.into_iter().flatten() {
        match route.last_mut() {
            Some(last) if last.end == run.start => last.end = run.end,
            _ => route.push(run),
        }
    }
    Ok(route)
}

/// One span's summary (frames of the span) and the frames it plays; with `drop`, dropping the
/// least unique segments inside it while it cannot hold them (their frames leave the share)
/// and then restoring the most unique ones that fit (theirs come back). `None` if there is no
/// summary of `share` frames (with `drop`: even without the span's droppable segments).
#[allow(clippy::too_many_arguments)]
fn summarize_span(
    sub: &Context,
    protection: &mut Protection,
    span: &Range<usize>,
    share: usize,
    pins: Pins,
    drop: bool,
    config: &PlanConfig,
) -> Result<Option<(Route, usize)>, PlanError> {
    let kept_in = |protection: &Protection| -> usize {
        protection.protected_mask()[span.clone()].iter().filter(|p| **p).count()
    };
    let attempt = |protection: &Protection, share: usize| -> Result<Option<Route>, PlanError> {
        let protected = &protection.protected_mask()[span.clone()];
        let forbidden = &protection.forbidden_mask()[span.clone()];
        if protected.iter().filter(|p| **p).count() > share {
            return Ok(None);
        }
        summarize(sub, protected, forbidden, share, pins, config, config.weights.calm)
    };
    // A dropped segment's frames leave the span's share (the caller passes them on).
    let mut share = share;
    let mut route = loop {
        if let Some(route) = attempt(protection, share)? {
            break route;
        }
        let before = kept_in(protection);
        if !drop || !protection.drop_least_unique_in(span) {
            return Ok(None);
        }
        share = share.saturating_sub(before - kept_in(protection));
    };
    for index in protection.dropped_by_score_in(span).into_iter().take(MAX_RESTORES_PER_SPAN) {
        let length = protection.segments[index].range.len();
        protection.set_kept(index, true);
        match attempt(protection, share + length)? {
            Some(better) => {
                route = better;
                share += length;
            }
            None => protection.set_kept(index, false),
        }
    }
    Ok(Some((route, share)))
}

/// Spans of about `nominal` frames covering `0..S`: each boundary is the frame nearest the
/// ideal position with `run` free frames (neither protected nor forbidden) on each side, and
/// every span is at least half the nominal length; without such a frame the span grows.
pub(super) fn span_bounds(
    protected: &[bool],
    forbidden: &[bool],
    run: usize,
    nominal: usize,
) -> Vec<Range<usize>> {
    let s = protected.len();
    let blocked = prefix((0..s).map(|f| f64::from(u8::from(protected[f] || forbidden[f]))));
    let clear = |f: usize| f >= run && f + run <= s && blocked[f + run] - blocked[f - run] < 0.5;
    let half = nominal / 2;
    let mut spans = Vec::new();
    let mut start = 0;
    while start + nominal + half <= s {
        let (low, high) = (start + half, s - half);
        let ideal = start + nominal;
        let boundary = (0..=(high - low))
            .flat_map(|d| [ideal.checked_sub(d), ideal.checked_add(d)])
            .flatten()
            .filter(|f| (low..=high).contains(f))
            .take_while(|f| f.abs_diff(ideal) <= high - low)
            .find(|&f| clear(f));
        let Some(boundary) = boundary else { break };
        spans.push(start..boundary);
        start = boundary;
    }
    spans.push(start..s);
    spans
}

/// Frames of the target each span plays: its protected frames plus the common share
/// `(target - protected) * common_in_span / common`, rounded by largest remainder so that the
/// shares sum to `target` (which must hold every protected frame).
pub(super) fn span_shares(
    protected: &[bool],
    forbidden: &[bool],
    spans: &[Range<usize>],
    target: usize,
) -> Vec<usize> {
    let count = |span: &Range<usize>, what: &dyn Fn(usize) -> bool| {
        span.clone().filter(|&f| what(f)).count()
    };
    let kept: Vec<usize> = spans.iter().map(|r| count(r, &|f| protected[f])).collect();
    let common: Vec<usize> =
        spans.iter().map(|r| count(r, &|f| !protected[f] && !forbidden[f])).collect();
    let (total_kept, total_common) = (kept.iter().sum::<usize>(), common.iter().sum::<usize>());
    let wanted = target.saturating_sub(total_kept) as f64;
    let ratio = if total_common > 0 { wanted / total_common as f64 } else { 0.0 };
    let exact: Vec<f64> = common.iter().map(|&c| c as f64 * ratio).collect();
    let mut shares: Vec<usize> =
        kept.iter().zip(&exact).map(|(&k, &e)| k + e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..spans.len()).collect();
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let mut missing = target.saturating_sub(shares.iter().sum());
    for &index in order.iter().cycle().take(missing.min(spans.len() * 4)) {
        if missing == 0 {
            break;
        }
        shares[index] += 1;
        missing -= 1;
    }
    shares
}

/// Prefix sums: `out[i] = sum of values[..i]`.
fn prefix(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out = vec![0.0];
    let mut total = 0.0;
    for v in values {
        total += v;
        out.push(total);
    }
    out
}

/// Costs of one summary problem.
struct Problem<'a> {
    context: &'a Context,
    config: &'a PlanConfig,
    protected: Vec<f64>,
    forbidden: Vec<f64>,
    play: Vec<f64>,
    unique: Vec<f64>,
}

impl Problem<'_> {
    fn any(sums: &[f64], range: Range<usize>) -> bool {
        range.start < range.end && sums[range.end] - sums[range.start] > 0.5
    }

    /// Cost of skipping frames `range`.
    fn skip(&self, range: Range<usize>) -> f64 {
        let w = &self.config.weights;
        let secs = range.len() as f64 / self.context.fps;
        w.uniqueness * (self.unique[range.end] - self.unique[range.start])
            + w.skip_secs_squared * secs * secs
    }

    /// Cost of the jump from t to b (b > t + 1), without the landing run.
    fn jump(&self, t: usize, b: usize) -> f64 {
        let w = &self.config.weights;
        let costs = &self.context.costs;
        w.transition * costs.normalized(costs.cost(t + 1, b))
            + w.seam
            + w.stage * self.context.stage_distance(t + 1, b)
            + self.skip(t + 1..b)
    }

    /// Whether the jump from t to b skips no protected frame, lands on playable frames and,
    /// unless `exempt`, far enough before a protected frame to blend the jump's mismatch at
    /// [`LANDING_MISMATCH_FACTOR`] times the render's blend rate (within the shortest and the
    /// longest blend).
    fn valid(&self, t: usize, b: usize, exempt: bool) -> bool {
        let s = self.context.num_frames;
        let run = self.context.frames.min_run;
        let basic = b > t + 1
            && b + run <= s
            && !Self::any(&self.protected, t + 1..b)
            && !Self::any(&self.forbidden, b..b + run);
        if !basic || exempt {
            return basic;
        }
        let (margin, longest) = (self.context.frames.blend_min, self.context.frames.blend_max);
        if Self::any(&self.protected, b..(b + margin).min(s)) {
            return false;
        }
        // The cost is looked up only when a protected frame is near (on long clips it is a
        // window distance computed on the spot).
        if !Self::any(&self.protected, b..(b + longest).min(s)) {
            return true;
        }
        let mismatch = f64::from(self.context.cut_cost(t + 1, b)).max(0.0).sqrt();
        let rate = LANDING_MISMATCH_FACTOR * self.config.blend_mismatch_per_sec / self.context.fps;
        let needed = ((mismatch / rate).ceil() as usize).clamp(margin, longest);
        !Self::any(&self.protected, b..(b + needed).min(s))
    }

    /// Valid jumps (b, cost including the landing run) leaving each frame t: the good cut
    /// points, and the best pair bridging each forbidden stretch.
    fn jumps(&self) -> Vec<Vec<(usize, f64)>> {
        let s = self.context.num_frames;
        let run = self.context.frames.min_run;
        let mut out = vec![Vec::new(); s];
        let mut add = |t: usize, b: usize| {
            out[t].push((b, self.jump(t, b) + self.play[b + run] - self.play[b]));
        };
        for c in self.context.costs.candidates() {
            if c.from >= 1 && self.valid(c.from - 1, c.to, false) {
                add(c.from - 1, c.to);
            }
        }
        let window = self.context.frames.window;
        let costs = &self.context.costs;
        for gap in forbidden_runs(&self.forbidden) {
            if gap.start == 0 || gap.end >= s {
                continue;
            }
            let pairs = (gap.start.saturating_sub(window).max(1)..=gap.start)
                .flat_map(|next| (gap.end..(gap.end + window).min(s)).map(move |b| (next, b)))
                .filter(|&(next, b)| self.valid(next - 1, b, true));
            let best = pairs.min_by(|x, y| costs.cost(x.0, x.1).total_cmp(&costs.cost(y.0, y.1)));
            if let Some((next, b)) = best {
                add(next - 1, b);
            }
        }
        // Good cut points are sparse, and a protected segment must be entered and left near its
        // ends: add, for the frames just after each protected run, the cheapest jump onward,
        // and for the landing frames just before it, the cheapest jump in, and direct bridges
        // between consecutive runs (*measured here* on the demo at 40%: without the bridges the
        // three analysed figures, 357 of 456 frames, did not fit).
        let (margin, longest) = (self.context.frames.blend_min, self.context.frames.blend_max);
        let protected_runs = forbidden_runs(&self.protected);
        // Direct bridges from just after each protected run to just before the next: of the
        // valid pairs of exit and landing (landings up to the longest blend before the run),
        // the cheapest for each number of common frames the bridge plays, so that the gap
        // between two kept runs can take many lengths. *Measured here*: with only the cheapest
        // pair per gap, the fixed lengths of a summary with many kept runs rarely summed to
        // the target (ballet at 0.5x: eight kept runs, 80 spare frames, no plan).
        for pair in protected_runs.windows(2) {
            let (before, after) = (&pair[0], &pair[1]);
            let last_landing = after.start.saturating_sub(margin);
            let exits = before.end.saturating_sub(1)..(before.end + window).min(s);
            let landings = after.start.saturating_sub(longest + window)..last_landing + 1;
            let mut by_length: Vec<Option<(f32, usize, usize)>> = Vec::new();
            for t in exits {
                for b in landings.clone().filter(|&b| self.valid(t, b, false)) {
                    let length = (t + 1 - before.end) + (after.start - b);
                    if by_length.len() <= length {
                        by_length.resize(length + 1, None);
                    }
                    let cost = costs.cost(t + 1, b);
                    if by_length[length].is_none_or(|(best, _, _)| cost < best) {
                        by_length[length] = Some((cost, t, b));
                    }
                }
            }
            for (_, t, b) in by_length.into_iter().flatten() {
                add(t, b);
            }
        }
        // A jump skips no protected frame: onward from t it lands at most on the next
        // protected frame, and into b it leaves at the earliest from the last one before b.
        let next_protected =
            |f: usize| protected_runs.iter().find(|r| r.end > f).map_or(s, |r| r.start.max(f));
        let last_protected = |f: usize| {
            protected_runs.iter().rev().find(|r| r.start < f).map_or(0, |r| r.end.min(f) - 1)
        };
        for protected in &protected_runs {
            let exits = protected.end.saturating_sub(1)..(protected.end + window).min(s);
            for t in exits {
                let best = (t + 2..(next_protected(t + 1) + 1).min(s))
                    .filter(|&b| self.valid(t, b, false))
                    .min_by(|&x, &y| costs.cost(t + 1, x).total_cmp(&costs.cost(t + 1, y)));
                if let Some(b) = best {
                    add(t, b);
                }
            }
            let last_landing = protected.start.saturating_sub(margin);
            for b in protected.start.saturating_sub(longest + window)..=last_landing {
                let best = (last_protected(b)..b.saturating_sub(1))
                    .filter(|&t| self.valid(t, b, false))
                    .min_by(|&x, &y| costs.cost(x + 1, b).total_cmp(&costs.cost(y + 1, b)));
                if let Some(t) = best {
                    add(t, b);
                }
            }
        }
        out
    }
}

/// Maximal runs of forbidden frames, from prefix sums.
fn forbidden_runs(sums: &[f64]) -> Vec<Range<usize>> {
    runs_where(sums.len().saturating_sub(1), |f| sums[f + 1] - sums[f] > 0.5)
}

/// The cheapest summary of `target` frames, or `None` if none exists; `pins` force it to start
/// at frame 0 or end at the last frame. Each common frame played costs `calm` times its energy
/// (the configured calm weight, or the speed balance's `lambda`).
fn summarize(
    context: &Context,
    protected: &[bool],
    forbidden: &[bool],
    target: usize,
    pins: Pins,
    config: &PlanConfig,
    calm: f64,
) -> Result<Option<Route>, PlanError> {
    let s = context.num_frames;
    let run = context.frames.min_run;
    let flag = |m: &[bool]| prefix(m.iter().map(|&x| f64::from(u8::from(x))));
    let problem = Problem {
        context,
        config,
        protected: flag(protected),
        forbidden: flag(forbidden),
        play: prefix((0..s).map(|f| if protected[f] { 0.0 } else { calm * context.energy[f] })),
        unique: prefix(context.uniqueness.iter().copied()),
    };
    let kept = protected.iter().filter(|p| **p).count();
    let Some(common) = target.checked_sub(kept) else { return Ok(None) };
    let slack = config.max_speed_slack;
    let low = kept + (common as f64 * (1.0 - slack)).ceil() as usize;
    let high = (kept + (common as f64 * (1.0 + slack)).floor() as usize).min(s);
    if low > high || high < run {
        return Ok(None);
    }
    let cells = s * (high + 1);
    if cells > config.max_dp_cells {
        return Err(PlanError::TooLarge { cells, limit: config.max_dp_cells });
    }
    let jumps = problem.jumps();
    let band = Band::new(&problem, run, low, high);
    let Tables { mut cost, mut back } = TABLES.with_borrow_mut(std::mem::take);
    cost.clear();
    cost.resize(band.cells(), f32::INFINITY);
    back.clear();
    back.resize(band.cells(), PLAY);
    let mut relax = |cost: &mut [f32], t: usize, n: usize, value: f64, from: u32| {
        if let Some(at) = band.at(t, n)
            && (value as f32) < cost[at]
        {
            cost[at] = value as f32;
            back[at] = from;
        }
    };
    let last_start = if pins.start { 0 } else { s - run };
    for b in 0..=last_start {
        if !Problem::any(&problem.protected, 0..b) && !Problem::any(&problem.forbidden, b..b + run)
        {
            let value = if b > 0 { problem.skip(0..b) } else { 0.0 } + problem.play[b + run]
                - problem.play[b];
            relax(&mut cost, b + run - 1, run, value, START);
        }
    }
    for t in 0..s {
        let (counts, row) = (band.counts(t), band.offsets[t]);
        for n in counts.clone() {
            let here = f64::from(cost[row + n - counts.start]);
            if here.is_infinite() {
                continue;
            }
            if t + 1 < s && !forbidden[t + 1] && n < high {
                let step = problem.play[t + 2] - problem.play[t + 1];
                relax(&mut cost, t + 1, n + 1, here + step, PLAY);
            }
            if n + run <= high {
                for &(b, value) in &jumps[t] {
                    relax(&mut cost, b + run - 1, n + run, here + value, t as u32);
                }
            }
        }
    }
    let ends = if pins.end { s - 1..s } else { 0..s };
    let best = best_end(&problem, &band, &cost, low..high + 1, target, ends);
    let route = best.and_then(|(t, n)| backtrack(&band, &back, run, t, n));
    TABLES.with_borrow_mut(|tables| *tables = Tables { cost, back });
    Ok(route)
}

/// The cheapest final state (t, n) with n in `counts`, adding the skipped tail and the slack.
fn best_end(
    problem: &Problem<'_>,
    band: &Band,
    cost: &[f32],
    counts: Range<usize>,
    target: usize,
    ends: Range<usize>,
) -> Option<(usize, usize)> {
    let s = problem.context.num_frames;
    let w_slack = problem.config.weights.slack;
    let mut best: Option<(f64, usize, usize)> = None;
    for t in ends {
        if Problem::any(&problem.protected, t + 1..s) {
            continue;
        }
        let tail = if t + 1 < s { problem.skip(t + 1..s) } else { 0.0 };
        for n in counts.start..counts.end.min(t + 2) {
            let Some(at) = band.at(t, n) else { continue };
            let value = f64::from(cost[at]) + tail + w_slack * n.abs_diff(target) as f64;
            if value.is_finite() && best.is_none_or(|b| value < b.0) {
                best = Some((value, t, n));
            }
        }
    }
    best.map(|(_, t, n)| (t, n))
}

/// The runs of the path ending at (t, n); `None` if the path leaves the band (it cannot: every
/// state on a path to a final state lies in it).
fn backtrack(band: &Band, back: &[u32], run: usize, mut t: usize, mut n: usize) -> Option<Route> {
    let mut runs = Vec::new();
    let mut end = t + 1;
    loop {
        match back[band.at(t, n)?] {
            PLAY => {
                t -= 1;
                n -= 1;
            }
            from => {
                let start = t + 1 - run;
                runs.push(start..end);
                if from == START {
                    break;
                }
                t = from as usize;
                n -= run;
                end = t + 1;
            }
        }
    }
    runs.reverse();
    Some(runs)
}

/// The cells of the summary table that can lie on a summary: for each source frame t, the
/// played counts n that can still end within `low..=high`. Every protected frame up to t has
/// been played (n >= their count), the protected frames after t are still to play (n <= high -
/// their count), and at most the playable frames after t can still be added (n >= low - their
/// count); n <= t + 1 and n >= `run` always. States outside cannot reach a final state, so the
/// optimum is the full table's; a summary that protects most of its target (ballet at 0.5x)
/// skips most of the table. The band is stored row after row, `offsets[t]` the first cell of t.
struct Band {
    first: Vec<usize>,
    offsets: Vec<usize>,
}

impl Band {
    fn new(problem: &Problem<'_>, run: usize, low: usize, high: usize) -> Band {
        let s = problem.context.num_frames;
        let count = |sums: &[f64], range: Range<usize>| {
            (sums[range.end] - sums[range.start]).round() as usize
        };
        let mut first = Vec::with_capacity(s);
        let mut offsets = Vec::with_capacity(s + 1);
        offsets.push(0);
        for t in 0..s {
            let played = count(&problem.protected, 0..t + 1);
            let to_play = count(&problem.protected, t + 1..s);
            let playable = (s - t - 1) - count(&problem.forbidden, t + 1..s);
            let (lo, hi) = if whole_table() {
                (run, high.min(t + 1))
            } else {
                (
                    run.max(played).max(low.saturating_sub(playable)),
                    high.min(t + 1).min(high.saturating_sub(to_play)),
                )
            };
            first.push(lo);
            offsets.push(offsets[t] + (hi + 1).saturating_sub(lo));
        }
        Band { first, offsets }
    }

    fn cells(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }

    /// The counts of row t.
    fn counts(&self, t: usize) -> Range<usize> {
        let lo = self.first[t];
        lo..lo + (self.offsets[t + 1] - self.offsets[t])
    }

    /// The cell of (t, n), or `None` outside the band.
    fn at(&self, t: usize, n: usize) -> Option<usize> {
        let counts = self.counts(t);
        counts.contains(&n).then(|| self.offsets[t] + n - counts.start)
    }
}

/// Whether a test asked for the whole table instead of the band.
fn whole_table() -> bool {
    #[cfg(test)]
    {
        tests::FULL_TABLE.get()
    }
    #[cfg(not(test))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::plan::tests::fixture;
    use crate::plan::{PlanInput, ScoredRange, plan};

    thread_local! {
        /// Makes [`Band`] the whole table (every count `run..=min(high, t + 1)`).
        pub(super) static FULL_TABLE: Cell<bool> = const { Cell::new(false) };
    }

    #[test]
    fn the_band_finds_the_plans_of_the_whole_table() {
        let f = fixture();
        let frames = f.motion.num_frames();
        // The demo's figures, and nearly all of the clip protected (a narrow band).
        let most: Vec<ScoredRange> = vec![ScoredRange { range: 60..frames * 3 / 4, score: 1.0 }];
        let keep = vec![Range { start: 60, end: 120 }];
        let drop = vec![Range { start: frames - 90, end: frames - 60 }];
        let none = Vec::new();
        // (protected, keep, drop, target)
        let cases = [
            (&f.protected, &none, &none, frames * 2 / 5),
            (&f.protected, &keep, &drop, frames / 2),
            (&most, &none, &none, frames * 4 / 5),
            (&Vec::new(), &none, &drop, frames / 4),
        ];
        for (protected, keep, drop, target) in cases {
            let input = PlanInput {
                motion: &f.motion,
                uniqueness: &f.uniqueness,
                protected,
                keep,
                drop,
                body: &f.body,
                costs: None,
            };
            let config = PlanConfig::default();
            let banded = plan(&input, target, &config).unwrap();
            FULL_TABLE.set(true);
            let whole = plan(&input, target, &config);
            FULL_TABLE.set(false);
            let whole = whole.unwrap();
            assert_eq!(banded.time_map(), whole.time_map(), "target {target}");
            assert_eq!(banded.time_map().len(), target);
        }
    }
}
