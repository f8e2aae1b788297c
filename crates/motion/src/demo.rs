//! The procedural demo motion, mosum's embedded default and ground truth for tests: a 21-joint
//! humanoid dancing a 38 s routine of repeating common moves and three unique figures, with
//! labelled segments and per-frame foot contacts.
//!
//! How it is made: every figure is a function of time giving an additive offset of the upper body
//! and root from a neutral stance, plus foot steps in world space. Neighbouring common moves are
//! cross-faded over 0.8 beats (0.4 s) with a smootherstep weight, so every channel is C1 across
//! boundaries; unique figures start and end exactly at the neutral stance. Planted feet stay exactly still;
//! the legs are solved with analytic two-bone IK ([`crate::ik`]) so the ankles reach the planned
//! positions. The routine keeps a fixed tempo; repetitions of a common move differ by a few
//! percent in amplitude, tempo and phase, drawn from the config's seed.

mod curves;
mod feet;
mod figures;
mod rig;
#[cfg(test)]
mod tests;

use std::sync::Arc;

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::ik::{EndOrientation, TwoBoneChain, apply_two_bone_ik};
use crate::motion::Motion;
use feet::FootPlan;
use figures::{Placed, place};
use rig::{Body, HOME, joints, pose_upper_body};

/// Cross-fade between neighbouring common moves, beats (0.4 s at 120 bpm).
const BLEND_BEATS: f64 = 0.8;

/// Settings of the demo motion; the CLI and viewer build the same struct.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoConfig {
    /// Seed of the per-repetition variation; the same config always gives the same motion.
    pub seed: u64,
    /// Frames per second of the output (10..=240).
    pub fps: f64,
    /// Tempo of the routine in beats per minute (100..=150). The routine is 76 beats long:
    /// 38 s at the default 120 bpm.
    pub tempo_bpm: f64,
    /// Relative size of the differences between repetitions of a common move (0..=0.1): amplitude
    /// varies by up to this share, oscillation tempo by half of it.
    pub variation: f64,
}

impl Default for DemoConfig {
    fn default() -> DemoConfig {
        DemoConfig { seed: 0x6D6F_7375_6D00, fps: 30.0, tempo_bpm: 120.0, variation: 0.04 }
    }
}

/// Why a [`DemoConfig`] is invalid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DemoConfigError {
    /// A setting is NaN or outside its range.
    #[error("{name} must be in {min}..={max}, got {value}")]
    OutOfRange {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
}

/// (name, min, max) of the ranged settings.
const RANGES: [(&str, f64, f64); 3] =
    [("fps", 10.0, 240.0), ("tempo_bpm", 100.0, 150.0), ("variation", 0.0, 0.1)];

impl DemoConfig {
    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), DemoConfigError> {
        for ((name, min, max), value) in RANGES.into_iter().zip(self.values()) {
            if !(min..=max).contains(&value) {
                return Err(DemoConfigError::OutOfRange { name, value, min, max });
            }
        }
        Ok(())
    }

    fn values(&self) -> [f64; 3] {
        [self.fps, self.tempo_bpm, self.variation]
    }

    /// The config with every ranged setting clamped into its range (NaN becomes the default).
    fn clamped(&self) -> DemoConfig {
        let default = DemoConfig::default().values();
        let mut values = self.values();
        for (((_, min, max), value), fallback) in RANGES.into_iter().zip(&mut values).zip(default) {
            *value = if value.is_nan() { fallback } else { value.clamp(min, max) };
        }
        let [fps, tempo_bpm, variation] = values;
        DemoConfig { seed: self.seed, fps, tempo_bpm, variation }
    }
}

/// The figures the demo dances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Figure {
    /// Common: step to the right, touch, step back left, touch (4 beats a cycle).
    StepTouch,
    /// Common: hips sway side to side on planted feet, arms swinging.
    Sway,
    /// Common: both arms raised, waving side to side.
    ArmWave,
    /// Unique: a 360 degree turn on the spot in small pivot steps, arms tucked in.
    Spin,
    /// Unique: crouch, jump with both feet off the floor, land and recover.
    Jump,
    /// Unique: step into a kneel (back knee near the floor, heel raised), bow, rise.
    Kneel,
}

