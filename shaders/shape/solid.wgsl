// Convex solids (a box, a cylinder; docs/model.md §3.12): what a line does
// inside one, and the searches' steps for them, shared by the kinds' own
// files (cuboid.wgsl, cylinder.wgsl). The CPU twin is src/shape/mod.rs
// (Span) with the Solid arm of src/cpu/geometry.rs.

// Where a ray's line is inside a solid: it enters at t.x through face
// face.x and leaves at t.y through face.y; `hit` false when it misses.
struct Span {
    t: vec2<f32>,
    face: vec2<u32>,
    hit: bool,
}

// A solid's interaction in its frame: the point on the face, its error
// bound, and the distance the next ray's test needs.
struct SolidPoint {
    l: vec3<f32>,
    err: vec3<f32>,
    extra: f32,
}

// The whole line (f32's largest value standing for infinity).
fn span_all() -> Span {
    return Span(vec2<f32>(-3.4028234e38, 3.4028234e38), vec2<u32>(0u), true);
}

// The span narrowed to the slab lo <= o + t d <= hi with faces (lower,
// upper); a line parallel to the slab keeps its span when inside it.
fn span_clip(s: Span, o: f32, d: f32, lo: f32, hi: f32, faces: vec2<u32>) -> Span {
    var r = s;
    if d == 0.0 {
        r.hit = s.hit && o >= lo && o <= hi;
        return r;
    }
    let t_lo = (lo - o) / d;
    let t_hi = (hi - o) / d;
    // Entering through the lower face when the coordinate grows.
    let up = d > 0.0;
    let near = select(t_hi, t_lo, up);
    let far = select(t_lo, t_hi, up);
    if near > r.t.x {
        r.t.x = near;
        r.face.x = select(faces.y, faces.x, up);
    }
    if far < r.t.y {
        r.t.y = far;
        r.face.y = select(faces.x, faces.y, up);
    }
    r.hit = r.hit && r.t.x <= r.t.y;
    return r;
}

// The tie window of a crossing of a flat face at h along a frame axis (the
// CPU's face_tolerance, for WGSL's 2.5-ulp division, as disk_tolerance).
fn face_tolerance(t: f32, h: f32, d: f32, rel: vec3<f32>) -> f32 {
    return gamma(5.0) * abs(t) + gamma(6.0) * (rel.x + rel.y + rel.z + abs(h)) / abs(d);
}

// The distance along a face's normal the next ray's test needs (the CPU's
// face_extra, with WGSL's rounding).
fn face_extra(l: vec3<f32>, size: f32) -> f32 {
    let a = abs(l);
    return gamma(10.0) * (2.0 * (a.x + a.y + a.z) + size);
}

fn is_solid(kind: u32) -> bool {
    return kind == KIND_CUBOID || kind == KIND_CYLINDER;
}

// Solid, basic intersection: the span of object i, in its own frame.
fn solid_span(i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>) -> Span {
    let ol = to_local(i, o - objects[i].origin.xyz);
    let dl = to_local(i, d);
    let size = objects[i].axis_u;
    if HAS_CUBOIDS && kind == KIND_CUBOID {
        return cuboid_basic(size.xyz, ol, dl);
    }
    return cylinder_basic(size.x, size.y, size.z, ol, dl);
}

// Solid, crossings along the segment (0, t_max): entering, leaving; -1
// where there is none.
fn solid_crossings(i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> vec2<f32> {
    let s = solid_span(i, kind, o, d);
    let inside = (s.t > vec2<f32>(0.0)) & (s.t < vec2<f32>(t_max)) & vec2<bool>(s.hit);
    return select(vec2<f32>(-1.0), s.t, inside);
}

// Solid, any-hit: a crossing found.
fn solid_blocks(i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    let c = solid_crossings(i, kind, o, d, t_max);
    return c.x > 0.0 || c.y > 0.0;
}

// Solid, the outward normal (before flip_normal) of `face` at l, in its frame.
fn solid_normal(kind: u32, face: u32, l: vec3<f32>) -> vec3<f32> {
    if HAS_CUBOIDS && kind == KIND_CUBOID {
        return cuboid_normal(face);
    }
    return cylinder_normal(face, l);
}

// Solid, the tie window of a crossing at t through `face`.
fn solid_tolerance(i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, t: f32, face: u32) -> f32 {
    let dl = to_local(i, d);
    let rel = abs(o - objects[i].origin.xyz);
    let size = objects[i].axis_u;
    if HAS_CUBOIDS && kind == KIND_CUBOID {
        return cuboid_tolerance(size.xyz, dl, t, face, rel);
    }
    return cylinder_tolerance(size.z, dl, t, face, rel);
}

// One solid's candidate for the nearest crossing after (after_t, after_i):
// entering, else leaving (from inside), the face in the weights' x.
fn try_solid(f: ptr<function, Found>, i: u32, kind: u32, o: vec3<f32>, d: vec3<f32>, inv: vec3<f32>, boxed: bool, after_t: f32, after_i: u32) {
    let slack = slack_of(*f);
    let limit = search_limit(f);
    if boxed && !hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, limit) {
        return;
    }
    let s = solid_span(i, kind, o, d);
    if !s.hit {
        return;
    }
    for (var k = 0u; k < 2u; k++) {
        let t = select(s.t.y, s.t.x, k == 0u);
        let face = select(s.face.y, s.face.x, k == 0u);
        if t > 0.0 && comes_after(t, i, after_t, after_i) {
            let tol = solid_tolerance(i, kind, o, d, t, face);
            if t < select(limit, limit + tol, slack) {
                offer(f, Found(t, i, kind, vec3<f32>(f32(face), 0.0, 0.0), NONE, tol, (*f).ties));
            }
            break;
        }
    }
}

// Solid, interaction at t through `face`: the kind's point in its frame,
// its normal there, and both carried to the world (disk_interaction's way).
fn solid_interaction(g: ObjectGeometry, kind: u32, o: vec3<f32>, d: vec3<f32>, t: f32, face: u32) -> QuadricInteraction {
    let i = g.object;
    let center = g.origin;
    let ol = to_local(i, o - center);
    let dl = to_local(i, d);
    var r: SolidPoint;
    if HAS_CUBOIDS && kind == KIND_CUBOID {
        r = cuboid_interaction(g.axis_u, ol, dl, t, face);
    } else {
        r = cylinder_interaction(g.axis_u.x, g.axis_u.z, ol, dl, t, face);
    }
    let n = g.flip * to_world(i, solid_normal(kind, face, r.l));
    let p = center + to_world(i, r.l);
    let err = to_world_error(i, r.l, r.err) + gamma(1.0) * abs(p);
    return QuadricInteraction(BoundedPoint(p, err), n, r.extra);
}

// What a realistic shadow ray's crossing of a solid records of the medium
// it leaves: entering (`exit` false) leaves the outside medium, unless
// flip_normal turned the solid inside out.
fn solid_left(i: u32, exit: bool, inside: f32, outside: f32) -> f32 {
    return select(outside, inside, exit != (objects[i].flip < 0.0));
}

fn solid_left_of(i: u32, exit: bool) -> f32 {
    return solid_left(i, exit, left_record(objects[i].material), left_record(objects[i].outside));
}

// Solid, texture coordinates at l (in its frame) on `face`.
fn solid_uv(i: u32, kind: u32, l: vec3<f32>, face: u32) -> vec2<f32> {
    let size = objects[i].axis_u;
    if HAS_CUBOIDS && kind == KIND_CUBOID {
        return cuboid_uv(size.xyz, l, face);
    }
    return cylinder_uv(size.x, size.z, l, face);
}
