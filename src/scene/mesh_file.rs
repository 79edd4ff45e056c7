//! Mesh files (Wavefront OBJ through tobj, PLY ASCII and binary through
//! ply-rs-bw): read into one indexed triangle mesh, validated, with errors
//! that name the file and line, and a topology report that says whether the
//! mesh is a closed, consistently wound solid (what refraction needs: a ray
//! that enters it must find a way out).
//!
//! Numbers in messages count as each format does: OBJ vertices from 1, PLY
//! vertices and faces from 0 (the numbers the file's own indices use).

use crate::error::escaped;
use std::collections::HashMap;
use std::fmt;
use std::io::{BufRead, BufReader, Cursor};
use std::path::{Path, PathBuf};

use glam::DVec3;
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{
    Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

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
    precheck: precheck_obj,
    read: read_obj,
};
const PLY: Format = Format {
    precheck: precheck_ply,
    read: read_ply,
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

/// A repeated index, or a cross product of length zero in f64 (or not a
/// number, which only overflow gives: such a triangle cannot be hit either).
fn is_degenerate(positions: &[DVec3], [a, b, c]: [u32; 3]) -> bool {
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

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

// ---------------------------------------------------------------- OBJ

/// Counts an OBJ's `v` lines and its faces' triangles (fan-triangulated)
/// as the bytes stream past, keeping none of them, and refuses the file on
/// the line where a count passes [`MAX_FILE_VERTICES`] or
/// [`MAX_FILE_TRIANGLES`]: a file far over the limits costs a read, not
/// the memory of parsing it.
fn precheck_obj(r: &mut dyn BufRead) -> Result<(), Fail> {
    let (mut line, mut vertices, mut triangles) = (1usize, 0usize, 0usize);
    // The line's first word (its first two bytes and its length), how
    // many words the line has so far, and whether a word is under way.
    let (mut key, mut key_len, mut words, mut in_word) = ([0u8; 2], 0usize, 0usize, false);
    let mut first = true;
    let mut end_line = |line: usize, key: [u8; 2], key_len: usize, words: usize| {
        match (key_len, key[0]) {
            (1, b'v') => {
                vertices += 1;
                if vertices > MAX_FILE_VERTICES {
                    return Err((
                        Some(line),
                        format!(
                            "more than {MAX_FILE_VERTICES} vertices: at most {MAX_FILE_VERTICES} are read"
                        ),
                    ));
                }
            }
            (1, b'f') => {
                // The words after `f` are the face's vertices.
                triangles += words.saturating_sub(3);
                if triangles > MAX_FILE_TRIANGLES {
                    return Err((
                        Some(line),
                        format!(
                            "the faces so far make {triangles} triangles: at most {MAX_FILE_TRIANGLES} are supported"
                        ),
                    ));
                }
            }
            _ => {}
        }
        Ok(())
    };
    loop {
        let buf = match r.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err((None, format!("cannot read: {e}"))),
        };
        if buf.is_empty() {
            break;
        }
        // A byte-order mark is not part of the first line's keyword.
        let skip = if std::mem::take(&mut first) && buf.starts_with(b"\xEF\xBB\xBF") {
            3
        } else {
            0
        };
        for &b in &buf[skip..] {
            match b {
                b'\n' => {
                    end_line(line, key, key_len, words)?;
                    line += 1;
                    (key_len, words, in_word) = (0, 0, false);
                }
                b' ' | b'\t' | b'\r' | 0x0b | 0x0c => in_word = false,
                _ => {
                    if !in_word {
                        words += 1;
                        in_word = true;
                    }
                    if words == 1 {
                        if key_len < 2 {
                            key[key_len] = b;
                        }
                        key_len += 1;
                    }
                }
            }
        }
        let n = buf.len();
        r.consume(n);
    }
    end_line(line, key, key_len, words)
}

/// Reads OBJ through tobj. tobj's errors carry no line, so the text is
/// checked line by line first (`check_obj`); what tobj then rejects is
/// reported without one.
fn read_obj(bytes: &[u8]) -> Result<RawMesh, Fail> {
    // Lossy: a stray Latin-1 byte in a comment or a name should not fail
    // the file; in a number it still fails, on its line.
    let text = String::from_utf8_lossy(bytes);
    // A byte-order mark would hide the first line's keyword.
    let checked = check_obj(text.strip_prefix('\u{feff}').unwrap_or(&text))?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are not used: a missing .mtl loads as no materials.
    let (models, _materials) =
        tobj::load_obj_buf(
            &mut checked.as_bytes(),
            &options,
            |_| Ok(Default::default()),
        )
        .map_err(|e| (None, format!("the OBJ reader failed: {e}")))?;

    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut every_normal = true;
    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = positions.len();
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0], p[1], p[2])),
        );
        if u32::try_from(positions.len()).is_err() {
            return Err((None, "more than 2^32 vertices".to_string()));
        }
        // With one index per vertex, normals line up with positions when
        // every face vertex gave one.
        every_normal &= mesh.normals.len() == mesh.positions.len();
        normals.extend(
            mesh.normals
                .chunks_exact(3)
                .map(|n| DVec3::new(n[0], n[1], n[2])),
        );
        let base = base as u32;
        triangles.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    // `check_obj` saw finite f64 values; tobj's own precision can overflow.
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err((
            None,
            format!(
                "a vertex is beyond the OBJ reader's range: {}",
                positions[i]
            ),
        ));
    }
    Ok(RawMesh {
        normals: (every_normal && !normals.is_empty()).then_some(normals),
        positions,
        triangles,
    })
}

