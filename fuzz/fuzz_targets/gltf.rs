//! glTF JSON or GLB bytes to a scene (or an error naming the file), never a
//! panic. The first byte picks the name: odd `.glb`, even `.gltf`; external
//! buffers and images resolve in a folder that does not exist.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let name = if pick & 1 == 1 { "x.glb" } else { "x.gltf" };
    let path = Path::new("/nonexistent-vitrum-fuzz").join(name);
    match vitrum::Scene::from_gltf_bytes(&path, bytes.to_vec(), None) {
        Ok(scene) => {
            assert!(scene.render.width >= 1 && scene.render.height >= 1);
            assert!(scene.render.height <= vitrum::scene::MAX_SIZE);
            for o in &scene.objects {
                assert!(o.material < scene.materials.len());
            }
        }
        Err(e) => vitrum_fuzz::one_line(&e.to_string()),
    }
});
