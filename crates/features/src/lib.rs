//! Motion <-> [`FeatureMatrix`]: the representation the retiming methods see.
//!
//! Each frame becomes one row of f32 channels (layout in [`layout`]):
//! - **root** (4): planar root velocity in the heading frame (body heights per frame, 2), yaw rate
//!   (radians per frame), root height above the floor (body heights);
//! - **rotations** (6 per joint): the first two columns of each local rotation matrix, the 6-D
//!   representation of Zhou et al., "On the Continuity of Rotation Representations in Neural
//!   Networks", CVPR 2019; the root's rotation is taken relative to its heading;
//! - **translations** (3 per non-root joint with its own translation): local translation in body
//!   heights;
//! - **contacts** (1 per foot joint): 0/1 foot contact labels (GenMM, Li et al. 2023; GANimator,
//!   Li et al. 2022).
//!
//! Every channel is normalized (mean per channel, scale per group, a weight per group; see
//! [`normalize`]) and the statistics travel with the matrix, together with the f64 metadata that
//! makes [`decode()`] the exact inverse of [`encode()`]: the skeleton, the frame time, the
//! [`BodyFrame`] (up axis, body height, floor), the start position and heading.
//!
//! The encoder integrates the root path in closed loop: each velocity and yaw rate is computed
//! from the path the decoder will reconstruct from the already quantized (f32) values, so
//! rounding errors do not accumulate over thousands of frames.
//!
//! ```
//! use std::sync::Arc;
//! use mosum_features::{EncodeConfig, decode, encode};
//! use mosum_motion::{DVec3, Joint, Motion, Skeleton};
//!
//! let joint = |name: &str, parent, y| Joint {
//!     name: name.into(), parent, offset: DVec3::new(0.0, y, 0.0), end_site: None, has_translation: false,
//! };
//! let skeleton = Skeleton::new(vec![joint("Hips", None, 1.0), joint("LeftFoot", Some(0), -0.9)]).unwrap();
//! let motion = Motion::rest(Arc::new(skeleton), 1.0 / 30.0, 10);
//! let features = encode(&motion, &EncodeConfig::default()).unwrap();
//! // (10 frames, 4 root + 2 x 6 rotation + 1 contact channels).
//! assert_eq!((features.num_frames(), features.num_channels()), (10, 17));
//! let back = decode(&features).unwrap();
//! assert!((back.root_position(9) - motion.root_position(9)).length() < 1e-6);
//! ```
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod body;
pub mod contacts;
pub mod decode;
pub mod encode;
pub mod error;
pub mod feet;
mod fk;
pub mod layout;
pub mod matrix;
pub mod normalize;
pub mod rotation6d;

pub use body::{BodyConfig, BodyFrame, UpAxis, UpChoice};
pub use contacts::{ContactConfig, Contacts};
pub use decode::{decode, decode_contacts};
pub use encode::{EncodeConfig, encode};
pub use error::FeatureError;
pub use feet::{FootJoint, FootJoints, FootMethod, FootSelection, Side};
pub use layout::{ChannelGroup, ChannelLayout};
pub use matrix::{FeatureMatrix, FeatureMeta};
pub use normalize::{GroupNorm, Normalization, NormalizationConfig, Scale};
