//! The configuration loader on arbitrary text: errors, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = aerofdi::Config::parse(text, "fuzz.toml".as_ref());
    }
});
