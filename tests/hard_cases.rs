//! The hard cases: scenes built to break a ray tracer's numerics, each run on
//! the CPU reference (f64) and the GPU (f32; lavapipe in CI), each asserting
//! the failure it exists to catch (a leak, a NaN, a wrong branch, flicker, a
//! wrong pixel) and the CPU-vs-GPU agreement within a stated bound. The
//! figures each comparison prints (`FIGURES | case | ...`) are recorded in
//! `docs/accuracy.md`; every comparison leaves its images in `target/hard/`.
//!
//! Without a GPU adapter the CPU half of each case still runs and the GPU
//! half is skipped with a printed SKIP line (a failure when `CI=true`).
//!
//! Where the bounds come from: f32 against f64 moves smooth shading by a
//! level at most; a pixel whose ray grazes a silhouette, an edge or a
//! checker border may pick a different surface in one precision than in the
//! other, and then differs by the contrast between the two, more when a
//! glass body magnifies it. So each bound allows a small share of pixels
//! over 2/255 and a maximum set by the scene's largest contrast.

mod common;
mod gpu_common;
mod hard_common;

use glam::DVec3;
use gpu_common::gpu_available;
use hard_common::axis::{self, Axis, Mat, Surface};
use hard_common::{
    Bound, MAGENTA, assert_agree, assert_cpu_gpu, assert_finite, cpu, data, ellipsoid, gpu, head,
    hyperboloid, light, load, middle, parse, pixel_diff, pixels_equal, rectangle, save,
};
use vitrum::Scene;
use vitrum::cpu::Render;
use vitrum::image::Image;

/// Checks `render` of `case` on `backend` (`"cpu"` or `"gpu"`).
type Check<'a> = &'a dyn Fn(&str, &Render);

