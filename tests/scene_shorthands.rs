//! `type = "sphere"` and `type = "quad"` are shorthands: a sphere renders as
//! the ellipsoid with three equal semi-axes, a quad as the two triangles
//! (with their uv) it stands for, byte for byte on both backends.

mod support;

use support::gpu::gpu_available;
use support::scene;
use vitrum::Image;
use vitrum::cpu::{self, CpuOptions};
use vitrum::gpu::{self, GpuOptions};

const HEAD: &str = "\
[render]\nwidth = 64\nheight = 48\nmax_depth = 4\n\
[camera]\nlook_at = [0, 0, 0.5]\nradius = 5\nazimuth = -70\nelevation = 25\nfov = 40\n\
[[lights]]\nposition = [3, -4, 6]\nintensity = [0.9, 0.9, 0.9]\n\
[materials.floor]\nkd = 0.9\ntexture = { checker = [[0.9, 0.9, 0.8], [0.2, 0.3, 0.5]], repeat = [4, 3] }\n\
[materials.glass]\nkd = 0.05\nks = 0.8\np = 40\nior = 1.5\n";

const SHORT: &str = "\
[[objects]]\ntype = \"quad\"\ncorner = [-2, -1.5, 0]\nedge_u = [4, 0, 0]\nedge_v = [0, 3, 0]\nmaterial = \"floor\"\n\
[[objects]]\ntype = \"sphere\"\ncenter = [0.2, 0, 0.7]\nradius = 0.7\nmaterial = \"glass\"\n";

const LONG: &str = "\
[[objects]]\ntype = \"triangle\"\nvertices = [[-2, -1.5, 0], [2, -1.5, 0], [2, 1.5, 0]]\nuv = [[0, 0], [1, 0], [1, 1]]\nmaterial = \"floor\"\n\
[[objects]]\ntype = \"triangle\"\nvertices = [[-2, -1.5, 0], [2, 1.5, 0], [-2, 1.5, 0]]\nuv = [[0, 0], [1, 1], [0, 1]]\nmaterial = \"floor\"\n\
[[objects]]\ntype = \"ellipsoid\"\ncenter = [0.2, 0, 0.7]\naxes = [0.7, 0.7, 0.7]\nmaterial = \"glass\"\n";

fn cpu_image(toml: &str) -> Image {
    cpu::render(&scene(toml), &CpuOptions::default())
        .unwrap()
        .image
}

#[test]
fn a_sphere_and_a_quad_load_as_what_they_stand_for() {
    let short = scene(&format!("{HEAD}{SHORT}"));
    let long = scene(&format!("{HEAD}{LONG}"));
    assert_eq!(short.objects, long.objects);
    // Messages number objects as the file does: both triangles are entry 0.
    assert_eq!(short.object_sources, [0, 0, 1]);
    assert_eq!(long.object_sources, [0, 1, 2]);
}

#[test]
fn a_sphere_and_a_quad_render_as_what_they_stand_for_on_the_cpu() {
    let a = cpu_image(&format!("{HEAD}{SHORT}"));
    let b = cpu_image(&format!("{HEAD}{LONG}"));
    assert_eq!(a, b);
    // A real picture: the checker and the ball both show.
    let colours: std::collections::BTreeSet<[u8; 3]> =
        a.rgb8.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    assert!(colours.len() > 50, "{} colours", colours.len());
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_sphere_and_a_quad_render_as_what_they_stand_for_on_the_gpu() {
    if !gpu_available("a_sphere_and_a_quad_render_as_what_they_stand_for_on_the_gpu") {
        return;
    }
    let render = |toml: String| {
        gpu::render(&scene(&toml), &GpuOptions::default())
            .unwrap()
            .image
    };
    assert_eq!(
        render(format!("{HEAD}{SHORT}")),
        render(format!("{HEAD}{LONG}"))
    );
}

#[track_caller]
fn refused(objects: &str, path: &str, message: &str) {
    let err = vitrum::Scene::from_toml_str(&format!("{HEAD}{objects}"), ".")
        .unwrap_err()
        .to_string();
    assert!(err.contains(&format!("{path}: {message}")), "{err}");
}

#[test]
fn bad_shorthands_are_refused_by_name() {
    refused(
        "[[objects]]\ntype = \"quad\"\ncorner = [0, 0, 0]\nedge_u = [1, 0, 0]\nedge_v = [2, 0, 0]\nmaterial = \"floor\"\n",
        "objects[0].edge_v",
        "edge_u and edge_v must span an area",
    );
    refused(
        "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 0\nmaterial = \"floor\"\n",
        "objects[0].radius",
        "radius must be > 0",
    );
    refused(
        "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\naxes = [1, 1, 1]\nmaterial = \"floor\"\n",
        "objects[0].axes",
        "unknown key",
    );
    refused(
        "[[objects]]\ntype = \"quad\"\ncorner = [0, 0, 0]\nedge_u = [1, 0, 0]\nmaterial = \"floor\"\n",
        "objects[0].edge_v",
        "required key is missing",
    );
}
