//! Checks on an output path made before any work, so that a render is never
//! thrown away because its file cannot be written, and never overwrites
//! the files it was made from.

use std::path::{Path, PathBuf};

use super::{WRITABLE_EXTENSIONS, is_exr, output_format};
use crate::Error;
use crate::io::temp_path;

/// Which files an output may be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formats {
    /// An 8-bit image: png, bmp, ppm, tga or jpg.
    Image,
    /// An 8-bit image or OpenEXR (`.exr`, unclamped floats).
    ImageOrExr,
    /// Those, or an animated `.gif` or `.apng` (frames of a render).
    Animation,
}

/// Whether a path names an animated image: `.gif` or `.apng`.
pub fn is_animated(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gif") || e.eq_ignore_ascii_case("apng"))
}

fn refuse(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Checks that `path` can be written as asked, before the work that makes
/// it: its extension names a format in `formats`, it is not a folder, its
/// folder exists, and a file can be created there (one is made and
/// removed). A later write can still fail (a full disk), but not for a
/// reason known now.
pub fn check_output(path: &Path, formats: Formats) -> Result<(), Error> {
    let exr_ok = formats != Formats::Image && is_exr(path);
    let animated_ok = formats == Formats::Animation && is_animated(path);
    if !(exr_ok || animated_ok) {
        output_format(path).map_err(|e| match formats {
            Formats::Image => e,
            Formats::ImageOrExr => refuse(
                path,
                format!(
                    "unsupported image extension (use {}, or .exr for unclamped floats)",
                    WRITABLE_EXTENSIONS
                ),
            ),
            Formats::Animation => refuse(
                path,
                format!(
                    "unsupported image extension (use {}, .exr for unclamped floats, or .gif \
                     or .apng for an animation)",
                    WRITABLE_EXTENSIONS
                ),
            ),
        })?;
    }
    check_writable(path)
}

/// Checks that a file can be written at `path` before the work that makes
/// it: it is not a folder, its folder exists, and a file can be created
/// there (one is made and removed).
pub fn check_writable(path: &Path) -> Result<(), Error> {
    if path.is_dir() {
        return Err(refuse(path, "is a folder, not a file name"));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(refuse(
            path,
            format!("folder {} does not exist", dir.display()),
        ));
    }
    let probe = temp_path(path);
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&probe)
        .map_err(|e| {
            refuse(
                path,
                format!("cannot create a file in {}: {e}", dir.display()),
            )
        })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Refuses an output that is one of the files it is made from (a scene
/// file, a texture, a compared image): writing it would destroy the input.
pub fn refuse_overwrite<'a>(
    output: &Path,
    inputs: impl IntoIterator<Item = &'a Path>,
) -> Result<(), Error> {
    let Ok(out) = output.canonicalize() else {
        // An output that does not exist yet is no input.
        return Ok(());
    };
    for input in inputs {
        if input.canonicalize().is_ok_and(|i| i == out) {
            return Err(refuse(
                output,
                format!(
                    "it is an input ({}): choose another output name",
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}
