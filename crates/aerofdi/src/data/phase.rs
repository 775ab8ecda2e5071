//! Flight phases: the persistence applied to the sample rule.
//!
//! With `r[k]` the rule at grid row `k` (all conditions hold; a comparison with a missing value is
//! false) and runs measured as *samples × sample_time*:
//! 1. every maximal run of rule-false rows that has rule-true rows on both sides and lasts less
//!    than `bridge_gaps_s` becomes part of the phase (a short glitch does not split a flight);
//! 2. every maximal run of phase rows (after step 1) lasting less than `min_duration_s` is dropped;
//! 3. a row of the phase is used only when none of its sensors, inputs or rule signals is missing
//!    (done by the caller): bridging never makes a missing sample usable.
//!
//! With both settings 0 the phase is the rule itself.

/// The phase mask of `rule` (see the module doc).
pub fn phases(
    rule: &[bool],
    sample_time: f64,
    min_duration_s: f64,
    bridge_gaps_s: f64,
) -> Vec<bool> {
    let mut phase = rule.to_vec();
    let shorter = |len: usize, limit: f64| (len as f64) * sample_time < limit * (1.0 - 1e-9);
    if bridge_gaps_s > 0.0 {
        for (start, end) in runs(&phase, false) {
            let inside = start > 0 && end < phase.len();
            if inside && shorter(end - start, bridge_gaps_s) {
                phase[start..end].fill(true);
            }
        }
    }
    if min_duration_s > 0.0 {
        for (start, end) in runs(&phase, true) {
            if shorter(end - start, min_duration_s) {
                phase[start..end].fill(false);
            }
        }
    }
    phase
}

/// Maximal runs `[start, end)` of `value` in `mask`.
fn runs(mask: &[bool], value: bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < mask.len() {
        if mask[k] != value {
            k += 1;
            continue;
        }
        let start = k;
        while k < mask.len() && mask[k] == value {
            k += 1;
        }
        out.push((start, k));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(s: &str) -> Vec<bool> {
        s.chars().map(|c| c == '#').collect()
    }

    fn show(m: &[bool]) -> String {
        m.iter().map(|&b| if b { '#' } else { '.' }).collect()
    }

    fn run(rule: &str, min: f64, bridge: f64) -> String {
        show(&phases(&mask(rule), 1.0, min, bridge))
    }

    #[test]
    fn without_settings_the_phase_is_the_rule() {
        assert_eq!(run("..##.#..###", 0.0, 0.0), "..##.#..###");
    }

    #[test]
    fn short_runs_are_dropped() {
        // Runs of 2, 1 and 3 samples at 1 s: min 3 s keeps only the last.
        assert_eq!(run("..##.#..###", 3.0, 0.0), "........###");
        // Exactly the minimum is kept.
        assert_eq!(run("###.##", 3.0, 0.0), "###...");
    }

    #[test]
    fn short_gaps_inside_are_bridged_before_the_duration_test() {
        // Gaps of 1 and 2 samples; bridge < 2 s fills the first only.
        assert_eq!(run("##.##..##", 0.0, 2.0), "#####..##");
        // Bridged, the first run lasts 5 s and survives min 4 s; the last (2 s) does not.
        assert_eq!(run("##.##..##", 4.0, 2.0), "#####....");
    }

    #[test]
    fn leading_and_trailing_false_runs_are_never_bridged() {
        assert_eq!(run(".##.", 0.0, 10.0), ".##.");
        assert_eq!(run("....", 0.0, 10.0), "....");
    }

    #[test]
    fn durations_use_the_sample_time() {
        let rule = mask("#####.....#####");
        // 0.1 s samples: runs of 0.5 s; a 0.5 s gap is not shorter than 0.5 s.
        assert_eq!(show(&phases(&rule, 0.1, 0.0, 0.5)), "#####.....#####");
        assert_eq!(show(&phases(&rule, 0.1, 0.0, 0.51)), "###############");
        assert_eq!(show(&phases(&rule, 0.1, 0.51, 0.0)), "...............");
        assert_eq!(show(&phases(&rule, 0.1, 0.5, 0.0)), "#####.....#####");
    }
}
