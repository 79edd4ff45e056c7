//! Helpers shared by the known-answer and invariance tests: scenes from TOML
//! text, single-threaded renders, hand-side quantisation, the backend a known
//! answer is checked on (the CPU exactly, the GPU within a level), and scaled
//! or translated copies of a scene.

use glam::DVec3;
use vitrum::Render;
use vitrum::cpu::{self, CpuOptions};
use vitrum::scene::{Scene, Shape};

/// Renders on one thread, so a failure is reproducible by itself.
pub fn render(scene: &Scene) -> Render {
    cpu::render(
        scene,
        &CpuOptions {
            threads: Some(1),
            ..Default::default()
        },
    )
    .expect("a tiny test image always fits in memory")
}

/// The 8-bit value of an expected intensity by docs/model.md §5/§8: clamp to [0, 1],
/// then `floor(255 v + 0.5)`. Panics when `255 v` lies within 1e-6 of a
/// rounding boundary, because then the last bits of f64 arithmetic (the
/// tracer's order of operations, its spawn offsets) could legitimately move
/// the pixel by a level and an exact-equality test would be fragile.
pub fn quantize(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let x = 255.0 * v + 0.5;
    let frac = x - x.floor();
    assert!(
        (v == 0.0 || v == 1.0) || (frac > 1e-6 && frac < 1.0 - 1e-6),
        "expected value {v} (255 v = {}) sits on a quantisation boundary: choose other inputs",
        255.0 * v
    );
    x.floor() as u8
}

/// `quantize` per channel.
pub fn rgb8(v: DVec3) -> [u8; 3] {
    [quantize(v.x), quantize(v.y), quantize(v.z)]
}

/// Asserts a pixel equals the hand-computed intensity `want` exactly.
pub fn assert_pixel(render: &Render, x: u32, y: u32, want: DVec3, what: &str) {
    let got = render.image.pixel(x, y);
    let want8 = rgb8(want);
    assert_eq!(
        got, want8,
        "{what}: pixel ({x}, {y}) is {got:?}, expected {want8:?} (by hand: {want:?})"
    );
}

/// The backend a known answer is checked on. The hand value is the oracle
/// for both: the GPU is held to it directly, not through the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Cpu,
    Gpu,
}

impl Backend {
    /// Levels a pixel may lie from the hand value: none on the CPU (f64, and
    /// `quantize` refuses values near a rounding step); one on the GPU, whose
    /// f32 moves a value by far less than a level but may carry it across a
    /// rounding step (docs/accuracy.md, "The line model"). Measured on
    /// lavapipe (Mesa 25.0.7): every known-answer pixel exact, 0 levels.
    pub fn tolerance(self) -> u8 {
        match self {
            Backend::Cpu => 0,
            Backend::Gpu => 1,
        }
    }

    /// The CPU on one thread (`render`), or the GPU with default options.
    pub fn render(self, scene: &Scene) -> Render {
        match self {
            Backend::Cpu => render(scene),
            Backend::Gpu => super::gpu::gpu_render(scene, 0),
        }
    }

    /// Asserts a pixel lies within `tolerance` of the hand-computed
    /// intensity `want` on every channel.
    pub fn assert_pixel(self, render: &Render, x: u32, y: u32, want: DVec3, what: &str) {
        self.assert_bytes(
            render,
            x,
            y,
            rgb8(want),
            &format!("{what} (by hand: {want:?})"),
        );
    }

    /// Asserts a pixel lies within `tolerance` of the bytes `want`.
    pub fn assert_bytes(self, render: &Render, x: u32, y: u32, want: [u8; 3], what: &str) {
        let got = render.image.pixel(x, y);
        let off = (0..3).map(|k| got[k].abs_diff(want[k])).max().unwrap_or(0);
        assert!(
            off <= self.tolerance(),
            "{self:?}: {what}: pixel ({x}, {y}) is {got:?}, expected {want:?} (off by {off}, allowed {})",
            self.tolerance()
        );
    }
}

