// The photon pass of `shadows = "caustics"` (docs/model.md §6.5), the twin
// of the CPU's Tracer::trace_photon: invocation g shoots photon g of the
// job's run (pass g / per_pass, then the cone whose run of a pass holds the
// rest), along the shared plan's Halton direction, and follows it with the
// trace kernel's shape walk, Fresnel split and spawn offsets. Where it lands
// on a surface with KD > 0 after a specular event it is written out with
// its index and order, which the host sorts by, so the map is the same
// whatever order the lanes ran in. Appended to the scene's shader only for
// this pass (group 1 holds its buffers).

struct PhotonJob {
    start: u32,
    count: u32,
    per_pass: u32,
    num_cones: u32,
}

@group(1) @binding(0) var<storage, read> cones: array<GpuCone>;
@group(1) @binding(1) var<storage, read_write> photon_out: array<GpuPhotonOut>;
@group(1) @binding(2) var<storage, read_write> photon_kept: array<atomic<u32>>;
@group(1) @binding(3) var<storage, read> photon_job: PhotonJob;

struct PhotonEntry {
    origin: vec3<f32>,
    weight: f32,
    dir: vec3<f32>,
    channel: u32,
    power: vec3<f32>,
    generation: u32,
    medium: u32,
    travelled: f32,
    specular: bool,
}

fn radical_inverse_3(i0: u32) -> f32 {
    var i = i0;
    var r = 0.0;
    var f = 1.0 / 3.0;
    while i > 0u {
        r += f32(i % 3u) * f;
        f /= 3.0;
        i /= 3u;
    }
    return r;
}

// The plan's direction of photon i of pass_k `pass_k` of cone c (crate::photon
// ::direction), or a zero vector where an earlier cone of its light has it.
fn photon_direction(c: u32, pass_k: u32, i: u32) -> vec3<f32> {
    let cone = cones[c];
    let g = pass_k * cone.count + i;
    let a = f32(reverseBits(g)) / 4294967296.0;
    let b = radical_inverse_3(g);
    let cos_max = cone.origin.w;
    let cos_t = 1.0 - a * (1.0 - cos_max);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let phi = 6.283185307179586 * b;
    let d = (cone.u.xyz * cos(phi) + cone.v.xyz * sin(phi)) * sin_t + cone.axis.xyz * cos_t;
    for (var e = cone.first; e < c; e++) {
        if cones[e].count > 0u && dot(d, cones[e].axis.xyz) >= cones[e].origin.w {
            return vec3<f32>(0.0);
        }
    }
    return d;
}

