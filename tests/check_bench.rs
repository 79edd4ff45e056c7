//! `vitrum check` and `vitrum bench --sweep` end to end: the exit codes, the
//! images check leaves, and the CSV, JSON and SVG a sweep writes, row for
//! row against the grid it was asked for.

mod support;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Output;

use support::cli::{TempDir, vitrum};
use support::gpu::gpu_available;
use vitrum::Image;

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

#[track_caller]
fn succeeds(o: &Output) -> String {
    assert!(
        o.status.success(),
        "vitrum failed with {:?}; stderr:\n{}",
        o.status.code(),
        text(&o.stderr)
    );
    text(&o.stdout)
}

const CHECK_SIZE: [&str; 4] = ["--width", "40", "--height", "32"];

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn check_passes_and_writes_the_three_images() {
    if !gpu_available("check_passes_and_writes_the_three_images") {
        return;
    }
    let dir = TempDir::new("check-pass");
    let mut args = vec!["check", "--out-dir", "out", "--quiet"];
    args.extend(CHECK_SIZE);
    let out = succeeds(&vitrum(&dir, &args));
    for figure in [
        "seconds",
        "Mrays/s",
        "rmse",
        "psnr",
        "max abs",
        "> 1/255",
        "> 4/255",
        "flip mean",
        "flip p99",
    ] {
        assert!(out.contains(figure), "no {figure:?} in:\n{out}");
    }
    for name in ["cpu.png", "gpu.png", "diff.png"] {
        let img = Image::load(dir.path().join("out").join(name)).unwrap();
        assert_eq!((img.width, img.height), (40, 32), "{name}");
    }
    // No temporary files are left beside them.
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn check_fails_on_a_planted_gpu_difference() {
    if !gpu_available("check_fails_on_a_planted_gpu_difference") {
        return;
    }
    let dir = TempDir::new("check-perturb");
    let mut args = vec!["check", "--perturb-gpu", "--quiet"];
    args.extend(CHECK_SIZE);
    let o = vitrum(&dir, &args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr:\n{err}");
    // The planted block is 10x8 of 40x32 pixels: 6.25% off by 8 levels.
    assert!(err.contains("comparison failed"), "{err}");
    assert!(
        err.contains("6.2500% of pixels off by more than 1/255 > 0.5%"),
        "{err}"
    );
    // The images are still written, and the diff shows the block.
    let cpu = Image::load(dir.path().join("cpu.png")).unwrap();
    let gpu = Image::load(dir.path().join("gpu.png")).unwrap();
    let (a, b) = (cpu.pixel(0, 0), gpu.pixel(0, 0));
    for c in 0..3 {
        assert!(a[c].abs_diff(b[c]) >= 6, "corner {a:?} against {b:?}");
    }
    let diff = Image::load(dir.path().join("diff.png")).unwrap();
    assert_ne!(diff.pixel(0, 0), [0, 0, 0]);
}

#[test]
fn check_refuses_a_percentage_above_100_before_rendering() {
    let dir = TempDir::new("check-flag");
    let o = vitrum(&dir, &["check", "--max-bad", "150"]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(
        err.contains("--max-bad") && err.contains("0..=100"),
        "{err}"
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
}

/// The rows of a CSV file as maps from column to value, and its header.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<(String, String)>>) {
    let body = std::fs::read_to_string(path).unwrap();
    let mut lines = body.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "row {l:?}");
            header
                .iter()
                .cloned()
                .zip(cells.into_iter().map(String::from))
                .collect()
        })
        .collect();
    (header, rows)
}

fn get<'a>(row: &'a [(String, String)], key: &str) -> &'a str {
    &row.iter()
        .find(|(k, _)| k == key)
        .unwrap_or_else(|| panic!("no column {key}"))
        .1
}

