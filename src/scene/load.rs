//! TOML scene loading and validation (docs/model.md §1, §7, §8): every refusal names
//! its key path and, where known, its line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DVec2, DVec3};

use super::reader::{self, Node, Source, Table};
use super::suggest;
use super::texture::{Texture, load_image};
use super::transform::Transform;
use super::{
    Absorption, Camera, Environment, Light, Material, Object, RenderSettings, Scene, SceneError,
    ShadowMode, Shape,
};
use crate::shape::Reader;
use glam::DMat3;

mod mesh;
pub(crate) use mesh::unshare;
use mesh::{Sources, mesh, placed_gltf};

/// Largest `max_depth` accepted (docs/model.md §7).
pub const MAX_DEPTH: u32 = 16;
/// Largest `samples` accepted (docs/model.md §7).
pub const MAX_SAMPLES: u32 = 16;
/// Largest image width or height accepted (docs/model.md §7).
pub const MAX_SIZE: u32 = 16384;
/// Most lights a scene may have; refused before anything is allocated for them.
pub const MAX_LIGHTS: usize = 4096;
/// Most objects a scene may have.
pub const MAX_OBJECTS: usize = 1 << 20;
/// Largest scene file read, checked before reading (parsing holds the whole
/// document in memory, several times its size).
pub const MAX_SCENE_BYTES: u64 = 64 << 20;
/// Most triangles the meshes of one scene may hold together (about 2 GiB
/// for the CPU's prepared triangles).
pub const MAX_MESH_TRIANGLES: usize = 20_000_000;

impl Scene {
    /// Loads and validates a scene file; textures load relative to its folder.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let whole = |message: String| SceneError {
            path: String::new(),
            line: None,
            message,
            file: None,
        };
        let size = std::fs::metadata(path)
            .map_err(|e| whole(format!("cannot read scene file {}: {e}", path.display())))?
            .len();
        if size > MAX_SCENE_BYTES {
            return Err(whole(format!(
                "scene file {} is {size} bytes: at most {MAX_SCENE_BYTES} are read",
                path.display()
            )));
        }
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            path: String::new(),
            line: None,
            message: format!("cannot read scene file {}: {e}", path.display()),
            file: None,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut scene = Self::from_toml_str(&text, dir).map_err(|mut e| {
            e.file = Some(path.to_path_buf());
            e
        })?;
        scene.inputs.insert(0, path.to_path_buf());
        Ok(scene)
    }

    /// Parses and validates scene TOML; `base_dir` resolves texture paths.
    pub fn from_toml_str(text: &str, base_dir: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let src = Source::new(text);
        let doc = reader::parse_document(text)?;
        let root = reader::root(&doc, &src);
        let scene = read_scene(&root, base_dir.as_ref())?;
        root.finish()?;
        Ok(scene)
    }
}

pub(crate) fn vec3(node: &Node) -> Result<DVec3, SceneError> {
    Ok(DVec3::from_array(node.f64s::<3>()?))
}

fn color(node: &Node) -> Result<DVec3, SceneError> {
    let c = vec3(node)?;
    if c.min_element() < 0.0 {
        return Err(node.error("colour components must be >= 0"));
    }
    Ok(c)
}

fn opt<T>(
    t: &Table,
    key: &str,
    f: impl FnOnce(&Node) -> Result<T, SceneError>,
) -> Result<Option<T>, SceneError> {
    t.get(key).map(|n| f(&n)).transpose()
}

/// The keys a scene file may have at its top level.
const TOP_LEVEL_KEYS: &[&str] = &[
    "ambient",
    "background",
    "render",
    "camera",
    "lights",
    "materials",
    "objects",
    "animation",
    "keyframes",
    "environment",
    "caustics",
];

