// Triangle: watertight (Woop, Benthin, Wald 2013, as pbrt-v4), for triangle
// objects and mesh triangles. The same functions, in the same order, are in
// src/shape/triangle.rs.

// A ray in the coordinates of the watertight triangle test (Woop, Benthin,
// Wald, JCGT 2013): axes permuted so that z is the direction's largest
// component, and the shear that maps the direction onto +z.
struct Sheared {
    // Which axis became z; x and y follow it cyclically.
    kz: u32,
    // (-d.x / d.z, -d.y / d.z, 1 / d.z) in permuted coordinates.
    s: vec3<f32>,
}

fn permute(v: vec3<f32>, kz: u32) -> vec3<f32> {
    return select(select(v, v.zxy, kz == 1u), v.yzx, kz == 0u);
}

fn shear_ray(d: vec3<f32>) -> Sheared {
    // The first largest component, as the CPU's max_position picks it.
    let a = abs(d);
    var kz = 0u;
    var m = a.x;
    if a.y > m {
        m = a.y;
        kz = 1u;
    }
    if a.z > m {
        kz = 2u;
    }
    let p = permute(d, kz);
    return Sheared(kz, vec3<f32>(-p.x / p.z, -p.y / p.z, 1.0 / p.z));
}

// A vertex relative to the ray origin, permuted and sheared in x, y (z is
// only permuted: it is scaled once the hit is known).
fn sheared_vertex(v: vec3<f32>, o: vec3<f32>, sh: Sheared) -> vec3<f32> {
    let r = permute(v - o, sh.kz);
    return vec3<f32>(r.xy + sh.s.xy * r.z, r.z);
}

// The 2D edge function a.x b.y - a.y b.x of two sheared vertices, taken as 0
// (on the edge) within its rounding bound of 0. f32 has no wider type to
// fall back to, and a driver may fuse a product into the subtraction, which
// would break the exact antisymmetry the CPU relies on; with the snap, two
// triangles that share an edge either both see 0 there (both accept) or at
// least one has a value beyond its rounding, whose sign is then right. (The
// CPU falls back to an exact FMA evaluation, edge_exact, instead.)
fn edge(a: vec3<f32>, b: vec3<f32>) -> f32 {
    let l = a.x * b.y;
    let r = a.y * b.x;
    let e = l - r;
    return select(e, 0.0, abs(e) <= gamma(2.0) * (abs(l) + abs(r)));
}

// Triangle, basic intersection: the watertight test, inclusive on the edges:
// (t, b0, b1, b2) with t < t_max and the vertices' barycentric weights; t < 0
// for a miss. Its crossings along a segment are this (one crossing).
// The vertices are stored as such (not as edges), so a shared vertex is the
// same f32 in both triangles. Only the fields a test needs are loaded.
fn triangle_basic(i: u32, o: vec3<f32>, sh: Sheared, t_max: f32) -> vec4<f32> {
    return triangle_test(objects[i].origin.xyz, objects[i].axis_u.xyz, objects[i].axis_v.xyz, o, sh, t_max);
}

// The watertight test on three vertices: a triangle object's or a mesh's.
fn triangle_test(v0: vec3<f32>, v1: vec3<f32>, v2: vec3<f32>, o: vec3<f32>, sh: Sheared, t_max: f32) -> vec4<f32> {
    let h = triangle_near(v0, v1, v2, o, sh, t_max, false);
    return vec4<f32>(h.t, h.bary);
}

// A triangle crossing with its distance's error bound (the CPU's
// triangle_near).
struct TriangleNear {
    t: f32,
    bary: vec3<f32>,
    tol: f32,
}

