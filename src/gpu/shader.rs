//! Composes the WGSL for one scene: generated constants and structs (from
//! `layout`) and feature switches, then the shared files and the entry
//! points. Kinds, textures and shadow modes a scene lacks compile away.

use super::layout;
use super::lists::{self, SceneLists};
use crate::scene::{Kind, Scene, ShadowMode, Shape, Texture};

/// The shader files, in the order they are concatenated.
pub const SOURCES: &[(&str, &str)] = &[
    (
        "shaders/shared/types.wgsl",
        include_str!("../../shaders/shared/types.wgsl"),
    ),
    (
        "shaders/shared/photon_map.wgsl",
        include_str!("../../shaders/shared/photon_map.wgsl"),
    ),
    (
        "shaders/shared/intersect.wgsl",
        include_str!("../../shaders/shared/intersect.wgsl"),
    ),
    (
        "shaders/shape/triangle.wgsl",
        include_str!("../../shaders/shape/triangle.wgsl"),
    ),
    (
        "shaders/shape/quadric.wgsl",
        include_str!("../../shaders/shape/quadric.wgsl"),
    ),
    (
        "shaders/shape/disk.wgsl",
        include_str!("../../shaders/shape/disk.wgsl"),
    ),
    (
        "shaders/shape/solid.wgsl",
        include_str!("../../shaders/shape/solid.wgsl"),
    ),
    (
        "shaders/shape/cuboid.wgsl",
        include_str!("../../shaders/shape/cuboid.wgsl"),
    ),
    (
        "shaders/shape/cylinder.wgsl",
        include_str!("../../shaders/shape/cylinder.wgsl"),
    ),
    (
        "shaders/shared/shadow.wgsl",
        include_str!("../../shaders/shared/shadow.wgsl"),
    ),
    (
        "shaders/shared/shade.wgsl",
        include_str!("../../shaders/shared/shade.wgsl"),
    ),
    (
        "shaders/trace.wgsl",
        include_str!("../../shaders/trace.wgsl"),
    ),
];

/// The ray-query walk, composed only into the variant that uses it.
const RAY_QUERY_PATH: &str = "shaders/shared/ray_query.wgsl";
const RAY_QUERY: &str = include_str!("../../shaders/shared/ray_query.wgsl");

/// What one compiled shader supports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    /// Which kinds the scene has, by [`Kind::code`]: each switches on its
    /// registration's `HAS_*` flag (crate::shape::KINDS).
    pub kinds: [bool; Kind::ALL.len()],
    /// A mesh with vertex normals.
    pub smooth: bool,
    /// A textured mesh with per-vertex uv.
    pub mesh_uvs: bool,
    /// Instances of shared meshes (intersect.wgsl, "Instances").
    pub instances: bool,
    /// The BVH instead of the loops (set from the encoded scene).
    pub bvh: bool,
    /// The meshes through the driver's acceleration structure (ray
    /// queries; set from the encoded scene): the only variant that enables
    /// the WGSL extension and binds the structure.
    pub ray_query: bool,
    pub checker: bool,
    pub image_textures: bool,
    /// Coloured absorption, dispersion and an environment (docs/model.md
    /// §5.10–§5.12): each compiles away where a scene lacks it.
    pub absorption: bool,
    pub dispersion: bool,
    pub environment: bool,
    /// `shadows = "caustics"` with something to aim photons at: the gather
    /// at diffuse hits (docs/model.md §6.5).
    pub caustics: bool,
    /// `None` reads the shadow mode from the uniform at run time.
    pub shadows: Option<ShadowMode>,
    /// Ray-stack entries: `max_depth + 1` suffices for a depth-first walk.
    pub stack_size: u32,
}

/// Ray-stack entries for `max_depth`: one pending ray per generation of a
/// depth-first walk, and three more where a dispersive split pushes its
/// reflected ray and three refracted ones at once (once per path).
fn stack_size(max_depth: u32, dispersion: bool) -> u32 {
    max_depth + 1 + if dispersion { 3 } else { 0 }
}