/// Checks an OBJ text line by line, counting vertices as it goes (indices
/// are relative to the ones read so far), and returns the text tobj is to
/// read: the same lines, with what this module ignores blanked (polylines,
/// material use) and vertex colours cut (tobj fails a file where only some
/// vertices have them).
fn check_obj(text: &str) -> Result<String, Fail> {
    let mut out = String::with_capacity(text.len() + 1);
    // Vertices, texture coordinates and normals so far.
    let mut counts = [0usize; 3];
    for (k, line) in text.lines().enumerate() {
        let at = |message: String| (Some(k + 1), message);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("v") => {
                counts[0] += 1;
                check_vertex(&words[1..], counts[0]).map_err(at)?;
                if words.len() == 7 {
                    out.push_str(&words[..4].join(" "));
                } else {
                    out.push_str(line);
                }
            }
            Some("vt") => {
                counts[1] += 1;
                check_numbers(&words[1..], 2, "texture coordinate", "vt u v").map_err(at)?;
                out.push_str(line);
            }
            Some("vn") => {
                counts[2] += 1;
                check_numbers(&words[1..], 3, "normal", "vn x y z").map_err(at)?;
                out.push_str(line);
            }
            Some("f") => {
                check_face(&words[1..], counts).map_err(at)?;
                out.push_str(line);
            }
            Some("l" | "usemtl") => {}
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// `v x y z`, `v x y z w` (divided by w) or `v x y z r g b`, as tobj reads
/// them; the position must be finite. `number` counts from 1.
fn check_vertex(words: &[&str], number: usize) -> Result<(), String> {
    let values: Option<Vec<f64>> = words.iter().map(|w| w.parse().ok()).collect();
    let Some(values) = values.filter(|v| matches!(v.len(), 3 | 4 | 6)) else {
        return Err(format!(
            "malformed vertex line: expected `v x y z` with 3 numbers, found `{}`",
            quote(&format!("v {}", words.join(" ")))
        ));
    };
    let mut p = DVec3::from_slice(&values);
    if values.len() == 4 {
        if values[3] == 0.0 {
            return Err(format!("vertex {number} has w = 0"));
        }
        p /= values[3];
    }
    if !p.is_finite() || !values[..values.len().min(4)].iter().all(|x| x.is_finite()) {
        return Err(format!("vertex {number} is not finite"));
    }
    Ok(())
}

/// At least `n` leading numbers, as tobj needs for `vt` and `vn`.
fn check_numbers(words: &[&str], n: usize, what: &str, form: &str) -> Result<(), String> {
    if words.len() >= n && words[..n].iter().all(|w| w.parse::<f64>().is_ok()) {
        Ok(())
    } else {
        Err(format!(
            "malformed {what} line: expected `{form}` with {n} numbers, found `{}`",
            quote(&words.join(" "))
        ))
    }
}

/// A face's vertices `v`, `v/vt`, `v//vn` or `v/vt/vn`, each index in
/// range of what the file has defined so far (a negative one counts back
/// from the latest).
fn check_face(words: &[&str], counts: [usize; 3]) -> Result<(), String> {
    if words.len() < 3 {
        return Err(format!(
            "a face needs at least 3 vertices, this one has {}",
            words.len()
        ));
    }
    const INDEX: [&str; 3] = ["face index", "texture coordinate index", "normal index"];
    const HAS: [(&str, &str); 3] = [
        ("vertex", "vertices"),
        ("texture coordinate", "texture coordinates"),
        ("normal", "normals"),
    ];
    for word in words {
        let malformed = || {
            format!(
                "malformed face vertex `{}` (expected v, v/vt, v//vn or v/vt/vn)",
                quote(word)
            )
        };
        let parts: Vec<&str> = word.split('/').collect();
        if parts.len() > 3 || parts[0].is_empty() {
            return Err(malformed());
        }
        for (slot, part) in parts.iter().enumerate() {
            if part.is_empty() {
                continue;
            }
            let index: isize = part.parse().map_err(|_| malformed())?;
            let what = INDEX[slot];
            if index == 0 {
                return Err(format!("{what} 0 is invalid: OBJ indices start at 1"));
            }
            if index.unsigned_abs() > counts[slot] {
                let (one, many) = HAS[slot];
                return Err(format!(
                    "{what} {index} out of range (the file has {} so far)",
                    plural(counts[slot], one, many)
                ));
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- PLY

/// A PLY vertex: x, y, z, nx, ny, nz, whatever their scalar types.
struct PlyVertex([f64; 6]);

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex([0.0; 6])
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let slot = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            "nx" => 3,
            "ny" => 4,
            "nz" => 5,
            _ => return PropertyAccessResult::Ignored,
        };
        let value = match property {
            Property::Char(v) => f64::from(v),
            Property::UChar(v) => f64::from(v),
            Property::Short(v) => f64::from(v),
            Property::UShort(v) => f64::from(v),
            Property::Int(v) => f64::from(v),
            Property::UInt(v) => f64::from(v),
            Property::Float(v) => f64::from(v),
            Property::Double(v) => v,
            _ => return PropertyAccessResult::Ignored,
        };
        self.0[slot] = value;
        PropertyAccessResult::Set
    }
}

/// A PLY face: its vertex indices, signed so that a negative one can be
/// reported.
struct PlyFace(Vec<i64>);

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        PlyFace(Vec::new())
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if !FACE_LISTS.contains(&name) {
            return PropertyAccessResult::Ignored;
        }
        fn wide<T: Into<i64>>(v: Vec<T>) -> Vec<i64> {
            v.into_iter().map(Into::into).collect()
        }
        self.0 = match property {
            Property::ListChar(v) => wide(v),
            Property::ListUChar(v) => wide(v),
            Property::ListShort(v) => wide(v),
            Property::ListUShort(v) => wide(v),
            Property::ListInt(v) => wide(v),
            Property::ListUInt(v) => wide(v),
            _ => return PropertyAccessResult::Ignored,
        };
        PropertyAccessResult::Set
    }
}

/// Any other element: read past, kept nowhere.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// The names a face's index list goes by.
const FACE_LISTS: [&str; 2] = ["vertex_indices", "vertex_index"];

/// The crate's message, its first line only (the rest repeats the input
/// and the grammar's internals) and without its "Line N" prefix (the line
/// goes into [`MeshError::line`]), followed by the line's text where there
/// is one.
fn ply_message(e: &ParseError, line: Option<usize>, bytes: &[u8]) -> String {
    let text = e.to_string();
    let text = match e.line() {
        Some(n) => text.strip_prefix(&format!("Line {n}: ")).unwrap_or(&text),
        None => &text,
    };
    let summary = text
        .lines()
        .next()
        .unwrap_or_default()
        .trim()
        .trim_end_matches('.');
    // The crate's message can hold the file's own words (an element's name).
    let summary = escaped(summary, 3 * QUOTED_CHARS);
    let quoted = line
        .and_then(|n| bytes.split(|&b| b == b'\n').nth(n.checked_sub(1)?))
        .map(|l| quote(String::from_utf8_lossy(l).trim()))
        .filter(|l| !l.is_empty());
    match quoted {
        Some(l) => format!("malformed PLY: {summary}: `{l}`"),
        None => format!("malformed PLY: {summary}"),
    }
}

fn is_integer(t: &ScalarType) -> bool {
    !matches!(t, ScalarType::Float | ScalarType::Double)
}

/// Reads a PLY header from the stream and refuses the file when an
/// element holds more than the limits allow: faces more than
/// [`MAX_FILE_TRIANGLES`], vertices (or any other element: a binary file's
/// element of no properties costs time, not bytes) more than
/// [`MAX_FILE_VERTICES`]. A header that does not parse passes, for the
/// reader to report with its line.
fn precheck_ply(r: &mut dyn BufRead) -> Result<(), Fail> {
    let mut reader = Reader::new(r);
    let Ok(header) = Parser::<Skip>::new().read_header(&mut reader) else {
        return Ok(());
    };
    for e in header.elements.values() {
        let most = if e.name == "face" {
            MAX_FILE_TRIANGLES
        } else {
            MAX_FILE_VERTICES
        };
        if e.count > most {
            return Err((
                None,
                format!(
                    "the header's `element {} {}`: at most {most} are read",
                    quote(&e.name),
                    e.count
                ),
            ));
        }
    }
    Ok(())
}

/// Reads PLY through ply-rs-bw: the header first, checked for what a mesh
/// needs, then the elements in order, so that an ASCII file's payload line
/// is known for each vertex and face (the header's lines, the elements
/// before, the number within).
fn read_ply(bytes: &[u8]) -> Result<RawMesh, Fail> {
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| (e.line(), ply_message(&e, e.line(), bytes)))?;
    let ascii = header.encoding == Encoding::Ascii;
    let no_line = |message: String| -> Fail { (None, message) };

    let vertex = header
        .elements
        .get("vertex")
        .ok_or_else(|| no_line("no `element vertex` in the header".to_string()))?;
    for name in ["x", "y", "z"] {
        match vertex.properties.get(name).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(_)) => {}
            Some(PropertyType::List(..)) => {
                return Err(no_line(format!(
                    "the vertex property `{name}` is a list, not a number"
                )));
            }
            None => {
                return Err(no_line(format!(
                    "the vertex element has no `{name}` property"
                )));
            }
        }
    }
    let has_normals = ["nx", "ny", "nz"].iter().all(|n| {
        matches!(
            vertex.properties.get(*n).map(|p| &p.data_type),
            Some(PropertyType::Scalar(_))
        )
    });
    let face = header
        .elements
        .get("face")
        .ok_or_else(|| no_line("no `element face` in the header".to_string()))?;
    match FACE_LISTS.iter().find_map(|n| face.properties.get(*n)) {
        Some(p) if matches!(&p.data_type, PropertyType::List(_, t) if is_integer(t)) => {}
        Some(p) => {
            return Err(no_line(format!(
                "the face property `{}` is not a list of integers",
                p.name
            )));
        }
        None => {
            return Err(no_line(
                "the face element has no `vertex_indices` (or `vertex_index`) list".to_string(),
            ));
        }
    }

    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    // The first payload line of each; meaningful for ASCII only.
    let (mut vertex_line, mut face_line) = (0, 0);
    for element in header.elements.values() {
        let first = reader.line();
        let located = |e: ParseError| {
            let line = if ascii { e.line() } else { None };
            (line, ply_message(&e, line, bytes))
        };
        match element.name.as_str() {
            "vertex" => {
                vertex_line = first;
                vertices = Parser::<PlyVertex>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(located)?;
            }
            "face" => {
                face_line = first;
                faces = Parser::<PlyFace>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(located)?;
            }
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(located)?;
            }
        }
    }

    let mut positions = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let p = DVec3::from_slice(&v.0[..3]);
        if !p.is_finite() {
            return Err((
                ascii.then_some(vertex_line + i),
                format!("vertex {i} is not finite"),
            ));
        }
        positions.push(p);
    }
    let normals = has_normals.then(|| {
        vertices
            .iter()
            .map(|v| DVec3::from_slice(&v.0[3..]))
            .collect()
    });

    let n = positions.len();
    let mut triangles = Vec::with_capacity(faces.len());
    for (f, face) in faces.iter().enumerate() {
        let at = |message: String| (ascii.then_some(face_line + f), message);
        if face.0.len() < 3 {
            return Err(at(format!(
                "face {f} has {}: a face needs at least 3",
                plural(face.0.len(), "vertex", "vertices")
            )));
        }
        let mut ids = Vec::with_capacity(face.0.len());
        for &i in &face.0 {
            match u32::try_from(i).ok().filter(|&u| (u as usize) < n) {
                Some(u) => ids.push(u),
                None => {
                    return Err(at(format!(
                        "face {f}: vertex index {i} out of range ({})",
                        plural(n, "vertex", "vertices")
                    )));
                }
            }
        }
        triangles.extend(ids.windows(2).skip(1).map(|w| [ids[0], w[0], w[1]]));
        if triangles.len() > MAX_FILE_TRIANGLES {
            return Err(at(format!(
                "the faces up to face {f} make {} triangles: at most {MAX_FILE_TRIANGLES} are supported",
                triangles.len()
            )));
        }
    }
    Ok(RawMesh {
        positions,
        normals,
        triangles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file under the temp folder, removed when dropped (also on a
    /// failed assertion).
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(name: &str, contents: impl AsRef<[u8]>) -> Self {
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

    fn read(name: &str, contents: impl AsRef<[u8]>) -> Result<MeshData, MeshError> {
        let file = TempFile::new(name, contents);
        read_mesh(&file.0)
    }

    /// Reads a file expected to fail and checks the error names it.
    fn fails(name: &str, contents: impl AsRef<[u8]>) -> MeshError {
        let file = TempFile::new(name, contents);
        let e = read_mesh(&file.0).unwrap_err();
        assert_eq!(e.file, file.0);
        e
    }

    /// The unit cube's corners, x fastest.
    const CORNERS: [[f64; 3]; 8] = [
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
    const QUADS: [[u32; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [3, 7, 6, 2],
        [0, 4, 7, 3],
        [1, 2, 6, 5],
    ];

    fn cube_vertices_obj() -> String {
        CORNERS
            .iter()
            .map(|[x, y, z]| format!("v {x} {y} {z}\n"))
            .collect()
    }

    fn cube_triangles() -> Vec<[u32; 3]> {
        QUADS
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .collect()
    }

    fn cube_positions() -> Vec<DVec3> {
        CORNERS.iter().map(|&c| DVec3::from(c)).collect()
    }

    fn cube_obj_triangles() -> String {
        let faces: String = cube_triangles()
            .iter()
            .map(|[a, b, c]| format!("f {} {} {}\n", a + 1, b + 1, c + 1))
            .collect();
        format!("# cube\n{}{faces}", cube_vertices_obj())
    }

    fn assert_closed_cube(m: &MeshData) {
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.report, MeshReport::default());
        assert!(m.report.is_closed_solid());
        assert_eq!(m.report.warning(Path::new("cube")), None);
    }

    #[test]
    fn closed_cube_obj() {
        let m = read("cube.obj", cube_obj_triangles()).unwrap();
        assert_closed_cube(&m);
        assert_eq!(m.positions.len(), 8);
        assert_eq!(m.normals, None);
        for p in &m.positions {
            assert!(CORNERS.contains(&p.to_array()), "{p}");
        }
    }

    #[test]
    fn cube_of_quads_is_fan_triangulated() {
        let faces: String = QUADS
            .iter()
            .map(|q| format!("f {} {} {} {}\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1))
            .collect();
        let m = read("quads.obj", format!("{}{faces}", cube_vertices_obj())).unwrap();
        assert_closed_cube(&m);
    }

    #[test]
    fn objects_and_groups_merge_into_one_mesh() {
        let t = cube_triangles();
        let face = |[a, b, c]: [u32; 3]| format!("f {} {} {}\n", a + 1, b + 1, c + 1);
        let mut text = cube_vertices_obj();
        text.push_str("o first\n");
        t[..5].iter().for_each(|&f| text.push_str(&face(f)));
        text.push_str("g second\n");
        t[5..].iter().for_each(|&f| text.push_str(&face(f)));
        let m = read("merged.obj", text).unwrap();
        assert_closed_cube(&m);
    }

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

    /// The cube with one normal per face, as exporters write it.
    fn cube_with_normals_obj(face_normals: &[&str; 6]) -> String {
        let mut text = cube_vertices_obj();
        for n in face_normals {
            text.push_str(&format!("vn {n}\n"));
        }
        for (k, q) in QUADS.iter().enumerate() {
            let corner = |i: u32| format!("{}//{}", i + 1, k + 1);
            text.push_str(&format!(
                "f {} {} {} {}\n",
                corner(q[0]),
                corner(q[1]),
                corner(q[2]),
                corner(q[3])
            ));
        }
        text
    }

    #[test]
    fn obj_normals_are_unified_per_vertex() {
        // The first is not unit length: it is normalised.
        let normals = ["0 0 -2", "0 0 1", "0 -1 0", "0 1 0", "-1 0 0", "1 0 0"];
        let m = read("normals.obj", cube_with_normals_obj(&normals)).unwrap();
        // Each corner is split into three, one per face normal...
        assert_eq!(m.positions.len(), 24);
        let ns = m.normals.as_ref().expect("every vertex has a normal");
        assert_eq!(ns.len(), 24);
        // ... and each triangle's vertices carry its face's outward normal.
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let face = (b - a).cross(c - a).normalize();
            for &i in t {
                assert!(
                    (ns[i as usize] - face).length() < 1e-12,
                    "{}",
                    ns[i as usize]
                );
            }
        }
        // The split corners are welded back for the topology.
        assert_closed_cube(&m);
    }

    #[test]
    fn a_zero_normal_means_no_normals() {
        let normals = ["0 0 0", "0 0 1", "0 -1 0", "0 1 0", "-1 0 0", "1 0 0"];
        let m = read("zero-normal.obj", cube_with_normals_obj(&normals)).unwrap();
        assert_eq!(m.normals, None);
        // Some face vertices without a normal: none either.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3\n";
        assert_eq!(read("partial.obj", text).unwrap().normals, None);
    }

    #[test]
    fn missing_mtl_and_other_extras_do_not_fail() {
        let text = "mtllib missing.mtl\nusemtl glass\no tri\nv 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\n\
                    v 0 1 0\nvt 0 0\nvt 1 0 0\nl 1 2\np 1\ns off\nf 1/1 2/2 3/2\nusemtl\n";
        let m = read("materials.obj", format!("\u{feff}{text}")).unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert_eq!(m.positions.len(), 3);
        assert!(m.positions.contains(&DVec3::X));
    }

    #[test]
    fn vertex_w_divides_and_relative_indices_count_back() {
        let text = "v 0 0 0\nv 2 0 0 2\nv 0 1 0\nf -3 -2 -1\n";
        let m = read("relative.obj", text).unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert!(m.positions.contains(&DVec3::X));
    }

    #[test]
    fn malformed_vertex_line() {
        let e = fails(
            "badv.obj",
            "# bad vertex\nv 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
        );
        assert_eq!(e.line, Some(3));
        assert!(e.message.starts_with("malformed vertex line"), "{e}");
        assert_eq!(
            e.to_string(),
            format!("{}, line 3: {}", e.file.display(), e.message)
        );
        let e = fails("badv2.obj", "v 0 0 zero\n");
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("`v 0 0 zero`"), "{e}");
        let e = fails("badvn.obj", "v 0 0 0\nvn 0 1\n");
        assert_eq!(e.line, Some(2));
        assert!(e.message.starts_with("malformed normal line"), "{e}");
    }

    #[test]
    fn nan_vertex() {
        let e = fails("nan.obj", "v 0 0 0\n\nv NaN 1 0\nv 0 1 0\nf 1 2 3\n");
        assert_eq!(e.line, Some(3));
        assert_eq!(e.message, "vertex 2 is not finite");
        let e = fails("inf.obj", "v 0 0 0\nv 1 inf 0\n");
        assert_eq!(
            (e.line, e.message.as_str()),
            (Some(2), "vertex 2 is not finite")
        );
        let e = fails("w0.obj", "v 0 0 0 0\n");
        assert_eq!(
            (e.line, e.message.as_str()),
            (Some(1), "vertex 1 has w = 0")
        );
    }

    #[test]
    fn face_index_out_of_range() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 12\n";
        let e = fails("range.obj", text);
        assert_eq!(e.line, Some(5));
        assert_eq!(
            e.message,
            "face index 12 out of range (the file has 3 vertices so far)"
        );
        // Counted so far, not in the whole file.
        let e = fails("forward.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n");
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("the file has 2 vertices so far"), "{e}");
        let e = fails("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n");
        assert_eq!(e.line, Some(4));
        assert_eq!(
            e.message,
            "face index -4 out of range (the file has 3 vertices so far)"
        );
        let e = fails(
            "vn.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n",
        );
        assert_eq!(e.line, Some(5));
        assert_eq!(
            e.message,
            "normal index 2 out of range (the file has 1 normal so far)"
        );
    }

    #[test]
    fn face_index_zero_and_short_faces() {
        let e = fails("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
        assert_eq!(e.line, Some(4));
        assert_eq!(e.message, "face index 0 is invalid: OBJ indices start at 1");
        let e = fails("short.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("at least 3 vertices"), "{e}");
        let e = fails("slashes.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n");
        assert_eq!(e.line, Some(4));
        assert!(
            e.message.starts_with("malformed face vertex `3/1/1/1`"),
            "{e}"
        );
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

    fn ply_header(format: &str, vertex: &str, faces: usize, list: &str) -> String {
        format!(
            "ply\nformat {format} 1.0\ncomment made by hand\nelement vertex 8\n{vertex}\
             element face {faces}\nproperty list uchar {list}\nend_header\n"
        )
    }

    const XYZ: &str = "property float x\nproperty float y\nproperty float z\n";

    #[test]
    fn ply_ascii_cube() {
        let mut text = ply_header("ascii", XYZ, 6, "int vertex_indices");
        for [x, y, z] in CORNERS {
            text.push_str(&format!("{x} {y} {z}\n"));
        }
        for q in QUADS {
            text.push_str(&format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]));
        }
        let m = read("cube.ply", text).unwrap();
        assert_closed_cube(&m);
        assert_eq!(m.positions, cube_positions());
        assert_eq!(m.triangles, cube_triangles());
        assert_eq!(m.normals, None);
    }

    /// The cube as binary PLY, written byte by byte.
    fn binary_cube(big_endian: bool) -> Vec<u8> {
        let (format, list) = if big_endian {
            ("binary_big_endian", "uint vertex_index")
        } else {
            ("binary_little_endian", "int vertex_indices")
        };
        let mut bytes = ply_header(format, XYZ, 6, list).into_bytes();
        for c in CORNERS {
            for x in c {
                let x = x as f32;
                bytes.extend(if big_endian {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                });
            }
        }
        for q in QUADS {
            bytes.push(4);
            for i in q {
                bytes.extend(if big_endian {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
        }
        bytes
    }

    #[test]
    fn ply_binary_little_endian_cube() {
        let m = read("le.ply", binary_cube(false)).unwrap();
        assert_closed_cube(&m);
        assert_eq!(m.positions, cube_positions());
        assert_eq!(m.triangles, cube_triangles());
    }

    #[test]
    fn ply_binary_big_endian_cube() {
        let m = read("be.ply", binary_cube(true)).unwrap();
        assert_closed_cube(&m);
        assert_eq!(m.positions, cube_positions());
    }

    #[test]
    fn ply_doubles_and_normals_in_any_order() {
        let vertex = "property double z\nproperty uchar red\nproperty double nx\n\
                      property double x\nproperty double ny\nproperty double y\n\
                      property double nz\n";
        let mut text = ply_header("ascii", vertex, 6, "uint vertex_index");
        for [x, y, z] in CORNERS {
            // Outward normals, twice unit length.
            let n = (DVec3::new(x, y, z) - 0.5) * 4.0;
            text.push_str(&format!("{z} 200 {} {x} {} {y} {}\n", n.x, n.y, n.z));
        }
        for q in QUADS {
            text.push_str(&format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]));
        }
        let m = read("doubles.ply", text).unwrap();
        assert_closed_cube(&m);
        assert_eq!(m.positions, cube_positions());
        let ns = m.normals.unwrap();
        for (p, n) in m.positions.iter().zip(&ns) {
            assert!((*n - (*p - 0.5).normalize()).length() < 1e-15, "{n}");
        }
    }

    fn small_ply(faces: &str, count: usize) -> String {
        format!(
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nelement face {count}\nproperty list uchar int vertex_indices\n\
             end_header\n0 0 0\n1 0 0\n0 1 0\n{faces}"
        )
    }

    #[test]
    fn ply_index_out_of_range() {
        // 9 header lines, 3 vertices, face 1: line 9 + 3 + 1 + 1.
        let e = fails("range.ply", small_ply("3 0 1 2\n3 0 1 7\n", 2));
        assert_eq!(e.line, Some(14));
        assert_eq!(
            e.message,
            "face 1: vertex index 7 out of range (3 vertices)"
        );
        assert_eq!(
            e.to_string(),
            format!(
                "{}, line 14: face 1: vertex index 7 out of range (3 vertices)",
                e.file.display()
            )
        );
        let e = fails("negative.ply", small_ply("3 0 -1 2\n", 1));
        assert_eq!(e.line, Some(13));
        assert_eq!(
            e.message,
            "face 0: vertex index -1 out of range (3 vertices)"
        );
        // Binary: the face is named, there is no line.
        let mut bytes = binary_cube(false);
        let last = bytes.len() - 4;
        bytes[last..].copy_from_slice(&99i32.to_le_bytes());
        let e = fails("range-bin.ply", bytes);
        assert_eq!(e.line, None);
        assert_eq!(
            e.message,
            "face 5: vertex index 99 out of range (8 vertices)"
        );
    }

    #[test]
    fn ply_nan_vertex_and_zero_faces() {
        let mut bytes = binary_cube(false);
        let header = ply_header("binary_little_endian", XYZ, 6, "int vertex_indices").len();
        // Vertex 2's y.
        let at = header + 2 * 12 + 4;
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = fails("nan.ply", bytes);
        assert_eq!(
            (e.line, e.message.as_str()),
            (None, "vertex 2 is not finite")
        );
        // ASCII overflows to infinity on its line.
        let text = small_ply("3 0 1 2\n", 1).replace("\n1 0 0\n", "\n1 1e39 0\n");
        let e = fails("inf.ply", text);
        assert_eq!(
            (e.line, e.message.as_str()),
            (Some(11), "vertex 1 is not finite")
        );
        let e = fails("nofaces.ply", small_ply("", 0));
        assert_eq!((e.line, e.message.as_str()), (None, "no faces"));
    }

    #[test]
    fn ply_missing_elements_and_malformed_files() {
        let e = fails(
            "noface.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
        );
        assert_eq!(
            (e.line, e.message.as_str()),
            (None, "no `element face` in the header")
        );
        let e = fails(
            "novertex.ply",
            "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
        );
        assert_eq!(
            (e.line, e.message.as_str()),
            (None, "no `element vertex` in the header")
        );
        let text = small_ply("3 0 1 2\n", 1).replace("property float y\n", "");
        let e = fails("noy.ply", text);
        assert_eq!(e.message, "the vertex element has no `y` property");
        let text = small_ply("3 0 1 2\n", 1).replace("vertex_indices", "corners");
        let e = fails("nolist.ply", text);
        assert!(e.message.contains("no `vertex_indices`"), "{e}");
        // The crate's own errors, with the line in ASCII.
        let e = fails(
            "badnumber.ply",
            small_ply("3 0 1 2\n", 1).replace("\n1 0 0\n", "\n1 x 0\n"),
        );
        assert_eq!(e.line, Some(11));
        assert_eq!(
            e.message,
            "malformed PLY: Couldn't read element line: `1 x 0`"
        );
        let e = fails("short.ply", small_ply("", 1));
        assert_eq!(e.line, Some(13));
        assert_eq!(
            e.message,
            "malformed PLY: Unexpected end of file while reading element 'face' (expected 1, got 0)"
        );
        let e = fails(
            "header.ply",
            "ply\nformat ascii 1.0\nelement vertex three\n",
        );
        assert_eq!(e.line, Some(3));
        assert_eq!(
            e.message,
            "malformed PLY: Couldn't parse line: `element vertex three`"
        );
        let e = fails("truncated.ply", &binary_cube(false)[..300]);
        assert_eq!(e.line, None);
        assert!(
            e.message
                .starts_with("malformed PLY: Unexpected end of file"),
            "{e}"
        );
        assert!(!e.message.contains('\n'), "{e}");
        let e = fails("junk.ply", "junk\n");
        assert_eq!(e.line, Some(1));
        assert_eq!(
            e.message,
            "malformed PLY: Expected magic number 'ply': `junk`"
        );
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
