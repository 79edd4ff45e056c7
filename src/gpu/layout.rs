//! Every GPU-visible struct and constant, in one place. The shader's struct
//! declarations and constants are generated from here; a test parses the
//! composed shader with naga and checks that WGSL lays each struct out as
//! `#[repr(C)]` does, member offset for offset.

use bytemuck::{Pod, Zeroable};

use crate::scene::{Encoding, Kind, ShadowMode, TextureKind, Tone};

/// "No index": air as a medium, no texture, no object.
pub const NONE: u32 = u32::MAX;

/// A BVH primitive's `a` for an instance of a shared mesh: `b` is the root
/// of the mesh's own tree, `object` the instance's record.
pub const INSTANCE: u32 = u32::MAX - 1;

// Object kinds (`KIND_*`), shadow modes (`SHADOW_*`) and texture kinds
// (`TEXTURE_*`) are the scene's enums `Kind`, `ShadowMode` and
// `TextureKind`: `wgsl_constants` writes their codes into the shader.

/// As the shader constant `SHADOW_MODE`: read the mode from
/// `params.shadows` instead of compiling one in.
pub const SHADOW_RUNTIME: u32 = ShadowMode::ALL.len() as u32;

/// Side of the square of pixels one `trace_samples` workgroup covers.
pub const BLOCK: u32 = 8;

/// Invocations per workgroup for both entry points.
pub const WORKGROUP_SIZE: u32 = BLOCK * BLOCK;

/// A shadow walk stops after this many crossings (a guard against
/// pathological scenes running a dispatch into the watchdog).
pub const MAX_SHADOW_CROSSINGS: u32 = 4096;

/// Unit roundoff of f32 (half an ulp of 1), the `u` of the shader's
/// `gamma(n) = n u / (1 - n u)` error bounds.
pub const F32_ROUNDOFF: f32 = f32::EPSILON / 2.0;

/// Safety factor on the f32 spawn offset, the hit point's error bound along
/// the normal (`interaction` in intersect.wgsl), as `cpu::SPAWN_SAFETY` is on
/// the CPU: the same factor, 8 times what lavapipe needs (docs/accuracy.md,
/// "Spawn offsets").
pub const SPAWN_SAFETY_F32: f32 = 2.0;

/// The bindings of group 0, in binding order: the one definition from which
/// the WGSL declarations, the bind group layout and the bind group are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// The render settings and the current tile. A storage buffer, read
    /// into a private copy once per invocation: lavapipe (Mesa 22)
    /// specialises a shader on uniform values that steer its branches and
    /// recompiled it on every dispatch (~10 ms per tile).
    Params,
    Objects,
    Materials,
    Lights,
    Textures,
    /// Image texels, packed RGB8.
    Texels,
    /// One entry per pixel sample of the tile, sample-major.
    Samples,
    Pixels,
    /// The BVH's nodes, depth first.
    Nodes,
    /// The BVH's primitives in leaf order.
    Prims,
    /// Mesh vertex positions (xyz), relative to the eye.
    Vertices,
    /// Mesh vertex normals (xyz), for smooth shading.
    Normals,
    /// Adaptive antialiasing's marked pixels, `x | y << 16`.
    Marked,
    /// The photon map's photons, cell by cell (`shadows = "caustics"`).
    Photons,
    /// Where each cell's photons start in `photons`, one more than cells.
    Cells,
}

/// How a binding is declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Read,
    ReadWrite,
    /// A scene record array: read-only storage, or a uniform array of the
    /// records' count in a variant with unrolled lists.
    Record,
}

/// The binding of the acceleration structure in group 0, after the
/// buffers: declared and bound only in the ray-query variant.
pub const ACCEL_BINDING: u32 = Slot::ALL.len() as u32;

