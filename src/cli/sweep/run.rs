//! Running a sweep: every point on every backend (the GPU first), the
//! POV-Ray peer where asked, then one CPU reference per distinct reference
//! setting and each point's error against it.

use std::path::PathBuf;

use vitrum::cpu;
use vitrum::image::{Image, difference};
use vitrum::scene::ShadowMode;
use vitrum::{Error, Scene, gpu};
use vitrum::{RayCounts, Render};

use super::{Backend, Report, Row, Setting, Sweep, povray, scene_at, settings};
use crate::cli::common::{progress_bar, setting};

/// POV-Ray's adc_bailout in the peer scene (our default cutoff).
const POV_CUTOFF: f64 = 0.001;

/// What to sweep and how.
pub struct Plan<'a> {
    pub sweep: Sweep,
    pub scene: &'a Scene,
    pub scene_name: String,
    pub backends: Vec<Backend>,
    pub runs: usize,
    pub max_depth: u32,
    pub povray: Option<PathBuf>,
    pub adapter: Option<&'a str>,
    pub tile: u32,
    pub quiet: bool,
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Renders once to warm up and `runs` times timed: the warm-up's render
/// (image and ray counts; both tracers are deterministic) with the median
/// seconds of the timed runs.
pub fn measure(runs: usize, mut f: impl FnMut() -> Result<Render, Error>) -> Result<Render, Error> {
    let mut warm = f()?;
    let mut times = Vec::new();
    for _ in 0..runs.max(1) {
        times.push(f()?.seconds);
    }
    warm.seconds = median(times);
    Ok(warm)
}

/// A point measured, before its error is known.
struct Measured {
    backend: &'static str,
    /// Position in the sweep's grid, for the row order.
    index: usize,
    setting: Setting,
    seconds: f64,
    rays: u64,
    counts: Option<RayCounts>,
    image: Option<Image>,
}

fn label(backend: &str, s: &Setting) -> String {
    let lights = s.lights.map_or(String::new(), |n| format!(", {n} lights"));
    format!(
        "{backend} depth {}, {}, cutoff {}, {}x{}{lights}",
        s.depth,
        s.shadows.name(),
        s.cutoff,
        s.samples,
        s.samples
    )
}

fn from_render(backend: &'static str, index: usize, setting: Setting, r: Render) -> Measured {
    Measured {
        backend,
        index,
        setting,
        seconds: r.seconds,
        rays: r.rays.total(),
        counts: Some(r.rays),
        image: Some(r.image),
    }
}

