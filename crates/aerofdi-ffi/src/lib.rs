//! C ABI of the aerofdi online monitor, for flight software (PX4, ArduPilot, bare C) and for
//! other languages' hosts.
//!
//! The model is an [`AerofdiModel`]: pointers to the identified matrices and settings, usually the
//! `static const` data that `aerofdi export --model M.json --c DIR` writes. The caller owns all
//! memory: [`aerofdi_monitor_size`] says how many bytes a monitor needs,
//! [`aerofdi_monitor_init`] prepares the model into a caller buffer of that size (aligned to
//! [`AEROFDI_MONITOR_ALIGN`]), and [`aerofdi_monitor_step`] takes one sample (time, raw sensor
//! and input values in model order) and fills an [`AerofdiEvent`]. Nothing allocates, on any
//! path (a test counts allocations); every failure is a status code, and a panic inside (none is
//! known) is caught and returned as [`AEROFDI_STATUS_PANIC`] instead of unwinding into C.
//!
//! A step is a used row of the core's `Session`, as in `aerofdi monitor` (the per-row rules are
//! the session's): a time gap longer than the model's `segment_gap_s` starts a new segment, times
//! must increase, a non-finite value skips the sample without changing the state, and the event
//! says when the detection that led to a declaration happened. The header `include/aerofdi.h` is generated from this file by cbindgen
//! (`tests/ffi/header.rs` checks it is current).

use core::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Error, Method, ModelView, Monitor, MonitorConfig,
    Session, SessionConfig, Statistic,
};

/// Version of [`AerofdiModel`]'s layout; a model written for another version is refused.
pub const AEROFDI_ABI_VERSION: u32 = 1;

/// Alignment, in bytes, that a monitor's buffer must have (e.g. an array of `double`).
pub const AEROFDI_MONITOR_ALIGN: usize = 8;

/// What a call returns: [`AEROFDI_STATUS_OK`] or why it failed.
pub type AerofdiStatus = i32;
/// Success.
pub const AEROFDI_STATUS_OK: AerofdiStatus = 0;
/// A pointer that must not be NULL is NULL.
pub const AEROFDI_STATUS_NULL_POINTER: AerofdiStatus = 1;
/// The model was written for another [`AEROFDI_ABI_VERSION`].
pub const AEROFDI_STATUS_ABI_VERSION: AerofdiStatus = 2;
/// The core refused the model (sizes, non-finite or non-positive entries, S_r not positive
/// definite, W_t not whitening it, settings out of range). `aerofdi export` checks a model with
/// the core before writing it, so an exported model is not refused.
pub const AEROFDI_STATUS_INVALID_MODEL: AerofdiStatus = 3;
/// The method is not one of the `AEROFDI_METHOD_*` values.
pub const AEROFDI_STATUS_INVALID_METHOD: AerofdiStatus = 4;
/// The buffer is shorter than [`aerofdi_monitor_size`] says.
pub const AEROFDI_STATUS_BUFFER_TOO_SMALL: AerofdiStatus = 5;
/// The buffer is not aligned to [`AEROFDI_MONITOR_ALIGN`].
pub const AEROFDI_STATUS_MISALIGNED: AerofdiStatus = 6;
/// The monitor was not made by [`aerofdi_monitor_init`] at this address (or was moved since).
pub const AEROFDI_STATUS_NOT_INITIALISED: AerofdiStatus = 7;
/// The number of sensor or input values differs from the model's `n` or `m`.
pub const AEROFDI_STATUS_LENGTH: AerofdiStatus = 8;
/// The time is NaN or infinite.
pub const AEROFDI_STATUS_BAD_TIME: AerofdiStatus = 9;
/// The time is not after the previous step's (since init or reset).
pub const AEROFDI_STATUS_TIME_ORDER: AerofdiStatus = 10;
/// A panic inside the library was caught (a bug: please report it).
pub const AEROFDI_STATUS_PANIC: AerofdiStatus = 11;

/// An isolation method of the paper.
pub type AerofdiMethod = u32;
/// Mahalanobis distance on primary residuals.
pub const AEROFDI_METHOD_MAHA_PR: AerofdiMethod = 0;
/// Euclidean distance on transformed residuals.
pub const AEROFDI_METHOD_MAHA_TR: AerofdiMethod = 1;
/// Reconstruction-based errors on primary residuals.
pub const AEROFDI_METHOD_RBE_PR: AerofdiMethod = 2;
/// Reconstruction-based errors on transformed residuals (the CLI's default).
pub const AEROFDI_METHOD_RBE_TR: AerofdiMethod = 3;

