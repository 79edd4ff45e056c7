//! How far apart two images of the same size are: pixel statistics, NVIDIA's
//! FLIP, limits a comparison can be held to, and two images of where they
//! differ (a FLIP magma map and a heat map of absolute error).
//!
//! Either image may be 8-bit or float (see [`Pixels`]). A NaN or infinite
//! channel in either makes its pixel *maximally wrong*: every channel counts
//! as a full-scale (255-level) error in the RMSE, the maximum and the shares,
//! its FLIP value is 1, it is counted in [`Difference::non_finite`], and the
//! diff images paint it pure green, a colour neither map otherwise uses.
//!
//! **What FLIP sees.** `nv-flip` takes 8-bit values and decodes them as sRGB.
//! vitrum's files hold linear values with no gamma, but they are displayed as
//! they are, so a screen decodes them as sRGB too: handing FLIP the bytes
//! unchanged measures the difference a person sees looking at the two files,
//! which is what FLIP is for. Re-encoding them to sRGB first would instead
//! measure images nobody looks at. Float images are first quantised as the
//! tracer quantises (see [`Pixels::to_rgb8`]), so FLIP judges them as the
//! 8-bit image they would become. FLIP runs at
//! [`nv_flip::DEFAULT_PIXELS_PER_DEGREE`] (67: a 4K 32" screen seen from
//! 70 cm), with the first image as FLIP's reference.

use std::fmt;

use super::{Image, Pixels};
use crate::Error;

/// A pixel whose largest channel error exceeds this many levels is *bad* for
/// [`Thresholds::max_bad_share`]. One level is the rounding two correct
/// tracers may disagree by when a value sits near a quantisation step; two or
/// more is a real difference.
pub const BAD_LEVELS: u8 = 1;

/// Painted where a pixel is non-finite in either image: no magma or heat
/// colour is pure green.
pub const NON_FINITE_COLOR: [u8; 3] = [0, 255, 0];

/// How two images differ, in 8-bit levels unless said otherwise.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    pub pixels: usize,
    /// Largest absolute channel difference, in whole levels: exact for 8-bit
    /// images, rounded up for floats (so any difference shows), at most 255.
    pub max_abs: u8,
    /// Largest absolute channel difference in [0, 1] units, unrounded
    /// (1.0 for a non-finite pixel; may exceed 1 between HDR floats).
    pub max_error: f64,
    /// Root mean square error over all channels, in [0, 1] units.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB, peak 1 (infinite when identical).
    pub psnr: f64,
    /// Pixels with some channel off by more than 1, 2 and 4 levels.
    pub over_1: usize,
    pub over_2: usize,
    pub over_4: usize,
    /// Pixels with a NaN or infinite channel in either image.
    pub non_finite: usize,
    /// Mean of the per-pixel FLIP error, 0 (identical) to 1.
    pub flip_mean: f64,
    /// 99th percentile (nearest rank) of the per-pixel FLIP error.
    pub flip_p99: f64,
}

impl Difference {
    /// Share of pixels with some channel off by more than `levels` (1, 2 or 4).
    pub fn share_over(&self, levels: u8) -> f64 {
        let n = match levels {
            1 => self.over_1,
            2 => self.over_2,
            4 => self.over_4,
            _ => panic!("share_over takes 1, 2 or 4"),
        };
        n as f64 / self.pixels.max(1) as f64
    }
}