/// The camera ray direction of docs/model.md §2 for pixel (`i`, `j`) with sub-pixel
/// offset (`sx`, `sy`), written out again here from the scene's inputs (eye,
/// look_at, the `up` hint the TOML gave, fov, size) so that the known answers
/// do not lean on the tracer's own camera code.
pub fn camera_ray(scene: &Scene, up_hint: DVec3, i: u32, j: u32, sx: f64, sy: f64) -> DVec3 {
    let c = &scene.camera;
    let (w, h) = (
        f64::from(scene.render.width),
        f64::from(scene.render.height),
    );
    let f = (c.look_at - c.eye).normalize();
    let r = f.cross(up_hint).normalize();
    let u = r.cross(f);
    let half = (c.fov.to_radians() / 2.0).tan();
    let x = (2.0 * (f64::from(i) + sx) / w - 1.0) * half * w / h;
    let y = (1.0 - 2.0 * (f64::from(j) + sy) / h) * half;
    (f + x * r + y * u).normalize()
}

/// A copy of `scene` with every length multiplied by `s > 0`: positions,
/// semi-axes, radii, z ranges, attenuation distances, the camera and the
/// lights. Angles, colours and indices are unchanged, so the image should be.
pub fn scale_scene(scene: &Scene, s: f64) -> Scene {
    assert!(s > 0.0, "a scale must be positive to keep orientations");
    map_lengths(scene, |p| p * s, s)
}

/// A copy of `scene` moved by `offset` (objects, camera and lights together).
pub fn translate_scene(scene: &Scene, offset: DVec3) -> Scene {
    map_lengths(scene, |p| p + offset, 1.0)
}

/// Applies the similarity `point` (whose length factor is `s`) to a scene.
fn map_lengths(scene: &Scene, point: impl Fn(DVec3) -> DVec3, s: f64) -> Scene {
    let mut out = scene.clone();
    // z clip planes move like the z of a point; an infinite bound stays infinite.
    let z = |v: f64| point(DVec3::new(0.0, 0.0, v)).z;
    out.camera.eye = point(scene.camera.eye);
    out.camera.look_at = point(scene.camera.look_at);
    for light in &mut out.lights {
        light.position = point(light.position);
    }
    for m in &mut out.materials {
        m.attenuation = m.attenuation.map(|d| d * s);
    }
    for o in &mut out.objects {
        o.shape = match &o.shape {
            Shape::Triangle { vertices, uv } => Shape::Triangle {
                vertices: vertices.map(&point),
                uv: *uv,
            },
            // (Unrotated objects only: z_range is then world z.)
            Shape::Ellipsoid {
                center,
                axes,
                z_range,
                rotation,
            } => Shape::Ellipsoid {
                center: point(*center),
                axes: *axes * s,
                z_range: [z(z_range[0]), z(z_range[1])],
                rotation: *rotation,
            },
            Shape::Hyperboloid {
                center,
                axes,
                z_range,
                rotation,
            } => Shape::Hyperboloid {
                center: point(*center),
                axes: *axes * s,
                z_range: [z(z_range[0]), z(z_range[1])],
                rotation: *rotation,
            },
            Shape::Disk {
                center,
                radius,
                inner_radius,
                rotation,
            } => Shape::Disk {
                center: point(*center),
                radius: radius * s,
                inner_radius: inner_radius * s,
                rotation: *rotation,
            },
            Shape::Cuboid {
                center,
                half,
                rotation,
            } => Shape::Cuboid {
                center: point(*center),
                half: *half * s,
                rotation: *rotation,
            },
            Shape::Cylinder {
                center,
                radius,
                height,
                rotation,
            } => Shape::Cylinder {
                center: point(*center),
                radius: radius * s,
                height: height * s,
                rotation: *rotation,
            },
            Shape::Mesh { .. } | Shape::Instance { .. } => {
                panic!("the scaled-scene helper takes no meshes")
            }
        };
    }
    out
}

/// How closely two images of the same size agree.
#[derive(Debug)]
pub struct Agreement {
    /// Share of pixels whose every channel differs by at most one level.
    pub within_one: f64,
    /// Largest channel difference anywhere.
    pub max_diff: u8,
}

pub fn agreement(a: &vitrum::Image, b: &vitrum::Image) -> Agreement {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "image sizes differ"
    );
    let mut close = 0usize;
    let mut max_diff = 0u8;
    for (pa, pb) in a.rgb8.chunks_exact(3).zip(b.rgb8.chunks_exact(3)) {
        let d = pa
            .iter()
            .zip(pb)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .expect("three channels");
        max_diff = max_diff.max(d);
        if d <= 1 {
            close += 1;
        }
    }
    Agreement {
        within_one: close as f64 / (a.rgb8.len() / 3) as f64,
        max_diff,
    }
}
