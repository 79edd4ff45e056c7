// Ray-surface intersection in f32 (docs/model.md §3), one loop per object kind so
// that lanes of a SIMD group test the same kind together, and kinds the
// scene lacks compile away (HAS_* are generated per scene).

struct Hit {
    t: f32,
    // NONE for a miss.
    object: u32,
    // Outward unit normal, after flip_normal.
    n_out: vec3<f32>,
    material: u32,
    // The medium in front of the outward normal.
    outside: u32,
    // The material's (kd, ks, p, ior).
    surface: vec4<f32>,
    // C: the material colour or its texture's colour at the hit (only when
    // the search was asked to shade).
    color: vec3<f32>,
    // Only when shaded (see interaction): the hit point, refined per kind,
    // and how far a spawned ray's origin moves off the surface along
    // +-n_out, beyond the point's floating-point error.
    p: vec3<f32>,
    offset: f32,
    // The shading normal, outward and on n_out's side: interpolated on a
    // smooth mesh, n_out elsewhere (docs/model.md §3.10).
    shading: vec3<f32>,
}

// ---- Frames: a quadric or a disk is intersected in its own frame,
// l = R^T v (docs/model.md §3.9); an unrotated object (frame_z.w == 0)
// skips the products, so its arithmetic is exactly that of the world frame.

fn rotated(i: u32) -> bool {
    return objects[i].frame_z.w != 0.0;
}

fn to_local(i: u32, v: vec3<f32>) -> vec3<f32> {
    if !rotated(i) {
        return v;
    }
    return vec3<f32>(dot(objects[i].frame_x.xyz, v), dot(objects[i].frame_y.xyz, v), dot(objects[i].frame_z.xyz, v));
}

fn to_world(i: u32, l: vec3<f32>) -> vec3<f32> {
    if !rotated(i) {
        return l;
    }
    return objects[i].frame_x.xyz * l.x + objects[i].frame_y.xyz * l.y + objects[i].frame_z.xyz * l.z;
}

// The error bound of R l given l's bound err: err carried through |R| plus
// R l's own rounding (pbrt-v4's Transform of a Point3fi, with WGSL's fused
// or unfused products alike within gamma(3)); err itself unrotated.
fn to_world_error(i: u32, l: vec3<f32>, err: vec3<f32>) -> vec3<f32> {
    if !rotated(i) {
        return err;
    }
    let ax = abs(objects[i].frame_x.xyz);
    let ay = abs(objects[i].frame_y.xyz);
    let az = abs(objects[i].frame_z.xyz);
    let carried = ax * err.x + ay * err.y + az * err.z;
    let own = ax * abs(l.x) + ay * abs(l.y) + az * abs(l.z);
    return carried * (1.0 + gamma(3.0)) + gamma(3.0) * own;
}

// A point with its componentwise rounding-error bound, as pbrt-v4's
// Point3fi: the true point lies within p +- err. (BoundedPoint on the CPU.)
struct BoundedPoint {
    p: vec3<f32>,
    err: vec3<f32>,
}

// 1/d with zero components replaced by a huge finite value, so the slab
// test never computes 0 * inf.
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let tiny = 1e-30;
    let s = select(vec3<f32>(-tiny), vec3<f32>(tiny), d >= vec3<f32>(0.0));
    return 1.0 / select(d, s, abs(d) < vec3<f32>(tiny));
}

