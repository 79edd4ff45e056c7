//! PLY, ASCII and binary, through ply-rs-bw: the header checked for what a
//! mesh needs and for the limits, then the elements in order so that an
//! ASCII file's errors name their line.

use std::io::{BufRead, Cursor};

use glam::DVec3;
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{
    Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::{Fail, MAX_FILE_TRIANGLES, MAX_FILE_VERTICES, QUOTED_CHARS, RawMesh, plural, quote};
use crate::error::escaped;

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
/// goes into [`super::MeshError::line`]), followed by the line's text where there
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
pub(super) fn precheck_ply(r: &mut dyn BufRead) -> Result<(), Fail> {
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
pub(super) fn read_ply(bytes: &[u8]) -> Result<RawMesh, Fail> {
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
    use super::super::tests::*;
    use glam::DVec3;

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
}
