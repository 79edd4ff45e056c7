//! Known answers for both backends: tiny scenes whose pixel values follow
//! from docs/model.md §2–§8 by hand. Every expectation is worked out here in f64 from
//! the model's formulas (docs/model.md) (never by calling the tracer's internals).
//! On the CPU reference pixels are compared exactly: `support::known::quantize`
//! refuses expectations that sit within 1e-6 of a rounding boundary, so exact
//! equality is not fragile. On the GPU the same hand values are the oracle,
//! within one level (f32): a check of the GPU that does not go through the CPU.
//! `known_answer!(f)` makes `f::cpu` and `f::gpu` tests of `f(on: Backend)`.
//!
//! Cameras are placed so the ray of interest is known exactly: the centre
//! pixel of an odd-size image (a 1x1 image included) looks straight along
//! `look_at - eye`.

mod support;

use glam::DVec3;
use support::known::{Backend, camera_ray, quantize, rgb8};
use support::scene;
use vitrum::cpu::fresnel;

/// Makes two tests of a known answer `fn $name(on: Backend)`: `$name::cpu`
/// and `$name::gpu` (skipped visibly without an adapter, ignored where the
/// machine has no Vulkan driver).
macro_rules! known_answer {
    ($name:ident) => {
        mod $name {
            use super::Backend;

            #[test]
            fn cpu() {
                super::$name(Backend::Cpu);
            }

            #[cfg_attr(
                vitrum_no_gpu,
                ignore = "no Vulkan driver: install mesa-vulkan-drivers"
            )]
            #[test]
            fn gpu() {
                if !crate::support::gpu::gpu_available(concat!(stringify!($name), "::gpu")) {
                    return;
                }
                super::$name(Backend::Gpu);
            }
        }
    };
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// docs/model.md §5's Fresnel reflectance, written out for these tests.
fn spec_r(cos_a: f64, m: f64) -> f64 {
    let cos_b = (1.0 - (1.0 - cos_a * cos_a) / (m * m)).sqrt();
    let s = (cos_a - m * cos_b) / (cos_a + m * cos_b);
    let p = (m * cos_a - cos_b) / (m * cos_a + cos_b);
    0.5 * s * s + 0.5 * p * p
}

// ---------------------------------------------------------------------------
// (a) A lit opaque sphere: ambient + diffuse + Phong highlight.

/// Unit sphere at the origin seen from y = -5. Light 1 is in front and above
/// to the right; light 2 is behind the sphere, so it never lights a visible
/// point (cos a < 0) although its mirror term cos b is > 0 near the
/// silhouette: by docs/model.md §5 it must add nothing at all. Shadows are off so that
/// only the cos a rule can stop light 2's highlight.
const SPHERE: &str = r#"
ambient = [0.1, 0.1, 0.1]
background = [0.32, 0.22, 0.12]

[render]
width = 9
height = 9
max_depth = MAX_DEPTH
shadows = "none"

