//! A small scene's unrolled object lists (src/gpu/lists.rs): generated WGSL
//! that naga accepts, the size limits that send a scene back to the loops,
//! and on the GPU the same images as the loops and the CPU reference.

mod support;

use support::gpu::{builtin, compare, gpu_available, gpu_render_with};
use support::scene;
use vitrum::Scene;
use vitrum::gpu::lists::{MAX_LIST_CROSSINGS, MAX_LIST_OBJECTS, SceneLists};
use vitrum::gpu::{self, GpuOptions, Variant, shader};
use vitrum::image::difference;

fn lists(scene: &Scene) -> Option<SceneLists> {
    SceneLists::new(&gpu::encode(scene))
}

fn validate(name: &str, scene: &Scene, lists: &SceneLists) {
    let source = Variant::for_scene(scene).source_with(Some(lists));
    if let Err(e) = shader::validate(&source) {
        panic!("{name}: the source with unrolled lists fails naga validation:\n{e}");
    }
}

/// `n` glass balls in a row above a matte floor, lit by one light.
fn glass_balls(n: usize) -> Scene {
    let mut toml = String::from(
        "background = [0.2, 0.2, 0.25]\n\
         [render]\nwidth = 96\nheight = 64\nmax_depth = 6\nshadows = \"realistic\"\n\
         [camera]\nlook_at = [0.0, 0.0, 0.5]\nradius = 9.0\nazimuth = -90.0\nelevation = 30.0\nfov = 40.0\n\
         [[lights]]\nposition = [2.0, -3.0, 6.0]\nintensity = [0.9, 0.9, 0.9]\n\
         [materials.glass]\ncolor = [0.9, 0.95, 1.0]\nkd = 0.05\nks = 0.8\np = 80\nior = 1.5\nattenuation = 2.0\n\
         [materials.floor]\ncolor = [0.8, 0.7, 0.5]\nkd = 0.9\nks = 0.1\np = 10\n\
         [[objects]]\ntype = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nradius = 8.0\nmaterial = \"floor\"\n",
    );
    for i in 0..n {
        let x = -4.0 + 8.0 * (i as f64 + 0.5) / n as f64;
        toml += &format!(
            "[[objects]]\ntype = \"ellipsoid\"\ncenter = [{x}, 0.0, 0.6]\naxes = [0.35, 0.35, 0.5]\nmaterial = \"glass\"\n"
        );
    }
    scene(&toml)
}

#[test]
fn built_in_scenes_unroll_and_validate() {
    for name in ["glass", "spheres"] {
        let s = builtin(name, 64, 64);
        let l = lists(&s).unwrap_or_else(|| panic!("{name}: small enough to unroll"));
        assert!(
            l.crossings,
            "{name}: its realistic crossings fit the unrolled list"
        );
        assert_eq!(
            l.counts[0],
            s.objects.len(),
            "{name}: uniform object array length"
        );
        validate(name, &s, &l);
    }
}

#[test]
fn too_many_crossings_keep_the_loops_list_for_shadows() {
    // Each glass ball can be crossed twice: 9 balls are 18 slots.
    let fits = glass_balls(MAX_LIST_CROSSINGS / 2);
    let over = glass_balls(MAX_LIST_CROSSINGS / 2 + 1);
    let l = lists(&fits).expect("few objects");
    assert!(l.crossings, "{} slots fit", MAX_LIST_CROSSINGS);
    validate("fits", &fits, &l);
    let l = lists(&over).expect("few objects");
    assert!(!l.crossings, "{} slots do not fit", MAX_LIST_CROSSINGS + 2);
    assert!(
        !l.code.contains("order_crossings"),
        "no sorting network past the limit"
    );
    validate("over", &over, &l);
}

#[test]
fn too_many_objects_are_not_unrolled() {
    // The floor plus the balls.
    assert!(lists(&glass_balls(MAX_LIST_OBJECTS - 1)).is_some());
    assert!(lists(&glass_balls(MAX_LIST_OBJECTS)).is_none());
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn lists_and_loops_render_the_same_images() {
    if !gpu_available("lists_and_loops_render_the_same_images") {
        return;
    }
    for (name, s) in [
        ("glass", builtin("glass", 160, 160)),
        ("spheres", builtin("spheres", 160, 160)),
        ("glass_balls_9", glass_balls(9)),
    ] {
        let lists = gpu_render_with(&s, &GpuOptions::default());
        let loops = gpu_render_with(
            &s,
            &GpuOptions {
                loops: true,
                ..Default::default()
            },
        );
        let d = difference(&loops.image, &lists.image).expect("same size");
        eprintln!(
            "{name}: lists vs loops: {:.4}% of pixels over 1/255, max {}",
            100.0 * d.share_over(1),
            d.max_abs
        );
        // The same f32 functions in the same order; only the compiler's
        // scheduling (fused multiply-adds) may differ between the two
        // shapes, which moves a silhouette pixel at most.
        assert!(
            d.share_over(1) <= 0.001,
            "{name}: lists and loops differ on {:.4}% of pixels",
            100.0 * d.share_over(1)
        );
        assert_eq!(
            lists.rays.primary, loops.rays.primary,
            "{name}: primary rays"
        );
    }
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn scene_past_the_crossing_limit_matches_the_cpu() {
    // Unrolled nearest-hit and solid lists, the loops' realistic list.
    if !gpu_available("scene_past_the_crossing_limit_matches_the_cpu") {
        return;
    }
    let mut s = glass_balls(MAX_LIST_CROSSINGS / 2 + 1);
    s.render.width = 240;
    s.render.height = 160;
    // Max: measured 1 on lavapipe (Mesa 25.0.7), limit 3: no pixel switches
    // surfaces, so f32 shading alone, plus a margin.
    compare("glass_balls_over_the_crossing_limit", &s, 3);
}
