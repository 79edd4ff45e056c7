//! The GPU path's failures are typed (`GpuError`), and `vitrum shader`
//! prints the exact WGSL a render compiles, which validates under naga.

mod support;

use support::cli::{TempDir, vitrum};
use vitrum::gpu::{self, GpuError, GpuOptions, Variant};
use vitrum::{Error, Scene};

#[test]
fn an_unknown_adapter_is_a_typed_error_naming_the_choice() {
    let err = gpu::select_adapter(Some("no-such-adapter-anywhere")).unwrap_err();
    match err {
        Error::Gpu(GpuError::UnknownAdapter { choice, .. }) => {
            assert_eq!(choice, "no-such-adapter-anywhere");
        }
        // A machine without any adapter says so first.
        Error::Gpu(GpuError::NoAdapter) => assert!(gpu::adapters().is_empty()),
        other => panic!("unexpected error: {other}"),
    }
}

fn builtin(name: &str) -> Scene {
    vitrum::scene::builtin(name).unwrap().load().unwrap()
}

#[test]
fn the_shader_command_prints_what_a_render_compiles() {
    let dir = TempDir::new("shader-cmd");
    for (args, scene, options) in [
        (vec!["shader"], builtin("glass"), GpuOptions::default()),
        (
            vec!["shader", "--scene", "spheres", "--loops"],
            builtin("spheres"),
            GpuOptions {
                loops: true,
                ..Default::default()
            },
        ),
        (
            vec!["shader", "--generic"],
            builtin("glass"),
            GpuOptions {
                variant: Some(Variant::generic()),
                ..Default::default()
            },
        ),
    ] {
        let o = vitrum(&dir, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let printed = String::from_utf8(o.stdout).unwrap();
        assert_eq!(printed, gpu::scene_source(&scene, &options), "{args:?}");
        if let Err(e) = gpu::shader::validate(&printed) {
            panic!("{args:?}: the printed WGSL does not validate:\n{e}");
        }
    }
}

#[test]
fn the_shader_follows_the_overrides() {
    let dir = TempDir::new("shader-depth");
    let o = vitrum(&dir, &["shader", "--depth", "3", "--shadows", "none"]);
    let printed = String::from_utf8(o.stdout).unwrap();
    assert!(
        printed.contains("const STACK_SIZE: u32 = 4u;"),
        "depth 3 needs 4 entries"
    );
    assert!(printed.contains("const SHADOW_MODE: u32 = 0u;"));
}
