//! Seeded, portable random streams: one independent PCG-64 stream per flight and purpose.

use rand::SeedableRng;
use rand_pcg::Pcg64;

/// What a random stream is used for; each purpose gets an independent stream so that,
/// e.g., changing the manoeuvre schedule leaves the sensor noise untouched.
#[derive(Clone, Copy)]
pub(crate) enum Stream {
    Conditions = 1,
    Schedule = 2,
    Turbulence = 3,
    Sensors = 4,
    Terrain = 5,
    Durations = 6,
}

/// SplitMix64 finaliser (Steele, Lea & Flood 2014), used to decorrelate seeds.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream for `purpose` of flight `index` of data set `seed`.
pub(crate) fn stream(seed: u64, index: usize, purpose: Stream) -> Pcg64 {
    let s = splitmix(splitmix(splitmix(seed) ^ index as u64) ^ purpose as u64);
    Pcg64::seed_from_u64(s)
}
