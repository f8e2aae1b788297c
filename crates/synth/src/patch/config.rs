//! The typed settings of patch-based synthesis (GenMM: Li et al., Example-based Motion Synthesis
//! via Generative Motion Matching, SIGGRAPH 2023), shared by every front end.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// How the coarsest target level is initialized.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PatchInit {
    /// The coarsest source level linearly resampled to the coarsest target length: keeps the order
    /// of the content, so the result is a summary or an expansion of the clip.
    OrderKeeping,
    /// Like [`PatchInit::OrderKeeping`] but without changing the speed: the coarsest source level
    /// is cut into chunks of about `chunk_frames` finest-level frames, played in order at their
    /// own speed, every chunk skipped or repeated as the length asks (a summary plays every
    /// other chunk at 0.5x, an expansion plays each twice at 2x). The plain resample of
    /// `OrderKeeping` plays a 0.5x summary twice as fast at the coarse level, and the patches
    /// then follow that tempo.
    SpeedKeeping {
        /// Chunk length in frames of the finest level (30 = 1 s at 30 fps); at least 2.
        chunk_frames: usize,
    },
    /// The coarsest level follows the source times of an exact-length plan of the whole clip
    /// (the planner of `crate::plan` with nothing protected: cuts or loops at good transition
    /// points, chosen so that the played material keeps the source's mean joint speed; see
    /// `plan::balance`), downsampled to the coarsest level; the patches rearrange from there.
    /// Order and speed are kept, and the choice of material is not biased toward the calm
    /// (expansions) or the lively (summaries) as the plain resample's slowed or hurried tempo
    /// biases it. The times come from the caller ([`crate::patch::synthesize_from`]); without
    /// them this is [`PatchInit::OrderKeeping`].
    Planned,
    /// The order-keeping initialization plus seeded Gaussian noise of standard deviation
    /// `noise_scale` times each channel's standard deviation (over the frames of the coarsest
    /// source level): different seeds give different variations.
    Noisy {
        /// Noise standard deviation, in units of each channel's standard deviation; >= 0.
        noise_scale: f32,
    },
}

/// How the nearest source patch of every target patch is searched at each level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SearchMode {
    /// Exact while a level has at most `max_exact_pairs` (target patch, source patch) pairs; beyond
    /// that a band of `band_radius_frames` around the current source-time map.
    Auto {
        /// Largest number of target patches x source patches searched exhaustively.
        max_exact_pairs: u64,
        /// Band radius (in frames of the level) used at the levels too large for exact search.
        band_radius_frames: usize,
    },
    /// Every source patch at every level: quadratic in the clip length.
    Exact,
    /// At every level, only the source patches whose start lies within `radius_frames` of the
    /// expected start (the current source-time map at the patch's centre): linear in the length.
    Band {
        /// Band radius in frames of the level.
        radius_frames: usize,
    },
}

impl Default for SearchMode {
    fn default() -> Self {
        SearchMode::Auto { max_exact_pairs: 4_000_000, band_radius_frames: 32 }
    }
}

/// Settings of patch-based synthesis. The defaults are GenMM's published parameters, but for the
/// initialization ([`PatchInit::Planned`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PatchConfig {
    /// Frames per patch (GenMM: 11). Reduced to the source or target length when either is
    /// shorter; below 3 frames the method falls back to a plain linear resample.
    pub patch_size: usize,
    /// The completeness term's alpha in D / (alpha + min_i' D(i', j)) (GenMM: 0.01); > 0. Smaller
    /// values push harder for every source patch to be used.
    pub alpha: f32,
    /// Search-and-blend rounds per pyramid level (GenMM: 3); >= 1.
    pub iterations_per_level: usize,
    /// Length ratio between consecutive pyramid levels (GenMM: 0.75); in [0.25, 0.95].
    pub pyramid_ratio: f64,
    /// The coarsest source level is about `coarsest_patches` x `patch_size` frames (GenMM: 5); >= 1.
    pub coarsest_patches: f64,
    /// Initialization of the coarsest target level.
    pub init: PatchInit,
    /// Nearest-patch search strategy.
    pub search: SearchMode,
    /// Pin the first target patch to the first source patch and the last to the last, at every
    /// iteration (not in GenMM). Without it a summary's edge patches, squeezed by the
    /// initialization, match slightly inward at every level, and a 0.5x summary loses about the
    /// first and last 15% of the clip (0.1x gives a crop of the middle).
    pub keep_ends: bool,
    /// How much worse (relative distance) a source patch may be and still be taken to keep a run
    /// of target patches advancing instead of standing on one source patch; 0 turns it off
    /// (GenMM). See `unstall`. *Measured here* (`mosum eval`, mean joint speed of a 2x patch
    /// expansion from the planned initialization over the source's, at 0 / 1 / 1.5 / 3):
    /// cmu_05_20_daz 0.88 / 0.97 / 0.97 / 0.98, cmu_martial_04 0.90 / 1.00 / 1.01 / 1.01,
    /// pirouette 0.95 / 1.05 / 1.07 / 1.13, cmu_salsa_10 0.93 / 0.95 / 0.94 / 0.95, ballet
    /// 0.98 / 0.98 / 0.97 / 1.00; at 1 all 18 body clips of the test data lie within 0.95-1.06.
    /// The share of the source's 1 s windows shown moves erratically with it (daz 0.80 / 0.76 /
    /// 0.93 / 0.91, 0.72 at 2), as does the freezing of a synthetic 2x (see the patch tests: 1.5
    /// and 2.5 froze there). (From the plain resample, before plans, 0 -> 3 had raised daz 0.78
    /// -> 0.92 and martial 0.57 -> 0.77.) Summaries hardly stall and hardly change.
    pub coherence: f32,
    /// Optional weight per channel (length = channels, each finite and >= 0) multiplying that
    /// channel's squared differences in the patch distance; the blend is unweighted.
    pub channel_weights: Option<Vec<f32>>,
    /// Speed check of the retiming pipeline (not of [`super::synthesize`] itself): when the
    /// finished result's mean joint speed lies further than this share from the source's, the
    /// pipeline also makes the alternatives of `crate::speed_check` (other syntheses, and a
    /// speed-balanced plan without synthesis) and keeps the candidate nearest the source's
    /// speed; 0 turns it off. Not for [`PatchInit::Noisy`] variations.
    pub speed_check: f64,
}

