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

// An object's geometry fields, read once per shaded hit for surface_with and
// interaction (each field read by a lane-varying index costs a gather on a
// software GPU, so only these are read, never the whole record).
struct ObjectGeometry {
    origin: vec3<f32>,
    axis_u: vec3<f32>,
    axis_v: vec3<f32>,
    normal: vec3<f32>,
    flip: f32,
    // The object record (a mesh's, for a mesh triangle).
    object: u32,
}

fn geometry_of(i: u32) -> ObjectGeometry {
    return ObjectGeometry(objects[i].origin.xyz, objects[i].axis_u.xyz, objects[i].axis_v.xyz, objects[i].normal.xyz, objects[i].flip, i);
}

// ---- Instances (docs/gpu.md, "Instances"): a mesh that several objects
// share is stored once in its own frame, under its own tree, and each
// object's record places it: M = R diag(scale) in frame_x/y/z, the
// eye-relative translation T in origin.xyz (the mesh's largest coordinate
// in origin.w), M^-1's columns in axis_u, axis_v and normal.xyz, uv_c.w = 1.

fn is_instance(i: u32) -> bool {
    return HAS_INSTANCES && objects[i].uv_c.w != 0.0;
}

// A vertex of instance i's mesh, placed: M l + T.
fn placed(i: u32, l: vec3<f32>) -> vec3<f32> {
    return objects[i].frame_x.xyz * l.x + objects[i].frame_y.xyz * l.y + objects[i].frame_z.xyz * l.z + objects[i].origin.xyz;
}

// A vertex normal of instance i's mesh, placed: normalize(M^-T n), whose
// components are n's dots with the columns of M^-1 (the CPU's
// Transform::normal).
fn placed_normal(i: u32, n: vec3<f32>) -> vec3<f32> {
    return normalize(vec3<f32>(dot(objects[i].axis_u.xyz, n), dot(objects[i].axis_v.xyz, n), dot(objects[i].normal.xyz, n)));
}

// A world point in instance i's frame: M^-1 (p - T) (for the box tests only).
fn unplaced(i: u32, p: vec3<f32>) -> vec3<f32> {
    return objects[i].axis_u.xyz * p.x + objects[i].axis_v.xyz * p.y + objects[i].normal.xyz * p.z;
}

// Vertex v of mesh primitive k, placed when its owner is an instance.
fn mesh_vertex(v: u32, owner: u32) -> vec3<f32> {
    if is_instance(owner) {
        return placed(owner, vertices[v].xyz);
    }
    return vertices[v].xyz;
}

// A mesh triangle's geometry, as a triangle object's: its vertices and unit
// normal (from the f32 vertices), with its mesh's flip.
fn mesh_geometry(k: u32, owner: u32) -> ObjectGeometry {
    let v0 = mesh_vertex(prims[k].a, owner);
    let v1 = mesh_vertex(prims[k].b, owner);
    let v2 = mesh_vertex(prims[k].c, owner);
    return ObjectGeometry(v0, v1, v2, normalize(cross(v1 - v0, v2 - v0)), objects[owner].flip, owner);
}

// Everything shading needs about object i of `kind` at point p, with its
// geometry `g`, read once for the nearest crossing (not in the loops: a
// SIMD lane mask would run it for every crossing any lane accepts).
fn surface_with(i: u32, g: ObjectGeometry, kind: u32, t: f32, p: vec3<f32>, bary: vec2<f32>, shade: bool) -> Hit {
    // A solid's face travels in bary.x (see hit_of).
    let n = normal_at(i, g, kind, p, u32(bary.x));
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

// The outward unit normal, before flip_normal, of object i of `kind` (with
// geometry g) at its point p, `face` the face of a solid: the one normal the
// shading (surface_with) and the shadow rays (left_attenuation) take.
fn normal_at(i: u32, g: ObjectGeometry, kind: u32, p: vec3<f32>, face: u32) -> vec3<f32> {
    var n = to_world(i, vec3<f32>(0.0, 0.0, 1.0));
    if kind == KIND_TRIANGLE {
        n = g.normal;
    } else if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        n = to_world(i, solid_normal(kind, face, to_local(i, p - g.origin)));
    } else if kind != KIND_DISK {
        if rotated(i) {
            n = normalize(to_world(i, quadric_gradient(to_local(i, p - g.origin), g.axis_u, g.normal)));
        } else {
            n = normalize(quadric_gradient(p - g.origin, g.axis_u, g.normal));
        }
    }
    return n;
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
fn interaction(hit: ptr<function, Hit>, g: ObjectGeometry, kind: u32, o: vec3<f32>, d: vec3<f32>, bary: vec3<f32>) {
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

// The nearest crossing with 0 < t < t_max that comes after (after_t, after_i):
// the BVH's walk or the lists' walk in the nearest mode.
fn search_after(o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32, ties: bool) -> Found {
    var f = nothing_found(t_max, ties);
    var unused: Crossings;
    scene_walk(WALK_NEAREST, &f, &unused, o, d, t_max, after_t, after_i);
    return f;
}

// The scene's walk in one of the three modes: the BVH's, the lists', or,
// with ray queries (SCENE_RAYQUERY), the lists' over the objects and then
// the driver's acceleration structure over the meshes' triangles (a
// nearest search there looks only up to what the lists found). Returns
// true when an any-hit walk found one.
fn scene_walk(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    if SCENE_RAYQUERY {
        if list_walk(mode, f, c, o, d, t_max, after_t, after_i) {
            return true;
        }
        return query_walk(mode, f, c, o, d, t_max, after_t, after_i);
    }
    if SCENE_BVH {
        return bvh_walk(mode, f, c, o, d, t_max, after_t, after_i);
    }
    return list_walk(mode, f, c, o, d, t_max, after_t, after_i);
}

// The surface record of a search's result; `shade` also fills in the
// colour and prepares the hit for spawning rays.
fn hit_of(f: Found, o: vec3<f32>, d: vec3<f32>, t_max: f32, shade: bool) -> Hit {
    if f.object == NONE {
        return miss(t_max);
    }
    // A mesh triangle is shaded as a triangle object with its mesh's record.
    var kind = f.kind;
    var g: ObjectGeometry;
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
            hit.shading = smooth_normal(f.prim, f.object, f.bary, hit.n_out);
        }
    }
    return hit;
}

