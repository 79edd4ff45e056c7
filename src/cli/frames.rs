//! Frames of `vitrum render`: `--turntable N`, or a scene's `[[keyframes]]`
//! at `--fps`, a chosen `--frames A..B`, written as a numbered sequence
//! (`-o frames/glass_%04d.png`) or one animated `.gif` or `.apng`. The
//! first frame makes the GPU renderer (device, pipelines, buffers); each
//! later frame writes its camera and lights into it
//! (`GpuRenderer::set_frame`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use vitrum::anim::{self, DEFAULT_FPS};
use vitrum::{Error, Image, Region, Scene};

use super::render::{RenderArgs, render_frame, setting};

/// Where frames go.
pub enum Output {
    /// One file per frame: the `%d` / `%0Nd` of the path replaced by the
    /// frame's number (or, for a single frame, the path as given).
    Files(PathBuf),
    /// One animated image holding every frame.
    Animated(PathBuf, Animated),
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Animated {
    Gif,
    Apng,
}

/// The frames a render makes.
pub struct Plan {
    /// Frame numbers, each with its scene.
    pub frames: Vec<(u32, Scene)>,
    pub output: Output,
    pub fps: f64,
}

/// The path of frame `n` for a `%d` / `%0Nd` pattern in the file name,
/// `None` when the name has no such pattern.
pub fn frame_path(pattern: &Path, n: u32) -> Option<PathBuf> {
    let name = pattern.file_name()?.to_str()?;
    let at = name.find('%')?;
    let rest = &name[at + 1..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    if !rest[digits.len()..].starts_with('d') {
        return None;
    }
    let width: usize = digits.parse().unwrap_or(0);
    let number = format!("{n:0width$}");
    let file = format!("{}{number}{}", &name[..at], &rest[digits.len() + 1..]);
    Some(pattern.with_file_name(file))
}

fn animated_kind(out: &Path) -> Option<Animated> {
    let ext = out.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "gif" => Some(Animated::Gif),
        "apng" => Some(Animated::Apng),
        _ => None,
    }
}

/// Parses `--frames`: `A..B` (both included) or a single `A`.
fn parse_frames(s: &str) -> Option<(u32, u32)> {
    match s.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
            (a <= b).then_some((a, b))
        }
        None => s.trim().parse().ok().map(|a| (a, a)),
    }
}

/// What the arguments ask for: `None` for a single still image.
pub fn plan(a: &RenderArgs, scene: &Scene, out: &Path) -> Result<Option<Plan>, Error> {
    let animated = animated_kind(out);
    let pattern = frame_path(out, 0).is_some();
    let keyed = scene.animation.as_ref();
    if a.turntable.is_none() && keyed.is_none() {
        for (flag, given) in [("--frames", a.frames.is_some()), ("--fps", a.fps.is_some())] {
            if given {
                return Err(setting(
                    flag,
                    "needs --turntable N or a scene with [[keyframes]]".into(),
                ));
            }
        }
        if animated.is_some() {
            return Err(Error::Output {
                path: out.to_path_buf(),
                message: format!(
                    "unsupported image extension for a still image (use {}, or .exr for \
                     unclamped floats; .gif and .apng hold the frames of --turntable N or of a \
                     scene with [[keyframes]])",
                    vitrum::image::WRITABLE_EXTENSIONS
                ),
            });
        }
        if pattern {
            return Err(setting(
                "--output",
                format!(
                    "{}: a frame pattern or an animated image needs --turntable N or a scene \
                     with [[keyframes]]",
                    out.display()
                ),
            ));
        }
        return Ok(None);
    }
    if a.turntable.is_some() && keyed.is_some() {
        return Err(setting(
            "--turntable",
            "the scene has [[keyframes]]: animate it by them or by --turntable, not both".into(),
        ));
    }
    if a.heatmap.is_some() {
        return Err(setting(
            "--heatmap",
            "cannot be combined with frames (--turntable or [[keyframes]])".into(),
        ));
    }
    if a.preview {
        return Err(setting(
            "--preview",
            "cannot be combined with frames (--turntable or [[keyframes]])".into(),
        ));
    }
    let fps = match a.fps {
        Some(f) if !(f > 0.0 && f <= 1000.0) => {
            return Err(setting("--fps", format!("must be in (0, 1000], got {f}")));
        }
        Some(f) => f,
        None => keyed.map_or(DEFAULT_FPS, |k| k.fps),
    };
    // Every frame the animation has: 0..N-1 for a turntable, frames up to
    // the last key's time for keyframes.
    let last = match (a.turntable, keyed) {
        (Some(0), _) => return Err(setting("--turntable", "must be >= 1 frames".into())),
        (Some(n), _) => n - 1,
        (None, Some(k)) => {
            let frames = (k.duration() * fps - 1e-9).ceil().max(0.0);
            if frames > f64::from(u32::MAX - 1) {
                return Err(setting(
                    "--fps",
                    "makes more frames than can be numbered".into(),
                ));
            }
            frames as u32
        }
        (None, None) => unreachable!("checked above"),
    };
    let (first, end) = match &a.frames {
        Some(f) => {
            let (x, y) = parse_frames(f).ok_or_else(|| {
                setting(
                    "--frames",
                    format!("must be A..B (A <= B, both included) or A, got {f:?}"),
                )
            })?;
            if y > last {
                return Err(setting(
                    "--frames",
                    format!("{f} is past the animation's last frame, {last}"),
                ));
            }
            (x, y)
        }
        // A keyframed scene written to one plain file: its first frame.
        None if keyed.is_some() && !pattern && animated.is_none() => {
            note!(
                "note: rendering frame 0 only; for every frame give -o a %04d pattern or a \
                 .gif/.apng, or choose them with --frames"
            );
            (0, 0)
        }
        None => (0, last),
    };
    let output = match animated {
        Some(kind) => {
            if a.region.is_some() || a.tile.is_some() {
                return Err(setting(
                    "--output",
                    "an animated image cannot hold a part of the frames (--region, --tile): \
                     write a %04d sequence"
                        .into(),
                ));
            }
            Output::Animated(out.to_path_buf(), kind)
        }
        None if !pattern && end > first => {
            return Err(setting(
                "--output",
                format!(
                    "{}: {} frames need a %04d pattern in the file name, or a .gif or .apng",
                    out.display(),
                    end - first + 1
                ),
            ));
        }
        None => Output::Files(out.to_path_buf()),
    };
    let mut frames = Vec::with_capacity((end - first + 1) as usize);
    for n in first..=end {
        let s = match a.turntable {
            Some(total) => anim::turntable(scene, n, total),
            None => anim::scene_at(scene, f64::from(n) / fps)
                .map_err(|e| setting("keyframes", e.to_string()))?,
        };
        frames.push((n, s));
    }
    Ok(Some(Plan {
        frames,
        output,
        fps,
    }))
}

