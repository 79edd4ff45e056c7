//! What the fuzz targets share: the checks every reader's result must pass.

use std::path::Path;

/// An error is one line, short, with no control characters: what a
/// terminal shows the user.
pub fn one_line(message: &str) {
    assert!(!message.is_empty());
    assert!(
        !message.chars().any(char::is_control),
        "control character in {message:?}"
    );
    assert!(
        message.len() < 2000,
        "{} bytes: {message:.200}",
        message.len()
    );
}

/// A mesh file's bytes: a mesh whose every index is in range, or an error
/// that names the file.
pub fn mesh(name: &Path, data: &[u8]) {
    match vitrum::scene::MeshData::from_bytes(name, data) {
        Ok(m) => {
            assert!(!m.triangles.is_empty());
            let n = m.positions.len();
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
            assert!(m.positions.iter().all(|p| p.is_finite()));
            if let Some(ns) = &m.normals {
                assert_eq!(ns.len(), n);
            }
        }
        Err(e) => {
            assert_eq!(e.file, name);
            one_line(&e.to_string());
        }
    }
}
