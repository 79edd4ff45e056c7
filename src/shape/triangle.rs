//! Triangle, for triangle objects and mesh triangles: watertight (Woop,
//! Benthin, Wald 2013, as pbrt-v4; docs/model.md §3.3). Its keys, bounds,
//! GPU record and precision extent, then its f64 intersection in the order
//! of its WGSL twin, shaders/shape/triangle.wgsl, and its uv.

use glam::{DVec2, DVec3, Vec3Swizzles};

use super::{BoundedPoint, Ray, gamma};
use crate::gpu::layout::GpuObject;
use crate::scene::load::vec3;
use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform};

/// Reads a triangle: `vertices` (three, spanning an area) and `uv` (three
/// pairs, default `[[0, 0], [1, 0], [0, 1]]`). Its placement moves its
/// vertices, after reading (the loader's `place`).
pub fn read(t: &Table, _tf: &Transform) -> Result<Shape, SceneError> {
    let vn = t.require("vertices")?;
    let items = vn.array()?;
    if items.len() != 3 {
        return Err(vn.error(format!("expected 3 vertices, found {}", items.len())));
    }
    let v = [vec3(&items[0])?, vec3(&items[1])?, vec3(&items[2])?];
    let normal = (v[1] - v[0]).cross(v[2] - v[0]);
    // Overflowing coordinates give an infinite or NaN area: refuse those too.
    if !normal.length().is_finite() || normal.length() == 0.0 {
        return Err(vn.error("triangle has zero area"));
    }
    let uv = match t.get("uv") {
        Some(un) => {
            let items = un.array()?;
            if items.len() != 3 {
                return Err(un.error(format!("expected 3 uv pairs, found {}", items.len())));
            }
            let mut uv = [DVec2::ZERO; 3];
            for (o, item) in uv.iter_mut().zip(&items) {
                *o = DVec2::from_array(item.f64s::<2>()?);
            }
            uv
        }
        None => [DVec2::ZERO, DVec2::X, DVec2::Y],
    };
    Ok(Shape::Triangle { vertices: v, uv })
}

/// The world box around it.
pub fn bounds(v: &[DVec3; 3]) -> (DVec3, DVec3) {
    (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
}

/// Its GPU record, relative to the eye: the vertices in `origin`, `axis_u`,
/// `axis_v`, the unit normal, and the vertices' uv in `uv_ab`, `uv_c`.
pub fn record(g: &mut GpuObject, v: &[DVec3; 3], uv: &[DVec2; 3], eye: DVec3) {
    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
    g.origin = (v[0] - eye).as_vec3().extend(0.0).to_array();
    g.axis_u = (v[1] - eye).as_vec3().extend(0.0).to_array();
    g.axis_v = (v[2] - eye).as_vec3().extend(0.0).to_array();
    g.normal = n.as_vec3().extend(0.0).to_array();
    let uv = uv.map(|t| t.as_vec2());
    g.uv_ab = [uv[0].x, uv[0].y, uv[1].x, uv[1].y];
    g.uv_c = [uv[2].x, uv[2].y, 0.0, 0.0];
}

/// Its smallest altitude and its centroid, for the GPU's precision check
/// (crate::gpu::unresolved).
pub fn extent(v: &[DVec3; 3]) -> (f64, DVec3) {
    // The smallest altitude: twice the area over the longest edge.
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let longest = e.iter().map(|e| e.length()).fold(0.0, f64::max);
    let area2 = e[0].cross(e[2]).length();
    let altitude = if longest > 0.0 { area2 / longest } else { 0.0 };
    (altitude, (v[0] + v[1] + v[2]) / 3.0)
}

/// A ray in the coordinates of the watertight triangle test (Woop, Benthin,
/// Wald, JCGT 2013): axes permuted so that `z` is the direction's largest
/// component, and the shear that maps the direction onto `+z`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sheared {
    /// Which axis became z; x and y follow it cyclically.
    kz: usize,
    /// `(-d_x / d_z, -d_y / d_z, 1 / d_z)` in permuted coordinates.
    s: DVec3,
}

/// `v` with axis `kz` last and the others following it cyclically.
#[inline]
pub(crate) fn permute(v: DVec3, kz: usize) -> DVec3 {
    match kz {
        0 => v.yzx(),
        1 => v.zxy(),
        _ => v,
    }
}

/// The sheared ray of direction `d`.
pub(crate) fn shear_ray(d: DVec3) -> Sheared {
    let kz = d.abs().max_position();
    let p = permute(d, kz);
    Sheared {
        kz,
        s: DVec3::new(-p.x / p.z, -p.y / p.z, 1.0 / p.z),
    }
}

/// A vertex relative to the ray origin `o`, permuted and sheared in x, y
/// (z is only permuted: it is scaled once the hit is known).
#[inline]
pub(crate) fn sheared_vertex(v: DVec3, o: DVec3, sh: &Sheared) -> DVec3 {
    let r = permute(v - o, sh.kz);
    DVec3::new(r.x + sh.s.x * r.z, r.y + sh.s.y * r.z, r.z)
}

