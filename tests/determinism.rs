//! The CPU reference is deterministic whatever the thread count: the same
//! bytes and the same ray counts on 1, 2, 3 and 7 threads (odd counts too,
//! so rows are handed out unevenly), and the same again on a second run.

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

/// Thread counts compared against one thread: even, odd, and more threads
/// than this machine may have cores, so rows go out in varied order.
const THREADS: [usize; 3] = [2, 3, 7];

fn check(name: &str) {
    // Small, but large enough that rows go to every thread in varied order.
    let one = render_builtin(name, 64, 1);
    assert!(
        one.rays.secondary > 0 && one.rays.shadow > 0,
        "{name}: the scene exercises secondary and shadow rays: {:?}",
        one.rays
    );
    for threads in THREADS {
        let other = render_builtin(name, 64, threads);
        let differing = one
            .image
            .rgb8
            .iter()
            .zip(&other.image.rgb8)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "{name}: {differing} bytes differ between 1 and {threads} threads"
        );
        assert_eq!(one.image, other.image, "{name}: 1 and {threads} threads");
        assert_eq!(
            one.rays, other.rays,
            "{name}: ray counts differ on {threads} threads"
        );
    }
    // And a second run on several threads repeats itself.
    let a = render_builtin(name, 64, 7);
    let b = render_builtin(name, 64, 7);
    assert_eq!(a.image, b.image, "{name}: two runs on 7 threads");
    assert_eq!(a.rays, b.rays);
}

#[test]
fn glass_is_identical_on_1_2_3_and_7_threads() {
    check("glass");
}

#[test]
fn spheres_is_identical_on_1_2_3_and_7_threads() {
    check("spheres");
}
