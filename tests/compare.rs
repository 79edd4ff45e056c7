//! The comparator proven to see differences: metrics with known answers on
//! hand-made images, deliberately wrong renders (shifted a pixel, red scaled
//! by 0.98, a NaN pixel in an EXR) that must fail limits the exact image
//! passes, clear errors, `vitrum compare` and `vitrum zoom` exit codes, and
//! zoom's pixel replication.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use vitrum::image::{
    AnyImage, Difference, FloatImage, Limit, NON_FINITE_COLOR, Thresholds, difference, flip_map,
    heat_map, window, zoom,
};
use vitrum::scene::builtin;
use vitrum::{Error, Image, Scene, cpu};

/// A fresh folder for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("vitrum-compare-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// `join` as a `&str` argument for the binary.
    fn arg(&self, name: &str) -> String {
        self.join(name).to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn vitrum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(args)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

/// A solid image.
fn solid(width: u32, height: u32, rgb: [u8; 3]) -> Image {
    Image::from_rgb8(width, height, rgb.repeat((width * height) as usize))
}

/// The built-in glass scene, small, rendered once by the CPU reference.
fn glass() -> &'static Image {
    static GLASS: OnceLock<Image> = OnceLock::new();
    GLASS.get_or_init(|| {
        let mut scene = Scene::from_toml_str(builtin("glass").unwrap().toml, ".").unwrap();
        scene.render.width = 96;
        scene.render.height = 72;
        let options = cpu::CpuOptions::default();
        cpu::render(&scene, &options).unwrap().image
    })
}

/// `image` moved one pixel right, its first column repeated.
fn shifted(image: &Image) -> Image {
    let mut rgb8 = Vec::with_capacity(image.rgb8.len());
    for y in 0..image.height {
        for x in 0..image.width {
            rgb8.extend(image.pixel(x.saturating_sub(1), y));
        }
    }
    Image::from_rgb8(image.width, image.height, rgb8)
}

/// `image` with red scaled by 0.98 and rounded.
fn red_scaled(image: &Image) -> Image {
    let mut out = image.clone();
    for px in out.rgb8.chunks_exact_mut(3) {
        px[0] = (f64::from(px[0]) * 0.98).round() as u8;
    }
    out
}

/// `image` as linear floats, `v / 255`.
fn floats(image: &Image) -> FloatImage {
    FloatImage {
        width: image.width,
        height: image.height,
        rgb: image
            .rgb8
            .chunks_exact(3)
            .map(|p| [0, 1, 2].map(|c| f32::from(p[c]) / 255.0))
            .collect(),
    }
}

fn save_exr(path: &Path, image: &FloatImage) {
    let flat: Vec<f32> = image.rgb.iter().flatten().copied().collect();
    image::Rgb32FImage::from_raw(image.width, image.height, flat)
        .unwrap()
        .save(path)
        .unwrap();
}

/// Limits a CI job might hold a GPU render to: what exact equality passes.
fn ci_limits() -> Thresholds {
    Thresholds {
        max_flip_mean: Some(0.002),
        max_flip_p99: None,
        max_bad_share: Some(0.001),
        allow_non_finite: false,
    }
}

