//! What a new user hit, checked through the binary: frame counts that
//! would exhaust memory are capped and frames are made one at a time, no
//! input file is overwritten by an output, keyframe errors name the key,
//! file and line, frame patterns, folders and flags are named as given,
//! animated images print each frame, and the notes that explain a choice
//! or a wait (`--backend auto`, a cold shader compile, a flat heat map).

mod support;

use std::process::Output;

use support::cli::{TempDir, command, vitrum};
use support::gpu::gpu_available;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A refusal: non-zero exit, one `error:` line holding every `want` (after
/// any warnings from loading).
fn assert_refused(o: &Output, want: &[&str]) {
    let all = stderr(o);
    assert!(!o.status.success(), "refused: {all}");
    assert_eq!(o.status.code(), Some(1), "an error, not a crash: {all}");
    let err: Vec<&str> = all
        .lines()
        .filter(|l| !l.starts_with("warning: "))
        .collect();
    assert_eq!(err.len(), 1, "one error line on stderr:\n{all}");
    let err = err[0];
    assert!(err.starts_with("error: "), "{err}");
    for w in want {
        assert!(err.contains(w), "{w:?} in {err}");
    }
}

/// A small keyframed scene (the glass scene's camera, one ball) with
/// `keys` as its `[[keyframes]]`.
fn keyed(keys: &str) -> String {
    format!(
        "[render]\nwidth = 8\nheight = 6\n\
         [camera]\nlook_at = [0.0, 0.0, 1.0]\nradius = 6.0\nazimuth = -90.0\nelevation = 20.0\nfov = 40.0\n\
         [[lights]]\nposition = [4.0, -4.0, 7.0]\nintensity = [0.8, 0.8, 0.8]\n\
         [materials.matte]\ncolor = [0.8, 0.2, 0.2]\nkd = 1.0\n\
         [[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 1.0]\nradius = 0.8\nmaterial = \"matte\"\n\
         {keys}"
    )
}

#[test]
fn a_turntable_past_the_frame_cap_fails_at_once() {
    let dir = TempDir::new("nu-cap");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--turntable",
            "99999999",
            "-o",
            "f_%d.png",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
        ],
    );
    assert_refused(&o, &["--turntable", "1000000"]);
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn a_turntable_at_the_cap_renders_only_the_frames_asked_for() {
    // The plan holds frame numbers, not a scene per frame: two frames of a
    // million-frame turntable are two renders.
    let dir = TempDir::new("nu-at-cap");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--turntable",
            "1000000",
            "--frames",
            "999998..999999",
            "-o",
            "f_%07d.png",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(dir.entries(), ["f_0999998.png", "f_0999999.png"]);
}

#[test]
fn a_keyframe_past_the_frame_cap_names_its_time_file_and_line() {
    let dir = TempDir::new("nu-key-cap");
    for time in ["10000000.0", "1e12"] {
        let keys = format!("[[keyframes]]\ntime = {time}\nazimuth = 0.0\n");
        dir.write("k.toml", keyed(&keys));
        let o = vitrum(
            &dir,
            &["render", "k.toml", "-o", "k_%d.png", "--backend", "cpu"],
        );
        assert_refused(&o, &["keyframes[0].time", "k.toml", "line 22", "1000000"]);
        assert!(!stderr(&o).contains("--fps"), "{}", stderr(&o));
        assert_eq!(dir.entries(), ["k.toml"]);
    }
}

#[test]
fn a_keyframe_elevation_out_of_range_names_the_key_file_and_line() {
    let dir = TempDir::new("nu-key-elev");
    dir.write(
        "k.toml",
        keyed("[[keyframes]]\ntime = 0.0\nelevation = 95.0\n"),
    );
    let o = vitrum(
        &dir,
        &["render", "k.toml", "-o", "k_%d.png", "--backend", "cpu"],
    );
    assert_refused(&o, &["keyframes[0].elevation", "k.toml", "line 23"]);
}