fn read_scene(root: &Table, base_dir: &Path) -> Result<Scene, SceneError> {
    root.refuse_unknown(TOP_LEVEL_KEYS)?;
    let ambient = opt(root, "ambient", color)?.unwrap_or(DVec3::ZERO);
    let background = opt(root, "background", color)?.unwrap_or(ambient);
    let mut render = match root.get("render") {
        Some(n) => read_render(&n.table()?)?,
        None => RenderSettings::default(),
    };
    if let Some(n) = root.get("caustics") {
        render.caustics = super::caustics::read(&n.table()?)?;
    }

    let (materials, names) = match root.get("materials") {
        Some(n) => read_materials(&n.table()?, base_dir)?,
        None => (Vec::new(), BTreeMap::new()),
    };
    let lookup = |node: &Node| -> Result<usize, SceneError> {
        let name = node.str()?;
        names.get(name).copied().ok_or_else(|| {
            let hint = suggest::did_you_mean(name, names.keys().map(String::as_str));
            node.error(format!("unknown material \"{name}\"{hint}"))
        })
    };
    let transparent = |node: &Node| -> Result<usize, SceneError> {
        let m = lookup(node)?;
        if materials[m].ior.is_none() {
            return Err(node.error(format!(
                "material \"{}\" has no ior: a medium must be transparent",
                materials[m].name
            )));
        }
        Ok(m)
    };

    let camera = read_camera(&root.require("camera")?.table()?, &transparent)?;

    let lights = match root.get("lights") {
        Some(n) => {
            let items = n.array()?;
            if items.len() > MAX_LIGHTS {
                return Err(n.error(format!("at most {MAX_LIGHTS} lights are supported")));
            }
            items
                .iter()
                .map(|item| read_light(&item.table()?))
                .collect::<Result<_, _>>()?
        }
        None => Vec::new(),
    };

    let mut warnings = Vec::new();
    let mut inputs = Vec::new();
    // The scene's materials, and after them those of placed glTF files.
    let mut all_materials = materials.clone();
    let objects = match root.get("objects") {
        Some(n) => {
            let items = n.array()?;
            if items.len() > MAX_OBJECTS {
                return Err(n.error(format!("at most {MAX_OBJECTS} objects are supported")));
            }
            let mut objects = Vec::with_capacity(items.len());
            let mut sources = Vec::with_capacity(items.len());
            let mut reading = Reading {
                base_dir,
                warnings: &mut warnings,
                inputs: &mut inputs,
                triangles: 0,
                sources: Sources::new(),
                materials: &mut all_materials,
            };
            for (k, item) in items.iter().enumerate() {
                for o in read_object(&item.table()?, &lookup, &transparent, &mut reading)? {
                    objects.push(o);
                    sources.push(k);
                }
            }
            unshare(&mut objects);
            (objects, sources)
        }
        None => (Vec::new(), Vec::new()),
    };
    let (objects, object_sources) = objects;
    let animation = super::anim::read(root, &camera, lights.len())?;
    let environment = opt(root, "environment", |n| {
        read_environment(&n.table()?, base_dir)
    })?;

    let mut scene = Scene {
        animation,
        environment,
        ambient,
        background,
        render,
        camera,
        object_sources,
        warnings,
        lights,
        materials: all_materials,
        objects,
        inputs,
    };
    scene
        .warnings
        .extend(super::coplanar::coplanar_warnings(&scene));
    if scene.render.shadows == ShadowMode::Caustics && crate::photon::plan(&scene).is_none() {
        scene.warnings.push(crate::photon::NO_TARGETS.into());
    }
    Ok(scene)
}

fn bounded_u32(node: &Node, min: u64, max: u32, what: &str) -> Result<u32, SceneError> {
    let v = node.u64()?;
    if v < min || v > u64::from(max) {
        return Err(node.error(format!("{what} must be in {min}..={max}, got {v}")));
    }
    Ok(v as u32)
}

