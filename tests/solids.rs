//! The convex solids (docs/model.md §3.12): a box renders as its twelve
//! triangles and a cylinder as a hyperboloid of vanishing flare clipped to
//! its height with two disks, as glass (so entering and leaving count) and
//! placed; the GPU renders each as the CPU does; bad keys are refused by
//! name and line; and the registration table is what the loader lists.

mod support;

use glam::DVec3;
use support::cli::TempDir;
use support::gpu::{compare, gpu_available, gpu_render_with};
use support::mesh::cube;
use vitrum::accel::Accel;
use vitrum::cpu::{self, CpuOptions};
use vitrum::cpu::{Geometry, Ray};
use vitrum::gpu::{GpuOptions, GpuRenderer, ProbeRay};
use vitrum::image::difference;
use vitrum::scene::Transform;
use vitrum::{Image, Scene};

const SIZE: u32 = 96;

/// Camera, lights, materials and a chequered floor (the chequer shows what
/// the glass refracts).
fn head() -> String {
    format!(
        "ambient = [0.1, 0.1, 0.12]\nbackground = [0.3, 0.45, 0.7]\n\
         [render]\nwidth = {SIZE}\nheight = {SIZE}\nmax_depth = 6\nshadows = \"realistic\"\n\
         [camera]\nlook_at = [0, 0, 0.8]\nradius = 5\nazimuth = -80\nelevation = 22\nfov = 40\n\
         [[lights]]\nposition = [3, -4, 6]\nintensity = [0.75, 0.75, 0.7]\n\
         [[lights]]\nposition = [-4, -2.5, 3]\nintensity = [0.3, 0.3, 0.38]\n\
         [materials.floor]\ncolor = [1, 1, 1]\nkd = 1.0\n\
         texture = {{ checker = [[0.85, 0.8, 0.7], [0.25, 0.2, 0.15]], repeat = [8, 8] }}\n\
         [materials.glass]\ncolor = [0.9, 0.95, 1.0]\nkd = 0.05\nks = 0.8\np = 80\nior = 1.5\nattenuation = 3.0\n\
         [materials.matte]\ncolor = [0.8, 0.3, 0.2]\nkd = 0.9\nks = 0.2\np = 20\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-3, -3, -0.5]\nedge_u = [6, 0, 0]\nedge_v = [0, 6, 0]\nmaterial = \"floor\"\n"
    )
}

fn scene(objects: &str) -> Scene {
    support::scene(&format!("{}{objects}", head()))
}

fn cpu_image(scene: &Scene) -> Image {
    cpu::render(scene, &CpuOptions::default()).unwrap().image
}

const PLACEMENT: &str =
    "scale = [1.2, 0.8, 1.0]\nrotate = [20, -35, 50]\ntranslate = [0.1, 0.2, 0.7]\n";

fn transform() -> Transform {
    Transform {
        scale: DVec3::new(1.2, 0.8, 1.0),
        rotation: Transform::rotation_degrees(DVec3::new(20.0, -35.0, 50.0)),
        translate: DVec3::new(0.1, 0.2, 0.7),
    }
}

/// A glass box, placed by its keys.
fn glass_box(material: &str) -> String {
    format!(
        "[[objects]]\ntype = \"box\"\ncenter = [0, 0, 0]\nsize = [1.2, 0.9, 0.7]\n{PLACEMENT}material = \"{material}\"\n"
    )
}

/// A glass cylinder, placed by its keys.
fn glass_cylinder(material: &str) -> String {
    format!(
        "[[objects]]\ntype = \"cylinder\"\ncenter = [0, 0, -0.6]\nradius = 0.5\nheight = 1.2\nscale = [1.1, 1.1, 0.9]\nrotate = [70, 10, 30]\ntranslate = [0, 0, 0.8]\nmaterial = \"{material}\"\n"
    )
}

#[track_caller]
fn close_to(a: &Image, b: &Image, what: &str, share_over_2: f64, flip: f64) {
    let d = difference(a, b).unwrap();
    eprintln!(
        "{what}: {:.3}% of pixels over 2/255, {:.3}% over 4/255, max {}, FLIP mean {:.5}",
        100.0 * d.share_over(2),
        100.0 * d.share_over(4),
        d.max_abs,
        d.flip_mean
    );
    assert!(d.share_over(2) <= share_over_2, "{what}: {d:?}");
    assert!(d.flip_mean <= flip, "{what}: {d:?}");
}

