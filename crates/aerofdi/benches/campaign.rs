//! The offline campaign's hot loop on the paper's full protocol size: n = 14 sensors, 14 faulty
//! sensors × 50 amplitudes × 4 methods on 75 000 samples, on a synthetic problem that
//! `bench/numpy_baseline.py` generates identically (same splitmix64 stream), so the two can be
//! timed against each other and their FIP totals compared.
//!
//! `cargo bench -p aerofdi --bench campaign` (add `-- --quick` for a shorter run).

use aerofdi::evaluate::{OfflinePoint, Projections, Projector, amplitudes, offline_campaign};
use aerofdi_core::{Frame, ModelView, PreparedModel};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;

const N: usize = 14;
const SAMPLES: usize = 75_000;
const AMPLITUDES: usize = 50;

/// splitmix64, mapped to [-0.5, 0.5) with 53 bits.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// The synthetic problem: W = I − W_x, S_r = B Bᵀ/n + I/2, W_t = L⁻¹ (so W_t S_r W_tᵀ = I),
/// σ_i = 1 + u, r₀ = L z with z = 2u per entry, A_M,i = 4 σ_i √S_r,ii. The model is prepared by
/// the core (no inputs, zero means) and each r₀ loaded into a frame, as `evaluate` does.
struct Problem<'s> {
    projector: Projector<'s>,
    projections: Projections,
    faults: Vec<(usize, Vec<f64>)>,
}

/// The synthetic model's matrices, row-major: W, S_r, W_t, σ, and the factor L of S_r.
struct Matrices {
    w: Vec<f64>,
    s_r: Vec<f64>,
    w_t: Vec<f64>,
    sigma: Vec<f64>,
    l: DMatrix<f64>,
}

fn matrices(u: &mut Stream) -> Matrices {
    let mut w = vec![0.0; N * N];
    for (k, v) in w.iter_mut().enumerate() {
        let x = 0.3 * u.next();
        *v = if k / N == k % N { 1.0 } else { -x };
    }
    let mut b = DMatrix::zeros(N, N);
    for i in 0..N {
        for j in 0..N {
            b[(i, j)] = u.next();
        }
    }
    let s = &b * b.transpose() / N as f64 + DMatrix::identity(N, N) * 0.5;
    let sigma: Vec<f64> = (0..N).map(|_| 1.0 + u.next()).collect();
    // B Bᵀ/n + I/2 is positive definite, so its Cholesky factor exists and is invertible.
    let l = s.clone().cholesky().expect("S_r is positive definite").l();
    let w_t = l.clone().try_inverse().expect("L is invertible");
    let flat = |m: &DMatrix<f64>| (0..N * N).map(|k| m[(k / N, k % N)]).collect::<Vec<_>>();
    Matrices {
        w,
        s_r: flat(&s),
        w_t: flat(&w_t),
        sigma,
        l,
    }
}

fn problem<'s>(u: &mut Stream, m: &Matrices, storage: &'s mut [f64]) -> Problem<'s> {
    let zeros = [0.0; N];
    let view = ModelView {
        n: N,
        m: 0,
        mean_x: &zeros,
        std_x: &m.sigma,
        mean_u: &[],
        std_u: &[],
        w: &m.w,
        wu: &[],
        s_r: &m.s_r,
        w_t: &m.w_t,
    };
    let core = PreparedModel::new(&view, storage).expect("synthetic model is valid");
    let projector = Projector::new(&core);
    let mut projections = projector.projections(SAMPLES);
    let mut frame_buf = vec![0.0; Frame::len(N, 0)];
    let mut frame = Frame::new(N, 0, &mut frame_buf).expect("sizes match");
    let mut z = [0.0; N];
    let mut r0 = [0.0; N];
    for _ in 0..SAMPLES {
        z.iter_mut().for_each(|v| *v = 2.0 * u.next());
        for (i, r) in r0.iter_mut().enumerate() {
            *r = (0..=i).map(|k| m.l[(i, k)] * z[k]).sum();
        }
        core.load_residual(&mut frame, &r0).expect("sizes match");
        projections.push(&projector, &frame).expect("sizes match");
    }
    let faults = (0..N)
        .map(|i| {
            let a_max = 4.0 * m.sigma[i] * m.s_r[i * N + i].sqrt();
            (i, amplitudes(a_max, AMPLITUDES))
        })
        .collect();
    Problem {
        projector,
        projections,
        faults,
    }
}

fn totals(points: &[OfflinePoint]) -> [usize; 4] {
    let mut t = [0; 4];
    for p in points {
        t[p.method.index()] += p.isolated;
    }
    t
}

/// CPU time of this process (user + system) from `/proc/self/stat`, in seconds, assuming the
/// usual Linux clock tick of 1/100 s; `None` where that file does not exist.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name, which is in parentheses: utime and stime are 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn bench(c: &mut Criterion) {
    let mut u = Stream(2021);
    let m = matrices(&mut u);
    let mut storage = vec![0.0; PreparedModel::storage_len(N, 0)];
    let p = problem(&mut u, &m, &mut storage);
    let (cpu0, wall) = (cpu_seconds(), std::time::Instant::now());
    let points = offline_campaign(&p.projector, &p.projections, &p.faults).expect("sizes match");
    let (wall, cpu1) = (wall.elapsed().as_secs_f64(), cpu_seconds());
    println!(
        "synthetic campaign: {} points, correct isolations per method (maha-pr, maha-tr, rbe-pr, \
         rbe-tr) = {:?}, threads = {}; first run {wall:.3} s wall, {} s CPU",
        points.len(),
        totals(&points),
        rayon::current_num_threads(),
        cpu0.zip(cpu1)
            .map_or("?".to_string(), |(a, b)| format!("{:.2}", b - a))
    );
    let mut group = c.benchmark_group("offline campaign, n=14, 14x50 faults, 75000 samples");
    group.sample_size(10);
    group.bench_function("all threads", |b| {
        b.iter(|| offline_campaign(&p.projector, &p.projections, &p.faults))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    group.bench_function("one thread", |b| {
        b.iter(|| one.install(|| offline_campaign(&p.projector, &p.projections, &p.faults)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
