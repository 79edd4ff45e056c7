//! `vitrum bench`: the same scene on the CPU reference, the GPU path and
//! (optionally) POV-Ray, side by side in one run, medians of k runs; or,
//! with `--sweep`, a study over a grid of settings (see `sweep`).

use std::path::PathBuf;

use clap::Args;

use super::common::{GpuAndProgress, Overrides, apply_overrides, load_scene};
use super::sweep::{self, Backend, Sweep, measure, povray};
use vitrum::{Error, cpu, gpu};

// The overrides are `render`'s, with bench's own defaults for the size and
// depth (an 800x800 image at depth 8 unless asked otherwise), shown in the
// help as before.
#[derive(Args)]
#[command(
    mut_arg("width", |a| a.default_value("800")),
    mut_arg("height", |a| a.default_value("800")),
    mut_arg("depth", |a| a.default_value("8"))
)]
pub struct BenchArgs {
    /// Scene file (TOML, or glTF .gltf/.glb); default the built-in glass scene.
    pub file: Option<PathBuf>,
    /// Built-in scene to time (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Timed runs per backend (after one warm-up run); the median is reported.
    #[arg(short, long, default_value_t = 3)]
    pub runs: usize,
    /// Skip the CPU reference.
    #[arg(long)]
    pub no_cpu: bool,
    /// Skip the GPU path.
    #[arg(long)]
    pub no_gpu: bool,
    /// Also time the specialised shader without the scene's unrolled lists
    /// (loops over storage buffers) and the generic (everything enabled) one.
    #[arg(long)]
    pub generic: bool,
    /// POV-Ray peer runner (benches/peers/povray/run.sh, which renders its
    /// own glass scene): timed in the same run; with --sweep depth, a row per depth.
    #[arg(long)]
    pub povray: Option<PathBuf>,
    /// Run a study instead: depth (0..=--max-depth x shadows none, solid,
    /// realistic x cutoff 0 and the scene's), lights (1..=8 around the
    /// scene) or quality (samples 1..=4 x cutoff 0, 1e-4, 1e-3, 1e-2). Each
    /// point's error is against a CPU render at depth 16, cutoff 0.
    #[arg(long, value_enum)]
    pub sweep: Option<Sweep>,
    /// Folder for the sweep's <sweep>.csv, .json, .md and .svg.
    #[arg(long, default_value = ".", requires = "sweep")]
    pub out: PathBuf,
    /// Backends a sweep times, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "cpu,gpu")]
    pub backends: Vec<Backend>,
    /// Rewrite a sweep's files from the JSON an earlier run wrote, without
    /// rendering (e.g. after changing the plots).
    #[arg(long, value_name = "SWEEP.json", requires = "sweep")]
    pub from_json: Option<PathBuf>,
    /// Deepest depth of the depth sweep.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(0..=16))]
    pub max_depth: u32,
    #[command(flatten)]
    pub gpu: GpuAndProgress,
}

struct Row {
    name: String,
    seconds: f64,
    rays: u64,
}

fn row(name: String, r: &vitrum::Render) -> Row {
    Row {
        name,
        seconds: r.seconds,
        rays: r.rays.total(),
    }
}

pub fn run(a: &BenchArgs) -> Result<(), Error> {
    let (mut scene, name) = load_scene(&a.file, &a.scene)?;
    apply_overrides(&mut scene, &a.overrides)?;
    if let Some(kind) = a.sweep {
        return run_sweep(a, kind, &scene, name);
    }
    let r = &scene.render;
    outln!(
        "{name}: {}x{}, depth {}, {} sample(s)/px, shadows {}, cutoff {}; median of {} runs after a warm-up",
        r.width,
        r.height,
        r.max_depth,
        r.samples * r.samples,
        r.shadows.name(),
        r.cutoff,
        a.runs
    )?;
    let mut rows = Vec::new();
    // The GPU goes first: after a rayon render, lavapipe's threads were
    // measured up to 1.7x slower in the same process.
    if !a.no_gpu {
        let variants: Vec<(&str, Option<gpu::Variant>, bool)> = if a.generic {
            vec![
                ("specialised", None, false),
                ("specialised, loops", None, true),
                ("generic", Some(gpu::Variant::generic()), false),
            ]
        } else {
            vec![("specialised", None, false)]
        };
        for (label, variant, loops) in variants {
            let options = gpu::GpuOptions {
                adapter: a.gpu.adapter.as_deref(),
                tile: a.gpu.gpu_tile.unwrap_or(0),
                variant,
                loops,
                ..Default::default()
            };
            let renderer = gpu::GpuRenderer::new(&scene, &options)?;
            if label == "specialised" {
                outln!(
                    "adapter {}, driver {}, tile {}",
                    renderer.adapter_name(),
                    renderer.driver(),
                    renderer.tile()
                )?;
            }
            let r = measure(a.runs, || renderer.render(None))?;
            rows.push(row(
                format!("gpu {label} ({})", renderer.adapter_name()),
                &r,
            ));
        }
    }
    if !a.no_cpu {
        let r = measure(a.runs, || cpu::render(&scene, &cpu::CpuOptions::default()))?;
        let name = format!(
            "cpu reference (f64, {} threads)",
            rayon::current_num_threads()
        );
        rows.push(row(name, &r));
    }
    if let Some(script) = &a.povray {
        // The peer's AA 0: one ray per pixel, as the side-by-side always ran it.
        let p = povray::run(script, (r.width, r.height), r.max_depth, 1, a.runs)?;
        rows.push(Row {
            name: "povray 3.7 (2 threads, trace time)".into(),
            seconds: p.seconds,
            rays: p.rays,
        });
    }
    let base = rows.first().map(|r| r.seconds).unwrap_or(1.0);
    outln!("| backend | seconds | rays | Mrays/s | speed vs first row |")?;
    outln!("|---|---:|---:|---:|---:|")?;
    for row in &rows {
        outln!(
            "| {} | {:.3} | {} | {:.2} | {:.2}x |",
            row.name,
            row.seconds,
            row.rays,
            row.rays as f64 / row.seconds / 1e6,
            base / row.seconds
        )?;
    }
    Ok(())
}

fn run_sweep(a: &BenchArgs, kind: Sweep, scene: &vitrum::Scene, name: String) -> Result<(), Error> {
    let plan = sweep::Plan {
        sweep: kind,
        scene,
        scene_name: name,
        backends: sweep::distinct(a.backends.iter().copied()),
        runs: a.runs.max(1),
        max_depth: a.max_depth,
        povray: a.povray.clone(),
        adapter: a.gpu.adapter.as_deref(),
        tile: a.gpu.gpu_tile.unwrap_or(0),
        quiet: a.gpu.quiet,
    };
    let report = match &a.from_json {
        Some(path) => read_report(path, kind)?,
        None => sweep::run(&plan)?,
    };
    for path in sweep::write_all(&a.out, kind, &report)? {
        outln!("wrote {path}")?;
    }
    Ok(())
}

fn read_report(path: &PathBuf, kind: Sweep) -> Result<sweep::Report, Error> {
    let fail = |message: String| Error::Input {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let report: sweep::Report = serde_json::from_str(&text).map_err(|e| fail(e.to_string()))?;
    if report.sweep != kind.name() {
        return Err(fail(format!(
            "it holds a {} sweep, not {}",
            report.sweep,
            kind.name()
        )));
    }
    Ok(report)
}
