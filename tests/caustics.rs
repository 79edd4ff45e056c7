//! `shadows = "caustics"` (docs/model.md §6.5): glass of ior 1 gives back
//! the direct term, an absorbing ball tints its caustic, both backends shoot
//! the same photons and render the same caustic, bad `[caustics]` values
//! name their key and line, a scene with nothing to aim at warns and renders
//! as `solid`, and more passes keep the image.

mod support;

use support::gpu::{cpu_render, gpu_available, gpu_render};
use vitrum::Scene;
use vitrum::cpu::Tracer;
use vitrum::gpu::{GpuOptions, GpuRenderer};

/// A glass ball over a matte floor under one light; `glass` is the ball's
/// extra material keys, `extra` more tables.
fn ball(glass: &str, extra: &str) -> Scene {
    let text = format!(
        r#"
ambient = [0.0, 0.0, 0.0]
background = [0.0, 0.0, 0.0]
[render]
width = 120
height = 120
max_depth = 6
shadows = "caustics"
[camera]
look_at = [0.0, 0.0, 0.0]
radius = 4.0
azimuth = -90.0
elevation = 89.0
fov = 40.0
[[lights]]
position = [0.3, -0.2, 6.0]
intensity = [1.0, 1.0, 1.0]
[materials.glass]
color = [1.0, 1.0, 1.0]
kd = 0.0
{glass}
[materials.floor]
color = [0.8, 0.8, 0.8]
kd = 1.0
[[objects]]
type = "quad"
corner = [-4.0, -4.0, 0.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 8.0, 0.0]
material = "floor"
[[objects]]
type = "sphere"
center = [0.0, 0.0, 1.0]
radius = 0.6
material = "glass"
{extra}
"#
    );
    Scene::from_toml_str(&text, ".").unwrap_or_else(|e| panic!("test scene: {e}"))
}

/// Mean of channel `c` over the pixels of the square `[x0, x1) x [y0, y1)`.
fn mean(image: &vitrum::Image, (x0, x1, y0, y1): (u32, u32, u32, u32), c: usize) -> f64 {
    let mut sum = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            sum += f64::from(image.pixel(x, y)[c]);
        }
    }
    sum / f64::from((x1 - x0) * (y1 - y0))
}

/// The floor under the ball, seen from above: inside its shadow.
const UNDER: (u32, u32, u32, u32) = (50, 70, 50, 70);

#[test]
fn glass_of_ior_1_gives_back_the_direct_term() {
    // With ior 1 nothing bends and nothing reflects: the photons land where
    // the straight shadow rays would have, and the photon convention's l^2
    // makes their density the direct term IL KD C cos(a).
    let mut scene = ball("ior = 1.0", "");
    let caustic = cpu_render(&scene).image;
    scene.render.shadows = vitrum::scene::ShadowMode::None;
    let direct = cpu_render(&scene).image;
    let (c, d) = (mean(&caustic, UNDER, 1), mean(&direct, UNDER, 1));
    assert!(
        d > 100.0,
        "the floor under the ball is lit without shadows ({d})"
    );
    assert!(
        (c - d).abs() / d < 0.02,
        "ior 1: the photons' mean {c} over the shadow against the direct term's {d}"
    );
    // And with plain solid shadows the same floor is dark: the light there
    // really comes from the photons.
    scene.render.shadows = vitrum::scene::ShadowMode::Solid;
    let solid = cpu_render(&scene).image;
    assert!(
        mean(&solid, UNDER, 1) < 0.1 * d,
        "solid shadows leave the floor dark"
    );
}

#[test]
fn a_ball_focuses_light_into_a_bright_spot_in_its_shadow() {
    let scene = ball("ior = 1.5", "");
    let image = cpu_render(&scene).image;
    let mut direct_scene = scene.clone();
    direct_scene.render.shadows = vitrum::scene::ShadowMode::None;
    let direct = cpu_render(&direct_scene).image;
    // The brightest 4x4 block under the ball outshines the unshadowed floor.
    let mut best = 0.0_f64;
    for y in (40..80).step_by(2) {
        for x in (40..80).step_by(2) {
            best = best.max(mean(&image, (x, x + 4, y, y + 4), 1));
        }
    }
    let open = mean(&direct, UNDER, 1);
    assert!(
        best > 1.2 * open,
        "the caustic's peak {best} against the open floor {open}"
    );
}

#[test]
fn an_absorbing_ball_tints_its_caustic() {
    let scene = ball(
        "ior = 1.5\nabsorption = { color = [0.9, 0.3, 0.3], distance = 1.0 }",
        "",
    );
    let image = cpu_render(&scene).image;
    let (r, g) = (mean(&image, UNDER, 0), mean(&image, UNDER, 1));
    assert!(r > 20.0, "the caustic is lit ({r})");
    assert!(
        r > 1.5 * g,
        "red glass throws red light: red {r}, green {g}"
    );
}

