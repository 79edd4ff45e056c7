//! The file readers under hostile input (docs/bad-input.md): forged
//! `vitrum-part` chunks, meshes over the limits (refused before their data
//! is held in memory), messages that quote a file's text (short, escaped),
//! a glTF camera whose aspect ratio asks for an impossible height, a `.glb`
//! that is not one, and environment files that are cut short or of another
//! format. Each error is one line naming the file; no run leaves an output.
//! The regression inputs the fuzz targets found are at the end.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use vitrum::scene::{EnvImage, MeshData, env_file, load_gltf, read_mesh};

/// Peak memory allowed a run refused for its size. The runs that motivated
/// these tests took 1.8 to 2.7 GB; a refusal before the data is read takes
/// tens of MB (the process itself, the 60 MB buffer in the glTF case).
const PEAK_BOUND_KB: u64 = 500 * 1024;

/// A folder under the temp dir, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("vitrum-harden-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }

    fn path(&self) -> &Path {
        &self.0
    }

    fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, contents).unwrap();
        p
    }

    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// What a refused run of the vitrum binary left: its stderr and the
/// highest VmHWM (peak resident set, kB) seen while it ran.
struct Refused {
    stderr: String,
    peak_kb: u64,
}

/// The peak resident set of a running process, from /proc (Linux).
fn vm_hwm_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Runs vitrum in `dir`, expects exit code 1, one `error:` line and no new
/// file, and watches its peak memory as it runs. The peak is polled: the
/// allocations these tests guard against fill gigabytes page by page, far
/// longer than the polling interval.
fn refused(dir: &TempDir, args: &[&str]) -> Refused {
    let before = dir.entries();
    let mut child = Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(args)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr_pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        stderr_pipe.read_to_string(&mut s).unwrap();
        s
    });
    let mut peak_kb = 0;
    let status = loop {
        if let Some(kb) = vm_hwm_kb(child.id()) {
            peak_kb = peak_kb.max(kb);
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    let stderr = reader.join().unwrap();
    assert_eq!(status.code(), Some(1), "exit code; stderr: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "one error line: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(dir.entries(), before, "no output or temporary file is left");
    Refused { stderr, peak_kb }
}

// ------------------------------------------------------------ part chunks

/// A PNG of `w`x`h` RGB pixels carrying `chunk` as its `vitrum-part` text.
fn part_png(w: u32, h: u32, chunk: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    {
        let mut e = png::Encoder::new(&mut bytes, w, h);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        e.add_text_chunk(vitrum::tiles::KEYWORD.to_string(), chunk.to_string())
            .unwrap();
        let mut writer = e.write_header().unwrap();
        writer
            .write_image_data(&vec![90; (w * h * 3) as usize])
            .unwrap();
    }
    bytes
}

#[test]
fn a_forged_part_size_is_refused_by_the_render_limits_before_allocating() {
    let d = TempDir::new("forged-size");
    for size in ["100000,100000", "4294967295,4294967295", "16385,4"] {
        d.write(
            "forged.png",
            part_png(4, 4, &format!("region=0,0,4,4 size={size} render=abc-cpu")),
        );
        let r = refused(&d, &["merge", "forged.png", "-o", "m.png"]);
        assert!(
            r.stderr.contains(&format!(
                "forged.png: its `vitrum-part` text chunk is not one vitrum writes: size={size}: an image is 1..=16384 pixels each way"
            )),
            "{}",
            r.stderr
        );
        assert!(r.peak_kb < PEAK_BOUND_KB, "{size}: peak {} kB", r.peak_kb);
    }
}

#[test]
fn a_gap_in_the_largest_image_is_found_without_allocating_it() {
    let d = TempDir::new("forged-gap");
    d.write(
        "corner.png",
        part_png(4, 4, "region=0,0,4,4 size=16384,16384 render=abc-cpu"),
    );
    let r = refused(&d, &["merge", "corner.png", "-o", "m.png"]);
    assert!(
        r.stderr.contains(
            "gap: 268435440 pixels of the 16384x16384 image are in no part, the first at (4, 0); 16380 whole rows empty, the first row 4"
        ),
        "{}",
        r.stderr
    );
    assert!(r.peak_kb < PEAK_BOUND_KB, "peak {} kB", r.peak_kb);
}

#[test]
fn overlaps_and_gaps_found_from_the_regions_are_those_a_scan_finds() {
    use vitrum::tiles::{MergeError, Part, merge};
    let part = |x, y, w, h, name: &str| {
        let p = Part::parse_checked(&format!("region={x},{y},{w},{h} size=6,4 render=r")).unwrap();
        let image = vitrum::Image::from_rgb8(w, h, vec![1; (w * h * 3) as usize]);
        (PathBuf::from(name), p, image)
    };
    // b overlaps a from (3, 1), c overlaps a at (2, 2): b is met first.
    let parts = [
        part(0, 0, 4, 4, "a"),
        part(3, 1, 3, 3, "b"),
        part(2, 2, 1, 1, "c"),
    ];
    match merge(&parts) {
        Err(MergeError::Overlap {
            first,
            second,
            x,
            y,
        }) => assert_eq!(
            (first, second, x, y),
            (PathBuf::from("a"), PathBuf::from("b"), 3, 1)
        ),
        other => panic!("{:?}", other.map(|_| ())),
    }
    // Rows 0..2 covered but for (5, 1); rows 2 and 3 empty.
    let parts = [part(0, 0, 6, 1, "top"), part(0, 1, 5, 1, "short")];
    let e = merge(&parts).err().unwrap().to_string();
    assert_eq!(
        e,
        "gap: 13 pixels of the 6x4 image are in no part, the first at (5, 1); 2 whole rows empty, the first row 2"
    );
    // Covered exactly: merged.
    let parts = [part(0, 0, 6, 2, "top"), part(0, 2, 6, 2, "bottom")];
    assert_eq!(merge(&parts).unwrap().width, 6);
}

#[test]
fn a_chunk_that_is_there_but_wrong_says_what_is_wrong_with_it() {
    let d = TempDir::new("forged-region");
    let cases = [
        (
            "region=10,10,4,4 size=8,8 render=x",
            "region=10,10,4,4 is not a non-empty region inside the 8x8 image",
        ),
        ("region=0,0,4,4 render=x", "it has no `size=` field"),
        (
            "region=0,0,4 size=8,8 render=x",
            "`region=0,0,4` is not 4 whole numbers",
        ),
        (
            "region=0,0,4,4 size=8,8 render=x junk\u{1b}[31m",
            "`junk\\u{1b}[31m` is not a key=value field",
        ),
    ];
    for (chunk, says) in cases {
        d.write("part.png", part_png(4, 4, chunk));
        let r = refused(&d, &["merge", "part.png", "-o", "m.png"]);
        assert!(
            r.stderr
                .contains("part.png: its `vitrum-part` text chunk is not one vitrum writes: "),
            "{chunk}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(says), "{chunk}: {}", r.stderr);
        assert!(!r.stderr.contains("no `vitrum-part`"), "{}", r.stderr);
        assert!(!r.stderr.contains('\u{1b}'), "{}", r.stderr);
    }
}

// ------------------------------------------------------------ mesh limits

/// A scene holding one mesh object, `file`, under a light.
fn mesh_scene(file: &str) -> String {
    format!(
        "[render]\nwidth = 8\nheight = 6\n\n[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\n\
         azimuth = 30.0\nelevation = 20.0\nfov = 40.0\n\n[[lights]]\nposition = [4.0, -4.0, 7.0]\n\
         intensity = [1.0, 1.0, 1.0]\n\n[materials.white]\ncolor = [0.8, 0.8, 0.8]\n\n\
         [[objects]]\ntype = \"mesh\"\nfile = \"{file}\"\nmaterial = \"white\"\n"
    )
}

#[test]
fn an_obj_over_the_triangle_limit_is_refused_on_the_line_that_passes_it() {
    let d = TempDir::new("obj-limit");
    // A fan about vertex 1 that alternates 2 and 3: every triangle has an
    // area (the windings alternate), two bytes each. Lines of 1000001
    // triangles pass the limit on the 20th, line 23 (after 3 `v` lines).
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    let line = format!("f 1{}\n", " 2 3".repeat(500_001));
    for _ in 0..21 {
        text.push_str(&line);
    }
    d.write("many.obj", &text);
    drop(text);
    d.write("scene.toml", mesh_scene("many.obj"));
    let r = refused(
        &d,
        &["render", "scene.toml", "--backend", "cpu", "-o", "out.png"],
    );
    assert!(
        r.stderr.contains("many.obj, line 23: the faces so far make 20000020 triangles: at most 20000000 are supported"),
        "{}",
        r.stderr
    );
    assert!(r.peak_kb < PEAK_BOUND_KB, "peak {} kB", r.peak_kb);
}

#[test]
fn an_obj_with_more_vertices_than_the_limit_is_refused_while_reading() {
    // The count stops the read on the line; checked on bytes, not a file.
    let mut text = String::new();
    for _ in 0..60_000_001 {
        text.push_str("v\n");
    }
    let e = MeshData::from_bytes(Path::new("points.obj"), text.as_bytes()).unwrap_err();
    assert_eq!(e.line, Some(60_000_001));
    assert_eq!(
        e.message,
        "more than 60000000 vertices: at most 60000000 are read"
    );
}

#[test]
fn a_ply_header_over_the_limits_is_refused_at_once() {
    let header = |vertices: u64, faces: u64| {
        format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\nproperty float x\n\
             property float y\nproperty float z\nelement face {faces}\n\
             property list uchar int vertex_indices\nend_header\n"
        )
    };
    let e =
        MeshData::from_bytes(Path::new("big.ply"), header(3, 20_000_001).as_bytes()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "big.ply: the header's `element face 20000001`: at most 20000000 are read"
    );
    let e =
        MeshData::from_bytes(Path::new("big.ply"), header(60_000_001, 1).as_bytes()).unwrap_err();
    assert_eq!(
        e.message,
        "the header's `element vertex 60000001`: at most 60000000 are read"
    );
    // An element of no properties costs no bytes, only a count.
    let text = "ply\nformat binary_little_endian 1.0\nelement nothing 4000000000\nend_header\n";
    let e = MeshData::from_bytes(Path::new("empty.ply"), text.as_bytes()).unwrap_err();
    assert_eq!(
        e.message,
        "the header's `element nothing 4000000000`: at most 60000000 are read"
    );
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// One triangle's positions as a base64 buffer.
fn triangle_buffer() -> String {
    let mut bytes = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for x in p {
            bytes.extend(x.to_le_bytes());
        }
    }
    format!("data:application/octet-stream;base64,{}", base64(&bytes))
}

#[test]
fn a_gltf_index_accessor_over_the_limit_is_refused_before_it_is_read() {
    let d = TempDir::new("gltf-limit");
    // 60 million one-byte indices (all 0, in range) in a buffer beside the
    // file, after a first primitive of one triangle: 20000001 triangles.
    let count: u64 = 60_000_000;
    let big = std::fs::File::create(d.path().join("big.bin")).unwrap();
    big.set_len(count).unwrap();
    drop(big);
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0}},
            {"attributes": {"POSITION": 0}, "indices": 1}
        ]}],
        "buffers": [
            {"byteLength": 36, "uri": triangle_buffer()},
            {"byteLength": count, "uri": "big.bin"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 36},
            {"buffer": 1, "byteLength": count}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": count, "type": "SCALAR"}
        ]
    });
    d.write("big.gltf", doc.to_string());
    let r = refused(
        &d,
        &["render", "big.gltf", "--backend", "cpu", "-o", "out.png"],
    );
    assert!(
        r.stderr.contains(
            "meshes[0].primitives[1]: the file's meshes hold at least 20000001 triangles"
        ),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("big.gltf"), "{}", r.stderr);
    assert!(r.peak_kb < PEAK_BOUND_KB, "peak {} kB", r.peak_kb);
}

