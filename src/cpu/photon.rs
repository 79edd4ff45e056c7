//! Photon tracing and the photon map of `shadows = "caustics"`
//! (docs/model.md §6.5), in f64: each photon of the shared plan
//! (`crate::photon`) follows the same reflections and refractions a ray
//! would, and is kept where it lands on a diffuse surface after a specular
//! event; a grid over the kept photons answers the density estimate at
//! each diffuse hit. (The WGSL's twin is shaders/photon.wgsl.)

use glam::DVec3;
use rayon::prelude::*;

use super::trace::{Interface, Path, Tracer, channel_mask};
use crate::photon::{self, Photon, PhotonMap, Plan};
use crate::shape::Ray;

/// Photons shot in one job of the pool: a run of one cone's indices.
const CHUNK: u32 = 4096;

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
                travelled: travelled as f32,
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
        let mirrored = ray.dir - 2.0 * ray.dir.dot(ns) * ns;
        let Interface {
            split,
            fs,
            reflected,
            beyond,
        } = self.interface(
            object,
            ray.dir,
            [n, ns],
            smooth,
            entering,
            path.channel,
            mirrored,
        );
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
        let refract =
            |k: Option<usize>, (r, t_dir): (f64, Option<DVec3>), out: &mut Vec<Photon>| {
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
                    self.trace_photon(
                        ray,
                        p,
                        power * share * (1.0 - r) * mask,
                        travelled,
                        true,
                        pass,
                        out,
                    );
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
