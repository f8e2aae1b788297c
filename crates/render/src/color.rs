//! Colours: an opaque sRGB triple, written `"#rrggbb"` in configs, with conversions to
//! tiny-skia's colour types.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// An opaque sRGB colour, 8 bits per channel; serialized as `"#rrggbb"`.
///
/// ```
/// use mosum_render::Rgb;
/// let orange: Rgb = "#e76f51".parse().unwrap();
/// assert_eq!(orange, Rgb::new(0xe7, 0x6f, 0x51));
/// assert_eq!(orange.to_string(), "#e76f51");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Rgb {
    /// Red, 0..=255.
    pub r: u8,
    /// Green, 0..=255.
    pub g: u8,
    /// Blue, 0..=255.
    pub b: u8,
}

impl Rgb {
    /// A colour from its channels.
    pub const fn new(r: u8, g: u8, b: u8) -> Rgb {
        Rgb { r, g, b }
    }

    /// The colour `t` of the way from `self` to `other` (t in 0..=1), per channel, rounded.
    pub fn mix(self, other: Rgb, t: f64) -> Rgb {
        let t = t.clamp(0.0, 1.0);
        let channel =
            |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
        Rgb::new(channel(self.r, other.r), channel(self.g, other.g), channel(self.b, other.b))
    }

    /// The tiny-skia colour with alpha `alpha` (0..=1).
    pub(crate) fn skia(self, alpha: f32) -> tiny_skia::Color {
        tiny_skia::Color::from_rgba8(self.r, self.g, self.b, (alpha.clamp(0.0, 1.0) * 255.0) as u8)
    }

    /// A solid anti-aliased paint of this colour.
    pub(crate) fn paint(self) -> tiny_skia::Paint<'static> {
        let mut paint = tiny_skia::Paint::default();
        paint.set_color(self.skia(1.0));
        paint.anti_alias = true;
        paint
    }

    /// The colour as `[r, g, b]`.
    pub fn to_array(self) -> [u8; 3] {
        [self.r, self.g, self.b]
    }
}

/// Why a string is not a `"#rrggbb"` colour.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("expected a colour as \"#rrggbb\", got {0:?}")]
pub struct ParseRgbError(String);

impl FromStr for Rgb {
    type Err = ParseRgbError;
    fn from_str(text: &str) -> Result<Rgb, ParseRgbError> {
        let bad = || ParseRgbError(text.to_string());
        let hex = text.strip_prefix('#').ok_or_else(bad)?;
        if hex.len() != 6 || !hex.is_ascii() {
            return Err(bad());
        }
        let channel = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
        Ok(Rgb::new(channel(0)?, channel(2)?, channel(4)?))
    }
}

impl TryFrom<String> for Rgb {
    type Error = ParseRgbError;
    fn try_from(text: String) -> Result<Rgb, ParseRgbError> {
        text.parse()
    }
}

impl From<Rgb> for String {
    fn from(color: Rgb) -> String {
        color.to_string()
    }
}

impl fmt::Display for Rgb {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_hex_and_rejects_garbage() {
        let color: Rgb = "#0A1b2C".parse().unwrap();
        assert_eq!(color, Rgb::new(10, 27, 44));
        assert_eq!(color.to_string(), "#0a1b2c");
        for bad in ["0a1b2c", "#0a1b2", "#0a1b2cc", "#zz1b2c", "#é1b2c"] {
            assert!(bad.parse::<Rgb>().is_err(), "{bad}");
        }
        let json = serde_json::to_string(&color).unwrap();
        assert_eq!(json, "\"#0a1b2c\"");
        assert_eq!(serde_json::from_str::<Rgb>(&json).unwrap(), color);
    }

    #[test]
    fn mix_goes_from_one_colour_to_the_other() {
        let (black, white) = (Rgb::new(0, 0, 0), Rgb::new(255, 255, 255));
        assert_eq!(black.mix(white, 0.0), black);
        assert_eq!(black.mix(white, 1.0), white);
        assert_eq!(black.mix(white, 0.5), Rgb::new(128, 128, 128));
    }
}
