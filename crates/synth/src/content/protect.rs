//! Which frames a content-aware plan protects: the distinctive 1 s windows and the unique
//! segments of the analysis, in priority tiers, whole or in one-second pieces, or the subset of
//! the windows that fits a frame budget.

use std::ops::Range;

use mosum_analysis::{SegmentLabel, SourceWindow, Timeline};

use crate::plan::ScoredRange;

/// Priority added to the scores of the analysis's unique segments (their parts outside the
/// distinctive windows), so that distinctive windows are dropped only after every such part.
pub(super) const UNIQUE_PRIORITY: f32 = 1000.0;
/// Priority added to the nearest-repeat distances of the distinctive windows: the figures that
/// nothing else in the clip resembles are the last to go when the target is too short.
///
/// *Measured here* (0.5x summaries, share of distinctive windows intact): with the analysis's
/// unique segments ranked first, cmu_salsa_10 kept 0.26 of its distinctive windows, because its
/// opening, rare by motif but not distinctive, took a third of the room.
pub(super) const DISTINCTIVE_PRIORITY: f32 = 2000.0;

/// Merges overlapping or touching ranges (sorted by start), keeping the highest score.
fn merge(mut ranges: Vec<ScoredRange>) -> Vec<ScoredRange> {
    ranges.sort_by_key(|r| r.range.start);
    let mut merged: Vec<ScoredRange> = Vec::with_capacity(ranges.len());
    for range in ranges {
        match merged.last_mut() {
            Some(last) if range.range.start <= last.range.end => {
                last.range.end = last.range.end.max(range.range.end);
                last.score = last.score.max(range.score);
            }
            _ => merged.push(range),
        }
    }
    merged
}

/// Removes from `range` the parts covered by `cover` (disjoint, sorted); what is left, in order.
fn subtract(range: Range<usize>, cover: &[ScoredRange]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = range.start;
    for c in cover {
        if c.range.end <= start || c.range.start >= range.end {
            continue;
        }
        if c.range.start > start {
            out.push(start..c.range.start);
        }
        start = start.max(c.range.end);
    }
    if start < range.end {
        out.push(start..range.end);
    }
    out
}

/// `ranges` (disjoint, sorted) cut into pieces of about `chunk` frames (a range shorter than two
/// chunks stays whole), each scored by the best of `scored` that overlaps it. When the target
/// cannot hold every protected frame, the planner then gives up the least distinctive second of
/// a long run instead of the whole run. Whether that keeps more depends on the clip's cut points,
/// so the plan is tried both ways. *Measured here* (0.5x, distinctive windows intact, whole ->
/// chunked): ballet 0.83 -> 0.90 (two 2.5 s runs were dropped to save 1.1 s), pirouette
/// 0.12 -> 0.58, but dancing41-1 0.91 -> 0.82.
fn chunked(ranges: &[ScoredRange], scored: &[ScoredRange], chunk: usize) -> Vec<ScoredRange> {
    let chunk = chunk.max(1);
    let mut out = Vec::new();
    for range in ranges {
        let pieces = (range.range.len() / chunk).max(1);
        if pieces < 2 {
            out.push(range.clone());
            continue;
        }
        let bounds: Vec<usize> =
            (0..=pieces).map(|i| range.range.start + i * range.range.len() / pieces).collect();
        for pair in bounds.windows(2) {
            let piece = pair[0]..pair[1];
            let score = scored
                .iter()
                .filter(|s| s.range.start < piece.end && piece.start < s.range.end)
                .map(|s| s.score)
                .fold(f32::NEG_INFINITY, f32::max);
            let score = if score.is_finite() { score } else { range.score };
            out.push(ScoredRange { range: piece, score });
        }
    }
    out
}

