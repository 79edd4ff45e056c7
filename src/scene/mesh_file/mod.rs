//! Mesh files (Wavefront OBJ through tobj, PLY ASCII and binary through
//! ply-rs-bw): read into one indexed triangle mesh, validated, with errors
//! that name the file and line, and a topology report that says whether the
//! mesh is a closed, consistently wound solid (what refraction needs: a ray
//! that enters it must find a way out).
//!
//! Numbers in messages count as each format does: OBJ vertices from 1, PLY
//! vertices and faces from 0 (the numbers the file's own indices use).

mod obj;
mod ply;
mod topology;

use crate::error::escaped;
use std::fmt;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use glam::DVec3;

use topology::is_degenerate;
pub use topology::{MeshReport, angle_weighted_normals, edge_report};

/// Most triangles one mesh file may hold: the scene-wide limit. A file
/// over it is refused on the line (OBJ) or header (PLY) where its count
/// passes the limit, before its vertices and faces are read.
pub const MAX_FILE_TRIANGLES: usize = super::load::MAX_MESH_TRIANGLES;
/// Most vertices one mesh file may hold: three for each triangle of
/// [`MAX_FILE_TRIANGLES`], refused the same way.
pub const MAX_FILE_VERTICES: usize = 3 * MAX_FILE_TRIANGLES;

/// At most this many characters of a file's text are quoted in a message.
const QUOTED_CHARS: usize = 80;

/// Text from a file as a message quotes it: at most [`QUOTED_CHARS`]
/// characters (then `...`), control characters (an escape sequence, a
/// carriage return) written as Rust escapes, so that a message is one
/// short line that cannot drive the terminal.
pub(crate) fn quote(text: &str) -> String {
    escaped(text, QUOTED_CHARS)
}

/// A triangle mesh as read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// Vertex positions as in the file (object space).
    pub positions: Vec<DVec3>,
    /// Unit vertex normals from the file, one per position, when the file
    /// gives them for every vertex. A zero or non-finite normal anywhere
    /// makes this `None` (the caller computes its own), rather than failing
    /// the file or shading one vertex wrongly.
    pub normals: Option<Vec<DVec3>>,
    /// Triangles (polygons fan-triangulated), degenerate (zero-area) ones
    /// dropped.
    pub triangles: Vec<[u32; 3]>,
    pub report: MeshReport,
}

/// A mesh file that cannot be used: the file, the line where the format
/// has lines and the problem is on one, and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshError {
    pub file: PathBuf,
    /// 1-based line in the file.
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}, line {line}: {}", self.file.display(), self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for MeshError {}

/// A problem found by a format reader: the line (if any) and the message;
/// [`read_mesh`] adds the file.
type Fail = (Option<usize>, String);

/// A mesh format: a cheap first pass over the file that refuses it when
/// a count passes the limits (without keeping what it reads), and the
/// reader proper.
struct Format {
    precheck: fn(&mut dyn BufRead) -> Result<(), Fail>,
    read: fn(&[u8]) -> Result<RawMesh, Fail>,
}

const OBJ: Format = Format {
    precheck: obj::precheck_obj,
    read: obj::read_obj,
};
const PLY: Format = Format {
    precheck: ply::precheck_ply,
    read: ply::read_ply,
};

/// The format `path`'s extension names (.obj, .ply, any case).
fn format_of(path: &Path) -> Result<Format, Fail> {
    let ext = path.extension().map(|e| e.to_string_lossy());
    let lower = ext.as_deref().map(str::to_ascii_lowercase);
    match lower.as_deref() {
        Some("obj") => Ok(OBJ),
        Some("ply") => Ok(PLY),
        Some(_) => {
            let other = ext.as_deref().unwrap_or_default();
            Err((
                None,
                format!(
                    "unknown mesh format `.{}` (the formats read are .obj and .ply)",
                    quote(other)
                ),
            ))
        }
        None => Err((
            None,
            "no file extension to choose the format by (the formats read are .obj and .ply)"
                .to_string(),
        )),
    }
}