[camera]
eye = [0.0, -5.0, 0.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 40.0

[[lights]]
position = [1.5, -4.0, 2.0]
intensity = [0.7, 0.6, 0.5]

[[lights]]
position = [0.0, 6.0, 0.0]
intensity = [0.8, 0.8, 0.8]

[materials.paint]
color = [0.9, 0.6, 0.3]
kd = 0.8
ks = 0.5
p = EXPONENT

[[objects]]
type = "ellipsoid"
center = [0.0, 0.0, 0.0]
axes = [1.0, 1.0, 1.0]
material = "paint"
"#;

fn sphere_scene(max_depth: u32, p: f64) -> vitrum::Scene {
    scene(
        &SPHERE
            .replace("MAX_DEPTH", &max_depth.to_string())
            .replace("EXPONENT", &format!("{p:?}")),
    )
}

/// What the hand computation found at one sphere pixel.
struct SpherePixel {
    intensity: DVec3,
    /// cos a and cos b = max(0, R.L) for lights 1 and 2.
    cos_a: [f64; 2],
    cos_b: [f64; 2],
}

/// The sphere's intensity at pixel (i, j) by hand, for Phong exponent `p`; `mirror` adds the
/// reflected ray's share (1 - KD) * r * IR with r = 1 (opaque) and IR = the
/// background, since a ray mirrored off a convex sphere escapes.
fn sphere_by_hand(s: &vitrum::Scene, i: u32, j: u32, mirror: bool, p: f64) -> SpherePixel {
    let (ia, bg) = (v(0.1, 0.1, 0.1), v(0.32, 0.22, 0.12));
    let (c, kd, ks) = (v(0.9, 0.6, 0.3), 0.8, 0.5);
    let lights = [
        (v(1.5, -4.0, 2.0), v(0.7, 0.6, 0.5)),
        (v(0.0, 6.0, 0.0), v(0.8, 0.8, 0.8)),
    ];
    let eye = v(0.0, -5.0, 0.0);
    let d = camera_ray(s, DVec3::Z, i, j, 0.5, 0.5);
    // |eye + t d| = 1: t^2 + 2 (eye.d) t + |eye|^2 - 1 = 0, nearer root.
    let b = eye.dot(d);
    let disc = b * b - (eye.dot(eye) - 1.0);
    assert!(disc > 0.0, "pixel ({i}, {j}) was chosen to hit the sphere");
    let t = -b - disc.sqrt();
    let hit = eye + t * d;
    let n = hit; // unit sphere: the outward normal is the point itself
    let r = d - 2.0 * d.dot(n) * n;
    let mut px = SpherePixel {
        intensity: ia * kd * c,
        cos_a: [0.0; 2],
        cos_b: [0.0; 2],
    };
    for (k, (pos, il)) in lights.iter().enumerate() {
        let l = (*pos - hit).normalize();
        let cos_a = n.dot(l);
        let cos_b = r.dot(l).max(0.0);
        (px.cos_a[k], px.cos_b[k]) = (cos_a, cos_b);
        if cos_a <= 0.0 {
            continue; // neither the diffuse nor the highlight term
        }
        // docs/model.md §1: 0^0 = 1, so p = 0 gives the full KS everywhere lit.
        let phong = if p == 0.0 { 1.0 } else { cos_b.powf(p) };
        px.intensity += *il * (kd * c * cos_a + ks * phong);
    }
    if mirror {
        px.intensity += (1.0 - kd) * 1.0 * bg;
    }
    px
}

known_answer!(lit_sphere_ambient_diffuse_and_highlight);
fn lit_sphere_ambient_diffuse_and_highlight(on: Backend) {
    for (max_depth, mirror) in [(0, false), (1, true)] {
        let s = sphere_scene(max_depth, 2.0);
        let out = on.render(&s);
        // (4, 4): the centre, straight along +y onto (0, -1, 0).
        // (4, 3): one row up, near light 1's highlight (cos b ~ 0.89).
        // (3, 2): lit by light 1; light 2 has cos a < 0 but cos b ~ 0.32.
        // (2, 5): lit by neither light (both cos a < 0): ambient (+ mirror) only.
        for (i, j) in [(4, 4), (4, 3), (3, 2), (2, 5)] {
            let px = sphere_by_hand(&s, i, j, mirror, 2.0);
            assert!(
                px.cos_a[1] < 0.0,
                "light 2 must sit behind every visible point"
            );
            let what = format!("sphere, max_depth {max_depth}");
            on.assert_pixel(&out, i, j, px.intensity, &what);
        }
        // The chosen pixels exercise the branches they are meant to.
        assert!(sphere_by_hand(&s, 4, 3, mirror, 2.0).cos_b[0] > 0.85);
        assert!(sphere_by_hand(&s, 3, 2, mirror, 2.0).cos_a[0] > 0.5);
        assert!(sphere_by_hand(&s, 2, 5, mirror, 2.0).cos_a[0] <= 0.0);
        // Light 2's highlight would be KS IL cos_b^2 ~ 0.5 * 0.8 * 0.1 = 0.04,
        // about ten levels, at (3, 2) and (2, 5) if it leaked in.
        for (i, j) in [(3, 2), (2, 5)] {
            assert!(sphere_by_hand(&s, i, j, mirror, 2.0).cos_b[1] > 0.3);
        }
        // A corner ray misses: the background.
        on.assert_pixel(&out, 0, 0, v(0.32, 0.22, 0.12), "sphere, missed corner");
    }
}

known_answer!(centre_pixel_of_the_sphere_by_the_numbers);
fn centre_pixel_of_the_sphere_by_the_numbers(on: Backend) {
    // The same scene's centre pixel with every number written out. The ray is
    // d = (0, 1, 0) from (0, -5, 0): it hits P = (0, -1, 0) with N = (0, -1, 0).
    // Light 1 at (1.5, -4, 2): P -> light = (1.5, -3, 2), |.| = sqrt(15.25).
    let len = 15.25f64.sqrt();
    let cos_a = 3.0 / len; // N . L = (0 * 1.5 + -1 * -3 + 0 * 2) / len
    // R = d - 2 (d.N) N = (0, 1, 0) - 2 (-1)(0, -1, 0) = (0, -1, 0) = N here,
    // so cos b = cos a.
    let cos_b = cos_a;
    let (kd, ks) = (0.8, 0.5);
    let c = [0.9, 0.6, 0.3];
    let il = [0.7, 0.6, 0.5];
    let mut want = [0.0; 3];
    for k in 0..3 {
        // IA KD C + IL (KD C cos a + KS cos b^2); light 2 has N.L2 = -1.
        want[k] = 0.1 * kd * c[k] + il[k] * (kd * c[k] * cos_a + ks * cos_b * cos_b);
    }
    let out = on.render(&sphere_scene(0, 2.0));
    let want = [quantize(want[0]), quantize(want[1]), quantize(want[2])];
    on.assert_bytes(&out, 4, 4, want, "sphere centre by the numbers");
}

known_answer!(phong_exponent_zero_is_a_constant_highlight);
fn phong_exponent_zero_is_a_constant_highlight(on: Backend) {
    // p = 0: cos_b^0 = 1 even where cos b = max(0, R.L) = 0 (docs/model.md §1: 0^0 = 1),
    // but still only for a light with cos a > 0.
    let s = sphere_scene(0, 0.0);
    let out = on.render(&s);
    // (3, 2): light 1 has cos b = 0 exactly; (4, 3): cos b ~ 0.89;
    // (2, 5): no light has cos a > 0, so no highlight at all.
    assert_eq!(sphere_by_hand(&s, 3, 2, false, 0.0).cos_b[0], 0.0);
    for (i, j) in [(3, 2), (4, 3), (2, 5)] {
        let px = sphere_by_hand(&s, i, j, false, 0.0);
        on.assert_pixel(&out, i, j, px.intensity, "sphere, p = 0");
    }
}

// ---------------------------------------------------------------------------
// (b) Fresnel at normal incidence, ior 1.5: r = ((1 - 1.5) / (1 + 1.5))^2 = 0.04.

#[test]
fn fresnel_normal_incidence_is_four_percent() {
    let d = v(0.0, 0.0, -1.0);
    let n = DVec3::Z; // facing the incoming ray
    // Air into glass, m = 1.5: cos_a = cos_b = 1, both terms (0.5 / 2.5)^2.
    let (r, t) = fresnel(d, n, 1.5);
    assert!((r - 0.04).abs() < 1e-15, "r = {r}");
    let t = t.expect("no total internal reflection at normal incidence");
    assert!(
        (t - d).length() < 1e-15,
        "T = {t}: a normal ray goes straight on"
    );
    // Glass into air, m = 1/1.5: ((1 - 2/3) / (1 + 2/3))^2 = (1/5)^2 = 0.04 too.
    let (r, t) = fresnel(d, n, 1.0 / 1.5);
    assert!((r - 0.04).abs() < 1e-15, "r = {r}");
    assert!((t.unwrap() - d).length() < 1e-15);
}

#[test]
fn fresnel_at_45_degrees_matches_the_textbook() {
    // Air to glass at 45 degrees: Rs = 0.0920, Rp = 0.0085, mean 0.0503
    // (the textbook values for n = 1.5), and Snell: sin b = sin 45 / 1.5.
    let h = 0.5f64.sqrt();
    let d = v(h, 0.0, -h);
    let (r, t) = fresnel(d, DVec3::Z, 1.5);
    assert!((r - spec_r(h, 1.5)).abs() < 1e-15, "r = {r}");
    assert!((r - 0.0503).abs() < 1e-4, "r = {r}");
    let t = t.expect("entering glass never reflects totally");
    assert!((t.length() - 1.0).abs() < 1e-12, "T is a unit vector");
    assert!(
        (t.x - h / 1.5).abs() < 1e-12,
        "Snell's law: sin b = {}",
        t.x
    );
    assert!(
        t.z < 0.0 && t.y == 0.0,
        "T goes on down in the plane of incidence"
    );
}

/// Looking straight down (1x1 image) onto the top face z = 0 of glass, with
/// an opaque floor 1 below it inside the glass. `ATTENUATION` makes the glass
/// absorb everything within 1, or leaves it clear.
const GLASS_TOP: &str = r#"
ambient = [0.5, 0.5, 0.5]
background = [1.0, 0.5, 0.25]

[render]
width = 1
height = 1
max_depth = 1
shadows = "none"

[camera]
eye = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 10.0

[materials.glass]
kd = 0.0
ior = 1.5
ATTENUATION

[materials.floor]
color = [0.2, 0.8, 0.4]

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [0.0, 10.0, 0.0]]
material = "glass"

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, -1.0], [10.0, -10.0, -1.0], [0.0, 10.0, -1.0]]
material = "floor"
"#;

