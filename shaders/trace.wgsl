// The compute entry points: `trace_samples` runs one invocation per pixel
// sample of a tile, an iterative explicit-stack version of the recursive
// Whitted algorithm; `resolve` averages each pixel's samples and quantises.

struct Entry {
    origin: vec3<f32>,
    // Path weight: the product of (1-KD)*r and (1-KD)*(1-r) factors.
    weight: f32,
    dir: vec3<f32>,
    // WHITE, or the channel of a ray after a dispersive split.
    channel: u32,
    // What this ray's intensity is multiplied by on its way to the pixel,
    // per channel.
    mult: vec3<f32>,
    generation: u32,
    medium: u32,
}

var<private> count_secondary: u32 = 0u;
var<private> count_shadow: u32 = 0u;
var<private> deepest: u32 = 0u;

// Depth first: a hit with two children goes on with the refracted ray and
// pushes the reflected one, so the stack holds one pending ray per
// generation at most (max_depth + 1 entries bound it) and half the rays
// never touch it: a per-lane-indexed array is slow on a software GPU.
// A secondary ray from a hit and the medium it travels in, as pbrt-v4's
// SpawnRay (the CPU's Hit::spawn). `n` is the normal facing the arriving
// ray, which travelled in `here`. A reflection (`across` false) leaves on
// n's side and stays in `here`; a refraction leaves on the other side, into
// `beyond`.
struct Spawned {
    origin: vec3<f32>,
    dir: vec3<f32>,
    medium: u32,
}

fn spawn(hit: Hit, n: vec3<f32>, across: bool, dir: vec3<f32>, here: u32, beyond: u32) -> Spawned {
    let side = select(n, -n, across);
    return Spawned(hit.p + hit.offset * side, dir, select(here, beyond, across));
}

