//! Environment light (docs/model.md §5.12): an equirectangular image of
//! linear radiance that escaping rays see instead of `background`, looked up
//! bilinearly by both tracers with the same arithmetic.

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;

/// An equirectangular image of linear RGB radiance: row 0 is the top
/// (+z), column 0 the left edge (see [`Environment::texel_coords`]).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, `width * height` texels.
    pub texels: Vec<[f32; 3]>,
}

impl EnvImage {
    /// The procedural studio (`vitrum gen environment`, `generate =
    /// "studio"`) at `width x height` texels; see [`crate::r#gen::studio`].
    ///
    /// # Panics
    /// If `width` or `height` is 0.
    pub fn studio(width: u32, height: u32) -> EnvImage {
        EnvImage {
            width,
            height,
            texels: crate::r#gen::studio::texels(width, height),
        }
    }

    /// The texel at column `x`, row `y`.
    #[inline]
    pub fn texel(&self, x: u32, y: u32) -> DVec3 {
        let t = self.texels[(y * self.width + x) as usize];
        DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2]))
    }
}

/// The `[environment]` table, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Where the image came from (a file, or `(generated studio)`), for messages.
    pub source: PathBuf,
    pub image: Arc<EnvImage>,
    /// Degrees about +z: a feature seen in direction azimuth `a` is seen at
    /// `a + rotate`.
    pub rotate: f64,
    /// What the radiance is multiplied by.
    pub intensity: f64,
}

impl Environment {
    /// The continuous texel coordinates `(x, y)` that unit direction `d`
    /// looks up, before the half-texel shift of bilinear filtering:
    /// `u = 1/2 - (atan2(d.y, d.x) - rotate) / 2π` wrapped into [0, 1),
    /// `v = acos(d.z) / π` (so +x is the image's centre, +y a quarter from
    /// its left edge, +z its top row), times width and height.
    pub fn texel_coords(&self, d: DVec3) -> (f64, f64) {
        let turn = std::f64::consts::TAU;
        let u = 0.5 - (d.y.atan2(d.x) - self.rotate.to_radians()) / turn;
        let u = u - u.floor();
        let u = if u >= 1.0 { 0.0 } else { u };
        let v = d.z.clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
        (
            u * f64::from(self.image.width),
            v * f64::from(self.image.height),
        )
    }

    /// Radiance seen along unit direction `d`: the bilinear blend of the
    /// four texels around `texel_coords(d) - (1/2, 1/2)`, wrapping across
    /// the left and right edges and clamped at the top and bottom rows,
    /// times `intensity`. (The WGSL's `environment_radiance`.)
    pub fn radiance(&self, d: DVec3) -> DVec3 {
        let (w, h) = (self.image.width, self.image.height);
        let (x, y) = self.texel_coords(d);
        let (x, y) = (x - 0.5, y - 0.5);
        let (fx, fy) = (x.floor(), y.floor());
        let (tx, ty) = (x - fx, y - fy);
        let wi = i64::from(w);
        let x0 = (fx as i64).rem_euclid(wi) as u32;
        let x1 = (x0 + 1) % w;
        let clamp_row = |r: f64| r.clamp(0.0, f64::from(h - 1)) as u32;
        let (y0, y1) = (clamp_row(fy), clamp_row(fy + 1.0));
        let img = &self.image;
        let top = img.texel(x0, y0) * (1.0 - tx) + img.texel(x1, y0) * tx;
        let bottom = img.texel(x0, y1) * (1.0 - tx) + img.texel(x1, y1) * tx;
        (top * (1.0 - ty) + bottom * ty) * self.intensity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(width: u32, height: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Environment {
        let mut texels = Vec::new();
        for y in 0..height {
            for x in 0..width {
                texels.push(f(x, y));
            }
        }
        Environment {
            source: PathBuf::from("test"),
            image: Arc::new(EnvImage {
                width,
                height,
                texels,
            }),
            rotate: 0.0,
            intensity: 1.0,
        }
    }

    #[test]
    fn axis_directions_have_known_coordinates() {
        let e = env(8, 4, |_, _| [0.0; 3]);
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert!(close(e.texel_coords(DVec3::X), (4.0, 2.0)));
        assert!(close(e.texel_coords(DVec3::Y), (2.0, 2.0)));
        assert!(close(e.texel_coords(DVec3::NEG_Y), (6.0, 2.0)));
        assert!(close(e.texel_coords(DVec3::NEG_X), (0.0, 2.0)));
        assert_eq!(e.texel_coords(DVec3::Z).1, 0.0);
        assert_eq!(e.texel_coords(DVec3::NEG_Z).1, 4.0);
    }

    #[test]
    fn rotate_turns_the_image_about_z() {
        let mut e = env(8, 4, |_, _| [0.0; 3]);
        e.rotate = 90.0;
        // What +x saw is now seen at +y.
        let (x, _) = e.texel_coords(DVec3::Y);
        assert!((x - 4.0).abs() < 1e-12, "{x}");
    }

    #[test]
    fn texel_centres_return_the_texel_and_edges_wrap() {
        // Column x has value x; every row the same.
        let e = env(8, 4, |x, _| [x as f32, 0.0, 1.0]);
        // +x looks at u = 0.5: the boundary between columns 3 and 4.
        assert!((e.radiance(DVec3::X).x - 3.5).abs() < 1e-9);
        // -x looks at u = 0: half column 7, half column 0.
        assert!((e.radiance(DVec3::NEG_X).x - 3.5).abs() < 1e-9);
        // A texel centre: column 2 at u = 2.5/8.
        let a = std::f64::consts::TAU * (0.5 - 2.5 / 8.0);
        let d = DVec3::new(a.cos(), a.sin(), 0.0);
        assert!((e.radiance(d).x - 2.0).abs() < 1e-9);
        assert!((e.radiance(d).z - 1.0).abs() < 1e-12);
    }

    #[test]
    fn poles_clamp_to_the_outer_rows_and_intensity_scales() {
        let mut e = env(4, 4, |_, y| [y as f32; 3]);
        e.intensity = 2.0;
        assert_eq!(e.radiance(DVec3::Z), DVec3::ZERO);
        assert_eq!(e.radiance(DVec3::NEG_Z), DVec3::splat(6.0));
    }
}
