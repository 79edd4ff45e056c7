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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::tests::{FAR, gpu, probe, ray, scene};

    #[test]
    fn disk_basic_takes_both_rims_and_refuses_the_hole_and_parallel_rays() {
        let s = scene(
            "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\ninner_radius = 0.5\nmaterial = \"m\"\n",
        );
        let Shape::Disk {
            center,
            radius,
            inner_radius,
            ..
        } = s.objects[0].shape
        else {
            panic!("a disk")
        };
        let (r2, inner2) = (radius * radius, inner_radius * inner_radius);
        let down = [0.0, 0.0, -1.0];
        let cases = [
            (ray([0.75, 0.0, 1.0], down), Some(1.0)),
            (ray([1.0, 0.0, 1.0], down), Some(1.0)), // the outer rim, inclusive
            (ray([0.5, 0.0, 1.0], down), Some(1.0)), // the inner rim, inclusive
            (ray([0.25, 0.0, 1.0], down), None),     // the hole
            (ray([0.75, 0.0, 1.0], [1.0, 0.0, 0.0]), None), // parallel to the plane
        ];
        for (r, want) in &cases {
            let t = disk_basic(center, r2, inner2, r, FAR, false).map(|(t, _)| t);
            assert_eq!(t, *want, "{r:?}");
        }
        let Some(g) = gpu(&s) else { return };
        let rays: Vec<Ray> = cases.iter().map(|c| c.0).collect();
        let out = probe(
            &g,
            "vec4<f32>(disk_basic(0u, o, d, t_max), 0.0, 0.0, 0.0)",
            &rays,
        );
        for ((r, want), got) in cases.iter().zip(&out) {
            let got = (got[0] > 0.0).then_some(f64::from(got[0]));
            assert_eq!(got, *want, "GPU {r:?}");
        }
    }
}
