//! From a route (source runs in output order) to pieces of exactly N output frames: runs split
//! where protection changes, protected pieces at speed 1 (but for replays, below), common pieces
//! sharing one speed within the slack (at most +-5 % by default, below what viewers notice; an
//! expansion's replays before a loop's last pass first, then those of protected frames too, when
//! they can take it, so that the first pass and the last play at speed 1: see [`TIERS`]), and a
//! blend length per cut chosen from the mismatch of its windows (after the cut, or before it
//! when the later piece is protected or starts a loop's last pass).
//!
//! The common pieces are sampled as one timeline: with `c` common source frames and `m` common
//! output frames, output sample k sits at `k * c / m` along the concatenated common pieces
//! (exact integer arithmetic), so their frame counts sum to exactly m and every sample lies
//! inside its piece.

use std::ops::Range;

use super::config::PlanConfig;
use super::{Context, Cut, Piece, PlanError};

/// The pieces, cuts and common speed of a plan.
pub(crate) struct Built {
    pub(crate) pieces: Vec<Piece>,
    pub(crate) cuts: Vec<Cut>,
    pub(crate) common_speed: f64,
}

/// A run split where protection changes and where it passes the furthest frame played so far;
/// `cut` is (last frame before, this frame) after a jump; `replay` marks frames that already
/// played once (the loops of an expansion).
struct Part {
    source: Range<usize>,
    protected: bool,
    replay: bool,
    cut: Option<(usize, usize)>,
    /// Whether its pass plays on, before the next cut, into frames not played before (a part
    /// that is no replay follows, itself included): for a replay, the last pass of a loop.
    plays_on: bool,
}

impl Part {
    /// A replay that may take the slack: one whose pass is cut before fresh frames (windows
    /// that run from a loop on past its end play whole only in its last pass).
    fn free(&self) -> bool {
        self.replay && !self.plays_on
    }

    /// Whether its cut jumps back into a loop for the last time.
    fn starts_last_pass(&self) -> bool {
        self.cut.is_some_and(|(from, to)| to <= from) && self.plays_on
    }
}

fn split(route: &[Range<usize>], protected: &[bool]) -> Vec<Part> {
    let mut parts: Vec<Part> = Vec::new();
    let mut previous_end: Option<usize> = None;
    let mut reach = 0;
    for run in route.iter().filter(|r| !r.is_empty()) {
        let mut cut = match previous_end {
            Some(end) if end != run.start => Some((end - 1, run.start)),
            _ => None,
        };
        let mut start = run.start;
        for f in run.start + 1..=run.end {
            if f == run.end || protected[f] != protected[start] || f == reach {
                let (source, replay) = (start..f, start < reach);
                let protected = protected[start];
                parts.push(Part { source, protected, replay, cut: cut.take(), plays_on: false });
                start = f;
            }
        }
        previous_end = Some(run.end);
        reach = reach.max(run.end);
    }
    parts
}

/// Which parts may take the slack, in order of preference: the replays of common frames before a
/// loop's last pass; those and the replays of protected frames before it; every replay of
/// common frames; every common part.
const TIERS: [fn(&Part) -> bool; 4] =
    [|p| !p.protected && p.free(), |p| p.free(), |p| !p.protected && p.replay, |p| !p.protected];

/// Sets [`Part::plays_on`] of every part.
fn mark_passes(parts: &mut [Part]) {
    let mut fresh_ahead = false;
    for part in parts.iter_mut().rev() {
        fresh_ahead |= !part.replay;
        part.plays_on = fresh_ahead;
        if part.cut.is_some() {
            fresh_ahead = false;
        }
    }
}

