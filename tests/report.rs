//! `--report`, `--junit` and `--json` of `compare`: the page opened in
//! headless Chromium (its images load, the flip changes what is shown, the
//! split at 50 % shows A's left half and B's right half pixel for pixel,
//! the worst pixels are the right ones and zoom there, no script errors),
//! the JUnit file against its schema, the JSON's figures, and bad input
//! refused with one line and no partial report. `check`'s reports, which
//! need a GPU, are in tests/report_check.rs.

mod support;

use std::path::Path;
use std::process::Output;

use support::browser::{chromium, test_results, url, xmllint};
use support::cli::{TempDir, succeeds, text, vitrum};
use vitrum::Image;
use vitrum::image::flip_per_pixel;

const W: u32 = 64;
const H: u32 = 48;

/// The one error line of a refused run.
#[track_caller]
fn refused(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(1), "stdout:\n{}", text(&o.stdout));
    let err = text(&o.stderr);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// An image whose every pixel differs from its neighbours, so a pixel put
/// in the wrong place shows: `f(x, y)` per channel.
fn pattern(f: impl Fn(u32, u32, u32) -> u8) -> Image {
    let mut rgb = Vec::new();
    for y in 0..H {
        for x in 0..W {
            rgb.extend((0..3).map(|c| f(x, y, c)));
        }
    }
    Image::from_rgb8(W, H, rgb)
}

/// Flat grey with three pixels made brighter by different amounts: the
/// worst pixels, in the order (5, 5), (40, 30), (60, 10).
const PLANTED: [(u32, u32, u8); 3] = [(5, 5, 250), (40, 30, 200), (60, 10, 160)];

fn grey_pair(dir: &TempDir) {
    let a = pattern(|_, _, _| 100);
    let mut b = a.clone();
    for (x, y, v) in PLANTED {
        let i = 3 * (y * W + x) as usize;
        b.rgb8[i..i + 3].copy_from_slice(&[v; 3]);
    }
    a.save(dir.path().join("a.png")).unwrap();
    b.save(dir.path().join("b.png")).unwrap();
}

/// The worst-pixel rows' (x, y) in the page's order.
fn worst_rows(html: &str) -> Vec<(u32, u32)> {
    html.split("class=\"worst-row\"")
        .skip(1)
        .map(|row| {
            let attr = |name: &str| -> u32 {
                let at = row.find(&format!("data-{name}=\"")).unwrap() + name.len() + 7;
                row[at..at + row[at..].find('"').unwrap()].parse().unwrap()
            };
            (attr("x"), attr("y"))
        })
        .collect()
}

