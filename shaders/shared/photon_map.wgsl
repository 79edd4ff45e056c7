// The density estimate of `shadows = "caustics"` (docs/model.md §6.5), the
// twin of the CPU's PhotonMap::irradiance: the photons of the hashed grid's
// cells within the largest radius of p (at most 2 x 2 x 2), each counted
// when it lies within its own pass's radius and arrived from n's side,
// weighted by 1 / (pi r^2 K). A pass's r^2 and weight follow the buckets'
// starts in `cells`. Compiled away without HAS_CAUSTICS.

// The direction of an octahedron-encoded unit vector (gpu/photon.rs).
fn photon_dir(bits: u32) -> vec3<f32> {
    let e = max(unpack2x16snorm(bits), vec2<f32>(-1.0));
    let z = 1.0 - abs(e.x) - abs(e.y);
    let t = max(-z, 0.0);
    let s = select(vec2<f32>(-1.0), vec2<f32>(1.0), e >= vec2<f32>(0.0));
    return normalize(vec3<f32>(e - t * s, z));
}

fn photon_cell(p: vec3<f32>) -> vec3<i32> {
    return vec3<i32>(floor((p - params.photon_grid.xyz) / params.photon_grid.w));
}

// The CPU's `bucket`: Teschner et al.'s spatial hash, in wrapping u32.
fn photon_bucket(c: vec3<i32>) -> u32 {
    let u = bitcast<vec3<u32>>(c);
    return ((u.x * 73856093u) ^ (u.y * 19349663u) ^ (u.z * 83492791u)) & params.photon_dims.x;
}

fn photon_irradiance(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if params.photon_dims.y == 0u {
        return vec3<f32>(0.0);
    }
    let r1 = bitcast<f32>(params.photon_dims.w);
    let a = photon_cell(p - vec3<f32>(r1));
    let b = photon_cell(p + vec3<f32>(r1));
    var seen: array<u32, 8>;
    var k = 0u;
    var sum = vec3<f32>(0.0);
    for (var z = a.z; z <= b.z; z++) {
        for (var y = a.y; y <= b.y; y++) {
            for (var x = a.x; x <= b.x; x++) {
                let key = photon_bucket(vec3<i32>(x, y, z));
                // Two cells in one bucket: read it once.
                var again = false;
                for (var j = 0u; j < k; j++) {
                    again = again || seen[j] == key;
                }
                if again || k == 8u {
                    continue;
                }
                seen[k] = key;
                k += 1u;
                let s = cells[key];
                let e = cells[key + 1u];
                let passes = params.photon_dims.x + 2u;
                for (var i = s; i < e; i++) {
                    let ph = photons[i];
                    let d = ph.p - p;
                    let pass_at = passes + 2u * ph.pass_index;
                    if dot(d, d) < bitcast<f32>(cells[pass_at]) && dot(photon_dir(ph.dir), n) < 0.0 {
                        sum += ph.power * bitcast<f32>(cells[pass_at + 1u]);
                    }
                }
            }
        }
    }
    return sum;
}
