//! Bad input tried the way an attacker would (docs/bad-input.md): each gets
//! a clear error naming the key or file, a non-zero exit, and no output file.

use std::path::{Path, PathBuf};
use std::process::Command;

const GLASS: &str = include_str!("../scenes/glass.toml");

struct Dir(PathBuf);

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn dir(name: &str) -> Dir {
    let d = std::env::temp_dir().join(format!("vitrum-bad-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Dir(d)
}

/// Renders `scene` (written to `dir/scene.toml`) and returns stderr, asserting
/// exit code 1 and that nothing but the inputs is left in the folder.
fn refused(dir: &Path, scene: &str) -> String {
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let before: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(["render", "scene.toml", "--backend", "cpu", "-o", "out.png"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "exit code; stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let after: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(before, after, "no output or temporary file is left behind");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn truncated_file_names_the_line() {
    let d = dir("truncated");
    let err = refused(&d.0, &GLASS[..1500]);
    assert!(
        err.contains("invalid TOML") && err.contains("line"),
        "{err}"
    );
}

#[test]
fn huge_array_is_refused_by_length() {
    let d = dir("huge");
    let big = format!("position = [{}]", vec!["1.0"; 200_000].join(","));
    let err = refused(
        &d.0,
        &GLASS.replacen("position = [4.0, -4.0, 7.0]", &big, 1),
    );
    assert!(
        err.contains("lights[0].position: expected 3 numbers, found 200000"),
        "{err}"
    );
}

#[test]
fn extreme_numbers() {
    let d = dir("numbers");
    let err = refused(&d.0, &GLASS.replace("radius = 6.5", "radius = 1e308"));
    assert!(
        err.contains("camera.radius: radius puts the eye where no camera frame can be built"),
        "{err}"
    );
    let err = refused(&d.0, &GLASS.replace("radius = 6.5", "radius = nan"));
    assert!(
        err.contains("camera.radius: must be a finite number"),
        "{err}"
    );
    let err = refused(
        &d.0,
        &GLASS.replace("axes = [0.8, 0.8, 0.1]", "axes = [0.8, -0.0, 0.1]"),
    );
    assert!(
        err.contains("objects[4].axes: semi-axes must be > 0"),
        "{err}"
    );
}

#[test]
fn too_many_lights_is_refused() {
    let d = dir("lights");
    let lights = "[[lights]]\nposition = [1, 2, 3]\nintensity = [0.1, 0.1, 0.1]\n".repeat(100_000);
    let err = refused(
        &d.0,
        &GLASS.replacen("[[lights]]", &(lights + "[[lights]]"), 1),
    );
    assert!(
        err.contains("lights: at most 4096 lights are supported"),
        "{err}"
    );
}

#[test]
fn two_billion_pixels_is_refused_before_allocating() {
    let d = dir("pixels");
    let err = refused(
        &d.0,
        &GLASS
            .replace("width = 400", "width = 46341")
            .replace("height = 400", "height = 46341"),
    );
    assert!(
        err.contains("render.width: image size must be at most 16384, got 46341"),
        "{err}"
    );
}

#[test]
fn textures_that_are_not_images() {
    let d = dir("textures");
    let checker =
        "texture = { checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [10, 10] }";
    std::fs::write(d.0.join("notes.png"), "just some text").unwrap();
    let err = refused(
        &d.0,
        &GLASS.replace(checker, "texture = { file = \"notes.png\" }"),
    );
    assert!(
        err.contains("materials.table.texture.file: cannot decode texture file"),
        "{err}"
    );
    // The scene itself as its texture.
    let err = refused(
        &d.0,
        &GLASS.replace(checker, "texture = { file = \"scene.toml\" }"),
    );
    assert!(err.contains("is not an image vitrum can read"), "{err}");
    // A folder as a texture.
    std::fs::create_dir_all(d.0.join("folder.png")).unwrap();
    let err = refused(
        &d.0,
        &GLASS.replace(checker, "texture = { file = \"folder.png\" }"),
    );
    assert!(err.contains("materials.table.texture.file"), "{err}");
}

#[test]
fn a_folder_as_the_scene_file() {
    let d = dir("folder");
    let out = Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(["render", ".", "--backend", "cpu", "-o", "out.png"])
        .current_dir(&d.0)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read scene file"));
    assert!(!d.0.join("out.png").exists());
}
