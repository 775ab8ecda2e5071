//! The committed C header is what cbindgen makes of `src/lib.rs` now. After changing the ABI,
//! `AEROFDI_UPDATE_HEADER=1 cargo test -p aerofdi-ffi --test ffi header` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml"))
        .expect("cbindgen.toml is a valid configuration");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads src/lib.rs")
        .write(&mut generated);
    let path = dir.join("include/aerofdi.h");
    if std::env::var_os("AEROFDI_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("include/aerofdi.h is writable");
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is not what cbindgen makes of src/lib.rs: run `AEROFDI_UPDATE_HEADER=1 cargo test \
         -p aerofdi-ffi --test ffi header` and commit it. Generated:\n{}",
        path.display(),
        String::from_utf8_lossy(&generated)
    );
}
