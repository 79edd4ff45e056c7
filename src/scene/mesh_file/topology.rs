//! What a mesh's triangles say about it as a solid: degenerate faces, the
//! edge analysis behind [`MeshReport`] (open, non-manifold and
//! inconsistently wound edges, with vertices at one position welded), and
//! angle-weighted vertex normals.

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;

use super::plural;

/// What the edges of a mesh say about it as a solid.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MeshReport {
    pub degenerate_dropped: usize,
    /// Edges used by one triangle only.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges whose two triangles run them in the same direction.
    pub inconsistent_edges: usize,
}

impl MeshReport {
    /// No boundary, non-manifold or inconsistently wound edges: the edge
    /// conditions for a closed solid whose faces agree on which side is
    /// inside (self-intersection is not checked).
    pub fn is_closed_solid(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0 && self.inconsistent_edges == 0
    }

    /// One warning line for the file, or None when the mesh is a closed,
    /// consistently wound solid and nothing was dropped, e.g. "glass.obj:
    /// open mesh (12 boundary edges), 3 zero-area faces dropped: it is
    /// rendered as surfaces, not a closed solid".
    pub fn warning(&self, file: &Path) -> Option<String> {
        let mut parts = Vec::new();
        if self.boundary_edges > 0 {
            let n = plural(self.boundary_edges, "boundary edge", "boundary edges");
            parts.push(format!("open mesh ({n})"));
        }
        if self.non_manifold_edges > 0 {
            let n = plural(self.non_manifold_edges, "edge", "edges");
            parts.push(format!("{n} shared by more than two faces"));
        }
        if self.inconsistent_edges > 0 {
            let n = plural(self.inconsistent_edges, "edge", "edges");
            parts.push(format!(
                "inconsistent winding ({n} run the same way by both faces)"
            ));
        }
        if self.degenerate_dropped > 0 {
            let n = plural(self.degenerate_dropped, "zero-area face", "zero-area faces");
            parts.push(format!("{n} dropped"));
        }
        if parts.is_empty() {
            return None;
        }
        let mut line = format!("{}: {}", file.display(), parts.join(", "));
        if !self.is_closed_solid() {
            line.push_str(": it is rendered as surfaces, not a closed solid");
        }
        Some(line)
    }
}

/// A repeated index, or a cross product of length zero in f64 (or not a
/// number, which only overflow gives: such a triangle cannot be hit either).
pub(super) fn is_degenerate(positions: &[DVec3], [a, b, c]: [u32; 3]) -> bool {
    if a == b || b == c || a == c {
        return true;
    }
    let [pa, pb, pc] = [a, b, c].map(|i| positions[i as usize]);
    let area = (pb - pa).cross(pc - pa).length();
    area == 0.0 || area.is_nan()
}

/// Canonical ids that weld vertices at exactly the same position: each
/// position maps to the first index that has it. OBJ read with one index
/// per vertex repeats a position that has two normals or texture
/// coordinates, and those copies are still one point of the surface.
fn weld(positions: &[DVec3]) -> Vec<u32> {
    let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(positions.len());
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // Adding zero turns -0.0 into 0.0, which compares equal.
            let key = (*p + DVec3::ZERO).to_array().map(f64::to_bits);
            // Triangles index with u32, so no referenced position lies past
            // u32::MAX; a truncated id of an unreferenced one is never read.
            *first.entry(key).or_insert(i as u32)
        })
        .collect()
}

/// The edge analysis behind MeshReport (exposed for tests and the
/// generator's tests), with `degenerate_dropped` left at 0. Vertices at the
/// same position count as one (see `weld`). Every index must be in range.
pub fn edge_report(positions: &[DVec3], triangles: &[[u32; 3]]) -> MeshReport {
    let ids = weld(positions);
    // Each directed edge as (low id, high id, runs high to low); sorting
    // brings the uses of one undirected edge together.
    let mut edges: Vec<(u32, u32, bool)> = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        let [a, b, c] = t.map(|i| ids[i as usize]);
        for (u, v) in [(a, b), (b, c), (c, a)] {
            if u != v {
                edges.push((u.min(v), u.max(v), u > v));
            }
        }
    }
    edges.sort_unstable();
    let mut report = MeshReport::default();
    for uses in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        match uses.len() {
            1 => report.boundary_edges += 1,
            2 if uses[0].2 == uses[1].2 => report.inconsistent_edges += 1,
            2 => {}
            _ => report.non_manifold_edges += 1,
        }
    }
    report
}

