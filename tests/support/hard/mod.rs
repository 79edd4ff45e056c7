//! Helpers of the hard-case suite (`tests/hard_cases.rs`): renders that keep
//! their per-pixel data, the no-NaN check, the CPU-vs-GPU comparison that
//! prints the figures `docs/accuracy.md` records and leaves PNGs under
//! `target/hard/`, and small scene builders for the constructed cases.

pub mod axis;

use std::path::PathBuf;

use glam::DVec3;
use vitrum::Render;
use vitrum::Scene;
use vitrum::cpu::{self, CpuOptions};
use vitrum::gpu::{self, GpuOptions};
use vitrum::image::{Difference, Image, difference, heat_map};

/// The background of most hard scenes: a magenta no lit surface of theirs
/// takes, so a ray that leaks through to it stands out.
pub const MAGENTA: [u8; 3] = [255, 0, 255];

/// A scene of `scenes/hard/`.
pub fn load(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/hard/{name}.toml"));
    Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A CPU render with its per-pixel data (unclamped colour, rays, depth).
pub fn cpu(scene: &Scene) -> Render {
    let options = CpuOptions {
        pixel_data: true,
        ..Default::default()
    };
    cpu::render(scene, &options).unwrap_or_else(|e| panic!("CPU render failed: {e}"))
}

/// A GPU render with its per-pixel data, of a scene the GPU's f32 is
/// trusted with: every case that compares the GPU with the CPU also checks
/// that `gpu::unresolved` does not flag it (the flag must not be too eager).
pub fn gpu(scene: &Scene) -> Render {
    if let Some(u) = gpu::unresolved(scene) {
        panic!("a GPU case the precision check flags: {u}");
    }
    gpu_unchecked(scene)
}

/// A GPU render with its per-pixel data, whatever the precision check says.
pub fn gpu_unchecked(scene: &Scene) -> Render {
    let options = GpuOptions {
        pixel_data: true,
        ..Default::default()
    };
    gpu::render(scene, &options).unwrap_or_else(|e| panic!("GPU render failed: {e}"))
}

/// Where the suite leaves its images.
pub fn out_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/hard");
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

/// Writes `target/hard/<name>.png` and returns its path.
pub fn save(image: &Image, name: &str) -> PathBuf {
    let path = out_dir().join(format!("{name}.png"));
    image
        .save(&path)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    path
}

/// The per-pixel data of a render made by [`cpu`] or [`gpu`].
pub fn data(render: &Render) -> &vitrum::PixelData {
    render
        .pixels
        .as_ref()
        .expect("the suite's renders keep their pixel data")
}

/// No NaN, ever: every unclamped sample mean is finite.
///
/// The GPU path already replaces a non-finite sample by 0 before it reaches
/// a pixel, so there the check guards that replacement; on the CPU it is
/// the real test.
pub fn assert_finite(case: &str, backend: &str, render: &Render) {
    let d = data(render);
    let w = render.image.width as usize;
    if let Some(i) = d.hdr.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        panic!(
            "{case} ({backend}): pixel ({}, {}) is {:?}: not finite",
            i % w,
            i / w,
            d.hdr[i]
        );
    }
}

/// Limits a CPU-vs-GPU comparison must stay within.
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    /// Largest share of pixels with some channel off by more than 2/255.
    pub share_over_2: f64,
    /// Largest channel difference anywhere, in levels.
    pub max: u8,
    /// Largest FLIP mean.
    pub flip_mean: f64,
}

/// Compares two renders of the same scene, prints the figures of the docs
/// table (`FIGURES | case | pixels over 2/255 | max | FLIP mean`), writes
/// `target/hard/<case>-{a,b,diff}.png` (named after the two sides) and
/// asserts `bound`.
pub fn assert_agree(
    case: &str,
    (a_name, a): (&str, &Image),
    (b_name, b): (&str, &Image),
    bound: Bound,
) -> Difference {
    let d = difference(a, b).expect("both renders have the scene's size");
    println!(
        "FIGURES | {case} | {a_name} vs {b_name} | {} of {} ({:.3}%) | {} | {:.5} |",
        d.over_2,
        d.pixels,
        100.0 * d.share_over(2),
        d.max_abs,
        d.flip_mean
    );
    save(a, &format!("{case}-{a_name}"));
    save(b, &format!("{case}-{b_name}"));
    save(
        &heat_map(a, b, 32).expect("same size"),
        &format!("{case}-{a_name}-{b_name}-diff"),
    );
    let ok = d.share_over(2) <= bound.share_over_2
        && d.max_abs <= bound.max
        && d.flip_mean <= bound.flip_mean;
    assert!(
        ok,
        "{case}: {b_name} differs from {a_name}: {:.3}% of pixels over 2/255 (allowed {:.3}%), max {} (allowed {}), FLIP mean {:.5} (allowed {}); images in {}",
        100.0 * d.share_over(2),
        100.0 * bound.share_over_2,
        d.max_abs,
        bound.max,
        d.flip_mean,
        bound.flip_mean,
        out_dir().display()
    );
    d
}

/// [`assert_agree`] for the CPU reference against the GPU.
pub fn assert_cpu_gpu(case: &str, cpu: &Render, gpu: &Render, bound: Bound) -> Difference {
    assert_agree(case, ("cpu", &cpu.image), ("gpu", &gpu.image), bound)
}

