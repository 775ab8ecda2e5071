//! Shared by the fuzz targets: the readers that take a path get the input through a file in a
//! per-process scratch folder, and one configuration naming the columns/fields of the seeds.

use std::path::PathBuf;

/// Writes `bytes` to a scratch file with extension `ext` and returns its path.
pub fn scratch_file(bytes: &[u8], ext: &str) -> PathBuf {
    let base = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    let path = base.join(format!("aerofdi-fuzz-{}.{ext}", std::process::id()));
    std::fs::write(&path, bytes).expect("the scratch folder is writable");
    path
}

/// A configuration reading sensors `a`, `b` and input `c` (CSV/Parquet columns; ULog topic
/// `t`, DataFlash message `T`: see the seed generator `make_seeds.py`).
pub fn config(sources: [&str; 3]) -> aerofdi::Config {
    let text = format!(
        r#"
[data]
time_column = "time_s"
sample_time = 0.1
use_when = "c > -1e9"

[[sensors]]
name = "a"
source = "{}"
max_fault = 1

[[sensors]]
name = "b"
source = "{}"

[[inputs]]
name = "c"
source = "{}"
"#,
        sources[0], sources[1], sources[2]
    );
    aerofdi::Config::parse(&text, "fuzz.toml".as_ref()).expect("the fuzz configuration is valid")
}

/// Lets the library's own guards work: aerofdi wraps the third-party decoders it feeds untrusted
/// bytes (the parquet crate, px4-ulog) in `catch_unwind` and turns a panic inside them into the
/// file's error, but libFuzzer's panic hook aborts before any `catch_unwind` runs. This installs a
/// hook that only prints the panic's message and place (symbolising a backtrace for every caught
/// panic grows the process by hundreds of MB and ends in libFuzzer's memory limit); a panic the
/// library does not catch still unwinds into `fuzz_target!`, which aborts, so it is still found.
pub fn allow_guarded_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| std::panic::set_hook(Box::new(|info| eprintln!("{info}"))));
}
