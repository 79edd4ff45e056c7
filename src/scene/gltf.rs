//! glTF 2.0 scenes (docs/model.md §10): a `.gltf` (external or base64
//! buffers and images) or `.glb` file read into a [`Scene`], or placed into a
//! TOML scene as objects. Meshes keep their node transforms, converted from
//! glTF's +Y up to vitrum's +Z up; materials, the camera and point lights
//! are mapped as §10 says; what vitrum does not model is named in one
//! warning per feature, and malformed input is refused with the file and
//! the glTF path (`meshes[2].primitives[0]`), never a panic.

mod data;
mod material;
mod mesh;
mod view;

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use ::gltf::mesh::Semantic;
use glam::{DMat3, DMat4, DQuat, DVec3};

use super::load::MAX_SCENE_BYTES;
use super::transform::Transform;
use super::{Encoding, Light, Material, Object, RenderSettings, Scene, SceneError};
use mesh::Builder;

/// The extensions vitrum reads; a file that requires any other is refused.
pub const SUPPORTED_EXTENSIONS: [&str; 6] = [
    "KHR_lights_punctual",
    "KHR_texture_transform",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_volume",
    "KHR_materials_dispersion",
];

/// Image width of a glTF scene (docs/model.md §10.5).
pub const GLTF_WIDTH: u32 = 800;

/// glTF's +Y up to vitrum's +Z up: `(x, y, z) -> (x, -z, y)`, a rotation
/// of +90 degrees about x.
pub const Y_UP_TO_Z_UP: DMat3 = DMat3::from_cols(DVec3::X, DVec3::Z, DVec3::NEG_Y);

