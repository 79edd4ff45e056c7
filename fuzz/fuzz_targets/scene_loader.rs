//! Scene loading (TOML -> validated `Scene`) never panics, whatever the bytes:
//! it either returns a scene or an error naming what is wrong.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // Texture paths resolve against a folder that holds no images, so a
    // `file =` key exercises the missing-file path without touching the disk.
    match vitrum::Scene::from_toml_str(&text, "/nonexistent-vitrum-fuzz") {
        Ok(scene) => {
            // A scene that loads is internally consistent.
            assert!(scene.render.width >= 1 && scene.render.height >= 1);
            for o in &scene.objects {
                assert!(o.material < scene.materials.len());
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
