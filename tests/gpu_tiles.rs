//! Tiling is invisible: the GPU image and ray counts do not depend on the
//! tile size. An odd image size (67 x 45) leaves partial tiles at the right
//! and bottom edges for every tile size, and samples = 2 exercises the
//! sample-major layout within a tile.

mod support;

use support::gpu::{builtin, gpu_available, gpu_render};

/// Tile sides: smaller than, close to and larger than the image; 256 is
/// `DEFAULT_TILE`, one tile for the whole image. (A tile of 1 would take
/// minutes on lavapipe.)
const TILES: [u32; 4] = [7, 16, 64, 256];

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn image_and_ray_counts_do_not_depend_on_tile_size() {
    if !gpu_available("image_and_ray_counts_do_not_depend_on_tile_size") {
        return;
    }
    let mut scene = builtin("glass", 67, 45);
    scene.render.samples = 2;
    let renders: Vec<_> = TILES.iter().map(|&t| (t, gpu_render(&scene, t))).collect();
    let (t0, first) = &renders[0];
    for (t, r) in &renders[1..] {
        eprintln!("tile {t}: {:?} in {:.2} s", r.rays, r.seconds);
        let differing = first
            .image
            .rgb8
            .chunks_exact(3)
            .zip(r.image.rgb8.chunks_exact(3))
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            differing == 0,
            "tile {t} renders differently from tile {t0}: {differing} pixels differ"
        );
        assert_eq!(r.rays, first.rays, "ray counts of tile {t} and tile {t0}");
    }
    assert_eq!(
        first.rays.primary,
        67 * 45 * 4,
        "primary rays: one per sample"
    );
}

/// The progress calls of a render, in the order they came.
/// The pixel counts of the progress calls; checks that their rays add up
/// to the render's.
fn progress_calls(
    render: impl FnOnce(&(dyn Fn(vitrum::Tick) + Sync)) -> vitrum::Render,
) -> Vec<u64> {
    let calls = std::sync::Mutex::new(Vec::new());
    let r = render(&|t| calls.lock().unwrap().push(t));
    let calls = calls.into_inner().unwrap();
    let rays: u64 = calls.iter().map(|t: &vitrum::Tick| t.rays).sum();
    assert_eq!(
        rays,
        r.rays.total(),
        "the progress calls' rays add up to the render's"
    );
    calls.iter().map(|t| t.pixels).collect()
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_progress_moves_a_tile_at_a_time_in_pixels() {
    if !gpu_available("gpu_progress_moves_a_tile_at_a_time_in_pixels") {
        return;
    }
    // 40 x 24 in tiles of 16: columns 16, 16, 8 by rows 16, 8.
    let scene = builtin("glass", 40, 24);
    let calls = progress_calls(|tick| {
        let options = vitrum::gpu::GpuOptions {
            tile: 16,
            progress: Some(tick),
            ..Default::default()
        };
        vitrum::gpu::render(&scene, &options).unwrap()
    });
    assert_eq!(calls, [256, 256, 128, 128, 128, 64]);
}

/// The CPU reports a band of `cpu::BAND` rows at a time (the bands run in
/// parallel, so in any order); 20 rows are two full bands and a half.
#[test]
fn cpu_progress_moves_a_band_of_rows_at_a_time_in_pixels() {
    let scene = builtin("glass", 40, 20);
    let mut calls = progress_calls(|tick| {
        let options = vitrum::cpu::CpuOptions {
            progress: Some(tick),
            ..Default::default()
        };
        vitrum::cpu::render(&scene, &options).unwrap()
    });
    calls.sort_unstable();
    assert_eq!(vitrum::cpu::BAND, 8);
    assert_eq!(calls, [160, 320, 320]);
}

/// A second renderer of the same scene in one process takes the first
/// one's device and compiled pipelines; another shader variant compiles its
/// own. Both give the image a renderer of their own would.
#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn renderers_share_the_device_and_pipelines_of_a_variant() {
    if !gpu_available("renderers_share_the_device_and_pipelines_of_a_variant") {
        return;
    }
    use vitrum::gpu::{GpuOptions, GpuRenderer};
    let scene = builtin("glass", 32, 24);
    let options = GpuOptions::default();
    let first = GpuRenderer::new(&scene, &options).unwrap();
    let second = GpuRenderer::new(&scene, &options).unwrap();
    assert!(first.shares_pipelines_with(&second));
    let mut other = scene.clone();
    other.render.shadows = vitrum::scene::ShadowMode::None;
    let third = GpuRenderer::new(&other, &options).unwrap();
    assert!(!first.shares_pipelines_with(&third));
    let a = first.render(None).unwrap();
    let b = second.render(None).unwrap();
    assert_eq!(a.image.rgb8, b.image.rgb8);
    assert_eq!(a.rays, b.rays);
    assert_eq!(a.rays.primary, 32 * 24);
    let c = third.render(None).unwrap();
    assert_eq!(c.rays.shadow, 0, "shadows none traces no shadow rays");
    assert!(a.rays.shadow > 0);
}
