//! Metrics between a retimed result R and its source S (algorithms.md section 7): coverage and
//! local / global diversity after GANimator (Li et al., SIGGRAPH 2022), unique coverage over the
//! source's distinctive windows, foot sliding, smoothness, speed, drift and order.
//!
//! - [`pose`]: the per-frame descriptor that ignores where the character stands and faces
//!   (root-relative joint positions in the heading frame, body heights, RMS over joints);
//! - [`grid`]: window costs `W(i, k, n)` by prefix sums along the diagonals of the
//!   frame-distance grid, one result frame at a time (no R x S matrix, no 3-D tensor);
//! - [`matching`]: coverage, unique coverage, distinctive windows intact and their appearances;
//! - [`diversity`]: local diversity and the global-diversity tiling (dynamic programming);
//! - [`warp`]: the source time each result frame shows (a time-warping path with jumps);
//! - [`order`]: Spearman rank correlation of output time and that matched source time;
//! - [`replays`]: the share of the result showing again what it showed 0.5-2 s before;
//! - [`physical`]: foot sliding, jerk, largest jump, joint speed (also against the matched
//!   source frames) and root drift, as ratios to the source;
//! - [`evaluate()`]: all of them, into an [`Evaluation`] with a readable [`Evaluation::table`].
//!
//! Both motions are compared at about 30 fps (clips above 40 fps are resampled), windows are
//! given in seconds, lengths in body heights of the source, so numbers are comparable across
//! clips and rigs. Default thresholds (see [`MetricsConfig`]): a source window is covered below
//! 0.03 body heights (RMS joint distance averaged over the window), a near-copy below 0.015.
//!
//! ```
//! use mosum_metrics::{MetricsConfig, evaluate};
//! use mosum_motion::demo::{DemoConfig, demo};
//!
//! let source = demo(&DemoConfig::default()).motion;
//! let evaluation = evaluate(&source, &source, &MetricsConfig::default()).unwrap();
//! assert_eq!(evaluation.coverage, 1.0);
//! assert!(evaluation.table().contains("coverage"));
//! ```
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod config;
pub mod diversity;
pub mod error;
pub mod evaluate;
pub mod grid;
pub mod matching;
pub mod order;
pub mod physical;
pub mod pose;
pub mod replays;
pub mod report;
pub mod warp;

pub use config::MetricsConfig;
pub use error::{Clip, MetricsError};
pub use evaluate::evaluate;
pub use physical::{Comparison, FastestTurn, OwnRate, PhysicalMeasures};
pub use report::{ClipInfo, Distinctive, DistinctiveWindow, Evaluation, Span, Tiling};
