//! The CPU reference tracer: recursive, f64, parallel over bands of rows with rayon
//! (each traced in 8x8 blocks, for the caches) and
//! deterministic whatever the thread count.

mod geometry;
mod photon;
mod trace;

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

pub use crate::photon::{Photon, PhotonMap};
pub use crate::shape::{BoundedPoint, Ray};
pub use geometry::{Geometry, Hit, SPAWN_SAFETY};
pub use trace::{Tracer, fresnel};

use crate::Error;
use crate::accel::Accel;
use crate::image::Image;
use crate::render::{PixelData, RayCounts, Render};
use crate::scene::Scene;

/// Most worker threads a render may ask for. More than the largest CPUs
/// have cores buys nothing and costs start-up time (measured in
/// docs/cli.md, `--threads`).
pub const MAX_THREADS: usize = 256;

/// How to run the CPU tracer.
#[derive(Clone, Copy, Default)]
pub struct CpuOptions<'a> {
    /// Worker threads, 1..=[`MAX_THREADS`]; `None` uses rayon's default
    /// (one per core).
    pub threads: Option<usize>,
    /// Called with the pixels finished since the last call (a band of
    /// [`BAND`] rows at a time) and their rays.
    pub progress: Option<crate::render::Progress<'a>>,
    /// Also keep [`PixelData`]: unclamped colour, rays and depth per pixel.
    pub pixel_data: bool,
    /// The lists or the BVH (part of set-up).
    pub accel: Accel,
    /// Called during the BVH build with (primitives placed, total).
    pub build_progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Called during the photon pass with the photons shot since the last
    /// call (the total is `crate::photon::Plan::per_pass` times its passes).
    pub photon_progress: Option<&'a (dyn Fn(u64) + Sync)>,
    /// Trace only this part of the image (the render's image is the
    /// region's size); `None` is the whole image.
    pub region: Option<crate::render::Region>,
}

/// Renders one pixel sample: the (unclamped) intensity of a primary ray.
pub fn sample(tracer: &Tracer, px: f64, py: f64, counts: &mut RayCounts) -> DVec3 {
    let s = tracer.scene;
    let dir = s.camera.direction(s.render.width, s.render.height, px, py);
    counts.primary += 1;
    let ray = Ray {
        origin: s.camera.eye,
        dir,
    };
    tracer.trace(ray, s.camera.medium, 0, 1.0, counts)
}

/// Quantises a clamped intensity to 8 bits, rounding half up (docs/model.md §8).
pub fn quantize(v: f64) -> u8 {
    (255.0 * v + 0.5).floor().clamp(0.0, 255.0) as u8
}

/// A row's slices of the [`PixelData`] vectors: `hdr`, `rays`, `deepest`,
/// `samples`.
type RowExtra<'a> = (
    &'a mut [[f32; 3]],
    &'a mut [u32],
    &'a mut [u8],
    &'a mut [u16],
);

/// Pixel `(i, j)` on an `n x n` grid (docs/model.md §5.7, §5.9): the
/// encoded mean of the toned samples, and the mean of the raw ones.
fn pixel(tracer: &Tracer, i: u32, j: u32, n: u32, here: &mut RayCounts) -> (DVec3, DVec3) {
    let r = &tracer.scene.render;
    let (tone, scale, encoding) = (r.tone, r.exposure.exp2(), r.encoding);
    let inv = 1.0 / f64::from(n * n);
    let mut sum = DVec3::ZERO;
    let mut raw = DVec3::ZERO;
    for b in 0..n {
        for a in 0..n {
            let sx = (f64::from(a) + 0.5) / f64::from(n);
            let sy = (f64::from(b) + 0.5) / f64::from(n);
            let v = sample(tracer, f64::from(i) + sx, f64::from(j) + sy, here);
            // Each sample is clamped (or toned) before the average
            // (docs/model.md §5.7, §5.9).
            sum += DVec3::new(
                tone.apply(v.x, scale),
                tone.apply(v.y, scale),
                tone.apply(v.z, scale),
            );
            raw += v;
        }
    }
    let mean = sum * inv;
    let encoded = DVec3::new(
        encoding.apply(mean.x),
        encoding.apply(mean.y),
        encoding.apply(mean.z),
    );
    (encoded, raw * inv)
}

