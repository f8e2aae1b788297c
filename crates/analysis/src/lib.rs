//! Content-aware analysis of a motion clip (algorithms.md section 3): which movements are
//! *unique* (keep them intact) and which are *common* (shorten or repeat them).
//!
//! Pipeline, after Aristidou et al., "Deep Motifs and Motion Signatures", SIGGRAPH Asia 2018:
//! 1. [`words`]: windows of ~0.67 s at ~30 fps, stride a quarter window, described by the
//!    positions and velocities of ten body [`landmarks`] (or every joint) in the heading frame
//!    of the window's centre, in body heights;
//! 2. [`pca`]: at most 64 dimensions (symmetric eigen-decomposition);
//! 3. [`mod@kmeans`]: motifs by k-means++ and Lloyd iterations (K = words / 10 in 8..64 per clip,
//!    100 for a corpus);
//! 4. [`profile`]: each word's distance to its nearest repeat outside one word (the matrix
//!    profile, Yeh et al., ICDM 2016);
//! 5. [`analyze()`]: word score = standardized motif rarity + standardized nearest-repeat
//!    distance; frame score = max over covering words; segments unique / common / neutral;
//!    a serializable [`Timeline`].
//!
//! A [`Codebook`] learned over a corpus replaces the clip's own PCA and motifs and turns the
//! rarity term into a tf-idf based one. [`distinctive_windows`] lists the 1 s windows that the
//! retiming checks expect to survive a summary.
//!
//! ```
//! use mosum_analysis::{AnalysisConfig, SegmentLabel, analyze};
//! use mosum_motion::demo::{DemoConfig, demo};
//!
//! let demo = demo(&DemoConfig::default());
//! let timeline = analyze(&demo.motion, &AnalysisConfig::default(), None).unwrap();
//! assert_eq!(timeline.scores.len(), demo.motion.num_frames());
//! assert!(timeline.segments_of(SegmentLabel::Unique).count() >= 3);
//! ```
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod analyze;
pub mod codebook;
pub mod config;
pub mod distinctive;
pub mod error;
pub mod kmeans;
pub mod landmarks;
pub mod matrix;
pub mod pca;
pub mod profile;
pub mod rng;
mod segments;
pub mod timeline;
pub mod words;

pub use analyze::analyze;
pub use codebook::{CODEBOOK_FORMAT, Codebook, CodebookConfig, has_landmarks};
pub use config::{AnalysisConfig, DescriptorChoice, MotifCount, SegmentConfig, WordConfig};
pub use distinctive::{DistinctiveConfig, SourceWindow, distinctive_windows, window_repeats};
pub use error::AnalysisError;
pub use kmeans::{KMeans, KMeansConfig, kmeans};
pub use landmarks::{Landmark, Landmarks};
pub use matrix::Matrix;
pub use pca::Pca;
pub use timeline::{MotifStat, SegmentLabel, Timeline, TimelineSegment, Weighting, WordInfo};
pub use words::DescriptorKind;