// A smooth mesh's shading normal at barycentric weights b: the vertex
// normals interpolated, normalised and turned to the side of the geometric
// normal n (the CPU's smooth_normal); n where the interpolation vanishes.
fn smooth_normal(k: u32, owner: u32, b: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var n0 = normals[prims[k].a].xyz;
    var n1 = normals[prims[k].b].xyz;
    var n2 = normals[prims[k].c].xyz;
    if is_instance(owner) {
        n0 = placed_normal(owner, n0);
        n1 = placed_normal(owner, n1);
        n2 = placed_normal(owner, n2);
    }
    let s = b.x * n0 + b.y * n1 + b.z * n2;
    let len = length(s);
    if !(len > 0.0) {
        return n;
    }
    let u = s / len;
    return select(u, -u, dot(u, n) < 0.0);
}

// ---- The BVH (docs/gpu.md, "BVH"): one walk for the three searches. The
// mode is a constant at every call, so each caller's copy compiles to its
// own loop. The CPU's Geometry::bvh_walk walks the same tree in f64 but
// orders a node's children by their boxes' entry distances (it tests both
// boxes of a pair at once, from one cache line), where this walk takes the
// child on the ray's side of the split axis first (one box test per node).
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

// One object i of `kind` met by a walk, by the walk's mode: the nearest
// candidate, an any-hit (returns true to stop), or its crossings added to
// the list. `boxed`: test its bounding box first (the lists' walk does for
// the objects that have one; the BVH's nodes have tested theirs).
fn walk_kind(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, inv: vec3<f32>, t_max: f32, boxed: bool, after_t: f32, after_i: u32) -> bool {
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
            try_solid(f, i, kind, o, d, inv, boxed, after_t, after_i);
        } else if !boxed || hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, t_max) {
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
            try_quadric(f, i, kind, o, d, inv, boxed, after_t, after_i);
        } else if !boxed || hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, t_max) {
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

// One object record met by the BVH walk, by its kind.
fn walk_object(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, i: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, inv: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    return walk_kind(mode, f, c, i, kind_of(i), o, d, sh, inv, t_max, false, after_t, after_i);
}

// The lists' walk: one loop per kind over the object buffer, so that the
// lanes of a SIMD group test the same kind together, in the mode of the
// BVH walk (the mode is a constant at every call). Returns true when an
// any-hit walk found one.
fn list_walk(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let inv = safe_inverse(d);
    let sh = shear_ray(d);
    if HAS_TRIANGLES {
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            if walk_kind(mode, f, c, i, KIND_TRIANGLE, o, d, sh, inv, t_max, false, after_t, after_i) {
                return true;
            }
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            let kind = select(KIND_HYPERBOLOID, KIND_ELLIPSOID, i < params.first_hyperboloid);
            if walk_kind(mode, f, c, i, kind, o, d, sh, inv, t_max, objects[i].lo.w != 0.0, after_t, after_i) {
                return true;
            }
        }
    }
    if HAS_DISKS {
        for (var i = params.first_disk; i < params.first_cuboid; i++) {
            if walk_kind(mode, f, c, i, KIND_DISK, o, d, sh, inv, t_max, false, after_t, after_i) {
                return true;
            }
        }
    }
    if HAS_CUBOIDS || HAS_CYLINDERS {
        for (var i = params.first_cuboid; i < params.num_objects; i++) {
            if walk_kind(mode, f, c, i, kind_of(i), o, d, sh, inv, t_max, true, after_t, after_i) {
                return true;
            }
        }
    }
    return false;
}