fn trace_ray(dir0: vec3<f32>) -> vec3<f32> {
    var stack: array<Entry, STACK_SIZE>;
    var sp = 0u;
    var e = Entry(vec3<f32>(0.0), 1.0, dir0, WHITE, vec3<f32>(1.0), 0u, params.camera_medium);
    var have = true;
    var color = vec3<f32>(0.0);
    loop {
        if !have {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            e = stack[sp];
        }
        have = false;
        deepest = max(deepest, e.generation);
        let hit = nearest(e.origin, e.dir);
        let absorb = attenuation_of(e.medium);
        if hit.object == NONE {
            // Infinite distance inside an absorbing medium leaves nothing
            // (of each channel that absorbs).
            if absorb <= 0.0 {
                var seen = escaped(e.dir);
                if HAS_ABSORPTION {
                    seen = select(vec3<f32>(0.0), seen, sigma_of(e.medium) == vec3<f32>(0.0));
                }
                color += e.mult * seen;
            }
            continue;
        }
        var fade = vec3<f32>(1.0);
        if absorb > 0.0 {
            fade = vec3<f32>(medium_fade(hit.t, absorb));
        }
        if HAS_ABSORPTION {
            fade = transmittance(hit.t, e.medium);
        }
        if all(fade <= vec3<f32>(0.0)) {
            continue;
        }
        let mult = e.mult * fade;
        let kd = hit.surface.x;
        let ks = hit.surface.y;
        let phong = hit.surface.z;
        let ior = hit.surface.w;
        let material = hit.material;
        let outside_medium = hit.outside;
        let c = hit.color;
        let p = hit.p;
        let entering = dot(e.dir, hit.n_out) < 0.0;
        let n = select(-hit.n_out, hit.n_out, entering);
        // The shading normal, on the arriving side like n (docs/model.md §3.10).
        let shaded_smooth = HAS_SMOOTH && any(hit.shading != hit.n_out);
        let ns = select(-hit.shading, hit.shading, entering);
        // Shadow rays leave on the incoming side, off the surface by the
        // hit's error bound, as reflected rays do (spawn).
        let above = p + hit.offset * n;

        var reflected = e.dir - 2.0 * dot(e.dir, ns) * ns;
        var local = params.ambient.xyz * kd * c;
        // The light glass and mirrors send here, from the photon map.
        if HAS_CAUSTICS && kd > 0.0 {
            local += kd * c * photon_irradiance(p, n);
        }
        for (var li = 0u; li < params.num_lights; li++) {
            let to_light = lights[li].position.xyz - p;
            let dist = length(to_light);
            if !(dist > 0.0) {
                continue;
            }
            let l = to_light / dist;
            let cos_a = dot(ns, l);
            // A light below the geometric surface is hidden by it whatever
            // the shading normal says.
            if cos_a <= 0.0 || (shaded_smooth && dot(n, l) <= 0.0) {
                continue;
            }
            if shadow_mode() != SHADOW_NONE {
                count_shadow += 1u;
            }
            let vis = visibility_rgb(above, l, dist);
            if all(vis <= vec3<f32>(0.0)) {
                continue;
            }
            let cos_b = max(dot(reflected, l), 0.0);
            // pow(0, 0) is undefined in WGSL; the model (docs/model.md §5) takes 0^0 = 1.
            var spec = 1.0;
            if phong != 0.0 {
                spec = select(0.0, pow(cos_b, phong), cos_b > 0.0);
            }
            local += vis * lights[li].intensity.xyz * (kd * c * cos_a + ks * spec);
        }
        color += mult * local;

        if kd < 1.0 && e.generation < params.max_depth {
            let share = 1.0 - kd;
            // A white ray meeting a dispersive interface splits into the
            // three channels' wavelengths (docs/model.md §5.11).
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
            // Smooth shading must not send a ray through the surface it
            // reflects from, nor keep a refracted one on the arriving side:
            // where either would, this hit reflects and refracts about the
            // geometric normal instead (the CPU's trace, docs/model.md §3.10).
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
            let w_t = e.weight * share * (1.0 - f.r);
            let reflect = w_r >= params.cutoff;
            let refract = f.has_t && w_t >= params.cutoff;
            // The medium across the surface: the body when entering it.
            let beyond = select(outside_medium, material, entering);
            let r_ray = spawn(hit, n, false, normalize(reflected), e.medium, beyond);
            let child = Entry(r_ray.origin, w_r, r_ray.dir, e.channel, mult * share * r, e.generation + 1u, r_ray.medium);
            if HAS_DISPERSION && split {
                // The reflected ray stays white; each channel's refracted
                // ray carries only its channel. All go on the stack.
                if reflect && sp < STACK_SIZE {
                    count_secondary += 1u;
                    stack[sp] = child;
                    sp += 1u;
                }
                for (var k = 0u; k < 3u; k++) {
                    var fk = f;
                    if k == 1u {
                        fk = f_g;
                    } else if k == 2u {
                        fk = f_b;
                    }
                    let w_k = e.weight * share * (1.0 - fk.r);
                    if fk.has_t && w_k >= params.cutoff && sp < STACK_SIZE {
                        count_secondary += 1u;
                        var mask = vec3<f32>(0.0);
                        mask[k] = 1.0;
                        let t_ray = spawn(hit, n, true, fk.t, e.medium, beyond);
                        stack[sp] = Entry(t_ray.origin, w_k, t_ray.dir, k, mult * share * (1.0 - fk.r) * mask, e.generation + 1u, t_ray.medium);
                        sp += 1u;
                    }
                }
            } else if refract {
                if reflect && sp < STACK_SIZE {
                    count_secondary += 1u;
                    stack[sp] = child;
                    sp += 1u;
                }
                count_secondary += 1u;
                let t_ray = spawn(hit, n, true, f.t, e.medium, beyond);
                e = Entry(t_ray.origin, w_t, t_ray.dir, e.channel, mult * share * (1.0 - f.r), e.generation + 1u, t_ray.medium);
                have = true;
            } else if reflect {
                count_secondary += 1u;
                e = child;
                have = true;
            }
        }
    }
    return color;
}

// Each workgroup traces one BLOCK x BLOCK square of pixels for one sample
// index, so neighbouring lanes follow neighbouring rays.
@compute @workgroup_size(WORKGROUP_SIZE)
fn trace_samples(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lane: u32) {
    params = params_in;
    let n = params.samples;
    let blocks_x = (params.tile_w + BLOCK - 1u) / BLOCK;
    let blocks_y = (params.tile_h + BLOCK - 1u) / BLOCK;
    let blocks = blocks_x * blocks_y;
    let s = group.x / blocks;
    let block = group.x % blocks;
    let col = (block % blocks_x) * BLOCK + lane % BLOCK;
    let row = (block / blocks_x) * BLOCK + lane / BLOCK;
    if s >= n * n || col >= params.tile_w || row >= params.tile_h {
        return;
    }
    let index = s * params.tile_w * params.tile_h + row * params.tile_w + col;
    samples[index] = grid_sample(params.tile_x + col, params.tile_y + row, s, n);
}

