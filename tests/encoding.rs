//! Output for screens (docs/model.md §5.9): the sRGB curve and the filmic
//! tone curve have their known values, a flat background comes out as the
//! bytes they predict on both backends, the defaults leave §5.7 alone, the
//! GPU agrees with the CPU, and bad settings are refused by name.

mod support;

use support::gpu::{builtin, gpu_available};
use vitrum::Scene;
use vitrum::scene::{Encoding, Tone};

#[test]
fn the_srgb_curve_has_its_known_values() {
    let e = Encoding::Srgb;
    assert_eq!(e.apply(0.0), 0.0);
    assert!((e.apply(1.0) - 1.0).abs() < 1e-12);
    // The joint of the two pieces: 12.92 * 0.0031308 = 0.04045.
    assert!((e.apply(0.003_130_8) - 0.040_449_936).abs() < 1e-9);
    assert!((e.apply(0.5) - 0.735_356_983).abs() < 1e-8);
    assert!((e.apply(0.18) - 0.461_356_129).abs() < 1e-8);
    assert_eq!(Encoding::Linear.apply(0.37), 0.37);
}

#[test]
fn the_tone_curves_have_their_known_values() {
    assert_eq!(Tone::Clamp.apply(0.3, 2.0), 0.6);
    assert_eq!(Tone::Clamp.apply(0.7, 2.0), 1.0);
    assert_eq!(Tone::Clamp.apply(-0.1, 1.0), 0.0);
    let f = |x| Tone::Filmic.apply(x, 1.0);
    assert_eq!(f(0.0), 0.0);
    assert!((f(1.0) - 2.54 / 3.16).abs() < 1e-12);
    assert_eq!(f(1e6), 1.0, "the fit tends to 2.51 / 2.43, clamped");
    // Monotone: brighter in, brighter out.
    let mut last = 0.0;
    for i in 1..100 {
        let y = f(f64::from(i) * 0.05);
        assert!(y > last);
        last = y;
    }
}

/// A scene of nothing but its background, `b` in every channel.
fn flat(b: f64, render: &str) -> Scene {
    let text = format!(
        "background = [{b:?}, {b:?}, {b:?}]\n[render]\nwidth = 8\nheight = 6\n{render}\n\
         [camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n"
    );
    Scene::from_toml_str(&text, ".").unwrap()
}

fn bytes_of(image: &vitrum::Image) -> Vec<u8> {
    let mut v = image.rgb8.clone();
    v.sort_unstable();
    v.dedup();
    v
}

#[test]
fn a_flat_background_gives_the_predicted_bytes_on_the_cpu() {
    let r = |s: &Scene| vitrum::cpu::render(s, &Default::default()).unwrap().image;
    assert_eq!(bytes_of(&r(&flat(0.2, ""))), [51]);
    // srgb(0.2) = 0.48453, * 255 = 123.6.
    assert_eq!(bytes_of(&r(&flat(0.2, "encoding = \"srgb\""))), [124]);
    // One stop up: 0.4, clamped, linear.
    assert_eq!(bytes_of(&r(&flat(0.2, "exposure = 1.0"))), [102]);
    // filmic(0.2) = 0.2 (0.502 + 0.03) / (0.2 (0.486 + 0.59) + 0.14) = 0.29822.
    assert_eq!(bytes_of(&r(&flat(0.2, "tone = \"filmic\""))), [76]);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_gpu_encodes_as_the_cpu() {
    if !gpu_available("the_gpu_encodes_as_the_cpu") {
        return;
    }
    let gpu = |s: &Scene| vitrum::gpu::render(s, &Default::default()).unwrap();
    assert_eq!(
        bytes_of(&gpu(&flat(0.2, "encoding = \"srgb\"")).image),
        [124]
    );
    assert_eq!(bytes_of(&gpu(&flat(0.2, "tone = \"filmic\"")).image), [76]);
    let mut s = builtin("glass", 64, 48);
    s.render.encoding = Encoding::Srgb;
    s.render.tone = Tone::Filmic;
    s.render.exposure = 0.5;
    let g = gpu(&s).image;
    let c = vitrum::cpu::render(&s, &Default::default()).unwrap().image;
    let off = g
        .rgb8
        .iter()
        .zip(&c.rgb8)
        .filter(|(a, b)| a.abs_diff(**b) > 1)
        .count();
    assert!(
        off * 100 < g.rgb8.len(),
        "{off} channels differ by more than 1/255"
    );
}

#[test]
fn bad_output_settings_are_refused_by_name() {
    for (render, want) in [
        ("encoding = \"gamma\"", "render.encoding: unknown encoding"),
        ("tone = \"aces\"", "render.tone: unknown tone curve"),
        (
            "exposure = 100.0",
            "render.exposure: exposure must be in -20..=20",
        ),
    ] {
        let text = format!(
            "[render]\n{render}\n[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 5.0\nazimuth = 0.0\nelevation = 10.0\nfov = 40.0\n"
        );
        let e = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
        assert!(e.contains(want), "{render}: {e}");
    }
}

#[test]
fn png_output_records_its_encoding_and_compare_says_which_space() {
    use support::cli::{TempDir, vitrum};
    let dir = TempDir::new("encoding-compare");
    let render = |out: &str, encoding: &str| {
        let o = vitrum(
            &dir,
            &[
                "render",
                "--scene",
                "spheres",
                "--backend",
                "cpu",
                "--width",
                "64",
                "--height",
                "48",
                "--encoding",
                encoding,
                "-q",
                "-o",
                out,
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    render("linear.png", "linear");
    render("srgb.png", "srgb");
    let space = |f: &str| vitrum::image::space_of(&dir.path().join(f)).0;
    assert_eq!(space("linear.png"), vitrum::image::Space::Linear);
    assert_eq!(space("srgb.png"), vitrum::image::Space::Srgb);
    let compare = |a: &str, b: &str| {
        let o = vitrum(&dir, &["compare", a, b]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    // The same render in two encodings meets in linear and agrees to
    // within sRGB's quantisation (at most 2 levels near white).
    let out = compare("linear.png", "srgb.png");
    assert!(
        out.contains("colour space:")
            && out.contains("linear (vitrum-encoding chunk) and sRGB (vitrum-encoding chunk)")
            && out.contains("compared in linear: srgb.png decoded from sRGB"),
        "{out}"
    );
    let max = out
        .lines()
        .find_map(|l| l.strip_prefix("max abs error:"))
        .and_then(|v| v.trim().split('/').next()?.parse::<f64>().ok())
        .expect("a max abs error line");
    assert!(max <= 2.0, "{out}");
    let out = compare("linear.png", "linear.png");
    assert!(out.contains("compared as stored"), "{out}");
    // An image vitrum did not tag is compared as stored.
    vitrum::Image::load(dir.path().join("srgb.png"))
        .unwrap()
        .save(dir.path().join("plain.png"))
        .unwrap();
    let out = compare("linear.png", "plain.png");
    assert!(
        out.contains("untagged (no tag); compared as stored"),
        "{out}"
    );
}
