// Shadow rays (SPEC §6): visibility of a light from a point.

fn shadow_mode() -> u32 {
    if SHADOW_MODE == SHADOW_RUNTIME {
        return params.shadows;
    }
    return SHADOW_MODE;
}

// Whether anything at all lies in (0, t_max) along the ray (solid shadows).
// Returns at the first crossing: no normal, no material.
fn blocked(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    let inv = safe_inverse(d);
    if HAS_TRIANGLES {
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            let h = triangle_hit(i, o, d);
            if h.x > 0.0 && h.x < t_max {
                return true;
            }
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            if objects[i].lo.w != 0.0 && !hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, t_max) {
                continue;
            }
            let r = quadric_roots(i, o, d);
            let clip = objects[i].axis_v.xy;
            for (var k = 0u; k < 2u; k++) {
                let t = select(r.y, r.x, k == 0u);
                let z = o.z + t * d.z;
                if t > 0.0 && t < t_max && z >= clip.x && z <= clip.y {
                    return true;
                }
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
            let q = o + t * d - center;
            let rho2 = q.x * q.x + q.y * q.y;
            let radii = objects[i].axis_u.xy;
            if t > 0.0 && t < t_max && rho2 <= radii.x && rho2 >= radii.y {
                return true;
            }
        }
    }
    return false;
}

// Crossings a realistic shadow ray collects in one pass, nearest first.
const SHADOW_LIST: u32 = 8u;

struct Crossings {
    t: array<f32, SHADOW_LIST>,
    object: array<u32, SHADOW_LIST>,
    count: u32,
    // An opaque crossing was found: the light is hidden whatever the order.
    opaque: bool,
    // More crossings than the list holds.
    overflow: bool,
}

// Adds a crossing, keeping the list sorted by distance (ties by object
// index, the order objects are visited in).
fn add_crossing(c: ptr<function, Crossings>, t: f32, i: u32) {
    if objects[i].surface.w <= 0.0 {
        (*c).opaque = true;
        return;
    }
    if (*c).count == SHADOW_LIST {
        (*c).overflow = true;
        return;
    }
    var k = (*c).count;
    while k > 0u && (*c).t[k - 1u] > t {
        (*c).t[k] = (*c).t[k - 1u];
        (*c).object[k] = (*c).object[k - 1u];
        k -= 1u;
    }
    (*c).t[k] = t;
    (*c).object[k] = i;
    (*c).count += 1u;
}

// Every crossing in (0, t_max), in one pass over the objects.
fn collect_crossings(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> Crossings {
    var c: Crossings;
    let inv = safe_inverse(d);
    if HAS_TRIANGLES {
        for (var i = 0u; i < params.first_ellipsoid; i++) {
            let h = triangle_hit(i, o, d);
            if h.x > 0.0 && h.x < t_max {
                add_crossing(&c, h.x, i);
            }
        }
    }
    if HAS_ELLIPSOIDS || HAS_HYPERBOLOIDS {
        let first = select(params.first_hyperboloid, params.first_ellipsoid, HAS_ELLIPSOIDS);
        let last = select(params.first_hyperboloid, params.first_disk, HAS_HYPERBOLOIDS);
        for (var i = first; i < last; i++) {
            if objects[i].lo.w != 0.0 && !hits_box(objects[i].lo.xyz, objects[i].hi.xyz, o, inv, t_max) {
                continue;
            }
            let r = quadric_roots(i, o, d);
            let clip = objects[i].axis_v.xy;
            for (var k = 0u; k < 2u; k++) {
                let t = select(r.y, r.x, k == 0u);
                let z = o.z + t * d.z;
                if (k == 0u || r.y != r.x) && t > 0.0 && t < t_max && z >= clip.x && z <= clip.y {
                    add_crossing(&c, t, i);
                }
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
            let q = o + t * d - center;
            let rho2 = q.x * q.x + q.y * q.y;
            let radii = objects[i].axis_u.xy;
            if t > 0.0 && t < t_max && rho2 <= radii.x && rho2 >= radii.y {
                add_crossing(&c, t, i);
            }
        }
    }
    return c;
}

fn kind_of(i: u32) -> u32 {
    if i < params.first_ellipsoid {
        return KIND_TRIANGLE;
    }
    if i < params.first_hyperboloid {
        return KIND_ELLIPSOID;
    }
    return select(KIND_DISK, KIND_HYPERBOLOID, i < params.first_disk);
}

// Visibility of a light at distance dist along unit l from origin.
fn visibility(origin: vec3<f32>, l: vec3<f32>, dist: f32) -> f32 {
    let mode = shadow_mode();
    if mode == SHADOW_NONE {
        return 1.0;
    }
    if mode == SHADOW_SOLID {
        return select(1.0, 0.0, blocked(origin, l, dist));
    }
    // Realistic: the medium left at each crossing dims the light by the
    // distance since the previous one.
    let c = collect_crossings(origin, l, dist);
    if c.opaque {
        return 0.0;
    }
    if c.overflow {
        return walk_crossings(origin, l, dist);
    }
    var vis = 1.0;
    var prev_t = 0.0;
    for (var k = 0u; k < c.count; k++) {
        let t = c.t[k];
        let i = c.object[k];
        let h = surface_at(i, kind_of(i), t, origin + t * l, vec2<f32>(0.0), false);
        let exiting = dot(l, h.n_out) >= 0.0;
        let left_d = attenuation_of(select(h.outside, h.material, exiting));
        if left_d > 0.0 {
            vis *= max(0.0, 1.0 - (t - prev_t) / left_d);
        }
        prev_t = t;
    }
    return vis;
}

// The realistic walk one search at a time: each step finds the next
// crossing after the previous one. Unbounded in crossings; used when a shadow
// ray crosses more surfaces than the one-pass list holds.
fn walk_crossings(origin: vec3<f32>, l: vec3<f32>, dist: f32) -> f32 {
    var vis = 1.0;
    var prev_t = 0.0;
    var prev_i = NONE;
    for (var k = 0u; k < MAX_SHADOW_CROSSINGS; k++) {
        let h = nearest_after(origin, l, dist, prev_t, prev_i, false);
        if h.object == NONE {
            break;
        }
        if h.surface.w <= 0.0 {
            return 0.0;
        }
        let exiting = dot(l, h.n_out) >= 0.0;
        let left_d = attenuation_of(select(h.outside, h.material, exiting));
        if left_d > 0.0 {
            vis *= max(0.0, 1.0 - (h.t - prev_t) / left_d);
            if vis <= 0.0 {
                return 0.0;
            }
        }
        prev_t = h.t;
        prev_i = h.object;
    }
    return vis;
}

