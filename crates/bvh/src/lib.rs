//! Lossless BVH motion-capture reading and writing, and conversion to the mosum motion model.
//!
//! - [`parse`] reads bytes into a [`BvhFile`] (lenient by default, see [`ReadOptions`]) and returns
//!   the problems it tolerated as [`Warning`]s; the library never prints.
//! - [`write`] / [`write_to`] print a [`BvhFile`] back with shortest round-trip numbers, so
//!   read -> write -> read gives bit-identical values, offsets and frame time.
//! - [`BvhFile::to_motion`], [`BvhFile::with_motion`] and [`BvhFile::from_motion`] convert to and
//!   from [`mosum_motion::Motion`] (degrees at this boundary, radians inside).
//!
//! ```
//! let text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n\
//!             MOTION\nFrames: 1\nFrame Time: 0.0417083750417\n1 2 -0\n";
//! let parsed = mosum_bvh::parse(text.as_bytes(), &mosum_bvh::ReadOptions::default()).unwrap();
//! assert_eq!(parsed.file.frame(0), &[1.0, 2.0, -0.0]);
//! let again = mosum_bvh::parse(mosum_bvh::write(&parsed.file).as_bytes(), &Default::default());
//! assert_eq!(again.unwrap().file, parsed.file);
//! ```
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

mod convert;
mod error;
mod euler;
mod frames;
mod hierarchy;
mod lines;
mod model;
mod read;
mod write;

pub use convert::ConvertError;
pub use error::{BvhError, ErrorKind, Warning};
pub use model::{BvhFile, BvhJoint, Channel, FileError};
pub use read::{Parsed, ReadOptions, parse};
pub use write::{write, write_to};