/// Reads a mesh, the format chosen by the extension (.obj, .ply; anything
/// else is an error naming the extension and the formats).
///
/// OBJ coordinates pass through tobj's `Float`, which is f32 unless tobj's
/// `use_f64` feature is on; PLY keeps the file's own precision.
pub fn read_mesh(path: &Path) -> Result<MeshData, MeshError> {
    let fail = |(line, message): Fail| MeshError {
        file: path.to_path_buf(),
        line,
        message,
    };
    let format = format_of(path).map_err(fail)?;
    let cannot_read = |e: std::io::Error| fail((None, format!("cannot read: {e}")));
    // Streamed from the file: a file over the limits is refused having
    // held no more of it than the reader's buffer.
    let file = std::fs::File::open(path).map_err(cannot_read)?;
    (format.precheck)(&mut BufReader::new(file)).map_err(fail)?;
    let bytes = std::fs::read(path).map_err(cannot_read)?;
    (format.read)(&bytes).and_then(finish).map_err(fail)
}

impl MeshData {
    /// Reads a mesh from the bytes of a file named `name` (whose extension
    /// chooses the format), as [`read_mesh`] reads the file: the same
    /// checks and the same errors, naming `name`.
    pub fn from_bytes(name: &Path, bytes: &[u8]) -> Result<MeshData, MeshError> {
        let fail = |(line, message): Fail| MeshError {
            file: name.to_path_buf(),
            line,
            message,
        };
        let format = format_of(name).map_err(fail)?;
        (format.precheck)(&mut &bytes[..]).map_err(fail)?;
        (format.read)(bytes).and_then(finish).map_err(fail)
    }
}

/// A format reader's output, before the checks common to all formats.
struct RawMesh {
    positions: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    triangles: Vec<[u32; 3]>,
}

/// Drops degenerate triangles, normalises the file's normals and analyses
/// the edges.
fn finish(raw: RawMesh) -> Result<MeshData, Fail> {
    if raw.triangles.is_empty() {
        return Err((None, "no faces".to_string()));
    }
    let before = raw.triangles.len();
    let triangles: Vec<[u32; 3]> = raw
        .triangles
        .into_iter()
        .filter(|&t| !is_degenerate(&raw.positions, t))
        .collect();
    let degenerate_dropped = before - triangles.len();
    if triangles.is_empty() {
        return Err((
            None,
            format!("no faces with a nonzero area (all {before} are degenerate)"),
        ));
    }
    let report = MeshReport {
        degenerate_dropped,
        ..edge_report(&raw.positions, &triangles)
    };
    let normals = raw.normals.and_then(|ns| {
        ns.into_iter()
            .map(DVec3::try_normalize)
            .collect::<Option<Vec<_>>>()
    });
    Ok(MeshData {
        positions: raw.positions,
        normals,
        triangles,
        report,
    })
}

