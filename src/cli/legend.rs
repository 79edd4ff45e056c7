//! The legend written beside a heat map: its colour ramp as a bar, labelled
//! with the values at black, the middle and white (an SVG, so the text
//! needs no font in the program).

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use vitrum::Error;
use vitrum::image::ramp;

/// Steps the bar is drawn in: finer than the eye separates.
const STEPS: i32 = 128;
const WIDTH: u32 = 560;
const HEIGHT: u32 = 96;

/// Where the legend of the heat map at `image` goes: `NAME.legend.svg`
/// beside it.
pub fn path_for(image: &Path) -> PathBuf {
    let stem = image
        .file_stem()
        .map_or("heatmap".into(), |s| s.to_string_lossy().into_owned());
    image.with_file_name(format!("{stem}.legend.svg"))
}

/// A value as a label: whole numbers without decimals.
fn label(v: f64) -> String {
    if v.fract() == 0.0 {
        format!("{v}")
    } else {
        format!("{v:.1}")
    }
}

/// The legend of a ramp from 0 (black) to `full` (white), titled `title`.
pub fn svg(title: &str, full: f64) -> Result<String, Error> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        let fail = |e: String| Error::Output {
            path: "heat map legend".into(),
            message: e,
        };
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let (x0, x1, y0, y1) = (20, WIDTH as i32 - 20, 34, 62);
        let step = f64::from(x1 - x0) / f64::from(STEPS);
        for i in 0..STEPS {
            let [r, g, b] = ramp((f64::from(i) + 0.5) / f64::from(STEPS));
            let a = x0 + (f64::from(i) * step).floor() as i32;
            let z = x0 + (f64::from(i + 1) * step).ceil() as i32;
            root.draw(&Rectangle::new(
                [(a, y0), (z, y1)],
                RGBColor(r, g, b).filled(),
            ))
            .map_err(|e| fail(e.to_string()))?;
        }
        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
            .map_err(|e| fail(e.to_string()))?;
        let font = ("sans-serif", 15).into_font();
        root.draw(&Text::new(title.to_string(), (x0, 10), font.clone()))
            .map_err(|e| fail(e.to_string()))?;
        for (at, value) in [(0.0, 0.0), (0.5, full / 2.0), (1.0, full)] {
            let x = x0 + (at * f64::from(x1 - x0)) as i32;
            // Nothing exceeds white: a rays map's full scale is its busiest
            // pixel, a depth map's is max_depth.
            let text = label(value);
            let h = match at {
                0.0 => HPos::Left,
                1.0 => HPos::Right,
                _ => HPos::Center,
            };
            let style = TextStyle::from(font.clone()).pos(Pos::new(h, VPos::Top));
            root.draw(&PathElement::new(vec![(x, y1), (x, y1 + 4)], BLACK))
                .map_err(|e| fail(e.to_string()))?;
            root.draw(&Text::new(text, (x, y1 + 8), style))
                .map_err(|e| fail(e.to_string()))?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(text)
}

/// Writes the legend beside the heat map at `image`; returns its path.
pub fn write(image: &Path, title: &str, full: f64) -> Result<PathBuf, Error> {
    let path = path_for(image);
    vitrum::io::write_file(&path, svg(title, full)?)?;
    Ok(path)
}
