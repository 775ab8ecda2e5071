//! The CSV header and cell parser of the streaming monitor (`data::Header`) on arbitrary
//! bytes: column lookup and numbers, errors, never a panic.
#![no_main]

use std::path::Path;

use aerofdi::data::Header;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(bytes);
    let Ok(header) = reader.headers().map(Header::new) else {
        return;
    };
    let path = Path::new("fuzz.csv");
    let columns: Vec<aerofdi::Result<usize>> = ["time_s", "a", "b", "c"]
        .iter()
        .map(|name| header.find(path, name, "fuzz"))
        .collect();
    let mut record = csv::StringRecord::new();
    while let Ok(true) = reader.read_record(&mut record) {
        for col in columns.iter().flatten() {
            let _ = header.number(path, &record, *col);
        }
    }
});
