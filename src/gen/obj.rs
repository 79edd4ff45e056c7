//! Wavefront OBJ output: a comment naming the mesh and saying where it
//! lies, the shared vertices, then the triangles by 1-based vertex number.

use std::io::Write;

use super::Mesh;

/// Writes `mesh` as OBJ: `v x y z` with Rust's shortest round-trip
/// formatting (the f64 reads back exactly) and `f i j k`. No normals: the
/// faces are flat and their winding says which side is outside.
///
/// The header's second line gives the vertices' z extent (to 4 decimals),
/// taken from the vertices so that it holds for every shape: the glassware
/// stands on z = 0, the liquid starts above it (inside the bowl), the
/// geodesic sphere is centred on the origin.
pub fn write_obj(mesh: &Mesh, w: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        w,
        "# vitrum gen {}: {} triangles, {} vertices",
        mesh.model.name(),
        mesh.triangles.len(),
        mesh.positions.len()
    )?;
    let (low, high) = z_extent(mesh);
    let standing = if low == 0.0 {
        " (standing on z = 0)"
    } else {
        ""
    };
    writeln!(
        w,
        "# closed and wound counter-clockwise seen from outside; z up, z from {} to {}{standing}",
        decimals(low),
        decimals(high)
    )?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(w, "f {} {} {}", a + 1, b + 1, c + 1)?;
    }
    Ok(())
}

/// The least and greatest z of the vertices (0 and 0 for none).
fn z_extent(mesh: &Mesh) -> (f64, f64) {
    let mut zs = mesh.positions.iter().map(|p| p.z);
    let first = zs.next().unwrap_or(0.0);
    zs.fold((first, first), |(lo, hi), z| (lo.min(z), hi.max(z)))
}

/// `z` to 4 decimals, without trailing zeros; `-0` is written `0`.
fn decimals(z: f64) -> String {
    let s = format!("{z:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}