/// Renders `scene` on the CPU, runs `check` on it, and, where a GPU adapter
/// exists, renders it there, runs `check` again and compares the two within
/// `bound`. Both renders must be finite. Returns them (the GPU's when it ran).
fn both(case: &str, scene: &Scene, bound: Bound, check: Check) -> (Render, Option<Render>) {
    let c = cpu(scene);
    assert_finite(case, "cpu", &c);
    check("cpu", &c);
    if !gpu_available(case) {
        save(&c.image, &format!("{case}-cpu"));
        return (c, None);
    }
    let g = gpu(scene);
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
/// CPU (f64 follows the formula to far below a level; `common::quantize`
/// refuses inputs near a rounding step) and within one level on the GPU
/// (f32 rounding can cross one step).
fn assert_formula(case: &str, backend: &str, render: &Render, (x, y): (u32, u32), want: DVec3) {
    let got = render.image.pixel(x, y);
    let want8 = common::rgb8(want);
    let allowed = if backend == "cpu" { 0 } else { 1 };
    assert!(
        pixel_diff(got, want8) <= allowed,
        "{case} ({backend}): pixel ({x}, {y}) is {got:?}, the formula gives {want8:?} ({want:?}); allowed {allowed} level(s)"
    );
}

// ---- scale and translation (SPEC §3): the same image on both backends

/// The built-in glass scene, small.
fn glass() -> Scene {
    let mut s = vitrum::scene::builtin("glass")
        .expect("the glass scene is built in")
        .load()
        .expect("the built-in glass scene is valid");
    s.render.width = 128;
    s.render.height = 128;
    s
}

/// A moved or scaled copy of a scene against the original on each
/// backend. Scaling by a power of ten or moving by 1e4 is not exact in
/// binary, so a ray right on an edge or a checker border may switch sides:
/// a handful of pixels, by up to the checker contrast through the glass.
const SAME_IMAGE: Bound = Bound {
    share_over_2: 0.002,
    max: 128,
    flip_mean: 0.002,
};

/// The glass scene CPU against GPU (as in tests/gpu_accuracy.rs: 0.5% of
/// pixels over 2/255; the maximum is a checker cell seen through both walls).
const GLASS_CPU_GPU: Bound = Bound {
    share_over_2: 0.005,
    max: 128,
    flip_mean: 0.005,
};

fn same_image_when_moved(case: &str, moved: &Scene) {
    let base = glass();
    let (c0, c1) = (cpu(&base), cpu(moved));
    assert_finite(case, "cpu", &c1);
    assert_agree(
        case,
        ("cpu-original", &c0.image),
        ("cpu-moved", &c1.image),
        SAME_IMAGE,
    );
    if !gpu_available(case) {
        return;
    }
    let (g0, g1) = (gpu(&base), gpu(moved));
    assert_finite(case, "gpu", &g1);
    assert_agree(
        case,
        ("gpu-original", &g0.image),
        ("gpu-moved", &g1.image),
        SAME_IMAGE,
    );
    assert_cpu_gpu(case, &c1, &g1, GLASS_CPU_GPU);
}

#[test]
fn translated_1e4() {
    let offset = DVec3::new(1e4, -1e4, 1e4);
    same_image_when_moved("translated_1e4", &common::translate_scene(&glass(), offset));
}

#[test]
fn scaled_1e_minus_3() {
    same_image_when_moved("scaled_1e-3", &common::scale_scene(&glass(), 1e-3));
}

#[test]
fn scaled_1e4() {
    same_image_when_moved("scaled_1e4", &common::scale_scene(&glass(), 1e4));
}

// ---- shared triangle edges and vertices: no crack

fn table_fan(size: u32) -> Scene {
    let mut s = load("table_fan");
    s.render.width = size;
    s.render.height = size;
    s
}

/// Asserts that the pixels of `line` (exactly on a shared edge) look like
/// their neighbours off the edge, `off` away on either side: the table is
/// plain, so across two pixels its shading moves by a level or two.
fn assert_continuous(
    case: &str,
    backend: &str,
    image: &Image,
    line: &[(u32, u32)],
    off: (i32, i32),
) {
    for &(x, y) in line {
        let a = (x as i32 - off.0, y as i32 - off.1);
        let b = (x as i32 + off.0, y as i32 + off.1);
        let inside = |p: (i32, i32)| {
            p.0 >= 0 && p.1 >= 0 && (p.0 as u32) < image.width && (p.1 as u32) < image.height
        };
        if !inside(a) || !inside(b) {
            continue;
        }
        let (pa, pb) = (
            image.pixel(a.0 as u32, a.1 as u32),
            image.pixel(b.0 as u32, b.1 as u32),
        );
        let here = image.pixel(x, y);
        let mean = [0, 1, 2].map(|c| ((u16::from(pa[c]) + u16::from(pb[c])) / 2) as u8);
        assert!(
            pixel_diff(here, mean) <= 3,
            "{case} ({backend}): edge pixel ({x}, {y}) is {here:?}, its neighbours {pa:?} and {pb:?}"
        );
    }
}

/// Triangles meet along edges, so both neighbours' edge tests must not
/// reject a ray on the edge at once: f32 and f64 give the same plain table.
const TABLE: Bound = Bound {
    share_over_2: 0.0,
    max: 2,
    flip_mean: 0.001,
};

#[test]
fn table_shared_diagonal_edge() {
    // Even size: pixel (i, i) has x = -y exactly and (i, n-1-i) has x = y
    // exactly, so those rays hit the diagonal edges x = y and x = -y.
    let case = "table_shared_diagonal_edge";
    let n = 128;
    let diag: Vec<(u32, u32)> = (0..n).map(|i| (i, i)).collect();
    let anti: Vec<(u32, u32)> = (0..n).map(|i| (i, n - 1 - i)).collect();
    let check = |backend: &str, r: &Render| {
        assert_no_background(case, backend, r);
        assert_continuous(case, backend, &r.image, &diag, (1, 0));
        assert_continuous(case, backend, &r.image, &anti, (1, 0));
    };
    both(case, &table_fan(n), TABLE, &check);
}

#[test]
fn table_shared_vertex() {
    // Odd size: the middle column and row have x = 0 and y = 0 exactly (the
    // edges along the axes), and the middle pixel's ray is the camera's
    // forward vector, straight down onto the vertex all eight share.
    let case = "table_shared_vertex";
    let n = 129;
    let scene = table_fan(n);
    let (mx, my) = middle(&scene);
    let column: Vec<(u32, u32)> = (0..n).map(|j| (mx, j)).collect();
    let row: Vec<(u32, u32)> = (0..n).map(|i| (i, my)).collect();
    let check = |backend: &str, r: &Render| {
        assert_no_background(case, backend, r);
        assert_continuous(case, backend, &r.image, &column, (1, 0));
        assert_continuous(case, backend, &r.image, &row, (0, 1));
    };
    both(case, &scene, TABLE, &check);
}

// ---- grazing and tangent rays at quadric silhouettes

/// Silhouette pixels are where f32 and f64 pick different surfaces: the
/// maximum is the magenta background against a dark floor cell.
const SILHOUETTES: Bound = Bound {
    share_over_2: 0.01,
    max: 255,
    flip_mean: 0.01,
};

#[test]
fn grazing_rays_at_silhouettes() {
    let case = "grazing_rays_at_silhouettes";
    let scene = load("silhouettes");
    let (c, g) = both(case, &scene, SILHOUETTES, &no_check);
    let Some(g) = g else { return };
    // Every difference must be an edge moved by less than a pixel: the GPU
    // pixel lies within what the CPU shows around it.
    let far = hard_common::beyond_neighbourhood(&c.image, &g.image, 2);
    println!("{case}: {} pixel(s) beyond the CPU's 3x3 range", far.len());
    assert!(
        far.len() <= 4,
        "{case}: {} GPU pixels lie outside the CPU's 3x3 neighbourhood, e.g. {:?}",
        far.len(),
        &far[..far.len().min(8)]
    );
}

// ---- chains of total internal reflection to max_depth

/// Long internal paths amplify an f32 difference in a normal at a bounce
/// near the critical angle into a different exit point (tests/gpu_accuracy.rs
/// measured 2 levels on its TIR scene).
const TIR: Bound = Bound {
    share_over_2: 0.01,
    max: 200,
    flip_mean: 0.01,
};

/// Renders `name` at each of `depths` on both backends: finite, at least
/// `min_share` of the pixels run to max_depth on the CPU, the GPU runs as
/// many within 2% of the image, and the images agree.
fn tir_chain(case: &str, name: &str, depths: &[u32], min_share: f64) {
    for &depth in depths {
        let mut scene = load(name);
        scene.render.max_depth = depth;
        let case = format!("{case}_depth{depth}");
        let at_depth = |r: &Render| {
            data(r)
                .deepest
                .iter()
                .filter(|&&d| u32::from(d) == depth)
                .count()
        };
        let pixels = (scene.render.width * scene.render.height) as usize;
        let check = |backend: &str, r: &Render| {
            let deepest = data(r).deepest.iter().copied().max().unwrap_or(0);
            assert_eq!(
                u32::from(deepest),
                depth,
                "{case} ({backend}): the deepest generation"
            );
            println!(
                "{case} ({backend}): {} pixel(s) reach generation {depth}",
                at_depth(r)
            );
        };
        let (c, g) = both(&case, &scene, TIR, &check);
        assert!(
            at_depth(&c) as f64 >= min_share * pixels as f64,
            "{case}: only {} pixels reach max_depth on the CPU: the scene does not test what it claims",
            at_depth(&c)
        );
        if let Some(g) = g {
            let (nc, ng) = (at_depth(&c), at_depth(&g));
            assert!(
                nc.abs_diff(ng) as f64 <= 0.02 * pixels as f64,
                "{case}: {nc} pixels reach max_depth on the CPU, {ng} on the GPU"
            );
        }
    }
}

#[test]
fn tir_rod_end_on() {
    tir_chain("tir_rod_end_on", "tir_rod", &[4, 16], 0.05);
}

#[test]
fn tir_thick_slab_steep() {
    tir_chain("tir_thick_slab_steep", "tir_slab", &[4, 16], 0.02);
}

// ---- the camera and a light inside the glass

/// A clear-ish glass for the worked cases.
const GLASS: Mat = Mat {
    color: DVec3::new(0.9, 0.95, 1.0),
    kd: 0.05,
    ks: 0.5,
    ior: Some(1.5),
    attenuation: Some(10.0),
};

const SKY: DVec3 = DVec3::new(0.3, 0.45, 0.7);

/// An image that should be one colour on both backends: at most the f32
/// rounding of the GPU, one level.
const UNIFORM: Bound = Bound {
    share_over_2: 0.0,
    max: 1,
    flip_mean: 0.001,
};

#[test]
fn camera_and_light_inside_glass() {
    // The camera (camera.medium = "glass") and a light sit at the centre of
    // a glass ball: every camera ray is a radius, meets the wall at normal
    // incidence (Fresnel 0.04 from glass to air), and its reflection runs
    // back through the centre to the opposite wall. So every pixel has the
    // value the line model gives: primary rays start in glass and are
    // attenuated along the radius, the light inside lights every wall hit
    // from the inside (cos a = cos b = 1, nothing in between).
    let case = "camera_and_light_inside_glass";
    let r = 2.0;
    let intensity = DVec3::new(0.5, 0.45, 0.4);
    let toml = head(
        (33, 33),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (DVec3::ZERO, DVec3::new(1.0, 0.3, 0.2), DVec3::Z, 50.0),
        "medium = \"glass\"",
    ) + &light(DVec3::ZERO, intensity)
        + &hard_common::material("glass", &GLASS)
        + &ellipsoid(DVec3::ZERO, DVec3::splat(r), "glass", "");
    let scene = parse(&toml);
    let model = Axis {
        surfaces: axis::concentric(0.0, &[r], &[GLASS]),
        lights: vec![axis::Light { s: 0.0, intensity }],
        ambient: hard_common::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    };
    let want = model.pixel(Some(GLASS));
    println!("{case}: every pixel by the line model: {want:?}");
    let check = |backend: &str, render: &Render| {
        for y in 0..33 {
            for x in 0..33 {
                assert_formula(case, backend, render, (x, y), want);
            }
        }
    };
    both(case, &scene, UNIFORM, &check);
}

/// The distances along the unit ray `o + t d` at which it is inside the
/// ball (`c`, `r`), if it meets it.
fn ball_roots(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<(f64, f64)> {
    let oc = o - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
}

/// A light inside the glass over a floor: CPU against GPU; a bit of the
/// ball's rim where refraction magnifies the floor's glow.
const LIGHT_IN_GLASS: Bound = Bound {
    share_over_2: 0.005,
    max: 40,
    flip_mean: 0.005,
};

#[test]
fn light_inside_glass() {
    // scenes/hard/light_in_glass.toml: a light at the centre of a glass
    // ball lights the floor through the glass at full strength (SPEC §8:
    // the only crossing enters the ball, leaving air, and the stretch after
    // the last crossing is not attenuated). A floor pixel seen directly
    // must equal the formula with that visibility.
    let case = "light_inside_glass";
    let scene = load("light_in_glass");
    let (center, radius) = (DVec3::new(0.0, 0.0, 0.9), 0.6);
    let (px, py) = (40, 112);
    let eye = scene.camera.eye;
    let d = common::camera_ray(&scene, DVec3::Z, px, py, 0.5, 0.5);
    assert!(
        ball_roots(eye, d, center, radius).is_none(),
        "the chosen pixel must see the floor directly"
    );
    let p = eye + (-eye.z / d.z) * d;
    assert!(
        p.x.abs() < 3.0 && p.y.abs() < 3.0,
        "the pixel must hit the floor"
    );
    let floor = &scene.materials[scene.objects[0].material];
    let n = DVec3::Z;
    let mirrored = d - 2.0 * d.dot(n) * n;
    let mut want = scene.ambient * floor.kd * floor.color;
    for (i, l) in scene.lights.iter().enumerate() {
        let to = l.position - p;
        let dir = to.normalize();
        let cos_a = n.dot(dir);
        assert!(cos_a > 0.0, "both lights are above the floor");
        let vis = match ball_roots(p, dir, center, radius) {
            // The inner light: the shadow ray ends inside the ball.
            _ if i == 0 => 1.0,
            // The outer light: attenuated along the chord, if it crosses.
            Some((t0, t1)) if t0 > 0.0 && t1 < to.length() => (1.0 - (t1 - t0) / 3.0).max(0.0),
            _ => 1.0,
        };
        let cos_b = mirrored.dot(dir).max(0.0);
        want +=
            vis * l.intensity * (floor.kd * floor.color * cos_a + floor.ks * cos_b.powf(floor.p));
    }
    println!("{case}: pixel ({px}, {py}) by the formula: {want:?}");
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, (px, py), want);
    both(case, &scene, LIGHT_IN_GLASS, &check);
}

// ---- coincident surfaces and a quadric touching a plane

#[test]
fn disk_on_the_table_plane() {
    // scenes/hard/coincident_disk.toml: each pixel must show the table or
    // the disk, shaded as when the other is absent (within a level), and
    // never the background (no crack), never a self-shadowed spot (acne).
    let case = "disk_on_the_table_plane";
    let scene = load("coincident_disk");
    let without = |keep: &dyn Fn(&vitrum::scene::Shape) -> bool| {
        let mut s = scene.clone();
        s.objects.retain(|o| keep(&o.shape));
        s
    };
    let is_disk = |s: &vitrum::scene::Shape| matches!(s, vitrum::scene::Shape::Disk { .. });
    let table_only = without(&|s| !is_disk(s));
    let disk_only = without(&is_disk);
    let check_against = |backend: &str, r: &Render, table: &Image, disk: &Image| {
        assert_no_background(case, backend, r);
        let (mut on_disk, mut on_table_in_disk) = (0, 0);
        for y in 0..r.image.height {
            for x in 0..r.image.width {
                let (p, t, k) = (r.image.pixel(x, y), table.pixel(x, y), disk.pixel(x, y));
                let inside = k != MAGENTA;
                let as_disk = inside && pixel_diff(p, k) <= 1;
                let as_table = pixel_diff(p, t) <= 1;
                assert!(
                    as_disk || as_table,
                    "{case} ({backend}): pixel ({x}, {y}) is {p:?}: neither the table's {t:?} nor the disk's {k:?}"
                );
                if inside {
                    on_disk += usize::from(as_disk);
                    on_table_in_disk += usize::from(!as_disk);
                }
            }
        }
        println!(
            "{case} ({backend}): inside the disk {on_disk} pixel(s) show the disk, {on_table_in_disk} the table"
        );
    };
    let (c, g) = both(case, &scene, COINCIDENT, &no_check);
    check_against("cpu", &c, &cpu(&table_only).image, &cpu(&disk_only).image);
    if let Some(g) = g {
        check_against("gpu", &g, &gpu(&table_only).image, &gpu(&disk_only).image);
    }
}

/// Which of two coincident surfaces a ray sees is decided by the last bit
/// of two different intersection formulas, differently in f32 and f64, so
/// CPU and GPU may differ by the red/green contrast anywhere in the disk.
/// Reported, not bounded, beyond that contrast.
const COINCIDENT: Bound = Bound {
    share_over_2: 1.0,
    max: 255,
    flip_mean: 1.0,
};

/// The glass resting on the table: contact-point pixels where the two
/// precisions put a ray on the other side of the contact, and checker
/// borders seen through the glass.
const TOUCHING: Bound = Bound {
    share_over_2: 0.01,
    max: 160,
    flip_mean: 0.01,
};

#[test]
fn glass_bottom_touching_the_table() {
    // scenes/hard/touching.toml: an opaque dome closes the scene, so no ray
    // may end on the background; one that does slipped through the table
    // at the contact point.
    let case = "glass_bottom_touching_the_table";
    both(case, &load("touching"), TOUCHING, &|b, r| {
        assert_no_background(case, b, r)
    });
}

// ---- nested media: water inside glass

const WATER: Mat = Mat {
    color: DVec3::new(0.85, 0.95, 1.0),
    kd: 0.03,
    ks: 0.7,
    ior: Some(1.33),
    attenuation: Some(8.0),
};

/// The line model of concentric balls seen through their centre from
/// `eye_distance`, lit by one light on the line behind the eye.
fn balls_model(eye_distance: f64, radii: &[f64], mats: &[Mat], intensity: DVec3) -> Axis {
    Axis {
        surfaces: axis::concentric(eye_distance, radii, mats),
        lights: vec![axis::Light { s: -2.0, intensity }],
        ambient: hard_common::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    }
}

#[test]
fn water_inside_glass_formula() {
    // A ball of water (outside = "glass") inside a ball of glass, seen
    // through their common centre, with a light on the line behind the eye:
    // the middle pixel's ray meets all four surfaces at normal incidence, so
    // it follows from the line model, with Fresnel ((1.5 - 1.33) / 2.83)^2 =
    // 0.0036 at the glass-water surfaces (0.0201 if the tracer took the
    // water's ratio against air) and each stretch attenuated by its medium.
    let case = "water_inside_glass_formula";
    let (eye_distance, radii) = (4.0, [1.0, 0.7]);
    let intensity = DVec3::new(0.15, 0.15, 0.15);
    let toml = head(
        (33, 33),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (
            DVec3::new(0.0, -eye_distance, 0.0),
            DVec3::ZERO,
            DVec3::Z,
            40.0,
        ),
        "",
    ) + &light(DVec3::new(0.0, -eye_distance - 2.0, 0.0), intensity)
        + &hard_common::material("glass", &GLASS)
        + &hard_common::material("water", &WATER)
        + &ellipsoid(DVec3::ZERO, DVec3::splat(radii[0]), "glass", "")
        + &ellipsoid(
            DVec3::ZERO,
            DVec3::splat(radii[1]),
            "water",
            "outside = \"glass\"",
        );
    let scene = parse(&toml);
    let want = balls_model(eye_distance, &radii, &[GLASS, WATER], intensity).pixel(None);
    // The same line with the water wrongly against air must give another
    // pixel, or the check could not tell the two apart.
    let mut wrong = balls_model(eye_distance, &radii, &[GLASS, WATER], intensity);
    for s in &mut wrong.surfaces {
        if s.material.ior == WATER.ior {
            s.outside = None;
        }
    }
    let wrong = wrong.pixel(None);
    println!("{case}: middle pixel by the line model {want:?}; with water against air {wrong:?}");
    assert_ne!(common::rgb8(want), common::rgb8(wrong));
    let at = middle(&scene);
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, at, want);
    both(case, &scene, NESTED_BALLS, &check);
}

