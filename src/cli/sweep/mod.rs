//! `vitrum bench --sweep`: a grid of settings timed on each backend, each
//! point's error against a high-quality CPU reference, written as CSV, JSON,
//! Markdown tables and an SVG plot.

mod plot;
pub mod povray;
mod run;
mod write;

use std::path::Path;

use serde::{Deserialize, Serialize};

use vitrum::scene::{Light, ShadowMode};
use vitrum::{Error, Scene};

pub use run::{Plan, measure, run};

/// Which study a sweep runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Sweep {
    /// depth 0..=max-depth x shadows none/solid/realistic x cutoff 0 and the scene's.
    Depth,
    /// 1..=8 lights spread around the scene's centre.
    Lights,
    /// samples 1..=4 x cutoff 0, 1e-4, 1e-3, 1e-2: error against time.
    Quality,
}

/// The tracers a sweep can time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    Cpu,
    Gpu,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

impl Sweep {
    pub fn name(self) -> &'static str {
        match self {
            Sweep::Depth => "depth",
            Sweep::Lights => "lights",
            Sweep::Quality => "quality",
        }
    }
}

/// The settings of one sweep point (the rest comes from the scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    pub depth: u32,
    pub shadows: ShadowMode,
    pub cutoff: f64,
    pub samples: u32,
    /// `Some(n)`: n lights around the scene (see [`lights_around`]); `None`:
    /// the scene's own.
    pub lights: Option<usize>,
}

/// The reference a point is measured against: depth 16, cutoff 0, and the
/// point's size, samples, shadows and lights.
pub const REFERENCE_DEPTH: u32 = vitrum::scene::MAX_DEPTH;

impl Setting {
    fn reference(self) -> Setting {
        Setting {
            depth: REFERENCE_DEPTH,
            cutoff: 0.0,
            ..self
        }
    }
}

/// The sweep's grid, in the order the rows are written.
pub fn settings(sweep: Sweep, base: &Scene, max_depth: u32) -> Vec<Setting> {
    let r = &base.render;
    let here = Setting {
        depth: r.max_depth,
        shadows: r.shadows,
        cutoff: r.cutoff,
        samples: r.samples,
        lights: None,
    };
    match sweep {
        Sweep::Depth => {
            let mut cutoffs = vec![0.0];
            if r.cutoff > 0.0 {
                cutoffs.push(r.cutoff);
            }
            let mut out = Vec::new();
            for cutoff in cutoffs {
                for shadows in [ShadowMode::None, ShadowMode::Solid, ShadowMode::Realistic] {
                    for depth in 0..=max_depth {
                        out.push(Setting {
                            depth,
                            shadows,
                            cutoff,
                            ..here
                        });
                    }
                }
            }
            out
        }
        Sweep::Lights => (1..=8)
            .map(|n| Setting {
                lights: Some(n),
                ..here
            })
            .collect(),
        Sweep::Quality => {
            let mut out = Vec::new();
            for samples in 1..=4 {
                for cutoff in [0.0, 1e-4, 1e-3, 1e-2] {
                    out.push(Setting {
                        samples,
                        cutoff,
                        ..here
                    });
                }
            }
            out
        }
    }
}

/// `n` lights on the circle the scene's first light makes around the
/// camera's target (same height and distance, evenly spaced in azimuth),
/// each with 1/n of the scene's total intensity so the picture keeps its
/// brightness and only the cost changes.
pub fn lights_around(scene: &Scene, n: usize) -> Vec<Light> {
    let centre = scene.camera.look_at;
    let first = scene
        .lights
        .first()
        .map_or(centre + glam::DVec3::new(4.0, -4.0, 6.0), |l| l.position);
    let total = scene
        .lights
        .iter()
        .map(|l| l.intensity)
        .sum::<glam::DVec3>()
        .max(glam::DVec3::splat(1e-3));
    let rel = first - centre;
    let radius = rel.truncate().length().max(1e-3);
    let start = rel.y.atan2(rel.x);
    (0..n)
        .map(|i| {
            let a = start + std::f64::consts::TAU * i as f64 / n as f64;
            Light {
                position: centre + glam::DVec3::new(radius * a.cos(), radius * a.sin(), rel.z),
                intensity: total / n as f64,
            }
        })
        .collect()
}

