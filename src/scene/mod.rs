//! The validated scene: camera, lights, materials and objects, as both tracers
//! read them (docs/model.md §1–§4), plus loading from TOML and the built-in scenes.

pub mod anim;
mod builtin;
pub mod caustics;
mod coplanar;
pub mod env_file;
mod environment;
mod gltf;
pub(crate) mod load;
mod mesh_file;
pub(crate) mod reader;
mod suggest;
mod texture;
mod transform;

use std::fmt;
use std::path::PathBuf;

use glam::{DMat3, DVec2, DVec3};
use std::sync::Arc;

pub use self::gltf::{is_gltf, load_gltf, place_gltf};
pub use builtin::{BUILTIN_SCENES, BuiltinScene, builtin};
pub use environment::{EnvImage, Environment};
pub use load::{
    MAX_DEPTH, MAX_LIGHTS, MAX_MESH_TRIANGLES, MAX_OBJECTS, MAX_SAMPLES, MAX_SCENE_BYTES, MAX_SIZE,
};
pub use mesh_file::{
    MeshData, MeshError, MeshReport, angle_weighted_normals, edge_report, read_mesh,
};
pub use texture::{Texture, TextureImage, TextureKind};
pub use transform::Transform;

/// An error in a scene: the key path it concerns, the line, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// Key path such as `objects[3].axes` (empty for a whole-file problem).
    pub path: String,
    /// 1-based line in the scene file, where the parser knows it.
    pub line: Option<usize>,
    pub message: String,
    /// The scene file, when the scene came from one.
    pub file: Option<PathBuf>,
}

impl SceneError {
    pub(crate) fn at(path: String, line: Option<usize>, message: impl Into<String>) -> Self {
        Self {
            path,
            line,
            message: message.into(),
            file: None,
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)?;
        } else {
            write!(f, "{}: {}", self.path, self.message)?;
        }
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, " ({}, line {line})", file.display()),
            (Some(file), None) => write!(f, " ({})", file.display()),
            (None, Some(line)) => write!(f, " (line {line})"),
            (None, None) => Ok(()),
        }
    }
}

impl std::error::Error for SceneError {}

/// How shadow rays decide a light's visibility (docs/model.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadowMode {
    /// Every light is visible.
    None,
    /// Anything between the point and the light blocks it.
    Solid,
    /// Opaque bodies block; glass dims by the distance travelled inside it.
    Realistic,
    /// Direct light as in `Solid`; the light glass and mirrors send on
    /// comes from a photon map (docs/model.md §6.5).
    Caustics,
}

impl ShadowMode {
    /// Every mode, in the order of their GPU codes (`SHADOW_*`).
    pub const ALL: [ShadowMode; 4] = [
        ShadowMode::None,
        ShadowMode::Solid,
        ShadowMode::Realistic,
        ShadowMode::Caustics,
    ];

    /// The mode's code on the GPU: its index in [`ShadowMode::ALL`].
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            ShadowMode::None => "none",
            ShadowMode::Solid => "solid",
            ShadowMode::Realistic => "realistic",
            ShadowMode::Caustics => "caustics",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// The `[render]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Secondary-ray generations; 0 traces primary rays only.
    pub max_depth: u32,
    /// `n` gives an `n x n` grid of samples per pixel.
    pub samples: u32,
    pub shadows: ShadowMode,
    /// A secondary ray whose path weight is below this is not traced.
    pub cutoff: f64,
    /// `samples = "adaptive"`: one sample per pixel, then the grid for the
    /// pixels that differ from a neighbour (docs/model.md §5.8); `samples`
    /// is 1 then.
    pub adaptive: Option<Adaptive>,
    /// How samples become bytes (docs/model.md §5.9): exposure in stops,
    /// the tone curve, the encoding. The defaults keep §5.7 exactly.
    pub exposure: f64,
    pub tone: Tone,
    pub encoding: Encoding,
    /// `[caustics]`: the photon map of `shadows = "caustics"`.
    pub caustics: Caustics,
}

