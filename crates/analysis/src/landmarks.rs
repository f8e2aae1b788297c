//! Body landmarks: a fixed set of ten joints (root, head, hands, elbows, feet, knees) found by
//! name and chain geometry, so that motion words of different rigs are comparable (the
//! skeleton-independent descriptor of a corpus codebook; cf. the joint-position words of
//! Aristidou et al., Deep Motifs and Motion Signatures, SIGGRAPH Asia 2018).
//!
//! Rules (names compared in lower case, after any `namespace:` prefix):
//! - root: joint 0;
//! - head: the shallowest joint whose name contains `head`, else `neck`;
//! - hand (per side): the shallowest joint named `hand` or `wrist` whose name tells that side
//!   (`LeftHand`, `lHand`, `CC_Base_L_Hand`, `RightWrist`);
//! - foot (per side): the shallowest joint named `foot`, `ankle`, `heel` or `toe` of that side;
//! - elbow / knee: on the chain from the hand (foot) up to the lowest common ancestor of both
//!   hands (feet), the joint whose distance from the hand (foot) is closest to 45% of the
//!   distance from the hand (foot) to the top of the chain (forearm: ~25 of ~60 cm; shin: ~40
//!   of ~85 cm). Measured at the middle frame, so bone lengths come from the clip itself.
//!
//! Rigs without a head, both hands and both feet (hand-only Leap Motion rigs, 2-joint test files)
//! are reported with [`AnalysisError::MissingLandmarks`]; single-clip analysis then falls back
//! to all joints (see [`crate::DescriptorChoice`]).

use mosum_features::Side;
use mosum_features::feet::side_of;
use mosum_motion::{DVec3, Motion, Skeleton, world_positions};
use serde::{Deserialize, Serialize};

use crate::error::AnalysisError;

/// The ten body landmarks, in descriptor order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Landmark {
    /// The root joint (joint 0).
    Root,
    /// The head.
    Head,
    /// The left hand or wrist.
    LeftHand,
    /// The right hand or wrist.
    RightHand,
    /// The left elbow (forearm joint).
    LeftElbow,
    /// The right elbow.
    RightElbow,
    /// The left foot or ankle.
    LeftFoot,
    /// The right foot or ankle.
    RightFoot,
    /// The left knee (shin joint).
    LeftKnee,
    /// The right knee.
    RightKnee,
}

impl Landmark {
    /// All landmarks in descriptor order.
    pub const ALL: [Landmark; 10] = [
        Landmark::Root,
        Landmark::Head,
        Landmark::LeftHand,
        Landmark::RightHand,
        Landmark::LeftElbow,
        Landmark::RightElbow,
        Landmark::LeftFoot,
        Landmark::RightFoot,
        Landmark::LeftKnee,
        Landmark::RightKnee,
    ];

    /// The landmark's name as errors spell it, e.g. `"left_hand"`.
    pub fn name(self) -> &'static str {
        match self {
            Landmark::Root => "root",
            Landmark::Head => "head",
            Landmark::LeftHand => "left_hand",
            Landmark::RightHand => "right_hand",
            Landmark::LeftElbow => "left_elbow",
            Landmark::RightElbow => "right_elbow",
            Landmark::LeftFoot => "left_foot",
            Landmark::RightFoot => "right_foot",
            Landmark::LeftKnee => "left_knee",
            Landmark::RightKnee => "right_knee",
        }
    }
}

/// The joints of the ten landmarks on one skeleton, plus the hip and shoulder joints (parents of
/// knees and elbows) that give the body's facing.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Landmarks {
    /// Joint index of each of [`Landmark::ALL`], in that order.
    pub joints: [usize; 10],
    /// Left hip, right hip, left shoulder, right shoulder joints.
    pub across: [usize; 4],
}

/// Name fragments of hands and feet.
const HAND_WORDS: [&str; 2] = ["hand", "wrist"];
const FOOT_WORDS: [&str; 4] = ["foot", "ankle", "heel", "toe"];

