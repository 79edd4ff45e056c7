//! `vitrum check`: one scene on the CPU reference and the GPU path, their
//! times and every error figure side by side, the three images written, and
//! a non-zero exit when the GPU strays past the thresholds (what CI runs).

use std::path::{Path, PathBuf};

use clap::Args;

use super::common::{
    GpuAndProgress, Overrides, apply_overrides, check_gpu_tile, limit, load_scene, progress_bar,
};
use vitrum::Render;
use vitrum::cpu;
use vitrum::image::{
    BAD_LEVELS, Difference, Formats, Image, Thresholds, check_output, difference, heat_map,
    refuse_overwrite,
};
use vitrum::{Error, gpu};

#[derive(Args)]
pub struct CheckArgs {
    /// Scene file (TOML, or glTF .gltf/.glb); default the built-in glass scene.
    pub file: Option<PathBuf>,
    /// Built-in scene to check (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Folder for cpu.png, gpu.png and diff.png.
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
    /// Fail when more than this percentage (0..=100) of pixels is off by
    /// more than 1/255 in some channel (as in `compare`).
    #[arg(long, value_name = "PERCENT", default_value_t = 0.5)]
    pub max_bad: f64,
    /// diff.png's white point in 8-bit levels, 1..=255: an error of this
    /// much or more is white, so the default 4 amplifies errors 64x.
    #[arg(long, value_name = "LEVELS", default_value_t = DIFF_SCALE,
          value_parser = clap::value_parser!(u8).range(1..))]
    pub diff_scale: u8,
    /// Largest per-channel difference allowed, in 8-bit levels.
    #[arg(long)]
    pub max_abs: Option<u8>,
    /// Largest mean FLIP error allowed (0 to 1).
    #[arg(long)]
    pub max_flip: Option<f64>,
    /// Largest 99th-percentile FLIP error allowed (0 to 1).
    #[arg(long)]
    pub max_flip_p99: Option<f64>,
    #[command(flatten)]
    pub gpu: GpuAndProgress,
    /// For testing the comparator only: move the GPU image's top-left
    /// quarter-by-quarter block by 8 levels, so the check must fail.
    #[arg(long, hide_short_help = true)]
    pub perturb_gpu: bool,
}

/// Moves the top-left quarter-by-quarter block of `image` by 8 levels on
/// every channel (down where that cannot clip, up elsewhere), so exactly
/// that block differs by 8 whatever the picture: 1/16 of the pixels.
fn perturb(image: &mut Image) {
    let (bw, bh) = (image.width.div_ceil(4), image.height.div_ceil(4));
    for y in 0..bh as usize {
        for x in 0..bw as usize {
            let at = (y * image.width as usize + x) * 3;
            for v in &mut image.rgb8[at..at + 3] {
                *v = if *v >= 8 { *v - 8 } else { *v + 8 };
            }
        }
    }
}

/// diff.png's default white point: a one-level difference shows as red.
const DIFF_SCALE: u8 = 4;

/// The thresholds the difference breaks, one phrase each. A bad pixel is
/// off by more than [`BAD_LEVELS`], as `compare` counts it.
fn failures(a: &CheckArgs, d: &Difference) -> Vec<String> {
    let limits = Thresholds {
        max_flip_mean: a.max_flip,
        max_flip_p99: a.max_flip_p99,
        max_bad_share: Some(a.max_bad / 100.0),
        allow_non_finite: false,
    };
    let mut out: Vec<String> = limits.check(d).iter().map(ToString::to_string).collect();
    if let Some(max) = a.max_abs.filter(|&m| d.max_abs > m) {
        out.push(format!("max abs error {} (--max-abs {max})", d.max_abs));
    }
    out
}

fn print_side_by_side(
    cpu_name: &str,
    gpu_name: &str,
    cpu: &Render,
    gpu: &Render,
) -> Result<(), Error> {
    let rows: [(&str, String, String); 4] = [
        (
            "setup s",
            format!("{:.3}", cpu.setup_seconds),
            format!("{:.3}", gpu.setup_seconds),
        ),
        (
            "seconds",
            format!("{:.3}", cpu.seconds),
            format!("{:.3}", gpu.seconds),
        ),
        (
            "rays",
            cpu.rays.total().to_string(),
            gpu.rays.total().to_string(),
        ),
        (
            "Mrays/s",
            format!("{:.2}", cpu.mrays_per_second()),
            format!("{:.2}", gpu.mrays_per_second()),
        ),
    ];
    let w = cpu_name.len().max(12);
    outln!("{:<10} {cpu_name:>w$}  {gpu_name}", "")?;
    for (k, c, g) in rows {
        outln!("{k:<10} {c:>w$}  {g}")?;
    }
    Ok(())
}

