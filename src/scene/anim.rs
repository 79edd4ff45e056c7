//! Animation: a scene's `[[keyframes]]` interpolated in time, and the
//! turntable (docs/scene-format.md, "Animation"). A frame is the scene with
//! its camera and lights set for that moment; nothing else moves, so a
//! renderer's pipelines serve every frame.

use glam::DVec3;

use super::reader::{Node, Table};
use super::{Camera, Light, Orbit, Scene, SceneError};

/// How values between keyframes are made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines between keys.
    #[default]
    Linear,
    /// A cubic Hermite curve through the keys, with Catmull-Rom tangents
    /// for uneven times, `(v[i+1] - v[i-1]) / (t[i+1] - t[i-1])`, and
    /// one-sided tangents at the ends; it passes through every key and
    /// reproduces a straight line exactly.
    CatmullRom,
}

impl Interpolation {
    pub const NAMES: [&'static str; 2] = ["linear", "catmull-rom"];

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "linear" => Some(Self::Linear),
            "catmull-rom" => Some(Self::CatmullRom),
            _ => None,
        }
    }
}

/// A light's values at one key; absent ones are not keyed there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightKey {
    pub position: Option<DVec3>,
    pub intensity: Option<DVec3>,
}

/// One `[[keyframes]]` entry: a time and the values it sets. A value a key
/// leaves out is interpolated between the keys that give it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Keyframe {
    pub time: f64,
    pub look_at: Option<DVec3>,
    pub eye: Option<DVec3>,
    pub radius: Option<f64>,
    pub azimuth: Option<f64>,
    pub elevation: Option<f64>,
    pub fov: Option<f64>,
    /// By the scene's light order; shorter than the scene's list is fine.
    pub lights: Vec<LightKey>,
}

/// A scene's animation: keyframes in increasing time, how to interpolate
/// them, and the frame rate frames are numbered at.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    pub interpolation: Interpolation,
    pub fps: f64,
    pub keyframes: Vec<Keyframe>,
}

/// Frames per second when the scene does not say.
pub const DEFAULT_FPS: f64 = 24.0;

/// Most frames an animation may have (a turntable's N, or a keyframed
/// scene's frames up to its last key): 1,000,000 frames is over 11 hours at
/// 24 fps. Frames are made one at a time, so memory does not grow with the
/// count; the cap keeps a mistyped count from queueing years of work.
pub const MAX_FRAMES: u32 = 1_000_000;

/// How many frames an animation of `duration` seconds has at `fps`: frame
/// `n` shows time `n / fps`, the last one the first at or past the end.
/// `None` past [`MAX_FRAMES`].
pub fn frame_count(duration: f64, fps: f64) -> Option<u32> {
    let last = (duration * fps - 1e-9).ceil().max(0.0);
    (last.is_finite() && last < f64::from(MAX_FRAMES)).then(|| last as u32 + 1)
}

/// Values of one channel at the keys that give it: `(time, value)`.
fn value_at<T>(keys: &[(f64, T)], t: f64, how: Interpolation) -> Option<T>
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let (first, last) = (keys.first()?, keys.last()?);
    if keys.len() == 1 || t <= first.0 {
        return Some(first.1);
    }
    if t >= last.0 {
        return Some(last.1);
    }
    // The segment [i, i + 1] holding t.
    let i = keys.partition_point(|k| k.0 <= t) - 1;
    let (t0, v0) = keys[i];
    let (t1, v1) = keys[i + 1];
    let h = t1 - t0;
    let u = (t - t0) / h;
    match how {
        Interpolation::Linear => Some(v0 + (v1 - v0) * u),
        Interpolation::CatmullRom => {
            let tangent = |k: usize| -> T {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(keys.len() - 1));
                (keys[b].1 - keys[a].1) * (1.0 / (keys[b].0 - keys[a].0))
            };
            let (m0, m1) = (tangent(i), tangent(i + 1));
            let (u2, u3) = (u * u, u * u * u);
            let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
            let h10 = u3 - 2.0 * u2 + u;
            let h01 = -2.0 * u3 + 3.0 * u2;
            let h11 = u3 - u2;
            Some(v0 * h00 + m0 * (h10 * h) + v1 * h01 + m1 * (h11 * h))
        }
    }
}