/// Concentric balls: rims where f32 and f64 part at grazing incidence.
const NESTED_BALLS: Bound = Bound {
    share_over_2: 0.01,
    max: 60,
    flip_mean: 0.005,
};

/// The water-filled glass: as the glass scene, plus the water's rim.
const WATER_GLASS: Bound = Bound {
    share_over_2: 0.01,
    max: 160,
    flip_mean: 0.005,
};

#[test]
fn water_inside_glass_scene() {
    // scenes/hard/water_glass.toml: the built-in glass filled with water,
    // the water's surfaces with outside = "glass".
    both(
        "water_inside_glass_scene",
        &load("water_glass"),
        WATER_GLASS,
        &no_check,
    );
}

// ---- very thin and very thick glass

/// Straight down the line of a hollow ball of `outer` and `inner` radii
/// from `eye_distance`: glass between the two surfaces, air in the hollow
/// (the inner surface has flip_normal, so its outward normal points in).
fn hollow_model(eye_distance: f64, outer: f64, inner: f64, glass: Mat, intensity: DVec3) -> Axis {
    let surface = |s, faces_eye| Surface {
        s,
        material: glass,
        outside: None,
        faces_eye,
    };
    Axis {
        surfaces: vec![
            surface(eye_distance - outer, true),
            surface(eye_distance - inner, false),
            surface(eye_distance + inner, true),
            surface(eye_distance + outer, false),
        ],
        lights: vec![axis::Light { s: -2.0, intensity }],
        ambient: hard_common::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    }
}