/// Whether `path` names a glTF file (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// A number the glTF reader holds as f32, widened to the f64 of its
/// shortest decimal form, so that a file's `1.52` is vitrum's `1.52`.
pub(super) fn wide(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// A parsed, validated asset with its buffers.
pub(super) struct Asset {
    pub file: PathBuf,
    /// The folder relative URIs resolve against.
    pub base: PathBuf,
    pub doc: ::gltf::Document,
    pub buffers: Vec<Vec<u8>>,
    /// The files read: the asset and its buffer files (`Scene::inputs`).
    pub files: Vec<PathBuf>,
}

/// Warnings: lines as they come, and features vitrum does not model, one
/// line each however many places use them.
pub(super) struct Notes {
    prefix: String,
    lines: Vec<String>,
    /// (key, message, first place, places)
    features: Vec<(&'static str, String, String, usize)>,
}

impl Notes {
    fn new(file: &Path) -> Self {
        Self {
            prefix: file.display().to_string(),
            lines: Vec::new(),
            features: Vec::new(),
        }
    }

    /// A warning about the file.
    pub fn line(&mut self, s: String) {
        self.lines.push(format!("{}: {s}", self.prefix));
    }

    /// A feature used at `at`: one warning for all its uses.
    pub fn feature(&mut self, key: &'static str, at: &str, message: &str) {
        match self.features.iter_mut().find(|f| f.0 == key) {
            Some(f) => f.3 += 1,
            None => self
                .features
                .push((key, message.to_string(), at.to_string(), 1)),
        }
    }

    fn finish(mut self) -> Vec<String> {
        for (_, message, at, n) in std::mem::take(&mut self.features) {
            let more = match n {
                1 => String::new(),
                2 => " and 1 more".into(),
                n => format!(" and {} more", n - 1),
            };
            self.line(format!("{message} ({at}{more})"));
        }
        self.lines
    }
}

/// Names of indexed things for messages: `"a", "b" and 3 more`.
fn listed(names: &[String]) -> String {
    let shown: Vec<String> = names.iter().take(5).map(|n| format!("\"{n}\"")).collect();
    match names.len() {
        n if n > 5 => format!("{} and {} more", shown.join(", "), n - 5),
        _ => shown.join(", "),
    }
}

impl Asset {
    /// An error at a glTF path of this file.
    pub fn error(&self, path: &str, message: impl Into<String>) -> SceneError {
        whole(&self.file, path, message)
    }

    /// Reads, parses and validates the file and reads its buffers.
    fn open(path: &Path, notes: &mut Notes) -> Result<Asset, SceneError> {
        let bytes = data::read_file(path, "glTF file").map_err(|m| whole(path, "", m))?;
        Self::from_bytes(path, bytes, notes)
    }

    /// Parses and validates the bytes of the file `path` and reads its
    /// buffers (external ones relative to `path`'s folder).
    fn from_bytes(path: &Path, bytes: Vec<u8>, notes: &mut Notes) -> Result<Asset, SceneError> {
        let fail = |p: &str, m: String| whole(path, p, m);
        let glb = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        let c = data::container(bytes, glb).map_err(|m| fail("", m))?;
        if c.json.len() as u64 > MAX_SCENE_BYTES {
            return Err(fail(
                "",
                format!(
                    "the glTF JSON is {} bytes: at most {MAX_SCENE_BYTES} are read",
                    c.json.len()
                ),
            ));
        }
        let mut root: ::gltf::json::Root =
            ::gltf::json::deserialize::from_slice(&c.json).map_err(|e| SceneError {
                path: String::new(),
                line: (e.line() > 0).then_some(e.line()),
                message: format!("malformed glTF JSON: {e}"),
                file: Some(path.to_path_buf()),
            })?;
        if !root.asset.version.starts_with("2.") {
            return Err(fail(
                "asset.version",
                format!("glTF {}: only glTF 2.x is read", root.asset.version),
            ));
        }
        for (i, e) in root.extensions_required.iter().enumerate() {
            if !SUPPORTED_EXTENSIONS.contains(&e.as_str()) {
                return Err(fail(
                    &format!("extensionsRequired[{i}]"),
                    format!(
                        "the file requires the extension {e}, which vitrum does not support (it reads {})",
                        SUPPORTED_EXTENSIONS.join(", ")
                    ),
                ));
            }
        }
        for e in &root.extensions_used {
            if !SUPPORTED_EXTENSIONS.contains(&e.as_str()) {
                notes.line(format!("extension {e} is not supported: ignored"));
            }
        }
        // Checked here: the glTF crate's validation indexes POSITION's
        // accessor without a bounds check, and refuses required extensions
        // it has no types for (vitrum has read those above).
        for (i, m) in root.meshes.iter().enumerate() {
            for (j, p) in m.primitives.iter().enumerate() {
                let key = ::gltf::json::validation::Checked::Valid(Semantic::Positions);
                if let Some(k) = p.attributes.get(&key)
                    && k.value() >= root.accessors.len()
                {
                    return Err(fail(
                        &format!("meshes[{i}].primitives[{j}].attributes.POSITION"),
                        format!(
                            "accessor {} does not exist (the file has {})",
                            k.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
        // And these the crate's accessors unwrap without validating them.
        for (i, c) in root.cameras.iter().enumerate() {
            use ::gltf::json::camera::Type;
            use ::gltf::json::validation::Checked::Valid;
            let missing = match c.type_ {
                Valid(Type::Perspective) if c.perspective.is_none() => Some("perspective"),
                Valid(Type::Orthographic) if c.orthographic.is_none() => Some("orthographic"),
                _ => None,
            };
            if let Some(m) = missing {
                return Err(fail(
                    &format!("cameras[{i}]"),
                    format!("a camera of type {m} needs its \"{m}\" object"),
                ));
            }
        }
        for (i, im) in root.images.iter().enumerate() {
            let ok = match im.buffer_view {
                Some(_) => im.mime_type.is_some(),
                None => im.uri.is_some(),
            };
            if !ok {
                return Err(fail(
                    &format!("images[{i}]"),
                    "an image needs a uri, or a bufferView with a mimeType".into(),
                ));
            }
        }
        root.extensions_required.clear();
        let doc = ::gltf::Document::from_json(root).map_err(|e| match e {
            ::gltf::Error::Validation(list) => {
                let (p, err) = &list[0];
                let more = match list.len() {
                    1 => String::new(),
                    n => format!(" (and {} more problems)", n - 1),
                };
                fail(p.as_str(), format!("invalid glTF: {err}{more}"))
            }
            other => fail("", format!("invalid glTF: {other}")),
        })?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut bin = c.bin;
        let mut buffers = Vec::new();
        let mut files = vec![path.to_path_buf()];
        for b in doc.buffers() {
            let at = format!("buffers[{}]", b.index());
            let mut bytes = match b.source() {
                ::gltf::buffer::Source::Bin => bin.take().ok_or_else(|| {
                    fail(
                        &at,
                        "refers to the GLB's BIN chunk, which the file does not have (or another buffer took)".into(),
                    )
                })?,
                ::gltf::buffer::Source::Uri(uri) => match data::locate(uri, &base) {
                    Ok(data::Location::Inline(bytes)) => bytes,
                    Ok(data::Location::File(p)) => {
                        files.push(p.clone());
                        data::read_file(&p, "buffer file").map_err(|m| fail(&at, m))?
                    }
                    Err(m) => return Err(fail(&format!("{at}.uri"), m)),
                },
            };
            if bytes.len() < b.length() {
                return Err(fail(
                    &at,
                    format!(
                        "byteLength is {} but the data holds {} bytes",
                        b.length(),
                        bytes.len()
                    ),
                ));
            }
            bytes.truncate(b.length());
            buffers.push(bytes);
        }
        Ok(Asset {
            file: path.to_path_buf(),
            base,
            doc,
            buffers,
            files,
        })
    }

    /// Skins, animations and morph targets: one warning each, naming them.
    fn note_unsupported(&self, notes: &mut Notes) {
        let names = |it: &mut dyn Iterator<Item = (usize, Option<&str>)>, kind: &str| {
            it.map(|(i, n)| n.map_or(format!("{kind}[{i}]"), str::to_string))
                .collect::<Vec<_>>()
        };
        let skins = names(
            &mut self.doc.skins().map(|s| (s.index(), s.name())),
            "skins",
        );
        if !skins.is_empty() {
            notes.line(format!(
                "skins are not supported: {} ignored (skinned meshes are drawn unskinned)",
                listed(&skins)
            ));
        }
        let animations = names(
            &mut self.doc.animations().map(|s| (s.index(), s.name())),
            "animations",
        );
        if !animations.is_empty() {
            notes.line(format!(
                "animations are not supported: {} ignored (the scene is drawn at rest)",
                listed(&animations)
            ));
        }
        let morphed = names(
            &mut self
                .doc
                .meshes()
                .filter(|m| m.primitives().any(|p| p.morph_targets().len() > 0))
                .map(|m| (m.index(), m.name())),
            "meshes",
        );
        if !morphed.is_empty() {
            notes.line(format!(
                "morph targets are not supported: meshes {} are drawn in their base shape",
                listed(&morphed)
            ));
        }
    }

    /// The local transform of a node.
    fn local(&self, node: &::gltf::Node<'_>) -> Result<DMat4, SceneError> {
        let at = format!("nodes[{}]", node.index());
        let m = match node.transform() {
            ::gltf::scene::Transform::Matrix { matrix } => {
                DMat4::from_cols_array_2d(&matrix.map(|c| c.map(wide)))
            }
            ::gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = DQuat::from_array(rotation.map(wide));
                if q.length() == 0.0 || !q.is_finite() {
                    return Err(self.error(
                        &format!("{at}.rotation"),
                        "a zero quaternion is no rotation",
                    ));
                }
                let q = q.normalize();
                DMat4::from_scale_rotation_translation(
                    DVec3::from_array(scale.map(wide)),
                    q,
                    DVec3::from_array(translation.map(wide)),
                )
            }
        };
        if !m.is_finite() {
            return Err(self.error(&at, "the transform is not finite"));
        }
        Ok(m)
    }

    /// The nodes of the file's default scene (else scene 0; else every
    /// node without a parent), depth first in file order, each with its
    /// transform to vitrum's world (parents' transforms, then the axis
    /// change).
    fn walk(&self, notes: &mut Notes) -> Result<Vec<(usize, DMat4)>, SceneError> {
        let roots: Vec<usize> = match self
            .doc
            .default_scene()
            .or_else(|| self.doc.scenes().next())
        {
            Some(s) => s.nodes().map(|n| n.index()).collect(),
            None => {
                let mut child = vec![false; self.doc.nodes().len()];
                for n in self.doc.nodes() {
                    for c in n.children() {
                        child[c.index()] = true;
                    }
                }
                if !child.is_empty() {
                    notes.line("the file has no scene: every root node is drawn".into());
                }
                (0..child.len()).filter(|&i| !child[i]).collect()
            }
        };
        let nodes: Vec<::gltf::Node<'_>> = self.doc.nodes().collect();
        let axes = DMat4::from_mat3(Y_UP_TO_Z_UP);
        let mut seen = vec![false; nodes.len()];
        let mut out = Vec::new();
        // An explicit stack: a chain of nodes as deep as the file is long
        // must not overflow the call stack.
        let mut stack: Vec<(usize, DMat4)> = roots.iter().rev().map(|&i| (i, axes)).collect();
        while let Some((i, parent)) = stack.pop() {
            if std::mem::replace(&mut seen[i], true) {
                return Err(self.error(
                    &format!("nodes[{i}]"),
                    "the node is reached twice: glTF nodes form trees (one parent each, no cycles)",
                ));
            }
            let world = parent * self.local(&nodes[i])?;
            out.push((i, world));
            for c in nodes[i].children().collect::<Vec<_>>().iter().rev() {
                stack.push((c.index(), world));
            }
        }
        Ok(out)
    }
}

/// A whole-file error (or one at `path` in it).
fn whole(file: &Path, path: &str, message: impl Into<String>) -> SceneError {
    SceneError {
        path: path.to_string(),
        line: None,
        message: message.into(),
        file: Some(file.to_path_buf()),
    }
}

/// Loads a glTF 2.0 file (`.gltf` or `.glb`) as a scene (docs/model.md
/// §10): its default scene (else scene 0), the first perspective camera in
/// node order or the one named `camera`, its point lights, 800 pixels wide
/// and sRGB-encoded.
pub fn load_gltf(path: &Path, camera_name: Option<&str>) -> Result<Scene, SceneError> {
    let mut notes = Notes::new(path);
    let a = Asset::open(path, &mut notes)?;
    scene_of(a, camera_name, notes)
}

impl Scene {
    /// A glTF scene from the bytes of the file `path` (`.glb` or `.gltf`),
    /// as [`load_gltf`] reads the file: the same checks and errors, naming
    /// `path`; external buffers and images are read from its folder.
    pub fn from_gltf_bytes(
        path: &Path,
        bytes: Vec<u8>,
        camera_name: Option<&str>,
    ) -> Result<Scene, SceneError> {
        let mut notes = Notes::new(path);
        let a = Asset::from_bytes(path, bytes, &mut notes)?;
        scene_of(a, camera_name, notes)
    }
}

/// The scene of an opened asset (see [`load_gltf`]).
fn scene_of(a: Asset, camera_name: Option<&str>, mut notes: Notes) -> Result<Scene, SceneError> {
    a.note_unsupported(&mut notes);
    let nodes = a.walk(&mut notes)?;
    let mut materials = Vec::new();
    let mut b = Builder {
        a: &a,
        tf: Transform::default(),
        prefix: String::new(),
        materials: material::Materials::default(),
        triangles: 0,
        reported: HashSet::new(),
        shared: HashMap::new(),
    };
    let mut objects = b.objects(&nodes, &mut materials, &mut notes)?;
    super::load::unshare(&mut objects);
    let box_ = mesh::bounds(&objects).unwrap_or((-DVec3::ONE, DVec3::ONE));
    let mut lights = view::lights(&a, &nodes, (box_.0 + box_.1) / 2.0, &mut notes)?;
    let (camera, aspect) = view::camera(&a, &nodes, camera_name, box_, &mut notes)?;
    if lights.is_empty() {
        // As glTF viewers do: a file without lights is not rendered black.
        notes.line(
            "the file has no point light: a white headlight of intensity 1 sits at the camera"
                .into(),
        );
        lights.push(Light {
            position: camera.eye,
            intensity: DVec3::ONE,
        });
    }
    let height = view::image_height(aspect);
    let render = RenderSettings {
        width: GLTF_WIDTH,
        height,
        encoding: Encoding::Srgb,
        ..RenderSettings::default()
    };
    let mut scene = Scene {
        ambient: DVec3::ZERO,
        background: DVec3::ZERO,
        render,
        camera,
        lights,
        materials,
        object_sources: (0..objects.len()).collect(),
        objects,
        warnings: notes.finish(),
        animation: None,
        environment: None,
        inputs: a.files.clone(),
    };
    scene
        .warnings
        .extend(super::coplanar::coplanar_warnings(&scene));
    Ok(scene)
}

/// A glTF file's meshes as objects of a TOML scene (`type = "gltf"`): the
/// file's materials are appended to `materials` as `FILE#NAME` (an equal
/// material already there is shared), its node transforms are composed
/// with `tf` (applied after the axis change), its warnings are appended to
/// `warnings`. The file's cameras and lights are not used.
pub fn place_gltf(
    path: &Path,
    tf: &Transform,
    materials: &mut Vec<Material>,
    warnings: &mut Vec<String>,
) -> Result<Vec<Object>, SceneError> {
    place_gltf_reading(path, tf, materials, warnings, &mut Vec::new())
}

/// [`place_gltf`], adding the files it reads (the asset and its buffer
/// files) to `inputs` (`Scene::inputs`).
pub(crate) fn place_gltf_reading(
    path: &Path,
    tf: &Transform,
    materials: &mut Vec<Material>,
    warnings: &mut Vec<String>,
    inputs: &mut Vec<PathBuf>,
) -> Result<Vec<Object>, SceneError> {
    let mut notes = Notes::new(path);
    let a = Asset::open(path, &mut notes)?;
    inputs.extend(a.files.iter().cloned());
    a.note_unsupported(&mut notes);
    let nodes = a.walk(&mut notes)?;
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    if nodes
        .iter()
        .any(|&(i, _)| all[i].camera().is_some() || all[i].light().is_some())
    {
        notes.line("a placed glTF file's cameras and lights are not used".into());
    }
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut b = Builder {
        a: &a,
        tf: *tf,
        prefix: format!("{name}#"),
        materials: material::Materials::default(),
        triangles: 0,
        reported: HashSet::new(),
        shared: HashMap::new(),
    };
    let mut objects = b.objects(&nodes, materials, &mut notes)?;
    super::load::unshare(&mut objects);
    warnings.extend(notes.finish());
    Ok(objects)
}
