//! The ArduPilot DataFlash reader, resampling onto a grid and `inspect` on arbitrary bytes:
//! errors, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(log) = aerofdi::data::dataflash::DataFlash::parse(bytes, "fuzz.bin".as_ref()) {
        for source in ["T.A", "T.B", "T.C", "T[1].A"] {
            let _ = log.series(source);
        }
    }
    let path = aerofdi_fuzz::scratch_file(bytes, "bin");
    let config = aerofdi_fuzz::config(["T.A", "T.B", "T.C"]);
    let _ = aerofdi::data::read_flight(&path, &config);
    let _ = aerofdi::data::inspect::inspect(&path);
});
