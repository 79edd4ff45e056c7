//! `vitrum render`: load, override, trace, write atomically, report.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use vitrum::scene::{MAX_DEPTH, MAX_SAMPLES, MAX_SIZE, ShadowMode, builtin};
use vitrum::{Error, Scene, cpu, gpu, image};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    #[default]
    Auto,
    Gpu,
    Cpu,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Heatmap {
    Rays,
    Depth,
}

/// The scene's render settings a command line may override.
#[derive(Args, Clone, Default)]
pub struct Overrides {
    #[arg(long)]
    pub width: Option<u32>,
    #[arg(long)]
    pub height: Option<u32>,
    /// Secondary-ray generations (render.max_depth).
    #[arg(long)]
    pub depth: Option<u32>,
    /// n for an n x n supersampling grid per pixel.
    #[arg(long)]
    pub samples: Option<u32>,
    /// none, solid or realistic.
    #[arg(long)]
    pub shadows: Option<String>,
    /// Skip secondary rays whose path weight is below this.
    #[arg(long)]
    pub cutoff: Option<f64>,
}

#[derive(Args, Default)]
pub struct RenderArgs {
    /// Scene file (TOML). Without it, the built-in scene named by --scene.
    pub file: Option<PathBuf>,
    /// Built-in scene to render (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    /// Output image; the extension picks the format (png, bmp, ppm, tga, jpg).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Quick look: quarter size, depth 1, no shadows (explicit flags still win).
    #[arg(long)]
    pub preview: bool,
    /// CPU worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// auto (GPU if an adapter exists and the scene is within its f32
    /// precision, else CPU), gpu or cpu.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
    /// GPU adapter: an index from `vitrum info` or part of its name.
    #[arg(long)]
    pub adapter: Option<String>,
    /// GPU tile side in pixels (default 256; smaller with many samples).
    #[arg(long)]
    pub tile: Option<u32>,
    /// Write a false-colour map instead of the image: rays traced per
    /// pixel, or the deepest generation reached.
    #[arg(long, value_enum)]
    pub heatmap: Option<Heatmap>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn setting(key: &str, message: String) -> Error {
    Error::Setting {
        key: key.into(),
        message,
    }
}

fn in_range(key: &str, v: u32, min: u32, max: u32) -> Result<u32, Error> {
    if v < min || v > max {
        return Err(setting(key, format!("must be in {min}..={max}, got {v}")));
    }
    Ok(v)
}

/// Loads the scene the arguments name, with its default output file name.
pub fn load_scene(file: &Option<PathBuf>, name: &Option<String>) -> Result<(Scene, String), Error> {
    match file {
        Some(path) => {
            let stem = path
                .file_stem()
                .map_or("render".into(), |s| s.to_string_lossy().into_owned());
            Ok((Scene::load(path)?, stem))
        }
        None => {
            let name = name.as_deref().unwrap_or("glass");
            let b = builtin(name).ok_or_else(|| Error::UnknownScene(name.into()))?;
            Ok((b.load()?, name.to_string()))
        }
    }
}

/// Applies --preview and the explicit overrides, validated like the scene
/// keys, and checks --tile and --threads.
fn apply_render_args(scene: &mut Scene, a: &RenderArgs) -> Result<(), Error> {
    if a.preview {
        let r = &mut scene.render;
        r.width = r.width.div_ceil(4);
        r.height = r.height.div_ceil(4);
        r.max_depth = r.max_depth.min(1);
        r.shadows = ShadowMode::None;
    }
    apply_overrides(scene, &a.overrides)?;
    if a.tile == Some(0) {
        return Err(setting("--tile", "must be >= 1".into()));
    }
    if a.threads == Some(0) {
        return Err(setting("--threads", "must be >= 1".into()));
    }
    Ok(())
}

/// Applies the explicit overrides, validated like the scene keys.
pub fn apply_overrides(scene: &mut Scene, a: &Overrides) -> Result<(), Error> {
    let r = &mut scene.render;
    if let Some(w) = a.width {
        r.width = in_range("--width", w, 1, MAX_SIZE)?;
    }
    if let Some(h) = a.height {
        r.height = in_range("--height", h, 1, MAX_SIZE)?;
    }
    if let Some(d) = a.depth {
        r.max_depth = in_range("--depth", d, 0, MAX_DEPTH)?;
    }
    if let Some(s) = a.samples {
        r.samples = in_range("--samples", s, 1, MAX_SAMPLES)?;
    }
    if let Some(s) = &a.shadows {
        r.shadows = ShadowMode::parse(s).ok_or_else(|| {
            setting(
                "--shadows",
                format!("expected none, solid or realistic, got \"{s}\""),
            )
        })?;
    }
    if let Some(c) = a.cutoff {
        if !(c.is_finite() && c >= 0.0) {
            return Err(setting(
                "--cutoff",
                format!("must be a finite number >= 0, got {c}"),
            ));
        }
        r.cutoff = c;
    }
    Ok(())
}

/// A progress bar over `len` steps, or none when it should not show.
pub fn progress_bar(len: u64, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {percent}% {elapsed} (eta {eta})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    Some(bar)
}

pub fn run(a: &RenderArgs) -> Result<(), Error> {
    let (mut scene, stem) = load_scene(&a.file, &a.scene)?;
    apply_render_args(&mut scene, a)?;
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.png")));
    // Refuse a bad extension before spending time on the render.
    let hdr = image::is_exr(&out);
    if hdr && a.heatmap.is_some() {
        return Err(setting(
            "--heatmap",
            "a heat map is an 8-bit image: use .png, not .exr".into(),
        ));
    }
    if !hdr {
        image::output_format(&out)?;
    }
    let pixel_data = hdr || a.heatmap.is_some();

    let r = &scene.render;
    let bar = progress_bar(u64::from(r.height), a.quiet);
    if let Some(b) = &bar {
        b.set_message(format!("cpu {}x{}", r.width, r.height));
    }
    let tick = |n: u64| {
        if let Some(b) = &bar {
            b.inc(n);
        }
    };
    let unresolved = gpu::unresolved(&scene);
    let use_gpu = match a.backend {
        Backend::Cpu => false,
        Backend::Gpu => {
            if let Some(u) = &unresolved {
                eprintln!("warning: {u}; the image will differ from the CPU reference's");
            }
            true
        }
        Backend::Auto => {
            let any = !gpu::adapters().is_empty();
            if !any && !a.quiet {
                eprintln!("note: no GPU adapter found, rendering with the CPU reference");
            }
            match &unresolved {
                Some(u) if any => {
                    if !a.quiet {
                        eprintln!("note: {u}; rendering with the CPU reference (f64)");
                    }
                    false
                }
                _ => any,
            }
        }
    };
    let render = if use_gpu {
        let options = gpu::GpuOptions {
            adapter: a.adapter.as_deref(),
            tile: a.tile.unwrap_or(0),
            variant: None,
            loops: false,
            progress: Some(&tick),
            pixel_data,
        };
        gpu::render(&scene, &options)?
    } else {
        let options = cpu::CpuOptions {
            threads: a.threads,
            progress: Some(&tick),
            pixel_data,
        };
        cpu::render(&scene, &options)?
    };
    let backend = if use_gpu { "gpu" } else { "cpu" };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    write_output(&render, a.heatmap, &out, r.width, r.height, r.max_depth)?;
    let rays = render.rays;
    println!(
        "{}: {}x{} {backend}, depth {}, {} sample(s)/px, shadows {}: {:.3} s, {} rays ({} primary, {} secondary, {} shadow), {:.2} Mrays/s",
        out.display(),
        r.width,
        r.height,
        r.max_depth,
        r.samples * r.samples,
        r.shadows.name(),
        render.seconds,
        rays.total(),
        rays.primary,
        rays.secondary,
        rays.shadow,
        render.mrays_per_second()
    );
    Ok(())
}

/// Writes the image, its HDR values (`.exr`) or a heat map.
fn write_output(
    render: &cpu::Render,
    heatmap: Option<Heatmap>,
    out: &std::path::Path,
    w: u32,
    h: u32,
    max_depth: u32,
) -> Result<(), Error> {
    let data = || render.pixels.as_ref().expect("pixel data was requested");
    match heatmap {
        Some(Heatmap::Rays) => {
            let values: Vec<f64> = data().rays.iter().map(|&r| f64::from(r)).collect();
            // Full scale at the busiest pixel, so any scene uses the whole ramp.
            let full = values.iter().copied().fold(1.0, f64::max);
            image::false_color(w, h, &values, full).save(out)
        }
        Some(Heatmap::Depth) => {
            let values: Vec<f64> = data().deepest.iter().map(|&d| f64::from(d)).collect();
            image::false_color(w, h, &values, f64::from(max_depth.max(1))).save(out)
        }
        None if image::is_exr(out) => image::save_exr(out, w, h, &data().hdr),
        None => render.image.save(out),
    }
}
