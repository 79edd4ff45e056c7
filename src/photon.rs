//! The photon plan of `shadows = "caustics"` (docs/model.md §6.5), shared by
//! both backends: which directions each light shoots its photons in, what
//! each carries, and the gather radius of each pass. The CPU traces them in
//! `cpu::photon`, the GPU in `shaders/photon.wgsl`; both take the same
//! directions from here.

use glam::DVec3;

use crate::scene::{Caustics, Scene};

mod map;
pub use map::{Photon, PhotonMap, bucket};

/// The photons the density estimate aims to find in a gather disc where the
/// photons spread evenly over the targets' cross-sections (the automatic
/// radius, docs/model.md §6.5).
pub const PHOTONS_PER_DISC: f64 = 50.0;

/// The warning for `shadows = "caustics"` with nothing to aim photons at.
pub const NO_TARGETS: &str = "shadows = \"caustics\" but no light and no transparent object (or material with caustics = true) to aim photons at: rendering as solid";

/// How each pass's radius shrinks (Knaus and Zwicker's alpha).
pub const ALPHA: f64 = 2.0 / 3.0;

/// The directions from one light towards one target: a cone around `axis`
/// with half-angle cosine `cos_max` (-1: every direction).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    pub light: usize,
    pub origin: DVec3,
    pub axis: DVec3,
    /// Two unit vectors completing `axis` to a right-handed frame.
    pub u: DVec3,
    pub v: DVec3,
    pub cos_max: f64,
    /// Photons of this cone in each pass.
    pub count: u32,
    /// What each photon carries as it leaves: `IL * dw` with `dw` the
    /// cone's solid angle over its count.
    pub power: DVec3,
    /// The first cone of the same light: a direction that falls in one of
    /// the cones `first..self` is dropped, so overlapping cones shoot each
    /// direction once.
    pub first: usize,
}

/// Every cone, and each pass's radius.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub cones: Vec<Cone>,
    /// The gather radius of each pass, largest first, when `[caustics]`
    /// gives `radius`; else chosen from the photons kept
    /// ([`Plan::radii_for`]).
    pub radii: Option<Vec<f64>>,
    pub passes: u32,
    /// The side of the cells [`auto_radius`] counts the photons' area in.
    pub area_cell: f64,
    /// The photons of one pass over all cones (their counts' sum).
    pub per_pass: u64,
}

impl Plan {
    pub fn passes(&self) -> u32 {
        self.passes
    }

    /// Each pass's radius for these kept photons' points.
    pub fn radii_for(&self, points: impl Iterator<Item = DVec3>) -> Vec<f64> {
        match &self.radii {
            Some(r) => r.clone(),
            None => radii(
                auto_radius(points, self.passes, self.area_cell),
                self.passes,
            ),
        }
    }
}

/// The bounding spheres of the objects photons are aimed at: transparent
/// bodies and materials with `caustics = true`. `None` radius: the object is
/// unbounded, and every direction aims at it.
pub fn targets(scene: &Scene) -> Vec<(DVec3, Option<f64>)> {
    scene
        .objects
        .iter()
        .filter(|o| {
            let m = &scene.materials[o.material];
            m.ior.is_some() || m.caustics
        })
        .map(|o| {
            let (lo, hi) = o.shape.bounds();
            let c = (lo + hi) / 2.0;
            let r = (hi - lo).length() / 2.0;
            if c.is_finite() && r.is_finite() {
                (c, Some(r))
            } else {
                (DVec3::ZERO, None)
            }
        })
        .collect()
}

/// The plan of a scene, or `None` when it has no target or no light.
pub fn plan(scene: &Scene) -> Option<Plan> {
    let settings: &Caustics = &scene.render.caustics;
    let targets = targets(scene);
    if targets.is_empty() || scene.lights.is_empty() {
        return None;
    }
    // Each cone's share: its light's mean intensity times its solid angle.
    let mut cones = Vec::new();
    let mut weights = Vec::new();
    for (li, light) in scene.lights.iter().enumerate() {
        let first = cones.len();
        for &(c, r) in &targets {
            let to = c - light.position;
            let dist = to.length();
            let (axis, cos_max) = match r {
                Some(r) if dist > r => (to / dist, (1.0 - (r / dist).powi(2)).max(0.0).sqrt()),
                _ => (DVec3::Z, -1.0),
            };
            let solid_angle = 2.0 * std::f64::consts::PI * (1.0 - cos_max);
            let (u, v) = axis.any_orthonormal_pair();
            cones.push(Cone {
                light: li,
                origin: light.position,
                axis,
                u,
                v,
                cos_max,
                count: 0,
                power: light.intensity * solid_angle,
                first,
            });
            weights.push(light.intensity.element_sum() / 3.0 * solid_angle);
        }
    }
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return None;
    }
    // Cumulative rounding: the counts add up to `photons` exactly.
    let n = f64::from(settings.photons);
    let mut acc = 0.0;
    let mut given = 0u64;
    for (cone, w) in cones.iter_mut().zip(&weights) {
        acc += w;
        let upto = (n * acc / total).round() as u64;
        cone.count = (upto - given) as u32;
        given = upto;
        if cone.count > 0 {
            cone.power /= f64::from(cone.count);
        }
    }
    let area: f64 = targets.iter().map(|t| t.1.unwrap_or(1.0).powi(2)).sum();
    Some(Plan {
        cones,
        radii: settings.radius.map(|r| radii(r, settings.passes)),
        passes: settings.passes,
        area_cell: area.sqrt() / AREA_CELLS,
        per_pass: given,
    })
}

