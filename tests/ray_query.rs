//! The ray-query path (`--accel rayquery`): the driver's acceleration
//! structure finds the meshes' triangles and our own test decides each hit,
//! so it finds the same nearest triangle as the compute BVH on random
//! meshes, renders the mesh scenes as the BVH does (every `compare` in the
//! GPU tests also holds it to the CPU's bounds), follows an animation's
//! frames, is refused in one line where the adapter lacks it, and its
//! acceleration structure is held to the adapter's limits.

mod support;

use glam::DVec3;
use support::cli::{TempDir, command, vitrum};
use support::gpu::{gpu_available, gpu_render_with, has_mesh, ray_queries_required};
use support::mesh::Tessellation;
use vitrum::accel::Accel;
use vitrum::gpu::{GpuOptions, GpuRenderer, Needs, ProbeRay, check_limits};
use vitrum::image::difference;

/// A soup of `n` random triangles in the unit cube about the origin, from
/// a fixed seed: thin, overlapping and crossing triangles, the hard case
/// for a nearest search.
/// Uniform numbers in [0, 1) from `seed` by xorshift64*: a fixed sequence,
/// the same on every machine.
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn soup(n: usize, seed: u64) -> Tessellation {
    let mut next = uniform(seed);
    let mut t = Tessellation::default();
    for k in 0..n {
        let c = DVec3::new(next(), next(), next()) - 0.5;
        for _ in 0..3 {
            t.positions
                .push(c + 0.3 * (DVec3::new(next(), next(), next()) - 0.5));
        }
        let b = 3 * k as u32;
        t.triangles.push([b, b + 1, b + 2]);
    }
    t
}

fn soup_scene(dir: &TempDir) -> vitrum::Scene {
    soup(400, 7).write(dir, "soup.obj");
    let text = r#"
[camera]
eye = [0.0, -3.0, 0.4]
look_at = [0.0, 0.0, 0.0]
fov = 40.0

[render]
width = 48
height = 48
max_depth = 4
shadows = "realistic"

[[lights]]
position = [2.0, -3.0, 4.0]
intensity = [1.0, 1.0, 1.0]

[materials.glass]
color = [1.0, 1.0, 1.0]
kd = 0.0
ks = 0.2
p = 40.0
ior = 1.5

[[objects]]
type = "mesh"
file = "soup.obj"
material = "glass"
"#;
    support::scene_in(text, dir.path().to_str().unwrap())
}

/// Rays from random points around the cube into it, from a fixed seed.
fn rays(n: usize) -> Vec<ProbeRay> {
    let mut next = uniform(0x9e37_79b9_7f4a_7c15);
    (0..n)
        .map(|_| {
            let from = DVec3::new(next(), next(), next()) * 4.0 - 2.0;
            let to = DVec3::new(next(), next(), next()) - 0.5;
            ProbeRay {
                origin: from,
                dir: (to - from).normalize(),
                t_max: 1e30,
            }
        })
        .collect()
}

