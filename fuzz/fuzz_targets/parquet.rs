//! The Parquet flight reader and `inspect` on arbitrary bytes: errors, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    aerofdi_fuzz::allow_guarded_panics();
    let path = aerofdi_fuzz::scratch_file(bytes, "parquet");
    let config = aerofdi_fuzz::config(["a", "b", "c"]);
    let _ = aerofdi::data::read_flight(&path, &config);
    let _ = aerofdi::data::inspect::inspect(&path);
});
