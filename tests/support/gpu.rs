//! Helpers shared by the GPU tests: a visible skip where no adapter exists
//! (a failure when CI requires the GPU), GPU and CPU renders, and the
//! CPU-vs-GPU comparison that leaves PNGs under `target/` when it fails.

use std::path::PathBuf;

use vitrum::Scene;
use vitrum::cpu::{self, CpuOptions};
use vitrum::gpu::{self, GpuOptions};
use vitrum::image::{Image, difference, heat_map};
use vitrum::{RayCounts, Render};

/// Whether the value of the `CI` variable says that CI is running: the
/// library's rule (`vitrum::gpu::ci_requires_gpu`), which build.rs and the
/// library's own GPU tests apply too.
pub fn ci_requires_gpu(value: Option<&str>) -> bool {
    gpu::ci_requires_gpu(value)
}

/// Whether a GPU adapter exists. Without one, panics when CI is running
/// (`ci_requires_gpu`: CI must exercise the GPU path) and otherwise prints a
/// SKIPPED line that the test harness does not capture. (GPU-only tests are
/// also marked ignored by `cfg(vitrum_no_gpu)` where the machine has no
/// Vulkan driver: build.rs.) `tests/gpu_skip.rs` checks both outcomes in a
/// child process with the Vulkan driver hidden.
pub fn gpu_available(test: &str) -> bool {
    if !gpu::adapters().is_empty() {
        return true;
    }
    let ci = std::env::var_os("CI").map(|v| v.to_string_lossy().into_owned());
    if ci_requires_gpu(ci.as_deref()) {
        panic!(
            "{test}: CI={} requires a GPU adapter: {}",
            ci.unwrap_or_default(),
            gpu::NO_ADAPTER_HELP
        );
    }
    // Straight to the stderr handle, past the test harness's capture, so the
    // skip shows in `cargo test`'s output even though the test passes.
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED (GPU part): {test}: no GPU adapter ({})",
        gpu::NO_ADAPTER_HELP
    );
    false
}

/// A built-in scene at `width` x `height`.
pub fn builtin(name: &str, width: u32, height: u32) -> Scene {
    let mut s = vitrum::scene::builtin(name)
        .unwrap_or_else(|| panic!("no built-in scene {name:?}"))
        .load()
        .unwrap_or_else(|e| panic!("built-in scene {name:?} is invalid: {e}"));
    s.render.width = width;
    s.render.height = height;
    s
}

/// A GPU render (default options) of a scene the GPU's f32 is trusted with:
/// the comparisons built on it also check that `gpu::unresolved` does not
/// flag a scene the GPU renders like the CPU.
pub fn gpu_render(scene: &Scene, tile: u32) -> Render {
    if let Some(u) = gpu::unresolved(scene) {
        panic!("a GPU test scene the precision check flags: {u}");
    }
    let options = GpuOptions {
        adapter: None,
        tile,
        ..Default::default()
    };
    gpu::render(scene, &options).unwrap_or_else(|e| panic!("GPU render failed: {e}"))
}

pub fn cpu_render(scene: &Scene) -> Render {
    cpu::render(scene, &CpuOptions::default()).unwrap_or_else(|e| panic!("CPU render failed: {e}"))
}

/// Where a failing comparison leaves its images.
fn out_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/gpu-accuracy")
}

