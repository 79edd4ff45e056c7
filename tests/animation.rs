//! Animation: a turntable frame is the still with that azimuth, keyframes
//! give their values at the keys and the interpolated ones between, bad
//! keyframes are refused by name, and sequences and animated images hold
//! the frames asked for — on both backends, frames after the first reusing
//! the first one's pipelines.

mod support;

use support::cli::{TempDir, vitrum};
use support::gpu::gpu_available;
use vitrum::Scene;
use vitrum::scene::anim::{scene_at, turntable};

/// The glass scene's camera and a ball, small, with the orbit given by the
/// caller.
fn scene(camera: &str, extra: &str) -> Scene {
    let text = format!(
        "[render]\nwidth = 40\nheight = 30\n\
         [camera]\nlook_at = [0.0, 0.0, 1.0]\nfov = 40.0\n{camera}\n\
         [[lights]]\nposition = [4.0, -4.0, 7.0]\nintensity = [0.8, 0.8, 0.8]\n\
         [[lights]]\nposition = [-5.0, -2.0, 4.0]\nintensity = [0.3, 0.3, 0.4]\n\
         [materials.glass]\ncolor = [0.9, 0.95, 1.0]\nkd = 0.05\nks = 0.9\np = 100\nior = 1.5\n\
         [materials.floor]\ncolor = [0.8, 0.7, 0.5]\nkd = 0.9\n\
         [[objects]]\ntype = \"sphere\"\ncenter = [0.3, 0.0, 1.0]\nradius = 0.8\nmaterial = \"glass\"\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-4.0, -4.0, 0.0]\nedge_u = [8.0, 0.0, 0.0]\nedge_v = [0.0, 8.0, 0.0]\nmaterial = \"floor\"\n\
         {extra}"
    );
    Scene::from_toml_str(&text, ".").unwrap()
}

fn orbit(radius: f64, azimuth: f64, elevation: f64) -> String {
    format!("radius = {radius:?}\nazimuth = {azimuth:?}\nelevation = {elevation:?}")
}

fn cpu(s: &Scene) -> Vec<u8> {
    vitrum::cpu::render(s, &Default::default())
        .unwrap()
        .image
        .rgb8
}

#[test]
fn turntable_frame_k_is_the_still_at_that_azimuth() {
    let base = scene(&orbit(6.0, -90.0, 20.0), "");
    let n = 7;
    for k in [0, 1, 3, 6] {
        let frame = turntable(&base, k, n);
        let still = scene(
            &orbit(6.0, -90.0 + 360.0 * f64::from(k) / f64::from(n), 20.0),
            "",
        );
        assert_eq!(frame.camera, still.camera, "frame {k}");
        assert!(cpu(&frame) == cpu(&still), "frame {k} renders as the still");
    }
    // A look-at camera turns about the vertical through its target.
    let look = scene("eye = [0.0, -6.0, 2.0]", "");
    let half = turntable(&look, 2, 4);
    let e = half.camera.eye;
    assert!(
        (e - glam::DVec3::new(0.0, 6.0, 2.0)).length() < 1e-12,
        "{e}"
    );
}

#[test]
fn keyframes_give_their_values_at_the_keys_and_lines_between() {
    let keys = "[animation]\nfps = 10\n\
                [[keyframes]]\ntime = 0.0\nazimuth = -90.0\nradius = 6.0\n\
                lights = [{ intensity = [0.8, 0.8, 0.8] }]\n\
                [[keyframes]]\ntime = 2.0\nazimuth = 30.0\nradius = 8.0\n\
                lights = [{ intensity = [0.2, 0.2, 0.2] }]\n";
    let s = scene(&orbit(6.0, -90.0, 20.0), keys);
    let a = s.animation.as_ref().unwrap();
    assert_eq!((a.fps, a.keyframes.len()), (10.0, 2));
    let at_key = scene_at(&s, 2.0).unwrap();
    let still = scene(&orbit(8.0, 30.0, 20.0), "");
    assert_eq!(at_key.camera, still.camera);
    assert_eq!(at_key.lights[0].intensity, glam::DVec3::splat(0.2));
    assert_eq!(
        at_key.lights[1], s.lights[1],
        "an unkeyed light keeps its values"
    );
    let mid = scene_at(&s, 0.5).unwrap();
    let o = mid.camera.orbit.unwrap();
    assert_eq!((o.azimuth, o.radius, o.elevation), (-60.0, 6.5, 20.0));
    assert_eq!(mid.lights[0].intensity, glam::DVec3::splat(0.65));
    let mut still = scene(&orbit(6.5, -60.0, 20.0), "");
    assert_eq!(mid.camera, still.camera);
    still.lights[0].intensity = glam::DVec3::splat(0.65);
    assert!(cpu(&mid) == cpu(&still), "the frame renders as the still");
    // Before the first and after the last key the values hold.
    assert_eq!(scene_at(&s, 9.0).unwrap().camera, at_key.camera);
}

