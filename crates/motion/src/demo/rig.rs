//! The demo character: a 21-joint, 172 cm humanoid (Y up, facing +Z, left is +X, centimetres)
//! and the pose parameters that drive its upper body and root.

use std::ops::{Add, Mul};

use glam::{DQuat, DVec3};

use crate::skeleton::{Joint, Skeleton};

/// Joint indices of the demo skeleton (see [`skeleton`]).
pub(super) mod joints {
    pub(crate) const HIPS: usize = 0;
    pub(crate) const SPINE: usize = 1;
    pub(crate) const CHEST: usize = 2;
    pub(crate) const NECK: usize = 3;
    pub(crate) const HEAD: usize = 4;
    /// First joint of each arm (Shoulder, UpperArm, ForeArm, Hand follow), left then right.
    pub(crate) const ARM: [usize; 2] = [5, 9];
    /// First joint of each leg (UpLeg, Leg, Foot, Toe follow), left then right.
    pub(crate) const LEG: [usize; 2] = [13, 17];
}

/// Height of the ankle (Foot joint) above the floor when the foot is flat, cm.
pub(super) const ANKLE_HEIGHT: f64 = 8.0;
/// Root height of the neutral stance (knees slightly bent; 96 cm with straight legs), cm.
pub(super) const NEUTRAL_HEIGHT: f64 = 93.0;
/// Offset of the Toe joint from the Foot joint, cm (the toe End Site lies on the floor).
pub(super) const TOE_OFFSET: DVec3 = DVec3::new(0.0, -6.0, 13.0);
/// Where each flat foot's ankle stands at home, relative to the root's floor point, cm.
pub(super) const HOME: [DVec3; 2] =
    [DVec3::new(9.0, ANKLE_HEIGHT, 0.0), DVec3::new(-9.0, ANKLE_HEIGHT, 0.0)];

/// The demo skeleton: Hips (root) - Spine - Chest - Neck - Head, Left/Right Shoulder - UpperArm -
/// ForeArm - Hand, Left/Right UpLeg - Leg - Foot - Toe; End Sites on the head, hands and toes.
/// Rest pose: T-pose, straight legs, root at 96 cm, head top at 172 cm.
pub(super) fn skeleton() -> Skeleton {
    let mut list = Vec::with_capacity(21);
    let mut push = |name: String, parent: Option<usize>, offset: DVec3, end: Option<DVec3>| {
        list.push(Joint { name, parent, offset, end_site: end, has_translation: parent.is_none() });
        list.len() - 1
    };
    let hips = push("Hips".into(), None, DVec3::ZERO, None);
    let spine = push("Spine".into(), Some(hips), DVec3::new(0.0, 10.0, 0.0), None);
    let chest = push("Chest".into(), Some(spine), DVec3::new(0.0, 15.0, 0.0), None);
    let neck = push("Neck".into(), Some(chest), DVec3::new(0.0, 24.0, 0.0), None);
    push("Head".into(), Some(neck), DVec3::new(0.0, 10.0, 0.0), Some(DVec3::new(0.0, 17.0, 0.0)));
    for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
        let shoulder =
            push(format!("{side}Shoulder"), Some(chest), DVec3::new(4.0 * x, 20.0, 0.0), None);
        let upper =
            push(format!("{side}UpperArm"), Some(shoulder), DVec3::new(15.0 * x, 0.0, 0.0), None);
        let fore =
            push(format!("{side}ForeArm"), Some(upper), DVec3::new(28.0 * x, 0.0, 0.0), None);
        push(
            format!("{side}Hand"),
            Some(fore),
            DVec3::new(26.0 * x, 0.0, 0.0),
            Some(DVec3::new(18.0 * x, 0.0, 0.0)),
        );
    }
    for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
        let up = push(format!("{side}UpLeg"), Some(hips), DVec3::new(9.0 * x, -6.0, 0.0), None);
        let leg = push(format!("{side}Leg"), Some(up), DVec3::new(0.0, -42.0, 0.0), None);
        let foot = push(format!("{side}Foot"), Some(leg), DVec3::new(0.0, -40.0, 0.0), None);
        push(format!("{side}Toe"), Some(foot), TOE_OFFSET, Some(DVec3::new(0.0, -2.0, 6.0)));
    }
    match Skeleton::new(list) {
        Ok(skeleton) => skeleton,
        Err(error) => unreachable!("the demo skeleton is valid: {error}"),
    }
}

/// Pose parameters of one arm, radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Arm {
    /// Shoulder (clavicle) shrug.
    pub(super) shrug: f64,
    /// Abduction from hanging down: 0 down, pi/2 horizontal, pi straight up.
    pub(super) raise: f64,
    /// Forward flexion, applied after the abduction.
    pub(super) forward: f64,
    /// Twist about the upper arm.
    pub(super) twist: f64,
    /// Elbow flexion (the forearm swings forwards when the arm hangs).
    pub(super) elbow: f64,
    /// Wrist flexion.
    pub(super) wrist: f64,
}