fn same_size(a: &(impl Pixels + ?Sized), b: &(impl Pixels + ?Sized)) -> Result<(), Error> {
    if a.width() != b.width() || a.height() != b.height() {
        return Err(Error::SizeMismatch(format!(
            "{}x{} against {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    Ok(())
}

/// Per-channel absolute errors of pixel `i` in levels, or `None` where either
/// image is non-finite there.
fn pixel_error(
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
    i: usize,
) -> Option<[f64; 3]> {
    let e = [0, 1, 2].map(|c| (a.level(i, c) - b.level(i, c)).abs());
    e.iter().all(|v| v.is_finite()).then_some(e)
}

/// Compares two images of the same size (see the module notes on FLIP and
/// non-finite pixels).
pub fn difference(
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
) -> Result<Difference, Error> {
    same_size(a, b)?;
    let pixels = a.width() as usize * a.height() as usize;
    let (mut sq, mut max_levels) = (0.0, 0.0_f64);
    let (mut over, mut non_finite) = ([0usize; 3], 0);
    for i in 0..pixels {
        let e = pixel_error(a, b, i).unwrap_or_else(|| {
            non_finite += 1;
            [255.0; 3]
        });
        sq += e.iter().map(|v| (v / 255.0).powi(2)).sum::<f64>();
        let m = e[0].max(e[1]).max(e[2]);
        max_levels = max_levels.max(m);
        for (n, limit) in over.iter_mut().zip([1.0, 2.0, 4.0]) {
            *n += usize::from(m > limit);
        }
    }
    let rmse = (sq / (3 * pixels.max(1)) as f64).sqrt();
    let flip = flip_errors(a, b);
    Ok(Difference {
        pixels,
        max_abs: max_levels.ceil().min(255.0) as u8,
        max_error: max_levels / 255.0,
        rmse,
        psnr: if rmse > 0.0 {
            -20.0 * rmse.log10()
        } else {
            f64::INFINITY
        },
        over_1: over[0],
        over_2: over[1],
        over_4: over[2],
        non_finite,
        flip_mean: flip.iter().map(|&v| f64::from(v)).sum::<f64>() / pixels.max(1) as f64,
        flip_p99: percentile(&flip, 0.99),
    })
}

/// The per-pixel FLIP error, 1 where either image is non-finite. The sizes
/// must already match.
fn flip_errors(a: &(impl Pixels + ?Sized), b: &(impl Pixels + ?Sized)) -> Vec<f32> {
    let (w, h) = (a.width(), a.height());
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &a.to_rgb8());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &b.to_rgb8());
    let mut errors = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec();
    for (i, e) in errors.iter_mut().enumerate() {
        if pixel_error(a, b, i).is_none() {
            *e = 1.0;
        }
    }
    errors
}

/// The per-pixel FLIP error (row-major, 0 to 1), 1 where either image is
/// non-finite: what [`Difference::flip_mean`] averages, for a report that
/// lists the worst pixels.
pub fn flip_per_pixel(
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
) -> Result<Vec<f32>, Error> {
    same_size(a, b)?;
    Ok(flip_errors(a, b))
}

/// Nearest-rank percentile `p` in (0, 1] of `values`; 0 for none.
fn percentile(values: &[f32], p: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f32::total_cmp);
    let rank = (p * sorted.len() as f64).ceil() as usize;
    f64::from(sorted[rank.clamp(1, sorted.len()) - 1])
}

/// FLIP's error map through its magma colour map (black where equal, through
/// purple and orange to pale yellow at 1), non-finite pixels pure green.
pub fn flip_map(a: &(impl Pixels + ?Sized), b: &(impl Pixels + ?Sized)) -> Result<Image, Error> {
    same_size(a, b)?;
    let (w, h) = (a.width(), a.height());
    let errors = flip_errors(a, b);
    if errors.is_empty() {
        return Ok(Image::from_rgb8(w, h, Vec::new()));
    }
    let map = nv_flip::FlipImageFloat::with_data(w, h, &errors);
    let mut rgb8 = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    paint_non_finite(a, b, &mut rgb8);
    Ok(Image::from_rgb8(w, h, rgb8))
}

fn paint_non_finite(a: &(impl Pixels + ?Sized), b: &(impl Pixels + ?Sized), rgb8: &mut [u8]) {
    for (i, px) in rgb8.chunks_exact_mut(3).enumerate() {
        if pixel_error(a, b, i).is_none() {
            px.copy_from_slice(&NON_FINITE_COLOR);
        }
    }
}

/// A heat map of the largest per-channel difference: black where equal,
/// through red and yellow to white at `full_scale` levels and above;
/// non-finite pixels pure green.
pub fn heat_map(
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
    full_scale: u8,
) -> Result<Image, Error> {
    same_size(a, b)?;
    let scale = f64::from(full_scale.max(1));
    let pixels = a.width() as usize * a.height() as usize;
    let mut out = Vec::with_capacity(3 * pixels);
    for i in 0..pixels {
        let m = pixel_error(a, b, i).map_or(255.0, |e| e[0].max(e[1]).max(e[2]));
        let x = (m / scale).min(1.0);
        let ramp = |lo: f64| ((x - lo) * 3.0).clamp(0.0, 1.0);
        out.extend(
            [ramp(0.0), ramp(1.0 / 3.0), ramp(2.0 / 3.0)].map(|v| (v * 255.0).round() as u8),
        );
    }
    paint_non_finite(a, b, &mut out);
    Ok(Image::from_rgb8(a.width(), a.height(), out))
}

/// Limits a comparison must stay within; `None` checks nothing. Non-finite
/// pixels fail the check unless allowed: they are never a correct render.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Thresholds {
    /// Largest allowed [`Difference::flip_mean`].
    pub max_flip_mean: Option<f64>,
    /// Largest allowed [`Difference::flip_p99`].
    pub max_flip_p99: Option<f64>,
    /// Largest allowed share, in [0, 1], of pixels off by more than
    /// [`BAD_LEVELS`] (one level) in some channel.
    pub max_bad_share: Option<f64>,
    /// Let NaN or infinite pixels pass (they still count as bad and FLIP 1).
    pub allow_non_finite: bool,
}

/// The figures a [`Thresholds`] can limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    FlipMean,
    FlipP99,
    BadShare,
    NonFinite,
}

/// One limit a comparison went over.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceeded {
    pub limit: Limit,
    /// The measured figure and the largest it was allowed to be.
    pub value: f64,
    pub max: f64,
}

impl fmt::Display for Exceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (value, max) = (self.value, self.max);
        match self.limit {
            Limit::FlipMean => write!(f, "flip mean {value:.6} > {max}"),
            Limit::FlipP99 => write!(f, "flip p99 {value:.6} > {max}"),
            Limit::BadShare => write!(
                f,
                "{:.4}% of pixels off by more than {BAD_LEVELS}/255 > {}%",
                100.0 * value,
                100.0 * max
            ),
            Limit::NonFinite => write!(f, "{value} non-finite pixel(s)"),
        }
    }
}

impl Thresholds {
    /// The limits `d` goes over, in the order of [`Limit`]; empty when it
    /// passes.
    pub fn check(&self, d: &Difference) -> Vec<Exceeded> {
        let non_finite_max = (!self.allow_non_finite).then_some(0.0);
        [
            (Limit::FlipMean, d.flip_mean, self.max_flip_mean),
            (Limit::FlipP99, d.flip_p99, self.max_flip_p99),
            (
                Limit::BadShare,
                d.share_over(BAD_LEVELS),
                self.max_bad_share,
            ),
            (Limit::NonFinite, d.non_finite as f64, non_finite_max),
        ]
        .into_iter()
        .filter_map(|(limit, value, max)| {
            let max = max?;
            (value > max).then_some(Exceeded { limit, value, max })
        })
        .collect()
    }
}
