//! What several commands share: the render-setting overrides (`--width`
//! .. `--environment`) and their checks, the GPU and progress flags
//! (`--adapter`, `--gpu-tile`, `--quiet`), loading the scene a command
//! names, a flag's error, and the progress bar.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use vitrum::scene::{MAX_DEPTH, MAX_SAMPLES, MAX_SIZE, ShadowMode, builtin};
use vitrum::{Error, Scene};

/// The scene's render settings a command line may override.
#[derive(Args, Clone, Default)]
pub struct Overrides {
    /// Image width in pixels, 1..=16384 (replaces render.width).
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// Image height in pixels, 1..=16384 (replaces render.height).
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
    /// Secondary-ray generations, 0..=16 (replaces render.max_depth).
    #[arg(long, value_name = "D")]
    pub depth: Option<u32>,
    /// n for an n x n supersampling grid per pixel, 1..=16 (replaces
    /// render.samples).
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,
    /// Shadow mode: none, solid, realistic or caustics (replaces
    /// render.shadows).
    #[arg(long, value_name = "MODE")]
    pub shadows: Option<String>,
    /// Skip secondary rays whose path weight is below this, a number >= 0
    /// (replaces render.cutoff).
    #[arg(long, value_name = "C")]
    pub cutoff: Option<f64>,
    /// Exposure in stops, -20..=20: samples are scaled by 2^E before the
    /// tone curve (replaces render.exposure).
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub exposure: Option<f64>,
    /// Tone curve: clamp, or filmic (ACES fit) for bright scenes (replaces
    /// render.tone).
    #[arg(long, value_name = "CURVE")]
    pub tone: Option<String>,
    /// Pixel encoding: linear, or srgb for screens (replaces
    /// render.encoding).
    #[arg(long, value_name = "ENC")]
    pub encoding: Option<String>,
    /// What escaping rays see: an equirectangular .hdr or .exr file, or
    /// `studio` for the built-in studio (replaces [environment]; handy for
    /// a glTF file, which has none).
    #[arg(long, value_name = "FILE|studio")]
    pub environment: Option<PathBuf>,
    /// Photons per pass for shadows = "caustics", 1..=10^8 (replaces
    /// caustics.photons).
    #[arg(long, value_name = "N")]
    pub photons: Option<u64>,
}

/// The flags of the commands that render: which GPU, its tile side, and
/// whether to show a progress bar.
#[derive(Args, Clone, Default)]
pub struct GpuAndProgress {
    /// GPU adapter: an index from `vitrum info` or part of its name.
    #[arg(long)]
    pub adapter: Option<String>,
    /// GPU tile side in pixels (default by adapter: 256 on lavapipe, 1024 on a
    /// hardware GPU; smaller with many samples).
    #[arg(long = "gpu-tile", value_name = "SIDE")]
    pub gpu_tile: Option<u32>,
    /// No progress bar (notes and warnings still go to stderr).
    #[arg(short, long)]
    pub quiet: bool,
}

/// An error in the value of flag `key`.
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

/// A limit flag's value, refused outside 0..=`max`.
pub fn limit(flag: &str, v: Option<f64>, max: f64) -> Result<Option<f64>, Error> {
    match v {
        Some(x) if !(0.0..=max).contains(&x) => Err(setting(
            flag,
            format!("must be a number in 0..={max}, got {x}"),
        )),
        _ => Ok(v),
    }
}

/// Refuses `--gpu-tile 0` (leaving the flag out asks for the default).
pub fn check_gpu_tile(tile: Option<u32>) -> Result<(), Error> {
    if tile == Some(0) {
        return Err(setting("--gpu-tile", "must be >= 1".into()));
    }
    Ok(())
}

/// Loads the scene the arguments name, with its default output file name.
pub fn load_scene(file: &Option<PathBuf>, name: &Option<String>) -> Result<(Scene, String), Error> {
    load_scene_with(file, name, None)
}

/// [`load_scene`] through a glTF file's camera `camera` (`--camera`).
pub fn load_scene_with(
    file: &Option<PathBuf>,
    name: &Option<String>,
    camera: Option<&str>,
) -> Result<(Scene, String), Error> {
    let (scene, stem) = load_scene_quietly(file, name, camera)?;
    for w in &scene.warnings {
        note!("warning: {w}");
    }
    Ok((scene, stem))
}

fn load_scene_quietly(
    file: &Option<PathBuf>,
    name: &Option<String>,
    camera: Option<&str>,
) -> Result<(Scene, String), Error> {
    let is_gltf = file.as_deref().is_some_and(vitrum::scene::is_gltf);
    if camera.is_some() && !is_gltf {
        return Err(setting(
            "--camera",
            "chooses a glTF file's camera: give a .gltf or .glb scene".into(),
        ));
    }
    match file {
        Some(path) => {
            let stem = path
                .file_stem()
                .map_or("render".into(), |s| s.to_string_lossy().into_owned());
            let scene = if is_gltf {
                vitrum::scene::load_gltf(path, camera)?
            } else {
                Scene::load(path)?
            };
            Ok((scene, stem))
        }
        None => {
            let name = name.as_deref().unwrap_or("glass");
            let b = builtin(name).ok_or_else(|| Error::UnknownScene(name.into()))?;
            Ok((b.load()?, name.to_string()))
        }
    }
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
        // A fixed grid replaces adaptive antialiasing too.
        r.adaptive = None;
    }
    if let Some(e) = a.exposure {
        if !(-20.0..=20.0).contains(&e) {
            return Err(setting(
                "--exposure",
                format!("must be in -20..=20 stops, got {e}"),
            ));
        }
        r.exposure = e;
    }
    if let Some(t) = &a.tone {
        r.tone = vitrum::scene::Tone::parse(t)
            .ok_or_else(|| setting("--tone", format!("expected clamp or filmic, got {t:?}")))?;
    }
    if let Some(e) = &a.encoding {
        r.encoding = vitrum::scene::Encoding::parse(e)
            .ok_or_else(|| setting("--encoding", format!("expected linear or srgb, got {e:?}")))?;
    }
    if let Some(s) = &a.shadows {
        r.shadows = ShadowMode::parse(s).ok_or_else(|| {
            setting(
                "--shadows",
                format!("expected none, solid, realistic or caustics, got \"{s}\""),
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
    if let Some(n) = a.photons {
        if !(1..=vitrum::scene::MAX_PHOTONS).contains(&n) {
            return Err(setting(
                "--photons",
                format!("must be in 1..={}, got {n}", vitrum::scene::MAX_PHOTONS),
            ));
        }
        r.caustics.photons = n as u32;
        vitrum::scene::caustics::check_total(&r.caustics).map_err(|m| setting("--photons", m))?;
    }
    if let Some(path) = &a.environment {
        let (source, image) = if path.as_os_str() == "studio" {
            let w = vitrum::r#gen::studio::DEFAULT_WIDTH;
            (
                PathBuf::from("(generated studio)"),
                vitrum::scene::EnvImage::studio(w, w / 2),
            )
        } else {
            let image = vitrum::scene::env_file::read_environment(path)
                .map_err(|e| setting("--environment", e))?;
            (path.clone(), image)
        };
        scene.environment = Some(vitrum::scene::Environment {
            source,
            image: std::sync::Arc::new(image),
            rotate: 0.0,
            intensity: 1.0,
        });
    }
    // A scene file's own caustics warned as it loaded.
    if a.shadows.is_some()
        && scene.render.shadows == ShadowMode::Caustics
        && vitrum::photon::plan(scene).is_none()
    {
        note!("warning: {}", vitrum::photon::NO_TARGETS);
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