impl Figure {
    /// Whether the figure is unique (plays once) or common (repeats).
    pub fn kind(self) -> SegmentKind {
        match self {
            Figure::StepTouch | Figure::Sway | Figure::ArmWave => SegmentKind::Common,
            Figure::Spin | Figure::Jump | Figure::Kneel => SegmentKind::Unique,
        }
    }

    /// The figure's name as the labels spell it, e.g. `"step-touch"`.
    pub fn name(self) -> &'static str {
        match self {
            Figure::StepTouch => "step-touch",
            Figure::Sway => "sway",
            Figure::ArmWave => "arm-wave",
            Figure::Spin => "spin",
            Figure::Jump => "jump",
            Figure::Kneel => "kneel",
        }
    }
}

/// Whether a segment's content occurs once or repeats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    /// Occurs once in the routine.
    Unique,
    /// Repeats (three or more times).
    Common,
}

/// One labelled stretch of the demo.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segment {
    /// Unique name: the figure's name, numbered for common moves (`"sway-2"`).
    pub name: String,
    /// Unique or common.
    pub kind: SegmentKind,
    /// What is danced.
    pub figure: Figure,
    /// First frame.
    pub start_frame: usize,
    /// One past the last frame.
    pub end_frame: usize,
}

impl Segment {
    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.end_frame - self.start_frame
    }
}

/// Ground truth of the demo: segments covering every frame in order, and per-frame contacts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoLabels {
    /// Frames per second.
    pub fps: f64,
    /// Frames in the motion.
    pub num_frames: usize,
    /// Tempo, beats per minute.
    pub tempo_bpm: f64,
    /// Seed the variation came from.
    pub seed: u64,
    /// Segments, contiguous: the first starts at 0, each starts where the previous ends, the
    /// last ends at `num_frames`.
    pub segments: Vec<Segment>,
    /// Names of the foot joints the contacts refer to: `["LeftFoot", "RightFoot"]`.
    pub foot_joints: [String; 2],
    /// Per frame, whether the left and right foot are planted; shape (num_frames,). A planted
    /// foot's Toe joint is exactly still on the floor (2 cm up), and so is its Foot joint
    /// (8 cm up) unless the heel is raised (only in the kneel).
    pub contacts: Vec<[bool; 2]>,
}

impl DemoLabels {
    /// The segment containing `frame`, if it is in range.
    pub fn segment_at(&self, frame: usize) -> Option<&Segment> {
        self.segments.iter().find(|s| (s.start_frame..s.end_frame).contains(&frame))
    }
}

/// The demo motion and its labels.
#[derive(Clone, Debug, PartialEq)]
pub struct Demo {
    /// The motion: 21 joints, centimetres, Y up, facing +Z.
    pub motion: Motion,
    /// Its ground truth.
    pub labels: DemoLabels,
}