impl Slot {
    pub const ALL: [Slot; 15] = [
        Slot::Params,
        Slot::Objects,
        Slot::Materials,
        Slot::Lights,
        Slot::Textures,
        Slot::Texels,
        Slot::Samples,
        Slot::Pixels,
        Slot::Nodes,
        Slot::Prims,
        Slot::Vertices,
        Slot::Normals,
        Slot::Marked,
        Slot::Photons,
        Slot::Cells,
    ];

    /// The scene's record arrays, in the order of `SceneLists::counts`.
    pub const RECORDS: [Slot; 4] = [Slot::Objects, Slot::Materials, Slot::Lights, Slot::Textures];

    pub fn binding(self) -> u32 {
        self as u32
    }

    /// The WGSL global's name.
    pub fn name(self) -> &'static str {
        match self {
            Slot::Params => "params_in",
            Slot::Objects => "objects",
            Slot::Materials => "materials",
            Slot::Lights => "lights",
            Slot::Textures => "textures",
            Slot::Texels => "texels",
            Slot::Samples => "samples",
            Slot::Pixels => "pixels",
            Slot::Nodes => "nodes",
            Slot::Prims => "prims",
            Slot::Vertices => "vertices",
            Slot::Normals => "normals",
            Slot::Marked => "marked",
            Slot::Photons => "photons",
            Slot::Cells => "cells",
        }
    }

    /// The WGSL type (of an element, for a record array).
    fn wgsl_type(self) -> &'static str {
        match self {
            Slot::Params => "GpuParams",
            Slot::Objects => "GpuObject",
            Slot::Materials => "GpuMaterial",
            Slot::Lights => "GpuLight",
            Slot::Textures => "GpuTexture",
            Slot::Texels => "array<u32>",
            Slot::Samples => "array<GpuSample>",
            Slot::Pixels => "array<GpuPixel>",
            Slot::Nodes => "array<GpuNode>",
            Slot::Prims => "array<GpuPrim>",
            Slot::Vertices | Slot::Normals => "array<vec4<f32>>",
            Slot::Marked | Slot::Cells => "array<u32>",
            Slot::Photons => "array<GpuPhoton>",
        }
    }

    pub fn access(self) -> Access {
        match self {
            Slot::Params
            | Slot::Texels
            | Slot::Nodes
            | Slot::Prims
            | Slot::Vertices
            | Slot::Normals
            | Slot::Marked
            | Slot::Photons
            | Slot::Cells => Access::Read,
            Slot::Objects | Slot::Materials | Slot::Lights | Slot::Textures => Access::Record,
            Slot::Samples | Slot::Pixels => Access::ReadWrite,
        }
    }

    /// Whether the binding is a uniform array: a record array of a variant
    /// with unrolled lists.
    pub fn uniform(self, lists: bool) -> bool {
        lists && self.access() == Access::Record
    }

    /// The WGSL declaration; `counts` gives the records' array lengths
    /// (objects, materials, lights, textures) when they are uniform.
    pub fn wgsl(self, counts: Option<[usize; 4]>) -> String {
        let (b, name, ty) = (self.binding(), self.name(), self.wgsl_type());
        match (self.access(), counts) {
            (Access::Read, _) => {
                format!("@group(0) @binding({b}) var<storage, read> {name}: {ty};\n")
            }
            (Access::ReadWrite, _) => {
                format!("@group(0) @binding({b}) var<storage, read_write> {name}: {ty};\n")
            }
            (Access::Record, None) => {
                format!("@group(0) @binding({b}) var<storage, read> {name}: array<{ty}>;\n")
            }
            (Access::Record, Some(n)) => {
                let k = Self::RECORDS
                    .iter()
                    .position(|&r| r == self)
                    .expect("a record slot");
                format!(
                    "@group(0) @binding({b}) var<uniform> {name}: array<{ty}, {}>;\n",
                    n[k]
                )
            }
        }
    }
}

