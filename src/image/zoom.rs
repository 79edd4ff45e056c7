//! Crop and magnify with nearest neighbour, for looking at edges and diff
//! images up close: every source pixel becomes a `scale` x `scale` block, so
//! nothing is blurred or invented.

use super::Image;
use crate::Error;
use crate::scene::MAX_SIZE;

/// The largest magnification [`zoom`] takes.
pub const MAX_SCALE: u32 = 16;

/// A rectangle of source pixels, `x..x + width` by `y..y + height`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

fn setting(key: &str, message: String) -> Error {
    Error::Setting {
        key: key.into(),
        message,
    }
}

/// The `size` x `size` window centred on `at` (its top-left pixel at
/// `at - size / 2`), moved inward where it would cross a border and cut to
/// the image where the image is smaller, so it always holds real pixels.
pub fn window(image: &Image, at: (u32, u32), size: u32) -> Result<Window, Error> {
    if size == 0 {
        return Err(setting("size", "must be at least 1".into()));
    }
    let (x, y) = at;
    if x >= image.width || y >= image.height {
        return Err(setting(
            "at",
            format!(
                "({x}, {y}) is outside the {}x{} image",
                image.width, image.height
            ),
        ));
    }
    let span = |centre: u32, extent: u32| {
        let len = size.min(extent);
        (centre.saturating_sub(size / 2).min(extent - len), len)
    };
    let ((x0, width), (y0, height)) = (span(x, image.width), span(y, image.height));
    Ok(Window {
        x: x0,
        y: y0,
        width,
        height,
    })
}

/// The [`window`] around `at`, each pixel repeated `scale` times across and
/// down (`scale` in 1..=16).
pub fn zoom(image: &Image, at: (u32, u32), size: u32, scale: u32) -> Result<Image, Error> {
    if !(1..=MAX_SCALE).contains(&scale) {
        return Err(setting(
            "scale",
            format!("must be in 1..={MAX_SCALE}, got {scale}"),
        ));
    }
    let w = window(image, at, size)?;
    // u64, so that even a window of a huge image cannot overflow.
    let (out_w, out_h) = (
        u64::from(w.width) * u64::from(scale),
        u64::from(w.height) * u64::from(scale),
    );
    if out_w.max(out_h) > u64::from(MAX_SIZE) {
        return Err(setting(
            "size",
            format!(
                "the zoomed image would be {out_w}x{out_h}, over {MAX_SIZE} pixels a side: \
                 take a smaller size or scale"
            ),
        ));
    }
    let (out_w, out_h) = (out_w as u32, out_h as u32);
    let mut rgb8 = Vec::with_capacity(out_w as usize * out_h as usize * 3);
    for oy in 0..out_h {
        for ox in 0..out_w {
            rgb8.extend(image.pixel(w.x + ox / scale, w.y + oy / scale));
        }
    }
    Ok(Image::from_rgb8(out_w, out_h, rgb8))
}
