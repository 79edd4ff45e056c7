//! Parts of an image rendered apart (`--region`, `--tile K/N`) and joined
//! again (`vitrum merge`): each part's PNG records where it lies in the
//! whole image and which render it belongs to, in a text chunk, and the
//! merge refuses a set with gaps, overlaps or parts of different renders.

use std::path::{Path, PathBuf};

use crate::Error;
use crate::image::Image;
use crate::render::Region;

/// The PNG text chunk's keyword.
pub const KEYWORD: &str = "vitrum-part";

/// Where a part lies and whose it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    pub region: Region,
    /// The whole image's size.
    pub width: u32,
    pub height: u32,
    /// Identifies the render: the scene's text, its render settings and the
    /// backend, hashed ([`render_id`]).
    pub render: String,
}

/// FNV-1a, 64 bits: a stable hash (the same on every machine and build,
/// which `std`'s hasher does not promise).
fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The identity of a render: `scene_text` (the scene file's bytes or a
/// built-in's TOML), the settings that change its pixels and the backend.
pub fn render_id(scene_text: &[u8], settings: &str, backend: &str) -> String {
    let mut h = fnv1a(scene_text, 0xcbf2_9ce4_8422_2325);
    h = fnv1a(b"\0", h);
    h = fnv1a(settings.as_bytes(), h);
    h = fnv1a(b"\0", h);
    h = fnv1a(backend.as_bytes(), h);
    format!("{h:016x}-{backend}")
}

impl Part {
    /// The chunk's text: `region=X,Y,W,H size=W,H render=ID`.
    pub fn to_text(&self) -> String {
        let r = self.region;
        format!(
            "region={},{},{},{} size={},{} render={}",
            r.x, r.y, r.width, r.height, self.width, self.height, self.render
        )
    }

    pub fn parse(text: &str) -> Option<Self> {
        let mut region = None;
        let mut size = None;
        let mut render = None;
        let numbers =
            |v: &str| -> Option<Vec<u32>> { v.split(',').map(|n| n.parse().ok()).collect() };
        for field in text.split_whitespace() {
            let (key, value) = field.split_once('=')?;
            match key {
                "region" => {
                    let n = numbers(value)?;
                    let [x, y, width, height] = n[..] else {
                        return None;
                    };
                    region = Some(Region {
                        x,
                        y,
                        width,
                        height,
                    });
                }
                "size" => {
                    let n = numbers(value)?;
                    let [w, h] = n[..] else { return None };
                    size = Some((w, h));
                }
                "render" => render = Some(value.to_string()),
                _ => {}
            }
        }
        let (width, height) = size?;
        let part = Part {
            region: region?,
            width,
            height,
            render: render?,
        };
        part.region.fits(width, height).then_some(part)
    }
}

/// Writes a part: its pixels as PNG with the [`Part`] in a text chunk,
/// atomically like [`Image::save`].
pub fn save_part(
    path: &Path,
    image: &Image,
    part: &Part,
    encoding: crate::scene::Encoding,
) -> Result<(), Error> {
    if !path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        return Err(Error::Setting {
            key: "--output".into(),
            message: format!(
                "{}: a part of an image (--region, --tile) is written as .png, whose text \
                 chunk records its position for `vitrum merge`",
                path.display()
            ),
        });
    }
    image.save_png(path, &[(KEYWORD, part.to_text())], encoding)
}

/// Why a set of parts does not make one image.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{}: {message}", file.display())]
    Read { file: PathBuf, message: String },
    #[error("{}: not a part of a vitrum render (no `{KEYWORD}` text chunk; render it with --region or --tile)", file.display())]
    NotAPart { file: PathBuf },
    #[error("{}: its {w}x{h} pixels do not match the {region_w}x{region_h} region it records", file.display())]
    WrongSize {
        file: PathBuf,
        w: u32,
        h: u32,
        region_w: u32,
        region_h: u32,
    },
    #[error("mixed renders: {} is of render {b} ({b_w}x{b_h}), {} of render {a} ({a_w}x{a_h})", second.display(), first.display())]
    Mixed {
        first: PathBuf,
        a: String,
        a_w: u32,
        a_h: u32,
        second: PathBuf,
        b: String,
        b_w: u32,
        b_h: u32,
    },
    #[error("overlap: {} and {} both cover pixel ({x}, {y})", first.display(), second.display())]
    Overlap {
        first: PathBuf,
        second: PathBuf,
        x: u32,
        y: u32,
    },
    #[error(
        "gap: {count} pixels of the {width}x{height} image are in no part, the first at ({x}, {y}){rows}"
    )]
    Gap {
        count: u64,
        width: u32,
        height: u32,
        x: u32,
        y: u32,
        rows: String,
    },
    #[error("no parts given")]
    Empty,
}

