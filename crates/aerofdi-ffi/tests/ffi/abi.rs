//! The C ABI called as C calls it: every status code, the events of a fault that comes and goes,
//! segments, skipped samples, and the same events as the core's own session fed directly.

use crate::common;

use std::ptr::{null, null_mut};

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Method, ModelView, Monitor, MonitorConfig, Session,
    SessionConfig, Statistic,
};
use aerofdi_ffi::*;
use common::*;

#[test]
fn size_is_checked_and_covers_the_core_storage() {
    let model = model();
    let bytes = size(&model);
    assert!(bytes >= Monitor::storage_len(2, 1) * 8, "{bytes}");
    let mut out = 0;
    // SAFETY (every call in these tests): pointers valid or NULL, as the ABI allows.
    unsafe {
        assert_eq!(
            aerofdi_monitor_size(null(), AEROFDI_METHOD_RBE_TR, &mut out),
            AEROFDI_STATUS_NULL_POINTER
        );
        assert_eq!(
            aerofdi_monitor_size(&model, AEROFDI_METHOD_RBE_TR, null_mut()),
            AEROFDI_STATUS_NULL_POINTER
        );
        assert_eq!(
            aerofdi_monitor_size(&model, 4, &mut out),
            AEROFDI_STATUS_INVALID_METHOD
        );
        let old = AerofdiModel {
            abi_version: AEROFDI_ABI_VERSION + 1,
            ..model
        };
        assert_eq!(
            aerofdi_monitor_size(&old, AEROFDI_METHOD_RBE_TR, &mut out),
            AEROFDI_STATUS_ABI_VERSION
        );
        for (n, m) in [(1, 0), (usize::MAX, 0), (1 << 40, 1 << 40)] {
            let absurd = AerofdiModel { n, m, ..model };
            assert_eq!(
                aerofdi_monitor_size(&absurd, AEROFDI_METHOD_RBE_TR, &mut out),
                AEROFDI_STATUS_INVALID_MODEL,
                "n = {n}, m = {m}"
            );
        }
        for method in [
            AEROFDI_METHOD_MAHA_PR,
            AEROFDI_METHOD_MAHA_TR,
            AEROFDI_METHOD_RBE_PR,
        ] {
            assert_eq!(
                aerofdi_monitor_size(&model, method, &mut out),
                AEROFDI_STATUS_OK
            );
            assert_eq!(out, bytes);
        }
    }
}

fn init_status(model: &AerofdiModel, buffer: *mut u8, len: usize) -> AerofdiStatus {
    let mut monitor = std::ptr::dangling_mut::<AerofdiMonitor>();
    let status = unsafe {
        aerofdi_monitor_init(
            model,
            AEROFDI_METHOD_RBE_TR,
            buffer.cast(),
            len,
            &mut monitor,
        )
    };
    if status != AEROFDI_STATUS_OK {
        assert!(monitor.is_null(), "a failed init leaves NULL");
    }
    status
}

#[test]
fn init_refuses_bad_buffers_and_models() {
    let model = model();
    let bytes = size(&model);
    let mut memory = buffer(bytes);
    let aligned = memory.as_mut_ptr().cast::<u8>();
    assert_eq!(init_status(&model, aligned, bytes), AEROFDI_STATUS_OK);
    assert_eq!(
        init_status(&model, null_mut(), bytes),
        AEROFDI_STATUS_NULL_POINTER
    );
    assert_eq!(
        init_status(&model, aligned, bytes - 1),
        AEROFDI_STATUS_BUFFER_TOO_SMALL
    );
    // SAFETY: 4 bytes into a buffer of bytes + 8.
    let misaligned = unsafe { aligned.add(4) };
    assert_eq!(
        init_status(&model, misaligned, bytes),
        AEROFDI_STATUS_MISALIGNED
    );
    unsafe {
        assert_eq!(
            aerofdi_monitor_init(
                &model,
                AEROFDI_METHOD_RBE_TR,
                aligned.cast(),
                bytes,
                null_mut()
            ),
            AEROFDI_STATUS_NULL_POINTER
        );
        let mut monitor = null_mut();
        assert_eq!(
            aerofdi_monitor_init(null(), 0, aligned.cast(), bytes, &mut monitor),
            AEROFDI_STATUS_NULL_POINTER
        );
        assert_eq!(
            aerofdi_monitor_init(&model, 9, aligned.cast(), bytes, &mut monitor),
            AEROFDI_STATUS_INVALID_METHOD
        );
    }
    let old = AerofdiModel {
        abi_version: 0,
        ..model
    };
    assert_eq!(
        init_status(&old, aligned, bytes),
        AEROFDI_STATUS_ABI_VERSION
    );
    // A missing array, a zero standard deviation, a non-whitening W_t, a bad statistic, a bad
    // segment gap and a detector M > N: each refused.
    let zero_std = [1.0, 0.0];
    let not_whitening = [2.0, 0.0, 0.0, 1.0];
    let refused = [
        (
            AerofdiModel { w: null(), ..model },
            AEROFDI_STATUS_NULL_POINTER,
        ),
        (
            AerofdiModel {
                std_x: zero_std.as_ptr(),
                ..model
            },
            AEROFDI_STATUS_INVALID_MODEL,
        ),
        (
            AerofdiModel {
                w_t: not_whitening.as_ptr(),
                ..model
            },
            AEROFDI_STATUS_INVALID_MODEL,
        ),
        (
            AerofdiModel {
                statistic: 7,
                ..model
            },
            AEROFDI_STATUS_INVALID_MODEL,
        ),
        (
            AerofdiModel {
                segment_gap_s: f64::NAN,
                ..model
            },
            AEROFDI_STATUS_INVALID_MODEL,
        ),
        (
            AerofdiModel {
                persistence: 2,
                ..model
            },
            AEROFDI_STATUS_INVALID_MODEL,
        ),
    ];
    for (k, (bad, status)) in refused.iter().enumerate() {
        assert_eq!(init_status(bad, aligned, bytes), *status, "case {k}");
    }
    // No inputs: their pointers may be NULL.
    let wu_free = AerofdiModel {
        m: 0,
        mean_u: null(),
        std_u: null(),
        wu: null(),
        ..model
    };
    assert_eq!(
        init_status(&wu_free, aligned, size(&wu_free)),
        AEROFDI_STATUS_OK
    );
}

