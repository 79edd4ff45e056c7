//! docs/model.md §4–§6 worked out by hand for a ray that meets every surface at
//! normal incidence: the middle pixel of a camera looking through the
//! centre of concentric balls, or straight down through horizontal planes.
//! Every ray of its tree then runs along one line (reflections turn it
//! round, refractions keep it going), so the whole Whitted recursion is a
//! walk along that line: positions are distances `s` from the eye, a
//! surface is a point on it, and the Fresnel factor at normal incidence is
//! `((1 - m) / (1 + m))^2` with both polarisations alike. Lights must lie on
//! the line too; then `cos a` and `cos b` are 1 or the light is behind the
//! surface. The model shares no code with either tracer.

use glam::DVec3;

/// A material as the model needs it.
#[derive(Clone, Copy, Debug)]
pub struct Mat {
    pub color: DVec3,
    pub kd: f64,
    pub ks: f64,
    /// `None`: opaque.
    pub ior: Option<f64>,
    pub attenuation: Option<f64>,
}

/// One surface the line crosses.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    /// Distance from the eye along the line (negative: behind the eye).
    pub s: f64,
    /// The object's material (behind the outward normal).
    pub material: Mat,
    /// The medium in front of the outward normal; `None` is air.
    pub outside: Option<Mat>,
    /// Whether the outward normal points back along the line, towards
    /// smaller `s`.
    pub faces_eye: bool,
}

/// A point light on the line.
#[derive(Clone, Copy, Debug)]
pub struct Light {
    pub s: f64,
    pub intensity: DVec3,
}

/// The scene along the line; `surfaces` sorted by `s`.
pub struct Axis {
    pub surfaces: Vec<Surface>,
    pub lights: Vec<Light>,
    pub ambient: DVec3,
    pub background: DVec3,
    pub max_depth: u32,
    pub cutoff: f64,
    /// Realistic shadows (docs/model.md §6) when true, none otherwise.
    pub realistic: bool,
}

fn ior(m: Option<Mat>) -> f64 {
    m.and_then(|m| m.ior).unwrap_or(1.0)
}

impl Axis {
    /// The intensity of the middle pixel: the primary ray leaves the eye
    /// (s = 0) towards larger `s`, in `medium`.
    pub fn pixel(&self, medium: Option<Mat>) -> DVec3 {
        let next = self.surfaces.partition_point(|x| x.s <= 0.0);
        self.trace(next as isize, 0.0, 1, medium, 0, 1.0)
    }

    /// The outward normal's direction along the line: +1 or -1.
    fn normal(x: &Surface) -> f64 {
        if x.faces_eye { -1.0 } else { 1.0 }
    }

    /// Visibility of `light` from surface `k` (docs/model.md §6 and §8, realistic:
    /// each crossing attenuates the stretch before it by the medium it
    /// leaves; the stretch after the last one is free).
    fn visibility(&self, k: usize, light: &Light) -> f64 {
        if !self.realistic {
            return 1.0;
        }
        let s0 = self.surfaces[k].s;
        let dir = (light.s - s0).signum();
        let mut vis = 1.0;
        let mut prev = s0;
        let between = self
            .surfaces
            .iter()
            .filter(|x| (x.s - s0) * dir > 0.0 && (light.s - x.s) * dir > 0.0);
        let mut between: Vec<&Surface> = between.collect();
        between.sort_by(|a, b| ((a.s - s0) * dir).total_cmp(&((b.s - s0) * dir)));
        for x in between {
            if x.material.ior.is_none() {
                return 0.0;
            }
            let exiting = dir * Self::normal(x) >= 0.0;
            let left = if exiting { Some(x.material) } else { x.outside };
            if let Some(d) = left.and_then(|m| m.attenuation) {
                vis *= (1.0 - (x.s - prev).abs() / d).max(0.0);
            }
            prev = x.s;
        }
        vis
    }

    /// The intensity returned by a ray that left `from` moving `dir` (+1 or
    /// -1) in `medium`, and will meet surface `next` first (none there when
    /// out of range).
    fn trace(
        &self,
        next: isize,
        from: f64,
        dir: isize,
        medium: Option<Mat>,
        generation: u32,
        weight: f64,
    ) -> DVec3 {
        let absorb = medium.and_then(|m| m.attenuation);
        let Some(x) = usize::try_from(next)
            .ok()
            .and_then(|k| self.surfaces.get(k))
        else {
            return if absorb.is_some() {
                DVec3::ZERO
            } else {
                self.background
            };
        };
        let k = next as usize;
        let fade = absorb.map_or(1.0, |d| (1.0 - (x.s - from).abs() / d).max(0.0));
        if fade == 0.0 {
            return DVec3::ZERO;
        }
        let d = dir as f64;
        let entering = d * Self::normal(x) < 0.0;
        let mat = x.material;
        let mut color = self.ambient * mat.kd * mat.color;
        for light in &self.lights {
            // The shading normal faces the incoming ray, that is points to
            // -dir; the light is lit only from that side (cos a = 1, and the
            // mirrored ray, also -dir, points right at it: cos b = 1).
            if (light.s - x.s) * -d <= 0.0 {
                continue;
            }
            let vis = self.visibility(k, light);
            color += vis * light.intensity * (mat.kd * mat.color + mat.ks);
        }
        if mat.kd < 1.0 && generation < self.max_depth {
            let share = 1.0 - mat.kd;
            let (r, refracts) = match mat.ior {
                None => (1.0, false),
                Some(inside) => {
                    let outside = ior(x.outside);
                    let m = if entering {
                        inside / outside
                    } else {
                        outside / inside
                    };
                    (((1.0 - m) / (1.0 + m)).powi(2), true)
                }
            };
            let w_r = weight * share * r;
            if w_r >= self.cutoff {
                color += share * r * self.trace(next - dir, x.s, -dir, medium, generation + 1, w_r);
            }
            let w_t = weight * share * (1.0 - r);
            if refracts && w_t >= self.cutoff {
                let into = if entering { Some(mat) } else { x.outside };
                color +=
                    share * (1.0 - r) * self.trace(next + dir, x.s, dir, into, generation + 1, w_t);
            }
        }
        color * fade
    }
}

/// Concentric balls of radii `radii` (outermost first) around a centre at
/// distance `eye_distance` in front of the eye: ball `i` has material
/// `materials[i]` and the ball around it (or air) in front of it. Returns
/// the surfaces the line through the centre crosses.
pub fn concentric(eye_distance: f64, radii: &[f64], materials: &[Mat]) -> Vec<Surface> {
    let mut out = Vec::new();
    for (i, (&r, &m)) in radii.iter().zip(materials).enumerate() {
        let outside = i.checked_sub(1).map(|j| materials[j]);
        out.push(Surface {
            s: eye_distance - r,
            material: m,
            outside,
            faces_eye: true,
        });
        out.push(Surface {
            s: eye_distance + r,
            material: m,
            outside,
            faces_eye: false,
        });
    }
    out.sort_by(|a, b| a.s.total_cmp(&b.s));
    out
}