/// Reads a part's pixels and its record.
pub fn read_part(path: &Path) -> Result<(Part, Image), MergeError> {
    let read_error = |message: String| MergeError::Read {
        file: path.to_path_buf(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| read_error(e.to_string()))?;
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder
        .read_info()
        .map_err(|e| read_error(format!("not a readable PNG: {e}")))?;
    let text = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == KEYWORD)
        .map(|t| t.text.clone());
    let part = text
        .as_deref()
        .and_then(Part::parse)
        .ok_or_else(|| MergeError::NotAPart {
            file: path.to_path_buf(),
        })?;
    let mut buf = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or_else(|| read_error("too large".into()))?
    ];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| read_error(format!("not a readable PNG: {e}")))?;
    if frame.color_type != png::ColorType::Rgb || frame.bit_depth != png::BitDepth::Eight {
        return Err(read_error("not an 8-bit RGB PNG".into()));
    }
    buf.truncate(frame.buffer_size());
    if (frame.width, frame.height) != (part.region.width, part.region.height) {
        return Err(MergeError::WrongSize {
            file: path.to_path_buf(),
            w: frame.width,
            h: frame.height,
            region_w: part.region.width,
            region_h: part.region.height,
        });
    }
    Ok((part, Image::from_rgb8(frame.width, frame.height, buf)))
}

/// Joins parts into the whole image they cover: all of one render, every
/// pixel in exactly one part.
pub fn merge(parts: &[(PathBuf, Part, Image)]) -> Result<Image, MergeError> {
    let Some((first_file, first, _)) = parts.first() else {
        return Err(MergeError::Empty);
    };
    for (file, p, _) in parts {
        if (&p.render, p.width, p.height) != (&first.render, first.width, first.height) {
            return Err(MergeError::Mixed {
                first: first_file.clone(),
                a: first.render.clone(),
                a_w: first.width,
                a_h: first.height,
                second: file.clone(),
                b: p.render.clone(),
                b_w: p.width,
                b_h: p.height,
            });
        }
    }
    let (w, h) = (first.width, first.height);
    let mut owner: Vec<u32> = vec![u32::MAX; w as usize * h as usize];
    let mut rgb8 = crate::image::blank_rgb8(w, h).map_err(|e| MergeError::Read {
        file: first_file.clone(),
        message: e.to_string(),
    })?;
    for (k, (file, p, image)) in parts.iter().enumerate() {
        let r = p.region;
        for row in 0..r.height {
            let y = r.y + row;
            for col in 0..r.width {
                let x = r.x + col;
                let at = y as usize * w as usize + x as usize;
                if owner[at] != u32::MAX {
                    return Err(MergeError::Overlap {
                        first: parts[owner[at] as usize].0.clone(),
                        second: file.clone(),
                        x,
                        y,
                    });
                }
                owner[at] = k as u32;
            }
            let from = row as usize * r.width as usize * 3;
            let to = (y as usize * w as usize + r.x as usize) * 3;
            let len = r.width as usize * 3;
            rgb8[to..to + len].copy_from_slice(&image.rgb8[from..from + len]);
        }
    }
    let missing = owner.iter().filter(|&&o| o == u32::MAX).count() as u64;
    if let Some(at) = owner.iter().position(|&o| o == u32::MAX) {
        let empty_rows: Vec<u32> = (0..h)
            .filter(|&y| {
                owner[y as usize * w as usize..(y as usize + 1) * w as usize]
                    .iter()
                    .all(|&o| o == u32::MAX)
            })
            .collect();
        let rows = match empty_rows.first() {
            Some(r) => format!("; {} whole rows empty, the first row {r}", empty_rows.len()),
            None => String::new(),
        };
        return Err(MergeError::Gap {
            count: missing,
            width: w,
            height: h,
            x: (at % w as usize) as u32,
            y: (at / w as usize) as u32,
            rows,
        });
    }
    Ok(Image::from_rgb8(w, h, rgb8))
}