/// Thin and thick glass: rims only.
const HOLLOW: Bound = Bound {
    share_over_2: 0.01,
    max: 60,
    flip_mean: 0.005,
};

#[test]
fn very_thin_glass_wall() {
    // A hollow glass ball of radius 1 whose wall is 2e-4 thick, 1e-4 of its
    // diameter; the glass absorbs over 0.5, so a spawn offset that jumps
    // the inner surface leaves the ray "in glass" across the hollow and
    // the pixel black. The middle pixel follows from the line model.
    let case = "very_thin_glass_wall";
    let (eye_distance, outer, inner) = (4.0, 1.0, 1.0 - 2e-4);
    let thin = Mat {
        attenuation: Some(0.5),
        ..GLASS
    };
    let intensity = DVec3::new(0.15, 0.15, 0.15);
    let toml = head(
        (33, 33),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (
            DVec3::new(0.0, -eye_distance, 0.0),
            DVec3::ZERO,
            DVec3::Z,
            40.0,
        ),
        "",
    ) + &light(DVec3::new(0.0, -eye_distance - 2.0, 0.0), intensity)
        + &hard_common::material("glass", &thin)
        + &ellipsoid(DVec3::ZERO, DVec3::splat(outer), "glass", "")
        + &ellipsoid(
            DVec3::ZERO,
            DVec3::splat(inner),
            "glass",
            "flip_normal = true",
        );
    let scene = parse(&toml);
    let want = hollow_model(eye_distance, outer, inner, thin, intensity).pixel(None);
    println!("{case}: middle pixel by the line model {want:?}");
    let at = middle(&scene);
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, at, want);
    both(case, &scene, HOLLOW, &check);
}

#[test]
fn very_thick_glass() {
    // A glass ball of radius 50 around an opaque ball of radius 5, seen
    // through their centre from 150 away: 45 units of glass on each side,
    // attenuation 300, reflections that travel 90 inside. The middle pixel
    // follows from the line model.
    let case = "very_thick_glass";
    let (eye_distance, radii) = (150.0, [50.0, 5.0]);
    let thick = Mat {
        attenuation: Some(300.0),
        ..GLASS
    };
    let core = Mat {
        color: DVec3::new(0.9, 0.4, 0.2),
        kd: 0.7,
        ks: 0.3,
        ior: None,
        attenuation: None,
    };
    let intensity = DVec3::new(0.3, 0.3, 0.3);
    let toml = head(
        (33, 33),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (
            DVec3::new(0.0, -eye_distance, 0.0),
            DVec3::ZERO,
            DVec3::Z,
            30.0,
        ),
        "",
    ) + &light(DVec3::new(0.0, -eye_distance - 2.0, 0.0), intensity)
        + &hard_common::material("glass", &thick)
        + &hard_common::material("core", &core)
        + &ellipsoid(DVec3::ZERO, DVec3::splat(radii[0]), "glass", "")
        + &ellipsoid(
            DVec3::ZERO,
            DVec3::splat(radii[1]),
            "core",
            "outside = \"glass\"",
        );
    let scene = parse(&toml);
    let want = balls_model(eye_distance, &radii, &[thick, core], intensity).pixel(None);
    println!("{case}: middle pixel by the line model {want:?}");
    let at = middle(&scene);
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, at, want);
    both(case, &scene, HOLLOW, &check);
}

