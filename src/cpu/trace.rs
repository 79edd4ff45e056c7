//! The recursive Whitted algorithm of docs/model.md §4–§6: nearest hit, local
//! intensity with shadows, Fresnel-weighted reflection and refraction.

use glam::{DMat3, DVec2, DVec3};

use super::geometry::{Geometry, Hit};
use crate::photon::PhotonMap;
use crate::render::RayCounts;
use crate::scene::{Material, Object, Scene, ShadowMode, Shape};
use crate::shape::Ray;

/// What is left of light after `dist` in a medium whose attenuation
/// distance is `d` (docs/model.md §5.6). (The WGSL's `medium_fade`.)
pub fn medium_fade(dist: f64, d: f64) -> f64 {
    (1.0 - dist / d).max(0.0)
}

/// What is left of each channel after `dist` in a medium with linear
/// attenuation distance `linear` and Beer–Lambert coefficients `sigma`
/// (docs/model.md §5.6, §5.10): their product. An infinite `dist` leaves
/// nothing of a channel that absorbs at all.
pub fn transmittance(dist: f64, linear: Option<f64>, sigma: Option<DVec3>) -> DVec3 {
    let mut f = DVec3::splat(linear.map_or(1.0, |d| medium_fade(dist, d)));
    if let Some(s) = sigma {
        let beer = |s: f64| if s == 0.0 { 1.0 } else { (-s * dist).exp() };
        f *= DVec3::new(beer(s.x), beer(s.y), beer(s.z));
    }
    f
}

/// The unit vector of channel `k`.
pub(super) fn channel_mask(k: usize) -> DVec3 {
    let mut m = DVec3::ZERO;
    m[k] = 1.0;
    m
}

/// A world vector in a frame rotated by `r` (exactly itself for the identity).
fn local(r: &DMat3, v: DVec3) -> DVec3 {
    if *r == DMat3::IDENTITY {
        v
    } else {
        r.transpose().mul_vec3(v)
    }
}

/// Fresnel reflectance and the refracted direction, if any (`fresnel`).
pub(super) type Fresnel = (f64, Option<DVec3>);

/// A hit's reflection and refraction ([`Tracer::interface`]).
pub(super) struct Interface {
    pub split: bool,
    pub fs: [Fresnel; 3],
    pub reflected: DVec3,
    pub beyond: Option<usize>,
}

/// Where a ray is in its path, for its children: the WGSL's `Entry`
/// without the ray itself and its multiplier, which recursion keeps.
#[derive(Clone, Copy)]
pub(super) struct Path {
    pub medium: Option<usize>,
    pub channel: Option<usize>,
    pub generation: u32,
    pub weight: f64,
}

/// A scene with its intersection structure, ready to trace.
pub struct Tracer<'s> {
    pub scene: &'s Scene,
    pub geometry: Geometry,
    /// The photon map of `shadows = "caustics"` (docs/model.md §6.5), once
    /// [`Tracer::shoot_photons`] has shot it.
    pub photons: Option<PhotonMap>,
}

/// Fresnel reflectance and refracted direction (docs/model.md §5), with `n` facing the
/// incoming ray and `m = n2 / n1`; `None` for the direction under total
/// internal reflection.
#[inline]
pub fn fresnel(d: DVec3, n: DVec3, m: f64) -> Fresnel {
    let cos_a = (-d.dot(n)).clamp(0.0, 1.0);
    let k = 1.0 - (1.0 - cos_a * cos_a) / (m * m);
    if k < 0.0 {
        return (1.0, None);
    }
    let cos_b = k.sqrt();
    let (s_num, s_den) = (cos_a - m * cos_b, cos_a + m * cos_b);
    let (p_num, p_den) = (m * cos_a - cos_b, m * cos_a + cos_b);
    if s_den == 0.0 || p_den == 0.0 {
        // Grazing incidence with m = 1: everything is reflected.
        return (1.0, None);
    }
    let r = (0.5 * (s_num / s_den).powi(2) + 0.5 * (p_num / p_den).powi(2)).min(1.0);
    let t = d / m + (cos_a / m - cos_b) * n;
    (r, t.try_normalize())
}