/// The detector's statistic.
pub type AerofdiStatistic = u32;
/// Averaged whitened projections on the fault directions, over per-direction thresholds.
pub const AEROFDI_STATISTIC_DIRECTIONAL: AerofdiStatistic = 0;
/// The squared norm of the transformed residual.
pub const AEROFDI_STATISTIC_NORM: AerofdiStatistic = 1;

/// Bits of [`AerofdiEvent::kinds`]; 0 is no event.
pub type AerofdiEventKind = u32;
/// Nothing happened on this sample.
pub const AEROFDI_EVENT_NONE: AerofdiEventKind = 0;
/// The detector started the Bayesian bank (a detection).
pub const AEROFDI_EVENT_DETECTED: AerofdiEventKind = 1;
/// A sensor was declared faulty: `declared_sensor`, `amplitude`, `detected_at`.
pub const AEROFDI_EVENT_DECLARED: AerofdiEventKind = 2;
/// A declaration was cleared: `cleared_sensor`.
pub const AEROFDI_EVENT_CLEARED: AerofdiEventKind = 4;

/// A prepared model, as `aerofdi export` writes it. Matrices are row-major arrays of `double`;
/// pointers of empty arrays (the input arrays when `m` is 0) may be NULL. The library reads it
/// only during [`aerofdi_monitor_init`], so it may live anywhere (flash, a `static const`).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AerofdiModel {
    /// [`AEROFDI_ABI_VERSION`].
    pub abi_version: u32,
    /// Number of sensors (at least 2).
    pub n: usize,
    /// Number of inputs (may be 0).
    pub m: usize,
    /// Sensor means (n) and standard deviations (n, > 0) of the z-scoring.
    pub mean_x: *const f64,
    pub std_x: *const f64,
    /// Input means (m) and standard deviations (m, > 0).
    pub mean_u: *const f64,
    pub std_u: *const f64,
    /// `W = I − W_x` (n×n), `W_u` (n×m), the residual covariance `S_r` (n×n) and the
    /// transformation `W_t` (n×n) with `W_t S_r W_tᵀ = I`.
    pub w: *const f64,
    pub wu: *const f64,
    pub s_r: *const f64,
    pub w_t: *const f64,
    /// Fault-free mean distances of Maha-Pr and Maha-Tr (n each, > 0).
    pub mean_distance_maha_pr: *const f64,
    pub mean_distance_maha_tr: *const f64,
    /// Thresholds of the fast and slow directional averages (n each, > 0; `INFINITY`: never).
    pub direction_thresholds: *const f64,
    pub slow_direction_thresholds: *const f64,
    /// The M-of-N detector: threshold on the statistic, M (`persistence`) and N (`window`).
    pub threshold: f64,
    pub persistence: u32,
    pub window: u32,
    /// `α` of the distance methods' belief update and the belief that declares a sensor.
    pub alpha: f64,
    pub belief_threshold: f64,
    /// The detector's statistic, an `AEROFDI_STATISTIC_*` value.
    pub statistic: AerofdiStatistic,
    /// Weights of the newest sample in the fast and slow averages and in the bias tracker.
    pub average: f64,
    pub slow_average: f64,
    pub bias: f64,
    /// Samples without an alarm after which an undeclared bank stops (0: never), and with a
    /// declared sensor's statistic under its threshold after which it is cleared (0: never).
    pub release: u32,
    pub clear: u32,
    /// A gap between steps longer than this (seconds) starts a new segment.
    pub segment_gap_s: f64,
    /// Seconds between samples the model was fitted at.
    pub sample_time: f64,
    /// XXH64 (seed 0) of the model file's JSON, as the reports print it in hex.
    pub hash: u64,
    /// The model's name, and sensor and input names and units (n, n, m, m strings).
    pub name: *const c_char,
    pub sensor_names: *const *const c_char,
    pub sensor_units: *const *const c_char,
    pub input_names: *const *const c_char,
    pub input_units: *const *const c_char,
}