/// Every error figure a line, with the limit it is held to where there is one.
fn print_errors(a: &CheckArgs, d: &Difference) -> Result<(), Error> {
    let pct = |v: f64| format!("{:.4}%", 100.0 * v);
    let psnr = if d.psnr.is_finite() {
        format!("{:.2} dB", d.psnr)
    } else {
        "inf (identical)".into()
    };
    let lines = [
        ("rmse", format!("{:.6}", d.rmse), None),
        ("psnr", psnr, None),
        (
            "max abs error",
            format!("{}/255", d.max_abs),
            a.max_abs.map(|m| format!("{m}/255")),
        ),
        (
            "pixels > 1/255",
            pct(d.share_over(BAD_LEVELS)),
            Some(format!("{:.4}%", a.max_bad)),
        ),
        ("pixels > 2/255", pct(d.share_over(2)), None),
        ("pixels > 4/255", pct(d.share_over(4)), None),
        (
            "flip mean",
            format!("{:.6}", d.flip_mean),
            a.max_flip.map(|m| m.to_string()),
        ),
        (
            "flip p99",
            format!("{:.6}", d.flip_p99),
            a.max_flip_p99.map(|m| m.to_string()),
        ),
        (
            "non-finite pixels",
            d.non_finite.to_string(),
            Some("0".into()),
        ),
    ];
    for (k, v, limit) in lines {
        match limit {
            Some(l) => outln!("{k:<18} {v:<16} (limit {l})")?,
            None => outln!("{k:<18} {v}")?,
        }
    }
    Ok(())
}

pub fn run(a: &CheckArgs) -> Result<(), Error> {
    let (mut scene, name) = load_scene(&a.file, &a.scene)?;
    apply_overrides(&mut scene, &a.overrides)?;
    check_gpu_tile(a.gpu.gpu_tile)?;
    limit("--max-bad", Some(a.max_bad), 100.0)?;
    limit("--max-flip", a.max_flip, 1.0)?;
    limit("--max-flip-p99", a.max_flip_p99, 1.0)?;
    if a.out_dir.exists() && !a.out_dir.is_dir() {
        return Err(Error::Output {
            path: a.out_dir.clone(),
            message: "it is a file, not a folder: --out-dir names the folder that cpu.png, \
                      gpu.png and diff.png go in"
                .into(),
        });
    }
    std::fs::create_dir_all(&a.out_dir).map_err(|e| Error::Output {
        path: a.out_dir.clone(),
        message: e.to_string(),
    })?;
    // The three images are checked before the two renders, not after.
    let paths = ["cpu.png", "gpu.png", "diff.png"].map(|f| a.out_dir.join(f));
    let inputs: Vec<&Path> = a
        .file
        .iter()
        .map(PathBuf::as_path)
        .chain(scene.input_files())
        .collect();
    for path in &paths {
        check_output(path, Formats::Image)?;
        refuse_overwrite(path, inputs.iter().copied())?;
    }
    let r = &scene.render;
    outln!(
        "{name}: {}x{}, depth {}, {} sample(s)/px, shadows {}, cutoff {}",
        r.width,
        r.height,
        r.max_depth,
        r.samples * r.samples,
        r.shadows.name(),
        r.cutoff
    )?;
    if let Some(u) = gpu::unresolved(&scene) {
        note!("note: {u}; expect the GPU image to differ");
    }

    let bar = progress_bar(2 * u64::from(r.width) * u64::from(r.height), a.gpu.quiet);
    let tick = |t: vitrum::Tick| {
        if let Some(b) = &bar {
            b.inc(t.pixels);
        }
    };
    // The GPU goes first: lavapipe's threads run slower after a rayon render
    // in the same process (see `vitrum bench`).
    if let Some(b) = &bar {
        b.set_message("gpu");
    }
    let options = gpu::GpuOptions {
        adapter: a.gpu.adapter.as_deref(),
        tile: a.gpu.gpu_tile.unwrap_or(0),
        ..Default::default()
    };
    // Set-up compiles the pipeline (lavapipe does it on the first
    // dispatch), so the render is timed warm.
    let renderer = gpu::GpuRenderer::new(&scene, &options)?;
    let mut gpu = renderer.render(Some(&tick))?;
    if a.perturb_gpu {
        perturb(&mut gpu.image);
    }
    if let Some(b) = &bar {
        b.set_message("cpu");
    }
    let cpu_options = cpu::CpuOptions {
        progress: Some(&tick),
        ..Default::default()
    };
    let cpu = cpu::render(&scene, &cpu_options)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    let d = difference(&cpu.image, &gpu.image)?;
    let cpu_name = format!("cpu (f64, {} threads)", rayon::current_num_threads());
    let gpu_name = format!("gpu ({})", renderer.adapter_name());
    print_side_by_side(&cpu_name, &gpu_name, &cpu, &gpu)?;
    print_errors(a, &d)?;
    outln!(
        "{:<18} both {}, compared as stored",
        "colour space",
        match scene.render.encoding {
            vitrum::scene::Encoding::Linear => "linear",
            vitrum::scene::Encoding::Srgb => "sRGB",
        }
    )?;

    cpu.image.save_encoded(&paths[0], scene.render.encoding)?;
    gpu.image.save_encoded(&paths[1], scene.render.encoding)?;
    heat_map(&cpu.image, &gpu.image, a.diff_scale)?.save(&paths[2])?;
    outln!(
        "wrote {}, {}, {} (diff: largest channel error per pixel, white at {}/255 or more: amplified {:.0}x)",
        paths[0].display(),
        paths[1].display(),
        paths[2].display(),
        a.diff_scale,
        255.0 / f64::from(a.diff_scale)
    )?;

    let broken = failures(a, &d);
    if broken.is_empty() {
        outln!("ok: the GPU matches the CPU reference within the thresholds")?;
        return Ok(());
    }
    Err(Error::Threshold(format!(
        "the GPU differs from the CPU reference: {}",
        broken.join("; ")
    )))
}
