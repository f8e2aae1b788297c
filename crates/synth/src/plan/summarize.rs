//! Summaries to an exact length: dynamic programming over (source frame, output frames so far)
//! with forward jumps, temporal seam carving with graph jumps (cf. Bennett and McMillan,
//! Computational Time-Lapse Video, SIGGRAPH 2007).
//!
//! State (t, n): frame t was just played and n frames have been played, the current run being
//! at least `min_run` long. Moves: play t + 1 (cost: the calm term of a common frame); or jump
//! from t to a good cut point b > t + 1 and play b..b + min_run (cost: transition, seam, stage
//! and the skipped frames' uniqueness and duration). Protected frames are never skipped,
//! forbidden frames never played, and a jump lands at least a short blend before a protected
//! frame. A summary may start after frame 0 and end before the last frame (paying for the
//! skipped frames). The played count n ends within the speed slack of the target.
//!
//! Complexity: O(S * N' * (1 + c)) time and 8 S N' bytes, with S source frames, N' <= (1 +
//! slack) N output frames and c the good cut points per frame (0.4 on the demo); S = N = 1100
//! is about 1.3 M relaxations (a few ms). Tables above `max_dp_cells` are refused.

use std::ops::Range;

use super::config::PlanConfig;
use super::segments::Protection;
use super::{Context, PlanError};

const PLAY: u32 = u32::MAX;
const START: u32 = u32::MAX - 1;

/// A route: the source runs played, in output order.
pub(crate) type Route = Vec<Range<usize>>;