#[test]
fn bad_keyframes_are_refused_by_name() {
    let cases = [
        (
            "[[keyframes]]\ntime = 1.0\n[[keyframes]]\ntime = 0.5\n",
            "must increase",
        ),
        (
            "[[keyframes]]\ntime = 0.0\neye = [1.0, 2.0, 3.0]\n",
            "orbit form",
        ),
        (
            "[[keyframes]]\ntime = 0.0\nazimuth_deg = 3.0\n",
            "keyframes[0].azimuth_deg",
        ),
        (
            "[[keyframes]]\ntime = 0.0\nradius = -1.0\n",
            "radius must be > 0",
        ),
        (
            "[[keyframes]]\ntime = 0.0\nlights = [{}, {}, {}]\n",
            "3 lights keyed",
        ),
        ("[animation]\nfps = 24\n", "needs [[keyframes]]"),
        (
            "[animation]\ninterpolation = \"cubic\"\n[[keyframes]]\ntime = 0.0\n",
            "catmull-rom",
        ),
    ];
    for (extra, want) in cases {
        let text = format!(
            "[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n\
             [[lights]]\nposition = [0.0, 0.0, 5.0]\nintensity = [1.0, 1.0, 1.0]\n\
             [[lights]]\nposition = [0.0, 1.0, 5.0]\nintensity = [1.0, 1.0, 1.0]\n{extra}"
        );
        let e = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
        assert!(e.contains(want), "{extra:?}: {e}");
    }
    let look_at = "[camera]\nlook_at = [0.0, 0.0, 0.0]\neye = [0.0, -5.0, 1.0]\nfov = 40.0\n\
                   [[keyframes]]\ntime = 0.0\nazimuth = 3.0\n";
    let e = Scene::from_toml_str(look_at, ".").unwrap_err().to_string();
    assert!(e.contains("look-at form"), "{e}");
}

const SCENE_FILE: &str = "[render]\nwidth = 24\nheight = 18\n\
[camera]\nlook_at = [0.0, 0.0, 1.0]\nradius = 6.0\nazimuth = -90.0\nelevation = 20.0\nfov = 40.0\n\
[[lights]]\nposition = [4.0, -4.0, 7.0]\nintensity = [0.8, 0.8, 0.8]\n\
[materials.glass]\ncolor = [0.9, 0.95, 1.0]\nkd = 0.05\nks = 0.9\np = 100\nior = 1.5\n\
[materials.floor]\ncolor = [0.8, 0.7, 0.5]\nkd = 0.9\n\
[[objects]]\ntype = \"sphere\"\ncenter = [0.3, 0.0, 1.0]\nradius = 0.8\nmaterial = \"glass\"\n\
[[objects]]\ntype = \"quad\"\ncorner = [-4.0, -4.0, 0.0]\nedge_u = [8.0, 0.0, 0.0]\nedge_v = [0.0, 8.0, 0.0]\nmaterial = \"floor\"\n";

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn sequences_and_animated_images(backend: &str) {
    let dir = TempDir::new(&format!("anim-{backend}"));
    dir.write("s.toml", SCENE_FILE);
    std::fs::create_dir(dir.path().join("frames")).unwrap();
    let b = ["--backend", backend, "-q"];
    let mut args = vec![
        "render",
        "s.toml",
        "--turntable",
        "4",
        "-o",
        "frames/f_%03d.png",
    ];
    args.extend(b);
    let err = ok(&vitrum(&dir, &args));
    assert!(err.contains("4 frame(s)"), "{err}");
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["f_000.png", "f_001.png", "f_002.png", "f_003.png"]);
    // Frame 2 alone (a farm's array task) is the same file.
    let mut one = vec![
        "render",
        "s.toml",
        "--turntable",
        "4",
        "--frames",
        "2",
        "-o",
        "f_%03d.png",
    ];
    one.extend(b);
    ok(&vitrum(&dir, &one));
    assert_eq!(
        std::fs::read(dir.path().join("f_002.png")).unwrap(),
        std::fs::read(dir.path().join("frames/f_002.png")).unwrap()
    );
    // And it is the still at azimuth -90 + 180.
    dir.write(
        "still.toml",
        SCENE_FILE.replace("azimuth = -90.0", "azimuth = 90.0"),
    );
    let mut still = vec!["render", "still.toml", "-o", "still.png"];
    still.extend(b);
    ok(&vitrum(&dir, &still));
    let a = image::open(dir.path().join("still.png")).unwrap().to_rgb8();
    let f = image::open(dir.path().join("f_002.png")).unwrap().to_rgb8();
    assert!(
        a.as_raw() == f.as_raw(),
        "frame 2 is the still at azimuth 90"
    );
    for (name, frames) in [("spin.gif", 5u32), ("spin.apng", 5)] {
        let mut args = vec!["render", "s.toml", "--turntable", "5", "-o", name];
        args.extend(b);
        ok(&vitrum(&dir, &args));
        let path = dir.path().join(name);
        let count = if name.ends_with(".gif") {
            use image::AnimationDecoder;
            let d = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
                std::fs::File::open(&path).unwrap(),
            ))
            .unwrap();
            d.into_frames().count() as u32
        } else {
            let d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
            let r = d.read_info().unwrap();
            r.info().animation_control().unwrap().num_frames
        };
        assert_eq!(count, frames, "{name}");
    }
}

