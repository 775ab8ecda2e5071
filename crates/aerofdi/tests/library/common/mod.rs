//! Helpers shared by the integration tests: locating `../shared` and building synthetic flights.
#![allow(dead_code)] // each test binary uses a different subset of the helpers

use std::path::{Path, PathBuf};

/// `../shared/<sub>` beside the repository (or `$AEROFDI_SHARED/<sub>`). `None`, with the reason
/// printed, when it is absent; a test failure when it is absent and `CI=true`.
pub fn shared(sub: &str) -> Option<PathBuf> {
    let base = match std::env::var_os("AEROFDI_SHARED") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    let dir = base.join(sub);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "CI=true and the shared data folder {} is absent",
            dir.display()
        );
    }
    eprintln!(
        "skipping: the shared data folder {} is absent",
        dir.display()
    );
    None
}

/// The two Citation flights, (2018, 2019).
pub fn citation() -> Option<(PathBuf, PathBuf)> {
    let dir = shared("data/citation")?;
    Some((
        dir.join("citation_2018-03-12.csv"),
        dir.join("citation_2019-03-12_am.csv"),
    ))
}

/// The repository's `examples/citation.toml`.
pub fn citation_config() -> aerofdi::Config {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/citation.toml");
    aerofdi::Config::read(&path).expect("examples/citation.toml is valid")
}

/// A deterministic pseudo-random stream in [-0.5, 0.5).
pub struct Noise(u64);

impl Noise {
    pub fn new(seed: u64) -> Self {
        Noise(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1)
    }

    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// A synthetic flight at 10 Hz, every row used: `row(noise)` gives one sample's sensors and inputs.
pub fn synthetic_flight(
    name: &str,
    rows: usize,
    seed: u64,
    mut row: impl FnMut(&mut Noise) -> (Vec<f64>, Vec<f64>),
) -> aerofdi::Flight {
    let mut noise = Noise::new(seed);
    let (mut x, mut u) = (Vec::new(), Vec::new());
    let (mut n_x, mut n_u) = (0, 0);
    for _ in 0..rows {
        let (xs, us) = row(&mut noise);
        (n_x, n_u) = (xs.len(), us.len());
        x.extend(xs);
        u.extend(us);
    }
    aerofdi::Flight {
        path: PathBuf::from(format!("{name}-{seed}.csv")),
        time: (0..rows).map(|k| k as f64 * 0.1).collect(),
        x,
        u,
        used: vec![true; rows],
        missing: vec![false; rows],
        n_x,
        n_u,
    }
}
