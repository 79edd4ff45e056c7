//! Per-pixel extras on both backends: unclamped (HDR) colour, rays traced
//! and the deepest generation, and the CLI outputs built on them.

mod support;

use vitrum::cpu::{self, CpuOptions};
use vitrum::gpu::{self, GpuOptions};
use vitrum::scene::builtin;

/// A lamp bright enough to drive the floor far above 1 (overexposed).
const BRIGHT: &str = r#"
ambient = [0.1, 0.1, 0.1]
background = [0.0, 0.0, 0.0]
[render]
width = 24
height = 24
max_depth = 2
shadows = "none"
[camera]
eye = [0, -6, 3]
look_at = [0, 0, 0]
fov = 40
[[lights]]
position = [0, 0, 5]
intensity = [4, 4, 4]
[materials.floor]
kd = 1
[[objects]]
type = "triangle"
vertices = [[-5, -5, 0], [5, -5, 0], [5, 5, 0]]
material = "floor"
[[objects]]
type = "triangle"
vertices = [[-5, -5, 0], [5, 5, 0], [-5, 5, 0]]
material = "floor"
"#;

#[test]
fn cpu_hdr_keeps_values_above_one_that_the_8_bit_image_clamps() {
    let scene = vitrum::Scene::from_toml_str(BRIGHT, ".").unwrap();
    let r = cpu::render(
        &scene,
        &CpuOptions {
            pixel_data: true,
            ..Default::default()
        },
    )
    .unwrap();
    let d = r.pixels.expect("pixel data was asked for");
    let centre = (12 * 24 + 12) as usize;
    // Floor under the lamp: kd * C * IL * cos a with cos a near 1 -> about 4.
    assert!(d.hdr[centre][0] > 3.0, "hdr {:?}", d.hdr[centre]);
    assert_eq!(r.image.pixel(12, 12), [255, 255, 255]);
    // One primary and no secondary rays (kd = 1), no shadow rays: 1 ray, depth 0.
    assert_eq!(d.rays[centre], 1);
    assert_eq!(d.deepest[centre], 0);
    assert_eq!(
        d.rays.iter().map(|&n| u64::from(n)).sum::<u64>(),
        r.rays.total()
    );
}

#[test]
fn cpu_pixel_rays_sum_to_the_totals_on_glass() {
    let mut scene = builtin("glass").unwrap().load().unwrap();
    scene.render.width = 48;
    scene.render.height = 48;
    let r = cpu::render(
        &scene,
        &CpuOptions {
            pixel_data: true,
            ..Default::default()
        },
    )
    .unwrap();
    let d = r.pixels.unwrap();
    assert_eq!(
        d.rays.iter().map(|&n| u64::from(n)).sum::<u64>(),
        r.rays.total()
    );
    assert_eq!(u32::from(*d.deepest.iter().max().unwrap()), r.rays.deepest);
    assert!(r.rays.deepest >= 4, "glass has deep TIR chains");
    // Without the option, nothing is kept.
    assert!(
        cpu::render(&scene, &CpuOptions::default())
            .unwrap()
            .pixels
            .is_none()
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_pixel_data_agrees_with_cpu() {
    if !support::gpu::gpu_available("gpu_pixel_data_agrees_with_cpu") {
        return;
    }
    let mut scene = builtin("glass").unwrap().load().unwrap();
    scene.render.width = 64;
    scene.render.height = 64;
    let c = cpu::render(
        &scene,
        &CpuOptions {
            pixel_data: true,
            ..Default::default()
        },
    )
    .unwrap();
    let g = gpu::render(
        &scene,
        &GpuOptions {
            pixel_data: true,
            ..Default::default()
        },
    )
    .unwrap();
    let (cd, gd) = (c.pixels.unwrap(), g.pixels.unwrap());
    let n = cd.rays.len();
    let same_depth = (0..n).filter(|&i| cd.deepest[i] == gd.deepest[i]).count();
    let same_rays = (0..n).filter(|&i| cd.rays[i] == gd.rays[i]).count();
    // f32 and f64 part ways on a few silhouette and grazing pixels only.
    assert!(
        same_depth as f64 >= 0.99 * n as f64,
        "depth agrees on {same_depth}/{n}"
    );
    assert!(
        same_rays as f64 >= 0.97 * n as f64,
        "rays agree on {same_rays}/{n}"
    );
    assert_eq!(
        gd.rays.iter().map(|&n| u64::from(n)).sum::<u64>(),
        g.rays.total()
    );
    let close = (0..n)
        .filter(|&i| (0..3).all(|k| (cd.hdr[i][k] - gd.hdr[i][k]).abs() <= 2.0 / 255.0))
        .count();
    assert!(
        close as f64 >= 0.99 * n as f64,
        "hdr within 2/255 on {close}/{n}"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_hdr_is_unclamped() {
    if !support::gpu::gpu_available("gpu_hdr_is_unclamped") {
        return;
    }
    let scene = vitrum::Scene::from_toml_str(BRIGHT, ".").unwrap();
    let g = gpu::render(
        &scene,
        &GpuOptions {
            pixel_data: true,
            ..Default::default()
        },
    )
    .unwrap();
    let d = g.pixels.unwrap();
    let centre = (12 * 24 + 12) as usize;
    assert!(d.hdr[centre][0] > 3.0, "hdr {:?}", d.hdr[centre]);
    assert_eq!(g.image.pixel(12, 12), [255, 255, 255]);
    assert_eq!(d.rays[centre], 1);
}

fn run(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn cli_writes_exr_and_heat_maps() {
    let dir = std::env::temp_dir().join(format!("vitrum-pixel-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("bright.toml"), BRIGHT).unwrap();
    let out = run(
        &dir,
        &["render", "bright.toml", "--backend", "cpu", "-o", "b.exr"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let exr = image::open(dir.join("b.exr")).unwrap().to_rgb32f();
    assert!(
        exr.get_pixel(12, 12)[0] > 3.0,
        "exr keeps the unclamped value"
    );

    for kind in ["rays", "depth"] {
        let name = format!("{kind}.png");
        let out = run(
            &dir,
            &[
                "render",
                "--scene",
                "glass",
                "--width",
                "40",
                "--height",
                "40",
                "--backend",
                "cpu",
                "--heatmap",
                kind,
                "-o",
                &name,
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = image::open(dir.join(&name)).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (40, 40));
        // The glass needs far more rays and depth than the wall: the map is not flat.
        let distinct: std::collections::BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
        assert!(
            distinct.len() >= 4,
            "{kind} map has {} colours",
            distinct.len()
        );
    }
    let out = run(
        &dir,
        &["render", "bright.toml", "--heatmap", "rays", "-o", "h.exr"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--heatmap"));
    assert!(!dir.join("h.exr").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