fn read_render(t: &Table) -> Result<RenderSettings, SceneError> {
    let d = RenderSettings::default();
    let size = |key: &str, def: u32| -> Result<u32, SceneError> {
        opt(t, key, |n| {
            let v = n.u64()?;
            if v == 0 {
                return Err(n.error("image size must be > 0"));
            }
            if v > u64::from(MAX_SIZE) {
                return Err(n.error(format!("image size must be at most {MAX_SIZE}, got {v}")));
            }
            Ok(v as u32)
        })
        .map(|v| v.unwrap_or(def))
    };
    let settings = RenderSettings {
        width: size("width", d.width)?,
        height: size("height", d.height)?,
        max_depth: opt(t, "max_depth", |n| {
            bounded_u32(n, 0, MAX_DEPTH, "max_depth")
        })?
        .unwrap_or(d.max_depth),
        samples: match t.get("samples") {
            Some(n) if n.str().is_ok() => {
                if n.str()? != "adaptive" {
                    return Err(n.error(format!(
                        "samples must be an integer in 1..={MAX_SAMPLES} or \"adaptive\", got \"{}\"",
                        n.str()?
                    )));
                }
                1
            }
            Some(n) => bounded_u32(&n, 1, MAX_SAMPLES, "samples")?,
            None => d.samples,
        },
        shadows: opt(t, "shadows", |n| {
            let s = n.str()?;
            ShadowMode::parse(s).ok_or_else(|| {
                let hint = suggest::did_you_mean(s, ShadowMode::ALL.map(ShadowMode::name));
                n.error(format!(
                    "unknown shadow mode \"{s}\" (expected \"none\", \"solid\", \"realistic\" or \"caustics\"){hint}"
                ))
            })
        })?
        .unwrap_or(d.shadows),
        cutoff: opt(t, "cutoff", |n| {
            let v = n.f64()?;
            if v < 0.0 {
                return Err(n.error("cutoff must be >= 0"));
            }
            Ok(v)
        })?
        .unwrap_or(d.cutoff),
        adaptive: None,
        exposure: opt(t, "exposure", |n| {
            let v = n.f64()?;
            if !(-20.0..=20.0).contains(&v) {
                return Err(n.error("exposure must be in -20..=20 stops"));
            }
            Ok(v)
        })?
        .unwrap_or(d.exposure),
        tone: opt(t, "tone", |n| {
            let s = n.str()?;
            super::Tone::parse(s).ok_or_else(|| {
                n.error(format!("unknown tone curve \"{s}\" (expected \"clamp\" or \"filmic\")"))
            })
        })?
        .unwrap_or(d.tone),
        encoding: opt(t, "encoding", |n| {
            let s = n.str()?;
            super::Encoding::parse(s).ok_or_else(|| {
                n.error(format!("unknown encoding \"{s}\" (expected \"linear\" or \"srgb\")"))
            })
        })?
        .unwrap_or(d.encoding),
        caustics: d.caustics,
    };
    let adaptive = t.get("samples").is_some_and(|n| n.str().is_ok());
    let mut settings = settings;
    if adaptive {
        let threshold = opt(t, "threshold", |n| {
            let v = n.f64()?;
            if !(0.0..=3.0).contains(&v) {
                return Err(
                    n.error("threshold must be in 0..=3 (a sum of three channel differences)")
                );
            }
            Ok(v)
        })?
        .unwrap_or(super::Adaptive::DEFAULT_THRESHOLD);
        let max_samples = opt(t, "max_samples", |n| {
            bounded_u32(n, 2, MAX_SAMPLES, "max_samples")
        })?
        .unwrap_or(super::Adaptive::DEFAULT_MAX_SAMPLES);
        settings.adaptive = Some(super::Adaptive {
            threshold,
            max_samples,
        });
    } else {
        for key in ["threshold", "max_samples"] {
            if let Some(n) = t.get(key) {
                return Err(n.error(format!("{key} applies only with samples = \"adaptive\"")));
            }
        }
    }
    t.finish()?;
    Ok(settings)
}

