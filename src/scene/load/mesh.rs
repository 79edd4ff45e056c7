//! The objects whose triangles the loader counts (`Reader::Loader`): a mesh
//! read from a file or made by the generator, and a placed glTF file. The
//! scene's meshes together hold at most [`MAX_MESH_TRIANGLES`].

use std::path::PathBuf;

use glam::DVec3;

use super::{MAX_MESH_TRIANGLES, Reading, opt};
use crate::scene::mesh_file::{angle_weighted_normals, read_mesh};
use crate::scene::reader::{Node, Table};
use crate::scene::suggest;
use crate::scene::transform::Transform;
use crate::scene::{Mesh, MeshData, Object, SceneError, Shape, edge_report};

/// A mesh made by `vitrum gen`'s generator instead of read from a file:
/// `generate = "SHAPE"` with `triangles = N` (default 20000).
fn generated(t: &Table, g: &Node) -> Result<(PathBuf, MeshData), SceneError> {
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
    let mesh = crate::r#gen::generate(shape, triangles);
    let data = MeshData {
        report: edge_report(&mesh.positions, &mesh.triangles),
        positions: mesh.positions,
        normals: None,
        triangles: mesh.triangles,
    };
    Ok((PathBuf::from(format!("(generated {name})")), data))
}

/// A mesh object: the file read, transformed to world coordinates,
/// degenerate faces dropped, and normals for smooth shading.
pub(super) fn mesh(t: &Table, tf: &Transform, reading: &mut Reading) -> Result<Shape, SceneError> {
    let (file_node, path, data) = match (t.get("file"), t.get("generate")) {
        (Some(f), None) => {
            let path = reading.base_dir.join(f.str()?);
            let data = read_mesh(&path).map_err(|e| f.error(e.to_string()))?;
            (f, path, data)
        }
        (None, Some(g)) => {
            let (path, data) = generated(t, &g)?;
            (g, path, data)
        }
        (Some(f), Some(_)) => return Err(f.error("give either file or generate, not both")),
        (None, None) => {
            return Err(t.loc.error(
                "a mesh needs file = \"...\" (OBJ or PLY) or generate = \"wineglass\" (see vitrum gen)",
            ));
        }
    };
    let smooth = opt(t, "smooth", |n| n.bool())?.unwrap_or(false);
    reading.triangles += data.triangles.len();
    if reading.triangles > MAX_MESH_TRIANGLES {
        return Err(file_node.error(format!(
            "the scene's meshes hold {} triangles: at most {MAX_MESH_TRIANGLES} are supported",
            reading.triangles
        )));
    }
    let positions: Vec<DVec3> = data.positions.iter().map(|&p| tf.point(p)).collect();
    if let Some(bad) = positions.iter().position(|p| !p.is_finite()) {
        return Err(file_node.error(format!(
            "{}: vertex {} is not finite after scale, rotate and translate",
            path.display(),
            bad + 1
        )));
    }
    // A transform can only shrink an area to zero by underflow; check again.
    let before = data.triangles.len();
    let triangles: Vec<[u32; 3]> = data
        .triangles
        .into_iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let n = (b - a).cross(c - a).length();
            n.is_finite() && n > 0.0
        })
        .collect();
    let mut report = data.report;
    report.degenerate_dropped += before - triangles.len();
    if triangles.is_empty() {
        return Err(file_node.error(format!("{}: no faces left to render", path.display())));
    }
    if let Some(w) = report.warning(&path) {
        reading.warnings.push(w);
    }
    let normals = smooth.then(|| match data.normals {
        Some(ns) => ns.iter().map(|&n| tf.normal(n)).collect(),
        None => angle_weighted_normals(&positions, &triangles),
    });
    Ok(Shape::Mesh {
        mesh: std::sync::Arc::new(Mesh {
            file: path,
            positions,
            normals,
            triangles,
            uvs: None,
        }),
    })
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
    for o in &mut objects {
        if let Some(m) = material {
            o.material = m;
        }
        o.outside = outside;
        if let Shape::Mesh { mesh } = &o.shape {
            reading.triangles += mesh.triangles.len();
        }
    }
    if reading.triangles > MAX_MESH_TRIANGLES {
        return Err(f.error(format!(
            "the scene's meshes hold {} triangles: at most {MAX_MESH_TRIANGLES} are supported",
            reading.triangles
        )));
    }
    t.finish()?;
    Ok(objects)
}
