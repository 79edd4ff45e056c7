//! `vitrum merge`: join the parts of an image rendered with `--tile K/N` or
//! `--region` into the whole image, refusing gaps, overlaps and parts of
//! different renders.

use std::path::PathBuf;

use clap::Args;

use vitrum::{Error, image, tiles};

#[derive(Args)]
pub struct MergeArgs {
    /// The parts: PNG files that `vitrum render` wrote for a band or a region.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// The whole image; the extension picks the format, as for `render`.
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: &MergeArgs) -> Result<(), Error> {
    image::check_output(&a.output, image::Formats::Image)?;
    image::refuse_overwrite(&a.output, a.parts.iter().map(PathBuf::as_path))?;
    let mut parts = Vec::with_capacity(a.parts.len());
    for path in &a.parts {
        let (part, pixels) = tiles::read_part(path)?;
        parts.push((path.clone(), part, pixels));
    }
    let whole = tiles::merge(&parts)?;
    // The parts' encoding (one render has one), recorded in the whole.
    let spaces: Vec<image::Space> = a.parts.iter().map(|p| image::space_of(p).0).collect();
    match spaces[0] {
        image::Space::Linear => whole.save_encoded(&a.output, vitrum::scene::Encoding::Linear)?,
        image::Space::Srgb => whole.save_encoded(&a.output, vitrum::scene::Encoding::Srgb)?,
        _ => whole.save(&a.output)?,
    }
    outln!(
        "{}: {}x{} from {} parts",
        a.output.display(),
        whole.width,
        whole.height,
        parts.len()
    )?;
    Ok(())
}
