//! Meshes (docs/model.md §3.10): a mesh renders as the triangles it holds,
//! wherever it is placed; a geodesic sphere converges to the sphere; smooth
//! shading changes the look without leaking or trapping light; the GPU
//! renders meshes as the CPU does; bad files and open surfaces are reported
//! with the file and line.

mod support;

use glam::DVec3;
use support::cli::{TempDir, vitrum};
use support::gpu::{compare, gpu_available};
use support::mesh::{Tessellation, cube, icosphere, v3};
use vitrum::cpu::{self, CpuOptions};
use vitrum::image::difference;
use vitrum::{Image, Scene};

/// Where the camera looks, before `offset`.
const LOOK: DVec3 = DVec3::new(0.0, 0.0, 0.6);

/// Camera, lights and materials, everything moved by `offset`; the camera
/// orbits `offset + look` at `radius`.
fn head(size: u32, radius: f64, offset: DVec3, look: DVec3, render: &str) -> String {
    let at = |p: DVec3| v3(p + offset);
    format!(
        "ambient = [0.1, 0.1, 0.12]\nbackground = [0.3, 0.45, 0.7]\n\
         [render]\nwidth = {size}\nheight = {size}\n{render}\n\
         [camera]\nlook_at = {}\nradius = {radius:?}\nazimuth = -80\nelevation = 22\nfov = 40\n\
         [[lights]]\nposition = {}\nintensity = [0.75, 0.75, 0.7]\n\
         [[lights]]\nposition = {}\nintensity = [0.3, 0.3, 0.38]\n\
         [materials.glass]\ncolor = [0.92, 0.96, 1.0]\nkd = 0.04\nks = 0.9\np = 150\nior = 1.5\n\
         [materials.clear]\nkd = 0.0\nks = 0.0\nior = 1.5\n\
         [materials.shiny]\ncolor = [0.2, 0.45, 0.9]\nkd = 0.85\nks = 0.4\np = 30\n\
         [materials.table]\nkd = 1.0\nks = 0.2\np = 20\n\
         texture = {{ checker = [[0.9, 0.85, 0.7], [0.25, 0.2, 0.15]], repeat = [6, 6] }}\n",
        at(look),
        at(DVec3::new(3.0, -4.0, 6.0)),
        at(DVec3::new(-4.0, -2.5, 3.0)),
    )
}

/// The checker table: the square [-3, 3]^2 at z = 0, moved by `offset`.
fn table(offset: DVec3) -> String {
    format!(
        "[[objects]]\ntype = \"quad\"\ncorner = [-3, -3, 0]\nedge_u = [6, 0, 0]\nedge_v = [0, 6, 0]\n\
         material = \"table\"\ntranslate = {}\n",
        v3(offset)
    )
}

/// A mesh object reading `file`; `extra` adds keys.
fn mesh(file: &str, material: &str, extra: &str) -> String {
    format!("[[objects]]\ntype = \"mesh\"\nfile = \"{file}\"\nmaterial = \"{material}\"\n{extra}\n")
}

fn load(dir: &TempDir, toml: &str) -> Scene {
    support::scene_in(toml, dir.path().to_str().unwrap())
}

fn cpu_image(scene: &Scene) -> Image {
    cpu::render(scene, &CpuOptions::default()).unwrap().image
}

/// The icosphere of `level` with `radius` about `center`.
fn ball(level: u32, radius: f64, center: DVec3) -> Tessellation {
    icosphere(level).map(|p| radius * p + center)
}

const TRIANGLE: [DVec3; 3] = [
    DVec3::new(-1.0, -0.5, 0.2),
    DVec3::new(1.0, -0.3, 0.4),
    DVec3::new(0.0, 0.6, 1.4),
];

