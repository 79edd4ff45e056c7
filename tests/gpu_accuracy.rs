//! The GPU tracer (f32 WGSL) against the CPU reference (f64), one function
//! per scene: the built-ins and one small scene per feature. Every scene must
//! keep 99.5% of its pixels within 2/255 on every channel (see
//! `support::gpu::compare`); each test also bounds the largest single-pixel
//! error, with a comment on what causes it, and checks the ray counts.
//!
//! Where f32 and f64 legitimately part: a ray that grazes a silhouette or
//! the edge of a checker cell picks a different surface or cell in one
//! precision than in the other, and a refracting body magnifies that; such a
//! pixel can be off by up to the contrast between the two things it sees.
//! Smooth shading, highlights included (`cos^150` in f32 has a relative
//! error of about 150 * 2^-24), stays within a level.
//!
//! Each max limit is set from the figure `compare` prints ("max N"),
//! measured on lavapipe (llvmpipe, Mesa 25.0.7) at 200x200: measured + 2
//! where no pixel switched surfaces (measured 0 to 2: f32 shading alone),
//! about a quarter more where single pixels did (measured 5 to 71: a few
//! edge pixels, fewer than 0.02% of the image). The comment at each call
//! names what carries the max and both figures. Such switches move with any
//! change to the numerics (on Mesa 22.3 and an older intersector the same
//! scenes measured e.g. 3 for the shadow scenes and 33 for the disks), so a
//! failing limit says the agreement changed: look at the PNGs `compare`
//! leaves, and re-measure with `-- --nocapture` if the change is meant.

mod support;

use glam::DVec3;
use support::gpu::{assert_rays_close, builtin, compare, gpu_available};
use support::scene;
use vitrum::Scene;

/// Every test renders at this size (lavapipe is a software GPU: keep it small).
const SIZE: u32 = 200;

/// Secondary and shadow ray counts may differ by this share between the
/// backends: a few rays near a silhouette, the critical angle or the cutoff
/// go one way in f32 and the other in f64 (measured: well under 0.1%).
const RAYS_REL: f64 = 0.02;

/// Renders on both backends, compares images and ray counts.
fn check(name: &str, scene: &Scene, max_bound: u8) {
    if !gpu_available(name) {
        return;
    }
    let (cpu, gpu) = compare(name, scene, max_bound);
    assert_rays_close(name, &cpu.rays, &gpu.rays, RAYS_REL);
}

/// Scene TOML shared by the feature scenes: top-level keys, `[render]`,
/// camera and two lights; `render` adds keys to `[render]`, `rest` holds
/// materials and objects.
fn toml(render: &str, rest: &str) -> String {
    format!(
        r#"
ambient = [0.1, 0.1, 0.12]
background = [0.3, 0.45, 0.7]

[render]
width = {SIZE}
height = {SIZE}
{render}

[camera]
look_at = [0.0, 0.0, 0.6]
radius = 5.0
azimuth = -80.0
elevation = 22.0
fov = 40.0

[[lights]]
position = [3.0, -4.0, 6.0]
intensity = [0.75, 0.75, 0.7]

[[lights]]
position = [-4.0, -2.5, 3.0]
intensity = [0.3, 0.3, 0.38]

[materials.glass]
color = [0.92, 0.96, 1.0]
kd = 0.04
ks = 0.9
p = 150
ior = 1.5

[materials.tinted]
color = [0.92, 0.96, 1.0]
kd = 0.04
ks = 0.9
p = 150
ior = 1.5
attenuation = 2.0

[materials.floor]
color = [0.8, 0.75, 0.65]
kd = 0.8
ks = 0.2
p = 20

[materials.matte]
color = [0.2, 0.45, 0.9]
kd = 0.85
ks = 0.4
p = 30

{rest}
"#
    )
}

fn v(p: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)
}

/// A triangle `[[objects]]` entry; `extra` adds keys (uv, outside, ...).
fn triangle(a: DVec3, b: DVec3, c: DVec3, material: &str, extra: &str) -> String {
    format!(
        "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"{material}\"\n{extra}\n",
        v(a),
        v(b),
        v(c)
    )
}

