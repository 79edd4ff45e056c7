//! Argument parsing and the subcommands.

#[macro_use]
pub mod out;

mod bench;
mod check;
mod common;
mod compare;
mod frames;
mod r#gen;
mod legend;
mod merge;
mod render;
mod report;
mod sweep;
mod zoom;

use clap::{Parser, Subcommand};

use vitrum::Error;
use vitrum::scene::{BUILTIN_SCENES, builtin};

#[derive(Parser)]
#[command(
    name = "vitrum",
    version,
    about = "A Whitted ray tracer for realistic glass"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file or a built-in scene to an image.
    Render(render::RenderArgs),
    /// Compare two images of the same size: error figures, FLIP, a diff image, limits.
    Compare(compare::CompareArgs),
    /// Crop around a pixel and magnify it (nearest neighbour, 1-16x).
    Zoom(zoom::ZoomArgs),
    /// Render on the CPU reference and the GPU, compare, write cpu/gpu/diff.png; fail past limits.
    Check(check::CheckArgs),
    /// Time the CPU reference, the GPU path and optionally POV-Ray side by side, or run a sweep.
    Bench(bench::BenchArgs),
    /// Join the parts of an image rendered with --tile K/N or --region into the whole image.
    Merge(merge::MergeArgs),
    /// Write a generated mesh (wineglass, tumbler, bottle, liquid, geodesic) as OBJ, or the studio environment (.hdr/.exr).
    Gen(r#gen::GenArgs),
    /// List the GPU adapters.
    Info,
    /// List the built-in scenes.
    Scenes,
    /// Print a built-in scene's TOML, to start a scene of your own from.
    Scene {
        /// Name of the built-in scene (see `vitrum scenes`).
        name: String,
    },
    /// Print the WGSL the GPU compiles for a scene (for bug reports).
    Shader(ShaderArgs),
}

#[derive(clap::Args)]
struct ShaderArgs {
    /// Scene file (TOML, or glTF .gltf/.glb); default the built-in glass scene.
    file: Option<std::path::PathBuf>,
    /// Built-in scene (see `vitrum scenes`).
    #[arg(long, conflicts_with = "file")]
    scene: Option<String>,
    #[command(flatten)]
    overrides: common::Overrides,
    /// The generic shader (every kind, texture and shadow mode) instead of
    /// the scene's own variant.
    #[arg(long)]
    generic: bool,
    /// Loops over the storage buffers instead of the scene's unrolled lists.
    #[arg(long)]
    loops: bool,
}

/// The note before a GPU shader compile that no cache holds: it can take
/// many seconds on a software adapter, which would otherwise look like a
/// hang.
fn cold_compile_note(c: vitrum::gpu::ColdCompile) {
    if c.cached_after {
        note!("note: compiling the GPU shader (first run only; later runs use the driver's cache)");
    } else {
        note!("note: compiling the GPU shader (no pipeline cache is kept between runs here)");
    }
}

pub fn run() -> Result<(), Error> {
    let cli = Cli::parse();
    vitrum::gpu::set_cold_compile_notice(Some(cold_compile_note));
    match cli.command {
        None => render::run(&render::RenderArgs::default()),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Compare(args)) => compare::run(&args),
        Some(Command::Zoom(args)) => zoom::run(&args),
        Some(Command::Check(args)) => check::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        Some(Command::Gen(args)) => r#gen::run(&args),
        Some(Command::Merge(args)) => merge::run(&args),
        Some(Command::Info) => {
            let list = vitrum::gpu::summaries();
            if list.is_empty() {
                outln!("{}", vitrum::gpu::NO_ADAPTER_HELP)?;
            }
            for a in list {
                outln!(
                    "{}: {} ({}, {}, driver {})",
                    a.index,
                    a.name,
                    a.backend,
                    a.device_type,
                    a.driver
                )?;
                outln!(
                    "   max_storage_buffer_binding_size {}  max_buffer_size {}  max_compute_workgroups_per_dimension {}  max_compute_invocations_per_workgroup {}  max_storage_buffers_per_shader_stage {}",
                    a.max_storage_buffer_binding_size,
                    a.max_buffer_size,
                    a.max_compute_workgroups_per_dimension,
                    a.max_compute_invocations_per_workgroup,
                    a.max_storage_buffers_per_shader_stage
                )?;
                if a.ray_query {
                    outln!(
                        "   ray queries: offered (--accel rayquery; max_blas_primitive_count {})",
                        a.max_blas_primitive_count
                    )?;
                } else {
                    outln!("   ray queries: not offered (--accel rayquery is refused here)")?;
                }
            }
            Ok(())
        }
        Some(Command::Scenes) => {
            for s in BUILTIN_SCENES {
                outln!("{:<10} {}", s.name, s.description)?;
            }
            Ok(())
        }
        Some(Command::Shader(a)) => {
            let (mut scene, _) = common::load_scene(&a.file, &a.scene)?;
            common::apply_overrides(&mut scene, &a.overrides)?;
            let options = vitrum::gpu::GpuOptions {
                variant: a.generic.then(vitrum::gpu::Variant::generic),
                loops: a.loops,
                ..Default::default()
            };
            out!("{}", vitrum::gpu::scene_source(&scene, &options))?;
            Ok(())
        }
        Some(Command::Scene { name }) => {
            let s = builtin(&name).ok_or(Error::UnknownScene(name))?;
            out!("{}", s.toml)?;
            Ok(())
        }
    }
}