// ------------------------------------------------------------ quoting

#[test]
fn a_megabyte_vertex_line_is_quoted_in_eighty_characters() {
    let d = TempDir::new("long-line");
    let long = format!(
        "v 0 0 0\nv 1 0{}\nv 0 1 0\nf 1 2 3\n",
        " 1.5".repeat(250_000)
    );
    d.write("long.obj", &long);
    d.write("scene.toml", mesh_scene("long.obj"));
    let r = refused(
        &d,
        &["render", "scene.toml", "--backend", "cpu", "-o", "out.png"],
    );
    let line = r.stderr.lines().find(|l| l.starts_with("error:")).unwrap();
    assert!(line.len() < 400, "{} bytes: {:.300}", line.len(), line);
    assert!(
        line.contains("long.obj, line 2: malformed vertex line: expected `v x y z` with 3 numbers, found `v 1 0 1.5 1.5"),
        "{line}"
    );
    assert!(line.contains("...`"), "{line}");
}

#[test]
fn control_characters_in_a_quoted_line_are_escaped() {
    let d = TempDir::new("escape");
    d.write(
        "red.obj",
        "v 0 0 0\nv 1 0 \u{1b}[31mred\u{1b}[0m\nv 0 1 0\nf 1 2 3\n",
    );
    d.write("scene.toml", mesh_scene("red.obj"));
    let r = refused(
        &d,
        &["render", "scene.toml", "--backend", "cpu", "-o", "out.png"],
    );
    assert!(!r.stderr.contains('\u{1b}'), "{:?}", r.stderr);
    assert!(
        r.stderr.contains("found `v 1 0 \\u{1b}[31mred\\u{1b}[0m`"),
        "{}",
        r.stderr
    );
    // Faces, and PLY lines, likewise.
    let e = MeshData::from_bytes(
        Path::new("f.obj"),
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\x07\n",
    )
    .unwrap_err();
    assert!(e.message.contains("`3\\u{7}`"), "{e}");
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
               property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
               end_header\n0 0 0\n1 \u{1b}[31m 0\n0 1 0\n3 0 1 2\n";
    let e = MeshData::from_bytes(Path::new("red.ply"), ply.as_bytes()).unwrap_err();
    assert_eq!(e.line, Some(11));
    assert!(e.message.ends_with("`1 \\u{1b}[31m 0`"), "{e}");
    let long = format!(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
         end_header\n0 0{}\n3 0 0 0\n",
        " x".repeat(100_000)
    );
    let e = MeshData::from_bytes(Path::new("long.ply"), long.as_bytes()).unwrap_err();
    assert!(e.message.len() < 300, "{e}");
}

// ------------------------------------------------------------ glTF

/// A glTF of one triangle seen by a camera of `aspect` (JSON).
fn camera_gltf(aspect: f64) -> String {
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0.3, 0.3, 3.0]}],
        "cameras": [{"name": "Tall", "type": "perspective",
                     "perspective": {"yfov": 0.6, "aspectRatio": aspect, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"byteLength": 36, "uri": triangle_buffer()}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}]
    })
    .to_string()
}

