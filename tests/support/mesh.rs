//! Meshes made in the tests: OBJ text from positions and triangles, written
//! into a test's own folder (`cli::TempDir`, removed when dropped), and the
//! shapes the mesh, BVH and transform tests tessellate (an icosphere, a grid
//! over a parametric surface, a disk's fan).

use std::fmt::Write as _;

use glam::DVec3;

use super::cli::TempDir;

/// An indexed triangle mesh, counter-clockwise seen from its outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tessellation {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Tessellation {
    /// Every vertex moved by `f` (the triangles are kept).
    pub fn map(mut self, f: impl Fn(DVec3) -> DVec3) -> Self {
        for p in &mut self.positions {
            *p = f(*p);
        }
        self
    }

    /// The OBJ text: `v` lines with every f64 digit (Rust's shortest
    /// round-trip form, which the f64 OBJ reader reads back exactly), then
    /// `f` lines counting from 1.
    pub fn obj(&self) -> String {
        let mut s = String::new();
        for p in &self.positions {
            writeln!(s, "v {:?} {:?} {:?}", p.x, p.y, p.z).unwrap();
        }
        for t in &self.triangles {
            writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
        }
        s
    }

    /// Writes the OBJ file `name` into `dir`.
    pub fn write(&self, dir: &TempDir, name: &str) {
        dir.write(name, self.obj());
    }

    /// Triangle `k`'s three vertices.
    pub fn vertices(&self, k: usize) -> [DVec3; 3] {
        self.triangles[k].map(|i| self.positions[i as usize])
    }
}

/// A TOML array for a point: every digit, so the scene reads what was meant.
pub fn v3(p: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)
}

/// The geodesic sphere of radius 1 about the origin: the icosahedron with
/// each triangle split in four `level` times and the new vertices pushed out
/// onto the sphere; `20 * 4^level` triangles, closed, wound outward, every
/// vertex on the sphere (up to rounding).
pub fn icosphere(level: u32) -> Tessellation {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| DVec3::from(p).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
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
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut middle = |a: u32, b: u32, positions: &mut Vec<DVec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = (positions[a as usize] + positions[b as usize]).normalize();
                positions.push(p);
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for [a, b, c] in triangles {
            let ab = middle(a, b, &mut positions);
            let bc = middle(b, c, &mut positions);
            let ca = middle(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    // Wound outward: the normal points away from the centre.
    for t in &mut triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    Tessellation {
        positions,
        triangles,
    }
}

/// A grid of `nu x nv` quads (two triangles each) over `f(u, v)` for `u`,
/// `v` in [0, 1], wound so that `df/du x df/dv` is the outside. With
/// `wrap_u` the last column joins the first (`f(1, v) = f(0, v)`), sharing
/// its vertices.
pub fn grid(nu: u32, nv: u32, wrap_u: bool, f: impl Fn(f64, f64) -> DVec3) -> Tessellation {
    let cols = if wrap_u { nu } else { nu + 1 };
    let mut positions = Vec::with_capacity((cols * (nv + 1)) as usize);
    for j in 0..=nv {
        for i in 0..cols {
            positions.push(f(
                f64::from(i) / f64::from(nu),
                f64::from(j) / f64::from(nv),
            ));
        }
    }
    let at = |i: u32, j: u32| j * cols + i % cols;
    let mut triangles = Vec::with_capacity((2 * nu * nv) as usize);
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.extend([[a, b, c], [a, c, d]]);
        }
    }
    Tessellation {
        positions,
        triangles,
    }
}

/// The disk of radius 1 in the plane z = 0 as a fan of `segments`
/// triangles about its centre, wound to face +z; its rim vertices lie on
/// the circle.
pub fn fan(segments: u32) -> Tessellation {
    let mut positions = vec![DVec3::ZERO];
    for k in 0..segments {
        let a = std::f64::consts::TAU * f64::from(k) / f64::from(segments);
        positions.push(DVec3::new(a.cos(), a.sin(), 0.0));
    }
    let triangles = (0..segments)
        .map(|k| [0, 1 + k, 1 + (k + 1) % segments])
        .collect();
    Tessellation {
        positions,
        triangles,
    }
}

/// The unit cube [0, 1]^3 as twelve triangles, closed and wound outward.
pub fn cube() -> Tessellation {
    let positions = (0..8)
        .map(|i| DVec3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2)))
        .collect();
    // Faces as corner quads, counter-clockwise seen from outside.
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    Tessellation {
        positions,
        triangles,
    }
}
