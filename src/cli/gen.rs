//! `vitrum gen`: write a generated mesh (glassware or a geodesic sphere) as
//! a Wavefront OBJ file, the procedural studio environment as .hdr/.exr, or
//! a scene of many wine glasses on one mesh (instancing) as TOML.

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
    /// A scene of `--count` wine glasses that share one generated mesh.
    Glasses,
}

/// The glasses `vitrum gen glasses` places when `--count` is not given.
const DEFAULT_GLASSES: usize = 1000;

/// Most glasses it places (the scene's other objects leave room in
/// `MAX_OBJECTS`).
const MAX_GLASSES: usize = 100_000;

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
    /// glasses: how many wine glasses, 1..=100000; default 1000.
    #[arg(long, value_name = "N")]
    pub count: Option<usize>,
    /// The output: a .obj file for a mesh (default SHAPE.obj), a .hdr or
    /// .exr file for the environment (default studio.hdr), a .toml scene
    /// for glasses (default glasses.toml).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

fn target_parser() -> impl TypedValueParser<Value = Target> {
    let names = Model::ALL
        .map(Model::name)
        .into_iter()
        .chain(["environment", "glasses"]);
    PossibleValuesParser::new(names).map(|s| match Model::parse(&s) {
        Some(model) => Target::Mesh(model),
        None if s == "glasses" => Target::Glasses,
        None => Target::Environment,
    })
}

/// A flag given to the kind of output it does not apply to.
fn not_for(flag: &str, what: &str) -> Error {
    setting(flag, format!("does not apply to {what}"))
}

pub fn run(args: &GenArgs) -> Result<(), Error> {
    if args.count.is_some() && args.shape != Target::Glasses {
        return Err(not_for("--count", "this shape (it is for gen glasses)"));
    }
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
        Target::Glasses => {
            if args.width.is_some() {
                return Err(not_for(
                    "--width",
                    "gen glasses (it is for gen environment)",
                ));
            }
            glasses(
                args.count.unwrap_or(DEFAULT_GLASSES),
                args.triangles.unwrap_or(DEFAULT_TRIANGLES),
                args,
            )
        }
    }
}

/// A scene of `count` smooth wine glasses of `triangles` triangles each in
/// rows on a chequered table, every one `generate = "wineglass"` with the
/// same count, so that they share one mesh (docs/model.md §3.10,
/// "Instances"); each is turned about its axis by its own angle. The camera
/// frames the rows, so a count of 1 fills the frame with one glass.
fn glasses(count: usize, triangles: usize, args: &GenArgs) -> Result<(), Error> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("glasses.toml"));
    if !(1..=MAX_GLASSES).contains(&count) {
        return Err(setting(
            "--count",
            format!("gen glasses takes 1..={MAX_GLASSES} glasses, got {count}"),
        ));
    }
    let model = Model::Wineglass;
    let min = min_triangles(model);
    if !(min..=MAX_TRIANGLES).contains(&triangles) {
        return Err(setting(
            "--triangles",
            format!("{model} takes {min}..={MAX_TRIANGLES} triangles, got {triangles}"),
        ));
    }
    check_output(
        &output,
        &["toml"],
        "unsupported scene extension (use .toml)",
    )?;
    let text = glasses_scene(count, triangles);
    vitrum::io::write_atomically(&output, |tmp| {
        std::fs::write(tmp, text.as_bytes()).map_err(|e| e.to_string())
    })?;
    outln!(
        "{}: {count} wine glasses on one mesh of {triangles} triangles",
        output.display()
    )
}

/// The TOML of [`glasses`].
fn glasses_scene(count: usize, triangles: usize) -> String {
    use std::fmt::Write as _;
    // The glass's footprint, from the generator's smallest mesh of it.
    let small = generate(Model::Wineglass, min_triangles(Model::Wineglass));
    let (lo, hi) = small.positions.iter().fold(
        (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let width = (hi.x - lo.x).max(hi.y - lo.y);
    let height = hi.z - lo.z;
    let step = 1.25 * width;
    // Rows across about 1.6 times as wide as they are deep.
    let cols = ((count as f64 * 1.6).sqrt().ceil() as usize).clamp(1, count);
    let rows = count.div_ceil(cols);
    let (w, d) = (cols as f64 * step, rows as f64 * step);
    let reach = 0.5 * w.max(d * 1.6).max(height);
    let mut s = format!(
        "# {count} wine glasses on one generated mesh of {triangles} triangles\n\
         # (vitrum gen glasses): the objects share the mesh, so the scene holds\n\
         # its triangles once.\n\n\
         ambient = [0.12, 0.12, 0.14]\nbackground = [0.2, 0.2, 0.25]\n\n\
         [render]\nwidth = 800\nheight = 500\nmax_depth = 8\nsamples = 1\n\
         shadows = \"realistic\"\ncutoff = 0.001\n\n\
         [camera]\nlook_at = [0.0, 0.0, {:.4}]\nradius = {:.4}\nazimuth = -90.0\n\
         elevation = 35.0\nfov = 30.0\n\n\
         [[lights]]\nposition = [{:.4}, {:.4}, {:.4}]\nintensity = [0.75, 0.75, 0.7]\n\n\
         [[lights]]\nposition = [{:.4}, {:.4}, {:.4}]\nintensity = [0.35, 0.35, 0.45]\n\n\
         [materials.glass]\ncolor = [0.92, 0.96, 1.0]\nkd = 0.04\nks = 0.9\np = 150\n\
         ior = 1.5\nattenuation = 4.0\n\n\
         [materials.table]\ncolor = [1.0, 1.0, 1.0]\nkd = 0.75\nks = 0.25\np = 30\n\
         texture = {{ checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [{}, {}] }}\n\n\
         [[objects]]\ntype = \"quad\"\ncorner = [{:.4}, {:.4}, 0.0]\n\
         edge_u = [{:.4}, 0.0, 0.0]\nedge_v = [0.0, {:.4}, 0.0]\nmaterial = \"table\"\n",
        0.4 * height,
        // Far enough for a 30 degree view of the rows' width.
        reach / (15f64.to_radians().tan()) * 1.25,
        0.6 * w,
        -0.6 * d - 2.0 * height,
        2.0 * reach + 2.0 * height,
        -0.7 * w,
        -0.3 * d - height,
        reach + height,
        2 * cols,
        2 * rows,
        -0.5 * w - step,
        -0.5 * d - step,
        w + 2.0 * step,
        d + 2.0 * step,
    );
    for k in 0..count {
        let (r, c) = (k / cols, k % cols);
        let x = (c as f64 + 0.5) * step - 0.5 * w;
        let y = (r as f64 + 0.5) * step - 0.5 * d;
        // Its foot a hair above the table, so the two do not coincide.
        let _ = write!(
            s,
            "\n[[objects]]\ntype = \"mesh\"\ngenerate = \"wineglass\"\ntriangles = {triangles}\n\
             smooth = true\ntranslate = [{x:.4}, {y:.4}, 0.001]\nrotate = [0.0, 0.0, {}.0]\n\
             material = \"glass\"\n",
            (k * 37) % 360
        );
    }
    s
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
