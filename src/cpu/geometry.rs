//! Ray–surface intersection in f64 (SPEC §3): triangles, z-clipped quadrics
//! with the far-root rule, and disks, each behind a bounding box.

use glam::{DVec2, DVec3};

use crate::scene::{Object, Scene, Shape};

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

/// The nearest hit of a ray: which object, where, and its outward normal.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub object: usize,
    /// Outward unit normal, after `flip_normal`.
    pub n_out: DVec3,
    /// Barycentric (b, c) weights on a triangle; unused elsewhere.
    pub bary: DVec2,
}

#[derive(Clone, Copy, Debug)]
enum Prim {
    Triangle {
        a: DVec3,
        e1: DVec3,
        e2: DVec3,
    },
    /// `sign` is `(1, 1, 1)` for an ellipsoid, `(1, 1, -1)` for a hyperboloid.
    Quadric {
        center: DVec3,
        inv_axes: DVec3,
        sign: DVec3,
        z_range: [f64; 2],
    },
    Disk {
        center: DVec3,
        r2: f64,
        inner2: f64,
    },
}

/// An object prepared for intersection: its primitive and bounding box.
#[derive(Clone, Debug)]
struct Prepared {
    prim: Prim,
    lo: DVec3,
    hi: DVec3,
    /// Whether the box test is worth doing (not for a single triangle).
    boxed: bool,
    flip: f64,
}

/// The scene's objects in a form made for fast intersection.
#[derive(Clone, Debug)]
pub struct Geometry {
    objects: Vec<Prepared>,
    /// A length that scales with the scene, for self-intersection offsets.
    pub scale: f64,
}

/// Relative size of the spawn offset: far above f64 rounding of a hit point
/// (about 1e-15 of its magnitude), far below any feature a scene can have.
pub const OFFSET_REL: f64 = 1e-9;

fn bounds(shape: &Shape) -> (DVec3, DVec3) {
    match *shape {
        Shape::Triangle { vertices: v, .. } => (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2])),
        Shape::Ellipsoid {
            center,
            axes,
            z_range,
        } => {
            let lo = center - axes;
            let hi = center + axes;
            (
                DVec3::new(lo.x, lo.y, lo.z.max(z_range[0])),
                DVec3::new(hi.x, hi.y, hi.z.min(z_range[1])),
            )
        }
        Shape::Hyperboloid {
            center,
            axes,
            z_range,
        } => {
            let dz = (z_range[0] - center.z)
                .abs()
                .max((z_range[1] - center.z).abs());
            let grow = (1.0 + (dz / axes.z).powi(2)).sqrt();
            let r = DVec3::new(axes.x * grow, axes.y * grow, 0.0);
            (
                DVec3::new(center.x - r.x, center.y - r.y, z_range[0]),
                DVec3::new(center.x + r.x, center.y + r.y, z_range[1]),
            )
        }
        Shape::Disk { center, radius, .. } => (
            center - DVec3::new(radius, radius, 0.0),
            center + DVec3::new(radius, radius, 0.0),
        ),
    }
}

fn prepare(o: &Object) -> Prepared {
    let prim = match o.shape {
        Shape::Triangle { vertices: v, .. } => Prim::Triangle {
            a: v[0],
            e1: v[1] - v[0],
            e2: v[2] - v[0],
        },
        Shape::Ellipsoid {
            center,
            axes,
            z_range,
        } => Prim::Quadric {
            center,
            inv_axes: axes.recip(),
            sign: DVec3::ONE,
            z_range,
        },
        Shape::Hyperboloid {
            center,
            axes,
            z_range,
        } => Prim::Quadric {
            center,
            inv_axes: axes.recip(),
            sign: DVec3::new(1.0, 1.0, -1.0),
            z_range,
        },
        Shape::Disk {
            center,
            radius,
            inner_radius,
        } => Prim::Disk {
            center,
            r2: radius * radius,
            inner2: inner_radius * inner_radius,
        },
    };
    let (lo, hi) = bounds(&o.shape);
    // Pad the box so that rounding in the slab test never culls a real hit.
    let pad = if lo.is_finite() && hi.is_finite() {
        (hi - lo).max_element() * 1e-7 + (lo.abs().max(hi.abs())).max_element() * 1e-12
    } else {
        0.0
    };
    Prepared {
        prim,
        lo: lo - pad,
        hi: hi + pad,
        boxed: !matches!(o.shape, Shape::Triangle { .. }) && lo.is_finite() && hi.is_finite(),
        flip: if o.flip_normal { -1.0 } else { 1.0 },
    }
}

/// Whether the ray meets the box anywhere in `(0, t_max)`.
fn hits_box(lo: DVec3, hi: DVec3, ray: &Ray, inv: DVec3, t_max: f64) -> bool {
    let t1 = (lo - ray.origin) * inv;
    let t2 = (hi - ray.origin) * inv;
    // f64::min/max drop a NaN (0 * inf on a slab plane), keeping the other side.
    let near = t1.min(t2);
    let far = t1.max(t2);
    let t_near = near.x.max(near.y).max(near.z).max(0.0);
    let t_far = far.x.min(far.y).min(far.z).min(t_max);
    t_near <= t_far
}