// ---- z clip planes

const MATTE: &str = "[materials.matte]\ncolor = [0.9, 0.3, 0.2]\nkd = 1.0\nks = 0.3\np = 20\n\n";

/// A bowl seen edge-on: silhouette pixels only.
const BOWL: Bound = Bound {
    share_over_2: 0.01,
    max: 255,
    flip_mean: 0.01,
};

#[test]
fn point_exactly_at_a_clip_plane() {
    // The lower half of a unit ball (z_range = [-1, 0]) seen edge-on from
    // the plane z = 0: the middle row's rays have d.z = 0 exactly, run
    // parallel to the clip plane inside it, and meet the ball at points with
    // z == zmax exactly, which count (SPEC §8: bounds are inclusive). The
    // rows above see only the clipped-away half: background.
    let case = "point_exactly_at_a_clip_plane";
    let n = 65;
    let toml = head(
        (n, n),
        DVec3::new(1.0, 0.0, 1.0),
        "max_depth = 2\nshadows = \"realistic\"",
        (DVec3::new(0.0, -4.0, 0.0), DVec3::ZERO, DVec3::Z, 40.0),
        "",
    ) + &light(DVec3::new(1.0, -3.0, 3.0), DVec3::splat(0.8))
        + MATTE
        + &ellipsoid(DVec3::ZERO, DVec3::ONE, "matte", "z_range = [-1.0, 0.0]");
    let scene = parse(&toml);
    let (_, row) = middle(&scene);
    // Columns whose rays pass the centre well inside the silhouette: the
    // impact parameter of a horizontal ray from (0, -4, 0) is 4 |d.x|.
    let columns: Vec<u32> = (0..n)
        .filter(|&i| {
            4.0 * common::camera_ray(&scene, DVec3::Z, i, row, 0.5, 0.5)
                .x
                .abs()
                < 0.95
        })
        .collect();
    assert!(columns.len() > 20, "the ball must span the middle row");
    let check = |backend: &str, r: &Render| {
        for &i in &columns {
            let on = r.image.pixel(i, row);
            let below = r.image.pixel(i, row + 1);
            assert!(
                on != MAGENTA,
                "{case} ({backend}): pixel ({i}, {row}) meets the ball at z == zmax but shows the background"
            );
            assert!(
                pixel_diff(on, below) <= 12,
                "{case} ({backend}): pixel ({i}, {row}) on the clip plane is {on:?}, the row below {below:?}"
            );
            assert_eq!(
                r.image.pixel(i, row - 1),
                MAGENTA,
                "{case} ({backend}): pixel ({i}, {}) above the clip plane must miss",
                row - 1
            );
        }
    };
    both(case, &scene, BOWL, &check);
}

// ---- hyperboloid: a ray parallel to the asymptotic cone, one along the axis

/// The hyperboloid x^2 + y^2 - z^2 = 1 (axes 1, 1, 1), z in [-3, 3].
fn unit_hyperboloid() -> String {
    hyperboloid(DVec3::ZERO, DVec3::ONE, "matte", "z_range = [-3.0, 3.0]")
}

/// Quadric cases with a few silhouette pixels.
const QUADRIC: Bound = Bound {
    share_over_2: 0.02,
    max: 255,
    flip_mean: 0.02,
};

#[test]
fn hyperboloid_ray_parallel_to_asymptote() {
    // From (-3, 0, -5) along (1, 0, 1) / sqrt 2 — a generator direction of
    // the asymptotic cone, so the quadratic's a = d.x^2 - d.z^2 is exactly 0
    // — the ray meets the hyperboloid once, at (1.25, 0, -0.75) (linear root
    // 17/4 * sqrt 2). The middle pixel must equal the formula there, and
    // its neighbours (a != 0, two roots) must not jump.
    let case = "hyperboloid_ray_parallel_to_asymptote";
    let eye = DVec3::new(-3.0, 0.0, -5.0);
    let lamp = DVec3::new(0.0, 0.0, -1.0);
    let intensity = DVec3::splat(0.8);
    let toml = head(
        (33, 33),
        DVec3::new(1.0, 0.0, 1.0),
        "max_depth = 2\nshadows = \"realistic\"",
        (eye, eye + DVec3::new(2.0, 0.0, 2.0), DVec3::Z, 10.0),
        "",
    ) + &light(lamp, intensity)
        + MATTE
        + &unit_hyperboloid();
    let scene = parse(&toml);
    let at = middle(&scene);
    let d = scene.camera.forward;
    assert_eq!(
        d.x * d.x - d.z * d.z,
        0.0,
        "a = 0 exactly for the middle ray"
    );
    let p = DVec3::new(1.25, 0.0, -0.75);
    // Outward normal (x, y, -z) away from the axis; the ray leaves the
    // axis' side, so the shading normal is its opposite.
    let n = -DVec3::new(p.x, p.y, -p.z).normalize();
    let l = (lamp - p).normalize();
    let mirrored = d - 2.0 * d.dot(n) * n;
    let (kd, ks, color) = (1.0, 0.3, DVec3::new(0.9, 0.3, 0.2));
    let want = hard_common::AMBIENT * kd * color
        + intensity * (kd * color * n.dot(l) + ks * mirrored.dot(l).max(0.0).powf(20.0));
    assert!(n.dot(l) > 0.0, "the lamp lights the hit side");
    println!("{case}: middle pixel by the formula {want:?}");
    let check = |backend: &str, r: &Render| {
        assert_formula(case, backend, r, at, want);
        let here = r.image.pixel(at.0, at.1);
        for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let q = r
                .image
                .pixel((at.0 as i32 + dx) as u32, (at.1 as i32 + dy) as u32);
            assert!(
                pixel_diff(here, q) <= 6,
                "{case} ({backend}): the a = 0 pixel {here:?} jumps against its neighbour {q:?}"
            );
        }
    };
    both(case, &scene, QUADRIC, &check);
}