#[test]
fn an_environment_file_is_not_overwritten() {
    let dir = TempDir::new("nu-env");
    let g = vitrum(
        &dir,
        &["gen", "environment", "--width", "16", "-o", "env.exr"],
    );
    assert!(g.status.success(), "{}", stderr(&g));
    let before = std::fs::read(dir.path().join("env.exr")).unwrap();
    let o = vitrum(
        &dir,
        &[
            "render",
            "--environment",
            "env.exr",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-o",
            "env.exr",
        ],
    );
    assert_refused(&o, &["env.exr", "input"]);
    dir.write(
        "s.toml",
        keyed("[environment]\nfile = \"env.exr\"\n").replace("[[keyframes]]", ""),
    );
    let o = vitrum(
        &dir,
        &["render", "s.toml", "--backend", "cpu", "-o", "env.exr"],
    );
    assert_refused(&o, &["env.exr", "input"]);
    assert_eq!(std::fs::read(dir.path().join("env.exr")).unwrap(), before);
}

#[test]
fn a_gltf_buffer_file_is_not_overwritten() {
    // A buffer may have any name, an image's extension too.
    let dir = TempDir::new("nu-gltf-buffer");
    let floats: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    dir.write("tri.png", &bytes);
    dir.write(
        "tri.gltf",
        r#"{"asset": {"version": "2.0"},
            "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0, 0, 0], "max": [1, 1, 0]}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"uri": "tri.png", "byteLength": 36}]}"#,
    );
    let o = vitrum(
        &dir,
        &[
            "render",
            "tri.gltf",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-o",
            "tri.png",
        ],
    );
    assert_refused(&o, &["tri.png", "input"]);
    assert_eq!(std::fs::read(dir.path().join("tri.png")).unwrap(), bytes);
}

#[test]
fn two_frame_patterns_are_refused() {
    let dir = TempDir::new("nu-two-patterns");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--turntable",
            "4",
            "-o",
            "f_%d_%d.png",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
        ],
    );
    assert_refused(&o, &["--output", "f_%d_%d.png", "frame patterns"]);
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn check_out_dir_that_is_a_file_says_so() {
    let dir = TempDir::new("nu-out-dir");
    dir.write("s.toml", "not a folder");
    let o = vitrum(
        &dir,
        &[
            "check",
            "--out-dir",
            "s.toml",
            "--width",
            "8",
            "--height",
            "6",
        ],
    );
    assert_refused(&o, &["s.toml", "is a file, not a folder"]);
    assert!(!stderr(&o).contains("os error"), "{}", stderr(&o));
}