/// Most photons a render may shoot, over all its passes: each one the CPU
/// keeps takes about 52 bytes (docs/model.md §6.5).
pub const MAX_PHOTONS: u64 = 100_000_000;

/// Most photon passes.
pub const MAX_PASSES: u32 = 1000;

/// `[caustics]` (docs/model.md §6.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Caustics {
    /// Photons shot per pass, shared among the lights.
    pub photons: u32,
    /// The gather radius of the first pass; `None` chooses it from the
    /// photon density (docs/model.md §6.5).
    pub radius: Option<f64>,
    /// Photon passes, the radius shrinking between them.
    pub passes: u32,
}

impl Caustics {
    pub const DEFAULT_PHOTONS: u32 = 1_000_000;
}

impl Default for Caustics {
    fn default() -> Self {
        Self {
            photons: Self::DEFAULT_PHOTONS,
            radius: None,
            passes: 1,
        }
    }
}

/// What a sample's intensity passes through before the average
/// (docs/model.md §5.9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tone {
    /// Clamped to [0, 1] (§5.7).
    #[default]
    Clamp,
    /// The ACES filmic curve as fitted by Narkowicz (2015), which rolls
    /// highlights off instead of clipping them.
    Filmic,
}

/// How a pixel's value is stored (docs/model.md §5.9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// The value itself (§5.7): the default for TOML scenes.
    #[default]
    Linear,
    /// The sRGB transfer curve (IEC 61966-2-1), for screens.
    Srgb,
}

impl Tone {
    pub const NAMES: [&'static str; 2] = ["clamp", "filmic"];
    /// Every curve, in the order of [`Tone::NAMES`] and of its code.
    pub const ALL: [Tone; 2] = [Tone::Clamp, Tone::Filmic];

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "clamp" => Some(Self::Clamp),
            "filmic" => Some(Self::Filmic),
            _ => None,
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }

    /// A channel's value after exposure `scale` (`2^exposure`).
    pub fn apply(self, x: f64, scale: f64) -> f64 {
        let x = x * scale;
        match self {
            Tone::Clamp => x.clamp(0.0, 1.0),
            Tone::Filmic => {
                let x = x.max(0.0);
                (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
            }
        }
    }
}

impl Encoding {
    pub const NAMES: [&'static str; 2] = ["linear", "srgb"];
    /// Every encoding, in the order of [`Encoding::NAMES`] and of its code.
    pub const ALL: [Encoding; 2] = [Encoding::Linear, Encoding::Srgb];

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "linear" => Some(Self::Linear),
            "srgb" => Some(Self::Srgb),
            _ => None,
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }

    /// A value in [0, 1] encoded.
    pub fn apply(self, v: f64) -> f64 {
        match self {
            Encoding::Linear => v,
            Encoding::Srgb if v <= 0.003_130_8 => 12.92 * v,
            Encoding::Srgb => 1.055 * v.powf(1.0 / 2.4) - 0.055,
        }
    }
}

/// Adaptive antialiasing's settings (docs/model.md §5.8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// A pixel is supersampled when its 8-bit colour differs from a 4-
    /// neighbour's by more than this, as `(|dr| + |dg| + |db|) / 255`.
    pub threshold: f64,
    /// The grid side of a supersampled pixel (`max_samples^2` samples).
    pub max_samples: u32,
}

impl Adaptive {
    pub const DEFAULT_THRESHOLD: f64 = 0.1;
    pub const DEFAULT_MAX_SAMPLES: u32 = 4;
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 400,
            height: 400,
            max_depth: 8,
            samples: 1,
            shadows: ShadowMode::Realistic,
            cutoff: 0.001,
            adaptive: None,
            exposure: 0.0,
            tone: Tone::Clamp,
            encoding: Encoding::Linear,
            caustics: Caustics::default(),
        }
    }
}

