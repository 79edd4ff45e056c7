//! `type = "cylinder"`: a capped circular cylinder, one closed convex solid
//! of a wall and two caps (docs/model.md §3.12). Its keys, bounds and GPU
//! record, then its f64 intersection in the order of its WGSL twin,
//! shaders/shape/cylinder.wgsl.
//!
//! In its own frame `l = R^T (p - center)`, `center` the centre of its base,
//! it is `l_x^2 + l_y^2 <= radius^2`, `0 <= l_z <= height`. Faces: 0 the
//! wall, 1 the base (`l_z = 0`), 2 the top (`l_z = height`).

use glam::{DMat3, DVec2, DVec3};

use super::{Ray, Span, face_extra, face_tolerance, gamma, turn};
use crate::gpu::layout::GpuObject;
use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform, framed_box};

pub const WALL: u32 = 0;
pub const BASE: u32 = 1;
pub const TOP: u32 = 2;

/// Reads a cylinder: `center` (of its base), `radius` and `height` (> 0),
/// its axis along its own z; placed by `scale` (the same in x and y),
/// `rotate`, `translate`.
pub fn read(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    let center = DVec3::from_array(t.require("center")?.f64s::<3>()?);
    let positive = |key: &str| -> Result<f64, SceneError> {
        let n = t.require(key)?;
        let v = n.f64()?;
        if v <= 0.0 {
            return Err(n.error(format!("{key} must be > 0, got {v}")));
        }
        Ok(v)
    };
    let radius = positive("radius")?;
    let height = positive("height")?;
    if tf.scale.x != tf.scale.y {
        return Err(t
            .get("scale")
            .expect("a non-uniform scale was given")
            .error("a cylinder scales by the same factor in x and y (it would be elliptic)"));
    }
    let (radius, height, center) = (tf.scale.x * radius, tf.scale.z * height, tf.point(center));
    if !(radius.is_finite() && height.is_finite() && center.is_finite())
        || radius == 0.0
        || height == 0.0
    {
        return Err(t
            .require("radius")?
            .error("the cylinder overflows (or vanishes) after scale and translate"));
    }
    Ok(Shape::Cylinder {
        center,
        radius,
        height,
        rotation: tf.rotation,
    })
}

/// The world box around it.
pub fn bounds(center: DVec3, radius: f64, height: f64, rotation: DMat3) -> (DVec3, DVec3) {
    let r = DVec3::new(radius, radius, 0.0);
    framed_box(center, rotation, -r, r + DVec3::new(0.0, 0.0, height))
}

/// Its GPU record, relative to the eye: the base's centre, and
/// `(radius, radius^2, height)` in `axis_u`.
pub fn record(g: &mut GpuObject, center: DVec3, radius: f64, height: f64, eye: DVec3) {
    let c = (center - eye).as_vec3();
    g.origin = [c.x, c.y, c.z, 0.0];
    g.axis_u = [radius as f32, (radius * radius) as f32, height as f32, 0.0];
}

/// Its smallest extent and its middle, for the GPU's precision check
/// (crate::gpu::unresolved).
pub fn extent(center: DVec3, radius: f64, height: f64, rotation: DMat3) -> (f64, DVec3) {
    (
        (2.0 * radius).min(height),
        center + rotation.mul_vec3(DVec3::new(0.0, 0.0, height / 2.0)),
    )
}

