//! The index of a report of several comparisons: one row per scene with
//! thumbnails, the figures and the verdict, sortable by any column, each
//! linking to the scene's own page in its folder.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use super::files::Staging;
use super::html::{CSS_FOR_INDEX, ERRORS_JS, join};
use super::{Page, escape, psnr};
use vitrum::Error;

const JS: &str = include_str!("index.js");

/// A folder name for each comparison: its name with only letters, digits,
/// `-`, `_` and `.` kept, and `-2`, `-3`.. where two would share one.
pub fn folders(names: &[&str]) -> Vec<String> {
    let mut taken = BTreeSet::new();
    names
        .iter()
        .map(|name| {
            let mut base: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                        c
                    } else {
                        '-'
                    }
                })
                .collect();
            if base.is_empty() || base.starts_with('.') {
                base.insert(0, 's');
            }
            let mut folder = base.clone();
            let mut n = 2;
            while !taken.insert(folder.to_ascii_lowercase()) {
                folder = format!("{base}-{n}");
                n += 1;
            }
            folder
        })
        .collect()
}

/// A thumbnail's size: about 96 x 72, by a whole factor where the image
/// is smaller, so its pixels stay sharp blocks.
fn thumb_size(w: u32, h: u32) -> (u32, u32) {
    let k = (96.0 / f64::from(w)).min(72.0 / f64::from(h));
    let k = if k >= 1.0 { k.floor() } else { k };
    (
        ((f64::from(w) * k).round() as u32).max(1),
        ((f64::from(h) * k).round() as u32).max(1),
    )
}

/// The columns after the thumbnails: key, heading, value to sort by, text.
fn columns(page: &Page) -> Vec<(&'static str, &'static str, f64, String)> {
    let d = &page.difference;
    let secs = |t: &Option<super::Timing>| t.as_ref().map(|t| t.seconds);
    let time = |s: Option<f64>| s.map_or(String::from("–"), |s| format!("{s:.3}"));
    vec![
        (
            "flip_mean",
            "FLIP mean",
            d.flip_mean,
            format!("{:.6}", d.flip_mean),
        ),
        (
            "over_1",
            "pixels > 1/255",
            d.share_over(1),
            format!("{:.4}%", 100.0 * d.share_over(1)),
        ),
        (
            "max_abs",
            "max error",
            f64::from(d.max_abs),
            format!("{}/255", d.max_abs),
        ),
        // An identical pair sorts above every other.
        ("psnr", "PSNR", d.psnr.min(1e9), psnr(d.psnr)),
        (
            "a_seconds",
            "A s",
            secs(&page.a.timing).unwrap_or(0.0),
            time(secs(&page.a.timing)),
        ),
        (
            "b_seconds",
            "B s",
            secs(&page.b.timing).unwrap_or(0.0),
            time(secs(&page.b.timing)),
        ),
    ]
}

fn html(pages: &[Page], folders: &[String], title: &str) -> String {
    let failed = pages.iter().filter(|p| !p.passed()).count();
    let mut head = String::from(
        "<tr><th data-key=\"name\" data-type=\"text\">scene</th><th>A</th><th>B</th><th>FLIP map</th>",
    );
    for (key, heading, _, _) in columns(&pages[0]) {
        let _ = write!(head, "<th data-key=\"{key}\">{}</th>", escape(heading));
    }
    head.push_str("<th data-key=\"passed\">result</th></tr>");
    let mut rows = String::new();
    for (page, folder) in pages.iter().zip(folders) {
        let link = escape(&join(folder, "index.html"));
        let (tw, th) = thumb_size(page.width(), page.height());
        let thumb = |file: &str, alt: &str| {
            format!(
                "<td><a href=\"{link}\"><img class=\"thumb\" src=\"{}\" alt=\"{alt}\" \
                 width=\"{tw}\" height=\"{th}\"></a></td>",
                escape(&join(folder, file))
            )
        };
        let _ = write!(
            rows,
            "<tr class=\"scene\" data-name=\"{n}\" data-passed=\"{p}\"><td><a href=\"{link}\">{n}</a></td>{}{}{}",
            thumb("a.png", "A"),
            thumb("b.png", "B"),
            thumb("flip.png", "FLIP"),
            n = escape(&page.name),
            p = u8::from(page.passed()),
        );
        for (key, _, sort, text) in columns(page) {
            let _ = write!(
                rows,
                "<td class=\"value\" data-{key}=\"{sort}\">{}</td>",
                escape(&text)
            );
        }
        let verdict = if page.passed() {
            "<td class=\"pass\">PASS</td>".to_string()
        } else {
            format!(
                "<td class=\"fail\">FAIL<div class=\"why\">{}</div></td>",
                escape(&page.failures.join("; "))
            )
        };
        rows.push_str(&verdict);
        rows.push_str("</tr>\n");
    }
    let labels = format!(
        "A: {} · B: {}",
        escape(&pages[0].a.label),
        escape(&pages[0].b.label)
    );
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="vitrum {version}">
<title>{title}: vitrum report</title>
<script>{ERRORS_JS}</script>
<style>{CSS_FOR_INDEX}</style>
</head>
<body>
<header>
<h1>{title} <span class="verdict {class}" id="verdict">{verdict}</span></h1>
<p class="source" id="summary">{passed} of {total} passed. {labels}. Click a heading to sort.</p>
</header>
<main>
<table class="scenes" id="scenes">
<thead>{head}</thead>
<tbody>
{rows}</tbody>
</table>
</main>
<script>{JS}</script>
</body>
</html>
"#,
        version = env!("CARGO_PKG_VERSION"),
        title = escape(title),
        class = if failed == 0 { "pass" } else { "fail" },
        verdict = if failed == 0 { "PASS" } else { "FAIL" },
        passed = pages.len() - failed,
        total = pages.len(),
    )
}

/// Stages the index of `pages`, whose own pages are in `folders`.
pub fn write_index(
    staged: &mut Staging,
    pages: &[Page],
    folders: &[String],
    title: &str,
) -> Result<(), Error> {
    staged.text("index.html", &html(pages, folders, title))
}

#[cfg(test)]
mod tests {
    use super::folders;

    #[test]
    fn thumbnails_grow_by_whole_factors_and_shrink_to_fit() {
        assert_eq!(super::thumb_size(32, 24), (96, 72));
        assert_eq!(super::thumb_size(40, 30), (80, 60));
        assert_eq!(super::thumb_size(960, 540), (96, 54));
    }

    #[test]
    fn folder_names_are_safe_and_distinct() {
        assert_eq!(
            folders(&["glass", "a b/c", "Glass", "..", ""]),
            ["glass", "a-b-c", "Glass-2", "s..", "s"]
        );
    }
}
