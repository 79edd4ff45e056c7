//! The load-time check for flat faces of different objects that lie in one
//! plane and overlap (a glass standing on the table it shares a plane with):
//! their hits coincide, and the nearest search decides them by the tie rule
//! of docs/model.md §3.11. The check names each such pair once, so that a
//! user who did not mean the contact can lift one of them.

use glam::{DVec2, DVec3};

use super::{Object, Scene, Shape};

/// At most this many flat faces are checked; a larger scene skips the check
/// (its memory would grow with the faces, and a large mesh is rarely flat).
pub const MAX_CHECKED_FACES: usize = 1 << 21;

/// Up to this many flat objects, a face is keyed only if it meets another
/// object's box.
const MAX_BOXED_OBJECTS: usize = 64;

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
    let objects = &scene.objects;
    let count: usize = objects.iter().map(flat_face_count).sum();
    if count == 0 || count > MAX_CHECKED_FACES {
        return Vec::new();
    }
    // Each flat object's box; fewer than two such objects cannot overlap.
    let boxes = object_boxes(objects);
    if boxes.len() < 2 {
        return Vec::new();
    }
    let (lo, hi) = boxes.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.1), hi.max(b.2)),
    );
    let size = (hi - lo).max_element().max(f64::MIN_POSITIVE);
    let cell = size * PLANE_TOLERANCE;
    // Every face's plane, rounded (a normal turned to point its largest
    // component up, and its offset from the origin), sorted so that the
    // faces of one plane are neighbours; only planes that hold faces of two
    // objects are looked at further.
    // Only a face that meets another flat object's box can overlap one of
    // its faces (a mesh alone in a scene is not keyed at all). With many
    // objects the boxes are not consulted: a face then meets them all.
    let others = |object: usize, p: &[DVec3]| {
        if boxes.len() > MAX_BOXED_OBJECTS {
            return true;
        }
        let (lo, hi) = points_box(p);
        boxes.iter().any(|&(k, b_lo, b_hi)| {
            k != object && lo.cmple(b_hi + cell).all() && hi.cmpge(b_lo - cell).all()
        })
    };
    let mut keyed: Vec<([i64; 4], u32, u32)> = Vec::new();
    for_each_face(objects, &mut |object, face, p| {
        if !others(object, p) {
            return;
        }
        if let Some(n) = plane_normal(p) {
            let d = n.dot(p[0]);
            let key = [
                (n.x / PLANE_TOLERANCE).round() as i64,
                (n.y / PLANE_TOLERANCE).round() as i64,
                (n.z / PLANE_TOLERANCE).round() as i64,
                (d / cell).round() as i64,
            ];
            keyed.push((key, object as u32, face as u32));
        }
    });
    keyed.sort_unstable();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for group in keyed.chunk_by(|a, b| a.0 == b.0) {
        if group.iter().all(|g| g.1 == group[0].1) {
            continue;
        }
        let faces: Vec<Face> = group
            .iter()
            .map(|&(_, object, face)| {
                let points = face_points(&objects[object as usize], face as usize);
                let normal = plane_normal(&points).expect("a face with a plane");
                Face {
                    object: object as usize,
                    points,
                    normal,
                }
            })
            .collect();
        let members: Vec<usize> = (0..faces.len()).collect();
        overlapping_pairs(&faces, &members, cell, &mut pairs);
    }
    pairs.sort_unstable();
    pairs.dedup();
    let name = |i: usize| {
        let entry = scene.object_sources.get(i).copied().unwrap_or(i);
        match &scene.objects[i].shape {
            Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => format!(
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

/// The objects with flat faces, each with the box of those faces.
fn object_boxes(objects: &[Object]) -> Vec<(usize, DVec3, DVec3)> {
    let mut boxes: Vec<(usize, DVec3, DVec3)> = Vec::new();
    for_each_face(objects, &mut |object, _, p| {
        let (lo, hi) = points_box(p);
        match boxes.last_mut() {
            Some((k, b_lo, b_hi)) if *k == object => {
                *b_lo = b_lo.min(lo);
                *b_hi = b_hi.max(hi);
            }
            _ => boxes.push((object, lo, hi)),
        }
    });
    boxes
}

/// The box of a face's corners.
fn points_box(p: &[DVec3]) -> (DVec3, DVec3) {
    p.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), q| (lo.min(*q), hi.max(*q)),
    )
}

/// How many flat faces an object has: a triangle or a disk one, a mesh one
/// per triangle, a quadric none.
fn flat_face_count(o: &Object) -> usize {
    match &o.shape {
        Shape::Triangle { .. } | Shape::Disk { .. } => 1,
        Shape::Mesh { mesh } | Shape::Instance { mesh, .. } => mesh.triangles.len(),
        _ => 0,
    }
}

/// Calls `f(object, face, points)` for every flat face.
fn for_each_face(objects: &[Object], f: &mut impl FnMut(usize, usize, &[DVec3])) {
    for (i, o) in objects.iter().enumerate() {
        match &o.shape {
            Shape::Mesh { mesh } => {
                for k in 0..mesh.triangles.len() {
                    f(i, k, &mesh.vertices(k));
                }
            }
            Shape::Instance { mesh, place } => {
                for k in 0..mesh.triangles.len() {
                    f(i, k, &place.vertices(mesh, k));
                }
            }
            Shape::Triangle { .. } | Shape::Disk { .. } => f(i, 0, &face_points(o, 0)),
            _ => {}
        }
    }
}

/// The corners of an object's flat face: a triangle's, a mesh triangle's, or
/// the polygon a disk is checked as.
fn face_points(o: &Object, face: usize) -> Vec<DVec3> {
    match &o.shape {
        Shape::Triangle { vertices, .. } => vertices.to_vec(),
        Shape::Mesh { mesh } => mesh.vertices(face).to_vec(),
        Shape::Instance { mesh, place } => place.vertices(mesh, face).to_vec(),
        Shape::Disk {
            center,
            radius,
            rotation,
            ..
        } => (0..DISK_SIDES)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / DISK_SIDES as f64;
                *center + *rotation * DVec3::new(radius * a.cos(), radius * a.sin(), 0.0)
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// A face's unit normal, turned so that its largest component is positive
/// (one sign per plane); `None` for a degenerate face.
fn plane_normal(p: &[DVec3]) -> Option<DVec3> {
    let n = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize()?;
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        n.x
    } else if a.y >= a.z {
        n.y
    } else {
        n.z
    };
    Some(if axis < 0.0 { -n } else { n })
}

/// Adds the pairs of objects (lower index first) with overlapping faces among
/// `members`, faces of one plane: a sweep along the plane's first axis, then
/// a separating-axis test of each pair of convex polygons that overlap on it.
fn overlapping_pairs(
    faces: &[Face],
    members: &[usize],
    cell: f64,
    pairs: &mut Vec<(usize, usize)>,
) {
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
                p.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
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
