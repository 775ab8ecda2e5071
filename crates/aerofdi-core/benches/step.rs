//! Time per sample of each method with its Bayesian bank, of all four together, and of
//! `Monitor::step`, at n = 12 (m = 8) and n = 14 (m = 6). One iteration = one raw sample.
//!
//! `cargo bench -p aerofdi-core`
//!
//! Time is the benchmark thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), not wall time: the
//! machines this runs on are shared, and wall time would also count other processes' turns.

#[path = "../tests/core_tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use aerofdi_core::{
    BeliefBank, Calibration, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD, DetectorConfig, Frame,
    Method, Monitor, MonitorConfig, PreparedModel, Statistic,
};
use common::{Rng, TestModel, random_model};
use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// Thread CPU time in nanoseconds.
struct ThreadCpuTime;

#[allow(unsafe_code)] // the one libc call, below
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec and the clock id is a constant Linux supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        thread_cpu_ns()
    }

    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }

    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }

    fn zero(&self) -> u64 {
        0
    }

    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        &NanosFormatter
    }
}

struct NanosFormatter;

impl ValueFormatter for NanosFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical < 1e3 {
            (1.0, "ns")
        } else if typical < 1e6 {
            (1e-3, "µs")
        } else {
            (1e-6, "ms")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }

    fn scale_throughputs(&self, _: f64, _: &Throughput, _: &mut [f64]) -> &'static str {
        "(no throughput)"
    }

    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

const SAMPLES: usize = 512;

/// Raw samples: noisy, with a step fault on sensor 1 in the second half.
fn samples(t: &TestModel) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = Rng::new(5);
    (0..SAMPLES)
        .map(|k| {
            let mut zx: Vec<f64> = (0..t.n).map(|_| rng.uniform(-0.1, 0.1)).collect();
            let zu: Vec<f64> = (0..t.m).map(|_| rng.uniform(-2.0, 2.0)).collect();
            if k >= SAMPLES / 2 {
                zx[1] += 3.0;
            }
            (t.raw_x(&zx), t.raw_u(&zu))
        })
        .collect()
}

fn calibrate(
    model: &PreparedModel<'_>,
    frame: &mut Frame<'_>,
    data: &[(Vec<f64>, Vec<f64>)],
    method: Method,
) -> Vec<f64> {
    let mut mean = vec![0.0; model.n()];
    let mut errors = vec![0.0; model.n()];
    let healthy = &data[..SAMPLES / 2];
    for (x, u) in healthy {
        model.load(frame, x, u).unwrap();
        model.isolate(method, frame, &mut errors).unwrap();
        mean.iter_mut()
            .zip(&errors)
            .for_each(|(m, e)| *m += e / healthy.len() as f64);
    }
    mean
}

fn bench(c: &mut Criterion<ThreadCpuTime>) {
    for (n, m) in [(12, 8), (14, 6)] {
        let t = random_model(n, m, 2021);
        let data = samples(&t);
        let mut model_buf = vec![0.0; PreparedModel::storage_len(n, m)];
        let mut frame_buf = vec![0.0; Frame::len(n, m)];
        let model = PreparedModel::new(&t.view(), &mut model_buf).unwrap();
        let mut frame = Frame::new(n, m, &mut frame_buf).unwrap();
        let pr = calibrate(&model, &mut frame, &data, Method::MahaPr);
        let tr = calibrate(&model, &mut frame, &data, Method::MahaTr);
        let mut errors = vec![0.0; n];
        let mut errors4 = vec![0.0; 4 * n];
        let mut bank_bufs = vec![vec![0.0; n]; 4];
        let mut banks: Vec<BeliefBank<'_>> = bank_bufs
            .iter_mut()
            .map(|b| BeliefBank::new(b, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD).unwrap())
            .collect();

        let mut group = c.benchmark_group(format!("n{n}_m{m}"));
        for method in Method::ALL {
            let bank = &mut banks[method.index()];
            let mut k = 0;
            group.bench_function(format!("{method}+bank"), |b| {
                b.iter(|| {
                    let (x, u) = &data[k % SAMPLES];
                    k += 1;
                    model.load(&mut frame, black_box(x), black_box(u)).unwrap();
                    if model
                        .isolate(method, &frame, &mut errors)
                        .unwrap()
                        .is_some()
                    {
                        bank.update(&errors, method.scaling(&pr, &tr)).unwrap();
                    }
                    black_box(bank.declared())
                })
            });
        }
        let mut k = 0;
        group.bench_function("all-four+banks", |b| {
            b.iter(|| {
                let (x, u) = &data[k % SAMPLES];
                k += 1;
                model.load(&mut frame, black_box(x), black_box(u)).unwrap();
                let isolations = model.isolate_all(&frame, &mut errors4).unwrap();
                for (method, errors) in Method::ALL.into_iter().zip(errors4.chunks_exact(n)) {
                    if isolations[method.index()].is_some() {
                        let bank = &mut banks[method.index()];
                        bank.update(errors, method.scaling(&pr, &tr)).unwrap();
                    }
                }
                black_box(banks[0].declared())
            })
        });

        // The directional statistic averages N(0, 1) projections: thresholds of a few
        // averaged standard deviations, so that the bank runs on a share of the samples.
        let thresholds = vec![0.8; n];
        let cal = Calibration {
            mean_distance_maha_pr: &pr,
            mean_distance_maha_tr: &tr,
            direction_thresholds: &thresholds,
            slow_direction_thresholds: &thresholds,
        };
        let detector = DetectorConfig {
            threshold: 1.0,
            persistence: 3,
            window: 5,
        };
        // The configuration `aerofdi fit` writes by default: directional statistic averaged
        // over 1 s and 5 s, 60 s bias tracking, release after 2 s, clearing after 10 s (at 10 Hz).
        let config = MonitorConfig {
            statistic: Statistic::Directional,
            average: 0.1,
            slow_average: 0.02,
            bias: 1.0 / 600.0,
            release: 20,
            clear: 100,
            ..MonitorConfig::new(Method::RbeTr, detector)
        };
        let mut monitor_buf = vec![0.0; Monitor::storage_len(n, m)];
        let mut monitor = Monitor::new(&t.view(), &cal, config, &mut monitor_buf).unwrap();
        let mut k = 0;
        group.bench_function("monitor-step", |b| {
            b.iter(|| {
                let (x, u) = &data[k % SAMPLES];
                k += 1;
                if k % SAMPLES == 0 {
                    monitor.reset();
                }
                black_box(monitor.step(black_box(x), black_box(u)).unwrap())
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = bench
}
criterion_main!(benches);