/// Cylinder, the wall's span: where the ray's line (in the frame) is inside
/// the infinite cylinder, by the stable roots of
/// `a t^2 + 2 b t + c = 0` with the discriminant by Lagrange's identity,
/// `b^2 - a c = a r^2 - (o x d)_z^2`, which stays accurate for a ray from far
/// away (the WGSL needs it in f32; both sides use it).
fn wall_span(radius: f64, local: &Ray) -> Option<Span> {
    let (o, d) = (local.origin, local.dir);
    let a = d.x * d.x + d.y * d.y;
    let r2 = radius * radius;
    if a == 0.0 {
        // Along the axis: inside everywhere or nowhere.
        return (o.x * o.x + o.y * o.y <= r2).then_some(Span::ALL);
    }
    let b = o.x * d.x + o.y * d.y;
    let c = o.x * o.x + o.y * o.y - r2;
    let cr = o.x * d.y - o.y * d.x;
    let disc = a * r2 - cr * cr;
    if disc < 0.0 {
        return None;
    }
    let q = -(b + disc.sqrt().copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(Span {
        t: [t0.min(t1), t0.max(t1)],
        face: [WALL, WALL],
    })
}

/// Cylinder, basic intersection: the wall's span clipped to the slab
/// `0 <= l_z <= height` of the caps, with the faces it enters and leaves by.
pub fn cylinder_basic(radius: f64, height: f64, local: &Ray) -> Option<Span> {
    let (o, d) = (local.origin, local.dir);
    wall_span(radius, local)?.clip(o.z, d.z, 0.0, height, [BASE, TOP])
}

/// Cylinder, the outward normal of `face` at `l` (in its frame); the
/// radial direction of the wall, `+-z` on the caps (`z` on the axis).
pub fn cylinder_normal(face: u32, l: DVec3) -> DVec3 {
    match face {
        WALL => DVec3::new(l.x, l.y, 0.0)
            .try_normalize()
            .unwrap_or(DVec3::Z),
        BASE => -DVec3::Z,
        _ => DVec3::Z,
    }
}

/// Cylinder, the tie window of a crossing at `t`: none on the curved wall
/// (a quadric's rule, docs/model.md §3.11), a flat face's on a cap.
pub fn cylinder_tolerance(height: f64, local: &Ray, t: f64, face: u32, rel: f64) -> f64 {
    match face {
        WALL => 0.0,
        BASE => face_tolerance(t, 0.0, local.dir.z, rel),
        _ => face_tolerance(t, height, local.dir.z, rel),
    }
}

/// Cylinder, interaction at `t` through `face`: the hit in the frame moved
/// onto the face (radially onto the wall, as a quadric's reprojection; into
/// the cap's plane exactly), its error bound in the frame and the distance
/// the next ray's test needs (see [`face_extra`]).
pub fn cylinder_interaction(
    radius: f64,
    height: f64,
    local: &Ray,
    t: f64,
    face: u32,
) -> (DVec3, DVec3, f64) {
    let mut l = local.at(t);
    let rho = l.x.hypot(l.y);
    if face == WALL {
        if rho > 0.0 {
            let s = radius / rho;
            l.x *= s;
            l.y *= s;
        }
        l.z = l.z.clamp(0.0, height);
        // The refinement's roundings, and one more for margin (reproject).
        return (l, gamma(8) * l.abs(), face_extra(l, radius));
    }
    if rho > radius {
        let s = radius / rho;
        l.x *= s;
        l.y *= s;
    }
    l.z = if face == BASE { 0.0 } else { height };
    let mut err = gamma(5) * (local.origin.abs() + (t * local.dir).abs());
    err.z = 0.0;
    (l, err, face_extra(l, height))
}

/// Cylinder, texture coordinates at `l` on `face` (docs/model.md §8): on the
/// wall the turn about the axis and the height over `height`; on a cap the
/// turn and the distance from the axis over `radius`, as a disk's.
pub fn cylinder_uv(radius: f64, height: f64, l: DVec3, face: u32) -> DVec2 {
    let u = turn(l.x, l.y);
    if face == WALL {
        DVec2::new(u, l.z / height)
    } else {
        DVec2::new(u, l.x.hypot(l.y) / radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::tests::ray;

    #[test]
    fn a_ray_across_the_axis_enters_and_leaves_by_the_wall() {
        let s = cylinder_basic(1.0, 2.0, &ray([-5.0, 0.0, 1.0], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!(s.t, [4.0, 6.0]);
        assert_eq!(s.face, [WALL, WALL]);
        // Off the axis by 0.6: the chord's half length is 0.8.
        let s = cylinder_basic(1.0, 2.0, &ray([-5.0, 0.6, 1.0], [1.0, 0.0, 0.0])).unwrap();
        assert!((s.t[0] - 4.2).abs() < 1e-15 && (s.t[1] - 5.8).abs() < 1e-15);
        assert_eq!(
            cylinder_normal(WALL, DVec3::new(-0.8, 0.6, 1.0)),
            DVec3::new(-0.8, 0.6, 0.0)
        );
    }

    #[test]
    fn a_ray_along_the_axis_enters_and_leaves_by_the_caps() {
        let s = cylinder_basic(1.0, 2.0, &ray([0.3, 0.0, -3.0], [0.0, 0.0, 1.0])).unwrap();
        assert_eq!(s.t, [3.0, 5.0]);
        assert_eq!(s.face, [BASE, TOP]);
        let s = cylinder_basic(1.0, 2.0, &ray([0.3, 0.0, 7.0], [0.0, 0.0, -1.0])).unwrap();
        assert_eq!((s.t, s.face), ([5.0, 7.0], [TOP, BASE]));
        // Outside the wall along the axis: nothing.
        assert!(cylinder_basic(1.0, 2.0, &ray([1.5, 0.0, -3.0], [0.0, 0.0, 1.0])).is_none());
    }

    #[test]
    fn a_slanted_ray_enters_by_a_cap_and_leaves_by_the_wall() {
        // From below the base's centre at 45 degrees in xz: the base at
        // t = sqrt 2 (x = 1 - 1 = 0 there), the wall x = 1 at t = 2 sqrt 2.
        let r = ray([-1.0, 0.0, -1.0], [1.0, 0.0, 1.0]);
        let s = cylinder_basic(1.0, 5.0, &r).unwrap();
        let k = 2f64.sqrt();
        assert!((s.t[0] - k).abs() < 1e-15 && (s.t[1] - 2.0 * k).abs() < 1e-15);
        assert_eq!(s.face, [BASE, WALL]);
    }

    #[test]
    fn tangent_and_rim_rays_are_decided_and_a_far_ray_is_accurate() {
        // Tangent to the wall: one double root, a zero-length span.
        let s = cylinder_basic(1.0, 2.0, &ray([-5.0, 1.0, 1.0], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!(s.t, [5.0, 5.0]);
        // Through the base's rim: enters at the rim, by the wall or the cap.
        let s = cylinder_basic(1.0, 2.0, &ray([-2.0, 0.0, -1.0], [1.0, 0.0, 1.0])).unwrap();
        assert!((s.t[0] - 2f64.sqrt()).abs() < 1e-15);
        // From 1e7 away at a unit rod: the near root to a relative 1e-15
        // (the textbook discriminant would cancel 14 digits here).
        let r = ray([-1.0e7, 0.5, 1.0], [1.0, 0.0, 0.0]);
        let s = cylinder_basic(1.0, 2.0, &r).unwrap();
        let exact = 1.0e7 - 0.75f64.sqrt();
        assert!(
            (s.t[0] - exact).abs() <= 1e-15 * exact,
            "{} vs {exact}",
            s.t[0]
        );
        let (l, err, _) = cylinder_interaction(1.0, 2.0, &r, s.t[0], s.face[0]);
        assert!((l.x.hypot(l.y) - 1.0).abs() <= err.x + err.y);
    }

    #[test]
    fn a_cap_hit_lies_in_its_plane_and_the_wall_has_no_tie_window() {
        let r = ray([0.2, 0.1, 9.0], [0.1, 0.0, -1.0]);
        let s = cylinder_basic(1.0, 2.0, &r).unwrap();
        assert_eq!(s.face[0], TOP);
        let (l, err, extra) = cylinder_interaction(1.0, 2.0, &r, s.t[0], s.face[0]);
        assert_eq!((l.z, err.z), (2.0, 0.0));
        assert!(extra > 0.0);
        assert!(cylinder_tolerance(2.0, &r, s.t[0], TOP, 9.0) > 0.0);
        assert_eq!(cylinder_tolerance(2.0, &r, s.t[0], WALL, 9.0), 0.0);
    }

    #[test]
    fn uv_turns_about_the_axis() {
        let uv = cylinder_uv(2.0, 4.0, DVec3::new(0.0, 2.0, 1.0), WALL);
        assert!((uv - DVec2::new(0.25, 0.25)).length() < 1e-15);
        let uv = cylinder_uv(2.0, 4.0, DVec3::new(-1.0, 0.0, 4.0), TOP);
        assert!((uv - DVec2::new(0.5, 0.5)).length() < 1e-15);
    }
}
