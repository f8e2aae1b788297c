//! The protected and forbidden frames of a plan: the analysis's unique segments, the user's
//! `--keep` and `--drop` ranges (which override the analysis), and which segments a too-short
//! target forces out (the least unique first).

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::{PlanError, ScoredRange};

/// Where a protected segment came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentOrigin {
    /// A unique segment of the analysis.
    Analysis,
    /// A `--keep` range.
    UserKeep,
}

/// What the plan did with a protected segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentFate {
    /// Played entirely, once, at speed 1 (but for its edges, which an expansion's loops may
    /// replay with `PlanConfig::loop_overlap_secs`).
    Kept,
    /// Left out because the target could not hold every protected segment.
    DroppedForLength,
}

/// A protected segment and what became of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentOutcome {
    /// Source frames.
    pub range: Range<usize>,
    /// Uniqueness score (infinite for `--keep` ranges).
    pub score: f32,
    /// Where it came from.
    pub origin: SegmentOrigin,
    /// Kept or dropped.
    pub fate: SegmentFate,
}

/// Per-frame masks and the segments.
#[derive(Clone, Debug)]
pub(crate) struct Protection {
    /// Protected segments, sorted and disjoint.
    pub(crate) segments: Vec<SegmentOutcome>,
    /// Frames that must not play (`--drop`); shape (num_frames,).
    pub(crate) user_drop: Vec<bool>,
}

fn clamp(range: &Range<usize>, num_frames: usize) -> Range<usize> {
    range.start.min(num_frames)..range.end.min(num_frames)
}

/// Subtracts `cuts` (sorted, disjoint) from `range`.
fn subtract(range: Range<usize>, cuts: &[Range<usize>]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = range.start;
    for cut in cuts.iter().filter(|c| c.start < range.end && c.end > range.start) {
        if cut.start > start {
            out.push(start..cut.start);
        }
        start = start.max(cut.end);
    }
    if start < range.end {
        out.push(start..range.end);
    }
    out
}

/// Sorted, merged copy of `ranges`.
fn merged(mut ranges: Vec<Range<usize>>) -> Vec<Range<usize>> {
    ranges.retain(|r| r.start < r.end);
    ranges.sort_by_key(|r| r.start);
    let mut out: Vec<Range<usize>> = Vec::new();
    for r in ranges {
        match out.last_mut() {
            Some(last) if r.start <= last.end => last.end = last.end.max(r.end),
            _ => out.push(r),
        }
    }
    out
}

impl Protection {
    /// Combines the analysis's segments with the user's ranges (all in frames). A `--drop`
    /// range removes frames from the segments it overlaps; a `--keep` range becomes a segment
    /// that is never dropped for length. Overlapping segments merge (the larger score wins).
    pub(crate) fn new(
        num_frames: usize,
        protected: &[ScoredRange],
        keep: &[Range<usize>],
        drop: &[Range<usize>],
    ) -> Result<Protection, PlanError> {
        let drops = merged(drop.iter().map(|r| clamp(r, num_frames)).collect());
        for k in keep {
            if let Some(d) = drops.iter().find(|d| d.start < k.end && k.start < d.end) {
                return Err(PlanError::KeepDropOverlap { keep: k.clone(), drop: d.clone() });
            }
        }
        let mut pieces: Vec<SegmentOutcome> = Vec::new();
        let mut add = |range: Range<usize>, score: f32, origin| {
            for part in subtract(clamp(&range, num_frames), &drops) {
                pieces.push(SegmentOutcome { range: part, score, origin, fate: SegmentFate::Kept });
            }
        };
        for p in protected {
            add(
                p.range.clone(),
                if p.score.is_nan() { 0.0 } else { p.score },
                SegmentOrigin::Analysis,
            );
        }
        for k in keep {
            add(k.clone(), f32::INFINITY, SegmentOrigin::UserKeep);
        }
        pieces.sort_by_key(|s| s.range.start);
        let mut segments: Vec<SegmentOutcome> = Vec::new();
        for s in pieces {
            match segments.last_mut() {
                Some(last) if s.range.start < last.range.end => {
                    last.range.end = last.range.end.max(s.range.end);
                    last.score = last.score.max(s.score);
                    if s.origin == SegmentOrigin::UserKeep {
                        last.origin = SegmentOrigin::UserKeep;
                    }
                }
                _ => segments.push(s),
            }
        }
        let mut user_drop = vec![false; num_frames];
        for d in &drops {
            user_drop[d.clone()].iter_mut().for_each(|f| *f = true);
        }
        Ok(Protection { segments, user_drop })
    }

