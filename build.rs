//! Tells the tests whether this machine has a Vulkan driver at all: without
//! one, the GPU-only tests are marked ignored (`cfg(vitrum_no_gpu)`) so that
//! `cargo test` shows them as skipped, not passed. CI (`CI=true`) must run
//! them, so there they are never ignored and fail without an adapter.

use std::path::Path;

/// Where the Vulkan loader looks for driver manifests.
const ICD_DIRS: &[&str] = &[
    "/usr/share/vulkan/icd.d",
    "/usr/local/share/vulkan/icd.d",
    "/etc/vulkan/icd.d",
];

fn has_vulkan_driver() -> bool {
    if ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
    {
        return true;
    }
    // macOS and Windows reach their GPUs without these manifests.
    if !cfg!(target_os = "linux") {
        return true;
    }
    ICD_DIRS.iter().any(|d| {
        std::fs::read_dir(Path::new(d)).is_ok_and(|entries| {
            entries
                .flatten()
                .any(|e| e.path().extension().is_some_and(|x| x == "json"))
        })
    })
}

fn main() {
    println!("cargo::rustc-check-cfg=cfg(vitrum_no_gpu)");
    println!("cargo::rerun-if-env-changed=CI");
    println!("cargo::rerun-if-env-changed=VK_ICD_FILENAMES");
    println!("cargo::rerun-if-env-changed=VK_DRIVER_FILES");
    // A folder that does not exist yet makes cargo rerun this every build,
    // so installing a driver later is noticed.
    for d in ICD_DIRS {
        println!("cargo::rerun-if-changed={d}");
    }
    println!("cargo::rerun-if-changed=build.rs");
    // CI is running for any value but unset, empty, false, 0, no or off (any
    // case): the rule of `vitrum::gpu::ci_requires_gpu`, which a build
    // script cannot call.
    let ci = std::env::var("CI").is_ok_and(|v| {
        let v = v.trim();
        !v.is_empty()
            && !["false", "0", "no", "off"]
                .iter()
                .any(|f| v.eq_ignore_ascii_case(f))
    });
    if !ci && !has_vulkan_driver() {
        println!("cargo::rustc-cfg=vitrum_no_gpu");
    }
}