#[test]
fn the_page_loads_flips_zooms_and_lists_the_worst_pixels() {
    let dir = TempDir::new("report-page");
    grey_pair(&dir);
    let out = succeeds(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--report", "rep"],
    ));
    assert!(out.contains("report: rep/index.html"), "{out}");
    let page = dir.path().join("rep/index.html");
    let html = std::fs::read_to_string(&page).unwrap();

    // The worst pixels are those that differ, most different by FLIP
    // first (FLIP computed here from the images the page shows): the three
    // planted ones, largest first.
    let (a, b) = (
        Image::load(dir.path().join("rep/a.png")).unwrap(),
        Image::load(dir.path().join("rep/b.png")).unwrap(),
    );
    let flip = flip_per_pixel(&a, &b).unwrap();
    let differ = |i: usize| a.rgb8[3 * i..3 * i + 3] != b.rgb8[3 * i..3 * i + 3];
    let mut order: Vec<usize> = (0..flip.len()).filter(|&i| differ(i)).collect();
    order.sort_by(|&p, &q| flip[q].total_cmp(&flip[p]).then(p.cmp(&q)));
    let expected: Vec<(u32, u32)> = order
        .iter()
        .take(16)
        .map(|&i| (i as u32 % W, i as u32 / W))
        .collect();
    let rows = worst_rows(&html);
    assert_eq!(rows, expected);
    assert_eq!(rows, PLANTED.map(|(x, y, _)| (x, y)));
    // Each row shows both values and the error in levels.
    let first = &html[html.find("class=\"worst-row\"").unwrap()..];
    let first = &first[..first.find("</tr>").unwrap()];
    assert!(
        first.contains("100, 100, 100") && first.contains("250, 250, 250"),
        "{first}"
    );
    assert!(first.contains("150/255"), "{first}");

    let Some(browser) = chromium("the_page_loads_flips_zooms_and_lists_the_worst_pixels") else {
        return;
    };
    let dom = browser.dump_dom(&url(&page, "?test=1"), &dir.path().join("profile"));
    let r = test_results(&dom);
    assert_eq!(r["errors"], serde_json::json!([]), "script errors");
    let images = r["images"].as_array().unwrap();
    assert_eq!(images.len(), 4, "{images:?}");
    for i in images {
        assert_eq!(i["loaded"], true, "{i}");
        assert_eq!(
            (i["width"].as_u64(), i["height"].as_u64()),
            (Some(64), Some(48)),
            "{i}"
        );
    }
    // What is on top at the viewer's corner: A, then B after the key F,
    // then A again after the button.
    assert_eq!(r["flip"]["start"], "img-a", "{r}");
    assert_eq!(r["flip"]["afterKey"], "img-b", "{r}");
    assert_eq!(r["flip"]["afterButton"], "img-a", "{r}");
    // The lens follows the pointer, here to the last pixel.
    let hover = &r["hover"];
    assert_eq!(hover["hidden"], false, "{hover}");
    let text = hover["text"].as_str().unwrap();
    assert!(
        text.starts_with("(63, 47)") && text.contains("A 100, 100, 100"),
        "{text}"
    );
    // A drag a quarter of the way in moves the split there, and A shows
    // left of it.
    let drag = &r["drag"];
    let split = drag["split"].as_f64().unwrap();
    assert!((split - (16.5 / 64.0)).abs() < 1e-9, "{drag}");
    assert_eq!(drag["shown"], "img-a", "{drag}");
    // Clicking the first worst pixel pins the lens there with both values.
    let lens = &r["lens"];
    assert_eq!(lens["hidden"], false, "{lens}");
    assert_eq!(lens["marker"], true, "{lens}");
    assert_eq!(lens["pinned"], serde_json::json!({"x": 5, "y": 5}));
    let values = lens["text"].as_str().unwrap();
    for part in ["(5, 5)", "A 100, 100, 100", "B 250, 250, 250"] {
        assert!(
            values.contains(part),
            "{part:?} not in the lens: {values:?}"
        );
    }
}

/// The screenshot's pixel at (x, y) as RGB.
fn at(shot: &Image, x: u32, y: u32) -> [u8; 3] {
    shot.pixel(x, y)
}

#[test]
fn the_split_at_half_shows_the_left_of_a_and_the_right_of_b() {
    let dir = TempDir::new("report-split");
    let a = pattern(|x, y, c| (x * 4 + y * 7 + c * 50) as u8);
    let b = pattern(|x, y, c| 255 - (x * 3 + y * 5 + c * 80) as u8);
    a.save(dir.path().join("a.png")).unwrap();
    b.save(dir.path().join("b.png")).unwrap();
    succeeds(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--report", "rep"],
    ));
    let Some(browser) = chromium("the_split_at_half_shows_the_left_of_a_and_the_right_of_b") else {
        return;
    };
    let page = dir.path().join("rep/index.html");
    let profile = dir.path().join("profile");
    // Scale 4 in the bare layout: image pixel (x, y) is the screen's
    // 4x4 block at (4x, 4y).
    const S: u32 = 4;
    let shot_of = |query: &str, name: &str| {
        let path = dir.path().join(name);
        browser.screenshot(&url(&page, query), W * S + 40, H * S + 40, &path, &profile);
        Image::load(&path).unwrap()
    };
    let split = shot_of("?layout=bare&mode=split&split=50&scale=4", "split.png");
    let line = W * S / 2;
    let mut checked = [0usize; 2];
    for y in 0..H * S {
        for x in 0..W * S {
            // The split line is drawn 1 px either side of the cut.
            if x.abs_diff(line) <= 2 {
                continue;
            }
            let (want, side) = if x < line {
                (a.pixel(x / S, y / S), 0)
            } else {
                (b.pixel(x / S, y / S), 1)
            };
            assert_eq!(at(&split, x, y), want, "screen ({x}, {y})");
            checked[side] += 1;
        }
    }
    assert!(checked[0] > 10_000 && checked[1] > 10_000, "{checked:?}");
    // Flipped to B, the whole viewer shows B.
    let flipped = shot_of("?layout=bare&show=b&scale=4", "b.png");
    for y in 0..H * S {
        for x in 0..W * S {
            assert_eq!(
                at(&flipped, x, y),
                b.pixel(x / S, y / S),
                "screen ({x}, {y})"
            );
        }
    }
}

