//! Foot joints: found by name (foot, toe, ankle, heel; paw or hoof for animal rigs) with any
//! other limb that stands on the floor, else by geometry (the lowest leaf chains), grouped into
//! legs with a left/right side where the names tell.

use mosum_motion::{Motion, Skeleton};
use serde::{Deserialize, Serialize};

use crate::body::{self, BodyConfig, UpAxis};
use crate::error::FeatureError;
use crate::fk::WorldPositions;

/// Name fragments (lower case) that mark a foot joint (paw and hoof: quadruped rigs that name
/// their feet so, often only the front pair).
const FOOT_WORDS: [&str; 6] = ["foot", "toe", "ankle", "heel", "paw", "hoof"];
/// Name fragments that rule a chain out of the geometric fallback (arms, hands, head).
const NOT_LEG_WORDS: [&str; 15] = [
    "hand", "finger", "thumb", "index", "middle", "ring", "pinky", "wrist", "arm", "elbow",
    "shoulder", "head", "neck", "eye", "jaw",
];
/// Feet by geometry lie within this share of the body height above the lowest joint...
const FLOOR_SHARE: f64 = 0.15;
/// ...and at least this share below the root.
const BELOW_ROOT_SHARE: f64 = 0.25;
/// Frames examined for mean joint heights.
const SAMPLE_FRAMES: usize = 240;

/// Which side of the body a foot is on, when its name says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
}

/// How the foot joints were found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FootMethod {
    /// Joint names containing foot, toe, ankle, heel, paw or hoof.
    Names,
    /// No names matched: the lowest leaf chains below the root.
    Geometry,
    /// Given in the config.
    Configured,
    /// None found (or none wanted): the clip has no contact channels.
    NotFound,
}

/// One foot joint.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FootJoint {
    /// Joint index in the skeleton.
    pub joint: usize,
    /// Side from the joint's name (`LeftFoot`, `lFoot`, `CC_Base_L_Foot`), if it tells.
    pub side: Option<Side>,
    /// Index of the leg (0, 1, ...; left legs first): joints of one leg share it.
    pub leg: usize,
}

/// The foot joints of a skeleton, ordered by leg (left first), then ankle before toe.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FootJoints {
    /// The joints; empty when none were found.
    pub joints: Vec<FootJoint>,
    /// How they were found.
    pub method: FootMethod,
}

/// Which joints to treat as feet.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FootSelection {
    /// By name, else by geometry.
    #[default]
    Auto,
    /// These joints, by name.
    Joints(Vec<String>),
    /// No feet, no contact channels.
    NoFeet,
}

impl FootJoints {
    /// Finds the feet of `motion` (runs forward kinematics and up-axis detection with the
    /// default [`BodyConfig`]).
    pub fn detect(motion: &Motion, selection: &FootSelection) -> Result<FootJoints, FeatureError> {
        let world = WorldPositions::compute_or_rest(motion);
        let (up, body_height) =
            body::up_and_height(motion.skeleton(), &world, &BodyConfig::default());
        detect(motion.skeleton(), &world, up, body_height, selection)
    }

    /// The joints of `side`.
    pub fn on_side(&self, side: Side) -> impl Iterator<Item = &FootJoint> + '_ {
        self.joints.iter().filter(move |foot| foot.side == Some(side))
    }

    /// Joint indices, in contact-channel order.
    pub fn indices(&self) -> Vec<usize> {
        self.joints.iter().map(|foot| foot.joint).collect()
    }
}

/// Joints whose names contain a foot word, in skeleton order.
pub(crate) fn name_matches(skeleton: &Skeleton) -> Vec<usize> {
    (0..skeleton.num_joints())
        .filter(|&j| {
            let name = skeleton.joint(j).name.to_lowercase();
            FOOT_WORDS.iter().any(|word| name.contains(word))
        })
        .collect()
}