impl Default for PatchConfig {
    fn default() -> Self {
        PatchConfig {
            patch_size: 11,
            alpha: 0.01,
            iterations_per_level: 3,
            pyramid_ratio: 0.75,
            coarsest_patches: 5.0,
            init: PatchInit::Planned,
            search: SearchMode::default(),
            keep_ends: true,
            coherence: 1.0,
            channel_weights: None,
            speed_check: crate::speed_check::TOLERANCE,
        }
    }
}

/// A setting of [`PatchConfig`] out of its range.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("invalid patch setting `{field}`: {reason}")]
pub struct ConfigError {
    /// The field's name, as in the serialized config.
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

fn check(
    ok: bool,
    field: &'static str,
    reason: impl FnOnce() -> String,
) -> Result<(), ConfigError> {
    if ok { Ok(()) } else { Err(ConfigError { field, reason: reason() }) }
}

impl PatchConfig {
    /// Checks every setting's range (channel weights are checked against the input's channel
    /// count in [`super::synthesize`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check(self.patch_size >= 1, "patch_size", || "must be at least 1".into())?;
        check(self.alpha.is_finite() && self.alpha > 0.0, "alpha", || {
            format!("must be finite and > 0, got {}", self.alpha)
        })?;
        check(self.iterations_per_level >= 1, "iterations_per_level", || {
            "must be at least 1".into()
        })?;
        check((0.25..=0.95).contains(&self.pyramid_ratio), "pyramid_ratio", || {
            format!("must be in [0.25, 0.95], got {}", self.pyramid_ratio)
        })?;
        check(
            self.coarsest_patches.is_finite() && self.coarsest_patches >= 1.0,
            "coarsest_patches",
            || format!("must be finite and >= 1, got {}", self.coarsest_patches),
        )?;
        check(self.speed_check.is_finite() && self.speed_check >= 0.0, "speed_check", || {
            format!("must be finite and >= 0, got {}", self.speed_check)
        })?;
        check(self.coherence.is_finite() && self.coherence >= 0.0, "coherence", || {
            format!("must be finite and >= 0, got {}", self.coherence)
        })?;
        if let PatchInit::SpeedKeeping { chunk_frames } = self.init {
            check(chunk_frames >= 2, "init.chunk_frames", || {
                format!("must be at least 2, got {chunk_frames}")
            })?;
        }
        if let PatchInit::Noisy { noise_scale } = self.init {
            check(noise_scale.is_finite() && noise_scale >= 0.0, "init.noise_scale", || {
                format!("must be finite and >= 0, got {noise_scale}")
            })?;
        }
        if let Some(weights) = &self.channel_weights {
            let bad = weights.iter().position(|w| !w.is_finite() || *w < 0.0);
            check(bad.is_none(), "channel_weights", || {
                format!("weight {} must be finite and >= 0", bad.unwrap_or(0))
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_genmm_and_valid_and_round_trip() {
        let config = PatchConfig::default();
        assert_eq!((config.patch_size, config.iterations_per_level), (11, 3));
        assert_eq!((config.alpha, config.pyramid_ratio), (0.01, 0.75));
        config.validate().unwrap();
        let json = serde_json::to_string(&config).unwrap();
        assert_eq!(serde_json::from_str::<PatchConfig>(&json).unwrap(), config);
        let partial: PatchConfig =
            serde_json::from_str(r#"{"patch_size": 7, "search": {"band": {"radius_frames": 5}}}"#)
                .unwrap();
        assert_eq!(partial.search, SearchMode::Band { radius_frames: 5 });
        assert!(serde_json::from_str::<PatchConfig>(r#"{"patch": 7}"#).is_err());
    }

    #[test]
    fn rejects_out_of_range_settings() {
        let bad = |change: fn(&mut PatchConfig)| {
            let mut config = PatchConfig::default();
            change(&mut config);
            config.validate().unwrap_err().field
        };
        assert_eq!(bad(|c| c.alpha = 0.0), "alpha");
        assert_eq!(bad(|c| c.alpha = f32::NAN), "alpha");
        assert_eq!(bad(|c| c.patch_size = 0), "patch_size");
        assert_eq!(bad(|c| c.iterations_per_level = 0), "iterations_per_level");
        assert_eq!(bad(|c| c.pyramid_ratio = 1.0), "pyramid_ratio");
        assert_eq!(bad(|c| c.coarsest_patches = 0.5), "coarsest_patches");
        assert_eq!(bad(|c| c.init = PatchInit::Noisy { noise_scale: -1.0 }), "init.noise_scale");
        assert_eq!(bad(|c| c.channel_weights = Some(vec![1.0, f32::NAN])), "channel_weights");
    }
}