#[test]
fn a_glass_box_renders_as_its_twelve_triangles() {
    let dir = TempDir::new("solids-box");
    // The unit cube moved to the box's own frame, then placed as the keys
    // place the box.
    let tf = transform();
    cube()
        .map(|p| tf.point((p - DVec3::splat(0.5)) * DVec3::new(1.2, 0.9, 0.7)))
        .write(&dir, "box.obj");
    let mesh = support::scene_in(
        &format!(
            "{}[[objects]]\ntype = \"mesh\"\nfile = \"box.obj\"\nmaterial = \"glass\"\n",
            head()
        ),
        dir.path().to_str().unwrap(),
    );
    let solid = cpu_image(&scene(&glass_box("glass")));
    // The same surface: what may differ is a pixel whose ray meets an edge
    // (a face or its neighbour, of either) and what it refracts; measured
    // 0 pixels over 2/255 here, limit 4 of 9216 and a FLIP mean far below
    // a visible change (a box 1% larger measures 0.01).
    close_to(
        &solid,
        &cpu_image(&mesh),
        "box against triangles",
        4.0 / 9216.0,
        0.001,
    );
    // It is in the picture, and a different size is seen.
    let floor = cpu_image(&support::scene(&head()));
    assert!(difference(&floor, &solid).unwrap().share_over(4) > 0.05);
    let larger = scene(&glass_box("glass").replace("[1.2, 0.9, 0.7]", "[1.26, 0.9, 0.7]"));
    let d = difference(&solid, &cpu_image(&larger)).unwrap();
    assert!(d.share_over(2) > 0.01, "a box 5% wider: {d:?}");
}

#[test]
fn a_glass_cylinder_renders_as_a_clipped_hyperboloid_with_two_disks() {
    // A hyperboloid of semi-axes (r, r, c) flares as r (1 + z^2/c^2)^(1/2):
    // with c = 1e7 that is r (1 + 1e-14) within the height, a cylinder to
    // f64's resolution. The disks cap it: the base's normal turned down by
    // flip_normal. All in the cylinder's own frame, placed alike.
    let place = "scale = [1.1, 1.1, 0.9]\nrotate = [70, 10, 30]\ntranslate = [0, 0, 0.8]\n";
    let parts = format!(
        "[[objects]]\ntype = \"hyperboloid\"\ncenter = [0, 0, 0]\naxes = [0.5, 0.5, 1e7]\nz_range = [-0.6, 0.6]\n{place}material = \"glass\"\n\
         [[objects]]\ntype = \"disk\"\ncenter = [0, 0, -0.6]\nradius = 0.5\nflip_normal = true\n{place}material = \"glass\"\n\
         [[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0.6]\nradius = 0.5\n{place}material = \"glass\"\n"
    );
    let solid = cpu_image(&scene(&glass_cylinder("glass")));
    let built = cpu_image(&scene(&parts));
    // The same surface: what may differ is a ray through a rim, where the
    // wall or a cap takes it (measured 0 pixels over 2/255; limit 4 of 9216).
    close_to(
        &solid,
        &built,
        "cylinder against hyperboloid and disks",
        4.0 / 9216.0,
        0.001,
    );
    let floor = cpu_image(&support::scene(&head()));
    assert!(difference(&floor, &solid).unwrap().share_over(4) > 0.05);
}

#[test]
fn an_opaque_box_and_cylinder_shade_and_cast_shadows() {
    // Opaque solids: lit faces, and a shadow on the floor behind them.
    let objects = format!(
        "{}{}",
        glass_box("matte"),
        glass_cylinder("matte").replace("[0, 0, 0.8]", "[-1.2, 1.0, 0.8]")
    );
    let solid = cpu_image(&scene(&objects));
    let floor = cpu_image(&support::scene(&head()));
    let d = difference(&floor, &solid).unwrap();
    assert!(d.share_over(4) > 0.08, "{d:?}");
}

