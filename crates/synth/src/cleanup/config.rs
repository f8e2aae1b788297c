//! The typed settings of the clean-up after synthesis (foot pinning, floor, translation
//! control), shared by every front end.

use serde::{Deserialize, Serialize};

use super::CleanupError;
use super::stats::MotionKind;

/// How the root's planar path is controlled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TranslationMode {
    /// [`TranslationMode::InPlace`] or [`TranslationMode::Locomotion`], as the source's
    /// [`super::MotionKind`] says.
    #[default]
    Auto,
    /// Keep the root inside the source's planar range, without a slow drift.
    InPlace,
    /// Match the source's travel per second (net and path speed).
    Locomotion,
    /// Leave the root path as it is.
    Off,
}

impl TranslationMode {
    /// The mode applied to a source of `kind`: [`TranslationMode::Auto`] resolved to
    /// `InPlace` or `Locomotion`, any other mode as it is.
    pub fn resolved(self, kind: MotionKind) -> TranslationMode {
        match (self, kind) {
            (TranslationMode::Auto, MotionKind::InPlace) => TranslationMode::InPlace,
            (TranslationMode::Auto, MotionKind::Locomotion) => TranslationMode::Locomotion,
            (mode, _) => mode,
        }
    }
}

/// Longest ease, frames: [`CleanupConfig::ease_frames`] saturates here.
pub const MAX_EASE_FRAMES: usize = 1 << 24;

/// Settings of [`super::clean_up`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CleanupConfig {
    /// Length of the ease into and out of each pinned contact run, seconds (default 1/6 s: 5
    /// frames at 30 fps, rounded to whole frames at the motion's real rate); >= 0.
    pub ease_secs: f64,
    /// Pin every foot contact run to its mean position with two-bone IK.
    pub pin_feet: bool,
    /// Keep every foot joint at or above its floor in the source.
    pub keep_above_floor: bool,
    /// Fade the pinning back out where it left a joint step larger than the source's largest
    /// and than the step before pinning.
    pub guard_pops: bool,
    /// Before anything else, re-time the frames around every step of the synthesized result
    /// that is larger than the source's largest, so the move is spread out (see `even`).
    pub even_pops: bool,
    /// Translation control of the root.
    pub translation: TranslationMode,
    /// With locomotion control, a result longer than its source turns round where it would
    /// leave the source's floor range (see `turn`), keeping its travel per second; `false`
    /// lets it walk on in a straight line.
    pub turn_back: bool,
    /// With in-place control, a result longer than its source whose root would leave the
    /// source's range also turns round there (see `turn`) before it is held in the range,
    /// instead of having the travel of its moves squeezed out. Off by default: a turn changes
    /// where the figure faces (a dance faces its audience). The patch method's speed check
    /// turns it on for its alternatives when every candidate plays too slowly.
    pub turn_in_place: bool,
    /// A contact run of synthesized frames (none kept) at least this long, seconds, whose one
    /// pin (its mean) lies out of the leg's reach on some frame, is pinned to its foot's moving
    /// mean over a window this long instead (see `feet`); 0 pins every run to one place. A
    /// stance that long is a body that patch synthesis shifts about over its standing feet
    /// (copies of the source from a few places blended): held at the whole run's mean, the foot
    /// left the leg out of reach and a nearly straight knee, eased towards straight, twisted.
    /// Default 4. *Measured here* (the quality bench, patch method, session 22): the first 11 s
    /// of formats/A_test at 2x (its feet in contact all 22 s) fastest joint turn 3.49 -> 1.47
    /// times its source's (a knee), distinctive windows intact 0.85 -> 1.00; the short pieces'
    /// fastest turn mean 1.40 -> 1.35, largest 3.49 -> 2.42, windows intact 0.54 -> 0.57, foot
    /// sliding 0.12 -> 0.15 of the source's (largest 0.66 -> 0.77: test_mocapbank's first 8 s
    /// at 2x, from 0.08, its windows intact 0.00 -> 0.74); whole clips windows intact 0.56 ->
    /// 0.56, sliding 0.20 -> 0.22, fastest turn 1.25 -> 1.27 (the speed check keeps another of
    /// ballet's 0.5x candidates, 0.99 of the source's speed instead of 1.01: intact 0.42 ->
    /// 0.33). The content method's runs hold kept frames: none moved. Every long run followed
    /// its moving mean at first; the demo's tests then showed a body swaying under its planted
    /// feet sway the feet too (sliding 0.0039 body heights a second, the source's 0.00001), so
    /// only runs out of reach do. Of that first version: from 3 s, the first 5 s of
    /// cmu_05_20_daz at 2x turned a shin 3.65x (2.79 before); from 2 s, test_mocapbank's feet
    /// slid 0.93 of the source's; from 6 s, A_test's knee turned 2.88x; held at the run's mean
    /// height (the window across the floor only), 3.09x.
    pub long_stance_secs: f64,
}

