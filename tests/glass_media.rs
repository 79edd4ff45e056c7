//! Coloured absorption, dispersion and environment light (docs/model.md
//! §5.10–§5.12): known answers worked out here by hand from the model, on
//! the CPU exactly and on the GPU within a level, the GPU against the CPU on
//! a scene with all three, and the refusals of bad settings.

mod support;

use std::sync::Arc;

use glam::DVec3;
use support::gpu::{compare, gpu_available, gpu_render};
use support::known::{camera_ray, quantize, render, rgb8};
use vitrum::Scene;
use vitrum::gpu::Variant;
use vitrum::scene::{EnvImage, Environment, Material};

/// A slab of `thickness` between the planes x = 0 and x = thickness (two
/// quads with outward normals -x and +x), of material "slab", seen from
/// x = -5 along +x through a 3x3 image; `slab` is the material's TOML.
fn slab_scene(slab: &str, thickness: f64, background: DVec3) -> Scene {
    let b = background;
    let t = thickness;
    support::scene(&format!(
        "background = [{:?}, {:?}, {:?}]\n\
         [render]\nwidth = 3\nheight = 3\nmax_depth = 4\nshadows = \"none\"\n\
         [camera]\neye = [-5.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]\nfov = 6.0\n\
         [materials.slab]\n{slab}\n\
         [[objects]]\ntype = \"quad\"\ncorner = [0.0, -20.0, -20.0]\nedge_u = [0.0, 0.0, 40.0]\nedge_v = [0.0, 40.0, 0.0]\nmaterial = \"slab\"\n\
         [[objects]]\ntype = \"quad\"\ncorner = [{t:?}, -20.0, -20.0]\nedge_u = [0.0, 40.0, 0.0]\nedge_v = [0.0, 0.0, 40.0]\nmaterial = \"slab\"\n",
        b.x, b.y, b.z
    ))
}

/// Each pixel of a slab render against `want(path length inside)`.
fn check_slab(scene: &Scene, thickness: f64, want: impl Fn(f64) -> DVec3, gpu: bool) {
    let r = if gpu {
        gpu_render(scene, 0)
    } else {
        render(scene)
    };
    for j in 0..3 {
        for i in 0..3 {
            let d = camera_ray(scene, DVec3::Z, i, j, 0.5, 0.5);
            // Straight through (ior 1 bends nothing and reflects nothing).
            let inside = thickness / d.x;
            let expected = rgb8(want(inside));
            let got = r.image.pixel(i, j);
            let off = (0..3).map(|k| got[k].abs_diff(expected[k])).max().unwrap();
            let allowed = if gpu { 1 } else { 0 };
            assert!(
                off <= allowed,
                "{} pixel ({i}, {j}): got {got:?}, expected {expected:?} (path {inside})",
                if gpu { "GPU" } else { "CPU" }
            );
        }
    }
}

const AMBER: DVec3 = DVec3::new(0.45, 0.68, 0.92);

fn amber_slab() -> &'static str {
    "kd = 0.0\nior = 1.0\nabsorption = { color = [0.45, 0.68, 0.92], distance = 1.5 }"
}

/// Beer–Lambert by hand: each channel keeps c^(d/D).
fn beer(c: DVec3, d: f64, big_d: f64) -> DVec3 {
    DVec3::new(
        c.x.powf(d / big_d),
        c.y.powf(d / big_d),
        c.z.powf(d / big_d),
    )
}

#[test]
fn absorption_through_a_slab_of_known_thickness() {
    let bg = DVec3::new(0.8, 0.9, 0.95);
    let s = slab_scene(amber_slab(), 2.0, bg);
    check_slab(&s, 2.0, |d| bg * beer(AMBER, d, 1.5), false);
    // At the distance D itself, white light becomes the colour.
    let s = slab_scene(amber_slab(), 1.5, DVec3::ONE);
    let centre = render(&s).image.pixel(1, 1);
    assert_eq!(
        centre,
        rgb8(AMBER),
        "a path of length D turns white into the colour"
    );
}