#[test]
fn zoom_errors_name_the_flags() {
    let dir = TempDir::new("nu-zoom");
    let r = vitrum(
        &dir,
        &[
            "render",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-q",
            "-o",
            "a.png",
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    for (args, flag) in [
        (["--at", "99,99", "--size", "4", "--scale", "2"], "--at"),
        (["--at", "1,1", "--size", "0", "--scale", "2"], "--size"),
        (["--at", "1,1", "--size", "4", "--scale", "99"], "--scale"),
    ] {
        let mut all = vec!["zoom", "a.png", "-o", "z.png"];
        all.extend(args);
        let o = vitrum(&dir, &all);
        assert_refused(&o, &[&format!("invalid setting {flag}:")]);
    }
}

#[test]
fn an_animated_image_prints_a_line_per_frame() {
    let dir = TempDir::new("nu-gif-lines");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--turntable",
            "3",
            "-o",
            "y.gif",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for n in 0..3 {
        assert!(out.contains(&format!("y.gif frame {n}: 8x6 cpu")), "{out}");
    }
    assert!(out.contains("y.gif: 3 frames"), "{out}");
    assert_eq!(dir.entries(), ["y.gif"]);
}

#[test]
fn bench_names_the_scene_it_times() {
    let dir = TempDir::new("nu-bench");
    let o = vitrum(
        &dir,
        &[
            "bench", "--scene", "spheres", "--no-gpu", "--width", "8", "--height", "6", "--runs",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let first = stdout(&o).lines().next().unwrap_or_default().to_string();
    assert!(first.starts_with("spheres: 8x6"), "{first}");
}

#[test]
fn a_samples_heat_map_of_a_fixed_grid_warns() {
    let dir = TempDir::new("nu-heat");
    let o = vitrum(
        &dir,
        &[
            "render",
            "--heatmap",
            "samples",
            "--width",
            "8",
            "--height",
            "6",
            "--backend",
            "cpu",
            "-o",
            "h.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: --heatmap samples") && err.contains("not adaptive"),
        "{err}"
    );
}

#[test]
fn a_preview_does_not_take_the_full_images_name() {
    let dir = TempDir::new("nu-preview");
    let o = vitrum(&dir, &["render", "--preview", "--backend", "cpu", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(dir.entries(), ["glass.preview.png"]);
}

#[test]
fn a_turntable_arc_keeps_every_frame_in_front_of_the_wall() {
    // The glass scene's full circle passes behind its wall (y = 5) at
    // frame 4 of 8; an arc of 240 degrees about the still never does.
    // A frame that sees the scene has structure (the table's checks, the
    // glass); the back of the wall is nearly flat: its bytes' standard
    // deviation was 6 where every frame in front measured 43 to 63.
    let dir = TempDir::new("nu-arc");
    let spread = |name: &str| {
        let img = vitrum::Image::load(&dir.path().join(name)).unwrap();
        let n = img.rgb8.len() as f64;
        let mean = img.rgb8.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
        let var = img
            .rgb8
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>()
            / n;
        var.sqrt()
    };
    let args = |arc: Option<&'static str>| {
        let mut a = vec![
            "render",
            "--turntable",
            "8",
            "-o",
            "g_%d.png",
            "--width",
            "40",
            "--height",
            "30",
            "--depth",
            "2",
            "--backend",
            "cpu",
            "-q",
        ];
        if let Some(arc) = arc {
            a.extend(["--arc", arc]);
        }
        a
    };
    let o = vitrum(&dir, &args(None));
    assert!(o.status.success(), "{}", stderr(&o));
    let behind = spread("g_4.png");
    assert!(
        behind < 15.0,
        "the full circle's frame 4 is behind the wall: {behind}"
    );
    let o = vitrum(&dir, &args(Some("240")));
    assert!(o.status.success(), "{}", stderr(&o));
    for k in 0..8 {
        let s = spread(&format!("g_{k}.png"));
        assert!(s > 30.0, "frame {k} sees the scene: spread {s}");
    }
    let o = vitrum(
        &dir,
        &["render", "--turntable", "4", "--arc", "400", "-o", "a.gif"],
    );
    assert_refused(&o, &["--arc"]);
}

#[test]
#[cfg_attr(vitrum_no_gpu, ignore = "no Vulkan driver on this machine")]
fn auto_picks_the_faster_backend_on_a_software_adapter_and_says_why() {
    if !gpu_available("auto_picks_the_faster_backend_on_a_software_adapter_and_says_why") {
        return;
    }
    let software = vitrum::gpu::adapters()
        .first()
        .is_some_and(|a| a.get_info().device_type == wgpu::DeviceType::Cpu);
    let dir = TempDir::new("nu-auto");
    let run = |scene: &str| {
        let o = vitrum(
            &dir,
            &[
                "render", "--scene", scene, "--width", "16", "--height", "12", "-q", "-o", "a.png",
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    let mesh = run("wineglass");
    let analytic = run("spheres");
    if software {
        assert!(
            mesh.contains("16x12 cpu (auto: software GPU adapter and a mesh scene"),
            "{mesh}"
        );
        assert!(
            analytic.contains("16x12 gpu (auto: software GPU adapter and an analytic scene"),
            "{analytic}"
        );
    } else {
        assert!(
            mesh.contains("16x12 gpu,"),
            "a hardware GPU keeps the GPU: {mesh}"
        );
        assert!(analytic.contains("16x12 gpu,"), "{analytic}");
    }
}

#[test]
#[cfg_attr(vitrum_no_gpu, ignore = "no Vulkan driver on this machine")]
fn a_cold_shader_compile_says_so_once() {
    if !gpu_available("a_cold_shader_compile_says_so_once") {
        return;
    }
    let dir = TempDir::new("nu-cold");
    let cache = dir.path().join("cache");
    let run = |quiet: bool| {
        let mut args = vec![
            "render",
            "--scene",
            "spheres",
            "--backend",
            "gpu",
            "--width",
            "8",
            "--height",
            "6",
            "-o",
            "s.png",
        ];
        if quiet {
            args.push("-q");
        }
        let o = command(&dir, &args)
            .env("VITRUM_CACHE_DIR", &cache)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let note = "note: compiling the GPU shader (first run only; later runs use the driver's cache)";
    let first = run(true);
    assert!(first.contains(note), "in quiet mode too: {first}");
    let later = run(false);
    assert!(!later.contains("compiling the GPU shader"), "{later}");
}