/// Angle-weighted vertex normals (Thürmer & Wüthrich): each triangle adds
/// its unit normal times its corner angle to its three vertices; normalised;
/// a vertex with no triangle gets (0,0,1). Vertices are taken by index, not
/// welded: a file that splits a vertex (as OBJ does where its normals
/// differ) keeps a crease there.
pub fn angle_weighted_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut sum = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let p = t.map(|i| positions[i as usize]);
        let Some(n) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let a = p[(k + 1) % 3] - p[k];
            let b = p[(k + 2) % 3] - p[k];
            // atan2 keeps the angle accurate near 0 and pi, where acos is not.
            let angle = a.cross(b).length().atan2(a.dot(b));
            sum[t[k] as usize] += n * angle;
        }
    }
    sum.into_iter()
        .map(|s| s.try_normalize().unwrap_or(DVec3::Z))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::read_mesh;
    use super::super::tests::*;
    use super::*;

    #[test]
    fn one_triangle_is_open() {
        let file = TempFile::new("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        let m = read_mesh(&file.0).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.report.boundary_edges, 3);
        assert!(!m.report.is_closed_solid());
        let w = m.report.warning(&file.0).unwrap();
        assert_eq!(
            w,
            format!(
                "{}: open mesh (3 boundary edges): it is rendered as surfaces, not a closed solid",
                file.0.display()
            )
        );
    }

    #[test]
    fn warning_reads_as_documented() {
        let report = MeshReport {
            degenerate_dropped: 3,
            boundary_edges: 12,
            ..MeshReport::default()
        };
        assert_eq!(
            report.warning(Path::new("glass.obj")).unwrap(),
            "glass.obj: open mesh (12 boundary edges), 3 zero-area faces dropped: \
             it is rendered as surfaces, not a closed solid"
        );
        let dropped = MeshReport {
            degenerate_dropped: 1,
            ..MeshReport::default()
        };
        assert_eq!(
            dropped.warning(Path::new("a.ply")).unwrap(),
            "a.ply: 1 zero-area face dropped"
        );
    }

    #[test]
    fn inconsistently_wound_pair() {
        // Both triangles run the edge 0 -> 1.
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y, -DVec3::Y];
        let r = edge_report(&p, &[[0, 1, 2], [0, 1, 3]]);
        assert_eq!(r.inconsistent_edges, 1);
        assert_eq!(r.boundary_edges, 4);
        assert_eq!(r.non_manifold_edges, 0);
        assert!(!r.is_closed_solid());
        assert!(
            r.warning(Path::new("m.obj"))
                .unwrap()
                .contains("inconsistent winding (1 edge")
        );
        // Wound consistently, the shared edge is fine.
        let r = edge_report(&p, &[[0, 1, 2], [1, 0, 3]]);
        assert_eq!(r.inconsistent_edges, 0);
    }

    #[test]
    fn non_manifold_fin() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z];
        let r = edge_report(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        assert_eq!(r.non_manifold_edges, 1);
        assert_eq!(r.boundary_edges, 6);
        assert_eq!(r.inconsistent_edges, 0);
        assert!(
            r.warning(Path::new("fin.obj"))
                .unwrap()
                .contains("1 edge shared by more than two faces")
        );
    }

    #[test]
    fn duplicated_positions_are_welded() {
        // Two triangles of a square, each with its own copies of the
        // diagonal's ends: the diagonal is shared, not two boundaries.
        let p = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::ONE.with_z(0.0),
            DVec3::ZERO,
            DVec3::ONE.with_z(0.0),
            DVec3::Y,
        ];
        let r = edge_report(&p, &[[0, 1, 2], [3, 4, 5]]);
        assert_eq!(r.boundary_edges, 4);
        assert!(!r.is_closed_solid() && r.inconsistent_edges == 0);
        // -0.0 and 0.0 are the same position.
        let mut q = p;
        q[3] = DVec3::new(-0.0, 0.0, -0.0);
        assert_eq!(edge_report(&q, &[[0, 1, 2], [3, 4, 5]]).boundary_edges, 4);
        // A cube whose triangles share no vertex index is still closed.
        let positions: Vec<DVec3> = cube_triangles()
            .iter()
            .flat_map(|t| t.map(|i| DVec3::from(CORNERS[i as usize])))
            .collect();
        let triangles: Vec<[u32; 3]> = (0..12).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
        assert!(edge_report(&positions, &triangles).is_closed_solid());
    }

    #[test]
    fn cube_corner_normals() {
        let positions = cube_positions();
        let mut with_unused = positions.clone();
        with_unused.push(DVec3::splat(5.0));
        let normals = angle_weighted_normals(&with_unused, &cube_triangles());
        // At (1,1,1) the three faces meet at right angles: (1,1,1)/sqrt(3),
        // whichever way each face is split into triangles.
        let expected = DVec3::ONE / 3f64.sqrt();
        assert!((normals[6] - expected).length() < 1e-15, "{}", normals[6]);
        for (p, n) in positions.iter().zip(&normals) {
            assert!((*n - (*p - 0.5).normalize()).length() < 1e-15, "{p}: {n}");
        }
        assert_eq!(normals[8], DVec3::Z);
    }
}
