//! One scene of a `check`: loaded and its outputs checked before any
//! render, then rendered on the GPU and the CPU, compared, printed, its
//! three images written, and its report page built when one is asked for.

use std::path::{Path, PathBuf};

use super::print::{print_errors, print_side_by_side};
use super::{CheckArgs, failures, limit_rows, perturb};
use crate::cli::common::{Overrides, apply_overrides, load_scene, progress_bar};
use crate::cli::report::{Page, Timing};
use vitrum::cpu;
use vitrum::image::{Formats, check_output, difference, heat_map, refuse_overwrite};
use vitrum::{Error, Scene, gpu};

/// A scene ready to check.
pub struct Loaded {
    pub file: Option<PathBuf>,
    pub name: String,
    pub scene: Scene,
}

/// What checking a scene found.
pub struct Checked {
    pub name: String,
    /// The limits broken; empty when the GPU passed.
    pub failures: Vec<String>,
    /// Its report page, when an output asked for one.
    pub page: Option<Page>,
}

const IMAGES: [&str; 3] = ["cpu.png", "gpu.png", "diff.png"];

impl Loaded {
    pub fn new(
        file: Option<PathBuf>,
        builtin: &Option<String>,
        overrides: &Overrides,
    ) -> Result<Self, Error> {
        let (mut scene, name) = load_scene(&file, builtin)?;
        apply_overrides(&mut scene, overrides)?;
        Ok(Self { file, name, scene })
    }

    /// The files the scene is made from (the scene file, its textures).
    pub fn inputs(&self) -> impl Iterator<Item = &Path> {
        self.file
            .iter()
            .map(PathBuf::as_path)
            .chain(self.scene.input_files())
    }

    /// Checks the three images' paths in `dir` before the renders; none may
    /// be one of `inputs` (any scene's).
    pub fn check_outputs(&self, dir: &Path, inputs: &[&Path]) -> Result<(), Error> {
        for path in IMAGES.map(|f| dir.join(f)) {
            check_output(&path, Formats::Image)?;
            refuse_overwrite(&path, inputs.iter().copied())?;
        }
        Ok(())
    }

    /// Renders, compares, prints and writes the images into `dir`.
    pub fn check(&self, a: &CheckArgs, dir: &Path) -> Result<Checked, Error> {
        let (scene, name) = (&self.scene, &self.name);
        let paths = IMAGES.map(|f| dir.join(f));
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
        if let Some(u) = gpu::unresolved(scene) {
            note!("note: {u}; expect the GPU image to differ");
        }

        let bar = progress_bar(2 * u64::from(r.width) * u64::from(r.height), a.gpu.quiet);
        let tick = |t: vitrum::Tick| {
            if let Some(b) = &bar {
                b.inc(t.pixels);
            }
        };
        // The GPU goes first: lavapipe's threads run slower after a rayon
        // render in the same process (see `vitrum bench`).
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
        let renderer = gpu::GpuRenderer::new(scene, &options)?;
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
        let cpu = cpu::render(scene, &cpu_options)?;
        if let Some(b) = &bar {
            b.finish_and_clear();
        }

        let d = difference(&cpu.image, &gpu.image)?;
        let threads = rayon::current_num_threads();
        let cpu_name = format!("cpu (f64, {threads} threads)");
        let gpu_name = format!("gpu ({})", renderer.adapter_name());
        print_side_by_side(&cpu_name, &gpu_name, &cpu, &gpu)?;
        print_errors(a, &d)?;
        let encoding = match scene.render.encoding {
            vitrum::scene::Encoding::Linear => "linear",
            vitrum::scene::Encoding::Srgb => "sRGB",
        };
        outln!("{:<18} both {encoding}, compared as stored", "colour space")?;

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
        let page = if a.outputs.any() {
            let source = self
                .file
                .as_ref()
                .map_or(format!("built-in scene {name}"), |f| {
                    f.display().to_string()
                });
            let setup = vec![
                ("GPU adapter".to_string(), renderer.adapter_name()),
                ("GPU driver".to_string(), renderer.driver()),
                ("CPU threads".to_string(), threads.to_string()),
                ("scene".to_string(), source.clone()),
                ("size".to_string(), format!("{}x{}", r.width, r.height)),
                ("depth".to_string(), r.max_depth.to_string()),
                (
                    "samples per pixel".to_string(),
                    (r.samples * r.samples).to_string(),
                ),
                ("shadows".to_string(), r.shadows.name().to_string()),
                ("cutoff".to_string(), r.cutoff.to_string()),
                ("encoding".to_string(), encoding.to_string()),
            ];
            Some(Page::new(
                name.clone(),
                source,
                (
                    &cpu.image,
                    (
                        format!("CPU reference (f64, {threads} threads)"),
                        Some(Timing::of(&cpu)),
                    ),
                ),
                (
                    &gpu.image,
                    (
                        format!("GPU ({})", renderer.adapter_name()),
                        Some(Timing::of(&gpu)),
                    ),
                ),
                d,
                a.diff_scale,
                limit_rows(a),
                broken.clone(),
                setup,
            )?)
        } else {
            None
        };
        Ok(Checked {
            name: name.clone(),
            failures: broken,
            page,
        })
    }
}
