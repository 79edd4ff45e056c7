//! Scale and translation invariance of the CPU reference (docs/model.md §3: the
//! self-intersection offset must scale with the scene). The built-in `glass`
//! scene, scaled by 1e-3, 1e3 and (the model's own example, docs/model.md §3) 1e4, or moved by 1e3,
//! must render (nearly) the unscaled image.

mod support;

use glam::DVec3;
use support::known::{agreement, render, scale_scene, translate_scene};
use vitrum::Scene;
use vitrum::scene::builtin;

/// Big enough that a systematic failure (lost shadows, acne on the glass)
/// covers far more than 0.1% of the pixels, small enough to be quick.
const SIZE: u32 = 200;

fn glass() -> Scene {
    let mut scene = builtin("glass").unwrap().load().unwrap();
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    scene
}

/// Renders `changed` and compares it with `base`, printing the agreement.
fn compare(base: &vitrum::Image, changed: &Scene, what: &str) -> support::known::Agreement {
    let out = render(changed);
    let a = agreement(base, &out.image);
    println!(
        "{what}: {:.4}% of pixels within 1/255, max difference {}",
        100.0 * a.within_one,
        a.max_diff
    );
    a
}

#[test]
fn scaled_glass_renders_the_same_image() {
    let base = render(&glass()).image;
    for s in [1e-3, 1e3, 1e4] {
        let a = compare(&base, &scale_scene(&glass(), s), &format!("scale {s:e}"));
        // Scaling by a power of ten is not exact in binary, so a handful of
        // pixels right on an edge or a quantisation step may flip; anything
        // systematic would be far above 0.1%.
        assert!(
            a.within_one >= 0.999,
            "scale {s:e}: only {:.4}% of pixels within 1/255 (max diff {})",
            100.0 * a.within_one,
            a.max_diff
        );
    }
}

#[test]
fn translated_glass_renders_the_same_image() {
    let base = render(&glass()).image;
    let offset = DVec3::new(1e3, -1e3, 1e3);
    let a = compare(&base, &translate_scene(&glass(), offset), "offset 1e3");
    // Positions near 1e3 carry about 1e-13 of absolute rounding and the spawn
    // offset grows to about 1e-6 there, both far below the scene's smallest
    // feature (0.08 of glass wall): the same 99.9% bound holds.
    assert!(
        a.within_one >= 0.999,
        "offset 1e3: only {:.4}% of pixels within 1/255 (max diff {})",
        100.0 * a.within_one,
        a.max_diff
    );
}

#[test]
fn scale_helper_moves_every_length() {
    // The helper itself: a scaled scene's lengths are all multiplied, and
    // scaling back restores the original up to rounding.
    let g = glass();
    let big = scale_scene(&g, 1e3);
    assert_eq!(big.camera.eye, g.camera.eye * 1e3);
    assert_eq!(big.lights[0].position, g.lights[0].position * 1e3);
    let glass_mat = g.materials.iter().position(|m| m.name == "glass").unwrap();
    assert_eq!(
        big.materials[glass_mat].attenuation,
        g.materials[glass_mat].attenuation.map(|d| d * 1e3)
    );
    let back = scale_scene(&big, 1e-3);
    assert!((back.camera.eye - g.camera.eye).length() < 1e-12);
    assert_ne!(big.objects, g.objects);
}
