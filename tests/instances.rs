//! Instancing: objects that use one mesh file share one copy of it, placed
//! per object. On the CPU an instance is traced exactly as a separately
//! loaded copy (same HDR pixels, same rays); on the GPU, through the
//! compute walk and ray queries, an instanced scene keeps to the CPU's
//! bounds and follows an animation's frames; the scene limits count the triangles stored; and `vitrum gen
//! glasses` writes a scene of many glasses on one mesh.

mod support;

use std::sync::Arc;

use glam::DVec3;
use support::cli::{TempDir, succeeds, text, vitrum};
use support::gpu::{compare, gpu_available};
use support::mesh::Tessellation;
use vitrum::cpu::CpuOptions;
use vitrum::scene::Shape;

/// A glass-like closed mesh: the generator's wine glass, small.
fn glass_mesh() -> Tessellation {
    let m = vitrum::r#gen::generate(vitrum::r#gen::Model::Wineglass, 1500);
    Tessellation {
        positions: m.positions,
        triangles: m.triangles,
    }
}

/// Nine placements: translations on a grid, turns about every axis,
/// uniform and non-uniform scales, smooth and flat, one flipped.
fn placements() -> Vec<String> {
    let mut out = Vec::new();
    for k in 0..9 {
        let (x, y) = ((k % 3) as f64 * 1.3 - 1.3, (k / 3) as f64 * 1.3 - 1.3);
        let scale = match k % 3 {
            0 => "0.45".to_string(),
            1 => "[0.5, 0.4, 0.55]".to_string(),
            _ => "0.38".to_string(),
        };
        out.push(format!(
            "translate = [{x}, {y}, 0.001]\nrotate = [{}, {}, {}]\nscale = {scale}\nsmooth = {}\nflip_normal = {}\n",
            if k == 4 { 12.0 } else { 0.0 },
            if k == 7 { -9.0 } else { 0.0 },
            37 * k,
            k % 2 == 0,
            k == 8,
        ));
    }
    out
}

/// The scene with every glass from `file(k)`.
fn scene_text(file: impl Fn(usize) -> String, shadows: &str) -> String {
    let mut s = format!(
        r#"
ambient = [0.1, 0.1, 0.12]
background = [0.2, 0.2, 0.25]

[render]
width = 96
height = 72
max_depth = 6
shadows = "{shadows}"

[camera]
look_at = [0.0, 0.0, 0.5]
radius = 6.0
azimuth = -80.0
elevation = 30.0
fov = 45.0

[[lights]]
position = [3.0, -4.0, 6.0]
intensity = [0.8, 0.8, 0.75]

[materials.glass]
color = [0.92, 0.96, 1.0]
kd = 0.05
ks = 0.8
p = 120
ior = 1.5
attenuation = 3.0

[materials.table]
color = [0.8, 0.7, 0.5]
kd = 0.8
ks = 0.2
p = 20
texture = {{ checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [8, 8] }}

[[objects]]
type = "quad"
corner = [-4.0, -4.0, 0.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 8.0, 0.0]
material = "table"
"#
    );
    for (k, p) in placements().iter().enumerate() {
        s += &format!(
            "\n[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"glass\"\n{p}",
            file(k)
        );
    }
    s
}

fn cpu_render(scene: &vitrum::Scene) -> vitrum::Render {
    let options = CpuOptions {
        pixel_data: true,
        ..Default::default()
    };
    vitrum::cpu::render(scene, &options).expect("CPU render")
}

/// The instanced scene (one file) and the same placements each on its own
/// copy of the file.
fn shared_and_copies(dir: &TempDir, shadows: &str) -> (vitrum::Scene, vitrum::Scene) {
    let mesh = glass_mesh();
    mesh.write(dir, "glass.obj");
    for k in 0..9 {
        mesh.write(dir, &format!("copy{k}.obj"));
    }
    let base = dir.path().to_str().unwrap();
    let shared = support::scene_in(&scene_text(|_| "glass.obj".into(), shadows), base);
    let copies = support::scene_in(&scene_text(|k| format!("copy{k}.obj"), shadows), base);
    (shared, copies)
}