impl<'s> Tracer<'s> {
    /// A tracer with its photons shot, when the scene's shadows need them.
    pub fn new(scene: &'s Scene) -> Self {
        let mut t = Self::with_geometry(scene, Geometry::new(scene));
        t.shoot_photons(&|_| {});
        t
    }

    /// A tracer without photons.
    pub fn with_geometry(scene: &'s Scene, geometry: Geometry) -> Self {
        Self {
            scene,
            geometry,
            photons: None,
        }
    }

    /// Shoots the photon map when the scene's shadows are `caustics` and it
    /// has something to aim at (docs/model.md §6.5); `progress` is told of
    /// the photons shot as they finish.
    pub fn shoot_photons(&mut self, progress: &(dyn Fn(u64) + Sync)) {
        if self.scene.render.shadows != ShadowMode::Caustics {
            return;
        }
        if let Some(plan) = crate::photon::plan(self.scene) {
            self.photons = Some(self.shoot(&plan, progress));
        }
    }

    /// Texture coordinates of a hit (docs/model.md §8).
    fn surface_uv(&self, hit: &Hit, p: DVec3) -> DVec2 {
        use crate::shape::{disk, quadric, triangle};
        match &self.scene.objects[hit.object].shape {
            Shape::Triangle { uv, .. } => triangle::triangle_uv(uv, hit.bary),
            // A mesh's uv are its vertices' uv interpolated, or without
            // them the barycentrics (b, c) (docs/model.md §8.6).
            Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => match &mesh.uvs {
                Some(uvs) => triangle::triangle_uv(
                    &mesh.triangles[hit.prim as usize].map(|i| uvs[i as usize]),
                    hit.bary,
                ),
                None => hit.bary,
            },
            // Quadrics and disks: in their own frame.
            Shape::Ellipsoid {
                center,
                axes,
                rotation,
                ..
            } => quadric::ellipsoid_uv(*axes, local(rotation, p - *center)),
            Shape::Hyperboloid {
                center,
                axes,
                rotation,
                ..
            } => quadric::hyperboloid_uv(*axes, local(rotation, p - *center)),
            Shape::Disk {
                center,
                radius,
                rotation,
                ..
            } => disk::disk_uv(*radius, local(rotation, p - *center)),
            // Solids: by the face hit, in their own frame.
            Shape::Cuboid {
                center,
                half,
                rotation,
            } => crate::shape::cuboid::cuboid_uv(*half, local(rotation, p - *center), hit.prim),
            Shape::Cylinder {
                center,
                radius,
                height,
                rotation,
            } => crate::shape::cylinder::cylinder_uv(
                *radius,
                *height,
                local(rotation, p - *center),
                hit.prim,
            ),
        }
    }

    /// Visibility of a light at distance `dist` along unit `l` from
    /// `origin`, per channel: realistic shadows are tinted by absorption.
    fn visibility(&self, origin: DVec3, l: DVec3, dist: f64, counts: &mut RayCounts) -> DVec3 {
        let mode = self.scene.render.shadows;
        if mode == ShadowMode::None {
            return DVec3::ONE;
        }
        counts.shadow += 1;
        let ray = Ray { origin, dir: l };
        let objects = &self.scene.objects;
        let materials = &self.scene.materials;
        if mode == ShadowMode::Solid || mode == ShadowMode::Caustics {
            return if self.geometry.blocked(&ray, dist) {
                DVec3::ZERO
            } else {
                DVec3::ONE
            };
        }
        // Realistic: any opaque crossing blocks whatever the order; otherwise
        // walk the crossings in order of distance.
        let mut crossings: Vec<(f64, Option<f64>, Option<DVec3>)> = Vec::new();
        let mut blocked = false;
        self.geometry.all_crossings(&ray, dist, |t, i, n| {
            let o = &objects[i];
            if materials[o.material].ior.is_none() {
                blocked = true;
                return false;
            }
            let exiting = l.dot(n) >= 0.0;
            let left = if exiting { Some(o.material) } else { o.outside };
            let d = self.scene.attenuation_of(left);
            crossings.push((t, d, self.scene.sigma_of(left)));
            true
        });
        if blocked {
            return DVec3::ZERO;
        }
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut vis = DVec3::ONE;
        let mut prev = 0.0;
        for (t, d, sigma) in crossings {
            if d.is_some() || sigma.is_some() {
                vis *= transmittance(t - prev, d, sigma);
                if vis == DVec3::ZERO {
                    return DVec3::ZERO;
                }
            }
            prev = t;
        }
        vis
    }

