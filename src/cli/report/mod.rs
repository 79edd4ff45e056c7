//! What `check` and `compare` leave for people and for CI besides their
//! printed figures: an HTML report to open in a browser (`--report DIR`),
//! JUnit XML (`--junit`) and JSON (`--json`), all built from one
//! [`Page`] per comparison.

mod args;
mod files;
mod html;
mod index;
mod json;
mod junit;

use std::path::{Path, PathBuf};

use vitrum::Error;
use vitrum::Image;
use vitrum::image::{BAD_LEVELS, Difference, Pixels, flip_map, flip_per_pixel, heat_map};

pub use args::{ReportArgs, planned_files};
pub use index::folders;

/// How many of the worst pixels a page lists.
const WORST: usize = 16;

/// Above this many pixels a page carries no pixel values for its lens (it
/// still magnifies): both images as base64 would make the page too large.
const MAX_EMBEDDED_PIXELS: usize = 1 << 22;

/// How long one renderer took, as `check` prints it.
#[derive(Clone, Debug)]
pub struct Timing {
    pub seconds: f64,
    pub setup_seconds: f64,
    pub rays: u64,
    pub mrays_per_second: f64,
}

impl Timing {
    pub fn of(r: &vitrum::Render) -> Self {
        Self {
            seconds: r.seconds,
            setup_seconds: r.setup_seconds,
            rays: r.rays.total(),
            mrays_per_second: r.mrays_per_second(),
        }
    }
}

/// One of the two images compared: what it is and, for a render, its time.
#[derive(Clone, Debug)]
pub struct Side {
    /// "CPU reference (f64, 2 threads)", or the file compared.
    pub label: String,
    /// The 8-bit image a screen shows (a float image quantised).
    pub image: Image,
    pub timing: Option<Timing>,
}

/// A pixel among the worst: where, both values as shown, and its errors.
#[derive(Clone, Debug, PartialEq)]
pub struct Worst {
    pub x: u32,
    pub y: u32,
    pub a: [u8; 3],
    pub b: [u8; 3],
    pub flip: f32,
    /// The largest channel error in levels (fractional between floats).
    pub levels: f64,
}

/// One comparison, everything its page, its JUnit case and its JSON entry
/// say.
pub struct Page {
    /// The scene's name, or `A vs B` for `compare`.
    pub name: String,
    /// What the name stands for: the scene file, or the two images.
    pub source: String,
    pub a: Side,
    pub b: Side,
    pub difference: Difference,
    /// The per-pixel FLIP error, row-major.
    pub flip: Vec<f32>,
    pub heat: Image,
    /// The heat map's white point in levels.
    pub heat_scale: u8,
    pub flip_map: Image,
    pub worst: Vec<Worst>,
    /// Each limit held to, as (figure, limit) phrases.
    pub limits: Vec<(String, String)>,
    /// The limits broken; empty when the comparison passes.
    pub failures: Vec<String>,
    /// Adapter, driver, scene settings: (name, value) rows.
    pub setup: Vec<(String, String)>,
}

impl Page {
    /// Measures `a` against `b` (the sizes must match; `difference` is
    /// theirs) and lays out what the outputs show.
    #[expect(clippy::too_many_arguments, reason = "each is one part of the page")]
    pub fn new(
        name: String,
        source: String,
        (a, a_side): (&(impl Pixels + ?Sized), (String, Option<Timing>)),
        (b, b_side): (&(impl Pixels + ?Sized), (String, Option<Timing>)),
        difference: Difference,
        heat_scale: u8,
        limits: Vec<(String, String)>,
        failures: Vec<String>,
        setup: Vec<(String, String)>,
    ) -> Result<Self, Error> {
        let flip = flip_per_pixel(a, b)?;
        let (w, h) = (a.width(), a.height());
        let a_img = Side {
            label: a_side.0,
            image: Image::from_rgb8(w, h, a.to_rgb8().into_owned()),
            timing: a_side.1,
        };
        let b_img = Side {
            label: b_side.0,
            image: Image::from_rgb8(w, h, b.to_rgb8().into_owned()),
            timing: b_side.1,
        };
        let worst = worst(a, b, &a_img.image, &b_img.image, &flip);
        Ok(Self {
            name,
            source,
            heat: heat_map(a, b, heat_scale)?,
            flip_map: flip_map(a, b)?,
            a: a_img,
            b: b_img,
            difference,
            flip,
            heat_scale,
            worst,
            limits,
            failures,
            setup,
        })
    }

    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    pub fn width(&self) -> u32 {
        self.a.image.width
    }