#[test]
fn junit_validates_against_the_schema_and_json_carries_the_figures() {
    let dir = TempDir::new("report-junit");
    grey_pair(&dir);
    // A name XML must escape, in the test case's name and its messages.
    const ODD: &str = "b&<\"odd\">.png";
    std::fs::rename(dir.path().join("b.png"), dir.path().join(ODD)).unwrap();
    let o = vitrum(
        &dir,
        &[
            "compare",
            "a.png",
            ODD,
            "--max-bad",
            "0.01",
            "--junit",
            "r.xml",
            "--json",
            "r.json",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "over the limit: {}",
        text(&o.stderr)
    );
    let xml = std::fs::read_to_string(dir.path().join("r.xml")).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), 1, "{xml}");
    assert!(
        xml.contains("name=\"a.png vs b&amp;&lt;&quot;odd&quot;&gt;.png\""),
        "{xml}"
    );
    assert_eq!(xml.matches("<failure ").count(), 1, "{xml}");
    assert!(
        xml.contains("of pixels off by more than 1/255 &gt; 0.01%"),
        "{xml}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let r = &json["results"][0];
    assert_eq!(r["name"], format!("a.png vs {ODD}"));
    assert_eq!(json["passed"], false);
    assert_eq!(r["passed"], false);
    // 3 of 3072 pixels differ; the largest by 150 levels.
    assert_eq!(r["figures"]["share_over_1"].as_f64(), Some(3.0 / 3072.0));
    assert_eq!(r["figures"]["max_abs"].as_u64(), Some(150));
    assert_eq!(r["worst_pixels"][0]["x"].as_u64(), Some(5));
    let stdout = text(&o.stdout);
    let printed = format!(
        "flip mean:         {:.6}",
        r["figures"]["flip_mean"].as_f64().unwrap()
    );
    assert!(stdout.contains(&printed), "{printed:?} not in:\n{stdout}");

    let Some(xmllint) = xmllint("junit_validates_against_the_schema_and_json_carries_the_figures")
    else {
        return;
    };
    let schema = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/junit/junit.xsd");
    let v = std::process::Command::new(&xmllint)
        .arg("--noout")
        .arg("--schema")
        .arg(&schema)
        .arg(dir.path().join("r.xml"))
        .output()
        .unwrap();
    assert!(v.status.success(), "{}", text(&v.stderr));
    // The schema does reject what CI systems would: a test case with no name.
    dir.write(
        "bad.xml",
        xml.replacen("<testcase name=", "<testcase nom=", 1),
    );
    let v = std::process::Command::new(&xmllint)
        .arg("--noout")
        .arg("--schema")
        .arg(&schema)
        .arg(dir.path().join("bad.xml"))
        .output()
        .unwrap();
    assert!(!v.status.success(), "a nameless test case validates");
}

#[test]
fn a_report_of_a_non_finite_exr_is_refused_with_no_report() {
    let dir = TempDir::new("report-nan");
    let mut rgb = vec![[0.5f32; 3]; 16];
    vitrum::image::save_exr(dir.path().join("a.exr"), 4, 4, &rgb).unwrap();
    rgb[6] = [f32::NAN, 0.5, 0.5];
    vitrum::image::save_exr(dir.path().join("b.exr"), 4, 4, &rgb).unwrap();
    let err = refused(&vitrum(
        &dir,
        &["compare", "a.exr", "b.exr", "--report", "rep"],
    ));
    assert!(
        err.contains("b.exr") && err.contains("NaN or infinite") && err.contains("2,1"),
        "{err}"
    );
    assert_eq!(dir.entries(), ["a.exr", "b.exr"], "no report folder");
}