fn hits_box(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> bool {
    let t1 = (lo - o) * inv;
    let t2 = (hi - o) * inv;
    let tn = min(t1, t2);
    let tf = max(t1, t2);
    let t_near = max(max(max(tn.x, tn.y), tn.z), 0.0);
    let t_far = min(min(min(tf.x, tf.y), tf.z), t_max);
    return t_near <= t_far;
}

// Whether a crossing at (t, i) comes after (after_t, after_i) in the order
// of distance, ties broken by object index.
fn comes_after(t: f32, i: u32, after_t: f32, after_i: u32) -> bool {
    return t > after_t || (t == after_t && i > after_i && after_i != NONE);
}

// Higham's bound on the relative error of n rounded f32 operations,
// n u / (1 - n u) (pbrt's gamma); constant arguments fold at compile time.
fn gamma(n: f32) -> f32 {
    let nu = n * F32_ROUNDOFF;
    return nu / (1.0 - nu);
}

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

// ---- Triangle: watertight (Woop, Benthin, Wald 2013, as pbrt-v4). The same
// functions, in the same order, are in src/cpu/geometry.rs.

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

// ---- Quadric: an ellipsoid or a one-sheet hyperboloid, z-clipped
// (docs/model.md §3). The same functions, in the same order, are in
// src/cpu/geometry.rs.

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

// An object's geometry fields, read once per shaded hit for surface_with and
// interaction (each field read by a lane-varying index costs a gather on a
// software GPU, so only these are read, never the whole record).
struct Geometry {
    origin: vec3<f32>,
    axis_u: vec3<f32>,
    axis_v: vec3<f32>,
    normal: vec3<f32>,
    flip: f32,
    // The object record (a mesh's, for a mesh triangle).
    object: u32,
}

fn geometry_of(i: u32) -> Geometry {
    return Geometry(objects[i].origin.xyz, objects[i].axis_u.xyz, objects[i].axis_v.xyz, objects[i].normal.xyz, objects[i].flip, i);
}

// A mesh triangle's geometry, as a triangle object's: its vertices and unit
// normal (from the f32 vertices), with its mesh's flip.
fn mesh_geometry(k: u32, owner: u32) -> Geometry {
    let v0 = vertices[prims[k].a].xyz;
    let v1 = vertices[prims[k].b].xyz;
    let v2 = vertices[prims[k].c].xyz;
    return Geometry(v0, v1, v2, normalize(cross(v1 - v0, v2 - v0)), objects[owner].flip, owner);
}

// Everything shading needs about object i of `kind` at point p, with its
// geometry `g`, read once for the nearest crossing (not in the loops: a
// SIMD lane mask would run it for every crossing any lane accepts).
fn surface_with(i: u32, g: Geometry, kind: u32, t: f32, p: vec3<f32>, bary: vec2<f32>, shade: bool) -> Hit {
    var n = to_world(i, vec3<f32>(0.0, 0.0, 1.0));
    if kind == KIND_TRIANGLE {
        n = g.normal;
    } else if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        // A solid's face travels in bary.x (see hit_of).
        n = to_world(i, solid_normal(kind, u32(bary.x), to_local(i, p - g.origin)));
    } else if kind != KIND_DISK {
        if rotated(i) {
            n = normalize(to_world(i, quadric_gradient(to_local(i, p - g.origin), g.axis_u, g.normal)));
        } else {
            n = normalize(quadric_gradient(p - g.origin, g.axis_u, g.normal));
        }
    }
    var hit = Hit(t, i, n * g.flip, objects[i].material, objects[i].outside, objects[i].surface, vec3<f32>(0.0), p, 0.0, n * g.flip);
    if shade {
        let texture = objects[i].texture;
        if (HAS_CHECKER || HAS_IMAGE_TEXTURES) && texture != NONE {
            hit.color = texture_color(texture, surface_uv(i, g, kind, p, bary));
        } else {
            hit.color = objects[i].color.xyz;
        }
    }
    return hit;
}

