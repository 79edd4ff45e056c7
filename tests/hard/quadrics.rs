//! Quadric numerics: grazing rays at silhouettes, a hyperboloid ray with
//! a = 0 and one along the axis, a ray tangent to an ellipsoid.

use super::*;

// ---- grazing and tangent rays at quadric silhouettes

/// Silhouette pixels are where f32 and f64 pick different surfaces: the
/// maximum is the magenta background against a dark floor cell.
const SILHOUETTES: Bound = Bound {
    share_over_2: 0.005,
    max: 255,
    flip_mean: 0.005,
};

#[test]
fn grazing_rays_at_silhouettes() {
    let case = "grazing_rays_at_silhouettes";
    let scene = load("silhouettes");
    let (c, g) = both(case, &scene, SILHOUETTES, &no_check);
    let Some(g) = g else { return };
    // Every difference must be an edge moved by less than a pixel: the GPU
    // pixel lies within what the CPU shows around it.
    let far = support::hard::beyond_neighbourhood(&c.image, &g.image, 2);
    println!("{case}: {} pixel(s) beyond the CPU's 3x3 range", far.len());
    assert!(
        far.len() <= 4,
        "{case}: {} GPU pixels lie outside the CPU's 3x3 neighbourhood, e.g. {:?}",
        far.len(),
        &far[..far.len().min(8)]
    );
}

// ---- hyperboloid: a ray parallel to the asymptotic cone, one along the axis

/// The hyperboloid x^2 + y^2 - z^2 = 1 (axes 1, 1, 1), z in [-3, 3].
fn unit_hyperboloid() -> String {
    hyperboloid(DVec3::ZERO, DVec3::ONE, "matte", "z_range = [-3.0, 3.0]")
}

/// Quadric cases with a few silhouette pixels.
const QUADRIC: Bound = Bound {
    share_over_2: 0.01,
    max: 255,
    flip_mean: 0.01,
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
    let want = support::hard::AMBIENT * kd * color
        + intensity * (kd * color * n.dot(l) + ks * mirrored.dot(l).max(0.0).powf(20.0));
    assert!(n.dot(l) > 0.0, "the lamp lights the hit side");
    println!("{case}: middle pixel by the formula {want:?}");
    let check = |backend: &str, r: &Render| {
        assert_formula(case, backend, r, at, want);
        // The shading is smooth there: the a = 0 pixel lies on the line
        // through its neighbours on either side, to rounding.
        let here = r.image.pixel(at.0, at.1);
        let (x, y) = at;
        for (a, b) in [((x - 1, y), (x + 1, y)), ((x, y - 1), (x, y + 1))] {
            let (pa, pb) = (r.image.pixel(a.0, a.1), r.image.pixel(b.0, b.1));
            let mean = mean_pixel(pa, pb);
            assert!(
                pixel_diff(here, mean) <= 2,
                "{case} ({backend}): the a = 0 pixel {here:?} jumps against its neighbours {pa:?} and {pb:?}"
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
