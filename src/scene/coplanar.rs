//! The load-time check for flat faces of different objects that lie in one
//! plane and overlap (a glass standing on the table it shares a plane with):
//! their hits coincide, and the nearest search decides them by the tie rule
//! of docs/model.md §3.11. The check names each such pair once, so that a
//! user who did not mean the contact can lift one of them.

use std::collections::HashMap;

use glam::{DVec2, DVec3};

use super::{Object, Scene, Shape};

/// At most this many flat faces are checked; a larger scene skips the check
/// (its memory would grow with the faces, and a large mesh is rarely flat).
pub const MAX_CHECKED_FACES: usize = 1 << 21;

/// At most this many pairs are named; more are counted.
const MAX_NAMED_PAIRS: usize = 8;

/// Planes within this relative distance (of the scene's size), and normals
/// within this angle (in radians), count as one.
const PLANE_TOLERANCE: f64 = 1e-9;

/// The sides of the polygon a disk is checked as.
const DISK_SIDES: usize = 16;

/// One flat face: its object, its vertices and its plane.
struct Face {
    object: usize,
    points: Vec<DVec3>,
    normal: DVec3,
}

/// The warnings for pairs of objects whose flat faces are coplanar and
/// overlap, one line per pair.
pub fn coplanar_warnings(scene: &Scene) -> Vec<String> {
    let faces = match flat_faces(&scene.objects) {
        Some(f) => f,
        None => return Vec::new(),
    };
    if faces.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = faces.iter().flat_map(|f| f.points.iter()).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (hi - lo).max_element().max(f64::MIN_POSITIVE);
    let cell = size * PLANE_TOLERANCE;
    // Faces by their plane, rounded: a normal turned to point its largest
    // component up, and its offset from the origin.
    let mut planes: HashMap<[i64; 4], Vec<usize>> = HashMap::new();
    for (k, f) in faces.iter().enumerate() {
        let d = f.normal.dot(f.points[0]);
        let key = [
            (f.normal.x / PLANE_TOLERANCE).round() as i64,
            (f.normal.y / PLANE_TOLERANCE).round() as i64,
            (f.normal.z / PLANE_TOLERANCE).round() as i64,
            (d / cell).round() as i64,
        ];
        planes.entry(key).or_default().push(k);
    }
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for members in planes.values() {
        let first = faces[members[0]].object;
        if members.iter().all(|&k| faces[k].object == first) {
            continue;
        }
        overlapping_pairs(&faces, members, cell, &mut pairs);
    }
    pairs.sort_unstable();
    pairs.dedup();
    let name = |i: usize| {
        let entry = scene.object_sources.get(i).copied().unwrap_or(i);
        match &scene.objects[i].shape {
            Shape::Mesh { mesh } => format!(
                "objects[{entry}] ({})",
                mesh.file.file_name().map_or_else(
                    || mesh.file.display().to_string(),
                    |n| n.to_string_lossy().into_owned()
                )
            ),
            _ => format!("objects[{entry}]"),
        }
    };
    let mut lines: Vec<String> = pairs
        .iter()
        .take(MAX_NAMED_PAIRS)
        .map(|&(a, b)| {
            format!(
                "{} and {} have overlapping faces in one plane: where they coincide a ray \
                 meets the opaque one, or else the first listed (docs/model.md §3.11); \
                 move one off the plane if they should not touch",
                name(a),
                name(b)
            )
        })
        .collect();
    if pairs.len() > MAX_NAMED_PAIRS {
        lines.push(format!(
            "{} more pairs of objects have overlapping faces in one plane",
            pairs.len() - MAX_NAMED_PAIRS
        ));
    }
    lines
}

