//! The typed settings of the analysis (algorithms.md section 3), shared by every front end:
//! words, PCA, motifs, segments; `Default`, `validate()`, serde with `deny_unknown_fields`.

use serde::{Deserialize, Serialize};

use crate::error::{AnalysisError, config_error};
use crate::kmeans::KMeansConfig;

/// How motion words are cut and described.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WordConfig {
    /// Clips above this frame rate are resampled to `analysis_fps` first (frames per second).
    pub max_fps: f64,
    /// Frame rate of the analysis for clips above `max_fps` (frames per second).
    pub analysis_fps: f64,
    /// Length of a word, seconds (0.667 s: 20 frames at 30 fps, 16 at 24 fps).
    pub length_secs: f64,
    /// Stride between word starts as a share of the word length (0.25: a quarter word).
    pub stride_fraction: f64,
    /// Every `pose_step`-th frame of a word enters its descriptor (>= 1; 2 halves the dimension
    /// of smooth motion at little loss).
    pub pose_step: usize,
    /// Velocities (body heights per second) are multiplied by this many seconds so that they are
    /// on the scale of the positions (body heights).
    pub velocity_weight_secs: f64,
}

impl Default for WordConfig {
    fn default() -> Self {
        WordConfig {
            max_fps: 40.0,
            analysis_fps: 30.0,
            length_secs: 2.0 / 3.0,
            stride_fraction: 0.25,
            pose_step: 2,
            velocity_weight_secs: 0.1,
        }
    }
}

impl WordConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        positive("words.max_fps", self.max_fps)?;
        positive("words.analysis_fps", self.analysis_fps)?;
        if self.analysis_fps > self.max_fps {
            return Err(config_error("words.analysis_fps", "must not exceed words.max_fps"));
        }
        positive("words.length_secs", self.length_secs)?;
        if !(self.stride_fraction > 0.0 && self.stride_fraction <= 1.0) {
            return Err(config_error(
                "words.stride_fraction",
                format!("must lie in (0, 1], got {}", self.stride_fraction),
            ));
        }
        if self.pose_step == 0 {
            return Err(config_error("words.pose_step", "must be at least 1"));
        }
        if !(self.velocity_weight_secs >= 0.0 && self.velocity_weight_secs.is_finite()) {
            return Err(config_error("words.velocity_weight_secs", "must be finite and >= 0"));
        }
        Ok(())
    }

    /// The frame rate the analysis runs at for a clip at `fps`.
    pub fn rate_for(&self, fps: f64) -> f64 {
        if fps > self.max_fps { self.analysis_fps } else { fps }
    }

    /// Word length in frames at `fps` (at least 2).
    pub fn length_frames(&self, fps: f64) -> usize {
        ((self.length_secs * fps).round() as usize).max(2)
    }

    /// Stride in frames at `fps` (at least 1).
    pub fn stride_frames(&self, fps: f64) -> usize {
        ((self.length_frames(fps) as f64 * self.stride_fraction).round() as usize).max(1)
    }
}

/// Which joints describe a word.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DescriptorChoice {
    /// The ten [`crate::Landmark`]s when the rig has them, else every joint.
    #[default]
    Auto,
    /// The ten landmarks; an error when the rig lacks one.
    Landmarks,
    /// Every joint of the skeleton (not comparable across rigs).
    AllJoints,
}

/// How many motifs k-means makes for one clip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MotifCount {
    /// `round(num_words / words_per_motif)`, clamped to `min..=max` (and to the word count).
    Auto {
        /// Words per motif (10).
        words_per_motif: f64,
        /// Fewest motifs (8).
        min: usize,
        /// Most motifs (64).
        max: usize,
    },
    /// Exactly this many (clamped to the word count).
    Fixed(usize),
}

impl Default for MotifCount {
    fn default() -> Self {
        MotifCount::Auto { words_per_motif: 10.0, min: 8, max: 64 }
    }
}

impl MotifCount {
    /// The number of motifs for `num_words` words (0 for no words, else 1..=num_words).
    pub fn resolve(&self, num_words: usize) -> usize {
        let k = match *self {
            MotifCount::Auto { words_per_motif, min, max } => {
                ((num_words as f64 / words_per_motif).round() as usize).clamp(min, max)
            }
            MotifCount::Fixed(k) => k,
        };
        k.clamp(1, num_words.max(1)).min(num_words)
    }

    fn validate(&self) -> Result<(), AnalysisError> {
        match *self {
            MotifCount::Auto { words_per_motif, min, max } => {
                positive("motifs.words_per_motif", words_per_motif)?;
                if min == 0 || min > max {
                    return Err(config_error(
                        "motifs",
                        format!("need 1 <= min <= max, got {min}..{max}"),
                    ));
                }
            }
            MotifCount::Fixed(0) => return Err(config_error("motifs", "need at least 1 motif")),
            MotifCount::Fixed(_) => {}
        }
        Ok(())
    }
}

