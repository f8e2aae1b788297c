//! A validated joint hierarchy: names, parents (always before their children), rest offsets, End
//! Sites and which joints carry their own translation per frame.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One joint of a [`Skeleton`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// The joint's name as the source file spells it (may contain `:`, `#` or spaces).
    pub name: String,
    /// Index of the parent joint; `None` for the root. Always smaller than this joint's index.
    pub parent: Option<usize>,
    /// Rest offset from the parent joint, in file units.
    pub offset: DVec3,
    /// Offset of the End Site below this joint, if the file gives one.
    pub end_site: Option<DVec3>,
    /// Whether the joint has its own translation per frame (position channels in BVH). The root
    /// always has one in a [`Motion`](crate::Motion), whatever this flag says.
    pub has_translation: bool,
}

/// Why a list of joints is not a valid skeleton.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// There are no joints.
    #[error("a skeleton needs at least one joint")]
    Empty,
    /// The first joint has a parent, or a later one has none.
    #[error("joint {index} ('{name}'): only the first joint may be the root")]
    RootNotFirst {
        /// Index of the offending joint.
        index: usize,
        /// Its name.
        name: String,
    },
    /// A parent index does not come before its child.
    #[error("joint {index} ('{name}'): parent {parent} does not come before it")]
    ParentAfterChild {
        /// Index of the offending joint.
        index: usize,
        /// Its name.
        name: String,
        /// The parent index it gave.
        parent: usize,
    },
    /// Two joints share a name.
    #[error("joints {first} and {second} are both named '{name}'")]
    DuplicateName {
        /// Index of the first joint with the name.
        first: usize,
        /// Index of the second.
        second: usize,
        /// The shared name.
        name: String,
    },
    /// A joint name is empty.
    #[error("joint {index} has an empty name")]
    EmptyName {
        /// Index of the offending joint.
        index: usize,
    },
    /// An offset is NaN or infinite.
    #[error("joint {index} ('{name}'): offset is not finite")]
    NonFiniteOffset {
        /// Index of the offending joint.
        index: usize,
        /// Its name.
        name: String,
    },
}

/// A joint hierarchy whose parents always come before their children.
///
/// Invariants checked once by [`Skeleton::new`]: at least one joint, joint 0 is the only root,
/// `parent < index` for every other joint, names are unique and non-empty, offsets are finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Joint>", into = "Vec<Joint>")]
pub struct Skeleton {
    joints: Vec<Joint>,
    children: Vec<Vec<usize>>,
}

impl TryFrom<Vec<Joint>> for Skeleton {
    type Error = SkeletonError;
    fn try_from(joints: Vec<Joint>) -> Result<Self, Self::Error> {
        Skeleton::new(joints)
    }
}

impl From<Skeleton> for Vec<Joint> {
    fn from(skeleton: Skeleton) -> Self {
        skeleton.joints
    }
}

impl Skeleton {
    /// Validates and builds a skeleton.
    pub fn new(joints: Vec<Joint>) -> Result<Skeleton, SkeletonError> {
        if joints.is_empty() {
            return Err(SkeletonError::Empty);
        }
        let mut names = std::collections::HashMap::with_capacity(joints.len());
        let mut children = vec![Vec::new(); joints.len()];
        for (index, joint) in joints.iter().enumerate() {
            if joint.name.is_empty() {
                return Err(SkeletonError::EmptyName { index });
            }
            if let Some(&first) = names.get(joint.name.as_str()) {
                return Err(SkeletonError::DuplicateName {
                    first,
                    second: index,
                    name: joint.name.clone(),
                });
            }
            names.insert(joint.name.as_str(), index);
            let finite =
                joint.offset.is_finite() && joint.end_site.is_none_or(|offset| offset.is_finite());
            if !finite {
                return Err(SkeletonError::NonFiniteOffset { index, name: joint.name.clone() });
            }
            match (index, joint.parent) {
                (0, None) => {}
                (0, Some(_)) | (_, None) => {
                    return Err(SkeletonError::RootNotFirst { index, name: joint.name.clone() });
                }
                (_, Some(parent)) if parent >= index => {
                    return Err(SkeletonError::ParentAfterChild {
                        index,
                        name: joint.name.clone(),
                        parent,
                    });
                }
                (_, Some(parent)) => children[parent].push(index),
            }
        }
        Ok(Skeleton { joints, children })
    }

