//! Generates `scenes/wood.png`, the file texture of `scenes/wood.toml`: growth
//! rings bent by a slow wave and periodic value noise, with fine grain streaks
//! along them. Deterministic (an integer hash, no random crates) and seamless,
//! so the table can repeat it without visible joins.
//!
//! ```text
//! cargo run --release --example wood_texture [-- OUTPUT.png]
//! ```

use std::f64::consts::TAU;
use std::path::PathBuf;

/// Texture size in texels.
const SIZE: u32 = 128;
/// Growth rings across the texture's height; an integer keeps it seamless.
const RINGS: f64 = 7.0;

/// A hash of a lattice point to [0, 1) (the finaliser of splitmix64).
fn hash(x: i64, y: i64, seed: u64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ seed.wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 30;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 27;
    h = h.wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^= h >> 31;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// Value noise on a lattice of `px x py` cells that wraps around, sampled at
/// (u, v) in [0, 1)^2: the same value at u and u + 1, so the texture tiles.
fn noise(u: f64, v: f64, px: i64, py: i64, seed: u64) -> f64 {
    let (x, y) = (u * px as f64, v * py as f64);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    // Smoothstep weights hide the lattice.
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (ix, iy) = (x0 as i64, y0 as i64);
    let at = |dx: i64, dy: i64| hash((ix + dx).rem_euclid(px), (iy + dy).rem_euclid(py), seed);
    let top = at(0, 0) + (at(1, 0) - at(0, 0)) * sx;
    let bottom = at(0, 1) + (at(1, 1) - at(0, 1)) * sx;
    top + (bottom - top) * sy
}

/// Four octaves of noise, each twice as fine and half as strong, in [0, 1).
fn fbm(u: f64, v: f64, px: i64, py: i64, seed: u64) -> f64 {
    let (mut sum, mut total) = (0.0, 0.0);
    let mut weight = 0.5;
    let mut scale = 1;
    for octave in 0..4 {
        sum += weight * noise(u, v, px * scale, py * scale, seed + octave);
        total += weight;
        weight *= 0.5;
        scale *= 2;
    }
    sum / total
}

/// The linear RGB colour of the wood at (u, v) in [0, 1)^2; the grain runs along u.
fn wood(u: f64, v: f64) -> [f64; 3] {
    // Ring coordinate: straight rings across v, bent by a slow wave along u
    // (whole periods, so it tiles) and by coarse noise (knots, uneven growth).
    let bend = 0.2 * (TAU * u + 1.3).sin() + 1.1 * fbm(u, v, 2, 2, 1);
    let ring = (v * RINGS + bend).rem_euclid(1.0);
    // Late wood: a narrow dark band at the end of each year's growth.
    let late = ((ring - 0.78) / 0.22).clamp(0.0, 1.0);
    let band = late * late * (3.0 - 2.0 * late) * (1.0 - ((ring - 0.92) / 0.08).clamp(0.0, 1.0));
    // Grain: streaks stretched along u (few cells) and fine across v (many).
    let grain = 0.7 * noise(u, v, 4, 64, 7) + 0.3 * noise(u, v, 8, 128, 8);
    // Each ring's early wood is a little lighter or darker than the next.
    let year = (v * RINGS + bend).floor() as i64;
    let tone = hash(year.rem_euclid(RINGS as i64), 0, 3) - 0.5;
    let dark = (0.7 * band + 0.35 * (grain - 0.5) + 0.15 * tone + 0.15).clamp(0.0, 1.0);
    let light = [0.80, 0.58, 0.34];
    let deep = [0.40, 0.22, 0.10];
    std::array::from_fn(|c| light[c] + (deep[c] - light[c]) * dark)
}

fn main() -> Result<(), image::ImageError> {
    let out = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wood.png")),
        PathBuf::from,
    );
    let img = image::RgbImage::from_fn(SIZE, SIZE, |x, y| {
        // Texel centres; row 0 is the top, where v = 1 (docs/model.md §8).
        let u = (f64::from(x) + 0.5) / f64::from(SIZE);
        let v = 1.0 - (f64::from(y) + 0.5) / f64::from(SIZE);
        image::Rgb(wood(u, v).map(|c| (255.0 * c + 0.5).floor() as u8))
    });
    img.save(&out)?;
    println!("{}: {SIZE}x{SIZE} wood texture", out.display());
    Ok(())
}