impl Animation {
    /// The keys of one channel.
    fn channel<T: Copy>(&self, get: impl Fn(&Keyframe) -> Option<T>) -> Vec<(f64, T)> {
        self.keyframes
            .iter()
            .filter_map(|k| get(k).map(|v| (k.time, v)))
            .collect()
    }

    fn scalar(&self, t: f64, base: f64, get: impl Fn(&Keyframe) -> Option<f64>) -> f64 {
        value_at(&self.channel(get), t, self.interpolation).unwrap_or(base)
    }

    fn vector(&self, t: f64, base: DVec3, get: impl Fn(&Keyframe) -> Option<DVec3>) -> DVec3 {
        value_at(&self.channel(get), t, self.interpolation).unwrap_or(base)
    }

    /// The time of the last key: an animation's natural length.
    pub fn duration(&self) -> f64 {
        self.keyframes.last().map_or(0.0, |k| k.time)
    }
}

/// Why a frame cannot be made.
#[derive(Debug, thiserror::Error)]
#[error("frame at time {time} s: {message}")]
pub struct FrameError {
    pub time: f64,
    pub message: String,
}

/// The camera at time `t` of animation `a` over the scene's camera `c`.
fn camera_at(a: &Animation, c: &Camera, t: f64) -> Result<Camera, &'static str> {
    let fov = a.scalar(t, c.fov, |k| k.fov);
    let look_at = a.vector(t, c.look_at, |k| k.look_at);
    let mut camera = match c.orbit {
        Some(o) => {
            let orbit = Orbit {
                radius: a.scalar(t, o.radius, |k| k.radius),
                azimuth: a.scalar(t, o.azimuth, |k| k.azimuth),
                elevation: a.scalar(t, o.elevation, |k| k.elevation),
            };
            if orbit.radius.is_nan() || orbit.radius <= 0.0 || orbit.elevation.abs() >= 90.0 {
                return Err("the interpolated orbit needs radius > 0 and |elevation| < 90");
            }
            Camera::orbit(look_at, orbit, fov)
        }
        None => {
            let eye = a.vector(t, c.eye, |k| k.eye);
            Camera::look_at(eye, look_at, c.up_hint, fov)
        }
    }
    .ok_or("no camera frame can be built (eye at look_at, or looking along up)")?;
    if !(fov > 0.0 && fov < 180.0) {
        return Err("the interpolated fov is outside (0, 180) degrees");
    }
    camera.medium = c.medium;
    Ok(camera)
}

/// The scene at time `t` of its animation (the scene itself if it has
/// none): the camera and the lights interpolated, everything else as is.
pub fn scene_at(scene: &Scene, t: f64) -> Result<Scene, FrameError> {
    let Some(a) = &scene.animation else {
        return Ok(scene.clone());
    };
    let camera = camera_at(a, &scene.camera, t).map_err(|message| FrameError {
        time: t,
        message: message.into(),
    })?;
    let lights: Vec<Light> = scene
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| Light {
            position: a.vector(t, l.position, |k| k.lights.get(i).and_then(|x| x.position)),
            intensity: a
                .vector(t, l.intensity, |k| {
                    k.lights.get(i).and_then(|x| x.intensity)
                })
                .max(DVec3::ZERO),
        })
        .collect();
    let mut s = scene.clone();
    s.camera = camera;
    s.lights = lights;
    Ok(s)
}

/// Frame `k` of an `n`-frame turntable: the camera turned about the
/// vertical through its `look_at` by `360 k / n` degrees (the orbit form's
/// azimuth plus that angle, so frame `k` is the still with that azimuth;
/// a look-at camera's eye and up hint turned with it).
pub fn turntable(scene: &Scene, k: u32, n: u32) -> Scene {
    turntable_arc(scene, k, n, 360.0)
}

/// The angle frame `k` of an `n`-frame turntable through `arc` degrees
/// turns the still by: `360 k / n` for the full circle (its last frame
/// leads back to the first), else an arc centred on the still from
/// `-arc / 2` to `+arc / 2`, both ends included, so every frame stays on
/// the side of the scene its camera looks at.
pub fn turntable_angle(k: u32, n: u32, arc: f64) -> f64 {
    if arc >= 360.0 {
        360.0 * f64::from(k) / f64::from(n)
    } else if n <= 1 {
        0.0
    } else {
        -arc / 2.0 + arc * f64::from(k) / f64::from(n - 1)
    }
}

