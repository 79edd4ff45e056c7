//! BVH build time against triangle count (BENCHMARKS.md, "Meshes"): the
//! wine glass of `vitrum gen wineglass` at each count, the scene's tree
//! built by `SceneBvh::new` (the build both backends share; the CPU then
//! prepares its primitives, the GPU packs its nodes) on rayon's default
//! pool, median of five builds.
//!
//! usage: cargo bench --bench bvh_build [-- COUNTS...]
//! (default 1000 10000 100000 1000000)

use std::time::Instant;

use vitrum::Scene;
use vitrum::accel::SceneBvh;

fn scene(triangles: usize) -> Scene {
    let text = format!(
        r#"
[camera]
look_at = [0.0, 0.0, 1.3]
radius = 6.5
azimuth = -90.0
elevation = 15.0
fov = 34.0

[[lights]]
position = [4.0, -4.0, 7.0]
intensity = [1.0, 1.0, 1.0]

[materials.glass]
color = [1.0, 1.0, 1.0]
kd = 0.0
ks = 0.9
p = 150
ior = 1.5

[[objects]]
type = "mesh"
generate = "wineglass"
triangles = {triangles}
material = "glass"
"#
    );
    Scene::from_toml_str(&text, ".").expect("the benchmark scene loads")
}

fn main() {
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .filter_map(|a| a.parse().ok())
        .collect();
    let counts = if counts.is_empty() {
        vec![1_000, 10_000, 100_000, 1_000_000]
    } else {
        counts
    };
    println!(
        "BVH build, {} rayon threads, median of 5",
        rayon::current_num_threads()
    );
    println!("| triangles | nodes | build s | Mtriangles/s |");
    println!("|---:|---:|---:|---:|");
    for n in counts {
        let scene = scene(n);
        let triangles = scene.mesh_triangles();
        let mut times = Vec::new();
        let mut nodes = 0;
        for _ in 0..5 {
            let start = Instant::now();
            let tree = SceneBvh::new(&scene, &|_, _| {});
            times.push(start.elapsed().as_secs_f64());
            nodes = tree.bvh.nodes.len();
        }
        times.sort_by(f64::total_cmp);
        let t = times[2];
        println!(
            "| {triangles} | {nodes} | {t:.3} | {:.2} |",
            triangles as f64 / t / 1e6
        );
    }
}
