//! The bytes of a glTF asset: the GLB container, buffers and images from
//! the BIN chunk, `data:` URIs or files beside the asset, and accessors
//! read with every offset, stride and count checked against the bytes that
//! are there (the glTF crate's own readers index and assert instead, which
//! a malformed file would turn into a panic).

use std::path::{Path, PathBuf};

use ::gltf::accessor::{DataType, Dimensions};

/// Largest glTF or GLB file, and largest buffer or image file, read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most elements one accessor may hold (three vertices per triangle of the
/// scene-wide mesh limit), checked before anything is allocated for them.
pub const MAX_ELEMENTS: usize = 3 * super::super::load::MAX_MESH_TRIANGLES;

/// The JSON text and, for a GLB, its BIN chunk.
pub struct Container {
    pub json: Vec<u8>,
    pub bin: Option<Vec<u8>>,
}

/// Reads a file of at most [`MAX_FILE_BYTES`].
pub fn read_file(path: &Path, what: &str) -> Result<Vec<u8>, String> {
    let size = std::fs::metadata(path)
        .map_err(|e| format!("cannot read {what} {}: {e}", path.display()))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(format!(
            "{what} {} is {size} bytes: at most {MAX_FILE_BYTES} are read",
            path.display()
        ));
    }
    std::fs::read(path).map_err(|e| format!("cannot read {what} {}: {e}", path.display()))
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a GLB (magic `glTF`, version 2, a JSON chunk, an optional BIN
/// chunk) or takes the whole file as JSON (a UTF-8 byte order mark dropped).
/// A file named `.glb` (`glb`) must be a GLB: one that does not start with
/// the magic is refused as such rather than parsed as JSON.
pub fn container(bytes: Vec<u8>, glb: bool) -> Result<Container, String> {
    if glb && !bytes.starts_with(b"glTF") {
        let magic = &bytes[..bytes.len().min(4)];
        let shown: String = magic
            .iter()
            .map(|&b| match b {
                b'"' | b'\\' => format!("\\{}", b as char),
                0x20..=0x7e => (b as char).to_string(),
                _ => format!("\\x{b:02x}"),
            })
            .collect();
        let hex: String = magic.iter().map(|b| format!("{b:02x}")).collect();
        return Err(if magic.is_empty() {
            "not a GLB file (it is empty; a GLB starts with the magic \"glTF\")".to_string()
        } else {
            format!(
                "not a GLB file (magic \"{shown}\", bytes {hex}; a GLB starts with \"glTF\", bytes 676c5446)"
            )
        });
    }
    if !bytes.starts_with(b"glTF") {
        let json = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
            Some(rest) => rest.to_vec(),
            None => bytes,
        };
        return Ok(Container { json, bin: None });
    }
    let version = u32_at(&bytes, 4).ok_or("GLB header is cut short")?;
    if version != 2 {
        return Err(format!("GLB version {version}: only glTF 2.0 is read"));
    }
    let length = u32_at(&bytes, 8).ok_or("GLB header is cut short")? as usize;
    if length > bytes.len() || length < 20 {
        return Err(format!(
            "GLB header gives a length of {length} bytes, the file has {}",
            bytes.len()
        ));
    }
    let chunk = |at: usize| -> Result<Option<(u32, &[u8])>, String> {
        if at >= length {
            return Ok(None);
        }
        let (len, kind) = match (u32_at(&bytes, at), u32_at(&bytes, at + 4)) {
            (Some(l), Some(k)) if at + 8 <= length => (l as usize, k),
            _ => return Err(format!("GLB chunk header at byte {at} is cut short")),
        };
        let data = bytes
            .get(at + 8..)
            .and_then(|b| b.get(..len))
            .filter(|_| at + 8 + len <= length)
            .ok_or_else(|| format!("GLB chunk at byte {at} runs past the end ({len} bytes)"))?;
        Ok(Some((kind, data)))
    };
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    let (kind, json) = chunk(12)?.ok_or("GLB has no JSON chunk")?;
    if kind != JSON {
        return Err(format!(
            "GLB's first chunk is of type {kind:#010x}, not JSON"
        ));
    }
    let next = 12 + 8 + json.len().next_multiple_of(4);
    let bin = match chunk(next)? {
        Some((BIN, data)) => Some(data.to_vec()),
        // Chunks of unknown types are skipped, as the GLB format asks.
        _ => None,
    };
    Ok(Container {
        json: json.to_vec(),
        bin,
    })
}

