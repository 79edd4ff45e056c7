//! False-colour images of per-pixel figures (rays traced, depth reached):
//! where the time goes, at a glance.

use super::Image;

/// A perceptually ordered ramp: black, blue, magenta, orange, yellow, white.
const RAMP: [[f64; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [0.10, 0.10, 0.60],
    [0.65, 0.15, 0.60],
    [0.95, 0.45, 0.15],
    [1.0, 0.90, 0.20],
    [1.0, 1.0, 1.0],
];

/// The ramp's colour at `x` in [0, 1].
pub fn ramp(x: f64) -> [u8; 3] {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let f = x * (RAMP.len() - 1) as f64;
    let i = (f.floor() as usize).min(RAMP.len() - 2);
    let t = f - i as f64;
    let mut out = [0u8; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let v = RAMP[i][c] * (1.0 - t) + RAMP[i + 1][c] * t;
        *o = (v * 255.0).round() as u8;
    }
    out
}

/// Maps `values` (row-major, `width * height`) to the ramp, 0 at black and
/// `full` (or more) at white.
pub fn false_color(width: u32, height: u32, values: &[f64], full: f64) -> Image {
    let full = if full > 0.0 { full } else { 1.0 };
    let rgb8 = values.iter().flat_map(|&v| ramp(v / full)).collect();
    Image::from_rgb8(width, height, rgb8)
}