/// The slab of both absorptions: its factors multiply, `(1 - d/A) c^(d/D)`.
fn check_both_absorptions(gpu: bool) {
    let bg = DVec3::new(0.8, 0.9, 0.95);
    let slab = format!("{}\nattenuation = 5.0", amber_slab());
    let s = slab_scene(&slab, 2.0, bg);
    check_slab(&s, 2.0, |d| bg * (1.0 - d / 5.0) * beer(AMBER, d, 1.5), gpu);
}

#[test]
fn absorption_and_linear_attenuation_multiply() {
    check_both_absorptions(false);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn absorption_through_a_slab_on_the_gpu() {
    if !gpu_available("absorption_through_a_slab_on_the_gpu") {
        return;
    }
    let bg = DVec3::new(0.8, 0.9, 0.95);
    let s = slab_scene(amber_slab(), 2.0, bg);
    check_slab(&s, 2.0, |d| bg * beer(AMBER, d, 1.5), true);
    check_both_absorptions(true);
}

/// A white floor (z = 0) lit from (0, 0, 10) through an absorbing slab
/// between z = 1 and z = 1 + thickness, seen from below the slab.
fn shadow_scene(thickness: f64) -> Scene {
    let top = 1.0 + thickness;
    support::scene(&format!(
        "[render]\nwidth = 5\nheight = 3\nmax_depth = 0\nshadows = \"realistic\"\n\
         [camera]\neye = [0.0, -2.0, 0.5]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]\nfov = 20.0\n\
         [[lights]]\nposition = [0.0, 0.0, 10.0]\nintensity = [0.9, 0.9, 0.9]\n\
         [materials.floor]\nkd = 1.0\n\
         [materials.slab]\n{}\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-50.0, -50.0, 0.0]\nedge_u = [100.0, 0.0, 0.0]\nedge_v = [0.0, 100.0, 0.0]\nmaterial = \"floor\"\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-50.0, -50.0, 1.0]\nedge_u = [0.0, 100.0, 0.0]\nedge_v = [100.0, 0.0, 0.0]\nmaterial = \"slab\"\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-50.0, -50.0, {top:?}]\nedge_u = [100.0, 0.0, 0.0]\nedge_v = [0.0, 100.0, 0.0]\nmaterial = \"slab\"\n",
        amber_slab()
    ))
}

fn check_shadow(gpu: bool) {
    let thickness = 0.75;
    let s = shadow_scene(thickness);
    let r = if gpu { gpu_render(&s, 0) } else { render(&s) };
    let eye = s.camera.eye;
    let light = DVec3::new(0.0, 0.0, 10.0);
    let mut checked = 0;
    for j in 0..3 {
        for i in 0..5 {
            let d = camera_ray(&s, DVec3::Z, i, j, 0.5, 0.5);
            if d.z >= 0.0 {
                continue;
            }
            let p = eye + d * (-eye.z / d.z);
            let to_light = light - p;
            let l = to_light.normalize();
            // The shadow ray crosses the slab along thickness / cos.
            let inside = thickness / l.z;
            let want = 0.9 * l.z * beer(AMBER, inside, 1.5);
            let expected = rgb8(want);
            let got = r.image.pixel(i, j);
            let off = (0..3).map(|k| got[k].abs_diff(expected[k])).max().unwrap();
            assert!(
                off <= u8::from(gpu),
                "pixel ({i}, {j}): got {got:?}, expected {expected:?}: the shadow is tinted by c^(d/D)"
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "the camera sees the floor");
}

#[test]
fn realistic_shadows_are_tinted_by_absorption() {
    check_shadow(false);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn realistic_shadows_are_tinted_on_the_gpu() {
    if gpu_available("realistic_shadows_are_tinted_on_the_gpu") {
        check_shadow(true);
    }
}

#[test]
fn inside_an_absorbing_body_only_a_clear_channel_sees_the_background() {
    // The camera sits inside a body of absorption colour (1, 0.5, 1): an
    // escaping ray travels an infinite distance, so green is gone and red
    // and blue, which do not absorb, keep the background.
    let s = support::scene(
        "background = [0.6, 0.6, 0.6]\n[render]\nwidth = 3\nheight = 3\n\
         [camera]\neye = [0.0, 0.0, 0.0]\nlook_at = [1.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]\nfov = 30.0\nmedium = \"water\"\n\
         [materials.water]\nkd = 0.0\nior = 1.0\nabsorption = { color = [1.0, 0.5, 1.0], distance = 1.0 }\n",
    );
    let want = [quantize(0.6), 0, quantize(0.6)];
    assert_eq!(render(&s).image.pixel(1, 1), want);
    if gpu_available("inside_an_absorbing_body_only_a_clear_channel_sees_the_background") {
        assert_eq!(gpu_render(&s, 0).image.pixel(1, 1), want);
    }
}

#[test]
fn the_cauchy_fit_keeps_ior_and_the_abbe_number() {
    let m = Material {
        name: "flint".into(),
        color: DVec3::ONE,
        kd: 0.0,
        ks: 0.0,
        p: 1.0,
        ior: Some(1.62),
        attenuation: None,
        absorption: None,
        abbe: Some(36.4),
        texture: None,
        caustics: false,
    };
    let n = |nm| m.ior_at(nm).unwrap();
    assert!((n(587.6) - 1.62).abs() < 1e-12, "n_d is the ior");
    let abbe = (n(587.6) - 1.0) / (n(486.1) - n(656.3));
    assert!(
        (abbe - 36.4).abs() < 1e-9,
        "the fit's Abbe number is {abbe}"
    );
    // Blue bends more than green, green more than red.
    let rgb = m.ior_rgb().unwrap();
    assert!(rgb.z > rgb.y && rgb.y > rgb.x, "{rgb:?}");
    // The Khronos form of the same law: n(λ) = n_d + (n_d - 1)/V (523655/λ² - 1.5168).
    let khronos = 1.62 + 0.62 / 36.4 * (523_655.0 / (546.1_f64 * 546.1) - 1.5168);
    assert!(
        (rgb.y - khronos).abs() < 2e-4,
        "{} against {khronos}",
        rgb.y
    );
    let clear = Material { abbe: None, ..m };
    assert_eq!(clear.ior_rgb().unwrap(), DVec3::splat(1.62));
}

/// An equirectangular environment of `width x width/2` that is black but
/// for a one-texel bright column at azimuth `azimuth` (radians).
fn stripe_environment(width: u32, azimuth: f64) -> Environment {
    let height = width / 2;
    let u = 0.5 - azimuth / std::f64::consts::TAU;
    let u = u - u.floor();
    let column = ((u * f64::from(width)).floor() as u32).min(width - 1);
    let mut texels = vec![[0.0f32; 3]; (width * height) as usize];
    for y in 0..height {
        texels[(y * width + column) as usize] = [1.0, 1.0, 1.0];
    }
    Environment {
        source: "stripe".into(),
        image: Arc::new(EnvImage {
            width,
            height,
            texels,
        }),
        rotate: 0.0,
        intensity: 1.0,
    }
}

/// `d` refracted through a surface with unit normal `n` facing it, `m = n2/n1`.
fn refract(d: DVec3, n: DVec3, m: f64) -> Option<DVec3> {
    let cos_a = -d.dot(n);
    let k = 1.0 - (1.0 - cos_a * cos_a) / (m * m);
    (k >= 0.0).then(|| (d / m + (cos_a / m - k.sqrt()) * n).normalize())
}

/// A triangular prism along z (apex angle 60°, side 4, turned by `turn`
/// degrees about z) of material "prism", seen from x = -8 along +x through
/// a single row of `width` pixels; the environment is set by the caller.
fn prism_scene(width: u32, turn: f64) -> (Scene, [DVec3; 3]) {
    let (c, s) = (turn.to_radians().cos(), turn.to_radians().sin());
    let rot = |x: f64, y: f64| DVec3::new(c * x - s * y, s * x + c * y, 0.0);
    // Apex towards +y, base towards -y, centroid at the origin.
    let h = 4.0 * 3f64.sqrt() / 2.0;
    let corners = [
        rot(0.0, 2.0 * h / 3.0),
        rot(-2.0, -h / 3.0),
        rot(2.0, -h / 3.0),
    ];
    let z = DVec3::Z * 6.0;
    let v = |p: DVec3| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z);
    let mut objects = String::new();
    // The three sides, outward normals (b - a) x z for a counter-clockwise
    // triangle... taken as edge_u = z, edge_v = b - a gives z x (b - a).
    for k in 0..3 {
        let (a, b) = (corners[k], corners[(k + 1) % 3]);
        objects += &format!(
            "[[objects]]\ntype = \"quad\"\ncorner = {}\nedge_u = {}\nedge_v = {}\nmaterial = \"prism\"\n",
            v(a - z),
            v(b - a),
            v(2.0 * z)
        );
    }
    // Caps: outward -z at the bottom, +z at the top.
    let [a, b, cc] = corners;
    objects += &format!(
        "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"prism\"\n",
        v(a - z),
        v(cc - z),
        v(b - z)
    );
    objects += &format!(
        "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"prism\"\n",
        v(a + z),
        v(b + z),
        v(cc + z)
    );
    let text = format!(
        "[render]\nwidth = {width}\nheight = 1\nmax_depth = 6\nshadows = \"none\"\n\
         [camera]\neye = [-8.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]\nfov = 0.05\n\
         [materials.prism]\nkd = 0.0\nior = 1.5\nabbe = 20.0\n{objects}"
    );
    (support::scene(&text), corners)
}

#[test]
fn a_dispersive_prism_separates_the_channels_by_the_predicted_angles() {
    let width = 241;
    // Turned so the central ray meets the first face near minimum deviation.
    let (mut s, corners) = prism_scene(width, -18.6);
    // The outward normals of the entry face (corners 0-1) and the exit
    // face (corners 2-0), from the geometry.
    let normal = |a: DVec3, b: DVec3| DVec3::new(-(b - a).y, (b - a).x, 0.0).normalize();
    let n_in = -normal(corners[0], corners[1]);
    let n_out = -normal(corners[2], corners[0]);
    assert!(n_in.x < 0.0 && n_out.x > 0.0, "{n_in:?} {n_out:?}");
    let iors = s.materials[0].ior_rgb().unwrap();
    let exit = |d: DVec3, n: f64| {
        let t = refract(d, n_in, n)?;
        refract(t, -n_out, 1.0 / n)
    };
    let azimuth = |d: DVec3| d.y.atan2(d.x);
    // The stripe where the central ray's green light leaves.
    let centre = camera_ray(&s, DVec3::Z, width / 2, 0, 0.5, 0.5);
    let target = azimuth(exit(centre, iors.y).expect("green passes the prism"));
    s.environment = Some(stripe_environment(3600, target));
    // Predicted: the column whose channel-k ray leaves closest to the stripe.
    let predicted = [0, 1, 2].map(|k| {
        (0..width)
            .min_by(|&a, &b| {
                let off = |i| {
                    let d = camera_ray(&s, DVec3::Z, i, 0, 0.5, 0.5);
                    exit(d, iors[k]).map_or(f64::INFINITY, |e| (azimuth(e) - target).abs())
                };
                off(a).total_cmp(&off(b))
            })
            .unwrap()
    });
    assert_eq!(predicted[1], width / 2);
    assert!(
        predicted[0].abs_diff(predicted[2]) >= 10,
        "the set-up separates red from blue by {} columns only",
        predicted[0].abs_diff(predicted[2])
    );
    let brightest =
        |image: &vitrum::Image, k: usize| (0..width).max_by_key(|&i| image.pixel(i, 0)[k]).unwrap();
    let mut renders = vec![("CPU", render(&s))];
    if gpu_available("a_dispersive_prism_separates_the_channels_by_the_predicted_angles") {
        renders.push(("GPU", gpu_render(&s, 0)));
    }
    for (backend, r) in renders {
        let seen = [0, 1, 2].map(|k| brightest(&r.image, k));
        for k in 0..3 {
            assert!(
                seen[k].abs_diff(predicted[k]) <= 1,
                "{backend}: channel {k} sees the stripe at column {}, predicted {} (all: seen {seen:?}, predicted {predicted:?})",
                seen[k],
                predicted[k]
            );
            assert!(
                r.image.pixel(seen[k], 0)[k] > 100,
                "{backend}: channel {k} is bright"
            );
        }
    }
}

#[test]
fn without_abbe_the_channels_stay_together() {
    let width = 241;
    let (mut s, corners) = prism_scene(width, -18.6);
    s.materials[0].abbe = None;
    let normal = |a: DVec3, b: DVec3| DVec3::new(-(b - a).y, (b - a).x, 0.0).normalize();
    let (n_in, n_out) = (
        -normal(corners[0], corners[1]),
        -normal(corners[2], corners[0]),
    );
    let centre = camera_ray(&s, DVec3::Z, width / 2, 0, 0.5, 0.5);
    let t = refract(centre, n_in, 1.5).unwrap();
    let e = refract(t, -n_out, 1.0 / 1.5).unwrap();
    s.environment = Some(stripe_environment(3600, e.y.atan2(e.x)));
    let r = render(&s);
    let mut brightest = 0;
    for i in 0..width {
        let [red, green, blue] = r.image.pixel(i, 0);
        assert!(
            red == green && green == blue,
            "column {i}: {red} {green} {blue}"
        );
        brightest = brightest.max(red);
    }
    assert!(brightest > 100, "the stripe is seen through the prism");
}

#[test]
fn primary_rays_see_the_environment_bilinearly() {
    // A small environment with distinct texels: every pixel is its lookup.
    let (w, h) = (16, 8);
    let texels = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            [
                x as f32 / 16.0,
                y as f32 / 8.0,
                ((x * 7 + y * 3) % 11) as f32 / 11.0,
            ]
        })
        .collect();
    let mut s = support::scene(
        "background = [1.0, 0.0, 0.0]\n[render]\nwidth = 24\nheight = 16\n\
         [camera]\neye = [0.0, 0.0, 0.0]\nlook_at = [1.0, 0.3, 0.2]\nup = [0.0, 0.0, 1.0]\nfov = 100.0\n",
    );
    s.environment = Some(Environment {
        source: "test".into(),
        image: Arc::new(EnvImage {
            width: w,
            height: h,
            texels,
        }),
        rotate: 30.0,
        intensity: 0.9,
    });
    let env = s.environment.clone().unwrap();
    let cpu = render(&s);
    let gpu =
        gpu_available("primary_rays_see_the_environment_bilinearly").then(|| gpu_render(&s, 0));
    let mut gpu_off = 0;
    for j in 0..16 {
        for i in 0..24 {
            let d = camera_ray(&s, DVec3::Z, i, j, 0.5, 0.5);
            let want = env.radiance(d);
            // Exactly on the CPU (within f64 rounding of the direction):
            // compare the bytes, skipping values on a rounding boundary.
            let got = cpu.image.pixel(i, j);
            for k in 0..3 {
                let x = 255.0 * want[k].clamp(0.0, 1.0) + 0.5;
                if (x - x.round()).abs() > 0.4999 {
                    continue;
                }
                assert_eq!(got[k], x.floor() as u8, "CPU pixel ({i}, {j}) channel {k}");
            }
            if let Some(g) = &gpu {
                let got = g.image.pixel(i, j);
                let want = rgb8_clamped(want);
                let off = (0..3).map(|k| got[k].abs_diff(want[k])).max().unwrap();
                gpu_off = gpu_off.max(off);
            }
        }
    }
    assert!(gpu_off <= 1, "the GPU's lookup is off by {gpu_off} levels");
}

fn rgb8_clamped(v: DVec3) -> [u8; 3] {
    v.to_array()
        .map(|c| (255.0 * c.clamp(0.0, 1.0) + 0.5).floor() as u8)
}

/// Amber and dispersive flint glass on a checkered floor in the studio.
const SHOWROOM: &str = r#"
ambient = [0.1, 0.1, 0.1]
[render]
width = 160
height = 120
max_depth = 10
[camera]
look_at = [0.0, 0.0, 0.5]
radius = 6.0
azimuth = -90.0
elevation = 15.0
fov = 40.0
[environment]
generate = "studio"
rotate = 20.0
intensity = 0.8
[[lights]]
position = [3.0, -4.0, 6.0]
intensity = [0.8, 0.8, 0.8]
[materials.amber]
kd = 0.0
ks = 0.5
p = 80.0
ior = 1.5
absorption = { color = [0.9, 0.55, 0.15], distance = 1.0 }
[materials.flint]
kd = 0.0
ks = 0.5
p = 80.0
ior = 1.7
abbe = 8.0
[materials.floor]
kd = 0.9
texture = { checker = [[0.9, 0.9, 0.9], [0.2, 0.2, 0.2]], repeat = [4.0, 4.0] }
[[objects]]
type = "sphere"
center = [-1.2, 0.0, 1.0]
radius = 1.0
material = "amber"
[[objects]]
type = "sphere"
center = [1.2, 0.0, 1.0]
radius = 1.0
material = "flint"
[[objects]]
type = "quad"
corner = [-4.0, -4.0, 0.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 8.0, 0.0]
material = "floor"
"#;

#[test]
fn the_gpu_agrees_with_the_cpu_on_absorption_dispersion_and_environment() {
    let s = support::scene(SHOWROOM);
    let v = Variant::for_scene(&s);
    assert!(v.absorption && v.dispersion && v.environment, "{v:?}");
    if !gpu_available("the_gpu_agrees_with_the_cpu_on_absorption_dispersion_and_environment") {
        return;
    }
    // Max: measured 2 on lavapipe (Mesa 25.0.7), limit 4: no pixel
    // switches surfaces here, so f32 shading alone, plus a margin.
    let (cpu, gpu) = compare("showroom", &s, 4);
    support::gpu::assert_rays_close("showroom", &cpu.rays, &gpu.rays, 0.01);
    // Dispersion adds rays: the same scene without abbe traces fewer.
    let mut clear = s.clone();
    for m in &mut clear.materials {
        m.abbe = None;
    }
    let plain = support::known::render(&clear);
    assert!(
        cpu.rays.secondary > plain.rays.secondary,
        "a dispersive split traces three refracted rays: {} against {}",
        cpu.rays.secondary,
        plain.rays.secondary
    );
}

#[test]
fn scenes_without_the_features_compile_them_away() {
    let glass = vitrum::scene::builtin("glass").unwrap().load().unwrap();
    let v = Variant::for_scene(&glass);
    assert!(!v.absorption && !v.dispersion && !v.environment, "{v:?}");
    assert_eq!(v.stack_size, glass.render.max_depth + 1);
    let s = support::scene(SHOWROOM);
    assert_eq!(Variant::for_scene(&s).stack_size, s.render.max_depth + 4);
    let source = v.source();
    assert!(source.contains("const HAS_DISPERSION: bool = false;"));
    assert!(source.contains("const HAS_ABSORPTION: bool = false;"));
    assert!(source.contains("const HAS_ENVIRONMENT: bool = false;"));
}

fn refused(toml_material: &str) -> String {
    let text = format!(
        "[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n\
         [materials.glass]\n{toml_material}\n"
    );
    Scene::from_toml_str(&text, ".")
        .expect_err("the scene must be refused")
        .to_string()
}

#[test]
fn bad_absorption_and_abbe_are_refused_by_name() {
    let e = refused("ior = 1.5\nabsorption = { color = [0.0, 0.5, 0.5], distance = 1.0 }");
    assert!(
        e.contains("materials.glass.absorption.color") && e.contains("(0, 1]"),
        "{e}"
    );
    let e = refused("ior = 1.5\nabsorption = { color = [1.2, 0.5, 0.5], distance = 1.0 }");
    assert!(e.contains("materials.glass.absorption.color"), "{e}");
    let e = refused("ior = 1.5\nabsorption = { color = [0.5, 0.5, 0.5] }");
    assert!(e.contains("distance"), "{e}");
    let e = refused("ior = 1.5\nabsorption = { color = [0.5, 0.5, 0.5], distance = -1.0 }");
    assert!(e.contains("materials.glass.absorption.distance"), "{e}");
    let e =
        refused("ior = 1.5\nabsorption = { color = [0.5, 0.5, 0.5], distance = 1.0, depth = 2 }");
    assert!(e.contains("depth"), "{e}");
    let e = refused("absorption = { color = [0.5, 0.5, 0.5], distance = 1.0 }");
    assert!(
        e.contains("materials.glass.absorption") && e.contains("needs ior"),
        "{e}"
    );
    let e = refused("abbe = 30.0");
    assert!(
        e.contains("materials.glass.abbe") && e.contains("needs ior"),
        "{e}"
    );
    let e = refused("ior = 1.5\nabbe = 0.0");
    assert!(e.contains("materials.glass.abbe"), "{e}");
}

#[test]
fn bad_environments_are_refused_by_name() {
    let with = |env: &str| {
        let text = format!(
            "[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n\
             [environment]\n{env}\n"
        );
        Scene::from_toml_str(&text, "/nonexistent-dir")
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    let e = with("file = \"missing.hdr\"").unwrap_err();
    assert!(
        e.contains("environment.file") && e.contains("missing.hdr"),
        "{e}"
    );
    let e = with("generate = \"stuido\"").unwrap_err();
    assert!(
        e.contains("environment.generate") && e.contains("studio"),
        "{e}"
    );
    let e = with("rotate = 10.0").unwrap_err();
    assert!(e.contains("file") && e.contains("generate"), "{e}");
    let e = with("generate = \"studio\"\nintensity = -1.0").unwrap_err();
    assert!(e.contains("environment.intensity"), "{e}");
    let e = with("generate = \"studio\"\nbrightness = 2.0").unwrap_err();
    assert!(e.contains("brightness"), "{e}");
    assert!(with("generate = \"studio\"\nrotate = 45.0\nintensity = 2.0").is_ok());
}

#[test]
fn the_showcase_uses_every_feature_and_the_gpu_agrees() {
    let mut s = support::gpu::builtin("showcase", 96, 72);
    s.render.samples = 1;
    let v = Variant::for_scene(&s);
    assert!(
        v.absorption
            && v.dispersion
            && v.environment
            && v.kinds[vitrum::scene::Kind::Mesh.code() as usize]
            && v.smooth,
        "{v:?}"
    );
    assert_eq!(s.render.encoding, vitrum::scene::Encoding::Srgb);
    assert_eq!(s.render.tone, vitrum::scene::Tone::Filmic);
    if gpu_available("the_showcase_uses_every_feature_and_the_gpu_agrees") {
        // Max: measured 41 on lavapipe (Mesa 25.0.7), limit 52: 3 pixels
        // where a dispersive split's channels land on different surfaces
        // in f32 and f64 (docs/accuracy.md), plus a quarter.
        let (cpu, gpu) = compare("showcase", &s, 52);
        support::gpu::assert_rays_close("showcase", &cpu.rays, &gpu.rays, 0.01);
    }
}