fn read_camera(
    t: &Table,
    medium: &dyn Fn(&Node) -> Result<usize, SceneError>,
) -> Result<Camera, SceneError> {
    let look_at_node = t.require("look_at")?;
    let look_at = vec3(&look_at_node)?;
    let fov_node = t.require("fov")?;
    let fov = fov_node.f64()?;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(fov_node.error("fov must be in (0, 180) degrees"));
    }
    let orbit_keys = ["radius", "azimuth", "elevation"];
    let mut camera = if let Some(eye_node) = t.get("eye") {
        if let Some(k) = orbit_keys.iter().find(|k| t.contains(k)) {
            return Err(t.get(k).expect("checked by contains").error(
                "the look-at form (eye, up) and the orbit form (radius, azimuth, elevation) cannot be mixed",
            ));
        }
        let eye = vec3(&eye_node)?;
        let up = match t.get("up") {
            Some(n) => vec3(&n)?,
            None => DVec3::Z,
        };
        if (look_at - eye).length() == 0.0 {
            return Err(eye_node.error("eye and look_at must differ"));
        }
        Camera::look_at(eye, look_at, up, fov).ok_or_else(|| {
            t.get("up")
                .map(|n| n.error("up must not be zero or parallel to the view direction"))
                .unwrap_or_else(|| {
                    eye_node.error("the view direction must not be parallel to up = [0, 0, 1]")
                })
        })?
    } else {
        if let Some(n) = t.get("up") {
            if !orbit_keys.iter().any(|k| t.contains(k)) {
                // `up` alone means the look-at form was meant: `eye` is what is missing.
                t.require("eye")?;
            }
            return Err(n.error(
                "the look-at form (eye, up) and the orbit form (radius, azimuth, elevation) cannot be mixed",
            ));
        }
        let radius_node = t.require("radius")?;
        let radius = radius_node.f64()?;
        if radius <= 0.0 {
            return Err(radius_node.error("radius must be > 0"));
        }
        let azimuth = t.require("azimuth")?.f64()?;
        let el_node = t.require("elevation")?;
        let elevation = el_node.f64()?;
        if elevation.abs() >= 90.0 {
            return Err(el_node.error("|elevation| must be < 90 degrees"));
        }
        let orbit = super::Orbit {
            radius,
            azimuth,
            elevation,
        };
        Camera::orbit(look_at, orbit, fov)
            .ok_or_else(|| {
                radius_node.error(
                    "radius puts the eye where no camera frame can be built (too far from or too close to look_at)",
                )
            })?
    };
    camera.medium = opt(t, "medium", |n| medium(n))?;
    t.finish()?;
    Ok(camera)
}

fn read_light(t: &Table) -> Result<Light, SceneError> {
    let light = Light {
        position: vec3(&t.require("position")?)?,
        intensity: {
            let n = t.require("intensity")?;
            let v = vec3(&n)?;
            if v.min_element() < 0.0 {
                return Err(n.error("intensity components must be >= 0"));
            }
            v
        },
    };
    t.finish()?;
    Ok(light)
}

type Materials = (Vec<Material>, BTreeMap<String, usize>);

fn read_materials(t: &Table, base_dir: &Path) -> Result<Materials, SceneError> {
    let mut materials = Vec::new();
    let mut names = BTreeMap::new();
    let keys: Vec<&str> = t.keys().collect();
    for name in keys {
        let node = t.get(name).expect("key listed by the table");
        let m = read_material(name, &node.table()?, base_dir)?;
        names.insert(name.to_string(), materials.len());
        materials.push(m);
    }
    Ok((materials, names))
}

fn unit(node: &Node, what: &str) -> Result<f64, SceneError> {
    let v = node.f64()?;
    if !(0.0..=1.0).contains(&v) {
        return Err(node.error(format!("{what} must be in [0, 1], got {v}")));
    }
    Ok(v)
}

