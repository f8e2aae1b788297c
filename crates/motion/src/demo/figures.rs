//! The demo routine: which figures play when, and each figure's body offsets, turn and foot
//! steps as functions of time. Common moves repeat with small seeded variation; unique figures
//! play once and return exactly to the neutral stance at both ends.

use std::f64::consts::{PI, TAU};

use glam::{DQuat, DVec3};

use super::Figure;
use super::curves::{Key, SplitMix64, hermite, window, window_ramp};
use super::feet::{FootPlan, HeelRaise, Swing};
use super::rig::{Arm, Body, HOME};

/// The routine, in beats: figure and length. 76 beats (38 s at 120 bpm).
pub(super) const ROUTINE: [(Figure, f64); 12] = [
    (Figure::Sway, 4.0),
    (Figure::StepTouch, 8.0),
    (Figure::ArmWave, 6.0),
    (Figure::Spin, 8.0),
    (Figure::StepTouch, 8.0),
    (Figure::Sway, 4.0),
    (Figure::Jump, 6.0),
    (Figure::ArmWave, 6.0),
    (Figure::StepTouch, 8.0),
    (Figure::Kneel, 8.0),
    (Figure::Sway, 4.0),
    (Figure::ArmWave, 6.0),
];

/// Gravity for the jump, cm/s^2.
const GRAVITY: f64 = 981.0;
/// Take-off speed of the jump, cm/s (an 18 cm rise, 0.39 s in the air).
const TAKEOFF_SPEED: f64 = 190.0;

/// One figure placed in time, with its variation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Placed {
    /// Which figure.
    pub(super) figure: Figure,
    /// Start time, s.
    pub(super) start: f64,
    /// Duration, s.
    pub(super) duration: f64,
    /// Seconds per beat.
    beat: f64,
    /// Amplitude scale, 1 +- variation.
    amp: f64,
    /// Tempo scale of the upper-body oscillation, 1 +- variation / 2.
    rate: f64,
    /// Phase offset of the upper-body oscillation, radians.
    phase: f64,
}

/// Places the routine at `beat` seconds per beat; `variation` is the relative size of the
/// per-repetition changes drawn from `seed`.
pub(super) fn place(beat: f64, variation: f64, seed: u64) -> Vec<Placed> {
    let mut rng = SplitMix64::new(seed);
    let mut start = 0.0;
    ROUTINE
        .iter()
        .map(|&(figure, beats)| {
            let placed = Placed {
                figure,
                start,
                duration: beats * beat,
                beat,
                amp: 1.0 + variation * rng.symmetric(),
                rate: 1.0 + 0.5 * variation * rng.symmetric(),
                phase: 0.25 * PI * variation * rng.symmetric(),
            };
            start += placed.duration;
            placed
        })
        .collect()
}

impl Placed {
    /// Beats since the figure's start at absolute time `t` (s); may be outside the figure.
    fn beats(&self, t: f64) -> f64 {
        (t - self.start) / self.beat
    }

    /// The figure's body offset at absolute time `t`.
    pub(super) fn body(&self, t: f64) -> Body {
        let u = self.beats(t);
        match self.figure {
            Figure::StepTouch => self.step_touch_body(u),
            Figure::Sway => self.sway_body(u),
            Figure::ArmWave => self.arm_wave_body(u),
            Figure::Spin => spin_body(u),
            Figure::Jump => self.jump_body(u),
            Figure::Kneel => kneel_body(u),
        }
    }

    /// The heading this figure adds at absolute time `t`, radians: a full turn for the spin,
    /// zero for the others.
    pub(super) fn heading(&self, t: f64) -> f64 {
        match self.figure {
            Figure::Spin => TAU * spin_turn(self.beats(t)),
            _ => 0.0,
        }
    }

    /// Oscillation angle `pi * u` at this repetition's rate and phase (one side-to-side cycle
    /// every two beats).
    fn swing(&self, u: f64) -> f64 {
        PI * u * self.rate + self.phase
    }

    fn step_touch_body(&self, u: f64) -> Body {
        let a = self.amp;
        let side = (1.0 - (0.5 * PI * u).cos()) * 0.5; // 0 at home, 1 over to the right
        let bob = -2.5 * a * (1.0 + (TAU * u).cos()) * 0.5;
        let lean = (0.5 * PI * u).sin();
        let bent = window(u, -0.4, 1.0, 7.0, 8.4);
        let arm = |s: f64| Arm {
            raise: 0.1 * a,
            forward: bent * (0.3 + 0.3 * a * s * self.swing(u).sin()),
            elbow: 1.3 * a * bent,
            ..Arm::default()
        };
        Body {
            root: DVec3::new(-24.0 * a * side, bob, 0.0),
            hips: DVec3::new(0.0, 0.08 * a * self.swing(u).sin(), -0.04 * a * lean),
            spine: DVec3::new(0.05, -0.1 * a * self.swing(u).sin(), 0.07 * a * lean),
            head: DVec3::new(0.08 * a * (TAU * u).sin(), 0.0, -0.04 * a * lean),
            arms: [arm(1.0), arm(-1.0)],
        }
    }

