//! Writing a report folder whole or not at all: every file is staged in a
//! hidden folder first and moved into place only when all are written. A
//! folder that already holds files keeps those that no report of ours
//! wrote; the names ours uses are listed in its manifest, `.vitrum-report`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use vitrum::{Error, Image};

/// The file in a report folder that lists the files the report wrote.
const MANIFEST: &str = ".vitrum-report";

fn refuse(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The nearest folder at or above `path` that exists (`.` for a bare name).
fn existing_ancestor(path: &Path) -> PathBuf {
    let mut at = path.to_path_buf();
    loop {
        if at.as_os_str().is_empty() {
            return PathBuf::from(".");
        }
        if at.exists() {
            return at;
        }
        if !at.pop() {
            return PathBuf::from(".");
        }
    }
}

/// Creates and removes a file in `dir`, so a later write does not fail for
/// a reason known now.
fn probe(dir: &Path, what: &Path) -> Result<(), Error> {
    if !dir.is_dir() {
        return Err(refuse(what, format!("{} is not a folder", dir.display())));
    }
    let file = dir.join(format!(".vitrum-probe-{}", std::process::id()));
    std::fs::write(&file, b"").map_err(|e| {
        refuse(
            what,
            format!("cannot create a file in {}: {e}", dir.display()),
        )
    })?;
    let _ = std::fs::remove_file(&file);
    Ok(())
}

/// The files an earlier report wrote into `dir`, from its manifest.
fn ours(dir: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(dir.join(MANIFEST))
        .map(|t| t.lines().map(str::to_string).collect())
        .unwrap_or_default()
}

/// Checks, before any work, that the report can go in `dir` with the files
/// `planned` (relative paths): `dir` is a folder or can be made, it takes
/// new files, and none of the planned names is a file no report of ours
/// wrote.
pub fn check_report_dir(dir: &Path, planned: &[String]) -> Result<(), Error> {
    if dir.exists() && !dir.is_dir() {
        return Err(refuse(
            dir,
            "it is a file, not a folder: --report names the folder the report goes in",
        ));
    }
    if !dir.exists() {
        return probe(&existing_ancestor(dir), dir);
    }
    probe(dir, dir)?;
    let ours = ours(dir);
    for name in planned {
        let target = dir.join(name);
        // A folder on the way (a scene's) that is a file blocks it too.
        let mut blocked = None;
        for ancestor in Path::new(name).ancestors().skip(1) {
            let a = dir.join(ancestor);
            if !ancestor.as_os_str().is_empty() && a.exists() && !a.is_dir() {
                blocked = Some(a);
            }
        }
        if let Some(a) = blocked {
            return Err(refuse(
                dir,
                format!("{} is a file, where the report needs a folder", a.display()),
            ));
        }
        if target.is_dir() || (target.exists() && !ours.contains(name)) {
            return Err(refuse(
                dir,
                format!(
                    "it holds {}, which no vitrum report wrote: choose a new or empty folder, \
                     or move that file away (nothing of yours is overwritten)",
                    target.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Checks an output file a flag names (`--junit`, `--json`) before any
/// work: the extension, not a folder, a folder that takes new files.
pub fn check_file_output(path: &Path, flag: &str, ext: &str) -> Result<(), Error> {
    let has_ext = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !has_ext {
        return Err(refuse(
            path,
            format!("{flag} writes a .{ext} file: give a name ending in .{ext}"),
        ));
    }
    vitrum::image::check_writable(path)
}

/// A report being written: files go to a hidden staging folder until
/// [`Staging::commit`] moves them into place. Dropped uncommitted, the
/// staging folder is removed and the report folder is as it was.
pub struct Staging {
    dir: PathBuf,
    tmp: PathBuf,
    /// Whether `dir` did not exist: then the staging folder becomes it.
    fresh: bool,
    files: Vec<String>,
    committed: bool,
}

impl Staging {
    pub fn new(dir: &Path) -> Result<Self, Error> {
        let fresh = !dir.exists();
        let tmp = if fresh {
            let parent = match dir.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            std::fs::create_dir_all(&parent).map_err(|e| refuse(dir, e.to_string()))?;
            let name = dir
                .file_name()
                .map_or("report".into(), |n| n.to_string_lossy().into_owned());
            parent.join(format!(".{name}.tmp-{}", std::process::id()))
        } else {
            dir.join(format!(".vitrum-report.tmp-{}", std::process::id()))
        };
        std::fs::create_dir(&tmp)
            .map_err(|e| refuse(dir, format!("cannot create {}: {e}", tmp.display())))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            tmp,
            fresh,
            files: Vec::new(),
            committed: false,
        })
    }

    /// The staged path of `name`, its folder created.
    fn staged(&mut self, name: &str) -> Result<PathBuf, Error> {
        let path = self.tmp.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| refuse(&self.dir.join(name), e.to_string()))?;
        }
        self.files.push(name.to_string());
        Ok(path)
    }

    pub fn text(&mut self, name: &str, text: &str) -> Result<(), Error> {
        let path = self.staged(name)?;
        std::fs::write(&path, text).map_err(|e| refuse(&self.dir.join(name), e.to_string()))
    }

    pub fn image(&mut self, name: &str, image: &Image) -> Result<(), Error> {
        let path = self.staged(name)?;
        image.save(path)
    }

    /// Moves every staged file into place and records them in the manifest;
    /// files an earlier report of ours wrote that this one does not are
    /// removed, and nothing else.
    pub fn commit(mut self) -> Result<(), Error> {
        let manifest = self.files.join("\n") + "\n";
        std::fs::write(self.tmp.join(MANIFEST), manifest)
            .map_err(|e| refuse(&self.dir, e.to_string()))?;
        if self.fresh {
            std::fs::rename(&self.tmp, &self.dir).map_err(|e| refuse(&self.dir, e.to_string()))?;
            self.committed = true;
            return Ok(());
        }
        // Checked before the work; checked again, as the folder may have
        // changed meanwhile.
        check_report_dir(&self.dir, &self.files)?;
        let old = ours(&self.dir);
        for name in &self.files {
            let target = self.dir.join(name);
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(|e| refuse(&target, e.to_string()))?;
            }
            std::fs::rename(self.tmp.join(name), &target)
                .map_err(|e| refuse(&target, e.to_string()))?;
        }
        let new: BTreeSet<&String> = self.files.iter().collect();
        for stale in old.iter().filter(|n| !new.contains(n)) {
            let path = self.dir.join(stale);
            if path.is_file() {
                let _ = std::fs::remove_file(&path);
                // A scene folder of ours left empty goes too; one holding
                // anything else stays (remove_dir only removes empty ones).
                if let Some(parent) = path.parent().filter(|p| *p != self.dir) {
                    let _ = std::fs::remove_dir(parent);
                }
            }
        }
        std::fs::rename(self.tmp.join(MANIFEST), self.dir.join(MANIFEST))
            .map_err(|e| refuse(&self.dir, e.to_string()))?;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // The staging folder holds only what this report wrote.
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    //! The promise of the module doc, made to fail on purpose: a staged
    //! report dropped before its commit leaves nothing, and a commit into a
    //! folder keeps what is not ours.

    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vitrum-stage-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut out: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        out.sort();
        out
    }

    #[test]
    fn a_report_dropped_before_its_commit_leaves_nothing() {
        let parent = folder("drop");
        let dir = parent.join("rep");
        let mut staged = Staging::new(&dir).unwrap();
        staged.text("index.html", "half a report").unwrap();
        staged.text("scene/index.html", "half a page").unwrap();
        // A failure here (a render error, a full disk) drops the staging.
        drop(staged);
        assert!(names(&parent).is_empty(), "{:?}", names(&parent));
        // Into an existing folder: it is as it was.
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let mut staged = Staging::new(&dir).unwrap();
        staged.text("index.html", "half a report").unwrap();
        drop(staged);
        assert_eq!(names(&dir), ["notes.txt"]);
        std::fs::remove_dir_all(&parent).unwrap();
    }

    #[test]
    fn a_later_report_replaces_ours_removes_our_stale_files_and_keeps_the_rest() {
        let dir = folder("again");
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let mut first = Staging::new(&dir).unwrap();
        first.text("index.html", "one").unwrap();
        first.text("old/index.html", "a scene gone later").unwrap();
        first.commit().unwrap();
        std::fs::write(dir.join("old/kept.txt"), "also mine").unwrap();
        assert_eq!(
            names(&dir),
            [".vitrum-report", "index.html", "notes.txt", "old"]
        );
        check_report_dir(&dir, &["index.html".into(), "new/index.html".into()]).unwrap();
        let mut second = Staging::new(&dir).unwrap();
        second.text("index.html", "two").unwrap();
        second.text("new/index.html", "a new scene").unwrap();
        second.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("index.html")).unwrap(),
            "two"
        );
        assert_eq!(
            names(&dir),
            [".vitrum-report", "index.html", "new", "notes.txt", "old"]
        );
        // Our stale page went; the folder stays for the file that is not ours.
        assert_eq!(names(&dir.join("old")), ["kept.txt"]);
        // A name the report would write that holds someone's file: refused.
        std::fs::write(dir.join("theirs.html"), "theirs").unwrap();
        let err = check_report_dir(&dir, &["theirs.html".into()]).unwrap_err();
        assert!(err.to_string().contains("no vitrum report wrote"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