pub(crate) fn positive(node: &Node, what: &str) -> Result<f64, SceneError> {
    let v = node.f64()?;
    if v <= 0.0 {
        return Err(node.error(format!("{what} must be > 0, got {v}")));
    }
    Ok(v)
}

fn read_material(name: &str, t: &Table, base_dir: &Path) -> Result<Material, SceneError> {
    let m = Material {
        name: name.to_string(),
        color: opt(t, "color", color)?.unwrap_or(DVec3::ONE),
        kd: opt(t, "kd", |n| unit(n, "kd"))?.unwrap_or(1.0),
        ks: opt(t, "ks", |n| unit(n, "ks"))?.unwrap_or(0.0),
        p: opt(t, "p", |n| {
            let v = n.f64()?;
            if v < 0.0 {
                return Err(n.error("the Phong exponent p must be >= 0"));
            }
            Ok(v)
        })?
        .unwrap_or(1.0),
        ior: opt(t, "ior", |n| positive(n, "ior"))?,
        attenuation: opt(t, "attenuation", |n| positive(n, "attenuation"))?,
        absorption: opt(t, "absorption", |n| read_absorption(&n.table()?))?,
        abbe: opt(t, "abbe", |n| positive(n, "abbe"))?,
        texture: opt(t, "texture", |n| read_texture(&n.table()?, base_dir))?,
        caustics: opt(t, "caustics", |n| n.bool())?.unwrap_or(false),
    };
    if m.ior.is_none() {
        for key in ["absorption", "abbe"] {
            if let Some(n) = t.get(key) {
                return Err(n.error(format!(
                    "{key} needs ior: only a transparent body absorbs or disperses"
                )));
            }
        }
    }
    t.finish()?;
    Ok(m)
}

/// `absorption = { color = [r, g, b], distance = D }` (docs/model.md §5.10).
fn read_absorption(t: &Table) -> Result<Absorption, SceneError> {
    let cn = t.require("color")?;
    let color = vec3(&cn)?;
    if !(color.min_element() > 0.0 && color.max_element() <= 1.0) {
        return Err(cn.error(format!(
            "absorption colour components must be in (0, 1] (1 absorbs nothing; a small value such as 0.001 almost everything), got [{}, {}, {}]",
            color.x, color.y, color.z
        )));
    }
    let distance = positive(&t.require("distance")?, "distance")?;
    t.finish()?;
    Ok(Absorption { color, distance })
}

/// `[environment]`: `file` (Radiance .hdr or OpenEXR, equirectangular) or
/// `generate = "studio"`, with `rotate` (degrees about +z) and `intensity`
/// (docs/model.md §5.12).
fn read_environment(t: &Table, base_dir: &Path) -> Result<Environment, SceneError> {
    let (source, image) = match (t.get("file"), t.get("generate")) {
        (Some(f), None) => {
            let path = base_dir.join(f.str()?);
            let image = super::env_file::read_environment(&path).map_err(|e| f.error(e))?;
            (path, image)
        }
        (None, Some(g)) => {
            let name = g.str()?;
            if name != "studio" {
                let hint = suggest::did_you_mean(name, ["studio"]);
                return Err(g.error(format!(
                    "unknown generated environment \"{name}\" (expected studio){hint}"
                )));
            }
            let width = crate::r#gen::studio::DEFAULT_WIDTH;
            let image = super::EnvImage::studio(width, width / 2);
            (PathBuf::from("(generated studio)"), image)
        }
        (Some(f), Some(_)) => return Err(f.error("give either file or generate, not both")),
        (None, None) => {
            return Err(t.loc.error(
                "[environment] needs file = \"...\" (.hdr or .exr) or generate = \"studio\"",
            ));
        }
    };
    let rotate = opt(t, "rotate", |n| n.f64())?.unwrap_or(0.0);
    let intensity = match t.get("intensity") {
        Some(n) => {
            let v = n.f64()?;
            if !(v >= 0.0 && v.is_finite()) {
                return Err(n.error(format!("intensity must be >= 0, got {v}")));
            }
            v
        }
        None => 1.0,
    };
    t.finish()?;
    Ok(Environment {
        source,
        image: Arc::new(image),
        rotate,
        intensity,
    })
}