/// The protected ranges (frames of the analysed motion, disjoint, sorted), in two tiers.
///
/// Top ([`DISTINCTIVE_PRIORITY`] plus a nearest-repeat distance): the distinctive `windows`,
/// and the core of every unique segment of `timeline`: its span from the first to the last
/// distinctive window it overlaps, scored by the least distinctive of them. A figure is played
/// whole: a spin repeats within itself, so its middle is not distinctive, yet cutting it would
/// break the figure. Second ([`UNIQUE_PRIORITY`] plus the segment's score): the rest of the
/// unique segments (with `follow_through` frames added), which are rare by motif but resemble
/// something else in the clip; they go first when the target is too short.
pub(super) fn protected_ranges(
    timeline: &Timeline,
    windows: &[SourceWindow],
    follow_through: usize,
    chunk: Option<usize>,
) -> Vec<ScoredRange> {
    let frames = timeline.num_frames;
    let distinctive = window_ranges(windows, frames);
    let mut top = distinctive.clone();
    let mut second = Vec::new();
    for segment in timeline.segments.iter().filter(|s| s.kind == SegmentLabel::Unique) {
        let range = segment.start_frame..(segment.end_frame + follow_through).min(frames);
        let overlapping: Vec<&ScoredRange> = distinctive
            .iter()
            .filter(|w| w.range.start < range.end && range.start < w.range.end)
            .collect();
        if let (Some(first), Some(last)) = (overlapping.first(), overlapping.last()) {
            let core = first.range.start.max(range.start)..last.range.end.min(range.end);
            let score = overlapping.iter().map(|w| w.score).fold(f32::INFINITY, f32::min);
            if !core.is_empty() {
                top.push(ScoredRange { range: core, score });
            }
        }
        second.push(ScoredRange { range, score: UNIQUE_PRIORITY + segment.score });
    }
    let top = match chunk {
        Some(chunk) => chunked(&merge(top.clone()), &top, chunk),
        None => merge(top),
    };
    let mut out = top.clone();
    for segment in merge(second) {
        for range in subtract(segment.range.clone(), &top) {
            out.push(ScoredRange { range, score: segment.score });
        }
    }
    out.sort_by_key(|r| r.range.start);
    out
}

/// The distinctive `windows` alone (frames of a `frames`-frame motion), merged, scored like
/// the top tier of [`protected_ranges`]: no unique segment and no span between windows.
pub(super) fn windows_only(windows: &[SourceWindow], frames: usize) -> Vec<ScoredRange> {
    merge(window_ranges(windows, frames))
}

/// [`windows_only`] in pieces of about one second (`fps` frames), as [`protected_ranges`] cuts
/// its top tier for its chunked variant.
pub(super) fn chunked_windows_only(
    windows: &[SourceWindow],
    frames: usize,
    fps: f64,
) -> Vec<ScoredRange> {
    let ranges = window_ranges(windows, frames);
    chunked(&merge(ranges.clone()), &ranges, fps.round() as usize)
}

/// Each distinctive window as a range scored [`DISTINCTIVE_PRIORITY`] plus its nearest-repeat
/// distance.
fn window_ranges(windows: &[SourceWindow], frames: usize) -> Vec<ScoredRange> {
    windows
        .iter()
        .map(|w| ScoredRange {
            range: w.start_frame.min(frames)..w.end_frame.min(frames),
            score: DISTINCTIVE_PRIORITY + w.nearest_repeat.max(0.0),
        })
        .filter(|r| !r.range.is_empty())
        .collect()
}

/// How [`windows_within`] chooses the windows to give up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Greedy {
    /// The window that alone covers the most frames.
    Alone,
    /// The trim of a run's end or the drop of a whole run that frees the most frames per
    /// window lost.
    Ratio,
    /// No greedy step: the consecutive windows (by start) that fit and are the most of any
    /// such stretch (ties: the most distinctive in sum), the rest given up at once.
    Densest,
}

