//! Scale: the same scene moved by 1e4 or scaled by 1e-3 and 1e4; glass
//! thinner than any fixed offset (a 2e-4 wall, a 5e-5 slab) and very thick
//! glass; a tiny ball far away and an ellipsoid of axes 1e3 : 1 : 1e-3.

use super::*;

// ---- scale and translation (docs/model.md §3): the same image on both backends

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
    same_image_when_moved(
        "translated_1e4",
        &support::known::translate_scene(&glass(), offset),
    );
}

#[test]
fn scaled_1e_minus_3() {
    same_image_when_moved("scaled_1e-3", &support::known::scale_scene(&glass(), 1e-3));
}

#[test]
fn scaled_1e4() {
    same_image_when_moved("scaled_1e4", &support::known::scale_scene(&glass(), 1e4));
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
        ambient: support::hard::AMBIENT,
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
        + &support::hard::material("glass", &thin)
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
        + &support::hard::material("glass", &thick)
        + &support::hard::material("core", &core)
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

// ---- tiny and extremely flat ellipsoids

/// Two balls of radius 1e-3 seen from 1e4 away (angular radius 1e-7, 15
/// pixels): a matte one against the sky (centred on pixel (24, 24)) and a
/// glass one (centred on (72, 24)) in front of a chequered card that fills
/// the right half. The camera looks along +y, so the rays' small x and z
/// components keep f32's full relative precision.
fn tiny_balls() -> Scene {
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
        + &support::hard::material("glass", &GLASS)
        + "[materials.card]\nkd = 1.0\ntexture = { checker = [[0.9, 0.9, 0.8], [0.2, 0.2, 0.3]], repeat = [6, 6] }\n\n"
        + &ellipsoid(DVec3::new(-1.6e-3, 0.0, 0.0), DVec3::splat(r), "matte", "")
        + &ellipsoid(DVec3::new(1.6e-3, 0.0, 0.0), DVec3::splat(r), "glass", "")
        + &support::hard::triangle(
            DVec3::new(0.0, 4e-3, -2e-3),
            DVec3::new(4e-3, 4e-3, -2e-3),
            DVec3::new(4e-3, 4e-3, 2e-3),
            "card",
        )
        + &support::hard::triangle(
            DVec3::new(0.0, 4e-3, -2e-3),
            DVec3::new(4e-3, 4e-3, 2e-3),
            DVec3::new(0.0, 4e-3, 2e-3),
            "card",
        );
    parse(&toml)
}

/// The matte ball must cover pi 15^2 pixels within 5%.
fn assert_tiny_ball_covered(case: &str, backend: &str, r: &Render) {
    let want = std::f64::consts::PI * 15.0 * 15.0;
    let covered = (0..48)
        .flat_map(|y| (0..48).map(move |x| (x, y)))
        .filter(|&(x, y)| r.image.pixel(x, y) != MAGENTA)
        .count() as f64;
    println!("{case} ({backend}): the matte ball covers {covered} pixels (pi 15^2 = {want:.0})");
    assert!(
        (covered - want).abs() <= 0.05 * want,
        "{case} ({backend}): the matte ball covers {covered} pixels, expected {want:.0}"
    );
}

/// The card (4e-3 across, 1e4 away) must show wherever the glass ball does
/// not hide it.
fn assert_card_visible(case: &str, backend: &str, r: &Render) {
    let holes: Vec<(u32, u32)> = (0..48)
        .flat_map(|y| (48..96).map(move |x| (x, y)))
        .filter(|&(x, y)| (f64::from(x) - 72.0).hypot(f64::from(y) - 24.0) > 17.0)
        .filter(|&(x, y)| r.image.pixel(x, y) == MAGENTA)
        .collect();
    assert!(
        holes.is_empty(),
        "{case} ({backend}): {} pixel(s) of the card show the background, e.g. {:?}",
        holes.len(),
        &holes[..holes.len().min(8)]
    );
}

#[test]
fn tiny_ellipsoid_from_far_away() {
    // Primary visibility of the tiny matte ball, on both backends; the CPU
    // also shows the card and no NaN anywhere. The GPU's f32 cannot resolve
    // these balls (an f32 step at 1e4 is ~1e-3, their radius, and a primary
    // ray's direction is known to ~6e-8 rad, 0.6 of their angular radius):
    // its image is finite and covers the matte ball, but is not the CPU's,
    // and the precision check says so (next test). Its figures are printed.
    let case = "tiny_ellipsoid_from_far_away";
    let scene = tiny_balls();
    let c = cpu(&scene);
    assert_finite(case, "cpu", &c);
    assert_tiny_ball_covered(case, "cpu", &c);
    assert_card_visible(case, "cpu", &c);
    if !gpu_available(case) {
        return;
    }
    let g = gpu_unchecked(&scene);
    assert_finite(case, "gpu", &g);
    assert_tiny_ball_covered(case, "gpu", &g);
    let reported = Bound {
        share_over_2: 1.0,
        max: 255,
        flip_mean: 1.0,
    };
    assert_cpu_gpu(case, &c, &g, reported);
}

#[test]
fn tiny_ellipsoid_from_far_away_is_flagged_for_the_gpu() {
    // What `render --backend auto` uses to send such a scene to the CPU
    // reference (and `--backend gpu` to warn): the first object too small
    // for f32 at its distance is the matte ball, objects[0].
    let u = vitrum::gpu::unresolved(&tiny_balls()).expect("the tiny balls are flagged");
    assert_eq!((u.object, u.kind), (0, "ellipsoid"), "{u}");
    assert!((u.size - 1e-3).abs() < 1e-12, "{u}");
    assert!((u.distance - 1e4).abs() < 1e-3, "{u}");
    assert!(
        u.to_string()
            .starts_with("objects[0] (ellipsoid) is 1.000e-3 across at 1.000e4"),
        "{u}"
    );
}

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
        + &support::hard::material("glass", &blade)
        + &support::hard::material("floor", &floor)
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
        lights: vec![axis::Light { s: -2.0, intensity }],
        ambient: support::hard::AMBIENT,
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
        + &support::hard::material("glass", &slab)
        + &support::hard::material("floor", &floor)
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
        lights: vec![axis::Light { s: -2.0, intensity }],
        ambient: support::hard::AMBIENT,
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