#[test]
fn step_and_reset_refuse_what_they_cannot_use_and_change_nothing() {
    let model = model();
    let mut memory = buffer(size(&model));
    let monitor = init(&model, &mut memory);
    assert_eq!(step(monitor, 0.0, &[0.0, 0.0], &[0.0]).0, AEROFDI_STATUS_OK);
    assert_eq!(
        step(monitor, 0.1, &[0.0, 0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_LENGTH
    );
    assert_eq!(
        step(monitor, 0.1, &[0.0, 0.0], &[]).0,
        AEROFDI_STATUS_LENGTH
    );
    assert_eq!(
        step(monitor, f64::NAN, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_BAD_TIME
    );
    assert_eq!(
        step(monitor, f64::INFINITY, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_BAD_TIME
    );
    assert_eq!(
        step(monitor, 0.0, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_TIME_ORDER
    );
    assert_eq!(
        step(monitor, -1.0, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_TIME_ORDER
    );
    let mut event = unsafe { std::mem::zeroed::<AerofdiEvent>() };
    unsafe {
        assert_eq!(
            aerofdi_monitor_step(monitor, 0.1, null(), 2, null(), 1, &mut event),
            AEROFDI_STATUS_NULL_POINTER
        );
        let x = [0.0, 0.0];
        assert_eq!(
            aerofdi_monitor_step(monitor, 0.1, x.as_ptr(), 2, x.as_ptr(), 1, null_mut()),
            AEROFDI_STATUS_NULL_POINTER
        );
        assert_eq!(
            aerofdi_monitor_step(null_mut(), 0.1, x.as_ptr(), 2, x.as_ptr(), 1, &mut event),
            AEROFDI_STATUS_NULL_POINTER
        );
        assert_eq!(
            aerofdi_monitor_reset(null_mut()),
            AEROFDI_STATUS_NULL_POINTER
        );
    }
    // The refused calls changed nothing: the next time in order is accepted, in the segment.
    let (status, event) = step(monitor, 0.1, &[0.0, 0.0], &[0.0]);
    assert_eq!(status, AEROFDI_STATUS_OK);
    assert!(!event.new_segment && event.kinds == AEROFDI_EVENT_NONE);
    // After a reset any time is accepted and begins a segment.
    assert_eq!(unsafe { aerofdi_monitor_reset(monitor) }, AEROFDI_STATUS_OK);
    let (status, event) = step(monitor, -5.0, &[0.0, 0.0], &[0.0]);
    assert_eq!(status, AEROFDI_STATUS_OK);
    assert!(event.new_segment);
}

#[test]
fn a_buffer_never_initialised_or_moved_is_refused() {
    let model = model();
    let bytes = size(&model);
    let mut blank = buffer(bytes);
    let never = blank.as_mut_ptr().cast::<AerofdiMonitor>();
    assert_eq!(
        step(never, 0.0, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_NOT_INITIALISED
    );
    assert_eq!(
        unsafe { aerofdi_monitor_reset(never) },
        AEROFDI_STATUS_NOT_INITIALISED
    );
    let mut memory = buffer(bytes);
    let monitor = init(&model, &mut memory);
    let mut copy = memory.clone();
    let moved = copy.as_mut_ptr().cast::<AerofdiMonitor>();
    assert_eq!(
        step(moved, 0.0, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_NOT_INITIALISED
    );
    let odd = unsafe { monitor.cast::<u8>().add(1) }.cast::<AerofdiMonitor>();
    assert_eq!(
        step(odd, 0.0, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_NOT_INITIALISED
    );
    assert_eq!(step(monitor, 0.0, &[0.0, 0.0], &[0.0]).0, AEROFDI_STATUS_OK);
    // A failed init over a monitor ends it.
    let refused = AerofdiModel {
        statistic: 9,
        ..model
    };
    assert_eq!(
        init_status(&refused, memory.as_mut_ptr().cast(), bytes),
        AEROFDI_STATUS_INVALID_MODEL
    );
    assert_eq!(
        step(monitor, 0.1, &[0.0, 0.0], &[0.0]).0,
        AEROFDI_STATUS_NOT_INITIALISED
    );
}

#[test]
fn every_status_has_its_own_message() {
    let statuses = [
        AEROFDI_STATUS_OK,
        AEROFDI_STATUS_NULL_POINTER,
        AEROFDI_STATUS_ABI_VERSION,
        AEROFDI_STATUS_INVALID_MODEL,
        AEROFDI_STATUS_INVALID_METHOD,
        AEROFDI_STATUS_BUFFER_TOO_SMALL,
        AEROFDI_STATUS_MISALIGNED,
        AEROFDI_STATUS_NOT_INITIALISED,
        AEROFDI_STATUS_LENGTH,
        AEROFDI_STATUS_BAD_TIME,
        AEROFDI_STATUS_TIME_ORDER,
        AEROFDI_STATUS_PANIC,
    ];
    let text = |s| {
        unsafe { std::ffi::CStr::from_ptr(aerofdi_status_message(s)) }
            .to_str()
            .unwrap()
            .to_string()
    };
    let unknown = text(-1);
    let mut texts: Vec<String> = statuses.iter().map(|&s| text(s)).collect();
    assert!(texts.iter().all(|t| *t != unknown && !t.is_empty()));
    texts.sort();
    texts.dedup();
    assert_eq!(texts.len(), statuses.len());
}

#[test]
fn a_fault_is_detected_declared_and_cleared_with_its_times() {
    let model = model();
    let mut memory = buffer(size(&model));
    let monitor = init(&model, &mut memory);
    let mut t = 0.0;
    let mut events = Vec::new();
    // Fault-free, then sensor 0 reads 3 (its std is 1) too high for 5 samples, then clean;
    // sensor 1 missing once; a gap of 2 s (> segment_gap_s = 1) near the end.
    for k in 0..30 {
        t = if k == 25 { t + 2.0 } else { t + 0.1 };
        let x0 = if (10..15).contains(&k) { 3.0 } else { 0.0 };
        let x1 = if k == 20 { f64::NAN } else { 0.0 };
        let (status, event) = step(monitor, t, &[x0, x1], &[0.0]);
        assert_eq!(status, AEROFDI_STATUS_OK);
        events.push((k, t, event));
    }
    let detected: Vec<_> = events
        .iter()
        .filter(|(_, _, e)| e.kinds & AEROFDI_EVENT_DETECTED != 0)
        .collect();
    let declared: Vec<_> = events
        .iter()
        .filter(|(_, _, e)| e.kinds & AEROFDI_EVENT_DECLARED != 0)
        .collect();
    let cleared: Vec<_> = events
        .iter()
        .filter(|(_, _, e)| e.kinds & AEROFDI_EVENT_CLEARED != 0)
        .collect();
    assert_eq!(detected.len(), 1, "{events:?}");
    assert_eq!(detected[0].0, 10);
    assert_eq!(declared.len(), 1, "{events:?}");
    let (k, _, d) = declared[0];
    assert!(*k >= 10 && *k < 15);
    assert_eq!(d.declared_sensor, 0);
    assert!((d.amplitude - 3.0).abs() < 1e-9, "{}", d.amplitude);
    assert_eq!(d.detected_at, detected[0].1);
    assert_eq!(cleared.len(), 1, "{events:?}");
    assert_eq!(cleared[0].2.cleared_sensor, 0);
    assert!(cleared[0].0 >= 15);
    for (k, _, e) in &events {
        assert_eq!(e.skipped, *k == 20, "sample {k}");
        assert_eq!(e.new_segment, *k == 0 || *k == 25, "sample {k}");
        if e.kinds & AEROFDI_EVENT_DECLARED == 0 {
            assert!(e.declared_sensor == -1 && e.amplitude.is_nan() && e.detected_at.is_nan());
        }
        if e.kinds & AEROFDI_EVENT_CLEARED == 0 {
            assert_eq!(e.cleared_sensor, -1);
        }
    }
}

/// A pseudo-random number in [-0.5, 0.5).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

#[test]
fn the_events_are_the_core_sessions() {
    let model = model();
    let view = ModelView {
        n: 2,
        m: 1,
        mean_x: &MEAN_X,
        std_x: &STD_X,
        mean_u: &MEAN_U,
        std_u: &STD_U,
        w: &W,
        wu: &WU,
        s_r: &EYE,
        w_t: &EYE,
    };
    let calibration = Calibration {
        mean_distance_maha_pr: &HALF,
        mean_distance_maha_tr: &HALF,
        direction_thresholds: &ONE,
        slow_direction_thresholds: &ONE,
    };
    let methods = [
        (AEROFDI_METHOD_MAHA_PR, Method::MahaPr),
        (AEROFDI_METHOD_MAHA_TR, Method::MahaTr),
        (AEROFDI_METHOD_RBE_PR, Method::RbePr),
        (AEROFDI_METHOD_RBE_TR, Method::RbeTr),
    ];
    for (code, method) in methods {
        let config = MonitorConfig {
            method,
            alpha: model.alpha,
            belief_threshold: model.belief_threshold,
            statistic: Statistic::Norm,
            detector: DetectorConfig {
                threshold: model.threshold,
                persistence: 1,
                window: 1,
            },
            average: 1.0,
            slow_average: 0.0,
            bias: 0.0,
            activation: Activation::Detector,
            all_isolations: true,
            release: model.release,
            clear: model.clear,
        };
        let rules = SessionConfig {
            segment_gap_s: model.segment_gap_s,
            trigger_at: None,
        };
        let mut storage = vec![0.0; Session::storage_len(2, 1)];
        let mut core = Session::new(&view, &calibration, config, rules, &mut storage).unwrap();
        let mut memory = buffer(size(&model));
        let mut handle = null_mut();
        let status = unsafe {
            aerofdi_monitor_init(
                &model,
                code,
                memory.as_mut_ptr().cast(),
                memory.len() * 8,
                &mut handle,
            )
        };
        assert_eq!(status, AEROFDI_STATUS_OK);
        let mut state = 7;
        let (mut seen, mut time, mut segments) = (0, 0.0, 0);
        for k in 0..3000 {
            // Every 500 samples a gap longer than the model's: a new segment.
            time += if k % 500 == 499 {
                model.segment_gap_s + 1.0
            } else {
                0.1
            };
            // Faults of random size on random sensors, on and off.
            let fault = if (k / 40) % 3 == 1 {
                4.0 * noise(&mut state) + 2.0
            } else {
                0.0
            };
            let on = usize::from(k / 120 % 2 == 1);
            let mut x = [noise(&mut state), 2.0 * noise(&mut state)];
            let u = [noise(&mut state)];
            x[on] += fault * STD_X[on];
            x[0] += 0.5 * u[0];
            let session = core.step(time, &x, &u).unwrap();
            let d = session.diagnosis;
            let (status, e) = step(handle, time, &x, &u);
            assert_eq!(status, AEROFDI_STATUS_OK);
            assert_eq!(e.new_segment, session.new_segment, "sample {k}");
            segments += usize::from(e.new_segment);
            assert_eq!(e.skipped, d.skipped);
            let detected_at = Some(e.detected_at).filter(|t| !t.is_nan());
            assert_eq!(detected_at, session.detected_at, "sample {k}, {method}");
            assert_eq!(e.kinds & AEROFDI_EVENT_DETECTED != 0, d.events.detected);
            assert_eq!(e.alarm, d.detected);
            assert_eq!(e.active, d.active);
            assert_eq!(e.declared_count as usize, d.declarations.len());
            let declared = d.events.declared.map(|x| (x.sensor as i32, x.amplitude));
            let got = (e.kinds & AEROFDI_EVENT_DECLARED != 0)
                .then(|| (e.declared_sensor, Some(e.amplitude).filter(|a| !a.is_nan())));
            assert_eq!(got, declared, "sample {k}, {method}");
            let cleared = d.events.cleared.map(|s| s as i32);
            let got = (e.kinds & AEROFDI_EVENT_CLEARED != 0).then_some(e.cleared_sensor);
            assert_eq!(got, cleared, "sample {k}, {method}");
            seen += usize::from(e.kinds != AEROFDI_EVENT_NONE);
        }
        assert!(seen > 10, "{method}: only {seen} events");
        // The first sample and six gaps.
        assert_eq!(segments, 7);
    }
}
