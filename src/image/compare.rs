//! Pixel statistics between two images of the same size, and a heat map of
//! their absolute difference.

use super::Image;
use crate::Error;

/// How two images differ, channel by channel in 8-bit levels.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    pub pixels: usize,
    /// Largest absolute difference over all channels.
    pub max_abs: u8,
    /// Root mean square error over all channels, in [0, 1] units.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (infinite for identical images).
    pub psnr: f64,
    /// Pixels with some channel off by more than 1, 2 and 4 levels.
    pub over_1: usize,
    pub over_2: usize,
    pub over_4: usize,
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

fn same_size(a: &Image, b: &Image) -> Result<(), Error> {
    if a.width != b.width || a.height != b.height {
        return Err(Error::Setting {
            key: "image size".into(),
            message: format!(
                "images differ in size: {}x{} against {}x{}",
                a.width, a.height, b.width, b.height
            ),
        });
    }
    Ok(())
}

/// Compares two images of the same size.
pub fn difference(a: &Image, b: &Image) -> Result<Difference, Error> {
    same_size(a, b)?;
    let mut d = Difference {
        pixels: (a.width * a.height) as usize,
        max_abs: 0,
        rmse: 0.0,
        psnr: f64::INFINITY,
        over_1: 0,
        over_2: 0,
        over_4: 0,
    };
    let mut sq = 0.0;
    for (pa, pb) in a.rgb8.chunks_exact(3).zip(b.rgb8.chunks_exact(3)) {
        let m = (0..3)
            .map(|c| pa[c].abs_diff(pb[c]))
            .max()
            .expect("3 channels");
        for c in 0..3 {
            let e = (f64::from(pa[c]) - f64::from(pb[c])) / 255.0;
            sq += e * e;
        }
        d.max_abs = d.max_abs.max(m);
        d.over_1 += usize::from(m > 1);
        d.over_2 += usize::from(m > 2);
        d.over_4 += usize::from(m > 4);
    }
    d.rmse = (sq / (3 * d.pixels.max(1)) as f64).sqrt();
    if d.rmse > 0.0 {
        d.psnr = -20.0 * d.rmse.log10();
    }
    Ok(d)
}

/// A heat map of the largest per-channel difference: black where equal,
/// through red and yellow to white at `full_scale` levels and above.
pub fn heat_map(a: &Image, b: &Image, full_scale: u8) -> Result<Image, Error> {
    same_size(a, b)?;
    let scale = f64::from(full_scale.max(1));
    let mut out = Vec::with_capacity(a.rgb8.len());
    for (pa, pb) in a.rgb8.chunks_exact(3).zip(b.rgb8.chunks_exact(3)) {
        let m = (0..3)
            .map(|c| pa[c].abs_diff(pb[c]))
            .max()
            .expect("3 channels");
        let x = (f64::from(m) / scale).min(1.0);
        let ramp = |lo: f64| ((x - lo) * 3.0).clamp(0.0, 1.0);
        out.extend(
            [ramp(0.0), ramp(1.0 / 3.0), ramp(2.0 / 3.0)].map(|v| (v * 255.0).round() as u8),
        );
    }
    Ok(Image::from_rgb8(a.width, a.height, out))
}
