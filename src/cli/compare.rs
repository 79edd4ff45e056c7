//! `vitrum compare`: every error figure between two images in one block, an
//! optional diff image, and limits that fail the exit code for CI.

use std::path::{Path, PathBuf};

use clap::Args;

use super::common::limit;
use super::report::{self, Page, ReportArgs};
use vitrum::Error;
use vitrum::image::{
    self, AnyImage, BAD_LEVELS, Converted, Difference, Formats, Pixels, Thresholds, difference,
    flip_map, heat_map,
};

/// Report column where values start: one space after the longest label.
const LABEL: usize = "non-finite pixels: ".len();

/// The heat map's white point, in levels: small errors stay visible.
const HEAT_FULL_SCALE: u8 = 32;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum DiffMap {
    /// FLIP's per-pixel error through its magma colour map.
    #[default]
    Flip,
    /// Largest absolute channel error: black, red, yellow, white at 32/255.
    Heat,
}

#[derive(Args)]
pub struct CompareArgs {
    /// The reference image (png, bmp, ppm, tga, jpg or exr).
    pub a: PathBuf,
    /// The image to test against it, of the same size.
    pub b: PathBuf,
    /// Write a colour-mapped image of where they differ here (non-finite
    /// pixels pure green).
    #[arg(long, value_name = "DIFF.png")]
    pub diff: Option<PathBuf>,
    /// What --diff shows.
    #[arg(long, value_enum, default_value_t = DiffMap::Flip)]
    pub diff_map: DiffMap,
    /// The heat map's white point in 8-bit levels, 1..=255 (with
    /// `--diff-map heat`): an error of this much or more is white.
    #[arg(long, value_name = "LEVELS", default_value_t = HEAT_FULL_SCALE,
          value_parser = clap::value_parser!(u8).range(1..))]
    pub diff_scale: u8,
    /// Fail when the mean FLIP error is above this (0 to 1).
    #[arg(long, value_name = "X")]
    pub max_flip: Option<f64>,
    /// Fail when the 99th-percentile FLIP error is above this (0 to 1).
    #[arg(long, value_name = "X")]
    pub max_flip_p99: Option<f64>,
    /// Fail when more than this percentage (0..=100) of pixels is off by
    /// more than 1/255 in some channel (as in `check`).
    #[arg(long, value_name = "PERCENT")]
    pub max_bad: Option<f64>,
    /// Do not fail on NaN or infinite pixels (they are still reported).
    #[arg(long)]
    pub allow_non_finite: bool,
    #[command(flatten)]
    pub outputs: ReportArgs,
}

/// The first NaN or infinite pixel of a float image, as (x, y), and how
/// many there are.
fn non_finite(image: &AnyImage) -> Option<((u32, u32), usize)> {
    let AnyImage::Float(f) = image else {
        return None;
    };
    let bad: Vec<usize> = (0..f.rgb.len())
        .filter(|&i| f.rgb[i].iter().any(|v| !v.is_finite()))
        .collect();
    let first = *bad.first()?;
    let w = f.width as usize;
    Some((((first % w) as u32, (first / w) as u32), bad.len()))
}

/// The report's page for `a` against `b` as compared (`d` is theirs).
fn page(
    args: &CompareArgs,
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
    d: &Difference,
    thresholds: &Thresholds,
    spaces: &str,
) -> Result<Page, Error> {
    let mut limits = Vec::new();
    if let Some(m) = thresholds.max_flip_mean {
        limits.push(("FLIP mean".to_string(), m.to_string()));
    }
    if let Some(m) = thresholds.max_flip_p99 {
        limits.push(("FLIP p99".to_string(), m.to_string()));
    }
    if let Some(m) = args.max_bad {
        limits.push((format!("pixels > {BAD_LEVELS}/255"), format!("{m}%")));
    }
    if !thresholds.allow_non_finite {
        limits.push(("non-finite pixels".to_string(), "0".to_string()));
    }
    let failures = thresholds
        .check(d)
        .iter()
        .map(ToString::to_string)
        .collect();
    let (pa, pb) = (args.a.display().to_string(), args.b.display().to_string());
    Page::new(
        format!("{pa} vs {pb}"),
        format!("vitrum compare {pa} {pb}"),
        (a, (format!("{pa} (reference)"), None)),
        (b, (pb.clone(), None)),
        d.clone(),
        args.diff_scale,
        limits,
        failures,
        vec![("colour space".to_string(), spaces.to_string())],
    )
}

