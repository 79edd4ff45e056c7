//! glTF primitives as vitrum mesh objects (docs/model.md §10.7): the
//! attributes read with their types checked, placed by the node's world
//! transform (winding turned round under a mirror), zero-area triangles
//! dropped and counted.

use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;

use ::gltf::mesh::{Mode, Semantic};
use glam::{DMat3, DMat4, DVec2, DVec3};

use super::{Asset, Notes, data, material};
use crate::scene::load::{MAX_MESH_TRIANGLES, MAX_OBJECTS};
use crate::scene::mesh_file::{MeshReport, angle_weighted_normals, edge_report};
use crate::scene::transform::Transform;
use crate::scene::{Material, Mesh, Object, Placement, SceneError, Shape};

/// Turns the meshes of the walked nodes into objects.
pub(super) struct Builder<'a> {
    pub a: &'a Asset,
    pub tf: Transform,
    pub prefix: String,
    pub materials: material::Materials,
    pub triangles: usize,
    /// Primitives already reported (a mesh drawn by several nodes is
    /// reported once).
    pub reported: HashSet<(usize, usize)>,
    /// Each primitive drawn so far, in its own frame, by (mesh, primitive,
    /// mirrored): what the nodes that draw it share (docs/model.md §3.10,
    /// "Instances").
    pub shared: HashMap<(usize, usize, bool), Arc<Mesh>>,
}

