//! Support shared by the integration tests, one module per concern: `browser`
//! opens reports in headless Chromium, `cli`
//! runs the binary in a fresh folder, `gpu` renders on both backends and
//! compares them (with a visible skip where no adapter exists), `known`
//! holds the known-answer helpers (hand quantisation, camera rays, scaled
//! scenes), `hard` the hard-case suite's renders, checks and scene
//! builders, `mesh` the meshes the tests generate and write as OBJ.
//! Each test crate declares `mod support;` and uses its part.

#![allow(
    dead_code,
    reason = "each test crate uses its own subset of these helpers"
)]

pub mod browser;
pub mod cli;
pub mod gpu;
pub mod hard;
pub mod known;
pub mod mesh;

use vitrum::Scene;

/// Parses and validates scene TOML; `base_dir` resolves texture files.
pub fn scene_in(toml: &str, base_dir: &str) -> Scene {
    Scene::from_toml_str(toml, base_dir)
        .unwrap_or_else(|e| panic!("test scene is invalid: {e}\n{toml}"))
}

/// Parses and validates scene TOML that names no files.
pub fn scene(toml: &str) -> Scene {
    scene_in(toml, ".")
}