// The interaction step of a shaded hit, the CPU's Prepared::interaction: the
// kind's interaction function gives the point from the barycentrics on a
// triangle, reprojected onto the surface on a quadric (with the normal there),
// in the plane on a disk; then the spawn
// offset SPAWN_SAFETY (dot(|n|, err + u |p|) + extra) from that point's
// componentwise error bound err. The rounding counts allow for WGSL's
// accuracy: 2.5 ulp for a division and about 4.5 for sqrt (1 / inverseSqrt),
// where IEEE f64 on the CPU has 0.5.
// `bary` holds a triangle's three barycentric weights; for a quadric, its x
// is which root was hit (0 the smaller, 1 the larger).
fn interaction(hit: ptr<function, Hit>, g: Geometry, kind: u32, o: vec3<f32>, d: vec3<f32>, bary: vec3<f32>) {
    let center = g.origin;
    let t = (*hit).t;
    var p = o + t * d;
    var n = (*hit).n_out;
    var err = vec3<f32>(0.0);
    var extra = 0.0;
    if kind == KIND_TRIANGLE {
        let b = triangle_interaction(center, g.axis_u, g.axis_v, bary);
        p = b.p;
        err = b.err;
    } else if kind == KIND_DISK {
        let b = disk_interaction(g.object, center, o, d, t);
        p = b.p;
        err = b.err;
    } else if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        let q = solid_interaction(g, kind, o, d, t, u32(bary.x));
        p = q.point.p;
        err = q.point.err;
        n = q.n;
        extra = q.extra;
    } else {
        let q = quadric_interaction(g, o, d, t, bary.x, n);
        p = q.point.p;
        err = q.point.err;
        n = q.n;
        extra = q.extra;
    }
    (*hit).p = p;
    (*hit).n_out = n;
    (*hit).shading = n;
    (*hit).offset = SPAWN_SAFETY * (dot(abs(n), err + gamma(1.0) * abs(p)) + extra);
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

fn quadric_interaction(g: Geometry, o: vec3<f32>, d: vec3<f32>, t: f32, root: f32, n_fallback: vec3<f32>) -> QuadricInteraction {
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

fn miss(t_max: f32) -> Hit {
    return Hit(t_max, NONE, vec3<f32>(0.0), NONE, NONE, vec4<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), 0.0, vec3<f32>(0.0));
}

// The nearest crossing found so far: distance, object, kind and what
// interaction needs (a triangle's barycentrics, which root of a quadric),
// with what a tie needs (docs/model.md §3.11): the distance's error bound
// (the objects' ranks are read only when a tie happens, off the hot path).
struct Found {
    t: f32,
    object: u32,
    kind: u32,
    bary: vec3<f32>,
    // The BVH primitive of a mesh triangle (kind KIND_MESH); NONE otherwise.
    prim: u32,
    tol: f32,
    // Whether coincident crossings tie (a traced ray's search), or are taken
    // strictly by distance (the shadow walk that steps from one to the next).
    ties: bool,
}

fn nothing_found(t_max: f32, ties: bool) -> Found {
    return Found(t_max, NONE, KIND_TRIANGLE, vec3<f32>(0.0), NONE, 0.0, ties);
}

// An object's rank in a tie, as the CPU's Candidate::rank: opaque before
// transparent (the top bit), then the scene's object index (hi.w).
fn rank_of(i: u32) -> u32 {
    return select(0u, 0x80000000u, objects[i].surface.w > 0.0) | u32(objects[i].hi.w);
}

// Whether a search with best-so-far f still takes a crossing with its own
// slack (the tie window) beyond f.t.
fn slack_of(f: Found) -> bool {
    return f.ties && f.object != NONE;
}

// Offers a crossing to the search: in a tie of two objects by rank,
// otherwise by distance (the CPU's Candidate::beats). Two flat crossings tie
// within the sum of their bounds, a quadric's (bound 0) only at exactly the
// same distance.
fn offer(f: ptr<function, Found>, c: Found) {
    let b = *f;
    var wins = c.t < b.t;
    let window = select(0.0, c.tol + b.tol, c.tol > 0.0 && b.tol > 0.0);
    if slack_of(b) && c.object != b.object && abs(c.t - b.t) <= window {
        wins = rank_of(c.object) < rank_of(b.object);
    }
    if wins {
        *f = c;
    }
}

