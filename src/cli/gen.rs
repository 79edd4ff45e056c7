//! `vitrum gen`: write a generated mesh (glassware or a geodesic sphere) as
//! a Wavefront OBJ file.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};

use vitrum::Error;
use vitrum::r#gen::{MAX_TRIANGLES, Shape, generate, min_triangles, write_obj};

#[derive(Args)]
pub struct GenArgs {
    /// The mesh to make.
    #[arg(value_parser = shape_parser())]
    pub shape: Shape,
    /// About how many triangles (the sphere takes the nearest 20 k^2), at
    /// least the shape's minimum and at most 20000000.
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    pub triangles: usize,
    /// The output mesh, a .obj file; default SHAPE.obj.
    #[arg(short, long, value_name = "FILE.obj")]
    pub output: Option<PathBuf>,
}

fn shape_parser() -> impl TypedValueParser<Value = Shape> {
    PossibleValuesParser::new(Shape::ALL.map(Shape::name))
        .map(|s| Shape::parse(&s).expect("the parser lets only shape names through"))
}

pub fn run(args: &GenArgs) -> Result<(), Error> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.obj", args.shape.name())));
    let min = min_triangles(args.shape);
    if !(min..=MAX_TRIANGLES).contains(&args.triangles) {
        return Err(Error::Setting {
            key: "--triangles".into(),
            message: format!(
                "{} takes {min}..={MAX_TRIANGLES} triangles, got {}",
                args.shape, args.triangles
            ),
        });
    }
    check_output(&output)?;
    let mesh = generate(args.shape, args.triangles);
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

/// Refuses, before any work, an output that is not `.obj`, is a folder or
/// lies in a folder that does not exist.
fn check_output(path: &Path) -> Result<(), Error> {
    let refuse = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    if !path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
    {
        return Err(refuse("unsupported mesh extension (use .obj)".into()));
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
