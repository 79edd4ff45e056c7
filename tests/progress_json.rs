//! `--progress json`: every stderr line of a render is one JSON object —
//! progress per band or tile, then a summary whose rays are the progress
//! lines' total — on both backends; a failing render says why in one line
//! and leaves no file.

mod support;

use serde_json::Value;
use support::cli::{TempDir, vitrum};
use support::gpu::gpu_available;

fn lines_of(backend: &str, extra: &[&str]) -> Vec<Value> {
    let dir = TempDir::new(&format!("progress-json-{backend}"));
    let mut args = vec![
        "render",
        "--backend",
        backend,
        "--width",
        "40",
        "--height",
        "30",
        "--progress",
        "json",
        "-o",
        "p.png",
    ];
    args.extend_from_slice(extra);
    let out = vitrum(&dir, &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("p.png").exists());
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l:?}")))
        .collect()
}

fn check(backend: &str, extra: &[&str], pixels: u64) {
    let lines = lines_of(backend, extra);
    let (done, progress) = lines.split_last().expect("some lines");
    assert_eq!(done["event"], "done", "{done}");
    assert_eq!(done["backend"], backend);
    assert!(!progress.is_empty());
    let mut last_pixels = 0;
    for p in progress {
        assert_eq!(p["event"], "progress", "{p}");
        assert_eq!(p["pixels"], pixels);
        for key in ["pixels_done", "rays", "elapsed_s", "eta_s"] {
            assert!(p[key].is_number(), "{key} in {p}");
        }
        let now = p["pixels_done"].as_u64().unwrap();
        assert!(now > last_pixels, "progress moves forward: {p}");
        last_pixels = now;
    }
    let last = progress.last().unwrap();
    assert_eq!(last["pixels_done"], pixels);
    assert_eq!(last["eta_s"], 0.0);
    assert_eq!(last["rays"], done["rays"]["total"], "{last} {done}");
    let rays = &done["rays"];
    assert_eq!(
        rays["total"].as_u64().unwrap(),
        rays["primary"].as_u64().unwrap()
            + rays["secondary"].as_u64().unwrap()
            + rays["shadow"].as_u64().unwrap()
    );
    for key in ["setup_s", "render_s", "mrays_per_s"] {
        assert!(done[key].is_number(), "{key} in {done}");
    }
}

#[test]
fn cpu_progress_is_json_lines_with_a_summary() {
    check("cpu", &[], 40 * 30);
    check("cpu", &["--tile", "2/3"], 40 * 10);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_progress_is_json_lines_with_a_summary() {
    if !gpu_available("gpu_progress_is_json_lines_with_a_summary") {
        return;
    }
    check("gpu", &["--gpu-tile", "16"], 40 * 30);
}

#[test]
fn a_failing_json_render_says_why_in_one_line_and_writes_nothing() {
    let dir = TempDir::new("progress-json-fail");
    dir.write("bad.toml", "[camera]\nlook_at = [0, 0, 0]\n");
    let out = vitrum(
        &dir,
        &["render", "bad.toml", "--progress", "json", "-o", "p.png"],
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("camera"),
        "{err}"
    );
    assert!(!dir.path().join("p.png").exists());
}
