//! The rendered image: 8-bit linear RGB, saved atomically in the format the
//! file extension names.

mod compare;
mod float;
mod heat;
mod output;
mod zoom;

use std::path::Path;

use image::{ExtendedColorType, ImageFormat};

pub use compare::{
    BAD_LEVELS, Difference, Exceeded, Limit, NON_FINITE_COLOR, Thresholds, difference, flip_map,
    flip_per_pixel, heat_map,
};
pub use float::{AnyImage, Converted, FloatImage, Pixels};
pub use heat::{false_color, ramp};
pub use output::{Formats, check_output, check_writable, is_animated, refuse_overwrite};
pub use zoom::{MAX_SCALE, Window, window, zoom};

use crate::Error;

/// An RGB8 image, row-major from the top-left; values are linear (no gamma).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// `width * height * 3` bytes.
    pub rgb8: Vec<u8>,
}

/// Output formats by extension: those `image` writes without loss of RGB8.
const WRITABLE: &[ImageFormat] = &[
    ImageFormat::Png,
    ImageFormat::Bmp,
    ImageFormat::Pnm,
    ImageFormat::Tga,
    ImageFormat::Jpeg,
];

/// The extensions of [`WRITABLE`], for messages.
pub const WRITABLE_EXTENSIONS: &str = ".png, .bmp, .ppm, .tga or .jpg";

/// The 8-bit format a path's extension asks for, or a clear error.
pub fn output_format(path: &Path) -> Result<ImageFormat, Error> {
    let format = ImageFormat::from_path(path)
        .ok()
        .filter(|f| WRITABLE.contains(f));
    format.ok_or_else(|| Error::Output {
        path: path.to_path_buf(),
        message: format!("unsupported image extension (use {WRITABLE_EXTENSIONS})"),
    })
}

impl Image {
    pub fn from_rgb8(width: u32, height: u32, rgb8: Vec<u8>) -> Self {
        debug_assert_eq!(rgb8.len(), width as usize * height as usize * 3);
        Self {
            width,
            height,
            rgb8,
        }
    }

    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb8[i], self.rgb8[i + 1], self.rgb8[i + 2]]
    }

    /// Reads an image file as RGB8.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let img = image::open(path).map_err(|e| Error::Input {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let rgb = img.to_rgb8();
        Ok(Self::from_rgb8(rgb.width(), rgb.height(), rgb.into_raw()))
    }

    /// Writes the image in the format of the path's extension. The bytes go
    /// to a temporary file in the same folder first and are renamed into
    /// place, so a failed write never leaves a partial file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), Error> {
        let path = path.as_ref();
        let format = output_format(path)?;
        crate::io::write_atomically(path, |tmp| {
            self.write_to(tmp, format).map_err(|e| e.to_string())
        })
    }
}

/// The PNG text chunk that records which encoding an image's bytes are in
/// (docs/model.md §5.9): `linear` or `srgb`.
pub const ENCODING_KEYWORD: &str = "vitrum-encoding";

/// The colour space an image file's values are in, and how that is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// 8-bit values of the linear intensity (vitrum's default encoding).
    Linear,
    /// 8-bit sRGB-encoded values.
    Srgb,
    /// Linear floats (OpenEXR).
    LinearFloat,
    /// A PNG or other file that does not say (vitrum's own before it
    /// recorded its encoding, or another program's): compared as stored.
    Untagged,
}

impl Space {
    pub fn name(self) -> &'static str {
        match self {
            Space::Linear => "linear",
            Space::Srgb => "sRGB",
            Space::LinearFloat => "linear (float)",
            Space::Untagged => "untagged",
        }
    }

    /// Whether the values are known to be linear intensities (`None`: not known).
    pub fn is_linear(self) -> Option<bool> {
        match self {
            Space::Srgb => Some(false),
            Space::Untagged => None,
            _ => Some(true),
        }
    }
}

/// The colour space of an image file: an `.exr` holds linear floats; a PNG
/// that vitrum wrote says in its `vitrum-encoding` text chunk (or an `sRGB`
/// chunk says sRGB); anything else is untagged. The second value says which
/// of these decided.
pub fn space_of(path: &Path) -> (Space, &'static str) {
    if is_exr(path) {
        return (Space::LinearFloat, "OpenEXR");
    }
    let Ok(file) = std::fs::File::open(path) else {
        return (Space::Untagged, "no tag");
    };
    let Ok(reader) = png::Decoder::new(std::io::BufReader::new(file)).read_info() else {
        return (Space::Untagged, "not a PNG");
    };
    let info = reader.info();
    let tag = info
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == ENCODING_KEYWORD)
        .map(|t| t.text.as_str());
    match tag {
        Some("linear") => (Space::Linear, "vitrum-encoding chunk"),
        Some("srgb") => (Space::Srgb, "vitrum-encoding chunk"),
        _ if info.srgb.is_some() => (Space::Srgb, "sRGB chunk"),
        _ => (Space::Untagged, "no tag"),
    }
}

