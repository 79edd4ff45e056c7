//! `vitrum gen`: write a generated mesh (glassware or a geodesic sphere) as
//! a Wavefront OBJ file, or the procedural studio environment as .hdr/.exr.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};

use super::common::setting;
use vitrum::Error;
use vitrum::r#gen::studio::DEFAULT_WIDTH;
use vitrum::r#gen::{MAX_TRIANGLES, Model, generate, min_triangles, write_obj};
use vitrum::scene::EnvImage;
use vitrum::scene::env_file::encode_environment;

/// The triangle count of a mesh when `--triangles` is not given.
const DEFAULT_TRIANGLES: usize = 20_000;

/// The widths `--width` takes: at most 8192, because a 16384 x 8192
/// studio (2^27 texels) would be over the 2^26 texels vitrum reads back.
const WIDTHS: std::ops::RangeInclusive<u32> = 8..=8192;

/// What `vitrum gen` makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Mesh(Model),
    /// The studio environment image.
    Environment,
}

#[derive(Args)]
pub struct GenArgs {
    /// The mesh to make, or `environment` for the studio environment image.
    #[arg(value_name = "SHAPE", value_parser = target_parser())]
    pub shape: Target,
    /// Meshes: about how many triangles (the sphere takes the nearest
    /// 20 k^2), at least the shape's minimum and at most 20000000; default
    /// 20000.
    #[arg(long, value_name = "N")]
    pub triangles: Option<usize>,
    /// environment: the image's width in texels, 8..=8192 (the height is
    /// half); default 512.
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// The output: a .obj file for a mesh (default SHAPE.obj), a .hdr or
    /// .exr file for the environment (default studio.hdr).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

fn target_parser() -> impl TypedValueParser<Value = Target> {
    let names = Model::ALL
        .map(Model::name)
        .into_iter()
        .chain(["environment"]);
    PossibleValuesParser::new(names).map(|s| match Model::parse(&s) {
        Some(model) => Target::Mesh(model),
        None => Target::Environment,
    })
}

/// A flag given to the kind of output it does not apply to.
fn not_for(flag: &str, what: &str) -> Error {
    setting(flag, format!("does not apply to {what}"))
}

pub fn run(args: &GenArgs) -> Result<(), Error> {
    match args.shape {
        Target::Mesh(model) => {
            if args.width.is_some() {
                return Err(not_for("--width", "meshes (it is for gen environment)"));
            }
            mesh(model, args.triangles.unwrap_or(DEFAULT_TRIANGLES), args)
        }
        Target::Environment => {
            if args.triangles.is_some() {
                return Err(not_for("--triangles", "gen environment (it is for meshes)"));
            }
            environment(args.width.unwrap_or(DEFAULT_WIDTH), args)
        }
    }
}

fn mesh(model: Model, triangles: usize, args: &GenArgs) -> Result<(), Error> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.obj", model.name())));
    let min = min_triangles(model);
    if !(min..=MAX_TRIANGLES).contains(&triangles) {
        return Err(setting(
            "--triangles",
            format!("{model} takes {min}..={MAX_TRIANGLES} triangles, got {triangles}"),
        ));
    }
    check_output(&output, &["obj"], "unsupported mesh extension (use .obj)")?;
    let mesh = generate(model, triangles);
    vitrum::io::write_atomically(&output, |tmp| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(tmp).map_err(|e| e.to_string())?);
        write_obj(&mesh, &mut w)
            .and_then(|()| w.flush())
            .map_err(|e| e.to_string())
    })?;
    outln!(
        "{}: {} triangles, {} vertices",
        output.display(),
        mesh.triangles.len(),
        mesh.positions.len()
    )
}

fn environment(width: u32, args: &GenArgs) -> Result<(), Error> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("studio.hdr"));
    if !WIDTHS.contains(&width) {
        return Err(setting(
            "--width",
            format!(
                "the environment takes {}..={} texels across, got {width}",
                WIDTHS.start(),
                WIDTHS.end()
            ),
        ));
    }
    check_output(
        &output,
        &["hdr", "exr"],
        "unsupported environment extension (use .hdr or .exr)",
    )?;
    let image = EnvImage::studio(width, width / 2);
    vitrum::io::write_atomically(&output, |tmp| encode_environment(tmp, &image))?;
    outln!(
        "{}: studio environment, {}x{} texels",
        output.display(),
        image.width,
        image.height
    )
}

/// Refuses, before any work, an output without one of the extensions
/// `exts` (with `unsupported` as the message), that is a folder or lies in
/// a folder that does not exist.
fn check_output(path: &Path, exts: &[&str], unsupported: &str) -> Result<(), Error> {
    let refuse = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !exts.iter().any(|x| ext.eq_ignore_ascii_case(x)) {
        return Err(refuse(unsupported.into()));
    }
    if path.is_dir() {
        return Err(refuse("is a folder, not a file name".into()));
    }
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => {
            Err(refuse(format!("folder {} does not exist", dir.display())))
        }
        _ => Ok(()),
    }
}
