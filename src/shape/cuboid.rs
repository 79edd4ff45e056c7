//! `type = "box"`: a cuboid, a closed convex solid of six faces
//! (docs/model.md §3.12). Its keys, bounds and GPU record, then its f64
//! intersection in the order of its WGSL twin, shaders/shape/cuboid.wgsl.
//!
//! In its own frame `l = R^T (p - center)` the box is `|l_a| <= half_a`;
//! face `2a` is the side `l_a = -half_a`, face `2a + 1` the side `+half_a`.

use glam::{DMat3, DVec2, DVec3};

use super::{Ray, Span, face_extra, face_tolerance, gamma};
use crate::gpu::layout::GpuObject;
use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform, framed_box};

/// Reads a box: `center`, `size` (its edge lengths along its own x, y, z,
/// each > 0), placed by `scale`, `rotate`, `translate` (scale first, along
/// the box's own axes).
pub fn read(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    let center = DVec3::from_array(t.require("center")?.f64s::<3>()?);
    let size_node = t.require("size")?;
    let size = DVec3::from_array(size_node.f64s::<3>()?);
    if size.min_element() <= 0.0 {
        return Err(size_node.error(format!(
            "size must be > 0 along each axis, got [{}, {}, {}]",
            size.x, size.y, size.z
        )));
    }
    let half = tf.scale * size / 2.0;
    let center = tf.point(center);
    if !half.is_finite() || half.min_element() <= 0.0 || !center.is_finite() {
        return Err(size_node.error("the box overflows (or vanishes) after scale and translate"));
    }
    Ok(Shape::Cuboid {
        center,
        half,
        rotation: tf.rotation,
    })
}

/// The world box around it.
pub fn bounds(center: DVec3, half: DVec3, rotation: DMat3) -> (DVec3, DVec3) {
    framed_box(center, rotation, -half, half)
}

/// Its GPU record, relative to the eye: the centre, and the half sizes in
/// `axis_u`.
pub fn record(g: &mut GpuObject, center: DVec3, half: DVec3, eye: DVec3) {
    let c = (center - eye).as_vec3();
    g.origin = [c.x, c.y, c.z, 0.0];
    let h = half.as_vec3();
    g.axis_u = [h.x, h.y, h.z, 0.0];
}

/// Its smallest extent and its centre, for the GPU's precision check
/// (crate::gpu::unresolved).
pub fn extent(center: DVec3, half: DVec3) -> (f64, DVec3) {
    (2.0 * half.min_element(), center)
}

/// Box, basic intersection: where the ray's line (in the box's frame) is
/// inside the three slabs `|l_a| <= half_a`, with the faces it enters and
/// leaves by; `None` when it misses. A line in a face's plane is inside.
pub fn cuboid_basic(half: DVec3, local: &Ray) -> Option<Span> {
    let (o, d) = (local.origin, local.dir);
    Span::ALL
        .clip(o.x, d.x, -half.x, half.x, [0, 1])?
        .clip(o.y, d.y, -half.y, half.y, [2, 3])?
        .clip(o.z, d.z, -half.z, half.z, [4, 5])
}

/// Box, the outward normal of `face` in its frame.
pub fn cuboid_normal(face: u32) -> DVec3 {
    let mut n = DVec3::ZERO;
    n[(face / 2) as usize] = if face % 2 == 1 { 1.0 } else { -1.0 };
    n
}

/// Box, the tie window of a crossing at `t` through `face`: the face is
/// flat, so its bound is a disk's (see [`face_tolerance`]); `rel` is
/// `|origin - center|_1` in the world.
pub fn cuboid_tolerance(half: DVec3, local: &Ray, t: f64, face: u32, rel: f64) -> f64 {
    let a = (face / 2) as usize;
    face_tolerance(t, half[a], local.dir[a], rel)
}

/// Box, interaction at `t` through `face`: the hit in the frame put on the
/// face exactly (no error along its normal, the only direction a spawn
/// offset uses) and inside its edges, its error bound in the frame, and the
/// distance the next ray's slab test needs (see [`face_extra`]).
pub fn cuboid_interaction(half: DVec3, local: &Ray, t: f64, face: u32) -> (DVec3, DVec3, f64) {
    let a = (face / 2) as usize;
    let mut l = local.at(t).clamp(-half, half);
    l[a] = if face % 2 == 1 { half[a] } else { -half[a] };
    let mut err = gamma(5) * (local.origin.abs() + (t * local.dir).abs());
    err[a] = 0.0;
    (l, err, face_extra(l, half[a]))
}