// The distance up to which a search still looks: its best so far plus that
// crossing's bound, where a coincident surface may still tie with it.
fn search_limit(f: ptr<function, Found>) -> f32 {
    return (*f).t + (*f).tol;
}

// One object's candidate for the nearest crossing after (after_t, after_i),
// per kind. The loops below and the scene's unrolled lists (generated by
// src/gpu/lists.rs, where `i` is a constant) call these.
fn try_triangle(f: ptr<function, Found>, i: u32, o: vec3<f32>, sh: Sheared, after_t: f32, after_i: u32) {
    let h = triangle_near(objects[i].origin.xyz, objects[i].axis_u.xyz, objects[i].axis_v.xyz, o, sh, search_limit(f), slack_of(*f));
    if h.t > 0.0 && comes_after(h.t, i, after_t, after_i) {
        offer(f, Found(h.t, i, KIND_TRIANGLE, h.bary, NONE, h.tol, (*f).ties));
    }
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

// ---- Disk: a flat ring in the plane z = center.z (docs/model.md §3). The
// same functions, in the same order, are in src/cpu/geometry.rs.

// Disk, basic intersection: the plane crossing t in (0, t_max) when it lies
// in the ring, or -1. A disk has one crossing, so its crossings along a
// segment and its any-hit (disk_blocks) are this.
fn disk_basic(i: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> f32 {
    let center = objects[i].origin.xyz;
    var q = vec3<f32>(0.0);
    var t = -1.0;
    if rotated(i) {
        // In the disk's own frame, relative to its centre.
        let ol = to_local(i, o - center);
        let dl = to_local(i, d);
        if dl.z == 0.0 {
            return -1.0;
        }
        t = -ol.z / dl.z;
        q = ol + t * dl;
    } else {
        if d.z == 0.0 {
            return -1.0;
        }
        t = (center.z - o.z) / d.z;
        q = o + t * d - center;
    }
    if !(t > 0.0 && t < t_max) {
        return -1.0;
    }
    let rho2 = q.x * q.x + q.y * q.y;
    let radii = objects[i].axis_u.xy;
    return select(-1.0, t, rho2 <= radii.x && rho2 >= radii.y);
}

// Disk, any-hit: basic found.
fn disk_blocks(i: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    return disk_basic(i, o, d, t_max) > 0.0;
}

// Disk, interaction at t: the point put in the plane exactly, so it has no
// error along the normal (the only direction a spawn offset uses).
fn disk_interaction(i: u32, center: vec3<f32>, o: vec3<f32>, d: vec3<f32>, t: f32) -> BoundedPoint {
    if rotated(i) {
        // In the plane of the disk's own frame, then back through R.
        var l = to_local(i, o - center) + t * to_local(i, d);
        l.z = 0.0;
        let p = center + to_world(i, l);
        return BoundedPoint(p, to_world_error(i, l, vec3<f32>(0.0)) + gamma(1.0) * abs(p));
    }
    var p = o + t * d;
    p.z = center.z;
    return BoundedPoint(p, vec3<f32>(0.0));
}

// Disk, the tie window of a crossing at t (the CPU's disk_basic bound, for
// WGSL's 2.5-ulp division): the plane's distance rounds in the subtraction,
// the division and, for a rotated disk, the change of frame.
fn disk_tolerance(i: u32, o: vec3<f32>, d: vec3<f32>, t: f32) -> f32 {
    let dz = select(d.z, dot(objects[i].frame_z.xyz, d), rotated(i));
    let rel = abs(o - objects[i].origin.xyz);
    return gamma(5.0) * abs(t) + gamma(6.0) * (rel.x + rel.y + rel.z) / abs(dz);
}

fn try_disk(f: ptr<function, Found>, i: u32, o: vec3<f32>, d: vec3<f32>, after_t: f32, after_i: u32) {
    let slack = slack_of(*f);
    let limit = search_limit(f);
    let t = disk_basic(i, o, d, select(limit, 3.4028234e38, slack));
    if t > 0.0 && comes_after(t, i, after_t, after_i) {
        let tol = disk_tolerance(i, o, d, t);
        if !slack || t < limit + tol {
            offer(f, Found(t, i, KIND_DISK, vec3<f32>(0.0), NONE, tol, (*f).ties));
        }
    }
}

fn kind_of(i: u32) -> u32 {
    if i < params.first_ellipsoid {
        return KIND_TRIANGLE;
    }
    if i < params.first_hyperboloid {
        return KIND_ELLIPSOID;
    }
    if (HAS_CUBOIDS || HAS_CYLINDERS) && i >= params.first_cuboid {
        return select(KIND_CYLINDER, KIND_CUBOID, i < params.first_cylinder);
    }
    return select(KIND_DISK, KIND_HYPERBOLOID, i < params.first_disk);
}

// The nearest crossing with 0 < t < t_max that comes after (after_t, after_i),
// by one loop per kind over the object buffer.
fn search_after(o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32, ties: bool) -> Found {
    var f = nothing_found(t_max, ties);
    if SCENE_BVH {
        var unused: Crossings;
        bvh_walk(WALK_NEAREST, &f, &unused, o, d, t_max, after_t, after_i);
        return f;
    }
    let inv = safe_inverse(d);
    if HAS_TRIANGLES {
        let sh = shear_ray(d);
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            try_triangle(&f, i, o, sh, after_t, after_i);
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            let kind = select(KIND_HYPERBOLOID, KIND_ELLIPSOID, i < params.first_hyperboloid);
            try_quadric(&f, i, kind, o, d, inv, objects[i].lo.w != 0.0, after_t, after_i);
        }
    }
    if HAS_DISKS {
        for (var i = params.first_disk; i < params.first_cuboid; i++) {
            try_disk(&f, i, o, d, after_t, after_i);
        }
    }
    if HAS_CUBOIDS || HAS_CYLINDERS {
        for (var i = params.first_cuboid; i < params.num_objects; i++) {
            try_solid(&f, i, kind_of(i), o, d, inv, true, after_t, after_i);
        }
    }
    return f;
}

// The surface record of a search's result; `shade` also fills in the
// colour and prepares the hit for spawning rays.
fn hit_of(f: Found, o: vec3<f32>, d: vec3<f32>, t_max: f32, shade: bool) -> Hit {
    if f.object == NONE {
        return miss(t_max);
    }
    // A mesh triangle is shaded as a triangle object with its mesh's record.
    var kind = f.kind;
    var g: Geometry;
    if HAS_MESHES && kind == KIND_MESH {
        g = mesh_geometry(f.prim, f.object);
        kind = KIND_TRIANGLE;
    } else {
        g = geometry_of(f.object);
    }
    // A mesh whose vertices carry uv (u in the vertices' w, v in the
    // normals'): the interpolated uv, which the mesh record's barycentric
    // mapping passes through unchanged.
    var uv = f.bary.yz;
    if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        // A solid's face, for its normal and uv.
        uv = f.bary.xy;
    }
    if HAS_MESH_UVS && f.kind == KIND_MESH && objects[f.object].uv_c.z != 0.0 {
        let p = prims[f.prim];
        let b = f.bary;
        uv = b.x * vec2<f32>(vertices[p.a].w, normals[p.a].w) + b.y * vec2<f32>(vertices[p.b].w, normals[p.b].w)
            + b.z * vec2<f32>(vertices[p.c].w, normals[p.c].w);
    }
    var hit = surface_with(f.object, g, kind, f.t, o + f.t * d, uv, shade);
    if shade {
        interaction(&hit, g, kind, o, d, f.bary);
        if HAS_SMOOTH && f.kind == KIND_MESH && objects[f.object].normal.w != 0.0 {
            hit.shading = smooth_normal(f.prim, f.bary, hit.n_out);
        }
    }
    return hit;
}