known_answer!(fresnel_normal_incidence_in_a_rendered_scene);
fn fresnel_normal_incidence_in_a_rendered_scene(on: Backend) {
    let bg = v(1.0, 0.5, 0.25);
    // Absorbing glass (D = 0.5) with the floor 1 deep: max(0, 1 - 1/0.5) = 0,
    // so the refracted ray contributes nothing and the pixel is r * IR =
    // 0.04 * bg, IR being the background the upward reflection sees (KD = 0:
    // no ambient, no lights). 0.04 * 255 = 10.2, 0.02 * 255 = 5.1,
    // 0.01 * 255 = 2.55.
    let out = on.render(&scene(
        &GLASS_TOP.replace("ATTENUATION", "attenuation = 0.5"),
    ));
    on.assert_pixel(&out, 0, 0, 0.04 * bg, "absorbing glass seen head-on");
    on.assert_bytes(&out, 0, 0, [10, 5, 3], "absorbing glass, bytes");

    // Clear glass: the refracted ray (straight down) hits the floor, which
    // shows IA * KD * C = 0.5 * (0.2, 0.8, 0.4) = (0.1, 0.4, 0.2).
    let floor = 0.5 * v(0.2, 0.8, 0.4);
    let out = on.render(&scene(&GLASS_TOP.replace("ATTENUATION", "")));
    on.assert_pixel(
        &out,
        0,
        0,
        0.04 * bg + 0.96 * floor,
        "clear glass over a floor",
    );
    // Two secondary rays: the reflection and the refraction.
    assert_eq!(out.rays.secondary, 2);
}

// ---------------------------------------------------------------------------
// (c) Total internal reflection: r = 1 and no refracted ray.

#[test]
fn fresnel_total_internal_reflection() {
    // Glass to air (m = 1/1.5): the critical angle is asin(1/1.5) = 41.81 deg.
    let m = 1.0 / 1.5;
    for deg in [45.0f64, 60.0, 89.0] {
        let (sin, cos) = deg.to_radians().sin_cos();
        // 1 - (1 - cos^2)/m^2 = 1 - 2.25 sin^2 < 0 for sin > 2/3.
        assert!(1.0 - (1.0 - cos * cos) / (m * m) < 0.0);
        let (r, t) = fresnel(v(sin, 0.0, cos), v(0.0, 0.0, -1.0), m);
        assert_eq!(r, 1.0, "{deg} deg");
        assert!(t.is_none(), "{deg} deg: no refracted ray under TIR");
    }
    // Just below the critical angle light still gets out.
    let (sin, cos) = 41.0f64.to_radians().sin_cos();
    let (r, t) = fresnel(v(sin, 0.0, cos), v(0.0, 0.0, -1.0), m);
    assert!(r < 1.0 && t.is_some(), "41 deg: r = {r}");
}

/// The camera sits inside glass (`camera.medium`) at z = -1 and looks up
/// through the face z = 0 along (SIN, 0, COS), at that angle from the normal. Above is a blue
/// background, below an opaque floor at z = -3 lit by ambient only.
const INSIDE_GLASS: &str = r#"
ambient = [0.4, 0.4, 0.4]
background = [0.0, 0.0, 1.0]

