//! `vitrum check`: scenes on the CPU reference and the GPU path, their
//! times and every error figure side by side, the three images written per
//! scene, optional HTML, JUnit and JSON reports, and a non-zero exit when
//! the GPU strays past the thresholds on any scene (what CI runs).

mod print;
mod scene;

use std::path::{Path, PathBuf};

use clap::Args;

use super::common::{GpuAndProgress, Overrides, check_gpu_tile, limit};
use super::report::{self, ReportArgs};
use vitrum::Error;
use vitrum::image::{Difference, Image, Thresholds};

#[derive(Args)]
pub struct CheckArgs {
    /// Scene files (TOML, or glTF .gltf/.glb) or folders of them, each
    /// checked in turn; default the built-in glass scene.
    pub files: Vec<PathBuf>,
    /// Built-in scene to check (see `vitrum scenes`).
    #[arg(long, conflicts_with = "files")]
    pub scene: Option<String>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Folder for cpu.png, gpu.png and diff.png (with several scenes, one
    /// subfolder per scene).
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
    #[command(flatten)]
    pub outputs: ReportArgs,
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

/// The limits as the report's pages list them: (figure, limit).
fn limit_rows(a: &CheckArgs) -> Vec<(String, String)> {
    let mut out = vec![(
        format!("pixels > {}/255", vitrum::image::BAD_LEVELS),
        format!("{}%", a.max_bad),
    )];
    if let Some(m) = a.max_abs {
        out.push(("max error".into(), format!("{m}/255")));
    }
    if let Some(m) = a.max_flip {
        out.push(("FLIP mean".into(), m.to_string()));
    }
    if let Some(m) = a.max_flip_p99 {
        out.push(("FLIP p99".into(), m.to_string()));
    }
    out.push(("non-finite pixels".into(), "0".into()));
    out
}

/// The scene files the arguments name: each file as given, each folder's
/// scene files (.toml, .gltf, .glb) in name order; `[None]` for a built-in.
fn scene_files(files: &[PathBuf]) -> Result<Vec<Option<PathBuf>>, Error> {
    if files.is_empty() {
        return Ok(vec![None]);
    }
    let mut out = Vec::new();
    for path in files {
        if !path.is_dir() {
            out.push(Some(path.clone()));
            continue;
        }
        let fail = |message: String| Error::Input {
            path: path.clone(),
            message,
        };
        let mut found: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| fail(e.to_string()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                        ["toml", "gltf", "glb"]
                            .iter()
                            .any(|x| e.eq_ignore_ascii_case(x))
                    })
            })
            .collect();
        if found.is_empty() {
            return Err(fail("holds no scene files (.toml, .gltf or .glb)".into()));
        }
        found.sort();
        out.extend(found.into_iter().map(Some));
    }
    Ok(out)
}

/// Creates `dir` (the images' folder), refusing a file in its place.
fn make_out_dir(dir: &Path) -> Result<(), Error> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Output {
            path: dir.to_path_buf(),
            message: "it is a file, not a folder: --out-dir names the folder that cpu.png, \
                      gpu.png and diff.png go in"
                .into(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::Output {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })
}

pub fn run(a: &CheckArgs) -> Result<(), Error> {
    check_gpu_tile(a.gpu.gpu_tile)?;
    limit("--max-bad", Some(a.max_bad), 100.0)?;
    limit("--max-flip", a.max_flip, 1.0)?;
    limit("--max-flip-p99", a.max_flip_p99, 1.0)?;
    // Every scene loads, and every output is checked, before the first
    // render: a bad file late in the list fails now, not after an hour.
    let mut scenes = Vec::new();
    for file in scene_files(&a.files)? {
        scenes.push(scene::Loaded::new(file, &a.scene, &a.overrides)?);
    }
    let names: Vec<&str> = scenes.iter().map(|s| s.name.as_str()).collect();
    let folders = if scenes.len() == 1 {
        vec![String::new()]
    } else {
        report::folders(&names)
    };
    // Two scenes of one name (a/glass.toml, b/glass.toml) are told apart by
    // their folders' names, in the printout and the reports alike.
    let shared: Vec<bool> = (0..scenes.len())
        .map(|i| scenes.iter().filter(|s| s.name == scenes[i].name).count() > 1)
        .collect();
    for ((s, folder), shared) in scenes.iter_mut().zip(&folders).zip(shared) {
        if shared {
            s.name = folder.clone();
        }
    }
    make_out_dir(&a.out_dir)?;
    for folder in &folders {
        make_out_dir(&a.out_dir.join(folder))?;
    }
    if let Some(dir) = &a.outputs.report {
        // Both name a diff.png: the report's would replace check's heat map.
        if dir.canonicalize().ok() == a.out_dir.canonicalize().ok() {
            return Err(super::common::setting(
                "--report",
                format!(
                    "{} is also the --out-dir folder: give the report a folder of its own",
                    dir.display()
                ),
            ));
        }
    }
    let inputs: Vec<&Path> = scenes.iter().flat_map(scene::Loaded::inputs).collect();
    for (s, folder) in scenes.iter().zip(&folders) {
        s.check_outputs(&a.out_dir.join(folder), &inputs)?;
    }
    a.outputs
        .check_before(&report::planned_files(&folders), inputs.iter().copied())?;

    let mut checked = Vec::new();
    for (i, (s, folder)) in scenes.iter().zip(&folders).enumerate() {
        if i > 0 {
            outln!()?;
        }
        checked.push(s.check(a, &a.out_dir.join(folder))?);
    }
    if a.outputs.any() {
        let pages: Vec<report::Page> = checked.iter_mut().filter_map(|c| c.page.take()).collect();
        a.outputs.write(&pages, "vitrum check", "vitrum check")?;
    }

    let failed: Vec<&scene::Checked> = checked.iter().filter(|c| !c.failures.is_empty()).collect();
    if let [only] = checked.as_slice() {
        if failed.is_empty() {
            outln!("ok: the GPU matches the CPU reference within the thresholds")?;
            return Ok(());
        }
        return Err(Error::Threshold(format!(
            "the GPU differs from the CPU reference: {}",
            only.failures.join("; ")
        )));
    }
    outln!()?;
    for c in &checked {
        let verdict = if c.failures.is_empty() {
            "ok  "
        } else {
            "FAIL"
        };
        outln!("{verdict} {}", c.name)?;
    }
    if failed.is_empty() {
        outln!(
            "ok: the GPU matches the CPU reference within the thresholds on all {} scenes",
            checked.len()
        )?;
        return Ok(());
    }
    let list: Vec<String> = failed
        .iter()
        .map(|c| format!("{} ({})", c.name, c.failures.join("; ")))
        .collect();
    Err(Error::Threshold(format!(
        "the GPU differs from the CPU reference on {} of {} scenes: {}",
        failed.len(),
        checked.len(),
        list.join(", ")
    )))
}
