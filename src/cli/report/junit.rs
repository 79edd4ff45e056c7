//! JUnit XML, the test-result format GitLab, Jenkins and GitHub's
//! test-report actions read: one `testcase` per comparison, a `failure`
//! naming the limits broken with every figure, and the figures in
//! `system-out` either way.

use std::fmt::Write as _;
use std::path::Path;

use super::{Page, escape};
use vitrum::Error;

/// The XML for `pages`, in a suite named `suite` (`vitrum check`).
pub fn xml(pages: &[Page], suite: &str) -> String {
    let time = |p: &Page| {
        let t = |s: &super::Side| {
            s.timing
                .as_ref()
                .map_or(0.0, |t| t.setup_seconds + t.seconds)
        };
        t(&p.a) + t(&p.b)
    };
    let failures = pages.iter().filter(|p| !p.passed()).count();
    let total: f64 = pages.iter().map(time).sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"vitrum\" tests=\"{n}\" failures=\"{failures}\" errors=\"0\" time=\"{total:.3}\">\n\
         <testsuite name=\"{s}\" tests=\"{n}\" failures=\"{failures}\" errors=\"0\" skipped=\"0\" time=\"{total:.3}\">",
        n = pages.len(),
        s = escape(suite),
    );
    for page in pages {
        let _ = write!(
            out,
            "<testcase name=\"{}\" classname=\"{}\" time=\"{:.3}\">",
            escape(&page.name),
            escape(suite),
            time(page)
        );
        if !page.passed() {
            let _ = write!(
                out,
                "<failure type=\"threshold\" message=\"{}\">{}</failure>",
                escape(&page.failures.join("; ")),
                escape(&page.summary())
            );
        }
        let _ = writeln!(
            out,
            "<system-out>{}: {}</system-out></testcase>",
            escape(&page.source),
            escape(&page.summary())
        );
    }
    out.push_str("</testsuite>\n</testsuites>\n");
    out
}

pub fn write_junit(path: &Path, pages: &[Page], suite: &str) -> Result<(), Error> {
    vitrum::io::write_file(path, xml(pages, suite))
}