/// A pinhole camera with an orthonormal frame (docs/model.md §2).
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub look_at: DVec3,
    /// The unit forward vector `f`.
    pub forward: DVec3,
    /// The unit right vector `r = normalize(f x up)`.
    pub right: DVec3,
    /// The unit up vector `u = r x f`.
    pub up: DVec3,
    /// Vertical field of view in degrees.
    pub fov: f64,
    /// The material the camera sits in; `None` is air.
    pub medium: Option<usize>,
    /// The up hint the frame was built with (`+z` for the orbit form).
    pub up_hint: DVec3,
    /// The orbit the eye was placed by, for a camera of the orbit form
    /// (docs/model.md §2.1): what animation varies.
    pub orbit: Option<Orbit>,
}

/// The orbit form's placement of the eye (docs/model.md §2.1); angles in
/// degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub radius: f64,
    pub azimuth: f64,
    pub elevation: f64,
}

impl Camera {
    /// Builds the frame from an eye, a target and an up hint.
    pub fn look_at(eye: DVec3, look_at: DVec3, up_hint: DVec3, fov: f64) -> Option<Self> {
        let forward = (look_at - eye).try_normalize()?;
        let right = forward.cross(up_hint).try_normalize()?;
        let up = right.cross(forward);
        Some(Self {
            eye,
            look_at,
            forward,
            right,
            up,
            fov,
            medium: None,
            up_hint,
            orbit: None,
        })
    }

    /// The orbit form: the eye at `radius` from `look_at`, `azimuth`
    /// around +z from +x, `elevation` above the xy-plane, up hint +z.
    pub fn orbit(look_at: DVec3, orbit: Orbit, fov: f64) -> Option<Self> {
        let azimuth = orbit.azimuth.to_radians();
        let el = orbit.elevation.to_radians();
        let offset = DVec3::new(el.cos() * azimuth.cos(), el.cos() * azimuth.sin(), el.sin());
        let eye = look_at + orbit.radius * offset;
        let mut c = Self::look_at(eye, look_at, DVec3::Z, fov)?;
        c.orbit = Some(orbit);
        Some(c)
    }

    /// The unit direction through image position (`i + sx`, `j + sy`).
    pub fn direction(&self, width: u32, height: u32, px: f64, py: f64) -> DVec3 {
        let (w, h) = (f64::from(width), f64::from(height));
        let half = (self.fov.to_radians() / 2.0).tan();
        let x = (2.0 * px / w - 1.0) * half * w / h;
        let y = (1.0 - 2.0 * py / h) * half;
        (self.forward + x * self.right + y * self.up).normalize()
    }
}

/// A point light without distance falloff.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub position: DVec3,
    pub intensity: DVec3,
}

/// A surface material (docs/model.md §1, §5).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub color: DVec3,
    pub kd: f64,
    pub ks: f64,
    pub p: f64,
    /// Absolute refractive index; `None` is an opaque body.
    pub ior: Option<f64>,
    /// Distance after which light inside is fully absorbed; `None` is clear.
    pub attenuation: Option<f64>,
    /// Coloured Beer–Lambert absorption inside (docs/model.md §5.10).
    pub absorption: Option<Absorption>,
    /// The Abbe number: light refracted into or out of the body splits into
    /// three wavelengths (docs/model.md §5.11). Needs `ior`.
    pub abbe: Option<f64>,
    pub texture: Option<Texture>,
    /// `caustics = true`: photons are aimed at the objects of this material
    /// too (a mirror's caustics; transparent bodies are always aimed at).
    pub caustics: bool,
}

/// Beer–Lambert absorption (docs/model.md §5.10): white light that travels
/// `distance` inside becomes `color`; after `d` each channel keeps
/// `exp(-d/D · -ln c)` = `c^(d/D)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Absorption {
    /// Each component in (0, 1].
    pub color: DVec3,
    /// `D` > 0.
    pub distance: f64,
}