/// Box, texture coordinates at `l` (in its frame) on `face`: the face's
/// other two axes in cyclic order (x, y on a z face; y, z on an x face;
/// z, x on a y face), each from 0 at the face's lower edge to 1 at its upper
/// (docs/model.md §8).
pub fn cuboid_uv(half: DVec3, l: DVec3, face: u32) -> DVec2 {
    let a = (face / 2) as usize;
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    DVec2::new((l[b] / half[b] + 1.0) / 2.0, (l[c] / half[c] + 1.0) / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::tests::ray;

    const HALF: DVec3 = DVec3::new(1.0, 2.0, 3.0);

    #[test]
    fn a_ray_along_an_axis_enters_and_leaves_by_the_opposite_faces() {
        let s = cuboid_basic(HALF, &ray([-5.0, 0.5, 0.5], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!(s.t, [4.0, 6.0]);
        assert_eq!(s.face, [0, 1]);
        let s = cuboid_basic(HALF, &ray([0.0, 0.0, 10.0], [0.0, 0.0, -1.0])).unwrap();
        assert_eq!(s.t, [7.0, 13.0]);
        assert_eq!(s.face, [5, 4]);
        assert_eq!(cuboid_normal(5), DVec3::Z);
        assert_eq!(cuboid_normal(2), -DVec3::Y);
    }

    #[test]
    fn a_diagonal_ray_matches_the_slab_distances_exactly() {
        // From (-4, -4, 0) along (1, 1, 0)/sqrt 2: x = -1 at t = 3 sqrt 2,
        // y = -2 at 2 sqrt 2: enters by x, leaves by x = 1 (t = 5 sqrt 2)
        // before y = 2 (t = 6 sqrt 2).
        let r = ray([-4.0, -4.0, 0.0], [1.0, 1.0, 0.0]);
        let s = cuboid_basic(HALF, &r).unwrap();
        let k = 2f64.sqrt();
        assert!((s.t[0] - 3.0 * k).abs() <= 1e-14 * s.t[0]);
        assert!((s.t[1] - 5.0 * k).abs() <= 1e-14 * s.t[1]);
        assert_eq!(s.face, [0, 1]);
    }

    #[test]
    fn grazing_rays_along_a_face_and_an_edge_count_as_inside_and_misses_miss() {
        // In the plane y = 2 of face 3: inside (the boundary included).
        let s = cuboid_basic(HALF, &ray([-5.0, 2.0, 0.0], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!(s.t, [4.0, 6.0]);
        // Along the edge x = 1, y = 2.
        let s = cuboid_basic(HALF, &ray([1.0, 2.0, -9.0], [0.0, 0.0, 1.0])).unwrap();
        assert_eq!(s.t, [6.0, 12.0]);
        // Just outside the face plane.
        assert!(cuboid_basic(HALF, &ray([-5.0, 2.0 + 1e-12, 0.0], [1.0, 0.0, 0.0])).is_none());
        // Passing a corner diagonally outside.
        assert!(cuboid_basic(HALF, &ray([-3.0, 0.0, 0.0], [1.0, 3.0, 0.0])).is_none());
    }

    #[test]
    fn from_inside_the_entry_is_behind() {
        let s = cuboid_basic(HALF, &ray([0.0, 0.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
        assert_eq!(s.t, [-2.0, 2.0]);
        assert_eq!(s.face, [3, 2]);
    }

    #[test]
    fn far_from_the_origin_the_hit_is_on_the_face_within_its_bound() {
        // A box 1e6 away seen along a slanted ray: the interaction puts the
        // point on the face exactly, inside its bound elsewhere.
        let r = ray([-1.0e6, 0.3, 0.2], [1.0, 1e-7, -1e-7]);
        let s = cuboid_basic(HALF, &r).unwrap();
        let (l, err, extra) = cuboid_interaction(HALF, &r, s.t[0], s.face[0]);
        assert_eq!(l.x, -1.0);
        assert_eq!(err.x, 0.0);
        let exact_y = 0.3 + (1.0e6 - 1.0) * 1e-7;
        assert!(
            (l.y - exact_y).abs() <= err.y,
            "{} vs {exact_y} +- {}",
            l.y,
            err.y
        );
        assert!(extra > 0.0 && extra < 1e-12);
        let tol = cuboid_tolerance(HALF, &r, s.t[0], s.face[0], 1.0e6 + 0.5);
        assert!(tol > 0.0 && tol < 1e-8 * s.t[0]);
    }

    #[test]
    fn uv_runs_across_each_face_along_its_next_axes() {
        assert_eq!(
            cuboid_uv(HALF, DVec3::new(0.0, 2.0, 3.0), 3),
            DVec2::new(1.0, 0.5)
        );
        assert_eq!(
            cuboid_uv(HALF, DVec3::new(-1.0, -2.0, 3.0), 5),
            DVec2::new(0.0, 0.0)
        );
        assert_eq!(
            cuboid_uv(HALF, DVec3::new(1.0, 0.0, -3.0), 1),
            DVec2::new(0.5, 0.0)
        );
    }
}
