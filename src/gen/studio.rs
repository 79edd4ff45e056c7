//! A procedural studio environment (docs/model.md §5.12): `vitrum gen
//! environment` writes it, and `[environment] generate = "studio"` uses it
//! without a file. This makes the texels; `scene::EnvImage::studio` wraps
//! them as the scene's image type, so this module needs nothing of scene.
//!
//! The studio is an analytic function of direction ([`radiance`]): a dark
//! floor below the horizon, a grey backdrop above it and three softboxes,
//! flat rectangles one unit from the origin facing it, with soft edges.
//! Azimuths run from +x towards +y (counter-clockwise seen from above, as
//! the camera's orbit `azimuth`), so for the built-in scenes' camera at
//! azimuth -90 (on -y, looking along +y, +x to its right):
//!
//! - **key**: a large warm box front-left and high (azimuth -135, elevation
//!   40), radiance 9 at its centre;
//! - **fill**: a tall neutral box to the front-right (azimuth -30,
//!   elevation 15), radiance 5;
//! - **rim**: a narrow tall strip behind, a little left of the view axis
//!   (azimuth 105, elevation 15), radiance 7, which the glass shows as
//!   bright edge strips.
//!
//! Each texel is the mean of a 4x4 grid of samples of [`radiance`], so the
//! edges are anti-aliased and bilinear lookups smooth.

use glam::DVec3;
use rayon::prelude::*;

/// The width of the built-in studio (its height is half).
pub const DEFAULT_WIDTH: u32 = 512;

/// Samples per texel along each axis.
const SUPERSAMPLE: u32 = 4;

/// Half the width of a softbox's soft edge, in the units of its half sizes
/// (the tangent of the angle from its centre): about 1.1 degrees.
const EDGE: f64 = 0.02;

/// A rectangular light one unit from the origin, facing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Softbox {
    pub name: &'static str,
    /// Degrees from +x towards +y.
    pub azimuth: f64,
    /// Degrees above the horizon.
    pub elevation: f64,
    /// Half its width (horizontal) and height, as tangents of the angles
    /// they subtend from its centre seen from the origin.
    pub half_width: f64,
    pub half_height: f64,
    /// Radiance at its centre; it falls by up to 15 % towards the edges.
    pub radiance: [f64; 3],
}

/// The studio's lights (see the module's documentation).
pub const SOFTBOXES: [Softbox; 3] = [
    Softbox {
        name: "key",
        azimuth: -135.0,
        elevation: 40.0,
        half_width: 0.45,
        half_height: 0.3,
        radiance: [9.0, 8.6, 7.9],
    },
    Softbox {
        name: "fill",
        azimuth: -30.0,
        elevation: 15.0,
        half_width: 0.22,
        half_height: 0.45,
        radiance: [4.8, 4.9, 5.0],
    },
    Softbox {
        name: "rim",
        azimuth: 105.0,
        elevation: 15.0,
        half_width: 0.07,
        half_height: 0.6,
        radiance: [7.0, 7.0, 7.0],
    },
];

impl Softbox {
    /// The unit direction from the origin to its centre.
    pub fn direction(&self) -> DVec3 {
        let (a, e) = (self.azimuth.to_radians(), self.elevation.to_radians());
        DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
    }

    /// Its radiance seen along unit direction `d`: zero outside it.
    fn radiance(&self, d: DVec3) -> DVec3 {
        let c = self.direction();
        let k = d.dot(c);
        if k <= 0.0 {
            return DVec3::ZERO;
        }
        // Where `d` meets the box's plane, in its horizontal and up axes.
        let a = self.azimuth.to_radians();
        let across = DVec3::new(-a.sin(), a.cos(), 0.0);
        let up = c.cross(across);
        let p = d / k;
        let (s, t) = (
            p.dot(across) / self.half_width,
            p.dot(up) / self.half_height,
        );
        let mask = soft_inside(s.abs(), self.half_width) * soft_inside(t.abs(), self.half_height);
        if mask == 0.0 {
            return DVec3::ZERO;
        }
        // A softbox's diffuser is a little brighter in the middle.
        let falloff = 1.0 - 0.075 * (s * s + t * t).min(2.0);
        DVec3::from_array(self.radiance) * (mask * falloff)
    }
}