impl Default for CleanupConfig {
    fn default() -> Self {
        CleanupConfig {
            ease_secs: 5.0 / 30.0,
            pin_feet: true,
            keep_above_floor: true,
            guard_pops: true,
            even_pops: true,
            translation: TranslationMode::Auto,
            turn_back: true,
            turn_in_place: false,
            long_stance_secs: 4.0,
        }
    }
}

impl CleanupConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), CleanupError> {
        if !(self.ease_secs.is_finite() && self.ease_secs >= 0.0 && self.ease_secs <= 10.0) {
            return Err(CleanupError::Config {
                field: "ease_secs",
                reason: format!("must lie in [0, 10] seconds, got {}", self.ease_secs),
            });
        }
        if !(self.long_stance_secs.is_finite() && self.long_stance_secs >= 0.0) {
            return Err(CleanupError::Config {
                field: "long_stance_secs",
                reason: format!("must be a finite number >= 0, got {}", self.long_stance_secs),
            });
        }
        Ok(())
    }

    /// [`CleanupConfig::long_stance_secs`] in whole frames at `frame_time_secs` seconds per
    /// frame (at least 2; 0 when off), at most [`MAX_EASE_FRAMES`].
    pub fn long_stance_frames(&self, frame_time_secs: f64) -> usize {
        if self.long_stance_secs <= 0.0 {
            return 0;
        }
        let frames = self.long_stance_secs / frame_time_secs;
        if frames.is_finite() {
            (frames.round() as usize).clamp(2, MAX_EASE_FRAMES)
        } else {
            MAX_EASE_FRAMES
        }
    }

    /// The ease length in whole frames at `frame_time_secs` seconds per frame, at most
    /// [`MAX_EASE_FRAMES`] (an absurd frame time such as 1e-300 s must not overflow the
    /// frame arithmetic).
    pub fn ease_frames(&self, frame_time_secs: f64) -> usize {
        let frames = self.ease_secs / frame_time_secs;
        if frames.is_finite() && frames > 0.0 {
            (frames.round() as usize).min(MAX_EASE_FRAMES)
        } else if frames > 0.0 {
            MAX_EASE_FRAMES
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ease_scales_with_the_frame_rate() {
        let config = CleanupConfig::default();
        assert_eq!(config.ease_frames(1.0 / 30.0), 5);
        assert_eq!(config.ease_frames(1.0 / 120.0), 20);
        assert_eq!(config.ease_frames(1.0 / 24.0), 4);
    }

    #[test]
    fn rejects_bad_values_and_unknown_fields() {
        assert!(CleanupConfig::default().validate().is_ok());
        let bad = CleanupConfig { ease_secs: f64::NAN, ..CleanupConfig::default() };
        assert!(matches!(bad.validate(), Err(CleanupError::Config { field: "ease_secs", .. })));
        let bad = CleanupConfig { long_stance_secs: -1.0, ..CleanupConfig::default() };
        let error = bad.validate();
        assert!(matches!(error, Err(CleanupError::Config { field: "long_stance_secs", .. })));
        assert_eq!(CleanupConfig::default().long_stance_frames(1.0 / 30.0), 120);
        let off = CleanupConfig { long_stance_secs: 0.0, ..CleanupConfig::default() };
        assert_eq!(off.long_stance_frames(1.0 / 30.0), 0);
        let parsed: CleanupConfig =
            serde_json::from_str(r#"{"translation": "in_place", "pin_feet": false}"#).unwrap();
        assert_eq!(parsed.translation, TranslationMode::InPlace);
        assert!(!parsed.pin_feet && parsed.keep_above_floor);
        assert!(serde_json::from_str::<CleanupConfig>(r#"{"ease": 3}"#).is_err());
    }
}
