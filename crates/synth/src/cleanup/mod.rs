//! The clean-up after synthesis, used by every method that synthesizes frames: translation
//! control of the root, foot contacts pinned with analytic two-bone IK, and the floor
//! (algorithms.md section 4).
//!
//! [`clean_up`] works on the decoded result with the contact labels carried through synthesis
//! (one row per result frame) and the [`SourceStats`] measured once on the source:
//! 0. **pops** (`even`): a frame step larger than the source's largest is spread over the
//!    frames around it by re-timing them along their own poses;
//! 1. **translation** ([`translation`]): in place, the root stays inside the source's range
//!    without a slow drift; for locomotion its travel per second matches the source's, and a
//!    result longer than its source turns round where it would leave the source's floor range
//!    (`turn`), so it stays on the source's floor at the source's pace;
//! 2. **feet** ([`feet`]): each contact run of each foot joint is pinned to its mean position
//!    (a long synthesized one to its moving mean),
//!    eased in and out, and solved with [`mosum_motion::apply_two_bone_ik`]; this also removes
//!    the sliding that step 1 introduced;
//! 3. **floor**: no foot joint ends below its lowest height in the source (the ankle is raised
//!    by IK, else the root by the smallest smooth lift);
//! 4. **guard** (`guard`): a pop that the pinning made is faded back out (after the pins'
//!    steps and turns were evened, `even`, where that was enough).
//!
//! Frames marked as kept ([`clean_up_keeping`]: exact copies of the source that a content plan
//! chose) are left alone by every step, but for a rigid move of the root.
//!
//! The [`CleanupReport`] says what each step changed, with the measures of [`measure`] before
//! and after. *Measured here* (release, 2 shared cores): a 2,192-frame, 43-joint dance takes
//! about 10 ms, of which the report's before and after measures (two forward-kinematics passes)
//! are about 4 ms (`cleanup_speed_on_a_long_clip` in `tests/cleanup_real_files.rs` prints it).

mod config;
mod even;
pub mod feet;
mod guard;
pub mod measure;
pub(crate) mod stats;
#[cfg(test)]
mod tests;
pub mod translation;
mod turn;

use mosum_features::{BodyFrame, Contacts, FootJoints};
use mosum_motion::Motion;
use serde::Serialize;

pub use config::{CleanupConfig, MAX_EASE_FRAMES, TranslationMode};
pub use measure::{JointPositions, Travel};
pub use stats::{
    LOCOMOTION_MIN_NET_BODY_HEIGHTS, LOCOMOTION_MIN_NET_SPEED, LOCOMOTION_MIN_STRAIGHTNESS,
    MotionKind, PlanarRange, SourceStats, TREND_SECS,
};

/// Why [`clean_up`] could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CleanupError {
    /// A setting is out of range.
    #[error("cleanup.{field}: {reason}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The inputs do not fit together (contacts, feet, source statistics and result).
    #[error("{what}: expected {expected}, found {found}")]
    Shape {
        /// Which input.
        what: &'static str,
        /// The size it should have.
        expected: usize,
        /// The size it has.
        found: usize,
    },
}

/// What [`clean_up`] did, with the measures before and after. Speeds are in body heights per
/// second, lengths in body heights; ratios are over the source's value and `None` when the
/// source's value is (nearly) zero or missing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CleanupReport {
    /// The translation control applied ([`TranslationMode::Auto`] resolved to `InPlace` or
    /// `Locomotion`).
    pub translation: TranslationMode,
    /// [`measure::foot_sliding`] before the clean-up (with the given contacts: those carried
    /// through synthesis, at the result's own frame rate; `mosum eval` detects contacts on
    /// each motion at about 30 fps instead, and `mosum fit --report` gives its figures too).
    pub foot_sliding_before: Option<f64>,
    /// [`measure::foot_sliding`] after.
    pub foot_sliding_after: Option<f64>,
    /// Foot sliding before, over the source's.
    pub foot_sliding_ratio_before: Option<f64>,
    /// Foot sliding after, over the source's.
    pub foot_sliding_ratio_after: Option<f64>,
    /// Root drift before: the root's furthest planar distance from the source's mean root
    /// position, over the source's furthest distance.
    pub root_drift_before: Option<f64>,
    /// Root drift after.
    pub root_drift_after: Option<f64>,
    /// The root's travel before.
    pub travel_before: Travel,
    /// The root's travel after.
    pub travel_after: Travel,
    /// Contact runs pinned (ankles and toes of the pinnable legs).
    pub contact_runs_pinned: usize,
    /// Foot joints that could not be pinned (no valid two-bone chain; see [`feet`]).
    pub feet_skipped: usize,
    /// (leg, frame) pairs whose foot missed its pin target by more than 1e-4 body heights: out
    /// of the leg's reach, or eased short of it near such frames (the soft reach that keeps a
    /// knee from snapping straight).
    pub unreached: usize,
    /// Frames whose root was moved by translation control.
    pub frames_translated: usize,
    /// Frames whose root path and heading a turn rotated (see `turn`; locomotion expansions,
    /// and in-place ones with [`CleanupConfig::turn_in_place`]).
    pub frames_turned: usize,
    /// Frames whose root was lifted to keep the feet above the floor.
    pub frames_lifted: usize,
    /// Frames re-timed to spread a step of the synthesized result larger than the source's
    /// largest (`CleanupConfig::even_pops`).
    pub frames_evened: usize,
    /// Frames where a pop left by pinning was faded back out (`CleanupConfig::guard_pops`).
    pub frames_unpopped: usize,
    /// [`measure::largest_jump`] before.
    pub largest_jump_before: f64,
    /// [`measure::largest_jump`] after.
    pub largest_jump_after: f64,
    /// [`measure::mean_joint_speed`] before, over the source's.
    pub mean_speed_ratio_before: Option<f64>,
    /// [`measure::mean_joint_speed`] after, over the source's.
    pub mean_speed_ratio_after: Option<f64>,
}