/// Every binding's WGSL declaration (see [`Slot::wgsl`]).
pub fn wgsl_bindings(counts: Option<[usize; 4]>) -> String {
    let mut s = String::from("// Generated from layout::Slot: the bindings of group 0.\n");
    for slot in Slot::ALL {
        s += &slot.wgsl(counts);
    }
    s
}

/// Defines the GPU structs, each `#[repr(C)]`, `Pod` and `Zeroable`, and
/// records every member's name, offset and WGSL type, so that the shader's
/// declarations ([`wgsl_structs`]) and the layout test ([`struct_layouts`])
/// come from the one definition instead of a hand-kept mirror.
macro_rules! gpu_structs {
    ($(
        $(#[$m:meta])*
        pub struct $name:ident {
            $($(#[$fm:meta])* pub $f:ident: $t:ty,)*
        }
    )*) => {
        $(
            $(#[$m])*
            #[repr(C)]
            #[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
            pub struct $name {
                $($(#[$fm])* pub $f: $t,)*
            }
        )*

        /// Name, size and members of each GPU struct, as Rust lays them out,
        /// in the order of their definitions.
        pub fn struct_layouts() -> Vec<StructLayout> {
            vec![$(StructLayout {
                name: stringify!($name),
                size: size_of::<$name>(),
                members: vec![$(Member {
                    name: stringify!($f),
                    offset: std::mem::offset_of!($name, $f),
                    size: size_of::<$t>(),
                    wgsl: <$t as WgslType>::WGSL,
                }),*],
            }),*]
        }
    };
}

gpu_structs! {
    /// Camera, settings and the current tile: the uniform of both entry points.
    pub struct GpuParams {
        /// Unit camera frame; positions everywhere are relative to the eye.
        pub forward: [f32; 4],
        pub right: [f32; 4],
        pub up: [f32; 4],
        pub ambient: [f32; 4],
        pub background: [f32; 4],
        pub width: u32,
        pub height: u32,
        pub samples: u32,
        pub max_depth: u32,
        pub tile_x: u32,
        pub tile_y: u32,
        pub tile_w: u32,
        pub tile_h: u32,
        pub camera_medium: u32,
        pub num_lights: u32,
        pub shadows: u32,
        /// Objects the loops test: all but the meshes' records.
        pub num_objects: u32,
        /// Objects are sorted by kind: triangles first, then these ranges.
        pub first_ellipsoid: u32,
        pub first_hyperboloid: u32,
        pub first_disk: u32,
        pub cutoff: f32,
        /// `tan(fov / 2)`.
        pub half_height: f32,
        /// `width / height`.
        pub aspect: f32,
        pub num_materials: u32,
        pub num_textures: u32,
        /// Mesh records follow the disks (they are not tested in the loops).
        pub first_mesh: u32,
        /// BVH nodes; 0 without a tree.
        pub num_nodes: u32,
        /// With a tree: the unbounded hyperboloids, tested on every ray, are
        /// the first `num_unbounded` of the hyperboloids.
        pub num_unbounded: u32,
        /// `2^exposure`, the factor samples are scaled by (docs/model.md §5.9).
        pub exposure: f32,
        /// `Tone::code` and `Encoding::code`.
        pub tone: u32,
        pub encoding: u32,
        /// The environment (docs/model.md §5.12): its size in texels (0 for
        /// none), its first texel in `texels` (three f32 bit patterns per
        /// texel), its rotation in radians and its intensity.
        pub env_width: u32,
        pub env_height: u32,
        pub env_offset: u32,
        pub env_rotate: f32,
        pub env_intensity: f32,
        /// The solids' ranges, after the disks (crate::shape).
        pub first_cuboid: u32,
        pub first_cylinder: u32,
        pub _pad0: u32,
        pub _pad1: u32,
        pub _pad2: u32,
        /// The photon map's grid (docs/model.md §6.5): its corner relative
        /// to the eye and its cell side (w).
        pub photon_grid: [f32; 4],
        /// Its buckets minus one, 1 when there is a map, and the largest
        /// gather radius (w, as f32 bits).
        pub photon_dims: [u32; 4],
    }

    /// A photon of the map, 32 bytes: where it landed (relative to the
    /// eye), the direction it arrived along (octahedron-encoded as two
    /// snorm16), what it carries, and its pass, whose `r^2` and
    /// `1 / (pi r^2 K)` follow the buckets' starts in `cells`.
    pub struct GpuPhoton {
        pub p: [f32; 3],
        pub dir: u32,
        pub power: [f32; 3],
        pub pass_index: u32,
    }

    /// A photon as the photon pass writes it: point and path length (w),
    /// direction and photon index (w, bits), power and, as bits of w, its
    /// pass (high 16) and its order among the photons that index kept (low
    /// 16).
    pub struct GpuPhotonOut {
        pub p: [f32; 4],
        pub dir: [f32; 4],
        pub power: [f32; 4],
    }

    /// One cone of the photon plan (crate::photon::Cone), relative to the
    /// eye: origin and `cos_max` (w), its frame, the power each photon
    /// leaves with, and count, first cone of its light, first index in a
    /// pass.
    pub struct GpuCone {
        pub origin: [f32; 4],
        pub axis: [f32; 4],
        pub u: [f32; 4],
        pub v: [f32; 4],
        pub power: [f32; 4],
        pub count: u32,
        pub first: u32,
        pub base: u32,
        pub _pad: u32,
    }

    /// One surface. Its material's shading terms are copied in (`color`,
    /// `surface`, `texture`): the shader reads objects at a loop index that is
    /// the same for every lane, which a software GPU loads once, while a
    /// lookup by a per-lane material index costs a gather per member.
    ///
    /// The vector fields mean different things per kind:
    ///
    /// | field    | triangle        | ellipsoid / hyperboloid        | disk                  |
    /// |----------|-----------------|--------------------------------|-----------------------|
    /// | `origin` | vertex a        | centre                         | centre                |
    /// | `axis_u` | vertex b        | 1 / semi-axes                  | (R², r², R, 0)        |
    /// | `axis_v` | vertex c        | (zmin, zmax, C, 0)             | —                     |
    /// | `normal` | unit normal     | (1, 1, ±1, 0): the sign vector | —                     |
    /// | `uv_ab`  | uv of a and b   | —                              | —                     |
    /// | `uv_c`   | uv of c         | —                              | —                     |
    ///
    /// A solid (box, cylinder) keeps its centre in `origin` and its sizes in
    /// `axis_u`, as its file in crate::shape packs them (`record`).
    ///
    /// `lo`/`hi` bound the object; `lo.w` is 1 when the box is worth testing;
    /// `hi.w` is the object's index in the scene, its rank in a tie of coincident
    /// surfaces (docs/model.md §3.11).
    /// `frame_x/y/z` are the columns of a quadric's or disk's rotation R:
    /// `(dot(frame_x, v), dot(frame_y, v), dot(frame_z, v))` is `R^T v`, the
    /// object's own frame (docs/model.md §3.9); `frame_z.w` is 1 when R is not
    /// the identity (else the shader skips it). A mesh's record holds its
    /// material and `flip`; `normal.w` is 1 when it is smooth.
    /// Triangles keep their vertices, not edges: the watertight test needs a
    /// vertex shared by two triangles to be the same f32 in both.
    pub struct GpuObject {
        pub material: u32,
        /// The medium in front of the outward normal; `NONE` is air.
        pub outside: u32,
        /// +1, or -1 with `flip_normal`.
        pub flip: f32,
        /// The material's texture, or `NONE`.
        pub texture: u32,
        /// The material's colour.
        pub color: [f32; 4],
        /// The material's (kd, ks, p, ior); ior 0 is opaque.
        pub surface: [f32; 4],
        pub origin: [f32; 4],
        pub axis_u: [f32; 4],
        pub axis_v: [f32; 4],
        pub normal: [f32; 4],
        pub uv_ab: [f32; 4],
        pub uv_c: [f32; 4],
        pub lo: [f32; 4],
        pub hi: [f32; 4],
        pub frame_x: [f32; 4],
        pub frame_y: [f32; 4],
        pub frame_z: [f32; 4],
    }

    /// One BVH node (32 bytes): its box relative to the eye, rounded outward to
    /// f32; `info` is the leaf's primitive count (0 for an interior node) in
    /// its low 30 bits and the split axis in the top two. `offset` is an
    /// interior node's second child (the first follows it) or a leaf's first
    /// primitive.
    pub struct GpuNode {
        pub lo: [f32; 3],
        pub offset: u32,
        pub hi: [f32; 3],
        pub info: u32,
    }

    /// One BVH primitive (16 bytes): a mesh triangle's three vertex indices and
    /// its mesh's record, or `a = NONE` and an object record.
    pub struct GpuPrim {
        pub a: u32,
        pub b: u32,
        pub c: u32,
        pub object: u32,
    }

    pub struct GpuMaterial {
        pub color: [f32; 4],
        /// Beer–Lambert coefficients `-ln(c) / D` per channel; `w` is 1 when
        /// the material has `absorption` (docs/model.md §5.10).
        pub absorb: [f32; 4],
        /// The red, green and blue channels' refractive indices; `w` is 1 when
        /// the material disperses (docs/model.md §5.11).
        pub ior_rgb: [f32; 4],
        pub kd: f32,
        pub ks: f32,
        pub p: f32,
        /// 0 for an opaque body.
        pub ior: f32,
        /// 0 for a clear material.
        pub attenuation: f32,
        /// Index into the textures, or `NONE`.
        pub texture: u32,
        pub _pad0: u32,
        pub _pad1: u32,
    }

    pub struct GpuTexture {
        pub kind: u32,
        pub width: u32,
        pub height: u32,
        /// First texel in the texel buffer.
        pub offset: u32,
        pub repeat: [f32; 2],
        pub _pad0: [f32; 2],
        pub color0: [f32; 4],
        pub color1: [f32; 4],
    }

    pub struct GpuLight {
        pub position: [f32; 4],
        pub intensity: [f32; 4],
    }

    /// One pixel sample of a tile, written by `trace_samples`.
    pub struct GpuSample {
        /// The unclamped intensity (non-finite values already replaced by 0).
        pub color: [f32; 3],
        /// Rays traced for the sample, all kinds (saturating).
        pub rays: u32,
        /// Of them, shadow rays (the rest past the primary are secondary).
        pub shadow: u32,
        /// The deepest generation reached.
        pub deepest: u32,
        pub _pad0: u32,
        pub _pad1: u32,
    }

    /// One pixel of a tile, written by `resolve`.
    pub struct GpuPixel {
        /// Mean of the unclamped samples.
        pub hdr: [f32; 3],
        /// The 8-bit colour: mean of the clamped samples, quantised, as RGBA8.
        pub rgba: u32,
        /// Rays traced for the pixel (saturating).
        pub rays: u32,
        /// The deepest generation any of its samples reached.
        pub deepest: u32,
        /// Of its rays, shadow rays (saturating). The ray counts are summed
        /// here, per pixel, and by the host over the image, rather than with
        /// atomics in every invocation (BENCHMARKS.md, "The overheads").
        pub shadow: u32,
        pub _pad0: u32,
    }
}

/// The low bits of `GpuNode::info`: a leaf's primitive count.
pub const NODE_COUNT_MASK: u32 = (1 << 30) - 1;

/// Entries of the BVH traversal stack: the tree's depth limit.
pub const BVH_STACK: u32 = crate::accel::MAX_DEPTH as u32;

/// One member of a GPU struct.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Member {
    pub name: &'static str,
    /// Bytes from the start of the struct (`offset_of!`).
    pub offset: usize,
    /// `size_of` the member's Rust type.
    pub size: usize,
    /// The member's type as WGSL spells it.
    pub wgsl: &'static str,
}

/// A GPU struct as Rust lays it out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StructLayout {
    pub name: &'static str,
    /// `size_of` the struct.
    pub size: usize,
    pub members: Vec<Member>,
}

/// The WGSL spelling of a member type; a member of any other type does not
/// compile, so a struct cannot gain a member the shader could not declare.
trait WgslType {
    const WGSL: &'static str;
}

macro_rules! wgsl_types {
    ($($t:ty => $w:literal,)*) => {
        $(impl WgslType for $t {
            const WGSL: &'static str = $w;
        })*
    };
}

wgsl_types! {
    u32 => "u32",
    f32 => "f32",
    [f32; 2] => "vec2<f32>",
    [f32; 3] => "vec3<f32>",
    [f32; 4] => "vec4<f32>",
    [u32; 2] => "vec2<u32>",
    [u32; 3] => "vec3<u32>",
    [u32; 4] => "vec4<u32>",
}

/// The GPU structs as WGSL declarations, prepended to every variant.
pub fn wgsl_structs() -> String {
    let mut s = String::from("// Generated from src/gpu/layout.rs: the GPU-visible structs.\n");
    for st in struct_layouts() {
        s += &format!("struct {} {{\n", st.name);
        for m in st.members {
            s += &format!("    {}: {},\n", m.name, m.wgsl);
        }
        s += "}\n\n";
    }
    s
}

/// The WGSL name of a kind's code: `KIND_TRIANGLE`, ...
pub fn kind_const(k: Kind) -> String {
    format!("KIND_{}", format!("{k:?}").to_uppercase())
}

/// The WGSL name of a shadow mode's code: `SHADOW_NONE`, ...
pub fn shadow_const(m: ShadowMode) -> String {
    format!("SHADOW_{}", m.name().to_uppercase())
}

/// The shared constants as WGSL `const` declarations, prepended to every variant.
pub fn wgsl_constants() -> String {
    let mut u: Vec<(String, u32)> = vec![("NONE".into(), NONE), ("INSTANCE".into(), INSTANCE)];
    u.extend(Kind::ALL.map(|k| (kind_const(k), k.code())));
    u.extend(ShadowMode::ALL.map(|m| (shadow_const(m), m.code())));
    u.push(("SHADOW_RUNTIME".into(), SHADOW_RUNTIME));
    u.extend(TextureKind::ALL.map(|k| (format!("TEXTURE_{}", k.name().to_uppercase()), k.code())));
    u.extend(Tone::ALL.map(|t| {
        (
            format!("TONE_{}", Tone::NAMES[t.code() as usize].to_uppercase()),
            t.code(),
        )
    }));
    u.extend(Encoding::ALL.map(|e| {
        (
            format!(
                "ENCODING_{}",
                Encoding::NAMES[e.code() as usize].to_uppercase()
            ),
            e.code(),
        )
    }));
    u.extend(
        [
            ("BLOCK", BLOCK),
            ("WORKGROUP_SIZE", WORKGROUP_SIZE),
            ("MAX_SHADOW_CROSSINGS", MAX_SHADOW_CROSSINGS),
            ("NODE_COUNT_MASK", NODE_COUNT_MASK),
            ("BVH_STACK", BVH_STACK),
        ]
        .map(|(name, v)| (name.to_string(), v)),
    );
    let mut s = String::from("// Generated from src/gpu/layout.rs.\n");
    for (name, v) in u {
        s += &format!("const {name}: u32 = {v}u;\n");
    }
    s += &format!("const F32_ROUNDOFF: f32 = {F32_ROUNDOFF:e};\n");
    s += &format!("const SPAWN_SAFETY: f32 = {SPAWN_SAFETY_F32:?};\n");
    s
}