impl Absorption {
    /// The absorption coefficient per channel, `-ln(c) / D` (>= 0).
    pub fn sigma(&self) -> DVec3 {
        DVec3::new(
            -self.color.x.ln() / self.distance,
            -self.color.y.ln() / self.distance,
            -self.color.z.ln() / self.distance,
        )
    }
}

/// The wavelengths (nm) of the red, green and blue channels of a dispersed
/// ray: Fraunhofer's C, e and F lines (docs/model.md §5.11).
pub const CHANNEL_NM: [f64; 3] = [656.3, 546.1, 486.1];
/// The wavelength (nm) at which `ior` is given: the helium d line.
pub const IOR_NM: f64 = 587.6;

impl Material {
    /// The refractive index at wavelength `nm` of a Cauchy law `A + B/λ²`
    /// fitted to `ior` at 587.6 nm and the Abbe number `(n_d - 1)/(n_F - n_C)`;
    /// `ior` itself when the material does not disperse.
    pub fn ior_at(&self, nm: f64) -> Option<f64> {
        let ior = self.ior?;
        let Some(v) = self.abbe else {
            return Some(ior);
        };
        let (f, c) = (486.1_f64, 656.3_f64);
        let b = (ior - 1.0) / (v * (1.0 / (f * f) - 1.0 / (c * c)));
        let a = ior - b / (IOR_NM * IOR_NM);
        Some(a + b / (nm * nm))
    }

    /// The refractive indices of the red, green and blue channels.
    pub fn ior_rgb(&self) -> Option<DVec3> {
        Some(DVec3::new(
            self.ior_at(CHANNEL_NM[0])?,
            self.ior_at(CHANNEL_NM[1])?,
            self.ior_at(CHANNEL_NM[2])?,
        ))
    }
}

/// The geometric part of an object.
///
/// Quadrics and disks carry a `rotation` R: the surface is axis-aligned in
/// the coordinates `q = R^T p` (docs/model.md §3.9); `center` is in world
/// coordinates and `z_range` bounds `q.z`. R is the identity for an object
/// without `rotate`, and then `q = p`. Triangles and meshes are transformed
/// at load time: their vertices are in world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Triangle {
        vertices: [DVec3; 3],
        uv: [DVec2; 3],
    },
    Ellipsoid {
        center: DVec3,
        axes: DVec3,
        /// Inclusive clip range of `q.z`; infinite when not given.
        z_range: [f64; 2],
        rotation: DMat3,
    },
    Hyperboloid {
        center: DVec3,
        axes: DVec3,
        z_range: [f64; 2],
        rotation: DMat3,
    },
    Disk {
        center: DVec3,
        radius: f64,
        inner_radius: f64,
        /// The disk lies in the plane through `center` normal to `R e_z`.
        rotation: DMat3,
    },
    /// A box (docs/model.md §3.12): `|l_a| <= half_a` in its frame
    /// `l = R^T (p - center)`.
    Cuboid {
        center: DVec3,
        half: DVec3,
        rotation: DMat3,
    },
    /// A capped cylinder: `l_x^2 + l_y^2 <= radius^2`, `0 <= l_z <= height`
    /// in its frame, `center` the centre of its base.
    Cylinder {
        center: DVec3,
        radius: f64,
        height: f64,
        rotation: DMat3,
    },
    Mesh {
        mesh: Arc<Mesh>,
    },
    /// A mesh file that several objects use (docs/model.md §3.10,
    /// "Instances"): one copy of its vertices in the file's own frame,
    /// shared, and this object's placement. Triangle `k` is the triangle
    /// whose vertices are `place.tf.point` of the file's, computed the same
    /// way as a [`Shape::Mesh`] of the same file stores them, so an instance
    /// is traced exactly as a separately loaded copy.
    Instance {
        mesh: Arc<Mesh>,
        place: Arc<Placement>,
    },
}

/// Where an instance puts its mesh: the object's placement (after a glTF
/// node's transform, for a mesh drawn by several nodes), and the box
/// around its placed vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    pub tf: transform::Transform,
    /// A glTF node's world transform and its 3x3 part's inverse transpose,
    /// applied before `tf`.
    pub node: Option<(glam::DMat4, DMat3)>,
    pub lo: DVec3,
    pub hi: DVec3,
}

