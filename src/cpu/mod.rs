//! The CPU reference tracer: recursive, f64, parallel over rows with rayon and
//! deterministic whatever the thread count.

mod geometry;
mod trace;

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

pub use geometry::{Geometry, Hit, OFFSET_REL, Ray};
pub use trace::{RayCounts, Tracer, fresnel};

use crate::Error;
use crate::image::Image;
use crate::scene::Scene;

/// How to run the CPU tracer.
#[derive(Clone, Copy, Default)]
pub struct CpuOptions<'a> {
    /// Worker threads; `None` uses rayon's default (one per core).
    pub threads: Option<usize>,
    /// Called with the number of rows finished since the last call.
    pub progress: Option<&'a (dyn Fn(u64) + Sync)>,
}

/// What a render produced and what it cost.
#[derive(Clone, Debug)]
pub struct Render {
    pub image: Image,
    pub rays: RayCounts,
    pub seconds: f64,
}

impl Render {
    /// Million rays (primary + secondary + shadow) per second.
    pub fn mrays_per_second(&self) -> f64 {
        self.rays.total() as f64 / self.seconds.max(1e-9) / 1e6
    }
}

/// Renders one pixel sample: the clamped intensity of a primary ray.
pub fn sample(tracer: &Tracer, px: f64, py: f64, counts: &mut RayCounts) -> DVec3 {
    let s = tracer.scene;
    let dir = s.camera.direction(s.render.width, s.render.height, px, py);
    counts.primary += 1;
    let ray = Ray {
        origin: s.camera.eye,
        dir,
    };
    tracer
        .trace(ray, s.camera.medium, 0, 1.0, counts)
        .clamp(DVec3::ZERO, DVec3::ONE)
}

/// Quantises a clamped intensity to 8 bits, rounding half up (SPEC §8).
pub fn quantize(v: f64) -> u8 {
    (255.0 * v + 0.5).floor().clamp(0.0, 255.0) as u8
}

fn render_row(tracer: &Tracer, j: u32, row: &mut [u8]) -> RayCounts {
    let n = tracer.scene.render.samples;
    let mut counts = RayCounts::default();
    let inv = 1.0 / f64::from(n * n);
    for (i, px) in row.chunks_exact_mut(3).enumerate() {
        let mut sum = DVec3::ZERO;
        for b in 0..n {
            for a in 0..n {
                let sx = (f64::from(a) + 0.5) / f64::from(n);
                let sy = (f64::from(b) + 0.5) / f64::from(n);
                sum += sample(tracer, i as f64 + sx, f64::from(j) + sy, &mut counts);
            }
        }
        let mean = sum * inv;
        px.copy_from_slice(&[quantize(mean.x), quantize(mean.y), quantize(mean.z)]);
    }
    counts
}

/// Renders the scene with the CPU reference tracer.
pub fn render(scene: &Scene, options: &CpuOptions) -> Result<Render, Error> {
    let start = Instant::now();
    let (w, h) = (scene.render.width, scene.render.height);
    let len = (w as usize)
        .checked_mul(h as usize)
        .and_then(|n| n.checked_mul(3))
        .ok_or(Error::TooLarge {
            width: w,
            height: h,
        })?;
    let mut pixels = Vec::new();
    pixels.try_reserve_exact(len).map_err(|_| Error::TooLarge {
        width: w,
        height: h,
    })?;
    pixels.resize(len, 0u8);
    let tracer = Tracer::new(scene);
    let work = |pixels: &mut Vec<u8>| {
        pixels
            .par_chunks_mut(w as usize * 3)
            .enumerate()
            .map(|(j, row)| {
                let c = render_row(&tracer, j as u32, row);
                if let Some(p) = options.progress {
                    p(1);
                }
                c
            })
            .reduce(RayCounts::default, |mut a, b| {
                a.add(&b);
                a
            })
    };
    let rays = match options.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::Threads(e.to_string()))?
            .install(|| work(&mut pixels)),
        None => work(&mut pixels),
    };
    Ok(Render {
        image: Image::from_rgb8(w, h, pixels),
        rays,
        seconds: start.elapsed().as_secs_f64(),
    })
}