// Mesh triangle k of object i with vertices v0, v1, v2, by the walk's mode.
fn walk_triangle(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, k: u32, i: u32, v0: vec3<f32>, v1: vec3<f32>, v2: vec3<f32>, o: vec3<f32>, d: vec3<f32>, sh: Sheared, t_max: f32, after_t: f32, after_i: u32) -> bool {
    if mode == WALK_NEAREST {
        let n = triangle_near(v0, v1, v2, o, sh, t_max, slack_of(*f));
        if n.t > 0.0 && comes_after(n.t, i, after_t, after_i) {
            offer(f, Found(n.t, i, KIND_MESH, n.bary, k, n.tol, (*f).ties));
        }
        return false;
    }
    let h = triangle_test(v0, v1, v2, o, sh, t_max);
    if h.x > 0.0 {
        if mode == WALK_BLOCKED {
            return true;
        }
        if mode == WALK_CROSSINGS {
            let exiting = dot(d, cross(v1 - v0, v2 - v0) * objects[i].flip) >= 0.0;
            add_crossing(c, h.x, i, left_record(select(objects[i].outside, objects[i].material, exiting)));
        }
    }
    return false;
}

// Triangle k of instance i's mesh: its vertices placed, then the test every
// mesh triangle takes.
fn walk_placed(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, k: u32, i: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let prim = prims[k];
    let v0 = placed(i, vertices[prim.a].xyz);
    let v1 = placed(i, vertices[prim.b].xyz);
    let v2 = placed(i, vertices[prim.c].xyz);
    return walk_triangle(mode, f, c, k, i, v0, v1, v2, o, d, sh, t_max, after_t, after_i);
}

// An interior node's children in the order a walk takes them, (near, far):
// the child on the ray's side of the node's split axis first (direction
// signs `neg`).
fn children(node: u32, info: u32, offset: u32, neg: vec3<bool>) -> vec2<u32> {
    let far_first = select(neg.x, select(neg.y, neg.z, (info >> 30u) == 2u), (info >> 30u) != 0u);
    return select(vec2<u32>(node + 1u, offset), vec2<u32>(offset, node + 1u), far_first);
}

// Instance i: its mesh's tree from `root`, walked by the ray mapped into the
// mesh's frame (the same line, the same t). The f32 mapping rounds by a few
// ulp of the coordinates involved, so every box is grown by well over that
// (4e-6 of them): the boxes then cull nothing the exact mapping keeps, and
// the triangles themselves are tested placed, in the eye's frame. (WGSL
// has no recursion, so this loop is bvh_walk's own, nested in it through
// walk_prim, with the mesh's tree and the mapped ray.)
fn walk_instance(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, i: u32, root: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let lo = unplaced(i, o - objects[i].origin.xyz);
    let ld = unplaced(i, d);
    let inv = safe_inverse(ld);
    let neg = ld < vec3<f32>(0.0);
    let a = abs(lo);
    let pad = 4e-6 * (max(max(a.x, a.y), a.z) + objects[i].origin.w);
    var stack: array<u32, BVH_STACK>;
    var sp = 0u;
    var node = root;
    loop {
        let limit = select(t_max, search_limit(f), mode == WALK_NEAREST);
        if hits_node(nodes[node].lo - pad, nodes[node].hi + pad, lo, inv, limit) {
            let info = nodes[node].info;
            let offset = nodes[node].offset;
            let count = info & NODE_COUNT_MASK;
            if count == 0u {
                let next = children(node, info, offset, neg);
                stack[sp] = next.y;
                sp += 1u;
                node = next.x;
                continue;
            }
            for (var k = offset; k < offset + count; k++) {
                let lim = select(t_max, search_limit(f), mode == WALK_NEAREST);
                if walk_placed(mode, f, c, k, i, o, d, sh, lim, after_t, after_i) {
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
    return false;
}

// Primitive k of the tree: a mesh triangle, an instance, or an object record.
fn walk_prim(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, k: u32, o: vec3<f32>, d: vec3<f32>, sh: Sheared, inv: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let prim = prims[k];
    if HAS_INSTANCES && prim.a == INSTANCE {
        return walk_instance(mode, f, c, prim.object, prim.b, o, d, sh, t_max, after_t, after_i);
    }
    if HAS_MESHES && prim.a != NONE {
        let v0 = vertices[prim.a].xyz;
        let v1 = vertices[prim.b].xyz;
        let v2 = vertices[prim.c].xyz;
        return walk_triangle(mode, f, c, k, prim.object, v0, v1, v2, o, d, sh, t_max, after_t, after_i);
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
                    let next = children(node, info, offset, neg);
                    stack[sp] = next.y;
                    sp += 1u;
                    node = next.x;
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
