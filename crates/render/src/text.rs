//! Text on a pixmap with the public-domain 8x8 bitmap font of the `font8x8` crate: each glyph is
//! 8 x 8 cells, each cell `scale` x `scale` pixels; ASCII only (other characters draw as `?`).

use font8x8::legacy::BASIC_LEGACY;
use tiny_skia::Pixmap;

use crate::color::Rgb;

/// Side of one glyph cell grid, in font pixels.
pub(crate) const GLYPH_SIZE: u32 = 8;

/// Width in pixels of `text` drawn at `scale`.
pub(crate) fn text_width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * GLYPH_SIZE * scale
}

/// Height in pixels of one line at `scale`.
pub(crate) fn text_height(scale: u32) -> u32 {
    GLYPH_SIZE * scale
}

/// Draws `text` with its top-left corner at pixel `(x, y)`, opaque, clipped to the pixmap.
/// Returns the x just past the last glyph.
pub(crate) fn draw_text(
    pixmap: &mut Pixmap,
    x: i32,
    y: i32,
    text: &str,
    scale: u32,
    color: Rgb,
) -> i32 {
    let scale = scale.max(1) as i32;
    let (width, height) = (pixmap.width() as i32, pixmap.height() as i32);
    let rgba = [color.r, color.g, color.b, 255];
    let data = pixmap.data_mut();
    let mut left = x;
    for c in text.chars() {
        let code = if c.is_ascii() { c as usize } else { '?' as usize };
        let glyph = BASIC_LEGACY[code];
        for (row, bits) in glyph.iter().enumerate() {
            for column in 0..GLYPH_SIZE as i32 {
                if bits & (1 << column) == 0 {
                    continue;
                }
                let px = left + column * scale;
                let py = y + row as i32 * scale;
                for dy in 0..scale {
                    let yy = py + dy;
                    if !(0..height).contains(&yy) {
                        continue;
                    }
                    for dx in 0..scale {
                        let xx = px + dx;
                        if (0..width).contains(&xx) {
                            let index = 4 * (yy * width + xx) as usize;
                            data[index..index + 4].copy_from_slice(&rgba);
                        }
                    }
                }
            }
        }
        left += GLYPH_SIZE as i32 * scale;
    }
    left
}

/// Fills the pixel rectangle `[x, x + width) x [y, y + height)` with an opaque colour, clipped.
pub(crate) fn fill_box(pixmap: &mut Pixmap, x: i32, y: i32, width: i32, height: i32, color: Rgb) {
    let (pw, ph) = (pixmap.width() as i32, pixmap.height() as i32);
    let (x0, x1) = (x.clamp(0, pw), (x + width).clamp(0, pw));
    let (y0, y1) = (y.clamp(0, ph), (y + height).clamp(0, ph));
    let rgba = [color.r, color.g, color.b, 255];
    let data = pixmap.data_mut();
    for yy in y0..y1 {
        for xx in x0..x1 {
            let index = 4 * (yy * pw + xx) as usize;
            data[index..index + 4].copy_from_slice(&rgba);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_sets_pixels_inside_its_box_only() {
        let mut pixmap = Pixmap::new(64, 32).unwrap();
        let end = draw_text(&mut pixmap, 4, 4, "Hi", 2, Rgb::new(255, 0, 0));
        assert_eq!(end, 4 + 32);
        let mut inside = 0;
        for y in 0..32 {
            for x in 0..64 {
                let pixel = pixmap.pixel(x, y).unwrap();
                if pixel.alpha() > 0 {
                    assert!((4..36).contains(&x) && (4..20).contains(&y), "({x}, {y})");
                    inside += 1;
                }
            }
        }
        assert!(inside > 20, "{inside} pixels set");
        // Clipped at the edges without panicking.
        draw_text(&mut pixmap, -10, 28, "clipped é", 3, Rgb::new(0, 0, 0));
        assert_eq!(text_width("abc", 2), 48);
    }
}