#[test]
fn cpu_frames_go_to_sequences_and_animated_images() {
    sequences_and_animated_images("cpu");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_frames_go_to_sequences_and_animated_images() {
    if !gpu_available("gpu_frames_go_to_sequences_and_animated_images") {
        return;
    }
    sequences_and_animated_images("gpu");
    // A second renderer would take the first one's pipelines; a frame set
    // into the first renderer draws what a renderer of its own would, for
    // a scene of lists and for a mesh in a BVH.
    use vitrum::gpu::{GpuOptions, GpuRenderer};
    let base = scene(&orbit(6.0, -90.0, 20.0), "");
    let options = GpuOptions::default();
    let a = GpuRenderer::new(&turntable(&base, 0, 8), &options).unwrap();
    let b = GpuRenderer::new(&turntable(&base, 1, 8), &options).unwrap();
    assert!(a.shares_pipelines_with(&b));
    for base in [base, support::gpu::builtin("wineglass", 40, 30)] {
        let mut kept = GpuRenderer::new(&turntable(&base, 0, 8), &options).unwrap();
        for k in [3, 5] {
            let frame = turntable(&base, k, 8);
            kept.set_frame(&frame).unwrap();
            let reused = kept.render(None).unwrap();
            let fresh = GpuRenderer::new(&frame, &options)
                .unwrap()
                .render(None)
                .unwrap();
            assert!(reused.image.rgb8 == fresh.image.rgb8, "frame {k}");
            assert_eq!(reused.rays, fresh.rays, "frame {k}");
        }
        let mut other = base.clone();
        other.objects.pop();
        other.object_sources.pop();
        let e = kept.set_frame(&other).unwrap_err().to_string();
        assert!(e.contains("only the camera and the lights"), "{e}");
    }
}

#[test]
fn frame_arguments_are_checked_before_any_work() {
    let dir = TempDir::new("anim-refusals");
    dir.write("s.toml", SCENE_FILE);
    let cases: [(&[&str], &str); 6] = [
        (&["--turntable", "4", "-o", "x.png"], "%04d pattern"),
        (&["--frames", "1..2", "-o", "x_%d.png"], "needs --turntable"),
        (&["-o", "x_%d.png"], "needs --turntable"),
        (
            &["--turntable", "4", "--frames", "2..9", "-o", "x_%d.png"],
            "last frame, 3",
        ),
        (
            &["--turntable", "4", "--frames", "3..1", "-o", "x_%d.png"],
            "A..B",
        ),
        (&["--turntable", "0", "-o", "x_%d.png"], "--turntable"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["render", "s.toml", "--backend", "cpu", "-q"];
        args.extend_from_slice(extra);
        let out = vitrum(&dir, &args);
        assert!(!out.status.success(), "{extra:?}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(want), "{extra:?}: {e}");
    }
    assert_eq!(dir.entries(), ["s.toml"], "nothing written");
}