    /// What an escaping ray sees: the environment, or the background.
    pub fn escaped(&self, dir: DVec3) -> DVec3 {
        match &self.scene.environment {
            Some(env) => env.radiance(dir),
            None => self.scene.background,
        }
    }

    /// Intensity returned by a ray of generation `generation` and path weight
    /// `weight`, travelling in `medium` (`None` = air).
    pub fn trace(
        &self,
        ray: Ray,
        medium: Option<usize>,
        generation: u32,
        weight: f64,
        counts: &mut RayCounts,
    ) -> DVec3 {
        self.trace_ray(ray, medium, None, generation, weight, counts)
    }

    // The steps of `trace_ray`, in its order and with the WGSL's names
    // (shaders/trace.wgsl), as pbrt-v4 splits `PathIntegrator::Li`.

    /// What a ray that hits nothing returns (docs/model.md §5.6, §5.10,
    /// §5.12): it has travelled an infinite distance, which leaves nothing
    /// (of each channel that absorbs) inside an absorbing medium.
    fn miss_radiance(&self, dir: DVec3, absorb: Option<f64>, sigma: Option<DVec3>) -> DVec3 {
        if absorb.is_some() {
            return DVec3::ZERO;
        }
        let seen = self.escaped(dir);
        match sigma {
            Some(s) => DVec3::select(s.cmpeq(DVec3::ZERO), seen, DVec3::ZERO),
            None => seen,
        }
    }

    /// The fade of the stretch a ray has travelled to its hit at `t` in a
    /// medium with these attenuations (docs/model.md §5.6, §5.10); exactly
    /// one in a clear medium.
    pub(super) fn segment_transmittance(
        t: f64,
        absorb: Option<f64>,
        sigma: Option<DVec3>,
    ) -> DVec3 {
        if absorb.is_some() || sigma.is_some() {
            transmittance(t, absorb, sigma)
        } else {
            DVec3::ONE
        }
    }

