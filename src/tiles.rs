//! Parts of an image rendered apart (`--region`, `--tile K/N`) and joined
//! again (`vitrum merge`): each part's PNG records where it lies in the
//! whole image and which render it belongs to, in a text chunk, and the
//! merge refuses a set with gaps, overlaps or parts of different renders.

use std::path::{Path, PathBuf};

use crate::Error;
use crate::image::Image;
use crate::render::Region;
use crate::scene::MAX_SIZE;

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

    /// The record in a chunk's text, or `None` where it is not one (see
    /// [`Part::parse_checked`] for what is wrong).
    pub fn parse(text: &str) -> Option<Self> {
        Self::parse_checked(text).ok()
    }

    /// The record in a chunk's text, checked: every field present and
    /// well-formed, the whole image's size within the render limits
    /// (1..=[`MAX_SIZE`] each way, as a scene's `width` and `height`), the
    /// region non-empty and inside it. The error says what is wrong,
    /// quoting at most a short, escaped piece of the text.
    pub fn parse_checked(text: &str) -> Result<Self, String> {
        let mut region = None;
        let mut size = None;
        let mut render = None;
        let numbers = |key: &str, value: &str, n: usize| -> Result<Vec<u32>, String> {
            let v: Option<Vec<u32>> = value.split(',').map(|n| n.parse().ok()).collect();
            v.filter(|v| v.len() == n).ok_or_else(|| {
                format!(
                    "`{key}={}` is not {n} whole numbers (0..=4294967295) separated by commas",
                    quote(value)
                )
            })
        };
        for field in text.split_whitespace() {
            let Some((key, value)) = field.split_once('=') else {
                return Err(format!("`{}` is not a key=value field", quote(field)));
            };
            match key {
                "region" => {
                    let n = numbers(key, value, 4)?;
                    region = Some(Region {
                        x: n[0],
                        y: n[1],
                        width: n[2],
                        height: n[3],
                    });
                }
                "size" => {
                    let n = numbers(key, value, 2)?;
                    size = Some((n[0], n[1]));
                }
                "render" => {
                    // An id as [`render_id`] writes it: printable ASCII, short.
                    if value.is_empty()
                        || value.len() > 64
                        || !value.bytes().all(|b| b.is_ascii_graphic())
                    {
                        return Err(format!(
                            "`render={}` is not a render id (1 to 64 printable ASCII characters)",
                            quote(value)
                        ));
                    }
                    render = Some(value.to_string());
                }
                _ => {}
            }
        }
        let missing = |key: &str| format!("it has no `{key}=` field");
        let (width, height) = size.ok_or_else(|| missing("size"))?;
        let region = region.ok_or_else(|| missing("region"))?;
        let render = render.ok_or_else(|| missing("render"))?;
        if !(1..=MAX_SIZE).contains(&width) || !(1..=MAX_SIZE).contains(&height) {
            return Err(format!(
                "size={width},{height}: an image is 1..={MAX_SIZE} pixels each way"
            ));
        }
        let r = region;
        if !r.fits(width, height) {
            return Err(format!(
                "region={},{},{},{} is not a non-empty region inside the {width}x{height} image (size=)",
                r.x, r.y, r.width, r.height
            ));
        }
        Ok(Part {
            region,
            width,
            height,
            render,
        })
    }
}

