//! The photon map both backends gather from (docs/model.md §6.5): the
//! photons kept, sorted into a hashed uniform grid, and the density
//! estimate at a point (the WGSL's twin is shaders/shared/photon_map.wgsl).

use glam::{DVec3, Vec3};

use super::Plan;

/// A photon where it landed: the point, the direction it arrived along,
/// what it carries per unit of `E_c` (`IL dw l^2` times its path's
/// factors) and the pass that shot it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    pub p: DVec3,
    pub dir: Vec3,
    pub power: Vec3,
    pub pass: u32,
    /// The length `l` of its whole path from the light (its power already
    /// holds the `l^2`).
    pub travelled: f32,
}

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
