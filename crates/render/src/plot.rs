//! The timeline plot: a PNG of an analysis [`Timeline`]'s per-frame uniqueness score over time,
//! on bands coloured by segment kind with each segment's motifs written on it, a strip of the
//! per-frame motifs, a time axis in seconds, a legend and a title.

use mosum_analysis::{SegmentLabel, Timeline};
use serde::{Deserialize, Serialize};
use tiny_skia::{LineCap, LineJoin, PathBuilder, Pixmap, Stroke, Transform};

use crate::color::Rgb;
use crate::config::check_range;
use crate::error::RenderError;
use crate::scene::new_pixmap;
use crate::text::{draw_text, fill_box, text_height, text_width};
use crate::ticks::{format_tick, ticks};

/// Colours of the timeline plot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotColors {
    /// Picture background.
    pub background: Rgb,
    /// Title, labels and tick labels.
    pub text: Rgb,
    /// Axis lines and ticks.
    pub axis: Rgb,
    /// Horizontal grid lines at the score ticks.
    pub gridline: Rgb,
    /// The score line.
    pub score: Rgb,
    /// Bands of unique segments (warm).
    pub unique: Rgb,
    /// Bands of common segments (cool).
    pub common: Rgb,
    /// Bands of neutral segments (grey).
    pub neutral: Rgb,
}

impl Default for PlotColors {
    fn default() -> PlotColors {
        PlotColors {
            background: Rgb::new(0xff, 0xff, 0xff),
            text: Rgb::new(0x1a, 0x1a, 0x1a),
            axis: Rgb::new(0x40, 0x40, 0x40),
            gridline: Rgb::new(0xb0, 0xb0, 0xb0),
            score: Rgb::new(0x10, 0x10, 0x10),
            unique: Rgb::new(0xf7, 0xa8, 0x5c),
            common: Rgb::new(0x9c, 0xc8, 0xea),
            neutral: Rgb::new(0xe4, 0xe4, 0xe4),
        }
    }
}

/// How the timeline plot is drawn; see [`plot_timeline`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotConfig {
    /// Width of the picture, pixels (320..=8192).
    pub width: u32,
    /// Height of the picture, pixels (200..=4096).
    pub height: u32,
    /// Title; a line of statistics (frames, duration, motifs, segments) follows it.
    pub title: String,
    /// Text size: each pixel of the 8x8 font becomes `text_scale` x `text_scale` pixels (1..=4);
    /// the title is twice as large.
    pub text_scale: u32,
    /// Width of the score line, pixels (0.5..=10).
    pub line_width_px: f32,
    /// Colours.
    pub colors: PlotColors,
}

impl Default for PlotConfig {
    fn default() -> PlotConfig {
        PlotConfig {
            width: 1200,
            height: 420,
            title: "Uniqueness over time".into(),
            text_scale: 1,
            line_width_px: 1.5,
            colors: PlotColors::default(),
        }
    }
}

impl PlotConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), RenderError> {
        check_range("plot.width", self.width, 320, 8192)?;
        check_range("plot.height", self.height, 200, 4096)?;
        check_range("plot.text_scale", self.text_scale, 1, 4)?;
        check_range("plot.line_width_px", self.line_width_px, 0.5, 10.0)
    }
}

/// Colours of the motif strip, by motif id modulo 10 (Tableau 10).
const MOTIF_COLORS: [Rgb; 10] = [
    Rgb::new(0x4e, 0x79, 0xa7),
    Rgb::new(0xf2, 0x8e, 0x2b),
    Rgb::new(0xe1, 0x57, 0x59),
    Rgb::new(0x76, 0xb7, 0xb2),
    Rgb::new(0x59, 0xa1, 0x4f),
    Rgb::new(0xed, 0xc9, 0x48),
    Rgb::new(0xb0, 0x7a, 0xa1),
    Rgb::new(0xff, 0x9d, 0xa7),
    Rgb::new(0x9c, 0x75, 0x5f),
    Rgb::new(0xba, 0xb0, 0xac),
];

/// Where the parts of the plot go, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout {
    /// Left edge of the plot area.
    pub left: i32,
    /// Right edge (exclusive).
    pub right: i32,
    /// Top of the plot area.
    pub top: i32,
    /// Bottom (exclusive).
    pub bottom: i32,
    /// Top of the motif strip.
    pub strip_top: i32,
    /// Bottom of the motif strip (exclusive).
    pub strip_bottom: i32,
    /// Frames of the timeline.
    pub num_frames: usize,
    /// Lowest and highest score shown.
    pub score_range: (f64, f64),
}

