//! Reading and writing environment images: Radiance .hdr and OpenEXR,
//! equirectangular, linear RGB (docs/model.md §5.12).

use std::path::Path;

use super::EnvImage;

/// Reads an equirectangular environment from a .hdr or .exr file.
pub fn read_environment(path: &Path) -> Result<EnvImage, String> {
    Err(format!(
        "{}: environment files are not read yet",
        path.display()
    ))
}
