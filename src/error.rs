//! The library's error type: every failure names what it concerns.

use std::path::PathBuf;

use crate::scene::SceneError;

/// Anything that can go wrong between a scene file and an image file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Scene(#[from] SceneError),
    #[error("unknown built-in scene \"{0}\" (see `vitrum scenes`)")]
    UnknownScene(String),
    #[error("image of {width}x{height} pixels is too large to allocate")]
    TooLarge { width: u32, height: u32 },
    #[error("cannot start worker threads: {0}")]
    Threads(String),
    #[error("cannot write {}: {message}", path.display())]
    Output { path: PathBuf, message: String },
    #[error("cannot read {}: {message}", path.display())]
    Input { path: PathBuf, message: String },
    #[error("{0}")]
    Gpu(#[from] crate::gpu::GpuError),
    #[error("invalid setting {key}: {message}")]
    Setting { key: String, message: String },
    #[error("images differ in size: {0}")]
    SizeMismatch(String),
    /// A comparison went over a limit it was held to.
    #[error("comparison failed: {0}")]
    Threshold(String),
    /// Parts of an image that do not join into one (`vitrum merge`).
    #[error("cannot merge: {0}")]
    Merge(#[from] crate::tiles::MergeError),
}

/// Text from a file or a decoder as a message quotes it: control characters
/// escaped (so a terminal shows them, not obeys them) and cut after `most`
/// characters with `...`.
pub(crate) fn escaped(text: &str, most: usize) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == most {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}