/// A piece of a chunk's text as a message quotes it: at most 40
/// characters, control characters escaped.
fn quote(text: &str) -> String {
    crate::error::escaped(text, 40)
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
    #[error("{}: its `{KEYWORD}` text chunk is not one vitrum writes: {message}", file.display())]
    BadChunk { file: PathBuf, message: String },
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
    let file = std::fs::File::open(path).map_err(|e| MergeError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    decode_part(path, std::io::BufReader::new(file))
}

/// Reads a part from the bytes of a PNG file named `name`, as
/// [`read_part`] reads the file: the same checks and errors, naming `name`.
pub fn read_part_bytes(name: &Path, bytes: &[u8]) -> Result<(Part, Image), MergeError> {
    decode_part(name, std::io::Cursor::new(bytes))
}

/// The record is read and checked from the PNG's header chunks before
/// anything is allocated for its pixels.
fn decode_part<R: std::io::BufRead + std::io::Seek>(
    path: &Path,
    input: R,
) -> Result<(Part, Image), MergeError> {
    let read_error = |message: String| MergeError::Read {
        file: path.to_path_buf(),
        message,
    };
    let decoder = png::Decoder::new(input);
    let mut reader = decoder
        .read_info()
        .map_err(|e| read_error(format!("not a readable PNG: {e}")))?;
    let text = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == KEYWORD)
        .map(|t| t.text.clone())
        .ok_or_else(|| MergeError::NotAPart {
            file: path.to_path_buf(),
        })?;
    let part = Part::parse_checked(&text).map_err(|message| MergeError::BadChunk {
        file: path.to_path_buf(),
        message,
    })?;
    let (w, h) = (reader.info().width, reader.info().height);
    if (w, h) != (part.region.width, part.region.height) {
        return Err(MergeError::WrongSize {
            file: path.to_path_buf(),
            w,
            h,
            region_w: part.region.width,
            region_h: part.region.height,
        });
    }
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
    // Overlaps and gaps are found from the regions alone, before the whole
    // image is allocated: a part's record may ask for any size up to the
    // render limits. The first overlap is the one a row-major scan of the
    // parts in order meets first.
    let mut overlap: Option<(u32, u32, usize, usize)> = None;
    for (k, (_, p, _)) in parts.iter().enumerate() {
        for (i, (_, q, _)) in parts[..k].iter().enumerate() {
            if let Some((x, y)) = intersection(p.region, q.region)
                && overlap.is_none_or(|(ox, oy, ..)| (y, x) < (oy, ox))
            {
                overlap = Some((x, y, i, k));
            }
        }
        if let Some((x, y, i, k)) = overlap {
            return Err(MergeError::Overlap {
                first: parts[i].0.clone(),
                second: parts[k].0.clone(),
                x,
                y,
            });
        }
    }
    let covered: u64 = parts.iter().map(|(_, p, _)| p.region.pixels()).sum();
    let total = u64::from(w) * u64::from(h);
    if covered < total {
        return Err(gap(parts, w, h, total - covered));
    }
    let mut rgb8 = crate::image::blank_rgb8(w, h).map_err(|e| MergeError::Read {
        file: first_file.clone(),
        message: e.to_string(),
    })?;
    for (_, p, image) in parts {
        let r = p.region;
        for row in 0..r.height {
            let y = r.y + row;
            let from = row as usize * r.width as usize * 3;
            let to = (y as usize * w as usize + r.x as usize) * 3;
            let len = r.width as usize * 3;
            rgb8[to..to + len].copy_from_slice(&image.rgb8[from..from + len]);
        }
    }
    Ok(Image::from_rgb8(w, h, rgb8))
}

/// The top-left pixel of two regions' intersection, if they intersect.
fn intersection(a: Region, b: Region) -> Option<(u32, u32)> {
    let end = |start: u32, len: u32| u64::from(start) + u64::from(len);
    let x = a.x.max(b.x);
    let y = a.y.max(b.y);
    let inside = u64::from(x) < end(a.x, a.width).min(end(b.x, b.width))
        && u64::from(y) < end(a.y, a.height).min(end(b.y, b.height));
    inside.then_some((x, y))
}

/// The gap error for parts that do not overlap and leave `count` pixels
/// of the `w`x`h` image uncovered: the first such pixel in row-major
/// order, and the rows no part touches.
fn gap(parts: &[(PathBuf, Part, Image)], w: u32, h: u32, count: u64) -> MergeError {
    let in_row = |y: u32| {
        let mut spans: Vec<(u32, u32)> = parts
            .iter()
            .map(|(_, p, _)| p.region)
            .filter(|r| r.y <= y && u64::from(y) < u64::from(r.y) + u64::from(r.height))
            .map(|r| (r.x, r.x + r.width))
            .collect();
        spans.sort_unstable();
        spans
    };
    let mut first = None;
    let mut empty_rows = Vec::new();
    for y in 0..h {
        let spans = in_row(y);
        if spans.is_empty() {
            empty_rows.push(y);
        }
        if first.is_none() {
            // Spans do not overlap: the first that does not start where
            // the covered prefix ends leaves a hole there.
            let mut x = 0;
            for (a, b) in &spans {
                if *a > x {
                    break;
                }
                x = x.max(*b);
            }
            if x < w {
                first = Some((x, y));
            }
        }
    }
    let (x, y) = first.expect("fewer pixels covered than the image has leaves one uncovered");
    let rows = match empty_rows.first() {
        Some(r) => format!("; {} whole rows empty, the first row {r}", empty_rows.len()),
        None => String::new(),
    };
    MergeError::Gap {
        count,
        width: w,
        height: h,
        x,
        y,
        rows,
    }
}
