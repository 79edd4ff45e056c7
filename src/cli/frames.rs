//! Frames of `vitrum render`: `--turntable N`, or a scene's `[[keyframes]]`
//! at `--fps`, a chosen `--frames A..B`, written as a numbered sequence
//! (`-o frames/glass_%04d.png`) or one animated `.gif` or `.apng`. The
//! first frame makes the GPU renderer (device, pipelines, buffers); each
//! later frame writes its camera and lights into it
//! (`GpuRenderer::set_frame`). Frames are made, rendered and written one at
//! a time (an animated image is encoded as they come), so memory does not
//! grow with the number of frames.

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::time::Instant;

use vitrum::scene::anim::{self, DEFAULT_FPS, MAX_FRAMES};
use vitrum::{Error, Image, Region, Scene};

use super::common::setting;
use super::render::{Choice, RenderArgs, Target, render_frame};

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

/// How a frame's scene is made from the still's.
#[derive(Clone, Copy)]
pub enum Motion {
    /// Frame `k` of `total`, turned through `arc` degrees.
    Turntable { total: u32, arc: f64 },
    /// The scene's `[[keyframes]]` at time `n / fps`.
    Keyframes,
}

/// The frames a render makes: their numbers and how to make each one's
/// scene (made only when the frame is rendered).
pub struct Plan {
    pub frames: RangeInclusive<u32>,
    pub motion: Motion,
    pub output: Output,
    pub fps: f64,
}

impl Plan {
    /// The scene of frame `n`.
    pub fn scene(&self, scene: &Scene, n: u32) -> Result<Scene, Error> {
        match self.motion {
            Motion::Turntable { total, arc } => Ok(anim::turntable_arc(scene, n, total, arc)),
            Motion::Keyframes => anim::scene_at(scene, f64::from(n) / self.fps)
                .map_err(|e| setting("keyframes", e.to_string())),
        }
    }

    /// How many frames are rendered.
    pub fn count(&self) -> u32 {
        self.frames.end() - self.frames.start() + 1
    }
}

/// Where the `%d` / `%0Nd` patterns sit in a file name: the byte range of
/// each.
fn patterns(name: &str) -> Vec<std::ops::Range<usize>> {
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = name[from..].find('%').map(|i| from + i) {
        let rest = &name[at + 1..];
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        if rest[digits..].starts_with('d') {
            found.push(at..at + digits + 2);
            from = at + digits + 2;
        } else {
            from = at + 1;
        }
    }
    found
}