/// What one step found. `kinds` is a set of `AEROFDI_EVENT_*` bits: several can happen on one
/// sample (a clear, then a new detection).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AerofdiEvent {
    /// `AEROFDI_EVENT_*` bits (0: none).
    pub kinds: AerofdiEventKind,
    /// With [`AEROFDI_EVENT_DECLARED`]: the declared sensor (model order), else -1.
    pub declared_sensor: i32,
    /// With [`AEROFDI_EVENT_DECLARED`]: its fault amplitude in the sensor's unit (NaN when
    /// unknown), else NaN.
    pub amplitude: f64,
    /// With [`AEROFDI_EVENT_DECLARED`]: time of the detection that started the bank, else NaN.
    pub detected_at: f64,
    /// With [`AEROFDI_EVENT_CLEARED`]: the sensor whose declaration ended, else -1.
    pub cleared_sensor: i32,
    /// The sample had a NaN or infinite value and was skipped (the state is unchanged).
    pub skipped: bool,
    /// This sample began a new segment (the first one, or after a gap).
    pub new_segment: bool,
    /// The detector's M-of-N alarm is on.
    pub alarm: bool,
    /// The Bayesian bank is running.
    pub active: bool,
    /// Number of sensors declared faulty now.
    pub declared_count: u32,
    /// The detector's statistic (NaN when skipped).
    pub statistic: f64,
}

impl AerofdiEvent {
    const NONE: AerofdiEvent = AerofdiEvent {
        kinds: AEROFDI_EVENT_NONE,
        declared_sensor: -1,
        amplitude: f64::NAN,
        detected_at: f64::NAN,
        cleared_sensor: -1,
        skipped: false,
        new_segment: false,
        alarm: false,
        active: false,
        declared_count: 0,
        statistic: f64::NAN,
    };
}

/// A monitor in its caller-owned buffer. Opaque: only a pointer to it is handed out.
pub struct AerofdiMonitor {
    /// [`MAGIC`] mixed with the monitor's address: a buffer that was never initialised, or was
    /// copied elsewhere (the monitor points into itself), is refused.
    tag: u64,
    session: Session<'static>,
}

const MAGIC: u64 = 0xAE20_FD1F_F1CA_0001;

/// Bytes before the monitor's `double` storage: the handle, rounded up to a `double`.
const HEADER: usize = size_of::<AerofdiMonitor>().next_multiple_of(align_of::<f64>());

const _: () = assert!(align_of::<AerofdiMonitor>() <= AEROFDI_MONITOR_ALIGN);

impl AerofdiMonitor {
    fn tag_at(address: *const AerofdiMonitor) -> u64 {
        MAGIC ^ address as usize as u64
    }
}

/// Runs `body`, turning a panic into [`AEROFDI_STATUS_PANIC`]: nothing unwinds into C.
fn guard(body: impl FnOnce() -> Result<(), AerofdiStatus>) -> AerofdiStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => AEROFDI_STATUS_OK,
        Ok(Err(status)) => status,
        Err(_) => AEROFDI_STATUS_PANIC,
    }
}

fn parse_method(value: AerofdiMethod) -> Result<Method, AerofdiStatus> {
    match value {
        AEROFDI_METHOD_MAHA_PR => Ok(Method::MahaPr),
        AEROFDI_METHOD_MAHA_TR => Ok(Method::MahaTr),
        AEROFDI_METHOD_RBE_PR => Ok(Method::RbePr),
        AEROFDI_METHOD_RBE_TR => Ok(Method::RbeTr),
        _ => Err(AEROFDI_STATUS_INVALID_METHOD),
    }
}

/// `*pointer`, or [`AEROFDI_STATUS_NULL_POINTER`].
///
/// # Safety
/// `pointer` is NULL or valid for reads.
unsafe fn read<'a, T>(pointer: *const T) -> Result<&'a T, AerofdiStatus> {
    // SAFETY: the caller's contract; `as_ref` checks NULL.
    unsafe { pointer.as_ref() }.ok_or(AEROFDI_STATUS_NULL_POINTER)
}

/// `len` values at `pointer` (which may be NULL when `len` is 0).
///
/// # Safety
/// A non-NULL `pointer` is valid for reads of `len` values for `'a`.
unsafe fn values<'a>(pointer: *const f64, len: usize) -> Result<&'a [f64], AerofdiStatus> {
    if len == 0 {
        return Ok(&[]);
    }
    if pointer.is_null() {
        return Err(AEROFDI_STATUS_NULL_POINTER);
    }
    if len > isize::MAX as usize / size_of::<f64>() {
        return Err(AEROFDI_STATUS_LENGTH);
    }
    // SAFETY: non-NULL, and the caller's contract gives `len` readable values.
    Ok(unsafe { core::slice::from_raw_parts(pointer, len) })
}

