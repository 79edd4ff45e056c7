//! The caustics benchmark (benches/caustics.sh): renders a scene's caustic
//! at several photon counts on each backend and prints, per render, the
//! photon pass and render times and the error of the floor's caustic
//! radiance against a reference render, averaged over 5x5-pixel blocks
//! (relative L1). The caustic radiance is the image with `shadows =
//! "caustics"` less the image with `solid` shadows (the photons' term
//! alone).
//!
//!     cargo run --release --example caustic_error -- SCENE REF_PHOTONS N1 N2 ...
//!
//! Set `BACKENDS=cpu` (default `cpu,gpu`) to skip the GPU.

use std::time::Instant;

use vitrum::scene::ShadowMode;
use vitrum::{Scene, cpu, gpu};

fn hdr(scene: &Scene, gpu_backend: bool) -> Result<(Vec<[f32; 3]>, f64, f64), vitrum::Error> {
    let start = Instant::now();
    let render = if gpu_backend {
        let options = gpu::GpuOptions {
            pixel_data: true,
            ..Default::default()
        };
        gpu::render(scene, &options)?
    } else {
        let options = cpu::CpuOptions {
            pixel_data: true,
            ..Default::default()
        };
        cpu::render(scene, &options)?
    };
    let total = start.elapsed().as_secs_f64();
    let px = render.pixels.expect("pixel data").hdr;
    Ok((px, total - render.seconds, render.seconds))
}

/// The 5x5 block means of `a - base`, channel by channel.
fn blocks(a: &[[f32; 3]], base: &[[f32; 3]], w: usize, h: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for by in 0..h / 5 {
        for bx in 0..w / 5 {
            for c in 0..3 {
                let mut s = 0.0;
                for y in 0..5 {
                    for x in 0..5 {
                        let i = (by * 5 + y) * w + bx * 5 + x;
                        s += f64::from(a[i][c]) - f64::from(base[i][c]);
                    }
                }
                out.push(s / 25.0);
            }
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(&args[1]).expect("scene");
    let reference: u32 = args[2].parse().expect("reference photons");
    let counts: Vec<u32> = args[3..]
        .iter()
        .map(|a| a.parse().expect("photons"))
        .collect();
    let backends = std::env::var("BACKENDS").unwrap_or_else(|_| "cpu,gpu".into());
    let (w, h) = (scene.render.width as usize, scene.render.height as usize);
    let mut solid = scene.clone();
    solid.render.shadows = ShadowMode::Solid;
    let (base, _, base_s) = hdr(&solid, false).expect("the solid render");
    let with = |n: u32, gpu_backend: bool| {
        let mut s = scene.clone();
        s.render.shadows = ShadowMode::Caustics;
        s.render.caustics.photons = n;
        hdr(&s, gpu_backend)
    };
    let (r, r_setup, _) = with(reference, false).expect("the reference");
    let want = blocks(&r, &base, w, h);
    let norm: f64 = want.iter().map(|v| v.abs()).sum();
    println!(
        "reference: {reference} photons on the cpu, photon pass {r_setup:.2} s; solid render {base_s:.3} s"
    );
    println!("backend photons photon_pass_s render_s rel_l1");
    for gpu_backend in [false, true] {
        let name = if gpu_backend { "gpu" } else { "cpu" };
        if !backends.contains(name) {
            continue;
        }
        for &n in &counts {
            let (a, setup, render) = match with(n, gpu_backend) {
                Ok(r) => r,
                Err(e) => {
                    println!("{name} {n} refused: {e}");
                    continue;
                }
            };
            let got = blocks(&a, &base, w, h);
            let err: f64 = got
                .iter()
                .zip(&want)
                .map(|(g, w)| (g - w).abs())
                .sum::<f64>()
                / norm;
            println!("{name} {n} {setup:.3} {render:.3} {err:.4}");
        }
    }
}
