//! How long the built-in studio environment takes to generate at its default
//! size (`vitrum gen environment`, and every scene with `[environment]
//! studio`): it was "well under 100 ms in release" when it was written, and
//! this times it instead of a test asserting a bound that a busy machine can
//! break.
//!
//! usage: cargo bench --bench studio [-- RUNS]   (default 5)

use std::time::Instant;

use vitrum::r#gen::studio::{DEFAULT_WIDTH, texels};

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .map_or(5, |a| a.parse().expect("RUNS is a count"));
    // One small one first, so the first timed run pays no first-use costs.
    let _ = texels(64, 32);
    let (w, h) = (DEFAULT_WIDTH, DEFAULT_WIDTH / 2);
    let mut ms: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            let image = texels(w, h);
            let took = start.elapsed().as_secs_f64() * 1e3;
            std::hint::black_box(image);
            took
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "studio {w}x{h}: median {:.1} ms, min {:.1} ms, max {:.1} ms over {} runs",
        ms[ms.len() / 2],
        ms[0],
        ms[ms.len() - 1],
        ms.len()
    );
}
