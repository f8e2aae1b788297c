//! GIF encoding of RGBA frames on one fixed palette (the background, and ramps from it to each
//! drawing colour, which covers anti-aliased edges), with each frame after the first reduced to
//! the rectangle of changed pixels and unchanged pixels transparent.

use std::collections::HashMap;

use crate::color::Rgb;
use crate::error::RenderError;

/// Palette index reserved for "unchanged since the previous frame".
const TRANSPARENT: u8 = 255;

/// A palette of at most 255 colours (index 255 is transparent) with a nearest-colour cache.
#[derive(Debug)]
pub(crate) struct Palette {
    colors: Vec<[u8; 3]>,
    cache: HashMap<[u8; 3], u8>,
}

impl Palette {
    /// The background, then for each distinct other colour a ramp of mixes from the background
    /// to it (as many steps as fit in 254 entries, at most 64).
    pub(crate) fn ramps(background: Rgb, colors: &[Rgb]) -> Palette {
        let mut keys: Vec<Rgb> = Vec::new();
        for &color in colors {
            if color != background && !keys.contains(&color) {
                keys.push(color);
            }
        }
        let steps = (254 / keys.len().max(1)).min(64);
        let mut entries = vec![background.to_array()];
        for key in &keys {
            for step in 1..=steps {
                entries.push(background.mix(*key, step as f64 / steps as f64).to_array());
            }
        }
        Palette { colors: entries, cache: HashMap::new() }
    }

    /// Index of the palette colour nearest to `rgb` (squared RGB distance), cached.
    fn index(&mut self, rgb: [u8; 3]) -> u8 {
        if let Some(&index) = self.cache.get(&rgb) {
            return index;
        }
        let distance = |c: &[u8; 3]| -> i32 {
            (0..3).map(|i| (i32::from(c[i]) - i32::from(rgb[i])).pow(2)).sum()
        };
        let index = (0..self.colors.len()).min_by_key(|&i| distance(&self.colors[i])).unwrap_or(0);
        self.cache.insert(rgb, index as u8);
        index as u8
    }

    /// The 256-entry `[r, g, b, ...]` table (unused entries and the transparent one black).
    fn table(&self) -> Vec<u8> {
        let mut table = vec![0u8; 256 * 3];
        for (i, color) in self.colors.iter().enumerate() {
            table[3 * i..3 * i + 3].copy_from_slice(color);
        }
        table
    }
}

/// An animated GIF being written, looping forever.
pub(crate) struct GifWriter {
    encoder: gif::Encoder<Vec<u8>>,
    palette: Palette,
    width: usize,
    height: usize,
    previous: Vec<u8>,
    frames: usize,
}

impl std::fmt::Debug for GifWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("width", &self.width)
            .field("frames", &self.frames)
            .finish()
    }
}

fn encode_error(error: gif::EncodingError) -> RenderError {
    RenderError::Encode { format: "GIF", message: error.to_string() }
}