// A smooth mesh's shading normal at barycentric weights b: the vertex
// normals interpolated, normalised and turned to the side of the geometric
// normal n (the CPU's smooth_normal); n where the interpolation vanishes.
fn smooth_normal(k: u32, b: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let s = b.x * normals[prims[k].a].xyz + b.y * normals[prims[k].b].xyz + b.z * normals[prims[k].c].xyz;
    let len = length(s);
    if !(len > 0.0) {
        return n;
    }
    let u = s / len;
    return select(u, -u, dot(u, n) < 0.0);
}

// ---- The BVH (docs/gpu.md, "BVH"): one walk for the three searches. The
// mode is a constant at every call, so each caller's copy compiles to its
// own loop. The CPU's Geometry::walk is the same traversal in f64.
const WALK_NEAREST: u32 = 0u;
const WALK_BLOCKED: u32 = 1u;
const WALK_CROSSINGS: u32 = 2u;

// The slab test of a node, its far distance enlarged by 1 + 2 gamma(3) so
// that rounding never culls a ray that meets the box (pbrt-v4).
fn hits_node(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> bool {
    let t1 = (lo - o) * inv;
    let t2 = (hi - o) * inv;
    let tn = min(t1, t2);
    let tf = max(t1, t2);
    let t_near = max(max(max(tn.x, tn.y), tn.z), 0.0);
    let t_far = min(min(tf.x, tf.y), tf.z) * (1.0 + 2.0 * gamma(3.0));
    return t_near <= min(t_far, t_max);
}

// One object record met by a walk, by its kind: the nearest candidate, an
// any-hit (returns true to stop), or its crossings added to the list.
fn walk_object(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, i: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, inv: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let kind = kind_of(i);
    if HAS_TRIANGLES && kind == KIND_TRIANGLE {
        if mode == WALK_NEAREST {
            try_triangle(f, i, o, sh, after_t, after_i);
        } else {
            let t = triangle_basic(i, o, sh, t_max).x;
            if t > 0.0 {
                if mode == WALK_BLOCKED {
                    return true;
                }
                add_crossing(c, t, i, left_attenuation_of(i, kind, t, o, d));
            }
        }
    } else if HAS_DISKS && kind == KIND_DISK {
        if mode == WALK_NEAREST {
            try_disk(f, i, o, d, after_t, after_i);
        } else {
            let t = disk_basic(i, o, d, t_max);
            if t > 0.0 {
                if mode == WALK_BLOCKED {
                    return true;
                }
                add_crossing(c, t, i, left_attenuation_of(i, kind, t, o, d));
            }
        }
    } else if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        if mode == WALK_NEAREST {
            try_solid(f, i, kind, o, d, inv, false, after_t, after_i);
        } else {
            let r = solid_crossings(i, kind, o, d, t_max);
            if mode == WALK_BLOCKED {
                return r.x > 0.0 || r.y > 0.0;
            }
            if r.x > 0.0 {
                add_crossing(c, r.x, i, solid_left_of(i, false));
            }
            if r.y > 0.0 {
                add_crossing(c, r.y, i, solid_left_of(i, true));
            }
        }
    } else if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        if mode == WALK_NEAREST {
            try_quadric(f, i, kind, o, d, inv, false, after_t, after_i);
        } else {
            let r = quadric_crossings(i, o, d, t_max);
            if mode == WALK_BLOCKED {
                return r.x > 0.0 || r.y > 0.0;
            }
            if r.x > 0.0 {
                add_crossing(c, r.x, i, left_attenuation_of(i, kind, r.x, o, d));
            }
            if r.y > 0.0 {
                add_crossing(c, r.y, i, left_attenuation_of(i, kind, r.y, o, d));
            }
        }
    }
    return false;
}

