// GPU-visible structs and bindings. Mirrors src/gpu/layout.rs member for
// member; tests/gpu_layout.rs checks offsets and sizes with naga.

struct GpuParams {
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    ambient: vec4<f32>,
    background: vec4<f32>,
    width: u32,
    height: u32,
    samples: u32,
    max_depth: u32,
    tile_x: u32,
    tile_y: u32,
    tile_w: u32,
    tile_h: u32,
    camera_medium: u32,
    num_lights: u32,
    shadows: u32,
    num_objects: u32,
    first_ellipsoid: u32,
    first_hyperboloid: u32,
    first_disk: u32,
    cutoff: f32,
    half_height: f32,
    aspect: f32,
    num_materials: u32,
    num_textures: u32,
    first_mesh: u32,
    num_nodes: u32,
    num_unbounded: u32,
    exposure: f32,
    tone: u32,
    encoding: u32,
    env_width: u32,
    env_height: u32,
    env_offset: u32,
    env_rotate: f32,
    env_intensity: f32,
    first_cuboid: u32,
    first_cylinder: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct GpuObject {
    material: u32,
    outside: u32,
    flip: f32,
    texture: u32,
    color: vec4<f32>,
    surface: vec4<f32>,
    origin: vec4<f32>,
    axis_u: vec4<f32>,
    axis_v: vec4<f32>,
    normal: vec4<f32>,
    uv_ab: vec4<f32>,
    uv_c: vec4<f32>,
    lo: vec4<f32>,
    hi: vec4<f32>,
    frame_x: vec4<f32>,
    frame_y: vec4<f32>,
    frame_z: vec4<f32>,
}

struct GpuNode {
    lo: vec3<f32>,
    offset: u32,
    hi: vec3<f32>,
    info: u32,
}

struct GpuPrim {
    a: u32,
    b: u32,
    c: u32,
    object: u32,
}

struct GpuMaterial {
    color: vec4<f32>,
    absorb: vec4<f32>,
    ior_rgb: vec4<f32>,
    kd: f32,
    ks: f32,
    p: f32,
    ior: f32,
    attenuation: f32,
    texture: u32,
    _pad0: u32,
    _pad1: u32,
}

struct GpuTexture {
    kind: u32,
    width: u32,
    height: u32,
    offset: u32,
    repeat: vec2<f32>,
    _pad0: vec2<f32>,
    color0: vec4<f32>,
    color1: vec4<f32>,
}

struct GpuSample {
    color: vec3<f32>,
    rays: u32,
    shadow: u32,
    deepest: u32,
    _pad0: u32,
    _pad1: u32,
}

struct GpuPixel {
    hdr: vec3<f32>,
    rgba: u32,
    rays: u32,
    deepest: u32,
    shadow: u32,
    _pad0: u32,
}

struct GpuLight {
    position: vec4<f32>,
    intensity: vec4<f32>,
}

// The bindings of group 0 are declared by src/gpu/layout.rs (`Slot`), ahead
// of this file. The render settings are copied from their storage buffer
// `params_in` into this private copy once per invocation (see `Slot::Params`).
var<private> params: GpuParams;
