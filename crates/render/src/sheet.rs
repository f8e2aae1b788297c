//! Contact sheet: a PNG of evenly spaced frames of each clip, one row per clip, each cell
//! labelled with its frame number.

use mosum_motion::Motion;

use crate::camera::{Extent, Screen, View};
use crate::config::RenderConfig;
use crate::error::RenderError;
use crate::figure::{draw_figure, draw_grid};
use crate::scene::{Scene, blit, check_motions, new_pixmap, spread_frames, truncate};
use crate::text::{draw_text, fill_box};

/// Renders a contact sheet of `motions` (label, clip) as a PNG: one row per clip, `columns`
/// cells per row (1..=64), `config.width` x `config.height` pixels each.
///
/// Row `r` shows frames `round(i * (n - 1) / (columns - 1))` of clip `r` for `i` in
/// `0..columns` (fewer cells when the clip has fewer frames). Each cell is centred on that
/// frame's root, projected to the floor, so travelling clips stay in view (the floor grid moves
/// under them); all cells share one scale in body heights. The first cell of a row carries the
/// clip's label; every cell carries `frame i` (0-based) and its time in seconds.
///
/// Errors as [`render_gif`](crate::render_gif) does, and for `columns` out of range.
pub fn render_sheet(
    motions: &[(&str, &Motion)],
    columns: usize,
    config: &RenderConfig,
) -> Result<Vec<u8>, RenderError> {
    config.validate()?;
    if !(1..=64).contains(&columns) {
        return Err(RenderError::config("columns", format!("must be in 1..=64, got {columns}")));
    }
    check_motions(motions)?;
    let mut rows = Vec::with_capacity(motions.len());
    for (label, motion) in motions {
        let scene = Scene::new(label, motion, spread_frames(motion.num_frames(), columns))?;
        let view = View::new(&config.camera, &scene.body, scene.facing, scene.mean_floor_point());
        rows.push((scene, view, motion.frame_time_secs()));
    }
    let extent = rows
        .iter()
        .map(|(scene, view, _)| scene.extent(view, |k| scene.floor_below(scene.root(k))))
        .fold(Extent::EMPTY, Extent::union);
    let band = f64::from(config.text_band_px());
    let height = f64::from(config.height);
    let screen = Screen::fit(extent, config.width, band, height - band, config.camera.margin);
    let (width_px, height_px) =
        (config.width as u64 * columns as u64, config.height as u64 * rows.len() as u64);
    if width_px > 16_384 || height_px > 16_384 {
        return Err(RenderError::TooLarge { width: width_px, height: height_px });
    }
    let colors = &config.colors;
    let mut canvas = new_pixmap(width_px as u32, height_px as u32, colors.background)?;
    let mut cell = new_pixmap(config.width, config.height, colors.background)?;
    let pad = 3 * config.text_scale as i32;
    let (w, h) = (config.width as i32, config.height as i32);
    for (row, (scene, view, frame_time)) in rows.iter().enumerate() {
        for (k, &frame) in scene.frames.iter().enumerate() {
            cell.fill(colors.background.skia(1.0));
            let view = view.with_origin(scene.floor_below(scene.root(k)));
            draw_grid(&mut cell, scene, &view, &screen, config);
            draw_figure(&mut cell, scene, k, &view, &screen, config);
            if k == 0 {
                let label = truncate(&scene.label, config.chars_per_panel());
                draw_text(&mut cell, pad, pad, &label, config.text_scale, colors.text);
            }
            let caption = format!("frame {frame}  {:.2} s", frame as f64 * frame_time);
            let caption_y = h - config.text_band_px() as i32 + pad;
            draw_text(&mut cell, pad, caption_y, &caption, config.text_scale, colors.text);
            // Separators on the right and bottom edges.
            fill_box(&mut cell, w - 1, 0, 1, h, colors.grid);
            fill_box(&mut cell, 0, h - 1, w, 1, colors.grid);
            blit(&mut canvas, &cell, k as u32 * config.width, row as u32 * config.height);
        }
    }
    canvas
        .encode_png()
        .map_err(|error| RenderError::Encode { format: "PNG", message: error.to_string() })
}