// Primitive k of the tree: a mesh triangle, or an object record.
fn walk_prim(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, k: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, inv: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let prim = prims[k];
    if HAS_MESHES && prim.a != NONE {
        let v0 = vertices[prim.a].xyz;
        let v1 = vertices[prim.b].xyz;
        let v2 = vertices[prim.c].xyz;
        if mode == WALK_NEAREST {
            let n = triangle_near(v0, v1, v2, o, sh, t_max, slack_of(*f));
            if n.t > 0.0 && comes_after(n.t, prim.object, after_t, after_i) {
                offer(f, Found(n.t, prim.object, KIND_MESH, n.bary, k, n.tol, (*f).ties));
            }
            return false;
        }
        let h = triangle_test(v0, v1, v2, o, sh, t_max);
        if h.x > 0.0 {
            if mode == WALK_BLOCKED {
                return true;
            }
            if mode == WALK_CROSSINGS {
                let i = prim.object;
                let exiting = dot(d, cross(v1 - v0, v2 - v0) * objects[i].flip) >= 0.0;
                add_crossing(c, h.x, i, left_record(select(objects[i].outside, objects[i].material, exiting)));
            }
        }
        return false;
    }
    return walk_object(mode, f, c, prim.object, o, d, sh, inv, t_max, after_t, after_i);
}