/// The scene at one sweep point.
pub fn scene_at(base: &Scene, s: &Setting) -> Scene {
    let mut scene = base.clone();
    let r = &mut scene.render;
    r.max_depth = s.depth;
    r.shadows = s.shadows;
    r.cutoff = s.cutoff;
    r.samples = s.samples;
    if let Some(n) = s.lights {
        scene.lights = lights_around(base, n);
    }
    scene
}

/// One measured point, as the CSV and JSON carry it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// cpu, gpu or povray.
    pub backend: String,
    pub depth: u32,
    pub shadows: String,
    pub cutoff: f64,
    /// n of the n x n grid per pixel.
    pub samples: u32,
    pub lights: usize,
    pub width: u32,
    pub height: u32,
    /// Timed runs behind the median (after one warm-up).
    pub runs: usize,
    /// Median render seconds (POV-Ray: its trace time).
    pub seconds: f64,
    /// Rays traced: primary + secondary + shadow (POV-Ray: its "Rays",
    /// which leaves shadow rays out).
    pub rays: u64,
    pub primary: Option<u64>,
    pub secondary: Option<u64>,
    pub shadow: Option<u64>,
    pub mrays_per_s: f64,
    /// Error against the reference, in [0, 1] units.
    pub rmse: Option<f64>,
    /// Share of pixels with some channel off by more than 2/255.
    pub share_over_2: Option<f64>,
    pub max_abs: Option<u8>,
}

/// What the JSON file holds: the rows and what they were measured on.
#[derive(Debug, Serialize, Deserialize)]
pub struct Report {
    pub sweep: String,
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub runs: usize,
    pub cpu_threads: usize,
    pub gpu_adapter: Option<String>,
    pub reference: String,
    pub rows: Vec<Row>,
}

/// Writes `<sweep>.csv`, `.json`, `.md` and `.svg` into `dir`; returns their paths.
pub fn write_all(dir: &Path, sweep: Sweep, report: &Report) -> Result<Vec<String>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Output {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let name = sweep.name();
    let files = [
        (format!("{name}.csv"), write::csv(&report.rows)),
        (format!("{name}.json"), write::json(report)),
        (format!("{name}.md"), write::markdown(sweep, report)),
        (format!("{name}.svg"), plot::svg(sweep, report)?),
    ];
    let mut out = Vec::new();
    for (file, text) in files {
        let path = dir.join(&file);
        vitrum::io::write_file(&path, text)?;
        out.push(path.display().to_string());
    }
    Ok(out)
}

/// The sub-study a row belongs to: one table (and plot panel) each.
pub fn group(sweep: Sweep, row: &Row) -> String {
    match sweep {
        Sweep::Depth => format!("cutoff {}", row.cutoff),
        Sweep::Lights | Sweep::Quality => String::new(),
    }
}

/// The line a row belongs to within its group.
pub fn series(sweep: Sweep, row: &Row) -> String {
    match sweep {
        Sweep::Depth => format!("{} {}", row.backend, row.shadows),
        Sweep::Lights | Sweep::Quality => row.backend.clone(),
    }
}

/// The swept setting of a row, as a table's first column shows it.
pub fn x_label(sweep: Sweep, row: &Row) -> String {
    match sweep {
        Sweep::Depth => row.depth.to_string(),
        Sweep::Lights => row.lights.to_string(),
        Sweep::Quality => format!("{}x{}, cutoff {}", row.samples, row.samples, row.cutoff),
    }
}

/// Distinct values in first-seen order.
pub fn distinct<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for i in items {
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}