#[test]
fn images_of_different_sizes_leave_no_report() {
    let dir = TempDir::new("report-size");
    pattern(|_, _, _| 1).save(dir.path().join("a.png")).unwrap();
    Image::from_rgb8(2, 2, vec![0; 12])
        .save(dir.path().join("b.png"))
        .unwrap();
    let err = refused(&vitrum(
        &dir,
        &[
            "compare", "a.png", "b.png", "--report", "rep", "--junit", "r.xml",
        ],
    ));
    assert!(err.contains("differ in size"), "{err}");
    assert_eq!(dir.entries(), ["a.png", "b.png"]);
}

#[test]
fn a_report_folder_that_is_a_file_or_unwritable_is_refused() {
    let dir = TempDir::new("report-file");
    grey_pair(&dir);
    dir.write("rep", "not a folder");
    let err = refused(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--report", "rep"],
    ));
    assert!(err.contains("rep") && err.contains("is a file"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("rep")).unwrap(),
        "not a folder"
    );
    // /proc takes no new files, even for root.
    let err = refused(&vitrum(
        &dir,
        &[
            "compare",
            "a.png",
            "b.png",
            "--report",
            "/proc/vitrum-report",
        ],
    ));
    assert!(err.contains("cannot create a file in /proc"), "{err}");
    let err = refused(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--junit", "r.txt"],
    ));
    assert!(err.contains("--junit") && err.contains(".xml"), "{err}");
    assert_eq!(dir.entries(), ["a.png", "b.png", "rep"]);
}

#[test]
fn a_folder_holding_other_files_keeps_them_and_a_foreign_index_is_refused() {
    let dir = TempDir::new("report-others");
    grey_pair(&dir);
    std::fs::create_dir(dir.path().join("rep")).unwrap();
    dir.write("rep/notes.txt", "mine");
    succeeds(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--report", "rep"],
    ));
    succeeds(&vitrum(
        &dir,
        &["compare", "b.png", "a.png", "--report", "rep"],
    ));
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("rep"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".vitrum-report",
            "a.png",
            "b.png",
            "diff.png",
            "flip.png",
            "index.html",
            "notes.txt"
        ],
        "a second report replaces the first and nothing else"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("rep/notes.txt")).unwrap(),
        "mine"
    );

    std::fs::create_dir(dir.path().join("site")).unwrap();
    dir.write("site/index.html", "<p>someone's page</p>");
    let err = refused(&vitrum(
        &dir,
        &["compare", "a.png", "b.png", "--report", "site"],
    ));
    assert!(
        err.contains("site/index.html") && err.contains("no vitrum report wrote"),
        "{err}"
    );
    let names: Vec<_> = std::fs::read_dir(dir.path().join("site"))
        .unwrap()
        .collect();
    assert_eq!(names.len(), 1, "nothing written beside it");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("site/index.html")).unwrap(),
        "<p>someone's page</p>"
    );
}

#[test]
fn check_refuses_a_report_in_its_own_out_dir_before_rendering() {
    let dir = TempDir::new("report-out-dir");
    let err = refused(&vitrum(
        &dir,
        &[
            "check",
            "--width",
            "8",
            "--height",
            "6",
            "--out-dir",
            "x",
            "--report",
            "./x",
        ],
    ));
    assert!(
        err.contains("--report") && err.contains("--out-dir"),
        "{err}"
    );
    assert!(
        std::fs::read_dir(dir.path().join("x"))
            .unwrap()
            .next()
            .is_none()
    );
}

#[test]
fn check_refuses_a_folder_with_no_scenes_and_a_bad_scene_before_rendering() {
    let dir = TempDir::new("report-no-scenes");
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    dir.write("empty/notes.txt", "no scene here");
    let err = refused(&vitrum(&dir, &["check", "empty", "--report", "rep"]));
    assert!(
        err.contains("empty") && err.contains("no scene files"),
        "{err}"
    );
    dir.write("bad.toml", "[render]\nwidth = -3\n");
    let glass = vitrum(&dir, &["scene", "glass"]);
    dir.write("glass.toml", &glass.stdout);
    let err = refused(&vitrum(
        &dir,
        &["check", "glass.toml", "bad.toml", "--report", "rep"],
    ));
    assert!(err.contains("bad.toml"), "{err}");
    assert!(!dir.path().join("rep").exists(), "no report");
}
