//! Per-frame uniqueness of one clip (algorithms.md section 3, after Aristidou et al., Deep Motifs
//! and Motion Signatures, SIGGRAPH Asia 2018, and the matrix profile of Yeh et al., ICDM 2016):
//! words -> PCA -> motifs (own k-means, or a corpus codebook) -> word scores -> frame scores ->
//! segments, mapped back to the input's frames.
//!
//! Word score = standardize(rarity) + standardize(nearest-repeat distance), where rarity is the
//! motif's self-information `-ln(n_m / n)` in the clip, or with a codebook its tf-idf based
//! rarity (see [`crate::Codebook`]). `n_m` counts the motif's *occurrences*: maximal runs of its
//! words in which each word overlaps or touches the previous one; `n` is the sum over motifs.
//! Counting words instead would make a long unique figure (a 4 s spin that k-means gives a motif
//! of its own, 15 words in one run) look as frequent as a move danced three times; counting
//! occurrences it is what it is, a motif seen once. A word without any word outside its exclusion zone (clips
//! under two words long) gets the largest nearest-repeat distance of the clip (0 if none has
//! one). A frame's score is the largest score of the words covering it; its motif is that of the
//! word centred nearest.
//!
//! Clips shorter than one word are analysed as one word (the last frame repeated): one motif, all
//! scores 0, a single neutral segment. A clip without frames gives an empty timeline.

use mosum_motion::Motion;

use crate::codebook::{ClipWords, Codebook};
use crate::config::{AnalysisConfig, DescriptorChoice};
use crate::error::AnalysisError;
use crate::kmeans::{assign, kmeans};
use crate::pca::Pca;
use crate::profile::{nearest_repeat, quantile, standardize};
use crate::segments::{label_frames, runs};
use crate::timeline::{MotifStat, SegmentLabel, Timeline, TimelineSegment, Weighting, WordInfo};
use crate::words::DescriptorKind;

/// Analyses `motion`: per-frame uniqueness, motifs and unique/common segments. With a codebook,
/// its PCA and centroids define the motifs, its word settings replace `config.words`, the
/// landmark descriptor is required, and the rarity term is tf-idf based.
pub fn analyze(
    motion: &Motion,
    config: &AnalysisConfig,
    codebook: Option<&Codebook>,
) -> Result<Timeline, AnalysisError> {
    config.validate()?;
    let mut resolved = config.clone();
    if let Some(codebook) = codebook {
        codebook.check()?;
        resolved.words = codebook.words.clone();
        resolved.descriptor = DescriptorChoice::Landmarks;
    }
    if motion.num_frames() == 0 {
        return Ok(empty_timeline(motion, resolved, codebook));
    }
    let clip = match codebook {
        Some(codebook) => ClipWords::for_codebook(motion, codebook)?,
        None => ClipWords::new(motion, &resolved.words, resolved.descriptor, None)?,
    };
    let n = clip.starts.len();
    let (projected, motifs, num_motifs) = match codebook {
        Some(codebook) => {
            let projected = codebook.pca.project(&clip.descriptors)?;
            let (motifs, _) = assign(&projected, &codebook.centroids);
            (projected, motifs, codebook.centroids.rows())
        }
        None => {
            let pca = Pca::fit(&clip.descriptors, resolved.pca_dims)?;
            let projected = pca.project(&clip.descriptors)?;
            let k = resolved.motifs.resolve(n);
            let result = kmeans(&projected, k, &resolved.kmeans, resolved.seed)?;
            (projected, result.assignments, result.centroids.rows())
        }
    };
    let stats = motif_stats(&motifs, &clip.starts, clip.length, num_motifs, codebook);
    let rarity: Vec<f64> = motifs.iter().map(|&m| f64::from(stats[m as usize].rarity)).collect();
    let repeats = nearest_repeat(&projected, &clip.starts, clip.length);
    let largest = repeats.iter().flatten().copied().fold(0.0f64, f64::max);
    let filled: Vec<f64> = repeats.iter().map(|r| r.unwrap_or(largest)).collect();
    let word_scores: Vec<f64> =
        standardize(&rarity).iter().zip(standardize(&filled)).map(|(r, p)| r + p).collect();

    // Per analysis frame: score (max over covering words), nearest-centred word.
    let frames = clip.prepared.num_frames;
    let mut scores = vec![f64::NEG_INFINITY; frames];
    for (&start, &score) in clip.starts.iter().zip(&word_scores) {
        for value in &mut scores[start..(start + clip.length).min(frames)] {
            *value = value.max(score);
        }
    }
    let nearest_word = nearest_centred(&clip.starts, clip.length, frames);
    let close = quantile(
        &repeats.iter().flatten().copied().collect::<Vec<_>>(),
        resolved.segments.close_repeat_quantile,
    );
    let word_common: Vec<bool> = (0..n)
        .map(|w| {
            let stat = &stats[motifs[w] as usize];
            let near = matches!((repeats[w], close), (Some(d), Some(c)) if d <= c);
            stat.occurrences >= resolved.segments.common_min_occurrences && near
        })
        .collect();
    let frame_common: Vec<bool> = nearest_word.iter().map(|&w| word_common[w]).collect();
    let labels = label_frames(&scores, &frame_common, clip.prepared.fps, &resolved.segments);

    // Back to input frames.
    let prepared = &clip.prepared;
    let input = motion.num_frames();
    let frame_scores: Vec<f32> =
        (0..input).map(|f| scores[prepared.to_analysis(f)] as f32).collect();
    let frame_motifs: Vec<u32> =
        (0..input).map(|f| motifs[nearest_word[prepared.to_analysis(f)]]).collect();
    let mut segments = Vec::new();
    let mut start = 0;
    let analysis_runs = runs(&labels);
    for (index, &(_, end, kind)) in analysis_runs.iter().enumerate() {
        let end = if index + 1 == analysis_runs.len() {
            input
        } else {
            prepared.to_input(end).max(start)
        };
        if end > start {
            segments.push(segment(start, end, kind, &frame_scores, &frame_motifs));
            start = end;
        }
    }
    let words = (0..n)
        .map(|w| {
            let first = prepared.to_input(clip.starts[w]);
            let last = prepared.to_input((clip.starts[w] + clip.length).min(frames));
            WordInfo {
                start_frame: first.min(input - 1),
                num_frames: last.saturating_sub(first).max(1),
                motif: motifs[w],
                rarity: rarity[w] as f32,
                nearest_repeat: repeats[w].map(|d| d as f32),
                score: word_scores[w] as f32,
            }
        })
        .collect();
    Ok(Timeline {
        version: env!("CARGO_PKG_VERSION").into(),
        fps: motion.fps(),
        num_frames: input,
        analysis_fps: prepared.fps,
        descriptor: prepared.descriptor,
        weighting: weighting(codebook),
        num_motifs,
        scores: frame_scores,
        motifs: frame_motifs,
        segments,
        words,
        motif_stats: stats.into_iter().filter(|s| s.num_words > 0).collect(),
        seed: resolved.seed,
        config: resolved,
    })
}

