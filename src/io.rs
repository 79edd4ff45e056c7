//! Files written whole or not at all: every output goes to a hidden
//! temporary file in the same folder and is renamed into place, so a failed
//! write never leaves a partial file nor touches an existing one.

use std::path::{Path, PathBuf};

use crate::Error;

/// `dir/.name.tmp-PID.ext`: hidden, unique per process, same extension.
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()))
}

/// Writes `path` through `write`, which is handed the temporary path to
/// fill; on any failure the temporary file is removed and the error names
/// `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), Error> {
    let tmp = temp_path(path);
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    result.map_err(|message| {
        let _ = std::fs::remove_file(&tmp);
        Error::Output {
            path: path.to_path_buf(),
            message,
        }
    })
}

/// Writes `bytes` to `path` atomically.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), Error> {
    write_atomically(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

#[cfg(test)]
mod tests {
    //! The promise of the module doc: whatever fails, no temporary file is
    //! left and an existing output is as it was. The command line's
    //! `check_output` refuses most bad outputs before any work, so these
    //! failures are made here, after that pre-check has passed.

    use super::*;
    use crate::image::{Formats, check_output};

    /// A fresh, empty folder for one test.
    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vitrum-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The names in `dir`, sorted.
    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    fn output_error(e: Error) -> (PathBuf, String) {
        match e {
            Error::Output { path, message } => (path, message),
            other => panic!("expected an output error, got {other}"),
        }
    }

    #[test]
    fn a_write_that_fails_midway_leaves_no_temporary_file_and_the_output_as_it_was() {
        let dir = folder("midway");
        let out = dir.join("out.png");
        std::fs::write(&out, b"precious").unwrap();
        check_output(&out, Formats::Image).expect("the pre-check passes");
        let mut seen = None;
        let err = write_atomically(&out, |tmp| {
            // Half a file, then the failure (a full disk, an encoder error).
            std::fs::write(tmp, b"half an ima").map_err(|e| e.to_string())?;
            seen = Some(tmp.to_path_buf());
            Err("no space left on device".into())
        })
        .unwrap_err();
        let tmp = seen.expect("the write was called");
        assert_eq!(tmp.parent(), Some(dir.as_path()), "beside the output");
        assert!(!tmp.exists(), "the temporary file is removed");
        assert_eq!(entries(&dir), ["out.png"]);
        assert_eq!(std::fs::read(&out).unwrap(), b"precious");
        let (path, message) = output_error(err);
        assert_eq!(
            path, out,
            "the error names the output, not the temporary file"
        );
        assert_eq!(message, "no space left on device");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_rename_that_fails_after_the_pre_check_leaves_no_temporary_file() {
        let dir = folder("rename");
        let out = dir.join("out.png");
        std::fs::write(&out, b"precious").unwrap();
        check_output(&out, Formats::Image).expect("the pre-check passes");
        // While the image is written, something else takes the name: the
        // output becomes a folder holding a file, so renaming a file onto it
        // fails (EISDIR on Linux) although the write itself succeeded.
        let err = write_atomically(&out, |tmp| {
            std::fs::write(tmp, b"the whole image").map_err(|e| e.to_string())?;
            std::fs::remove_file(&out).unwrap();
            std::fs::create_dir(&out).unwrap();
            std::fs::write(out.join("kept.txt"), b"precious").unwrap();
            Ok(())
        })
        .unwrap_err();
        assert_eq!(entries(&dir), ["out.png"], "no temporary file is left");
        assert_eq!(entries(&out), ["kept.txt"], "the folder is untouched");
        assert_eq!(std::fs::read(out.join("kept.txt")).unwrap(), b"precious");
        let (path, message) = output_error(err);
        assert_eq!(path, out);
        assert!(!message.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_successful_write_replaces_the_output_and_leaves_nothing_else() {
        let dir = folder("ok");
        let out = dir.join("out.png");
        std::fs::write(&out, b"old").unwrap();
        write_file(&out, b"new").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"new");
        assert_eq!(entries(&dir), ["out.png"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