/// The path of frame `n` for a `%d` / `%0Nd` pattern in the file name,
/// `None` when the name has no such pattern.
pub fn frame_path(pattern: &Path, n: u32) -> Option<PathBuf> {
    let name = pattern.file_name()?.to_str()?;
    let at = patterns(name).into_iter().next()?;
    let width: usize = name[at.start + 1..at.end - 1].parse().unwrap_or(0);
    let file = format!("{}{n:0width$}{}", &name[..at.start], &name[at.end..]);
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
    if let Some(name) = out.file_name().and_then(|n| n.to_str())
        && patterns(name).len() > 1
    {
        return Err(setting(
            "--output",
            format!(
                "{}: the file name has {} frame patterns (%d, %0Nd); a sequence takes one",
                out.display(),
                patterns(name).len()
            ),
        ));
    }
    let keyed = scene.animation.as_ref();
    if a.turntable.is_none() && keyed.is_none() {
        for (flag, given) in [
            ("--frames", a.frames.is_some()),
            ("--fps", a.fps.is_some()),
            ("--arc", a.arc.is_some()),
        ] {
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
    let (last, motion) = match (a.turntable, keyed) {
        (Some(n), _) if !(1..=MAX_FRAMES).contains(&n) => {
            return Err(setting(
                "--turntable",
                format!("must be in 1..={MAX_FRAMES} frames, got {n}"),
            ));
        }
        (Some(n), _) => {
            let arc = a.arc.unwrap_or(360.0);
            if !(arc > 0.0 && arc <= 360.0) {
                return Err(setting(
                    "--arc",
                    format!("must be in (0, 360] degrees, got {arc}"),
                ));
            }
            (n - 1, Motion::Turntable { total: n, arc })
        }
        (None, Some(k)) => {
            if a.arc.is_some() {
                return Err(setting(
                    "--arc",
                    "applies to --turntable N, not to a scene's [[keyframes]]".into(),
                ));
            }
            // The scene's own fps was checked against the cap at load, by
            // the key; only --fps can pass it here.
            let count = anim::frame_count(k.duration(), fps).ok_or_else(|| {
                setting(
                    "--fps",
                    format!(
                        "at {fps} fps the keyframes (the last at {} s) make more than \
                         {MAX_FRAMES} frames, the most an animation may have",
                        k.duration()
                    ),
                )
            })?;
            (count - 1, Motion::Keyframes)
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
    Ok(Some(Plan {
        frames: first..=end,
        motion,
        output,
        fps,
    }))
}

/// Renders the planned frames one at a time, writing each as it is done
/// (or encoding it into the animated image), and reports the first
/// frame's time and the steady state.
pub fn run(
    a: &RenderArgs,
    scene: &Scene,
    region: Option<Region>,
    plan: Plan,
    choice: &Choice,
) -> Result<(), Error> {
    let count = plan.count();
    // Seconds of the first frame, and the sum over the others.
    let (mut first, mut rest) = (0.0, 0.0);
    // The GPU renderer of the first frame serves the others.
    let mut kept = None;
    let mut render = |n: u32, path: &Path, write: bool| -> Result<Image, Error> {
        let start = Instant::now();
        let frame = plan.scene(scene, n)?;
        let target = Target {
            path,
            write,
            frame: Some(n),
        };
        let render = render_frame(a, &frame, region, target, choice, false, Some(&mut kept))?;
        let seconds = start.elapsed().as_secs_f64();
        if n == *plan.frames.start() {
            first = seconds;
        } else {
            rest += seconds;
        }
        Ok(render.image)
    };
    match &plan.output {
        Output::Files(p) => {
            for n in plan.frames.clone() {
                let path = frame_path(p, n).unwrap_or_else(|| p.clone());
                render(n, &path, true)?;
            }
        }
        Output::Animated(path, kind) => {
            let r = &scene.render;
            let frames = plan.frames.clone().map(|n| render(n, path, false));
            write_animated(path, *kind, (r.width, r.height), count, frames, plan.fps)?;
            outln!("{}: {count} frames at {} fps", path.display(), plan.fps)?;
        }
    }
    let steady = if count > 1 {
        format!(", then {:.3} s per frame", rest / f64::from(count - 1))
    } else {
        String::new()
    };
    note!("{count} frame(s): the first {first:.3} s (set-up included){steady}");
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

/// Writes `count` frames of `size` into one looping animated image,
/// atomically, encoding each as `frames` yields it (none is kept). The
/// first error, the encoder's or a frame's, ends the file and is returned.
fn write_animated(
    path: &Path,
    kind: Animated,
    (w, h): (u32, u32),
    count: u32,
    frames: impl Iterator<Item = Result<Image, Error>>,
    fps: f64,
) -> Result<(), Error> {
    // A frame's own error (a render that failed) is returned as itself, not
    // as a failure to write the file.
    let mut failed = None;
    let mut frames = frames.map_while(|f| match f {
        Ok(image) => Some(image),
        Err(e) => {
            failed = Some(e);
            None
        }
    });
    let written = vitrum::io::write_atomically(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        let mut out = std::io::BufWriter::new(file);
        let mut encoded = 0;
        match kind {
            Animated::Apng => {
                let mut e = png::Encoder::new(&mut out, w, h);
                e.set_color(png::ColorType::Rgb);
                e.set_depth(png::BitDepth::Eight);
                e.set_animated(count, 0).map_err(|e| e.to_string())?;
                let (num, den) = apng_delay(fps);
                e.set_frame_delay(num, den).map_err(|e| e.to_string())?;
                let mut writer = e.write_header().map_err(|e| e.to_string())?;
                for f in frames.by_ref() {
                    writer
                        .write_image_data(&f.rgb8)
                        .map_err(|e| e.to_string())?;
                    encoded += 1;
                }
                if encoded < count {
                    return Err("a frame failed".into());
                }
                writer.finish().map_err(|e| e.to_string())?;
            }
            Animated::Gif => {
                use image::codecs::gif::{GifEncoder, Repeat};
                let mut e = GifEncoder::new_with_speed(&mut out, 10);
                e.set_repeat(Repeat::Infinite).map_err(|e| e.to_string())?;
                let delay = image::Delay::from_numer_denom_ms(1000, fps.round().max(1.0) as u32);
                for f in frames.by_ref() {
                    let rgba = image::RgbaImage::from_fn(w, h, |x, y| {
                        let i = (y as usize * w as usize + x as usize) * 3;
                        image::Rgba([f.rgb8[i], f.rgb8[i + 1], f.rgb8[i + 2], 255])
                    });
                    e.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                        .map_err(|e| e.to_string())?;
                    encoded += 1;
                }
                if encoded < count {
                    return Err("a frame failed".into());
                }
            }
        }
        use std::io::Write;
        out.flush().map_err(|e| e.to_string())?;
        out.get_ref().sync_all().map_err(|e| e.to_string())
    });
    drop(frames);
    match failed {
        Some(e) => Err(e),
        None => written,
    }
}
