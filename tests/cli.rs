//! The `vitrum` binary end to end: each test runs it in a fresh temporary
//! folder and checks exit codes, messages and the files it leaves.

mod support;

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

use support::cli::{TINY_BALL, TempDir, command, vitrum};
use support::gpu::gpu_available;

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Asserts a clean success and returns stdout.
#[track_caller]
fn succeeds(o: &Output) -> String {
    assert!(
        o.status.success(),
        "vitrum failed with {:?}; stderr:\n{}",
        o.status.code(),
        stderr(o)
    );
    stdout(o)
}

/// Asserts exit code 1 (an error, not a panic: that would be 101) with a
/// single `error:` line on stderr, and returns that line.
#[track_caller]
fn fails(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit code 1; stdout:\n{}\nstderr:\n{err}",
        stdout(o)
    );
    assert_eq!(err.lines().count(), 1, "one line on stderr, got:\n{err}");
    assert!(
        err.starts_with("error: "),
        "stderr should start with `error: `, got:\n{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Like [`fails`], for a failure after the render has run: a GPU backend's
/// adapter probe may have written its own lines to stderr by then (headless
/// EGL complains about XDG_RUNTIME_DIR), so vitrum's error must be the last
/// line rather than the only one.
#[track_caller]
fn fails_after_render(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit code 1; stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let last = err.lines().last().unwrap_or_default().to_string();
    assert!(
        last.starts_with("error: "),
        "last stderr line should be the error:\n{err}"
    );
    last
}

/// Decodes an image file as RGB8.
fn decode(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("cannot decode {}: {e}", path.display()))
        .to_rgb8()
}

/// A valid scene with one invalid key on line 13.
const BAD_AXES: &str = "\
[camera]
look_at = [0, 0, 0]
radius = 5
azimuth = -90
elevation = 20
fov = 40

[materials.m]
kd = 0.5

[[objects]]
type = \"ellipsoid\"
axes = [0, 1, 1]
center = [0, 0, 0]
material = \"m\"
";

#[test]
fn render_without_arguments_writes_glass_png() {
    let dir = TempDir::new("default");
    let out = succeeds(&vitrum(&dir, &["render"]));
    assert!(
        out.contains("glass.png"),
        "the summary names the file: {out}"
    );
    assert_eq!(dir.entries(), ["glass.png"], "no temporary files are left");
    let img = decode(&dir.path().join("glass.png"));
    assert_eq!(img.dimensions(), (400, 400));
    // A real render, not a flat fill: the glass scene has many colours.
    let first = img.get_pixel(0, 0);
    assert!(img.pixels().any(|p| p != first), "image is a single colour");
}

#[test]
fn no_subcommand_renders_the_default_scene() {
    let dir = TempDir::new("bare");
    succeeds(&vitrum(&dir, &[]));
    assert_eq!(dir.entries(), ["glass.png"]);
    assert_eq!(
        decode(&dir.path().join("glass.png")).dimensions(),
        (400, 400)
    );
}

#[test]
fn scenes_lists_the_builtins() {
    let dir = TempDir::new("scenes");
    let out = succeeds(&vitrum(&dir, &["scenes"]));
    let names: Vec<&str> = out
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(names.contains(&"glass"), "got:\n{out}");
    assert!(names.contains(&"spheres"), "got:\n{out}");
    assert!(dir.entries().is_empty(), "listing writes nothing");
}

#[test]
fn scene_glass_prints_its_toml_exactly() {
    let dir = TempDir::new("scene-glass");
    let out = succeeds(&vitrum(&dir, &["scene", "glass"]));
    assert_eq!(out, include_str!("../scenes/glass.toml"));
}

#[test]
fn scene_spheres_prints_its_toml_exactly() {
    let dir = TempDir::new("scene-spheres");
    let out = succeeds(&vitrum(&dir, &["scene", "spheres"]));
    assert_eq!(out, include_str!("../scenes/spheres.toml"));
}

#[test]
fn printed_scene_renders_like_the_builtin() {
    // `vitrum scene` is meant as a starting point: its output must load.
    let dir = TempDir::new("scene-roundtrip");
    let toml = succeeds(&vitrum(&dir, &["scene", "spheres"]));
    dir.write("mine.toml", toml);
    let size = ["--width", "60", "--height", "45"];
    succeeds(&vitrum(
        &dir,
        &[&["render", "mine.toml"][..], &size].concat(),
    ));
    succeeds(&vitrum(
        &dir,
        &[&["render", "--scene", "spheres"][..], &size].concat(),
    ));
    assert_eq!(dir.entries(), ["mine.png", "mine.toml", "spheres.png"]);
    assert_eq!(
        decode(&dir.path().join("mine.png")),
        decode(&dir.path().join("spheres.png"))
    );
}

