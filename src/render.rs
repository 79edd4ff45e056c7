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

/// Per-pixel extras of a render, row-major like the image.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PixelData {
    /// Mean of the pixel's unclamped samples, linear RGB (for `.exr` output).
    pub hdr: Vec<[f32; 3]>,
    /// Rays traced for the pixel, of every kind.
    pub rays: Vec<u32>,
    /// The deepest generation any of the pixel's rays reached.
    pub deepest: Vec<u8>,
}

impl PixelData {
    /// Zeroed extras for `n` pixels.
    pub(crate) fn with_len(n: usize) -> Self {
        Self {
            hdr: vec![[0.0; 3]; n],
            rays: vec![0; n],
            deepest: vec![0; n],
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