[render]
width = 1
height = 1
max_depth = 1
shadows = "none"

[camera]
eye = [0.0, 0.0, -1.0]
look_at = [SIN, 0.0, COS_MINUS_1]
up = [0.0, 0.0, 1.0]
fov = 10.0
medium = "glass"

[materials.glass]
kd = 0.0
ior = 1.5

[materials.floor]
color = [0.6, 0.3, 0.12]

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [0.0, 10.0, 0.0]]
material = "glass"

[[objects]]
type = "triangle"
vertices = [[-20.0, -20.0, -3.0], [20.0, -20.0, -3.0], [0.0, 20.0, -3.0]]
material = "floor"
"#;

fn inside_glass(deg: f64) -> vitrum::Scene {
    let (sin, cos) = deg.to_radians().sin_cos();
    scene(
        &INSIDE_GLASS
            .replace("COS_MINUS_1", &format!("{:?}", cos - 1.0))
            .replace("SIN", &format!("{sin:?}")),
    )
}

known_answer!(total_internal_reflection_in_a_rendered_scene);
fn total_internal_reflection_in_a_rendered_scene(on: Backend) {
    // The floor as seen by any ray from inside: IA * C = 0.4 * (0.6, 0.3, 0.12).
    let floor = 0.4 * v(0.6, 0.3, 0.12);
    // 60 degrees > 41.8: r = 1, the reflection (down to the floor) is all
    // there is, and the blue background above must not show at all.
    let out = on.render(&inside_glass(60.0));
    on.assert_pixel(&out, 0, 0, floor, "TIR at 60 degrees");
    on.assert_bytes(
        &out,
        0,
        0,
        [61, 31, 12],
        "TIR at 60 degrees, bytes: no blue leaks through",
    );
    assert_eq!(out.rays.secondary, 1, "the reflected ray only");

    // 30 degrees: m = 1/1.5, r by docs/model.md §5, and the rest refracts out to the
    // background: r * floor + (1 - r) * blue.
    let r = spec_r(30.0f64.to_radians().cos(), 1.0 / 1.5);
    let out = on.render(&inside_glass(30.0));
    on.assert_pixel(
        &out,
        0,
        0,
        r * floor + (1.0 - r) * v(0.0, 0.0, 1.0),
        "30 degrees",
    );
    assert_eq!(out.rays.secondary, 2);
}

// ---------------------------------------------------------------------------
// (d) Attenuation max(0, 1 - d/D) along a ray inside a material.

/// Looking straight down through a slab between z = 0 (normal +z) and
/// z = -THICK (normal -z) at the background below.
const SLAB: &str = r#"
ambient = [0.0, 0.0, 0.0]
background = [0.8, 0.6, 1.0]

[render]
width = 1
height = 1
max_depth = 2
shadows = "none"

[camera]
eye = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 10.0

[materials.tinted]
kd = 0.0
ior = IOR
attenuation = DIST

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [0.0, 10.0, 0.0]]
material = "tinted"

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, -THICK], [0.0, 10.0, -THICK], [10.0, -10.0, -THICK]]
material = "tinted"
"#;

fn slab(ior: f64, attenuation: f64, thickness: f64) -> vitrum::Scene {
    scene(
        &SLAB
            .replace("IOR", &format!("{ior:?}"))
            .replace("DIST", &format!("{attenuation:?}"))
            .replace("THICK", &format!("{thickness:?}")),
    )
}

known_answer!(attenuation_through_a_slab);
fn attenuation_through_a_slab(on: Backend) {
    let bg = v(0.8, 0.6, 1.0);

    // ior = 1: m = 1 on both faces, so r = 0 and T = d; only the attenuation
    // is left: 1 - 1/4 = 0.75 -> (0.6, 0.45, 0.75) -> 153, 114.75, 191.25.
    let out = on.render(&slab(1.0, 4.0, 1.0));
    on.assert_pixel(&out, 0, 0, 0.75 * bg, "index-matched slab, d = 1, D = 4");
    on.assert_bytes(&out, 0, 0, [153, 115, 191], "index-matched slab, bytes");

    // ior = 1.5, d = 1, D = 4, max_depth = 2. By generation:
    //   0: top face, r = 0.04: 0.04 * IR0 + 0.96 * IT0
    //   1: IR0 goes up and escapes: bg.
    //      IT0 travels 1 in glass (fade 0.75), exits at the bottom, r = 0.04:
    //      IT0 = 0.75 * (0.04 * IR1 + 0.96 * IT1)
    //   2: IT1 goes down and escapes: bg. IR1 goes back up inside and hits the
    //      top at generation 2 = max_depth: local light only, which is 0 (KD = 0).
    // pixel = (0.04 + 0.96 * 0.75 * 0.96) bg = 0.7312 bg.
    let out = on.render(&slab(1.5, 4.0, 1.0));
    on.assert_pixel(&out, 0, 0, (0.04 + 0.96 * 0.75 * 0.96) * bg, "glass slab");

    // d = 3 > D = 2: max(0, 1 - 1.5) = 0, not negative. A negative factor
    // would subtract from the top face's reflection and clamp the pixel to 0.
    let out = on.render(&slab(1.5, 2.0, 3.0));
    on.assert_pixel(&out, 0, 0, 0.04 * bg, "slab thicker than D");
}

/// The camera itself sits in an absorbing medium (D = 8) and looks at an
/// opaque wall 2 away; OBJECTS is either the wall or nothing.
const INK: &str = r#"
ambient = [1.0, 1.0, 1.0]
background = [0.5, 0.5, 0.5]

