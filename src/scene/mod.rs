//! The validated scene: camera, lights, materials and objects, as both tracers
//! read them (docs/model.md §1–§4), plus loading from TOML and the built-in scenes.

mod builtin;
mod load;
mod reader;
mod suggest;
mod texture;

use std::fmt;
use std::path::PathBuf;

use glam::{DVec2, DVec3};

pub use builtin::{BUILTIN_SCENES, BuiltinScene, builtin};
pub use load::{MAX_DEPTH, MAX_LIGHTS, MAX_OBJECTS, MAX_SAMPLES, MAX_SCENE_BYTES, MAX_SIZE};
pub use texture::{Texture, TextureImage, TextureKind};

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
}

impl ShadowMode {
    /// Every mode, in the order of their GPU codes (`SHADOW_*`).
    pub const ALL: [ShadowMode; 3] = [ShadowMode::None, ShadowMode::Solid, ShadowMode::Realistic];

    /// The mode's code on the GPU: its index in [`ShadowMode::ALL`].
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            ShadowMode::None => "none",
            ShadowMode::Solid => "solid",
            ShadowMode::Realistic => "realistic",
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
        })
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
    pub texture: Option<Texture>,
}

/// The geometric part of an object.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Triangle {
        vertices: [DVec3; 3],
        uv: [DVec2; 3],
    },
    Ellipsoid {
        center: DVec3,
        axes: DVec3,
        /// Inclusive world-z clip range; infinite when not given.
        z_range: [f64; 2],
    },
    Hyperboloid {
        center: DVec3,
        axes: DVec3,
        z_range: [f64; 2],
    },
    Disk {
        center: DVec3,
        radius: f64,
        inner_radius: f64,
    },
}

/// The kinds of surface, one per [`Shape`] variant. Their order is the
/// GPU's object order (one range of objects per kind) and their index its
/// `KIND_*` code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    Triangle,
    Ellipsoid,
    Hyperboloid,
    Disk,
}

impl Kind {
    pub const ALL: [Kind; 4] = [
        Kind::Triangle,
        Kind::Ellipsoid,
        Kind::Hyperboloid,
        Kind::Disk,
    ];

    /// The kind's code on the GPU: its index in [`Kind::ALL`].
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The `type` a scene file gives it.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Triangle => "triangle",
            Kind::Ellipsoid => "ellipsoid",
            Kind::Hyperboloid => "hyperboloid",
            Kind::Disk => "disk",
        }
    }
}

impl Shape {
    pub fn kind(&self) -> Kind {
        match self {
            Shape::Triangle { .. } => Kind::Triangle,
            Shape::Ellipsoid { .. } => Kind::Ellipsoid,
            Shape::Hyperboloid { .. } => Kind::Hyperboloid,
            Shape::Disk { .. } => Kind::Disk,
        }
    }

    pub fn kind_name(&self) -> &'static str {
        self.kind().name()
    }

    /// The axis-aligned box around the surface (infinite along an unclipped
    /// quadric's axis).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Shape::Triangle { vertices: v, .. } => {
                (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
            }
            Shape::Ellipsoid {
                center,
                axes,
                z_range,
            } => {
                let lo = center - axes;
                let hi = center + axes;
                (
                    DVec3::new(lo.x, lo.y, lo.z.max(z_range[0])),
                    DVec3::new(hi.x, hi.y, hi.z.min(z_range[1])),
                )
            }
            Shape::Hyperboloid {
                center,
                axes,
                z_range,
            } => {
                let dz = (z_range[0] - center.z)
                    .abs()
                    .max((z_range[1] - center.z).abs());
                let grow = (1.0 + (dz / axes.z).powi(2)).sqrt();
                let r = DVec3::new(axes.x * grow, axes.y * grow, 0.0);
                (
                    DVec3::new(center.x - r.x, center.y - r.y, z_range[0]),
                    DVec3::new(center.x + r.x, center.y + r.y, z_range[1]),
                )
            }
            Shape::Disk { center, radius, .. } => (
                center - DVec3::new(radius, radius, 0.0),
                center + DVec3::new(radius, radius, 0.0),
            ),
        }
    }

    /// The box both tracers cull with: [`Shape::bounds`] padded so that
    /// rounding in an f64 slab test never culls a real hit; `None` for a
    /// triangle (its own test is as cheap) or an unbounded quadric.
    pub fn culling_box(&self) -> Option<(DVec3, DVec3)> {
        let (lo, hi) = self.bounds();
        if matches!(self, Shape::Triangle { .. }) || !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let pad = (hi - lo).max_element() * 1e-7 + (lo.abs().max(hi.abs())).max_element() * 1e-12;
        Some((lo - pad, hi + pad))
    }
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

    /// The image files the scene's textures were read from.
    pub fn texture_files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.materials.iter().filter_map(|m| match &m.texture {
            Some(texture::Texture::Image { path, .. }) => Some(path.as_path()),
            _ => None,
        })
    }
}