/// The distinctive `windows` (frames of a `frames`-frame motion) that fit `budget` frames: as
/// many windows as possible whose union, plus up to `gap` frames of common material between
/// consecutive runs of it (what the planner needs to jump from one run to the next), is no
/// longer than `budget`; merged into ranges scored like the top tier of [`protected_ranges`].
///
/// Windows start at every frame and overlap, so what a lost window frees varies: on ballet at
/// 0.5x the 207 distinctive windows cover 554 of the summary's 529 frames; trimming the first
/// or last window of a run frees the frames up to its neighbour's start, and dropping a short
/// run of a few windows frees the run and a gap. Greedy: give up, one step at a time, what
/// `greedy` picks (ties: the windows nearest to a repeat go first) until the total fits, then
/// take back, most distinctive first, the dropped windows that still fit; with
/// [`Greedy::Densest`], first keep only the densest stretch that fits ([`densest_within`]).
/// `None` when it already fits (nothing to gain over the full protection) or nothing is left.
pub(super) fn windows_within(
    windows: &[SourceWindow],
    frames: usize,
    budget: usize,
    gap: usize,
    greedy: Greedy,
) -> Option<Vec<ScoredRange>> {
    let mut alive: Vec<usize> = (0..windows.len())
        .filter(|&i| windows[i].start_frame < windows[i].end_frame.min(frames))
        .collect();
    alive.sort_by_key(|&i| windows[i].start_frame);
    let span = |i: usize| windows[i].start_frame..windows[i].end_frame.min(frames);
    // Runs of overlapping or touching windows: index ranges into `alive` and their frames.
    let runs_of = |alive: &[usize]| -> Vec<(Range<usize>, Range<usize>)> {
        let mut runs: Vec<(Range<usize>, Range<usize>)> = Vec::new();
        for (k, &i) in alive.iter().enumerate() {
            match runs.last_mut() {
                Some((members, cover)) if span(i).start <= cover.end => {
                    members.end = k + 1;
                    cover.end = cover.end.max(span(i).end);
                }
                _ => runs.push((k..k + 1, span(i))),
            }
        }
        runs
    };
    let total = |runs: &[(Range<usize>, Range<usize>)]| -> usize {
        let union: usize = runs.iter().map(|(_, c)| c.len()).sum();
        union + runs.windows(2).map(|p| (p[1].1.start - p[0].1.end).min(gap)).sum::<usize>()
    };
    let mut runs = runs_of(&alive);
    let mut dropped: Vec<usize> = Vec::new();
    if total(&runs) <= budget {
        return None;
    }
    if greedy == Greedy::Densest {
        let (start, end) =
            densest_within(&alive, &span, |i| windows[i].nearest_repeat, budget, gap)?;
        dropped.extend(alive.drain(end..));
        dropped.extend(alive.drain(..start));
        runs = runs_of(&alive);
    }
    while total(&runs) > budget {
        // (frames freed, windows lost, nearest repeat of the lost, which to remove).
        let mut best: Option<(f64, f32, Range<usize>)> = None;
        let mut consider = |freed: usize, lost: Range<usize>| {
            let ratio = freed as f64 / lost.len() as f64;
            let repeat = lost
                .clone()
                .map(|k| windows[alive[k]].nearest_repeat)
                .fold(f32::NEG_INFINITY, f32::max);
            if best.as_ref().is_none_or(|(r, d, _)| ratio > *r || (ratio == *r && repeat < *d)) {
                best = Some((ratio, repeat, lost));
            }
        };
        if greedy == Greedy::Alone {
            let mut cover = vec![0u32; frames];
            for &i in &alive {
                cover[span(i)].iter_mut().for_each(|c| *c += 1);
            }
            for k in 0..alive.len() {
                let alone = cover[span(alive[k])].iter().filter(|&&c| c == 1).count();
                consider(alone, k..k + 1);
            }
        }
        for (index, (members, cover)) in runs.iter().enumerate().filter(|_| greedy == Greedy::Ratio)
        {
            let before = index.checked_sub(1).map(|p| (cover.start - runs[p].1.end).min(gap));
            let after = runs.get(index + 1).map(|n| (n.1.start - cover.end).min(gap));
            let link = before.max(after).unwrap_or(0);
            consider(cover.len() + link, members.clone());
            if members.len() >= 2 {
                let (first, second) = (alive[members.start], alive[members.start + 1]);
                consider(span(second).start - span(first).start, members.start..members.start + 1);
                let (last, previous) = (alive[members.end - 1], alive[members.end - 2]);
                let freed = span(last).end.saturating_sub(span(previous).end);
                consider(freed, members.end - 1..members.end);
            }
        }
        let (_, _, lost) = best?;
        dropped.extend(alive.drain(lost));
        runs = runs_of(&alive);
    }
    // A whole run dropped may have freed more than needed: take back the windows that still
    // fit, most distinctive first.
    dropped.sort_by(|&a, &b| windows[b].nearest_repeat.total_cmp(&windows[a].nearest_repeat));
    for i in dropped {
        let at = alive.partition_point(|&k| windows[k].start_frame < windows[i].start_frame);
        alive.insert(at, i);
        if total(&runs_of(&alive)) > budget {
            alive.remove(at);
        }
    }
    let kept: Vec<ScoredRange> = alive
        .iter()
        .map(|&i| ScoredRange {
            range: span(i),
            score: DISTINCTIVE_PRIORITY + windows[i].nearest_repeat.max(0.0),
        })
        .collect();
    (!kept.is_empty()).then(|| merge(kept))
}