[render]
width = 1
height = 1
shadows = "none"

[camera]
eye = [0.0, -2.0, 0.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 10.0
medium = "ink"

[materials.ink]
ior = 1.0
attenuation = 8.0

[materials.wall]
color = [0.8, 0.44, 0.24]

OBJECTS
"#;

known_answer!(attenuation_of_a_primary_ray_in_the_camera_medium);
fn attenuation_of_a_primary_ray_in_the_camera_medium(on: Backend) {
    let wall = r#"
[[objects]]
type = "triangle"
vertices = [[-5.0, 0.0, -5.0], [5.0, 0.0, -5.0], [0.0, 0.0, 5.0]]
material = "wall"
"#;
    // IA * KD * C faded by 1 - 2/8 = 0.75: (0.6, 0.33, 0.18).
    let out = on.render(&scene(&INK.replace("OBJECTS", wall)));
    on.assert_pixel(
        &out,
        0,
        0,
        0.75 * v(0.8, 0.44, 0.24),
        "wall seen through ink",
    );
    // With nothing to hit the distance in ink is infinite: black, not the
    // grey background.
    let out = on.render(&scene(&INK.replace("OBJECTS", "")));
    on.assert_bytes(&out, 0, 0, [0, 0, 0], "nothing to hit in ink");
}

// ---------------------------------------------------------------------------
// (e) Shadow modes.

/// A white-ish floor point P = (0, 0, 0) seen from the side, under a light
/// straight above at (0, 0, LIGHT_Z), with a horizontal slab between z = 1
/// (bottom face, normal -z) and z = 2 (top face, normal +z). The camera ray
/// stays below z = 0.5, so only the shadow ray meets the slab.
const SHADOW: &str = r#"
ambient = [0.12, 0.12, 0.12]
background = [0.0, 0.0, 0.0]

[render]
width = 1
height = 1
max_depth = 0
shadows = "MODE"

[camera]
eye = [5.0, 0.0, 0.5]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 10.0

[[lights]]
position = [0.0, 0.0, LIGHT_Z]
intensity = [0.6, 0.6, 0.6]

[materials.floor]
color = [1.0, 0.5, 0.25]

[materials.glass]
ior = 1.5
attenuation = 4.0

[materials.ink]
ior = 1.0
attenuation = 8.0

[materials.stone]
color = [0.5, 0.5, 0.5]

[[objects]]
type = "triangle"
vertices = [[-20.0, -20.0, 0.0], [20.0, -20.0, 0.0], [0.0, 20.0, 0.0]]
material = "floor"

[[objects]]
type = "triangle"
vertices = [[-3.0, -3.0, 2.0], [3.0, -3.0, 2.0], [0.0, 3.0, 2.0]]
material = "SLAB"
OUTSIDE

[[objects]]
type = "triangle"
vertices = [[-3.0, -3.0, 1.0], [0.0, 3.0, 1.0], [3.0, -3.0, 1.0]]
material = "SLAB"
OUTSIDE
"#;

fn shadow_scene(mode: &str, slab: &str, outside: bool, light_z: f64) -> vitrum::Scene {
    scene(
        &SHADOW
            .replace("MODE", mode)
            .replace("SLAB", slab)
            .replace("OUTSIDE", if outside { "outside = \"ink\"" } else { "" })
            .replace("LIGHT_Z", &format!("{light_z:?}")),
    )
}

/// The floor pixel for visibility `vis`: IA KD C + vis IL KD C cos a, with
/// KD = 1, cos a = 1 (light straight above, N = +z) and KS = 0.
fn floor_by_hand(vis: f64) -> DVec3 {
    let c = v(1.0, 0.5, 0.25);
    0.12 * c + vis * 0.6 * c
}

known_answer!(shadow_modes_under_a_glass_slab);
fn shadow_modes_under_a_glass_slab(on: Backend) {
    let cases = [
        // none: every light is visible.
        ("none", 1.0),
        // solid: the slab lies between P and the light.
        ("solid", 0.0),
        // realistic: crossing z = 1 enters the slab (leaves air: no
        // attenuation); crossing z = 2 leaves glass after d = 1: 1 - 1/4.
        ("realistic", 0.75),
    ];
    for (mode, vis) in cases {
        let out = on.render(&shadow_scene(mode, "glass", false, 10.0));
        on.assert_pixel(&out, 0, 0, floor_by_hand(vis), &format!("shadows = {mode}"));
    }
}

known_answer!(realistic_shadow_of_an_opaque_blocker_is_black);
fn realistic_shadow_of_an_opaque_blocker_is_black(on: Backend) {
    // The same slab made of an opaque material: vis = 0, ambient only.
    let out = on.render(&shadow_scene("realistic", "stone", false, 10.0));
    on.assert_pixel(&out, 0, 0, floor_by_hand(0.0), "opaque slab");
}

known_answer!(realistic_shadow_ignores_crossings_beyond_the_light);
fn realistic_shadow_ignores_crossings_beyond_the_light(on: Backend) {
    // Light at z = 1.5, inside the slab: the crossing at z = 2 is beyond it and
    // ignored, and the stretch from the last crossing (z = 1, entering, which
    // leaves air) up to the light is not attenuated (docs/model.md §8): vis = 1.
    let out = on.render(&shadow_scene("realistic", "glass", false, 1.5));
    on.assert_pixel(&out, 0, 0, floor_by_hand(1.0), "light inside the slab");
}

known_answer!(realistic_shadow_attenuates_the_medium_being_left);
fn realistic_shadow_attenuates_the_medium_being_left(on: Backend) {
    // The slab's outside is "ink" (D = 8). At z = 1 the shadow ray enters the
    // slab and so leaves ink after d = 1 from P: 1 - 1/8; at z = 2 it leaves
    // glass after d = 1: 1 - 1/4 (docs/model.md §8: the medium being left attenuates).
    let vis = (1.0 - 1.0 / 8.0) * (1.0 - 1.0 / 4.0);
    let out = on.render(&shadow_scene("realistic", "glass", true, 10.0));
    on.assert_pixel(&out, 0, 0, floor_by_hand(vis), "slab in ink");
}

// ---------------------------------------------------------------------------
// (f) A z-clipped hyperboloid: the near root is clipped, the far one is seen.

/// x^2 + y^2 - z^2 = 1 clipped to -1 <= z <= 1: an open tube, radius 1 at
/// the waist and sqrt(2) at the rims. The camera at (-3, 0, 2) is outside the
/// sheet, above the rim, and looks at Q = (1, 0, 0) on the far wall's inner
/// side. Along x = -3 + 4s, z = 2 - 2s the line meets the sheet where
/// (4s - 3)^2 - (2 - 2s)^2 = 1, i.e. 3s^2 - 4s + 1 = 0: s = 1/3 (z = 4/3,
/// above the rim: clipped) and s = 1 (Q). A light on the axis at (0, 0, 0.5)
/// lights the inside.
const TUBE: &str = r#"
ambient = [0.12, 0.12, 0.12]
background = [0.0, 0.0, 1.0]

[render]
width = 1
height = 1
max_depth = 0
shadows = "realistic"

[camera]
eye = [-3.0, 0.0, 2.0]
look_at = [1.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 10.0

[[lights]]
position = [0.0, 0.0, 0.5]
intensity = [0.8, 0.8, 0.8]

[materials.tube]
color = [1.0, 0.6, 0.2]
kd = 1.0
ks = 0.5
p = 2

[[objects]]
type = "hyperboloid"
center = [0.0, 0.0, 0.0]
axes = [1.0, 1.0, 1.0]
Z_RANGE
material = "tube"
"#;

known_answer!(clipped_hyperboloid_shows_its_far_inner_side);
fn clipped_hyperboloid_shows_its_far_inner_side(on: Backend) {
    let c = v(1.0, 0.6, 0.2);
    // At Q = (1, 0, 0): n_out = (x, y, -z) normalised = (1, 0, 0). The ray
    // d = (4, 0, -2)/sqrt(20) has d.n_out > 0 (exits), so N = (-1, 0, 0).
    // L = ((0, 0, 0.5) - Q)/|.| = (-1, 0, 0.5)/sqrt(1.25): cos a = 1/sqrt(1.25).
    // R = d - 2 (d.N) N = (4 - 8, 0, -2)/sqrt(20) = (-4, 0, -2)/sqrt(20):
    // cos b = (4 - 1)/(sqrt(20) sqrt(1.25)) = 3/5.
    let cos_a = 1.0 / 1.25f64.sqrt();
    let cos_b: f64 = 0.6;
    // The shadow ray from Q to the light: (1 - s)^2 - (0.5 s)^2 = 1 only at
    // s = 0 and s = 8/3 > 1, so nothing is in the way.
    let want = 0.12 * c + 0.8 * (c * cos_a + 0.5 * cos_b * cos_b);
    let out = on.render(&scene(&TUBE.replace("Z_RANGE", "z_range = [-1.0, 1.0]")));
    on.assert_pixel(&out, 0, 0, want, "inside of the open tube");

    // Unclipped, the same ray stops at the near root s = 1/3, P = (-5/3, 0, 4/3),
    // on the outside of the flared sheet: n_out ~ (-5/3, 0, -4/3) faces the
    // camera and points away from the light (N.(light - P) = (-5/3)(5/3) +
    // (-4/3)(-5/6) < 0), so only ambient is left.
    let out = on.render(&scene(&TUBE.replace("Z_RANGE", "")));
    on.assert_pixel(&out, 0, 0, 0.12 * c, "unclipped sheet, near root");
}

// ---------------------------------------------------------------------------
// (g) Checker parity.

/// Looking straight down (fov 90, 4x4) at the unit square: pixel (i, j) sees
/// X = (i + 0.5)/4, Y = 1 - (j + 0.5)/4 on a triangle that covers it.
/// Ambient 1 and KD = 1, no lights: each pixel is its texel colour.
const BOARD: &str = r#"
ambient = [1.0, 1.0, 1.0]
background = [0.0, 0.0, 0.0]

[render]
width = 4
height = 4
max_depth = 0
shadows = "none"

[camera]
eye = [0.5, 0.5, 0.5]
look_at = [0.5, 0.5, 0.0]
up = [0.0, 1.0, 0.0]
fov = 90.0

[materials.board]
texture = { checker = [[0.8, 0.2, 0.4], [0.12, 0.72, 0.32]], repeat = REPEAT }

[[objects]]
type = "triangle"
vertices = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
UV
material = "board"
"#;

known_answer!(checker_first_colour_on_even_cells);
fn checker_first_colour_on_even_cells(on: Backend) {
    let first = v(0.8, 0.2, 0.4);
    let second = v(0.12, 0.72, 0.32);
    // (uv attribute, repeat, (u, v) as a function of the hit point (X, Y)).
    type Map = fn(f64, f64) -> (f64, f64);
    let cases: [(&str, f64, Map); 3] = [
        // Default uv [[0,0],[1,0],[0,1]] is barycentric: u = X/2, v = Y/2.
        ("", 4.0, |x, y| (x / 2.0, y / 2.0)),
        // Explicit uv = position: u = X, v = Y.
        ("uv = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]", 2.0, |x, y| {
            (x, y)
        }),
        // Negative u only: u = X - 1 in [-1, 0], so floor(2u) is -2 or -1 (a
        // truncation towards zero would flip the parity), v = Y.
        (
            "uv = [[-1.0, 0.0], [1.0, 0.0], [-1.0, 2.0]]",
            2.0,
            |x, y| (x - 1.0, y),
        ),
    ];
    for (uv, rep, map) in cases {
        let repeat = format!("[{rep:?}, {rep:?}]");
        let s = scene(&BOARD.replace("UV", uv).replace("REPEAT", &repeat));
        let out = on.render(&s);
        let mut seen = [false; 2];
        for j in 0..4 {
            for i in 0..4 {
                let (u, v) = map((f64::from(i) + 0.5) / 4.0, 1.0 - (f64::from(j) + 0.5) / 4.0);
                let cell = (u * rep).floor() as i64 + (v * rep).floor() as i64;
                let even = cell.rem_euclid(2) == 0;
                seen[usize::from(!even)] = true;
                let want = if even { first } else { second };
                let what = format!("checker {uv:?}, cell sum {cell}");
                on.assert_pixel(&out, i, j, want, &what);
            }
        }
        assert_eq!(seen, [true, true], "both colours appear");
    }
}

// ---------------------------------------------------------------------------
// (h) Supersampling: the mean of the clamped samples, rounded half up.

known_answer!(supersampling_averages_clamped_samples);
fn supersampling_averages_clamped_samples(on: Backend) {
    // One pixel, samples = 2: offsets (0.25, 0.25), (0.75, 0.25), (0.25, 0.75),
    // (0.75, 0.75). With fov 90 looking down from height 0.5 at (0.5, 0.5),
    // sub-pixel (sx, sy) sees X = 0.5 + 0.5 (2 sx - 1), Y = 0.5 - 0.5 (2 sy - 1),
    // i.e. the four quarter-centres of the unit square. A checker (repeat 2,
    // uv = position) colours them; a light at (0.25, 0.75, 0.5) right above
    // the first sample lights them unequally.
    let toml = r#"
ambient = [0.3, 0.3, 0.3]

[render]
width = 1
height = 1
samples = 2
max_depth = 0
shadows = "none"

[camera]
eye = [0.5, 0.5, 0.5]
look_at = [0.5, 0.5, 0.0]
up = [0.0, 1.0, 0.0]
fov = 90.0

[[lights]]
position = [0.25, 0.75, 0.5]
intensity = [1.0, 1.0, 1.0]

[materials.board]
texture = { checker = [[1.6, 0.3, 0.5], [0.2, 0.9, 1.4]], repeat = [2.0, 2.0] }

[[objects]]
type = "triangle"
vertices = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
uv = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]
material = "board"
"#;
    let colours = [v(1.6, 0.3, 0.5), v(0.2, 0.9, 1.4)];
    let light = v(0.25, 0.75, 0.5);
    let mut clamped = DVec3::ZERO;
    let mut unclamped = DVec3::ZERO;
    for b in 0..2 {
        for a in 0..2 {
            let (sx, sy) = ((f64::from(a) + 0.5) / 2.0, (f64::from(b) + 0.5) / 2.0);
            let p = v(
                0.5 + 0.5 * (2.0 * sx - 1.0),
                0.5 - 0.5 * (2.0 * sy - 1.0),
                0.0,
            );
            let cell = (2.0 * p.x).floor() + (2.0 * p.y).floor();
            let c = colours[cell as usize % 2];
            // IA C + IL C cos a, cos a = N.L = (0.5 - 0) / |light - p|.
            let cos_a = 0.5 / (light - p).length();
            let sample = 0.3 * c + c * cos_a;
            clamped += sample.clamp(DVec3::ZERO, DVec3::ONE) / 4.0;
            unclamped += sample / 4.0;
        }
    }
    let out = on.render(&scene(toml));
    assert_eq!(out.rays.primary, 4);
    on.assert_pixel(&out, 0, 0, clamped, "2x2 supersampling");
    // The case has teeth: clamping after averaging would give other bytes.
    assert_ne!(rgb8(clamped), rgb8(unclamped));
}

#[test]
fn quantisation_rounds_half_up() {
    // floor(255 v + 0.5): where 255 v is exactly k + 0.5 the byte is k + 1
    // (half up, not half to even).
    let mut exact = 0;
    for k in 0..255u32 {
        let v = (f64::from(k) + 0.5) / 255.0;
        if 255.0 * v == f64::from(k) + 0.5 {
            exact += 1;
            assert_eq!(u32::from(vitrum::cpu::quantize(v)), k + 1, "k = {k}");
        }
    }
    assert!(
        exact > 100,
        "enough exact half-way cases were checked: {exact}"
    );
    assert_eq!(vitrum::cpu::quantize(0.5), 128);
    assert_eq!(vitrum::cpu::quantize(1.0), 255);
    assert_eq!(vitrum::cpu::quantize(0.0), 0);
}

// ---------------------------------------------------------------------------
// (i) The cutoff: a ray whose path weight equals it is traced.

/// Two opaque half-mirrors (KD = 0.5, r = 1): A at z = 0 facing up, B at
/// z = 2 facing down; the camera between them looks down at A. Path weights:
/// the ray reflected off A has 0.5, the one off B then 0.25 (both exact in
/// binary). max_depth = 2 stops the chain at the third hit.
const MIRRORS: &str = r#"
ambient = [1.0, 1.0, 1.0]
background = [0.0, 0.0, 0.0]

[render]
width = 1
height = 1
max_depth = 2
shadows = "none"
cutoff = CUTOFF

[camera]
eye = [0.0, 0.0, 1.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 10.0

[materials.a]
color = [0.44, 0.22, 0.14]
kd = 0.5

[materials.b]
color = [0.2, 0.6, 0.8]
kd = 0.5

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [0.0, 10.0, 0.0]]
material = "a"

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 2.0], [0.0, 10.0, 2.0], [10.0, -10.0, 2.0]]
material = "b"
"#;