/// Standard base64 (RFC 4648), padding optional, no line breaks.
fn base64(text: &str) -> Result<Vec<u8>, String> {
    let text = text.trim_end_matches('=');
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    let (mut acc, mut bits) = (0u32, 0);
    for (i, c) in text.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return Err(format!("base64 data has a stray byte {c:#04x} at {i}")),
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits >= 6 {
        return Err("base64 data ends in the middle of a byte".into());
    }
    Ok(out)
}

/// `%XX` escapes decoded (a URI's relative path).
fn percent_decode(uri: &str) -> Result<String, String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("URI \"{uri}\" has a malformed %-escape"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("URI \"{uri}\" does not decode to UTF-8"))
}

/// Where a URI's bytes are: inline (`data:`), or a file relative to `base`.
pub enum Location {
    Inline(Vec<u8>),
    File(PathBuf),
}

/// Resolves a buffer's or image's URI: a base64 `data:` URI or a relative
/// path (other schemes are refused).
pub fn locate(uri: &str, base: &Path) -> Result<Location, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or("a data: URI must be base64 (\";base64,\")")?;
        return Ok(Location::Inline(base64(data)?));
    }
    let scheme = uri.split_once(':').map(|(s, _)| s);
    // A one-letter "scheme" is a Windows drive.
    if let Some(s) = scheme.filter(|s| s.len() > 1 && !s.contains(['/', '\\'])) {
        return Err(format!(
            "URI \"{uri}\": the {s}: scheme is not read (only data: URIs and relative paths)"
        ));
    }
    Ok(Location::File(base.join(percent_decode(uri)?)))
}

/// The bytes of a buffer view, checked against its buffer.
pub fn view_bytes<'b>(
    view: &::gltf::buffer::View<'_>,
    buffers: &'b [Vec<u8>],
) -> Result<&'b [u8], String> {
    let data = &buffers[view.buffer().index()];
    view.offset()
        .checked_add(view.length())
        .and_then(|end| data.get(view.offset()..end))
        .ok_or_else(|| {
            format!(
                "bufferViews[{}] (bytes {}..+{}) runs past the end of buffers[{}] ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                data.len()
            )
        })
}

/// Bytes of one component.
fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// One component at the start of `b` as f64, normalised as the glTF
/// specification's table says when `normalized`.
fn component(t: DataType, normalized: bool, b: &[u8]) -> f64 {
    let raw = match t {
        DataType::I8 => f64::from(b[0] as i8),
        DataType::U8 => f64::from(b[0]),
        DataType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        DataType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        DataType::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DataType::F32 => return f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    };
    if !normalized {
        return raw;
    }
    match t {
        DataType::I8 => (raw / 127.0).max(-1.0),
        DataType::U8 => raw / 255.0,
        DataType::I16 => (raw / 32767.0).max(-1.0),
        DataType::U16 => raw / 65535.0,
        _ => raw,
    }
}

/// `count` elements of `n` components each from `bytes`, the first at
/// `offset`, one every `stride` bytes; every byte checked to be there.
fn strided(
    bytes: &[u8],
    offset: usize,
    stride: usize,
    count: usize,
    n: usize,
    t: DataType,
    normalized: bool,
) -> Result<Vec<f64>, String> {
    let size = component_size(t);
    let element = n * size;
    let end = count
        .checked_sub(1)
        .and_then(|k| k.checked_mul(stride))
        .and_then(|x| x.checked_add(offset))
        .and_then(|x| x.checked_add(element));
    match end {
        Some(end) if end <= bytes.len() => {}
        _ => {
            return Err(format!(
                "{count} elements of {element} bytes every {stride} from byte {offset} do not fit in its {} bytes",
                bytes.len()
            ));
        }
    }
    let mut out = Vec::with_capacity(count * n);
    for k in 0..count {
        let at = offset + k * stride;
        for c in 0..n {
            out.push(component(t, normalized, &bytes[at + c * size..]));
        }
    }
    Ok(out)
}