#[test]
fn hyperboloid_ray_along_axis_misses() {
    // From (0, 0, -5) straight up the axis of x^2 + y^2 - z^2 = 1: the ray
    // stays inside the throat (discriminant -1 / C^2 < 0) and must miss;
    // rays more than about 12 degrees off the axis do reach the surface.
    let case = "hyperboloid_ray_along_axis_misses";
    let toml = head(
        (33, 33),
        DVec3::new(1.0, 0.0, 1.0),
        "max_depth = 2\nshadows = \"realistic\"",
        (
            DVec3::new(0.0, 0.0, -5.0),
            DVec3::ZERO,
            DVec3::new(0.0, 1.0, 0.0),
            60.0,
        ),
        "",
    ) + &light(DVec3::new(0.0, 0.0, -1.0), DVec3::splat(0.8))
        + MATTE
        + &unit_hyperboloid();
    let scene = parse(&toml);
    let (mx, my) = middle(&scene);
    let check = |backend: &str, r: &Render| {
        for y in my - 1..=my + 1 {
            for x in mx - 1..=mx + 1 {
                assert_eq!(
                    r.image.pixel(x, y),
                    MAGENTA,
                    "{case} ({backend}): pixel ({x}, {y}) near the axis must miss"
                );
            }
        }
        let hits = 33 * 33 - pixels_equal(&r.image, MAGENTA).len();
        assert!(
            hits > 100,
            "{case} ({backend}): the hyperboloid must be in view"
        );
    };
    both(case, &scene, QUADRIC, &check);
}

// ---- a ray tangent to an ellipsoid

/// The row of a tangent view: for each column whether it shows the ball
/// (not the background), after checking that the row has no NaN, shows a
/// single hit-to-miss transition (no flicker) and that hit neighbours
/// differ by at most 2 levels.
fn assert_tangent_row(case: &str, backend: &str, r: &Render) -> usize {
    let w = r.image.width;
    let row = r.image.height / 2;
    let hit: Vec<bool> = (0..w).map(|i| r.image.pixel(i, row) != MAGENTA).collect();
    let switches = hit.windows(2).filter(|p| p[0] != p[1]).count();
    assert!(
        switches <= 1 && (switches == 0 || hit[0]),
        "{case} ({backend}): the ball flickers along the tangent row: {}",
        hit.iter()
            .map(|&h| if h { '#' } else { '.' })
            .collect::<String>()
    );
    for i in 1..w {
        if hit[(i - 1) as usize] && hit[i as usize] {
            let (a, b) = (r.image.pixel(i - 1, row), r.image.pixel(i, row));
            assert!(
                pixel_diff(a, b) <= 2,
                "{case} ({backend}): neighbours ({}, {row}) {a:?} and ({i}, {row}) {b:?} differ on the ball",
                i - 1
            );
        }
    }
    hit.iter().filter(|&&h| h).count()
}

#[test]
fn ray_tangent_to_an_ellipsoid() {
    // From (0, -4, 0) at sin = 1/4 off the direction to the centre of a
    // unit ball, the middle ray's impact parameter is 1 (4 * 1/4) up to
    // rounding. A field of view of 6e-14 degrees moves it by about 2 ulp of 1
    // (f64) per column, so the row holds rays from "1 - 60 ulp" to
    // "1 + 60 ulp"; 3e-5 degrees does the same at f32's ulp. Either way the
    // row must go from ball to background once, without NaN or flicker
    // (the discriminant b^2 - ac cancels to a few ulp here).
    let eye = DVec3::new(0.0, -4.0, 0.0);
    let dir = DVec3::new(1.0, 15f64.sqrt(), 0.0) / 4.0;
    for (case, fov) in [
        ("ray_tangent_to_an_ellipsoid_f64_ulp", 6e-14),
        ("ray_tangent_to_an_ellipsoid_f32_ulp", 3e-5),
    ] {
        let toml = head(
            (64, 9),
            DVec3::new(1.0, 0.0, 1.0),
            "max_depth = 2\nshadows = \"realistic\"",
            (eye, eye + 4.0 * dir, DVec3::Z, fov),
            "",
        ) + &light(DVec3::new(3.0, -3.0, 2.0), DVec3::splat(0.8))
            + MATTE
            + &ellipsoid(DVec3::ZERO, DVec3::ONE, "matte", "");
        let scene = parse(&toml);
        let check = |backend: &str, r: &Render| {
            let hits = assert_tangent_row(case, backend, r);
            println!("{case} ({backend}): {hits} of 64 columns on the ball");
        };
        // At a tangent the two precisions put the hit-to-miss step in
        // different columns: whole columns may differ, by the ball's
        // contrast against the background.
        let bound = Bound {
            share_over_2: 1.0,
            max: 255,
            flip_mean: 1.0,
        };
        both(case, &scene, bound, &check);
    }
}

// ---- Fresnel at the critical angle and at grazing incidence

#[test]
fn fresnel_at_critical_and_grazing_incidence() {
    // vitrum::cpu::fresnel(d, n, m) with n facing the incoming ray: r in
    // [0, 1] and finite, a refracted ray (when there is one) finite, unit
    // and on the far side; around the critical angle r is 1 up to O(sqrt of
    // the distance), and TIR beyond it.
    let n = DVec3::new(0.0, 0.0, -1.0);
    let check = |d: DVec3, m: f64, what: &str| -> (f64, bool) {
        let (r, t) = vitrum::cpu::fresnel(d, n, m);
        assert!(r.is_finite() && (0.0..=1.0).contains(&r), "{what}: r = {r}");
        if let Some(t) = t {
            assert!(t.is_finite(), "{what}: T = {t:?}");
            assert!(
                (t.length() - 1.0).abs() < 1e-12,
                "{what}: |T| = {}",
                t.length()
            );
            assert!(t.dot(n) <= 0.0, "{what}: T = {t:?} turns back");
        }
        (r, t.is_some())
    };
    // Leaving glass for air: m = 1 / 1.5, sin of the critical angle = m.
    let m = 1.0 / 1.5;
    let sin_c: f64 = m;
    let cos_c = (1.0 - sin_c * sin_c).sqrt();
    // Within 64 ulp of the angle cos b is at most ~2e-7, and r is 1 to O(cos b).
    let (r, _) = check(DVec3::new(sin_c, 0.0, cos_c), m, "exactly critical");
    assert!(r >= 1.0 - 1e-5, "r at the critical angle is {r}, not ~1");
    for k in -64i32..=64 {
        let cos = cos_c + f64::from(k) * f64::EPSILON;
        let d = DVec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let (r, refracts) = check(d, m, &format!("critical {k:+} ulp"));
        assert!(r >= 1.0 - 1e-5, "critical {k:+} ulp: r = {r}");
        if k <= -8 {
            assert!(
                !refracts,
                "critical {k:+} ulp: beyond the angle must be TIR"
            );
        }
    }
    // Grazing: cos a = 1e-7 (and exactly 0) entering and leaving glass.
    for cos in [1e-7, 1e-12, 0.0] {
        let d = DVec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let (r, refracts) = check(d, 1.5, &format!("grazing entry, cos {cos:e}"));
        assert!(r > 0.999, "grazing entry, cos {cos:e}: r = {r}");
        assert_eq!(
            refracts,
            cos > 0.0,
            "grazing entry, cos {cos:e}: refracted ray"
        );
        let (r, refracts) = check(d, m, &format!("grazing exit, cos {cos:e}"));
        assert!(r == 1.0 && !refracts, "grazing exit, cos {cos:e}: TIR");
        // No interface at all (m = 1) at grazing incidence.
        check(d, 1.0, &format!("grazing, m = 1, cos {cos:e}"));
    }
}

