//! `vitrum render`: load, override, trace, write atomically, report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::ProgressBar;

use super::common::{
    GpuAndProgress, Overrides, apply_overrides, check_gpu_tile, load_scene_with, progress_bar,
    setting,
};
use super::legend;
use vitrum::scene::builtin;
use vitrum::{Error, Scene, cpu, gpu, image};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    #[default]
    Auto,
    Gpu,
    Cpu,
}

/// `--accel`: how both tracers find what a ray meets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum AccelArg {
    /// The BVH for meshes and scenes above the measured crossover, else the lists.
    #[default]
    Auto,
    /// Always the BVH.
    Bvh,
    /// Every object for every ray (a scene with a mesh still takes the BVH).
    List,
    /// On the GPU, the meshes through the driver's ray queries (Vulkan
    /// ray-query hardware); the CPU takes the BVH.
    #[value(name = "rayquery")]
    RayQuery,
}

impl AccelArg {
    pub fn accel(self) -> vitrum::accel::Accel {
        match self {
            AccelArg::Auto => vitrum::accel::Accel::Auto,
            AccelArg::Bvh => vitrum::accel::Accel::Bvh,
            AccelArg::List => vitrum::accel::Accel::List,
            AccelArg::RayQuery => vitrum::accel::Accel::RayQuery,
        }
    }
}

/// A progress bar for the BVH build that appears only once it has taken a
/// second (most builds are done before then).
pub struct BuildBar {
    start: Instant,
    quiet: bool,
    bar: std::sync::OnceLock<Option<ProgressBar>>,
}

impl BuildBar {
    pub fn new(quiet: bool) -> Self {
        Self {
            start: Instant::now(),
            quiet,
            bar: std::sync::OnceLock::new(),
        }
    }

    pub fn tick(&self, placed: usize, total: usize) {
        if self.start.elapsed().as_secs_f64() < 1.0 && self.bar.get().is_none() {
            return;
        }
        let b = self.bar.get_or_init(|| {
            let b = progress_bar(total as u64, self.quiet);
            if let Some(b) = &b {
                b.set_message(format!("bvh over {total} primitives"));
            }
            b
        });
        if let Some(b) = b {
            b.set_position(placed as u64);
        }
    }

    pub fn finish(&self) {
        if let Some(Some(b)) = self.bar.get() {
            b.finish_and_clear();
        }
    }
}

/// The photon pass's own line (`shadows = "caustics"`): a bar on a
/// terminal, and with `--progress json` one `photons` event per run of
/// photons shot.
pub struct PhotonBar {
    total: u64,
    json: bool,
    /// Photons shot so far. A lock, not an atomic: the count and its line
    /// go out together, so lines from two workers never go backwards.
    done: std::sync::Mutex<u64>,
    start: Instant,
    bar: Option<ProgressBar>,
}

impl PhotonBar {
    pub fn new(scene: &Scene, quiet: bool, json: bool) -> Self {
        let total = if scene.render.shadows == vitrum::scene::ShadowMode::Caustics {
            vitrum::photon::plan(scene).map_or(0, |p| p.per_pass * u64::from(p.passes()))
        } else {
            0
        };
        let bar = (total > 0)
            .then(|| progress_bar(total, quiet || json))
            .flatten();
        if let Some(b) = &bar {
            b.set_message(format!("photons {total}"));
        }
        Self {
            total,
            json,
            done: std::sync::Mutex::new(0),
            start: Instant::now(),
            bar,
        }
    }

