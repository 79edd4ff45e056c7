//! `vitrum bench`: the same scene on the CPU reference, the GPU path and
//! (optionally) POV-Ray, side by side in one run, medians of k runs.

use std::path::PathBuf;
use std::process::Command;

use clap::Args;

use super::render::{RenderArgs, apply_overrides, load_scene};
use vitrum::{Error, cpu, gpu};

#[derive(Args)]
pub struct BenchArgs {
    /// Scene file (TOML); default the built-in glass scene.
    pub file: Option<PathBuf>,
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    #[arg(long, default_value_t = 8)]
    pub depth: u32,
    #[arg(long)]
    pub samples: Option<u32>,
    #[arg(long)]
    pub shadows: Option<String>,
    #[arg(long)]
    pub cutoff: Option<f64>,
    /// Timed runs per backend (after one warm-up run); the median is reported.
    #[arg(short, long, default_value_t = 3)]
    pub runs: usize,
    /// Skip the CPU reference.
    #[arg(long)]
    pub no_cpu: bool,
    /// Skip the GPU path.
    #[arg(long)]
    pub no_gpu: bool,
    /// Also time the generic (everything enabled) shader against the specialised one.
    #[arg(long)]
    pub generic: bool,
    /// POV-Ray peer runner (benches/peers/povray/run.sh): timed in the same run.
    #[arg(long)]
    pub povray: Option<PathBuf>,
    #[arg(long)]
    pub adapter: Option<String>,
    /// GPU tile side in pixels (default 256).
    #[arg(long)]
    pub tile: Option<u32>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

struct Row {
    name: String,
    seconds: f64,
    rays: u64,
}

fn time_runs(runs: usize, mut f: impl FnMut() -> Result<cpu::Render, Error>) -> Result<Row, Error> {
    let warm = f()?;
    let mut times = Vec::new();
    for _ in 0..runs.max(1) {
        times.push(f()?.seconds);
    }
    Ok(Row {
        name: String::new(),
        seconds: median(times),
        rays: warm.rays.total(),
    })
}

fn povray(script: &PathBuf, w: u32, h: u32, depth: u32, runs: usize) -> Result<Row, Error> {
    let mut times = Vec::new();
    let mut rays = 0;
    for i in 0..=runs.max(1) {
        let out = Command::new(script)
            .args([
                w.to_string(),
                h.to_string(),
                (depth + 1).to_string(),
                "0".into(),
            ])
            .output()
            .map_err(|e| Error::Input {
                path: script.clone(),
                message: e.to_string(),
            })?;
        let text = String::from_utf8_lossy(&out.stdout);
        let field = |k: &str| {
            text.split_whitespace()
                .find_map(|f| f.strip_prefix(k))
                .and_then(|v| v.parse::<f64>().ok())
        };
        let (Some(t), Some(r)) = (field("trace_s="), field("rays=")) else {
            return Err(Error::Input {
                path: script.clone(),
                message: format!(
                    "no trace_s/rays in its output: {} {}",
                    text,
                    String::from_utf8_lossy(&out.stderr)
                ),
            });
        };
        if i > 0 {
            times.push(t);
        }
        rays = r as u64;
    }
    Ok(Row {
        name: "povray 3.7 (2 threads, trace time)".into(),
        seconds: median(times),
        rays,
    })
}

pub fn run(a: &BenchArgs) -> Result<(), Error> {
    let (mut scene, _) = load_scene(&a.file, &a.scene)?;
    let overrides = RenderArgs {
        width: Some(a.width),
        height: Some(a.height),
        depth: Some(a.depth),
        samples: a.samples,
        shadows: a.shadows.clone(),
        cutoff: a.cutoff,
        ..Default::default()
    };
    apply_overrides(&mut scene, &overrides)?;
    let r = &scene.render;
    println!(
        "scene {}x{}, depth {}, {} sample(s)/px, shadows {}, cutoff {}; median of {} runs after a warm-up",
        r.width,
        r.height,
        r.max_depth,
        r.samples * r.samples,
        r.shadows.name(),
        r.cutoff,
        a.runs
    );
    let mut rows = Vec::new();
    // The GPU goes first: after a rayon render, lavapipe's threads were
    // measured up to 1.7x slower in the same process.
    if !a.no_gpu {
        let variants: Vec<(&str, Option<gpu::Variant>)> = if a.generic {
            vec![
                ("specialised", None),
                ("generic", Some(gpu::Variant::generic())),
            ]
        } else {
            vec![("specialised", None)]
        };
        for (label, variant) in variants {
            let options = gpu::GpuOptions {
                adapter: a.adapter.as_deref(),
                tile: a.tile.unwrap_or(0),
                variant,
                ..Default::default()
            };
            let renderer = gpu::GpuRenderer::new(&scene, &options)?;
            let mut row = time_runs(a.runs, || renderer.render(None))?;
            row.name = format!("gpu {label} ({})", renderer.adapter_name());
            rows.push(row);
        }
    }
    if !a.no_cpu {
        let mut row = time_runs(a.runs, || cpu::render(&scene, &cpu::CpuOptions::default()))?;
        row.name = format!(
            "cpu reference (f64, {} threads)",
            rayon::current_num_threads()
        );
        rows.push(row);
    }
    if let Some(script) = &a.povray {
        rows.push(povray(script, r.width, r.height, r.max_depth, a.runs)?);
    }
    let base = rows.first().map(|r| r.seconds).unwrap_or(1.0);
    println!("| backend | seconds | rays | Mrays/s | speed vs first row |");
    println!("|---|---:|---:|---:|---:|");
    for row in &rows {
        println!(
            "| {} | {:.3} | {} | {:.2} | {:.2}x |",
            row.name,
            row.seconds,
            row.rays,
            row.rays as f64 / row.seconds / 1e6,
            base / row.seconds
        );
    }
    Ok(())
}
