//! `vitrum merge`'s inputs: the `vitrum-part` chunk's text, and whole PNG
//! files holding one, read and merged or refused, never a panic and never
//! an allocation the record alone asks for. The first byte picks: odd, the
//! bytes are a PNG file; even, lines of chunk text, one part each, merged.
#![no_main]

use std::path::{Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use vitrum::tiles::{Part, merge, read_part_bytes};

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    if pick & 1 == 1 {
        match read_part_bytes(Path::new("part.png"), bytes) {
            Ok((part, image)) => {
                assert_eq!(
                    (image.width, image.height),
                    (part.region.width, part.region.height)
                );
                assert!(part.region.fits(part.width, part.height));
            }
            Err(e) => vitrum_fuzz::one_line(&e.to_string()),
        }
        return;
    }
    let text = String::from_utf8_lossy(bytes);
    let mut parts = Vec::new();
    let mut pixels = 0u64;
    for (k, line) in text.lines().enumerate() {
        match Part::parse_checked(line) {
            Ok(part) => {
                assert!(part.region.fits(part.width, part.height));
                assert_eq!(Part::parse_checked(&part.to_text()).as_ref(), Ok(&part));
                pixels += part.region.pixels();
                parts.push((PathBuf::from(format!("part{k}.png")), part));
            }
            Err(e) => vitrum_fuzz::one_line(&e),
        }
    }
    // The parts' own pixels are allocated here; the merge may refuse
    // before allocating the whole image, whatever size it records.
    if pixels > 1 << 16 {
        return;
    }
    let parts: Vec<_> = parts
        .into_iter()
        .map(|(file, part)| {
            let (w, h) = (part.region.width, part.region.height);
            let image = vitrum::Image::from_rgb8(w, h, vec![7; w as usize * h as usize * 3]);
            (file, part, image)
        })
        .collect();
    let whole_pixels = parts
        .first()
        .map_or(0, |(_, p, _)| u64::from(p.width) * u64::from(p.height));
    match merge(&parts) {
        Ok(image) => assert_eq!(
            u64::from(image.width) * u64::from(image.height),
            whole_pixels
        ),
        Err(e) => vitrum_fuzz::one_line(&e.to_string()),
    }
});
