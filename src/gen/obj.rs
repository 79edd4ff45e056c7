//! Wavefront OBJ output: a comment naming the mesh, the shared vertices,
//! then the triangles by 1-based vertex number.

use std::io::Write;

use super::Mesh;

/// Writes `mesh` as OBJ: `v x y z` with Rust's shortest round-trip
/// formatting (the f64 reads back exactly) and `f i j k`. No normals: the
/// faces are flat and their winding says which side is outside.
pub fn write_obj(mesh: &Mesh, w: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        w,
        "# vitrum gen {}: {} triangles, {} vertices",
        mesh.shape.name(),
        mesh.triangles.len(),
        mesh.positions.len()
    )?;
    writeln!(
        w,
        "# closed and wound counter-clockwise seen from outside; z up, standing on z = 0"
    )?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(w, "f {} {} {}", a + 1, b + 1, c + 1)?;
    }
    Ok(())
}