impl Layout {
    fn new(config: &PlotConfig, timeline: &Timeline) -> Layout {
        let s = config.text_scale as i32;
        let line = text_height(config.text_scale) as i32;
        // Title (two lines high), statistics, a gap, the score axis title, a gap.
        let top = 10 * s + 2 * line + 6 * s + line + 10 * s + line + 6 * s;
        let left = 16 * s + text_width("-0.00", config.text_scale) as i32;
        let right = config.width as i32 - 16 * s;
        let strip_height = line + 6 * s;
        let below_strip = 6 * s + line + 6 * s + line + 8 * s;
        let strip_bottom = config.height as i32 - below_strip;
        let strip_top = strip_bottom - strip_height;
        let bottom = strip_top - 4 * s;
        let finite = timeline.scores.iter().filter(|v| v.is_finite()).map(|&v| f64::from(v));
        let (low, high) = finite.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let span = (high - low).max(1e-6);
        let score_range = (low - 0.05 * span, high + 0.08 * span);
        Layout {
            left,
            right,
            top,
            bottom,
            strip_top,
            strip_bottom,
            num_frames: timeline.num_frames,
            score_range,
        }
    }

    /// Pixel x of the start of `frame` (`num_frames` gives the right edge).
    pub(crate) fn x_of_frame(&self, frame: f64) -> f32 {
        let share = frame / self.num_frames as f64;
        (f64::from(self.left) + share * f64::from(self.right - self.left)) as f32
    }

    /// Pixel y of `score`.
    pub(crate) fn y_of_score(&self, score: f64) -> f32 {
        let (low, high) = self.score_range;
        let share = (score - low) / (high - low);
        (f64::from(self.bottom) - share * f64::from(self.bottom - self.top)) as f32
    }
}

/// Checks that the timeline's arrays and segments agree with its frame count.
fn check_timeline(timeline: &Timeline) -> Result<(), RenderError> {
    let bad = |reason: String| Err(RenderError::Timeline(reason));
    if timeline.num_frames == 0 {
        return bad("no frames to plot".into());
    }
    if !(timeline.fps.is_finite() && timeline.fps > 0.0) {
        return bad(format!("fps must be positive, got {}", timeline.fps));
    }
    for (what, len) in [("scores", timeline.scores.len()), ("motifs", timeline.motifs.len())] {
        if len != timeline.num_frames {
            return bad(format!("{what} has {len} entries for {} frames", timeline.num_frames));
        }
    }
    if let Some(s) = timeline
        .segments
        .iter()
        .find(|s| s.start_frame >= s.end_frame || s.end_frame > timeline.num_frames)
    {
        return bad(format!(
            "segment {}..{} is empty or beyond {} frames",
            s.start_frame, s.end_frame, timeline.num_frames
        ));
    }
    Ok(())
}

/// Draws `timeline` as a PNG of `config.width` x `config.height` pixels.
///
/// From top to bottom: the title and a line of statistics, a legend (unique / common / neutral
/// band colours and the score line); the plot area with one background band per segment,
/// coloured by its kind, its most frequent motif ids written at the band's top (`m12 m3`, as
/// many as fit), horizontal grid lines at the score ticks and the per-frame uniqueness score
/// (the frame's largest word score; standardized units, so 0 is the clip's average word) drawn
/// at each frame's centre time; the motif strip, per-frame motif ids coloured by id (Tableau
/// 10, id modulo 10) with each run's id written where it fits; the time axis in seconds.
/// Non-finite scores leave gaps in the line.
///
/// Errors when the config is invalid or the timeline has no frames or inconsistent arrays.
pub fn plot_timeline(timeline: &Timeline, config: &PlotConfig) -> Result<Vec<u8>, RenderError> {
    config.validate()?;
    check_timeline(timeline)?;
    let colors = &config.colors;
    let mut pixmap = new_pixmap(config.width, config.height, colors.background)?;
    let layout = Layout::new(config, timeline);
    draw_bands(&mut pixmap, timeline, &layout, config);
    draw_score_axis(&mut pixmap, &layout, config);
    draw_score(&mut pixmap, timeline, &layout, config);
    draw_motif_strip(&mut pixmap, timeline, &layout, config);
    draw_time_axis(&mut pixmap, timeline, &layout, config);
    draw_header(&mut pixmap, timeline, config);
    pixmap
        .encode_png()
        .map_err(|error| RenderError::Encode { format: "PNG", message: error.to_string() })
}

/// The band colour of a segment kind.
fn band_color(colors: &PlotColors, kind: SegmentLabel) -> Rgb {
    match kind {
        SegmentLabel::Unique => colors.unique,
        SegmentLabel::Common => colors.common,
        SegmentLabel::Neutral => colors.neutral,
    }
}