/// The 2D edge function `a.x b.y - a.y b.x` of two sheared vertices. (The
/// WGSL's `edge` snaps values within their rounding bound to 0 instead of
/// falling back to [`edge_exact`]: f32 has no wider type, and a driver may
/// fuse a product into the subtraction, which would break the exact
/// antisymmetry this side relies on.)
#[inline]
pub(crate) fn edge(a: DVec3, b: DVec3) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `edge` with its sign exact: Kahan's difference of products with a fused
/// multiply-add has a relative error below 2u (Jeannerod, Louvet, Muller
/// 2013), so it is 0 only when the products are equal and otherwise has
/// their difference's sign. The paper's fallback evaluates in double what
/// its main path does in float; here the main path already is double.
pub(crate) fn edge_exact(a: DVec3, b: DVec3) -> f64 {
    let w = a.y * b.x;
    let err = (-a.y).mul_add(b.x, w);
    a.x.mul_add(b.y, -w) + err
}

/// The watertight ray/triangle test, inclusive on the edges: `(t, (b0, b1,
/// b2))` with `0 < t < t_max` and the barycentric weights of the vertices.
/// Two triangles sharing an edge compute that edge's function from the same
/// sheared vertices with the arguments swapped, which negates it exactly, so
/// a ray through the edge is inside one, the other or (at 0) both.
/// This is the triangle's basic intersection; its crossings along a segment
/// and its any-hit are this too (one crossing).
#[cfg(test)]
pub(crate) fn triangle_basic(
    p: &[DVec3; 3],
    ray: &Ray,
    sh: &Sheared,
    t_max: f64,
) -> Option<(f64, DVec3)> {
    triangle_near(p, ray, sh, t_max, false).map(|(t, b, _)| (t, b))
}

/// The watertight test with `t`'s error bound: `(t, weights, delta_t)`. With
/// `slack` a hit is accepted up to `t_max + delta_t` (the nearest search's
/// tie window, docs/model.md §3.11), else below `t_max`.
#[inline]
pub(crate) fn triangle_near(
    p: &[DVec3; 3],
    ray: &Ray,
    sh: &Sheared,
    t_max: f64,
    slack: bool,
) -> Option<(f64, DVec3, f64)> {
    let q = p.map(|v| sheared_vertex(v, ray.origin, sh));
    let mut e = DVec3::new(edge(q[1], q[2]), edge(q[2], q[0]), edge(q[0], q[1]));
    if e.cmpeq(DVec3::ZERO).any() {
        e = DVec3::new(
            edge_exact(q[1], q[2]),
            edge_exact(q[2], q[0]),
            edge_exact(q[0], q[1]),
        );
    }
    if e.cmplt(DVec3::ZERO).any() && e.cmpgt(DVec3::ZERO).any() {
        return None;
    }
    let det = e.element_sum();
    if det == 0.0 {
        // The ray lies in the triangle's plane.
        return None;
    }
    let z = DVec3::new(q[0].z, q[1].z, q[2].z) * sh.s.z;
    let t_scaled = e.dot(z);
    if (det < 0.0 && t_scaled >= 0.0) || (det > 0.0 && t_scaled <= 0.0) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if !slack && t >= t_max {
        return None;
    }
    // Ensure t is conservatively > 0, so that a ray spawned just off this
    // triangle does not find it again at t ~ 0. pbrt-v4's error terms for
    // the sheared coordinates (delta_x, delta_y, delta_z) and the edge
    // functions (delta_e), but a tighter bound on t: t = sum e_i z_i / sum e_i
    // is a mean of the z_i weighted by e_i (all of one sign here), so errors
    // in the weights move it by at most delta_e sum |z_i - t| / |det|, the
    // z_i's spread about t rather than pbrt's 3 max |z_i|; add the z_i's own
    // error and the rounding of the weighted sum. (With max |z_i| a small
    // triangle far along the ray had every hit rejected in f32; terms
    // proportional to |t|, like 1/det's rounding, cannot change its sign.)
    let max_x = DVec3::new(q[0].x, q[1].x, q[2].x).abs().max_element();
    let max_y = DVec3::new(q[0].y, q[1].y, q[2].y).abs().max_element();
    let max_z = z.abs().max_element();
    let delta_z = gamma(3) * max_z;
    let delta_x = gamma(5) * (max_x + max_z);
    let delta_y = gamma(5) * (max_y + max_z);
    let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let spread = (z - DVec3::splat(t)).abs().element_sum();
    let delta_t = delta_e * spread * inv_det.abs()
        + (delta_z + gamma(3) * max_z) * e.abs().element_sum() * inv_det.abs();
    if t <= delta_t || (slack && t >= t_max + delta_t) {
        return None;
    }
    Some((t, e * inv_det, delta_t))
}

/// Triangle, interaction: the point from the barycentric weights `b`,
/// within `gamma(7) sum |b_i p_i|` of the plane whatever the ray's length,
/// where `o + t d` would carry t's error as well (pbrt-v4, 6.8.5). (The
/// WGSL counts twelve roundings: its `1 / det` is good to 2.5 ulp, not 0.5.)
pub(crate) fn triangle_interaction(v: &[DVec3; 3], b: DVec3) -> BoundedPoint {
    let terms = [b.x * v[0], b.y * v[1], b.z * v[2]];
    BoundedPoint {
        p: terms[0] + terms[1] + terms[2],
        err: gamma(7) * (terms[0].abs() + terms[1].abs() + terms[2].abs()),
    }
}