impl Variant {
    /// Exactly what `scene` needs.
    pub fn for_scene(scene: &Scene) -> Self {
        let has = |f: fn(&Shape) -> bool| scene.objects.iter().any(|o| f(&o.shape));
        let tex = |f: fn(&Texture) -> bool| {
            scene
                .materials
                .iter()
                .any(|m| m.texture.as_ref().is_some_and(f))
        };
        Self {
            kinds: Kind::ALL.map(|k| scene.objects.iter().any(|o| o.shape.kind() == k)),
            smooth: has(
                |s| matches!(s, Shape::Mesh { mesh } | Shape::Instance { mesh, .. } if mesh.normals.is_some()),
            ),
            mesh_uvs: has(
                |s| matches!(s, Shape::Mesh { mesh } | Shape::Instance { mesh, .. } if mesh.uvs.is_some()),
            ),
            instances: scene.has_instances(),
            bvh: crate::accel::Accel::Auto.use_bvh(scene, crate::accel::GPU_LIST_MAX),
            ray_query: false,
            checker: tex(|t| matches!(t, Texture::Checker { .. })),
            image_textures: tex(|t| matches!(t, Texture::Image { .. })),
            absorption: scene.uses_absorption(),
            dispersion: scene.uses_dispersion(),
            environment: scene.environment.is_some(),
            caustics: scene.render.shadows == ShadowMode::Caustics
                && crate::photon::plan(scene).is_some(),
            shadows: Some(scene.render.shadows),
            stack_size: stack_size(scene.render.max_depth, scene.uses_dispersion()),
        }
    }

    /// Everything enabled: one shader for any scene (the benchmark's baseline).
    pub fn generic() -> Self {
        Self {
            kinds: [true; Kind::ALL.len()],
            smooth: true,
            mesh_uvs: true,
            instances: true,
            bvh: false,
            ray_query: false,
            checker: true,
            image_textures: true,
            absorption: true,
            dispersion: true,
            environment: true,
            caustics: true,
            shadows: None,
            stack_size: stack_size(crate::scene::MAX_DEPTH, true),
        }
    }

    fn constants(&self) -> String {
        let shadow = match self.shadows {
            None => layout::SHADOW_RUNTIME,
            Some(mode) => mode.code(),
        };
        let kinds = Kind::ALL.map(|k| (k.registration().flag, self.kinds[k.code() as usize]));
        let flags = kinds.into_iter().chain([
            ("HAS_SMOOTH", self.smooth),
            ("HAS_MESH_UVS", self.mesh_uvs),
            ("HAS_INSTANCES", self.instances),
            ("SCENE_BVH", self.bvh),
            ("SCENE_RAYQUERY", self.ray_query),
            ("HAS_CHECKER", self.checker),
            ("HAS_IMAGE_TEXTURES", self.image_textures),
            ("HAS_ABSORPTION", self.absorption),
            ("HAS_DISPERSION", self.dispersion),
            ("HAS_ENVIRONMENT", self.environment),
            ("HAS_CAUSTICS", self.caustics),
        ]);
        let mut s = String::from("// Generated for this scene's variant.\n");
        for (name, on) in flags {
            s += &format!("const {name}: bool = {on};\n");
        }
        s += &format!("const SHADOW_MODE: u32 = {shadow}u;\n");
        s += &format!("const STACK_SIZE: u32 = {}u;\n", self.stack_size.max(1));
        s
    }

    /// The complete WGSL source of this variant, reading the scene from
    /// storage buffers with loops over the objects.
    pub fn source(&self) -> String {
        self.source_with(None)
    }

    /// The source with a scene's unrolled lists (and uniform copies of its
    /// records), or, for `None`, as [`Variant::source`].
    pub fn source_with(&self, lists: Option<&SceneLists>) -> String {
        // A directive comes before every declaration.
        let mut s = if self.ray_query {
            String::from("enable wgpu_ray_query;\n")
        } else {
            String::new()
        };
        s += &layout::wgsl_constants();
        s += &layout::wgsl_structs();
        s += &self.constants();
        s += &layout::wgsl_bindings(lists.map(|l| l.counts));
        for (path, text) in SOURCES {
            s += &format!("\n// ---- {path}\n");
            s += text;
        }
        if self.ray_query {
            s += &format!(
                "\n// ---- {RAY_QUERY_PATH}\n@group(0) @binding({}) var scene_accel: acceleration_structure;\n",
                layout::ACCEL_BINDING
            );
            s += RAY_QUERY;
        } else {
            s += "\n// No acceleration structure in this variant (SCENE_RAYQUERY is false).\n\
                  fn query_walk(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, \
                  o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {\n    \
                  return false;\n}\n";
        }
        s += "\n// ---- scene lists\n";
        match lists {
            Some(l) => s += &l.code,
            None => s += &lists::stubs(),
        }
        s
    }
}

/// Parses and validates WGSL with naga; errors point at lines of `source`.
pub fn validate(source: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| e.emit_to_string_with_path(source, "vitrum.wgsl"))?;
    // Ray queries only where the source enables them.
    let capabilities = if source.starts_with("enable wgpu_ray_query;") {
        naga::valid::Capabilities::RAY_QUERY
    } else {
        naga::valid::Capabilities::empty()
    };
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(source, "vitrum.wgsl"))?;
    Ok(module)
}