/// The summary, dropping the least unique segments while the target cannot hold them.
pub(crate) fn summarize_dropping(
    context: &Context,
    protection: &mut Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<Route, PlanError> {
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
    Ok(route)
}

fn try_summary(
    context: &Context,
    protection: &Protection,
    target: usize,
    config: &PlanConfig,
) -> Result<Option<Route>, PlanError> {
    summarize(context, &protection.protected_mask(), &protection.forbidden_mask(), target, config)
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
    /// unless `exempt`, at least a short blend before a protected frame.
    fn valid(&self, t: usize, b: usize, exempt: bool) -> bool {
        let s = self.context.num_frames;
        let (run, margin) = (self.context.frames.min_run, self.context.frames.blend_min);
        b > t + 1
            && b + run <= s
            && !Self::any(&self.protected, t + 1..b)
            && !Self::any(&self.forbidden, b..b + run)
            && (exempt || !Self::any(&self.protected, b..(b + margin).min(s)))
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
        // and for the landing frames just before it, the cheapest jump in, and above the
        // cheapest direct bridge between consecutive runs (*measured here* on the demo at 40%:
        // without the bridges the three analysed figures, 357 of 456 frames, did not fit).
        let margin = self.context.frames.blend_min;
        let protected_runs = forbidden_runs(&self.protected);
        // The cheapest direct bridge from just after each protected run to just before the next.
        for pair in protected_runs.windows(2) {
            let (before, after) = (&pair[0], &pair[1]);
            let last_landing = after.start.saturating_sub(margin);
            let exits = before.end.saturating_sub(1)..(before.end + window).min(s);
            let best = exits
                .flat_map(|t| {
                    (last_landing.saturating_sub(window)..=last_landing).map(move |b| (t, b))
                })
                .filter(|&(t, b)| self.valid(t, b, false))
                .min_by(|x, y| costs.cost(x.0 + 1, x.1).total_cmp(&costs.cost(y.0 + 1, y.1)));
            if let Some((t, b)) = best {
                add(t, b);
            }
        }
        for protected in protected_runs {
            let exits = protected.end.saturating_sub(1)..(protected.end + window).min(s);
            for t in exits {
                let best = (t + 2..s)
                    .filter(|&b| self.valid(t, b, false))
                    .min_by(|&x, &y| costs.cost(t + 1, x).total_cmp(&costs.cost(t + 1, y)));
                if let Some(b) = best {
                    add(t, b);
                }
            }
            let last_landing = protected.start.saturating_sub(margin);
            for b in last_landing.saturating_sub(window)..=last_landing {
                let best = (0..b.saturating_sub(1))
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
    let mut runs: Vec<Range<usize>> = Vec::new();
    for f in 0..sums.len() - 1 {
        if sums[f + 1] - sums[f] > 0.5 {
            match runs.last_mut() {
                Some(r) if r.end == f => r.end = f + 1,
                _ => runs.push(f..f + 1),
            }
        }
    }
    runs
}

/// The cheapest summary of `target` frames, or `None` if none exists.
fn summarize(
    context: &Context,
    protected: &[bool],
    forbidden: &[bool],
    target: usize,
    config: &PlanConfig,
) -> Result<Option<Route>, PlanError> {
    let s = context.num_frames;
    let run = context.frames.min_run;
    let flag = |m: &[bool]| prefix(m.iter().map(|&x| f64::from(u8::from(x))));
    let calm = config.weights.calm;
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
    let width = high + 1;
    let cells = s * width;
    if cells > config.max_dp_cells {
        return Err(PlanError::TooLarge { cells, limit: config.max_dp_cells });
    }
    let jumps = problem.jumps();
    let mut cost = vec![f32::INFINITY; cells];
    let mut back = vec![PLAY; cells];
    let mut relax = |cost: &mut [f32], at: usize, value: f64, from: u32| {
        if (value as f32) < cost[at] {
            cost[at] = value as f32;
            back[at] = from;
        }
    };
    for b in 0..=s - run {
        if !Problem::any(&problem.protected, 0..b) && !Problem::any(&problem.forbidden, b..b + run)
        {
            let value = if b > 0 { problem.skip(0..b) } else { 0.0 } + problem.play[b + run]
                - problem.play[b];
            relax(&mut cost, (b + run - 1) * width + run, value, START);
        }
    }
    for t in 0..s {
        for n in run..=high.min(t + 1) {
            let here = f64::from(cost[t * width + n]);
            if here.is_infinite() {
                continue;
            }
            if t + 1 < s && !forbidden[t + 1] && n < high {
                let step = problem.play[t + 2] - problem.play[t + 1];
                relax(&mut cost, (t + 1) * width + n + 1, here + step, PLAY);
            }
            if n + run <= high {
                for &(b, value) in &jumps[t] {
                    relax(&mut cost, (b + run - 1) * width + n + run, here + value, t as u32);
                }
            }
        }
    }
    let best = best_end(&problem, &cost, width, low..high + 1, target);
    Ok(best.map(|(t, n)| backtrack(&back, width, run, t, n)))
}

/// The cheapest final state (t, n) with n in `counts`, adding the skipped tail and the slack.
fn best_end(
    problem: &Problem<'_>,
    cost: &[f32],
    width: usize,
    counts: Range<usize>,
    target: usize,
) -> Option<(usize, usize)> {
    let s = problem.context.num_frames;
    let w_slack = problem.config.weights.slack;
    let mut best: Option<(f64, usize, usize)> = None;
    for t in 0..s {
        if Problem::any(&problem.protected, t + 1..s) {
            continue;
        }
        let tail = if t + 1 < s { problem.skip(t + 1..s) } else { 0.0 };
        for n in counts.start..counts.end.min(t + 2) {
            let value = f64::from(cost[t * width + n]) + tail + w_slack * n.abs_diff(target) as f64;
            if value.is_finite() && best.is_none_or(|b| value < b.0) {
                best = Some((value, t, n));
            }
        }
    }
    best.map(|(_, t, n)| (t, n))
}

/// The runs of the path ending at (t, n).
fn backtrack(back: &[u32], width: usize, run: usize, mut t: usize, mut n: usize) -> Route {
    let mut runs = Vec::new();
    let mut end = t + 1;
    loop {
        match back[t * width + n] {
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
    runs
}