/// Everything that drives the body except the legs (which IK solves from the foot plans): an
/// additive offset from the neutral pose, so moves can be scaled and summed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Body {
    /// Root offset in the heading frame (x left, y up, z forward), cm.
    pub(super) root: DVec3,
    /// Hips yaw, pitch (forward lean) and roll, radians.
    pub(super) hips: DVec3,
    /// Spine bend (pitch, yaw, roll), radians, spread over Spine and Chest.
    pub(super) spine: DVec3,
    /// Head (pitch, yaw, roll), radians, spread over Neck and Head.
    pub(super) head: DVec3,
    /// Left and right arm.
    pub(super) arms: [Arm; 2],
}

impl Add for Arm {
    type Output = Arm;
    fn add(self, o: Arm) -> Arm {
        Arm {
            shrug: self.shrug + o.shrug,
            raise: self.raise + o.raise,
            forward: self.forward + o.forward,
            twist: self.twist + o.twist,
            elbow: self.elbow + o.elbow,
            wrist: self.wrist + o.wrist,
        }
    }
}

impl Mul<f64> for Arm {
    type Output = Arm;
    fn mul(self, w: f64) -> Arm {
        Arm {
            shrug: self.shrug * w,
            raise: self.raise * w,
            forward: self.forward * w,
            twist: self.twist * w,
            elbow: self.elbow * w,
            wrist: self.wrist * w,
        }
    }
}

impl Add for Body {
    type Output = Body;
    fn add(self, o: Body) -> Body {
        Body {
            root: self.root + o.root,
            hips: self.hips + o.hips,
            spine: self.spine + o.spine,
            head: self.head + o.head,
            arms: [self.arms[0] + o.arms[0], self.arms[1] + o.arms[1]],
        }
    }
}

impl Mul<f64> for Body {
    type Output = Body;
    fn mul(self, w: f64) -> Body {
        Body {
            root: self.root * w,
            hips: self.hips * w,
            spine: self.spine * w,
            head: self.head * w,
            arms: [self.arms[0] * w, self.arms[1] * w],
        }
    }
}

impl Body {
    /// The neutral pose: arms hanging slightly away from the body, elbows a little bent.
    pub(super) fn neutral() -> Body {
        let arm = Arm { raise: 0.15, forward: 0.05, elbow: 0.25, ..Arm::default() };
        Body { arms: [arm, arm], ..Body::default() }
    }

    /// Both arms given the same offsets (the right arm mirrors the left, so the pose is symmetric).
    pub(super) fn with_arms(self, arm: Arm) -> Body {
        Body { arms: [arm, arm], ..self }
    }
}

/// (pitch, yaw, roll) as `Ry(yaw) * Rx(pitch) * Rz(roll)`, radians.
fn pyr(angles: DVec3, share: f64) -> DQuat {
    DQuat::from_rotation_y(angles.y * share)
        * DQuat::from_rotation_x(angles.x * share)
        * DQuat::from_rotation_z(angles.z * share)
}

/// Writes the root translation and the local rotations of the hips, spine, head and arms for a
/// neutral-plus-offset `body` turned by `heading` (radians about +Y). Leg rotations are left as
/// they are. `rotations`: (21,).
pub(super) fn pose_upper_body(body: &Body, heading: f64, rotations: &mut [DQuat]) -> DVec3 {
    let turn = DQuat::from_rotation_y(heading);
    rotations[joints::HIPS] = turn * pyr(body.hips, 1.0);
    rotations[joints::SPINE] = pyr(body.spine, 0.5);
    rotations[joints::CHEST] = pyr(body.spine, 0.5);
    rotations[joints::NECK] = pyr(body.head, 0.3);
    rotations[joints::HEAD] = pyr(body.head, 0.7);
    for (side, arm) in body.arms.iter().enumerate() {
        // +1 for the left arm (rest along +X), -1 for the right (rest along -X).
        let s = if side == 0 { 1.0 } else { -1.0 };
        let first = joints::ARM[side];
        rotations[first] = DQuat::from_rotation_z(s * arm.shrug);
        rotations[first + 1] = DQuat::from_rotation_x(-arm.forward)
            * DQuat::from_rotation_z(-s * (std::f64::consts::FRAC_PI_2 - arm.raise))
            * DQuat::from_rotation_x(s * arm.twist);
        rotations[first + 2] = DQuat::from_rotation_y(-s * arm.elbow);
        rotations[first + 3] = DQuat::from_rotation_z(-s * arm.wrist);
    }
    DVec3::new(0.0, NEUTRAL_HEIGHT, 0.0) + turn * body.root
}
