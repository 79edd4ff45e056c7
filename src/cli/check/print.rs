//! `check`'s printed block: both renderers' times side by side, then every
//! error figure with the limit it is held to.

use vitrum::image::{BAD_LEVELS, Difference};
use vitrum::{Error, Render};

use super::CheckArgs;

pub fn print_side_by_side(
    cpu_name: &str,
    gpu_name: &str,
    cpu: &Render,
    gpu: &Render,
) -> Result<(), Error> {
    let rows: [(&str, String, String); 4] = [
        (
            "setup s",
            format!("{:.3}", cpu.setup_seconds),
            format!("{:.3}", gpu.setup_seconds),
        ),
        (
            "seconds",
            format!("{:.3}", cpu.seconds),
            format!("{:.3}", gpu.seconds),
        ),
        (
            "rays",
            cpu.rays.total().to_string(),
            gpu.rays.total().to_string(),
        ),
        (
            "Mrays/s",
            format!("{:.2}", cpu.mrays_per_second()),
            format!("{:.2}", gpu.mrays_per_second()),
        ),
    ];
    let w = cpu_name.len().max(12);
    outln!("{:<10} {cpu_name:>w$}  {gpu_name}", "")?;
    for (k, c, g) in rows {
        outln!("{k:<10} {c:>w$}  {g}")?;
    }
    Ok(())
}

/// Every error figure a line, with the limit it is held to where there is one.
pub fn print_errors(a: &CheckArgs, d: &Difference) -> Result<(), Error> {
    let pct = |v: f64| format!("{:.4}%", 100.0 * v);
    let psnr = if d.psnr.is_finite() {
        format!("{:.2} dB", d.psnr)
    } else {
        "inf (identical)".into()
    };
    let lines = [
        ("rmse", format!("{:.6}", d.rmse), None),
        ("psnr", psnr, None),
        (
            "max abs error",
            format!("{}/255", d.max_abs),
            a.max_abs.map(|m| format!("{m}/255")),
        ),
        (
            "pixels > 1/255",
            pct(d.share_over(BAD_LEVELS)),
            Some(format!("{:.4}%", a.max_bad)),
        ),
        ("pixels > 2/255", pct(d.share_over(2)), None),
        ("pixels > 4/255", pct(d.share_over(4)), None),
        (
            "flip mean",
            format!("{:.6}", d.flip_mean),
            a.max_flip.map(|m| m.to_string()),
        ),
        (
            "flip p99",
            format!("{:.6}", d.flip_p99),
            a.max_flip_p99.map(|m| m.to_string()),
        ),
        (
            "non-finite pixels",
            d.non_finite.to_string(),
            Some("0".into()),
        ),
    ];
    for (k, v, limit) in lines {
        match limit {
            Some(l) => outln!("{k:<18} {v:<16} (limit {l})")?,
            None => outln!("{k:<18} {v}")?,
        }
    }
    Ok(())
}
