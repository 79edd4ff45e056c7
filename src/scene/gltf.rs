//! glTF 2.0 scenes (docs/model.md §10): a `.gltf` (external or base64
//! buffers and images) or `.glb` file read into a [`Scene`], or placed into a
//! TOML scene as objects. Meshes keep their node transforms, converted from
//! glTF's +Y up to vitrum's +Z up; materials, the camera and point lights
//! are mapped as §10 says; what vitrum does not model is named in one
//! warning per feature, and malformed input is refused with the file and
//! the glTF path (`meshes[2].primitives[0]`), never a panic.

mod data;
mod material;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ::gltf::mesh::{Mode, Semantic};
use glam::{DMat3, DMat4, DQuat, DVec2, DVec3};

use super::load::{MAX_LIGHTS, MAX_MESH_TRIANGLES, MAX_OBJECTS, MAX_SCENE_BYTES, MAX_SIZE};
use super::mesh_file::{MeshReport, angle_weighted_normals, edge_report};
use super::transform::Transform;
use super::{
    Camera, Encoding, Light, Material, Mesh, Object, RenderSettings, Scene, SceneError, Shape,
};

/// The extensions vitrum reads; a file that requires any other is refused.
pub const SUPPORTED_EXTENSIONS: [&str; 5] = [
    "KHR_lights_punctual",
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
        let fail = |p: &str, m: String| whole(path, p, m);
        let bytes = data::read_file(path, "glTF file").map_err(|m| fail("", m))?;
        let c = data::container(bytes).map_err(|m| fail("", m))?;
        if c.json.len() as u64 > MAX_SCENE_BYTES {
            return Err(fail(
                "",
                format!(
                    "the glTF JSON is {} bytes: at most {MAX_SCENE_BYTES} are read",
                    c.json.len()
                ),
            ));
        }
        let mut root: ::gltf::json::Root = ::gltf::json::deserialize::from_slice(&c.json)
            .map_err(|e| SceneError {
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
                if !(q.length() > 0.0) {
                    return Err(self.error(&format!("{at}.rotation"), "a zero quaternion is no rotation"));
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
        let roots: Vec<usize> = match self.doc.default_scene().or_else(|| self.doc.scenes().next())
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

/// Turns the meshes of the walked nodes into objects.
struct Builder<'a> {
    a: &'a Asset,
    tf: Transform,
    prefix: String,
    materials: material::Materials,
    triangles: usize,
    /// Primitives already reported (a mesh drawn by several nodes is
    /// reported once).
    reported: HashSet<(usize, usize)>,
}

impl Builder<'_> {
    fn objects(
        &mut self,
        nodes: &[(usize, DMat4)],
        out: &mut Vec<Material>,
        notes: &mut Notes,
    ) -> Result<Vec<Object>, SceneError> {
        let mut objects = Vec::new();
        let all: Vec<::gltf::Node<'_>> = self.a.doc.nodes().collect();
        for &(i, world) in nodes {
            let Some(mesh) = all[i].mesh() else {
                continue;
            };
            for prim in mesh.primitives() {
                if let Some(o) = self.primitive(&mesh, &prim, world, out, notes)? {
                    if objects.len() == MAX_OBJECTS {
                        return Err(self.a.error(
                            "",
                            format!("at most {MAX_OBJECTS} objects (primitives drawn) are supported"),
                        ));
                    }
                    objects.push(o);
                }
            }
        }
        Ok(objects)
    }

    /// Reads an attribute accessor of `n` components per vertex, its type
    /// checked against what the glTF specification allows for it.
    fn attribute(
        &self,
        prim: &::gltf::Primitive<'_>,
        at: &str,
        semantic: Semantic,
        name: &str,
        n: usize,
    ) -> Result<Option<Vec<f64>>, SceneError> {
        use ::gltf::accessor::{DataType, Dimensions};
        let Some(acc) = prim.get(&semantic) else {
            return Ok(None);
        };
        let path = format!("{at}.attributes.{name}");
        let ok = match (n, acc.dimensions(), acc.data_type(), acc.normalized()) {
            (3, Dimensions::Vec3, DataType::F32, false) => true,
            (2, Dimensions::Vec2, DataType::F32, false) => true,
            (2, Dimensions::Vec2, DataType::U8 | DataType::U16, true) => true,
            _ => false,
        };
        if !ok {
            return Err(self.a.error(
                &path,
                format!(
                    "accessors[{}] is {:?} of {:?}{}: {name} must be {}",
                    acc.index(),
                    acc.dimensions(),
                    acc.data_type(),
                    if acc.normalized() { " (normalized)" } else { "" },
                    if n == 3 {
                        "VEC3 of FLOAT"
                    } else {
                        "VEC2 of FLOAT or normalized UNSIGNED_BYTE / UNSIGNED_SHORT"
                    }
                ),
            ));
        }
        data::read(&acc, &self.a.buffers)
            .map(Some)
            .map_err(|e| self.a.error(&path, format!("accessors[{}]: {e}", acc.index())))
    }

    fn primitive(
        &mut self,
        mesh: &::gltf::Mesh<'_>,
        prim: &::gltf::Primitive<'_>,
        world: DMat4,
        out: &mut Vec<Material>,
        notes: &mut Notes,
    ) -> Result<Option<Object>, SceneError> {
        let a = self.a;
        let at = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        if prim.mode() != Mode::Triangles {
            notes.feature(
                "mode",
                &at,
                "primitives of mode POINTS, LINES, LINE_LOOP, LINE_STRIP, TRIANGLE_STRIP and TRIANGLE_FAN are not supported: skipped",
            );
            return Ok(None);
        }
        let (material, set) =
            self.materials
                .get(a, &prim.material(), &self.prefix, out, notes)?;
        let raw = self
            .attribute(prim, &at, Semantic::Positions, "POSITION", 3)?
            .ok_or_else(|| a.error(&at, "the primitive has no POSITION"))?;
        let count = raw.len() / 3;
        let normals = self.attribute(prim, &at, Semantic::Normals, "NORMAL", 3)?;
        let uvs = match set {
            Some(s) => {
                let name = format!("TEXCOORD_{s}");
                let uv = self.attribute(prim, &at, Semantic::TexCoords(s), &name, 2)?;
                if uv.is_none() {
                    notes.feature(
                        "no texcoord",
                        &at,
                        "a textured primitive has no texture coordinates: its triangles' barycentrics are used",
                    );
                }
                uv
            }
            None => None,
        };
        for (name, v, per) in [("NORMAL", &normals, 3), ("TEXCOORD", &uvs, 2)] {
            if let Some(v) = v
                && v.len() / per != count
            {
                return Err(a.error(
                    &format!("{at}.attributes"),
                    format!(
                        "{name} has {} elements, POSITION {count}: they must match",
                        v.len() / per
                    ),
                ));
            }
        }
        if prim.get(&Semantic::Colors(0)).is_some() {
            notes.feature(
                "vertex colours",
                &at,
                "vertex colours (COLOR_0) are not supported: ignored",
            );
        }
        let indices: Vec<u32> = match prim.indices() {
            Some(acc) => {
                use ::gltf::accessor::{DataType, Dimensions};
                let path = format!("{at}.indices");
                if acc.dimensions() != Dimensions::Scalar
                    || !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                {
                    return Err(a.error(
                        &path,
                        format!(
                            "accessors[{}] must be SCALAR of an unsigned integer type",
                            acc.index()
                        ),
                    ));
                }
                let v = data::read(&acc, &a.buffers)
                    .map_err(|e| a.error(&path, format!("accessors[{}]: {e}", acc.index())))?;
                if let Some(k) = v.iter().position(|&i| i as usize >= count) {
                    return Err(a.error(
                        &path,
                        format!(
                            "index {k} is {}, out of range for {count} vertices",
                            v[k]
                        ),
                    ));
                }
                v.into_iter().map(|i| i as u32).collect()
            }
            None => (0..count as u32).collect(),
        };
        if indices.len() % 3 != 0 {
            return Err(a.error(
                &at,
                format!(
                    "{} vertices (indexed or not) do not make whole triangles",
                    indices.len()
                ),
            ));
        }
        self.triangles += indices.len() / 3;
        if self.triangles > MAX_MESH_TRIANGLES {
            return Err(a.error(
                &at,
                format!(
                    "the file's meshes hold {} triangles (each node drawing a mesh counts): at most {MAX_MESH_TRIANGLES} are supported",
                    self.triangles
                ),
            ));
        }

        let m3 = DMat3::from_mat4(world);
        let mirrored = m3.determinant() * self.tf.scale.element_product() < 0.0;
        let positions: Vec<DVec3> = raw
            .chunks_exact(3)
            .map(|c| {
                self.tf
                    .point(world.transform_point3(DVec3::new(c[0], c[1], c[2])))
            })
            .collect();
        if let Some(k) = positions.iter().position(|p| !p.is_finite()) {
            return Err(a.error(
                &format!("{at}.attributes.POSITION"),
                format!("vertex {k} is not finite (in the file or after the node transforms)"),
            ));
        }
        let before = indices.len() / 3;
        let triangles: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            // A transform with a negative determinant mirrors the mesh: the
            // winding turns round to keep outward normals outward.
            .map(|t| if mirrored { [t[0], t[2], t[1]] } else { [t[0], t[1], t[2]] })
            .filter(|&[i, j, k]| {
                let [p, q, r] = [i, j, k].map(|v| positions[v as usize]);
                let n = (q - p).cross(r - p).length();
                i != j && j != k && i != k && n.is_finite() && n > 0.0
            })
            .collect();
        let glass = out[material].ior.is_some();
        let first = self.reported.insert((mesh.index(), prim.index()));
        // Openness matters only where rays travel inside: glass.
        let mut report = if glass {
            edge_report(&positions, &triangles)
        } else {
            MeshReport::default()
        };
        report.degenerate_dropped = before - triangles.len();
        if first
            && let Some(w) = report.warning(Path::new(&format!("{}#{at}", a.file.display())))
        {
            notes.lines.push(w);
        }
        if triangles.is_empty() {
            return Ok(None);
        }
        let normals = match normals {
            Some(n) => {
                let inv_t = m3.inverse().transpose();
                let ns: Vec<DVec3> = n
                    .chunks_exact(3)
                    .map(|c| {
                        let n = inv_t.mul_vec3(DVec3::new(c[0], c[1], c[2]));
                        self.tf.normal(n).normalize_or_zero()
                    })
                    .collect();
                if ns.iter().all(|n| n.is_finite() && *n != DVec3::ZERO) {
                    Some(ns)
                } else {
                    notes.feature(
                        "bad normals",
                        &at,
                        "NORMAL holds zero or non-finite normals: angle-weighted normals are used instead",
                    );
                    Some(angle_weighted_normals(&positions, &triangles))
                }
            }
            None => None,
        };
        let uvs = uvs.map(|uv| {
            uv.chunks_exact(2)
                // vitrum's v points up the image, glTF's down (docs/model.md §8.7).
                .map(|c| DVec2::new(c[0], 1.0 - c[1]))
                .collect()
        });
        Ok(Some(Object {
            shape: Shape::Mesh {
                mesh: Arc::new(Mesh {
                    file: a.file.clone(),
                    positions,
                    normals,
                    triangles,
                    uvs,
                }),
            },
            material,
            outside: None,
            flip_normal: false,
        }))
    }
}

/// The box around every vertex of the objects' meshes.
fn bounds(objects: &[Object]) -> Option<(DVec3, DVec3)> {
    let (lo, hi) = objects.iter().fold(
        (DVec3::INFINITY, DVec3::NEG_INFINITY),
        |(lo, hi), o| {
            let (l, h) = o.shape.bounds();
            (lo.min(l), hi.max(h))
        },
    );
    (lo.cmple(hi).all()).then_some((lo, hi))
}

/// A node's camera: its index and, for a perspective one, its `yfov` and
/// `aspectRatio`.
type Lens = (usize, Option<(f32, Option<f32>)>);

fn lens(node: &::gltf::Node<'_>) -> Option<Lens> {
    use ::gltf::camera::Projection;
    let c = node.camera()?;
    let p = match c.projection() {
        Projection::Perspective(p) => Some((p.yfov(), p.aspect_ratio())),
        Projection::Orthographic(_) => None,
    };
    Some((c.index(), p))
}

/// The camera: the one named, else the first perspective camera in node
/// order, else one framing the box from the front (docs/model.md §10.4),
/// with its aspect ratio when the file gives one.
fn camera(
    a: &Asset,
    nodes: &[(usize, DMat4)],
    want: Option<&str>,
    box_: (DVec3, DVec3),
    notes: &mut Notes,
) -> Result<(Camera, Option<f64>), SceneError> {
    let labels: Vec<String> = a
        .doc
        .cameras()
        .map(|c| c.name().map_or(format!("cameras[{}]", c.index()), str::to_string))
        .collect();
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    let chosen = match want {
        Some(w) => {
            let Some(c) = labels.iter().position(|l| l == w) else {
                let known = if labels.is_empty() {
                    "the file has no cameras".to_string()
                } else {
                    format!("its cameras are {}", listed(&labels))
                };
                let hint = super::suggest::did_you_mean(w, labels.iter().map(String::as_str));
                return Err(a.error("", format!("no camera \"{w}\": {known}{hint}")));
            };
            let at = format!("cameras[{c}]");
            let (i, m, l) = nodes
                .iter()
                .find_map(|&(i, m)| lens(&all[i]).filter(|l| l.0 == c).map(|l| (i, m, l)))
                .ok_or_else(|| {
                    a.error(&at, format!("camera \"{w}\" is not placed by any node of the scene"))
                })?;
            let p = l.1.ok_or_else(|| {
                a.error(
                    &at,
                    format!("camera \"{w}\" is orthographic: vitrum's camera is a pinhole (perspective)"),
                )
            })?;
            Some((i, m, c, p))
        }
        None => {
            let mut first = None;
            for &(i, m) in nodes {
                match lens(&all[i]) {
                    Some((c, Some(p))) => {
                        first = Some((i, m, c, p));
                        break;
                    }
                    Some((_, None)) => notes.feature(
                        "orthographic",
                        &format!("nodes[{i}]"),
                        "orthographic cameras are not supported: skipped",
                    ),
                    None => {}
                }
            }
            first
        }
    };
    let (lo, hi) = box_;
    let centre = (lo + hi) / 2.0;
    let Some((i, m, c, (yfov, aspect))) = chosen else {
        // Framing the box's bounding sphere in a vertical field of 40 degrees.
        let fov: f64 = 40.0;
        let radius = ((hi - lo).length() / 2.0).max(f64::MIN_POSITIVE.sqrt());
        let distance = radius / (fov / 2.0).to_radians().sin();
        let eye = centre - DVec3::new(0.0, distance, 0.0);
        notes.line(
            "the file has no perspective camera: one looks at the scene's box from the front (-y), fov 40".into(),
        );
        let cam = Camera::look_at(eye, centre, DVec3::Z, fov)
            .ok_or_else(|| a.error("", "cannot frame the scene's box"))?;
        return Ok((cam, None));
    };
    let at = format!("cameras[{c}].perspective");
    let fov = wide(yfov).to_degrees();
    if !(fov > 0.0 && fov < 180.0) {
        return Err(a.error(
            &format!("{at}.yfov"),
            format!("must be in (0, pi), got {}", wide(yfov)),
        ));
    }
    let aspect = aspect.map(wide);
    if let Some(r) = aspect
        && !(r > 0.0 && r.is_finite())
    {
        return Err(a.error(&format!("{at}.aspectRatio"), format!("must be > 0, got {r}")));
    }
    // The camera looks along its local -z with +y up (glTF 2.0, 3.10.1).
    let eye = m.transform_point3(DVec3::ZERO);
    let m3 = DMat3::from_mat4(m);
    let bad = || {
        a.error(
            &format!("nodes[{i}]"),
            "the camera node's transform leaves no view direction and up",
        )
    };
    let forward = m3.mul_vec3(DVec3::NEG_Z).try_normalize().ok_or_else(bad)?;
    let up = m3.mul_vec3(DVec3::Y);
    let reach = (centre - eye).length();
    let reach = if reach > 0.0 && reach.is_finite() { reach } else { 1.0 };
    let cam = Camera::look_at(eye, eye + reach * forward, up, fov).ok_or_else(bad)?;
    Ok((cam, aspect))
}

/// KHR_lights_punctual point lights (docs/model.md §10.6): intensity
/// `color * I / (pi d^2)`, `d` the distance to the centre of the scene's box.
fn lights(
    a: &Asset,
    nodes: &[(usize, DMat4)],
    centre: DVec3,
    notes: &mut Notes,
) -> Result<Vec<Light>, SceneError> {
    use ::gltf::khr_lights_punctual::Kind;
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    let mut out = Vec::new();
    for &(i, m) in nodes {
        let Some(l) = all[i].light() else {
            continue;
        };
        let label = match l.name() {
            Some(n) => format!("light \"{n}\" (KHR_lights_punctual lights[{}])", l.index()),
            None => format!("KHR_lights_punctual lights[{}]", l.index()),
        };
        let kind = match l.kind() {
            Kind::Point => None,
            Kind::Spot { .. } => Some("spot"),
            Kind::Directional => Some("directional"),
        };
        if let Some(k) = kind {
            notes.line(format!("{label} is a {k} light: only point lights are supported, skipped"));
            continue;
        }
        let at = format!("extensions.KHR_lights_punctual.lights[{}]", l.index());
        let color = DVec3::from_array(l.color().map(wide));
        let intensity = wide(l.intensity());
        if !(color.is_finite() && color.min_element() >= 0.0) {
            return Err(a.error(&format!("{at}.color"), "colour components must be finite and >= 0"));
        }
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(a.error(&format!("{at}.intensity"), format!("must be >= 0, got {intensity}")));
        }
        let position = m.transform_point3(DVec3::ZERO);
        let d = (position - centre).length().max(1e-3);
        if out.len() == MAX_LIGHTS {
            return Err(a.error("", format!("at most {MAX_LIGHTS} lights are supported")));
        }
        out.push(Light {
            position,
            intensity: color * intensity / (std::f64::consts::PI * d * d),
        });
    }
    Ok(out)
}

/// Loads a glTF 2.0 file (`.gltf` or `.glb`) as a scene (docs/model.md
/// §10): its default scene (else scene 0), the first perspective camera in
/// node order or the one named `camera`, its point lights, 800 pixels wide
/// and sRGB-encoded.
pub fn load_gltf(path: &Path, camera_name: Option<&str>) -> Result<Scene, SceneError> {
    let mut notes = Notes::new(path);
    let a = Asset::open(path, &mut notes)?;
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
    };
    let objects = b.objects(&nodes, &mut materials, &mut notes)?;
    let box_ = bounds(&objects).unwrap_or((-DVec3::ONE, DVec3::ONE));
    let lights = lights(&a, &nodes, (box_.0 + box_.1) / 2.0, &mut notes)?;
    let (camera, aspect) = camera(&a, &nodes, camera_name, box_, &mut notes)?;
    let height = match aspect {
        Some(r) => (f64::from(GLTF_WIDTH) / r).round().clamp(1.0, f64::from(MAX_SIZE)) as u32,
        None => GLTF_WIDTH * 3 / 4,
    };
    let render = RenderSettings {
        width: GLTF_WIDTH,
        height,
        encoding: Encoding::Srgb,
        ..RenderSettings::default()
    };
    Ok(Scene {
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
    })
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
    let mut notes = Notes::new(path);
    let a = Asset::open(path, &mut notes)?;
    a.note_unsupported(&mut notes);
    let nodes = a.walk(&mut notes)?;
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    if nodes
        .iter()
        .any(|&(i, _)| all[i].camera().is_some() || all[i].light().is_some())
    {
        notes.line("a placed glTF file's cameras and lights are not used".into());
    }
    let name = path
        .file_name()
        .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let mut b = Builder {
        a: &a,
        tf: *tf,
        prefix: format!("{name}#"),
        materials: material::Materials::default(),
        triangles: 0,
        reported: HashSet::new(),
    };
    let objects = b.objects(&nodes, materials, &mut notes)?;
    warnings.extend(notes.finish());
    Ok(objects)
}