    pub fn height(&self) -> u32 {
        self.a.image.height
    }

    /// The figures every output shows, as (label, value) rows.
    pub fn figures(&self) -> Vec<(&'static str, String)> {
        let d = &self.difference;
        let pct = |v: f64| format!("{:.4}%", 100.0 * v);
        vec![
            ("FLIP mean", format!("{:.6}", d.flip_mean)),
            ("FLIP p99", format!("{:.6}", d.flip_p99)),
            ("pixels > 1/255", pct(d.share_over(BAD_LEVELS))),
            ("pixels > 4/255", pct(d.share_over(4))),
            ("max error", format!("{}/255", d.max_abs)),
            ("PSNR", psnr(d.psnr)),
            ("RMSE", format!("{:.6}", d.rmse)),
            ("non-finite pixels", d.non_finite.to_string()),
        ]
    }

    /// One line: the figures and, on failure, the limits broken.
    pub fn summary(&self) -> String {
        let figures: Vec<String> = self
            .figures()
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        if self.passed() {
            figures.join(", ")
        } else {
            format!("{}: {}", self.failures.join("; "), figures.join(", "))
        }
    }
}

pub fn psnr(db: f64) -> String {
    if db.is_finite() {
        format!("{db:.2} dB")
    } else {
        "inf (identical)".into()
    }
}

/// The [`WORST`] pixels by FLIP, then by channel error, among those that
/// differ: FLIP spreads a difference over its neighbours, and a pixel equal
/// in both images is no finding.
fn worst(
    a: &(impl Pixels + ?Sized),
    b: &(impl Pixels + ?Sized),
    a8: &Image,
    b8: &Image,
    flip: &[f32],
) -> Vec<Worst> {
    // A NaN or infinite channel counts as a full-scale error, as in the
    // figures.
    let levels = |i: usize| {
        (0..3)
            .map(|c| (a.level(i, c) - b.level(i, c)).abs())
            .map(|e| if e.is_finite() { e } else { 255.0 })
            .fold(0.0, f64::max)
    };
    let mut order: Vec<(usize, f32, f64)> = (0..flip.len())
        .map(|i| (i, flip[i], levels(i)))
        .filter(|&(_, _, l)| l > 0.0)
        .collect();
    order.sort_by(|p, q| {
        q.1.total_cmp(&p.1)
            .then(q.2.total_cmp(&p.2))
            .then(p.0.cmp(&q.0))
    });
    let w = a8.width as usize;
    order
        .into_iter()
        .take(WORST)
        .map(|(i, flip, levels)| {
            let (x, y) = ((i % w) as u32, (i / w) as u32);
            Worst {
                x,
                y,
                a: a8.pixel(x, y),
                b: b8.pixel(x, y),
                flip,
                levels,
            }
        })
        .collect()
}

/// Text made safe for HTML and XML, in content and in quoted attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            // XML 1.0 allows no other control characters, even escaped.
            c if c.is_control() && !matches!(c, '\n' | '\t' | '\r') => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

/// Writes the HTML report for `pages` into `dir`: one page as
/// `dir/index.html`, or several under `dir/NAME/` with an index beside
/// them. Everything is staged first, so a failure leaves no partial report.
pub fn write_report(dir: &Path, pages: &[Page], title: &str) -> Result<PathBuf, Error> {
    let mut staged = files::Staging::new(dir)?;
    if let [page] = pages {
        html::write_page(&mut staged, "", page, None)?;
    } else {
        let names: Vec<&str> = pages.iter().map(|p| p.name.as_str()).collect();
        let folders = index::folders(&names);
        for (page, folder) in pages.iter().zip(&folders) {
            html::write_page(&mut staged, folder, page, Some("../index.html"))?;
        }
        index::write_index(&mut staged, pages, &folders, title)?;
    }
    staged.commit()?;
    Ok(dir.join("index.html"))
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn escape_leaves_no_markup_and_no_control_characters() {
        assert_eq!(
            escape("a<b>&\"c'\u{1b}\n"),
            "a&lt;b&gt;&amp;&quot;c&#39;\u{fffd}\n"
        );
    }
}
