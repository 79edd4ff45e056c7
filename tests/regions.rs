//! Parts of an image and their merge: bands (`--tile K/N`) and regions
//! (`--region`) render exactly the pixels of the full image, on both
//! backends, the merged file is byte-identical to the full render's, and
//! `vitrum merge` refuses gaps, overlaps, mixed renders and plain images.

mod support;

use std::process::Output;

use support::cli::{TempDir, vitrum};
use support::gpu::{builtin, gpu_available};
use vitrum::Region;
use vitrum::tiles::{Part, merge};

/// An odd size, so that bands and regions have ragged edges.
const W: u32 = 67;
const H: u32 = 45;

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "vitrum failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn refused(out: &Output) -> String {
    assert!(!out.status.success(), "vitrum should have refused");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn size() -> [String; 4] {
    [
        "--width".into(),
        W.to_string(),
        "--height".into(),
        H.to_string(),
    ]
}

/// Renders the full image and its N bands, merges the bands and compares
/// the files byte for byte.
fn bands_merge_to_the_full_render(backend: &str) {
    let dir = TempDir::new(&format!("bands-{backend}"));
    let common: Vec<String> = ["render", "--backend", backend, "-q"]
        .iter()
        .map(|s| s.to_string())
        .chain(size())
        .collect();
    let run = |extra: &[&str]| {
        let mut args: Vec<&str> = common.iter().map(String::as_str).collect();
        args.extend_from_slice(extra);
        ok(&vitrum(&dir, &args))
    };
    run(&["-o", "full.png"]);
    let full = std::fs::read(dir.path().join("full.png")).unwrap();
    for n in [1u32, 3, 7] {
        let mut parts = Vec::new();
        for k in 1..=n {
            let name = format!("band{k}of{n}.png");
            run(&["--tile", &format!("{k}/{n}"), "-o", &name]);
            parts.push(name);
        }
        let merged = format!("merged{n}.png");
        let mut args = vec!["merge"];
        args.extend(parts.iter().map(String::as_str));
        args.extend(["-o", merged.as_str()]);
        ok(&vitrum(&dir, &args));
        let bytes = std::fs::read(dir.path().join(&merged)).unwrap();
        assert!(
            bytes == full,
            "{backend}: {n} bands merged differ from the full render"
        );
    }
    // Odd regions tiling the image: columns 0..13, 13..67 by rows 0..20, 20..45.
    let regions = ["0,0,13,20", "13,0,54,20", "0,20,13,25", "13,20,54,25"];
    let mut args = vec!["merge".to_string()];
    for (i, r) in regions.iter().enumerate() {
        let name = format!("region{i}.png");
        run(&["--region", r, "-o", &name]);
        args.push(name);
    }
    args.extend(["-o".into(), "regions.png".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&vitrum(&dir, &args));
    let bytes = std::fs::read(dir.path().join("regions.png")).unwrap();
    assert!(
        bytes == full,
        "{backend}: merged regions differ from the full render"
    );
}

#[test]
fn cpu_bands_and_regions_merge_to_the_full_render() {
    bands_merge_to_the_full_render("cpu");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gpu_bands_and_regions_merge_to_the_full_render() {
    if !gpu_available("gpu_bands_and_regions_merge_to_the_full_render") {
        return;
    }
    bands_merge_to_the_full_render("gpu");
}

/// The library's region render is the crop of the full render, ray counts
/// included in the primary count.
#[test]
fn a_cpu_region_is_the_crop_of_the_full_image() {
    let scene = builtin("glass", W, H);
    let full = vitrum::cpu::render(&scene, &Default::default()).unwrap();
    let region = Region {
        x: 9,
        y: 4,
        width: 31,
        height: 17,
    };
    let options = vitrum::cpu::CpuOptions {
        region: Some(region),
        ..Default::default()
    };
    let part = vitrum::cpu::render(&scene, &options).unwrap();
    assert_eq!((part.image.width, part.image.height), (31, 17));
    assert_eq!(part.rays.primary, 31 * 17);
    for row in 0..17usize {
        let from = ((4 + row) * W as usize + 9) * 3;
        assert_eq!(
            &part.image.rgb8[row * 31 * 3..(row + 1) * 31 * 3],
            &full.image.rgb8[from..from + 31 * 3],
            "row {row}"
        );
    }
}

#[test]
fn bands_cover_the_rows_once_for_any_count() {
    for h in [1u32, 2, 45, 1000] {
        for n in 1..=h.min(9) {
            let rows: Vec<(u32, u32)> = (1..=n)
                .map(|k| {
                    let b = Region::band(k, n, 10, h).unwrap();
                    (b.y, b.y + b.height)
                })
                .collect();
            assert_eq!(rows[0].0, 0);
            assert_eq!(rows[n as usize - 1].1, h);
            for w in rows.windows(2) {
                assert_eq!(w[0].1, w[1].0, "h {h} n {n}");
            }
            assert!(
                rows.iter().all(|(a, b)| b > a),
                "an empty band: h {h} n {n}"
            );
        }
    }
    assert!(Region::band(0, 3, 10, 45).is_none());
    assert!(Region::band(4, 3, 10, 45).is_none());
    assert!(Region::band(1, 46, 10, 45).is_none());
}

fn part(x: u32, y: u32, w: u32, h: u32, render: &str) -> (std::path::PathBuf, Part, vitrum::Image) {
    let p = Part {
        region: Region {
            x,
            y,
            width: w,
            height: h,
        },
        width: 4,
        height: 4,
        render: render.into(),
    };
    let image = vitrum::Image::from_rgb8(w, h, vec![x as u8; (w * h * 3) as usize]);
    (format!("p{x}_{y}.png").into(), p, image)
}

#[test]
fn merge_refuses_gaps_overlaps_and_mixed_renders() {
    let whole = merge(&[part(0, 0, 4, 2, "a"), part(0, 2, 4, 2, "a")]).unwrap();
    assert_eq!((whole.width, whole.height), (4, 4));
    let e = merge(&[part(0, 0, 4, 2, "a"), part(0, 3, 4, 1, "a")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("gap: 4 pixels") && e.contains("(0, 2)"), "{e}");
    let e = merge(&[part(0, 0, 4, 3, "a"), part(0, 2, 4, 2, "a")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("overlap") && e.contains("(0, 2)"), "{e}");
    let e = merge(&[part(0, 0, 4, 2, "a"), part(0, 2, 4, 2, "b")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("mixed renders"), "{e}");
    assert!(merge(&[]).is_err());
}

#[test]
fn the_part_record_round_trips_and_rejects_nonsense() {
    let p = part(1, 2, 3, 2, "abc-cpu").1;
    assert_eq!(Part::parse(&p.to_text()), Some(p));
    for bad in [
        "",
        "region=1,2,3 size=4,4 render=x",
        "region=1,2,3,4 size=4,4 render=x",
        "region=1,2,3,2 size=4,4",
        "region=a,2,3,2 size=4,4 render=x",
    ] {
        assert_eq!(Part::parse(bad), None, "{bad:?}");
    }
}

#[test]
fn merge_and_render_refuse_bad_parts_and_arguments_by_name() {
    let dir = TempDir::new("merge-refusals");
    let s = size();
    let sz: Vec<&str> = s.iter().map(String::as_str).collect();
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "--backend", "cpu", "-q"];
        args.extend_from_slice(&sz);
        args.extend_from_slice(extra);
        vitrum(&dir, &args)
    };
    ok(&render(&["-o", "plain.png"]));
    ok(&render(&["--tile", "1/2", "-o", "a.png"]));
    ok(&render(&["--tile", "2/2", "--depth", "2", "-o", "b.png"]));
    let e = refused(&render(&["--tile", "3/2", "-o", "x.png"]));
    assert!(e.contains("--tile"), "{e}");
    let e = refused(&render(&["--tile", "one/2", "-o", "x.png"]));
    assert!(e.contains("K/N"), "{e}");
    let e = refused(&render(&["--region", "60,0,10,5", "-o", "x.png"]));
    assert!(e.contains("--region") && e.contains("not inside"), "{e}");
    let e = refused(&render(&["--region", "1,2,3", "-o", "x.png"]));
    assert!(e.contains("X,Y,W,H"), "{e}");
    let e = refused(&render(&["--tile", "1/2", "-o", "x.bmp"]));
    assert!(e.contains(".png"), "{e}");
    let e = refused(&render(&[
        "--tile",
        "1/2",
        "--heatmap",
        "rays",
        "-o",
        "x.png",
    ]));
    assert!(e.contains("--heatmap"), "{e}");
    let e = refused(&vitrum(&dir, &["merge", "plain.png", "-o", "m.png"]));
    assert!(e.contains("plain.png") && e.contains("not a part"), "{e}");
    let e = refused(&vitrum(&dir, &["merge", "a.png", "b.png", "-o", "m.png"]));
    assert!(e.contains("mixed renders"), "{e}");
    let e = refused(&vitrum(&dir, &["merge", "a.png", "-o", "m.png"]));
    assert!(e.contains("gap"), "{e}");
    let e = refused(&vitrum(&dir, &["merge", "missing.png", "-o", "m.png"]));
    assert!(e.contains("missing.png"), "{e}");
    let e = refused(&vitrum(&dir, &["merge", "a.png", "-o", "a.png"]));
    assert!(e.contains("a.png"), "{e}");
    assert!(!dir.path().join("m.png").exists(), "no partial output");
    assert!(!dir.path().join("x.png").exists(), "no partial output");
}
