//! The figures as JSON for scripts (`--json`): one entry per comparison
//! with what its page shows, numbers as numbers.

use std::path::Path;

use serde_json::{Value, json};

use super::{Page, Side};
use vitrum::Error;

fn side(s: &Side) -> Value {
    let mut v = json!({ "label": s.label });
    if let Some(t) = &s.timing {
        v["seconds"] = json!(t.seconds);
        v["setup_seconds"] = json!(t.setup_seconds);
        v["rays"] = json!(t.rays);
        v["mrays_per_second"] = json!(t.mrays_per_second);
    }
    v
}

fn entry(page: &Page) -> Value {
    let d = &page.difference;
    json!({
        "name": page.name,
        "source": page.source,
        "passed": page.passed(),
        "failures": page.failures,
        "width": page.width(),
        "height": page.height(),
        "figures": {
            "flip_mean": d.flip_mean,
            "flip_p99": d.flip_p99,
            "share_over_1": d.share_over(1),
            "share_over_2": d.share_over(2),
            "share_over_4": d.share_over(4),
            "max_abs": d.max_abs,
            "max_error": d.max_error,
            // JSON has no infinity: identical images have no PSNR figure.
            "psnr": d.psnr.is_finite().then_some(d.psnr),
            "identical": d.rmse == 0.0,
            "rmse": d.rmse,
            "non_finite": d.non_finite,
        },
        "limits": page.limits.iter().map(|(k, v)| json!({"figure": k, "limit": v})).collect::<Vec<_>>(),
        "a": side(&page.a),
        "b": side(&page.b),
        "setup": page.setup.iter().map(|(k, v)| json!({"name": k, "value": v})).collect::<Vec<_>>(),
        "worst_pixels": page.worst.iter().map(|w| json!({
            "x": w.x, "y": w.y, "a": w.a, "b": w.b, "flip": w.flip, "levels": w.levels,
        })).collect::<Vec<_>>(),
    })
}

pub fn json(pages: &[Page], command: &str) -> String {
    let doc = json!({
        "command": command,
        "passed": pages.iter().all(Page::passed),
        "results": pages.iter().map(entry).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&doc).expect("a JSON value always serialises") + "\n"
}

pub fn write_json(path: &Path, pages: &[Page], command: &str) -> Result<(), Error> {
    vitrum::io::write_file(path, json(pages, command))
}