pub fn run(args: &CompareArgs) -> Result<(), Error> {
    let thresholds = Thresholds {
        max_flip_mean: limit("--max-flip", args.max_flip, 1.0)?,
        max_flip_p99: limit("--max-flip-p99", args.max_flip_p99, 1.0)?,
        max_bad_share: limit("--max-bad", args.max_bad, 100.0)?.map(|p| p / 100.0),
        allow_non_finite: args.allow_non_finite,
    };
    if let Some(path) = &args.diff {
        // A bad extension or folder fails before the work, not after it.
        image::check_output(path, Formats::Image)?;
        image::refuse_overwrite(path, [args.a.as_path(), args.b.as_path()])?;
    }
    let inputs = [args.a.as_path(), args.b.as_path()];
    args.outputs
        .check_before(&report::planned_files(&[String::new()]), inputs)?;
    let (a, b) = (AnyImage::load(&args.a)?, AnyImage::load(&args.b)?);
    if (a.width(), a.height()) != (b.width(), b.height()) {
        return Err(Error::SizeMismatch(format!(
            "{} is {}x{} but {} is {}x{}",
            args.a.display(),
            a.width(),
            a.height(),
            args.b.display(),
            b.width(),
            b.height()
        )));
    }
    if args.outputs.report.is_some() {
        for (path, image) in [(&args.a, &a), (&args.b, &b)] {
            if let Some(((x, y), n)) = non_finite(image) {
                return Err(Error::Input {
                    path: path.clone(),
                    message: format!(
                        "{n} pixel(s) are NaN or infinite (the first at {x},{y}), which a report \
                         cannot show: compare without --report to count them"
                    ),
                });
            }
        }
    }
    // Compared in the space the images are in; a linear and an sRGB image
    // meet in linear (the sRGB one decoded); an untagged one as stored.
    let (space_a, how_a) = image::space_of(&args.a);
    let (space_b, how_b) = image::space_of(&args.b);
    let known = space_a.is_linear().zip(space_b.is_linear());
    // Which image, if either, is decoded from sRGB to meet the other.
    let decode_a = known.is_some_and(|(x, y)| x != y) && space_b.is_linear() == Some(true);
    let decode_b = known.is_some_and(|(x, y)| x != y) && !decode_a;
    let how = match (decode_a, decode_b) {
        (true, _) => format!("compared in linear: {} decoded from sRGB", args.a.display()),
        (_, true) => format!("compared in linear: {} decoded from sRGB", args.b.display()),
        _ => "compared as stored".to_string(),
    };
    let (ca, cb) = (
        Converted {
            image: &a,
            to_linear: true,
        },
        Converted {
            image: &b,
            to_linear: true,
        },
    );
    let spaces = format!(
        "{} ({how_a}) and {} ({how_b}); {how}",
        space_a.name(),
        space_b.name()
    );
    let d = match (decode_a, decode_b) {
        (true, _) => difference(&ca, &b)?,
        (_, true) => difference(&a, &cb)?,
        _ => difference(&a, &b)?,
    };
    out!("{}", report(&args.a, &args.b, &a, &d, &spaces))?;
    if let Some(path) = &args.diff {
        let map = match args.diff_map {
            DiffMap::Flip => flip_map(&a, &b)?,
            DiffMap::Heat => heat_map(&a, &b, args.diff_scale)?,
        };
        map.save(path)?;
        outln!("{:<LABEL$}{}", "diff image:", path.display())?;
    }
    if args.outputs.any() {
        let page = match (decode_a, decode_b) {
            (true, _) => page(args, &ca, &b, &d, &thresholds, &spaces)?,
            (_, true) => page(args, &a, &cb, &d, &thresholds, &spaces)?,
            _ => page(args, &a, &b, &d, &thresholds, &spaces)?,
        };
        args.outputs
            .write(&[page], "vitrum compare", "vitrum compare")?;
    }
    let failed = thresholds.check(&d);
    if failed.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = failed.iter().map(ToString::to_string).collect();
    Err(Error::Threshold(list.join("; ")))
}

/// One figure a line, labels aligned.
fn report(pa: &Path, pb: &Path, a: &AnyImage, d: &Difference, spaces: &str) -> String {
    let share = |n: usize| {
        format!(
            "{:.4}% ({n} of {})",
            100.0 * n as f64 / d.pixels.max(1) as f64,
            d.pixels
        )
    };
    let levels = 255.0 * d.max_error;
    let max = if levels.fract() == 0.0 {
        format!("{levels}/255")
    } else {
        format!("{levels:.3}/255")
    };
    let psnr = if d.psnr.is_finite() {
        format!("{:.2} dB", d.psnr)
    } else {
        "inf (identical)".into()
    };
    let lines = [
        (
            "images",
            format!(
                "{} (reference) and {}, {}x{}",
                pa.display(),
                pb.display(),
                a.width(),
                a.height()
            ),
        ),
        ("colour space", spaces.to_string()),
        ("rmse", format!("{:.6}", d.rmse)),
        ("psnr", psnr),
        ("max abs error", format!("{max} ({:.6})", d.max_error)),
        ("pixels > 1/255", share(d.over_1)),
        ("pixels > 2/255", share(d.over_2)),
        ("pixels > 4/255", share(d.over_4)),
        ("flip mean", format!("{:.6}", d.flip_mean)),
        ("flip p99", format!("{:.6}", d.flip_p99)),
        ("non-finite pixels", d.non_finite.to_string()),
    ];
    lines
        .iter()
        .map(|(k, v)| format!("{:<LABEL$}{v}\n", format!("{k}:")))
        .collect()
}
