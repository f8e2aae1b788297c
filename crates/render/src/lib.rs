//! Pictures of motions and of their analysis, returned as image bytes (the front ends write the
//! files): an animated GIF of stick figures side by side ([`render_gif`]), a PNG contact sheet
//! of evenly spaced frames ([`render_sheet`]) and a PNG plot of an analysis [`Timeline`]
//! ([`plot_timeline`]).
//!
//! Drawing is done with tiny-skia (anti-aliased), text with the public-domain 8x8 bitmap font of
//! the `font8x8` crate, GIF encoding with the `gif` crate on a fixed palette built from the
//! configured colours. Figures are drawn in an orthographic 3/4 view about each clip's detected
//! up axis ([`mosum_features::BodyFrame`]), so Z-up files stand upright too; all lengths on
//! screen are in body heights, so clips in centimetres and in metres are drawn at one size.
//!
//! ```
//! use mosum_motion::demo::{DemoConfig, demo};
//! use mosum_render::{RenderConfig, render_sheet};
//!
//! let motion = demo(&DemoConfig::default()).motion;
//! let config = RenderConfig { width: 160, height: 160, ..RenderConfig::default() };
//! let png = render_sheet(&[("demo", &motion)], 4, &config).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```
//!
//! [`Timeline`]: mosum_analysis::Timeline
#![warn(missing_docs)]
#![deny(clippy::print_stdout, clippy::print_stderr)]

pub mod animate;
pub mod camera;
pub mod color;
pub mod config;
pub mod curves;
pub mod error;
pub mod figure;
mod gif_encode;
pub mod plot;
mod scene;
pub mod sheet;
mod text;
mod ticks;

pub use animate::render_gif;
pub use camera::{AzimuthFrom, CameraConfig};
pub use color::Rgb;
pub use config::{FigureColors, RenderConfig};
pub use curves::{Curve, plot_curves};
pub use error::RenderError;
pub use figure::{LimbSide, limb_side, limb_sides};
pub use plot::{PlotColors, PlotConfig, plot_timeline};
pub use sheet::render_sheet;
