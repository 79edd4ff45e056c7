//! A sweep's SVG plot (plotters): time and error against the swept setting,
//! or error against time with each backend's Pareto front.

use std::ops::Range;
use std::path::PathBuf;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use vitrum::Error;

use super::{Report, Row, Sweep, distinct, group, series};

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

const BLUE_: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const ORANGE: RGBColor = RGBColor(0xff, 0x7f, 0x0e);
const GREEN_: RGBColor = RGBColor(0x2c, 0xa0, 0x2c);

#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Triangle,
    Cross,
}

/// One line of a panel: its points in drawing order, and per-point tags.
struct Line {
    label: String,
    color: RGBColor,
    marker: Marker,
    dashed: bool,
    points: Vec<(f64, f64)>,
    /// Text beside each point (the quality sweep's settings), or none.
    tags: Vec<String>,
    /// Joins only the points no faster point beats in error.
    pareto: bool,
}

/// Colour by shadow mode (depth sweep) or backend, marker and dash by backend.
fn style(sweep: Sweep, r: &Row) -> (RGBColor, Marker, bool) {
    let (marker, dashed) = match r.backend.as_str() {
        "cpu" => (Marker::Circle, false),
        "gpu" => (Marker::Triangle, true),
        _ => (Marker::Cross, false),
    };
    let color = match (sweep, r.backend.as_str(), r.shadows.as_str()) {
        (_, "povray", _) => BLACK,
        (Sweep::Depth, _, "none") => GREEN_,
        (Sweep::Depth, _, "solid") => ORANGE,
        (Sweep::Depth, _, _) => BLUE_,
        (_, "cpu", _) => BLUE_,
        _ => ORANGE,
    };
    (color, marker, dashed)
}

/// The lines of `rows`, one per series, with `xy` picking each point
/// (`None` leaves the row out, e.g. an error POV-Ray has none of).
fn lines(sweep: Sweep, rows: &[&Row], xy: impl Fn(&Row) -> Option<(f64, f64)>) -> Vec<Line> {
    distinct(rows.iter().map(|r| series(sweep, r)))
        .into_iter()
        .map(|label| {
            let mine: Vec<&&Row> = rows.iter().filter(|r| series(sweep, r) == label).collect();
            let (color, marker, dashed) = style(sweep, mine[0]);
            let kept: Vec<(&Row, (f64, f64))> = mine
                .iter()
                .filter_map(|r| xy(r).map(|p| (**r, p)))
                .collect();
            Line {
                label,
                color,
                marker,
                dashed,
                points: kept.iter().map(|(_, p)| *p).collect(),
                tags: match sweep {
                    Sweep::Quality => kept
                        .iter()
                        .map(|(r, _)| format!("{}x{} c{}", r.samples, r.samples, r.cutoff))
                        .collect(),
                    _ => Vec::new(),
                },
                pareto: sweep == Sweep::Quality,
            }
        })
        .collect()
}

/// The points of a Pareto front: sorted by time (x), each strictly better
/// in error (y) than every faster one.
fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|l| p.1 < l.1) {
            front.push(p);
        }
    }
    front
}

/// How an axis spans its values.
#[derive(Clone, Copy, PartialEq)]
enum Scale {
    /// Logarithmic: positive values only.
    Log,
    /// Linear from 0, so proportions read true (time against lights).
    FromZero,
    /// Linear around the values (errors that differ in the third digit).
    Tight,
}

/// The range over every point of `lines` on one axis, padded.
fn span(all: &[&[Line]], axis: impl Fn(&(f64, f64)) -> f64, scale: Scale) -> Range<f64> {
    let log = scale == Scale::Log;
    let values = all
        .iter()
        .flat_map(|ls| ls.iter())
        .flat_map(|l| l.points.iter().map(&axis))
        .filter(|v| v.is_finite() && (!log || *v > 0.0));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return if log { 1e-3..1.0 } else { 0.0..1.0 };
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs() * 0.02).max(1e-9);
    match scale {
        Scale::Log => lo / 1.5..hi * 1.5,
        Scale::FromZero => (lo - pad).min(0.0)..hi + pad,
        Scale::Tight => lo - pad..hi + pad,
    }
}

fn fail(sweep: Sweep) -> impl Fn(String) -> Error {
    move |message| Error::Output {
        path: PathBuf::from(format!("{}.svg", sweep.name())),
        message,
    }
}

struct Axes<'a> {
    caption: String,
    x_desc: &'a str,
    y_desc: &'a str,
    /// Whole-number ticks only (depth, lights).
    x_whole: bool,
    legend: SeriesLabelPosition,
}