#[track_caller]
fn gpu_check(name: &str, objects: &str) {
    if !gpu_available(name) {
        return;
    }
    // Max: f32 against f64 where a refracted ray lands on a chequer edge;
    // measured 1 on lavapipe (Mesa 25.0.7), limit 4 (f32 shading and a
    // margin).
    compare(name, &scene(objects), 4);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_glass_box_renders_on_the_gpu_as_on_the_cpu() {
    gpu_check("solid_box", &glass_box("glass"));
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_glass_cylinder_renders_on_the_gpu_as_on_the_cpu() {
    gpu_check("solid_cylinder", &glass_cylinder("glass"));
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn many_solids_render_on_the_gpu_as_on_the_cpu_by_every_search() {
    // Every GPU search (docs/gpu.md): 9 boxes and 9 cylinders on a 3x3 grid,
    // some turned, half of them glass.
    let mut objects = String::new();
    for k in 0..9 {
        let (x, y) = (f64::from(k % 3) - 1.0, f64::from(k / 3) - 1.0);
        let material = if k % 2 == 0 { "glass" } else { "matte" };
        objects += &format!(
            "[[objects]]\ntype = \"box\"\ncenter = [{}, {}, -0.3]\nsize = [0.35, 0.35, 0.4]\nrotate = [0, 0, {}]\nmaterial = \"{material}\"\n",
            0.9 * x - 0.2,
            0.9 * y,
            10 * k
        );
        objects += &format!(
            "[[objects]]\ntype = \"cylinder\"\ncenter = [{}, {}, -0.5]\nradius = 0.15\nheight = {}\nmaterial = \"{material}\"\n",
            0.9 * x + 0.25,
            0.9 * y + 0.1,
            0.5 + 0.1 * f64::from(k)
        );
    }
    let name = "solid_grid";
    if !gpu_available(name) {
        return;
    }
    let s = scene(&objects);
    // The unrolled lists (the default for 37 objects), then the loops over
    // the object buffer, then the BVH.
    let (cpu, lists) = compare(name, &s, 4);
    for (what, accel, loops) in [("loops", Accel::List, true), ("bvh", Accel::Bvh, false)] {
        let gpu = gpu_render_with(
            &s,
            &GpuOptions {
                accel,
                loops,
                ..Default::default()
            },
        );
        let d = difference(&cpu.image, &gpu.image).unwrap();
        eprintln!(
            "{name} {what}: {:.3}% over 2/255, max {}",
            100.0 * d.share_over(2),
            d.max_abs
        );
        assert!(d.share_over(2) <= 0.005 && d.max_abs <= 4, "{what}: {d:?}");
        // All three are the same f32 tests: only a tie could part them.
        let e = difference(&lists.image, &gpu.image).unwrap();
        assert!(e.share_over(2) <= 0.001, "{what} against the lists: {e:?}");
    }
}

#[track_caller]
fn refused(object: &str, key: &str, message: &str) {
    let text = format!("{}[[objects]]\n{object}\nmaterial = \"glass\"\n", head());
    let err = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
    assert!(
        err.contains(&format!("objects[1].{key}: {message}")),
        "{err}"
    );
    // The line of the offending key, where the object has it.
    let first = head().lines().count() + 2;
    if let Some(k) = object
        .lines()
        .position(|l| l.starts_with(&format!("{key} =")))
    {
        let line = first + k;
        assert!(
            err.contains(&format!("(line {line})")),
            "line {line} in {err}"
        );
    }
}

#[test]
fn bad_box_and_cylinder_keys_are_refused_by_name_and_line() {
    let cuboid = "type = \"box\"\ncenter = [0, 0, 1]\n";
    refused(
        &format!("{cuboid}size = [1, 0, 1]"),
        "size",
        "size must be > 0 along each axis",
    );
    refused(
        &format!("{cuboid}size = [1, -2, 1]"),
        "size",
        "size must be > 0",
    );
    refused(&format!("{cuboid}size = [1, 1]"), "size", "expected 3");
    refused(
        &format!("{cuboid}size = [1, 1, nan]"),
        "size[2]",
        "must be a finite number",
    );
    refused(cuboid, "size", "required key is missing");
    refused(
        &format!("{cuboid}size = [1, 1, 1]\nradius = 2"),
        "radius",
        "unknown key",
    );
    refused(
        &format!("{cuboid}size = [1e308, 1, 1]\nscale = 10"),
        "size",
        "the box overflows",
    );
    let rod = "type = \"cylinder\"\ncenter = [0, 0, 0]\n";
    refused(
        &format!("{rod}radius = 0\nheight = 1"),
        "radius",
        "radius must be > 0",
    );
    refused(
        &format!("{rod}radius = 1\nheight = -1"),
        "height",
        "height must be > 0",
    );
    refused(
        &format!("{rod}radius = 1"),
        "height",
        "required key is missing",
    );
    refused(
        &format!("{rod}radius = 1\nheight = 1\nscale = [1, 2, 1]"),
        "scale",
        "a cylinder scales by the same factor in x and y",
    );
    refused(
        &format!("{rod}radius = 1\nheight = 1\nsize = [1, 1, 1]"),
        "size",
        "unknown key",
    );
}

#[test]
fn the_registration_table_is_what_an_unknown_type_lists_and_suggests() {
    let text = format!(
        "{}[[objects]]\ntype = \"blob\"\nmaterial = \"glass\"\n",
        head()
    );
    let err = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
    for name in vitrum::shape::object_types() {
        assert!(err.contains(name), "{name} missing from: {err}");
    }
    assert!(err.contains(&vitrum::shape::expected_types()), "{err}");
    // Each registered kind is suggested for a near spelling of its name.
    for r in &vitrum::shape::KINDS {
        let typo = format!("{}x", r.name);
        let text = format!(
            "{}[[objects]]\ntype = \"{typo}\"\nmaterial = \"glass\"\n",
            head()
        );
        let err = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
        assert!(err.contains(&format!("did you mean `{}`", r.name)), "{err}");
    }
    // And each is a shader switch of its own.
    let source = vitrum::gpu::Variant::generic().source();
    for r in &vitrum::shape::KINDS {
        assert!(
            source.contains(&format!("const {}: bool", r.flag)),
            "{}",
            r.flag
        );
    }
}

#[test]
fn placement_that_changes_nothing_changes_no_pixel() {
    let plain = cpu_image(&scene(
        "[[objects]]\ntype = \"box\"\ncenter = [0, 0, 0.4]\nsize = [1, 1, 0.8]\nmaterial = \"glass\"\n\
         [[objects]]\ntype = \"cylinder\"\ncenter = [1, 0.5, -0.5]\nradius = 0.3\nheight = 1\nmaterial = \"glass\"\n",
    ));
    let keyed = cpu_image(&scene(
        "[[objects]]\ntype = \"box\"\ncenter = [0, 0, 0.4]\nsize = [1, 1, 0.8]\nscale = 1\nrotate = [0, 0, 0]\ntranslate = [0, 0, 0]\nmaterial = \"glass\"\n\
         [[objects]]\ntype = \"cylinder\"\ncenter = [1, 0.5, -0.5]\nradius = 0.3\nheight = 1\nrotate = [360, 0, -360]\nmaterial = \"glass\"\n",
    ));
    assert_eq!(plain, keyed);
}

/// A scene of the objects alone (no floor): its first object is the GPU's
/// object 0.
fn alone(objects: &str) -> Scene {
    let head = head();
    let (settings, _floor) = head.split_once("[[objects]]").unwrap();
    support::scene(&format!("{settings}{objects}"))
}

/// The crossings of each ray with the scene's one object, CPU (f64) and GPU
/// (f32, `solid_crossings` through the probe), nearest first.
fn both_crossings(s: &Scene, kind: &str, rays: &[Ray]) -> Option<Vec<(Vec<f64>, Vec<f64>)>> {
    let geometry = Geometry::new(s);
    let cpu: Vec<Vec<f64>> = rays
        .iter()
        .map(|r| {
            let mut ts = Vec::new();
            geometry.all_crossings(r, 1e30, |t, _, _| {
                ts.push(t);
                true
            });
            ts.sort_by(f64::total_cmp);
            ts
        })
        .collect();
    if !gpu_available(&format!("solid_rays_{kind}")) {
        return None;
    }
    let g = GpuRenderer::for_probes(s, &GpuOptions::default()).unwrap();
    let probes: Vec<ProbeRay> = rays
        .iter()
        .map(|r| ProbeRay {
            origin: r.origin,
            dir: r.dir,
            t_max: 1e30,
        })
        .collect();
    let expr = format!("vec4<f32>(solid_crossings(0u, {kind}, o, d, t_max), 0.0, 0.0)");
    let out = g.probe(&expr, &probes).unwrap();
    Some(
        cpu.into_iter()
            .zip(out)
            .map(|(c, g)| {
                let gpu = [g[0], g[1]]
                    .into_iter()
                    .filter(|&t| t > 0.0)
                    .map(f64::from)
                    .collect();
                (c, gpu)
            })
            .collect(),
    )
}

fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
    Ray {
        origin: DVec3::from_array(o),
        dir: DVec3::from_array(d).normalize(),
    }
}

#[track_caller]
fn agree(cases: &[(Ray, usize)], got: Option<Vec<(Vec<f64>, Vec<f64>)>>, s: &Scene, kind: &str) {
    let geometry = Geometry::new(s);
    for (r, n) in cases {
        let mut count = 0;
        geometry.all_crossings(r, 1e30, |_, _, _| {
            count += 1;
            true
        });
        assert_eq!(count, *n, "CPU crossings of {r:?}");
    }
    let Some(got) = got else { return };
    for ((r, _), (cpu, gpu)) in cases.iter().zip(got) {
        assert_eq!(
            cpu.len(),
            gpu.len(),
            "{kind} {r:?}: CPU {cpu:?}, GPU {gpu:?}"
        );
        for (c, g) in cpu.iter().zip(&gpu) {
            // f32 against f64: a few ulps of the distance from the eye
            // (the probe's eye is the camera's, 5 away) and of t.
            assert!(
                (c - g).abs() <= 1e-5 * (1.0 + c.abs()),
                "{kind} {r:?}: CPU {cpu:?}, GPU {gpu:?}"
            );
        }
    }
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn hard_rays_cross_a_box_alike_on_both_backends() {
    // A box turned about z and moved off the origin (placement moves its
    // centre too).
    let s = alone(
        "[[objects]]\ntype = \"box\"\ncenter = [0, 0, 0]\nsize = [2, 1, 0.5]\nrotate = [0, 0, 30]\ntranslate = [0.5, -0.25, 1]\nmaterial = \"glass\"\n",
    );
    let r30 = Transform::rotation_degrees(DVec3::new(0.0, 0.0, 30.0));
    let (c, ex, ey) = (DVec3::new(0.5, -0.25, 1.0), r30.x_axis, r30.y_axis);
    let at = |p: DVec3| p.to_array();
    let cases = [
        // Through the middle, along the box's own x: in and out.
        (
            Ray {
                origin: c - 5.0 * ex,
                dir: ex,
            },
            2,
        ),
        // From inside: only out.
        (Ray { origin: c, dir: ey }, 1),
        // Down through the top face, off the centre.
        (
            ray(
                at(c + 0.3 * ex + 0.2 * ey + DVec3::Z * 3.0),
                [0.0, 0.0, -1.0],
            ),
            2,
        ),
        // Grazing: just outside the top face, parallel to it.
        (
            Ray {
                origin: c - 5.0 * ex + DVec3::Z * 0.2501,
                dir: ex,
            },
            0,
        ),
        // A clear miss beside it.
        (
            Ray {
                origin: c - 5.0 * ex + 0.6 * ey,
                dir: ex,
            },
            0,
        ),
        // From far away along a slanted line through the centre.
        (ray(at(c - DVec3::new(1e4, 2e3, 1e3)), [1e4, 2e3, 1e3]), 2),
    ];
    let rays: Vec<Ray> = cases.iter().map(|c| c.0).collect();
    let got = both_crossings(&s, "KIND_CUBOID", &rays);
    agree(&cases, got, &s, "box");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn hard_rays_cross_a_cylinder_alike_on_both_backends() {
    // Standing on z = 0.5, radius 0.4, height 1.
    let s = alone(
        "[[objects]]\ntype = \"cylinder\"\ncenter = [0.2, 0.1, 0.5]\nradius = 0.4\nheight = 1\nmaterial = \"glass\"\n",
    );
    let cases = [
        // Across the axis: in and out by the wall.
        (ray([-3.0, 0.1, 1.0], [1.0, 0.0, 0.0]), 2),
        // Down the axis: in by the top, out by the base.
        (ray([0.25, 0.1, 4.0], [0.0, 0.0, -1.0]), 2),
        // Slanted, in by the base and out by the wall.
        (ray([0.0, 0.1, 0.0], [0.4, 0.0, 1.0]), 2),
        // Along the wall, just outside it: nothing.
        (ray([0.6001, 0.1, -1.0], [0.0, 0.0, 1.0]), 0),
        // From inside: only out.
        (ray([0.2, 0.1, 1.0], [0.0, 1.0, 0.3]), 1),
        // From far away at the middle of the wall.
        (ray([-1e4, 0.1, 1.0], [1.0, 0.0, 0.0]), 2),
        // Over the top: nothing.
        (ray([-3.0, 0.1, 1.6], [1.0, 0.0, 0.0]), 0),
    ];
    let rays: Vec<Ray> = cases.iter().map(|c| c.0).collect();
    let got = both_crossings(&s, "KIND_CYLINDER", &rays);
    agree(&cases, got, &s, "cylinder");
}