/// `n` and the noun, singular for 1.
fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    use super::*;

    // The files and the cube here are shared with the tests of obj, ply
    // and topology, hence pub(super).

    /// A file under the temp folder, removed when dropped (also on a
    /// failed assertion).
    pub(super) struct TempFile(pub(super) PathBuf);

    impl TempFile {
        pub(super) fn new(name: &str, contents: impl AsRef<[u8]>) -> Self {
            let path =
                std::env::temp_dir().join(format!("vitrum-meshfile-{}-{name}", std::process::id()));
            std::fs::write(&path, contents).unwrap();
            TempFile(path)
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    pub(super) fn read(name: &str, contents: impl AsRef<[u8]>) -> Result<MeshData, MeshError> {
        let file = TempFile::new(name, contents);
        read_mesh(&file.0)
    }

    /// Reads a file expected to fail and checks the error names it.
    pub(super) fn fails(name: &str, contents: impl AsRef<[u8]>) -> MeshError {
        let file = TempFile::new(name, contents);
        let e = read_mesh(&file.0).unwrap_err();
        assert_eq!(e.file, file.0);
        e
    }

    /// The unit cube's corners, x fastest.
    pub(super) const CORNERS: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ];

    /// Its faces, 0-based, counter-clockwise seen from outside.
    pub(super) const QUADS: [[u32; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [3, 7, 6, 2],
        [0, 4, 7, 3],
        [1, 2, 6, 5],
    ];

    pub(super) fn cube_vertices_obj() -> String {
        CORNERS
            .iter()
            .map(|[x, y, z]| format!("v {x} {y} {z}\n"))
            .collect()
    }

    pub(super) fn cube_triangles() -> Vec<[u32; 3]> {
        QUADS
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .collect()
    }

    pub(super) fn cube_positions() -> Vec<DVec3> {
        CORNERS.iter().map(|&c| DVec3::from(c)).collect()
    }

    pub(super) fn cube_obj_triangles() -> String {
        let faces: String = cube_triangles()
            .iter()
            .map(|[a, b, c]| format!("f {} {} {}\n", a + 1, b + 1, c + 1))
            .collect();
        format!("# cube\n{}{faces}", cube_vertices_obj())
    }

    pub(super) fn assert_closed_cube(m: &MeshData) {
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.report, MeshReport::default());
        assert!(m.report.is_closed_solid());
        assert_eq!(m.report.warning(Path::new("cube")), None);
    }

    #[test]
    fn degenerate_faces_are_dropped_and_counted() {
        // A repeated index, and a face along a line through vertex 9.
        let text = format!("{}v 2 0 0\nf 1 2 1\nf 1 2 9\n", cube_obj_triangles());
        let m = read("degenerate.obj", text).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.report.degenerate_dropped, 2);
        assert!(m.report.is_closed_solid());
        let w = m.report.warning(Path::new("d.obj")).unwrap();
        assert_eq!(w, "d.obj: 2 zero-area faces dropped");
    }

    #[test]
    fn only_degenerate_faces_is_an_error() {
        let e = fails("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
        assert_eq!(e.line, None);
        assert!(e.message.contains("no faces with a nonzero area"), "{e}");
    }

    #[test]
    fn zero_faces() {
        let e = fails("empty.obj", "# only vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
        assert_eq!(e.line, None);
        assert_eq!(e.message, "no faces");
        assert_eq!(e.to_string(), format!("{}: no faces", e.file.display()));
    }

    #[test]
    fn missing_file() {
        let path = std::env::temp_dir().join(format!(
            "vitrum-meshfile-{}-does-not-exist.obj",
            std::process::id()
        ));
        let e = read_mesh(&path).unwrap_err();
        assert_eq!(e.file, path);
        assert_eq!(e.line, None);
        let os = std::fs::read(&path).unwrap_err().to_string();
        assert_eq!(e.message, format!("cannot read: {os}"));
        assert!(e.to_string().starts_with(&path.display().to_string()));
    }

    #[test]
    fn unknown_extension() {
        let e = read_mesh(Path::new("meshes/teapot.stl")).unwrap_err();
        assert_eq!(e.file, Path::new("meshes/teapot.stl"));
        assert_eq!(e.line, None);
        assert_eq!(
            e.to_string(),
            "meshes/teapot.stl: unknown mesh format `.stl` (the formats read are .obj and .ply)"
        );
        let e = read_mesh(Path::new("teapot")).unwrap_err();
        assert!(e.message.contains(".obj and .ply"), "{e}");
        let e = read_mesh(Path::new("teapot.STL")).unwrap_err();
        assert!(e.message.starts_with("unknown mesh format `.STL`"), "{e}");
        // The extension's case does not matter.
        let m = read("upper.OBJ", cube_obj_triangles()).unwrap();
        assert_closed_cube(&m);
    }
}
