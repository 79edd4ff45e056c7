// Ray-surface intersection in f32 (SPEC §3), one loop per object kind so
// that lanes of a SIMD group test the same kind together, and kinds the
// scene lacks compile away (HAS_* are generated per scene).

struct Hit {
    t: f32,
    object: u32,
    // Barycentric (b, c) weights on a triangle.
    bary: vec2<f32>,
}

// 1/d with zero components replaced by a huge finite value, so the slab
// test never computes 0 * inf.
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let tiny = 1e-30;
    let s = select(vec3<f32>(-tiny), vec3<f32>(tiny), d >= vec3<f32>(0.0));
    return 1.0 / select(d, s, abs(d) < vec3<f32>(tiny));
}

fn hits_box(ob: GpuObject, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> bool {
    let t1 = (ob.lo.xyz - o) * inv;
    let t2 = (ob.hi.xyz - o) * inv;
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

// Möller-Trumbore, inclusive on the edges: (t, b, c), t < 0 for a miss.
fn triangle_hit(ob: GpuObject, o: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let e1 = ob.axis_u.xyz;
    let e2 = ob.axis_v.xyz;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det == 0.0 {
        return vec3<f32>(-1.0);
    }
    let inv = 1.0 / det;
    let s = o - ob.origin.xyz;
    let u = dot(s, p) * inv;
    if u < 0.0 || u > 1.0 {
        return vec3<f32>(-1.0);
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return vec3<f32>(-1.0);
    }
    return vec3<f32>(dot(e2, q) * inv, u, v);
}

// Roots of a quadric (ellipsoid or hyperboloid) along the ray, ascending,
// by the numerically stable formulation relative to the centre; a miss
// returns negative roots, which every caller rejects (t > 0).
fn quadric_roots(ob: GpuObject, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let sgn = ob.normal.xyz;
    let oc = (o - ob.origin.xyz) * ob.axis_u.xyz;
    let dc = d * ob.axis_u.xyz;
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
    let disc = b * b - a * c;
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

// The nearest crossing with 0 < t < t_max that comes after (after_t, after_i).
fn nearest_after(o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> Hit {
    var best = Hit(t_max, NONE, vec2<f32>(0.0));
    let inv = safe_inverse(d);
    if HAS_TRIANGLES {
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            let h = triangle_hit(objects[i], o, d);
            if h.x > 0.0 && h.x < best.t && comes_after(h.x, i, after_t, after_i) {
                best = Hit(h.x, i, h.yz);
            }
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            let ob = objects[i];
            if ob.boxed != 0u && !hits_box(ob, o, inv, best.t) {
                continue;
            }
            let r = quadric_roots(ob, o, d);
            for (var k = 0u; k < 2u; k++) {
                let t = select(r.y, r.x, k == 0u);
                if (k == 1u && r.y == r.x) || !(t > 0.0 && t < best.t) {
                    continue;
                }
                let z = o.z + t * d.z;
                if z < ob.axis_v.x || z > ob.axis_v.y || !comes_after(t, i, after_t, after_i) {
                    continue;
                }
                best = Hit(t, i, vec2<f32>(0.0));
                break;
            }
        }
    }
    if HAS_DISKS {
        for (var i = params.first_disk; i < params.num_objects; i++) {
            let ob = objects[i];
            if d.z == 0.0 {
                continue;
            }
            let t = (ob.origin.z - o.z) / d.z;
            if !(t > 0.0 && t < best.t) || !comes_after(t, i, after_t, after_i) {
                continue;
            }
            let q = o + t * d - ob.origin.xyz;
            let rho2 = q.x * q.x + q.y * q.y;
            if rho2 <= ob.axis_u.x && rho2 >= ob.axis_u.y {
                best = Hit(t, i, vec2<f32>(0.0));
            }
        }
    }
    return best;
}

fn nearest(o: vec3<f32>, d: vec3<f32>) -> Hit {
    return nearest_after(o, d, 3.4028234e38, 0.0, NONE);
}

fn object_kind(i: u32) -> u32 {
    if i < params.first_ellipsoid {
        return KIND_TRIANGLE;
    }
    if i < params.first_hyperboloid {
        return KIND_ELLIPSOID;
    }
    if i < params.first_disk {
        return KIND_HYPERBOLOID;
    }
    return KIND_DISK;
}

// Outward unit normal (after flip_normal) at point p of object i.
fn outward_normal(i: u32, p: vec3<f32>) -> vec3<f32> {
    let ob = objects[i];
    let kind = object_kind(i);
    var n = vec3<f32>(0.0, 0.0, 1.0);
    if kind == KIND_TRIANGLE {
        n = ob.normal.xyz;
    } else if kind != KIND_DISK {
        let inv = ob.axis_u.xyz;
        n = normalize((p - ob.origin.xyz) * inv * inv * ob.normal.xyz);
    }
    return n * ob.flip;
}