/// The nearest crossing of each ray through the probe: its distance and
/// the triangle's three vertex indices (the same in every encoding, where
/// the primitive's index is not), or -1 for a miss.
const NEAREST: &str = "vec4<f32>(search_after(o, d, t_max, 0.0, NONE, true).t, \
    select(-1.0, f32(prims[min(search_after(o, d, t_max, 0.0, NONE, true).prim, arrayLength(&prims) - 1u)].a), search_after(o, d, t_max, 0.0, NONE, true).prim != NONE), \
    f32(prims[min(search_after(o, d, t_max, 0.0, NONE, true).prim, arrayLength(&prims) - 1u)].b), \
    f32(prims[min(search_after(o, d, t_max, 0.0, NONE, true).prim, arrayLength(&prims) - 1u)].c))";

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn ray_queries_find_the_bvhs_nearest_triangle_on_a_random_soup() {
    let name = "ray_queries_find_the_bvhs_nearest_triangle_on_a_random_soup";
    if !gpu_available(name) || !ray_queries_required(name) {
        return;
    }
    let dir = TempDir::new("rq-soup");
    let scene = soup_scene(&dir);
    let probes = rays(4000);
    let found = |accel: Accel| {
        let options = GpuOptions {
            accel,
            ..Default::default()
        };
        let g = GpuRenderer::for_probes(&scene, &options).expect("a renderer");
        let mut out = g.probe(NEAREST, &probes).expect("the probe runs");
        // A miss reads no triangle: only its -1 and its distance count.
        for h in out.iter_mut().filter(|h| h[1] < 0.0) {
            h[2] = -1.0;
            h[3] = -1.0;
        }
        out
    };
    let bvh = found(Accel::Bvh);
    let rq = found(Accel::RayQuery);
    let hits = bvh.iter().filter(|h| h[1] >= 0.0).count();
    // The rays aim into the soup: most meet a triangle, some miss it.
    assert!(
        hits > probes.len() / 2 && hits < probes.len(),
        "{hits} of {} rays hit",
        probes.len()
    );
    let differ: Vec<usize> = (0..probes.len()).filter(|&k| bvh[k] != rq[k]).collect();
    assert!(
        differ.is_empty(),
        "{} of {} rays found another nearest crossing, first: ray {} bvh {:?} rayquery {:?}",
        differ.len(),
        probes.len(),
        differ[0],
        bvh[differ[0]],
        rq[differ[0]]
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_wine_glass_renders_the_same_through_ray_queries_as_through_the_bvh() {
    let name = "the_wine_glass_renders_the_same_through_ray_queries_as_through_the_bvh";
    if !gpu_available(name) || !ray_queries_required(name) {
        return;
    }
    for shadows in [
        vitrum::scene::ShadowMode::Solid,
        vitrum::scene::ShadowMode::Realistic,
    ] {
        let mut scene = support::gpu::builtin("wineglass", 64, 48);
        scene.render.shadows = shadows;
        assert!(has_mesh(&scene));
        let render = |accel: Accel| {
            gpu_render_with(
                &scene,
                &GpuOptions {
                    accel,
                    ..Default::default()
                },
            )
        };
        let (bvh, rq) = (render(Accel::Bvh), render(Accel::RayQuery));
        // The same triangle tests in another order of visit: measured
        // identical on lavapipe (Mesa 25.0.7); a tie of two triangles of
        // the one mesh at exactly the same f32 distance could take the
        // other one, so at most a few pixels may differ.
        let d = difference(&bvh.image, &rq.image).unwrap();
        assert!(
            d.share_over(1) <= 0.001,
            "{shadows:?}: {:.4}% of pixels differ, max {}",
            100.0 * d.share_over(1),
            d.max_abs
        );
        assert_eq!(bvh.rays.total(), rq.rays.total(), "{shadows:?}");
    }
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn an_animation_frame_rebuilds_the_acceleration_structure() {
    let name = "an_animation_frame_rebuilds_the_acceleration_structure";
    if !gpu_available(name) || !ray_queries_required(name) {
        return;
    }
    let first = support::gpu::builtin("wineglass", 48, 36);
    // Another frame: the camera moved, so every eye-relative vertex did.
    let mut second = first.clone();
    let c = &first.camera;
    let mut moved = vitrum::scene::Camera::look_at(
        c.eye + DVec3::new(0.7, -0.4, 0.3),
        c.look_at,
        c.up_hint,
        c.fov,
    )
    .expect("a camera");
    moved.medium = c.medium;
    second.camera = moved;
    let options = |accel| GpuOptions {
        accel,
        ..Default::default()
    };
    let mut animated = GpuRenderer::new(&first, &options(Accel::RayQuery)).unwrap();
    let before = animated.render(None).unwrap();
    animated.set_frame(&second).unwrap();
    let after = animated.render(None).unwrap();
    let fresh = GpuRenderer::new(&second, &options(Accel::RayQuery))
        .unwrap()
        .render(None)
        .unwrap();
    assert_eq!(
        after.image.rgb8, fresh.image.rgb8,
        "the frame equals a fresh render"
    );
    let moved = difference(&before.image, &after.image).unwrap();
    assert!(moved.share_over(4) > 0.05, "the frame shows the new view");
}

#[test]
fn vitrum_info_says_whether_each_adapter_offers_ray_queries() {
    let dir = TempDir::new("rq-info");
    let out = vitrum(&dir, &["info"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let adapters = vitrum::gpu::summaries();
    let lines = text.lines().filter(|l| l.contains("ray queries: ")).count();
    assert_eq!(lines, adapters.len(), "{text}");
    for a in &adapters {
        let said = if a.ray_query {
            "ray queries: offered"
        } else {
            "ray queries: not offered"
        };
        assert!(text.contains(said), "{said:?} missing from {text}");
    }
}

#[test]
fn rayquery_on_an_adapter_without_ray_queries_is_one_error_line() {
    // Mesa's OpenGL driver runs on the same software GPU and has no ray
    // queries: wgpu's GL backend stands for such an adapter.
    let dir = TempDir::new("rq-refused");
    let out = command(
        &dir,
        &[
            "render",
            "--scene",
            "wineglass",
            "--backend",
            "gpu",
            "--accel",
            "rayquery",
            "--width",
            "8",
            "--height",
            "6",
            "-o",
            "never.png",
        ],
    )
    .env("WGPU_BACKEND", "gl")
    .output()
    .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    if err.contains("no GPU adapter") {
        let ci = std::env::var("CI").ok();
        assert!(
            !support::gpu::ci_requires_gpu(ci.as_deref()),
            "CI has Mesa's OpenGL driver (libgl1-mesa-dri): {err}"
        );
        eprintln!("SKIPPED: no OpenGL adapter to stand for one without ray queries");
        return;
    }
    assert!(!out.status.success());
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        dir.entries().is_empty(),
        "nothing written: {:?}",
        dir.entries()
    );
    assert!(
        lines[0].contains("does not offer ray queries") && lines[0].contains("--accel rayquery"),
        "{err}"
    );
}

#[test]
fn the_limits_check_covers_the_acceleration_structures() {
    let needs = Needs {
        largest_buffer: 1024,
        largest_name: "the BVH and mesh buffers",
        workgroups: 1,
        workgroup_size: 64,
        storage_buffers: 4,
        blas_primitives: 1 << 24,
        tlas_instances: 1001,
    };
    let mut have = wgpu::Limits::downlevel_defaults();
    have.max_blas_primitive_count = (1 << 24) - 1;
    have.max_tlas_instance_count = 1 << 24;
    let e = check_limits(&have, "lavapipe", &needs)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("max_blas_primitive_count")
            && e.contains("16777216")
            && e.contains("16777215")
            && e.contains("acceleration structure"),
        "{e}"
    );
    have.max_blas_primitive_count = 1 << 24;
    assert!(check_limits(&have, "lavapipe", &needs).is_ok());
    // The top level: one instance per object that places a shared mesh,
    // and one for the plain meshes.
    have.max_tlas_instance_count = 1000;
    let e = check_limits(&have, "lavapipe", &needs)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("max_tlas_instance_count") && e.contains("1001") && e.contains("1000"),
        "{e}"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_photon_pass_through_ray_queries_lands_the_bvhs_photons() {
    let name = "the_photon_pass_through_ray_queries_lands_the_bvhs_photons";
    if !gpu_available(name) || !ray_queries_required(name) {
        return;
    }
    // The built-in caustics scene: its wine glass is a mesh, which the
    // photons cross and leave through ray queries here.
    let mut scene = support::gpu::builtin("caustics", 48, 36);
    scene.render.caustics.photons = 20_000;
    assert!(has_mesh(&scene));
    let shoot = |accel: Accel| {
        let options = GpuOptions {
            accel,
            ..Default::default()
        };
        let mut r = GpuRenderer::new(&scene, &options).expect("a renderer");
        let image = r.render(None).expect("a render").image;
        (r.photon_map.take().expect("a photon map"), image)
    };
    let (bvh, bvh_image) = shoot(Accel::Bvh);
    let (rq, rq_image) = shoot(Accel::RayQuery);
    let (a, b) = (bvh.photons(), rq.photons());
    assert!(a.len() > 1000, "photons kept: {}", a.len());
    assert_eq!(a.len(), b.len(), "photons kept");
    let moved = a
        .iter()
        .zip(b)
        .filter(|(p, q)| p.p != q.p || p.power != q.power)
        .count();
    assert_eq!(moved, 0, "{moved} of {} photons landed elsewhere", a.len());
    let d = difference(&bvh_image, &rq_image).unwrap();
    assert!(
        d.share_over(1) <= 0.001,
        "{:.4}% of pixels differ",
        100.0 * d.share_over(1)
    );
}