/// The up-to-two roots of a quadric along the ray, in increasing order,
/// by the numerically stable formulation relative to the centre.
fn quadric_roots(center: DVec3, inv_axes: DVec3, sign: DVec3, ray: &Ray) -> Option<(f64, f64)> {
    let o = (ray.origin - center) * inv_axes;
    let d = ray.dir * inv_axes;
    let a = (sign * d * d).element_sum();
    let b = (sign * o * d).element_sum(); // half of the usual b
    let c = (sign * o * o).element_sum() - 1.0;
    if a == 0.0 {
        // Parallel to the hyperboloid's asymptotic cone: one linear root.
        if b == 0.0 {
            return None;
        }
        let t = -c / (2.0 * b);
        return Some((t, t));
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -(b + disc.sqrt().copysign(b));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

impl Prepared {
    /// Calls `f(t, n_out, bary)` for every crossing with `0 < t < t_max`, nearest first.
    /// `f` returns `false` to stop.
    #[inline]
    fn crossings(&self, ray: &Ray, t_max: f64, f: &mut impl FnMut(f64, DVec3, DVec2) -> bool) {
        match self.prim {
            Prim::Triangle { a, e1, e2 } => {
                // Möller–Trumbore, inclusive on the edges.
                let p = ray.dir.cross(e2);
                let det = e1.dot(p);
                if det == 0.0 {
                    return;
                }
                let inv = 1.0 / det;
                let s = ray.origin - a;
                let u = s.dot(p) * inv;
                if !(0.0..=1.0).contains(&u) {
                    return;
                }
                let q = s.cross(e1);
                let v = ray.dir.dot(q) * inv;
                if v < 0.0 || u + v > 1.0 {
                    return;
                }
                let t = e2.dot(q) * inv;
                if t > 0.0 && t < t_max {
                    f(t, self.flip * e1.cross(e2).normalize(), DVec2::new(u, v));
                }
            }
            Prim::Quadric {
                center,
                inv_axes,
                sign,
                z_range,
            } => {
                let Some((t0, t1)) = quadric_roots(center, inv_axes, sign, ray) else {
                    return;
                };
                for (k, t) in [t0, t1].into_iter().enumerate() {
                    if k == 1 && t1 == t0 {
                        break;
                    }
                    if !(t > 0.0 && t < t_max) {
                        continue;
                    }
                    let p = ray.at(t);
                    if p.z < z_range[0] || p.z > z_range[1] {
                        continue;
                    }
                    let n = (p - center) * inv_axes * inv_axes * sign;
                    if !f(t, self.flip * n.normalize(), DVec2::ZERO) {
                        return;
                    }
                }
            }
            Prim::Disk { center, r2, inner2 } => {
                if ray.dir.z == 0.0 {
                    return;
                }
                let t = (center.z - ray.origin.z) / ray.dir.z;
                if !(t > 0.0 && t < t_max) {
                    return;
                }
                let p = ray.at(t);
                let rho2 = (p.x - center.x).powi(2) + (p.y - center.y).powi(2);
                if rho2 <= r2 && rho2 >= inner2 {
                    f(t, DVec3::new(0.0, 0.0, self.flip), DVec2::ZERO);
                }
            }
        }
    }
}

impl Geometry {
    pub fn new(scene: &Scene) -> Self {
        let objects: Vec<Prepared> = scene.objects.iter().map(prepare).collect();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for o in &scene.objects {
            let (a, b) = bounds(&o.shape);
            // Unbounded quadrics (no z_range) contribute their finite axes only.
            let a = DVec3::select(a.is_finite_mask(), a, DVec3::ZERO);
            let b = DVec3::select(b.is_finite_mask(), b, DVec3::ZERO);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let extent = if lo.is_finite() && hi.is_finite() {
            (hi - lo).length()
        } else {
            0.0
        };
        let view = (scene.camera.eye - scene.camera.look_at).length();
        let scale = if extent > 0.0 { extent } else { view };
        Self { objects, scale }
    }

    /// The padded bounding box of object `i`, if it has a finite one worth testing.
    pub fn bounds(&self, i: usize) -> Option<(DVec3, DVec3)> {
        let o = &self.objects[i];
        o.boxed.then_some((o.lo, o.hi))
    }

    /// Distance to move a spawned ray's origin off a surface at `p`.
    pub fn offset_at(&self, p: DVec3) -> f64 {
        OFFSET_REL * (self.scale + p.abs().max_element())
    }

    /// The nearest hit with `t > 0`.
    pub fn nearest(&self, ray: &Ray) -> Option<Hit> {
        let inv = ray.dir.recip();
        let mut best: Option<Hit> = None;
        let mut t_max = f64::INFINITY;
        for (i, o) in self.objects.iter().enumerate() {
            if o.boxed && !hits_box(o.lo, o.hi, ray, inv, t_max) {
                continue;
            }
            o.crossings(ray, t_max, &mut |t, n, bary| {
                t_max = t;
                best = Some(Hit {
                    t,
                    object: i,
                    n_out: n,
                    bary,
                });
                false
            });
        }
        best
    }

    /// Calls `f(t, object, n_out)` for every crossing in `(0, t_max)`, in no
    /// particular order; `f` returns `false` to stop the search.
    pub fn all_crossings(
        &self,
        ray: &Ray,
        t_max: f64,
        mut f: impl FnMut(f64, usize, DVec3) -> bool,
    ) {
        let inv = ray.dir.recip();
        let mut go = true;
        for (i, o) in self.objects.iter().enumerate() {
            if o.boxed && !hits_box(o.lo, o.hi, ray, inv, t_max) {
                continue;
            }
            o.crossings(ray, t_max, &mut |t, n, _| {
                go = f(t, i, n);
                go
            });
            if !go {
                return;
            }
        }
    }
}