known_answer!(cutoff_traces_a_ray_of_exactly_that_weight);
fn cutoff_traces_a_ray_of_exactly_that_weight(on: Backend) {
    // The smallest f64 cutoff above `x`, on both backends. The GPU keeps
    // the cutoff in f32 rounded up (`gpu::encode`), so that it traces no ray
    // the CPU would not; rounded to nearest, next_up(0.25) arrived as 0.25
    // and the 0.25 ray was traced: [83, 73, 73] against [69, 66, 69] by
    // hand, 14 levels.
    let next_up = |x: f64| f64::from_bits(x.to_bits() + 1);
    // Local light of each mirror: IA KD C.
    let la = 0.5 * v(0.44, 0.22, 0.14);
    let lb = 0.5 * v(0.2, 0.6, 0.8);
    let cases = [
        // Both secondaries traced: LA + 0.5 (LB + 0.5 LA).
        (0.25, la + 0.5 * (lb + 0.5 * la), 2),
        // Weight 0.25 < cutoff: the second bounce is skipped.
        (next_up(0.25), la + 0.5 * lb, 1),
        (0.5, la + 0.5 * lb, 1),
        // Weight 0.5 < cutoff: no secondary ray at all.
        (next_up(0.5), la, 0),
    ];
    for (cutoff, want, secondary) in cases {
        let out = on.render(&scene(&MIRRORS.replace("CUTOFF", &format!("{cutoff:?}"))));
        on.assert_pixel(&out, 0, 0, want, &format!("cutoff {cutoff:?}"));
        assert_eq!(out.rays.secondary, secondary, "cutoff {cutoff:?}");
    }
}

