// Quadric: an ellipsoid or a one-sheet hyperboloid, z-clipped
// (docs/model.md §3). The same functions, in the same order, are in
// src/shape/quadric.rs.

// Quadric, basic intersection: the roots along the ray, ascending, by the
// numerically stable formulation relative to the centre; a miss returns
// negative roots, which every caller rejects (t > 0).
fn quadric_roots(i: u32, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let sgn = objects[i].normal.xyz;
    let inv_axes = objects[i].axis_u.xyz;
    let oc = to_local(i, o - objects[i].origin.xyz) * inv_axes;
    let dc = to_local(i, d) * inv_axes;
    let a = dot(sgn * dc, dc);
    let b = dot(sgn * oc, dc);
    let c = dot(sgn * oc, oc) - 1.0;
    if a == 0.0 {
        // Parallel to the hyperboloid's asymptotic cone: one linear root.
        if b == 0.0 {
            return vec2<f32>(-1.0);
        }
        let t = -c / (2.0 * b);
        return vec2<f32>(t, t);
    }
    // b^2 - a c by Lagrange's identity, a - sum s_i s_j (oc x dc)_k^2: the
    // textbook form cancels two terms of size |oc|^2 |dc|^2 and, for a ray
    // from far away, leaves the root too imprecise in f32 for a small spawn
    // offset (the surface's own crossings came back as acne). The CPU keeps
    // the textbook form: f64 has 29 more bits than that cancellation takes
    // at the scales the model allows.
    let cr = cross(oc, dc);
    let disc = a - dot(sgn.yzx * sgn.zxy, cr * cr);
    if disc < 0.0 {
        return vec2<f32>(-1.0);
    }
    let q = -(b + select(-1.0, 1.0, b >= 0.0) * sqrt(disc));
    if q == 0.0 {
        return vec2<f32>(0.0, 0.0);
    }
    let t0 = q / a;
    let t1 = c / q;
    return vec2<f32>(min(t0, t1), max(t0, t1));
}

// Quadric, outward gradient (unnormalised) at l = p - center, from the
// inverse semi-axes and the signs of the axes (docs/model.md §3).
fn quadric_gradient(l: vec3<f32>, inv: vec3<f32>, sgn: vec3<f32>) -> vec3<f32> {
    return l * inv * inv * sgn;
}

