//! Helpers for the tests that open a report in a real browser: headless
//! Chromium found on the PATH (a visible skip where there is none, a
//! failure when CI requires it, as for the GPU), a page's DOM after its
//! script ran, a screenshot, and `xmllint` for the JUnit schema.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::gpu::ci_requires_gpu;

/// The binaries Debian's packages install: `chromium-headless-shell`
/// (the headless shell alone) and `chromium`.
const CHROMIUMS: [&str; 3] = ["chromium-headless-shell", "chromium", "google-chrome"];

fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// A tool the test needs, or a visible skip (a panic when CI runs:
/// `.ci/run` installs it, so a missing one is a broken CI set-up).
fn tool(test: &str, names: &[&str], package: &str) -> Option<PathBuf> {
    if let Some(p) = names.iter().find_map(|n| on_path(n)) {
        return Some(p);
    }
    let ci = std::env::var_os("CI").map(|v| v.to_string_lossy().into_owned());
    let help = format!("none of {names:?} on the PATH (apt-get install {package})");
    if ci_requires_gpu(ci.as_deref()) {
        panic!("{test}: CI={} requires it: {help}", ci.unwrap_or_default());
    }
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "SKIPPED (browser part): {test}: {help}");
    None
}

/// Headless Chromium, or `None` after a visible skip.
pub fn chromium(test: &str) -> Option<Browser> {
    tool(test, &CHROMIUMS, "chromium-headless-shell").map(|bin| Browser { bin })
}

/// `xmllint`, or `None` after a visible skip.
pub fn xmllint(test: &str) -> Option<PathBuf> {
    tool(test, &["xmllint"], "libxml2-utils")
}

pub struct Browser {
    bin: PathBuf,
}

/// `file://` URL of `path` (absolute) with `query` (`?..` or empty).
pub fn url(path: &Path, query: &str) -> String {
    let abs = std::fs::canonicalize(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    format!("file://{}{query}", abs.display())
}

impl Browser {
    /// Chromium with the flags every run shares: no sandbox (tests may run
    /// as root), its own profile folder (runs in parallel do not share
    /// one), sRGB output and one screen pixel per CSS pixel, so screenshot
    /// pixels are the images' bytes.
    fn command(&self, profile: &Path) -> Command {
        let mut c = Command::new(&self.bin);
        c.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--force-color-profile=srgb",
            "--force-device-scale-factor=1",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()));
        c
    }

    /// The DOM of `url` after its script ran.
    pub fn dump_dom(&self, url: &str, profile: &Path) -> String {
        let o = self
            .command(profile)
            .arg("--dump-dom")
            .arg(url)
            .output()
            .expect("chromium runs");
        assert!(
            o.status.success(),
            "chromium --dump-dom {url} failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8(o.stdout).expect("the DOM is UTF-8")
    }

    /// A `width` x `height` screenshot of `url`, written to `out` (PNG).
    pub fn screenshot(&self, url: &str, width: u32, height: u32, out: &Path, profile: &Path) {
        let o = self
            .command(profile)
            .arg(format!("--window-size={width},{height}"))
            .arg(format!("--screenshot={}", out.display()))
            .arg(url)
            .output()
            .expect("chromium runs");
        assert!(
            o.status.success() && out.is_file(),
            "chromium --screenshot {url} failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// The text of the element with id `id` in dumped HTML, entities decoded.
pub fn element_text(dom: &str, id: &str) -> Option<String> {
    let start = dom.find(&format!("id=\"{id}\""))?;
    let open = start + dom[start..].find('>')? + 1;
    let close = open + dom[open..].find("</")?;
    Some(
        dom[open..close]
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&nbsp;", "\u{a0}")
            .replace("&amp;", "&"),
    )
}

/// The self-test results a page opened with `?test` wrote into its DOM.
pub fn test_results(dom: &str) -> serde_json::Value {
    let text = element_text(dom, "test-results")
        .unwrap_or_else(|| panic!("the page wrote no test results; its DOM:\n{dom}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"))
}