/// Segment bands with their motif ids.
fn draw_bands(pixmap: &mut Pixmap, timeline: &Timeline, layout: &Layout, config: &PlotConfig) {
    let s = config.text_scale as i32;
    for segment in &timeline.segments {
        let x0 = layout.x_of_frame(segment.start_frame as f64).round() as i32;
        let x1 = layout.x_of_frame(segment.end_frame as f64).round() as i32;
        let color = band_color(&config.colors, segment.kind);
        fill_box(pixmap, x0, layout.top, (x1 - x0).max(1), layout.bottom - layout.top, color);
        let mut text = String::new();
        for motif in &segment.motifs {
            let candidate =
                if text.is_empty() { format!("m{motif}") } else { format!("{text} m{motif}") };
            if text_width(&candidate, config.text_scale) as i32 + 4 * s > x1 - x0 {
                break;
            }
            text = candidate;
        }
        if !text.is_empty() {
            let x = x0 + (x1 - x0 - text_width(&text, config.text_scale) as i32) / 2;
            draw_text(pixmap, x, layout.top + 4 * s, &text, config.text_scale, config.colors.text);
        }
    }
}

/// Score grid lines, tick labels, the zero line and the axis title.
fn draw_score_axis(pixmap: &mut Pixmap, layout: &Layout, config: &PlotConfig) {
    let colors = &config.colors;
    let (s, scale) = (config.text_scale as i32, config.text_scale);
    let line = text_height(scale) as i32;
    let (low, high) = layout.score_range;
    let (values, step) = ticks(low, high, 5);
    for value in values {
        let y = layout.y_of_score(value).round() as i32;
        let is_zero = value.abs() < step * 1e-6;
        let color = if is_zero { colors.axis } else { colors.gridline };
        dashed_line(pixmap, layout.left, layout.right, y, if is_zero { 0 } else { 3 * s }, color);
        fill_box(pixmap, layout.left - 4 * s, y, 4 * s, 1, colors.axis);
        let label = format_tick(value, step);
        let x = layout.left - 6 * s - text_width(&label, scale) as i32;
        draw_text(pixmap, x, y - line / 2, &label, scale, colors.text);
    }
    fill_box(pixmap, layout.left - 1, layout.top, 1, layout.bottom - layout.top, colors.axis);
    draw_text(
        pixmap,
        layout.left,
        layout.top - line - 4 * s,
        "uniqueness score",
        scale,
        colors.text,
    );
}

/// A horizontal 1-pixel line from `x0` to `x1` at `y`, dashed with `dash`-pixel dashes (solid
/// for 0).
fn dashed_line(pixmap: &mut Pixmap, x0: i32, x1: i32, y: i32, dash: i32, color: Rgb) {
    if dash == 0 {
        fill_box(pixmap, x0, y, x1 - x0, 1, color);
        return;
    }
    let mut x = x0;
    while x < x1 {
        fill_box(pixmap, x, y, dash.min(x1 - x), 1, color);
        x += 2 * dash;
    }
}