/// Rays per pixel of the branch scenes below: the primary ray, the
/// reflected one and, unless totally reflected, the refracted one.
fn branch_rays(r: &Render, x: u32, y: u32) -> u32 {
    data(r).rays[(y * r.image.width + x) as usize]
}

/// The branch scenes are smooth: one level of f32 rounding at most, except
/// where the branches part (checked separately).
const BRANCH: Bound = Bound {
    share_over_2: 0.0,
    max: 2,
    flip_mean: 0.001,
};

#[test]
fn critical_angle_same_branch() {
    // The camera sits in glass (attenuation 100) under a glass-air disk at
    // z = 0 and looks up at the critical angle: row j's ray meets the disk
    // at the critical angle plus about (j - 32) * 3e-5 rad. Upper rows, nearer
    // the vertical, refract (3 rays per pixel; cutoff 0 traces even weight
    // 0), lower rows are beyond the angle (TIR: 2 rays). The reflected ray is absorbed (it never
    // leaves the glass), the refracted one sees the sky, so a pixel is
    // ambient plus (1 - kd)(1 - r) sky and follows r. CPU and GPU must take
    // the same branch in every row but the one straddling the angle.
    let case = "critical_angle_same_branch";
    let sin_c: f64 = 1.0 / 1.5;
    let forward = DVec3::new(sin_c, 0.0, (1.0 - sin_c * sin_c).sqrt());
    let eye = DVec3::new(0.0, 0.0, -1.0);
    let glass = Mat {
        attenuation: Some(100.0),
        ..GLASS
    };
    let toml = head(
        (9, 65),
        SKY,
        "max_depth = 1\ncutoff = 0.0\nshadows = \"none\"",
        (eye, eye + forward, DVec3::Z, 0.1146),
        "medium = \"glass\"",
    ) + &hard_common::material("glass", &glass)
        + "[[objects]]\ntype = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nradius = 100.0\nmaterial = \"glass\"\n";
    let scene = parse(&toml);
    let branches = |r: &Render| -> Vec<u32> { (0..65).map(|j| branch_rays(r, 4, j)).collect() };
    let c = cpu(&scene);
    assert_finite(case, "cpu", &c);
    let cb = branches(&c);
    // The CPU's branch is the f64 formula's for its own camera rays.
    for (j, &b) in cb.iter().enumerate() {
        let d = common::camera_ray(&scene, DVec3::Z, 4, j as u32, 0.5, 0.5);
        let (_, t) = vitrum::cpu::fresnel(d, DVec3::new(0.0, 0.0, -1.0), 1.0 / 1.5);
        assert_eq!(b, 2 + u32::from(t.is_some()), "{case}: row {j} on the CPU");
    }
    assert!(
        cb[0] == 2 && cb[64] == 3,
        "{case}: the rows must straddle the angle: {cb:?}"
    );
    if !gpu_available(case) {
        return;
    }
    let g = gpu(&scene);
    assert_finite(case, "gpu", &g);
    let gb = branches(&g);
    let parted: Vec<usize> = (0..65).filter(|&j| cb[j] != gb[j]).collect();
    println!("{case}: rows where the branches part: {parted:?} (cpu {cb:?})");
    let step = cb.iter().position(|&b| b == 2).expect("a totally reflecting row");
    assert!(
        parted.iter().all(|&j| j + 1 >= step && j <= step),
        "{case}: CPU and GPU take different branches away from the critical angle, rows {parted:?}; cpu {cb:?}, gpu {gb:?}"
    );
    assert_cpu_gpu(case, &c, &g, BRANCH);
}

#[test]
fn grazing_incidence_same_branch() {
    // The camera at height 1e-7 looks along a glass disk at z = 0 from 1
    // away: rays meet it at cos a from about 0.5e-7 (top rows) to 1.5e-7
    // (bottom rows). Entering glass never totally reflects: both backends
    // must refract every row (3 rays per pixel), with r <= 1 so that the
    // weights stay in [0, 1] and the image matches.
    let case = "grazing_incidence_same_branch";
    let eye = DVec3::new(-1.0, 0.0, 1e-7);
    let toml = head(
        (9, 65),
        SKY,
        "max_depth = 1\ncutoff = 0.0\nshadows = \"none\"",
        (eye, DVec3::ZERO, DVec3::Z, 5.7e-6),
        "",
    ) + &hard_common::material("glass", &GLASS)
        + "[[objects]]\ntype = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nradius = 100.0\nmaterial = \"glass\"\n";
    let scene = parse(&toml);
    let check = |backend: &str, r: &Render| {
        for j in 0..65 {
            assert_eq!(
                branch_rays(r, 4, j),
                3,
                "{case} ({backend}): row {j} must hit the disk and refract"
            );
        }
    };
    both(case, &scene, BRANCH, &check);
}

// ---- tiny and extremely flat ellipsoids