impl Builder<'_> {
    /// Counts `n` more stored triangles, refusing at `at` a file whose
    /// meshes then hold more than [`MAX_MESH_TRIANGLES`].
    fn count_triangles(&mut self, n: usize, at: &str) -> Result<(), SceneError> {
        self.triangles += n;
        if self.triangles > MAX_MESH_TRIANGLES {
            return Err(self.a.error(
                at,
                format!(
                    "the file's meshes hold {} triangles: at most {MAX_MESH_TRIANGLES} are supported",
                    self.triangles
                ),
            ));
        }
        Ok(())
    }

    pub fn objects(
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
                            format!(
                                "at most {MAX_OBJECTS} objects (primitives drawn) are supported"
                            ),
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
        let ok = matches!(
            (n, acc.dimensions(), acc.data_type(), acc.normalized()),
            (3, Dimensions::Vec3, DataType::F32, false)
                | (2, Dimensions::Vec2, DataType::F32, false)
                | (2, Dimensions::Vec2, DataType::U8 | DataType::U16, true)
        );
        if !ok {
            return Err(self.a.error(
                &path,
                format!(
                    "accessors[{}] is {:?} of {:?}{}: {name} must be {}",
                    acc.index(),
                    acc.dimensions(),
                    acc.data_type(),
                    if acc.normalized() {
                        " (normalized)"
                    } else {
                        ""
                    },
                    if n == 3 {
                        "VEC3 of FLOAT"
                    } else {
                        "VEC2 of FLOAT or normalized UNSIGNED_BYTE / UNSIGNED_SHORT"
                    }
                ),
            ));
        }
        data::read(&acc, &self.a.buffers).map(Some).map_err(|e| {
            self.a
                .error(&path, format!("accessors[{}]: {e}", acc.index()))
        })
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
        // The triangles the primitive will add, from the accessors' counts,
        // checked before any of their data is read or allocated.
        let corners = match (prim.indices(), prim.get(&Semantic::Positions)) {
            (Some(acc), _) | (None, Some(acc)) => acc.count(),
            (None, None) => 0,
        };
        // A primitive drawn again by another node is stored once.
        let seen = self
            .shared
            .keys()
            .any(|k| (k.0, k.1) == (mesh.index(), prim.index()));
        let total = self
            .triangles
            .saturating_add(if seen { 0 } else { corners / 3 });
        if total > MAX_MESH_TRIANGLES {
            return Err(a.error(
                &at,
                format!(
                    "the file's meshes hold at least {total} triangles: at most {MAX_MESH_TRIANGLES} are supported"
                ),
            ));
        }
        let (material, set) = self
            .materials
            .get(a, &prim.material(), &self.prefix, out, notes)?;
        let raw = self
            .attribute(prim, &at, Semantic::Positions, "POSITION", 3)?
            .ok_or_else(|| a.error(&at, "the primitive has no POSITION"))?;
        let count = raw.len() / 3;
        let normals = self.attribute(prim, &at, Semantic::Normals, "NORMAL", 3)?;
        let uvs = match set.map(|t| t.set) {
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
                    || !matches!(
                        acc.data_type(),
                        DataType::U8 | DataType::U16 | DataType::U32
                    )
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
                        format!("index {k} is {}, out of range for {count} vertices", v[k]),
                    ));
                }
                v.into_iter().map(|i| i as u32).collect()
            }
            None => (0..count as u32).collect(),
        };
        if !indices.len().is_multiple_of(3) {
            return Err(a.error(
                &at,
                format!(
                    "{} vertices (indexed or not) do not make whole triangles",
                    indices.len()
                ),
            ));
        }
        self.count_triangles(if seen { 0 } else { indices.len() / 3 }, &at)?;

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
        let triangles = kept_triangles(&indices, mirrored, &positions);
        let glass = out[material].ior.is_some();
        let first = self.reported.insert((mesh.index(), prim.index()));
        // Openness matters only where rays travel inside: glass.
        let mut report = if glass {
            edge_report(&positions, &triangles)
        } else {
            MeshReport::default()
        };
        report.degenerate_dropped = before - triangles.len();
        if first && let Some(w) = report.warning(Path::new(&format!("{}#{at}", a.file.display()))) {
            notes.lines.push(w);
        }
        if triangles.is_empty() {
            return Ok(None);
        }
        let file_normals = normals.clone();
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
        let transform = set.map_or(material::UvTransform::IDENTITY, |t| t.transform);
        let uvs = uvs.map(|uv| {
            uv.chunks_exact(2)
                .map(|c| {
                    let [u, v] = transform.apply([c[0], c[1]]);
                    // vitrum's v points up the image, glTF's down (docs/model.md §8.7).
                    DVec2::new(u, 1.0 - v)
                })
                .collect()
        });
        let copy = Mesh {
            file: a.file.clone(),
            positions,
            normals,
            triangles,
            uvs,
        };
        // The primitive in its own frame, with the triangles and normals a
        // copy placed here has when nothing is lost in the placing (its
        // file normals valid there, no face zero-area only there): then
        // this node's object is an instance of it.
        let key = (mesh.index(), prim.index(), mirrored);
        let local = self.shared.entry(key).or_insert_with(|| {
            let positions: Vec<DVec3> = raw
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0], c[1], c[2]))
                .collect();
            let triangles = kept_triangles(&indices, mirrored, &positions);
            Arc::new(Mesh {
                file: a.file.clone(),
                normals: file_normals.as_ref().map(|n| {
                    n.chunks_exact(3)
                        .map(|c| DVec3::new(c[0], c[1], c[2]))
                        .collect()
                }),
                positions,
                triangles,
                uvs: copy.uvs.clone(),
            })
        });
        let place = Placement {
            tf: self.tf,
            node: Some((world, m3.inverse().transpose())),
            lo: DVec3::ZERO,
            hi: DVec3::ZERO,
        };
        let shareable = local.triangles == copy.triangles
            && local.normals.is_some() == copy.normals.is_some()
            && copy.normals.as_ref().is_none_or(|ns| {
                (0..ns.len() as u32).all(|i| place.normal(local, i) == ns[i as usize])
            });
        let shape = if shareable {
            let (lo, hi) = copy
                .positions
                .iter()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
                    (lo.min(p), hi.max(p))
                });
            Shape::Instance {
                mesh: local.clone(),
                place: Arc::new(Placement { lo, hi, ..place }),
            }
        } else {
            if seen {
                // A copy of its own counts again.
                self.count_triangles(copy.triangles.len(), &at)?;
            }
            Shape::Mesh {
                mesh: Arc::new(copy),
            }
        };
        Ok(Some(Object {
            shape,
            material,
            outside: None,
            flip_normal: false,
        }))
    }
}

/// The triangles of `indices` over `positions`, zero-area ones (a repeated
/// index, a cross product of length 0 or not finite) dropped. A transform
/// with a negative determinant (`mirrored`) mirrors the mesh: the winding
/// turns round to keep outward normals outward.
fn kept_triangles(indices: &[u32], mirrored: bool, positions: &[DVec3]) -> Vec<[u32; 3]> {
    indices
        .chunks_exact(3)
        .map(|t| {
            if mirrored {
                [t[0], t[2], t[1]]
            } else {
                [t[0], t[1], t[2]]
            }
        })
        .filter(|&[i, j, k]| {
            let [p, q, r] = [i, j, k].map(|v| positions[v as usize]);
            let n = (q - p).cross(r - p).length();
            i != j && j != k && i != k && n.is_finite() && n > 0.0
        })
        .collect()
}

/// The box around every vertex of the objects' meshes.
pub(super) fn bounds(objects: &[Object]) -> Option<(DVec3, DVec3)> {
    let (lo, hi) = objects
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), o| {
            let (l, h) = o.shape.bounds();
            (lo.min(l), hi.max(h))
        });
    (lo.cmple(hi).all()).then_some((lo, hi))
}
