//! Foot contact labels: a foot joint touches when it is near its floor level and moves slowly
//! over the floor, both relative to body size, with hysteresis and a minimum run length.
//!
//! GenMM (Li et al., SIGGRAPH 2023) and GANimator (Li et al., SIGGRAPH 2022) label contacts with a
//! velocity threshold of about 0.018 per frame at 30 fps on a skeleton about 1 tall, i.e. 0.54
//! body heights per second. That is too lax for slow dance steps: *measured here* on the demo
//! motion against its ground-truth contacts (2,280 foot-frames, 431 of them in the air), 0.54
//! labels 391 airborne foot-frames as planted, and pinning those freezes real foot motion. The
//! default is 0.2 body heights per second (about 34 cm/s for a 1.7 m body): 164 false contacts,
//! none missed; 0.1 misses 12. Speeds are converted with the clip's real frame rate, and a height
//! test is added.

use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use crate::body::BodyFrame;
use crate::error::FeatureError;
use crate::feet::FootJoints;
use crate::fk::{WorldPositions, quantile};

/// Thresholds of the contact labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactConfig {
    /// Largest height above the joint's own floor level (its `floor_quantile` height over the
    /// clip), in body heights.
    pub height_threshold: f64,
    /// Largest horizontal speed, in body heights per second.
    pub speed_threshold: f64,
    /// A contact, once made, holds until the height or speed exceeds the thresholds times this
    /// factor (at least 1).
    pub hysteresis: f64,
    /// Contact and non-contact runs shorter than this (seconds) are merged into their
    /// neighbours.
    pub min_run_secs: f64,
    /// Quantile (0..1) of a joint's heights taken as its floor level.
    pub floor_quantile: f64,
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig {
            height_threshold: 0.05,
            speed_threshold: 0.2,
            hysteresis: 1.5,
            min_run_secs: 0.06,
            floor_quantile: 0.05,
        }
    }
}

impl ContactConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), FeatureError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(FeatureError::Config {
                    field,
                    reason: format!("must be positive, got {value}"),
                })
            }
        };
        positive("contacts.height_threshold", self.height_threshold)?;
        positive("contacts.speed_threshold", self.speed_threshold)?;
        if !(self.hysteresis.is_finite() && self.hysteresis >= 1.0) {
            return Err(FeatureError::Config {
                field: "contacts.hysteresis",
                reason: format!("must be at least 1, got {}", self.hysteresis),
            });
        }
        if !(self.min_run_secs.is_finite() && self.min_run_secs >= 0.0) {
            return Err(FeatureError::Config {
                field: "contacts.min_run_secs",
                reason: format!("must be non-negative, got {}", self.min_run_secs),
            });
        }
        if !(0.0..=1.0).contains(&self.floor_quantile) {
            return Err(FeatureError::Config {
                field: "contacts.floor_quantile",
                reason: format!("must lie in [0, 1], got {}", self.floor_quantile),
            });
        }
        Ok(())
    }
}

/// Contact labels; (num_frames, num_feet) row-major, feet in [`FootJoints`] order.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Contacts {
    num_frames: usize,
    num_feet: usize,
    labels: Vec<bool>,
}

impl Contacts {
    /// Labels from a (num_frames, num_feet) row-major array; `None` if the length is wrong.
    pub fn from_labels(num_frames: usize, num_feet: usize, labels: Vec<bool>) -> Option<Contacts> {
        (labels.len() == num_frames * num_feet).then_some(Contacts { num_frames, num_feet, labels })
    }

    /// No frames for `num_feet` feet.
    pub fn empty(num_feet: usize) -> Contacts {
        Contacts { num_frames: 0, num_feet, labels: Vec::new() }
    }

    /// Labels the contacts of `feet` in `motion` (runs forward kinematics).
    pub fn compute(
        motion: &Motion,
        body: &BodyFrame,
        feet: &FootJoints,
        config: &ContactConfig,
    ) -> Result<Contacts, FeatureError> {
        config.validate()?;
        let world = WorldPositions::compute(motion);
        Ok(label(&world, body, feet, config, motion.frame_time_secs()))
    }

    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Number of foot joints.
    pub fn num_feet(&self) -> usize {
        self.num_feet
    }

