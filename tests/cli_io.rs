//! The binary at its edges: a closed pipe or a full disk on stdout, output
//! paths checked before any work, inputs never overwritten, the thread
//! limit, notes that `--quiet` keeps, and the progress bar on a terminal.

mod support;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use support::cli::{TINY_BALL, TempDir, command, vitrum};
use support::gpu::gpu_available;

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts exit code 1 and one `error:` line on stderr; returns the line.
#[track_caller]
fn fails(o: &Output) -> String {
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    let last = err.lines().last().unwrap_or_default().to_string();
    assert!(last.starts_with("error: "), "{err}");
    last
}

/// Waits for `child` at most `limit`; kills it and panics past that. The
/// commands here must fail before their (hours-long) render starts, so a
/// child still running after a minute has started it.
fn finish_within(mut child: Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {limit:?}: the render started before the check");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Settings whose render would take hours on any machine: an error that
/// comes back at once was found before the work.
const HUGE: [&str; 10] = [
    "--backend",
    "cpu",
    "--width",
    "16384",
    "--height",
    "16384",
    "--samples",
    "16",
    "--depth",
    "16",
];

#[track_caller]
fn refused_before_rendering(dir: &TempDir, output: &str, what: &str) -> String {
    let mut args = vec!["render", "-o", output, "-q"];
    args.extend(HUGE);
    let child = command(dir, &args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = finish_within(child, Duration::from_secs(60), what);
    assert!(o.stdout.is_empty(), "no summary: {}", text(&o.stdout));
    fails(&o)
}

#[test]
fn a_missing_output_folder_is_refused_before_the_render() {
    let dir = TempDir::new("io-missing-dir");
    let err = refused_before_rendering(&dir, "no/such/folder/x.png", "missing folder");
    assert!(
        err.contains("no/such/folder/x.png") && err.contains("does not exist"),
        "{err}"
    );
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn an_output_that_is_a_folder_is_refused_before_the_render() {
    let dir = TempDir::new("io-folder");
    std::fs::create_dir(dir.path().join("x.png")).unwrap();
    let err = refused_before_rendering(&dir, "x.png", "folder");
    assert!(err.contains("is a folder"), "{err}");
}

#[test]
fn an_unwritable_output_folder_is_refused_before_the_render() {
    // /proc takes no new files, even for root (who ignores permissions).
    let dir = TempDir::new("io-unwritable");
    let err = refused_before_rendering(&dir, "/proc/vitrum-test.png", "unwritable folder");
    assert!(err.contains("cannot create a file in /proc"), "{err}");
}

#[test]
fn an_unknown_extension_names_every_format_exr_included() {
    let dir = TempDir::new("io-ext");
    let err = refused_before_rendering(&dir, "x.gif", "unknown extension");
    for ext in [".png", ".bmp", ".ppm", ".tga", ".jpg", ".exr"] {
        assert!(err.contains(ext), "{ext} missing from: {err}");
    }
}

const SCENE_AS_PNG: &str = "scene.png";

/// The glass scene's TOML, as `vitrum scene glass` prints it.
fn glass_toml(dir: &TempDir) -> Vec<u8> {
    let o = vitrum(dir, &["scene", "glass"]);
    assert!(o.status.success());
    o.stdout
}

#[test]
fn the_scene_file_is_never_the_output() {
    let dir = TempDir::new("io-own-input");
    let toml = glass_toml(&dir);
    dir.write(SCENE_AS_PNG, &toml);
    // Named with -o, and as the default output name (its stem + .png).
    for args in [
        vec!["render", SCENE_AS_PNG, "-o", SCENE_AS_PNG],
        vec!["render", SCENE_AS_PNG],
        vec!["render", SCENE_AS_PNG, "-o", "./scene.png"],
    ] {
        let mut args = args.clone();
        args.extend(HUGE);
        let err = fails(&vitrum(&dir, &args));
        assert!(err.contains("it is an input"), "{args:?}: {err}");
        let now = std::fs::read(dir.path().join(SCENE_AS_PNG)).unwrap();
        assert_eq!(now, toml, "{args:?} changed the scene file");
    }
    assert_eq!(dir.entries(), [SCENE_AS_PNG], "no temporary files");
}

#[test]
fn a_texture_is_never_the_output() {
    let dir = TempDir::new("io-texture");
    let texture = image::RgbImage::from_pixel(2, 2, image::Rgb([200, 100, 50]));
    texture.save(dir.path().join("tex.png")).unwrap();
    let before = std::fs::read(dir.path().join("tex.png")).unwrap();
    let toml = String::from_utf8(glass_toml(&dir)).unwrap();
    // The table's checker becomes an image texture.
    let checker =
        "texture = { checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [10, 10] }";
    assert!(
        toml.contains(checker),
        "the glass scene's table has a checker"
    );
    dir.write(
        "s.toml",
        toml.replace(checker, "texture = { file = \"tex.png\" }"),
    );
    let scene = Scene::load(dir.path().join("s.toml"));
    assert!(scene.is_ok(), "test scene loads: {:?}", scene.err());
    let err = fails(&vitrum(
        &dir,
        &["render", "s.toml", "-o", "tex.png", "--width", "8"],
    ));
    assert!(
        err.contains("it is an input") && err.contains("tex.png"),
        "{err}"
    );
    assert_eq!(std::fs::read(dir.path().join("tex.png")).unwrap(), before);
}

use vitrum::Scene;

#[test]
fn zoom_and_compare_never_overwrite_their_inputs() {
    let dir = TempDir::new("io-zoom");
    let img = image::RgbImage::from_pixel(4, 4, image::Rgb([1, 2, 3]));
    img.save(dir.path().join("a.png")).unwrap();
    img.save(dir.path().join("b.png")).unwrap();
    let before = std::fs::read(dir.path().join("a.png")).unwrap();
    let err = fails(&vitrum(
        &dir,
        &["zoom", "a.png", "--at", "1,1", "-o", "a.png"],
    ));
    assert!(err.contains("it is an input"), "{err}");
    let err = fails(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--diff", "a.png"],
    ));
    assert!(err.contains("it is an input"), "{err}");
    assert_eq!(std::fs::read(dir.path().join("a.png")).unwrap(), before);
}

/// A 32x32 CPU render with `--threads n`.
fn render_with_threads(dir: &TempDir, n: &str) -> Output {
    vitrum(
        dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--width",
            "32",
            "--height",
            "32",
            "--threads",
            n,
            "-q",
            "-o",
            "t.png",
        ],
    )
}

#[test]
fn threads_above_the_limit_are_refused() {
    let dir = TempDir::new("io-threads");
    let err = fails(&render_with_threads(&dir, "100000"));
    assert!(
        err.contains("--threads") && err.contains("1..=256") && err.contains("100000"),
        "{err}"
    );
    assert!(dir.entries().is_empty());
    // The limit itself is accepted.
    let o = render_with_threads(&dir, "256");
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn the_library_refuses_threads_above_the_limit_too() {
    let scene = Scene::from_toml_str(
        "[camera]\nlook_at = [0, 0, 0]\nradius = 5\nazimuth = 0\nelevation = 0\nfov = 40\n",
        ".",
    )
    .unwrap();
    let options = vitrum::cpu::CpuOptions {
        threads: Some(vitrum::cpu::MAX_THREADS + 1),
        ..Default::default()
    };
    let err = vitrum::cpu::render(&scene, &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("threads") && err.contains("1..=256"), "{err}");
}

/// A pipe whose reading end is already closed: every write to it fails
/// with EPIPE.
fn closed_pipe() -> std::io::PipeWriter {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    writer
}

#[test]
fn listing_commands_end_quietly_on_a_closed_pipe() {
    let dir = TempDir::new("io-pipe");
    for args in [
        vec!["scenes"],
        vec!["scene", "glass"],
        vec!["info"],
        vec!["--help"],
    ] {
        let o = command(&dir, &args)
            .stdout(closed_pipe())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(
            !err.contains("Broken pipe") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_render_ends_quietly_on_a_closed_pipe_and_keeps_its_image() {
    let dir = TempDir::new("io-pipe-render");
    let o = command(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--width",
            "16",
            "--height",
            "16",
            "-o",
            "r.png",
        ],
    )
    .stdout(closed_pipe())
    .stderr(Stdio::piped())
    .output()
    .unwrap();
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("Broken pipe"), "{err}");
    assert_eq!(dir.entries(), ["r.png"]);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn check_piped_into_head_finishes_its_work_and_keeps_its_exit_code() {
    if !gpu_available("check_piped_into_head_finishes_its_work_and_keeps_its_exit_code") {
        return;
    }
    let dir = TempDir::new("io-pipe-check");
    let mut child = command(&dir, &["check", "-q", "--width", "32", "--height", "32"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // `| head -1`: read one line, then close the pipe while the renders run.
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("glass: 32x32"), "{first}");
    let o = child.wait_with_output().unwrap();
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        !err.contains("Broken pipe") && !err.contains("panicked"),
        "{err}"
    );
    let mut files = dir.entries();
    files.sort();
    assert_eq!(files, ["cpu.png", "diff.png", "gpu.png"]);
}

#[test]
fn a_full_disk_on_stdout_is_a_clean_error() {
    let dir = TempDir::new("io-full");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = command(&dir, &["scene", "glass"])
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = fails(&o);
    assert!(err.contains("standard output"), "{err}");
}

#[test]
fn quiet_keeps_the_fallback_note_on_stderr() {
    let dir = TempDir::new("io-quiet-note");
    dir.write("tiny.toml", TINY_BALL);
    let o = vitrum(&dir, &["render", "tiny.toml", "-q", "-o", "t.png"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("note:") && err.contains("CPU reference"),
        "-q silences the bar, not the note: {err}"
    );
    assert!(text(&o.stdout).contains("24x24 cpu"));
}

#[test]
fn adapter_and_tile_with_the_cpu_backend_warn() {
    let dir = TempDir::new("io-cpu-adapter");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--adapter",
            "0",
            "--gpu-tile",
            "8",
            "--width",
            "8",
            "--height",
            "8",
            "-o",
            "t.png",
        ],
    );
    assert!(o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("warning: --adapter applies to the GPU only"),
        "{err}"
    );
    assert!(
        err.contains("warning: --gpu-tile applies to the GPU only"),
        "{err}"
    );
}

/// Runs vitrum under a pseudo-terminal (`script` from util-linux), where
/// the progress bar draws; returns what the terminal showed.
fn on_a_terminal(dir: &TempDir, args: &str) -> String {
    let exe = env!("CARGO_BIN_EXE_vitrum");
    let o = Command::new("script")
        .args(["-qec", &format!("{exe} {args}"), "/dev/null"])
        .current_dir(dir.path())
        .stdin(Stdio::null())
        .output()
        .expect("`script` (util-linux) runs");
    assert!(o.status.success(), "{}", text(&o.stdout));
    text(&o.stdout)
}

/// The percentages the bar showed, in order.
fn percentages(screen: &str) -> Vec<u32> {
    screen
        .split(['\r', '\n'])
        .filter_map(|frame| {
            let end = frame.find("% ")?;
            let start = frame[..end].rfind(' ')? + 1;
            frame[start..end].parse().ok()
        })
        .collect()
}

#[test]
fn the_progress_bar_names_the_cpu_backend() {
    let dir = TempDir::new("io-bar-cpu");
    let screen = on_a_terminal(&dir, "render --backend cpu --width 64 --height 64 -o b.png");
    assert!(screen.contains("cpu 64x64"), "{screen}");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_progress_bar_names_the_gpu_backend_and_moves_by_tiles() {
    if !gpu_available("the_progress_bar_names_the_gpu_backend_and_moves_by_tiles") {
        return;
    }
    let dir = TempDir::new("io-bar-gpu");
    // 4 x 4 tiles of 16 pixels (how often the bar moves is tested on the
    // library's progress calls, in gpu_tiles).
    let screen = on_a_terminal(
        &dir,
        "render --backend gpu --width 64 --height 64 --gpu-tile 16 --samples 4 -o b.png",
    );
    assert!(screen.contains("gpu 64x64"), "{screen}");
    assert!(!screen.contains("cpu 64x64"), "{screen}");
    let seen = percentages(&screen);
    assert_eq!(seen.last(), Some(&100), "{seen:?}");
}

#[test]
fn the_summary_reports_set_up_and_render_apart() {
    let dir = TempDir::new("io-setup");
    // The GPU part skips visibly without an adapter (and fails in CI).
    let backends: &[&str] = if gpu_available("the_summary_reports_set_up_and_render_apart") {
        &["cpu", "gpu"]
    } else {
        &["cpu"]
    };
    for backend in backends {
        let o = vitrum(
            &dir,
            &[
                "render",
                "--backend",
                backend,
                "--width",
                "16",
                "--height",
                "16",
                "-o",
                "s.png",
            ],
        );
        let out = text(&o.stdout);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let value = |label: &str| -> f64 {
            let at = out
                .find(label)
                .unwrap_or_else(|| panic!("no `{label}` in {out}"));
            let rest = &out[at + label.len()..];
            rest[..rest.find(" s").unwrap()].parse().unwrap()
        };
        // Both figures are there and are durations. How long they are is a
        // timing, not a test: benches/ measure it.
        let (setup, render) = (value("set-up "), value("render "));
        for t in [setup, render] {
            assert!(t.is_finite() && t >= 0.0, "{out}");
        }
    }
}
