//! One comparison's page: both images with an A/B flip, a split and a
//! pixel lens, the two difference maps with their legends, the worst
//! pixels, the figures against their limits, times and set-up. The page's
//! style and script are inlined (`page.css`, `page.js`), its images lie
//! beside it, and the pixel values the lens reads are embedded, because a
//! browser lets no script read a `file://` image's pixels.

use std::fmt::Write as _;

use super::files::Staging;
use super::{MAX_EMBEDDED_PIXELS, Page, Timing, escape};
use vitrum::Error;

const CSS: &str = include_str!("page.css");
/// The index shares the pages' style.
pub const CSS_FOR_INDEX: &str = CSS;
const JS: &str = include_str!("page.js");
/// Collects script errors, failed image loads and console errors from the
/// first moment, so a test (or a person) can see them in the page.
pub const ERRORS_JS: &str = include_str!("errors.js");

/// The files one page writes, relative to its folder.
pub const PAGE_FILES: [&str; 5] = ["index.html", "a.png", "b.png", "diff.png", "flip.png"];

/// `folder/name`, or `name` for the top folder.
pub fn join(folder: &str, name: &str) -> String {
    if folder.is_empty() {
        name.to_string()
    } else {
        format!("{folder}/{name}")
    }
}

/// Stages `page`'s HTML and images under `folder` (`""` for the top).
pub fn write_page(
    staged: &mut Staging,
    folder: &str,
    page: &Page,
    up: Option<&str>,
) -> Result<(), Error> {
    staged.image(&join(folder, "a.png"), &page.a.image)?;
    staged.image(&join(folder, "b.png"), &page.b.image)?;
    staged.image(&join(folder, "diff.png"), &page.heat)?;
    staged.image(&join(folder, "flip.png"), &page.flip_map)?;
    staged.text(&join(folder, "index.html"), &html(page, up))
}

