//! The glTF camera and point lights as vitrum's (docs/model.md §10.4,
//! §10.6).

use glam::{DMat3, DMat4, DVec3};

use super::{Asset, GLTF_WIDTH, Notes, listed, wide};
use crate::scene::load::{MAX_LIGHTS, MAX_SIZE};
use crate::scene::{Camera, Light, SceneError};

/// A node's camera: its index and, for a perspective one, its `yfov` and
/// `aspectRatio`.
type Lens = (usize, Option<(f32, Option<f32>)>);

fn lens(node: &::gltf::Node<'_>) -> Option<Lens> {
    use ::gltf::camera::Projection;
    let c = node.camera()?;
    let p = match c.projection() {
        Projection::Perspective(p) => Some((p.yfov(), p.aspect_ratio())),
        Projection::Orthographic(_) => None,
    };
    Some((c.index(), p))
}

/// Where the camera of a file without one looks from (docs/model.md
/// §10.4): degrees about +z from +x, and above the horizon.
pub const FRAMING_AZIMUTH: f64 = -60.0;
pub const FRAMING_ELEVATION: f64 = 25.0;

/// The camera: the one named, else the first perspective camera in node
/// order, else one framing the box from the front (docs/model.md §10.4),
/// with its aspect ratio when the file gives one.
pub(super) fn camera(
    a: &Asset,
    nodes: &[(usize, DMat4)],
    want: Option<&str>,
    box_: (DVec3, DVec3),
    notes: &mut Notes,
) -> Result<(Camera, Option<f64>), SceneError> {
    let labels: Vec<String> = a
        .doc
        .cameras()
        .map(|c| {
            c.name()
                .map_or(format!("cameras[{}]", c.index()), str::to_string)
        })
        .collect();
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    let chosen = match want {
        Some(w) => {
            let Some(c) = labels.iter().position(|l| l == w) else {
                let known = if labels.is_empty() {
                    "the file has no cameras".to_string()
                } else {
                    format!("its cameras are {}", listed(&labels))
                };
                let hint =
                    crate::scene::suggest::did_you_mean(w, labels.iter().map(String::as_str));
                return Err(a.error("", format!("no camera \"{w}\": {known}{hint}")));
            };
            let at = format!("cameras[{c}]");
            let (i, m, l) = nodes
                .iter()
                .find_map(|&(i, m)| lens(&all[i]).filter(|l| l.0 == c).map(|l| (i, m, l)))
                .ok_or_else(|| {
                    a.error(
                        &at,
                        format!("camera \"{w}\" is not placed by any node of the scene"),
                    )
                })?;
            let p = l.1.ok_or_else(|| {
                a.error(
                    &at,
                    format!(
                        "camera \"{w}\" is orthographic: vitrum's camera is a pinhole (perspective)"
                    ),
                )
            })?;
            Some((i, m, c, p))
        }
        None => {
            let mut first = None;
            for &(i, m) in nodes {
                match lens(&all[i]) {
                    Some((c, Some(p))) => {
                        first = Some((i, m, c, p));
                        break;
                    }
                    Some((_, None)) => notes.feature(
                        "orthographic",
                        &format!("nodes[{i}]"),
                        "orthographic cameras are not supported: skipped",
                    ),
                    None => {}
                }
            }
            first
        }
    };
    let (lo, hi) = box_;
    let centre = (lo + hi) / 2.0;
    let Some((i, m, c, (yfov, aspect))) = chosen else {
        // Framing the box's bounding sphere in a vertical field of 40 degrees.
        let fov: f64 = 40.0;
        let radius = ((hi - lo).length() / 2.0).max(f64::MIN_POSITIVE.sqrt());
        let distance = radius / (fov / 2.0).to_radians().sin();
        // A three-quarter view from the front-right and above, as a viewer
        // opens a model: azimuth -60 degrees about +z from +x (the front is
        // -y), elevation 25 degrees.
        let (az, el) = (FRAMING_AZIMUTH.to_radians(), FRAMING_ELEVATION.to_radians());
        let towards_eye = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        let eye = centre + distance * towards_eye;
        notes.line(format!(
            "the file has no perspective camera: one looks at the scene's box from azimuth {FRAMING_AZIMUTH}, elevation {FRAMING_ELEVATION} degrees, fov 40"
        ));
        let cam = Camera::look_at(eye, centre, DVec3::Z, fov)
            .ok_or_else(|| a.error("", "cannot frame the scene's box"))?;
        return Ok((cam, None));
    };
    let at = format!("cameras[{c}].perspective");
    let fov = wide(yfov).to_degrees();
    if !(fov > 0.0 && fov < 180.0) {
        return Err(a.error(
            &format!("{at}.yfov"),
            format!("must be in (0, pi), got {}", wide(yfov)),
        ));
    }
    let aspect = aspect.map(wide);
    if let Some(r) = aspect
        && !(r > 0.0 && r.is_finite())
    {
        return Err(a.error(
            &format!("{at}.aspectRatio"),
            format!("must be > 0, got {r}"),
        ));
    }
    if let Some(r) = aspect {
        let exact = f64::from(GLTF_WIDTH) / r;
        let height = image_height(Some(r));
        if exact.round() != f64::from(height) {
            let name = labels
                .get(c)
                .map_or(String::new(), |l| format!(" (\"{l}\")"));
            notes.line(format!(
                "{at}.aspectRatio{name} is {r}: an image {GLTF_WIDTH} pixels wide would be {exact:.0} high; \
                 it is rendered {GLTF_WIDTH}x{height} (heights are 1..={MAX_SIZE}), its aspect ratio {:.4}, \
                 not the camera's (--width and --height choose another size)",
                f64::from(GLTF_WIDTH) / f64::from(height)
            ));
        }
    }
    // The camera looks along its local -z with +y up (glTF 2.0, 3.10.1).
    let eye = m.transform_point3(DVec3::ZERO);
    let m3 = DMat3::from_mat4(m);
    let bad = || {
        a.error(
            &format!("nodes[{i}]"),
            "the camera node's transform leaves no view direction and up",
        )
    };
    let forward = m3.mul_vec3(DVec3::NEG_Z).try_normalize().ok_or_else(bad)?;
    let up = m3.mul_vec3(DVec3::Y);
    let reach = (centre - eye).length();
    let reach = if reach > 0.0 && reach.is_finite() {
        reach
    } else {
        1.0
    };
    let cam = Camera::look_at(eye, eye + reach * forward, up, fov).ok_or_else(bad)?;
    Ok((cam, aspect))
}