/// Runs the plan and returns its report (the rows ordered backend by
/// backend, each in the grid's order).
pub fn run(plan: &Plan) -> Result<Report, Error> {
    let grid = settings(plan.sweep, plan.scene, plan.max_depth);
    let pov_depths = match &plan.povray {
        Some(_) if plan.sweep == Sweep::Depth => plan.max_depth + 1,
        Some(_) => {
            return Err(setting(
                "--povray",
                "POV-Ray rows come with --sweep depth only".into(),
            ));
        }
        None => 0,
    };
    let mut references: Vec<(Setting, Image)> = Vec::new();
    for s in &grid {
        if !references.iter().any(|(r, _)| *r == s.reference()) {
            references.push((s.reference(), Image::from_rgb8(0, 0, Vec::new())));
        }
    }
    let total = grid.len() * plan.backends.len() + pov_depths as usize + references.len();
    let bar = progress_bar(total as u64, plan.quiet);
    let step = |msg: String| {
        if let Some(b) = &bar {
            b.set_message(msg);
        }
    };
    let done = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };

    let mut measured = Vec::new();
    let mut adapter = None;
    // The GPU goes first: lavapipe's threads were measured up to 1.7x
    // slower after a rayon render in the same process.
    if plan.backends.contains(&Backend::Gpu) {
        for (i, s) in grid.iter().enumerate() {
            step(label("gpu", s));
            let options = gpu::GpuOptions {
                adapter: plan.adapter,
                tile: plan.tile,
                ..Default::default()
            };
            let renderer = gpu::GpuRenderer::new(&scene_at(plan.scene, s), &options)?;
            adapter.get_or_insert_with(|| renderer.adapter_name());
            let r = measure(plan.runs, || renderer.render(None))?;
            measured.push(from_render("gpu", i, *s, r));
            done();
        }
    }
    if plan.backends.contains(&Backend::Cpu) {
        for (i, s) in grid.iter().enumerate() {
            step(label("cpu", s));
            let scene = scene_at(plan.scene, s);
            let r = measure(plan.runs, || {
                cpu::render(&scene, &cpu::CpuOptions::default())
            })?;
            measured.push(from_render("cpu", i, *s, r));
            done();
        }
    }
    if let Some(script) = &plan.povray {
        let r = &plan.scene.render;
        for depth in 0..pov_depths {
            let setting = Setting {
                depth,
                shadows: ShadowMode::Realistic,
                cutoff: POV_CUTOFF,
                samples: r.samples,
                lights: None,
            };
            step(label("povray", &setting));
            let p = povray::run(script, (r.width, r.height), depth, r.samples, plan.runs)?;
            measured.push(Measured {
                backend: "povray",
                index: depth as usize,
                setting,
                seconds: p.seconds,
                rays: p.rays,
                counts: None,
                image: p.image,
            });
            done();
        }
    }
    for (s, image) in &mut references {
        step(label("reference", s));
        *image = cpu::render(&scene_at(plan.scene, s), &cpu::CpuOptions::default())?.image;
        done();
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    let rank = |backend: &str| {
        plan.backends
            .iter()
            .position(|b| b.name() == backend)
            .unwrap_or(plan.backends.len())
    };
    measured.sort_by_key(|m| (rank(m.backend), m.index));
    let rows = measured
        .into_iter()
        .map(|m| to_row(plan, &references, m))
        .collect::<Result<Vec<_>, _>>()?;
    let r = &plan.scene.render;
    Ok(Report {
        sweep: plan.sweep.name().into(),
        scene: plan.scene_name.clone(),
        width: r.width,
        height: r.height,
        runs: plan.runs.max(1),
        cpu_threads: rayon::current_num_threads(),
        gpu_adapter: adapter,
        reference: format!(
            "cpu f64, depth {}, cutoff 0, same size, samples, shadows and lights; compared as stored, {} encoding",
            super::REFERENCE_DEPTH,
            match r.encoding {
                vitrum::scene::Encoding::Linear => "linear",
                vitrum::scene::Encoding::Srgb => "sRGB",
            }
        ),
        rows,
    })
}

fn to_row(plan: &Plan, references: &[(Setting, Image)], m: Measured) -> Result<Row, Error> {
    let s = m.setting;
    let reference = references.iter().find(|(r, _)| *r == s.reference());
    // POV-Ray's picture is compared only where it has the reference's size.
    let d = match (reference, &m.image) {
        (Some((_, a)), Some(b)) if a.width == b.width && a.height == b.height => {
            Some(difference(a, b)?)
        }
        _ => None,
    };
    let r = &plan.scene.render;
    Ok(Row {
        backend: m.backend.into(),
        depth: s.depth,
        shadows: s.shadows.name().into(),
        cutoff: s.cutoff,
        samples: s.samples,
        lights: s.lights.unwrap_or(plan.scene.lights.len()),
        width: r.width,
        height: r.height,
        runs: plan.runs.max(1),
        seconds: m.seconds,
        rays: m.rays,
        primary: m.counts.map(|c| c.primary),
        secondary: m.counts.map(|c| c.secondary),
        shadow: m.counts.map(|c| c.shadow),
        mrays_per_s: m.rays as f64 / m.seconds.max(1e-9) / 1e6,
        rmse: d.as_ref().map(|d| d.rmse),
        share_over_2: d.as_ref().map(|d| d.share_over(2)),
        max_abs: d.as_ref().map(|d| d.max_abs),
    })
}