fn read_texture(t: &Table, base_dir: &Path) -> Result<Texture, SceneError> {
    let repeat = match t.get("repeat") {
        Some(n) => {
            let r = n.f64s::<2>()?;
            if r[0] <= 0.0 || r[1] <= 0.0 {
                return Err(n.error("repeat must be > 0"));
            }
            DVec2::from_array(r)
        }
        None => DVec2::ONE,
    };
    let texture = match (t.get("checker"), t.get("file")) {
        (Some(c), None) => {
            let items = c.array()?;
            if items.len() != 2 {
                return Err(c.error(format!("expected 2 colours, found {}", items.len())));
            }
            Texture::Checker {
                colors: [color(&items[0])?, color(&items[1])?],
                repeat,
            }
        }
        (None, Some(f)) => {
            let rel = PathBuf::from(f.str()?);
            let path = base_dir.join(&rel);
            let image = load_image(&path).map_err(|e| f.error(e))?;
            Texture::Image {
                path,
                image: Arc::new(image),
                repeat,
            }
        }
        (Some(c), Some(_)) => return Err(c.error("give either checker or file, not both")),
        (None, None) => {
            return Err(t
                .loc
                .error("a texture needs checker = [[..], [..]] or file = \"..\""));
        }
    };
    t.finish()?;
    Ok(texture)
}

pub(crate) fn z_range(t: &Table) -> Result<[f64; 2], SceneError> {
    match t.get("z_range") {
        Some(n) => {
            let r = n.f64s::<2>()?;
            if r[0] > r[1] {
                return Err(n.error(format!("zmin must be <= zmax, got [{}, {}]", r[0], r[1])));
            }
            Ok(r)
        }
        None => Ok([f64::NEG_INFINITY, f64::INFINITY]),
    }
}

pub(crate) fn axes(t: &Table) -> Result<DVec3, SceneError> {
    let n = t.require("axes")?;
    let a = vec3(&n)?;
    if a.min_element() <= 0.0 {
        return Err(n.error("semi-axes must be > 0"));
    }
    Ok(a)
}

/// What reading the objects carries from one to the next.
struct Reading<'a> {
    base_dir: &'a Path,
    warnings: &'a mut Vec<String>,
    /// Files read that no object records (a placed glTF file's buffers).
    inputs: &'a mut Vec<PathBuf>,
    /// Mesh triangles read so far (a file that objects share, once).
    triangles: usize,
    /// The mesh files read so far, each shared by the objects that use it.
    sources: Sources,
    /// The scene's materials, to which placed glTF files add theirs.
    materials: &'a mut Vec<Material>,
}

/// The placement keys every object takes (docs/model.md §3.9).
fn transform(t: &Table) -> Result<Transform, SceneError> {
    let scale = match t.get("scale") {
        Some(n) => {
            let s = if n.is_array() {
                vec3(&n)?
            } else {
                DVec3::splat(n.f64()?)
            };
            if s.min_element() <= 0.0 {
                return Err(n.error(
                    "scale must be > 0 (mirror an object with flip_normal and its vertices instead)",
                ));
            }
            s
        }
        None => DVec3::ONE,
    };
    let rotation = match t.get("rotate") {
        Some(n) => Transform::rotation_degrees(vec3(&n)?),
        None => DMat3::IDENTITY,
    };
    let translate = opt(t, "translate", vec3)?.unwrap_or(DVec3::ZERO);
    Ok(Transform {
        scale,
        rotation,
        translate,
    })
}