impl Image {
    /// As [`Image::save`], recording in a PNG which encoding its bytes are
    /// in (a `vitrum-encoding` text chunk, plus the standard `sRGB` chunk
    /// for sRGB), so `vitrum compare` knows; other formats cannot say.
    pub fn save_encoded(
        &self,
        path: impl AsRef<Path>,
        encoding: crate::scene::Encoding,
    ) -> Result<(), Error> {
        let path = path.as_ref();
        if output_format(path)? != ImageFormat::Png {
            return self.save(path);
        }
        self.save_png(path, &[], encoding)
    }

    /// Writes the image as PNG with the text chunks `texts` and the
    /// `vitrum-encoding` chunk (plus `sRGB` for sRGB), atomically like
    /// [`Image::save`].
    pub(crate) fn save_png(
        &self,
        path: &Path,
        texts: &[(&str, String)],
        encoding: crate::scene::Encoding,
    ) -> Result<(), Error> {
        let srgb = encoding == crate::scene::Encoding::Srgb;
        crate::io::write_atomically(path, |tmp| {
            let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
            let mut w = std::io::BufWriter::new(file);
            let mut encoder = png::Encoder::new(&mut w, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            if srgb {
                encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            }
            let tag = if srgb { "srgb" } else { "linear" };
            for (keyword, text) in texts
                .iter()
                .map(|(k, t)| (*k, t.clone()))
                .chain([(ENCODING_KEYWORD, tag.to_string())])
            {
                encoder
                    .add_text_chunk(keyword.into(), text)
                    .map_err(|e| e.to_string())?;
            }
            let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
            writer
                .write_image_data(&self.rgb8)
                .map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())?;
            use std::io::Write;
            w.flush().map_err(|e| e.to_string())?;
            w.get_ref().sync_all().map_err(|e| e.to_string())
        })
    }

    fn write_to(&self, path: &Path, format: ImageFormat) -> image::ImageResult<()> {
        if format == ImageFormat::Pnm {
            // A binary PPM (P6); image's default PNM encoder would write PAM (P7).
            use image::ImageEncoder;
            use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
            // Encoded in memory, so a failed write is an error, not a lost flush.
            let mut bytes = Vec::new();
            PnmEncoder::new(&mut bytes)
                .with_subtype(PnmSubtype::Pixmap(SampleEncoding::Binary))
                .write_image(&self.rgb8, self.width, self.height, ExtendedColorType::Rgb8)?;
            return Ok(std::fs::write(path, bytes)?);
        }
        image::save_buffer_with_format(
            path,
            &self.rgb8,
            self.width,
            self.height,
            ExtendedColorType::Rgb8,
            format,
        )
    }
}

/// A black RGB8 buffer for a `width x height` image, or a clear error when
/// it cannot be allocated (refused up front, not a crash).
pub fn blank_rgb8(width: u32, height: u32) -> Result<Vec<u8>, Error> {
    let too_large = || Error::TooLarge { width, height };
    let len = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(3))
        .ok_or_else(too_large)?;
    let mut pixels = Vec::new();
    pixels.try_reserve_exact(len).map_err(|_| too_large())?;
    pixels.resize(len, 0u8);
    Ok(pixels)
}

/// Writes linear float RGB (`width * height` pixels) as OpenEXR, atomically
/// like [`Image::save`]; the path must end in `.exr`.
pub fn save_exr(
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
    rgb: &[[f32; 3]],
) -> Result<(), Error> {
    let path = path.as_ref();
    if ImageFormat::from_path(path).ok() != Some(ImageFormat::OpenExr) {
        return Err(Error::Output {
            path: path.to_path_buf(),
            message: "HDR output must have the .exr extension".into(),
        });
    }
    let floats: &[f32] = bytemuck::cast_slice(rgb);
    crate::io::write_atomically(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            bytemuck::cast_slice(floats),
            width,
            height,
            ExtendedColorType::Rgb32F,
            ImageFormat::OpenExr,
        )
        .map_err(|e| e.to_string())
    })
}

/// Whether a path asks for HDR (OpenEXR) output.
pub fn is_exr(path: &Path) -> bool {
    ImageFormat::from_path(path).ok() == Some(ImageFormat::OpenExr)
}