/// Rows in a band and columns in a block: a band of rows is one task of the
/// pool, traced a `BAND` x `BAND` block at a time, so that neighbouring
/// rays follow one another and find the BVH nodes and triangles the last
/// ones fetched still in the cache (a large mesh is far bigger than the
/// caches: BENCHMARKS.md, "Meshes").
pub const BAND: usize = 8;

/// The pixels `x0..x0 + row.len() / 3` of row `j`, with their extras when
/// `extra` is given.
fn render_span(
    tracer: &Tracer,
    j: u32,
    x0: usize,
    row: &mut [u8],
    mut extra: Option<RowExtra>,
) -> RayCounts {
    let n = tracer.scene.render.samples;
    let mut counts = RayCounts::default();
    for (k, px) in row.chunks_exact_mut(3).enumerate() {
        let mut here = RayCounts::default();
        let (mean, raw) = pixel(tracer, (x0 + k) as u32, j, n, &mut here);
        px.copy_from_slice(&[quantize(mean.x), quantize(mean.y), quantize(mean.z)]);
        if let Some((hdr, rays, deepest, samples)) = extra.as_mut() {
            hdr[k] = raw.as_vec3().to_array();
            rays[k] = u32::try_from(here.total()).unwrap_or(u32::MAX);
            deepest[k] = u8::try_from(here.deepest).unwrap_or(u8::MAX);
            samples[k] = (n * n) as u16;
        }
        counts.add(&here);
    }
    counts
}

/// Renders the scene with the CPU reference tracer.
pub fn render(scene: &Scene, options: &CpuOptions) -> Result<Render, Error> {
    let setup = Instant::now();
    if let Some(t) = options.threads.filter(|t| !(1..=MAX_THREADS).contains(t)) {
        return Err(Error::Setting {
            key: "threads".into(),
            message: format!("must be in 1..={MAX_THREADS}, got {t}"),
        });
    }
    let pool = options
        .threads
        .map(|t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| Error::Threads(e.to_string()))
        })
        .transpose()?;
    let build = || {
        let progress = options.build_progress.unwrap_or(&|_, _| {});
        let mut tracer =
            Tracer::with_geometry(scene, Geometry::build(scene, options.accel, progress));
        tracer.shoot_photons(options.photon_progress.unwrap_or(&|_| {}));
        tracer
    };
    let tracer = match &pool {
        Some(pool) => pool.install(build),
        None => build(),
    };
    let setup_seconds = setup.elapsed().as_secs_f64();
    let start = Instant::now();
    let full = crate::render::Region::full(scene.render.width, scene.render.height);
    let region = options.region.unwrap_or(full);
    if !region.fits(full.width, full.height) {
        return Err(Error::Setting {
            key: "region".into(),
            message: format!(
                "{region:?} is empty or not inside the {}x{} image",
                full.width, full.height
            ),
        });
    }
    let adaptive = scene.render.adaptive;
    // The first pass of adaptive antialiasing also covers the pixels
    // around the region, whose colours its edge is judged against.
    let target = region;
    let region = match adaptive {
        Some(_) => crate::render::adaptive_pass_region(region, full.width, full.height),
        None => region,
    };
    let (w, h) = (region.width, region.height);
    let mut pixels = crate::image::blank_rgb8(w, h)?;
    let len = pixels.len();
    let mut data = (options.pixel_data || adaptive.is_some()).then(|| PixelData::with_len(len / 3));
    let work = |pixels: &mut Vec<u8>, data: &mut Option<PixelData>| {
        let row_len = w as usize;
        let band_len = row_len * BAND;
        let extras: Vec<Option<RowExtra>> = match data {
            Some(d) => d
                .hdr
                .chunks_mut(band_len)
                .zip(d.rays.chunks_mut(band_len))
                .zip(d.deepest.chunks_mut(band_len))
                .zip(d.samples.chunks_mut(band_len))
                .map(|(((a, b), c), e)| Some((a, b, c, e)))
                .collect(),
            None => (0..h.div_ceil(BAND as u32)).map(|_| None).collect(),
        };
        pixels
            .par_chunks_mut(band_len * 3)
            .zip(extras)
            .enumerate()
            .map(|(band, (rows, mut extra))| {
                let mut c = RayCounts::default();
                let height = rows.len() / (row_len * 3);
                for x0 in (0..row_len).step_by(BAND) {
                    let x1 = (x0 + BAND).min(row_len);
                    let column = region.x as usize + x0;
                    for r in 0..height {
                        let at = r * row_len;
                        let span = &mut rows[(at + x0) * 3..(at + x1) * 3];
                        let extra = extra.as_mut().map(|(a, b, d, e)| {
                            (
                                &mut a[at + x0..at + x1],
                                &mut b[at + x0..at + x1],
                                &mut d[at + x0..at + x1],
                                &mut e[at + x0..at + x1],
                            )
                        });
                        let j = region.y + (band * BAND + r) as u32;
                        c.add(&render_span(&tracer, j, column, span, extra));
                    }
                }
                if let Some(p) = options.progress {
                    p(crate::render::Tick {
                        pixels: (row_len * height) as u64,
                        rays: c.total(),
                    });
                }
                c
            })
            .reduce(RayCounts::default, |mut a, b| {
                a.add(&b);
                a
            })
    };
    let mut rays = match &pool {
        Some(pool) => pool.install(|| work(&mut pixels, &mut data)),
        None => work(&mut pixels, &mut data),
    };
    let (mut w, mut h) = (w, h);
    if let Some(a) = adaptive {
        let refine = || {
            refine_marked(
                &tracer,
                a,
                region,
                target,
                &pixels,
                data.as_ref().expect("kept"),
            )
        };
        let (p, d, extra) = match &pool {
            Some(pool) => pool.install(refine)?,
            None => refine()?,
        };
        pixels = p;
        data = options.pixel_data.then_some(d);
        rays.add(&extra);
        (w, h) = (target.width, target.height);
    }
    Ok(Render {
        image: Image::from_rgb8(w, h, pixels),
        rays,
        seconds: start.elapsed().as_secs_f64(),
        setup_seconds,
        pixels: data,
    })
}