/// Half `half` (0 or 1) of a legend entry's line, relative to the entry's
/// corner: two segments that leave a gap when dashed.
fn legend_half(half: i32, c: RGBColor, dashed: bool) -> PathElement<(i32, i32)> {
    let gap = if dashed { 3 } else { 0 };
    let (a, b) = if half == 0 {
        (0, 10 - gap)
    } else {
        (10 + gap, 20)
    };
    PathElement::new(vec![(a, 0), (b, 0)], c.stroke_width(2))
}

fn panel<X, Y>(area: &Area, axes: &Axes, x: X, y: Y, lines: &[Line]) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(&axes.caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    let whole = |v: &f64| {
        if v.fract() == 0.0 {
            format!("{v:.0}")
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    // Few light lines: they would make most of the file.
    mesh.x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .max_light_lines(2);
    if axes.x_whole {
        mesh.x_label_formatter(&whole);
    }
    mesh.draw().map_err(e)?;
    for l in lines {
        let c = l.color;
        let path = if l.pareto {
            pareto_front(&l.points)
        } else {
            l.points.clone()
        };
        let anno = if l.dashed {
            chart.draw_series(DashedLineSeries::new(path, 8, 4, c.stroke_width(2)))
        } else {
            chart.draw_series(LineSeries::new(path, c.stroke_width(2)))
        }
        .map_err(e)?;
        let dashed = l.dashed;
        let anno = anno.label(&l.label);
        // One closure per marker: the legend wants one element type each.
        match l.marker {
            Marker::Circle => anno.legend(move |p| {
                EmptyElement::at(p)
                    + legend_half(0, c, dashed)
                    + legend_half(1, c, dashed)
                    + Circle::new((10, 0), 3, c.filled())
            }),
            Marker::Triangle => anno.legend(move |p| {
                EmptyElement::at(p)
                    + legend_half(0, c, dashed)
                    + legend_half(1, c, dashed)
                    + TriangleMarker::new((10, 0), 4, c.filled())
            }),
            Marker::Cross => anno.legend(move |p| {
                EmptyElement::at(p)
                    + legend_half(0, c, dashed)
                    + legend_half(1, c, dashed)
                    + Cross::new((10, 0), 4, c.stroke_width(2))
            }),
        };
        let pts = l.points.iter().copied();
        match l.marker {
            Marker::Circle => chart.draw_series(pts.map(|p| Circle::new(p, 3, c.filled()))),
            Marker::Triangle => {
                chart.draw_series(pts.map(|p| TriangleMarker::new(p, 4, c.filled())))
            }
            Marker::Cross => chart.draw_series(pts.map(|p| Cross::new(p, 4, c.stroke_width(2)))),
        }
        .map_err(e)?;
        // Tags above circles and below the other markers, so two backends'
        // points at similar times do not write over each other.
        let dy = if matches!(l.marker, Marker::Circle) {
            -13
        } else {
            4
        };
        chart
            .draw_series(l.points.iter().zip(&l.tags).map(|(&p, t)| {
                EmptyElement::at(p) + Text::new(t.clone(), (4, dy), ("sans-serif", 10).into_font())
            }))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .position(axes.legend.clone())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Time and rays (log) and error against depth, one column per cutoff,
/// shared axes so the columns read against each other.
fn depth(root: &Area, report: &Report) -> Result<(), String> {
    let sweep = Sweep::Depth;
    let groups = distinct(report.rows.iter().map(|r| group(sweep, r)));
    let per: Vec<Vec<&Row>> = groups
        .iter()
        .map(|g| {
            report
                .rows
                .iter()
                .filter(|r| &group(sweep, r) == g)
                .collect()
        })
        .collect();
    let at = |r: &Row| f64::from(r.depth);
    let lines_of = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<Vec<Line>> {
        per.iter()
            .map(|rows| lines(sweep, rows, |r| f(r).map(|v| (at(r), v))))
            .collect()
    };
    let time = lines_of(&|r| Some(r.seconds));
    let rays = lines_of(&|r| Some(r.rays as f64 / 1e6));
    // A log axis shows the error's long tail; an exact match (0) has no place on it.
    let error = lines_of(&|r| r.rmse.filter(|&e| e > 0.0));
    let slices = |ls: &[Vec<Line>]| -> Vec<Range<f64>> {
        let all: Vec<&[Line]> = ls.iter().map(Vec::as_slice).collect();
        vec![
            span(&all, |p| p.0, Scale::FromZero),
            span(&all, |p| p.1, Scale::Log),
        ]
    };
    let xr = 0.0..slices(&time)[0].end.max(1.0);
    let (tr, rr) = (slices(&time)[1].clone(), slices(&rays)[1].clone());
    let all_e: Vec<&[Line]> = error.iter().map(Vec::as_slice).collect();
    let er = span(&all_e, |p| p.1, Scale::Log);
    let n = groups.len();
    let areas = root.split_evenly((3, n));
    let axes = |caption: String, y_desc, legend| Axes {
        caption,
        x_desc: "depth",
        y_desc,
        x_whole: true,
        legend,
    };
    for (i, g) in groups.iter().enumerate() {
        let up = SeriesLabelPosition::UpperLeft;
        let t = axes(format!("time, {g}"), "seconds (log)", up.clone());
        panel(&areas[i], &t, xr.clone(), tr.clone().log_scale(), &time[i])?;
        let r = axes(format!("rays traced, {g}"), "million rays (log)", up);
        panel(
            &areas[n + i],
            &r,
            xr.clone(),
            rr.clone().log_scale(),
            &rays[i],
        )?;
        let e = axes(
            format!("RMSE against the reference, {g}"),
            "RMSE (log)",
            SeriesLabelPosition::UpperRight,
        );
        let er = er.clone().log_scale();
        panel(&areas[2 * n + i], &e, xr.clone(), er, &error[i])?;
    }
    Ok(())
}

fn lights(root: &Area, report: &Report) -> Result<(), String> {
    let sweep = Sweep::Lights;
    let rows: Vec<&Row> = report.rows.iter().collect();
    let time = lines(sweep, &rows, |r| Some((r.lights as f64, r.seconds)));
    let rays = lines(sweep, &rows, |r| {
        Some((r.lights as f64, r.rays as f64 / 1e6))
    });
    let x = 0.0..span(&[&time], |p| p.0, Scale::FromZero).end;
    let areas = root.split_evenly((1, 2));
    let t = Axes {
        caption: "time against lights".into(),
        x_desc: "lights",
        y_desc: "seconds",
        x_whole: true,
        legend: SeriesLabelPosition::UpperLeft,
    };
    panel(
        &areas[0],
        &t,
        x.clone(),
        span(&[&time], |p| p.1, Scale::FromZero),
        &time,
    )?;
    let r = Axes {
        caption: "rays traced against lights".into(),
        x_desc: "lights",
        y_desc: "million rays",
        x_whole: true,
        legend: SeriesLabelPosition::UpperLeft,
    };
    let y = span(&[&rays], |p| p.1, Scale::FromZero);
    panel(&areas[1], &r, x, y, &rays)
}

/// Error against time (log), every point tagged, each backend's Pareto
/// front joined.
fn quality(root: &Area, report: &Report) -> Result<(), String> {
    let sweep = Sweep::Quality;
    let rows: Vec<&Row> = report.rows.iter().collect();
    let rmse = lines(sweep, &rows, |r| r.rmse.map(|e| (r.seconds, e)));
    let over = lines(sweep, &rows, |r| {
        r.share_over_2.map(|e| (r.seconds, 100.0 * e))
    });
    let x = span(&[&rmse], |p| p.0, Scale::Log);
    let areas = root.split_evenly((1, 2));
    let a = Axes {
        caption: "RMSE against time (Pareto front joined)".into(),
        x_desc: "seconds (log)",
        y_desc: "RMSE",
        x_whole: false,
        legend: SeriesLabelPosition::UpperRight,
    };
    panel(
        &areas[0],
        &a,
        x.clone().log_scale(),
        span(&[&rmse], |p| p.1, Scale::Tight),
        &rmse,
    )?;
    let b = Axes {
        caption: "pixels off by > 2/255 against time".into(),
        x_desc: "seconds (log)",
        y_desc: "% of pixels",
        x_whole: false,
        legend: SeriesLabelPosition::UpperRight,
    };
    panel(
        &areas[1],
        &b,
        x.log_scale(),
        span(&[&over], |p| p.1, Scale::Tight),
        &over,
    )
}

/// The sweep's plot as SVG text.
pub fn svg(sweep: Sweep, report: &Report) -> Result<String, Error> {
    let size = match sweep {
        Sweep::Depth => (1400, 1500),
        Sweep::Lights | Sweep::Quality => (1400, 560),
    };
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(sweep)(e.to_string()))?;
        let gpu = report
            .gpu_adapter
            .as_ref()
            .map_or(String::new(), |a| format!(", gpu {a}"));
        let title = format!(
            "vitrum bench --sweep {}: {} at {}x{}, median of {} runs; cpu {} threads{gpu}",
            sweep.name(),
            report.scene,
            report.width,
            report.height,
            report.runs,
            report.cpu_threads
        );
        let root = root
            .titled(&title, ("sans-serif", 22))
            .map_err(|e| fail(sweep)(e.to_string()))?;
        match sweep {
            Sweep::Depth => depth(&root, report),
            Sweep::Lights => lights(&root, report),
            Sweep::Quality => quality(&root, report),
        }
        .map_err(fail(sweep))?;
        root.present().map_err(|e| fail(sweep)(e.to_string()))?;
    }
    Ok(text)
}