/// Runs a sweep into `dir/out` and checks the four files agree: returns the
/// JSON rows.
fn sweep(dir: &TempDir, args: &[&str], name: &str) -> Vec<serde_json::Value> {
    let mut all = vec!["bench", "--runs", "1", "--quiet", "--out", "out"];
    all.extend(args);
    let stdout = succeeds(&vitrum(dir, &all));
    let out = dir.path().join("out");
    for ext in ["csv", "json", "md", "svg"] {
        assert!(
            stdout.contains(&format!("{name}.{ext}")),
            "{ext} not reported:\n{stdout}"
        );
    }
    let (header, csv) = read_csv(&out.join(format!("{name}.csv")));
    for column in [
        "backend",
        "depth",
        "shadows",
        "cutoff",
        "samples",
        "lights",
        "seconds",
        "rays",
        "mrays_per_s",
        "rmse",
        "share_over_2",
    ] {
        assert!(
            header.iter().any(|h| h == column),
            "no {column} in {header:?}"
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
            .unwrap();
    assert_eq!(json["sweep"], name);
    let rows = json["rows"].as_array().unwrap().clone();
    assert_eq!(rows.len(), csv.len(), "JSON and CSV row counts");
    for (j, c) in rows.iter().zip(&csv) {
        assert_eq!(j["backend"], get(c, "backend"));
        assert_eq!(j["depth"].to_string(), get(c, "depth"));
        assert_eq!(j["shadows"], get(c, "shadows"));
        assert_eq!(j["lights"].to_string(), get(c, "lights"));
        assert_eq!(j["rays"].to_string(), get(c, "rays"));
        let cut: f64 = get(c, "cutoff").parse().unwrap();
        assert_eq!(j["cutoff"].as_f64().unwrap(), cut);
        assert!(j["seconds"].as_f64().unwrap() > 0.0);
    }
    let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..svg.len().min(80)]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    rows
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

#[test]
fn depth_sweep_writes_a_row_per_backend_depth_shadow_mode_and_cutoff() {
    // Both backends where a GPU exists; the files are the point, so
    // without one the CPU alone still checks them.
    let backends = if gpu_available("depth sweep (gpu rows)") {
        "cpu,gpu"
    } else {
        "cpu"
    };
    let dir = TempDir::new("sweep-depth");
    let args = [
        "--sweep",
        "depth",
        "--max-depth",
        "2",
        "--width",
        "24",
        "--height",
        "24",
        "--backends",
        backends,
    ];
    let rows = sweep(&dir, &args, "depth");
    let mut expected = BTreeSet::new();
    for b in backends.split(',') {
        for depth in 0..=2 {
            for shadows in ["none", "solid", "realistic"] {
                // Cutoff 0, then the glass scene's own (0.001).
                for cutoff in ["0", "0.001"] {
                    expected.insert((b.to_string(), depth, shadows.to_string(), cutoff));
                }
            }
        }
    }
    assert_eq!(rows.len(), expected.len());
    let got: BTreeSet<_> = rows
        .iter()
        .map(|r| {
            let cutoff = if num(r, "cutoff") == 0.0 {
                "0"
            } else {
                "0.001"
            };
            assert!([0.0, 0.001].contains(&num(r, "cutoff")), "{r}");
            (
                r["backend"].as_str().unwrap().to_string(),
                r["depth"].as_u64().unwrap() as u32,
                r["shadows"].as_str().unwrap().to_string(),
                cutoff,
            )
        })
        .collect();
    assert_eq!(got, expected);
    // Each line traces more rays and errs less as it goes deeper.
    for r in &rows {
        if r["depth"] == 0 {
            continue;
        }
        let shallower = rows
            .iter()
            .find(|s| {
                s["backend"] == r["backend"]
                    && s["shadows"] == r["shadows"]
                    && s["cutoff"] == r["cutoff"]
                    && num(s, "depth") == num(r, "depth") - 1.0
            })
            .unwrap();
        assert!(
            num(r, "rays") > num(shallower, "rays"),
            "{r} vs {shallower}"
        );
        assert!(
            num(r, "rmse") < num(shallower, "rmse"),
            "{r} vs {shallower}"
        );
        assert_eq!(num(r, "width"), 24.0);
    }
}

#[test]
fn lights_sweep_spreads_one_to_eight_lights() {
    let dir = TempDir::new("sweep-lights");
    let args = [
        "--sweep",
        "lights",
        "--width",
        "16",
        "--height",
        "16",
        "--backends",
        "cpu",
    ];
    let rows = sweep(&dir, &args, "lights");
    let lights: Vec<u64> = rows.iter().map(|r| r["lights"].as_u64().unwrap()).collect();
    assert_eq!(lights, (1..=8).collect::<Vec<_>>());
    // Every light adds shadow rays.
    for w in rows.windows(2) {
        assert!(
            num(&w[1], "shadow") > num(&w[0], "shadow"),
            "{} {}",
            w[0],
            w[1]
        );
    }
}

#[test]
fn quality_sweep_crosses_samples_and_cutoffs() {
    let dir = TempDir::new("sweep-quality");
    let args = [
        "--sweep",
        "quality",
        "--width",
        "12",
        "--height",
        "12",
        "--backends",
        "cpu",
    ];
    let rows = sweep(&dir, &args, "quality");
    assert_eq!(rows.len(), 16);
    for samples in 1..=4 {
        let mine: Vec<&serde_json::Value> = rows
            .iter()
            .filter(|r| r["samples"].as_u64() == Some(samples))
            .collect();
        let cutoffs: Vec<f64> = mine.iter().map(|r| num(r, "cutoff")).collect();
        assert_eq!(cutoffs, [0.0, 1e-4, 1e-3, 1e-2]);
        // Pruning more never traces more, and cutoff 0 errs least.
        for w in mine.windows(2) {
            assert!(num(w[1], "rays") <= num(w[0], "rays"));
        }
        assert!(num(mine[0], "rmse") <= num(mine[3], "rmse"));
        assert_eq!(
            num(mine[0], "primary"),
            (12 * 12 * samples * samples) as f64
        );
    }
}

#[test]
fn povray_rows_are_refused_outside_the_depth_sweep() {
    let dir = TempDir::new("sweep-pov");
    let o = vitrum(
        &dir,
        &[
            "bench",
            "--sweep",
            "lights",
            "--povray",
            "run.sh",
            "--backends",
            "cpu",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("--povray"), "{}", text(&o.stderr));
}

#[test]
fn bench_without_a_sweep_still_prints_its_side_by_side_table() {
    let dir = TempDir::new("bench-table");
    let args = [
        "bench", "--width", "16", "--height", "16", "--runs", "1", "--no-gpu",
    ];
    let out = succeeds(&vitrum(&dir, &args));
    assert!(out.contains("| backend | seconds |"), "{out}");
    assert!(out.contains("cpu reference"), "{out}");
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
}