/// Adaptive antialiasing's second pass (docs/model.md §5.8): from the
/// first pass over `pass` (one sample a pixel, with its pixel data), the
/// pixels of `target` its marks select are traced on the
/// `max_samples x max_samples` grid, the others keep their one sample.
/// Returns `target`'s pixels, their data and the second pass's rays.
fn refine_marked(
    tracer: &Tracer,
    a: crate::scene::Adaptive,
    pass: crate::render::Region,
    target: crate::render::Region,
    first: &[u8],
    first_data: &PixelData,
) -> Result<(Vec<u8>, PixelData, RayCounts), Error> {
    let (mut pixels, mut data, marked) =
        crate::render::adaptive_start(a.threshold, pass, target, first, first_data)?;
    let n = a.max_samples;
    let done: Vec<(usize, DVec3, DVec3, RayCounts)> = marked
        .par_iter()
        .map(|&(dst, x, y)| {
            let mut here = RayCounts::default();
            let (mean, raw) = pixel(tracer, x, y, n, &mut here);
            (dst, mean, raw, here)
        })
        .collect();
    let mut rays = RayCounts::default();
    for (dst, mean, raw, here) in done {
        pixels[dst * 3..dst * 3 + 3].copy_from_slice(&[
            quantize(mean.x),
            quantize(mean.y),
            quantize(mean.z),
        ]);
        data.hdr[dst] = raw.as_vec3().to_array();
        data.rays[dst] =
            data.rays[dst].saturating_add(u32::try_from(here.total()).unwrap_or(u32::MAX));
        data.deepest[dst] = data.deepest[dst].max(u8::try_from(here.deepest).unwrap_or(u8::MAX));
        data.samples[dst] = (1 + n * n) as u16;
        rays.add(&here);
    }
    Ok((pixels, data, rays))
}