/// The area cells' side: the root of the targets' summed squared radii over
/// this.
pub const AREA_CELLS: f64 = 32.0;

/// The automatic first radius (docs/model.md §6.5): the radius of a disc
/// that holds [`PHOTONS_PER_DISC`] of one pass's photons at the typical
/// density of the kept photons, `sqrt(M / (pi rho))`. `rho` is the density
/// of the median photon's cell: the photons are counted in cells of side
/// `h`, a cell holding `c` of them has `c / (h^2 K)` per pass for `K`
/// passes, and half the photons lie in cells at least that dense. (The
/// cells are shifted off the origin by fractions of a cell.)
pub fn auto_radius(points: impl Iterator<Item = DVec3>, passes: u32, h: f64) -> f64 {
    let mut cells = std::collections::HashMap::<(i64, i64, i64), u64>::new();
    let mut kept = 0u64;
    // Offset by a fraction no scene coordinate is likely to sit on, so that
    // photons on a plane such as z = 0 do not straddle two layers of cells.
    let shift = DVec3::new(0.313_1, 0.267_1, 0.145_3);
    for p in points {
        let q = (p / h + shift).floor();
        *cells
            .entry((q.x as i64, q.y as i64, q.z as i64))
            .or_default() += 1;
        kept += 1;
    }
    if kept == 0 {
        return h;
    }
    let mut counts: Vec<u64> = cells.into_values().collect();
    counts.sort_unstable_by(|a, b| b.cmp(a));
    let mut seen = 0;
    let mut median = counts[0];
    for c in counts {
        seen += c;
        median = c;
        if 2 * seen >= kept {
            break;
        }
    }
    let rho = median as f64 / (h * h * f64::from(passes));
    (PHOTONS_PER_DISC / (std::f64::consts::PI * rho)).sqrt()
}

/// Each pass's radius: `r_(k+1)^2 = r_k^2 (k + alpha) / (k + 1)` from `r_1`
/// (Knaus and Zwicker's progressive photon mapping).
pub fn radii(r1: f64, passes: u32) -> Vec<f64> {
    let mut r2 = r1 * r1;
    (1..=passes)
        .map(|k| {
            let r = r2.sqrt();
            r2 *= (f64::from(k) + ALPHA) / (f64::from(k) + 1.0);
            r
        })
        .collect()
}

/// The radical inverse of `i` in base 2 (the bits of `i` mirrored about the
/// binary point).
pub fn radical_inverse_2(i: u32) -> f64 {
    f64::from(i.reverse_bits()) / 4_294_967_296.0
}

/// The radical inverse of `i` in base 3.
pub fn radical_inverse_3(mut i: u32) -> f64 {
    let mut digits = 0u64;
    let mut scale = 1u64;
    while i > 0 {
        digits = digits * 3 + u64::from(i % 3);
        scale *= 3;
        i /= 3;
    }
    digits as f64 / scale as f64
}

/// The direction of photon `i` of pass `pass` of `cone` (docs/model.md
/// §6.5): the Halton point `(phi_2(g), phi_3(g))`, `g = pass * count + i`,
/// spread evenly over the cone's solid angle; `None` when an earlier cone of
/// the same light already covers it.
pub fn direction(cones: &[Cone], c: usize, pass: u32, i: u32) -> Option<DVec3> {
    let cone = &cones[c];
    let g = pass.wrapping_mul(cone.count).wrapping_add(i);
    let (a, b) = (radical_inverse_2(g), radical_inverse_3(g));
    let cos_t = 1.0 - a * (1.0 - cone.cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * b;
    let d = (cone.u * phi.cos() + cone.v * phi.sin()) * sin_t + cone.axis * cos_t;
    let covered = cones[cone.first..c]
        .iter()
        .any(|e| e.count > 0 && d.dot(e.axis) >= e.cos_max);
    (!covered).then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverses_are_the_van_der_corput_points() {
        assert_eq!(radical_inverse_2(1), 0.5);
        assert_eq!(radical_inverse_2(2), 0.25);
        assert_eq!(radical_inverse_2(3), 0.75);
        assert!((radical_inverse_3(1) - 1.0 / 3.0).abs() < 1e-15);
        assert!((radical_inverse_3(5) - (2.0 / 3.0 + 1.0 / 9.0)).abs() < 1e-15);
    }

    #[test]
    fn radii_shrink_as_progressive_photon_mapping_says() {
        let r = radii(1.0, 3);
        assert_eq!(r[0], 1.0);
        assert!((r[1] * r[1] - (1.0 + ALPHA) / 2.0).abs() < 1e-15);
        assert!((r[2] * r[2] - (1.0 + ALPHA) / 2.0 * (2.0 + ALPHA) / 3.0).abs() < 1e-15);
    }
}
