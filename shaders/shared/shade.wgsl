// Local shading (docs/model.md §5): textures, media, Fresnel.

const TAU: f32 = 6.283185307179586;

fn turn(x: f32, y: f32) -> f32 {
    var u = atan2(y, x) / TAU;
    if u < 0.0 {
        u += 1.0;
    }
    return select(u, 0.0, u >= 1.0);
}

// Texture coordinates at point p of object i, with geometry g (docs/model.md §8).
fn surface_uv(i: u32, g: ObjectGeometry, kind: u32, p: vec3<f32>, bary: vec2<f32>) -> vec2<f32> {
    if kind == KIND_TRIANGLE {
        let ab = objects[i].uv_ab;
        return (1.0 - bary.x - bary.y) * ab.xy + bary.x * ab.zw + bary.y * objects[i].uv_c.xy;
    }
    // Quadrics, disks and solids: in their own frame.
    let q = to_local(i, p - g.origin);
    if (HAS_CUBOIDS || HAS_CYLINDERS) && is_solid(kind) {
        return solid_uv(i, kind, q, u32(bary.x));
    }
    if kind == KIND_DISK {
        return vec2<f32>(turn(q.x, q.y), sqrt(q.x * q.x + q.y * q.y) / objects[i].axis_u.z);
    }
    let v = q.z / objects[i].axis_v.z;
    return vec2<f32>(turn(q.x, q.y), select(v, (v + 1.0) / 2.0, kind == KIND_ELLIPSOID));
}

fn fract_unit(x: f32) -> f32 {
    let f = x - floor(x);
    return select(f, 0.0, f >= 1.0);
}

fn texture_color(index: u32, uv: vec2<f32>) -> vec3<f32> {
    let tex = textures[index];
    let repeat = tex.repeat;
    if HAS_CHECKER && tex.kind == TEXTURE_CHECKER {
        let cell = floor(uv.x * repeat.x) + floor(uv.y * repeat.y);
        let odd = cell - 2.0 * floor(cell / 2.0);
        return select(tex.color1.xyz, tex.color0.xyz, odd == 0.0);
    }
    if HAS_IMAGE_TEXTURES {
        let width = tex.width;
        let height = tex.height;
        let fu = fract_unit(uv.x * repeat.x);
        let fv = fract_unit(uv.y * repeat.y);
        let x = min(u32(floor(fu * f32(width))), width - 1u);
        let y = min(u32(floor((1.0 - fv) * f32(height))), height - 1u);
        let t = texels[tex.offset + y * width + x];
        return vec3<f32>(f32(t & 0xffu), f32((t >> 8u) & 0xffu), f32((t >> 16u) & 0xffu)) / 255.0;
    }
    return vec3<f32>(0.0);
}

// What is left of light after `dist` in a medium whose attenuation
// distance is `d` (docs/model.md §5.6). (The CPU's medium_fade.)
fn medium_fade(dist: f32, d: f32) -> f32 {
    return max(0.0, 1.0 - dist / d);
}

fn attenuation_of(medium: u32) -> f32 {
    if medium == NONE {
        return 0.0;
    }
    return materials[medium].attenuation;
}

fn ior_of(medium: u32) -> f32 {
    if medium == NONE {
        return 1.0;
    }
    return materials[medium].ior;
}

// The channel of a ray of white light; 0, 1, 2 are red, green and blue
// after a dispersive split (docs/model.md §5.11).
const WHITE: u32 = 3u;

// Whether a medium disperses (has `abbe`).
fn disperses(medium: u32) -> bool {
    return HAS_DISPERSION && medium != NONE && materials[medium].ior_rgb.w > 0.0;
}

// The red, green and blue refractive indices of a medium (all `ior` for
// one that does not disperse; 1 for air).
fn ior_rgb_of(medium: u32) -> vec3<f32> {
    if medium == NONE {
        return vec3<f32>(1.0);
    }
    return materials[medium].ior_rgb.xyz;
}

// The refractive index of a medium for a ray of `channel` (the CPU's
// Scene::ior_in).
fn ior_in(medium: u32, channel: u32) -> f32 {
    if HAS_DISPERSION && channel != WHITE && disperses(medium) {
        return materials[medium].ior_rgb[channel];
    }
    return ior_of(medium);
}

