//! Media: the camera and a light inside the glass, water inside glass.

use super::*;

// ---- the camera and a light inside the glass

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
        + &support::hard::material("glass", &GLASS)
        + &ellipsoid(DVec3::ZERO, DVec3::splat(r), "glass", "");
    let scene = parse(&toml);
    let model = Axis {
        surfaces: axis::concentric(0.0, &[r], &[GLASS]),
        lights: vec![axis::Light { s: 0.0, intensity }],
        ambient: support::hard::AMBIENT,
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
    // ball lights the floor through the glass at full strength (docs/model.md §8:
    // the only crossing enters the ball, leaving air, and the stretch after
    // the last crossing is not attenuated). A floor pixel seen directly
    // must equal the formula with that visibility.
    let case = "light_inside_glass";
    let scene = load("light_in_glass");
    let (center, radius) = (DVec3::new(0.0, 0.0, 0.9), 0.6);
    let (px, py) = (40, 112);
    let eye = scene.camera.eye;
    let d = support::known::camera_ray(&scene, DVec3::Z, px, py, 0.5, 0.5);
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

// ---- nested media: water inside glass

const WATER: Mat = Mat {
    color: DVec3::new(0.85, 0.95, 1.0),
    kd: 0.03,
    ks: 0.7,
    ior: Some(1.33),
    attenuation: Some(8.0),
};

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
        + &support::hard::material("glass", &GLASS)
        + &support::hard::material("water", &WATER)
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
    assert_ne!(support::known::rgb8(want), support::known::rgb8(wrong));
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