// ---------------------------------------------------------------------------
// (j) `outside` media: n1 and n2 come from the surface.

/// Glass (ior 1.5) whose face z = 0 has a dense medium (ior 3) in front of
/// it, and an opaque floor at z = -3 inside the glass. The camera looks at
/// the face at 45 degrees: from above in air (EYE_Z = 1), or from inside the
/// glass below (EYE_Z = -1 with `camera.medium`).
const DENSE: &str = r#"
ambient = [0.5, 0.5, 0.5]
background = [0.8, 0.6, 0.4]

[render]
width = 1
height = 1
max_depth = 1
shadows = "none"

[camera]
eye = [-1.0, 0.0, EYE_Z]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 10.0
MEDIUM

[materials.glass]
kd = 0.0
ior = 1.5
ATTENUATION

[materials.dense]
ior = 3.0

[materials.floor]
color = [0.5, 0.3, 0.14]

[[objects]]
type = "triangle"
vertices = [[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [0.0, 10.0, 0.0]]
material = "glass"
outside = "dense"

[[objects]]
type = "triangle"
vertices = [[-20.0, -20.0, -3.0], [20.0, -20.0, -3.0], [0.0, 20.0, -3.0]]
material = "floor"
"#;

known_answer!(outside_medium_sets_the_indices_when_entering);
fn outside_medium_sets_the_indices_when_entering(on: Backend) {
    // From above, entering: n1 = 3 (outside), n2 = 1.5, m = 0.5. At 45 deg
    // 1 - (1 - 1/2)/0.25 = -1 < 0: total internal reflection, r = 1, so the
    // pixel is the background the reflection sees. (Had the tracer taken
    // n1 = 1 from the air the ray travels in, r would be 0.05 and the
    // absorbing glass would leave 0.05 * bg: the floor lies at least 3 deep,
    // beyond D = 1.)
    let s = scene(
        &DENSE
            .replace("EYE_Z", "1.0")
            .replace("MEDIUM", "")
            .replace("ATTENUATION", "attenuation = 1.0"),
    );
    let out = on.render(&s);
    on.assert_pixel(
        &out,
        0,
        0,
        v(0.8, 0.6, 0.4),
        "entering from a dense outside",
    );
    assert_eq!(out.rays.secondary, 1, "TIR: no refracted ray");
}

known_answer!(outside_medium_sets_the_indices_when_exiting);
fn outside_medium_sets_the_indices_when_exiting(on: Backend) {
    // From inside the glass, exiting: n1 = 1.5, n2 = 3, m = 2, cos a = 1/sqrt 2:
    // no TIR (into the denser medium), r by docs/model.md §5 (~0.1227). The reflection
    // stays in the glass and sees the floor (IA C); the refraction goes on in
    // the dense medium and sees the background. (With n2 = 1 from air this
    // would be TIR at 45 deg and the pixel the floor alone.)
    let s = scene(
        &DENSE
            .replace("EYE_Z", "-1.0")
            .replace("MEDIUM", "medium = \"glass\"")
            .replace("ATTENUATION", ""),
    );
    let r = spec_r(0.5f64.sqrt(), 2.0);
    assert!((r - 0.1227).abs() < 1e-3, "r = {r}");
    let floor = 0.5 * v(0.5, 0.3, 0.14);
    let out = on.render(&s);
    on.assert_pixel(
        &out,
        0,
        0,
        r * floor + (1.0 - r) * v(0.8, 0.6, 0.4),
        "exiting into dense",
    );
    assert_eq!(out.rays.secondary, 2);
}
