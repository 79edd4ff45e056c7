//! A procedural studio environment (docs/model.md §5.12): `vitrum gen
//! environment` writes it, and `[environment] generate = "studio"` uses it
//! without a file.

use crate::scene::EnvImage;

/// The width of the built-in studio (its height is half).
pub const DEFAULT_WIDTH: u32 = 512;

/// The studio at `width x height` texels.
pub fn studio(width: u32, height: u32) -> EnvImage {
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        let v = (f64::from(y) + 0.5) / f64::from(height);
        for _ in 0..width {
            let g = (1.0 - v) as f32;
            texels.push([g, g, g]);
        }
    }
    EnvImage {
        width,
        height,
        texels,
    }
}
