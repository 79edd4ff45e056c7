//! What a render produces, whichever backend made it: the image, the rays
//! it cost and, when asked for, per-pixel extras.

use crate::image::Image;

/// Rays traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub primary: u64,
    pub secondary: u64,
    pub shadow: u64,
    /// The deepest generation any traced ray reached (0 = primary only).
    pub deepest: u32,
}

impl RayCounts {
    pub fn total(&self) -> u64 {
        self.primary + self.secondary + self.shadow
    }

    pub fn add(&mut self, o: &RayCounts) {
        self.primary += o.primary;
        self.secondary += o.secondary;
        self.shadow += o.shadow;
        self.deepest = self.deepest.max(o.deepest);
    }
}

/// What a render reports as it goes: pixels finished since the last report
/// (a CPU band or a GPU tile) and the rays they took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tick {
    pub pixels: u64,
    pub rays: u64,
}

/// A render's progress callback.
pub type Progress<'a> = &'a (dyn Fn(Tick) + Sync);

/// A rectangle of the image, in pixels from its top left: what a render of
/// part of the image traces (`--region`, `--tile K/N`). Its pixels are
/// those of the full render, to the byte: every pixel's rays depend only on
/// its position in the whole image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Region {
    /// The whole `width x height` image.
    pub fn full(width: u32, height: u32) -> Self {
        Self {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    /// Band `k` (1-based) of `n` horizontal bands of equal height, as near
    /// as whole rows allow: rows `floor((k-1) H / n)` up to `floor(k H / n)`.
    /// `None` unless `1 <= k <= n <= height`.
    pub fn band(k: u32, n: u32, width: u32, height: u32) -> Option<Self> {
        if k == 0 || k > n || n > height {
            return None;
        }
        let row = |i: u32| (u64::from(i) * u64::from(height) / u64::from(n)) as u32;
        let (y0, y1) = (row(k - 1), row(k));
        Some(Self {
            x: 0,
            y: y0,
            width,
            height: y1 - y0,
        })
    }

    /// Whether the region is non-empty and lies inside a `width x height`
    /// image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.width > 0
            && self.height > 0
            && u64::from(self.x) + u64::from(self.width) <= u64::from(width)
            && u64::from(self.y) + u64::from(self.height) <= u64::from(height)
    }

    /// Pixels in the region.
    pub fn pixels(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }
}

/// Adaptive antialiasing's first pass covers the region and one pixel
/// around it (within the image), so that a pixel on the region's edge is
/// judged against the same neighbours as in the whole image.
pub fn adaptive_pass_region(region: Region, width: u32, height: u32) -> Region {
    let x = region.x.saturating_sub(1);
    let y = region.y.saturating_sub(1);
    let x1 = (region.x + region.width + 1).min(width);
    let y1 = (region.y + region.height + 1).min(height);
    Region {
        x,
        y,
        width: x1 - x,
        height: y1 - y,
    }
}

/// The pixels of a first pass (RGB8, `w x h`) that adaptive antialiasing
/// supersamples (docs/model.md §5.8): those whose colour differs from a
/// 4-neighbour's by more than `threshold`, the difference being
/// `(|dr| + |dg| + |db|) / 255` of the 8-bit values. Both pixels of a
/// differing pair are marked, so the rule does not depend on scan order.
pub fn adaptive_marks(rgb8: &[u8], w: u32, h: u32, threshold: f64) -> Vec<bool> {
    let (w, h) = (w as usize, h as usize);
    let mut marks = vec![false; w * h];
    let differ = |a: usize, b: usize| {
        let d: u32 = (0..3)
            .map(|c| u32::from(rgb8[a * 3 + c].abs_diff(rgb8[b * 3 + c])))
            .sum();
        f64::from(d) / 255.0 > threshold
    };
    for y in 0..h {
        for x in 0..w {
            let at = y * w + x;
            if x + 1 < w && differ(at, at + 1) {
                marks[at] = true;
                marks[at + 1] = true;
            }
            if y + 1 < h && differ(at, at + w) {
                marks[at] = true;
                marks[at + w] = true;
            }
        }
    }
    marks
}

/// A first pass's pixels and data for a target region, and its marked
/// pixels as (index in the region, x, y) in the image.
pub(crate) type AdaptiveStart = (Vec<u8>, PixelData, Vec<(usize, u32, u32)>);

/// The start of adaptive antialiasing's second pass, the same on both
/// backends: the first pass over `pass` (one sample a pixel, with its
/// pixel data) marked by `threshold`, `target`'s pixels and data copied
/// from it, and its marked pixels listed as (index in `target`, x, y).
pub(crate) fn adaptive_start(
    threshold: f64,
    pass: Region,
    target: Region,
    first: &[u8],
    first_data: &PixelData,
) -> Result<AdaptiveStart, crate::Error> {
    let marks = adaptive_marks(first, pass.width, pass.height, threshold);
    let (w, h) = (target.width as usize, target.height as usize);
    let mut pixels = crate::image::blank_rgb8(target.width, target.height)?;
    let mut data = PixelData::with_len(w * h);
    let mut marked = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let (px, py) = (target.x as usize + x, target.y as usize + y);
            let src = (py - pass.y as usize) * pass.width as usize + (px - pass.x as usize);
            let dst = y * w + x;
            pixels[dst * 3..dst * 3 + 3].copy_from_slice(&first[src * 3..src * 3 + 3]);
            data.hdr[dst] = first_data.hdr[src];
            data.rays[dst] = first_data.rays[src];
            data.deepest[dst] = first_data.deepest[src];
            data.samples[dst] = first_data.samples[src];
            if marks[src] {
                marked.push((dst, px as u32, py as u32));
            }
        }
    }
    Ok((pixels, data, marked))
}

/// Per-pixel extras of a render, row-major like the image.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PixelData {
    /// Mean of the pixel's unclamped samples, linear RGB (for `.exr` output).
    pub hdr: Vec<[f32; 3]>,
    /// Rays traced for the pixel, of every kind.
    pub rays: Vec<u32>,
    /// The deepest generation any of the pixel's rays reached.
    pub deepest: Vec<u8>,
    /// Samples traced for the pixel (the grid's, or 1 for an adaptive
    /// render's unmarked pixels).
    pub samples: Vec<u16>,
}

impl PixelData {
    /// Zeroed extras for `n` pixels.
    pub(crate) fn with_len(n: usize) -> Self {
        Self {
            hdr: vec![[0.0; 3]; n],
            rays: vec![0; n],
            deepest: vec![0; n],
            samples: vec![0; n],
        }
    }
}

/// What a render produced and what it cost.
#[derive(Clone, Debug)]
pub struct Render {
    pub image: Image,
    pub rays: RayCounts,
    /// Seconds spent rendering, set-up excluded.
    pub seconds: f64,
    /// Seconds spent before the first ray: the GPU's adapter, shader
    /// compilation and upload; the CPU's thread pool.
    pub setup_seconds: f64,
    /// Present when the options asked for it.
    pub pixels: Option<PixelData>,
}

impl Render {
    /// Million rays (primary + secondary + shadow) per second.
    pub fn mrays_per_second(&self) -> f64 {
        self.rays.total() as f64 / self.seconds.max(1e-9) / 1e6
    }
}
