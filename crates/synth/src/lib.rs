//! The retiming methods of mosum. Each method works on a feature matrix (frames x channels, see
//! `mosum-features`) and answers with the frames of the result; the pipeline around it encodes
//! the input and decodes the result.
//!
//! - [`target`]: the requested output length ([`TargetLength`]) and its resolution to frames;
//! - [`matrix`]: a borrowed view of a row-major frames x channels matrix, and row interpolation;
//! - [`timemap`]: results that are a map from output frames to (fractional) source times;
//! - [`patch`]: patch-based synthesis (GenMM), multi-scale match-and-blend;
//! - [`resample`]: the frame removal / duplication baseline;
//! - [`seam`]: the seam-carving baseline along time;
//! - [`reference`]: a leading reference pose (a T-pose frame before the motion);
//! - [`speed_check`]: the patch method's check that its result keeps the source's joint speed.
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod cleanup;
pub mod content;
mod detail;
mod ends;
mod in_order;
pub mod matrix;
pub mod patch;
pub mod pipeline;
pub mod plan;
pub mod reference;
pub mod resample;
mod runs;
pub mod seam;
pub mod speed_check;
pub mod target;
pub mod timemap;

pub use matrix::MatrixRef;
pub use pipeline::{
    Method, RetimeConfig, RetimeError, Retimed, retime, retime_external, retime_in_place,
};
pub use target::{TargetError, TargetLength};
pub use timemap::TimeMap;
