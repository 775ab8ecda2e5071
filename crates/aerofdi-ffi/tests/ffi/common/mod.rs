//! A small model for the ABI tests: two sensors and one input, `W_t = S_r = I`.

use std::ptr::null;

use aerofdi_ffi::*;

pub const W: [f64; 4] = [1.0, 0.3, 0.3, 1.0];
pub const WU: [f64; 2] = [0.5, 0.0];
pub const EYE: [f64; 4] = [1.0, 0.0, 0.0, 1.0];
pub const MEAN_X: [f64; 2] = [0.0, 0.0];
pub const STD_X: [f64; 2] = [1.0, 2.0];
pub const MEAN_U: [f64; 1] = [0.0];
pub const STD_U: [f64; 1] = [1.0];
pub const HALF: [f64; 2] = [0.5, 0.5];
pub const ONE: [f64; 2] = [1.0, 1.0];

/// The model: the norm statistic over 1 (M = N = 1), declarations cleared after 3 quiet samples.
pub fn model() -> AerofdiModel {
    AerofdiModel {
        abi_version: AEROFDI_ABI_VERSION,
        n: 2,
        m: 1,
        mean_x: MEAN_X.as_ptr(),
        std_x: STD_X.as_ptr(),
        mean_u: MEAN_U.as_ptr(),
        std_u: STD_U.as_ptr(),
        w: W.as_ptr(),
        wu: WU.as_ptr(),
        s_r: EYE.as_ptr(),
        w_t: EYE.as_ptr(),
        mean_distance_maha_pr: HALF.as_ptr(),
        mean_distance_maha_tr: HALF.as_ptr(),
        direction_thresholds: ONE.as_ptr(),
        slow_direction_thresholds: ONE.as_ptr(),
        threshold: 9.0,
        persistence: 1,
        window: 1,
        alpha: std::f64::consts::LN_2,
        belief_threshold: 0.7,
        statistic: AEROFDI_STATISTIC_NORM,
        average: 1.0,
        slow_average: 0.0,
        bias: 0.0,
        release: 5,
        clear: 3,
        segment_gap_s: 1.0,
        sample_time: 0.1,
        hash: 0x0123_4567_89ab_cdef,
        name: c"test".as_ptr(),
        sensor_names: null(),
        sensor_units: null(),
        input_names: null(),
        input_units: null(),
    }
}

/// An aligned buffer of at least `bytes` bytes.
pub fn buffer(bytes: usize) -> Vec<u64> {
    vec![0; bytes.div_ceil(8) + 1]
}

/// `aerofdi_monitor_size` of `model` with RBE-Tr.
pub fn size(model: &AerofdiModel) -> usize {
    let mut bytes = 0;
    // SAFETY: valid pointers.
    let status = unsafe { aerofdi_monitor_size(model, AEROFDI_METHOD_RBE_TR, &mut bytes) };
    assert_eq!(status, AEROFDI_STATUS_OK);
    bytes
}

/// A monitor of `model` in `buffer`.
pub fn init(model: &AerofdiModel, buffer: &mut [u64]) -> *mut AerofdiMonitor {
    let mut monitor = std::ptr::null_mut();
    // SAFETY: valid pointers; the buffer has the size asked for.
    let status = unsafe {
        aerofdi_monitor_init(
            model,
            AEROFDI_METHOD_RBE_TR,
            buffer.as_mut_ptr().cast(),
            buffer.len() * 8,
            &mut monitor,
        )
    };
    assert_eq!(status, AEROFDI_STATUS_OK);
    monitor
}

/// One step of `monitor`, with its status.
pub fn step(
    monitor: *mut AerofdiMonitor,
    time: f64,
    x: &[f64],
    u: &[f64],
) -> (AerofdiStatus, AerofdiEvent) {
    // SAFETY: all-zero is a valid AerofdiEvent (plain numbers and bools); it is overwritten.
    let mut event: AerofdiEvent = unsafe { std::mem::zeroed() };
    // SAFETY: the slices are valid for their lengths, `monitor` from `init`.
    let status = unsafe {
        aerofdi_monitor_step(
            monitor,
            time,
            x.as_ptr(),
            x.len(),
            u.as_ptr(),
            u.len(),
            &mut event,
        )
    };
    (status, event)
}