#[test]
fn unknown_builtin_scene_is_an_error() {
    let dir = TempDir::new("scene-unknown");
    let err = fails(&vitrum(&dir, &["scene", "teapot"]));
    assert!(err.contains("unknown built-in scene \"teapot\""), "{err}");
    let err = fails(&vitrum(&dir, &["render", "--scene", "teapot"]));
    assert!(err.contains("unknown built-in scene \"teapot\""), "{err}");
    assert!(dir.entries().is_empty());
}

#[test]
fn invalid_scene_file_fails_cleanly() {
    let dir = TempDir::new("invalid");
    dir.write("bad.toml", BAD_AXES);
    let err = fails(&vitrum(&dir, &["render", "bad.toml", "-o", "out.png"]));
    assert!(
        err.contains("objects[0].axes: semi-axes must be > 0"),
        "names the key: {err}"
    );
    assert!(err.contains("bad.toml"), "names the file: {err}");
    assert!(err.contains("line 13"), "names the line: {err}");
    assert_eq!(dir.entries(), ["bad.toml"], "no output or temporary file");
}

#[test]
fn scene_file_names_the_default_output() {
    let dir = TempDir::new("stem");
    let good = BAD_AXES.replace("axes = [0, 1, 1]", "axes = [1, 1, 1]");
    dir.write("ball.toml", good);
    succeeds(&vitrum(
        &dir,
        &["render", "ball.toml", "--width", "40", "--height", "30"],
    ));
    assert_eq!(dir.entries(), ["ball.png", "ball.toml"]);
    assert_eq!(decode(&dir.path().join("ball.png")).dimensions(), (40, 30));
}

#[test]
fn unsupported_extension_fails_before_rendering() {
    let dir = TempDir::new("extension");
    // At this size the render would take minutes: an answer within the
    // deadline shows the extension was refused first.
    let mut child = command(
        &dir,
        &[
            "render",
            "-o",
            "out.gif",
            "--width",
            "16384",
            "--height",
            "16384",
            "--samples",
            "16",
            "--quiet",
        ],
    )
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("vitrum started rendering before refusing the .gif extension");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    let err = fails(&o);
    assert!(err.contains("out.gif"), "{err}");
    assert!(err.contains("unsupported image extension"), "{err}");
    assert!(stdout(&o).is_empty(), "no render summary: {}", stdout(&o));
    assert!(dir.entries().is_empty(), "no file: {:?}", dir.entries());
}

#[test]
fn missing_extension_fails() {
    let dir = TempDir::new("no-extension");
    let err = fails(&vitrum(&dir, &["render", "-o", "picture", "--width", "40"]));
    assert!(err.contains("unsupported image extension"), "{err}");
    assert!(dir.entries().is_empty());
}

#[test]
fn preview_is_a_quarter_size() {
    let dir = TempDir::new("preview");
    succeeds(&vitrum(&dir, &["render", "--preview", "-o", "p.png"]));
    assert_eq!(dir.entries(), ["p.png"]);
    assert_eq!(decode(&dir.path().join("p.png")).dimensions(), (100, 100));
}

#[test]
fn explicit_size_wins_over_preview() {
    let dir = TempDir::new("preview-width");
    succeeds(&vitrum(
        &dir,
        &["render", "--preview", "--width", "64", "-o", "p.png"],
    ));
    assert_eq!(decode(&dir.path().join("p.png")).dimensions(), (64, 100));
}

#[test]
fn lossless_formats_decode_to_identical_pixels() {
    let dir = TempDir::new("formats");
    let names = ["s.png", "s.bmp", "s.ppm", "s.tga"];
    for name in names {
        succeeds(&vitrum(
            &dir,
            &[
                "render", "--scene", "spheres", "--width", "56", "--height", "42", "-o", name,
            ],
        ));
    }
    let mut expected = names.to_vec();
    expected.sort();
    assert_eq!(dir.entries(), expected, "no temporary files are left");
    let reference = decode(&dir.path().join("s.png"));
    assert_eq!(reference.dimensions(), (56, 42));
    for name in &names[1..] {
        assert!(
            decode(&dir.path().join(name)) == reference,
            "{name} differs from s.png"
        );
    }
}

#[test]
fn jpeg_output_is_written() {
    // Lossy, so only its size is checked.
    let dir = TempDir::new("jpeg");
    succeeds(&vitrum(
        &dir,
        &["render", "--width", "40", "--height", "32", "-o", "s.jpg"],
    ));
    assert_eq!(dir.entries(), ["s.jpg"]);
    assert_eq!(decode(&dir.path().join("s.jpg")).dimensions(), (40, 32));
}

