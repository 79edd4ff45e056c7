//! Quadric: an ellipsoid or a one-sheet hyperboloid, z-clipped
//! (docs/model.md §3.4–§3.7). Their keys, bounds, GPU record and precision
//! extent, then their f64 intersection in the order of its WGSL twin,
//! shaders/shape/quadric.wgsl, and their uv.

use glam::{DMat3, DVec2, DVec3};

use super::{BoundedPoint, Frame, Ray, gamma, turn};
use crate::gpu::layout::GpuObject;
use crate::scene::load::{axes, placed_z_range, positive, vec3, z_range};
use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform, framed_box};

/// Reads an ellipsoid: `center`, `axes` (each > 0), `z_range`.
pub fn read_ellipsoid(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    ellipsoid(t, tf, axes(t)?)
}

/// Reads the shorthand `sphere`: an ellipsoid of three equal semi-axes
/// `radius` (> 0).
pub fn read_sphere(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    let radius = positive(&t.require("radius")?, "radius")?;
    ellipsoid(t, tf, DVec3::splat(radius))
}

fn ellipsoid(t: &Table, tf: &Transform, axes: DVec3) -> Result<Shape, SceneError> {
    let center = vec3(&t.require("center")?)?;
    Ok(Shape::Ellipsoid {
        center: tf.point(center),
        axes: tf.scale * axes,
        z_range: placed_z_range(z_range(t)?, tf),
        rotation: tf.rotation,
    })
}

/// Reads a hyperboloid: `center`, `axes` (each > 0), `z_range`.
pub fn read_hyperboloid(t: &Table, tf: &Transform) -> Result<Shape, SceneError> {
    let center = vec3(&t.require("center")?)?;
    Ok(Shape::Hyperboloid {
        center: tf.point(center),
        axes: tf.scale * axes(t)?,
        z_range: placed_z_range(z_range(t)?, tf),
        rotation: tf.rotation,
    })
}

/// The world box around an ellipsoid: its frame's box, cut by the clip range.
pub fn ellipsoid_bounds(
    center: DVec3,
    axes: DVec3,
    z_range: [f64; 2],
    rotation: DMat3,
) -> (DVec3, DVec3) {
    // In q = R^T p, relative to the centre.
    let cz = rotation.transpose().mul_vec3(center).z;
    let lo = DVec3::new(-axes.x, -axes.y, (-axes.z).max(z_range[0] - cz));
    let hi = DVec3::new(axes.x, axes.y, axes.z.min(z_range[1] - cz));
    framed_box(center, rotation, lo, hi)
}

/// The world box around a hyperboloid: its frame's box up to the farther
/// clip plane (infinite when it is unclipped).
pub fn hyperboloid_bounds(
    center: DVec3,
    axes: DVec3,
    z_range: [f64; 2],
    rotation: DMat3,
) -> (DVec3, DVec3) {
    let cz = rotation.transpose().mul_vec3(center).z;
    let (z0, z1) = (z_range[0] - cz, z_range[1] - cz);
    let dz = z0.abs().max(z1.abs());
    let grow = (1.0 + (dz / axes.z).powi(2)).sqrt();
    let r = DVec3::new(axes.x * grow, axes.y * grow, 0.0);
    framed_box(
        center,
        rotation,
        DVec3::new(-r.x, -r.y, z0),
        DVec3::new(r.x, r.y, z1),
    )
}

/// An f64 clip bound relative to the eye, kept finite for the shader.
fn bound(z: f64) -> f32 {
    (z as f32).clamp(-f32::MAX, f32::MAX)
}

/// Its GPU record, relative to the eye: the centre, the inverse semi-axes in
/// `axis_u`, the clip range relative to the eye and the z semi-axis in
/// `axis_v`, and the axes' signs in `normal` (z negative for a hyperboloid).
pub fn record(
    g: &mut GpuObject,
    center: DVec3,
    axes: DVec3,
    z_range: [f64; 2],
    rotation: DMat3,
    hyperboloid: bool,
    eye: DVec3,
) {
    g.origin = (center - eye).as_vec3().extend(0.0).to_array();
    g.axis_u = axes.recip().as_vec3().extend(0.0).to_array();
    // q.z of the eye: the clip range relative to it (eye.z unrotated).
    let eye_z = if rotation == DMat3::IDENTITY {
        eye.z
    } else {
        rotation.z_axis.dot(eye)
    };
    g.axis_v = [
        bound(z_range[0] - eye_z),
        bound(z_range[1] - eye_z),
        axes.z as f32,
        0.0,
    ];
    g.normal = [1.0, 1.0, if hyperboloid { -1.0 } else { 1.0 }, 0.0];
}

/// Its smallest semi-axis and its centre, for the GPU's precision check
/// (crate::gpu::unresolved).
pub fn extent(center: DVec3, axes: DVec3) -> (f64, DVec3) {
    (axes.min_element(), center)
}

