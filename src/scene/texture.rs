//! Textures: a procedural checker or an image file, looked up by (u, v)
//! with repeat (docs/model.md §8: nearest texel, texel/255, no gamma).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DVec2, DVec3};

/// Texture files larger than this many texels are refused before decoding.
pub const MAX_TEXELS: u64 = 1 << 26;

/// Decoded texels of an image texture, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureImage {
    pub width: u32,
    pub height: u32,
    /// RGB8 texels, row-major from the top-left.
    pub texels: Vec<[u8; 3]>,
}

/// A material's texture.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    Checker {
        colors: [DVec3; 2],
        repeat: DVec2,
    },
    Image {
        path: PathBuf,
        image: Arc<TextureImage>,
        repeat: DVec2,
    },
}

/// The kinds of texture, in the order of their GPU codes (`TEXTURE_*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureKind {
    Checker,
    Image,
}

impl TextureKind {
    pub const ALL: [TextureKind; 2] = [TextureKind::Checker, TextureKind::Image];

    /// The kind's code on the GPU: its index in [`TextureKind::ALL`].
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            TextureKind::Checker => "checker",
            TextureKind::Image => "image",
        }
    }
}

impl Texture {
    pub fn kind(&self) -> TextureKind {
        match self {
            Texture::Checker { .. } => TextureKind::Checker,
            Texture::Image { .. } => TextureKind::Image,
        }
    }

    pub fn repeat(&self) -> DVec2 {
        match self {
            Texture::Checker { repeat, .. } | Texture::Image { repeat, .. } => *repeat,
        }
    }

    /// The colour at texture coordinates `uv`.
    pub fn color_at(&self, uv: DVec2) -> DVec3 {
        match self {
            Texture::Checker { colors, repeat } => {
                let cell = (uv.x * repeat.x).floor() + (uv.y * repeat.y).floor();
                // `rem_euclid` keeps negative cells in the same parity pattern.
                if cell.rem_euclid(2.0) == 0.0 {
                    colors[0]
                } else {
                    colors[1]
                }
            }
            Texture::Image { image, repeat, .. } => {
                let fu = fract(uv.x * repeat.x);
                let fv = fract(uv.y * repeat.y);
                let (w, h) = (image.width, image.height);
                let x = ((fu * f64::from(w)).floor() as u32).min(w - 1);
                let y = (((1.0 - fv) * f64::from(h)).floor() as u32).min(h - 1);
                let t = image.texels[(y * w + x) as usize];
                DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])) / 255.0
            }
        }
    }
}

/// `x - floor(x)`, in [0, 1).
fn fract(x: f64) -> f64 {
    let f = x - x.floor();
    if f >= 1.0 { 0.0 } else { f }
}

/// Loads an image file as RGB8, refusing absurd sizes before decoding.
pub(crate) fn load_image(path: &Path) -> Result<TextureImage, String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open texture file {}: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read texture file {}: {e}", path.display()))?;
    if reader.format().is_none() {
        return Err(format!(
            "texture file {} is not an image vitrum can read (PNG, BMP, JPEG, PPM, TGA)",
            path.display()
        ));
    }
    let (w, h) = reader.into_dimensions().map_err(|e| {
        format!(
            "cannot decode texture file {}: {}",
            path.display(),
            crate::error::escaped(&e.to_string(), 200)
        )
    })?;
    if w == 0 || h == 0 || u64::from(w) * u64::from(h) > MAX_TEXELS {
        return Err(format!(
            "texture file {} is {w}x{h}: textures must be non-empty and at most {MAX_TEXELS} texels",
            path.display()
        ));
    }
    let img = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| format!("cannot read texture file {}: {e}", path.display()))?
        .decode()
        .map_err(|e| {
            format!(
                "cannot decode texture file {}: {}",
                path.display(),
                crate::error::escaped(&e.to_string(), 200)
            )
        })?
        .to_rgb8();
    let texels = img.pixels().map(|p| p.0).collect();
    Ok(TextureImage {
        width: w,
        height: h,
        texels,
    })
}