#[test]
fn garbage_scene_file_fails() {
    let dir = TempDir::new("garbage");
    // Not UTF-8: a deterministic byte soup that includes invalid sequences.
    let bytes: Vec<u8> = (0..512u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8 | 0x80)
        .collect();
    dir.write("junk.toml", &bytes);
    let err = fails(&vitrum(&dir, &["render", "junk.toml"]));
    assert!(err.contains("cannot read scene file"), "{err}");
    assert!(err.contains("junk.toml"), "{err}");
    assert_eq!(dir.entries(), ["junk.toml"]);
}

#[test]
fn text_that_is_not_toml_fails() {
    let dir = TempDir::new("not-toml");
    dir.write("words.toml", "this is { not toml at all\n");
    let err = fails(&vitrum(&dir, &["render", "words.toml"]));
    assert!(err.contains("invalid TOML"), "{err}");
    assert!(err.contains("words.toml, line 1"), "{err}");
    assert_eq!(dir.entries(), ["words.toml"]);
}

#[test]
fn nonexistent_scene_file_fails() {
    let dir = TempDir::new("nonexistent");
    let err = fails(&vitrum(&dir, &["render", "nowhere.toml"]));
    assert!(err.contains("cannot read scene file nowhere.toml"), "{err}");
    assert!(dir.entries().is_empty());
}

/// Runs a render with one bad flag; it must fail naming the flag and write nothing.
#[track_caller]
fn bad_override(name: &str, args: &[&str], flag: &str) -> String {
    let dir = TempDir::new(name);
    let o = vitrum(&dir, &[&["render", "-o", "x.png"][..], args].concat());
    let err = fails(&o);
    assert!(err.contains(flag), "should name {flag}: {err}");
    assert!(dir.entries().is_empty(), "no file: {:?}", dir.entries());
    err
}

#[test]
fn width_zero_override_is_refused() {
    let err = bad_override("width-0", &["--width", "0"], "--width");
    assert!(err.contains("must be in 1..=16384, got 0"), "{err}");
}

#[test]
fn height_too_large_override_is_refused() {
    let err = bad_override("height-big", &["--height", "16385"], "--height");
    assert!(err.contains("got 16385"), "{err}");
}

#[test]
fn samples_99_override_is_refused() {
    let err = bad_override("samples-99", &["--samples", "99"], "--samples");
    assert!(err.contains("must be in 1..=16, got 99"), "{err}");
}

#[test]
fn depth_17_override_is_refused() {
    let err = bad_override("depth-17", &["--depth", "17"], "--depth");
    assert!(err.contains("must be in 0..=16, got 17"), "{err}");
}

#[test]
fn bogus_shadows_override_is_refused() {
    let err = bad_override("shadows", &["--shadows", "bogus"], "--shadows");
    assert!(err.contains("\"bogus\""), "{err}");
}

#[test]
fn nan_cutoff_override_is_refused() {
    let err = bad_override("cutoff-nan", &["--cutoff", "nan"], "--cutoff");
    assert!(err.contains("finite"), "{err}");
}

#[test]
fn negative_cutoff_override_is_refused() {
    bad_override("cutoff-neg", &["--cutoff=-1"], "--cutoff");
}

#[test]
fn zero_threads_is_refused() {
    bad_override("threads-0", &["--threads", "0"], "--threads");
}

#[test]
fn non_numeric_width_is_a_usage_error() {
    // clap refuses it with its usage exit code (2), naming the flag.
    let dir = TempDir::new("width-abc");
    let o = vitrum(&dir, &["render", "--width", "abc"]);
    assert_eq!(o.status.code(), Some(2), "stderr:\n{}", stderr(&o));
    assert!(stderr(&o).contains("--width"), "{}", stderr(&o));
    assert!(dir.entries().is_empty());
}

#[test]
fn overrides_apply() {
    let dir = TempDir::new("overrides");
    let out = succeeds(&vitrum(
        &dir,
        &[
            "render",
            "--width",
            "48",
            "--height",
            "36",
            "--depth",
            "2",
            "--samples",
            "2",
            "--shadows",
            "solid",
            "--cutoff",
            "0.01",
            "--threads",
            "1",
            "-o",
            "o.png",
        ],
    ));
    assert!(
        out.contains("48x36") && out.contains("depth 2") && out.contains("shadows solid"),
        "summary: {out}"
    );
    assert!(out.contains("4 sample(s)/px"), "summary: {out}");
    assert_eq!(decode(&dir.path().join("o.png")).dimensions(), (48, 36));
}

#[test]
fn failed_render_keeps_an_existing_output_untouched() {
    // A refused render must not clobber what is already there.
    let dir = TempDir::new("keep");
    dir.write("bad.toml", BAD_AXES);
    dir.write("out.png", b"precious");
    fails(&vitrum(&dir, &["render", "bad.toml", "-o", "out.png"]));
    assert_eq!(
        std::fs::read(dir.path().join("out.png")).unwrap(),
        b"precious"
    );
    assert_eq!(dir.entries(), ["bad.toml", "out.png"]);
}

