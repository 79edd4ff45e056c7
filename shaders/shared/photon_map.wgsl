// The density estimate of `shadows = "caustics"` (docs/model.md §6.5), the
// twin of the CPU's PhotonMap::irradiance: the photons of the grid cells
// within the largest radius of p, each counted when it lies within its own
// pass's radius (p.w = r^2) and arrived from n's side, weighted by
// 1 / (pi r^2 K) (dir.w). Compiled away without HAS_CAUSTICS.

fn photon_cell_coords(p: vec3<f32>) -> vec3<u32> {
    let dims = params.photon_dims.xyz;
    let q = floor((p - params.photon_grid.xyz) / params.photon_grid.w);
    return vec3<u32>(clamp(q, vec3<f32>(0.0), vec3<f32>(dims - vec3<u32>(1u))));
}

fn photon_irradiance(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if params.photon_dims.x == 0u {
        return vec3<f32>(0.0);
    }
    let dims = params.photon_dims.xyz;
    let r1 = bitcast<f32>(params.photon_dims.w);
    let a = photon_cell_coords(p - vec3<f32>(r1));
    let b = photon_cell_coords(p + vec3<f32>(r1));
    var sum = vec3<f32>(0.0);
    for (var z = a.z; z <= b.z; z++) {
        for (var y = a.y; y <= b.y; y++) {
            let row = (z * dims.y + y) * dims.x;
            let s = cells[row + a.x];
            let e = cells[row + b.x + 1u];
            for (var k = s; k < e; k++) {
                let ph = photons[k];
                let d = ph.p.xyz - p;
                if dot(d, d) < ph.p.w && dot(ph.dir.xyz, n) < 0.0 {
                    sum += ph.power.xyz * ph.dir.w;
                }
            }
        }
    }
    return sum;
}