#[test]
fn objects_on_one_file_share_one_mesh_and_the_limits_count_it_once() {
    let dir = TempDir::new("instances-share");
    let (shared, copies) = shared_and_copies(&dir, "solid");
    let meshes: Vec<_> = shared
        .objects
        .iter()
        .filter_map(|o| match &o.shape {
            Shape::Instance { mesh, .. } => Some(mesh.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(meshes.len(), 9, "every glass an instance");
    // Smooth and flat glasses are two meshes (smooth ones carry normals).
    let distinct: std::collections::HashSet<_> = meshes.iter().map(Arc::as_ptr).collect();
    assert_eq!(distinct.len(), 2);
    let t = glass_mesh().triangles.len();
    assert_eq!(shared.mesh_triangles(), 2 * t);
    assert_eq!(shared.placed_triangles(), 9 * t);
    // Copies under other names are plain meshes, each its own.
    assert!(
        copies
            .objects
            .iter()
            .skip(2)
            .all(|o| matches!(o.shape, Shape::Mesh { .. }))
    );
    assert_eq!(copies.mesh_triangles(), 9 * t);
}

#[test]
fn instances_equal_separately_loaded_copies_on_the_cpu_to_the_bit() {
    for shadows in ["solid", "realistic"] {
        let dir = TempDir::new(&format!("instances-bits-{shadows}"));
        let (shared, copies) = shared_and_copies(&dir, shadows);
        let a = cpu_render(&shared);
        let b = cpu_render(&copies);
        assert_eq!(a.rays, b.rays, "{shadows}: ray counts");
        assert!(
            a.image.rgb8 == b.image.rgb8,
            "{shadows}: 8-bit pixels differ"
        );
        let (ha, hb) = (
            &a.pixels.as_ref().unwrap().hdr,
            &b.pixels.as_ref().unwrap().hdr,
        );
        let differ = ha
            .iter()
            .zip(hb)
            .filter(|(x, y)| x.map(f32::to_bits) != y.map(f32::to_bits))
            .count();
        assert_eq!(differ, 0, "{shadows}: {differ} HDR pixels differ");
        // The glasses are in the picture: a render without them differs.
        let mut bare = shared.clone();
        bare.objects.truncate(2);
        assert!(cpu_render(&bare).image.rgb8 != a.image.rgb8);
    }
}

#[test]
fn a_placement_that_loses_faces_gets_a_copy_of_its_own() {
    let dir = TempDir::new("instances-lost");
    // One triangle 10^75 times smaller than the other: a scale that
    // underflows its area keeps only the large one (a shift along x would
    // round it away too; along z it keeps it).
    let t = Tessellation {
        positions: vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(1e-75, 0.0, 1.0),
            DVec3::new(0.0, 1e-75, 1.0),
        ],
        triangles: vec![[0, 1, 2], [3, 4, 5]],
    };
    t.write(&dir, "two.obj");
    let text = r#"
[camera]
eye = [0.0, -5.0, 1.0]
look_at = [0.0, 0.0, 0.0]
fov = 40.0
[materials.m]
color = [1.0, 1.0, 1.0]
kd = 1.0
[[objects]]
type = "mesh"
file = "two.obj"
material = "m"
[[objects]]
type = "mesh"
file = "two.obj"
material = "m"
translate = [0.0, 0.0, 2.0]
[[objects]]
type = "mesh"
file = "two.obj"
material = "m"
scale = 1e-10
"#;
    let scene = support::scene_in(text, dir.path().to_str().unwrap());
    let kinds: Vec<_> = scene
        .objects
        .iter()
        .map(|o| match &o.shape {
            Shape::Instance { mesh, .. } => ("instance", mesh.triangles.len()),
            Shape::Mesh { mesh } => ("mesh", mesh.triangles.len()),
            _ => ("other", 0),
        })
        .collect();
    assert_eq!(kinds, [("instance", 2), ("instance", 2), ("mesh", 1)]);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("two.obj") && w.contains("1 zero-area face dropped")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn the_triangle_limit_counts_a_shared_file_once() {
    // 250 objects on one 100 000-triangle mesh place 25 million triangles,
    // over the 20 million the scene's meshes may hold, and store 100 000.
    let mut s = String::from(
        "[camera]\neye = [0.0, -30.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n\
         [materials.m]\ncolor = [1.0, 1.0, 1.0]\nkd = 1.0\n",
    );
    for k in 0..250 {
        s += &format!(
            "[[objects]]\ntype = \"mesh\"\ngenerate = \"wineglass\"\ntriangles = 100000\n\
             material = \"m\"\ntranslate = [{}, {}, 0.0]\n",
            (k % 25) as f64 * 2.0,
            (k / 25) as f64 * 2.0
        );
    }
    let scene = support::scene(&s);
    assert_eq!(scene.objects.len(), 250);
    assert!(scene.mesh_triangles() <= 100_000 + 1000);
    assert!(scene.placed_triangles() > vitrum::scene::MAX_MESH_TRIANGLES);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn instances_on_the_gpu_keep_to_the_cpus_bounds() {
    let name = "instances_on_the_gpu_keep_to_the_cpus_bounds";
    if !gpu_available(name) {
        return;
    }
    for shadows in ["solid", "realistic"] {
        let dir = TempDir::new(&format!("instances-gpu-{shadows}"));
        let (shared, copies) = shared_and_copies(&dir, shadows);
        // The compute walk, then (where offered) ray queries, against the
        // CPU, with the bounds the same scene of separate copies keeps: on
        // a few of its pixels (5 of 6912, max 63 levels, measured alike for
        // copies and instances) f32 and f64 take different surfaces of a
        // glass's rim, as on the coincident tumbler (bound 64 there too).
        compare(&format!("copies-{shadows}"), &copies, 64);
        compare(&format!("instances-{shadows}"), &shared, 64);
    }
}

#[test]
fn gen_glasses_writes_a_scene_of_glasses_on_one_mesh() {
    let dir = TempDir::new("instances-gen");
    let out = vitrum(
        &dir,
        &[
            "gen",
            "glasses",
            "--count",
            "1000",
            "--triangles",
            "2000",
            "-o",
            "g.toml",
        ],
    );
    let said = succeeds(&out);
    assert!(said.contains("1000 wine glasses"), "{said}");
    let scene = vitrum::Scene::load(dir.path().join("g.toml")).expect("the scene loads");
    let glasses = scene
        .objects
        .iter()
        .filter(|o| matches!(o.shape, Shape::Instance { .. }))
        .count();
    assert_eq!(glasses, 1000);
    assert_eq!(scene.mesh_triangles(), scene.placed_triangles() / 1000);
    // Bad counts name the flag; nothing is written.
    for bad in ["0", "100001"] {
        let out = vitrum(&dir, &["gen", "glasses", "--count", bad, "-o", "bad.toml"]);
        assert!(!out.status.success());
        assert!(
            text(&out.stderr).contains("--count"),
            "{}",
            text(&out.stderr)
        );
        assert!(!dir.path().join("bad.toml").exists());
    }
    let out = vitrum(&dir, &["gen", "wineglass", "--count", "3"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("--count"));
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn an_animation_frame_moves_the_instances_with_the_eye() {
    let name = "an_animation_frame_moves_the_instances_with_the_eye";
    if !gpu_available(name) {
        return;
    }
    use vitrum::accel::Accel;
    use vitrum::gpu::{GpuOptions, GpuRenderer};
    let dir = TempDir::new("instances-frame");
    let (first, _) = shared_and_copies(&dir, "solid");
    // Another frame: the camera moved, so every eye-relative placement did.
    let mut second = first.clone();
    let c = &first.camera;
    second.camera = vitrum::scene::Camera::look_at(
        c.eye + DVec3::new(0.8, -0.5, 0.4),
        c.look_at,
        c.up_hint,
        c.fov,
    )
    .expect("a camera");
    let mut accels = vec![Accel::Bvh];
    if support::gpu::ray_queries_required(name) {
        accels.push(Accel::RayQuery);
    }
    for accel in accels {
        let options = GpuOptions {
            accel,
            ..Default::default()
        };
        let mut animated = GpuRenderer::new(&first, &options).unwrap();
        let before = animated.render(None).unwrap();
        animated.set_frame(&second).unwrap();
        let after = animated.render(None).unwrap();
        let fresh = GpuRenderer::new(&second, &options)
            .unwrap()
            .render(None)
            .unwrap();
        assert!(
            after.image.rgb8 == fresh.image.rgb8,
            "{accel:?}: the frame equals a fresh render"
        );
        assert!(
            after.image.rgb8 != before.image.rgb8,
            "{accel:?}: the frame shows the new view"
        );
    }
}