#[test]
fn more_passes_keep_the_image_and_shrink_the_radius() {
    let one = cpu_render(&ball("ior = 1.5", "[caustics]\nphotons = 200000")).image;
    let three = cpu_render(&ball(
        "ior = 1.5",
        "[caustics]\nphotons = 200000\npasses = 3",
    ))
    .image;
    let plan = vitrum::photon::plan(&ball("ior = 1.5", "[caustics]\npasses = 3\nradius = 0.1"))
        .expect("a plan");
    let radii = plan.radii.expect("given");
    assert!(radii[1] < radii[0] && radii[2] < radii[1], "{radii:?}");
    let d = vitrum::image::difference(&one, &three).expect("same size");
    assert!(
        d.rmse < 6.0 / 255.0,
        "three passes change the image by rmse {} levels",
        d.rmse
    );
    assert_ne!(one.rgb8, three.rgb8, "three passes shoot more photons");
}

#[test]
fn a_scene_with_nothing_to_aim_at_warns_and_renders_as_solid() {
    let mut scene = ball("", "");
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("rendering as solid")),
        "warnings: {:?}",
        scene.warnings
    );
    let caustic = cpu_render(&scene).image;
    scene.render.shadows = vitrum::scene::ShadowMode::Solid;
    assert_eq!(caustic.rgb8, cpu_render(&scene).image.rgb8);
}

#[test]
fn bad_caustics_values_name_their_key_and_line() {
    for (table, key) in [
        ("photons = 0", "photons"),
        ("photons = -5", "photons"),
        ("photons = nan", "photons"),
        ("photons = 1.5", "photons"),
        ("photons = 200000000", "photons"),
        ("radius = 0.0", "radius"),
        ("radius = -1.0", "radius"),
        ("radius = nan", "radius"),
        ("passes = 0", "passes"),
        ("passes = 5000", "passes"),
        ("photons = 1000000\npasses = 500", "passes"),
        ("photon = 5", "photon"),
    ] {
        let text =
            format!("[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 3.0\n[caustics]\n{table}\n");
        let e = Scene::from_toml_str(&text, ".")
            .expect_err(table)
            .to_string();
        assert!(e.contains(&format!("caustics.{key}")), "{table}: {e}");
        assert!(e.contains("line"), "{table}: {e}");
    }
}

#[test]
#[cfg_attr(
    vitrum_no_gpu,
    ignore = "needs a GPU adapter: this machine has no Vulkan driver"
)]
fn both_backends_shoot_the_same_photons_and_render_the_same_caustic() {
    if !gpu_available("both_backends_shoot_the_same_photons_and_render_the_same_caustic") {
        return;
    }
    let scene = ball(
        "ior = 1.5\nks = 0.5\np = 100",
        "[caustics]\nphotons = 200000",
    );
    assert!(scene.materials.iter().any(|m| m.ks == 0.5));
    let cpu = Tracer::new(&scene).photons.expect("a CPU map");
    let gpu = GpuRenderer::new(&scene, &GpuOptions::default())
        .unwrap_or_else(|e| panic!("GPU: {e}"))
        .photon_map
        .expect("a GPU map");
    let (c, g) = (cpu.photons(), gpu.photons());
    let off = c.len().abs_diff(g.len()) as f64 / c.len() as f64;
    assert!(c.len() > 100_000, "photons kept: {}", c.len());
    assert!(
        off < 0.002,
        "kept {} on the CPU, {} on the GPU",
        c.len(),
        g.len()
    );
    // The same photons, one by one: the density each map finds at the
    // first thousand CPU photons agrees to f32 precision (the radius too,
    // chosen from each map's own photons).
    let (rc, rg) = (cpu.radii()[0], gpu.radii()[0]);
    assert!((rc - rg).abs() / rc < 0.01, "radius: CPU {rc}, GPU {rg}");
    let up = glam::DVec3::Z;
    let same = c
        .iter()
        .take(1000)
        .filter(|ph| {
            let (a, b) = (cpu.irradiance(ph.p, up), gpu.irradiance(ph.p, up));
            (a - b).abs().max_element() <= 0.02 * a.max_element().max(1e-9)
        })
        .count();
    assert!(
        same >= 950,
        "{same} of the first 1000 photons' densities agree"
    );
    let power = |m: &[vitrum::photon::Photon]| {
        m.iter()
            .map(|p| f64::from(p.power.element_sum()))
            .sum::<f64>()
    };
    let (pc, pg) = (power(c), power(g));
    assert!(
        (pc - pg).abs() / pc < 1e-3,
        "power kept: CPU {pc}, GPU {pg}"
    );
    // And the images: f32 against f64 on the same photons.
    let a = cpu_render(&scene).image;
    let b = gpu_render(&scene, 0).image;
    let d = vitrum::image::difference(&a, &b).expect("same size");
    assert!(
        d.rmse < 2.0 / 255.0,
        "GPU against CPU: rmse {} levels",
        d.rmse
    );
}

