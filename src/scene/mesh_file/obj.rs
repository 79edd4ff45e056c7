//! Wavefront OBJ: a streaming first pass that refuses a file over the
//! limits, a line-by-line check that gives each problem its line, then tobj.

use std::io::BufRead;

use glam::DVec3;

use super::{Fail, MAX_FILE_TRIANGLES, MAX_FILE_VERTICES, RawMesh, plural, quote};

/// Counts an OBJ's `v` lines and its faces' triangles (fan-triangulated)
/// as the bytes stream past, keeping none of them, and refuses the file on
/// the line where a count passes [`MAX_FILE_VERTICES`] or
/// [`MAX_FILE_TRIANGLES`]: a file far over the limits costs a read, not
/// the memory of parsing it.
pub(super) fn precheck_obj(r: &mut dyn BufRead) -> Result<(), Fail> {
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
pub(super) fn read_obj(bytes: &[u8]) -> Result<RawMesh, Fail> {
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

#[cfg(test)]
mod tests {
    use super::super::tests::*;
    use glam::DVec3;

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
}
