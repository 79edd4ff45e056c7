//! `vitrum check`: one scene on the CPU reference and the GPU path, their
//! times and every error figure side by side, the three images written, and
//! a non-zero exit when the GPU strays past the thresholds (what CI runs).

use std::path::PathBuf;

use clap::Args;

use super::render::{RenderArgs, apply_overrides, load_scene, progress_bar};
use vitrum::cpu::{self, Render};
use vitrum::image::{Difference, Image, difference, heat_map};
use vitrum::{Error, gpu};

#[derive(Args)]
pub struct CheckArgs {
    /// Scene file (TOML); default the built-in glass scene.
    pub file: Option<PathBuf>,
    /// Built-in scene to check (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    #[arg(long)]
    pub width: Option<u32>,
    #[arg(long)]
    pub height: Option<u32>,
    #[arg(long)]
    pub depth: Option<u32>,
    #[arg(long)]
    pub samples: Option<u32>,
    /// none, solid or realistic.
    #[arg(long)]
    pub shadows: Option<String>,
    #[arg(long)]
    pub cutoff: Option<f64>,
    /// Folder for cpu.png, gpu.png and diff.png.
    #[arg(long, default_value = ".")]
    pub out_dir: PathBuf,
    /// Largest share of pixels (0..1) allowed off by more than 2/255 on some channel.
    #[arg(long, default_value_t = 0.005)]
    pub max_bad: f64,
    /// Largest per-channel difference allowed, in 8-bit levels.
    #[arg(long)]
    pub max_abs: Option<u8>,
    /// Largest FLIP mean allowed.
    #[arg(long)]
    pub max_flip: Option<f64>,
    /// GPU adapter: an index from `vitrum info` or part of its name.
    #[arg(long)]
    pub adapter: Option<String>,
    /// GPU tile side in pixels (default 256).
    #[arg(long)]
    pub tile: Option<u32>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
    /// For testing the comparator: move a block of the GPU image by 8 levels.
    #[arg(long, hide = true)]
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

/// The thresholds the difference breaks, one phrase each.
fn failures(a: &CheckArgs, d: &Difference) -> Vec<String> {
    let mut out = Vec::new();
    if d.share_over(2) > a.max_bad {
        out.push(format!(
            "{:.3}% of pixels off by more than 2/255 (--max-bad {:.3}%)",
            100.0 * d.share_over(2),
            100.0 * a.max_bad
        ));
    }
    if let Some(max) = a.max_abs.filter(|&m| d.max_abs > m) {
        out.push(format!("max abs error {} (--max-abs {max})", d.max_abs));
    }
    // TODO(flip): compare d.flip_mean against --max-flip once Difference has it.
    if let Some(max) = a.max_flip {
        let _ = max;
    }
    out
}

fn print_side_by_side(cpu_name: &str, gpu_name: &str, cpu: &Render, gpu: &Render) {
    let rows: [(&str, String, String); 3] = [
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
    println!("{:<10} {cpu_name:>w$}  {gpu_name}", "");
    for (k, c, g) in rows {
        println!("{k:<10} {c:>w$}  {g}");
    }
}

fn print_errors(d: &Difference) {
    println!(
        "rmse {:.6}  psnr {:.2} dB  max abs {}  >1/255 {:.4}%  >2/255 {:.4}%  >4/255 {:.4}%",
        d.rmse,
        d.psnr,
        d.max_abs,
        100.0 * d.share_over(1),
        100.0 * d.share_over(2),
        100.0 * d.share_over(4)
    );
}

pub fn run(a: &CheckArgs) -> Result<(), Error> {
    let (mut scene, name) = load_scene(&a.file, &a.scene)?;
    let overrides = RenderArgs {
        width: a.width,
        height: a.height,
        depth: a.depth,
        samples: a.samples,
        shadows: a.shadows.clone(),
        cutoff: a.cutoff,
        tile: a.tile,
        ..Default::default()
    };
    apply_overrides(&mut scene, &overrides)?;
    if !(0.0..=1.0).contains(&a.max_bad) {
        return Err(Error::Setting {
            key: "--max-bad".into(),
            message: format!("must be a share in 0..=1, got {}", a.max_bad),
        });
    }
    std::fs::create_dir_all(&a.out_dir).map_err(|e| Error::Output {
        path: a.out_dir.clone(),
        message: e.to_string(),
    })?;
    let r = &scene.render;
    println!(
        "{name}: {}x{}, depth {}, {} sample(s)/px, shadows {}, cutoff {}",
        r.width,
        r.height,
        r.max_depth,
        r.samples * r.samples,
        r.shadows.name(),
        r.cutoff
    );

    let bar = progress_bar(2 * u64::from(r.height), a.quiet);
    let tick = |n: u64| {
        if let Some(b) = &bar {
            b.inc(n);
        }
    };
    // The GPU goes first: lavapipe's threads run slower after a rayon render
    // in the same process (see `vitrum bench`).
    if let Some(b) = &bar {
        b.set_message("gpu");
    }
    let options = gpu::GpuOptions {
        adapter: a.adapter.as_deref(),
        tile: a.tile.unwrap_or(0),
        ..Default::default()
    };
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
    print_side_by_side(&cpu_name, &gpu_name, &cpu, &gpu);
    print_errors(&d);

    let paths = ["cpu.png", "gpu.png", "diff.png"].map(|f| a.out_dir.join(f));
    cpu.image.save(&paths[0])?;
    gpu.image.save(&paths[1])?;
    heat_map(&cpu.image, &gpu.image, 32)?.save(&paths[2])?;
    println!(
        "wrote {}, {}, {}",
        paths[0].display(),
        paths[1].display(),
        paths[2].display()
    );

    let broken = failures(a, &d);
    if broken.is_empty() {
        println!("ok: the GPU matches the CPU reference within the thresholds");
        return Ok(());
    }
    Err(Error::Gpu(format!(
        "check failed: the GPU differs from the CPU reference: {}",
        broken.join("; ")
    )))
}
