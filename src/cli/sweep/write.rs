//! A sweep's rows as CSV, JSON and Markdown tables.

use super::{Report, Row, Sweep, distinct, group, series, x_label};

/// Every column of the CSV, in order, with the row's value as text (empty
/// where the backend does not say, e.g. POV-Ray's shadow rays).
fn fields(r: &Row) -> [(&'static str, String); 18] {
    let opt = |v: Option<String>| v.unwrap_or_default();
    [
        ("backend", r.backend.clone()),
        ("depth", r.depth.to_string()),
        ("shadows", r.shadows.clone()),
        ("cutoff", r.cutoff.to_string()),
        ("samples", r.samples.to_string()),
        ("lights", r.lights.to_string()),
        ("width", r.width.to_string()),
        ("height", r.height.to_string()),
        ("runs", r.runs.to_string()),
        ("seconds", format!("{:.6}", r.seconds)),
        ("rays", r.rays.to_string()),
        ("primary", opt(r.primary.map(|v| v.to_string()))),
        ("secondary", opt(r.secondary.map(|v| v.to_string()))),
        ("shadow", opt(r.shadow.map(|v| v.to_string()))),
        ("mrays_per_s", format!("{:.4}", r.mrays_per_s)),
        ("rmse", opt(r.rmse.map(|v| format!("{v:.8}")))),
        (
            "share_over_2",
            opt(r.share_over_2.map(|v| format!("{v:.8}"))),
        ),
        ("max_abs", opt(r.max_abs.map(|v| v.to_string()))),
    ]
}

pub fn csv(rows: &[Row]) -> String {
    let header = fields(rows.first().unwrap_or(&Row::default()))
        .map(|(k, _)| k)
        .join(",");
    let mut out = header + "\n";
    for r in rows {
        // No field can hold a comma or a quote: names are fixed words.
        out += &fields(r).map(|(_, v)| v).join(",");
        out.push('\n');
    }
    out
}

pub fn json(report: &Report) -> String {
    serde_json::to_string_pretty(report).expect("plain data always serialises") + "\n"
}

/// A figure the tables show.
#[derive(Clone, Copy)]
enum Metric {
    Seconds,
    Rays,
    Mrays,
    Rmse,
    Over2,
}

impl Metric {
    fn title(self) -> &'static str {
        match self {
            Metric::Seconds => "s",
            Metric::Rays => "rays (M)",
            Metric::Mrays => "Mrays/s",
            Metric::Rmse => "RMSE",
            Metric::Over2 => ">2/255",
        }
    }

    fn cell(self, r: &Row) -> String {
        match self {
            Metric::Seconds => significant(r.seconds),
            Metric::Rays => format!("{:.3}", r.rays as f64 / 1e6),
            Metric::Mrays => format!("{:.2}", r.mrays_per_s),
            Metric::Rmse => r.rmse.map_or("–".into(), |v| format!("{v:.5}")),
            Metric::Over2 => r
                .share_over_2
                .map_or("–".into(), |v| format!("{:.2}%", 100.0 * v)),
        }
    }
}

/// Three significant figures, never fewer decimals than 0.001 s shows.
fn significant(v: f64) -> String {
    let decimals = if v > 0.0 {
        (2 - v.log10().floor() as i32).clamp(3, 9) as usize
    } else {
        3
    };
    format!("{v:.decimals$}")
}

/// One table: the swept setting down, `series x metrics` across.
fn pivot(sweep: Sweep, rows: &[&Row], metrics: &[Metric], first: &str) -> String {
    let lines = distinct(rows.iter().map(|r| series(sweep, r)));
    let xs = distinct(rows.iter().map(|r| x_label(sweep, r)));
    let mut head = vec![first.to_string()];
    for l in &lines {
        for m in metrics {
            head.push(format!("{l} {}", m.title()));
        }
    }
    let mut out = format!("| {} |\n|---|", head.join(" | "));
    out += &"---:|".repeat(head.len() - 1);
    out.push('\n');
    for x in &xs {
        let mut cells = vec![x.clone()];
        for l in &lines {
            let row = rows
                .iter()
                .find(|r| &series(sweep, r) == l && &x_label(sweep, r) == x);
            for m in metrics {
                cells.push(row.map_or(String::new(), |r| m.cell(r)));
            }
        }
        out += &format!("| {} |\n", cells.join(" | "));
    }
    out
}

/// Markdown tables of the report: for the depth sweep one table per cutoff
/// and figure (seven lines are too many to put side by side), otherwise one
/// table with every figure per backend.
pub fn markdown(sweep: Sweep, report: &Report) -> String {
    let mut out = format!(
        "`{}` at {}x{}, median of {} runs; error against the reference ({}).\n",
        report.scene, report.width, report.height, report.runs, report.reference
    );
    let all = [
        Metric::Seconds,
        Metric::Rays,
        Metric::Mrays,
        Metric::Rmse,
        Metric::Over2,
    ];
    let first = match sweep {
        Sweep::Depth => "depth",
        Sweep::Lights => "lights",
        Sweep::Quality => "samples, cutoff",
    };
    for g in distinct(report.rows.iter().map(|r| group(sweep, r))) {
        let rows: Vec<&Row> = report
            .rows
            .iter()
            .filter(|r| group(sweep, r) == g)
            .collect();
        if sweep == Sweep::Depth {
            for m in all {
                out += &format!("\n{g}, {}:\n\n", m.title());
                out += &pivot(sweep, &rows, &[m], first);
            }
        } else {
            out.push('\n');
            out += &pivot(sweep, &rows, &all, first);
        }
    }
    out
}