/// The one-triangle mesh scene and its `type = "triangle"` twin; the
/// triangle is checkered, so its uv (a mesh's barycentrics) show.
fn one_triangle(dir: &TempDir) -> (Scene, Scene) {
    Tessellation {
        positions: TRIANGLE.to_vec(),
        triangles: vec![[0, 1, 2]],
    }
    .write(dir, "tri.obj");
    let base = head(64, 5.0, DVec3::ZERO, LOOK, "max_depth = 4") + &table(DVec3::ZERO);
    let as_mesh = base.clone() + &mesh("tri.obj", "table", "");
    let as_triangle = base
        + &format!(
            "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"table\"\n",
            v3(TRIANGLE[0]),
            v3(TRIANGLE[1]),
            v3(TRIANGLE[2])
        );
    (load(dir, &as_mesh), load(dir, &as_triangle))
}

#[test]
fn a_one_triangle_mesh_renders_like_the_triangle_object_on_the_cpu() {
    let dir = TempDir::new("one-triangle-cpu");
    let (as_mesh, as_triangle) = one_triangle(&dir);
    let image = cpu_image(&as_mesh);
    assert_eq!(image, cpu_image(&as_triangle));
    // The triangle is in the picture: without it the image differs.
    let mut without = as_triangle.clone();
    without.objects.pop();
    without.object_sources.pop();
    let d = difference(&image, &cpu_image(&without)).unwrap();
    assert!(d.share_over(4) > 0.1, "{d:?}");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_one_triangle_mesh_renders_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("a_one_triangle_mesh_renders_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("one-triangle-gpu");
    // Max: pixels on the triangle's edges and checker cells (a cell's
    // contrast, 0.65 times ~1.1 of light), as `gpu_accuracy::triangles_only`;
    // at this size none switch: measured 0 on lavapipe (Mesa 25.0.7),
    // limit 2 (f32 shading and a margin).
    compare("one_triangle_mesh", &one_triangle(&dir).0, 2);
}

/// A closed flat glass icosphere on the table, everything moved by `offset`.
fn placed(dir: &TempDir, offset: DVec3) -> Scene {
    ball(2, 0.6, DVec3::new(0.0, 0.0, 0.7)).write(dir, "ball.obj");
    let text = head(64, 3.0, offset, LOOK, "max_depth = 6")
        + &table(offset)
        + &mesh("ball.obj", "glass", &format!("translate = {}", v3(offset)));
    load(dir, &text)
}

const FAR: DVec3 = DVec3::new(1e4, 1e4, 0.0);

#[test]
fn a_mesh_far_from_the_origin_renders_like_one_at_the_origin() {
    let dir = TempDir::new("far-mesh-cpu");
    let near = cpu_image(&placed(&dir, DVec3::ZERO));
    let far = cpu_image(&placed(&dir, FAR));
    let d = difference(&near, &far).unwrap();
    eprintln!(
        "far mesh: {:.3}% of pixels over 1/255, max {}",
        100.0 * d.share_over(1),
        d.max_abs
    );
    // f64 at 1e4 keeps 1e-12 of the unit scene: only a ray within that of
    // an edge or a quantisation step may go the other way.
    assert!(d.share_over(1) <= 0.001, "{d:?}");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_mesh_far_from_the_origin_renders_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("a_mesh_far_from_the_origin_renders_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("far-mesh-gpu");
    let s = placed(&dir, FAR);
    // The vertices are made relative to the eye in f64 before f32, so the
    // scene keeps the precision it has at the origin (`gpu::unresolved`
    // must not flag it: `compare` checks that). Max: facet edges seen
    // through the glass, as `gpu_accuracy::triangles_only`; measured 1 on
    // lavapipe (Mesa 25.0.7), limit 3 (f32 shading and a margin).
    assert_eq!(vitrum::gpu::unresolved(&s), None);
    compare("mesh_far_from_origin", &s, 3);
}

#[test]
fn a_geodesic_sphere_converges_to_the_sphere() {
    let dir = TempDir::new("geodesic-convergence");
    let text = |objects: &str| head(64, 4.0, DVec3::ZERO, DVec3::ZERO, "max_depth = 2") + objects;
    let reference = cpu_image(&load(
        &dir,
        &text(
            "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"shiny\"\n",
        ),
    ));
    let flip = |level: u32, smooth: bool| {
        let file = format!("ico{level}.obj");
        icosphere(level).write(&dir, &file);
        let extra = if smooth { "smooth = true" } else { "" };
        let image = cpu_image(&load(&dir, &text(&mesh(&file, "shiny", extra))));
        difference(&reference, &image).unwrap().flip_mean
    };
    let flat: Vec<f64> = (1..=4).map(|l| flip(l, false)).collect();
    let smooth: Vec<f64> = (1..=4).map(|l| flip(l, true)).collect();
    eprintln!("FLIP mean against the sphere, levels 1..4: flat {flat:.4?}, smooth {smooth:.4?}");
    assert!(smooth.windows(2).all(|w| w[1] < w[0]), "smooth {smooth:?}");
    // At 5120 triangles a facet spans about 1.5 pixels here and the chord's
    // sagitta 0.02 of one: what is left is interpolated normals against
    // the true ones and the silhouette's polygon (measured 0.0028).
    assert!(smooth[3] < 0.005, "smooth {smooth:?}");
    // Smooth shading is what removes the facets: better at every level.
    assert!(
        smooth.iter().zip(&flat).all(|(s, f)| s < f),
        "{smooth:?} vs {flat:?}"
    );
}

/// A glass icosphere (1280 triangles) on the checker table, realistic shadows.
fn glass_ball(dir: &TempDir, smooth: bool) -> Scene {
    ball(3, 0.7, DVec3::new(0.0, 0.0, 0.75)).write(dir, "glass.obj");
    let extra = if smooth { "smooth = true" } else { "" };
    let text = head(64, 5.0, DVec3::ZERO, LOOK, "shadows = \"realistic\"")
        + &table(DVec3::ZERO)
        + &mesh("glass.obj", "glass", extra);
    load(dir, &text)
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_smooth_glass_mesh_renders_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("a_smooth_glass_mesh_renders_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("smooth-glass-gpu");
    // Max: a refracted ray near a checker edge or the silhouette takes the
    // other side in f32, as `gpu_accuracy::triangles_only`; measured 1 on
    // lavapipe (Mesa 25.0.7), limit 3 (f32 shading and a margin).
    compare("smooth_glass_mesh", &glass_ball(&dir, true), 3);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_flat_glass_mesh_renders_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("a_flat_glass_mesh_renders_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("flat-glass-gpu");
    // Max: facet edges and checker edges seen through the glass, as
    // `gpu_accuracy::triangles_only`; measured 0 on lavapipe (Mesa 25.0.7),
    // limit 2 (f32 shading and a margin).
    compare("flat_glass_mesh", &glass_ball(&dir, false), 2);
}

#[test]
fn smooth_shading_neither_leaks_nor_traps_light() {
    let dir = TempDir::new("smooth-leak");
    // Just off the table: a vertex of the level-1 icosphere is its pole.
    let center = DVec3::new(0.0, 0.0, 1.05);
    ball(1, 1.0, center).write(&dir, "coarse.obj");
    // No shadows and a table that does not reflect (kd = 1): outside the
    // ball's silhouette nothing can see the ball, so nothing may change.
    // The glass has no local term (kd = ks = 0): a pixel is black only
    // where every path died inside.
    let base = head(
        64,
        5.0,
        DVec3::ZERO,
        LOOK,
        "shadows = \"none\"\nmax_depth = 8",
    ) + &table(DVec3::ZERO);
    let flat_scene = load(&dir, &(base.clone() + &mesh("coarse.obj", "clear", "")));
    let smooth_scene = load(
        &dir,
        &(base + &mesh("coarse.obj", "clear", "smooth = true")),
    );
    let (flat, smooth) = (cpu_image(&flat_scene), cpu_image(&smooth_scene));

    let cam = &flat_scene.camera;
    let (w, h) = (flat.width, flat.height);
    // Two pixels at the ball's distance (the vertices lie on the unit sphere).
    let margin = 2.0
        * (2.0 * (cam.fov.to_radians() / 2.0).tan() / f64::from(h))
        * (center - cam.eye).length();
    let (mut outside, mut inside, mut changed) = (0, 0, 0);
    for j in 0..h {
        for i in 0..w {
            let d = cam.direction(w, h, f64::from(i) + 0.5, f64::from(j) + 0.5);
            let miss = (center - cam.eye).cross(d).length();
            let (a, b) = (flat.pixel(i, j), smooth.pixel(i, j));
            if miss > 1.0 + margin {
                outside += 1;
                assert_eq!(a, b, "pixel ({i}, {j}) outside the silhouette");
            } else if miss < 1.0 {
                inside += 1;
                changed += usize::from(a != b);
                assert!(
                    b != [0, 0, 0] || a == [0, 0, 0],
                    "pixel ({i}, {j}): black with smooth shading, {a:?} flat"
                );
            }
        }
    }
    eprintln!(
        "smooth leak: {outside} pixels outside the silhouette, {inside} inside, {changed} changed"
    );
    // Both regions are large, and smooth shading does change the inside.
    assert!(
        outside > 2000 && inside > 400,
        "{outside} outside, {inside} inside"
    );
    assert!(changed > inside / 2, "{changed} of {inside} pixels changed");
}

/// A scene reading `bad.obj`, with the OBJ text (`None`: no file at all).
fn bad_mesh(name: &str, obj: Option<&str>) -> TempDir {
    let dir = TempDir::new(name);
    if let Some(text) = obj {
        dir.write("bad.obj", text);
    }
    let text = head(16, 5.0, DVec3::ZERO, LOOK, "") + &mesh("bad.obj", "glass", "");
    dir.write("bad.toml", text);
    dir
}

#[test]
fn each_malformed_mesh_file_is_refused_with_its_file_and_line() {
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: [(&str, Option<String>, &str, Option<usize>); 5] = [
        (
            "malformed-v",
            Some("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n".into()),
            "malformed vertex line",
            Some(2),
        ),
        (
            "nan-vertex",
            Some("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n".into()),
            "vertex 3 is not finite",
            Some(3),
        ),
        (
            "index-range",
            Some(format!("{tri}f 1 2 4\n")),
            "face index 4 out of range",
            Some(4),
        ),
        ("zero-faces", Some(tri.into()), "no faces", None),
        ("missing", None, "cannot read", None),
    ];
    for (name, obj, message, line) in cases {
        let dir = bad_mesh(name, obj.as_deref());
        let file = dir.path().join("bad.obj");
        let at = |file: &std::path::Path| match line {
            Some(n) => format!("{}, line {n}: {message}", file.display()),
            None => format!("{}: {message}", file.display()),
        };
        let text = std::fs::read_to_string(dir.path().join("bad.toml")).unwrap();
        for err in [
            Scene::load(dir.path().join("bad.toml"))
                .unwrap_err()
                .to_string(),
            Scene::from_toml_str(&text, dir.path())
                .unwrap_err()
                .to_string(),
        ] {
            assert!(
                err.starts_with("objects[0].file: ") && err.contains(&at(&file)),
                "{name}: {err}"
            );
        }
        let before = dir.entries();
        let out = vitrum(&dir, &["render", "bad.toml"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: exit {:?}", out.status);
        // The binary ran in the folder: the file is named as the scene does.
        assert!(stderr.contains(&at("bad.obj".as_ref())), "{name}: {stderr}");
        assert_eq!(dir.entries(), before, "{name}: no image is written");
    }
}

#[test]
fn an_open_mesh_is_named_in_one_warning_and_a_closed_one_in_none() {
    let dir = TempDir::new("open-mesh");
    let (one, _) = one_triangle(&dir);
    assert_eq!(one.warnings.len(), 1, "{:?}", one.warnings);
    let w = &one.warnings[0];
    assert!(w.contains("open") && w.contains("tri.obj"), "{w}");

    cube().write(&dir, "cube.obj");
    let closed = load(
        &dir,
        &(head(16, 5.0, DVec3::ZERO, LOOK, "") + &mesh("cube.obj", "glass", "")),
    );
    assert_eq!(closed.warnings, Vec::<String>::new());
    assert_eq!(closed.mesh_triangles(), 12);
}
