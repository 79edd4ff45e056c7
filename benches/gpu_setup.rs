//! GPU set-up in one process (BENCHMARKS.md, "Whole-process render"): the
//! first `GpuRenderer::new` of the default scene (adapter, device, pipeline
//! creation, upload, the one-pixel warm-up), then a second and a third of
//! the same scene, which take the shared device and its compiled pipelines.
//!
//! usage: cargo bench --bench gpu_setup [-- SCENE]   (a built-in name, default glass)

use std::time::Instant;

use vitrum::gpu::{GpuOptions, GpuRenderer};

fn main() {
    let name = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .unwrap_or_else(|| "glass".into());
    let scene = vitrum::scene::builtin(&name)
        .expect("a built-in scene")
        .load()
        .expect("the built-in scene loads");
    let options = GpuOptions::default();
    println!("| renderer of {name} | set-up s | render s |");
    println!("|---|---:|---:|");
    let mut kept = Vec::new();
    for k in ["first", "second", "third"] {
        let start = Instant::now();
        let renderer = match GpuRenderer::new(&scene, &options) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("no GPU render: {e}");
                std::process::exit(1);
            }
        };
        let setup = start.elapsed().as_secs_f64();
        let render = renderer.render(None).expect("the render succeeds");
        println!("| {k} | {setup:.3} | {:.3} |", render.seconds);
        kept.push(renderer);
    }
}
