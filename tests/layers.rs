//! The layers point one way: the library builds without the command line's
//! dependencies, and the GPU backend does not reach into the CPU tracer.

use std::path::Path;
use std::process::Command;

#[test]
fn the_library_does_not_depend_on_the_command_lines_crates() {
    let o = Command::new(env!("CARGO"))
        .args([
            "tree",
            "-p",
            "vitrum",
            "-e",
            "normal",
            "--no-default-features",
            "--prefix",
            "none",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let tree = String::from_utf8(o.stdout).unwrap();
    assert!(
        tree.contains("wgpu v"),
        "the tree lists the library's own: {tree}"
    );
    // serde_json left this list with issue 14: the library reads glTF, and
    // the gltf crate parses its JSON with it.
    for cli_only in ["clap v", "indicatif v", "plotters v"] {
        assert!(
            !tree.lines().any(|l| l.starts_with(cli_only)),
            "the library depends on {cli_only}"
        );
    }
}

/// Every `.rs` file below `dir`.
fn sources(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(sources(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out
}

#[test]
fn the_gpu_backend_does_not_import_the_cpu_tracer() {
    let gpu = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/gpu");
    for file in sources(&gpu) {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or_default();
            assert!(
                !code.contains("crate::cpu") && !code.contains("super::super::cpu"),
                "{}:{}: {line}",
                file.display(),
                i + 1
            );
        }
    }
}
