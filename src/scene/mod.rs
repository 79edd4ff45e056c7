//! The validated scene: camera, lights, materials and objects, as both tracers
//! read them (SPEC §1–§4), plus loading from TOML and the built-in scenes.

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
pub use texture::{Texture, TextureImage};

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

/// How shadow rays decide a light's visibility (SPEC §6).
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
    pub fn name(self) -> &'static str {
        match self {
            ShadowMode::None => "none",
            ShadowMode::Solid => "solid",
            ShadowMode::Realistic => "realistic",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(ShadowMode::None),
            "solid" => Some(ShadowMode::Solid),
            "realistic" => Some(ShadowMode::Realistic),
            _ => None,
        }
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

/// A pinhole camera with an orthonormal frame (SPEC §2).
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

/// A surface material (SPEC §1, §5).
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

impl Shape {
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Triangle { .. } => "triangle",
            Shape::Ellipsoid { .. } => "ellipsoid",
            Shape::Hyperboloid { .. } => "hyperboloid",
            Shape::Disk { .. } => "disk",
        }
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
