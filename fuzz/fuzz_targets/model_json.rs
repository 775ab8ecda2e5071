//! The model file loader on arbitrary text: errors, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = aerofdi::ModelFile::from_json(text, "fuzz.json".as_ref());
    }
});
