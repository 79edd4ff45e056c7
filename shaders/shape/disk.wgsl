// Disk: a flat ring in the plane z = center.z of its frame (docs/model.md
// §3). The same functions, in the same order, are in src/shape/disk.rs.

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