    pub fn tick(&self, n: u64) {
        let mut done = self
            .done
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        *done += n;
        if let Some(b) = &self.bar {
            b.inc(n);
        }
        if self.json {
            json_line(&serde_json::json!({
                "event": "photons",
                "photons_done": *done,
                "photons": self.total,
                "elapsed_s": round3(self.start.elapsed().as_secs_f64()),
            }));
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// `--progress`: how a render reports its progress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressArg {
    /// A progress bar on stderr when it is a terminal, else nothing.
    #[default]
    Bar,
    /// One JSON object per line on stderr: each band or tile done, then a
    /// summary (for schedulers and farms).
    Json,
}

/// Progress as JSON lines on stderr (`--progress json`): one object per
/// band or tile done, with the pixels and rays so far, the seconds elapsed
/// and an estimate of those left.
pub struct JsonProgress {
    start: std::sync::OnceLock<Instant>,
    total: u64,
    /// Pixels and rays so far. A lock, not two atomics: the sum and its line
    /// go out together, so lines from two workers never go backwards.
    so_far: std::sync::Mutex<(u64, u64)>,
}

impl JsonProgress {
    pub fn new(total: u64) -> Self {
        Self {
            start: std::sync::OnceLock::new(),
            total,
            so_far: std::sync::Mutex::new((0, 0)),
        }
    }

    /// Starts the clock (the first band's report is measured from here).
    pub fn begin(&self) {
        let _ = self.start.set(Instant::now());
    }

    pub fn tick(&self, t: vitrum::Tick) {
        // A worker that panicked while holding the lock left the sums whole
        // (two additions): go on with them.
        let mut so_far = self
            .so_far
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        so_far.0 += t.pixels;
        so_far.1 += t.rays;
        let (done, rays) = *so_far;
        let elapsed = self.start.get_or_init(Instant::now).elapsed().as_secs_f64();
        let eta = if done > 0 {
            elapsed * (self.total.saturating_sub(done)) as f64 / done as f64
        } else {
            0.0
        };
        json_line(&serde_json::json!({
            "event": "progress",
            "pixels_done": done,
            "pixels": self.total,
            "rays": rays,
            "elapsed_s": round3(elapsed),
            "eta_s": round3(eta),
        }));
    }
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Writes one JSON object as a line on stderr, whole (a closed stderr is
/// ignored: progress is never a reason to fail).
pub fn json_line(v: &serde_json::Value) {
    use std::io::Write;
    let mut line = v.to_string();
    line.push('\n');
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Heatmap {
    Rays,
    Depth,
    /// Samples traced per pixel (where adaptive antialiasing spent them).
    Samples,
}

#[derive(Args, Default)]
pub struct RenderArgs {
    /// Scene file: TOML, or glTF 2.0 (.gltf, .glb). Without it, the
    /// built-in scene named by --scene.
    pub file: Option<PathBuf>,
    /// Built-in scene to render (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    pub scene: Option<String>,
    /// The glTF camera to render through, by name (default: the first
    /// perspective camera in node order); glTF scenes only.
    #[arg(long, value_name = "NAME")]
    pub camera: Option<String>,
    /// Output image: default NAME.png for scene NAME, or NAME.preview.png
    /// for a preview. The extension picks the format: png, bmp, ppm, tga,
    /// jpg, exr for unclamped floats, or gif and apng for the frames of
    /// --turntable or [[keyframes]].
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Quick look: a quarter of the size, one sample per pixel, depth at
    /// most 6 so glass still shows, shadows as the scene has them
    /// (explicit flags still win).
    #[arg(long)]
    pub preview: bool,
    /// CPU worker threads, 1..=256 (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// auto (a hardware GPU if one exists and the scene is within its f32
    /// precision; on a software GPU such as lavapipe, the faster tracer for
    /// what the scene holds; else CPU), gpu or cpu.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
    #[command(flatten)]
    pub gpu: GpuAndProgress,
    /// Render only band K of N horizontal bands (1 <= K <= N, rows
    /// floor((K-1)H/N) up to floor(KH/N)); `vitrum merge` joins the bands.
    #[arg(long, value_name = "K/N", conflicts_with = "region")]
    pub tile: Option<String>,
    /// Render only the rectangle X,Y,W,H (pixels from the top left); the
    /// image holds its position for `vitrum merge`.
    #[arg(long, value_name = "X,Y,W,H")]
    pub region: Option<String>,
    /// Write a false-colour map instead of the image: rays traced per
    /// pixel, the deepest generation reached, or samples traced per pixel;
    /// its legend goes beside it as NAME.legend.svg.
    #[arg(long, value_enum)]
    pub heatmap: Option<Heatmap>,
    /// How rays find surfaces: auto, bvh, list or rayquery (docs/gpu.md,
    /// "BVH" and "Ray queries").
    #[arg(long, value_enum, default_value_t = AccelArg::Auto)]
    pub accel: AccelArg,
    /// Render N frames orbiting the camera through 360 degrees about the
    /// vertical through its look_at (-o with a %04d pattern, .gif or .apng).
    #[arg(long, value_name = "N")]
    pub turntable: Option<u32>,
    /// Degrees the turntable turns through, in (0, 360] (default 360): less
    /// sweeps an arc centred on the still's view, both ends included, so a
    /// scene with a backdrop is never seen from behind it.
    #[arg(long, value_name = "DEGREES")]
    pub arc: Option<f64>,
    /// The frames to render, A..B (both included) or one frame A, of the
    /// turntable or of the scene's [[keyframes]].
    #[arg(long, value_name = "A..B")]
    pub frames: Option<String>,
    /// Frames per second of a keyframed scene (default its [animation] fps,
    /// else 24); frame n shows time n / fps.
    #[arg(long)]
    pub fps: Option<f64>,
    /// Progress report: bar (on a terminal) or json (one object per line on
    /// stderr: each band or tile, then a summary).
    #[arg(long, value_enum, default_value_t = ProgressArg::Bar)]
    pub progress: ProgressArg,
}

/// Depth a preview keeps at most: enough for light to cross a glass's walls,
/// its thick base and what is behind (measured in docs/cli.md, "--preview").
pub const PREVIEW_DEPTH: u32 = 6;

/// Applies --preview and the explicit overrides, validated like the scene
/// keys, and checks --gpu-tile and --threads.
fn apply_render_args(scene: &mut Scene, a: &RenderArgs) -> Result<(), Error> {
    if a.preview {
        let r = &mut scene.render;
        r.width = r.width.div_ceil(4);
        r.height = r.height.div_ceil(4);
        r.samples = 1;
        r.adaptive = None;
        r.max_depth = r.max_depth.min(PREVIEW_DEPTH);
    }
    apply_overrides(scene, &a.overrides)?;
    if a.preview && (a.tile.is_some() || a.region.is_some()) {
        return Err(setting(
            "--preview",
            "cannot be combined with --tile or --region (a preview is a smaller image)".into(),
        ));
    }
    check_gpu_tile(a.gpu.gpu_tile)?;
    if let Some(t) = a.threads.filter(|t| !(1..=cpu::MAX_THREADS).contains(t)) {
        return Err(setting(
            "--threads",
            format!("must be in 1..={}, got {t}", cpu::MAX_THREADS),
        ));
    }
    Ok(())
}

/// Checks the output before any work: format, folder, permission, and that
/// it is none of the files the scene was read from (the scene file, its
/// textures, meshes, glTF files with their buffers and images, the
/// environment).
fn check_render_output(a: &RenderArgs, scene: &Scene, out: &Path) -> Result<(), Error> {
    let hdr = image::is_exr(out);
    if hdr && a.heatmap.is_some() {
        return Err(setting(
            "--heatmap",
            "a heat map is an 8-bit image: use .png, not .exr".into(),
        ));
    }
    image::check_output(out, image::Formats::Animation)?;
    let inputs = a.file.iter().map(PathBuf::as_path);
    image::refuse_overwrite(out, inputs.chain(scene.input_files()))
}

/// Which tracer renders, and why, where `--backend auto` chose (for the
/// summary line).
#[derive(Clone, Debug)]
pub struct Choice {
    pub gpu: bool,
    pub why: Option<&'static str>,
}

impl Choice {
    /// The backend as the summary line names it: `gpu`, or `cpu (auto: ...)`.
    pub fn label(&self) -> String {
        let backend = if self.gpu { "gpu" } else { "cpu" };
        match self.why {
            Some(why) => format!("{backend} (auto: {why})"),
            None => backend.to_string(),
        }
    }
}

/// What `--backend auto` picks on a software adapter (lavapipe, llvmpipe:
/// the GPU path run by the CPU) for a scene, and why. Measured in
/// BENCHMARKS.md, "--backend auto on a software adapter": there the GPU
/// path is faster than the CPU reference on analytic scenes and slower on
/// scenes with meshes, whose BVH walk it runs in f32 on the same cores.
pub fn software_choice(scene: &Scene) -> Choice {
    if scene.mesh_triangles() > 0 {
        Choice {
            gpu: false,
            why: Some("software GPU adapter and a mesh scene: the CPU is faster"),
        }
    } else {
        Choice {
            gpu: true,
            why: Some("software GPU adapter and an analytic scene: its GPU path traces faster"),
        }
    }
}

/// Whether to render on the GPU, with the notes that explain the choice.
fn choose_gpu(a: &RenderArgs, scene: &Scene) -> Choice {
    let unresolved = gpu::unresolved(scene);
    let plain = |gpu| Choice { gpu, why: None };
    match a.backend {
        Backend::Cpu => {
            for (flag, given) in [
                ("--adapter", a.gpu.adapter.is_some()),
                ("--gpu-tile", a.gpu.gpu_tile.is_some()),
            ] {
                if given {
                    note!("warning: {flag} applies to the GPU only; ignored with --backend cpu");
                }
            }
            plain(false)
        }
        Backend::Gpu => {
            if let Some(u) = &unresolved {
                note!("warning: {u}; the image will differ from the CPU reference's");
            }
            plain(true)
        }
        Backend::Auto => {
            // The adapter the GPU would use; a bad --adapter is reported
            // by the GPU's own set-up, as before.
            let adapter = gpu::select_adapter(a.gpu.adapter.as_deref()).ok();
            let Some(adapter) = adapter else {
                if gpu::adapters().is_empty() {
                    note!("note: no GPU adapter found, rendering with the CPU reference");
                    return plain(false);
                }
                return plain(true);
            };
            if let Some(u) = &unresolved {
                note!("note: {u}; rendering with the CPU reference (f64)");
                return plain(false);
            }
            if adapter.get_info().device_type == wgpu::DeviceType::Cpu {
                software_choice(scene)
            } else {
                plain(true)
            }
        }
    }
}

/// The part of the image `--tile K/N` or `--region X,Y,W,H` asks for, if
/// either.
pub fn requested_region(a: &RenderArgs, scene: &Scene) -> Result<Option<vitrum::Region>, Error> {
    let (w, h) = (scene.render.width, scene.render.height);
    if let Some(t) = &a.tile {
        let parsed = t.split_once('/').and_then(|(k, n)| {
            Some((k.trim().parse::<u32>().ok()?, n.trim().parse::<u32>().ok()?))
        });
        let Some((k, n)) = parsed else {
            return Err(setting(
                "--tile",
                format!("must be K/N (band K of N), got {t:?}"),
            ));
        };
        return vitrum::Region::band(k, n, w, h).map(Some).ok_or_else(|| {
            setting(
                "--tile",
                format!("band {k}/{n} must have 1 <= K <= N <= the image's {h} rows"),
            )
        });
    }
    if let Some(r) = &a.region {
        let parts: Vec<Option<u32>> = r.split(',').map(|p| p.trim().parse().ok()).collect();
        let [Some(x), Some(y), Some(width), Some(height)] = parts[..] else {
            return Err(setting(
                "--region",
                format!("must be X,Y,W,H (four whole numbers), got {r:?}"),
            ));
        };
        let region = vitrum::Region {
            x,
            y,
            width,
            height,
        };
        if !region.fits(w, h) {
            return Err(setting(
                "--region",
                format!("{x},{y},{width},{height} is empty or not inside the {w}x{h} image"),
            ));
        }
        return Ok(Some(region));
    }
    Ok(None)
}

pub fn run(a: &RenderArgs) -> Result<(), Error> {
    if a.progress == ProgressArg::Json {
        // Every line on stderr is then JSON: no notes between them.
        gpu::set_cold_compile_notice(None);
    }
    let (mut scene, stem) = load_scene_with(&a.file, &a.scene, a.camera.as_deref())?;
    apply_render_args(&mut scene, a)?;
    let region = requested_region(a, &scene)?;
    if region.is_some() && a.heatmap.is_some() {
        return Err(setting(
            "--heatmap",
            "cannot be combined with --tile or --region".into(),
        ));
    }
    // A preview never takes the full-quality image's default name.
    let default = if a.preview {
        format!("{stem}.preview.png")
    } else {
        format!("{stem}.png")
    };
    let out = a.output.clone().unwrap_or_else(|| PathBuf::from(default));
    check_render_output(a, &scene, &out)?;
    if region.is_some()
        && !out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        return Err(setting(
            "--output",
            format!(
                "{}: a part of an image (--region, --tile) is written as .png, whose text chunk \
                 records its position for `vitrum merge`",
                out.display()
            ),
        ));
    }
    let pixel_data = image::is_exr(&out) || a.heatmap.is_some();
    let frames = super::frames::plan(a, &scene, &out)?;
    if a.heatmap == Some(Heatmap::Samples) && scene.render.adaptive.is_none() {
        note!(
            "warning: --heatmap samples: the scene is not adaptive (render.samples = \"adaptive\"), \
             so every pixel traces the same {} sample(s) and the map is one colour",
            scene.render.samples * scene.render.samples
        );
    }
    let choice = choose_gpu(a, &scene);
    match frames {
        None => {
            let target = Target {
                path: &out,
                write: true,
                frame: None,
            };
            render_frame(a, &scene, region, target, &choice, pixel_data, None)?;
            Ok(())
        }
        Some(plan) => super::frames::run(a, &scene, region, plan, &choice),
    }
}

/// Where a rendered image goes: written to `path`, or (a frame of an
/// animated image) handed back with only its summary line printed.
pub struct Target<'p> {
    pub path: &'p Path,
    pub write: bool,
    /// The frame's number, if it is one.
    pub frame: Option<u32>,
}

/// Renders one image (a still or a frame), writes it to the target's path
/// if it says so, and prints its summary line. `kept` holds the GPU
/// renderer across the frames of an animation: the first frame makes it,
/// the others set their camera and lights in it (`GpuRenderer::set_frame`).
pub fn render_frame(
    a: &RenderArgs,
    scene: &Scene,
    region: Option<vitrum::Region>,
    target: Target,
    choice: &Choice,
    pixel_data: bool,
    kept: Option<&mut Option<gpu::GpuRenderer>>,
) -> Result<vitrum::Render, Error> {
    let r = &scene.render;
    let setup = Instant::now();
    let use_gpu = choice.gpu;
    let backend = if use_gpu { "gpu" } else { "cpu" };
    let bar: std::sync::OnceLock<Option<ProgressBar>> = std::sync::OnceLock::new();
    let pixels = region.map_or(u64::from(r.width) * u64::from(r.height), |g| g.pixels());
    let json = (a.progress == ProgressArg::Json).then(|| JsonProgress::new(pixels));
    let tick = |t: vitrum::Tick| {
        if let Some(j) = &json {
            j.tick(t);
        }
        if let Some(Some(b)) = bar.get() {
            b.inc(t.pixels);
        }
    };
    let start_bar = || {
        if let Some(j) = &json {
            j.begin();
        }
        let b = progress_bar(pixels, a.gpu.quiet || json.is_some());
        if let Some(b) = &b {
            b.set_message(format!("{backend} {}x{}", r.width, r.height));
        }
        let _ = bar.set(b);
    };
    let render = if use_gpu {
        let build = BuildBar::new(a.gpu.quiet);
        let photons = PhotonBar::new(scene, a.gpu.quiet, json.is_some());
        let options = gpu::GpuOptions {
            adapter: a.gpu.adapter.as_deref(),
            tile: a.gpu.gpu_tile.unwrap_or(0),
            accel: a.accel.accel(),
            build_progress: Some(&|p, t| build.tick(p, t)),
            photon_progress: Some(&|n| photons.tick(n)),
            ..Default::default()
        };
        let mut fresh = None;
        let slot = match kept {
            Some(k) => k,
            None => &mut fresh,
        };
        match slot {
            Some(renderer) => renderer.set_frame(scene)?,
            None => {
                let renderer = gpu::GpuRenderer::new(scene, &options)?;
                build.finish();
                photons.finish();
                let triangles = scene.mesh_triangles();
                if triangles > 0 {
                    let bytes = renderer.bvh_bytes();
                    note!(
                        "gpu: {triangles} mesh triangles, BVH and mesh buffers {bytes} bytes ({:.1} bytes/triangle)",
                        bytes as f64 / triangles as f64
                    );
                }
                *slot = Some(renderer);
            }
        }
        let renderer = slot.as_ref().expect("made above");
        let setup_seconds = setup.elapsed().as_secs_f64();
        start_bar();
        let mut render = renderer.render_region(region, Some(&tick), pixel_data)?;
        render.setup_seconds = setup_seconds;
        render
    } else {
        let probe = setup.elapsed().as_secs_f64();
        start_bar();
        let build = BuildBar::new(a.gpu.quiet);
        let build_tick = |p, t| build.tick(p, t);
        let photons = PhotonBar::new(scene, a.gpu.quiet, json.is_some());
        let photon_tick = |n| photons.tick(n);
        let options = cpu::CpuOptions {
            threads: a.threads,
            progress: Some(&tick),
            pixel_data,
            accel: a.accel.accel(),
            build_progress: Some(&build_tick),
            photon_progress: Some(&photon_tick),
            region,
        };
        let mut render = cpu::render(scene, &options)?;
        build.finish();
        photons.finish();
        render.setup_seconds += probe;
        render
    };
    if let Some(Some(b)) = bar.get() {
        b.finish_and_clear();
    }
    let out = target.path.to_path_buf();
    let legend = match region {
        _ if !target.write => None,
        Some(region) => {
            let part = vitrum::tiles::Part {
                region,
                width: r.width,
                height: r.height,
                render: render_id(a, scene, backend)?,
            };
            vitrum::tiles::save_part(&out, &render.image, &part, r.encoding)?;
            None
        }
        None => write_output(&render, a.heatmap, &out, r.max_depth, r.encoding)?,
    };
    let rays = render.rays;
    let size = match region {
        Some(g) => format!(
            "{}x{} at ({}, {}) of {}x{}",
            g.width, g.height, g.x, g.y, r.width, r.height
        ),
        None => format!("{}x{}", r.width, r.height),
    };
    let samples = match r.adaptive {
        Some(ad) => format!(
            "adaptive 1 or {} samples/px (threshold {})",
            ad.max_samples * ad.max_samples,
            ad.threshold
        ),
        None => format!("{} sample(s)/px", r.samples * r.samples),
    };
    let name = match (target.write, target.frame) {
        (false, Some(n)) => format!("{} frame {n}", out.display()),
        _ => out.display().to_string(),
    };
    outln!(
        "{name}: {size} {}, depth {}, {samples}, shadows {}: set-up {:.3} s, render {:.3} s, {} rays ({} primary, {} secondary, {} shadow), {:.2} Mrays/s",
        choice.label(),
        r.max_depth,
        r.shadows.name(),
        render.setup_seconds,
        render.seconds,
        rays.total(),
        rays.primary,
        rays.secondary,
        rays.shadow,
        render.mrays_per_second()
    )?;
    if let Some(line) = legend {
        outln!("{line}")?;
    }
    if json.is_some() {
        json_line(&serde_json::json!({
            "event": "done",
            "output": name,
            "backend": backend,
            "width": r.width,
            "height": r.height,
            "region": region.map(|g| [g.x, g.y, g.width, g.height]),
            "setup_s": round3(render.setup_seconds),
            "render_s": round3(render.seconds),
            "rays": {
                "primary": rays.primary,
                "secondary": rays.secondary,
                "shadow": rays.shadow,
                "total": rays.total(),
            },
            "mrays_per_s": round3(render.mrays_per_second()),
        }));
    }
    Ok(render)
}

/// The identity a part of this render records (`vitrum::tiles::render_id`):
/// the scene's text, the settings that change pixels, the backend.
fn render_id(a: &RenderArgs, scene: &Scene, backend: &str) -> Result<String, Error> {
    let text: Vec<u8> = match &a.file {
        Some(path) => std::fs::read(path).map_err(|e| Error::Input {
            path: path.clone(),
            message: e.to_string(),
        })?,
        None => builtin(a.scene.as_deref().unwrap_or("glass"))
            .map(|b| b.toml.as_bytes().to_vec())
            .unwrap_or_default(),
    };
    let r = &scene.render;
    let mut settings = format!(
        "{}x{} depth {} samples {} shadows {} cutoff {}",
        r.width,
        r.height,
        r.max_depth,
        r.samples,
        r.shadows.name(),
        r.cutoff
    );
    // Exposure, tone and encoding, only where they are not the defaults (so a part
    // rendered before them keeps its identity).
    if r.exposure != 0.0 || r.tone != Default::default() || r.encoding != Default::default() {
        settings += &format!(
            " exposure {} tone {:?} encoding {:?}",
            r.exposure, r.tone, r.encoding
        );
    }
    if let Some(env) = &a.overrides.environment {
        settings += &format!(" environment {}", env.display());
    }
    Ok(vitrum::tiles::render_id(&text, &settings, backend))
}

/// Writes the image, its HDR values (`.exr`) or a heat map with its
/// legend; for a heat map, returns the line that says how to read it.
fn write_output(
    render: &vitrum::Render,
    heatmap: Option<Heatmap>,
    out: &Path,
    max_depth: u32,
    encoding: vitrum::scene::Encoding,
) -> Result<Option<String>, Error> {
    let (w, h) = (render.image.width, render.image.height);
    let data = || render.pixels.as_ref().expect("pixel data was requested");
    let (values, full, what): (Vec<f64>, f64, &str) = match heatmap {
        Some(Heatmap::Rays) => {
            let values: Vec<f64> = data().rays.iter().map(|&r| f64::from(r)).collect();
            // Full scale at the busiest pixel, so any scene uses the whole ramp.
            let full = values.iter().copied().fold(1.0, f64::max);
            (values, full, "rays traced per pixel")
        }
        Some(Heatmap::Samples) => {
            let values: Vec<f64> = data().samples.iter().map(|&n| f64::from(n)).collect();
            let full = values.iter().copied().fold(1.0, f64::max);
            (values, full, "samples traced per pixel")
        }
        Some(Heatmap::Depth) => {
            let values: Vec<f64> = data().deepest.iter().map(|&d| f64::from(d)).collect();
            (
                values,
                f64::from(max_depth.max(1)),
                "deepest generation per pixel",
            )
        }
        None if image::is_exr(out) => {
            image::save_exr(out, w, h, &data().hdr)?;
            return Ok(None);
        }
        None => {
            render.image.save_encoded(out, encoding)?;
            return Ok(None);
        }
    };
    let max = values.iter().copied().fold(0.0, f64::max);
    image::false_color(w, h, &values, full).save(out)?;
    let legend = legend::write(out, what, full)?;
    Ok(Some(format!(
        "heat map of {what}: black 0, white {full}; maximum {max}; legend in {}",
        legend.display()
    )))
}