/// An accessor's elements as flat f64 components (`count * n`), `n` the
/// components of its type (SCALAR 1, VEC2 2, VEC3 3; others are refused:
/// no attribute vitrum reads has them), sparse substitutions applied.
pub fn read(acc: &::gltf::Accessor<'_>, buffers: &[Vec<u8>]) -> Result<Vec<f64>, String> {
    let n = match acc.dimensions() {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        other => return Err(format!("accessor type {other:?} is not one vitrum reads")),
    };
    let (count, t, normalized) = (acc.count(), acc.data_type(), acc.normalized());
    if count == 0 || count > MAX_ELEMENTS {
        return Err(format!(
            "count {count}: an accessor holds 1..={MAX_ELEMENTS} elements here"
        ));
    }
    let element = n * component_size(t);
    let mut out = match acc.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(element);
            if stride < element {
                return Err(format!(
                    "bufferViews[{}].byteStride {stride} is less than the element's {element} bytes",
                    view.index()
                ));
            }
            strided(
                view_bytes(&view, buffers)?,
                acc.offset(),
                stride,
                count,
                n,
                t,
                normalized,
            )?
        }
        // No buffer view: zeros, unless sparse values replace some.
        None => vec![0.0; count * n],
    };
    if let Some(sparse) = acc.sparse() {
        let m = sparse.count();
        if m == 0 || m > count {
            return Err(format!("sparse.count {m} must be in 1..={count}"));
        }
        let idx = sparse.indices();
        let it = match idx.index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            ::gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            ::gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let size = component_size(it);
        let indices = strided(
            view_bytes(&idx.view(), buffers)?,
            idx.offset(),
            size,
            m,
            1,
            it,
            false,
        )
        .map_err(|e| format!("sparse.indices: {e}"))?;
        let vals = sparse.values();
        let values = strided(
            view_bytes(&vals.view(), buffers)?,
            vals.offset(),
            element,
            m,
            n,
            t,
            normalized,
        )
        .map_err(|e| format!("sparse.values: {e}"))?;
        for (k, &i) in indices.iter().enumerate() {
            let i = i as usize;
            if i >= count {
                return Err(format!("sparse index {i} is not below the count {count}"));
            }
            out[i * n..(i + 1) * n].copy_from_slice(&values[k * n..(k + 1) * n]);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding_and_refuses_stray_bytes() {
        assert_eq!(base64("TWFu").unwrap(), b"Man");
        assert_eq!(base64("TWE=").unwrap(), b"Ma");
        assert_eq!(base64("TQ").unwrap(), b"M");
        assert_eq!(base64("").unwrap(), b"");
        assert!(base64("TW!u").is_err());
        assert!(base64("T").is_err());
    }

    #[test]
    fn uris_resolve_to_inline_data_or_files_and_other_schemes_are_refused() {
        let base = Path::new("/d");
        match locate("data:application/octet-stream;base64,AAE=", base).unwrap() {
            Location::Inline(b) => assert_eq!(b, [0, 1]),
            Location::File(_) => panic!("inline expected"),
        }
        match locate("a%20b.bin", base).unwrap() {
            Location::File(p) => assert_eq!(p, Path::new("/d/a b.bin")),
            Location::Inline(_) => panic!("file expected"),
        }
        assert!(locate("https://example.org/x.bin", base).is_err());
        assert!(locate("x%zz.bin", base).is_err());
        assert!(locate("x%ff.bin", base).is_err());
    }

    #[test]
    fn glb_containers_are_checked_before_they_are_split() {
        assert!(container(b"glTF\x02\0\0\0\x05\0\0\0".to_vec(), true).is_err());
        assert!(container(b"glTF\x01\0\0\0\x14\0\0\0\0\0\0\0\0\0\0\0".to_vec(), true).is_err());
        // A JSON chunk of 4 bytes "{}  ", no BIN.
        let mut glb = b"glTF\x02\0\0\0\x18\0\0\0\x04\0\0\0JSON{}  ".to_vec();
        let c = container(glb.clone(), true).unwrap();
        assert_eq!(c.json, b"{}  ");
        assert!(c.bin.is_none());
        // A chunk longer than the file says it is.
        glb[12] = 0xff;
        assert!(container(glb, true).is_err());
        // Named .glb but not one: the magic is named, not parsed as JSON.
        let e = container(b"{\"asset\":{}}".to_vec(), true).err().unwrap();
        assert!(e.starts_with("not a GLB file (magic \"{\\\"as\""), "{e}");
        assert!(container(b"{}".to_vec(), false).is_ok());
    }
}