    /// The ambient term and every light's diffuse and specular terms, each
    /// dimmed by its visibility (docs/model.md §5.2, §6), at `p` with
    /// geometric normal `n` and shading normal `ns`, both facing the ray;
    /// `reflected` is the ray mirrored about `ns`.
    #[expect(
        clippy::too_many_arguments,
        reason = "the WGSL twin's parameters one by one, so the two read alike"
    )]
    fn direct_light(
        &self,
        p: DVec3,
        n: DVec3,
        ns: DVec3,
        smooth: bool,
        above: DVec3,
        reflected: DVec3,
        mat: &Material,
        c: DVec3,
        counts: &mut RayCounts,
    ) -> DVec3 {
        let scene = self.scene;
        let mut color = scene.ambient * mat.kd * c;
        // The light glass and mirrors send here, from the photon map.
        if let Some(map) = &self.photons
            && mat.kd > 0.0
        {
            color += mat.kd * c * map.irradiance(p, n);
        }
        for light in &scene.lights {
            let to_light = light.position - p;
            let dist = to_light.length();
            let Some(l) = to_light.try_normalize() else {
                continue;
            };
            let cos_a = ns.dot(l);
            // A light below the geometric surface is hidden by it whatever
            // the shading normal says.
            if cos_a <= 0.0 || (smooth && n.dot(l) <= 0.0) {
                continue;
            }
            let vis = self.visibility(above, l, dist, counts);
            if vis == DVec3::ZERO {
                continue;
            }
            let cos_b = reflected.dot(l).max(0.0);
            color += vis * light.intensity * (mat.kd * c * cos_a + mat.ks * cos_b.powf(mat.p));
        }
        color
    }

    /// `m = n2 / n1` per channel at a hit on `object` (docs/model.md §5.4,
    /// §8.2): at each channel's wavelength where the hit splits white light
    /// (§5.11), else at `channel`'s in all three; `None` for an opaque
    /// material.
    fn relative_ior(
        &self,
        object: &Object,
        entering: bool,
        channel: Option<usize>,
        split: bool,
    ) -> Option<DVec3> {
        let scene = self.scene;
        scene.materials[object.material].ior?;
        let m = |k: Option<usize>| {
            let ior = scene.ior_in(Some(object.material), k);
            let outside = scene.ior_in(object.outside, k);
            if entering {
                ior / outside
            } else {
                outside / ior
            }
        };
        Some(if split {
            DVec3::new(m(Some(0)), m(Some(1)), m(Some(2)))
        } else {
            DVec3::splat(m(channel))
        })
    }

    /// Fresnel reflectance and refracted direction per channel about the
    /// normal `n` (docs/model.md §5.4, §5.11): all three the same unless the
    /// hit splits white light; `r = 1` and no direction when opaque (§4.3).
    fn fresnel_split(d: DVec3, n: DVec3, m: Option<DVec3>, split: bool) -> [Fresnel; 3] {
        match m {
            None => [(1.0, None); 3],
            Some(m) if split => [0, 1, 2].map(|k| fresnel(d, n, m[k])),
            Some(m) => [fresnel(d, n, m.x); 3],
        }
    }

    /// Whether smooth shading must fall back to the geometric normal `n`
    /// (docs/model.md §3.10): the ray `reflected` about the shading normal
    /// would go through the surface, or a channel's refracted ray would stay
    /// on the arriving side.
    fn smooth_fallback(n: DVec3, reflected: DVec3, fs: &[Fresnel; 3]) -> bool {
        reflected.dot(n) <= 0.0 || fs.iter().any(|f| f.1.is_some_and(|t| t.dot(n) >= 0.0))
    }

    /// How a hit on `object` reflects and refracts a ray along `d` (docs/model.md
    /// §5.3–§5.5, §5.11, §3.10), as rays and photons share it: whether a
    /// white ray splits into the channels' wavelengths, each channel's
    /// Fresnel result, the reflected direction (`reflected`, or about the
    /// geometric normal where smooth shading must fall back) and the medium
    /// across the surface (the body when entering it). `normals` are the
    /// geometric and the shading normal, both facing the ray.
    #[expect(
        clippy::too_many_arguments,
        reason = "the hit's facts one by one, as trace_ray has them"
    )]
    pub(super) fn interface(
        &self,
        object: &Object,
        d: DVec3,
        normals: [DVec3; 2],
        smooth: bool,
        entering: bool,
        channel: Option<usize>,
        reflected: DVec3,
    ) -> Interface {
        let [n, ns] = normals;
        let scene = self.scene;
        let mat = &scene.materials[object.material];
        // A white ray meeting a dispersive interface splits into the
        // three channels' wavelengths (docs/model.md §5.11).
        let split = channel.is_none()
            && mat.ior.is_some()
            && (mat.abbe.is_some() || scene.disperses(object.outside));
        let m = self.relative_ior(object, entering, channel, split);
        let mut reflected = reflected;
        let mut fs = Self::fresnel_split(d, ns, m, split);
        if smooth && Self::smooth_fallback(n, reflected, &fs) {
            reflected = d - 2.0 * d.dot(n) * n;
            fs = Self::fresnel_split(d, n, m, split);
        }
        let beyond = if entering {
            Some(object.material)
        } else {
            object.outside
        };
        Interface {
            split,
            fs,
            reflected,
            beyond,
        }
    }

    /// Traces the reflected and the refracted rays of a hit (docs/model.md
    /// §5.3, §5.11) and adds what each returns to `color`. (The WGSL's
    /// pushes them on its stack instead: it has no recursion.)
    #[expect(
        clippy::too_many_arguments,
        reason = "the WGSL twin's parameters one by one, so the two read alike"
    )]
    fn spawn_children(
        &self,
        hit: &Hit,
        n: DVec3,
        reflected: DVec3,
        fs: &[Fresnel; 3],
        split: bool,
        share: f64,
        path: Path,
        beyond: Option<usize>,
        color: &mut DVec3,
        counts: &mut RayCounts,
    ) {
        let Path {
            medium,
            channel,
            generation,
            weight,
        } = path;
        let cutoff = self.scene.render.cutoff;
        let r = DVec3::new(fs[0].0, fs[1].0, fs[2].0);
        let w_r = weight * share * r.max_element();
        if w_r >= cutoff {
            counts.secondary += 1;
            let (child, m) = hit.spawn(n, false, reflected.normalize(), medium, beyond);
            *color += share * r * self.trace_ray(child, m, channel, generation + 1, w_r, counts);
        }
        if split {
            for (k, &(r, t_dir)) in fs.iter().enumerate() {
                let w_t = weight * share * (1.0 - r);
                if let Some(t_dir) = t_dir
                    && w_t >= cutoff
                {
                    counts.secondary += 1;
                    let (child, m) = hit.spawn(n, true, t_dir, medium, beyond);
                    let seen = self.trace_ray(child, m, Some(k), generation + 1, w_t, counts);
                    *color += share * (1.0 - r) * channel_mask(k) * seen;
                }
            }
        } else {
            let (r, t_dir) = fs[0];
            let w_t = weight * share * (1.0 - r);
            if let Some(t_dir) = t_dir
                && w_t >= cutoff
            {
                counts.secondary += 1;
                let (child, m) = hit.spawn(n, true, t_dir, medium, beyond);
                *color += share
                    * (1.0 - r)
                    * self.trace_ray(child, m, channel, generation + 1, w_t, counts);
            }
        }
    }

    /// As [`Tracer::trace`] for a ray of white light (`channel` `None`) or,
    /// after a dispersive refraction, of one channel's wavelength
    /// (docs/model.md §5.11); the caller keeps only that channel.
    fn trace_ray(
        &self,
        ray: Ray,
        medium: Option<usize>,
        channel: Option<usize>,
        generation: u32,
        weight: f64,
        counts: &mut RayCounts,
    ) -> DVec3 {
        let scene = self.scene;
        counts.deepest = counts.deepest.max(generation);
        let absorb = scene.attenuation_of(medium);
        let sigma = scene.sigma_of(medium);
        let Some(hit) = self.geometry.nearest(&ray) else {
            return self.miss_radiance(ray.dir, absorb, sigma);
        };
        let fade = Self::segment_transmittance(hit.t, absorb, sigma);
        if fade == DVec3::ZERO {
            return DVec3::ZERO;
        }
        let object = &scene.objects[hit.object];
        let mat = &scene.materials[object.material];
        let p = hit.point.p;
        let entering = ray.dir.dot(hit.n_out) < 0.0;
        let n = if entering { hit.n_out } else { -hit.n_out };
        // The shading normal, on the arriving side like n (docs/model.md §3.10).
        let smooth = hit.n_shade != hit.n_out;
        let ns = if entering { hit.n_shade } else { -hit.n_shade };
        // Shadow rays leave on the incoming side, off the surface by the
        // hit's error bound, as reflected rays do (`Hit::spawn`).
        let above = hit.spawn_point(n);

        let c = match &mat.texture {
            Some(tex) => tex.color_at(self.surface_uv(&hit, p)),
            None => mat.color,
        };
        let reflected = ray.dir - 2.0 * ray.dir.dot(ns) * ns;
        let mut color = self.direct_light(p, n, ns, smooth, above, reflected, mat, c, counts);

        if mat.kd < 1.0 && generation < scene.render.max_depth {
            let share = 1.0 - mat.kd;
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
                channel,
                reflected,
            );
            let path = Path {
                medium,
                channel,
                generation,
                weight,
            };
            self.spawn_children(
                &hit, n, reflected, &fs, split, share, path, beyond, &mut color, counts,
            );
        }
        color * fade
    }
}