/// 0 to 1 as a CSS colour list of `stops` samples of FLIP's magma map.
fn magma_gradient(stops: usize) -> String {
    let lut = nv_flip::magma_lut().to_vec();
    let n = lut.len() / 3;
    (0..stops)
        .map(|i| {
            let t = i as f64 / (stops - 1) as f64;
            let k = ((t * (n - 1) as f64).round() as usize).min(n - 1);
            let (r, g, b) = (lut[3 * k], lut[3 * k + 1], lut[3 * k + 2]);
            format!("rgb({r},{g},{b}) {:.1}%", 100.0 * t)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn rgb(c: [u8; 3]) -> String {
    format!(
        "<span class=\"swatch\" style=\"background:rgb({},{},{})\"></span>{}, {}, {}",
        c[0], c[1], c[2], c[0], c[1], c[2]
    )
}

fn rows(out: &mut String, rows: &[(String, String)]) {
    for (k, v) in rows {
        let _ = writeln!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(v));
    }
}

/// Base64 (standard alphabet, padded) of `bytes`: the lens's pixel values.
pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The embedded pixel data: both images' bytes and FLIP as 16-bit values
/// (0..=65535 for 0..=1), base64; none for a very large image.
fn pixel_data(page: &Page) -> String {
    let (w, h) = (page.width(), page.height());
    if (w as usize) * (h as usize) > MAX_EMBEDDED_PIXELS {
        return format!("{{\"w\":{w},\"h\":{h}}}");
    }
    let flip: Vec<u8> = page
        .flip
        .iter()
        .flat_map(|&f| ((f.clamp(0.0, 1.0) * 65535.0).round() as u16).to_le_bytes())
        .collect();
    format!(
        "{{\"w\":{w},\"h\":{h},\"a\":\"{}\",\"b\":\"{}\",\"flip\":\"{}\"}}",
        base64(&page.a.image.rgb8),
        base64(&page.b.image.rgb8),
        base64(&flip)
    )
}

fn figures_table(page: &Page) -> String {
    let mut out = String::from(
        "<table class=\"figures\">\n<tr><th>figure</th><th>value</th><th>limit</th></tr>\n",
    );
    let limit_of = |figure: &str| {
        page.limits
            .iter()
            .find(|(k, _)| k == figure)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    for (k, v) in page.figures() {
        let _ = writeln!(
            out,
            "<tr><th>{}</th><td class=\"value\">{}</td><td>{}</td></tr>",
            escape(k),
            escape(&v),
            escape(&limit_of(k))
        );
    }
    out.push_str("</table>\n");
    out
}

fn worst_table(page: &Page) -> String {
    if page.worst.is_empty() {
        return "<p id=\"no-worst\">No pixel differs.</p>\n".into();
    }
    let mut out = String::from(
        "<table id=\"worst-pixels\">\n<thead><tr><th>#</th><th>x</th><th>y</th><th>A</th><th>B</th>\
         <th>FLIP</th><th>max error</th></tr></thead>\n<tbody>\n",
    );
    for (i, w) in page.worst.iter().enumerate() {
        let _ = writeln!(
            out,
            "<tr class=\"worst-row\" tabindex=\"0\" data-x=\"{x}\" data-y=\"{y}\" data-flip=\"{f}\">\
             <td>{n}</td><td>{x}</td><td>{y}</td><td class=\"a\">{a}</td><td class=\"b\">{b}</td>\
             <td>{f:.4}</td><td>{l}/255</td></tr>",
            n = i + 1,
            x = w.x,
            y = w.y,
            a = rgb(w.a),
            b = rgb(w.b),
            f = w.flip,
            l = if w.levels.fract() == 0.0 {
                format!("{}", w.levels)
            } else {
                format!("{:.2}", w.levels)
            },
        );
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

fn timing_table(page: &Page) -> String {
    let (Some(a), Some(b)) = (&page.a.timing, &page.b.timing) else {
        return String::new();
    };
    let mut out = format!(
        "<section id=\"timing\">\n<h2>Renderers</h2>\n<table>\n<tr><th></th><th>A: {}</th><th>B: {}</th></tr>\n",
        escape(&page.a.label),
        escape(&page.b.label)
    );
    let row = |k: &str, f: &dyn Fn(&Timing) -> String| {
        format!("<tr><th>{k}</th><td>{}</td><td>{}</td></tr>\n", f(a), f(b))
    };
    out.push_str(&row("set-up s", &|t| format!("{:.3}", t.setup_seconds)));
    out.push_str(&row("render s", &|t| format!("{:.3}", t.seconds)));
    out.push_str(&row("rays", &|t| t.rays.to_string()));
    out.push_str(&row("Mrays/s", &|t| format!("{:.2}", t.mrays_per_second)));
    out.push_str("</table>\n</section>\n");
    out
}

/// The page's HTML; `up` links back to an index of several pages.
pub fn html(page: &Page, up: Option<&str>) -> String {
    let (w, h) = (page.width(), page.height());
    let verdict = if page.passed() {
        "<span class=\"verdict pass\" id=\"verdict\">PASS</span>"
    } else {
        "<span class=\"verdict fail\" id=\"verdict\">FAIL</span>"
    };
    let nav = up.map_or(String::new(), |u| {
        format!(
            "<p class=\"nav\"><a href=\"{}\">All comparisons</a></p>\n",
            escape(u)
        )
    });
    let failures: String = page
        .failures
        .iter()
        .map(|f| format!("<li>{}</li>", escape(f)))
        .collect();
    let failures = if failures.is_empty() {
        String::new()
    } else {
        format!("<ul class=\"failures\">{failures}</ul>\n")
    };
    let mut setup = String::new();
    rows(&mut setup, &page.setup);
    let scale = page.heat_scale;
    let name = escape(&page.name);
    let (a, b) = (escape(&page.a.label), escape(&page.b.label));
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="vitrum {version}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{name}: vitrum report</title>
<script>{ERRORS_JS}</script>
<style>{CSS}</style>
</head>
<body>
<header>
{nav}<h1>{name} {verdict}</h1>
<p class="source">{source} · {w}×{h}</p>
{failures}</header>
<main>
<section id="compare">
<div class="toolbar">
<button type="button" id="flip-button" title="Show the other image (key F)">Flip A/B <kbd>F</kbd></button>
<button type="button" id="split-button" title="A on the left, B on the right; drag to move the line (key S)">Split <kbd>S</kbd></button>
<label>Zoom <select id="zoom"></select></label>
<span id="showing"></span>
</div>
<div id="viewer" data-mode="flip" data-showing="a" style="width:{w}px;height:{h}px">
<img id="img-b" class="layer" src="b.png" alt="B: {b}" width="{w}" height="{h}" draggable="false">
<img id="img-a" class="layer" src="a.png" alt="A: {a}" width="{w}" height="{h}" draggable="false">
<div id="split-line" hidden></div>
<div id="marker" hidden></div>
</div>
<p class="legend-ab"><b>A</b> {a} · <b>B</b> {b}. Point at a pixel for the lens; click a worst pixel to zoom there.</p>
</section>
<div id="lens" hidden>
<div class="lens-pair"><figure><canvas id="lens-a" width="165" height="165"></canvas><figcaption>A</figcaption></figure><figure><canvas id="lens-b" width="165" height="165"></canvas><figcaption>B</figcaption></figure></div>
<p id="lens-values"></p>
</div>
<section id="maps">
<figure>
<img id="img-diff" class="map" src="diff.png" alt="difference heat map" width="{w}" height="{h}" draggable="false">
<figcaption>Difference: the largest channel error per pixel.
<div class="legend" style="background:linear-gradient(to right, #000 0%, #f00 33.3%, #ff0 66.7%, #fff 100%)"></div>
<div class="legend-labels"><span>0</span><span>{half}/255</span><span>≥ {scale}/255</span></div></figcaption>
</figure>
<figure>
<img id="img-flip" class="map" src="flip.png" alt="FLIP error map" width="{w}" height="{h}" draggable="false">
<figcaption>FLIP: the perceived difference per pixel.
<div class="legend" style="background:linear-gradient(to right, {magma})"></div>
<div class="legend-labels"><span>0</span><span>0.5</span><span>1</span></div></figcaption>
</figure>
<p class="note">Pure green in either map: a NaN or infinite pixel.</p>
</section>
<section id="figures">
<h2>Figures</h2>
{figures}</section>
<section id="worst">
<h2>Worst pixels</h2>
<p>The pixels that differ, by FLIP, then by channel error; values as shown, 0 to 255.</p>
{worst}</section>
{timing}<section id="setup">
<h2>Set-up</h2>
<table>
{setup}</table>
</section>
</main>
<script id="pixels" type="application/json">{data}</script>
<script>{JS}</script>
</body>
</html>
"#,
        version = env!("CARGO_PKG_VERSION"),
        source = escape(&page.source),
        half = format_half(scale),
        magma = magma_gradient(9),
        figures = figures_table(page),
        worst = worst_table(page),
        timing = timing_table(page),
        data = pixel_data(page),
    )
}

fn format_half(scale: u8) -> String {
    let half = f64::from(scale) / 2.0;
    if half.fract() == 0.0 {
        format!("{half}")
    } else {
        format!("{half:.1}")
    }
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn base64_matches_the_rfc_4648_examples() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded, "{plain:?}");
        }
    }
}