/// Bytes of a monitor of `model`, checked against overflow.
fn monitor_bytes(model: &AerofdiModel) -> Result<usize, AerofdiStatus> {
    if model.abi_version != AEROFDI_ABI_VERSION {
        return Err(AEROFDI_STATUS_ABI_VERSION);
    }
    if model.n < 2 {
        return Err(AEROFDI_STATUS_INVALID_MODEL);
    }
    // `storage_len` saturates: an absurd size overflows below instead of wrapping.
    Monitor::storage_len(model.n, model.m)
        .checked_mul(size_of::<f64>())
        .and_then(|bytes| bytes.checked_add(HEADER))
        .filter(|&bytes| bytes <= isize::MAX as usize)
        .ok_or(AEROFDI_STATUS_INVALID_MODEL)
}

/// The core's view of `model`'s matrices, calibration and settings for `method`.
///
/// # Safety
/// `model`'s pointers are valid for their documented lengths for `'a`.
unsafe fn core_model<'a>(
    model: &'a AerofdiModel,
    method: Method,
) -> Result<(ModelView<'a>, Calibration<'a>, MonitorConfig, SessionConfig), AerofdiStatus> {
    let (n, m) = (model.n, model.m);
    let nn = n.checked_mul(n).ok_or(AEROFDI_STATUS_INVALID_MODEL)?;
    let nm = n.checked_mul(m).ok_or(AEROFDI_STATUS_INVALID_MODEL)?;
    // SAFETY (every call below): the caller's contract on `model`.
    let view = unsafe {
        ModelView {
            n,
            m,
            mean_x: values(model.mean_x, n)?,
            std_x: values(model.std_x, n)?,
            mean_u: values(model.mean_u, m)?,
            std_u: values(model.std_u, m)?,
            w: values(model.w, nn)?,
            wu: values(model.wu, nm)?,
            s_r: values(model.s_r, nn)?,
            w_t: values(model.w_t, nn)?,
        }
    };
    let calibration = unsafe {
        Calibration {
            mean_distance_maha_pr: values(model.mean_distance_maha_pr, n)?,
            mean_distance_maha_tr: values(model.mean_distance_maha_tr, n)?,
            direction_thresholds: values(model.direction_thresholds, n)?,
            slow_direction_thresholds: values(model.slow_direction_thresholds, n)?,
        }
    };
    let statistic = match model.statistic {
        AEROFDI_STATISTIC_DIRECTIONAL => Statistic::Directional,
        AEROFDI_STATISTIC_NORM => Statistic::Norm,
        _ => return Err(AEROFDI_STATUS_INVALID_MODEL),
    };
    let config = MonitorConfig {
        method,
        alpha: model.alpha,
        belief_threshold: model.belief_threshold,
        statistic,
        detector: DetectorConfig {
            threshold: model.threshold,
            persistence: model.persistence as usize,
            window: model.window as usize,
        },
        average: model.average,
        slow_average: model.slow_average,
        bias: model.bias,
        activation: Activation::Detector,
        // The decisions are the same; only the chosen method's isolation is needed.
        all_isolations: false,
        release: model.release,
        clear: model.clear,
    };
    let rules = SessionConfig {
        segment_gap_s: model.segment_gap_s,
        trigger_at: None,
    };
    Ok((view, calibration, config, rules))
}

/// Writes to `*bytes` the size of a monitor of `model` with `method` (the same for every
/// method today). Checks the model's version and sizes, not its data.
///
/// # Safety
/// `model` and `bytes` are NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aerofdi_monitor_size(
    model: *const AerofdiModel,
    method: AerofdiMethod,
    bytes: *mut usize,
) -> AerofdiStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let model = unsafe { read(model) }?;
        parse_method(method)?;
        let size = monitor_bytes(model)?;
        // SAFETY: the caller's contract; `as_mut` checks NULL.
        *unsafe { bytes.as_mut() }.ok_or(AEROFDI_STATUS_NULL_POINTER)? = size;
        Ok(())
    })
}