// Beer–Lambert coefficients of a medium (0 for none; docs/model.md §5.10).
fn sigma_of(medium: u32) -> vec3<f32> {
    if !HAS_ABSORPTION || medium == NONE {
        return vec3<f32>(0.0);
    }
    return materials[medium].absorb.xyz;
}

// What is left of each channel after `dist` in `medium`: linear
// attenuation times Beer–Lambert (the CPU's transmittance).
fn transmittance(dist: f32, medium: u32) -> vec3<f32> {
    var f = vec3<f32>(1.0);
    let d = attenuation_of(medium);
    if d > 0.0 {
        f = vec3<f32>(medium_fade(dist, d));
    }
    if HAS_ABSORPTION {
        let s = sigma_of(medium);
        f *= select(exp(-s * dist), vec3<f32>(1.0), s == vec3<f32>(0.0));
    }
    return f;
}

const PI: f32 = 3.141592653589793;

// Radiance seen along unit d from the environment (docs/model.md §5.12):
// bilinear over the four texels around the lookup, wrapping left to right
// and clamped at the top and bottom rows (the CPU's Environment::radiance).
fn environment_radiance(d: vec3<f32>) -> vec3<f32> {
    let w = params.env_width;
    let h = params.env_height;
    var u = 0.5 - (atan2(d.y, d.x) - params.env_rotate) / TAU;
    u = u - floor(u);
    u = select(u, 0.0, u >= 1.0);
    let v = acos(clamp(d.z, -1.0, 1.0)) / PI;
    let x = u * f32(w) - 0.5;
    let y = v * f32(h) - 0.5;
    let fx = floor(x);
    let fy = floor(y);
    let tx = x - fx;
    let ty = y - fy;
    let wi = i32(w);
    let x0 = u32(((i32(fx) % wi) + wi) % wi);
    let x1 = (x0 + 1u) % w;
    let top = f32(h - 1u);
    let y0 = u32(clamp(fy, 0.0, top));
    let y1 = u32(clamp(fy + 1.0, 0.0, top));
    let upper = env_texel(x0, y0, w) * (1.0 - tx) + env_texel(x1, y0, w) * tx;
    let lower = env_texel(x0, y1, w) * (1.0 - tx) + env_texel(x1, y1, w) * tx;
    return (upper * (1.0 - ty) + lower * ty) * params.env_intensity;
}

// Texel (x, y) of the environment: three f32 bit patterns in `texels`.
fn env_texel(x: u32, y: u32, w: u32) -> vec3<f32> {
    let i = params.env_offset + 3u * (y * w + x);
    return vec3<f32>(bitcast<f32>(texels[i]), bitcast<f32>(texels[i + 1u]), bitcast<f32>(texels[i + 2u]));
}

// What an escaping ray sees: the environment, or the background.
fn escaped(d: vec3<f32>) -> vec3<f32> {
    if HAS_ENVIRONMENT {
        return environment_radiance(d);
    }
    return params.background.xyz;
}

struct Fresnel {
    r: f32,
    // The refracted direction; valid only when has_t.
    t: vec3<f32>,
    has_t: bool,
}

// Fresnel reflectance and refracted direction with n facing the incoming
// ray and m = n2 / n1 (docs/model.md §5).
fn fresnel(d: vec3<f32>, n: vec3<f32>, m: f32) -> Fresnel {
    let cos_a = clamp(-dot(d, n), 0.0, 1.0);
    let k = 1.0 - (1.0 - cos_a * cos_a) / (m * m);
    if k < 0.0 {
        return Fresnel(1.0, vec3<f32>(0.0), false);
    }
    let cos_b = sqrt(k);
    let s_den = cos_a + m * cos_b;
    let p_den = m * cos_a + cos_b;
    if s_den == 0.0 || p_den == 0.0 {
        return Fresnel(1.0, vec3<f32>(0.0), false);
    }
    let s = (cos_a - m * cos_b) / s_den;
    let p = (m * cos_a - cos_b) / p_den;
    let r = min(0.5 * s * s + 0.5 * p * p, 1.0);
    let t = d / m + (cos_a / m - cos_b) * n;
    let len = length(t);
    if !(len > 0.0) {
        return Fresnel(r, vec3<f32>(0.0), false);
    }
    return Fresnel(r, t / len, true);
}
