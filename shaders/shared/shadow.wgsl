// Shadow rays (docs/model.md §6): visibility of a light from a point.

fn shadow_mode() -> u32 {
    if SHADOW_MODE == SHADOW_RUNTIME {
        return params.shadows;
    }
    return SHADOW_MODE;
}

// Whether anything at all lies in (0, t_max) along the ray (solid shadows):
// the scene's unrolled list, or the BVH's or the lists' walk in the any-hit
// mode.
fn blocked(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    if SCENE_LISTS {
        return scene_blocked(o, d, t_max);
    }
    var f = nothing_found(t_max, false);
    var unused: Crossings;
    return scene_walk(WALK_BLOCKED, &f, &unused, o, d, t_max, 0.0, NONE);
}

// The attenuation distance of the medium a shadow ray leaves where it
// crosses object i (of `kind`) at distance t: the object's material's when
// the ray goes out through the outward normal, its outside medium's
// otherwise.
fn left_attenuation(i: u32, kind: u32, t: f32, o: vec3<f32>, l: vec3<f32>, inside: f32, outside: f32) -> f32 {
    // (A solid's crossings know which way they go: solid_left.)
    let n = normal_at(i, geometry_of(i), kind, o + t * l, 0u);
    let exiting = dot(l, n * objects[i].flip) >= 0.0;
    return select(outside, inside, exiting);
}

// left_attenuation with the object's own media: what a crossing records
// of the medium left there (see `left_record`).
fn left_attenuation_of(i: u32, kind: u32, t: f32, o: vec3<f32>, l: vec3<f32>) -> f32 {
    return left_attenuation(i, kind, t, o, l, left_record(objects[i].material), left_record(objects[i].outside));
}

// What a realistic shadow ray's crossing records of the medium it leaves:
// its attenuation distance (0 for a clear one), or, in a scene with
// coloured absorption, the medium's index as an f32 (-1 for air), from
// which `visibility_rgb` looks up both kinds of absorption.
fn left_record(medium: u32) -> f32 {
    if HAS_ABSORPTION {
        return select(f32(medium), -1.0, medium == NONE);
    }
    return attenuation_of(medium);
}

// How much of the light is left after the segment before a crossing c =
// (t, attenuation distance of the medium left there), with prev the
// previous crossing's t; c.x <= 0 is no crossing.
fn pass_crossing(vis: ptr<function, f32>, prev: ptr<function, f32>, c: vec2<f32>) {
    if c.x > 0.0 {
        if c.y > 0.0 {
            *vis *= medium_fade(c.x - *prev, c.y);
        }
        *prev = c.x;
    }
}

// One compare-exchange of an odd-even transposition sort by t: stable (only
// a strictly nearer crossing moves up), and a crossing of -1 (none) sorts
// last.
fn order_crossings(a: ptr<function, vec2<f32>>, b: ptr<function, vec2<f32>>) {
    let x = *a;
    let y = *b;
    let swap = y.x > 0.0 && (x.x <= 0.0 || y.x < x.x);
    *a = select(x, y, swap);
    *b = select(y, x, swap);
}

// Crossings a realistic shadow ray collects in one pass, nearest first.
const SHADOW_LIST: u32 = 8u;

struct Crossings {
    t: array<f32, SHADOW_LIST>,
    // The attenuation distance of the medium left at each crossing.
    left: array<f32, SHADOW_LIST>,
    count: u32,
    // An opaque crossing was found: the light is hidden whatever the order.
    opaque: bool,
    // More crossings than the list holds.
    overflow: bool,
}

// Adds a crossing of object i at t, leaving a medium of attenuation
// distance `left`, keeping the list sorted by distance (ties in the order
// they are visited).
fn add_crossing(c: ptr<function, Crossings>, t: f32, i: u32, left: f32) {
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
        (*c).left[k] = (*c).left[k - 1u];
        k -= 1u;
    }
    (*c).t[k] = t;
    (*c).left[k] = left;
    (*c).count += 1u;
}