// Sample s of the n x n grid of pixel (col, row) of the image (docs/model.md
// §2.4, §5.7), traced: both entry points take their samples here, so a
// marked pixel of adaptive antialiasing is exactly the grid's pixel.
fn grid_sample(col: u32, row: u32, s: u32, n: u32) -> GpuSample {
    let px = f32(col) + (f32(s % n) + 0.5) / f32(n);
    let py = f32(row) + (f32(s / n) + 0.5) / f32(n);
    let w = f32(params.width);
    let h = f32(params.height);
    let x = (2.0 * px / w - 1.0) * params.half_height * params.aspect;
    let y = (1.0 - 2.0 * py / h) * params.half_height;
    let dir = normalize(params.forward.xyz + x * params.right.xyz + y * params.up.xyz);
    var c = trace_ray(dir);
    // No NaN or Inf reaches a pixel. (A bit test, because `c != c` may be
    // folded away under fast math.)
    let bits = bitcast<vec3<u32>>(c) & vec3<u32>(0x7fffffffu);
    c = select(c, vec3<f32>(0.0), bits >= vec3<u32>(0x7f800000u));
    // The ray counts go out with the sample and are summed by `resolve`
    // and the host: no atomics per invocation.
    return GpuSample(c, 1u + count_secondary + count_shadow, count_shadow, deepest, 0u, 0u);
}

// Adaptive antialiasing's second pass (docs/model.md §5.8): invocation g
// traces sample g / count of marked pixel g % count (sample-major, as
// `resolve` reads them), on the n x n grid of `samples = n`, so a marked
// pixel is exactly that grid's pixel. `marked` holds `x | y << 16`.
@compute @workgroup_size(WORKGROUP_SIZE)
fn trace_marked(@builtin(global_invocation_id) gid: vec3<u32>) {
    params = params_in;
    let count = params.tile_w;
    let n = params.samples;
    let g = gid.x;
    if g >= count * n * n {
        return;
    }
    let s = g / count;
    let m = g % count;
    samples[s * count + m] = grid_sample(marked[m] & 0xffffu, marked[m] >> 16u, s, n);
}

// A sample's channels after exposure and the tone curve (docs/model.md
// §5.9): clamped to [0, 1], or the ACES filmic fit. At exposure 0 and the
// clamp this is exactly §5.7's clamp (x * 1 is x).
fn tone(c: vec3<f32>) -> vec3<f32> {
    let x = c * params.exposure;
    if params.tone == TONE_FILMIC {
        let y = max(x, vec3<f32>(0.0));
        return clamp(y * (2.51 * y + 0.03) / (y * (2.43 * y + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
    }
    return clamp(x, vec3<f32>(0.0), vec3<f32>(1.0));
}

// A pixel's mean encoded: as is, or by the sRGB transfer curve.
fn encode(v: vec3<f32>) -> vec3<f32> {
    if params.encoding == ENCODING_SRGB {
        return select(1.055 * pow(v, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * v, v <= vec3<f32>(0.0031308));
    }
    return v;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn resolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    params = params_in;
    let tile_pixels = params.tile_w * params.tile_h;
    let pix = gid.x;
    if pix >= tile_pixels {
        return;
    }
    let nn = params.samples * params.samples;
    var sum = vec3<f32>(0.0);
    var raw = vec3<f32>(0.0);
    var rays = 0u;
    var shadow = 0u;
    var deep = 0u;
    for (var s = 0u; s < nn; s++) {
        let sample = samples[s * tile_pixels + pix];
        // Each sample is clamped (or toned) before the average (docs/model.md §5.7, §5.9).
        sum += tone(sample.color);
        raw += sample.color;
        rays = select(rays + sample.rays, 0xffffffffu, rays > 0xffffffffu - sample.rays);
        shadow = select(shadow + sample.shadow, 0xffffffffu, shadow > 0xffffffffu - sample.shadow);
        deep = max(deep, sample.deepest);
    }
    let inv = 1.0 / f32(nn);
    let mean = encode(sum * inv);
    let q = vec3<u32>(clamp(floor(255.0 * mean + 0.5), vec3<f32>(0.0), vec3<f32>(255.0)));
    let rgba = q.x | (q.y << 8u) | (q.z << 16u) | (255u << 24u);
    pixels[pix] = GpuPixel(raw * inv, rgba, rays, deep, shadow, 0u);
}
