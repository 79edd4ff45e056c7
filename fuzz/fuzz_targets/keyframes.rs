//! `[animation]` and `[[keyframes]]` tables after a valid scene: the scene
//! loads or is refused, and every frame of one that loads is made or
//! refused with its time, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// A small valid scene the fuzzed tables are appended to: an orbit camera
/// and two lights, so that light keys have something to move.
const BASE: &str = r#"
[render]
width = 8
height = 6

[camera]
look_at = [0.0, 0.0, 0.0]
radius = 5.0
azimuth = 30.0
elevation = 20.0
fov = 40.0

[[lights]]
position = [4.0, -4.0, 7.0]
intensity = [1.0, 1.0, 1.0]

[[lights]]
position = [-4.0, 2.0, 3.0]
intensity = [0.5, 0.5, 0.5]

[materials.white]
color = [0.8, 0.8, 0.8]

[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "white"
"#;

fuzz_target!(|data: &[u8]| {
    let text = format!("{BASE}\n{}", String::from_utf8_lossy(data));
    let Ok(scene) = vitrum::Scene::from_toml_str(&text, "/nonexistent-vitrum-fuzz") else {
        return;
    };
    let Some(animation) = &scene.animation else {
        return;
    };
    let duration = animation.duration();
    let count = vitrum::scene::anim::frame_count(duration, animation.fps);
    // The first, a middle and the last frame, and times outside the keys.
    let mut times = vec![0.0, duration / 2.0, duration, -1.0, duration + 1.0];
    if let Some(n) = count {
        times.push(f64::from(n - 1) / animation.fps);
    }
    for t in times {
        if let Ok(frame) = vitrum::scene::anim::scene_at(&scene, t) {
            assert!(frame.camera.eye.is_finite());
            assert_eq!(frame.lights.len(), scene.lights.len());
        }
    }
});