fn weighting(codebook: Option<&Codebook>) -> Weighting {
    match codebook {
        Some(codebook) => Weighting::TfIdf { num_clips: codebook.num_clips },
        None => Weighting::ClipRarity,
    }
}

fn empty_timeline(
    motion: &Motion,
    config: AnalysisConfig,
    codebook: Option<&Codebook>,
) -> Timeline {
    let fps = motion.fps();
    Timeline {
        version: env!("CARGO_PKG_VERSION").into(),
        fps,
        num_frames: 0,
        analysis_fps: config.words.rate_for(fps),
        descriptor: match config.descriptor {
            DescriptorChoice::AllJoints => DescriptorKind::AllJoints,
            _ => DescriptorKind::Landmarks,
        },
        weighting: weighting(codebook),
        num_motifs: 0,
        scores: Vec::new(),
        motifs: Vec::new(),
        segments: Vec::new(),
        words: Vec::new(),
        motif_stats: Vec::new(),
        seed: config.seed,
        config,
    }
}

/// Per frame, the index of the word whose centre (`start + length / 2`) is nearest; (frames,).
fn nearest_centred(starts: &[usize], length: usize, frames: usize) -> Vec<usize> {
    let centres: Vec<f64> =
        starts.iter().map(|&s| s as f64 + 0.5 * (length as f64 - 1.0)).collect();
    let mut w = 0;
    (0..frames)
        .map(|f| {
            let t = f as f64;
            while w + 1 < centres.len() && (centres[w + 1] - t).abs() <= (centres[w] - t).abs() {
                w += 1;
            }
            w
        })
        .collect()
}

/// Statistics of all `num_motifs` motifs (unused ones with zero counts).
fn motif_stats(
    motifs: &[u32],
    starts: &[usize],
    length: usize,
    num_motifs: usize,
    codebook: Option<&Codebook>,
) -> Vec<MotifStat> {
    let mut counts = vec![0usize; num_motifs];
    let mut occurrences = vec![0usize; num_motifs];
    let mut last: Vec<Option<usize>> = vec![None; num_motifs];
    for (&m, &start) in motifs.iter().zip(starts) {
        let m = m as usize;
        counts[m] += 1;
        // A new occurrence unless the previous word of this motif overlaps or touches this one.
        if last[m].is_none_or(|l| start > l + length) {
            occurrences[m] += 1;
        }
        last[m] = Some(start);
    }
    let total = occurrences.iter().sum::<usize>().max(1) as f64;
    (0..num_motifs)
        .map(|m| {
            let tf = occurrences[m] as f64 / total;
            let self_information = if occurrences[m] > 0 { -tf.ln() } else { 0.0 };
            let (idf, rarity) = match codebook {
                Some(codebook) => {
                    let idf = codebook.idf(m);
                    (Some(idf), idf.max(0.0) * self_information)
                }
                None => (None, self_information),
            };
            MotifStat {
                motif: m as u32,
                num_words: counts[m],
                occurrences: occurrences[m],
                tf: tf as f32,
                idf: idf.map(|v| v as f32),
                tfidf: idf.map(|v| (tf * v) as f32),
                rarity: rarity as f32,
            }
        })
        .collect()
}

/// A segment over input frames `start..end` with its mean score and motifs by frequency.
fn segment(
    start: usize,
    end: usize,
    kind: SegmentLabel,
    scores: &[f32],
    motifs: &[u32],
) -> TimelineSegment {
    let span = &scores[start..end];
    let score = span.iter().sum::<f32>() / span.len().max(1) as f32;
    let mut counts: Vec<(u32, usize)> = Vec::new();
    for &m in &motifs[start..end] {
        match counts.iter_mut().find(|(id, _)| *id == m) {
            Some((_, c)) => *c += 1,
            None => counts.push((m, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    TimelineSegment {
        start_frame: start,
        end_frame: end,
        kind,
        score,
        motifs: counts.into_iter().map(|(m, _)| m).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_centred_word() {
        // Words of 4 frames at 0, 2, 4: centres 1.5, 3.5, 5.5.
        assert_eq!(nearest_centred(&[0, 2, 4], 4, 8), vec![0, 0, 0, 1, 1, 2, 2, 2]);
    }
}
