//! Environment images: the studio round-trips through .exr exactly and
//! through .hdr within RGBE precision, bad files are refused with a message
//! naming them, `vitrum gen environment` writes a file that loads or
//! refuses with no file, and the studio has the lights and floor its
//! documentation promises.

mod support;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;
use vitrum::r#gen::studio::{DEFAULT_WIDTH, SOFTBOXES, radiance};
use vitrum::scene::env_file::{MAX_TEXELS, read_environment, write_environment};
use vitrum::scene::{EnvImage, Environment};

use support::cli::{TempDir, vitrum};

/// `image` as an [`Environment`] with no rotation, intensity 1.
fn environment(image: EnvImage) -> Environment {
    Environment {
        source: PathBuf::from("test"),
        image: Arc::new(image),
        rotate: 0.0,
        intensity: 1.0,
    }
}

/// Writes raw RGB or RGBA f32 texels as an .exr with the `image` crate,
/// bypassing vitrum's checks.
fn write_raw_exr(path: &Path, width: u32, height: u32, texels: Vec<f32>) {
    let img = if texels.len() == (width * height * 4) as usize {
        image::DynamicImage::ImageRgba32F(
            image::ImageBuffer::from_raw(width, height, texels).unwrap(),
        )
    } else {
        image::DynamicImage::ImageRgb32F(
            image::ImageBuffer::from_raw(width, height, texels).unwrap(),
        )
    };
    img.save(path).unwrap();
}

/// The error reading `path`, which must be one.
fn read_error(path: &Path) -> String {
    match read_environment(path) {
        Ok(img) => panic!("{} read as {}x{}", path.display(), img.width, img.height),
        Err(e) => e,
    }
}

#[test]
fn exr_round_trips_exactly() {
    let dir = TempDir::new("env-exr");
    let img = EnvImage::studio(64, 32);
    for name in ["s.exr", "S.EXR"] {
        let path = dir.path().join(name);
        write_environment(&path, &img).unwrap();
        assert_eq!(read_environment(&path).unwrap(), img, "{name}");
    }
    // Written atomically: no temporary left behind.
    assert_eq!(dir.entries(), ["S.EXR", "s.exr"]);
}

#[test]
fn hdr_round_trips_within_rgbe_precision() {
    let dir = TempDir::new("env-hdr");
    let img = EnvImage::studio(DEFAULT_WIDTH, DEFAULT_WIDTH / 2);
    let path = dir.path().join("studio.hdr");
    write_environment(&path, &img).unwrap();
    let back = read_environment(&path).unwrap();
    assert_eq!((back.width, back.height), (img.width, img.height));
    // RGBE keeps 8 bits of mantissa under the largest channel's exponent:
    // each channel is within 1/128 of that channel's value... or of the
    // texel's largest, for the smaller channels.
    for (i, (a, b)) in img.texels.iter().zip(&back.texels).enumerate() {
        let max = a.iter().copied().fold(0.0f32, f32::max);
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= max / 128.0,
                "texel {i} channel {c}: wrote {a:?}, read {b:?}"
            );
        }
    }
}

