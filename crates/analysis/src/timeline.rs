//! The result of an analysis: per-frame uniqueness scores and motif ids, unique / common /
//! neutral segments, the motion words with their motifs, and the resolved config and seed; plain
//! serde data, written as JSON by the front ends and drawn as a picture.

use serde::{Deserialize, Serialize};

use crate::config::AnalysisConfig;
use crate::words::DescriptorKind;

/// What a segment's content is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentLabel {
    /// Among the most unique frames: keep intact, never repeat.
    Unique,
    /// Motifs that occur 3+ times with a close repeat: may be shortened or repeated.
    Common,
    /// Neither: rare-ish material without a close repeat, or too short to tell.
    Neutral,
}

/// One labelled stretch of the clip, in input frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimelineSegment {
    /// First frame.
    pub start_frame: usize,
    /// One past the last frame.
    pub end_frame: usize,
    /// Unique, common or neutral.
    pub kind: SegmentLabel,
    /// Mean per-frame score over the segment.
    pub score: f32,
    /// The motifs of its frames, most frequent first.
    pub motifs: Vec<u32>,
}

impl TimelineSegment {
    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.end_frame - self.start_frame
    }
}

/// One motion word, in input frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WordInfo {
    /// First input frame the word covers.
    pub start_frame: usize,
    /// Input frames it covers.
    pub num_frames: usize,
    /// Its motif.
    pub motif: u32,
    /// Rarity term of its motif (before standardizing): `-ln(n_m / n)` without a codebook, the
    /// tf-idf based rarity with one (see [`crate::Codebook`]).
    pub rarity: f32,
    /// Distance to its nearest repeat outside one word (PCA space, body-height units); `None`
    /// when no word lies outside the exclusion zone.
    pub nearest_repeat: Option<f32>,
    /// Uniqueness: standardized rarity plus standardized nearest-repeat distance.
    pub score: f32,
}

/// Per-motif statistics of the clip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotifStat {
    /// Motif id.
    pub motif: u32,
    /// Words of the clip assigned to it.
    pub num_words: usize,
    /// Occurrences: maximal runs of its words in which each word overlaps or touches the
    /// previous one.
    pub occurrences: usize,
    /// Term frequency `occurrences / occurrences of all motifs in the clip`.
    pub tf: f32,
    /// Inverse document frequency `ln(clips / (1 + clips containing it))` (codebook only).
    pub idf: Option<f32>,
    /// `tf * idf` (codebook only): how characteristic the motif is of this clip.
    pub tfidf: Option<f32>,
    /// The rarity term used for the words of this motif.
    pub rarity: f32,
}

/// Where the rarity term came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// The clip's own motif frequencies: `-ln(n_m / n)`.
    ClipRarity,
    /// A corpus codebook's document frequencies (tf-idf).
    TfIdf {
        /// Clips the codebook was learned on.
        num_clips: usize,
    },
}

/// The analysis of one clip (all per-frame arrays have `num_frames` entries, input frames).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timeline {
    /// Version of mosum-analysis that made it.
    pub version: String,
    /// Frames per second of the input clip.
    pub fps: f64,
    /// Frames of the input clip.
    pub num_frames: usize,
    /// Frames per second the analysis ran at (the clip is resampled above `words.max_fps`).
    pub analysis_fps: f64,
    /// Which joints described the words.
    pub descriptor: DescriptorKind,
    /// Where the rarity term came from.
    pub weighting: Weighting,
    /// Number of motifs (k-means clusters or codebook centroids).
    pub num_motifs: usize,
    /// Uniqueness per frame: the largest score of the words covering it; (num_frames,).
    pub scores: Vec<f32>,
    /// Motif per frame: that of the word centred nearest; (num_frames,).
    pub motifs: Vec<u32>,
    /// Segments covering every frame in order, contiguous.
    pub segments: Vec<TimelineSegment>,
    /// The motion words, in time order.
    pub words: Vec<WordInfo>,
    /// Statistics of every motif that occurs in the clip, by motif id.
    pub motif_stats: Vec<MotifStat>,
    /// The config the analysis ran with (with a codebook's word settings in `words`).
    pub config: AnalysisConfig,
    /// Seed of k-means++ (as in `config.seed`).
    pub seed: u64,
}

impl Timeline {
    /// Per frame, whether it lies in a unique segment; (num_frames,).
    pub fn unique_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.num_frames];
        for segment in self.segments_of(SegmentLabel::Unique) {
            mask[segment.start_frame..segment.end_frame].fill(true);
        }
        mask
    }

    /// The segments of one kind, in time order.
    pub fn segments_of(&self, kind: SegmentLabel) -> impl Iterator<Item = &TimelineSegment> + '_ {
        self.segments.iter().filter(move |s| s.kind == kind)
    }

    /// The label of `frame`, if it is in range.
    pub fn label_at(&self, frame: usize) -> Option<SegmentLabel> {
        self.segments.iter().find(|s| (s.start_frame..s.end_frame).contains(&frame)).map(|s| s.kind)
    }
}