/// Triangle, texture coordinates at the barycentrics `(b, c)` of its second
/// and third vertices: the vertices' `uv` interpolated (docs/model.md §8).
pub fn triangle_uv(uv: &[DVec2; 3], bary: DVec2) -> DVec2 {
    let (b, c) = (bary.x, bary.y);
    (1.0 - b - c) * uv[0] + b * uv[1] + c * uv[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::tests::{FAR, gpu, probe, ray, scene};

    #[test]
    fn triangle_basic_is_watertight_on_a_shared_edge_and_takes_a_vertex() {
        let s = scene(
            "[[objects]]\ntype = \"triangle\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"triangle\"\nvertices = [[1, 0, 0], [1, 1, 0], [0, 1, 0]]\nmaterial = \"m\"\n",
        );
        let tris = [0, 1].map(|i| match s.objects[i].shape {
            Shape::Triangle { vertices, .. } => vertices,
            _ => panic!("a triangle"),
        });
        let down = [0.0, 0.0, -1.0];
        let edge = ray([0.5, 0.5, 1.0], down);
        let vertex = ray([0.0, 0.0, 1.0], down);
        let in_plane = ray([-1.0, 0.25, 0.0], [1.0, 0.0, 0.0]);
        let cpu =
            |r: &Ray| tris.map(|p| triangle_basic(&p, r, &shear_ray(r.dir), FAR).map(|(t, _)| t));
        // Through the shared edge: at least one of the two, at t = 1.
        let e = cpu(&edge);
        assert!(e.contains(&Some(1.0)), "{e:?}");
        assert_eq!(cpu(&vertex)[0], Some(1.0));
        assert_eq!(cpu(&in_plane), [None, None]);

        let Some(g) = gpu(&s) else { return };
        let expr = "vec4<f32>(triangle_basic(0u, o, shear_ray(d), t_max).x, \
                    triangle_basic(1u, o, shear_ray(d), t_max).x, 0.0, 0.0)";
        let out = probe(&g, expr, &[edge, vertex, in_plane]);
        assert!(
            out[0][0] == 1.0 || out[0][1] == 1.0,
            "GPU shared edge: {:?}",
            out[0]
        );
        assert_eq!(out[1][0], 1.0, "GPU vertex");
        assert!(
            out[2][0] < 0.0 && out[2][1] < 0.0,
            "GPU in plane: {:?}",
            out[2]
        );
    }

    #[test]
    fn triangle_basic_finds_a_small_far_triangle_and_a_grazing_hit() {
        // A 1e-2 triangle 1e4 away: with pbrt's 3 max |z_i| in the t bound,
        // f32 rejected every hit of it (docs/accuracy.md).
        let s = scene(
            "[[objects]]\ntype = \"triangle\"\nvertices = [[-0.01, 1e4, -0.01], [0.01, 1e4, -0.01], [0, 1e4, 0.01]]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"triangle\"\nvertices = [[0, 0, 0], [10, 0, 0], [0, 10, 0]]\nmaterial = \"m\"\n",
        );
        let tris = [0, 1].map(|i| match s.objects[i].shape {
            Shape::Triangle { vertices, .. } => vertices,
            _ => panic!("a triangle"),
        });
        let far = ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        // 1e-3 above the big triangle, descending at 1e-3 rad: it meets the
        // plane at t = 1e-3 / sin(1e-3), about 1.
        let a: f64 = 1e-3;
        let grazing = ray([0.5, 1.0, 1e-3], [a.cos(), 0.0, -a.sin()]);
        let hit =
            |k: usize, r: &Ray| triangle_basic(&tris[k], r, &shear_ray(r.dir), FAR).map(|(t, _)| t);
        let t_far = hit(0, &far).expect("the far triangle is hit");
        assert!((t_far - 1e4).abs() < 1e-9, "{t_far}");
        let t_graze = hit(1, &grazing).expect("the grazing ray hits the big triangle");
        let want = 1e-3 / a.sin();
        assert!(
            (t_graze - want).abs() < 1e-9 * want,
            "{t_graze} against {want}"
        );

        let Some(g) = gpu(&s) else { return };
        let expr = "vec4<f32>(triangle_basic(0u, o, shear_ray(d), t_max).x, \
                    triangle_basic(1u, o, shear_ray(d), t_max).x, 0.0, 0.0)";
        let out = probe(&g, expr, &[far, grazing]);
        // f32 relative to the eye: 1e4 to about 1e-3, a grazing t to its
        // ulps times 1/sin.
        assert!(
            (f64::from(out[0][0]) - 1e4).abs() < 2e-3,
            "GPU far: {:?}",
            out[0]
        );
        assert!(
            (f64::from(out[1][1]) - want).abs() < 1e-3 * want,
            "GPU grazing: {:?} against {want}",
            out[1]
        );
    }
}