impl Landmarks {
    /// Finds the landmarks of `motion`'s skeleton (rules in the module docs).
    pub fn detect(motion: &Motion) -> Result<Landmarks, AnalysisError> {
        let skeleton = motion.skeleton();
        let positions = if motion.num_frames() > 0 {
            world_positions(motion, motion.num_frames() / 2)
        } else {
            skeleton.rest_positions()
        };
        let mut missing = Vec::new();
        let mut need = |found: Option<usize>, landmark: Landmark| {
            if found.is_none() {
                missing.push(landmark.name());
            }
            found.unwrap_or(0)
        };
        let head = need(
            shallowest(skeleton, |n, _| n.contains("head"))
                .or_else(|| shallowest(skeleton, |n, _| n.contains("neck"))),
            Landmark::Head,
        );
        let limb = |words: &[&str], side: Side| {
            shallowest(skeleton, |n, raw| {
                words.iter().any(|w| n.contains(w)) && side_of(raw) == Some(side)
            })
        };
        let hands = [
            need(limb(&HAND_WORDS, Side::Left), Landmark::LeftHand),
            need(limb(&HAND_WORDS, Side::Right), Landmark::RightHand),
        ];
        let feet = [
            need(limb(&FOOT_WORDS, Side::Left), Landmark::LeftFoot),
            need(limb(&FOOT_WORDS, Side::Right), Landmark::RightFoot),
        ];
        if !missing.is_empty() {
            return Err(AnalysisError::MissingLandmarks { missing });
        }
        let elbows = middle_joints(skeleton, &positions, hands);
        let knees = middle_joints(skeleton, &positions, feet);
        let parent = |j: usize| skeleton.parent(j).unwrap_or(0);
        Ok(Landmarks {
            joints: [
                0, head, hands[0], hands[1], elbows[0], elbows[1], feet[0], feet[1], knees[0],
                knees[1],
            ],
            across: [parent(knees[0]), parent(knees[1]), parent(elbows[0]), parent(elbows[1])],
        })
    }
}

/// The shallowest joint (lowest index among equals) whose lower-cased base name passes `keep`
/// (which also sees the raw name).
fn shallowest(skeleton: &Skeleton, keep: impl Fn(&str, &str) -> bool) -> Option<usize> {
    (0..skeleton.num_joints())
        .filter(|&j| {
            let raw = skeleton.joint(j).name.as_str();
            let base = raw.rsplit(':').next().unwrap_or(raw).to_lowercase();
            keep(&base, raw)
        })
        .min_by_key(|&j| (skeleton.depth(j), j))
}

/// Ancestors of `joint` up to (excluding) `stop`, nearest first.
fn chain(skeleton: &Skeleton, joint: usize, stop: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut current = joint;
    while let Some(parent) = skeleton.parent(current) {
        if parent == stop {
            break;
        }
        out.push(parent);
        current = parent;
    }
    out
}

/// The lowest common ancestor of two joints.
fn common_ancestor(skeleton: &Skeleton, a: usize, b: usize) -> usize {
    let mut ancestors = vec![a];
    let mut current = a;
    while let Some(parent) = skeleton.parent(current) {
        ancestors.push(parent);
        current = parent;
    }
    let mut current = b;
    loop {
        if ancestors.contains(&current) {
            return current;
        }
        match skeleton.parent(current) {
            Some(parent) => current = parent,
            None => return 0,
        }
    }
}

/// Per end joint (hand or foot), the middle joint of its limb (elbow or knee); the end joint
/// itself when its chain is empty.
fn middle_joints(skeleton: &Skeleton, positions: &[DVec3], ends: [usize; 2]) -> [usize; 2] {
    let top = common_ancestor(skeleton, ends[0], ends[1]);
    ends.map(|end| {
        let links = chain(skeleton, end, top);
        let Some(&last) = links.last() else { return end };
        let distance = |j: usize| (positions[j] - positions[end]).length();
        let target = 0.45 * distance(last);
        links
            .iter()
            .copied()
            .min_by(|&a, &b| (distance(a) - target).abs().total_cmp(&(distance(b) - target).abs()))
            .unwrap_or(end)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_motion::demo::{DemoConfig, demo};

    #[test]
    fn finds_the_demo_landmarks() {
        let motion = demo(&DemoConfig::default()).motion;
        let landmarks = Landmarks::detect(&motion).unwrap();
        let names: Vec<&str> =
            landmarks.joints.iter().map(|&j| motion.skeleton().joint(j).name.as_str()).collect();
        assert_eq!(
            names,
            [
                "Hips",
                "Head",
                "LeftHand",
                "RightHand",
                "LeftForeArm",
                "RightForeArm",
                "LeftFoot",
                "RightFoot",
                "LeftLeg",
                "RightLeg"
            ]
        );
        let across: Vec<&str> =
            landmarks.across.iter().map(|&j| motion.skeleton().joint(j).name.as_str()).collect();
        assert_eq!(across, ["LeftUpLeg", "RightUpLeg", "LeftUpperArm", "RightUpperArm"]);
    }
}