/// How frame scores become segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SegmentConfig {
    /// Frames scoring in this top share seed unique runs (0.2).
    pub unique_share: f64,
    /// Unique runs grow over neighbouring frames scoring in this top share (hysteresis; >=
    /// `unique_share`; 0.3).
    pub grow_share: f64,
    /// Unique runs closer than this merge (seconds).
    pub merge_gap_secs: f64,
    /// Unique runs shorter than this are widened to it, symmetrically (seconds).
    pub min_unique_secs: f64,
    /// Every unique run is extended by this much on both sides (seconds), so that the whole
    /// of a distinctive moment, lead-in and follow-through included, lies inside it.
    pub pad_secs: f64,
    /// A motif is common when it occurs at least this many times (separate runs of its words).
    pub common_min_occurrences: usize,
    /// A word has a close repeat when its nearest-repeat distance is at most this quantile of
    /// all words' (0.6).
    pub close_repeat_quantile: f64,
    /// Common and neutral runs shorter than this join their neighbour (seconds).
    pub min_run_secs: f64,
}

impl Default for SegmentConfig {
    fn default() -> Self {
        SegmentConfig {
            unique_share: 0.2,
            grow_share: 0.3,
            merge_gap_secs: 0.5,
            min_unique_secs: 0.5,
            pad_secs: 0.25,
            common_min_occurrences: 3,
            close_repeat_quantile: 0.6,
            min_run_secs: 0.5,
        }
    }
}

impl SegmentConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        unit("segments.unique_share", self.unique_share)?;
        unit("segments.grow_share", self.grow_share)?;
        if self.grow_share < self.unique_share {
            return Err(config_error(
                "segments.grow_share",
                "must be at least segments.unique_share",
            ));
        }
        unit("segments.close_repeat_quantile", self.close_repeat_quantile)?;
        for (field, value) in [
            ("segments.merge_gap_secs", self.merge_gap_secs),
            ("segments.min_unique_secs", self.min_unique_secs),
            ("segments.pad_secs", self.pad_secs),
            ("segments.min_run_secs", self.min_run_secs),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(config_error(field, format!("must be finite and >= 0, got {value}")));
            }
        }
        Ok(())
    }
}

/// Settings of [`crate::analyze()`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnalysisConfig {
    /// Motion words (ignored when a codebook is given: the codebook's own word settings apply).
    pub words: WordConfig,
    /// Which joints describe a word (a codebook always uses landmarks).
    pub descriptor: DescriptorChoice,
    /// At most this many PCA dimensions (64).
    pub pca_dims: usize,
    /// Number of motifs of one clip.
    pub motifs: MotifCount,
    /// k-means settings.
    pub kmeans: KMeansConfig,
    /// Segment labelling.
    pub segments: SegmentConfig,
    /// Seed of k-means++.
    pub seed: u64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            words: WordConfig::default(),
            descriptor: DescriptorChoice::Auto,
            pca_dims: 64,
            motifs: MotifCount::default(),
            kmeans: KMeansConfig::default(),
            segments: SegmentConfig::default(),
            seed: 0x6D6F_7375_6D41,
        }
    }
}

impl AnalysisConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        self.words.validate()?;
        if self.pca_dims == 0 {
            return Err(config_error("pca_dims", "must be at least 1"));
        }
        self.motifs.validate()?;
        self.kmeans.validate()?;
        self.segments.validate()
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), AnalysisError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(config_error(field, format!("must be a positive finite number, got {value}")))
    }
}

fn unit(field: &'static str, value: f64) -> Result<(), AnalysisError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(config_error(field, format!("must lie in [0, 1], got {value}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motif_count_clamps() {
        let auto = MotifCount::default();
        assert_eq!(auto.resolve(0), 0);
        assert_eq!(auto.resolve(5), 5);
        assert_eq!(auto.resolve(50), 8);
        assert_eq!(auto.resolve(225), 23);
        assert_eq!(auto.resolve(5000), 64);
        assert_eq!(MotifCount::Fixed(100).resolve(30), 30);
    }

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        AnalysisConfig::default().validate().unwrap();
        let mut config = AnalysisConfig::default();
        config.segments.grow_share = 0.1;
        let error = config.validate().unwrap_err().to_string();
        assert!(error.contains("segments.grow_share"), "{error}");
        let json = r#"{"pca_dims": 8, "typo": 1}"#;
        assert!(serde_json::from_str::<AnalysisConfig>(json).is_err());
        let parsed: AnalysisConfig = serde_json::from_str(r#"{"pca_dims": 8}"#).unwrap();
        assert_eq!(parsed.pca_dims, 8);
    }

    #[test]
    fn word_frames_at_common_rates() {
        let words = WordConfig::default();
        assert_eq!((words.length_frames(30.0), words.stride_frames(30.0)), (20, 5));
        assert_eq!((words.length_frames(24.0), words.stride_frames(24.0)), (16, 4));
        assert_eq!(words.rate_for(120.0), 30.0);
        assert_eq!(words.rate_for(24.0), 24.0);
    }
}