/// Validates `model`, prepares it into `buffer` (`len` bytes, at least [`aerofdi_monitor_size`],
/// aligned to [`AEROFDI_MONITOR_ALIGN`]) and writes the monitor to `*monitor` (it lives in the
/// buffer, which must stay where it is). O(n³) once; the model is not read afterwards. On
/// failure `*monitor` is NULL (when `monitor` is not).
///
/// # Safety
/// `model` is NULL or valid with its arrays; `buffer` is NULL or valid for writes of `len` bytes
/// and is not used otherwise while the monitor is; `monitor` is NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aerofdi_monitor_init(
    model: *const AerofdiModel,
    method: AerofdiMethod,
    buffer: *mut core::ffi::c_void,
    len: usize,
    monitor: *mut *mut AerofdiMonitor,
) -> AerofdiStatus {
    guard(|| {
        // SAFETY: the caller's contract; `as_mut` checks NULL.
        let out = unsafe { monitor.as_mut() }.ok_or(AEROFDI_STATUS_NULL_POINTER)?;
        *out = core::ptr::null_mut();
        // SAFETY: the caller's contract.
        let model = unsafe { read(model) }?;
        let method = parse_method(method)?;
        let size = monitor_bytes(model)?;
        if buffer.is_null() {
            return Err(AEROFDI_STATUS_NULL_POINTER);
        }
        if !(buffer as usize).is_multiple_of(AEROFDI_MONITOR_ALIGN) {
            return Err(AEROFDI_STATUS_MISALIGNED);
        }
        if len < size {
            return Err(AEROFDI_STATUS_BUFFER_TOO_SMALL);
        }
        let handle = buffer.cast::<AerofdiMonitor>();
        // A monitor that was in this buffer is gone, even if this init fails.
        // SAFETY: aligned, and at least `size` > 8 writable bytes.
        unsafe { core::ptr::addr_of_mut!((*handle).tag).write(0) };
        // SAFETY: the caller's contract on the model's arrays.
        let (view, calibration, config, rules) = unsafe { core_model(model, method) }?;
        let storage_len = (size - HEADER) / size_of::<f64>();
        // SAFETY: the buffer holds `size` writable bytes, aligned; the storage starts after the
        // handle, at a multiple of 8 bytes, and is the caller's until it stops using the monitor.
        let storage: &'static mut [f64] = unsafe {
            let start = buffer.cast::<u8>().add(HEADER).cast::<f64>();
            core::ptr::write_bytes(start, 0, storage_len);
            core::slice::from_raw_parts_mut(start, storage_len)
        };
        let session = Session::new(&view, &calibration, config, rules, storage)
            .map_err(|_| AEROFDI_STATUS_INVALID_MODEL)?;
        // SAFETY: `handle` is aligned and the buffer's first HEADER bytes are free.
        unsafe {
            handle.write(AerofdiMonitor {
                tag: AerofdiMonitor::tag_at(handle),
                session,
            })
        };
        *out = handle;
        Ok(())
    })
}

/// The monitor at `monitor`, if [`aerofdi_monitor_init`] made it there.
///
/// # Safety
/// `monitor` is NULL or points to at least [`AEROFDI_MONITOR_ALIGN`]-aligned readable memory
/// of a monitor's size.
unsafe fn handle<'a>(
    monitor: *mut AerofdiMonitor,
) -> Result<&'a mut AerofdiMonitor, AerofdiStatus> {
    if monitor.is_null() {
        return Err(AEROFDI_STATUS_NULL_POINTER);
    }
    if !(monitor as usize).is_multiple_of(AEROFDI_MONITOR_ALIGN) {
        return Err(AEROFDI_STATUS_NOT_INITIALISED);
    }
    // SAFETY: aligned and readable (the caller's contract); the tag is read alone first.
    let tag = unsafe { core::ptr::addr_of!((*monitor).tag).read() };
    if tag != AerofdiMonitor::tag_at(monitor) {
        return Err(AEROFDI_STATUS_NOT_INITIALISED);
    }
    // SAFETY: the tag says `aerofdi_monitor_init` wrote a monitor at this address.
    Ok(unsafe { &mut *monitor })
}

