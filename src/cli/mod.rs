//! Argument parsing and the subcommands.

mod render;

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
    /// List the built-in scenes.
    Scenes,
    /// Print a built-in scene's TOML, to start a scene of your own from.
    Scene {
        /// Name of the built-in scene (see `vitrum scenes`).
        name: String,
    },
}

pub fn run() -> Result<(), Error> {
    let cli = Cli::parse();
    match cli.command {
        None => render::run(&render::RenderArgs::default()),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Scenes) => {
            for s in BUILTIN_SCENES {
                println!("{:<10} {}", s.name, s.description);
            }
            Ok(())
        }
        Some(Command::Scene { name }) => {
            let s = builtin(&name).ok_or(Error::UnknownScene(name))?;
            print!("{}", s.toml);
            Ok(())
        }
    }
}
