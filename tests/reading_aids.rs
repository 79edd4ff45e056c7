//! What makes an image readable: a heat map's legend and printed maximum,
//! `check`'s amplified diff, and a preview that looks like the final image.

mod support;

use std::process::Output;

use support::cli::{TempDir, vitrum};
use support::gpu::{builtin, gpu_available};
use vitrum::Image;
use vitrum::cpu::{self, CpuOptions};
use vitrum::image::difference;

#[track_caller]
fn succeeds(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The CPU reference's per-pixel rays and depths for `scene`.
fn pixel_data(scene: &vitrum::Scene) -> vitrum::PixelData {
    let options = CpuOptions {
        pixel_data: true,
        ..Default::default()
    };
    cpu::render(scene, &options).unwrap().pixels.unwrap()
}

/// The text of every `<text>` element of an SVG, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

#[test]
fn a_rays_heat_map_prints_its_maximum_and_writes_a_legend() {
    let dir = TempDir::new("legend-rays");
    let out = succeeds(&vitrum(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--width",
            "40",
            "--height",
            "40",
            "--heatmap",
            "rays",
            "-o",
            "rays.png",
        ],
    ));
    // The busiest pixel, from the library's own per-pixel counts.
    let max = *pixel_data(&builtin("glass", 40, 40))
        .rays
        .iter()
        .max()
        .unwrap();
    assert!(max > 1, "the glass traces more than one ray somewhere");
    assert!(
        out.contains(&format!("white {max}; maximum {max}")),
        "the full scale and the maximum are printed: {out}"
    );
    assert!(out.contains("rays.legend.svg"), "{out}");
    let svg = std::fs::read_to_string(dir.path().join("rays.legend.svg")).unwrap();
    assert!(
        svg.starts_with("<svg"),
        "an SVG: {}",
        &svg[..svg.len().min(80)]
    );
    let texts = svg_texts(&svg);
    for label in [
        "rays traced per pixel".to_string(),
        "0".to_string(),
        format!("{max}"),
    ] {
        assert!(
            texts.contains(&label),
            "the legend shows {label:?}: {texts:?}"
        );
    }
    assert_eq!(dir.entries(), ["rays.legend.svg", "rays.png"]);
}

#[test]
fn a_depth_heat_map_is_scaled_to_max_depth_and_says_the_deepest_reached() {
    let dir = TempDir::new("legend-depth");
    let out = succeeds(&vitrum(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--width",
            "40",
            "--height",
            "40",
            "--depth",
            "5",
            "--heatmap",
            "depth",
            "-o",
            "d.png",
        ],
    ));
    let mut scene = builtin("glass", 40, 40);
    scene.render.max_depth = 5;
    let deepest = *pixel_data(&scene).deepest.iter().max().unwrap();
    assert!(
        out.contains(&format!("white 5; maximum {deepest}")),
        "{out}"
    );
    let svg = std::fs::read_to_string(dir.path().join("d.legend.svg")).unwrap();
    let texts = svg_texts(&svg);
    assert!(
        texts.contains(&"deepest generation per pixel".to_string())
            && texts.contains(&"5".to_string()),
        "{texts:?}"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn checks_diff_is_amplified_and_says_by_how_much() {
    if !gpu_available("checks_diff_is_amplified_and_says_by_how_much") {
        return;
    }
    let dir = TempDir::new("check-diff-scale");
    // --perturb-gpu moves the top-left block by 8 levels: past the default
    // white point of 4 levels, so the block is white, not a dark red.
    let args = [
        "check",
        "--perturb-gpu",
        "-q",
        "--width",
        "40",
        "--height",
        "32",
    ];
    let o = vitrum(&dir, &args);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the planted block fails the check"
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("white at 4/255 or more: amplified 64x"),
        "{out}"
    );
    let diff = Image::load(dir.path().join("diff.png")).unwrap();
    assert_eq!(diff.pixel(0, 0), [255, 255, 255]);

    // --diff-scale moves the white point: 16 levels shows 8 as half way.
    let mut scaled = args.to_vec();
    scaled.extend(["--diff-scale", "16"]);
    let o = vitrum(&dir, &scaled);
    assert!(String::from_utf8_lossy(&o.stdout).contains("amplified 16x"));
    let diff = Image::load(dir.path().join("diff.png")).unwrap();
    let p = diff.pixel(0, 0);
    assert!(p[0] == 255 && p[1] > 0 && p[1] < 255 && p[2] == 0, "{p:?}");
}

#[test]
fn a_preview_looks_like_the_final_image() {
    let dir = TempDir::new("preview-looks");
    // The glass scene's preview is 100x100; the final image at that size is
    // the reference. The old preview (depth 1, no shadows) rendered the
    // glass black: RMSE 0.21 against it.
    succeeds(&vitrum(
        &dir,
        &[
            "render",
            "--preview",
            "--backend",
            "cpu",
            "-q",
            "-o",
            "p.png",
        ],
    ));
    let preview = Image::load(dir.path().join("p.png")).unwrap();
    assert_eq!((preview.width, preview.height), (100, 100));
    let full = cpu::render(&builtin("glass", 100, 100), &CpuOptions::default()).unwrap();
    let d = difference(&full.image, &preview).unwrap();
    // Depth 6 against 8 (measured RMSE 0.0086); depth 4 gave 0.047.
    assert!(
        d.rmse < 0.02,
        "preview RMSE {} against the final image",
        d.rmse
    );
}

#[test]
fn a_preview_renders_one_sample_per_pixel() {
    let dir = TempDir::new("preview-samples");
    let out = succeeds(&vitrum(
        &dir,
        &[
            "render",
            "--preview",
            "--samples",
            "3",
            "--backend",
            "cpu",
            "-q",
            "-o",
            "a.png",
        ],
    ));
    assert!(out.contains("9 sample(s)/px"), "explicit flags win: {out}");
    let toml = String::from_utf8(vitrum(&dir, &["scene", "glass"]).stdout).unwrap();
    dir.write("s.toml", toml.replace("samples = 1", "samples = 3"));
    let out = succeeds(&vitrum(
        &dir,
        &[
            "render",
            "s.toml",
            "--preview",
            "--backend",
            "cpu",
            "-q",
            "-o",
            "b.png",
        ],
    ));
    assert!(out.contains("1 sample(s)/px"), "{out}");
}