    fn sway_body(&self, u: f64) -> Body {
        let a = self.amp;
        let s = self.swing(u).sin();
        let bob = -2.0 * a * (1.0 - (TAU * u).cos()) * 0.5;
        let arm = |side: f64| Arm {
            raise: 0.25 * a + 0.25 * a * side * s,
            forward: 0.1,
            elbow: 0.3 * a,
            wrist: 0.2 * a * s * side,
            ..Arm::default()
        };
        Body {
            root: DVec3::new(7.0 * a * s, bob, 0.0),
            hips: DVec3::new(0.0, 0.0, -0.06 * a * s),
            spine: DVec3::new(0.0, 0.0, 0.1 * a * s),
            head: DVec3::new(0.0, 0.0, -0.06 * a * s),
            arms: [arm(1.0), arm(-1.0)],
        }
    }

    /// Arms out to the sides with a wave travelling from the left hand to the right hand.
    fn arm_wave_body(&self, u: f64) -> Body {
        let a = self.amp;
        let s = self.swing(u).sin();
        // Phase along the arms: left wrist, elbow, shoulder, then right shoulder, elbow, wrist.
        // The wave starts once the arms are up and stops before they come down.
        let ripple = window(u, 0.6, 1.8, 3.6, 4.8);
        let wave = |k: f64| ripple * (self.swing(u) - 0.7 * k).sin();
        let up = window(u, -0.4, 1.4, 4.0, 5.8);
        let bob = -2.5 * a * (1.0 - (TAU * u).cos()) * 0.5;
        let arm = |wrist: f64, elbow: f64, shoulder: f64| Arm {
            shrug: 0.06 * a * wave(shoulder),
            raise: 1.3 * up + 0.25 * a * wave(shoulder),
            twist: 1.3 * up,
            elbow: 0.1 * up + 0.3 * a * wave(elbow),
            wrist: 0.4 * a * wave(wrist),
            ..Arm::default()
        };
        Body {
            root: DVec3::new(3.0 * a * s, bob, 0.0),
            hips: DVec3::new(0.0, 0.0, 0.03 * a * s),
            spine: DVec3::new(0.0, 0.0, -0.08 * a * wave(2.5)),
            head: DVec3::new(-0.05 * up, 0.0, 0.05 * a * wave(2.5)),
            arms: [arm(0.0, 1.0, 2.0), arm(5.0, 4.0, 3.0)],
        }
    }

    fn jump_body(&self, u: f64) -> Body {
        let t = u * self.beat;
        let (takeoff, landing) = self.jump_times();
        let flight = landing - takeoff;
        let height = if (takeoff..=landing).contains(&t) {
            let tau = t - takeoff;
            -2.0 + TAKEOFF_SPEED * tau - 0.5 * GRAVITY * tau * tau
        } else {
            let b = self.beat;
            let keys = [
                Key { time: 0.4 * b, value: 0.0, slope: 0.0 },
                Key { time: 1.6 * b, value: -18.0, slope: 0.0 },
                Key { time: takeoff, value: -2.0, slope: TAKEOFF_SPEED },
                Key { time: landing, value: -2.0, slope: -TAKEOFF_SPEED },
                Key { time: landing + 0.2, value: -15.0, slope: 0.0 },
                Key { time: 5.4 * b, value: 0.0, slope: 0.0 },
            ];
            hermite(&keys, t)
        };
        let crouch = window(u, 0.4, 1.5, 1.6, 2.1);
        let land_bend = window(t, landing - 0.05, landing + 0.2, landing + 0.3, 5.2 * self.beat);
        let reach =
            window(t, 1.2 * self.beat, takeoff + 0.5 * flight, landing + 0.1, 5.2 * self.beat);
        let arm = Arm {
            raise: 1.7 * reach + 0.1 * crouch,
            forward: -0.6 * crouch + 0.6 * reach + 0.4 * land_bend,
            elbow: 0.4 * crouch + 0.3 * land_bend,
            ..Arm::default()
        };
        Body {
            root: DVec3::new(0.0, height, -4.0 * crouch - 3.0 * land_bend),
            hips: DVec3::new(0.35 * crouch + 0.25 * land_bend, 0.0, 0.0),
            spine: DVec3::new(0.1 * crouch - 0.15 * reach, 0.0, 0.0),
            head: DVec3::new(-0.25 * crouch - 0.2 * reach, 0.0, 0.0),
            ..Body::default()
        }
        .with_arms(arm)
    }

    /// Take-off and landing times of the jump, s since its start.
    fn jump_times(&self) -> (f64, f64) {
        let takeoff = 2.0 * self.beat;
        (takeoff, takeoff + 2.0 * TAKEOFF_SPEED / GRAVITY)
    }