/// Generates the demo motion. The config should pass [`DemoConfig::validate`]; out-of-range
/// settings are clamped. Deterministic: the same config gives bit-identical output.
pub fn demo(config: &DemoConfig) -> Demo {
    let config = config.clamped();
    let beat = 60.0 / config.tempo_bpm;
    let placed = place(beat, config.variation, config.seed);
    let total = placed.iter().map(|p| p.duration).sum::<f64>();
    let num_frames = (total * config.fps).round() as usize;
    let time = |frame: usize| frame as f64 / config.fps;
    let last_time = time(num_frames.saturating_sub(1));

    let mut feet = [FootPlan::new(HOME[0], 0.0), FootPlan::new(HOME[1], 0.0)];
    for figure in &placed {
        figure.plan_feet(&mut feet);
    }

    let skeleton = Arc::new(rig::skeleton());
    let num_joints = skeleton.num_joints();
    let mut rotations = vec![DQuat::IDENTITY; num_frames * num_joints];
    let mut translations = Vec::with_capacity(num_frames);
    let mut states = Vec::with_capacity(num_frames);
    for frame in 0..num_frames {
        let t = time(frame);
        let (body, heading) = body_at(&placed, t, last_time, BLEND_BEATS * beat);
        let pose = &mut rotations[frame * num_joints..(frame + 1) * num_joints];
        translations.push(pose_upper_body(&body, heading, pose));
        let foot_states = [feet[0].sample(t), feet[1].sample(t)];
        for (side, state) in foot_states.iter().enumerate() {
            // The toe stays flat on the floor when the heel rises.
            pose[joints::LEG[side] + 3] = DQuat::from_rotation_x(-state.heel);
        }
        states.push((heading, foot_states));
    }
    let mut motion =
        match Motion::new(Arc::clone(&skeleton), 1.0 / config.fps, rotations, translations) {
            Ok(motion) => motion,
            Err(error) => unreachable!("the demo poses are finite and correctly shaped: {error}"),
        };
    let chains =
        joints::LEG.map(|first| match TwoBoneChain::new(&skeleton, first, first + 1, first + 2) {
            Ok(chain) => chain,
            Err(error) => unreachable!("the demo legs are chains: {error}"),
        });
    for (frame, (heading, foot_states)) in states.iter().enumerate() {
        for (chain, state) in chains.iter().zip(foot_states) {
            // Knees point forward, between where the hips and the foot face.
            let pole = DQuat::from_rotation_y(0.5 * (heading + state.yaw)) * DVec3::Z;
            let end = EndOrientation::World(state.rotation);
            apply_two_bone_ik(&mut motion, frame, chain, state.ankle, pole, end);
        }
    }
    // Rebuild to keep every joint's quaternions on one hemisphere after the IK.
    let motion = match Motion::new(
        skeleton,
        motion.frame_time_secs(),
        motion.rotations().to_vec(),
        motion.translations().to_vec(),
    ) {
        Ok(motion) => motion,
        Err(error) => unreachable!("IK keeps the demo finite: {error}"),
    };
    let labels = labels(
        &config,
        &placed,
        num_frames,
        states.iter().map(|(_, f)| [f[0].contact, f[1].contact]),
    );
    Demo { motion, labels }
}

/// The body (neutral plus every figure's weighted offset) and heading at time `t` (s).
fn body_at(placed: &[Placed], t: f64, last_time: f64, blend: f64) -> (Body, f64) {
    let mut body = Body::neutral();
    let mut heading = 0.0;
    for (index, figure) in placed.iter().enumerate() {
        heading += figure.heading(t);
        let end = figure.start + figure.duration;
        if t < figure.start - blend || t > end + blend {
            continue;
        }
        let weight = match figure.figure.kind() {
            // Unique figures are neutral near both ends, so they need no fade.
            SegmentKind::Unique => f64::from(u8::from((figure.start..end).contains(&t))),
            SegmentKind::Common => {
                let half = 0.5 * blend;
                let fade_in = if index == 0 {
                    curves::smootherstep(t / blend)
                } else {
                    curves::smootherstep((t - figure.start + half) / blend)
                };
                let fade_out = if index + 1 == placed.len() {
                    1.0 - curves::smootherstep((t - last_time + blend) / blend)
                } else {
                    1.0 - curves::smootherstep((t - end + half) / blend)
                };
                fade_in * fade_out
            }
        };
        if weight > 0.0 {
            body = body + figure.body(t) * weight;
        }
    }
    (body, heading)
}

fn labels(
    config: &DemoConfig,
    placed: &[Placed],
    num_frames: usize,
    contacts: impl Iterator<Item = [bool; 2]>,
) -> DemoLabels {
    let mut counts = std::collections::HashMap::new();
    let mut segments = Vec::with_capacity(placed.len());
    for (index, figure) in placed.iter().enumerate() {
        let start_frame = (figure.start * config.fps).round() as usize;
        let end_frame = if index + 1 == placed.len() {
            num_frames
        } else {
            ((figure.start + figure.duration) * config.fps).round() as usize
        };
        let kind = figure.figure.kind();
        let name = match kind {
            SegmentKind::Unique => figure.figure.name().to_string(),
            SegmentKind::Common => {
                let count = counts.entry(figure.figure).or_insert(0);
                *count += 1;
                format!("{}-{count}", figure.figure.name())
            }
        };
        segments.push(Segment { name, kind, figure: figure.figure, start_frame, end_frame });
    }
    DemoLabels {
        fps: config.fps,
        num_frames,
        tempo_bpm: config.tempo_bpm,
        seed: config.seed,
        segments,
        foot_joints: ["LeftFoot".into(), "RightFoot".into()],
        contacts: contacts.collect(),
    }
}