/// The score polyline, broken at non-finite values.
fn draw_score(pixmap: &mut Pixmap, timeline: &Timeline, layout: &Layout, config: &PlotConfig) {
    let mut path = PathBuilder::new();
    let mut pen_down = false;
    for (frame, &score) in timeline.scores.iter().enumerate() {
        if !score.is_finite() {
            pen_down = false;
            continue;
        }
        let (x, y) = (layout.x_of_frame(frame as f64 + 0.5), layout.y_of_score(f64::from(score)));
        if pen_down {
            path.line_to(x, y);
        } else {
            path.move_to(x, y);
            // A lone finite value still shows as a dot.
            path.line_to(x + 0.01, y);
            pen_down = true;
        }
    }
    if let Some(path) = path.finish() {
        let stroke = Stroke {
            width: config.line_width_px,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(
            &path,
            &config.colors.score.paint(),
            &stroke,
            Transform::identity(),
            None,
        );
    }
}

/// Per-frame motifs as coloured runs with their ids.
fn draw_motif_strip(
    pixmap: &mut Pixmap,
    timeline: &Timeline,
    layout: &Layout,
    config: &PlotConfig,
) {
    let (s, scale) = (config.text_scale as i32, config.text_scale);
    let height = layout.strip_bottom - layout.strip_top;
    let mut start = 0;
    while start < timeline.num_frames {
        let motif = timeline.motifs[start];
        let end = (start..timeline.num_frames)
            .find(|&f| timeline.motifs[f] != motif)
            .unwrap_or(timeline.num_frames);
        let x0 = layout.x_of_frame(start as f64).round() as i32;
        let x1 = layout.x_of_frame(end as f64).round() as i32;
        let color = MOTIF_COLORS[motif as usize % MOTIF_COLORS.len()];
        fill_box(pixmap, x0, layout.strip_top, (x1 - x0).max(1), height, color);
        let label = motif.to_string();
        let width = text_width(&label, scale) as i32;
        if width + 6 * s <= x1 - x0 {
            let luminance = 0.299 * f64::from(color.r)
                + 0.587 * f64::from(color.g)
                + 0.114 * f64::from(color.b);
            let ink = if luminance > 150.0 { Rgb::new(0, 0, 0) } else { Rgb::new(255, 255, 255) };
            let y = layout.strip_top + (height - text_height(scale) as i32) / 2;
            draw_text(pixmap, x0 + (x1 - x0 - width) / 2, y, &label, scale, ink);
        }
        start = end;
    }
    let label = "motif";
    let x = layout.left - 6 * s - text_width(label, scale) as i32;
    let y = layout.strip_top + (height - text_height(scale) as i32) / 2;
    draw_text(pixmap, x, y, label, scale, config.colors.text);
}

/// Time ticks in seconds under the strip, with labels and the axis title.
fn draw_time_axis(pixmap: &mut Pixmap, timeline: &Timeline, layout: &Layout, config: &PlotConfig) {
    let colors = &config.colors;
    let (s, scale) = (config.text_scale as i32, config.text_scale);
    let duration = timeline.num_frames as f64 / timeline.fps;
    let target = ((layout.right - layout.left) / (60 * s)).clamp(2, 20) as usize;
    let (values, step) = ticks(0.0, duration, target);
    fill_box(pixmap, layout.left, layout.bottom, layout.right - layout.left, 1, colors.axis);
    for value in values {
        let x = layout.x_of_frame(value * timeline.fps).round() as i32;
        fill_box(pixmap, x, layout.bottom, 1, 3 * s, colors.axis);
        fill_box(pixmap, x, layout.strip_bottom, 1, 4 * s, colors.axis);
        let label = format_tick(value, step);
        let x = x - text_width(&label, scale) as i32 / 2;
        draw_text(pixmap, x, layout.strip_bottom + 6 * s, &label, scale, colors.text);
    }
    let title = "time (s)";
    let x = (layout.left + layout.right - text_width(title, scale) as i32) / 2;
    let y = layout.strip_bottom + 12 * s + text_height(scale) as i32;
    draw_text(pixmap, x, y, title, scale, colors.text);
}

/// Title, statistics and legend.
fn draw_header(pixmap: &mut Pixmap, timeline: &Timeline, config: &PlotConfig) {
    let colors = &config.colors;
    let (s, scale) = (config.text_scale as i32, config.text_scale);
    let line = text_height(scale) as i32;
    let x = 16 * s;
    draw_text(pixmap, x, 10 * s, &config.title, 2 * scale, colors.text);
    let count = |kind| timeline.segments_of(kind).count();
    let stats = format!(
        "{} frames, {:.1} s at {} fps; {} motifs; segments: {} unique, {} common, {} neutral",
        timeline.num_frames,
        timeline.num_frames as f64 / timeline.fps,
        format_tick(timeline.fps, if timeline.fps.fract() == 0.0 { 1.0 } else { 0.01 }),
        timeline.num_motifs,
        count(SegmentLabel::Unique),
        count(SegmentLabel::Common),
        count(SegmentLabel::Neutral),
    );
    draw_text(pixmap, x, 10 * s + 2 * line + 6 * s, &stats, scale, colors.text);
    // Legend, right-aligned on the title line.
    let entries = [
        ("unique", Some(colors.unique)),
        ("common", Some(colors.common)),
        ("neutral", Some(colors.neutral)),
        ("score", None),
    ];
    let swatch = 2 * line;
    let gap = 6 * s;
    let width: i32 = entries
        .iter()
        .map(|(label, _)| swatch + gap + text_width(label, scale) as i32 + 3 * gap)
        .sum();
    let mut x = config.width as i32 - 16 * s - width;
    let y = 10 * s;
    for (label, fill) in entries {
        match fill {
            Some(color) => {
                fill_box(pixmap, x, y, swatch, 2 * line, colors.axis);
                fill_box(pixmap, x + 1, y + 1, swatch - 2, 2 * line - 2, color);
            }
            None => fill_box(pixmap, x, y + line - s, swatch, 2 * s, colors.score),
        }
        x = draw_text(pixmap, x + swatch + gap, y + line / 2, label, scale, colors.text) + 3 * gap;
    }
}

#[cfg(test)]
mod tests;