    /// Whether foot `foot` touches at `frame`.
    pub fn get(&self, frame: usize, foot: usize) -> bool {
        self.labels[frame * self.num_feet + foot]
    }

    /// The labels of one frame; (num_feet,).
    pub fn frame(&self, frame: usize) -> &[bool] {
        &self.labels[frame * self.num_feet..(frame + 1) * self.num_feet]
    }

    /// All labels, (num_frames, num_feet) row-major.
    pub fn labels(&self) -> &[bool] {
        &self.labels
    }
}

/// Labels every foot joint at every frame.
pub(crate) fn label(
    world: &WorldPositions,
    body: &BodyFrame,
    feet: &FootJoints,
    config: &ContactConfig,
    frame_time_secs: f64,
) -> Contacts {
    let num_frames = world.num_frames;
    let num_feet = feet.joints.len();
    let mut labels = vec![false; num_frames * num_feet];
    let height_limit = config.height_threshold * body.body_height;
    // Body heights per second -> file units per frame.
    let step_limit = config.speed_threshold * body.body_height * frame_time_secs;
    let min_run = (config.min_run_secs / frame_time_secs).round().max(1.0) as usize;
    let mut heights = vec![0.0; num_frames];
    let mut sorted = Vec::with_capacity(num_frames);
    let mut run = vec![false; num_frames];
    for (foot_index, foot) in feet.joints.iter().enumerate() {
        for (frame, height) in heights.iter_mut().enumerate() {
            *height = body.height(world.at(frame, foot.joint));
        }
        sorted.clear();
        sorted.extend(heights.iter().copied().filter(|h| h.is_finite()));
        let floor = quantile(&mut sorted, config.floor_quantile).unwrap_or(0.0);
        let mut touching = false;
        for (frame, on) in run.iter_mut().enumerate() {
            // Horizontal displacement per frame, central difference (one-sided at the ends).
            let before = frame.saturating_sub(1);
            let after = (frame + 1).min(num_frames - 1);
            let span = (after - before).max(1) as f64;
            let a = body.plane(world.at(before, foot.joint));
            let b = body.plane(world.at(after, foot.joint));
            let step = (b[0] - a[0]).hypot(b[1] - a[1]) / span;
            let scale = if touching { config.hysteresis } else { 1.0 };
            touching = heights[frame] - floor < height_limit * scale && step < step_limit * scale;
            *on = touching;
        }
        clean_runs(&mut run, min_run);
        for (frame, &on) in run.iter().enumerate() {
            labels[frame * num_feet + foot_index] = on;
        }
    }
    Contacts { num_frames, num_feet, labels }
}

/// Fills non-contact gaps shorter than `min_run` between contacts, then drops contact runs
/// shorter than `min_run`.
fn clean_runs(labels: &mut [bool], min_run: usize) {
    for value in [false, true] {
        let mut start = 0;
        while start < labels.len() {
            let end =
                (start..labels.len()).find(|&i| labels[i] != labels[start]).unwrap_or(labels.len());
            let interior = start > 0 && end < labels.len();
            let drop = labels[start] == value && end - start < min_run && (value || interior);
            if drop {
                labels[start..end].fill(!value);
            }
            start = end;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clean_runs_fills_gaps_then_drops_blips() {
        let parse = |s: &str| s.chars().map(|c| c == '1').collect::<Vec<_>>();
        let mut labels = parse("0011101111000100000");
        clean_runs(&mut labels, 2);
        assert_eq!(labels, parse("0011111111000000000"));
        // A gap at the start or end is not filled.
        let mut labels = parse("0111100");
        clean_runs(&mut labels, 3);
        assert_eq!(labels, parse("0111100"));
    }

    #[test]
    fn default_config_is_valid_and_bad_values_are_named() {
        assert!(ContactConfig::default().validate().is_ok());
        let bad = ContactConfig { hysteresis: 0.5, ..ContactConfig::default() };
        assert!(matches!(
            bad.validate(),
            Err(FeatureError::Config { field: "contacts.hysteresis", .. })
        ));
    }
}