impl Placement {
    /// A vertex of the mesh's own frame, placed.
    #[inline]
    pub fn point(&self, p: DVec3) -> DVec3 {
        match &self.node {
            Some((m, _)) => self.tf.point(m.transform_point3(p)),
            None => self.tf.point(p),
        }
    }

    /// The world-space vertices of triangle `k` of `mesh`.
    #[inline]
    pub fn vertices(&self, mesh: &Mesh, k: usize) -> [DVec3; 3] {
        mesh.triangles[k].map(|i| self.point(mesh.positions[i as usize]))
    }

    /// The world-space normal of vertex `i` of a smooth `mesh`, unit.
    #[inline]
    pub fn normal(&self, mesh: &Mesh, i: u32) -> DVec3 {
        let n = mesh.normals.as_ref().expect("a smooth mesh")[i as usize];
        match &self.node {
            Some((_, inv_t)) => self.tf.normal(inv_t.mul_vec3(n)).normalize_or_zero(),
            None => self.tf.normal(n),
        }
    }

    /// The placement as `p -> M p + T`: `(M, T)`.
    pub fn affine(&self) -> (DMat3, DVec3) {
        let rs = self.tf.rotation * DMat3::from_diagonal(self.tf.scale);
        match &self.node {
            Some((m, _)) => (
                rs * DMat3::from_mat4(*m),
                self.tf.point(m.transform_point3(DVec3::ZERO)),
            ),
            None => (rs, self.tf.translate),
        }
    }
}

/// A triangle mesh read from a file, in world coordinates (docs/model.md
/// §3.10), or in the file's own frame when an [`Shape::Instance`] places it.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// The file it was read from, for messages.
    pub file: PathBuf,
    pub positions: Vec<DVec3>,
    /// Unit vertex normals for smooth shading (`smooth = true`); `None`
    /// shades each triangle flat.
    pub normals: Option<Vec<DVec3>>,
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates per vertex (a glTF mesh's `TEXCOORD_0`); `None`
    /// takes a triangle's barycentrics (docs/model.md §8).
    pub uvs: Option<Vec<DVec2>>,
}

impl Mesh {
    /// The world-space vertices of triangle `k`.
    #[inline]
    pub fn vertices(&self, k: usize) -> [DVec3; 3] {
        self.triangles[k].map(|i| self.positions[i as usize])
    }

    /// The largest coordinate magnitude of its vertices: the scale of the
    /// rounding when a ray is mapped into its frame.
    pub fn reach(&self) -> f64 {
        self.positions
            .iter()
            .fold(0.0f64, |r, p| r.max(p.abs().max_element()))
    }
}

pub use crate::shape::Kind;

impl Shape {
    pub fn kind(&self) -> Kind {
        match self {
            Shape::Triangle { .. } => Kind::Triangle,
            Shape::Ellipsoid { .. } => Kind::Ellipsoid,
            Shape::Hyperboloid { .. } => Kind::Hyperboloid,
            Shape::Disk { .. } => Kind::Disk,
            Shape::Cuboid { .. } => Kind::Cuboid,
            Shape::Cylinder { .. } => Kind::Cylinder,
            Shape::Mesh { .. } | Shape::Instance { .. } => Kind::Mesh,
        }
    }

