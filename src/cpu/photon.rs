//! Photon tracing and the photon map of `shadows = "caustics"`
//! (docs/model.md §6.5), in f64: each photon of the shared plan
//! (`crate::photon`) follows the same reflections and refractions a ray
//! would, and is kept where it lands on a diffuse surface after a specular
//! event; a grid over the kept photons answers the density estimate at
//! each diffuse hit. (The WGSL's twin is shaders/photon.wgsl.)

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use super::trace::{Path, Tracer, channel_mask};
use crate::photon::{self, Plan};
use crate::shape::Ray;

/// A photon where it landed: the point, the direction it arrived along,
/// what it carries per unit of `E_c` (`IL dw l^2` times its path's
/// factors) and the pass that shot it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    pub p: DVec3,
    pub dir: Vec3,
    pub power: Vec3,
    pub pass: u32,
}

/// Photons shot in one job of the pool: a run of one cone's indices.
const CHUNK: u32 = 4096;

/// Most cells the grid may have per kept photon, so that a spread-out map
/// does not cost more memory than its photons.
const CELLS_PER_PHOTON: usize = 4;

/// The kept photons sorted into a uniform grid whose cell is at least the
/// largest radius, so a gather reads at most 3 x 3 x 3 cells.
pub struct PhotonMap {
    photons: Vec<Photon>,
    /// `start[c]..start[c + 1]` are cell `c`'s photons.
    start: Vec<u32>,
    lo: DVec3,
    cell: f64,
    dims: [usize; 3],
    radii: Vec<f64>,
    /// Photons shot, over every pass.
    pub shot: u64,
}

impl PhotonMap {
    /// Sorts `photons` into the grid (a stable counting sort: the order of
    /// each cell is the order photons were shot in).
    pub fn build(photons: Vec<Photon>, radii: Vec<f64>, shot: u64) -> Self {
        let r1 = radii[0];
        let (lo, hi) = photons.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), ph| (lo.min(ph.p), hi.max(ph.p)),
        );
        let lo = if photons.is_empty() { DVec3::ZERO } else { lo };
        let extent = if photons.is_empty() { DVec3::ZERO } else { hi - lo };
        let max_cells = (photons.len() * CELLS_PER_PHOTON).max(1);
        let mut cell = r1;
        let dims = loop {
            let d = (extent / cell).floor() + 1.0;
            if d.x * d.y * d.z <= max_cells as f64 {
                break [d.x as usize, d.y as usize, d.z as usize];
            }
            cell *= 1.25;
        };
        let mut map = Self {
            photons: Vec::new(),
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            lo,
            cell,
            dims,
            radii,
            shot,
        };
        let keys: Vec<usize> = photons.iter().map(|ph| map.cell_of(ph.p)).collect();
        for &k in &keys {
            map.start[k + 1] += 1;
        }
        for c in 1..map.start.len() {
            map.start[c] += map.start[c - 1];
        }
        let mut next = map.start.clone();
        let mut sorted = photons.clone();
        for (ph, &k) in photons.iter().zip(&keys) {
            sorted[next[k] as usize] = *ph;
            next[k] += 1;
        }
        map.photons = sorted;
        map
    }

    /// The cell coordinate along each axis of `p`, clamped to the grid.
    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = ((p - self.lo) / self.cell).floor();
        [0, 1, 2].map(|a| q[a].clamp(0.0, (self.dims[a] - 1) as f64) as usize)
    }

    fn cell_of(&self, p: DVec3) -> usize {
        let [x, y, z] = self.coords(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// The photons kept, cell by cell.
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// The grid: its corner, its cell side, its cells along each axis and
    /// where each cell's photons start (one more entry than cells).
    pub fn grid(&self) -> (DVec3, f64, [usize; 3], &[u32]) {
        (self.lo, self.cell, self.dims, &self.start)
    }

    /// Each pass's radius, largest first.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// `E_c` at `p` on the side of the unit normal `n` (docs/model.md
    /// §6.5): over the passes, the mean of the power of the photons within
    /// the pass's radius that arrived from `n`'s side, per unit area of
    /// their disc.
    pub fn irradiance(&self, p: DVec3, n: DVec3) -> DVec3 {
        if self.photons.is_empty() {
            return DVec3::ZERO;
        }
        let r1 = self.radii[0];
        let a = self.coords(p - DVec3::splat(r1));
        let b = self.coords(p + DVec3::splat(r1));
        let mut sum = DVec3::ZERO;
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (s, e) = (self.start[row + a[0]], self.start[row + b[0] + 1]);
                for ph in &self.photons[s as usize..e as usize] {
                    let r = self.radii[ph.pass as usize];
                    if ph.p.distance_squared(p) < r * r && ph.dir.as_dvec3().dot(n) < 0.0 {
                        sum += ph.power.as_dvec3() / (std::f64::consts::PI * r * r);
                    }
                }
            }
        }
        sum / self.radii.len() as f64
    }
}