/// The image height for a camera's aspect ratio at [`GLTF_WIDTH`] pixels
/// wide, within 1..=[`MAX_SIZE`] (a camera whose ratio needs more is
/// warned about in [`camera`]); 3:4 of the width without one.
pub(super) fn image_height(aspect: Option<f64>) -> u32 {
    match aspect {
        Some(r) => (f64::from(GLTF_WIDTH) / r)
            .round()
            .clamp(1.0, f64::from(MAX_SIZE)) as u32,
        None => GLTF_WIDTH * 3 / 4,
    }
}

/// KHR_lights_punctual point lights (docs/model.md §10.6): intensity
/// `color * I / (pi d^2)`, `d` the distance to the centre of the scene's box.
pub(super) fn lights(
    a: &Asset,
    nodes: &[(usize, DMat4)],
    centre: DVec3,
    notes: &mut Notes,
) -> Result<Vec<Light>, SceneError> {
    use ::gltf::khr_lights_punctual::Kind;
    let all: Vec<::gltf::Node<'_>> = a.doc.nodes().collect();
    let mut out = Vec::new();
    for &(i, m) in nodes {
        let Some(l) = all[i].light() else {
            continue;
        };
        let label = match l.name() {
            Some(n) => format!("light \"{n}\" (KHR_lights_punctual lights[{}])", l.index()),
            None => format!("KHR_lights_punctual lights[{}]", l.index()),
        };
        let kind = match l.kind() {
            Kind::Point => None,
            Kind::Spot { .. } => Some("spot"),
            Kind::Directional => Some("directional"),
        };
        if let Some(k) = kind {
            notes.line(format!(
                "{label} is a {k} light: only point lights are supported, skipped"
            ));
            continue;
        }
        let at = format!("extensions.KHR_lights_punctual.lights[{}]", l.index());
        let color = DVec3::from_array(l.color().map(wide));
        let intensity = wide(l.intensity());
        if !(color.is_finite() && color.min_element() >= 0.0) {
            return Err(a.error(
                &format!("{at}.color"),
                "colour components must be finite and >= 0",
            ));
        }
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(a.error(
                &format!("{at}.intensity"),
                format!("must be >= 0, got {intensity}"),
            ));
        }
        let position = m.transform_point3(DVec3::ZERO);
        let d = (position - centre).length().max(1e-3);
        if out.len() == MAX_LIGHTS {
            return Err(a.error("", format!("at most {MAX_LIGHTS} lights are supported")));
        }
        out.push(Light {
            position,
            intensity: color * intensity / (std::f64::consts::PI * d * d),
        });
    }
    Ok(out)
}
