//! `.hdr` (Radiance) or `.exr` (OpenEXR) bytes to an environment image (or
//! an error naming the file), never a panic. The first byte picks the
//! format: odd `.exr`, even `.hdr`.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let name = Path::new(if pick & 1 == 1 { "env.exr" } else { "env.hdr" });
    match vitrum::scene::EnvImage::from_bytes(name, bytes) {
        Ok(image) => {
            assert_eq!(
                image.texels.len(),
                image.width as usize * image.height as usize
            );
            assert!(
                image
                    .texels
                    .iter()
                    .flatten()
                    .all(|c| c.is_finite() && *c >= 0.0)
            );
        }
        Err(e) => vitrum_fuzz::one_line(&e),
    }
});