    pub fn kind_name(&self) -> &'static str {
        self.kind().name()
    }

    /// The axis-aligned box around the surface (infinite along an unclipped
    /// quadric's axis). A rotated quadric or disk gets the box around its
    /// own frame's box.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Shape::Triangle { ref vertices, .. } => crate::shape::triangle::bounds(vertices),
            Shape::Ellipsoid {
                center,
                axes,
                z_range,
                rotation,
            } => crate::shape::quadric::ellipsoid_bounds(center, axes, z_range, rotation),
            Shape::Hyperboloid {
                center,
                axes,
                z_range,
                rotation,
            } => crate::shape::quadric::hyperboloid_bounds(center, axes, z_range, rotation),
            Shape::Disk {
                center,
                radius,
                rotation,
                ..
            } => crate::shape::disk::bounds(center, radius, rotation),
            Shape::Cuboid {
                center,
                half,
                rotation,
            } => crate::shape::cuboid::bounds(center, half, rotation),
            Shape::Cylinder {
                center,
                radius,
                height,
                rotation,
            } => crate::shape::cylinder::bounds(center, radius, height, rotation),
            Shape::Mesh { ref mesh } => mesh
                .positions
                .iter()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
                    (lo.min(p), hi.max(p))
                }),
            Shape::Instance { ref place, .. } => (place.lo, place.hi),
        }
    }

    /// The box both tracers cull with: [`Shape::bounds`] padded so that
    /// rounding in an f64 slab test never culls a real hit; `None` for a
    /// triangle (its own test is as cheap) or an unbounded quadric.
    pub fn culling_box(&self) -> Option<(DVec3, DVec3)> {
        // (Checked before `bounds`, which walks a whole mesh.)
        if matches!(
            self,
            Shape::Triangle { .. } | Shape::Mesh { .. } | Shape::Instance { .. }
        ) {
            return None;
        }
        let (lo, hi) = self.bounds();
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let pad = (hi - lo).max_element() * 1e-7 + (lo.abs().max(hi.abs())).max_element() * 1e-12;
        Some((lo - pad, hi + pad))
    }
}

/// The world box around the box `[lo, hi]` of a frame centred on `center`
/// with rotation `r` (the box itself when `r` is the identity).
pub(crate) fn framed_box(center: DVec3, r: DMat3, lo: DVec3, hi: DVec3) -> (DVec3, DVec3) {
    if r == DMat3::IDENTITY {
        return (center + lo, center + hi);
    }
    let mid = (lo + hi) / 2.0;
    let half = (hi - lo) / 2.0;
    let abs = DMat3::from_cols(r.x_axis.abs(), r.y_axis.abs(), r.z_axis.abs());
    // An infinite half-extent times a zero entry is NaN: no bound there.
    let reach = abs.mul_vec3(half);
    let reach = DVec3::select(reach.is_nan_mask(), DVec3::INFINITY, reach);
    let c = center + r.mul_vec3(DVec3::select(mid.is_finite_mask(), mid, DVec3::ZERO));
    (c - reach, c + reach)
}

/// One surface with its material and the medium in front of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub shape: Shape,
    /// Index into [`Scene::materials`]: the material behind the outward normal.
    pub material: usize,
    /// The material in front of the outward normal; `None` is air.
    pub outside: Option<usize>,
    pub flip_normal: bool,
}

/// A validated scene, ready for either tracer.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub ambient: DVec3,
    pub background: DVec3,
    pub render: RenderSettings,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub objects: Vec<Object>,
    /// For each object, the index of the `[[objects]]` entry it came from
    /// (a `quad` entry makes two triangles), for messages.
    pub object_sources: Vec<usize>,
    /// Warnings from loading (an open mesh, dropped faces), one line each.
    pub warnings: Vec<String>,
    /// `[animation]` and `[[keyframes]]`, if the scene has them.
    pub animation: Option<anim::Animation>,
    /// `[environment]`: what escaping rays see instead of `background`
    /// (docs/model.md §5.12).
    pub environment: Option<Environment>,
    /// Files read that no other field names: the scene file and a glTF
    /// file's buffer files ([`Scene::input_files`] adds the textures, the
    /// meshes and the environment).
    pub inputs: Vec<PathBuf>,
}

impl Scene {
    /// Index of refraction of a medium (`None` = air).
    pub fn ior_of(&self, medium: Option<usize>) -> f64 {
        medium.and_then(|m| self.materials[m].ior).unwrap_or(1.0)
    }

