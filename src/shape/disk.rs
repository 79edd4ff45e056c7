//! Disk: a flat ring in the plane z = center.z of its frame (docs/model.md
//! §3.6). Its keys, bounds, GPU record and precision extent, then its f64
//! intersection in the order of its WGSL twin, shaders/shape/disk.wgsl, and
//! its uv.

use glam::{DMat3, DVec2, DVec3};

use super::{BoundedPoint, Ray, gamma, turn};
use crate::gpu::layout::GpuObject;
use crate::scene::load::{positive, vec3};
use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform, framed_box};

/// Reads a disk: `center`, `radius` (> 0), `inner_radius` (in `[0,
/// radius)`, default 0); `scale` the same in x and y.
pub fn read(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    let center = vec3(&t.require("center")?)?;
    let radius = positive(&t.require("radius")?, "radius")?;
    let inner_radius = match t.get("inner_radius") {
        Some(n) => {
            let r = n.f64()?;
            if !(0.0..radius).contains(&r) {
                return Err(n.error(format!("inner_radius must be in [0, radius), got {r}")));
            }
            r
        }
        None => 0.0,
    };
    if tf.scale.x != tf.scale.y {
        return Err(t
            .get("scale")
            .expect("a non-uniform scale was given")
            .error("a disk scales by the same factor in x and y (it would be an ellipse)"));
    }
    Ok(Shape::Disk {
        center: tf.point(center),
        radius: tf.scale.x * radius,
        inner_radius: tf.scale.x * inner_radius,
        rotation: tf.rotation,
    })
}

/// The world box around it: its frame's square around the outer rim.
pub fn bounds(center: DVec3, radius: f64, rotation: DMat3) -> (DVec3, DVec3) {
    let r = DVec3::new(radius, radius, 0.0);
    framed_box(center, rotation, -r, r)
}

/// Its GPU record, relative to the eye: the centre, and
/// `(radius^2, inner_radius^2, radius)` in `axis_u`.
pub fn record(g: &mut GpuObject, center: DVec3, radius: f64, inner_radius: f64, eye: DVec3) {
    g.origin = (center - eye).as_vec3().extend(0.0).to_array();
    g.axis_u = [
        (radius * radius) as f32,
        (inner_radius * inner_radius) as f32,
        radius as f32,
        0.0,
    ];
}

/// Its ring's width and its centre, for the GPU's precision check
/// (crate::gpu::unresolved).
pub fn extent(center: DVec3, radius: f64, inner_radius: f64) -> (f64, DVec3) {
    (radius - inner_radius, center)
}

/// Disk, basic intersection: the plane crossing `t` in `(0, t_max)` when it
/// lies in the ring `inner2 <= rho^2 <= r2`. A disk has one crossing, so its
/// crossings along a segment and its any-hit are this.
/// Disk, basic intersection: the plane crossing `(t, tol)` in `(0, t_max)`
/// (up to `t_max + tol` with `slack`) when it lies in the ring. `tol`
/// bounds the error of `t = (z0 - o.z) / d.z`: the subtraction and the
/// division round once each, and the ray of a rotated disk was carried into
/// its frame (three roundings of `|o - centre|` per component, docs/model.md
/// §3.11).
pub(crate) fn disk_basic(
    center: DVec3,
    r2: f64,
    inner2: f64,
    ray: &Ray,
    t_max: f64,
    slack: bool,
) -> Option<(f64, f64)> {
    if ray.dir.z == 0.0 {
        return None;
    }
    let t = (center.z - ray.origin.z) / ray.dir.z;
    let tol =
        gamma(3) * t.abs() + gamma(4) * (ray.origin - center).abs().element_sum() / ray.dir.z.abs();
    let limit = if slack { t_max + tol } else { t_max };
    if !(t > 0.0 && t < limit) {
        return None;
    }
    let q = ray.at(t) - center;
    let rho2 = q.x * q.x + q.y * q.y;
    (rho2 <= r2 && rho2 >= inner2).then_some((t, tol))
}

/// Disk, interaction at `t`: the point put in the plane exactly, so it has
/// no error along the normal (the only direction a spawn offset uses).
pub(crate) fn disk_interaction(center: DVec3, ray: &Ray, t: f64) -> BoundedPoint {
    let mut p = ray.at(t);
    p.z = center.z;
    BoundedPoint {
        p,
        err: DVec3::ZERO,
    }
}

/// Disk, texture coordinates at `l` (in its frame, relative to its centre):
/// the turn about its axis and the distance from it over the radius
/// (docs/model.md §8).
pub fn disk_uv(radius: f64, l: DVec3) -> DVec2 {
    DVec2::new(turn(l.x, l.y), l.x.hypot(l.y) / radius)
}
