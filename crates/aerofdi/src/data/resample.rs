//! Resampling a signal's own samples onto the common grid of a log.
//!
//! A grid time `t` gets a value only inside the signal's time range, and only when the samples
//! around it are close enough (`max_gap_s`):
//! - `linear`: at a sample's own time its value; between samples `t_i < t < t_{i+1}` the straight
//!   line, unless `t_{i+1} − t_i > max_gap_s`; before the first or after the last sample: missing;
//! - `hold`: the latest sample with `t_i ≤ t`, unless `t − t_i > max_gap_s`; before the first
//!   sample: missing.
//!
//! Missing is NaN; a NaN sample makes the grid values that depend on it NaN too.

use crate::config::Resample;

/// Times closer than this (1 ns, far below the µs resolution of the logs) are the same time.
pub const SAME_TIME_S: f64 = 1e-9;

/// The grid `start + k·dt`, `k = 0, 1, …` up to `end` (each time computed from `k`, not summed).
pub fn grid(start: f64, end: f64, dt: f64) -> Vec<f64> {
    let steps = ((end - start) / dt + 1e-9).floor();
    let n = if steps.is_finite() && steps >= 0.0 {
        steps as usize + 1
    } else {
        0
    };
    (0..n).map(|k| start + k as f64 * dt).collect()
}

/// Values of the samples `(times, values)` at the increasing `grid` times; `times` must be
/// non-decreasing (see [`sort_samples`]).
pub fn resample(
    times: &[f64],
    values: &[f64],
    grid: &[f64],
    method: Resample,
    max_gap_s: f64,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.len());
    // `next` = number of samples with time <= t (grid increases, so it only grows).
    let mut next = 0usize;
    for &t in grid {
        while next < times.len() && times[next] <= t + SAME_TIME_S {
            next += 1;
        }
        let v = if next == 0 {
            f64::NAN
        } else {
            let i = next - 1;
            match method {
                Resample::Hold => {
                    if t - times[i] <= max_gap_s {
                        values[i]
                    } else {
                        f64::NAN
                    }
                }
                Resample::Linear => {
                    if (times[i] - t).abs() <= SAME_TIME_S {
                        values[i]
                    } else if next == times.len() || times[next] - times[i] > max_gap_s {
                        f64::NAN
                    } else {
                        let w = (t - times[i]) / (times[next] - times[i]);
                        values[i] + w * (values[next] - values[i])
                    }
                }
            }
        };
        out.push(v);
    }
    out
}

/// Orders samples by time (stable); of samples with equal times the last one logged is kept.
pub fn sort_samples(times: &mut Vec<f64>, values: &mut Vec<f64>) {
    if times.windows(2).all(|w| w[0] < w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..times.len()).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
    let mut t = Vec::with_capacity(order.len());
    let mut v = Vec::with_capacity(order.len());
    for k in order {
        if t.last() == Some(&times[k]) {
            t.pop();
            v.pop();
        }
        t.push(times[k]);
        v.push(values[k]);
    }
    *times = t;
    *values = v;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x.is_nan() && y.is_nan()) || (x - y).abs() < 1e-12)
    }

    #[test]
    fn the_grid_includes_the_end_when_it_falls_on_a_step() {
        assert_eq!(grid(1.0, 1.3, 0.1).len(), 4);
        assert_eq!(grid(1.0, 1.35, 0.1).len(), 4);
        assert_eq!(grid(2.0, 2.0, 0.1), vec![2.0]);
    }

    #[test]
    fn linear_interpolates_on_uneven_times() {
        let (t, v) = ([0.0, 0.3, 0.4, 1.0], [0.0, 3.0, 1.0, 7.0]);
        let g = [-0.1, 0.0, 0.1, 0.35, 0.4, 0.7, 1.0, 1.1];
        let r = resample(&t, &v, &g, Resample::Linear, 1.0);
        let nan = f64::NAN;
        assert!(same(&r, &[nan, 0.0, 1.0, 2.0, 1.0, 4.0, 7.0, nan]), "{r:?}");
    }

    #[test]
    fn hold_keeps_the_latest_sample() {
        let (t, v) = ([0.0, 0.3, 0.4, 1.0], [0.0, 3.0, 1.0, 7.0]);
        let g = [-0.1, 0.0, 0.29, 0.35, 0.99, 1.0, 1.2, 1.6];
        let r = resample(&t, &v, &g, Resample::Hold, 0.5);
        let nan = f64::NAN;
        // 0.99 is 0.59 s after the sample at 0.4: missing; 1.6 is 0.6 s after the last.
        assert!(same(&r, &[nan, 0.0, 0.0, 3.0, nan, 7.0, 7.0, nan]), "{r:?}");
    }

    #[test]
    fn gaps_longer_than_the_limit_are_missing() {
        let (t, v) = ([0.0, 0.1, 2.0, 2.1], [1.0, 1.0, 5.0, 5.0]);
        let g = grid(0.0, 2.1, 0.1);
        let r = resample(&t, &v, &g, Resample::Linear, 0.5);
        let missing = r.iter().filter(|x| x.is_nan()).count();
        assert_eq!(missing, 18, "{r:?}"); // 0.2 … 1.9
        assert!(r[1] == 1.0 && r[20] == 5.0);
        // With a limit above the gap it is interpolated.
        let r = resample(&t, &v, &g, Resample::Linear, 2.0);
        assert!(r.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn nan_samples_make_their_neighbourhood_missing() {
        let (t, v) = ([0.0, 1.0, 2.0], [0.0, f64::NAN, 2.0]);
        let r = resample(&t, &v, &[0.0, 0.5, 1.5, 2.0], Resample::Linear, 5.0);
        assert!(r[0] == 0.0 && r[1].is_nan() && r[2].is_nan() && r[3] == 2.0);
    }

    #[test]
    fn samples_are_sorted_and_duplicates_keep_the_last() {
        let mut t = vec![0.0, 2.0, 1.0, 2.0];
        let mut v = vec![0.0, 20.0, 10.0, 21.0];
        sort_samples(&mut t, &mut v);
        assert_eq!(t, vec![0.0, 1.0, 2.0]);
        assert_eq!(v, vec![0.0, 10.0, 21.0]);
    }
}
