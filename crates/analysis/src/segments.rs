//! From per-frame uniqueness to labelled segments (algorithms.md section 3): the top share of
//! frames seeds unique runs, which grow over frames in a wider top share (hysteresis), merge
//! across small gaps and are widened to a minimum length; every other frame is common when the
//! word centred nearest belongs to a motif occurring 3+ times and has a close repeat, else
//! neutral, with short common/neutral runs absorbed by their neighbours.

use crate::config::SegmentConfig;
use crate::profile::quantile;
use crate::timeline::SegmentLabel;

/// Labels every frame. `scores`: (num_frames,) uniqueness; `common`: (num_frames,) whether the
/// frame's word is common; `fps`: frames per second of both.
pub(crate) fn label_frames(
    scores: &[f64],
    common: &[bool],
    fps: f64,
    config: &SegmentConfig,
) -> Vec<SegmentLabel> {
    let n = scores.len();
    let unique = unique_frames(scores, fps, config);
    let mut labels: Vec<SegmentLabel> = (0..n)
        .map(|f| match (unique[f], common[f]) {
            (true, _) => SegmentLabel::Unique,
            (false, true) => SegmentLabel::Common,
            (false, false) => SegmentLabel::Neutral,
        })
        .collect();
    absorb_short_runs(&mut labels, frames(config.min_run_secs, fps));
    labels
}

/// Maximal runs of equal labels: (start, end exclusive, label).
pub(crate) fn runs(labels: &[SegmentLabel]) -> Vec<(usize, usize, SegmentLabel)> {
    let mut out: Vec<(usize, usize, SegmentLabel)> = Vec::new();
    for (f, &label) in labels.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == label => last.1 = f + 1,
            _ => out.push((f, f + 1, label)),
        }
    }
    out
}

fn frames(secs: f64, fps: f64) -> usize {
    (secs * fps).round() as usize
}

/// Per frame, whether it is unique.
fn unique_frames(scores: &[f64], fps: f64, config: &SegmentConfig) -> Vec<bool> {
    let n = scores.len();
    let mut unique = vec![false; n];
    let (min, max) =
        scores.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| (a.min(s), b.max(s)));
    if n == 0 || config.unique_share <= 0.0 || max - min <= 1e-9 {
        return unique;
    }
    let high = quantile(scores, 1.0 - config.unique_share).unwrap_or(f64::INFINITY);
    let low = quantile(scores, 1.0 - config.grow_share).unwrap_or(high).min(high);
    for f in 0..n {
        unique[f] = scores[f] >= high;
    }
    // Grow every seeded run over frames at or above `low`.
    for f in 1..n {
        if unique[f - 1] && scores[f] >= low {
            unique[f] = true;
        }
    }
    for f in (0..n.saturating_sub(1)).rev() {
        if unique[f + 1] && scores[f] >= low {
            unique[f] = true;
        }
    }
    fill_gaps(&mut unique, frames(config.merge_gap_secs, fps));
    pad(&mut unique, frames(config.pad_secs, fps));
    widen(&mut unique, frames(config.min_unique_secs, fps));
    fill_gaps(&mut unique, frames(config.merge_gap_secs, fps));
    unique
}

/// Sets gaps of fewer than `max_gap` false frames between true runs.
fn fill_gaps(mask: &mut [bool], max_gap: usize) {
    let mut last_true: Option<usize> = None;
    for f in 0..mask.len() {
        if mask[f] {
            if let Some(last) = last_true
                && f - last - 1 < max_gap
            {
                mask[last + 1..f].fill(true);
            }
            last_true = Some(f);
        }
    }
}

/// Extends every true run by `margin` frames on both sides (clamped to the clip).
fn pad(mask: &mut [bool], margin: usize) {
    if margin == 0 {
        return;
    }
    for (start, end) in runs_of(mask) {
        let (lo, hi) = (start.saturating_sub(margin), (end + margin).min(mask.len()));
        mask[lo..hi].fill(true);
    }
}

/// Widens every true run shorter than `min_len` symmetrically (clamped to the clip).
fn widen(mask: &mut [bool], min_len: usize) {
    let n = mask.len();
    let min_len = min_len.min(n);
    let spans: Vec<(usize, usize)> = runs_of(mask);
    for (start, end) in spans {
        if end - start >= min_len {
            continue;
        }
        let missing = min_len - (end - start);
        let mut lo = start.saturating_sub(missing / 2);
        let hi = (lo + min_len).min(n);
        lo = hi - min_len;
        mask[lo..hi].fill(true);
    }
}

fn runs_of(mask: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut f = 0;
    while f < mask.len() {
        if mask[f] {
            let start = f;
            while f < mask.len() && mask[f] {
                f += 1;
            }
            out.push((start, f));
        } else {
            f += 1;
        }
    }
    out
}

/// Relabels common/neutral runs shorter than `min_len` with the label of their longer
/// common/neutral neighbour (unique runs are never changed, and never absorb).
fn absorb_short_runs(labels: &mut [SegmentLabel], min_len: usize) {
    loop {
        let all = runs(labels);
        let neighbour =
            |i: Option<usize>| i.and_then(|i| all.get(i)).filter(|r| r.2 != SegmentLabel::Unique);
        let change = all.iter().enumerate().find_map(|(index, &(start, end, label))| {
            if label == SegmentLabel::Unique || end - start >= min_len {
                return None;
            }
            let pick = match (neighbour(index.checked_sub(1)), neighbour(Some(index + 1))) {
                (Some(b), Some(a)) => {
                    if b.1 - b.0 >= a.1 - a.0 {
                        b.2
                    } else {
                        a.2
                    }
                }
                (Some(b), None) => b.2,
                (None, Some(a)) => a.2,
                // Between unique runs or alone: stays as it is.
                (None, None) => return None,
            };
            Some((start, end, pick))
        });
        let Some((start, end, label)) = change else { return };
        // Each change merges the run into a neighbour, so the number of runs falls.
        labels[start..end].fill(label);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SegmentLabel::{Common, Neutral, Unique};

    #[test]
    fn hysteresis_grows_seeds_and_widens_short_runs() {
        // 100 frames at 10 fps: a plateau at 40..60 (score 3), shoulders at 35..40 and 60..65
        // (score 1.5), a lone spike at 90 (score 3).
        let mut scores = vec![0.0; 100];
        scores[35..65].fill(1.5);
        scores[40..60].fill(3.0);
        scores[90] = 3.0;
        let config = SegmentConfig {
            unique_share: 0.2,
            grow_share: 0.3,
            pad_secs: 0.0,
            ..SegmentConfig::default()
        };
        let unique = unique_frames(&scores, 10.0, &config);
        assert!(unique[35..65].iter().all(|&u| u), "grown over the shoulders");
        assert!(!unique[34] && !unique[65]);
        // The spike is widened to 0.5 s (5 frames).
        assert_eq!(unique[80..100].iter().filter(|&&u| u).count(), 5);
        // Flat scores: nothing is unique.
        assert!(unique_frames(&[1.0; 50], 10.0, &config).iter().all(|&u| !u));
    }

    #[test]
    fn short_common_or_neutral_runs_join_a_neighbour() {
        let mut labels = vec![Common; 10];
        labels[4] = Neutral;
        labels.extend([Unique; 3]);
        labels.extend([Neutral; 2]);
        absorb_short_runs(&mut labels, 3);
        assert_eq!(runs(&labels), vec![(0, 10, Common), (10, 13, Unique), (13, 15, Neutral)]);
    }
}