/// 1 well inside a box's edge at `r` (in half sizes), 0 well outside,
/// smooth across `EDGE` either side.
fn soft_inside(r: f64, half: f64) -> f64 {
    smoothstep(-EDGE, EDGE, (1.0 - r) * half)
}

fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The floor and backdrop along unit direction `d`: 0.05 straight down,
/// 0.1 at the horizon, 0.36 just above it and 0.22 straight up, the floor
/// and backdrop blended across 2.3 degrees either side of the horizon.
fn surroundings(d: DVec3) -> f64 {
    let z = d.z.clamp(-1.0, 1.0);
    let below = 1.0 + z.min(0.0);
    let floor = 0.05 + 0.05 * below * below;
    let above = 1.0 - z.max(0.0);
    let backdrop = 0.22 + 0.14 * above * above;
    let blend = smoothstep(-0.04, 0.04, z);
    floor + (backdrop - floor) * blend
}

/// The studio's radiance along unit direction `d`, before texel averaging.
pub fn radiance(d: DVec3) -> DVec3 {
    SOFTBOXES
        .iter()
        .fold(DVec3::splat(surroundings(d)), |sum, b| sum + b.radiance(d))
}

/// The studio's texels at `width x height` (2:1 for an undistorted
/// equirectangular image), row-major with row 0 the top (+z), as
/// `scene::EnvImage` holds them; the same texels on every machine and
/// thread count.
///
/// # Panics
/// If `width` or `height` is 0.
pub fn texels(width: u32, height: u32) -> Vec<[f32; 3]> {
    assert!(width > 0 && height > 0, "a studio needs texels");
    let n = SUPERSAMPLE;
    // Sample positions, inverting the lookup of
    // `Environment::texel_coords`: azimuth (1/2 - u) 2π, polar angle v π.
    let sub = |i: u32, size: u32| (f64::from(i) + 0.5) / f64::from(size * n);
    let columns: Vec<(f64, f64)> = (0..width * n)
        .map(|i| ((0.5 - sub(i, width)) * std::f64::consts::TAU).sin_cos())
        .collect();
    let mut texels = vec![[0.0f32; 3]; width as usize * height as usize];
    texels
        .par_chunks_mut(width as usize)
        .enumerate()
        .for_each(|(y, row)| {
            let rows: Vec<(f64, f64)> = (0..n)
                .map(|j| (sub(y as u32 * n + j, height) * std::f64::consts::PI).sin_cos())
                .collect();
            for (x, texel) in row.iter_mut().enumerate() {
                let mut sum = DVec3::ZERO;
                for &(sin_t, cos_t) in &rows {
                    for &(sin_p, cos_p) in &columns[x * n as usize..(x + 1) * n as usize] {
                        sum += radiance(DVec3::new(sin_t * cos_p, sin_t * sin_p, cos_t));
                    }
                }
                *texel = (sum / f64::from(n * n)).as_vec3().to_array();
            }
        });
    texels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softbox_centres_are_bright_and_the_floor_is_dark() {
        for b in SOFTBOXES {
            let r = radiance(b.direction());
            assert!(r.max_element() >= 4.5, "{}: {r}", b.name);
        }
        assert!((radiance(DVec3::NEG_Z).x - 0.05).abs() < 1e-12);
        assert!((radiance(DVec3::Z).x - 0.22).abs() < 1e-12);
        // Straight behind the built-in camera's subject, beside the rim strip.
        let r = radiance(DVec3::new(0.0, 1.0, 0.3).normalize());
        assert!(r.x > 0.2 && r.x < 0.4, "{r}");
    }

    #[test]
    fn texels_average_the_function_and_rows_run_top_down() {
        let img = texels(32, 16);
        assert_eq!(img.len(), 32 * 16);
        // Row 0 is the top (backdrop), the last row the floor.
        assert!(img[0][0] > 0.2 && img[0][0] < 0.25);
        let last = img[32 * 15][0];
        assert!((0.05..0.06).contains(&last), "{last}");
        assert!(img.iter().flatten().all(|c| c.is_finite() && *c >= 0.0));
        assert_eq!(img, texels(32, 16));
    }
}
