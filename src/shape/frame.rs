//! What every kind's intersection works with, in f64: a ray, a point with
//! its error bound, the rounding bound `gamma`, and the rotated frame of a
//! quadric, a disk or a solid (docs/model.md §3.8, §3.9).

use glam::{DMat3, DVec3};

/// A ray with a unit direction.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
}

impl Ray {
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }
}

/// Unit roundoff of f64: half an ulp of 1.
pub(crate) const ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// Higham's bound on the relative error of `n` rounded f64 operations,
/// `n u / (1 - n u)` (pbrt's `gamma`).
pub(crate) const fn gamma(n: u32) -> f64 {
    let nu = n as f64 * ROUNDOFF;
    nu / (1.0 - nu)
}

/// A point with its componentwise rounding-error bound, as pbrt-v4's
/// `Point3fi`: the true point lies within `p ± err`. (`BoundedPoint` in
/// the WGSL.)
#[derive(Clone, Copy, Debug)]
pub struct BoundedPoint {
    pub p: DVec3,
    pub err: DVec3,
}

/// The rotation of a quadric's or a disk's own frame (docs/model.md §3.9):
/// the surface is intersected in `l = R^T (p - center)` with the ray
/// transformed (its direction stays unit: t is the same in both frames).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// R; `None` is the identity, skipped so that an unrotated object's
    /// arithmetic is what it was before frames existed.
    pub(crate) rotation: Option<DMat3>,
}

impl Frame {
    pub(crate) fn new(r: DMat3) -> Self {
        Self {
            rotation: (r != DMat3::IDENTITY).then_some(r),
        }
    }

    /// A world vector in the frame.
    #[inline]
    pub(crate) fn to_local(self, v: DVec3) -> DVec3 {
        match self.rotation {
            Some(r) => r.transpose().mul_vec3(v),
            None => v,
        }
    }

    /// A frame vector in the world.
    #[inline]
    pub(crate) fn to_world(self, v: DVec3) -> DVec3 {
        match self.rotation {
            Some(r) => r.mul_vec3(v),
            None => v,
        }
    }

    /// `q.z` of a world point, what `z_range` clips (see `Shape`).
    #[inline]
    pub(crate) fn clip_z(&self, p: DVec3) -> f64 {
        self.to_local(p).z
    }

    /// The ray relative to `center`, in the frame.
    #[inline]
    pub(crate) fn ray(&self, ray: &Ray, center: DVec3) -> Ray {
        Ray {
            origin: self.to_local(ray.origin - center),
            dir: self.to_local(ray.dir),
        }
    }

    /// A point of the frame (relative to `center`) in the world, with its
    /// error bound: `err` carried through R plus R's own rounding (pbrt-v4's
    /// `Transform` of a `Point3fi`), plus the rounding of adding `center`.
    pub(crate) fn world_point(&self, center: DVec3, l: DVec3, err: DVec3) -> BoundedPoint {
        let (q, e) = match self.rotation {
            Some(r) => {
                let abs = DMat3::from_cols(r.x_axis.abs(), r.y_axis.abs(), r.z_axis.abs());
                (
                    r.mul_vec3(l),
                    abs.mul_vec3(err) * (1.0 + gamma(3)) + gamma(3) * abs.mul_vec3(l.abs()),
                )
            }
            None => (l, err),
        };
        let p = center + q;
        BoundedPoint {
            p,
            err: e + gamma(1) * p.abs(),
        }
    }
}