/// The square `[-h, h]^2` in the plane `z = 0`, facing up, with uv over [0,1]^2.
fn floor(h: f64, material: &str, extra: &str) -> String {
    let p = |x: f64, y: f64| DVec3::new(x * h, y * h, 0.0);
    let uv1 = "uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]\n";
    let uv2 = "uv = [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n";
    triangle(
        p(-1.0, -1.0),
        p(1.0, -1.0),
        p(1.0, 1.0),
        material,
        &(uv1.to_owned() + extra),
    ) + &triangle(
        p(-1.0, -1.0),
        p(1.0, 1.0),
        p(-1.0, 1.0),
        material,
        &(uv2.to_owned() + extra),
    )
}

/// A closed box of twelve triangles with outward normals: half extents
/// `half` around `center`, turned by `tilt` degrees about the x axis.
fn cuboid(center: DVec3, half: DVec3, tilt: f64, material: &str) -> String {
    let (s, c) = tilt.to_radians().sin_cos();
    let corner = |i: usize| {
        let l = DVec3::new(
            if i & 1 != 0 { half.x } else { -half.x },
            if i & 2 != 0 { half.y } else { -half.y },
            if i & 4 != 0 { half.z } else { -half.z },
        );
        center + DVec3::new(l.x, c * l.y - s * l.z, s * l.y + c * l.z)
    };
    // The six faces as corner quads in cyclic order.
    let faces = [
        [0, 2, 6, 4],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 5, 7, 6],
    ];
    let mut out = String::new();
    for f in faces {
        let q = f.map(corner);
        let mid = (q[0] + q[1] + q[2] + q[3]) / 4.0;
        for (a, b, c) in [(q[0], q[1], q[2]), (q[0], q[2], q[3])] {
            let outward = (b - a).cross(c - a).dot(mid - center) > 0.0;
            let (b, c) = if outward { (b, c) } else { (c, b) };
            out += &triangle(a, b, c, material, "");
        }
    }
    out
}

fn ellipsoid(center: DVec3, axes: DVec3, material: &str, extra: &str) -> String {
    format!(
        "[[objects]]\ntype = \"ellipsoid\"\ncenter = {}\naxes = {}\nmaterial = \"{material}\"\n{extra}\n",
        v(center),
        v(axes)
    )
}

fn ball(center: [f64; 3], r: f64, material: &str, extra: &str) -> String {
    ellipsoid(DVec3::from(center), DVec3::splat(r), material, extra)
}

