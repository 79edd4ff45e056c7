//! Reflection and refraction: chains of total internal reflection to
//! max_depth, Fresnel at the critical angle and at grazing incidence, and
//! the branch each backend takes there.

use super::*;

// ---- chains of total internal reflection to max_depth

/// Long internal paths amplify an f32 difference in a normal at a bounce
/// near the critical angle into a different exit point (tests/gpu_accuracy.rs
/// measured 2 levels on its TIR scene).
const TIR: Bound = Bound {
    share_over_2: 0.005,
    max: 200,
    flip_mean: 0.005,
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
    for cos in [1e-7f64, 1e-12, 0.0] {
        let d = DVec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let (r, refracts) = check(d, 1.5, &format!("grazing entry, cos {cos:e}"));
        assert!(r > 0.999, "grazing entry, cos {cos:e}: r = {r}");
        assert!(
            refracts,
            "grazing entry, cos {cos:e}: entering glass never reflects totally"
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
    ) + &support::hard::material("glass", &glass)
        + "[[objects]]\ntype = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nradius = 100.0\nmaterial = \"glass\"\n";
    let scene = parse(&toml);
    let branches = |r: &Render| -> Vec<u32> { (0..65).map(|j| branch_rays(r, 4, j)).collect() };
    let c = cpu(&scene);
    assert_finite(case, "cpu", &c);
    let cb = branches(&c);
    // The CPU's branch is the f64 formula's for its own camera rays.
    for (j, &b) in cb.iter().enumerate() {
        let d = support::known::camera_ray(&scene, DVec3::Z, 4, j as u32, 0.5, 0.5);
        let (_, t) = vitrum::cpu::fresnel(d, DVec3::new(0.0, 0.0, -1.0), 1.0 / 1.5);
        assert_eq!(b, 2 + u32::from(t.is_some()), "{case}: row {j} on the CPU");
    }
    assert!(
        cb[0] == 3 && cb[64] == 2,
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
    let step = cb
        .iter()
        .position(|&b| b == 2)
        .expect("a totally reflecting row");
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
    ) + &support::hard::material("glass", &GLASS)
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
