//! Adaptive antialiasing (docs/model.md §5.8): each pixel is, to the byte,
//! the one-sample pixel or the max_samples-grid pixel as its mark says, the
//! extra samples go only to marked pixels, both backends agree, parts of an
//! adaptive image merge into the whole, and bad settings are refused.

mod support;

use support::cli::{TempDir, vitrum};
use support::gpu::{builtin, gpu_available};
use vitrum::render::adaptive_marks;
use vitrum::scene::Adaptive;
use vitrum::{Render, Scene};

const W: u32 = 72;
const H: u32 = 54;

fn with(mut s: Scene, samples: u32, adaptive: Option<Adaptive>) -> Scene {
    s.render.samples = samples;
    s.render.adaptive = adaptive;
    s
}

/// Checks an adaptive render against the same backend's one-sample and
/// grid renders; returns the number of marked pixels.
fn check_against_fixed(render: impl Fn(&Scene) -> Render) -> usize {
    let base = builtin("glass", W, H);
    let a = Adaptive {
        threshold: 0.1,
        max_samples: 3,
    };
    let one = render(&with(base.clone(), 1, None));
    let grid = render(&with(base.clone(), 3, None));
    let adaptive = render(&with(base, 1, Some(a)));
    let marks = adaptive_marks(&one.image.rgb8, W, H, a.threshold);
    let marked = marks.iter().filter(|&&m| m).count();
    assert!(marked > 0 && marked < marks.len() / 2, "{marked} marked");
    for (k, &m) in marks.iter().enumerate() {
        let want = if m { &grid } else { &one };
        assert_eq!(
            &adaptive.image.rgb8[k * 3..k * 3 + 3],
            &want.image.rgb8[k * 3..k * 3 + 3],
            "pixel {k} (marked: {m})"
        );
    }
    assert_eq!(
        adaptive.rays.primary,
        u64::from(W * H) + marked as u64 * 9,
        "one sample a pixel plus the grid for each marked pixel"
    );
    let data = adaptive.pixels.as_ref().expect("pixel data");
    for (k, &m) in marks.iter().enumerate() {
        assert_eq!(data.samples[k], if m { 10 } else { 1 }, "pixel {k}");
    }
    marked
}

#[test]
fn cpu_adaptive_pixels_are_the_one_sample_or_the_grid_pixels() {
    check_against_fixed(|s| {
        vitrum::cpu::render(
            s,
            &vitrum::cpu::CpuOptions {
                pixel_data: true,
                ..Default::default()
            },
        )
        .unwrap()
    });
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_adaptive_pixels_are_the_one_sample_or_the_grid_pixels_and_match_the_cpu() {
    if !gpu_available("gpu_adaptive_pixels_are_the_one_sample_or_the_grid_pixels_and_match_the_cpu")
    {
        return;
    }
    let gpu = |s: &Scene| {
        vitrum::gpu::render(
            s,
            &vitrum::gpu::GpuOptions {
                pixel_data: true,
                // Small tiles: several chunks of marked pixels, two in flight.
                tile: 16,
                ..Default::default()
            },
        )
        .unwrap()
    };
    check_against_fixed(gpu);
    let s = with(
        builtin("glass", W, H),
        1,
        Some(Adaptive {
            threshold: 0.1,
            max_samples: 4,
        }),
    );
    let g = gpu(&s);
    let c = vitrum::cpu::render(&s, &Default::default()).unwrap();
    let off = g
        .image
        .rgb8
        .iter()
        .zip(&c.image.rgb8)
        .filter(|(a, b)| a.abs_diff(**b) > 1)
        .count();
    // The other GPU tests' agreement: under 1 % of channels over 1/255.
    assert!(
        off * 100 < g.image.rgb8.len(),
        "{off} of {} channels differ by more than 1/255",
        g.image.rgb8.len()
    );
}

#[test]
fn marks_are_symmetric_and_strictly_over_the_threshold() {
    // 3 x 1 pixels: 0 and 1 differ by 30/255 in one channel, 1 and 2 by 0.
    let rgb = [0, 0, 0, 30, 0, 0, 30, 0, 0];
    let at = |t: f64| adaptive_marks(&rgb, 3, 1, t);
    assert_eq!(at(0.1), [true, true, false]);
    assert_eq!(at(30.0 / 255.0), [false, false, false], "equal is not over");
    assert_eq!(at(0.0), [true, true, false]);
    // Vertical neighbours count too; the sum runs over the channels.
    let col = [0, 0, 0, 10, 10, 10];
    assert_eq!(adaptive_marks(&col, 1, 2, 25.0 / 255.0), [true, true]);
    assert_eq!(adaptive_marks(&col, 1, 2, 30.0 / 255.0), [false, false]);
}

#[test]
fn adaptive_bands_merge_into_the_whole_adaptive_image() {
    let dir = TempDir::new("adaptive-bands");
    let scene = vitrum::scene::builtin("glass").unwrap().toml.replace(
        "samples = 1",
        "samples = \"adaptive\"\nthreshold = 0.05\nmax_samples = 3",
    );
    assert!(scene.contains("adaptive"));
    dir.write("a.toml", &scene);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "a.toml",
            "--backend",
            "cpu",
            "-q",
            "--width",
            "60",
            "--height",
            "45",
        ];
        args.extend_from_slice(extra);
        let o = vitrum(&dir, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&["-o", "full.png"]);
    for k in 1..=4 {
        run(&["--tile", &format!("{k}/4"), "-o", &format!("p{k}.png")]);
    }
    let o = vitrum(
        &dir,
        &[
            "merge", "p1.png", "p2.png", "p3.png", "p4.png", "-o", "m.png",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let full = std::fs::read(dir.path().join("full.png")).unwrap();
    let merged = std::fs::read(dir.path().join("m.png")).unwrap();
    assert!(
        full == merged,
        "merged adaptive bands differ from the whole image"
    );
    run(&["--heatmap", "samples", "-o", "heat.png"]);
    let o = vitrum(
        &dir,
        &[
            "render",
            "a.toml",
            "--backend",
            "cpu",
            "-q",
            "--width",
            "60",
            "--height",
            "45",
            "--heatmap",
            "samples",
            "-o",
            "heat2.png",
        ],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("samples traced per pixel") && out.contains("white 10"),
        "{out}"
    );
}

#[test]
fn bad_adaptive_settings_are_refused_by_name() {
    let scene = |render: &str| {
        format!(
            "[render]\n{render}\n[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n"
        )
    };
    for (render, want) in [
        (
            "samples = \"fancy\"",
            "render.samples: samples must be an integer",
        ),
        (
            "samples = 2\nthreshold = 0.1",
            "render.threshold: threshold applies only",
        ),
        (
            "max_samples = 4",
            "render.max_samples: max_samples applies only",
        ),
        (
            "samples = \"adaptive\"\nmax_samples = 1",
            "render.max_samples",
        ),
        (
            "samples = \"adaptive\"\nthreshold = -1.0",
            "render.threshold",
        ),
    ] {
        let e = Scene::from_toml_str(&scene(render), ".")
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{render:?}: {e}");
    }
    let s = Scene::from_toml_str(&scene("samples = \"adaptive\""), ".").unwrap();
    assert_eq!(
        s.render.adaptive,
        Some(Adaptive {
            threshold: Adaptive::DEFAULT_THRESHOLD,
            max_samples: Adaptive::DEFAULT_MAX_SAMPLES
        })
    );
}