#[test]
fn an_output_that_is_a_folder_is_refused_before_rendering() {
    let dir = TempDir::new("unwritable");
    // The output path is an existing folder: `check_output` refuses it
    // before any work, so nothing is rendered and no file is made. (A
    // rename that fails after that pre-check, and a write that fails
    // midway, are tested on `vitrum::io::write_atomically` itself, in
    // src/io.rs: no temporary file is left and the output is untouched.)
    std::fs::create_dir(dir.path().join("taken.png")).unwrap();
    std::fs::write(dir.path().join("taken.png/kept.txt"), b"precious").unwrap();
    let o = vitrum(
        &dir,
        &[
            "render",
            "--width",
            "40",
            "--height",
            "40",
            "-o",
            "taken.png",
        ],
    );
    let err = fails(&o);
    assert!(
        err.contains("taken.png") && err.contains("is a folder"),
        "{err}"
    );
    assert!(
        stdout(&o).is_empty(),
        "refused before rendering: {}",
        stdout(&o)
    );
    assert_eq!(dir.entries(), ["taken.png"], "no temporary file is left");
    assert_eq!(
        std::fs::read(dir.path().join("taken.png/kept.txt")).unwrap(),
        b"precious"
    );
}

#[test]
fn output_into_a_missing_folder_fails() {
    let dir = TempDir::new("missing-folder");
    let err = fails_after_render(&vitrum(
        &dir,
        &[
            "render",
            "--width",
            "40",
            "--height",
            "40",
            "-o",
            "nowhere/out.png",
        ],
    ));
    assert!(err.contains("cannot write nowhere/out.png"), "{err}");
    assert!(dir.entries().is_empty());
}

#[test]
fn texture_path_is_relative_to_the_scene_file() {
    // Run from elsewhere: scenes/wood.toml's "wood.png" must still be found
    // beside the scene, not in the working folder.
    let dir = TempDir::new("wood");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/wood.toml");
    succeeds(&vitrum(
        &dir,
        &[
            "render", scene, "--width", "48", "--height", "36", "-o", "w.png",
        ],
    ));
    assert_eq!(dir.entries(), ["w.png"]);
    assert_eq!(decode(&dir.path().join("w.png")).dimensions(), (48, 36));
}

#[test]
fn auto_backend_renders_a_scene_too_fine_for_f32_on_the_cpu() {
    let dir = TempDir::new("tiny-auto");
    dir.write("tiny.toml", TINY_BALL);
    let o = vitrum(&dir, &["render", "tiny.toml", "-o", "tiny.png"]);
    let out = succeeds(&o);
    assert!(out.contains("24x24 cpu"), "rendered on the CPU: {out}");
    let err = stderr(&o);
    if !gpu_available("auto_backend_renders_a_scene_too_fine_for_f32_on_the_cpu") {
        assert!(err.contains("no GPU adapter"), "{err}");
    } else {
        assert!(
            err.contains(
                "note: objects[0] (ellipsoid) is 1.000e-3 across at 1.000e4 from the camera"
            ) && err.contains("rendering with the CPU reference"),
            "the note names the object and the fallback: {err}"
        );
    }
    assert!(dir.path().join("tiny.png").is_file());
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_backend_warns_about_a_scene_too_fine_for_f32() {
    if !gpu_available("gpu_backend_warns_about_a_scene_too_fine_for_f32") {
        return;
    }
    let dir = TempDir::new("tiny-gpu");
    dir.write("tiny.toml", TINY_BALL);
    let o = vitrum(
        &dir,
        &["render", "tiny.toml", "--backend", "gpu", "-o", "tiny.png"],
    );
    let out = succeeds(&o);
    assert!(
        out.contains("24x24 gpu"),
        "rendered on the GPU as asked: {out}"
    );
    let err = stderr(&o);
    assert!(
        err.contains("warning: objects[0] (ellipsoid) is 1.000e-3 across")
            && err.contains("differ from the CPU reference"),
        "{err}"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn auto_backend_keeps_the_gpu_for_the_default_scene() {
    if !gpu_available("auto_backend_keeps_the_gpu_for_the_default_scene") {
        return;
    }
    let dir = TempDir::new("glass-auto");
    let o = vitrum(
        &dir,
        &["render", "--width", "32", "--height", "32", "-o", "g.png"],
    );
    let out = succeeds(&o);
    assert!(out.contains("32x32 gpu"), "{out}");
    assert!(
        !stderr(&o).contains("f32"),
        "no precision note: {}",
        stderr(&o)
    );
}