// Quadric, crossings along the segment (0, t_max): the roots within the clip
// range, ascending; -1 where there is none (a double root counts once).
fn quadric_crossings(i: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> vec2<f32> {
    let r = quadric_roots(i, o, d);
    let clip = objects[i].axis_v.xy;
    // q.z relative to the eye (o.z + r d.z unrotated), what the clip bounds.
    var oz = o.z;
    var dz = d.z;
    if rotated(i) {
        oz = dot(objects[i].frame_z.xyz, o);
        dz = dot(objects[i].frame_z.xyz, d);
    }
    let z = vec2<f32>(oz) + r * dz;
    let inside = (r > vec2<f32>(0.0)) & (r < vec2<f32>(t_max)) & (z >= vec2<f32>(clip.x)) & (z <= vec2<f32>(clip.y));
    let single = vec2<bool>(true, r.y != r.x);
    return select(vec2<f32>(-1.0), r, inside & single);
}

// Quadric, any-hit: a crossing found.
fn quadric_blocks(i: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    let c = quadric_crossings(i, o, d, t_max);
    return c.x > 0.0 || c.y > 0.0;
}

// Quadric, interaction at t: the hit moved onto the surface, its normal there
// (`n_fallback` where the gradient vanishes), its error bound, and `extra`,
// the distance the next ray's root test needs (see the CPU's reproject for
// the bounds). `root` is which root was hit: 0 the smaller, 1 the larger.
struct QuadricInteraction {
    point: BoundedPoint,
    n: vec3<f32>,
    extra: f32,
}

fn quadric_interaction(g: ObjectGeometry, o: vec3<f32>, d: vec3<f32>, t: f32, root: f32, n_fallback: vec3<f32>) -> QuadricInteraction {
    let center = g.origin;
    var n = n_fallback;
    var extra = 0.0;
    // Radially in unit-sphere coordinates on an ellipsoid, horizontally
    // on a hyperboloid (see the CPU's reproject for the bounds).
    let inv = g.axis_u;
    let sgn = g.normal;
    let i = g.object;
    // In the quadric's own frame, relative to its centre.
    let ol = to_local(i, o - center);
    let dl = to_local(i, d);
    var l = ol + t * dl;
    // (o - c) + t d cancels two long vectors when the ray starts far
    // away: t ~ |o - c| carries u |o - c| of rounding, all of it along
    // the ray, which for a small body seen from afar is its whole depth.
    // In unit coordinates, split the hit instead into the ray's midpoint
    // between the roots, oc - (b/a) dc = (S dc) x (oc x dc) / a (the
    // vector form of the Lagrange identity the discriminant uses), and
    // the root's step from it, sqrt(disc) / |a|. The cross product's
    // rounding moves the point sideways, as a slightly different ray
    // would, consistently with the discriminant that decided the hit.
    // (The CPU has no such split: in f64 the cancellation leaves error far
    // below its spawn offset at the scales the model allows.)
    // Near a hyperboloid's asymptotic cone (a ~ 0) both parts grow long
    // and cancel in turn: the split is used only where its parts are
    // no longer than those of (o - c) + t d.
    let oc = ol * inv;
    let dc = dl * inv;
    let a = dot(sgn * dc, dc);
    if a != 0.0 {
        let cr = cross(oc, dc);
        let disc = max(a - dot(sgn.yzx * sgn.zxy, cr * cr), 0.0);
        let step = select(-1.0, 1.0, root > 0.5) * sqrt(disc) / abs(a);
        let mid = cross(sgn * dc, cr) / a;
        let along = step * dc;
        let by_t = abs(oc) + abs(t * dc);
        let by_mid = abs(mid) + abs(along);
        if max(max(by_mid.x, by_mid.y), by_mid.z) <= max(max(by_t.x, by_t.y), by_t.z) {
            l = (mid + along) / inv;
        }
    }
    let u = l * inv;
    var refined = l / length(u);
    if sgn.z < 0.0 {
        let s = sqrt((1.0 + u.z * u.z) / (u.x * u.x + u.y * u.y));
        refined = vec3<f32>(l.xy * s, l.z);
    }
    // Keeps l where the refinement is not finite (a point on the axis).
    if all(abs(refined) <= vec3<f32>(3.4028234e38)) {
        l = refined;
    }
    let grad_l = to_world(i, quadric_gradient(l, inv, sgn));
    let g_len = length(grad_l);
    if g_len > 0.0 {
        n = g.flip * grad_l / g_len;
    }
    let ul = l * inv;
    let grad = 2.0 * length(ul * inv);
    // The CPU's eight roundings, with WGSL's sqrt and division: twenty.
    var err = gamma(20.0) * abs(l);
    if grad > 0.0 {
        extra = gamma(6.0) * (dot(ul, ul) + 1.0) / grad;
    }
    // Back to the world through R; adding the centre back rounds once
    // more, at |p|'s scale.
    err = to_world_error(i, l, err);
    let p = center + to_world(i, l);
    err += gamma(1.0) * abs(p);
    return QuadricInteraction(BoundedPoint(p, err), n, extra);
}

// `boxed`: test the object's bounding box first (the loops do where the
// object has one; the unrolled lists do not, see src/gpu/lists.rs).
fn try_quadric(f: ptr<function, Found>, i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, inv: vec3<f32>, boxed: bool, after_t: f32, after_i: u32) {
    let limit = search_limit(f);
    if boxed && !hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, limit) {
        return;
    }
    // A root has no slack of its own (quadric_tolerance).
    let c = quadric_crossings(i, o, d, limit);
    for (var k = 0u; k < 2u; k++) {
        let t = select(c.y, c.x, k == 0u);
        if t > 0.0 && comes_after(t, i, after_t, after_i) {
            // Which root: quadric_interaction steps from the roots' midpoint.
            offer(f, Found(t, i, kind, vec3<f32>(f32(k), 0.0, 0.0), NONE, quadric_tolerance(t), (*f).ties));
            break;
        }
    }
}

// Quadric, the tie window of a root t: none, only an exactly equal distance
// ties (the CPU's quadric_tolerance says why).
fn quadric_tolerance(t: f32) -> f32 {
    return 0.0;
}