impl GifWriter {
    /// Starts a GIF of `width` x `height` pixels (each at most 65535).
    pub(crate) fn new(width: u32, height: u32, palette: Palette) -> Result<GifWriter, RenderError> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            return Err(RenderError::TooLarge { width: width.into(), height: height.into() });
        };
        let mut encoder =
            gif::Encoder::new(Vec::new(), w, h, &palette.table()).map_err(encode_error)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(encode_error)?;
        Ok(GifWriter {
            encoder,
            palette,
            width: width as usize,
            height: height as usize,
            previous: Vec::new(),
            frames: 0,
        })
    }

    /// Appends a frame: `rgba` is (height, width, 4) opaque RGBA, shown for `delay_cs`
    /// centiseconds.
    pub(crate) fn push(&mut self, rgba: &[u8], delay_cs: u16) -> Result<(), RenderError> {
        debug_assert_eq!(rgba.len(), self.width * self.height * 4);
        let (left, top, width, height) = if self.previous.is_empty() {
            (0, 0, self.width, self.height)
        } else {
            self.changed_rectangle(rgba)
        };
        let mut indices = Vec::with_capacity(width * height);
        let mut last: Option<([u8; 3], u8)> = None;
        for y in top..top + height {
            let row = (y * self.width + left) * 4;
            for x in 0..width {
                let at = row + 4 * x;
                let pixel = &rgba[at..at + 4];
                if !self.previous.is_empty() && pixel == &self.previous[at..at + 4] {
                    indices.push(TRANSPARENT);
                    continue;
                }
                let rgb = [pixel[0], pixel[1], pixel[2]];
                let index = match last {
                    Some((color, index)) if color == rgb => index,
                    _ => self.palette.index(rgb),
                };
                last = Some((rgb, index));
                indices.push(index);
            }
        }
        let frame = gif::Frame {
            delay: delay_cs,
            dispose: gif::DisposalMethod::Keep,
            transparent: Some(TRANSPARENT),
            left: left as u16,
            top: top as u16,
            width: width as u16,
            height: height as u16,
            buffer: std::borrow::Cow::Owned(indices),
            ..gif::Frame::default()
        };
        self.encoder.write_frame(&frame).map_err(encode_error)?;
        self.previous.clear();
        self.previous.extend_from_slice(rgba);
        self.frames += 1;
        Ok(())
    }

    /// `(left, top, width, height)` of the pixels that differ from the previous frame; a single
    /// pixel when none do.
    fn changed_rectangle(&self, rgba: &[u8]) -> (usize, usize, usize, usize) {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        let row_bytes = self.width * 4;
        for y in 0..self.height {
            let row = &rgba[y * row_bytes..(y + 1) * row_bytes];
            let old = &self.previous[y * row_bytes..(y + 1) * row_bytes];
            if row == old {
                continue;
            }
            let first = (0..self.width).find(|&x| row[4 * x..4 * x + 4] != old[4 * x..4 * x + 4]);
            let last =
                (0..self.width).rev().find(|&x| row[4 * x..4 * x + 4] != old[4 * x..4 * x + 4]);
            if let (Some(first), Some(last)) = (first, last) {
                (x0, x1, y0, y1) = (x0.min(first), x1.max(last), y0.min(y), y1.max(y));
            }
        }
        if x0 == usize::MAX { (0, 0, 1, 1) } else { (x0, y0, x1 - x0 + 1, y1 - y0 + 1) }
    }

    /// The finished GIF's bytes.
    pub(crate) fn finish(self) -> Result<Vec<u8>, RenderError> {
        self.encoder.into_inner().map_err(encode_error)
    }
}

/// Delays in centiseconds of `count` frames `step_secs` apart, rounded so that their running
/// sum stays within half a centisecond of the true time, each at least 2 (players show shorter
/// delays as 10).
pub(crate) fn delays_cs(count: usize, step_secs: f64) -> Vec<u16> {
    let at = |k: usize| (k as f64 * step_secs * 100.0).round() as i64;
    (0..count).map(|k| (at(k + 1) - at(k)).clamp(2, i64::from(u16::MAX)) as u16).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_average_to_the_frame_rate() {
        let delays = delays_cs(30, 1.0 / 30.0);
        assert_eq!(delays.iter().map(|&d| u32::from(d)).sum::<u32>(), 100);
        assert!(delays.iter().all(|&d| d == 3 || d == 4));
        assert_eq!(delays_cs(3, 0.001), vec![2, 2, 2]);
    }

    #[test]
    fn palette_maps_ramp_colours_exactly_and_others_nearby() {
        let background = Rgb::new(250, 250, 250);
        let red = Rgb::new(200, 0, 0);
        let mut palette = Palette::ramps(background, &[red, red, background]);
        assert_eq!(palette.colors.len(), 1 + 64);
        assert_eq!(palette.index(background.to_array()), 0);
        let index = palette.index(red.to_array());
        assert_eq!(palette.colors[index as usize], red.to_array());
        let near = palette.index([201, 2, 1]);
        assert_eq!(near, index);
    }
}
