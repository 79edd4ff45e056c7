// Ray-surface intersection in f32 (SPEC §3), one loop per object kind so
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

// Möller-Trumbore, inclusive on the edges: (t, b, c), t < 0 for a miss.
// Only the fields a test needs are loaded, not the whole object.
fn triangle_hit(i: u32, o: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let e1 = objects[i].axis_u.xyz;
    let e2 = objects[i].axis_v.xyz;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det == 0.0 {
        return vec3<f32>(-1.0);
    }
    let inv = 1.0 / det;
    let s = o - objects[i].origin.xyz;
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
fn quadric_roots(i: u32, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let sgn = objects[i].normal.xyz;
    let inv_axes = objects[i].axis_u.xyz;
    let oc = (o - objects[i].origin.xyz) * inv_axes;
    let dc = d * inv_axes;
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
    // offset (the surface's own crossings came back as acne).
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

// Everything shading needs about object i of `kind` at point p, read once
// for the nearest crossing (not in the loops: a SIMD lane mask would run it
// for every crossing any lane accepts).
fn surface_at(i: u32, kind: u32, t: f32, p: vec3<f32>, bary: vec2<f32>, shade: bool) -> Hit {
    let ob = objects[i];
    var n = vec3<f32>(0.0, 0.0, 1.0);
    if kind == KIND_TRIANGLE {
        n = ob.normal.xyz;
    } else if kind != KIND_DISK {
        let inv = ob.axis_u.xyz;
        n = normalize((p - ob.origin.xyz) * inv * inv * ob.normal.xyz);
    }
    var hit = Hit(t, i, n * ob.flip, ob.material, ob.outside, ob.surface, vec3<f32>(0.0));
    if shade {
        if (HAS_CHECKER || HAS_IMAGE_TEXTURES) && ob.texture != NONE {
            hit.color = texture_color(ob.texture, surface_uv(ob, kind, p, bary));
        } else {
            hit.color = ob.color.xyz;
        }
    }
    return hit;
}

fn miss(t_max: f32) -> Hit {
    return Hit(t_max, NONE, vec3<f32>(0.0), NONE, NONE, vec4<f32>(0.0), vec3<f32>(0.0));
}

// The nearest crossing with 0 < t < t_max that comes after (after_t, after_i);
// `shade` also fills in the colour.
fn nearest_after(o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32, shade: bool) -> Hit {
    var best_t = t_max;
    var best_i = NONE;
    var best_kind = KIND_TRIANGLE;
    var best_bary = vec2<f32>(0.0);
    let inv = safe_inverse(d);
    if HAS_TRIANGLES {
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            let h = triangle_hit(i, o, d);
            if h.x > 0.0 && h.x < best_t && comes_after(h.x, i, after_t, after_i) {
                best_t = h.x;
                best_i = i;
                best_bary = h.yz;
            }
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            if objects[i].lo.w != 0.0 && !hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, best_t) {
                continue;
            }
            let r = quadric_roots(i, o, d);
            let clip = objects[i].axis_v.xy;
            for (var k = 0u; k < 2u; k++) {
                let t = select(r.y, r.x, k == 0u);
                if (k == 1u && r.y == r.x) || !(t > 0.0 && t < best_t) {
                    continue;
                }
                let z = o.z + t * d.z;
                if z < clip.x || z > clip.y || !comes_after(t, i, after_t, after_i) {
                    continue;
                }
                best_t = t;
                best_i = i;
                best_kind = select(KIND_HYPERBOLOID, KIND_ELLIPSOID, i < params.first_hyperboloid);
                break;
            }
        }
    }
    if HAS_DISKS {
        for (var i = params.first_disk; i < params.num_objects; i++) {
            if d.z == 0.0 {
                continue;
            }
            let center = objects[i].origin.xyz;
            let t = (center.z - o.z) / d.z;
            if !(t > 0.0 && t < best_t) || !comes_after(t, i, after_t, after_i) {
                continue;
            }
            let q = o + t * d - center;
            let rho2 = q.x * q.x + q.y * q.y;
            let radii = objects[i].axis_u.xy;
            if rho2 <= radii.x && rho2 >= radii.y {
                best_t = t;
                best_i = i;
                best_kind = KIND_DISK;
            }
        }
    }
    if best_i == NONE {
        return miss(t_max);
    }
    return surface_at(best_i, best_kind, best_t, o + best_t * d, best_bary, shade);
}

// The nearest hit of a traced ray, shaded.
fn nearest(o: vec3<f32>, d: vec3<f32>) -> Hit {
    return nearest_after(o, d, 3.4028234e38, 0.0, NONE, true);
}