@compute @workgroup_size(64)
fn shoot_photons(@builtin(global_invocation_id) gid: vec3<u32>) {
    params = params_in;
    if gid.x >= photon_job.count {
        return;
    }
    let index = photon_job.start + gid.x;
    let pass_k = index / photon_job.per_pass;
    let j = index % photon_job.per_pass;
    var c = 0u;
    for (; c < photon_job.num_cones; c++) {
        if j >= cones[c].base && j < cones[c].base + cones[c].count {
            break;
        }
    }
    if c == photon_job.num_cones {
        return;
    }
    let dir = photon_direction(c, pass_k, j - cones[c].base);
    if all(dir == vec3<f32>(0.0)) {
        return;
    }
    var stack: array<PhotonEntry, STACK_SIZE>;
    var sp = 0u;
    var e = PhotonEntry(cones[c].origin.xyz, 1.0, dir, WHITE, cones[c].power.xyz, 0u, NONE, 0.0, false);
    var have = true;
    var seq = 0u;
    loop {
        if !have {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            e = stack[sp];
        }
        have = false;
        let hit = nearest(e.origin, e.dir);
        if hit.object == NONE {
            continue;
        }
        let absorb = attenuation_of(e.medium);
        var fade = vec3<f32>(1.0);
        if absorb > 0.0 {
            fade = vec3<f32>(medium_fade(hit.t, absorb));
        }
        if HAS_ABSORPTION {
            fade = transmittance(hit.t, e.medium);
        }
        let power = e.power * fade;
        if all(power <= vec3<f32>(0.0)) {
            continue;
        }
        let travelled = e.travelled + hit.t;
        let kd = hit.surface.x;
        let ior = hit.surface.w;
        if kd > 0.0 && e.specular {
            let slot = atomicAdd(&photon_kept[0], 1u);
            if slot < arrayLength(&photon_out) {
                photon_out[slot] = GpuPhotonOut(
                    vec4<f32>(hit.p, travelled),
                    vec4<f32>(e.dir, bitcast<f32>(index)),
                    vec4<f32>(power * travelled * travelled, bitcast<f32>((pass_k << 16u) | min(seq, 0xffffu))),
                );
            }
            seq += 1u;
        }
        if kd >= 1.0 || e.generation >= params.max_depth {
            continue;
        }
        let material = hit.material;
        let outside_medium = hit.outside;
        let entering = dot(e.dir, hit.n_out) < 0.0;
        let n = select(-hit.n_out, hit.n_out, entering);
        let shaded_smooth = HAS_SMOOTH && any(hit.shading != hit.n_out);
        let ns = select(-hit.shading, hit.shading, entering);
        var reflected = e.dir - 2.0 * dot(e.dir, ns) * ns;
        let share = 1.0 - kd;
        let split = HAS_DISPERSION && e.channel == WHITE && ior > 0.0
            && (disperses(material) || disperses(outside_medium));
        var f = Fresnel(1.0, vec3<f32>(0.0), false);
        var f_g = f;
        var f_b = f;
        var m = vec3<f32>(1.0);
        if ior > 0.0 {
            if HAS_DISPERSION && split {
                let inner = ior_rgb_of(material);
                let outer = ior_rgb_of(outside_medium);
                m = select(outer / inner, inner / outer, entering);
                f = fresnel(e.dir, ns, m.x);
                f_g = fresnel(e.dir, ns, m.y);
                f_b = fresnel(e.dir, ns, m.z);
            } else {
                var inner = ior;
                if HAS_DISPERSION {
                    inner = ior_in(material, e.channel);
                }
                let outside = ior_in(outside_medium, e.channel);
                m = vec3<f32>(select(outside / inner, inner / outside, entering));
                f = fresnel(e.dir, ns, m.x);
            }
        }
        var wrong_side = f.has_t && dot(f.t, n) >= 0.0;
        if HAS_DISPERSION && split {
            wrong_side = wrong_side || (f_g.has_t && dot(f_g.t, n) >= 0.0) || (f_b.has_t && dot(f_b.t, n) >= 0.0);
        }
        if shaded_smooth && (dot(reflected, n) <= 0.0 || wrong_side) {
            reflected = e.dir - 2.0 * dot(e.dir, n) * n;
            if ior > 0.0 {
                f = fresnel(e.dir, n, m.x);
                if HAS_DISPERSION && split {
                    f_g = fresnel(e.dir, n, m.y);
                    f_b = fresnel(e.dir, n, m.z);
                }
            }
        }
        var r = vec3<f32>(f.r);
        if HAS_DISPERSION && split {
            r = vec3<f32>(f.r, f_g.r, f_b.r);
        }
        let w_r = e.weight * share * max(r.x, max(r.y, r.z));
        let beyond = select(outside_medium, material, entering);
        // The CPU recurses into the reflected photon first, then the
        // refracted ones: the stack pops in that order (last pushed first).
        if HAS_DISPERSION && split {
            for (var k0 = 0u; k0 < 3u; k0++) {
                let k = 2u - k0;
                var fk = f;
                if k == 1u {
                    fk = f_g;
                } else if k == 2u {
                    fk = f_b;
                }
                let w_k = e.weight * share * (1.0 - fk.r);
                if fk.has_t && w_k >= params.cutoff && sp < STACK_SIZE {
                    var mask = vec3<f32>(0.0);
                    mask[k] = 1.0;
                    let t_ray = spawn(hit, n, true, fk.t, e.medium, beyond);
                    stack[sp] = PhotonEntry(t_ray.origin, w_k, t_ray.dir, k, power * share * (1.0 - fk.r) * mask, e.generation + 1u, t_ray.medium, travelled, true);
                    sp += 1u;
                }
            }
        } else {
            let w_t = e.weight * share * (1.0 - f.r);
            if f.has_t && w_t >= params.cutoff && sp < STACK_SIZE {
                let t_ray = spawn(hit, n, true, f.t, e.medium, beyond);
                stack[sp] = PhotonEntry(t_ray.origin, w_t, t_ray.dir, e.channel, power * share * (1.0 - f.r), e.generation + 1u, t_ray.medium, travelled, true);
                sp += 1u;
            }
        }
        if w_r >= params.cutoff {
            let r_ray = spawn(hit, n, false, normalize(reflected), e.medium, beyond);
            e = PhotonEntry(r_ray.origin, w_r, r_ray.dir, e.channel, power * share * r, e.generation + 1u, r_ray.medium, travelled, true);
            have = true;
        }
    }
}
