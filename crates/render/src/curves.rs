//! Curves over steps as a PNG: one panel per named series stacked top to bottom, each with its
//! own value axis (series such as training losses differ in scale and sign), a shared step axis
//! and a title. Used for the loss curves of `mosum train`.

use tiny_skia::{LineCap, LineJoin, PathBuilder, Stroke, Transform};

use crate::color::Rgb;
use crate::error::RenderError;
use crate::scene::new_pixmap;
use crate::text::{draw_text, fill_box, text_height, text_width};
use crate::ticks::{format_tick, ticks};

/// One named series: `(x, y)` points in drawing order; non-finite values leave gaps.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The name written on the panel.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

/// Draws `curves` as a PNG of `width` x (about `panel_height` per curve) pixels, with `title`
/// at the top and `x_label` under the shared x axis.
///
/// Errors when there is no curve, a size is below 64 pixels, or no point is finite.
pub fn plot_curves(
    title: &str,
    x_label: &str,
    curves: &[Curve],
    width: u32,
    panel_height: u32,
) -> Result<Vec<u8>, RenderError> {
    if curves.is_empty() {
        return Err(RenderError::Config { field: "curves", reason: "no curve to draw".into() });
    }
    if width < 64 || panel_height < 64 {
        return Err(RenderError::Config {
            field: "curves.size",
            reason: format!(
                "width and panel height must be at least 64, got {width} x {panel_height}"
            ),
        });
    }
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let xs: Vec<f64> =
        curves.iter().flat_map(|c| c.points.iter().filter(finite).map(|p| p.0)).collect();
    let (Some(x_low), Some(x_high)) =
        (xs.iter().copied().reduce(f64::min), xs.iter().copied().reduce(f64::max))
    else {
        return Err(RenderError::Config { field: "curves", reason: "no finite point".into() });
    };
    let x_high = if x_high > x_low { x_high } else { x_low + 1.0 };
    let (background, axis, text, line) = (
        Rgb::new(255, 255, 255),
        Rgb::new(90, 90, 90),
        Rgb::new(30, 30, 30),
        Rgb::new(31, 119, 180),
    );
    let grid = Rgb::new(225, 225, 225);
    let scale = 1;
    let glyph = text_height(scale) as i32;
    let (left, right) = (72, width as i32 - 16);
    let header = 2 * glyph + 12;
    let footer = 3 * glyph + 8;
    let height = header as u32 + panel_height * curves.len() as u32 + footer as u32;
    let mut pixmap = new_pixmap(width, height, background)?;
    draw_text(&mut pixmap, left, 6, title, scale, text);
    let x_of = |x: f64| left as f64 + (x - x_low) / (x_high - x_low) * (right - left) as f64;
    for (index, curve) in curves.iter().enumerate() {
        let top = header + index as i32 * panel_height as i32 + glyph + 4;
        let bottom = header + (index as i32 + 1) * panel_height as i32 - 6;
        let values: Vec<f64> = curve.points.iter().filter(finite).map(|p| p.1).collect();
        let low = values.iter().copied().reduce(f64::min).unwrap_or(0.0);
        let high = values.iter().copied().reduce(f64::max).unwrap_or(1.0);
        let (low, high) = if high > low { (low, high) } else { (low - 0.5, high + 0.5) };
        let y_of = |y: f64| bottom as f64 - (y - low) / (high - low) * (bottom - top) as f64;
        let (tick_values, step) = ticks(low, high, 3);
        for value in tick_values {
            let y = y_of(value).round() as i32;
            fill_box(&mut pixmap, left, y, right - left, 1, grid);
            let label = format_tick(value, step);
            let x = left - 6 - text_width(&label, scale) as i32;
            draw_text(&mut pixmap, x, y - glyph / 2, &label, scale, text);
        }
        fill_box(&mut pixmap, left - 1, top, 1, bottom - top, axis);
        fill_box(&mut pixmap, left, bottom, right - left, 1, axis);
        draw_text(&mut pixmap, left + 4, top - glyph - 2, &curve.name, scale, text);
        let mut path = PathBuilder::new();
        let mut pen_down = false;
        for &(x, y) in &curve.points {
            if !(x.is_finite() && y.is_finite()) {
                pen_down = false;
                continue;
            }
            let (px, py) = (x_of(x) as f32, y_of(y) as f32);
            if pen_down {
                path.line_to(px, py);
            } else {
                path.move_to(px, py);
                path.line_to(px + 0.01, py);
                pen_down = true;
            }
        }
        if let Some(path) = path.finish() {
            let stroke = Stroke {
                width: 1.5,
                line_cap: LineCap::Round,
                line_join: LineJoin::Round,
                ..Stroke::default()
            };
            pixmap.stroke_path(&path, &line.paint(), &stroke, Transform::identity(), None);
        }
    }
    let axis_y = height as i32 - footer + 2;
    let (tick_values, step) = ticks(x_low, x_high, 6);
    for value in tick_values {
        let x = x_of(value).round() as i32;
        fill_box(&mut pixmap, x, axis_y - 4, 1, 4, axis);
        let label = format_tick(value, step);
        draw_text(
            &mut pixmap,
            x - text_width(&label, scale) as i32 / 2,
            axis_y + 2,
            &label,
            scale,
            text,
        );
    }
    let label_x = (left + right) / 2 - text_width(x_label, scale) as i32 / 2;
    draw_text(&mut pixmap, label_x, axis_y + glyph + 6, x_label, scale, text);
    pixmap
        .encode_png()
        .map_err(|error| RenderError::Encode { format: "PNG", message: error.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_per_curve_set_and_rejects_nothing_to_draw() {
        let curves = vec![
            Curve {
                name: "rec".into(),
                points: (0..50).map(|i| (i as f64, 1.0 / (1.0 + i as f64))).collect(),
            },
            Curve { name: "adv".into(), points: vec![(0.0, -1.0), (10.0, f64::NAN), (20.0, 2.0)] },
        ];
        let png = plot_curves("losses", "step", &curves, 400, 100).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(plot_curves("x", "step", &[], 400, 100).is_err());
        let empty = vec![Curve { name: "n".into(), points: vec![(f64::NAN, 1.0)] }];
        assert!(plot_curves("x", "step", &empty, 400, 100).is_err());
    }
}