/// Measures of one state of the result.
struct Measures {
    sliding: Option<f64>,
    drift: Option<f64>,
    travel: Travel,
    jump: f64,
    speed: Option<f64>,
}

fn measures(
    motion: &Motion,
    contacts: &Contacts,
    body: &BodyFrame,
    feet: &FootJoints,
    source: &SourceStats,
) -> Measures {
    let positions = JointPositions::compute(motion);
    let frame_time = motion.frame_time_secs();
    let path = measure::root_path(motion, body);
    let range = source.root_range.max_distance;
    Measures {
        sliding: measure::foot_sliding(&positions, body, feet, contacts, frame_time),
        drift: (range > 1e-9 * body.body_height)
            .then(|| measure::max_distance(&path, source.root_range.mean) / range),
        travel: measure::travel(&path, frame_time, body.body_height),
        jump: measure::largest_jump(&positions, body),
        speed: measure::mean_joint_speed(&positions, body, frame_time),
    }
}

/// `value / reference` when both are there and the reference is above 1e-9.
fn ratio(value: Option<f64>, reference: Option<f64>) -> Option<f64> {
    match (value, reference) {
        (Some(v), Some(r)) if r > 1e-9 => Some(v / r),
        _ => None,
    }
}

/// Cleans up a synthesized `result` in place: translation control, then foot pinning, then the
/// floor (see the module docs).
///
/// `contacts`: (result frames, feet) in `feet` order, the labels carried through synthesis;
/// `body` and `feet`: the source's (the result has the source's skeleton); `source`: measured
/// on the source with the same `body` and `feet`. Errors when the shapes disagree or the config
/// is invalid; degenerate motions (no frames, one frame, no feet, zero-length bones) are cleaned
/// as far as they can be, never producing NaN.
pub fn clean_up(
    result: &mut Motion,
    contacts: &Contacts,
    body: &BodyFrame,
    feet: &FootJoints,
    source: &SourceStats,
    config: &CleanupConfig,
) -> Result<CleanupReport, CleanupError> {
    clean_up_keeping(result, contacts, body, feet, source, config, &[])
}

