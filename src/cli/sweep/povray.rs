//! The POV-Ray 3.7 peer (benches/peers/povray/run.sh): runs it, reads the
//! trace time and ray count it prints, and keeps the image for comparison.

use std::path::Path;
use std::process::Command;

use super::run::median;
use vitrum::{Error, Image};

/// POV-Ray's median trace time over the timed runs and what it traced.
pub struct PovRun {
    pub seconds: f64,
    /// POV's "Rays": primary, reflected and refracted, no shadow rays.
    pub rays: u64,
    /// The picture, read back when POV wrote it where it was asked to.
    pub image: Option<Image>,
}

/// One run of `script W H MAX_TRACE_LEVEL AA`, writing the image to `out`.
fn once(script: &Path, args: &[String], out: &Path) -> Result<(f64, u64), Error> {
    let fail = |message: String| Error::Input {
        path: script.to_path_buf(),
        message,
    };
    let output = Command::new(script)
        .args(args)
        .env("OUT", out)
        .output()
        .map_err(|e| fail(e.to_string()))?;
    let text = String::from_utf8_lossy(&output.stdout);
    let field = |k: &str| {
        text.split_whitespace()
            .find_map(|f| f.strip_prefix(k))
            .and_then(|v| v.parse::<f64>().ok())
    };
    match (field("trace_s="), field("rays=")) {
        (Some(t), Some(r)) => Ok((t, r as u64)),
        _ => Err(fail(format!(
            "no trace_s/rays in its output: {} {}",
            text.trim(),
            String::from_utf8_lossy(&output.stderr).trim()
        ))),
    }
}

/// Runs the peer once to warm up and `runs` times timed. POV counts the
/// primary ray as trace level 1, so our depth D is its max_trace_level D+1;
/// `samples` n > 1 asks for its n x n antialiasing grid (AA 0 is none).
pub fn run(
    script: &Path,
    (w, h): (u32, u32),
    depth: u32,
    samples: u32,
    runs: usize,
) -> Result<PovRun, Error> {
    let aa = if samples > 1 { samples } else { 0 };
    let args = [w, h, depth + 1, aa].map(|v| v.to_string());
    let out = std::env::temp_dir().join(format!("vitrum-pov-{}-{depth}.png", std::process::id()));
    let mut times = Vec::new();
    let mut rays = 0;
    for i in 0..=runs.max(1) {
        let (t, r) = once(script, &args, &out)?;
        if i > 0 {
            times.push(t);
        }
        rays = r;
    }
    let image = Image::load(&out).ok();
    let _ = std::fs::remove_file(&out);
    Ok(PovRun {
        seconds: median(times),
        rays,
        image,
    })
}
