//! Helpers shared by the tests that run the `vitrum` binary: a fresh
//! temporary folder per test.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty folder for one test, removed when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("vitrum-cli-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    /// The names of everything in the folder, sorted (hidden files included).
    pub fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) {
        std::fs::write(self.0.join(name), contents).unwrap();
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `vitrum args..`, to run in `dir`.
pub fn command(dir: &TempDir, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vitrum"));
    c.args(args).current_dir(dir.path());
    c
}

/// Runs `vitrum args..` in `dir`.
pub fn vitrum(dir: &TempDir, args: &[&str]) -> Output {
    command(dir, args).output().unwrap()
}

/// A 1e-3 ball seen from 1e4: finer than the GPU's f32 resolves there.
pub const TINY_BALL: &str = "background = [0.1, 0.1, 0.1]\n\
[render]\nwidth = 24\nheight = 24\n\
[camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 1e4\nazimuth = -90.0\nelevation = 0.0\nfov = 1e-5\n\
[[lights]]\nposition = [0.0, -1e4, 10.0]\nintensity = [1.0, 1.0, 1.0]\n\
[materials.matte]\ncolor = [0.8, 0.2, 0.2]\nkd = 1.0\n\
[[objects]]\ntype = \"ellipsoid\"\ncenter = [0.0, 0.0, 0.0]\naxes = [1e-3, 1e-3, 1e-3]\nmaterial = \"matte\"\n";

/// Text from a process's output bytes.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The stdout of a run that must have succeeded; on failure, its stderr.
#[track_caller]
pub fn succeeds(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "vitrum failed with {:?}; stderr:\n{}",
        o.status.code(),
        text(&o.stderr)
    );
    text(&o.stdout)
}