// Every crossing in (0, t_max), in one pass: the BVH's or the lists' walk
// in the crossings mode.
fn collect_crossings(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> Crossings {
    var c: Crossings;
    var f = nothing_found(t_max, false);
    scene_walk(WALK_CROSSINGS, &f, &c, o, d, t_max, 0.0, NONE);
    return c;
}

// Visibility of a light at distance dist along unit l from origin.
fn visibility(origin: vec3<f32>, l: vec3<f32>, dist: f32) -> f32 {
    let mode = shadow_mode();
    if mode == SHADOW_NONE {
        return 1.0;
    }
    // Caustics: direct light as in solid; what glass sends on comes from
    // the photon map instead.
    if mode == SHADOW_SOLID || mode == SHADOW_CAUSTICS {
        return select(1.0, 0.0, blocked(origin, l, dist));
    }
    // Realistic: the medium left at each crossing dims the light by the
    // distance since the previous one.
    if SCENE_CROSSINGS {
        return scene_realistic(origin, l, dist);
    }
    let c = collect_crossings(origin, l, dist);
    if c.opaque {
        return 0.0;
    }
    if c.overflow {
        // Per channel, all three the same without coloured absorption.
        return walk_crossings(origin, l, dist).x;
    }
    var vis = 1.0;
    var prev_t = 0.0;
    for (var k = 0u; k < c.count; k++) {
        let t = c.t[k];
        let left_d = c.left[k];
        if left_d > 0.0 {
            vis *= medium_fade(t - prev_t, left_d);
        }
        prev_t = t;
    }
    return vis;
}

// Visibility per channel (docs/model.md §6.4, §5.10): realistic shadows
// are tinted by coloured absorption. Scenes without it take `visibility`.
fn visibility_rgb(origin: vec3<f32>, l: vec3<f32>, dist: f32) -> vec3<f32> {
    if !HAS_ABSORPTION || shadow_mode() != SHADOW_REALISTIC {
        return vec3<f32>(visibility(origin, l, dist));
    }
    // The crossings in one pass, each dimming by the medium it leaves
    // (recorded by index: left_record).
    let c = collect_crossings(origin, l, dist);
    if c.opaque {
        return vec3<f32>(0.0);
    }
    if !c.overflow {
        var seen = vec3<f32>(1.0);
        var before = 0.0;
        for (var k = 0u; k < c.count; k++) {
            let left = select(u32(c.left[k]), NONE, c.left[k] < 0.0);
            seen *= transmittance(c.t[k] - before, left);
            before = c.t[k];
        }
        return seen;
    }
    // More crossings than the list holds.
    return walk_crossings(origin, l, dist);
}

// The realistic walk one search at a time: each step finds the next
// crossing after the previous one and dims each channel by the medium it
// leaves there (the object's material when the ray goes out through the
// outward normal, its outside medium otherwise; docs/model.md §6.4, §8.3).
// Unbounded in crossings; used when a shadow ray crosses more surfaces than
// the one-pass list holds.
fn walk_crossings(origin: vec3<f32>, l: vec3<f32>, dist: f32) -> vec3<f32> {
    var vis = vec3<f32>(1.0);
    var prev_t = 0.0;
    var prev_i = NONE;
    for (var k = 0u; k < MAX_SHADOW_CROSSINGS; k++) {
        let h = nearest_after(origin, l, dist, prev_t, prev_i, false);
        if h.object == NONE {
            break;
        }
        if h.surface.w <= 0.0 {
            return vec3<f32>(0.0);
        }
        let left = select(h.outside, h.material, dot(l, h.n_out) >= 0.0);
        vis *= transmittance(h.t - prev_t, left);
        if all(vis <= vec3<f32>(0.0)) {
            return vec3<f32>(0.0);
        }
        prev_t = h.t;
        prev_i = h.object;
    }
    return vis;
}
