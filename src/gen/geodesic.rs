//! The geodesic sphere: each face of an icosahedron cut into a triangular
//! grid of frequency k (k^2 triangles), every vertex pushed out onto the
//! unit sphere, vertices shared between faces.

use glam::DVec3;

/// The frequency whose `20 k^2` triangles are nearest `triangles` (at
/// least 1).
pub(crate) fn frequency(triangles: usize) -> usize {
    let k = ((triangles as f64 / 20.0).sqrt().floor() as usize).max(1);
    let miss = |k: usize| (20 * k * k).abs_diff(triangles);
    if miss(k + 1) < miss(k) { k + 1 } else { k }
}

/// The icosahedron's corners (on the unit sphere) and its faces, each
/// counter-clockwise seen from outside.
fn icosahedron() -> ([DVec3; 12], [[usize; 3]; 20]) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let corners = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z).normalize());
    let mut faces = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    // Orient each face outward here rather than trust the table.
    for f in &mut faces {
        let [a, b, c] = f.map(|i| corners[i]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            f.swap(1, 2);
        }
    }
    (corners, faces)
}

pub(crate) fn geodesic(k: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let (corners, faces) = icosahedron();
    let mut edges: Vec<(usize, usize)> = faces
        .iter()
        .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    debug_assert_eq!(edges.len(), 30);
    let inside = (k - 1) * k.saturating_sub(2) / 2;
    let mut positions = Vec::with_capacity(10 * k * k + 2);
    positions.extend(corners);
    // Edge vertices first, numbered from the lower corner, so the two faces
    // beside an edge share them.
    for &(p, q) in &edges {
        for s in 1..k {
            let w = s as f64 / k as f64;
            positions.push((corners[p] + (corners[q] - corners[p]) * w).normalize());
        }
    }
    let edge_base = 12;
    let face_base = edge_base + 30 * (k - 1);
    for &[a, b, c] in &faces {
        let (a, b, c) = (corners[a], corners[b], corners[c]);
        for i in 1..k {
            for j in 1..k - i {
                let p = a + (b - a) * (i as f64 / k as f64) + (c - a) * (j as f64 / k as f64);
                positions.push(p.normalize());
            }
        }
    }
    let index = |u: usize| u32::try_from(u).expect("at most 20 million triangles");
    // The vertex at grid point (i, j) of face f: weights k - i - j, i, j on
    // its corners a, b, c.
    let vertex = |f: usize, i: usize, j: usize| -> u32 {
        if i > 0 && j > 0 && i + j < k {
            // Rows i = 1.. hold k - 1 - i points each.
            let row = (i - 1) * (k - 1) - (i - 1) * i / 2;
            return index(face_base + f * inside + row + j - 1);
        }
        let corners = faces[f];
        let weights = [k - i - j, i, j];
        let mut nonzero = [0; 2];
        let mut len = 0;
        for n in (0..3).filter(|&n| weights[n] > 0) {
            nonzero[len] = n;
            len += 1;
        }
        if len == 1 {
            return index(corners[nonzero[0]]);
        }
        let [m, n] = nonzero;
        let (lo, hi) = if corners[m] < corners[n] {
            (m, n)
        } else {
            (n, m)
        };
        let e = edges
            .binary_search(&(corners[lo], corners[hi]))
            .expect("every face edge is listed");
        index(edge_base + e * (k - 1) + weights[hi] - 1)
    };
    let mut triangles = Vec::with_capacity(20 * k * k);
    for f in 0..20 {
        for i in 0..k {
            for j in 0..k - i {
                triangles.push([vertex(f, i, j), vertex(f, i + 1, j), vertex(f, i, j + 1)]);
                if i + j + 1 < k {
                    triangles.push([
                        vertex(f, i + 1, j),
                        vertex(f, i + 1, j + 1),
                        vertex(f, i, j + 1),
                    ]);
                }
            }
        }
    }
    (positions, triangles)
}