/// Renders the planned frames, writing each as it is done (or all at the
/// end into the animated image), and reports the first frame's time and
/// the steady state.
pub fn run(
    a: &RenderArgs,
    _scene: &Scene,
    region: Option<Region>,
    plan: Plan,
    use_gpu: bool,
) -> Result<(), Error> {
    let mut images: Vec<Image> = Vec::new();
    let mut times = Vec::new();
    let count = plan.frames.len();
    // The GPU renderer of the first frame serves the others.
    let mut kept = None;
    for (n, frame) in &plan.frames {
        let start = Instant::now();
        let (path, write) = match &plan.output {
            Output::Files(p) => (frame_path(p, *n).unwrap_or_else(|| p.clone()), true),
            Output::Animated(p, _) => (p.clone(), false),
        };
        let render = render_frame(
            a,
            frame,
            region,
            &path,
            use_gpu,
            false,
            write,
            Some(&mut kept),
        )?;
        times.push(start.elapsed().as_secs_f64());
        if !write {
            images.push(render.image);
        }
    }
    if let Output::Animated(path, kind) = &plan.output {
        write_animated(path, *kind, &images, plan.fps)?;
        outln!(
            "{}: {} frames at {} fps",
            path.display(),
            images.len(),
            plan.fps
        )?;
    }
    let steady = if times.len() > 1 {
        let rest = &times[1..];
        format!(
            ", then {:.3} s per frame",
            rest.iter().sum::<f64>() / rest.len() as f64
        )
    } else {
        String::new()
    };
    note!(
        "{count} frame(s): the first {:.3} s (set-up included){steady}",
        times[0]
    );
    Ok(())
}

/// The delay of one frame as a fraction of a second for APNG (`num/den`).
fn apng_delay(fps: f64) -> (u16, u16) {
    if fps.fract() == 0.0 && fps <= f64::from(u16::MAX) {
        (1, fps as u16)
    } else {
        (
            (1000.0 / fps).round().clamp(1.0, f64::from(u16::MAX)) as u16,
            1000,
        )
    }
}

/// Writes every frame into one looping animated image, atomically.
fn write_animated(path: &Path, kind: Animated, frames: &[Image], fps: f64) -> Result<(), Error> {
    let first = frames.first().expect("at least one frame");
    let (w, h) = (first.width, first.height);
    vitrum::io::write_atomically(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        let mut out = std::io::BufWriter::new(file);
        match kind {
            Animated::Apng => {
                let mut e = png::Encoder::new(&mut out, w, h);
                e.set_color(png::ColorType::Rgb);
                e.set_depth(png::BitDepth::Eight);
                e.set_animated(frames.len() as u32, 0)
                    .map_err(|e| e.to_string())?;
                let (num, den) = apng_delay(fps);
                e.set_frame_delay(num, den).map_err(|e| e.to_string())?;
                let mut writer = e.write_header().map_err(|e| e.to_string())?;
                for f in frames {
                    writer
                        .write_image_data(&f.rgb8)
                        .map_err(|e| e.to_string())?;
                }
                writer.finish().map_err(|e| e.to_string())?;
            }
            Animated::Gif => {
                use image::codecs::gif::{GifEncoder, Repeat};
                let mut e = GifEncoder::new_with_speed(&mut out, 10);
                e.set_repeat(Repeat::Infinite).map_err(|e| e.to_string())?;
                let delay = image::Delay::from_numer_denom_ms(1000, fps.round().max(1.0) as u32);
                for f in frames {
                    let rgba = image::RgbaImage::from_fn(w, h, |x, y| {
                        let i = (y as usize * w as usize + x as usize) * 3;
                        image::Rgba([f.rgb8[i], f.rgb8[i + 1], f.rgb8[i + 2], 255])
                    });
                    e.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        use std::io::Write;
        out.flush().map_err(|e| e.to_string())?;
        out.get_ref().sync_all().map_err(|e| e.to_string())
    })
}