#[test]
fn alpha_is_dropped() {
    let dir = TempDir::new("env-alpha");
    let path = dir.path().join("a.exr");
    write_raw_exr(&path, 2, 1, vec![1.0, 2.0, 3.0, 0.5, 4.0, 5.0, 6.0, 0.0]);
    let img = read_environment(&path).unwrap();
    assert_eq!(img.texels, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
}

#[test]
fn bad_files_are_refused_naming_the_file() {
    let dir = TempDir::new("env-bad");
    let p = |name: &str| dir.path().join(name);

    let e = read_error(&p("missing.hdr"));
    assert!(
        e.contains("missing.hdr") && e.contains("cannot open"),
        "{e}"
    );

    dir.write("studio.png", b"not read");
    let e = read_error(&p("studio.png"));
    assert!(
        e.contains("studio.png") && e.contains(".hdr") && e.contains(".exr"),
        "{e}"
    );

    dir.write(
        "corrupt.hdr",
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\nnonsense\n",
    );
    let e = read_error(&p("corrupt.hdr"));
    assert!(e.contains("corrupt.hdr") && e.contains("decode"), "{e}");
    dir.write("corrupt.exr", b"\x76\x2f\x31\x01 not an exr at all");
    let e = read_error(&p("corrupt.exr"));
    assert!(e.contains("corrupt.exr") && e.contains("decode"), "{e}");
    // A valid header whose texels are cut off.
    let whole = p("whole.hdr");
    write_environment(&whole, &EnvImage::studio(64, 32)).unwrap();
    let bytes = std::fs::read(&whole).unwrap();
    dir.write("cut.hdr", &bytes[..bytes.len() / 2]);
    let e = read_error(&p("cut.hdr"));
    assert!(e.contains("cut.hdr"), "{e}");

    // Refused from the header, before any texel is decoded (there are none).
    dir.write(
        "huge.hdr",
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 10000 +X 20000\n",
    );
    let e = read_error(&p("huge.hdr"));
    assert!(
        e.contains("huge.hdr") && e.contains("20000x10000") && e.contains(&MAX_TEXELS.to_string()),
        "{e}"
    );

    let mut texels = vec![0.5f32; 4 * 3 * 3];
    texels[(2 * 4 + 1) * 3 + 1] = f32::NAN;
    write_raw_exr(&p("nan.exr"), 4, 3, texels);
    let e = read_error(&p("nan.exr"));
    assert!(e.contains("nan.exr") && e.contains("(1, 2)"), "{e}");

    let mut texels = vec![0.5f32; 4 * 3 * 3];
    texels[3 * 3 + 2] = -0.25;
    write_raw_exr(&p("negative.exr"), 4, 3, texels);
    let e = read_error(&p("negative.exr"));
    assert!(e.contains("negative.exr") && e.contains("(3, 0)"), "{e}");

    let mut texels = vec![0.5f32; 4 * 3 * 3];
    texels[0] = f32::INFINITY;
    write_raw_exr(&p("inf.exr"), 4, 3, texels);
    let e = read_error(&p("inf.exr"));
    assert!(e.contains("inf.exr") && e.contains("(0, 0)"), "{e}");
}

#[test]
fn writing_refuses_bad_images_and_extensions_and_leaves_no_file() {
    let dir = TempDir::new("env-write-bad");
    let img = EnvImage::studio(16, 8);
    let e = write_environment(&dir.path().join("s.png"), &img).unwrap_err();
    assert!(e.contains("s.png") && e.contains(".hdr"), "{e}");
    let mut nan = img.clone();
    nan.texels[17] = [0.0, f32::NAN, 0.0];
    let e = write_environment(&dir.path().join("nan.exr"), &nan).unwrap_err();
    assert!(e.contains("nan.exr") && e.contains("(1, 1)"), "{e}");
    let e = write_environment(&dir.path().join("missing/s.hdr"), &img).unwrap_err();
    assert!(e.contains("s.hdr"), "{e}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn the_studio_has_its_documented_lights_and_floor() {
    let img = EnvImage::studio(DEFAULT_WIDTH, DEFAULT_WIDTH / 2);
    assert!(
        img.texels
            .iter()
            .flatten()
            .all(|c| c.is_finite() && *c >= 0.0)
    );
    let env = environment(img);
    let names: Vec<&str> = SOFTBOXES.iter().map(|b| b.name).collect();
    assert_eq!(names, ["key", "fill", "rim"]);
    for b in SOFTBOXES {
        let r = env.radiance(b.direction());
        assert!(
            r.min_element() > 3.0,
            "{} softbox at its centre: {r}",
            b.name
        );
        assert!(
            r.max_element() <= 10.0,
            "{} softbox at its centre: {r}",
            b.name
        );
    }
    // Key front-left and high, fill to the right, rim behind (for a camera
    // on -y looking along +y, +x to its right).
    let key = SOFTBOXES[0].direction();
    assert!(key.x < 0.0 && key.y < 0.0 && key.z > 0.5, "{key}");
    assert!(SOFTBOXES[1].direction().x > 0.5);
    assert!(SOFTBOXES[2].direction().y > 0.9);
    let down = env.radiance(DVec3::NEG_Z);
    assert!(down.max_element() < 0.15, "{down}");
    // The floor lightens towards the horizon; the backdrop is grey.
    let low = env.radiance(DVec3::new(1.0, 0.0, -0.2).normalize());
    assert!(low.x > down.x && low.x < 0.15, "{low}");
    let up = env.radiance(DVec3::Z);
    assert!(up.x > 0.2 && up.x < 0.4, "{up}");
    let behind = env.radiance(DVec3::new(0.0, 1.0, 0.5).normalize());
    assert!(behind.x > 0.2 && behind.x < 0.4, "{behind}");
}

#[test]
fn texels_are_the_mean_of_the_function_over_them() {
    // Away from edges a texel's value is close to the function at its
    // centre, which is the inverse of the lookup mapping.
    let (w, h) = (128u32, 64u32);
    let img = EnvImage::studio(w, h);
    let env = environment(img.clone());
    for (x, y) in [(5, 5), (64, 60), (100, 20), (3, 40)] {
        let u = (f64::from(x) + 0.5) / f64::from(w);
        let v = (f64::from(y) + 0.5) / f64::from(h);
        let (phi, theta) = ((0.5 - u) * std::f64::consts::TAU, v * std::f64::consts::PI);
        let d = DVec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        let (cx, cy) = env.texel_coords(d);
        assert!(
            (cx - (f64::from(x) + 0.5)).abs() < 1e-9 && (cy - (f64::from(y) + 0.5)).abs() < 1e-9
        );
        let t = img.texel(x, y);
        let f = radiance(d);
        assert!(
            (t - f).abs().max_element() < 0.02 * f.max_element() + 1e-3,
            "({x}, {y}): {t} vs {f}"
        );
    }
}

#[test]
fn scene_files_load_written_environments() {
    let dir = TempDir::new("env-scene");
    let img = EnvImage::studio(32, 16);
    write_environment(&dir.path().join("studio.exr"), &img).unwrap();
    let toml = "[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = -90.0\nelevation = 0.0\nfov = 40.0\n\
        [environment]\nfile = \"studio.exr\"\nrotate = 30.0\n";
    let scene = support::scene_in(toml, dir.path().to_str().unwrap());
    let env = scene.environment.expect("the scene has an environment");
    assert_eq!(*env.image, img);
    assert_eq!(env.rotate, 30.0);
}

#[test]
fn gen_environment_writes_a_file_that_loads() {
    let dir = TempDir::new("env-gen");
    let o = vitrum(&dir, &["gen", "environment"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "studio.hdr: studio environment, 512x256 texels\n"
    );
    let img = read_environment(&dir.path().join("studio.hdr")).unwrap();
    assert_eq!((img.width, img.height), (512, 256));
    assert_eq!(dir.entries(), ["studio.hdr"]);

    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let out = dir.path().join("sub/studio.exr");
    let o = vitrum(
        &dir,
        &[
            "gen",
            "environment",
            "--width",
            "64",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read_environment(&out).unwrap(), EnvImage::studio(64, 32));
}

#[test]
fn gen_environment_refuses_bad_requests_and_leaves_no_file() {
    let dir = TempDir::new("env-gen-refuses");
    for (args, words) in [
        (
            &["gen", "environment", "-o", "missing/studio.hdr"][..],
            &["missing", "does not exist"][..],
        ),
        (
            &["gen", "environment", "-o", "studio.png"],
            &["studio.png", ".hdr or .exr"],
        ),
        (
            &["gen", "environment", "--width", "4"],
            &["--width", "8..=8192", "got 4"],
        ),
        (
            &["gen", "environment", "--width", "16384"],
            &["--width", "got 16384"],
        ),
        (
            &["gen", "environment", "--triangles", "100"],
            &["--triangles"],
        ),
        (&["gen", "wineglass", "--width", "64"], &["--width"]),
    ] {
        let o = vitrum(&dir, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        for w in words {
            assert!(err.contains(w), "{args:?}: {err}");
        }
        assert!(
            dir.entries().is_empty(),
            "{args:?} left {:?}",
            dir.entries()
        );
    }
}

#[test]
fn the_environment_flag_replaces_the_background_or_names_a_bad_file() {
    let dir = TempDir::new("environment-flag");
    let run = |extra: &[&str], out: &str| {
        let mut args = vec![
            "render",
            "--scene",
            "spheres",
            "--backend",
            "cpu",
            "--width",
            "40",
            "--height",
            "30",
            "-q",
            "-o",
            out,
        ];
        args.extend_from_slice(extra);
        vitrum(&dir, &args)
    };
    assert!(run(&[], "plain.png").status.success());
    let o = run(&["--environment", "studio"], "studio.png");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = vitrum::Image::load(dir.path().join("plain.png")).unwrap();
    let b = vitrum::Image::load(dir.path().join("studio.png")).unwrap();
    assert_ne!(a.rgb8, b.rgb8, "the studio replaces the background");
    let o = run(&["--environment", "nothere.hdr"], "bad.png");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--environment") && e.contains("nothere.hdr"),
        "{e}"
    );
    assert!(
        !dir.path().join("bad.png").exists(),
        "no file for a failed render"
    );
}
