//! The `[caustics]` table: the photon map of `shadows = "caustics"`
//! (docs/model.md §6.5).

use super::reader::Table;
use super::{Caustics, MAX_PASSES, MAX_PHOTONS, SceneError};

/// Reads `photons`, `radius` and `passes`, each checked and named.
pub(super) fn read(t: &Table) -> Result<Caustics, SceneError> {
    let d = Caustics::default();
    let photons = match t.get("photons") {
        Some(n) => {
            let v = n.f64()?;
            if !(v >= 1.0 && v.fract() == 0.0 && v <= MAX_PHOTONS as f64) {
                return Err(n.error(format!(
                    "photons must be a whole number in 1..={MAX_PHOTONS}, got {v}"
                )));
            }
            v as u32
        }
        None => d.photons,
    };
    let radius = match t.get("radius") {
        Some(n) => {
            let v = n.f64()?;
            if v <= 0.0 {
                return Err(n.error(format!("radius must be > 0, got {v}")));
            }
            Some(v)
        }
        None => d.radius,
    };
    let passes = match t.get("passes") {
        Some(n) => {
            let v = n.f64()?;
            if !(v >= 1.0 && v.fract() == 0.0 && v <= f64::from(MAX_PASSES)) {
                return Err(n.error(format!(
                    "passes must be a whole number in 1..={MAX_PASSES}, got {v}"
                )));
            }
            v as u32
        }
        None => d.passes,
    };
    let c = Caustics {
        photons,
        radius,
        passes,
    };
    check_total(&c).map_err(|m| match t.get("passes").or_else(|| t.get("photons")) {
        Some(n) => n.error(m),
        None => SceneError::at("caustics".into(), None, m),
    })?;
    t.finish()?;
    Ok(c)
}

/// Refuses more than [`MAX_PHOTONS`] photons over all passes.
pub fn check_total(c: &Caustics) -> Result<(), String> {
    let total = u64::from(c.photons) * u64::from(c.passes);
    if total > MAX_PHOTONS {
        return Err(format!(
            "photons x passes = {total} is over the limit of {MAX_PHOTONS} photons per render"
        ));
    }
    Ok(())
}