// The watertight test with t's error bound; with `slack` a hit is taken up
// to t_max + tol (the nearest search's tie window, docs/model.md §3.11),
// else below t_max. t < 0 for a miss.
fn triangle_near(v0: vec3<f32>, v1: vec3<f32>, v2: vec3<f32>, o: vec3<f32>, sh: Sheared, t_max: f32, slack: bool) -> TriangleNear {
    let no = TriangleNear(-1.0, vec3<f32>(-1.0), 0.0);
    let q0 = sheared_vertex(v0, o, sh);
    let q1 = sheared_vertex(v1, o, sh);
    let q2 = sheared_vertex(v2, o, sh);
    let e = vec3<f32>(edge(q1, q2), edge(q2, q0), edge(q0, q1));
    if any(e < vec3<f32>(0.0)) && any(e > vec3<f32>(0.0)) {
        return no;
    }
    let det = e.x + e.y + e.z;
    if det == 0.0 {
        // The ray lies in the triangle's plane.
        return no;
    }
    let z = vec3<f32>(q0.z, q1.z, q2.z) * sh.s.z;
    let t_scaled = dot(e, z);
    if (det < 0.0 && t_scaled >= 0.0) || (det > 0.0 && t_scaled <= 0.0) {
        return no;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if !slack && !(t < t_max) {
        return no;
    }
    // Ensure t is conservatively > 0, so that a ray spawned just off this
    // triangle does not find it again at t ~ 0: the CPU's bound (pbrt-v4's
    // error terms, the z_i's spread about t for the weights' error). WGSL's
    // 2.5-ulp divisions need no more: the shear factors' error is the same
    // for every vertex (an equivalent ray from the same origin), and 1/det's
    // is relative, which cannot change the sign of t.
    let ax = abs(vec3<f32>(q0.x, q1.x, q2.x));
    let ay = abs(vec3<f32>(q0.y, q1.y, q2.y));
    let az = abs(z);
    let max_x = max(max(ax.x, ax.y), ax.z);
    let max_y = max(max(ay.x, ay.y), ay.z);
    let max_z = max(max(az.x, az.y), az.z);
    let delta_z = gamma(3.0) * max_z;
    let delta_x = gamma(5.0) * (max_x + max_z);
    let delta_y = gamma(5.0) * (max_y + max_z);
    let delta_e = 2.0 * (gamma(2.0) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let spread = dot(abs(z - vec3<f32>(t)), vec3<f32>(1.0));
    let sum_e = dot(abs(e), vec3<f32>(1.0));
    let delta_t = (delta_e * spread + (delta_z + gamma(3.0) * max_z) * sum_e) * abs(inv_det);
    if t <= delta_t || (slack && !(t < t_max + delta_t)) {
        return no;
    }
    return TriangleNear(t, e * inv_det, delta_t);
}

// Triangle, any-hit: basic found.
fn triangle_blocks(i: u32, o: vec3<f32>, sh: Sheared, t_max: f32) -> bool {
    return triangle_basic(i, o, sh, t_max).x > 0.0;
}

// Triangle, interaction: the point from the barycentric weights, as the CPU's
// pbrt-v4 gamma(7) sum |b_i p_i| but with 1/det good to 2.5 ulp rather than
// 0.5: eleven roundings, one more for margin.
fn triangle_interaction(v0: vec3<f32>, v1: vec3<f32>, v2: vec3<f32>, bary: vec3<f32>) -> BoundedPoint {
    let w0 = bary.x * v0;
    let w1 = bary.y * v1;
    let w2 = bary.z * v2;
    return BoundedPoint(w0 + w1 + w2, gamma(12.0) * (abs(w0) + abs(w1) + abs(w2)));
}

// Triangle, the nearest search's step: this object's candidate for the
// nearest crossing after (after_t, after_i). The loops and the scene's
// unrolled lists (generated by src/gpu/lists.rs, where `i` is a constant)
// call each kind's try_*.
fn try_triangle(f: ptr<function, Found>, i: u32, o: vec3<f32>, sh: Sheared, after_t: f32, after_i: u32) {
    let h = triangle_near(objects[i].origin.xyz, objects[i].axis_u.xyz, objects[i].axis_v.xyz, o, sh, search_limit(f), slack_of(*f));
    if h.t > 0.0 && comes_after(h.t, i, after_t, after_i) {
        offer(f, Found(h.t, i, KIND_TRIANGLE, h.bary, NONE, h.tol, (*f).ties));
    }
}
