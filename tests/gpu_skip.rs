//! The GPU tests' skip mechanism (`support::gpu::gpu_available`): where no
//! adapter exists a GPU test prints SKIPPED and passes, unless CI is running,
//! where it fails. Checked on the pure decision (`ci_requires_gpu`), end to
//! end in a child process that runs a GPU test with the Vulkan driver hidden,
//! and on the sources: every GPU-only test is also marked ignored where the
//! machine has no Vulkan driver (`cfg(vitrum_no_gpu)`, build.rs).

mod support;

use std::process::{Command, Output};

use support::gpu::{ci_requires_gpu, gpu_available};

#[test]
fn ci_is_any_true_value() {
    for v in [
        "true", "TRUE", "True", "1", "yes", "YES", "on", " true\n", "gitlab",
    ] {
        assert!(ci_requires_gpu(Some(v)), "CI={v:?} is CI");
    }
    for v in ["false", "FALSE", "False", "0", "no", "No", "off", "", "  "] {
        assert!(!ci_requires_gpu(Some(v)), "CI={v:?} is not CI");
    }
    assert!(!ci_requires_gpu(None), "no CI variable is not CI");
}

/// The GPU test the child process runs. Ignored in an ordinary run: only
/// `child` starts it, by name, with the driver hidden.
#[test]
#[ignore = "run by gpu_skip's other tests in a child process with the Vulkan driver hidden"]
fn probe_gpu_test() {
    eprintln!("PROBE adapters: {}", vitrum::gpu::adapters().len());
    if !gpu_available("probe_gpu_test") {
        return;
    }
    println!("PROBE rendered on a GPU");
}

/// Runs `probe_gpu_test` in this test binary again, in a child process whose
/// Vulkan loader finds no driver (and wgpu only looks at Vulkan), with `CI`
/// set to `ci` or unset.
fn child(ci: Option<&str>) -> (Output, String) {
    let exe = std::env::current_exe().expect("the test binary's own path");
    let mut cmd = Command::new(exe);
    cmd.args([
        "--ignored",
        "--exact",
        "probe_gpu_test",
        "--nocapture",
        "--test-threads=1",
    ])
    .env("VK_ICD_FILENAMES", "/nonexistent/vitrum-test-icd.json")
    .env("VK_DRIVER_FILES", "/nonexistent/vitrum-test-icd.json")
    .env_remove("VK_ADD_DRIVER_FILES")
    .env("WGPU_BACKEND", "vulkan");
    match ci {
        Some(v) => cmd.env("CI", v),
        None => cmd.env_remove("CI"),
    };
    let out = cmd.output().expect("the test binary runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    // Without this the test would prove nothing: the driver must be hidden.
    assert!(
        text.contains("PROBE adapters: 0"),
        "the child still found an adapter (CI={ci:?}):\n{text}"
    );
    assert!(
        text.contains("1 passed") || text.contains("1 failed"),
        "the child ran exactly the probe (CI={ci:?}):\n{text}"
    );
    (out, text)
}

#[test]
fn without_an_adapter_a_gpu_test_skips_visibly_outside_ci() {
    for ci in [None, Some("false"), Some("0"), Some("")] {
        let (out, text) = child(ci);
        assert!(out.status.success(), "CI={ci:?}: the test passes:\n{text}");
        assert!(
            text.contains("SKIPPED (GPU part): probe_gpu_test: no GPU adapter"),
            "CI={ci:?}: the skip is printed:\n{text}"
        );
        assert!(!text.contains("PROBE rendered"), "{text}");
    }
}

#[test]
fn without_an_adapter_a_gpu_test_fails_in_ci() {
    for ci in ["true", "1", "Yes"] {
        let (out, text) = child(Some(ci));
        assert!(!out.status.success(), "CI={ci}: the test fails:\n{text}");
        assert!(
            text.contains(&format!("probe_gpu_test: CI={ci} requires a GPU adapter")),
            "CI={ci}: the failure says why:\n{text}"
        );
        assert!(!text.contains("SKIPPED"), "CI={ci}: no skip:\n{text}");
    }
}

/// Every test whose body opens with `if !gpu_available(` (or `if
/// gpu_available(`) is GPU-only: where
/// no Vulkan driver is installed it must also be marked ignored, so that
/// `cargo test` lists it as ignored rather than passed.
#[test]
fn every_gpu_only_test_is_ignored_without_a_driver() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    files.sort();
    let mut gpu_only = 0;
    let mut missing = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(name) = line
                .trim()
                .strip_prefix("fn ")
                .and_then(|r| r.strip_suffix("() {"))
            else {
                continue;
            };
            // The body's first statement, past any comment.
            let body = lines[i + 1..]
                .iter()
                .map(|l| l.trim())
                .find(|l| !l.starts_with("//"))
                .unwrap_or("");
            if !body.starts_with("if !gpu_available(") && !body.starts_with("if gpu_available(") {
                continue;
            }
            // The attributes above the function, up to the previous item.
            let attrs = lines[..i]
                .iter()
                .rev()
                .take_while(|l| {
                    let l = l.trim();
                    !l.is_empty() && !l.starts_with('}') && !l.starts_with("//")
                })
                .copied()
                .collect::<Vec<_>>()
                .join("\n");
            if !attrs.contains("#[test]") {
                continue;
            }
            gpu_only += 1;
            if !attrs.contains("vitrum_no_gpu") {
                let file = path.file_name().unwrap().to_string_lossy().into_owned();
                missing.push(format!("{file}:{}: {name}", i + 1));
            }
        }
    }
    assert!(
        gpu_only > 20,
        "the scan finds the GPU-only tests: {gpu_only}"
    );
    assert!(
        missing.is_empty(),
        "GPU-only tests without `#[cfg_attr(vitrum_no_gpu, ignore = ...)]`:\n{}",
        missing.join("\n")
    );
}
