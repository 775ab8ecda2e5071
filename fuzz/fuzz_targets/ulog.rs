//! The PX4 ULog reader, resampling onto a grid and `inspect` on arbitrary bytes: errors, never
//! a panic, and no grid larger than the signals' span allows.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    aerofdi_fuzz::allow_guarded_panics();
    let path = aerofdi_fuzz::scratch_file(bytes, "ulg");
    let config = aerofdi_fuzz::config(["t.a", "t.b", "t.c"]);
    let _ = aerofdi::data::read_flight(&path, &config);
    let _ = aerofdi::data::inspect::inspect(&path);
});