    /// Attenuation distance of a medium, if it absorbs.
    pub fn attenuation_of(&self, medium: Option<usize>) -> Option<f64> {
        medium.and_then(|m| self.materials[m].attenuation)
    }

    /// Beer–Lambert coefficients of a medium (docs/model.md §5.10), if it
    /// has `absorption`.
    pub fn sigma_of(&self, medium: Option<usize>) -> Option<DVec3> {
        medium.and_then(|m| self.materials[m].absorption.map(|a| a.sigma()))
    }

    /// Whether a medium disperses (has `abbe`; air does not).
    pub fn disperses(&self, medium: Option<usize>) -> bool {
        medium.is_some_and(|m| self.materials[m].abbe.is_some())
    }

    /// Index of refraction of a medium for a ray of one channel (`Some(k)`:
    /// red, green, blue) or white light (`None`: `ior`) (docs/model.md §5.11).
    pub fn ior_in(&self, medium: Option<usize>, channel: Option<usize>) -> f64 {
        match (medium, channel) {
            (Some(m), Some(k)) if self.materials[m].abbe.is_some() => {
                self.materials[m].ior_at(CHANNEL_NM[k]).unwrap_or(1.0)
            }
            _ => self.ior_of(medium),
        }
    }

    /// Whether any material absorbs with colour (`absorption`): the GPU's
    /// variant compiles it in only then.
    pub fn uses_absorption(&self) -> bool {
        self.materials.iter().any(|m| m.absorption.is_some())
    }

    /// Whether any material disperses (`abbe`): likewise.
    pub fn uses_dispersion(&self) -> bool {
        self.materials.iter().any(|m| m.abbe.is_some())
    }

    /// Whether any object is a mesh (what takes the BVH, and the driver's
    /// acceleration structure with ray queries).
    pub fn has_mesh(&self) -> bool {
        self.objects
            .iter()
            .any(|o| matches!(o.shape, Shape::Mesh { .. } | Shape::Instance { .. }))
    }

    /// Whether any object is an instance of a shared mesh.
    pub fn has_instances(&self) -> bool {
        self.objects
            .iter()
            .any(|o| matches!(o.shape, Shape::Instance { .. }))
    }

    /// The mesh an object traces, if it is a mesh or an instance.
    pub fn mesh_of(&self, object: usize) -> Option<&Arc<Mesh>> {
        match &self.objects[object].shape {
            Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => Some(mesh),
            _ => None,
        }
    }

    /// The mesh files the scene read.
    pub fn mesh_files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.objects.iter().filter_map(|o| match &o.shape {
            Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => Some(mesh.file.as_path()),
            _ => None,
        })
    }

    /// How many triangles the scene's meshes hold: a mesh that instances
    /// share counts once (docs/model.md §3.10).
    pub fn mesh_triangles(&self) -> usize {
        let mut seen = std::collections::HashSet::new();
        self.objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Mesh { mesh } => mesh.triangles.len(),
                Shape::Instance { mesh, .. } if seen.insert(Arc::as_ptr(mesh)) => {
                    mesh.triangles.len()
                }
                _ => 0,
            })
            .sum()
    }

    /// How many triangles the scene's objects place: an instance counts
    /// its mesh's triangles every time.
    pub fn placed_triangles(&self) -> usize {
        self.objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => mesh.triangles.len(),
                _ => 0,
            })
            .sum()
    }

    /// Every file the scene was read from: the scene file, its textures,
    /// meshes, glTF files with their buffers and images, the environment
    /// (an output must be none of them).
    pub fn input_files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.inputs
            .iter()
            .map(PathBuf::as_path)
            .chain(self.texture_files())
            .chain(self.mesh_files())
            .chain(self.environment.iter().map(|e| e.source.as_path()))
    }

    /// The image files the scene's textures were read from.
    pub fn texture_files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.materials.iter().filter_map(|m| match &m.texture {
            Some(texture::Texture::Image { path, .. }) => Some(path.as_path()),
            _ => None,
        })
    }
}