#[test]
fn tiny_ellipsoid_from_far_away() {
    // Two balls of radius 1e-3 seen from 1e4 away (angular radius 1e-7, 15
    // pixels): a matte one against the sky and a glass one in front of a
    // chequered card. The camera looks along +y, so the rays' small x and z
    // components keep f32's full relative precision and primary visibility
    // is exact enough; the matte ball must cover pi 15^2 pixels within 5%
    // on both backends.
    let case = "tiny_ellipsoid_from_far_away";
    let r = 1e-3;
    let toml = head(
        (96, 48),
        DVec3::new(1.0, 0.0, 1.0),
        "max_depth = 6\nshadows = \"realistic\"",
        (
            DVec3::new(0.0, -1e4, 0.0),
            DVec3::ZERO,
            DVec3::Z,
            2.0 * (1.6e-7f64).atan().to_degrees(),
        ),
        "",
    ) + &light(DVec3::new(-2e3, -1e4, 5e3), DVec3::splat(0.8))
        + MATTE
        + &hard_common::material("glass", &GLASS)
        + "[materials.card]\nkd = 1.0\ntexture = { checker = [[0.9, 0.9, 0.8], [0.2, 0.2, 0.3]], repeat = [6, 6] }\n\n"
        + &ellipsoid(DVec3::new(-1.6e-3, 0.0, 0.0), DVec3::splat(r), "matte", "")
        + &ellipsoid(DVec3::new(1.6e-3, 0.0, 0.0), DVec3::splat(r), "glass", "")
        + "[[objects]]\ntype = \"triangle\"\nvertices = [[0.0, 4e-3, -2e-3], [4e-3, 4e-3, -2e-3], [4e-3, 4e-3, 2e-3]]\nmaterial = \"card\"\n\n"
        + "[[objects]]\ntype = \"triangle\"\nvertices = [[0.0, 4e-3, -2e-3], [4e-3, 4e-3, 2e-3], [0.0, 4e-3, 2e-3]]\nmaterial = \"card\"\n";
    let scene = parse(&toml);
    let want = std::f64::consts::PI * 15.0 * 15.0;
    let check = |backend: &str, r: &Render| {
        let covered = (0..48)
            .flat_map(|y| (0..48).map(move |x| (x, y)))
            .filter(|&(x, y)| r.image.pixel(x, y) != MAGENTA)
            .count() as f64;
        println!("{case} ({backend}): the matte ball covers {covered} pixels (pi 15^2 = {want:.0})");
        assert!(
            (covered - want).abs() <= 0.05 * want,
            "{case} ({backend}): the matte ball covers {covered} pixels, expected {want:.0}"
        );
    };
    both(case, &scene, TINY, &check);
}

/// The tiny balls: their rims.
const TINY: Bound = Bound {
    share_over_2: 0.02,
    max: 255,
    flip_mean: 0.01,
};

#[test]
fn ellipsoid_with_axes_1e3_1_1e_minus_3() {
    // A glass blade with semi-axes 1e3 : 1 : 1e-3 floating at z = 0.5 over
    // a plain floor, seen straight down through its middle: 2e-3 of glass
    // (attenuation 1) between two surfaces whose normals are +-z there, in a
    // scene 2e3 across — a spawn offset sized by the scene alone is as thick
    // as the blade. The middle pixel follows from the line model.
    let case = "ellipsoid_with_axes_1e3_1_1e-3";
    let blade = Mat {
        attenuation: Some(1.0),
        ..GLASS
    };
    let floor = Mat {
        color: DVec3::new(0.8, 0.75, 0.65),
        kd: 1.0,
        ks: 0.3,
        ior: None,
        attenuation: None,
    };
    let (height, c, half) = (3.0, 0.5, 1e-3);
    let intensity = DVec3::new(0.4, 0.4, 0.4);
    let eye = DVec3::new(0.0, 0.0, height);
    let toml = head(
        (33, 33),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (eye, DVec3::ZERO, DVec3::Y, 50.0),
        "",
    ) + &light(DVec3::new(0.0, 0.0, height + 2.0), intensity)
        + &hard_common::material("glass", &blade)
        + &hard_common::material("floor", &floor)
        + &ellipsoid(
            DVec3::new(0.0, 0.0, c),
            DVec3::new(1e3, 1.0, half),
            "glass",
            "",
        )
        + &rectangle((-7.0, -6.0), (9.0, 8.0), 0.0, true, "floor");
    let scene = parse(&toml);
    let surface = |z: f64, material, faces_eye| Surface {
        s: height - z,
        material,
        outside: None,
        faces_eye,
    };
    let model = Axis {
        surfaces: vec![
            surface(c + half, blade, true),
            surface(c - half, blade, false),
            surface(0.0, floor, true),
        ],
        lights: vec![axis::Light {
            s: -2.0,
            intensity,
        }],
        ambient: hard_common::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    };
    let want = model.pixel(None);
    println!("{case}: middle pixel by the line model {want:?}");
    let at = middle(&scene);
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, at, want);
    both(case, &scene, FLAT, &check);
}

/// A thin flat body over a plain floor: its rim only.
const FLAT: Bound = Bound {
    share_over_2: 0.01,
    max: 60,
    flip_mean: 0.005,
};

#[test]
fn slab_thinner_than_a_naive_offset() {
    // A glass slab 5e-5 thick (half the classic fixed epsilon of 1e-4, 3e-6
    // of the scene's size) at z = 0.5 over a plain floor, two rectangles
    // with outward normals, seen straight down: the middle pixel follows
    // from the line model; an offset that skips the lower face leaves the
    // ray "in glass" (attenuation 1) all the way down.
    let case = "slab_thinner_than_a_naive_offset";
    let slab = Mat {
        attenuation: Some(1.0),
        ..GLASS
    };
    let floor = Mat {
        color: DVec3::new(0.8, 0.75, 0.65),
        kd: 1.0,
        ks: 0.3,
        ior: None,
        attenuation: None,
    };
    let (height, bottom, thickness) = (3.0, 0.5, 5e-5);
    let intensity = DVec3::new(0.4, 0.4, 0.4);
    let eye = DVec3::new(0.0, 0.0, height);
    let toml = head(
        (65, 65),
        SKY,
        "max_depth = 8\ncutoff = 0.001\nshadows = \"realistic\"",
        (eye, DVec3::ZERO, DVec3::Y, 60.0),
        "",
    ) + &light(DVec3::new(0.0, 0.0, height + 2.0), intensity)
        + &hard_common::material("glass", &slab)
        + &hard_common::material("floor", &floor)
        + &rectangle((-2.3, -2.1), (2.7, 2.6), bottom + thickness, true, "glass")
        + &rectangle((-2.3, -2.1), (2.7, 2.6), bottom, false, "glass")
        + &rectangle((-6.0, -6.5), (7.0, 5.5), 0.0, true, "floor");
    let scene = parse(&toml);
    let surface = |z: f64, material, faces_eye| Surface {
        s: height - z,
        material,
        outside: None,
        faces_eye,
    };
    let model = Axis {
        surfaces: vec![
            surface(bottom + thickness, slab, true),
            surface(bottom, slab, false),
            surface(0.0, floor, true),
        ],
        lights: vec![axis::Light {
            s: -2.0,
            intensity,
        }],
        ambient: hard_common::AMBIENT,
        background: SKY,
        max_depth: 8,
        cutoff: 0.001,
        realistic: true,
    };
    let want = model.pixel(None);
    println!("{case}: middle pixel by the line model {want:?}");
    let at = middle(&scene);
    let check = |backend: &str, r: &Render| assert_formula(case, backend, r, at, want);
    both(case, &scene, FLAT, &check);
}