    /// Frames of the kept segments; shape (num_frames,).
    pub(crate) fn protected_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.user_drop.len()];
        for s in self.segments.iter().filter(|s| s.fate == SegmentFate::Kept) {
            mask[s.range.clone()].iter_mut().for_each(|f| *f = true);
        }
        mask
    }

    /// Frames that must not play: `--drop` ranges and dropped segments; shape (num_frames,).
    pub(crate) fn forbidden_mask(&self) -> Vec<bool> {
        let mut mask = self.user_drop.clone();
        for s in self.segments.iter().filter(|s| s.fate == SegmentFate::DroppedForLength) {
            mask[s.range.clone()].iter_mut().for_each(|f| *f = true);
        }
        mask
    }

    /// Number of frames in kept segments.
    pub(crate) fn kept_frames(&self) -> usize {
        self.segments.iter().filter(|s| s.fate == SegmentFate::Kept).map(|s| s.range.len()).sum()
    }

    /// Drops the least unique kept segment that came from the analysis; false if none is left.
    pub(crate) fn drop_least_unique(&mut self) -> bool {
        self.drop_least_unique_in(&(0..usize::MAX))
    }

    /// Like [`Protection::drop_least_unique`], among the segments inside `span`.
    pub(crate) fn drop_least_unique_in(&mut self, span: &Range<usize>) -> bool {
        let least = self
            .segments
            .iter_mut()
            .filter(|s| s.fate == SegmentFate::Kept && s.origin == SegmentOrigin::Analysis)
            .filter(|s| span.start <= s.range.start && s.range.end <= span.end)
            .min_by(|a, b| a.score.total_cmp(&b.score).then(b.range.start.cmp(&a.range.start)));
        match least {
            Some(s) => {
                s.fate = SegmentFate::DroppedForLength;
                true
            }
            None => false,
        }
    }

    /// Indices of the segments dropped for length, most unique first.
    pub(crate) fn dropped_by_score(&self) -> Vec<usize> {
        self.dropped_by_score_in(&(0..usize::MAX))
    }

    /// Like [`Protection::dropped_by_score`], among the segments inside `span`.
    pub(crate) fn dropped_by_score_in(&self, span: &Range<usize>) -> Vec<usize> {
        let mut dropped: Vec<usize> = (0..self.segments.len())
            .filter(|&i| self.segments[i].fate == SegmentFate::DroppedForLength)
            .filter(|&i| {
                let range = &self.segments[i].range;
                span.start <= range.start && range.end <= span.end
            })
            .collect();
        dropped.sort_by(|&a, &b| self.segments[b].score.total_cmp(&self.segments[a].score));
        dropped
    }

    /// Marks segment `index` kept or dropped for length.
    pub(crate) fn set_kept(&mut self, index: usize, kept: bool) {
        self.segments[index].fate =
            if kept { SegmentFate::Kept } else { SegmentFate::DroppedForLength };
    }

    /// A message naming the dropped segments, if any, in seconds of a clip at `fps` (the
    /// frames of a plan are at the synthesis rate, not always the input's).
    pub(crate) fn message(&self, target_frames: usize, fps: f64) -> Option<String> {
        let secs = |frame: usize| frame as f64 / fps;
        let dropped: Vec<String> = self
            .segments
            .iter()
            .filter(|s| s.fate == SegmentFate::DroppedForLength)
            .map(|s| format!("{:.2}-{:.2} s", secs(s.range.start), secs(s.range.end)))
            .collect();
        (!dropped.is_empty()).then(|| {
            format!(
                "{:.2} s cannot hold all {} unique segments; dropped {} of them, the least \
                 unique: {}",
                secs(target_frames),
                self.segments.len(),
                dropped.len(),
                dropped.join(", ")
            )
        })
    }
}

#[cfg(test)]
#[allow(clippy::single_range_in_vec_init)]
mod tests {
    use super::*;

    #[test]
    fn drop_overrides_and_keep_merges() {
        let protected =
            [ScoredRange { range: 10..20, score: 1.0 }, ScoredRange { range: 40..60, score: 0.5 }];
        let p = Protection::new(100, &protected, &[55..70], &[12..15]).unwrap();
        let ranges: Vec<_> = p.segments.iter().map(|s| s.range.clone()).collect();
        assert_eq!(ranges, vec![10..12, 15..20, 40..70]);
        assert_eq!(p.segments[2].origin, SegmentOrigin::UserKeep);
        assert!(p.forbidden_mask()[13] && !p.forbidden_mask()[11]);
        assert!(Protection::new(100, &protected, &[10..30], &[25..35]).is_err());
    }
}