    /// The joints, parents first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of joints.
    pub fn num_joints(&self) -> usize {
        self.joints.len()
    }

    /// The joint at `index`. Panics if out of range (indices come from this skeleton).
    pub fn joint(&self, index: usize) -> &Joint {
        &self.joints[index]
    }

    /// Parent of joint `index`; `None` for the root.
    pub fn parent(&self, index: usize) -> Option<usize> {
        self.joints[index].parent
    }

    /// Children of joint `index`, in order.
    pub fn children(&self, index: usize) -> &[usize] {
        &self.children[index]
    }

    /// Index of the joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|joint| joint.name == name)
    }

    /// Number of edges from the root to joint `index`.
    pub fn depth(&self, index: usize) -> usize {
        let mut depth = 0;
        let mut current = index;
        while let Some(parent) = self.joints[current].parent {
            depth += 1;
            current = parent;
        }
        depth
    }

    /// Whether the joint has no child joints (it may still have an End Site).
    pub fn is_leaf(&self, index: usize) -> bool {
        self.children[index].is_empty()
    }

    /// Rest-pose positions of all joints relative to the root (offsets summed along the chain),
    /// in file units; shape (num_joints,).
    pub fn rest_positions(&self) -> Vec<DVec3> {
        let mut positions = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let position = match joint.parent {
                None => DVec3::ZERO,
                Some(parent) => positions[parent] + joint.offset,
            };
            positions.push(position);
        }
        positions
    }

    /// Whether two skeletons have the same joint names and parents (offsets may differ).
    pub fn same_topology(&self, other: &Skeleton) -> bool {
        self.joints.len() == other.joints.len()
            && self
                .joints
                .iter()
                .zip(&other.joints)
                .all(|(a, b)| a.name == b.name && a.parent == b.parent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset: DVec3::new(0.0, 1.0, 0.0),
            end_site: None,
            has_translation: false,
        }
    }

    #[test]
    fn accepts_parents_before_children() {
        let skeleton = Skeleton::new(vec![
            joint("hips", None),
            joint("spine", Some(0)),
            joint("head", Some(1)),
        ])
        .unwrap();
        assert_eq!(skeleton.children(0), &[1]);
        assert_eq!(skeleton.depth(2), 2);
        assert_eq!(skeleton.rest_positions()[2], DVec3::new(0.0, 2.0, 0.0));
        assert_eq!(skeleton.find("spine"), Some(1));
    }

    #[test]
    fn rejects_invalid_hierarchies() {
        assert_eq!(Skeleton::new(vec![]), Err(SkeletonError::Empty));
        assert!(matches!(
            Skeleton::new(vec![joint("a", None), joint("b", Some(2)), joint("c", Some(0))]),
            Err(SkeletonError::ParentAfterChild { index: 1, .. })
        ));
        assert!(matches!(
            Skeleton::new(vec![joint("a", None), joint("b", None)]),
            Err(SkeletonError::RootNotFirst { index: 1, .. })
        ));
        assert!(matches!(
            Skeleton::new(vec![joint("a", None), joint("a", Some(0))]),
            Err(SkeletonError::DuplicateName { first: 0, second: 1, .. })
        ));
        let mut bad = joint("a", None);
        bad.offset.x = f64::NAN;
        assert!(matches!(Skeleton::new(vec![bad]), Err(SkeletonError::NonFiniteOffset { .. })));
    }

    #[test]
    fn deserializing_validates() {
        let json = r#"[{"name":"a","parent":null,"offset":[0,0,0],"end_site":null,"has_translation":true},
                       {"name":"b","parent":5,"offset":[0,0,0],"end_site":null,"has_translation":false}]"#;
        assert!(serde_json::from_str::<Skeleton>(json).is_err());
    }
}
