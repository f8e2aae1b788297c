//! Foot plans of the demo: where each foot is planted (a fixed world position, exactly still)
//! and how it swings between plants (smooth arcs, or a ballistic flight for the jump).

use glam::{DQuat, DVec3};

use super::curves::{smootherstep, window};
use super::rig::TOE_OFFSET;

/// How a foot travels from one plant to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Swing {
    /// Smooth arc: horizontal smootherstep, height `height * sin^2(pi s)` cm; zero velocity at
    /// lift-off and touch-down.
    Arc {
        /// Peak lift, cm.
        height: f64,
    },
    /// Flight: leaves and lands with vertical speed `speed` (cm/s) under `gravity` (cm/s^2),
    /// with the feet tucked up by a further `tuck * sin^2(pi s)` cm.
    Ballistic {
        /// Take-off speed, cm/s.
        speed: f64,
        /// Downward acceleration, cm/s^2.
        gravity: f64,
        /// Extra tuck at the apex, cm.
        tuck: f64,
    },
}

/// A heel raise while planted: the foot pitches about its Toe joint (which stays still) by
/// `angle` radians, following `window(t, a, b, c, d)` in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct HeelRaise {
    pub(super) angle: f64,
    pub(super) times: [f64; 4],
}

/// One planted interval of a foot.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Plant {
    /// Planted from this time (s)...
    start: f64,
    /// ...until this one (s); infinite for the last plant.
    end: f64,
    /// Ankle (Foot joint) position with the foot flat, world cm.
    ankle: DVec3,
    /// Heading of the foot, radians about +Y (unwrapped: a full turn ends at 2 pi).
    yaw: f64,
    /// How the foot arrived here.
    swing_in: Swing,
    /// Optional heel raise during this plant.
    heel: Option<HeelRaise>,
}

/// The state of one foot at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FootState {
    /// Ankle position, world cm.
    pub(super) ankle: DVec3,
    /// World rotation of the Foot joint.
    pub(super) rotation: DQuat,
    /// Heading, radians about +Y.
    pub(super) yaw: f64,
    /// Heel-raise pitch, radians (the Toe joint counter-rotates to stay flat).
    pub(super) heel: f64,
    /// Whether the foot is planted.
    pub(super) contact: bool,
}

/// The plan of one foot over the whole routine: plants in time order, swings between them.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct FootPlan {
    plants: Vec<Plant>,
}

impl FootPlan {
    /// A foot planted at `ankle` with heading `yaw` from time 0 on.
    pub(super) fn new(ankle: DVec3, yaw: f64) -> FootPlan {
        let plant = Plant {
            start: f64::NEG_INFINITY,
            end: f64::INFINITY,
            ankle,
            yaw,
            swing_in: Swing::Arc { height: 0.0 },
            heel: None,
        };
        FootPlan { plants: vec![plant] }
    }

    /// Where the foot is planted now (after the last step), and its heading.
    pub(super) fn last(&self) -> (DVec3, f64) {
        let plant = self.plants[self.plants.len() - 1];
        (plant.ankle, plant.yaw)
    }

    /// Lifts the foot at `lift` (s) and plants it at `land` (s) at `ankle` with heading `yaw`.
    /// Steps must come in time order.
    pub(super) fn step(&mut self, lift: f64, land: f64, ankle: DVec3, yaw: f64, swing: Swing) {
        let index = self.plants.len() - 1;
        debug_assert!(lift > self.plants[index].start && land > lift);
        self.plants[index].end = lift;
        self.plants.push(Plant {
            start: land,
            end: f64::INFINITY,
            ankle,
            yaw,
            swing_in: swing,
            heel: None,
        });
    }

    /// Adds a heel raise to the current (last) plant.
    pub(super) fn raise_heel(&mut self, heel: HeelRaise) {
        let index = self.plants.len() - 1;
        self.plants[index].heel = Some(heel);
    }

    /// The foot at time `t` (s).
    pub(super) fn sample(&self, t: f64) -> FootState {
        // The last plant that starts at or before t (the first one starts at -inf).
        let index = self.plants.partition_point(|plant| plant.start <= t).max(1) - 1;
        let plant = self.plants[index];
        if t <= plant.end {
            let heel = plant.heel.map_or(0.0, |h| {
                let [a, b, c, d] = h.times;
                h.angle * window(t, a, b, c, d)
            });
            let turn = DQuat::from_rotation_y(plant.yaw);
            let rotation = turn * DQuat::from_rotation_x(heel);
            let toe = plant.ankle + turn * TOE_OFFSET;
            return FootState {
                ankle: toe - rotation * TOE_OFFSET,
                rotation,
                yaw: plant.yaw,
                heel,
                contact: true,
            };
        }
        let next = self.plants[index + 1];
        let duration = next.start - plant.end;
        let s = (t - plant.end) / duration;
        let blend = smootherstep(s);
        let mut ankle = plant.ankle.lerp(next.ankle, blend);
        let bump = (std::f64::consts::PI * s).sin().powi(2);
        ankle.y += match next.swing_in {
            Swing::Arc { height } => height * bump,
            Swing::Ballistic { speed, gravity, tuck } => {
                let tau = t - plant.end;
                speed * tau - 0.5 * gravity * tau * tau + tuck * bump
            }
        };
        let yaw = plant.yaw + (next.yaw - plant.yaw) * blend;
        FootState { ankle, rotation: DQuat::from_rotation_y(yaw), yaw, heel: 0.0, contact: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plants_hold_still_and_swings_arc() {
        let home = DVec3::new(9.0, 8.0, 0.0);
        let mut plan = FootPlan::new(home, 0.0);
        let away = DVec3::new(-20.0, 8.0, 0.0);
        plan.step(1.0, 1.5, away, 0.0, Swing::Arc { height: 6.0 });
        assert_eq!(plan.sample(0.0).ankle, home);
        assert_eq!(plan.sample(1.0).ankle, home);
        assert!(!plan.sample(1.25).contact);
        assert!((plan.sample(1.25).ankle.y - 14.0).abs() < 1e-12);
        assert_eq!(plan.sample(1.5).ankle, away);
        assert_eq!(plan.sample(9.0).ankle, away);
        assert_eq!(plan.last(), (away, 0.0));
    }

    #[test]
    fn heel_raise_pivots_about_the_toe() {
        let mut plan = FootPlan::new(DVec3::new(0.0, 8.0, 0.0), 0.3);
        plan.raise_heel(HeelRaise { angle: 0.8, times: [0.0, 1.0, 2.0, 3.0] });
        let flat = plan.sample(-1.0);
        let raised = plan.sample(1.5);
        let toe = |f: FootState| f.ankle + f.rotation * TOE_OFFSET;
        assert!((toe(flat) - toe(raised)).length() < 1e-12);
        assert!(raised.ankle.y > flat.ankle.y + 5.0);
    }
}
