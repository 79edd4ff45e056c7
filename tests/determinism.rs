//! The CPU reference is deterministic whatever the thread count: the same
//! bytes and the same ray counts on one thread as on two.

use vitrum::Render;
use vitrum::cpu::{self, CpuOptions};
use vitrum::scene::builtin;

fn render_builtin(name: &str, size: u32, threads: usize) -> Render {
    let mut scene = builtin(name)
        .unwrap_or_else(|| panic!("built-in scene {name} exists"))
        .load()
        .unwrap();
    scene.render.width = size;
    scene.render.height = size;
    cpu::render(
        &scene,
        &CpuOptions {
            threads: Some(threads),
            ..Default::default()
        },
    )
    .unwrap()
}

fn check(name: &str) {
    // Small, but large enough that rows go to both threads in varied order.
    let one = render_builtin(name, 64, 1);
    let two = render_builtin(name, 64, 2);
    assert!(
        one.rays.secondary > 0 && one.rays.shadow > 0,
        "{name}: the scene exercises secondary and shadow rays: {:?}",
        one.rays
    );
    let differing = one
        .image
        .rgb8
        .iter()
        .zip(&two.image.rgb8)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "{name}: {differing} bytes differ between 1 and 2 threads"
    );
    assert_eq!(one.image, two.image);
    assert_eq!(one.rays, two.rays, "{name}: ray counts differ");
    // And a second run on two threads repeats itself.
    let again = render_builtin(name, 64, 2);
    assert_eq!(two.image, again.image);
    assert_eq!(two.rays, again.rays);
}

#[test]
fn glass_is_identical_on_one_and_two_threads() {
    check("glass");
}

#[test]
fn spheres_is_identical_on_one_and_two_threads() {
    check("spheres");
}
