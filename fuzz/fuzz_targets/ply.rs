//! PLY bytes (ASCII, binary little- and big-endian) to a validated mesh (or
//! an error naming the file), never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    vitrum_fuzz::mesh(Path::new("fuzz.ply"), data);
});
