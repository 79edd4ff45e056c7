//! Reading and writing environment images: Radiance .hdr and OpenEXR,
//! equirectangular, linear RGB (docs/model.md §5.12).

use crate::error::escaped;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Seek, Write};
use std::path::Path;

use image::{ExtendedColorType, ImageDecoder, ImageEncoder, ImageFormat};

use super::EnvImage;

/// Environment files larger than this many texels are refused before
/// decoding (the limit textures have: 2^26, 768 MiB of f32 RGB).
pub const MAX_TEXELS: u64 = super::texture::MAX_TEXELS;

/// The format `path`'s extension names (case-insensitive), or an error that
/// names the file and the extensions accepted.
fn format_of(path: &Path) -> Result<ImageFormat, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("hdr") {
        Ok(ImageFormat::Hdr)
    } else if ext.eq_ignore_ascii_case("exr") {
        Ok(ImageFormat::OpenExr)
    } else {
        Err(format!(
            "environment file {} is neither .hdr (Radiance) nor .exr (OpenEXR)",
            path.display()
        ))
    }
}

/// The first texel, as `(x, y, rgb)`, that is not finite and non-negative.
fn first_bad_texel(image: &EnvImage) -> Option<(u32, u32, [f32; 3])> {
    let i = image
        .texels
        .iter()
        .position(|t| t.iter().any(|c| !(c.is_finite() && *c >= 0.0)))?;
    let w = image.width as usize;
    Some(((i % w) as u32, (i / w) as u32, image.texels[i]))
}

/// Reads an equirectangular environment from a .hdr or .exr file (chosen
/// by the extension). Alpha is dropped; every texel must be finite and
/// non-negative.
pub fn read_environment(path: &Path) -> Result<EnvImage, String> {
    let format = format_of(path)?;
    let file = File::open(path)
        .map_err(|e| format!("cannot open environment file {}: {e}", path.display()))?;
    decode(path, BufReader::new(file), format)
}

impl EnvImage {
    /// An environment from the bytes of a file named `name` (its extension
    /// chooses .hdr or .exr), as [`read_environment`] reads the file: the
    /// same checks and errors, naming `name`.
    pub fn from_bytes(name: &Path, bytes: &[u8]) -> Result<EnvImage, String> {
        decode(name, std::io::Cursor::new(bytes), format_of(name)?)
    }
}

/// The signature each format's files start with, and its name.
fn signature(format: ImageFormat) -> (&'static [u8], &'static str) {
    match format {
        // "#?RADIANCE" or "#?RGBE": the image crate accepts either.
        ImageFormat::Hdr => (b"#?", "Radiance HDR"),
        _ => (b"\x76\x2f\x31\x01", "OpenEXR"),
    }
}

/// Decodes `file` (named `path`) as `format`.
fn decode<R: BufRead + Seek>(
    path: &Path,
    mut file: R,
    format: ImageFormat,
) -> Result<EnvImage, String> {
    let name = path.display();
    let (magic, kind) = signature(format);
    let head = file
        .fill_buf()
        .map_err(|e| format!("cannot read environment file {name}: {e}"))?;
    if !head.starts_with(magic) {
        let start: String = head.iter().take(8).map(|b| format!("{b:02x}")).collect();
        return Err(if head.is_empty() {
            format!("environment file {name} is empty: it is not {kind}")
        } else {
            format!(
                "environment file {name} is not {kind} (it starts with bytes {start}, not {})",
                magic.iter().map(|b| format!("{b:02x}")).collect::<String>()
            )
        });
    }
    let decode_error = |e: image::ImageError| match &e {
        image::ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            format!("environment file {name} is truncated: its {kind} data ends early")
        }
        // The OpenEXR decoder's word for an offset past the end of the file.
        image::ImageError::Decoding(d) if d.to_string().contains("missing bytes") => {
            format!("environment file {name} is truncated: its {kind} data ends early")
        }
        // The decoders quote the file's bytes (a header line): escaped, cut short.
        _ => format!(
            "cannot decode environment file {name} as {kind}: {}",
            escaped(&e.to_string(), 200)
        ),
    };
    let mut reader = image::ImageReader::with_format(file, format);
    // The size is checked below against MAX_TEXELS, from the header, and
    // the default 512 MiB allocation cap would refuse sizes under it.
    reader.no_limits();
    // Both decoders read only the header here.
    let decoder = reader.into_decoder().map_err(decode_error)?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 || u64::from(width) * u64::from(height) > MAX_TEXELS {
        return Err(format!(
            "environment file {name} is {width}x{height}: environments must be non-empty and at most {MAX_TEXELS} texels"
        ));
    }
    let rgb = image::DynamicImage::from_decoder(decoder)
        .map_err(decode_error)?
        .into_rgb32f();
    let image = EnvImage {
        width,
        height,
        texels: rgb.pixels().map(|p| p.0).collect(),
    };
    if let Some((x, y, t)) = first_bad_texel(&image) {
        return Err(format!(
            "environment file {name} has texel ({x}, {y}) = {t:?}: radiance must be finite and non-negative"
        ));
    }
    Ok(image)
}

/// Encodes `image` into `path` as the extension says (.hdr or .exr),
/// directly, with errors that do not name the file: the step that
/// [`write_environment`] wraps, for callers that write atomically themselves.
pub fn encode_environment(path: &Path, image: &EnvImage) -> Result<(), String> {
    let format = format_of(path)?;
    let (width, height) = (image.width, image.height);
    if width == 0 || height == 0 || image.texels.len() != width as usize * height as usize {
        return Err(format!(
            "an environment of {}x{} texels cannot hold {}",
            image.width,
            image.height,
            image.texels.len()
        ));
    }
    if let Some((x, y, t)) = first_bad_texel(image) {
        return Err(format!(
            "texel ({x}, {y}) = {t:?}: radiance must be finite and non-negative"
        ));
    }
    let mut w = BufWriter::new(File::create(path).map_err(|e| e.to_string())?);
    let bytes: &[u8] = bytemuck::cast_slice(&image.texels);
    let encoded = match format {
        ImageFormat::Hdr => image::codecs::hdr::HdrEncoder::new(&mut w).write_image(
            bytes,
            width,
            height,
            ExtendedColorType::Rgb32F,
        ),
        _ => image::codecs::openexr::OpenExrEncoder::new(&mut w).write_image(
            bytes,
            width,
            height,
            ExtendedColorType::Rgb32F,
        ),
    };
    encoded.map_err(|e| e.to_string())?;
    w.flush().map_err(|e| e.to_string())
}

/// Writes `image` to `path` as .hdr or .exr (by the extension), through a
/// temporary file renamed into place, so a failure leaves no partial file
/// and an existing one untouched.
pub fn write_environment(path: &Path, image: &EnvImage) -> Result<(), String> {
    // Checked here too, so the message names `path` and not the temporary.
    format_of(path)?;
    crate::io::write_atomically(path, |tmp| encode_environment(tmp, image))
        .map_err(|e| e.to_string())
}