#[test]
fn the_power_kept_is_the_power_through_the_glass() {
    // A clear ball inside a closed matte room, the lamp outside the ball:
    // every photon that meets the ball leaves it, reflected or refracted,
    // and lands on a wall, so over every branch its Fresnel factors add up
    // to one (§5.3, energy is conserved at each event). Without the l^2 of
    // the photon convention, the power kept is then the lamp's intensity
    // times the solid angle the ball subtends: what enters the glass
    // comes out again, all of it.
    let text = r#"
[render]
max_depth = 16
cutoff = 0.0
shadows = "caustics"
[caustics]
photons = 200000
[camera]
look_at = [0.0, 0.0, 0.0]
radius = 3.0
azimuth = -90.0
elevation = 20.0
fov = 40.0
[[lights]]
position = [0.0, 0.0, 3.0]
intensity = [1.0, 1.0, 1.0]
[materials.glass]
kd = 0.0
ior = 1.5
[materials.wall]
kd = 1.0
[[objects]]
type = "box"
center = [0.0, 0.0, 0.0]
size = [10.0, 10.0, 10.0]
flip_normal = true
material = "wall"
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "glass"
"#;
    let scene = Scene::from_toml_str(text, ".").unwrap_or_else(|e| panic!("{e}"));
    let map = Tracer::new(&scene).photons.expect("a map");
    let kept: f64 = map
        .photons()
        .iter()
        .map(|p| f64::from(p.power.y) / f64::from(p.travelled).powi(2))
        .sum();
    let cos = (1.0 - (1.0_f64 / 3.0).powi(2)).sqrt();
    let through = 2.0 * std::f64::consts::PI * (1.0 - cos);
    assert!(
        (kept - through).abs() / through < 2e-3,
        "power kept {kept} against the ball's solid angle {through}"
    );
}

/// The ball scene as a file in `dir`, with `photons` photons.
fn ball_file(dir: &support::cli::TempDir, photons: u32) -> String {
    let text = format!(
        r#"
[render]
width = 61
height = 47
max_depth = 6
shadows = "caustics"
[caustics]
photons = {photons}
[camera]
look_at = [0.0, 0.0, 0.5]
radius = 4.0
azimuth = -90.0
elevation = 60.0
fov = 40.0
[[lights]]
position = [0.3, -0.2, 6.0]
intensity = [1.0, 1.0, 1.0]
[materials.glass]
kd = 0.0
ior = 1.5
[materials.floor]
kd = 1.0
[[objects]]
type = "quad"
corner = [-4.0, -4.0, 0.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 8.0, 0.0]
material = "floor"
[[objects]]
type = "sphere"
center = [0.0, 0.0, 1.0]
radius = 0.6
material = "glass"
"#
    );
    dir.write("ball.toml", text);
    "ball.toml".into()
}

fn bands_merge_to_the_whole_caustic_render(backend: &str) {
    use support::cli::{TempDir, vitrum};
    let dir = TempDir::new(&format!("caustic-bands-{backend}"));
    let scene = ball_file(&dir, 50_000);
    let run = |extra: &[&str]| {
        let mut args = vec!["render", scene.as_str(), "--backend", backend, "-q"];
        args.extend_from_slice(extra);
        let out = vitrum(&dir, &args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&["-o", "full.png"]);
    let mut parts = Vec::new();
    for k in 1..=3 {
        let name = format!("band{k}.png");
        run(&["--tile", &format!("{k}/3"), "-o", &name]);
        parts.push(name);
    }
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["-o", "merged.png"]);
    let out = vitrum(&dir, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let full = std::fs::read(dir.path().join("full.png")).unwrap();
    let merged = std::fs::read(dir.path().join("merged.png")).unwrap();
    assert!(
        full == merged,
        "{backend}: the bands of a caustic render merge to another image"
    );
}

#[test]
fn cpu_bands_of_a_caustic_render_merge_to_the_whole() {
    bands_merge_to_the_whole_caustic_render("cpu");
}

#[test]
#[cfg_attr(
    vitrum_no_gpu,
    ignore = "needs a GPU adapter: this machine has no Vulkan driver"
)]
fn gpu_bands_of_a_caustic_render_merge_to_the_whole() {
    if gpu_available("gpu_bands_of_a_caustic_render_merge_to_the_whole") {
        bands_merge_to_the_whole_caustic_render("gpu");
    }
}

#[test]
fn the_photon_pass_has_its_own_progress_events() {
    use support::cli::{TempDir, vitrum};
    let dir = TempDir::new("caustic-progress");
    let scene = ball_file(&dir, 30_000);
    let out = vitrum(
        &dir,
        &[
            "render",
            &scene,
            "--backend",
            "cpu",
            "--progress",
            "json",
            "-o",
            "p.png",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let events: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    let photons: Vec<&serde_json::Value> =
        events.iter().filter(|e| e["event"] == "photons").collect();
    let last = photons.last().expect("photon events");
    assert_eq!(last["photons_done"], 30_000, "{last}");
    assert_eq!(last["photons"], 30_000, "{last}");
    // The photon pass comes before the first band of pixels.
    let first_pixels = events
        .iter()
        .position(|e| e["event"] == "progress")
        .expect("progress");
    let last_photons = events
        .iter()
        .rposition(|e| e["event"] == "photons")
        .unwrap();
    assert!(
        last_photons < first_pixels,
        "photons after pixels: {events:?}"
    );
}