/// One sample: `time` in seconds, the `n` raw sensor values `x` and `m` raw input values `u`
/// in model order and units (`u` may be NULL when `m` is 0). Fills `*event`. A NaN or infinite
/// value skips the sample (`event->skipped`); a bad time or length changes nothing.
///
/// # Safety
/// `monitor` comes from [`aerofdi_monitor_init`] (or is NULL); `x` and `u` are NULL or valid for
/// `n` and `m` reads; `event` is NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aerofdi_monitor_step(
    monitor: *mut AerofdiMonitor,
    time: f64,
    x: *const f64,
    n: usize,
    u: *const f64,
    m: usize,
    event: *mut AerofdiEvent,
) -> AerofdiStatus {
    guard(|| {
        // SAFETY: the caller's contract (every call below).
        let state = unsafe { handle(monitor) }?;
        let out = unsafe { event.as_mut() }.ok_or(AEROFDI_STATUS_NULL_POINTER)?;
        *out = AerofdiEvent::NONE;
        let (x, u) = unsafe { (values(x, n)?, values(u, m)?) };
        let step = state.session.step(time, x, u).map_err(|e| match e {
            Error::TimeNotFinite => AEROFDI_STATUS_BAD_TIME,
            Error::TimeNotAfter => AEROFDI_STATUS_TIME_ORDER,
            // The lengths, the only other refusal of a step.
            _ => AEROFDI_STATUS_LENGTH,
        })?;
        let d = &step.diagnosis;
        let mut e = AerofdiEvent {
            skipped: d.skipped,
            new_segment: step.new_segment,
            alarm: d.detected,
            active: d.active,
            declared_count: d.declarations.len() as u32,
            statistic: d.statistic,
            ..AerofdiEvent::NONE
        };
        if d.events.detected {
            e.kinds |= AEROFDI_EVENT_DETECTED;
        }
        if let Some(declared) = d.events.declared {
            e.kinds |= AEROFDI_EVENT_DECLARED;
            e.declared_sensor = sensor_index(declared.sensor);
            e.amplitude = declared.amplitude.unwrap_or(f64::NAN);
            e.detected_at = step.detected_at.unwrap_or(f64::NAN);
        }
        if let Some(sensor) = d.events.cleared {
            e.kinds |= AEROFDI_EVENT_CLEARED;
            e.cleared_sensor = sensor_index(sensor);
        }
        *out = e;
        Ok(())
    })
}

/// A sensor index for C (a model has far fewer than 2³¹ sensors: its matrices would not fit).
fn sensor_index(sensor: usize) -> i32 {
    i32::try_from(sensor).unwrap_or(i32::MAX)
}

/// Back to the state just after init: no history, no declaration, any time accepted next.
///
/// # Safety
/// `monitor` comes from [`aerofdi_monitor_init`] (or is NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aerofdi_monitor_reset(monitor: *mut AerofdiMonitor) -> AerofdiStatus {
    guard(|| {
        // SAFETY: the caller's contract.
        let state = unsafe { handle(monitor) }?;
        state.session.reset();
        Ok(())
    })
}

/// A static, NUL-terminated English description of `status`.
#[unsafe(no_mangle)]
pub extern "C" fn aerofdi_status_message(status: AerofdiStatus) -> *const c_char {
    status_text(status).as_ptr()
}

fn status_text(status: AerofdiStatus) -> &'static CStr {
    match status {
        AEROFDI_STATUS_OK => c"ok",
        AEROFDI_STATUS_NULL_POINTER => c"a pointer that must not be NULL is NULL",
        AEROFDI_STATUS_ABI_VERSION => c"the model was written for another AEROFDI_ABI_VERSION",
        AEROFDI_STATUS_INVALID_MODEL => c"the model is not usable by the monitor",
        AEROFDI_STATUS_INVALID_METHOD => c"unknown method (use an AEROFDI_METHOD_* value)",
        AEROFDI_STATUS_BUFFER_TOO_SMALL => c"the buffer is smaller than aerofdi_monitor_size says",
        AEROFDI_STATUS_MISALIGNED => c"the buffer is not aligned to AEROFDI_MONITOR_ALIGN bytes",
        AEROFDI_STATUS_NOT_INITIALISED => {
            c"the monitor was not initialised at this address by aerofdi_monitor_init"
        }
        AEROFDI_STATUS_LENGTH => c"the number of sensor or input values is not the model's",
        AEROFDI_STATUS_BAD_TIME => c"the time is NaN or infinite",
        AEROFDI_STATUS_TIME_ORDER => c"the time is not after the previous step's",
        AEROFDI_STATUS_PANIC => c"internal error (a caught panic): please report it",
        _ => c"unknown status",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_becomes_a_status() {
        assert_eq!(guard(|| panic!("a bug")), AEROFDI_STATUS_PANIC);
        assert_eq!(guard(|| Err(AEROFDI_STATUS_LENGTH)), AEROFDI_STATUS_LENGTH);
        assert_eq!(guard(|| Ok(())), AEROFDI_STATUS_OK);
    }
}