    /// Appends this figure's steps to the two foot plans (left, right).
    pub(super) fn plan_feet(&self, feet: &mut [FootPlan; 2]) {
        let at = |u: f64| self.start + u * self.beat;
        // Every figure starts and ends in the home stance; after the spin the feet's headings
        // are a full turn (2 pi), which later steps keep so the feet do not turn back.
        let yaw = feet[0].last().1;
        match self.figure {
            Figure::Sway | Figure::ArmWave => {}
            Figure::StepTouch => {
                let width = 28.0 * self.amp;
                let step = Swing::Arc { height: 8.0 };
                let touch = Swing::Arc { height: 5.0 };
                let beats = (self.duration / self.beat).round() as usize;
                for cycle in (0..beats / 4).map(|c| 4.0 * c as f64) {
                    let right_out = HOME[1] - DVec3::X * width;
                    let left_touch = right_out + DVec3::X * 18.0;
                    feet[1].step(at(cycle + 0.1), at(cycle + 0.9), right_out, yaw, step);
                    feet[0].step(at(cycle + 1.1), at(cycle + 1.8), left_touch, yaw, touch);
                    feet[0].step(at(cycle + 2.1), at(cycle + 2.9), HOME[0], yaw, step);
                    feet[1].step(at(cycle + 3.1), at(cycle + 3.8), HOME[1], yaw, touch);
                }
            }
            Figure::Spin => plan_spin_feet(feet, at),
            Figure::Jump => {
                let (takeoff, landing) = self.jump_times();
                let flight =
                    Swing::Ballistic { speed: TAKEOFF_SPEED, gravity: GRAVITY, tuck: 10.0 };
                for (foot, home) in feet.iter_mut().zip(HOME) {
                    foot.step(self.start + takeoff, self.start + landing, home, yaw, flight);
                }
            }
            Figure::Kneel => {
                let step = Swing::Arc { height: 7.0 };
                let front = HOME[0] + DVec3::Z * 22.0;
                let back = HOME[1] - DVec3::Z * 48.0;
                feet[0].step(at(0.5), at(1.4), front, yaw, step);
                feet[1].step(at(1.5), at(2.6), back, yaw, step);
                let times = [at(2.7), at(3.4), at(4.2), at(4.9)];
                feet[1].raise_heel(HeelRaise { angle: 0.9, times });
                feet[1].step(at(5.0), at(6.0), HOME[1], yaw, step);
                feet[0].step(at(6.2), at(7.0), HOME[0], yaw, step);
            }
        }
    }
}

/// Share of the spin's full turn done `u` beats into it: a steady turn from beat 1.6 to 6.4
/// with smooth starts and stops.
fn spin_turn(u: f64) -> f64 {
    window_ramp(u, 0.8, 1.6, 6.4, 7.2)
}

fn spin_body(u: f64) -> Body {
    let tuck = window(u, 0.4, 1.8, 6.0, 7.5);
    let arm = Arm {
        raise: 0.45 * tuck,
        forward: 1.1 * tuck,
        twist: -0.3 * tuck,
        elbow: 1.6 * tuck,
        ..Arm::default()
    };
    Body {
        root: DVec3::new(0.0, -4.0 * window(u, 0.4, 1.2, 6.6, 7.6), 0.0),
        spine: DVec3::new(-0.08 * tuck, 0.0, 0.0),
        head: DVec3::new(-0.12 * tuck, 0.0, 0.0),
        ..Body::default()
    }
    .with_arms(arm)
}

/// Pivot steps of the spin: the feet alternate every half beat, each landing at its home
/// position turned to the heading it will stand under, until both have turned a full circle.
fn plan_spin_feet(feet: &mut [FootPlan; 2], at: impl Fn(f64) -> f64) {
    let step = Swing::Arc { height: 6.0 };
    let mut done = [false; 2];
    let mut lift = 0.75;
    let mut foot = 0;
    while !(done[0] && done[1]) {
        let land = lift + 0.45;
        // Stand under the heading at the middle of this foot's next stance.
        let yaw = TAU * spin_turn(land + 0.3);
        let yaw = if yaw > TAU - 1e-9 { TAU } else { yaw };
        if !done[foot] {
            let ankle = DQuat::from_rotation_y(yaw) * HOME[foot];
            feet[foot].step(at(lift), at(land), ankle, yaw, step);
            done[foot] = yaw == TAU;
        }
        lift += 0.5;
        foot = 1 - foot;
    }
}

fn kneel_body(u: f64) -> Body {
    let settle = window(u, 0.4, 1.3, 6.6, 7.5);
    let down = window(u, 2.0, 3.4, 4.4, 6.0);
    let present = window(u, 2.2, 3.4, 4.4, 5.6);
    let bow = window(u, 3.0, 3.6, 4.2, 4.8);
    let arm = Arm {
        raise: 1.25 * present,
        forward: 0.45 * present,
        elbow: 0.15 * present,
        wrist: -0.3 * present,
        ..Arm::default()
    };
    Body {
        root: DVec3::new(0.0, -6.0 * settle - 31.0 * down, 3.0 * settle - 13.0 * down),
        hips: DVec3::new(0.1 * down, 0.0, 0.0),
        spine: DVec3::new(0.05 * down, 0.0, 0.0),
        head: DVec3::new(0.45 * bow, 0.0, 0.0),
        ..Body::default()
    }
    .with_arms(arm)
}