/// Frame `k` of an `n`-frame turntable through `arc` degrees
/// ([`turntable_angle`]); [`turntable`] is the full circle.
pub fn turntable_arc(scene: &Scene, k: u32, n: u32, arc: f64) -> Scene {
    let angle = turntable_angle(k, n, arc);
    let c = &scene.camera;
    let turned = match c.orbit {
        Some(o) => Camera::orbit(
            c.look_at,
            Orbit {
                azimuth: o.azimuth + angle,
                ..o
            },
            c.fov,
        ),
        None => {
            let r = glam::DMat3::from_rotation_z(angle.to_radians());
            Camera::look_at(
                c.look_at + r * (c.eye - c.look_at),
                c.look_at,
                r * c.up_hint,
                c.fov,
            )
        }
    };
    let mut s = scene.clone();
    // A rotation about the vertical keeps the eye's distance and the angle
    // to up, so the frame can always be built where the still's could.
    if let Some(mut camera) = turned {
        camera.medium = c.medium;
        s.camera = camera;
    }
    s
}

fn vec3(n: &Node) -> Result<DVec3, SceneError> {
    Ok(DVec3::from_array(n.f64s::<3>()?))
}

/// Reads `[animation]` and `[[keyframes]]` (none: `None`), checked against
/// the scene's camera form and light count.
pub(crate) fn read(
    root: &Table,
    camera: &Camera,
    lights: usize,
) -> Result<Option<Animation>, SceneError> {
    let settings = root.get("animation").map(|n| n.table()).transpose()?;
    let mut interpolation = Interpolation::default();
    let mut fps = DEFAULT_FPS;
    if let Some(t) = &settings {
        if let Some(n) = t.get("interpolation") {
            let name = n.str()?;
            interpolation = Interpolation::parse(name).ok_or_else(|| {
                n.error(format!(
                    "unknown interpolation \"{name}\" (known: {})",
                    Interpolation::NAMES.join(", ")
                ))
            })?;
        }
        if let Some(n) = t.get("fps") {
            fps = n.f64()?;
            if !(fps > 0.0 && fps <= 1000.0) {
                return Err(n.error("fps must be in (0, 1000]"));
            }
        }
        t.finish()?;
    }
    let Some(list) = root.get("keyframes") else {
        if let Some(t) = &settings {
            return Err(t.loc.error("[animation] needs [[keyframes]] to animate"));
        }
        return Ok(None);
    };
    let orbit = camera.orbit.is_some();
    let mut keyframes: Vec<Keyframe> = Vec::new();
    let mut locs = Vec::new();
    for item in list.array()? {
        let t = item.table()?;
        let time_node = t.require("time")?;
        let time = time_node.f64()?;
        if !(time >= 0.0 && time.is_finite()) {
            return Err(time_node.error("time must be a finite number >= 0 seconds"));
        }
        if frame_count(time, fps).is_none() {
            return Err(time_node.error(format!(
                "at {fps} fps, time {time} s is past frame {MAX_FRAMES}: an animation has at \
                 most {MAX_FRAMES} frames (a shorter time, or a lower [animation] fps)"
            )));
        }
        if let Some(prev) = keyframes.last()
            && time <= prev.time
        {
            return Err(time_node.error(format!(
                "keyframe times must increase: {time} follows {}",
                prev.time
            )));
        }
        let number = |key: &str| t.get(key).map(|n| n.f64()).transpose();
        let mut k = Keyframe {
            time,
            look_at: t.get("look_at").map(|n| vec3(&n)).transpose()?,
            eye: t.get("eye").map(|n| vec3(&n)).transpose()?,
            radius: number("radius")?,
            azimuth: number("azimuth")?,
            elevation: number("elevation")?,
            fov: number("fov")?,
            lights: Vec::new(),
        };
        let form_error = |key: &str, msg: &str| -> SceneError {
            t.get(key).expect("present").error(msg.to_string())
        };
        if orbit && k.eye.is_some() {
            return Err(form_error(
                "eye",
                "the camera has the orbit form: key radius, azimuth and elevation, not eye",
            ));
        }
        if !orbit
            && let Some(key) = ["radius", "azimuth", "elevation"]
                .into_iter()
                .find(|key| t.contains(key))
        {
            return Err(form_error(
                key,
                "the camera has the look-at form: key eye, not radius, azimuth or elevation",
            ));
        }
        if let Some(r) = k.radius
            && r <= 0.0
        {
            return Err(form_error("radius", "radius must be > 0"));
        }
        if let Some(f) = k.fov
            && !(f > 0.0 && f < 180.0)
        {
            return Err(form_error("fov", "fov must be in (0, 180) degrees"));
        }
        if let Some(e) = k.elevation
            && !(e.abs() < 90.0)
        {
            return Err(form_error(
                "elevation",
                "elevation must be in (-90, 90) degrees (as the camera's)",
            ));
        }
        if let Some(n) = t.get("lights") {
            let items = n.array()?;
            if items.len() > lights {
                return Err(n.error(format!(
                    "{} lights keyed, the scene has {lights}",
                    items.len()
                )));
            }
            for item in items {
                let l = item.table()?;
                let intensity = l.get("intensity").map(|n| vec3(&n)).transpose()?;
                if intensity.is_some_and(|i| i.min_element() < 0.0) {
                    return Err(l
                        .get("intensity")
                        .expect("present")
                        .error("intensity must be >= 0"));
                }
                k.lights.push(LightKey {
                    position: l.get("position").map(|n| vec3(&n)).transpose()?,
                    intensity,
                });
                l.finish()?;
            }
        }
        t.finish()?;
        keyframes.push(k);
        locs.push(t.loc.clone());
    }
    if keyframes.is_empty() {
        return Err(list.error("keyframes must not be empty"));
    }
    let animation = Animation {
        interpolation,
        fps,
        keyframes,
    };
    // Each key's camera, as its frame will build it (the eye at look_at, a
    // view along up): refused here, by the key, rather than at its frame.
    for (k, loc) in animation.keyframes.iter().zip(locs) {
        camera_at(&animation, camera, k.time).map_err(|m| loc.error(m))?;
    }
    Ok(Some(animation))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(v: &[(f64, f64)]) -> Vec<(f64, f64)> {
        v.to_vec()
    }

    #[test]
    fn linear_hits_the_keys_and_the_lines_between() {
        let k = keys(&[(0.0, 1.0), (2.0, 5.0), (3.0, 2.0)]);
        let at = |t| value_at(&k, t, Interpolation::Linear).unwrap();
        assert_eq!(at(0.0), 1.0);
        assert_eq!(at(2.0), 5.0);
        assert_eq!(at(3.0), 2.0);
        assert_eq!(at(1.0), 3.0);
        assert_eq!(at(2.5), 3.5);
        assert_eq!(at(-1.0), 1.0, "held before the first key");
        assert_eq!(at(9.0), 2.0, "held after the last key");
    }

    #[test]
    fn catmull_rom_passes_the_keys_and_keeps_a_straight_line_straight() {
        let k = keys(&[(0.0, 1.0), (1.0, 4.0), (3.0, 0.0), (4.0, 2.0)]);
        for &(t, v) in &k {
            let got = value_at(&k, t, Interpolation::CatmullRom).unwrap();
            assert!((got - v).abs() < 1e-12, "{t}: {got}");
        }
        // Points on v = 2t + 1 at uneven times: every tangent is 2.
        let line = keys(&[(0.0, 1.0), (0.5, 2.0), (2.0, 5.0), (5.0, 11.0)]);
        for i in 0..=50 {
            let t = f64::from(i) * 0.1;
            let got = value_at(&line, t, Interpolation::CatmullRom).unwrap();
            assert!((got - (2.0 * t + 1.0)).abs() < 1e-12, "{t}: {got}");
        }
        // Between keys it is not the straight line when the data curve.
        let mid = value_at(&k, 2.0, Interpolation::CatmullRom).unwrap();
        assert!((mid - 2.0).abs() > 1e-3, "{mid}");
    }
}
