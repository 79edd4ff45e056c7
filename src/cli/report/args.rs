//! The three output flags `check` and `compare` share, checked before the
//! work and written after it.

use std::path::{Path, PathBuf};

use super::files::{check_file_output, check_report_dir};
use super::html::{self, PAGE_FILES};
use super::{Page, json, junit, write_report};
use vitrum::Error;

/// The flags that ask for these outputs, shared by `check` and `compare`.
#[derive(clap::Args, Clone, Default)]
pub struct ReportArgs {
    /// Write an HTML report into this folder: index.html with its images
    /// beside it (A/B flip, split, lens, difference maps, worst pixels).
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Write the result as JUnit XML (one test case per comparison), for CI.
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
    /// Write the figures as JSON, for scripts.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
}

impl ReportArgs {
    /// Whether any of the outputs is asked for (so the pages are built).
    pub fn any(&self) -> bool {
        self.report.is_some() || self.junit.is_some() || self.json.is_some()
    }

    /// Checks every output before any work: the report folder for the
    /// `planned` files (none of them one of `inputs`), the two files.
    pub fn check_before<'a>(
        &self,
        planned: &[String],
        inputs: impl IntoIterator<Item = &'a Path> + Clone,
    ) -> Result<(), Error> {
        if let Some(dir) = &self.report {
            check_report_dir(dir, planned)?;
            for name in planned {
                vitrum::image::refuse_overwrite(&dir.join(name), inputs.clone())?;
            }
        }
        for (path, flag, ext) in [
            (&self.junit, "--junit", "xml"),
            (&self.json, "--json", "json"),
        ] {
            if let Some(path) = path {
                check_file_output(path, flag, ext)?;
                vitrum::image::refuse_overwrite(path, inputs.clone())?;
            }
        }
        Ok(())
    }

    /// Writes what was asked for and prints where each went. `title` heads
    /// an index of several pages; `command` names the JUnit suite and the
    /// JSON's command.
    pub fn write(&self, pages: &[Page], title: &str, command: &str) -> Result<(), Error> {
        if let Some(dir) = &self.report {
            let index = write_report(dir, pages, title)?;
            outln!("report: {}", index.display())?;
        }
        if let Some(path) = &self.junit {
            junit::write_junit(path, pages, command)?;
            outln!("junit: {}", path.display())?;
        }
        if let Some(path) = &self.json {
            json::write_json(path, pages, command)?;
            outln!("json: {}", path.display())?;
        }
        Ok(())
    }
}

/// The files a report of comparisons in `folders` writes (one page at the
/// top when there is one folder), relative to its folder.
pub fn planned_files(folders: &[String]) -> Vec<String> {
    if folders.len() <= 1 {
        return PAGE_FILES.iter().map(|f| f.to_string()).collect();
    }
    let mut out = vec!["index.html".to_string()];
    for folder in folders {
        out.extend(PAGE_FILES.iter().map(|f| html::join(folder, f)));
    }
    out
}