/// Every flat face of the objects (triangles, mesh triangles, disks as
/// polygons), or `None` when there are more than [`MAX_CHECKED_FACES`].
fn flat_faces(objects: &[Object]) -> Option<Vec<Face>> {
    let count: usize = objects
        .iter()
        .map(|o| match &o.shape {
            Shape::Triangle { .. } | Shape::Disk { .. } => 1,
            Shape::Mesh { mesh } => mesh.triangles.len(),
            _ => 0,
        })
        .sum();
    if count > MAX_CHECKED_FACES {
        return None;
    }
    let mut faces = Vec::with_capacity(count);
    let mut push = |object: usize, points: Vec<DVec3>| {
        let n = (points[1] - points[0]).cross(points[2] - points[0]);
        let Some(n) = n.try_normalize() else { return };
        // One sign per plane: the largest component positive.
        let a = n.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            n.x
        } else if a.y >= a.z {
            n.y
        } else {
            n.z
        };
        let normal = if axis < 0.0 { -n } else { n };
        faces.push(Face {
            object,
            points,
            normal,
        });
    };
    for (i, o) in objects.iter().enumerate() {
        match &o.shape {
            Shape::Triangle { vertices, .. } => push(i, vertices.to_vec()),
            Shape::Mesh { mesh } => {
                for k in 0..mesh.triangles.len() {
                    push(i, mesh.vertices(k).to_vec());
                }
            }
            Shape::Disk {
                center,
                radius,
                rotation,
                ..
            } => {
                let points = (0..DISK_SIDES)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / DISK_SIDES as f64;
                        *center + *rotation * DVec3::new(radius * a.cos(), radius * a.sin(), 0.0)
                    })
                    .collect();
                push(i, points);
            }
            _ => {}
        }
    }
    Some(faces)
}

/// Adds the pairs of objects (lower index first) with overlapping faces among
/// `members`, faces of one plane: a sweep along the plane's first axis, then
/// a separating-axis test of each pair of convex polygons that overlap on it.
fn overlapping_pairs(faces: &[Face], members: &[usize], cell: f64, pairs: &mut Vec<(usize, usize)>) {
    let n = faces[members[0]].normal;
    // Project onto the plane by dropping the normal's largest axis.
    let drop = if n.x.abs() >= n.y.abs() && n.x.abs() >= n.z.abs() {
        0
    } else if n.y.abs() >= n.z.abs() {
        1
    } else {
        2
    };
    let flat = |p: DVec3| match drop {
        0 => DVec2::new(p.y, p.z),
        1 => DVec2::new(p.z, p.x),
        _ => DVec2::new(p.x, p.y),
    };
    let mut polys: Vec<(f64, f64, usize, Vec<DVec2>)> = members
        .iter()
        .map(|&k| {
            let pts: Vec<DVec2> = faces[k].points.iter().map(|&p| flat(p)).collect();
            let lo = pts.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
            (lo, hi, faces[k].object, pts)
        })
        .collect();
    polys.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut known: std::collections::HashSet<(usize, usize)> = Default::default();
    for i in 0..polys.len() {
        let (_, hi, a, ref pa) = polys[i];
        for (lo_b, _, b, pb) in &polys[i + 1..] {
            if *lo_b >= hi - cell {
                break;
            }
            if a == *b {
                continue;
            }
            let pair = (a.min(*b), a.max(*b));
            if known.contains(&pair) {
                continue;
            }
            if overlap(pa, pb, cell) {
                known.insert(pair);
                pairs.push(pair);
            }
        }
    }
}

/// Whether two convex polygons share an area wider than `cell` (touching
/// along an edge or at a vertex does not count): no edge normal of either
/// separates them.
fn overlap(a: &[DVec2], b: &[DVec2], cell: f64) -> bool {
    for poly in [a, b] {
        for k in 0..poly.len() {
            let e = poly[(k + 1) % poly.len()] - poly[k];
            let axis = DVec2::new(-e.y, e.x);
            let Some(axis) = axis.try_normalize() else {
                continue;
            };
            let span = |p: &[DVec2]| {
                p.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                    let s = axis.dot(*q);
                    (lo.min(s), hi.max(s))
                })
            };
            let (lo_a, hi_a) = span(a);
            let (lo_b, hi_b) = span(b);
            if hi_a <= lo_b + cell || hi_b <= lo_a + cell {
                return false;
            }
        }
    }
    true
}