impl Tracer<'_> {
    /// Shoots every photon of `plan` in parallel, in a fixed order whatever
    /// the threads; `progress` is told of each finished run of photons.
    pub fn shoot(&self, plan: &Plan, progress: &(dyn Fn(u64) + Sync)) -> PhotonMap {
        let mut jobs = Vec::new();
        for pass in 0..plan.passes() {
            for (c, cone) in plan.cones.iter().enumerate() {
                for start in (0..cone.count).step_by(CHUNK as usize) {
                    jobs.push((pass, c, start, (start + CHUNK).min(cone.count)));
                }
            }
        }
        let kept: Vec<Vec<Photon>> = jobs
            .par_iter()
            .map(|&(pass, c, start, end)| {
                let cone = &plan.cones[c];
                let mut out = Vec::new();
                for i in start..end {
                    if let Some(dir) = photon::direction(&plan.cones, c, pass, i) {
                        let ray = Ray {
                            origin: cone.origin,
                            dir,
                        };
                        let path = Path {
                            medium: None,
                            channel: None,
                            generation: 0,
                            weight: 1.0,
                        };
                        self.trace_photon(ray, path, cone.power, 0.0, false, pass, &mut out);
                    }
                }
                progress(u64::from(end - start));
                out
            })
            .collect();
        let shot = plan.per_pass * u64::from(plan.passes());
        PhotonMap::build(kept.concat(), plan.radii.clone(), shot)
    }

    /// Follows one photon (docs/model.md §6.5): fades it along each stretch
    /// in a medium, keeps it where it lands on a surface with `KD > 0`
    /// after a specular event, and sends its `(1 - KD)` part on as
    /// `spawn_children` sends rays, under the same `max_depth` and cutoff.
    #[expect(
        clippy::too_many_arguments,
        reason = "the WGSL twin's stack entry, field by field"
    )]
    pub(super) fn trace_photon(
        &self,
        ray: Ray,
        path: Path,
        power: DVec3,
        travelled: f64,
        specular: bool,
        pass: u32,
        out: &mut Vec<Photon>,
    ) {
        let scene = self.scene;
        let absorb = scene.attenuation_of(path.medium);
        let sigma = scene.sigma_of(path.medium);
        let Some(hit) = self.geometry.nearest(&ray) else {
            return;
        };
        let power = power * Self::segment_transmittance(hit.t, absorb, sigma);
        if power == DVec3::ZERO {
            return;
        }
        let travelled = travelled + hit.t;
        let object = &scene.objects[hit.object];
        let mat = &scene.materials[object.material];
        if mat.kd > 0.0 && specular {
            out.push(Photon {
                p: hit.point.p,
                dir: ray.dir.as_vec3(),
                power: (power * travelled * travelled).as_vec3(),
                pass,
            });
        }
        if mat.kd >= 1.0 || path.generation >= scene.render.max_depth {
            return;
        }
        let entering = ray.dir.dot(hit.n_out) < 0.0;
        let n = if entering { hit.n_out } else { -hit.n_out };
        let smooth = hit.n_shade != hit.n_out;
        let ns = if entering { hit.n_shade } else { -hit.n_shade };
        let share = 1.0 - mat.kd;
        let split = path.channel.is_none()
            && mat.ior.is_some()
            && (mat.abbe.is_some() || scene.disperses(object.outside));
        let m = self.relative_ior(object, entering, path.channel, split);
        let mut reflected = ray.dir - 2.0 * ray.dir.dot(ns) * ns;
        let mut fs = Self::fresnel_split(ray.dir, ns, m, split);
        if smooth && Self::smooth_fallback(n, reflected, &fs) {
            reflected = ray.dir - 2.0 * ray.dir.dot(n) * n;
            fs = Self::fresnel_split(ray.dir, n, m, split);
        }
        let beyond = if entering {
            Some(object.material)
        } else {
            object.outside
        };
        let cutoff = scene.render.cutoff;
        let child = |weight: f64, channel: Option<usize>| Path {
            medium: path.medium,
            channel,
            generation: path.generation + 1,
            weight,
        };
        let r = DVec3::new(fs[0].0, fs[1].0, fs[2].0);
        let w_r = path.weight * share * r.max_element();
        if w_r >= cutoff {
            let (ray, medium) = hit.spawn(n, false, reflected.normalize(), path.medium, beyond);
            let p = Path {
                medium,
                ..child(w_r, path.channel)
            };
            self.trace_photon(ray, p, power * share * r, travelled, true, pass, out);
        }
        let refract = |k: Option<usize>, (r, t_dir): (f64, Option<DVec3>), out: &mut Vec<Photon>| {
            let w_t = path.weight * share * (1.0 - r);
            if let Some(t_dir) = t_dir
                && w_t >= cutoff
            {
                let (ray, medium) = hit.spawn(n, true, t_dir, path.medium, beyond);
                let mask = k.map_or(DVec3::ONE, channel_mask);
                let p = Path {
                    medium,
                    ..child(w_t, k.or(path.channel))
                };
                self.trace_photon(ray, p, power * share * (1.0 - r) * mask, travelled, true, pass, out);
            }
        };
        if split {
            for (k, &f) in fs.iter().enumerate() {
                refract(Some(k), f, out);
            }
        } else {
            refract(None, fs[0], out);
        }
    }
}
