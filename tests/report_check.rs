//! `vitrum check` over several scenes with `--report`, `--junit` and
//! `--json`: one row and one page per scene, the index sorted in a real
//! browser, one JUnit test case per scene valid against the schema, and a
//! non-zero exit when any scene fails. Needs a GPU adapter (visible skip
//! without one; a failure when CI runs).

mod support;

use support::browser::{chromium, test_results, url, xmllint};
use support::cli::{TINY_BALL, TempDir, succeeds, text, vitrum};
use support::gpu::gpu_available;

/// Small renders: the figures, not the pictures, are under test.
const SIZE: [&str; 4] = ["--width", "32", "--height", "24"];

/// `scenes/` with the glass scene (the GPU matches the CPU) and a ball too
/// small for the GPU's f32 (it does not).
fn scenes(dir: &TempDir) {
    let glass = vitrum(dir, &["scene", "glass"]);
    assert!(glass.status.success());
    std::fs::create_dir(dir.path().join("scenes")).unwrap();
    dir.write("scenes/glass.toml", &glass.stdout);
    dir.write("scenes/tiny.toml", TINY_BALL);
    dir.write("scenes/README.txt", "not a scene");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_folder_of_scenes_gives_an_index_a_page_each_and_fails_when_one_fails() {
    let test = "a_folder_of_scenes_gives_an_index_a_page_each_and_fails_when_one_fails";
    if !gpu_available(test) {
        return;
    }
    let dir = TempDir::new("report-check");
    scenes(&dir);
    let mut args = vec![
        "check",
        "scenes",
        "--quiet",
        "--out-dir",
        "out",
        "--report",
        "rep",
        "--junit",
        "r.xml",
        "--json",
        "r.json",
    ];
    args.extend(SIZE);
    let o = vitrum(&dir, &args);
    let (out, err) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(1), "tiny fails:\n{out}\n{err}");
    assert!(err.contains("on 1 of 2 scenes: tiny ("), "{err}");
    assert!(
        out.contains("ok   glass") && out.contains("FAIL tiny"),
        "{out}"
    );
    for f in ["glass/cpu.png", "glass/gpu.png", "tiny/diff.png"] {
        assert!(dir.path().join("out").join(f).is_file(), "{f}");
    }
    let index = std::fs::read_to_string(dir.path().join("rep/index.html")).unwrap();
    assert_eq!(index.matches("<tr class=\"scene\"").count(), 2, "{index}");
    assert!(index.contains("1 of 2 passed"), "{index}");
    for page in ["glass", "tiny"] {
        let html =
            std::fs::read_to_string(dir.path().join("rep").join(page).join("index.html")).unwrap();
        for part in [
            "GPU adapter",
            "GPU driver",
            "Mrays/s",
            "render s",
            "samples per pixel",
        ] {
            assert!(html.contains(part), "{page}: no {part:?}");
        }
        let verdict = if page == "glass" { ">PASS<" } else { ">FAIL<" };
        assert!(html.contains(verdict), "{page}: {verdict}");
    }

    let xml = std::fs::read_to_string(dir.path().join("r.xml")).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), 2, "{xml}");
    assert_eq!(xml.matches("<failure ").count(), 1, "{xml}");
    assert!(xml.contains("tests=\"2\" failures=\"1\""), "{xml}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let passed: Vec<(String, bool)> = json["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["name"].as_str().unwrap().to_string(),
                r["passed"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(passed, [("glass".into(), true), ("tiny".into(), false)]);
    assert!(
        json["results"][0]["b"]["mrays_per_second"]
            .as_f64()
            .unwrap()
            > 0.0
    );

    if let Some(xmllint) = xmllint(test) {
        let schema = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/junit/junit.xsd");
        let v = std::process::Command::new(xmllint)
            .args(["--noout", "--schema", schema])
            .arg(dir.path().join("r.xml"))
            .output()
            .unwrap();
        assert!(v.status.success(), "{}", text(&v.stderr));
    }

    let Some(browser) = chromium(test) else {
        return;
    };
    let profile = dir.path().join("profile");
    // Sorted by FLIP mean, largest first: the failing scene leads.
    let page = dir.path().join("rep/index.html");
    let dom = browser.dump_dom(&url(&page, "?test=1&sort=flip_mean&order=desc"), &profile);
    let r = test_results(&dom);
    assert_eq!(r["order"], serde_json::json!(["tiny", "glass"]), "{r}");
    assert_eq!(r["errors"], serde_json::json!([]), "{r}");
    let images = r["images"].as_array().unwrap();
    assert_eq!(images.len(), 6, "three thumbnails a row: {r}");
    assert!(images.iter().all(|i| i["loaded"] == true), "{r}");
    let dom = browser.dump_dom(&url(&page, "?test=1&sort=name&order=asc"), &profile);
    assert_eq!(
        test_results(&dom)["order"],
        serde_json::json!(["glass", "tiny"])
    );
    // Each scene's page works too.
    let dom = browser.dump_dom(
        &url(&dir.path().join("rep/tiny/index.html"), "?test=1"),
        &profile,
    );
    let r = test_results(&dom);
    assert_eq!(r["errors"], serde_json::json!([]), "{r}");
    assert_eq!(r["flip"]["afterKey"], "img-b", "{r}");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn one_scene_passing_writes_one_page_and_exits_zero() {
    if !gpu_available("one_scene_passing_writes_one_page_and_exits_zero") {
        return;
    }
    let dir = TempDir::new("report-check-one");
    let mut args = vec!["check", "--quiet", "--out-dir", "out", "--report", "rep"];
    args.extend(SIZE);
    let out = succeeds(&vitrum(&dir, &args));
    assert!(out.contains("report: rep/index.html"), "{out}");
    assert!(
        out.ends_with("ok: the GPU matches the CPU reference within the thresholds\n"),
        "{out}"
    );
    let html = std::fs::read_to_string(dir.path().join("rep/index.html")).unwrap();
    assert!(html.contains("id=\"verdict\">PASS<"), "{html}");
    assert!(html.contains("built-in scene glass"), "{html}");
    assert!(
        !dir.path().join("rep/glass").exists(),
        "one scene: no subfolder"
    );
}