/// Builds the pieces of `route` for `target` output frames.
pub(crate) fn build(
    context: &Context,
    route: &[Range<usize>],
    protected: &[bool],
    target: usize,
    config: &PlanConfig,
) -> Result<Built, PlanError> {
    let mut parts = split(route, protected);
    mark_passes(&mut parts);
    let total = |f: &dyn Fn(&Part) -> bool| -> usize {
        parts.iter().filter(|p| f(p)).map(|p| p.source.len()).sum()
    };
    let infeasible = |reason: &str| PlanError::Infeasible { target, reason: reason.into() };
    let slack_ok = |input: usize, output: usize| {
        (input == 0) == (output == 0)
            && (output == 0
                || (input as f64 / output as f64 - 1.0).abs() <= config.max_speed_slack + 1e-9)
    };
    // The slack goes to the first tier that can take it within its bound (`TIERS`): to the
    // replays of an expansion, so that every source frame plays once at its own speed (a 1.6 %
    // slower first pass had lifted the best match of some of 01_01's 1 s windows just over the
    // coverage threshold), not to a loop's last pass, where the windows that run on past the
    // loop's end play whole (Boxing_Toes 20-30 s at 2x: coverage 0.996 -> 1); where a loop
    // replays protected frames (one into the distinctive windows' edges), to those replays too
    // before the first pass (pirouette's 2x: its last common piece had played 5 % fast and its
    // last 1 s window went unmatched); else to all common pieces.
    let fits = |tier: &fn(&Part) -> bool| {
        let (input, fixed) = (total(tier), total(&|p| !tier(p)));
        input > 0 && target >= fixed && slack_ok(input, target - fixed)
    };
    let stretched = TIERS.into_iter().find(fits).unwrap_or(TIERS[3]);
    let common_in = total(&stretched);
    let common_out = target
        .checked_sub(total(&|p| !stretched(p)))
        .ok_or_else(|| infeasible("protected frames exceed it"))?;
    if (common_out == 0) != (common_in == 0) {
        return Err(infeasible("no common material to stretch"));
    }
    let speed = if common_out == 0 { 1.0 } else { common_in as f64 / common_out as f64 };
    if !slack_ok(common_in, common_out) {
        return Err(infeasible("the speed change would exceed the slack"));
    }
    let (c, m) = (common_in as u128, common_out as u128);
    let first_sample = |offset: u128| (offset * m).div_ceil(c.max(1));
    let mut pieces: Vec<Piece> = Vec::with_capacity(parts.len());
    let mut cuts = Vec::new();
    let mut pending_cut = None;
    let mut last_pass = false;
    let (mut output, mut offset) = (0usize, 0u128);
    for part in parts {
        if part.cut.is_some() {
            last_pass = part.starts_last_pass();
        }
        pending_cut = part.cut.or(pending_cut);
        let (frames, start_time, piece_speed) = if !stretched(&part) {
            (part.source.len(), part.source.start as f64, 1.0)
        } else {
            // The part's share of the common samples, from the grid over all common parts (so
            // the counts add up to the target), spread over the part itself when that keeps
            // its speed within the slack: its first sample is its first frame and its last
            // lies one step before its end, so that the motion runs on across an uncut
            // boundary with a protected piece. On the grid's own phase a part can start most
            // of a frame late: a step up to twice the source's at such a boundary (a crab's
            // 0.5x summary: largest joint step 1.26x the source's). A short part whose own
            // speed would leave the slack plays at the common speed, from its first frame
            // when it runs on from the piece before, else on the grid's phase.
            let len = part.source.len() as u128;
            let (k0, k1) = (first_sample(offset), first_sample(offset + len));
            let phase = (k0 * c - offset * m) as f64 / m as f64;
            offset += len;
            let frames = (k1 - k0) as usize;
            let own = if frames > 0 { len as f64 / frames as f64 } else { speed };
            let runs_on = pending_cut.is_none()
                && pieces.last().is_some_and(|p: &Piece| p.source.end == part.source.start);
            if (own - 1.0).abs() <= config.max_speed_slack + 1e-9 {
                (frames, part.source.start as f64, own)
            } else if runs_on {
                (frames, part.source.start as f64, speed)
            } else {
                (frames, part.source.start as f64 + phase, speed)
            }
        };
        if frames == 0 {
            continue;
        }
        let mut blend = 0;
        if let Some((from, to)) = pending_cut.take() {
            let cost = f64::from(context.cut_cost(from + 1, to));
            let wanted = blend_frames(context, config, cost);
            // A cut into a protected piece blends on the way in, over the end of the common
            // piece before it, so that the protected frames play exactly as in the source (a
            // 1 s blend after the cut had changed the first distinctive windows of 01_01).
            // The last jump back into a loop blends before it too, so that the last pass plays
            // on from the loop's start as in the source, as the first pass played up to its
            // end: every source window then plays whole in one of them (blended after the
            // cut, the windows around formats/Jackson's short loops went unmatched: its 2x
            // coverage 0.936 -> 0.971). Only where the source has the whole lead-in (a loop
            // at the clip's start has none: a 2-frame blend there popped cmu/01_01 11-22 s at
            // 2x) and the pass before holds at least half the blend.
            let before = match pieces.last() {
                Some(previous) if part.protected && !previous.protected => {
                    wanted.min(previous.frames).min(to)
                }
                Some(previous)
                    if last_pass
                        && !previous.protected
                        && wanted <= to
                        && wanted <= 2 * previous.frames =>
                {
                    wanted.min(previous.frames)
                }
                _ => 0,
            };
            blend = if before > 0 { 0 } else { wanted.min(frames) };
            cuts.push(Cut {
                output_frame: output,
                from,
                to,
                cost,
                normalized_cost: context.costs.normalized(cost as f32),
                blend_frames: blend,
                blend_before_frames: before,
            });
        }
        pieces.push(Piece {
            source: part.source,
            start_time,
            speed: piece_speed,
            frames,
            output_start: output,
            protected: part.protected,
            blend_in_frames: blend,
        });
        output += frames;
    }
    if output != target {
        return Err(infeasible("internal: the pieces missed the target"));
    }
    Ok(Built { pieces, cuts, common_speed: speed })
}

/// Blend length for a cut of cost `cost` (body heights squared): the RMS mismatch over the
/// allowed mismatch per frame, clamped to the configured range.
fn blend_frames(context: &Context, config: &PlanConfig, cost: f64) -> usize {
    let per_frame = config.blend_mismatch_per_sec / context.fps;
    let frames = (cost.max(0.0).sqrt() / per_frame).round() as usize;
    frames.clamp(context.frames.blend_min, context.frames.blend_max)
}