/// Pixels (x, y) whose colour equals `color` exactly.
pub fn pixels_equal(image: &Image, color: [u8; 3]) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..image.height {
        for x in 0..image.width {
            if image.pixel(x, y) == color {
                out.push((x, y));
            }
        }
    }
    out
}

/// Largest channel difference between two pixels.
pub fn pixel_diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3)
        .map(|c| a[c].abs_diff(b[c]))
        .max()
        .expect("three channels")
}

/// The mean of two pixels, per channel, rounded half up.
pub fn mean_pixel(a: [u8; 3], b: [u8; 3]) -> [u8; 3] {
    [0, 1, 2].map(|c| (u16::from(a[c]) + u16::from(b[c])).div_ceil(2) as u8)
}

/// The middle pixel of an odd-sized image: its ray is exactly the camera's
/// forward vector (docs/model.md §2 gives x = y = 0 there without rounding).
pub fn middle(scene: &Scene) -> (u32, u32) {
    let (w, h) = (scene.render.width, scene.render.height);
    assert!(
        w % 2 == 1 && h % 2 == 1,
        "the middle pixel needs an odd size"
    );
    (w / 2, h / 2)
}

/// A TOML vector.
pub fn v(p: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)
}

/// The ambient light of every constructed case.
pub const AMBIENT: DVec3 = DVec3::new(0.1, 0.1, 0.12);

/// The scene TOML head of a constructed case: top-level keys, `[render]`
/// with `render` added to it, and a look-at camera with `camera` added.
pub fn head(
    size: (u32, u32),
    background: DVec3,
    render: &str,
    (eye, look_at, up, fov): (DVec3, DVec3, DVec3, f64),
    camera: &str,
) -> String {
    format!(
        "ambient = {}\nbackground = {}\n\n[render]\nwidth = {}\nheight = {}\n{render}\n\n[camera]\neye = {}\nlook_at = {}\nup = {}\nfov = {fov:?}\n{camera}\n\n",
        v(AMBIENT),
        v(background),
        size.0,
        size.1,
        v(eye),
        v(look_at),
        v(up)
    )
}

/// A `[[lights]]` entry.
pub fn light(position: DVec3, intensity: DVec3) -> String {
    format!(
        "[[lights]]\nposition = {}\nintensity = {}\n\n",
        v(position),
        v(intensity)
    )
}

/// A `[materials.NAME]` table for a model material (`p` does not enter the
/// model: there every `cos b` is 1 or the light is unlit).
pub fn material(name: &str, m: &axis::Mat) -> String {
    let mut out = format!(
        "[materials.{name}]\ncolor = {}\nkd = {:?}\nks = {:?}\np = 40\n",
        v(m.color),
        m.kd,
        m.ks
    );
    if let Some(ior) = m.ior {
        out += &format!("ior = {ior:?}\n");
    }
    if let Some(d) = m.attenuation {
        out += &format!("attenuation = {d:?}\n");
    }
    out + "\n"
}

/// An ellipsoid `[[objects]]` entry; `extra` adds keys (z_range, outside, ...).
pub fn ellipsoid(center: DVec3, axes: DVec3, material: &str, extra: &str) -> String {
    format!(
        "[[objects]]\ntype = \"ellipsoid\"\ncenter = {}\naxes = {}\nmaterial = \"{material}\"\n{extra}\n",
        v(center),
        v(axes)
    )
}

/// A hyperboloid `[[objects]]` entry.
pub fn hyperboloid(center: DVec3, axes: DVec3, material: &str, extra: &str) -> String {
    format!(
        "[[objects]]\ntype = \"hyperboloid\"\ncenter = {}\naxes = {}\nmaterial = \"{material}\"\n{extra}\n",
        v(center),
        v(axes)
    )
}

/// A triangle `[[objects]]` entry.
pub fn triangle(a: DVec3, b: DVec3, c: DVec3, material: &str) -> String {
    format!(
        "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"{material}\"\n\n",
        v(a),
        v(b),
        v(c)
    )
}

/// A horizontal rectangle `[lo, hi]` at height `z` of two triangles, facing
/// up (`up`) or down.
pub fn rectangle(lo: (f64, f64), hi: (f64, f64), z: f64, up: bool, material: &str) -> String {
    let p = |x: f64, y: f64| DVec3::new(x, y, z);
    let (a, b, c, d) = (p(lo.0, lo.1), p(hi.0, lo.1), p(hi.0, hi.1), p(lo.0, hi.1));
    if up {
        triangle(a, b, c, material) + &triangle(a, c, d, material)
    } else {
        triangle(a, c, b, material) + &triangle(a, d, c, material)
    }
}

/// Pixels of `b` with some channel outside the range that `a` spans over
/// the pixel's 3x3 neighbourhood, widened by `tol` levels: what remains when
/// every difference that a sub-pixel shift of an edge explains is forgiven.
pub fn beyond_neighbourhood(a: &Image, b: &Image, tol: u8) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..a.height {
        for x in 0..a.width {
            let mut lo = [255u8; 3];
            let mut hi = [0u8; 3];
            for ny in y.saturating_sub(1)..=(y + 1).min(a.height - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(a.width - 1) {
                    let p = a.pixel(nx, ny);
                    for c in 0..3 {
                        lo[c] = lo[c].min(p[c]);
                        hi[c] = hi[c].max(p[c]);
                    }
                }
            }
            let p = b.pixel(x, y);
            if (0..3).any(|c| p[c] < lo[c].saturating_sub(tol) || p[c] > hi[c].saturating_add(tol))
            {
                out.push((x, y));
            }
        }
    }
    out
}
