//! What the comparison reads: an 8-bit [`Image`] or a linear float image
//! (OpenEXR), seen through one trait so that both meet the same metrics, and
//! a NaN or infinite pixel — which only a float file can hold — is seen.

use std::borrow::Cow;
use std::path::Path;

use image::ImageFormat;

use super::Image;
use crate::Error;

/// Linear RGB floats, row-major from the top-left; 1.0 is full scale (255 in
/// an [`Image`]). Values may lie outside [0, 1] or be NaN or infinite.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatImage {
    pub width: u32,
    pub height: u32,
    /// `width * height` pixels.
    pub rgb: Vec<[f32; 3]>,
}

/// An image file as the comparison reads it: floats stay floats, so that a
/// non-finite pixel survives loading instead of being clamped away.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyImage {
    Rgb8(Image),
    Float(FloatImage),
}

/// Pixels the comparison can read. Implemented by [`Image`], [`FloatImage`]
/// and [`AnyImage`], so any two can be compared with each other.
pub trait Pixels {
    fn width(&self) -> u32;
    fn height(&self) -> u32;
    /// Channel `c` of pixel `i` (row-major) in 8-bit levels: exact integers
    /// for an [`Image`], `255 v` for a float image (so a one-level test reads
    /// the same on both without rounding noise on the 8-bit side).
    fn level(&self, i: usize, c: usize) -> f64;
    /// The 8-bit image a viewer is shown: an [`Image`] as it is, a float
    /// image quantised as the tracer quantises (clamp to [0, 1], then
    /// `floor(255 v + 0.5)`), with non-finite channels as 0.
    fn to_rgb8(&self) -> Cow<'_, [u8]>;
}

impl Pixels for Image {
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn level(&self, i: usize, c: usize) -> f64 {
        f64::from(self.rgb8[3 * i + c])
    }
    fn to_rgb8(&self) -> Cow<'_, [u8]> {
        Cow::Borrowed(&self.rgb8)
    }
}

impl Pixels for FloatImage {
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn level(&self, i: usize, c: usize) -> f64 {
        255.0 * f64::from(self.rgb[i][c])
    }
    fn to_rgb8(&self) -> Cow<'_, [u8]> {
        let quantise = |v: f32| {
            if v.is_finite() {
                (255.0 * f64::from(v).clamp(0.0, 1.0) + 0.5).floor() as u8
            } else {
                0
            }
        };
        Cow::Owned(self.rgb.iter().flatten().map(|&v| quantise(v)).collect())
    }
}

impl Pixels for AnyImage {
    fn width(&self) -> u32 {
        match self {
            Self::Rgb8(i) => i.width,
            Self::Float(f) => f.width,
        }
    }
    fn height(&self) -> u32 {
        match self {
            Self::Rgb8(i) => i.height,
            Self::Float(f) => f.height,
        }
    }
    fn level(&self, i: usize, c: usize) -> f64 {
        match self {
            Self::Rgb8(im) => im.level(i, c),
            Self::Float(f) => f.level(i, c),
        }
    }
    fn to_rgb8(&self) -> Cow<'_, [u8]> {
        match self {
            Self::Rgb8(i) => i.to_rgb8(),
            Self::Float(f) => f.to_rgb8(),
        }
    }
}

impl AnyImage {
    /// Reads an image file: `.exr` as linear floats (alpha dropped, NaN and
    /// infinities kept), anything else as RGB8 like [`Image::load`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        if ImageFormat::from_path(path).ok() != Some(ImageFormat::OpenExr) {
            return Image::load(path).map(Self::Rgb8);
        }
        let img = image::open(path).map_err(|e| Error::Input {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let rgb = img.to_rgb32f();
        Ok(Self::Float(FloatImage {
            width: rgb.width(),
            height: rgb.height(),
            rgb: rgb.pixels().map(|p| p.0).collect(),
        }))
    }
}

/// An image seen in the other colour space (docs/model.md §5.9): each
/// channel's value decoded from sRGB to linear (`to_linear`) or encoded from
/// linear to sRGB (clamped to [0, 1] first), so that a linear and an sRGB
/// image of one render compare as equals.
pub struct Converted<'a, P: Pixels + ?Sized> {
    pub image: &'a P,
    pub to_linear: bool,
}

impl<P: Pixels + ?Sized> Pixels for Converted<'_, P> {
    fn width(&self) -> u32 {
        self.image.width()
    }
    fn height(&self) -> u32 {
        self.image.height()
    }
    fn level(&self, i: usize, c: usize) -> f64 {
        let v = self.image.level(i, c) / 255.0;
        if !v.is_finite() {
            return 255.0 * v;
        }
        let v = if self.to_linear {
            let v = v.clamp(0.0, 1.0);
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        } else {
            crate::scene::Encoding::Srgb.apply(v.clamp(0.0, 1.0))
        };
        255.0 * v
    }
    fn to_rgb8(&self) -> Cow<'_, [u8]> {
        let n = self.width() as usize * self.height() as usize;
        Cow::Owned(
            (0..3 * n)
                .map(|k| {
                    let v = self.level(k / 3, k % 3);
                    if v.is_finite() {
                        (v.clamp(0.0, 255.0) + 0.5).floor() as u8
                    } else {
                        0
                    }
                })
                .collect(),
        )
    }
}