fn near(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn one_channel_off_by_51_levels_everywhere() {
    let (a, b) = (solid(5, 4, [100, 100, 100]), solid(5, 4, [151, 100, 100]));
    let d = difference(&a, &b).unwrap();
    // Each pixel errs by 51/255 = 0.2 in one channel of three: MSE = 0.04 / 3.
    let rmse = 0.2 / 3f64.sqrt();
    near(d.rmse, rmse, "rmse");
    near(d.psnr, 20.0 * (3f64.sqrt() / 0.2).log10(), "psnr"); // 18.751 dB
    near(d.psnr, 18.750_612_633_917, "psnr by number");
    assert_eq!((d.max_abs, d.pixels), (51, 20));
    near(d.max_error, 0.2, "max error");
    assert_eq!(
        (d.over_1, d.over_2, d.over_4, d.non_finite),
        (20, 20, 20, 0)
    );
    assert!(d.flip_mean > 0.05, "a 20% red shift is visible: {d:?}");
}

#[test]
fn half_the_pixels_black_against_white() {
    let a = solid(4, 2, [255; 3]);
    let mut b = a.clone();
    b.rgb8[..12].fill(0); // the top row
    let d = difference(&a, &b).unwrap();
    // Half the channels err by 1: MSE 0.5, PSNR 10 log10(2).
    near(d.rmse, 0.5f64.sqrt(), "rmse");
    near(d.psnr, 10.0 * 2f64.log10(), "psnr");
    assert_eq!((d.max_abs, d.over_1, d.over_4), (255, 4, 4));
    assert!(d.flip_p99 > 0.5, "black on white is FLIP's worst: {d:?}");
}

#[test]
fn one_level_is_not_over_one_level_but_two_are() {
    let a = solid(3, 3, [10, 20, 30]);
    let mut b = a.clone();
    b.rgb8[0] = 11; // pixel 0: one level
    b.rgb8[5] = 32; // pixel 1: two levels
    let d = difference(&a, &b).unwrap();
    assert_eq!((d.over_1, d.over_2, d.over_4, d.max_abs), (1, 0, 0, 2));
    near(d.rmse, (5.0 / 27.0f64).sqrt() / 255.0, "rmse"); // (1 + 4) / (9 * 3)
}

#[test]
fn identical_images_pass_the_strictest_limits() {
    let d = difference(glass(), glass()).unwrap();
    assert_eq!((d.rmse, d.max_abs, d.over_1, d.non_finite), (0.0, 0, 0, 0));
    assert!(d.psnr.is_infinite());
    assert_eq!((d.flip_mean, d.flip_p99), (0.0, 0.0));
    let strictest = Thresholds {
        max_flip_mean: Some(0.0),
        max_flip_p99: Some(0.0),
        max_bad_share: Some(0.0),
        allow_non_finite: false,
    };
    assert_eq!(strictest.check(&d), vec![]);
}

/// Asserts `wrong` differs from the glass render and fails [`ci_limits`],
/// which the render passes against itself; returns the figures.
fn assert_caught(wrong: &Image, what: &str) -> Difference {
    assert!(
        ci_limits()
            .check(&difference(glass(), glass()).unwrap())
            .is_empty()
    );
    let d = difference(glass(), wrong).unwrap();
    eprintln!("{what}: {d:?}");
    assert!(
        d.rmse > 0.0 && d.over_1 > 0 && d.flip_mean > 0.0,
        "{what}: {d:?}"
    );
    let failed = ci_limits().check(&d);
    assert!(!failed.is_empty(), "{what} passed the CI limits: {d:?}");
    d
}

#[test]
fn an_image_shifted_one_pixel_is_caught() {
    let d = assert_caught(&shifted(glass()), "shifted");
    let failed: Vec<Limit> = ci_limits().check(&d).iter().map(|e| e.limit).collect();
    assert_eq!(failed, [Limit::FlipMean, Limit::BadShare], "{d:?}");
}

#[test]
fn red_scaled_by_0_98_is_caught() {
    let wrong = red_scaled(glass());
    let d = assert_caught(&wrong, "red x 0.98");
    assert!(d.max_abs >= 2, "{d:?}");
    let failed: Vec<Limit> = ci_limits().check(&d).iter().map(|e| e.limit).collect();
    assert!(failed.contains(&Limit::BadShare), "{failed:?}");
    // The heat map lights exactly where the pixel changed.
    let heat = heat_map(glass(), &wrong, 32).unwrap();
    for (i, (p, q)) in glass().rgb8.chunks(3).zip(wrong.rgb8.chunks(3)).enumerate() {
        let lit = heat.rgb8[3 * i..3 * i + 3] != [0, 0, 0];
        assert_eq!(lit, p != q, "heat map pixel {i}");
    }
}

#[test]
fn a_nan_pixel_in_an_exr_is_caught_and_counted() {
    let dir = TempDir::new("nan");
    let reference = floats(glass());
    let mut wrong = reference.clone();
    let nan_at = (20 * glass().width + 30) as usize;
    wrong.rgb[nan_at] = [f32::NAN, 0.5, 0.5];
    save_exr(&dir.join("ref.exr"), &reference);
    save_exr(&dir.join("nan.exr"), &wrong);
    let (a, b) = (
        AnyImage::load(dir.join("ref.exr")).unwrap(),
        AnyImage::load(dir.join("nan.exr")).unwrap(),
    );
    assert!(matches!(b, AnyImage::Float(_)), "an .exr loads as floats");

    let same = difference(&a, &a).unwrap();
    assert!(ci_limits().check(&same).is_empty(), "{same:?}");
    // The float copy reads as the 8-bit image it came from.
    let against_png = difference(glass(), &a).unwrap();
    assert!(
        against_png.rmse < 1e-6 && against_png.over_1 == 0,
        "{against_png:?}"
    );
    assert_eq!(against_png.flip_mean, 0.0);

    let d = difference(&a, &b).unwrap();
    assert_eq!((d.non_finite, d.over_4, d.max_abs), (1, 1, 255), "{d:?}");
    near(d.max_error, 1.0, "max error");
    // One pixel of n wrong by 1 in all three channels: RMSE 1 / sqrt(n).
    near(d.rmse, 1.0 / (d.pixels as f64).sqrt(), "rmse");
    assert!(d.flip_mean >= 1.0 / d.pixels as f64, "{d:?}");
    let failed = ci_limits().check(&d);
    assert_eq!(failed.len(), 1, "{failed:?}");
    assert_eq!(failed[0].limit, Limit::NonFinite);
    assert_eq!(failed[0].to_string(), "1 non-finite pixel(s)");
    let allowed = Thresholds {
        allow_non_finite: true,
        ..ci_limits()
    };
    assert!(allowed.check(&d).is_empty(), "one pixel is under 0.1%");

    for map in [flip_map(&a, &b).unwrap(), heat_map(&a, &b, 32).unwrap()] {
        let green: Vec<usize> = (0..d.pixels)
            .filter(|&i| map.rgb8[3 * i..3 * i + 3] == NON_FINITE_COLOR)
            .collect();
        assert_eq!(green, [nan_at], "only the NaN pixel is painted green");
    }
}

#[test]
fn infinities_count_as_non_finite_too() {
    let mut a = floats(&solid(3, 2, [128; 3]));
    let b = a.clone();
    a.rgb[1][2] = f32::INFINITY;
    a.rgb[4][0] = f32::NEG_INFINITY;
    let d = difference(&a, &b).unwrap();
    assert_eq!((d.non_finite, d.over_1), (2, 2), "{d:?}");
    assert!(d.rmse.is_finite() && d.flip_mean.is_finite(), "{d:?}");
}

#[test]
fn thresholds_pass_at_the_limit_and_fail_just_over_it() {
    let d = difference(&solid(10, 10, [0; 3]), &{
        let mut b = solid(10, 10, [0; 3]);
        b.rgb8[0] = 2; // one pixel of 100 is bad
        b
    })
    .unwrap();
    let at = |share| Thresholds {
        max_bad_share: Some(share),
        ..Thresholds::default()
    };
    assert!(at(0.01).check(&d).is_empty());
    let failed = at(0.0099).check(&d);
    assert_eq!(failed.len(), 1);
    assert_eq!((failed[0].limit, failed[0].value), (Limit::BadShare, 0.01));
    let flip = Thresholds {
        max_flip_mean: Some(d.flip_mean),
        max_flip_p99: Some(d.flip_p99 / 2.0),
        ..Thresholds::default()
    };
    let failed: Vec<Limit> = flip.check(&d).iter().map(|e| e.limit).collect();
    assert!(d.flip_p99 > 0.0, "{d:?}");
    assert_eq!(failed, [Limit::FlipP99]);
}

#[test]
fn size_mismatch_is_a_clear_error() {
    let e = difference(&solid(4, 3, [0; 3]), &solid(3, 4, [0; 3])).unwrap_err();
    assert!(matches!(e, Error::SizeMismatch(_)), "{e:?}");
    assert_eq!(e.to_string(), "images differ in size: 4x3 against 3x4");
    assert!(heat_map(&solid(1, 1, [0; 3]), &solid(2, 1, [0; 3]), 8).is_err());
    assert!(flip_map(&solid(1, 1, [0; 3]), &solid(1, 2, [0; 3])).is_err());
}

#[test]
fn unreadable_files_are_clear_errors() {
    let dir = TempDir::new("unreadable");
    let missing = dir.join("missing.png");
    let e = AnyImage::load(&missing).unwrap_err();
    assert!(matches!(e, Error::Input { .. }), "{e:?}");
    assert!(e.to_string().contains("missing.png"), "{e}");
    for name in ["garbage.png", "garbage.exr"] {
        std::fs::write(dir.join(name), "not an image").unwrap();
        let e = AnyImage::load(dir.join(name)).unwrap_err();
        assert!(e.to_string().starts_with("cannot read "), "{e}");
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn cli_compare_exit_codes_and_report() {
    let dir = TempDir::new("cli");
    glass().save(dir.join("a.png")).unwrap();
    red_scaled(glass()).save(dir.join("b.png")).unwrap();
    let (a, b, diff) = (dir.arg("a.png"), dir.arg("b.png"), dir.arg("diff.png"));

    let same = vitrum(&["compare", &a, &a, "--max-flip", "0", "--max-bad", "0"]);
    assert_eq!(same.status.code(), Some(0), "{}", text(&same.stderr));
    let out = text(&same.stdout);
    for line in [
        "rmse:",
        "psnr:",
        "max abs error:",
        "pixels > 1/255:",
        "pixels > 4/255:",
    ] {
        assert!(out.contains(line), "missing {line:?} in\n{out}");
    }
    for line in ["flip mean:", "flip p99:", "non-finite pixels: 0"] {
        assert!(out.contains(line), "missing {line:?} in\n{out}");
    }

    // Without limits the figures are reported and it passes.
    let o = vitrum(&["compare", &a, &b]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let o = vitrum(&["compare", &a, &b, "--max-bad", "0.1", "--diff", &diff]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.starts_with("error: comparison failed: "), "{err}");
    assert!(err.contains("off by more than 1/255 > 0.1%"), "{err}");
    // The diff is written before the verdict, for CI to keep.
    let map = Image::load(&diff).unwrap();
    assert_eq!((map.width, map.height), (glass().width, glass().height));
    assert_eq!(map, flip_map(glass(), &red_scaled(glass())).unwrap());
    let o = vitrum(&["compare", &a, &b, "--diff", &diff, "--diff-map", "heat"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        Image::load(&diff).unwrap(),
        heat_map(glass(), &red_scaled(glass()), 32).unwrap()
    );
    let o = vitrum(&["compare", &a, &b, "--max-flip", "2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("invalid setting --max-flip"));
}

#[test]
fn cli_compare_fails_on_nan_size_and_missing_files() {
    let dir = TempDir::new("cli-errors");
    let mut nan = floats(glass());
    nan.rgb[7] = [f32::NAN; 3];
    save_exr(&dir.join("nan.exr"), &nan);
    glass().save(dir.join("a.png")).unwrap();
    solid(3, 2, [0; 3]).save(dir.join("small.png")).unwrap();
    let (a, n) = (dir.arg("a.png"), dir.arg("nan.exr"));

    let o = vitrum(&["compare", &a, &n]);
    assert_eq!(o.status.code(), Some(1), "NaN fails even without limits");
    assert!(
        text(&o.stdout).contains("non-finite pixels: 1\n"),
        "{}",
        text(&o.stdout)
    );
    assert!(text(&o.stderr).contains("1 non-finite pixel(s)"));
    let o = vitrum(&["compare", &a, &n, "--allow-non-finite"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));

    let o = vitrum(&["compare", &a, &dir.arg("small.png")]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("images differ in size") && err.contains("is 96x72 but"),
        "{err}"
    );
    assert!(err.contains("small.png is 3x2"), "{err}");

    let o = vitrum(&["compare", &a, &dir.arg("missing.png")]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: cannot read ") && err.contains("missing.png"),
        "{err}"
    );
}

#[test]
fn zoom_replicates_each_pixel_into_a_block() {
    let src = glass();
    let z = zoom(src, (40, 30), 10, 3).unwrap();
    assert_eq!((z.width, z.height), (30, 30));
    let w = window(src, (40, 30), 10).unwrap();
    assert_eq!((w.x, w.y, w.width, w.height), (35, 25, 10, 10));
    for y in 0..z.height {
        for x in 0..z.width {
            assert_eq!(
                z.pixel(x, y),
                src.pixel(35 + x / 3, 25 + y / 3),
                "({x}, {y})"
            );
        }
    }
    let whole = zoom(src, (0, 0), 1000, 1).unwrap();
    assert_eq!(&whole, src, "size over the image at 1x is the image");
}

#[test]
fn zoom_windows_stay_inside_the_image() {
    let src = solid(20, 10, [1, 2, 3]);
    let at = |x, y, size| {
        let w = window(&src, (x, y), size).unwrap();
        (w.x, w.y, w.width, w.height)
    };
    assert_eq!(at(0, 0, 8), (0, 0, 8, 8));
    assert_eq!(at(19, 9, 8), (12, 2, 8, 8));
    assert_eq!(at(10, 5, 16), (2, 0, 16, 10), "cut to the height");
    assert_eq!(at(5, 5, 1), (5, 5, 1, 1));
    let z = zoom(&src, (19, 9), 8, 16).unwrap();
    assert_eq!((z.width, z.height), (128, 128));
}

#[test]
fn zoom_refuses_bad_arguments() {
    let src = solid(20, 10, [0; 3]);
    for (at, size, scale, needle) in [
        (
            (0, 0),
            8,
            0,
            "invalid setting scale: must be in 1..=16, got 0",
        ),
        (
            (0, 0),
            8,
            17,
            "invalid setting scale: must be in 1..=16, got 17",
        ),
        ((0, 0), 0, 2, "invalid setting size: must be at least 1"),
        (
            (20, 0),
            8,
            2,
            "invalid setting at: (20, 0) is outside the 20x10 image",
        ),
        (
            (0, 10),
            8,
            2,
            "invalid setting at: (0, 10) is outside the 20x10 image",
        ),
    ] {
        let e = zoom(&src, at, size, scale).unwrap_err();
        assert_eq!(e.to_string(), needle);
    }
}

#[test]
fn cli_zoom_writes_the_magnified_crop() {
    let dir = TempDir::new("zoom");
    glass().save(dir.join("a.png")).unwrap();
    let (a, z) = (dir.arg("a.png"), dir.arg("z.png"));
    let o = vitrum(&[
        "zoom", &a, "--at", "95,0", "--size", "6", "--scale", "4", "-o", &z,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let got = Image::load(&z).unwrap();
    assert_eq!(got, zoom(glass(), (95, 0), 6, 4).unwrap());
    assert_eq!((got.width, got.height), (24, 24));
    assert!(
        text(&o.stdout).contains("pixels x 90..96, y 0..6"),
        "{}",
        text(&o.stdout)
    );

    let o = vitrum(&["zoom", &a, "--at", "1,1", "--scale", "17", "-o", &z]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("scale: must be in 1..=16"));
    let o = vitrum(&["zoom", &a, "--at", "1;1", "-o", &z]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unparsable point is a usage error"
    );
}