#[test]
fn a_camera_aspect_ratio_that_needs_an_impossible_height_is_warned_about() {
    let d = TempDir::new("aspect");
    let path = d.write("tall.gltf", camera_gltf(1e-9));
    let s = load_gltf(&path, None).unwrap();
    assert_eq!((s.render.width, s.render.height), (800, 16384));
    let w = s
        .warnings
        .iter()
        .find(|w| w.contains("aspectRatio"))
        .unwrap_or_else(|| panic!("no warning about the aspect ratio: {:?}", s.warnings));
    assert!(
        w.contains("cameras[0].perspective.aspectRatio (\"Tall\") is 0.000000001"),
        "{w}"
    );
    assert!(w.contains("it is rendered 800x16384"), "{w}");
    assert!(w.contains("tall.gltf"), "{w}");
    // And the other way: a height under one pixel.
    let path = d.write("wide.gltf", camera_gltf(1e4));
    let s = load_gltf(&path, None).unwrap();
    assert_eq!(s.render.height, 1);
    assert!(
        s.warnings.iter().any(|w| w.contains("rendered 800x1")),
        "{:?}",
        s.warnings
    );
    // An ordinary ratio: no warning.
    let path = d.write("ok.gltf", camera_gltf(1.5));
    let s = load_gltf(&path, None).unwrap();
    assert_eq!(s.render.height, 533);
    assert!(
        !s.warnings.iter().any(|w| w.contains("aspectRatio")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn a_glb_with_a_bad_magic_number_says_it_is_not_a_glb() {
    let d = TempDir::new("magic");
    let path = d.write("bad.glb", b"glTX\x02\0\0\0\x18\0\0\0\x04\0\0\0JSON{}  ");
    let e = load_gltf(&path, None).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "not a GLB file (magic \"glTX\", bytes 676c5458; a GLB starts with \"glTF\", bytes 676c5446) ({})",
            path.display()
        )
    );
    // A glTF JSON file named .glb: the same, not a JSON error.
    let path = d.write("json.glb", camera_gltf(1.5));
    let e = load_gltf(&path, None).unwrap_err().to_string();
    assert!(e.starts_with("not a GLB file (magic \"{\\\""), "{e}");
    let path = d.write("empty.glb", b"");
    let e = load_gltf(&path, None).unwrap_err().to_string();
    assert!(e.starts_with("not a GLB file (it is empty"), "{e}");
}

// ------------------------------------------------------------ environments

fn small_environment() -> EnvImage {
    EnvImage {
        width: 8,
        height: 4,
        texels: (0..32).map(|i| [i as f32 * 0.25, 1.0, 2.0]).collect(),
    }
}

#[test]
fn a_truncated_or_text_hdr_says_so_with_its_name() {
    let d = TempDir::new("hdr");
    let good = d.path().join("good.hdr");
    env_file::write_environment(&good, &small_environment()).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    assert_eq!(
        env_file::read_environment(&good).unwrap(),
        small_environment()
    );
    let cut = d.write("cut.hdr", &bytes[..bytes.len() - 20]);
    let e = env_file::read_environment(&cut).unwrap_err();
    assert_eq!(
        e,
        format!(
            "environment file {} is truncated: its Radiance HDR data ends early",
            cut.display()
        )
    );
    let text = d.write("notes.hdr", "these are notes, not an image\n");
    let e = env_file::read_environment(&text).unwrap_err();
    assert_eq!(
        e,
        format!(
            "environment file {} is not Radiance HDR (it starts with bytes 7468657365206172, not 233f)",
            text.display()
        )
    );
    let empty = d.write("empty.hdr", "");
    let e = env_file::read_environment(&empty).unwrap_err();
    assert!(
        e.ends_with("empty.hdr is empty: it is not Radiance HDR"),
        "{e}"
    );
    assert!(!e.contains("fill whole buffer"), "{e}");
}

#[test]
fn a_truncated_or_text_exr_says_so_with_its_name() {
    let d = TempDir::new("exr");
    let good = d.path().join("good.exr");
    env_file::write_environment(&good, &small_environment()).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = d.write("cut.exr", &bytes[..bytes.len() / 2]);
    let e = env_file::read_environment(&cut).unwrap_err();
    assert_eq!(
        e,
        format!(
            "environment file {} is truncated: its OpenEXR data ends early",
            cut.display()
        )
    );
    let text = d.write("notes.exr", "these are notes, not an image\n");
    let e = env_file::read_environment(&text).unwrap_err();
    assert_eq!(
        e,
        format!(
            "environment file {} is not OpenEXR (it starts with bytes 7468657365206172, not 762f3101)",
            text.display()
        )
    );
}

#[test]
fn the_byte_readers_say_what_the_file_readers_say() {
    let d = TempDir::new("bytes");
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let path = d.write("t.obj", obj);
    assert_eq!(
        read_mesh(&path).unwrap(),
        MeshData::from_bytes(&path, obj.as_bytes()).unwrap()
    );
    let good = d.path().join("good.hdr");
    env_file::write_environment(&good, &small_environment()).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    assert_eq!(
        EnvImage::from_bytes(&good, &bytes).unwrap(),
        small_environment()
    );
    let path = d.write("c.gltf", camera_gltf(1.5));
    let from_file = load_gltf(&path, None).unwrap();
    let from_bytes =
        vitrum::Scene::from_gltf_bytes(&path, camera_gltf(1.5).into_bytes(), None).unwrap();
    assert_eq!(from_file.render, from_bytes.render);
    assert_eq!(from_file.objects.len(), from_bytes.objects.len());
    let png = part_png(4, 4, "region=0,0,4,4 size=4,8 render=abc-cpu");
    let path = d.write("p.png", &png);
    let (a, _) = vitrum::tiles::read_part(&path).unwrap();
    let (b, _) = vitrum::tiles::read_part_bytes(&path, &png).unwrap();
    assert_eq!(a, b);
}

// ------------------------------------------------------------ fuzz finds

/// Every message is one printable line.
fn printable_line(e: &str) {
    assert!(!e.chars().any(char::is_control), "{e:?}");
    assert!(e.len() < 400, "{} bytes", e.len());
}

#[test]
fn fuzz_an_hdr_format_line_of_control_bytes_is_not_echoed_raw() {
    // The environment target's first find: the HDR decoder quotes the
    // FORMAT line, backspace and all.
    let bytes = b"#?RADIANCE\nFORMAU=32-bitOrle_rgbe\xe2\n-Y 2 +X 8\n\x02\x02\x00\nFORMAT=32-bitOrl\
                  \x08\x88\x80\x88\x40\x88\x20\x88\x81\x02\x02\x00\x08\x88\x80\x88\x40\x88\x20\x88\x81";
    let e = EnvImage::from_bytes(Path::new("env.hdr"), bytes).unwrap_err();
    assert!(
        e.starts_with("cannot decode environment file env.hdr as Radiance HDR: "),
        "{e}"
    );
    printable_line(&e);
}

#[test]
fn fuzz_a_render_id_of_control_bytes_is_refused_not_echoed() {
    // The part target's find: two parts of different renders, one id full
    // of control bytes, echoed raw by the "mixed renders" message.
    let bytes = b"region=0,0,8,3 size=8,6 render=a\xff\xff\xff\x01\0\0\0\0\0\0\x07\xffbc-cpu";
    let text = String::from_utf8_lossy(bytes);
    let e = vitrum::tiles::Part::parse_checked(&text).unwrap_err();
    assert!(e.starts_with("`render=a"), "{e}");
    assert!(
        e.ends_with("` is not a render id (1 to 64 printable ASCII characters)"),
        "{e}"
    );
    printable_line(&e);
    let long = format!("region=0,0,8,3 size=8,6 render={}", "a".repeat(65));
    assert!(vitrum::tiles::Part::parse_checked(&long).is_err());
    let ok = "region=0,0,8,3 size=8,6 render=0123456789abcdef-cpu";
    assert!(vitrum::tiles::Part::parse_checked(ok).is_ok());
}