/// Finds the feet with a known up axis and body height.
pub(crate) fn detect(
    skeleton: &Skeleton,
    world: &WorldPositions,
    up: UpAxis,
    body_height: f64,
    selection: &FootSelection,
) -> Result<FootJoints, FeatureError> {
    let heights = mean_heights(world, up);
    let feet = match selection {
        FootSelection::NoFeet => FootJoints { joints: Vec::new(), method: FootMethod::NotFound },
        FootSelection::Joints(names) => {
            let joints = names
                .iter()
                .map(|name| {
                    skeleton.find(name).ok_or_else(|| FeatureError::UnknownFootJoint(name.clone()))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let legs = group_legs(skeleton, &joints);
            FootJoints { joints: order_legs(skeleton, legs), method: FootMethod::Configured }
        }
        FootSelection::Auto => {
            let by_name = name_matches(skeleton);
            if !by_name.is_empty() {
                let mut legs: Vec<Vec<usize>> = group_legs(skeleton, &by_name)
                    .into_iter()
                    .map(|leg| ankle_and_toe(skeleton, &leg, &heights))
                    .collect();
                let more = floor_limbs(skeleton, &heights, body_height, &legs);
                legs.extend(more);
                FootJoints { joints: order_legs(skeleton, legs), method: FootMethod::Names }
            } else {
                let legs = by_geometry(skeleton, &heights, body_height);
                let method =
                    if legs.is_empty() { FootMethod::NotFound } else { FootMethod::Geometry };
                FootJoints { joints: order_legs(skeleton, legs), method }
            }
        }
    };
    tracing::debug!(
        method = ?feet.method,
        joints = ?feet.joints.iter().map(|f| skeleton.joint(f.joint).name.as_str()).collect::<Vec<_>>(),
        "foot joints"
    );
    Ok(feet)
}

/// Mean height along up of every joint over sampled frames; (num_joints,).
fn mean_heights(world: &WorldPositions, up: UpAxis) -> Vec<f64> {
    let u = up.unit();
    let mut sums = vec![0.0; world.num_joints];
    let mut count = 0usize;
    for frame in world.sample_frames(SAMPLE_FRAMES) {
        for (sum, p) in sums.iter_mut().zip(world.frame(frame)) {
            *sum += p.dot(u);
        }
        count += 1;
    }
    sums.iter().map(|s| s / count.max(1) as f64).collect()
}

/// Per leg, the shallowest matching joint (the ankle) and the nearest matching joint below it
/// (the toe: least deep, then one that continues the chain, then the lowest), so that a
/// `ToeBase` wins over the individual toes hanging below it.
fn ankle_and_toe(skeleton: &Skeleton, leg: &[usize], heights: &[f64]) -> Vec<usize> {
    let order = |a: usize, b: usize| {
        (skeleton.depth(a), skeleton.is_leaf(a))
            .cmp(&(skeleton.depth(b), skeleton.is_leaf(b)))
            .then(heights[a].total_cmp(&heights[b]))
    };
    let Some(&ankle) = leg.iter().min_by(|&&a, &&b| order(a, b)) else {
        return Vec::new();
    };
    let toe = leg
        .iter()
        .copied()
        .filter(|&j| j != ankle && is_ancestor(skeleton, ankle, j))
        .min_by(|&a, &b| order(a, b));
    std::iter::once(ankle).chain(toe).collect()
}

/// The lowest leaves (away from arms and head) of at least two separate chains.
fn by_geometry(skeleton: &Skeleton, heights: &[f64], body_height: f64) -> Vec<Vec<usize>> {
    floor_legs(skeleton, heights, body_height, |j| !chain_is_not_leg(skeleton, j), 2)
}

/// Limbs that the names did not call feet but that stand on the floor all the same (as
/// [`floor_legs`] finds them), outside the legs `found` by name: the front legs of a quadruped
/// rig named as arms and hands, or the hands of a crawl.
fn floor_limbs(
    skeleton: &Skeleton,
    heights: &[f64],
    body_height: f64,
    found: &[Vec<usize>],
) -> Vec<Vec<usize>> {
    let taken = |j: usize| {
        found
            .iter()
            .flatten()
            .any(|&f| f == j || is_ancestor(skeleton, j, f) || is_ancestor(skeleton, f, j))
    };
    floor_legs(skeleton, heights, body_height, |j| !taken(j), 1)
}

/// Legs standing on the floor, at least `min_legs` of them (else none): the leaf joints (not
/// the root) that `keep` accepts whose mean height lies within [`FLOOR_SHARE`] body heights of
/// the lowest joint's and [`BELOW_ROOT_SHARE`] below the root, grouped by chain; each leg is its
/// lowest leaf, after the leaf's parent when that is near the floor too (and neither the root
/// nor the joint where the legs meet).
fn floor_legs(
    skeleton: &Skeleton,
    heights: &[f64],
    body_height: f64,
    keep: impl Fn(usize) -> bool,
    min_legs: usize,
) -> Vec<Vec<usize>> {
    let floor = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let near_floor = |j: usize| heights[j] - floor < FLOOR_SHARE * body_height;
    let candidates: Vec<usize> = (1..skeleton.num_joints())
        .filter(|&j| {
            skeleton.is_leaf(j)
                && near_floor(j)
                && heights[j] < heights[0] - BELOW_ROOT_SHARE * body_height
                && keep(j)
        })
        .collect();
    let legs = group_legs(skeleton, &candidates);
    if legs.len() < min_legs.max(1) {
        return Vec::new();
    }
    let lca = lowest_common_ancestor(skeleton, &candidates);
    legs.into_iter()
        .filter_map(|leg| leg.into_iter().min_by(|&a, &b| heights[a].total_cmp(&heights[b])))
        .map(|leaf| match skeleton.parent(leaf) {
            Some(parent) if parent != 0 && Some(parent) != lca && near_floor(parent) => {
                vec![parent, leaf]
            }
            _ => vec![leaf],
        })
        .collect()
}

fn chain_is_not_leg(skeleton: &Skeleton, joint: usize) -> bool {
    let mut current = joint;
    while let Some(parent) = skeleton.parent(current) {
        let name = skeleton.joint(current).name.to_lowercase();
        if NOT_LEG_WORDS.iter().any(|word| name.contains(word)) {
            return true;
        }
        current = parent;
    }
    false
}

/// Whether `ancestor` is a proper ancestor of `joint`.
fn is_ancestor(skeleton: &Skeleton, ancestor: usize, joint: usize) -> bool {
    let mut current = joint;
    while let Some(parent) = skeleton.parent(current) {
        if parent == ancestor {
            return true;
        }
        current = parent;
    }
    false
}

/// The deepest joint that is an ancestor of (or equal to) every joint in `joints`.
fn lowest_common_ancestor(skeleton: &Skeleton, joints: &[usize]) -> Option<usize> {
    let (&first, rest) = joints.split_first()?;
    let mut lca = first;
    for &joint in rest {
        let (mut a, mut b) = (lca, joint);
        while skeleton.depth(a) > skeleton.depth(b) {
            a = skeleton.parent(a).unwrap_or(a);
        }
        while skeleton.depth(b) > skeleton.depth(a) {
            b = skeleton.parent(b).unwrap_or(b);
        }
        while a != b {
            a = skeleton.parent(a).unwrap_or(0);
            b = skeleton.parent(b).unwrap_or(0);
        }
        lca = a;
    }
    Some(lca)
}

/// Groups joints by the branch below their lowest common ancestor (one group per leg).
fn group_legs(skeleton: &Skeleton, joints: &[usize]) -> Vec<Vec<usize>> {
    let Some(lca) = lowest_common_ancestor(skeleton, joints) else {
        return Vec::new();
    };
    let mut legs: Vec<(usize, Vec<usize>)> = Vec::new();
    for &joint in joints {
        let mut branch = joint;
        while let Some(parent) = skeleton.parent(branch) {
            if parent == lca {
                break;
            }
            branch = parent;
        }
        match legs.iter_mut().find(|(b, _)| *b == branch) {
            Some((_, leg)) => leg.push(joint),
            None => legs.push((branch, vec![joint])),
        }
    }
    legs.into_iter().map(|(_, leg)| leg).collect()
}

/// Orders legs left, right, then unnamed, and numbers them.
fn order_legs(skeleton: &Skeleton, legs: Vec<Vec<usize>>) -> Vec<FootJoint> {
    let mut legs: Vec<(Option<Side>, Vec<usize>)> = legs
        .into_iter()
        .filter(|leg| !leg.is_empty())
        .map(|leg| (leg.iter().find_map(|&j| side_of(&skeleton.joint(j).name)), leg))
        .collect();
    let rank = |side: Option<Side>| match side {
        Some(Side::Left) => 0,
        Some(Side::Right) => 1,
        None => 2,
    };
    legs.sort_by_key(|(side, leg)| (rank(*side), leg[0]));
    legs.into_iter()
        .enumerate()
        .flat_map(|(index, (side, leg))| {
            leg.into_iter().map(move |joint| FootJoint { joint, side, leg: index })
        })
        .collect()
}

/// Side from a joint name: a `left`/`right` word, or an `l`/`r` token (`lFoot`,
/// `CC_Base_L_Foot`, `LHipJoint`); a namespace before `:` is ignored.
pub fn side_of(name: &str) -> Option<Side> {
    let base = name.rsplit(':').next().unwrap_or(name);
    let lower = base.to_lowercase();
    if lower.contains("left") {
        return Some(Side::Left);
    }
    if lower.contains("right") {
        return Some(Side::Right);
    }
    tokens(base).into_iter().find_map(|token| match token.to_lowercase().as_str() {
        "l" => Some(Side::Left),
        "r" => Some(Side::Right),
        _ => None,
    })
}

/// Splits a name at non-alphanumeric characters and camel-case boundaries.
fn tokens(name: &str) -> Vec<String> {
    let chars: Vec<char> = name.chars().collect();
    let mut tokens = Vec::new();
    let mut current = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !current.is_empty() {
                tokens.push(std::mem::take(&mut current));
            }
            continue;
        }
        let previous = i.checked_sub(1).map(|p| chars[p]);
        let next = chars.get(i + 1);
        let boundary = c.is_uppercase()
            && previous.is_some_and(|p| {
                p.is_lowercase() || (p.is_uppercase() && next.is_some_and(|n| n.is_lowercase()))
            });
        if boundary && !current.is_empty() {
            tokens.push(std::mem::take(&mut current));
        }
        current.push(c);
    }
    if !current.is_empty() {
        tokens.push(current);
    }
    tokens
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_from_common_naming_schemes() {
        for (name, side) in [
            ("LeftFoot", Some(Side::Left)),
            ("mixamorig:RightToeBase", Some(Side::Right)),
            ("lFoot", Some(Side::Left)),
            ("rToe", Some(Side::Right)),
            ("CC_Base_L_Foot", Some(Side::Left)),
            ("LHipJoint", Some(Side::Left)),
            ("RThumb", Some(Side::Right)),
            ("Hips", None),
            ("Ribs", None),
        ] {
            assert_eq!(side_of(name), side, "{name}");
        }
    }

    #[test]
    fn quadruped_paws_and_hooves_are_feet_by_name() {
        let joint = |name: &str, parent: Option<usize>, y: f64| mosum_motion::Joint {
            name: name.into(),
            parent,
            offset: mosum_motion::DVec3::new(0.0, y, 0.0),
            end_site: None,
            has_translation: parent.is_none(),
        };
        let skeleton = Skeleton::new(vec![
            joint("Spine", None, 0.0),
            joint("FrontLegL", Some(0), -10.0),
            joint("FrontPawL", Some(1), -10.0),
            joint("HindLegR", Some(0), -10.0),
            joint("HindHoofR", Some(3), -10.0),
            joint("Tail", Some(0), 5.0),
        ])
        .unwrap();
        assert_eq!(name_matches(&skeleton), [2, 4]);
    }

    #[test]
    fn tokens_split_camel_case_and_separators() {
        assert_eq!(tokens("CC_Base_L_Foot"), ["CC", "Base", "L", "Foot"]);
        assert_eq!(tokens("LHipJoint"), ["L", "Hip", "Joint"]);
        assert_eq!(tokens("lFoot"), ["l", "Foot"]);
    }
}