/// A clip range in the object's own frame as the shape stores it: a range
/// of `q.z` with `q = R^T p` (see [`Shape`]).
pub(crate) fn placed_z_range(z_range: [f64; 2], tf: &Transform) -> [f64; 2] {
    if tf.is_identity() {
        return z_range;
    }
    let shift = tf.rotation.transpose().mul_vec3(tf.translate).z;
    z_range.map(|z| tf.scale.z * z + shift)
}

/// A quad's two triangles: corner `c`, edges `u` and `v`, uv (0, 0) at the
/// corner, (1, 0) at `c + u`, (0, 1) at `c + v`; the outward normal is along
/// `u x v`.
fn quad(t: &Table) -> Result<[Shape; 2], SceneError> {
    let c = vec3(&t.require("corner")?)?;
    let u = vec3(&t.require("edge_u")?)?;
    let vn = t.require("edge_v")?;
    let v = vec3(&vn)?;
    let area = u.cross(v).length();
    if !area.is_finite() || area == 0.0 {
        return Err(vn.error("edge_u and edge_v must span an area (not parallel, not zero)"));
    }
    let (a, b, d) = (DVec2::ZERO, DVec2::ONE, DVec2::X);
    Ok([
        Shape::Triangle {
            vertices: [c, c + u, c + u + v],
            uv: [a, d, b],
        },
        Shape::Triangle {
            vertices: [c, c + u + v, c + v],
            uv: [a, b, DVec2::Y],
        },
    ])
}

fn read_object(
    t: &Table,
    lookup: &dyn Fn(&Node) -> Result<usize, SceneError>,
    transparent: &dyn Fn(&Node) -> Result<usize, SceneError>,
    reading: &mut Reading,
) -> Result<Vec<Object>, SceneError> {
    let type_node = t.require("type")?;
    let tf = transform(t)?;
    if type_node.str()? == "gltf" {
        return placed_gltf(t, &tf, lookup, transparent, reading);
    }
    let mut extra = None;
    // A kind that reads its own keys (crate::shape's registration table).
    let own = crate::shape::KINDS.iter().find_map(|r| match r.reader {
        Reader::Own(read) if Some(r.name) == type_node.str().ok() => Some(read),
        _ => None,
    });
    let shape = if let Some(read) = own {
        read(t, &tf)?
    } else {
        match type_node.str()? {
            "quad" => {
                let [first, second] = quad(t)?;
                extra = Some(second);
                first
            }
            "sphere" => crate::shape::quadric::read_sphere(t, &tf)?,
            "mesh" => mesh(t, &tf, reading)?,
            other => {
                let hint = suggest::did_you_mean(other, crate::shape::object_types());
                return Err(type_node.error(format!(
                    "unknown object type \"{other}\" (expected {}){hint}",
                    crate::shape::expected_types()
                )));
            }
        }
    };
    // Triangles are placed by moving their vertices.
    let place = |shape: Shape| -> Result<Shape, SceneError> {
        match shape {
            Shape::Triangle { vertices, uv } if !tf.is_identity() => {
                let v = vertices.map(|p| tf.point(p));
                let n = (v[1] - v[0]).cross(v[2] - v[0]).length();
                if !n.is_finite() || n == 0.0 {
                    return Err(type_node.error(
                        "the triangle has zero area (or overflows) after scale, rotate and translate",
                    ));
                }
                Ok(Shape::Triangle { vertices: v, uv })
            }
            other => Ok(other),
        }
    };
    let shape = place(shape)?;
    let extra = extra.map(place).transpose()?;
    let object = Object {
        shape,
        material: lookup(&t.require("material")?)?,
        outside: opt(t, "outside", |n| transparent(n))?,
        flip_normal: opt(t, "flip_normal", |n| n.bool())?.unwrap_or(false),
    };
    t.finish()?;
    let mut out = vec![object.clone()];
    if let Some(shape) = extra {
        out.push(Object { shape, ..object });
    }
    Ok(out)
}