/// Quadric, basic intersection: the up-to-two roots along the ray, in
/// increasing order, by the numerically stable formulation relative to the
/// centre. (The WGSL takes `b^2 - a c` by Lagrange's identity, which f32
/// needs for rays from far away; f64 has 29 more bits than that
/// cancellation takes at the scales the model allows.)
pub(crate) fn quadric_roots(
    center: DVec3,
    inv_axes: DVec3,
    sign: DVec3,
    ray: &Ray,
) -> Option<(f64, f64)> {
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

/// Quadric, outward gradient (unnormalised) at `l = p - center`, from the
/// inverse semi-axes and the signs of the axes (docs/model.md §3).
#[inline]
pub(crate) fn quadric_gradient(l: DVec3, inv_axes: DVec3, sign: DVec3) -> DVec3 {
    l * inv_axes * inv_axes * sign
}

/// Quadric, crossings along the segment `(0, t_max)`: whether a root `t`
/// (its point at height `z`) is one, inside the clip range. `Prepared::crossings`
/// walks the roots with it, nearest first, and stops where its caller says;
/// the WGSL's `quadric_crossings` returns both at once, -1 for none. (As a
/// function taking the caller's closure, the walk cost the nearest search 5 %
/// more instructions: callgrind, glass 200x200, one thread.) Its any-hit is
/// "a crossing found".
#[inline]
pub(crate) fn quadric_in_segment(t: f64, z: f64, z_range: [f64; 2], t_max: f64) -> bool {
    t > 0.0 && t < t_max && z >= z_range[0] && z <= z_range[1]
}

/// Quadric, interaction at `t`: the hit moved onto the surface by
/// [`reproject`], with its error bound, the normal there (`n` where the
/// gradient vanishes) and the extra distance the next ray's root test
/// needs. (The WGSL also splits the hit into the roots' midpoint and a step
/// from it, which f32 needs for a small body seen from far away.)
#[inline]
#[expect(clippy::too_many_arguments, reason = "the WGSL twin's argument list")]
pub(crate) fn quadric_interaction(
    center: DVec3,
    inv_axes: DVec3,
    sign: DVec3,
    frame: &Frame,
    flip: f64,
    ray: &Ray,
    t: f64,
    n: DVec3,
) -> (BoundedPoint, DVec3, f64) {
    let local = frame.ray(ray, center);
    let (l, err, extra) = reproject(local.origin + t * local.dir, inv_axes, sign);
    let grad = frame.to_world(quadric_gradient(l, inv_axes, sign));
    let n = match grad.try_normalize() {
        Some(g) => flip * g,
        None => n,
    };
    // Back to the world through R, and adding the centre back rounds once
    // more, at |p|'s scale.
    (frame.world_point(center, l, err), n, extra)
}

/// Quadric, the tie window of a root `t`: none, so only an exactly equal
/// distance ties. A quadric meets another surface in a shared point only
/// where the two touch (the glass scene's bottom on the table), and there
/// the surfaces are apart on either side of the contact: f64 resolves that
/// gap, and a window would hand the contact's neighbourhood to the rule
/// instead (docs/model.md §3.11). Identical quadrics of two objects give
/// equal roots, which do tie.
#[inline]
pub(crate) fn quadric_tolerance(_t: f64) -> f64 {
    0.0
}

/// Moves a quadric hit `l` (relative to the centre) onto the surface, the
/// way pbrt-v4 refines a sphere hit: radially in the unit-sphere coordinates
/// `l * inv_axes` of an ellipsoid, horizontally on a hyperboloid (its xy
/// radius in those coordinates is `sqrt(1 + z^2)`). The point is then a
/// surface point up to the rounding of this step, however ill-conditioned the
/// root was (a grazing ray's t is only good to about sqrt(u)).
///
/// Returns the point, its componentwise error bound and `extra`: the distance
/// along the normal that the next ray's `c = sum s_i u_i^2 - 1` (with
/// `u = (o - center) * inv_axes`, five roundings) needs to have the right
/// sign, `gamma(6) (|u|^2 + 1) / |grad F|` — the normal-distance equivalent
/// of the error bound of the root near t = 0. Without it a ray leaving the
/// surface could find the surface again there.
pub(crate) fn reproject(l: DVec3, inv_axes: DVec3, sign: DVec3) -> (DVec3, DVec3, f64) {
    let u = l * inv_axes;
    let refined = if sign.z > 0.0 {
        l / u.length()
    } else {
        let s = ((1.0 + u.z * u.z) / (u.x * u.x + u.y * u.y)).sqrt();
        DVec3::new(l.x * s, l.y * s, l.z)
    };
    let l = if refined.is_finite() { refined } else { l };
    let u = l * inv_axes;
    let grad = 2.0 * (u * inv_axes).length();
    // Seven roundings in the refinement (products, sums, sqrt, division, the
    // final product), and one more for margin.
    let err = gamma(8) * l.abs();
    let extra = gamma(6) * (u.length_squared() + 1.0) / grad;
    (l, err, if extra.is_finite() { extra } else { 0.0 })
}

/// Ellipsoid, texture coordinates at `l` (in its frame, relative to its
/// centre): the turn about its axis and the height from its bottom (0) to
/// its top (1) (docs/model.md §8).
pub fn ellipsoid_uv(axes: DVec3, l: DVec3) -> DVec2 {
    DVec2::new(turn(l.x, l.y), (l.z / axes.z + 1.0) / 2.0)
}

/// Hyperboloid, texture coordinates at `l` (in its frame, relative to its
/// centre): the turn about its axis and the height over the z semi-axis
/// (docs/model.md §8).
pub fn hyperboloid_uv(axes: DVec3, l: DVec3) -> DVec2 {
    DVec2::new(turn(l.x, l.y), l.z / axes.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::cpu::Geometry;
    use crate::scene::Scene;
    use crate::shape::tests::{FAR, gpu, probe, ray, scene};

    /// The crossings the CPU reports for the scene's one object, nearest
    /// first (the lists' walk visits it alone).
    fn crossings(s: &Scene, r: &Ray) -> Vec<f64> {
        let g = Geometry::with_accel(s, Accel::List);
        let mut out = Vec::new();
        g.all_crossings(r, FAR, |t, _, _| {
            out.push(t);
            true
        });
        out
    }

    /// The GPU's crossings of object 0, without the -1 of none.
    fn gpu_crossings(s: &Scene, rays: &[Ray]) -> Option<Vec<Vec<f64>>> {
        let g = gpu(s)?;
        let out = probe(
            &g,
            "vec4<f32>(quadric_crossings(0u, o, d, t_max), 0.0, 0.0)",
            rays,
        );
        Some(
            out.iter()
                .map(|c| {
                    c[..2]
                        .iter()
                        .filter(|t| **t > 0.0)
                        .map(|t| f64::from(*t))
                        .collect()
                })
                .collect(),
        )
    }

    #[test]
    fn quadric_crossings_count_a_tangent_once_and_skip_roots_behind() {
        let s = scene(
            "[[objects]]\ntype = \"ellipsoid\"\ncenter = [0, 0, 0]\naxes = [1, 1, 1]\nmaterial = \"m\"\n",
        );
        let tangent = ray([1.0, -5.0, 0.0], [0.0, 1.0, 0.0]);
        let inside = ray([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!(crossings(&s, &tangent), [5.0], "a double root counts once");
        assert_eq!(
            crossings(&s, &inside),
            [1.0],
            "the root behind is not a crossing"
        );
        if let Some(g) = gpu_crossings(&s, &[tangent, inside]) {
            assert_eq!(g[0], [5.0], "GPU tangent");
            assert_eq!(g[1], [1.0], "GPU from inside");
        }
    }

    #[test]
    fn quadric_crossings_keep_a_root_on_the_clip_plane() {
        let s = scene(
            "[[objects]]\ntype = \"ellipsoid\"\ncenter = [0, 0, 0]\naxes = [1, 1, 1]\nz_range = [0, 1]\nmaterial = \"m\"\n",
        );
        // Roots at z = -1 (clipped away) and z = 1, on the bound: inclusive.
        let up = ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]);
        assert_eq!(crossings(&s, &up), [6.0]);
        // The GPU compares z relative to the eye in f32, where a root exactly
        // on the bound may round to either side (this one rounds out): it
        // must keep the root once the bound is beyond that rounding, and
        // still clip the one at z = -1.
        if let Some(g) = gpu_crossings(&s, &[up]) {
            assert!(g[0].is_empty() || g[0] == [6.0], "GPU: {:?}", g[0]);
        }
        let s = scene(
            "[[objects]]\ntype = \"ellipsoid\"\ncenter = [0, 0, 0]\naxes = [1, 1, 1]\nz_range = [0, 1.00001]\nmaterial = \"m\"\n",
        );
        if let Some(g) = gpu_crossings(&s, &[up]) {
            assert_eq!(g[0], [6.0], "GPU, bound 1e-5 beyond the root");
        }
    }

    #[test]
    fn quadric_crossings_find_a_small_ball_from_far_away() {
        let s = scene(
            "[[objects]]\ntype = \"ellipsoid\"\ncenter = [0, 0, 0]\naxes = [0.01, 0.01, 0.01]\nmaterial = \"m\"\n",
        );
        let far = ray([0.0, -1e4, 0.0], [0.0, 1.0, 0.0]);
        let c = crossings(&s, &far);
        assert_eq!(c.len(), 2);
        assert!(
            (c[0] - (1e4 - 0.01)).abs() < 1e-9 && (c[1] - (1e4 + 0.01)).abs() < 1e-9,
            "{c:?}"
        );
        if let Some(g) = gpu_crossings(&s, &[far]) {
            // f32 resolves 1e4 to about 1e-3: both walls are found, in order.
            assert_eq!(g[0].len(), 2, "GPU: {:?}", g[0]);
            for (gpu, cpu) in g[0].iter().zip(&c) {
                assert!((gpu - cpu).abs() < 4e-3, "GPU {gpu} against {cpu}");
            }
            assert!(g[0][0] < g[0][1]);
        }
    }
}
