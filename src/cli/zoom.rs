//! `vitrum zoom`: crop around a point and magnify with nearest neighbour, for
//! looking at edges and diff images pixel by pixel.

use std::path::PathBuf;

use clap::Args;

use vitrum::image::{self, window, zoom};
use vitrum::{Error, Image};

#[derive(Args)]
pub struct ZoomArgs {
    /// The image to look into (png, bmp, ppm, tga or jpg).
    pub image: PathBuf,
    /// The pixel to centre on, column then row from the top-left.
    #[arg(long, value_name = "X,Y", value_parser = parse_point)]
    pub at: (u32, u32),
    /// Side of the square crop in source pixels (cut to the image).
    #[arg(long, value_name = "N", default_value_t = 32)]
    pub size: u32,
    /// Magnification, 1 to 16: each pixel becomes a K x K block.
    #[arg(long, value_name = "K", default_value_t = 8)]
    pub scale: u32,
    /// The output image; the extension picks the format.
    #[arg(short, long, value_name = "Z.png")]
    pub output: PathBuf,
}

/// `X,Y` as two pixel coordinates.
fn parse_point(s: &str) -> Result<(u32, u32), String> {
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("{v:?} is not a pixel coordinate: {e}"))
    };
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y (such as 120,80), got {s:?}"))?;
    Ok((parse(x)?, parse(y)?))
}

/// The library names a setting by its parameter (`at`); the command line
/// names the flag that gave it (`--at`), as every other command does.
fn flag(e: Error) -> Error {
    match e {
        Error::Setting { key, message } if !key.starts_with('-') => Error::Setting {
            key: format!("--{key}"),
            message,
        },
        other => other,
    }
}

pub fn run(args: &ZoomArgs) -> Result<(), Error> {
    image::check_output(&args.output, image::Formats::Image)?;
    image::refuse_overwrite(&args.output, [args.image.as_path()])?;
    let source = Image::load(&args.image)?;
    let out = zoom(&source, args.at, args.size, args.scale).map_err(flag)?;
    let w = window(&source, args.at, args.size).map_err(flag)?;
    out.save(&args.output)?;
    outln!(
        "{}: {}x{}, pixels x {}..{}, y {}..{} of {} at {}x",
        args.output.display(),
        out.width,
        out.height,
        w.x,
        w.x + w.width,
        w.y,
        w.y + w.height,
        args.image.display(),
        args.scale
    )?;
    Ok(())
}
