//! OBJ bytes to a validated mesh (or an error naming the file and line),
//! never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    vitrum_fuzz::mesh(Path::new("fuzz.obj"), data);
});
