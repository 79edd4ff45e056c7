//! The objects whose triangles the loader counts (`Reader::Loader`): a mesh
//! read from a file or made by the generator, and a placed glTF file. The
//! scene's meshes together hold at most [`MAX_MESH_TRIANGLES`].

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;

use super::{MAX_MESH_TRIANGLES, Reading, opt};
use crate::scene::mesh_file::{angle_weighted_normals, read_mesh};
use crate::scene::reader::{Node, Table};
use crate::scene::suggest;
use crate::scene::transform::Transform;
use crate::scene::{Mesh, MeshData, Object, Placement, SceneError, Shape, edge_report};

/// A mesh made by `vitrum gen`'s generator instead of read from a file:
/// `generate = "SHAPE"` with `triangles = N` (default 20000): the model
/// and the triangles asked for.
fn generated(t: &Table, g: &Node) -> Result<(crate::r#gen::Model, usize), SceneError> {
    let name = g.str()?;
    let shape = crate::r#gen::Model::parse(name).ok_or_else(|| {
        let names = crate::r#gen::Model::ALL.map(|s| s.name());
        let hint = suggest::did_you_mean(name, names.iter().copied());
        g.error(format!(
            "unknown generated mesh \"{name}\" (expected {}){hint}",
            names.join(", ")
        ))
    })?;
    let min = crate::r#gen::min_triangles(shape);
    let triangles = match t.get("triangles") {
        Some(n) => {
            let v = n.u64()?;
            if v < min as u64 || v > MAX_MESH_TRIANGLES as u64 {
                return Err(n.error(format!(
                    "triangles must be in {min}..={MAX_MESH_TRIANGLES} for {name}, got {v}"
                )));
            }
            v as usize
        }
        None => 20000.max(min),
    };
    Ok((shape, triangles))
}

/// The generator's mesh, as a file's data.
fn generate(shape: crate::r#gen::Model, triangles: usize) -> MeshData {
    let mesh = crate::r#gen::generate(shape, triangles);
    MeshData {
        report: edge_report(&mesh.positions, &mesh.triangles),
        positions: mesh.positions,
        normals: None,
        triangles: mesh.triangles,
    }
}

/// What makes two mesh objects share their data: the file (or the
/// generated model and its triangle count) and `smooth`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(super) struct SourceKey {
    file: PathBuf,
    generated: Option<usize>,
    smooth: bool,
}

/// A mesh file as read once for every object that uses it: in its own
/// frame, with its normals there when it is smooth.
pub(super) struct Source {
    mesh: Arc<Mesh>,
    /// Whether the normals are the file's (else angle-weighted).
    file_normals: bool,
}

/// The mesh files read so far.
pub(super) type Sources = HashMap<SourceKey, Source>;

/// A mesh object: the file read (once for every object that uses it), its
/// vertices placed, degenerate faces dropped, and normals for smooth
/// shading. The object is an instance of the file's mesh when its placed
/// triangles are all kept; [`unshare`] turns an instance that no other
/// object shares into a plain mesh.
pub(super) fn mesh(t: &Table, tf: &Transform, reading: &mut Reading) -> Result<Shape, SceneError> {
    let smooth = opt(t, "smooth", |n| n.bool())?.unwrap_or(false);
    let (file_node, key, data) = match (t.get("file"), t.get("generate")) {
        (Some(f), None) => {
            let path = reading.base_dir.join(f.str()?);
            let file = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
            let key = SourceKey {
                file,
                generated: None,
                smooth,
            };
            let data = if reading.sources.contains_key(&key) {
                None
            } else {
                Some((
                    path.clone(),
                    read_mesh(&path).map_err(|e| f.error(e.to_string()))?,
                ))
            };
            (f, key, data)
        }
        (None, Some(g)) => {
            let (shape, triangles) = generated(t, &g)?;
            let path = PathBuf::from(format!("(generated {})", shape.name()));
            let key = SourceKey {
                file: path.clone(),
                generated: Some(triangles),
                smooth,
            };
            let data = if reading.sources.contains_key(&key) {
                None
            } else {
                Some((path, generate(shape, triangles)))
            };
            (g, key, data)
        }
        (Some(f), Some(_)) => return Err(f.error("give either file or generate, not both")),
        (None, None) => {
            return Err(t.loc.error(
                "a mesh needs file = \"...\" (OBJ or PLY) or generate = \"wineglass\" (see vitrum gen)",
            ));
        }
    };
    if let Some((path, data)) = data {
        let triangles = data.triangles.len();
        reading.count_triangles(triangles, &file_node)?;
        if triangles > 0
            && let Some(w) = data.report.warning(&path)
        {
            reading.warnings.push(w);
        }
        let file_normals = data.normals.is_some();
        let normals = smooth.then(|| match data.normals {
            Some(ns) => ns,
            None => angle_weighted_normals(&data.positions, &data.triangles),
        });
        let source = Source {
            mesh: Arc::new(Mesh {
                file: path,
                positions: data.positions,
                normals,
                triangles: data.triangles,
                uvs: None,
            }),
            file_normals,
        };
        reading.sources.insert(key.clone(), source);
    }
    let source = &reading.sources[&key];
    let (local, file_normals) = (source.mesh.clone(), source.file_normals);
    let path = &local.file;
    let positions: Vec<DVec3> = local.positions.iter().map(|&p| tf.point(p)).collect();
    if let Some(bad) = positions.iter().position(|p| !p.is_finite()) {
        return Err(file_node.error(format!(
            "{}: vertex {} is not finite after scale, rotate and translate",
            path.display(),
            bad + 1
        )));
    }
    // A transform can only shrink an area to zero by underflow or rounding;
    // check again.
    let kept = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a).length();
        n.is_finite() && n > 0.0
    };
    if !local.triangles.is_empty() && local.triangles.iter().all(kept) {
        let (lo, hi) = positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        return Ok(Shape::Instance {
            mesh: local,
            place: Arc::new(Placement {
                tf: *tf,
                node: None,
                lo,
                hi,
            }),
        });
    }
    // Some faces are lost in this placement: a copy of its own.
    let triangles: Vec<[u32; 3]> = local.triangles.iter().copied().filter(kept).collect();
    if triangles.is_empty() {
        return Err(file_node.error(format!("{}: no faces left to render", path.display())));
    }
    let report = crate::scene::MeshReport {
        degenerate_dropped: local.triangles.len() - triangles.len(),
        ..crate::scene::MeshReport::default()
    };
    if let Some(w) = report.warning(path) {
        reading.warnings.push(w);
    }
    reading.count_triangles(triangles.len(), &file_node)?;
    let normals = match (&local.normals, file_normals) {
        (Some(ns), true) => Some(ns.iter().map(|&n| tf.normal(n)).collect()),
        (Some(_), false) => Some(
            angle_weighted_normals(&local.positions, &triangles)
                .into_iter()
                .map(|n| tf.normal(n))
                .collect(),
        ),
        (None, _) => None,
    };
    Ok(Shape::Mesh {
        mesh: Arc::new(Mesh {
            file: path.clone(),
            positions,
            normals,
            triangles,
            uvs: None,
        }),
    })
}

