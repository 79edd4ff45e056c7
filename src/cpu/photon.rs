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

/// The hashed grid's cell side over the largest radius: a gather reads at
/// most 2 x 2 x 2 cells.
const CELL_OVER_RADIUS: f64 = 2.0;

/// The bucket of cell `c` in a table of `mask + 1` buckets (Teschner et
/// al.'s spatial hash; the WGSL's `photon_bucket`, in wrapping u32).
pub fn bucket(c: [i32; 3], mask: u32) -> u32 {
    let h = (c[0] as u32).wrapping_mul(73_856_093)
        ^ (c[1] as u32).wrapping_mul(19_349_663)
        ^ (c[2] as u32).wrapping_mul(83_492_791);
    h & mask
}

/// The kept photons sorted into a hashed uniform grid whose cell is twice
/// the largest radius, so that a gather reads at most eight cells.
pub struct PhotonMap {
    photons: Vec<Photon>,
    /// `start[b]..start[b + 1]` are bucket `b`'s photons.
    start: Vec<u32>,
    lo: DVec3,
    cell: f64,
    /// Buckets minus one (a power of two minus one).
    mask: u32,
    radii: Vec<f64>,
    /// Photons shot, over every pass.
    pub shot: u64,
}

impl PhotonMap {
    /// Sorts `photons` into the grid (a stable counting sort: the order of
    /// each bucket is the order photons were shot in).
    pub fn build(photons: Vec<Photon>, plan: &Plan) -> Self {
        let radii = plan.radii_for(photons.iter().map(|ph| ph.p));
        let shot = plan.per_pass * u64::from(plan.passes());
        let lo = photons
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |lo, ph| lo.min(ph.p));
        let lo = if photons.is_empty() { DVec3::ZERO } else { lo };
        let buckets = (2 * photons.len()).max(1).next_power_of_two();
        let mut map = Self {
            photons: Vec::new(),
            start: vec![0; buckets + 1],
            lo,
            cell: CELL_OVER_RADIUS * radii[0],
            mask: (buckets - 1) as u32,
            radii,
            shot,
        };
        let keys: Vec<usize> = photons
            .iter()
            .map(|ph| bucket(map.coords(ph.p), map.mask) as usize)
            .collect();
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

    /// The cell of `p`.
    fn coords(&self, p: DVec3) -> [i32; 3] {
        let q = ((p - self.lo) / self.cell).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    }

    /// The photons kept, bucket by bucket.
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// The grid: its corner, its cell side, its buckets minus one and where
    /// each bucket's photons start (one more entry than buckets).
    pub fn grid(&self) -> (DVec3, f64, u32, &[u32]) {
        (self.lo, self.cell, self.mask, &self.start)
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
        let mut seen = [u32::MAX; 8];
        let mut k = 0;
        let mut sum = DVec3::ZERO;
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    let key = bucket([x, y, z], self.mask);
                    // Two cells in one bucket: read it once.
                    if seen[..k].contains(&key) {
                        continue;
                    }
                    seen[k] = key;
                    k += 1;
                    let (s, e) = (self.start[key as usize], self.start[key as usize + 1]);
                    for ph in &self.photons[s as usize..e as usize] {
                        let r = self.radii[ph.pass as usize];
                        if ph.p.distance_squared(p) < r * r && ph.dir.as_dvec3().dot(n) < 0.0 {
                            sum += ph.power.as_dvec3() / (std::f64::consts::PI * r * r);
                        }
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
        PhotonMap::build(kept.concat(), plan)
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