// The walk: nodes whose box the ray meets in (0, t_max), the nearer child
// first (by the ray's sign on the node's split axis), with a stack of
// BVH_STACK entries (the build's depth limit: it never overflows); then the
// unbounded hyperboloids. For the nearest search t_max is the nearest
// crossing so far. Returns true when an any-hit walk found one.
fn bvh_walk(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let inv = safe_inverse(d);
    let sh = shear_ray(d);
    let neg = d < vec3<f32>(0.0);
    if params.num_nodes > 0u {
        var stack: array<u32, BVH_STACK>;
        var sp = 0u;
        var node = 0u;
        loop {
            let limit = select(t_max, search_limit(f), mode == WALK_NEAREST);
            if hits_node(nodes[node].lo, nodes[node].hi, o, inv, limit) {
                let info = nodes[node].info;
                let offset = nodes[node].offset;
                let count = info & NODE_COUNT_MASK;
                if count == 0u {
                    let far_first = select(neg.x, select(neg.y, neg.z, (info >> 30u) == 2u), (info >> 30u) != 0u);
                    stack[sp] = select(offset, node + 1u, far_first);
                    sp += 1u;
                    node = select(node + 1u, offset, far_first);
                    continue;
                }
                for (var k = offset; k < offset + count; k++) {
                    let lim = select(t_max, search_limit(f), mode == WALK_NEAREST);
                    if walk_prim(mode, f, c, k, o, d, sh, inv, lim, after_t, after_i) {
                        return true;
                    }
                }
            }
            if sp == 0u {
                break;
            }
            sp -= 1u;
            node = stack[sp];
        }
    }
    if HAS_HYPERBOLOIDS {
        let last = params.first_hyperboloid + params.num_unbounded;
        for (var i = params.first_hyperboloid; i < last; i++) {
            let lim = select(t_max, search_limit(f), mode == WALK_NEAREST);
            if walk_object(mode, f, c, i, o, d, sh, inv, lim, after_t, after_i) {
                return true;
            }
        }
    }
    return false;
}

fn nearest_after(o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32, shade: bool) -> Hit {
    return hit_of(search_after(o, d, t_max, after_t, after_i, shade), o, d, t_max, shade);
}

// The nearest hit of a traced ray, shaded: by the scene's own unrolled list
// when it has one (SCENE_LISTS), else by the loops.
fn nearest(o: vec3<f32>, d: vec3<f32>) -> Hit {
    let t_max = 3.4028234e38;
    if SCENE_LISTS {
        return hit_of(scene_nearest(o, d), o, d, t_max, true);
    }
    return nearest_after(o, d, t_max, 0.0, NONE, true);
}
