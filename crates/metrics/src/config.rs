//! Settings of the metrics (algorithms.md section 7): window lengths in seconds, match
//! thresholds in body heights, the comparison frame rate and the contact labels.

use mosum_analysis::DistinctiveConfig;
use mosum_features::ContactConfig;
use serde::{Deserialize, Serialize};

use crate::error::{MetricsError, config_error};

/// Settings of [`crate::evaluate()`]; the CLI and the viewer build the same struct.
///
/// Costs are window costs on the pose descriptor of [`crate::pose`]: the mean over a window's
/// frames of the root-mean-square joint distance, in body heights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetricsConfig {
    /// Length of the source windows of coverage, unique coverage and order, seconds (1, as in
    /// GANimator and the distinctive windows of `mosum-analysis`).
    pub window_secs: f64,
    /// Share of the source's windows that count as distinctive (0.2; see
    /// [`mosum_analysis::distinctive_windows`]).
    pub distinctive_share: f64,
    /// A source window is covered when its best window in the result costs less than this,
    /// body heights (0.03: about 5 cm RMS for a 1.8 m body). Measured here: copies after
    /// foot clean-up and patch polish cost 0.005..0.03, the same dance played at 2x speed
    /// 0.02..0.27 (the slow demo at the low end), other dances of the same rig over 0.1.
    pub coverage_threshold: f64,
    /// A distinctive window appears intact where a result window costs less than this, body
    /// heights (0.015: a near-copy, about 3 cm RMS for a 1.8 m body).
    pub intact_threshold: f64,
    /// Window of local diversity, seconds (0.5: GANimator's 15 frames at 30 fps).
    pub local_window_secs: f64,
    /// Shortest source segment of the global-diversity tessellation, seconds (1: GANimator's 30
    /// frames at 30 fps).
    pub min_segment_secs: f64,
    /// Motions above this frame rate are compared at `analysis_fps` (40).
    pub max_fps: f64,
    /// Comparison frame rate for motions above `max_fps` (30).
    pub analysis_fps: f64,
    /// Foot contact labels of the foot-sliding measure, computed on each motion.
    pub contacts: ContactConfig,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        MetricsConfig {
            window_secs: 1.0,
            distinctive_share: 0.2,
            coverage_threshold: 0.03,
            intact_threshold: 0.015,
            local_window_secs: 0.5,
            min_segment_secs: 1.0,
            max_fps: 40.0,
            analysis_fps: 30.0,
            contacts: ContactConfig::default(),
        }
    }
}

impl MetricsConfig {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), MetricsError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(config_error(field, format!("must be a positive finite number, got {value}")))
            }
        };
        positive("window_secs", self.window_secs)?;
        positive("coverage_threshold", self.coverage_threshold)?;
        positive("intact_threshold", self.intact_threshold)?;
        positive("local_window_secs", self.local_window_secs)?;
        positive("min_segment_secs", self.min_segment_secs)?;
        positive("max_fps", self.max_fps)?;
        positive("analysis_fps", self.analysis_fps)?;
        if !(0.0..=1.0).contains(&self.distinctive_share) {
            return Err(config_error(
                "distinctive_share",
                format!("must lie in [0, 1], got {}", self.distinctive_share),
            ));
        }
        if self.analysis_fps > self.max_fps {
            return Err(config_error("analysis_fps", "must not exceed max_fps"));
        }
        self.contacts.validate()?;
        Ok(())
    }

    /// The comparison frame rate for a motion at `fps`: `analysis_fps` above `max_fps`, else
    /// `fps` itself.
    pub fn rate_for(&self, fps: f64) -> f64 {
        if fps > self.max_fps { self.analysis_fps } else { fps }
    }

    /// A duration in frames at `fps`, rounded, at least 1.
    pub fn frames(secs: f64, fps: f64) -> usize {
        ((secs * fps).round() as usize).max(1)
    }

    /// The settings of [`mosum_analysis::distinctive_windows`] that match these.
    pub fn distinctive(&self) -> DistinctiveConfig {
        DistinctiveConfig {
            window_secs: self.window_secs,
            share: self.distinctive_share,
            max_fps: self.max_fps,
            analysis_fps: self.analysis_fps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_bad_values_are_named() {
        assert!(MetricsConfig::default().validate().is_ok());
        let bad = MetricsConfig { coverage_threshold: -1.0, ..MetricsConfig::default() };
        assert!(matches!(
            bad.validate(),
            Err(MetricsError::Config { field: "coverage_threshold", .. })
        ));
        let bad = MetricsConfig { analysis_fps: 60.0, ..MetricsConfig::default() };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn unknown_fields_are_rejected_and_missing_ones_defaulted() {
        let parsed: MetricsConfig = serde_json::from_str(r#"{"window_secs": 2.0}"#).unwrap();
        assert_eq!(parsed.window_secs, 2.0);
        assert_eq!(parsed.analysis_fps, 30.0);
        assert!(serde_json::from_str::<MetricsConfig>(r#"{"windows": 2.0}"#).is_err());
    }
}