// ---- the built-in scenes

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn glass() {
    // Max: a few pixels where a ray refracted through both walls and the
    // cavity floor lands on the other checker colour of the table (0.85 vs
    // 0.35, times kd 0.75 and about 1.1 of light: ~105 levels, more where a
    // highlight rides along); measured 17, limit 24.
    check("glass", &builtin("glass", SIZE, SIZE), 24);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn spheres() {
    // Max: single pixels at the rims of the mirror and glass balls, where
    // the reflected ray picks the other checker colour (yellow/red: green
    // differs by 0.8, times kd 0.8 and ~1.1 of light: ~180 levels);
    // measured 55, limit 64.
    check("spheres", &builtin("spheres", SIZE, SIZE), 64);
}

// ---- docs/model.md §3 on the GPU: the f32 spawn offset scales with the scene

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn glass_scaled_down() {
    // Same bound and reasons as `glass`; measured 16, limit 24.
    let s = support::known::scale_scene(&builtin("glass", SIZE, SIZE), 1e-3);
    check("glass_scaled_down", &s, 24);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn glass_scaled_up() {
    // Same bound and reasons as `glass`; measured 17, limit 24.
    let s = support::known::scale_scene(&builtin("glass", SIZE, SIZE), 1e4);
    check("glass_scaled_up", &s, 24);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn glass_far_from_origin() {
    // The encoder makes positions relative to the eye in f64, so a scene
    // far from the origin keeps its f32 precision; measured 17, limit 24.
    let offset = DVec3::new(1e3, -2e3, 5e2);
    let s = support::known::translate_scene(&builtin("glass", SIZE, SIZE), offset);
    check("glass_far_from_origin", &s, 24);
}

// ---- one primitive kind alone

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn triangles_only() {
    // A glass tetrahedron (its base just above the floor: coincident
    // surfaces would make either backend's choice a coin toss) and a tilted
    // opaque box over a floor: triangles only.
    let (a, b, c, d) = (
        DVec3::new(-0.9, -0.5, 0.05),
        DVec3::new(0.3, -0.7, 0.05),
        DVec3::new(-0.4, 0.6, 0.05),
        DVec3::new(-0.35, -0.2, 1.3),
    );
    let tetra = triangle(a, c, b, "glass", "")
        + &triangle(a, b, d, "glass", "")
        + &triangle(b, c, d, "glass", "")
        + &triangle(c, a, d, "glass", "");
    let rest = floor(4.0, "floor", "")
        + &tetra
        + &cuboid(DVec3::new(1.0, 0.6, 0.5), DVec3::splat(0.4), 25.0, "matte");
    // Max: pixels along the tetrahedron's edges, where the ray meets the
    // other face (a different refraction) or misses the body: up to the
    // contrast of a highlight against the floor; measured 65, limit 80.
    check("triangles_only", &scene(&toml("", &rest)), 80);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn ellipsoids_only() {
    // The floor is a wide flat ellipsoid: ellipsoids only, no z_range.
    let rest = ellipsoid(
        DVec3::new(0.0, 0.0, -0.3),
        DVec3::new(5.0, 5.0, 0.3),
        "floor",
        "",
    ) + &ball([-0.5, 0.0, 0.6], 0.6, "glass", "")
        + &ellipsoid(
            DVec3::new(0.8, 0.8, 0.4),
            DVec3::new(0.3, 0.5, 0.4),
            "matte",
            "",
        )
        + &ellipsoid(
            DVec3::new(0.7, -0.9, 0.25),
            DVec3::new(0.5, 0.3, 0.12),
            "tinted",
            "",
        );
    // Max: rim pixels of the balls, where a grazing ray hits or misses
    // (highlight or floor against background); measured 1, limit 3.
    check("ellipsoids_only", &scene(&toml("", &rest)), 3);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn hyperboloids_only() {
    // An open glass column (clipped by z_range, so rays see into it and out
    // through the far root) before an opaque "cooling tower" backdrop.
    let rest = r#"
[[objects]]
type = "hyperboloid"
center = [0.0, 0.0, 0.7]
axes = [0.35, 0.35, 0.6]
z_range = [0.0, 1.4]
material = "glass"

[[objects]]
type = "hyperboloid"
center = [0.0, 0.0, 0.7]
axes = [0.2, 0.2, 0.6]
z_range = [0.0, 1.4]
material = "glass"
flip_normal = true

[[objects]]
type = "hyperboloid"
center = [0.5, 3.0, 0.5]
axes = [1.2, 1.2, 2.0]
z_range = [-1.0, 3.0]
material = "matte"
"#;
    // Max: pixels at the clip rims, where z of the hit lies within f32
    // rounding of a z_range bound and one backend takes the far root (the
    // inside of the column against the backdrop); measured 1, limit 3.
    check("hyperboloids_only", &scene(&toml("", rest)), 3);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn disks_only() {
    // Glass rings (inner_radius) stacked over an opaque disk floor.
    let rest = r#"
[[objects]]
type = "disk"
center = [0.0, 0.0, 0.0]
radius = 4.0
material = "floor"

[[objects]]
type = "disk"
center = [0.0, 0.0, 0.8]
radius = 1.0
inner_radius = 0.55
material = "tinted"

[[objects]]
type = "disk"
center = [0.0, 0.0, 0.7]
radius = 1.0
inner_radius = 0.55
material = "tinted"
flip_normal = true

[[objects]]
type = "disk"
center = [0.4, 0.3, 1.3]
radius = 0.4
inner_radius = 0.2
material = "matte"
"#;
    // Max: pixels on the rings' inner and outer edges (rho^2 within f32
    // rounding of the bound): ring against floor or background; measured 0, limit 2.
    check("disks_only", &scene(&toml("", rest)), 2);
}

// ---- shadow modes: an opaque ball and a glass slab with attenuation

fn shadow_scene(mode: &str) -> Scene {
    let rest = floor(4.0, "floor", "")
        + &cuboid(
            DVec3::new(-0.4, 0.0, 0.9),
            DVec3::new(0.7, 0.5, 0.12),
            15.0,
            "tinted",
        )
        + &ball([0.9, 0.4, 0.35], 0.35, "matte", "");
    scene(&toml(&format!("shadows = \"{mode}\""), &rest))
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn shadows_none() {
    // Max: the slab's and the ball's silhouettes; measured 39, limit 48.
    check("shadows_none", &shadow_scene("none"), 48);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn shadows_solid() {
    // Max: silhouettes, and shadow edges (a shadow ray grazing the slab or
    // the ball: full light against full shadow); measured 30, limit 40.
    check("shadows_solid", &shadow_scene("solid"), 40);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn shadows_realistic() {
    // Max: silhouettes, and shadow edges (a shadow ray grazing the slab or
    // the ball); measured 37, limit 48.
    check("shadows_realistic", &shadow_scene("realistic"), 48);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn shadows_through_many_crossings() {
    // Five stacked glass slabs: a shadow ray to the light crosses ten
    // surfaces, more than the shader's one-pass list holds (8), so the GPU
    // falls back to its walk of one search per crossing. Max: slab edges
    // and silhouettes, as above; measured 71, limit 88.
    let mut rest = floor(4.0, "floor", "");
    for k in 0..5 {
        let z = 0.5 + 0.3 * f64::from(k);
        rest += &cuboid(
            DVec3::new(-0.2, 0.1, z),
            DVec3::new(0.9, 0.7, 0.05),
            10.0 * f64::from(k),
            "tinted",
        );
    }
    check(
        "shadows_through_many_crossings",
        &scene(&toml("shadows = \"realistic\"", &rest)),
        88,
    );
}

// ---- textures and supersampling

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn checker_texture() {
    // Checker on the floor (triangle uv), on a ball (atan2 u) and on a
    // disk (rho / R), seen directly and through a glass ball.
    let rest = r#"
[materials.checker]
kd = 0.8
ks = 0.2
p = 20
texture = { checker = [[0.9, 0.85, 0.7], [0.25, 0.2, 0.15]], repeat = [8, 8] }

[materials.ball_checker]
kd = 0.9
ks = 0.3
p = 40
texture = { checker = [[0.9, 0.2, 0.2], [0.95, 0.95, 0.9]], repeat = [12, 6] }
"#
    .to_owned()
        + &floor(4.0, "checker", "")
        + &ball([0.8, 0.5, 0.5], 0.5, "ball_checker", "")
        + &ball([-0.6, -0.3, 0.55], 0.55, "glass", "")
        + r#"
[[objects]]
type = "disk"
center = [-0.6, 1.4, 0.01]
radius = 0.7
inner_radius = 0.1
material = "ball_checker"
"#;
    // Max: pixels on cell edges, where f32 puts the hit in the other cell:
    // the red/white cells differ by 0.75, times kd 0.9 and ~1.1 of light
    // (~190 levels); measured 5, limit 8.
    check("checker_texture", &scene(&toml("", &rest)), 8);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn file_texture() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wood.toml");
    let mut s = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    s.render.width = SIZE;
    s.render.height = SIZE;
    // Max: texel edges seen through the balls and the lens, where f32 picks
    // the neighbouring texel; with samples = 2 (four per pixel) two samples
    // switching move a pixel by half the grain's contrast at most (< 128);
    // measured 2, limit 4.
    check("file_texture", &s, 4);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn supersampling() {
    let rest = r#"
[materials.checker]
kd = 0.8
ks = 0.2
p = 20
texture = { checker = [[0.9, 0.85, 0.7], [0.25, 0.2, 0.15]], repeat = [8, 8] }
"#
    .to_owned()
        + &floor(4.0, "checker", "")
        + &ball([-0.4, 0.0, 0.6], 0.6, "glass", "")
        + &ball([0.9, 0.6, 0.4], 0.4, "matte", "");
    let s = scene(&toml("samples = 3", &rest));
    assert_eq!(s.render.samples, 3);
    // Max: one of nine samples switching surface moves a pixel by 1/9 of
    // the contrast at most (28 levels); two of them, 57; measured 1, limit 3.
    check("supersampling", &s, 3);
}

// ---- media

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn outside_medium() {
    // A glass ball and an opaque ball inside a ball of water: the glass
    // ball's `outside` is water, so Fresnel and refraction use 1.5 / 1.33.
    let rest = r#"
[materials.water]
color = [0.85, 0.95, 1.0]
kd = 0.03
ks = 0.7
p = 80
ior = 1.33
attenuation = 6.0
"#
    .to_owned()
        + &floor(4.0, "floor", "")
        + &ball([0.0, 0.0, 1.05], 1.0, "water", "")
        + &ball([-0.3, -0.2, 0.95], 0.45, "glass", "outside = \"water\"")
        + &ball([0.45, 0.35, 1.2], 0.25, "matte", "outside = \"water\"");
    let s = scene(&toml("", &rest));
    assert!(s.objects.iter().any(|o| o.outside.is_some()));
    // Max: the inner balls' rims seen through the water's curved surface;
    // measured 1, limit 3.
    check("outside_medium", &s, 3);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn camera_in_glass() {
    // The camera sits inside a huge glass ball (camera.medium), as do the
    // lights, a floor, an opaque ball and an air bubble whose `outside` is
    // the glass. Rays that leave the big ball see the background.
    let rest = r#"
[materials.block]
color = [0.95, 0.97, 1.0]
kd = 0.02
ks = 0.5
p = 60
ior = 1.5
attenuation = 40.0

[materials.air]
color = [1.0, 1.0, 1.0]
kd = 0.02
ks = 0.8
p = 60
ior = 1.0
"#
    .to_owned()
        + &ball([0.0, 0.0, 0.0], 20.0, "block", "")
        + &floor(4.0, "floor", "outside = \"block\"")
        + &ball([-0.4, 0.0, 0.6], 0.6, "air", "outside = \"block\"")
        + &ball([0.9, 0.6, 0.4], 0.4, "matte", "outside = \"block\"");
    let text = toml("", &rest).replace("fov = 40.0\n", "fov = 40.0\nmedium = \"block\"\n");
    let s = scene(&text);
    assert!(s.camera.medium.is_some());
    // Max: the bubble's rim, where a ray meets the bubble near the critical
    // angle and total internal reflection cuts in or not; measured 1, limit 3.
    check("camera_in_glass", &s, 3);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn flip_normal() {
    // A hollow glass ball: the inner surface has flip_normal, so its inside
    // (air) is in front of it; an opaque ball sits in the hollow.
    let rest = r#"
[materials.checker]
kd = 0.8
ks = 0.2
p = 20
texture = { checker = [[0.9, 0.85, 0.7], [0.25, 0.2, 0.15]], repeat = [8, 8] }
"#
    .to_owned()
        + &floor(4.0, "checker", "")
        + &ball([0.0, 0.0, 0.8], 0.8, "glass", "")
        + &ball([0.0, 0.0, 0.8], 0.6, "glass", "flip_normal = true")
        + &ball([0.1, 0.1, 0.7], 0.2, "matte", "");
    let s = scene(&toml("", &rest));
    assert!(s.objects.iter().any(|o| o.flip_normal));
    // Max: rims of the inner surface and checker edges seen through it;
    // measured 2, limit 4.
    check("flip_normal", &s, 4);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn deep_total_internal_reflection() {
    // A long glass rod along x seen almost end-on and a tilted glass slab:
    // rays run up to 16 generations, most of them totally reflected; cutoff
    // 0 traces every branch however faint. The floor is fully diffuse, so
    // only the glass spawns secondary rays.
    let rest = r#"
[materials.diffuse]
color = [0.8, 0.75, 0.65]
kd = 1.0
ks = 0.2
p = 20
"#
    .to_owned()
        + &floor(4.0, "diffuse", "")
        + &ellipsoid(
            DVec3::new(0.0, -0.4, 0.45),
            DVec3::new(1.6, 0.25, 0.25),
            "glass",
            "",
        )
        + &cuboid(
            DVec3::new(-0.2, 0.9, 0.9),
            DVec3::new(0.9, 0.1, 0.7),
            55.0,
            "glass",
        );
    let text =
        toml("max_depth = 16\ncutoff = 0.0", &rest).replace("azimuth = -80.0", "azimuth = -25.0");
    let s = scene(&text);
    assert_eq!((s.render.max_depth, s.render.cutoff), (16, 0.0));
    // Max: long internal paths amplify an f32 difference in a normal at a
    // near-critical bounce into a different exit point; measured 1, limit 3.
    check("deep_total_internal_reflection", &s, 3);
}