fn save(image: &Image, path: &PathBuf) {
    image
        .save(path)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

/// Largest share of pixels allowed to differ by more than 2/255 on some
/// channel: f32 against f64 moves smooth shading by a level at most, so only
/// the few pixels where the two pick different surfaces may differ more.
pub const SHARE_OVER_2: f64 = 0.005;

/// Relative difference of two counts, against the larger.
fn relative(a: u64, b: u64) -> f64 {
    a.abs_diff(b) as f64 / a.max(b).max(1) as f64
}

/// Checks the ray counts of the two backends: primary rays follow from the
/// image size and sample count alone, so they are equal; secondary and
/// shadow rays depend on which surface each ray hits and on path weights
/// near the cutoff, which f32 and f64 decide differently on a few pixels,
/// so they may differ by `rel` (a share of the larger count).
pub fn assert_rays_close(name: &str, cpu: &RayCounts, gpu: &RayCounts, rel: f64) {
    eprintln!(
        "{name}: rays cpu {cpu:?}, gpu {gpu:?} (secondary off by {:.3}%, shadow by {:.3}%)",
        100.0 * relative(cpu.secondary, gpu.secondary),
        100.0 * relative(cpu.shadow, gpu.shadow)
    );
    assert_eq!(gpu.primary, cpu.primary, "{name}: primary ray counts");
    assert!(
        relative(cpu.secondary, gpu.secondary) <= rel,
        "{name}: secondary rays differ by more than {}%: cpu {}, gpu {}",
        100.0 * rel,
        cpu.secondary,
        gpu.secondary
    );
    assert!(
        relative(cpu.shadow, gpu.shadow) <= rel,
        "{name}: shadow rays differ by more than {}%: cpu {}, gpu {}",
        100.0 * rel,
        cpu.shadow,
        gpu.shadow
    );
}

/// Renders `scene` on both backends and asserts that at most 0.5% of the
/// pixels differ by more than 2/255 on some channel and that no channel
/// differs by more than `max_bound` levels; prints the measured figures.
/// On failure writes `target/gpu-accuracy/<name>-{cpu,gpu,diff}.png` and
/// prints their paths. Returns both renders for further checks.
///
/// A scene with a mesh is rendered on the GPU a second time through the
/// ray-query path (where the adapter offers ray queries; CI's lavapipe
/// must), held to the same bounds: it runs the same triangle test.
pub fn compare(name: &str, scene: &Scene, max_bound: u8) -> (Render, Render) {
    let cpu = cpu_render(scene);
    let gpu = gpu_render(scene, 0);
    check_against(name, scene, &cpu, &gpu, max_bound);
    if has_mesh(scene) && ray_queries_required(name) {
        let options = GpuOptions {
            accel: vitrum::accel::Accel::RayQuery,
            ..Default::default()
        };
        let rq = gpu_render_with(scene, &options);
        check_against(&format!("{name}-rayquery"), scene, &cpu, &rq, max_bound);
    }
    (cpu, gpu)
}

/// Whether the scene has a mesh (what the ray-query path takes).
pub fn has_mesh(scene: &Scene) -> bool {
    scene.has_mesh()
}

/// Whether the first adapter offers ray queries; where it does not, panics
/// when CI is running (CI's Mesa 25 lavapipe offers them) and otherwise
/// prints a SKIPPED line.
pub fn ray_queries_required(test: &str) -> bool {
    let offered = gpu::summaries().first().is_some_and(|a| a.ray_query);
    if offered {
        return true;
    }
    let ci = std::env::var_os("CI").map(|v| v.to_string_lossy().into_owned());
    if ci_requires_gpu(ci.as_deref()) {
        panic!("{test}: CI requires an adapter with ray queries (Mesa 25's lavapipe offers them)");
    }
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED (ray-query part): {test}: the adapter offers no ray queries"
    );
    false
}

/// The bounds of [`compare`] on one GPU render against the CPU's.
fn check_against(name: &str, scene: &Scene, cpu: &Render, gpu: &Render, max_bound: u8) {
    let d = difference(&cpu.image, &gpu.image).expect("both renders have the scene's size");
    eprintln!(
        "{name}: {}x{}: {:.3}% of pixels over 2/255 (bound {:.1}%), {:.3}% over 1/255, max {} (bound {max_bound}), psnr {:.1} dB; cpu {:.2} s, gpu {:.2} s",
        scene.render.width,
        scene.render.height,
        100.0 * d.share_over(2),
        100.0 * SHARE_OVER_2,
        100.0 * d.share_over(1),
        d.max_abs,
        d.psnr,
        cpu.seconds,
        gpu.seconds,
    );
    let ok = d.share_over(2) <= SHARE_OVER_2 && d.max_abs <= max_bound;
    if !ok {
        let dir = out_dir();
        std::fs::create_dir_all(&dir)
            .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
        let paths = ["cpu", "gpu", "diff"].map(|k| dir.join(format!("{name}-{k}.png")));
        save(&cpu.image, &paths[0]);
        save(&gpu.image, &paths[1]);
        save(
            &heat_map(&cpu.image, &gpu.image, 32).expect("same size"),
            &paths[2],
        );
        for p in &paths {
            eprintln!("{name}: wrote {}", p.display());
        }
        panic!(
            "{name}: GPU differs from CPU: {:.3}% of pixels over 2/255 (allowed {:.1}%), max {} (allowed {max_bound}); images in {}",
            100.0 * d.share_over(2),
            100.0 * SHARE_OVER_2,
            d.max_abs,
            dir.display()
        );
    }
}

/// A GPU render with explicit options (`adapter` and `progress` unset).
pub fn gpu_render_with(scene: &Scene, options: &GpuOptions) -> Render {
    gpu::render(scene, options).unwrap_or_else(|e| panic!("GPU render failed: {e}"))
}