/// The same mesh in world coordinates: what an instance that no other
/// object shares becomes, computed exactly as the instance's triangles are.
fn placed_copy(mesh: &Mesh, place: &Placement) -> Mesh {
    Mesh {
        file: mesh.file.clone(),
        positions: mesh.positions.iter().map(|&p| place.point(p)).collect(),
        normals: mesh.normals.as_ref().map(|ns| {
            (0..ns.len() as u32)
                .map(|i| place.normal(mesh, i))
                .collect()
        }),
        triangles: mesh.triangles.clone(),
        uvs: mesh.uvs.clone(),
    }
}

/// Turns each instance whose mesh no other object uses into a plain mesh
/// (one copy, in world coordinates: the BVH over it is the flat one).
pub(crate) fn unshare(objects: &mut [Object]) {
    let mut uses: HashMap<*const Mesh, usize> = HashMap::new();
    for o in objects.iter() {
        if let Shape::Instance { mesh, .. } = &o.shape {
            *uses.entry(Arc::as_ptr(mesh)).or_default() += 1;
        }
    }
    for o in objects.iter_mut() {
        if let Shape::Instance { mesh, place } = &o.shape
            && uses[&Arc::as_ptr(mesh)] == 1
        {
            o.shape = Shape::Mesh {
                mesh: Arc::new(placed_copy(mesh, place)),
            };
        }
    }
}

impl Reading<'_> {
    /// Counts `n` more stored mesh triangles (0: checks the count so far),
    /// refusing at `node` a scene whose meshes then hold more than
    /// [`MAX_MESH_TRIANGLES`].
    fn count_triangles(&mut self, n: usize, node: &Node) -> Result<(), SceneError> {
        self.triangles += n;
        if self.triangles > MAX_MESH_TRIANGLES {
            return Err(node.error(format!(
                "the scene's meshes hold {} triangles: at most {MAX_MESH_TRIANGLES} are supported",
                self.triangles
            )));
        }
        Ok(())
    }
}

/// A glTF file placed as an object (`type = "gltf"`, docs/model.md §10):
/// its meshes with their node transforms, then the object's own `scale`,
/// `rotate` and `translate`; its materials, unless `material` names one
/// for all of them; `outside` for all of them.
pub(super) fn placed_gltf(
    t: &Table,
    tf: &Transform,
    lookup: &dyn Fn(&Node) -> Result<usize, SceneError>,
    transparent: &dyn Fn(&Node) -> Result<usize, SceneError>,
    reading: &mut Reading,
) -> Result<Vec<Object>, SceneError> {
    let f = t.require("file")?;
    let path = reading.base_dir.join(f.str()?);
    let material = opt(t, "material", |n| lookup(n))?;
    let outside = opt(t, "outside", |n| transparent(n))?;
    let before = reading.materials.len();
    let mut objects = crate::scene::gltf::place_gltf_reading(
        &path,
        tf,
        reading.materials,
        reading.warnings,
        reading.inputs,
    )
    .map_err(|e| f.error(e.to_string()))?;
    if material.is_some() {
        // The file's own materials are not used: drop the ones it added.
        reading.materials.truncate(before);
    }
    let mut counted = std::collections::HashSet::new();
    for o in &mut objects {
        if let Some(m) = material {
            o.material = m;
        }
        o.outside = outside;
        match &o.shape {
            Shape::Mesh { mesh } => reading.triangles += mesh.triangles.len(),
            // A primitive that several nodes draw is stored once.
            Shape::Instance { mesh, .. } if counted.insert(Arc::as_ptr(mesh)) => {
                reading.triangles += mesh.triangles.len()
            }
            _ => {}
        }
    }
    reading.count_triangles(0, &f)?;
    t.finish()?;
    Ok(objects)
}