/// [`clean_up`], leaving alone the frames marked in `keep` (exact copies of the source, whose
/// feet do what the source's did): translation control moves each run of them rigidly, a
/// contact run wholly inside them is not pinned, and one that overlaps them is pinned where
/// the copied frames have the foot. `keep` has one entry per result frame, or is empty.
pub fn clean_up_keeping(
    result: &mut Motion,
    contacts: &Contacts,
    body: &BodyFrame,
    feet: &FootJoints,
    source: &SourceStats,
    config: &CleanupConfig,
    keep: &[bool],
) -> Result<CleanupReport, CleanupError> {
    config.validate()?;
    if !keep.is_empty() && keep.len() != result.num_frames() {
        return Err(CleanupError::Shape {
            what: "kept frames",
            expected: result.num_frames(),
            found: keep.len(),
        });
    }
    check_shapes(result, contacts, feet, source)?;
    let before = measures(result, contacts, body, feet, source);
    let site_limit = source.largest_point_jump.max(source.largest_jump);
    // At the coarse rate too, when the result has the source's frame time (see
    // `measure::COARSE_FPS`).
    let same_rate =
        (result.frame_time_secs() - source.frame_time_secs).abs() <= 1e-6 * source.frame_time_secs;
    let coarse = measure::coarse_frames(result.frame_time_secs())
        .filter(|_| same_rate && source.largest_coarse_jump > 0.0)
        .map(|frames| (frames, source.largest_coarse_jump));
    let frames_evened = if config.even_pops {
        let limits =
            even::Limits { joint: source.largest_jump, site: site_limit, turns: None, coarse };
        even::even_out_jumps(result, body, &limits, keep)
    } else {
        0
    };
    let translation = config.translation.resolved(source.kind);
    // Frames that a turn rotates progressively are no longer copies: their feet get pinned.
    let mut kept = keep.to_vec();
    let duration = result.num_frames() as f64 * result.frame_time_secs();
    let source_duration = source.num_frames as f64 * source.frame_time_secs;
    let mut frames_turned = 0;
    let frames_translated = match translation {
        TranslationMode::InPlace => {
            if config.turn_in_place && duration > source_duration {
                frames_turned = turn::turn_back(result, body, source, &mut kept);
            }
            frames_turned.max(translation::in_place(result, body, source, &kept))
        }
        TranslationMode::Locomotion => {
            let travelled = translation::locomotion(result, body, source, keep);
            if duration < source_duration {
                travelled.max(translation::clamp_to_range(result, body, source, keep))
            } else if config.turn_back {
                frames_turned = turn::turn_back(result, body, source, &mut kept);
                let held = if frames_turned > 0 {
                    translation::clamp_to_range(result, body, source, &kept)
                } else {
                    0
                };
                travelled.max(frames_turned).max(held)
            } else {
                travelled
            }
        }
        TranslationMode::Auto | TranslationMode::Off => 0,
    };
    let ease_frames = config.ease_frames(result.frame_time_secs());
    let translated = result.clone();
    let (legs, feet_skipped) = feet::legs(result.skeleton(), feet);
    let mut pinned = feet::PinOutcome::default();
    if config.pin_feet {
        pinned = feet::pin(
            result,
            &legs,
            feet,
            contacts,
            body,
            &source.foot_floors,
            ease_frames,
            &kept,
            source.foot_sliding.map(|s| s * body.body_height * result.frame_time_secs()),
            &feet::StepLimits {
                step: source.largest_jump * body.body_height,
                turns: &source.largest_turns,
                coarse_turns: measure::coarse_frames(result.frame_time_secs())
                    .map(|frames| (source.largest_coarse_turns.as_slice(), frames)),
                turn_floor: measure::turn_floor(result.frame_time_secs()),
            },
            config.long_stance_frames(result.frame_time_secs()),
        );
    }
    let frames_lifted = if config.keep_above_floor {
        feet::keep_above_floor(result, &legs, feet, body, &source.foot_floors, ease_frames)
    } else {
        0
    };
    // A pin can leave a step larger than the source's (a knee reaching for a far pin), or a
    // joint turning much faster than in the source: spread it along the pinned poses first,
    // and fade the pins back only where that is not enough.
    let frames_evened = frames_evened
        + if config.even_pops && config.pin_feet {
            let turns = Some((source.largest_turns.as_slice(), &translated));
            let limits =
                even::Limits { joint: source.largest_jump, site: site_limit, turns, coarse };
            even::even_out_jumps(result, body, &limits, &kept)
        } else {
            0
        };
    let frames_unpopped = if config.guard_pops {
        let tips = measure::foot_tips(result, feet);
        let radius = ease_frames.max(2);
        guard::guard_pops(
            result,
            &translated,
            body,
            source.largest_tip_jump.max(source.largest_jump),
            radius,
            &tips,
            &source.largest_turns,
        )
    } else {
        0
    };
    let after = measures(result, contacts, body, feet, source);
    Ok(CleanupReport {
        frames_evened,
        frames_unpopped,
        translation,
        foot_sliding_before: before.sliding,
        foot_sliding_after: after.sliding,
        foot_sliding_ratio_before: ratio(before.sliding, source.foot_sliding),
        foot_sliding_ratio_after: ratio(after.sliding, source.foot_sliding),
        root_drift_before: before.drift,
        root_drift_after: after.drift,
        travel_before: before.travel,
        travel_after: after.travel,
        contact_runs_pinned: pinned.runs,
        feet_skipped,
        unreached: pinned.unreached,
        frames_translated,
        frames_turned,
        frames_lifted,
        largest_jump_before: before.jump,
        largest_jump_after: after.jump,
        mean_speed_ratio_before: ratio(before.speed, source.mean_joint_speed),
        mean_speed_ratio_after: ratio(after.speed, source.mean_joint_speed),
    })
}

fn check_shapes(
    result: &Motion,
    contacts: &Contacts,
    feet: &FootJoints,
    source: &SourceStats,
) -> Result<(), CleanupError> {
    let shape = |what, expected, found| {
        if expected == found { Ok(()) } else { Err(CleanupError::Shape { what, expected, found }) }
    };
    shape("contact frames", result.num_frames(), contacts.num_frames())?;
    shape("contact feet", feet.joints.len(), contacts.num_feet())?;
    shape("source foot floors", feet.joints.len(), source.foot_floors.len())?;
    if let Some(foot) = feet.joints.iter().find(|foot| foot.joint >= result.num_joints()) {
        return Err(CleanupError::Shape {
            what: "foot joint index (joints in the result)",
            expected: result.num_joints(),
            found: foot.joint,
        });
    }
    Ok(())
}
