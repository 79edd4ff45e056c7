//! The hard cases by concern, and what they share: the two-backend harness
//! ([`both`]), the formula and no-leak checks, and the materials and the
//! line model the worked cases use.

mod edges;
mod media;
mod quadrics;
mod reflection;
mod scale;

use crate::support;
use crate::support::gpu::gpu_available;
use crate::support::hard::axis::{self, Axis, Mat, Surface};
use crate::support::hard::{
    Bound, MAGENTA, assert_agree, assert_cpu_gpu, assert_finite, cpu, data, ellipsoid, gpu,
    gpu_unchecked, head, hyperboloid, light, load, mean_pixel, middle, pixel_diff, pixels_equal,
    rectangle, save,
};
use crate::support::scene as parse;
use glam::DVec3;
use vitrum::Render;
use vitrum::Scene;
use vitrum::image::Image;

/// Checks `render` of `case` on `backend` (`"cpu"` or `"gpu"`).
type Check<'a> = &'a dyn Fn(&str, &Render);

/// Renders `scene` on the CPU, runs `check` on it, and, where a GPU adapter
/// exists, renders it there, runs `check` again and compares the two within
/// `bound`. Both renders must be finite. Returns them (the GPU's when it ran).
fn both(case: &str, scene: &Scene, bound: Bound, check: Check) -> (Render, Option<Render>) {
    let c = cpu(scene);
    // Saved before any check, so that a failing case leaves its images.
    save(&c.image, &format!("{case}-cpu"));
    assert_finite(case, "cpu", &c);
    check("cpu", &c);
    if !gpu_available(case) {
        return (c, None);
    }
    let g = gpu(scene);
    save(&g.image, &format!("{case}-gpu"));
    assert_finite(case, "gpu", &g);
    check("gpu", &g);
    assert_cpu_gpu(case, &c, &g, bound);
    (c, Some(g))
}

fn no_check(_: &str, _: &Render) {}

/// Asserts that no pixel shows the (magenta) background.
fn assert_no_background(case: &str, backend: &str, render: &Render) {
    let leaks = pixels_equal(&render.image, MAGENTA);
    assert!(
        leaks.is_empty(),
        "{case} ({backend}): {} pixel(s) show the background, e.g. {:?}",
        leaks.len(),
        &leaks[..leaks.len().min(8)]
    );
}

/// Asserts that the pixel equals the 8-bit value of `want` exactly on the
/// CPU (f64 follows the formula to far below a level; `support::known::quantize`
/// refuses inputs near a rounding step) and within one level on the GPU
/// (f32 rounding can cross one step).
fn assert_formula(case: &str, backend: &str, render: &Render, (x, y): (u32, u32), want: DVec3) {
    let got = render.image.pixel(x, y);
    let want8 = support::known::rgb8(want);
    let allowed = if backend == "cpu" { 0 } else { 1 };
    assert!(
        pixel_diff(got, want8) <= allowed,
        "{case} ({backend}): pixel ({x}, {y}) is {got:?}, the formula gives {want8:?} ({want:?}); allowed {allowed} level(s)"
    );
}

// ---- shared by several concerns

/// A clear-ish glass for the worked cases.
const GLASS: Mat = Mat {
    color: DVec3::new(0.9, 0.95, 1.0),
    kd: 0.05,
    ks: 0.5,
    ior: Some(1.5),
    attenuation: Some(10.0),
};

const SKY: DVec3 = DVec3::new(0.3, 0.45, 0.7);

const MATTE: &str = "[materials.matte]\ncolor = [0.9, 0.3, 0.2]\nkd = 1.0\nks = 0.3\np = 20\n\n";

/// The line model of concentric balls seen through their centre from
/// `eye_distance`, lit by one light on the line behind the eye.
fn balls_model(eye_distance: f64, radii: &[f64], mats: &[Mat], intensity: DVec3) -> Axis {
    Axis {
        surfaces: axis::concentric(eye_distance, radii, mats),
        lights: vec![axis::Light { s: -2.0, intensity }],
        ambient: support::hard::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    }
}