/// The stretch `start..end` of `alive` (window indices sorted by start, `span` their frames,
/// `repeat` their distance to the nearest repeat) whose windows' union, plus up to `gap` frames
/// between its runs, fits `budget` frames and holds the most windows; ties go to the larger sum
/// of `repeat`. `None` when no single window fits. O(windows^2): a stretch's total only grows
/// as it takes the next window, so each start stops at the first that does not fit.
fn densest_within(
    alive: &[usize],
    span: &dyn Fn(usize) -> Range<usize>,
    repeat: impl Fn(usize) -> f32,
    budget: usize,
    gap: usize,
) -> Option<(usize, usize)> {
    let mut best: Option<(usize, f64, usize, usize)> = None;
    for (start, &first) in alive.iter().enumerate() {
        let (mut closed, mut current, mut distinct) = (0usize, span(first), 0.0f64);
        for (end, &window) in alive.iter().enumerate().skip(start) {
            let next = span(window);
            if next.start > current.end {
                closed += current.len() + (next.start - current.end).min(gap);
                current = next;
            } else {
                current.end = current.end.max(next.end);
            }
            if closed + current.len() > budget {
                break;
            }
            distinct += f64::from(repeat(window).max(0.0));
            let count = end + 1 - start;
            if best.is_none_or(|(c, d, _, _)| count > c || (count == c && distinct > d)) {
                best = Some((count, distinct, start, end + 1));
            }
        }
    }
    best.map(|(_, _, start, end)| (start, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(start: usize, repeat: f32) -> SourceWindow {
        SourceWindow { start_frame: start, end_frame: start + 10, nearest_repeat: repeat }
    }

    #[test]
    fn budget_drops_the_lone_window_before_trimming_a_run() {
        // A run of windows starting at 0..=10 (20 frames, 11 windows) and one window alone at 50.
        let mut windows: Vec<SourceWindow> = (0..=10).map(|s| window(s, 1.0)).collect();
        windows.push(window(50, 5.0));
        let kept = windows_within(&windows, 100, 25, 0, Greedy::Alone).expect("over budget");
        let ranges: Vec<Range<usize>> = kept.iter().map(|r| r.range.clone()).collect();
        assert_eq!(ranges, vec![0..20]);
        assert!(kept[0].score >= DISTINCTIVE_PRIORITY);
    }

    #[test]
    fn budget_trims_run_ends_when_that_is_all_there_is() {
        let windows: Vec<SourceWindow> = (0..=10).map(|s| window(s, 1.0)).collect();
        let kept = windows_within(&windows, 100, 15, 0, Greedy::Alone).expect("over budget");
        let total: usize = kept.iter().map(|r| r.range.len()).sum();
        assert!(total <= 15, "{total}");
        // 6 windows of 10 frames in 15 frames: starts s..=s+5.
        assert_eq!(kept.len(), 1);
        assert_eq!(kept[0].range.len(), 15);
        assert!(windows_within(&windows, 100, 20, 0, Greedy::Alone).is_none(), "fits already");
    }

    #[test]
    fn the_densest_stretch_of_windows_that_fits_is_kept() {
        // One run: sparse windows at 0 and 10 (the most distinctive), a cluster at 20..=25, a
        // window at 40: the densest stretch that fits 16 frames is the cluster.
        let mut windows: Vec<SourceWindow> = vec![window(0, 9.0), window(10, 9.0)];
        windows.extend((20..=25).map(|s| window(s, 1.0)));
        windows.push(window(40, 2.0));
        let kept = windows_within(&windows, 100, 16, 0, Greedy::Densest).expect("over budget");
        let ranges: Vec<Range<usize>> = kept.iter().map(|r| r.range.clone()).collect();
        assert_eq!(ranges, vec![20..35]);
        // Ties go to the more distinctive stretch: with room for one window, the first of the
        // two most distinctive.
        let kept = windows_within(&windows, 100, 10, 0, Greedy::Densest).expect("over budget");
        assert_eq!(kept[0].range, 0..10);
    }
}
