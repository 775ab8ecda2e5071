//! What the results say, as data: the summary table (sensor × method), the sensors that need
//! attention, and which of the paper's findings hold on the evaluated data. Everything here is
//! computed from an [`Evaluation`] and its [`ModelFile`]; the HTML only renders it.

use aerofdi_core::{Directions, Method};

use super::campaign_figures::method_label;
use crate::bridge::ModelBuffers;
use crate::evaluate::{Evaluation, FaultySensor, OnlinePoint};
use crate::model::ModelFile;

/// FIP level of the amplitude criterion (Table 5's criterion, §8).
pub const FIP_LEVEL: f64 = 80.0;

/// Validation RMSE (normalised units) from which a sensor's model explains nothing: a model that
/// predicts the mean has RMSE 1.
pub const NO_MODEL_RMSE: f64 = 0.9;

/// The paper's delay claim (§9): medium–large faults are declared within 3–4 s.
pub const PAPER_DELAY_S: f64 = 4.0;

/// One cell of the summary table: a faulty sensor and a method.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Cell {
    /// FIP at `−A_M` and `+A_M`, percent.
    pub fip_at_max: (f64, f64),
    /// Smallest `|A|` from which the FIP stays ≥ [`FIP_LEVEL`] on both signs.
    pub min_amplitude: Option<f64>,
    /// Mean isolation delay (ideal detection, eq 50) over `|A| ≥ A_M/2`, seconds.
    pub mean_delay_s: Option<f64>,
    /// End-to-end share of onsets at `±A_M` whose first declaration is the faulty sensor, at the
    /// weaker sign, percent.
    pub endtoend_correct_percent: Option<f64>,
}

impl Cell {
    /// The lower FIP of the two signs at `±A_M`.
    pub fn fip_at_max_lowest(&self) -> f64 {
        self.fip_at_max.0.min(self.fip_at_max.1)
    }
}

/// A row of the summary table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensorRow {
    pub sensor: usize,
    pub name: String,
    pub unit: String,
    pub max_fault: f64,
    /// In [`Method::ALL`] order.
    pub cells: [Cell; Method::COUNT],
    /// The best method(s) of the row, see [`best_methods`].
    pub best: Vec<Method>,
}

/// The first screen's table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    pub rows: Vec<SensorRow>,
    /// False declarations per flight hour on the clean flights, per method; `None`: not run.
    pub false_declarations_per_hour: Option<[f64; Method::COUNT]>,
}

/// A sensor that needs attention, with the number that shows it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Attention {
    pub sensor: String,
    pub message: String,
}

/// Whether a finding of the paper holds on the evaluated data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Holds {
    Yes,
    Partly,
    No,
    /// The campaign needed to check it was not run.
    NotChecked,
}

impl Holds {
    pub fn label(self) -> &'static str {
        match self {
            Holds::Yes => "holds",
            Holds::Partly => "holds in part",
            Holds::No => "does not hold",
            Holds::NotChecked => "not checked",
        }
    }
}

/// One of the paper's findings checked on the data.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperFinding {
    /// `a`–`d`.
    pub key: char,
    pub claim: &'static str,
    pub holds: Holds,
    /// The numbers, as a sentence.
    pub evidence: String,
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in values {
        sum += v;
        count += 1;
    }
    (count > 0).then(|| sum / count as f64)
}

/// FIP of `method` at `−A_M` and `+A_M` on `fault`.
pub fn fip_at_max(ev: &Evaluation, method: Method, fault: &FaultySensor) -> (f64, f64) {
    let curve = ev.fip_curve(method, fault.sensor);
    let at = |sign: f64| {
        curve
            .iter()
            .find(|(a, _)| *a == sign * fault.max_fault)
            .map_or(f64::NAN, |(_, fip)| *fip)
    };
    (at(-1.0), at(1.0))
}

/// Mean isolation delay of `method` on `fault` over the amplitudes `|A| ≥ A_M/2` where some
/// onset was isolated (ideal detection).
pub fn medium_large_delay(ev: &Evaluation, method: Method, fault: &FaultySensor) -> Option<f64> {
    let online = ev.online.as_ref()?;
    mean(
        online
            .iter()
            .filter(|p| {
                p.method == method
                    && p.sensor == fault.sensor
                    && p.amplitude.abs() >= fault.max_fault / 2.0
            })
            .filter_map(|p| p.mean_delay_s()),
    )
}

/// Share of the onsets with `|A| ≥ A_M/2` on `fault` counted by `count`, percent.
fn medium_large_share(
    ev: &Evaluation,
    method: Method,
    fault: &FaultySensor,
    count: impl Fn(&OnlinePoint) -> usize,
) -> Option<f64> {
    let online = ev.online.as_ref()?;
    let (mut counted, mut onsets) = (0usize, 0usize);
    for p in online.iter().filter(|p| {
        p.method == method && p.sensor == fault.sensor && p.amplitude.abs() >= fault.max_fault / 2.0
    }) {
        counted += count(p);
        onsets += p.onsets;
    }
    (onsets > 0).then(|| 100.0 * counted as f64 / onsets as f64)
}

/// Share of onsets with `|A| ≥ A_M/2` that `method` isolates within the window, percent.
pub fn medium_large_isolated(ev: &Evaluation, method: Method, fault: &FaultySensor) -> Option<f64> {
    medium_large_share(ev, method, fault, |p| p.isolated)
}

/// Share of onsets with `|A| ≥ A_M/2` where `method` declares another sensor first, percent.
pub fn medium_large_wrong(ev: &Evaluation, method: Method, fault: &FaultySensor) -> Option<f64> {
    medium_large_share(ev, method, fault, |p| p.wrong)
}

/// The smallest `|A|` from which the FIP stays ≥ [`FIP_LEVEL`] on both signs (the larger side).
pub fn min_amplitude_both_signs(
    ev: &Evaluation,
    method: Method,
    fault: &FaultySensor,
) -> Option<f64> {
    let (neg, pos) =
        crate::evaluate::offline::min_amplitude(&ev.fip_curve(method, fault.sensor), FIP_LEVEL);
    Some(neg?.max(pos?))
}

/// The best method(s) of a row: the smallest amplitude isolated at ≥ [`FIP_LEVEL`] % on both
/// signs; where none reaches it, the highest FIP at `±A_M`; ties are broken by the mean delay.
pub fn best_methods(cells: &[Cell; Method::COUNT]) -> Vec<Method> {
    let key = |c: &Cell| {
        (
            c.min_amplitude.unwrap_or(f64::INFINITY),
            -c.fip_at_max_lowest(),
            c.mean_delay_s.unwrap_or(f64::INFINITY),
        )
    };
    let best = Method::ALL
        .into_iter()
        .map(|m| key(&cells[m.index()]))
        .min_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let Some(best) = best else {
        return Vec::new();
    };
    Method::ALL
        .into_iter()
        .filter(|m| key(&cells[m.index()]) == best)
        .collect()
}

/// The summary table of `ev`.
pub fn summary(ev: &Evaluation) -> Summary {
    let rows = ev
        .faults
        .iter()
        .map(|f| {
            let cells = Method::ALL.map(|m| Cell {
                fip_at_max: fip_at_max(ev, m, f),
                min_amplitude: min_amplitude_both_signs(ev, m, f),
                mean_delay_s: medium_large_delay(ev, m, f),
                endtoend_correct_percent: endtoend_at_max(ev, m, f),
            });
            SensorRow {
                sensor: f.sensor,
                name: f.name.clone(),
                unit: f.unit.clone(),
                max_fault: f.max_fault,
                best: best_methods(&cells),
                cells,
            }
        })
        .collect();
    let false_declarations_per_hour = ev.false_alarms.as_ref().map(|rows| {
        Method::ALL.map(|m| {
            rows.iter()
                .find(|r| r.method == m)
                .map_or(f64::NAN, |r| r.declarations_per_hour())
        })
    });
    Summary {
        rows,
        false_declarations_per_hour,
    }
}

/// The end-to-end correct share at `−A_M` and `+A_M`, the smaller of the two.
fn endtoend_at_max(ev: &Evaluation, method: Method, f: &FaultySensor) -> Option<f64> {
    let points = ev.endtoend.as_ref()?;
    let at = |a: f64| {
        points
            .iter()
            .find(|p| p.method == method && p.sensor == f.sensor && p.amplitude == a)
            .map(|p| p.correct_percent())
    };
    Some(at(-f.max_fault)?.min(at(f.max_fault)?))
}

/// The sensor whose fault direction is closest to `i`'s in the transformed residual space, with
/// `|cos|`: the cosine of the normalised `w̄_ρi`, `w̄_ρj` (`w_ρ = W_t w`, eq 26) of the model the
/// core prepared, the quantity Maha-Tr and RBE-Tr isolate by (docs/method.md).
pub fn nearest_direction(directions: &Directions<'_>, i: usize) -> Option<(usize, f64)> {
    let n = directions.n();
    let rows = directions.wrho_bar();
    let wi = rows.get(i * n..(i + 1) * n)?;
    rows.chunks_exact(n)
        .enumerate()
        .filter(|(j, _)| *j != i)
        .map(|(j, wj)| (j, wj.iter().zip(wi).map(|(a, b)| a * b).sum::<f64>().abs()))
        .filter(|(_, c)| c.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// FIP at `±A_M` below which a sensor is listed as needing attention, percent.
pub const ATTENTION_FIP: f64 = 95.0;

/// Share of onsets at `|A| ≥ A_M/2` declared on another sensor from which a sensor is listed,
/// percent.
pub const ATTENTION_WRONG: f64 = 10.0;

/// Evaluation standard deviations between the bias and `A_M` below which the bias explains a
/// lost FIP.
pub const BIAS_MARGIN_STD: f64 = 3.0;

/// One line per sensor that needs attention, with the numbers that show it: no useful model, FIP
/// below [`ATTENTION_FIP`] at `±A_M` for every method (with what explains it, or that the bias
/// does not), wrong first declarations of medium–large faults, slow declarations.
pub fn attention(ev: &Evaluation, model: &ModelFile, summary: &Summary) -> Vec<Attention> {
    let mut out = Vec::new();
    for (i, s) in model.selection.iter().enumerate() {
        let mut parts = Vec::new();
        if let Some(v) = s.validation_rmse.filter(|v| *v >= NO_MODEL_RMSE) {
            parts.push(format!(
                "no static model (validation RMSE {v:.2}; 1 = predicting the mean)"
            ));
        }
        let row = summary
            .rows
            .iter()
            .zip(&ev.faults)
            .find(|(r, _)| r.sensor == i);
        if let Some((row, f)) = row {
            parts.extend(campaign_attention(ev, model, row, f));
        }
        if !parts.is_empty() {
            out.push(Attention {
                sensor: s.sensor.clone(),
                message: parts.join("; "),
            });
        }
    }
    out
}

fn campaign_attention(
    ev: &Evaluation,
    model: &ModelFile,
    row: &SensorRow,
    f: &FaultySensor,
) -> Vec<String> {
    let mut parts = Vec::new();
    let u = &f.unit;
    let (best_fip, best_method) = Method::ALL
        .into_iter()
        .map(|m| (row.cells[m.index()].fip_at_max_lowest(), m))
        .fold((f64::NEG_INFINITY, Method::MahaPr), |a, b| {
            if b.0 > a.0 { b } else { a }
        });
    if best_fip < ATTENTION_FIP {
        let (mean, std) = f.evaluation_residual;
        let margin = (f.max_fault - mean.abs()) / std;
        let cause = if std >= f.max_fault {
            format!(
                "the fault-free residual on the evaluation flights is wider than A_M (std \
                 {std:.3} {u}, mean {mean:.3} {u})"
            )
        } else if margin < BIAS_MARGIN_STD {
            format!(
                "A_M is only {margin:.1} σ beyond the fault-free bias on the evaluation flights \
                 (mean {mean:.3} {u}, std {std:.3} {u})"
            )
        } else {
            // The campaign prepared this very model, so preparing it again cannot fail; were it
            // to, only this hint would be left out.
            let buffers = ModelBuffers::new(model);
            let mut storage = buffers.model_storage();
            let near = buffers
                .prepare(&mut storage)
                .ok()
                .and_then(|core| nearest_direction(&core.directions(), f.sensor))
                .map_or(String::new(), |(j, c)| {
                    format!(
                        "; nearest fault direction: {} (|cos| = {c:.2})",
                        model.sensors[j].name
                    )
                });
            format!(
                "the fault-free bias does not explain it, A_M being {margin:.1} evaluation σ \
                 beyond it{near}"
            )
        };
        parts.push(format!(
            "FIP at ±A_M = ±{} {u} is {best_fip:.1} % at best ({}): {cause}",
            f.max_fault,
            method_label(best_method)
        ));
    }
    if row.cells.iter().all(|c| c.min_amplitude.is_none()) {
        parts.push(format!(
            "no method keeps FIP ≥ {FIP_LEVEL} % on both signs up to A_M"
        ));
    }
    if let Some(online) = &ev.online {
        let worst_wrong = online
            .iter()
            .filter(|p| p.sensor == f.sensor && p.amplitude.abs() >= f.max_fault / 2.0)
            .map(|p| (p.wrong_percent(), p.method, p.amplitude))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((w, m, a)) = worst_wrong.filter(|(w, ..)| *w >= ATTENTION_WRONG) {
            parts.push(format!(
                "{} declares another sensor first on {w:.0} % of the onsets at A = {a:.3} {u}",
                method_label(m)
            ));
        }
        let fastest = row
            .cells
            .iter()
            .filter_map(|c| c.mean_delay_s)
            .fold(f64::INFINITY, f64::min);
        if fastest > PAPER_DELAY_S {
            parts.push(if fastest.is_finite() {
                format!("medium–large faults take {fastest:.2} s to declare at best")
            } else {
                "no medium–large fault is declared within the window".to_string()
            });
        }
    }
    parts
}

/// (a)–(d): which of the paper's findings hold on the evaluated data.
pub fn paper_findings(ev: &Evaluation, summary: &Summary) -> Vec<PaperFinding> {
    vec![
        large_faults_isolated(summary),
        transformed_beat_primary(ev),
        declared_within_seconds(ev),
        rbe_tr_fastest(ev),
    ]
}

fn holds_if(count: usize, total: usize) -> Holds {
    if total == 0 {
        Holds::NotChecked
    } else if count == total {
        Holds::Yes
    } else if count == 0 {
        Holds::No
    } else {
        Holds::Partly
    }
}

fn large_faults_isolated(summary: &Summary) -> PaperFinding {
    let mut full = 0;
    let mut lowest: Option<(f64, Method, &str)> = None;
    let mut full_rows = 0;
    let mut near_full = 0;
    for row in &summary.rows {
        let mut row_full = true;
        for m in Method::ALL {
            let v = row.cells[m.index()].fip_at_max_lowest();
            near_full += usize::from(v >= 99.0);
            if v == 100.0 {
                full += 1;
            } else {
                row_full = false;
            }
            if lowest.is_none_or(|(l, ..)| v < l) {
                lowest = Some((v, m, row.name.as_str()));
            }
        }
        full_rows += usize::from(row_full);
    }
    let total = Method::COUNT * summary.rows.len();
    let evidence = if full == total {
        format!(
            "at ±A_M every method isolates the faulty sensor on 100 % of the samples, on all {} \
             sensor(s)",
            summary.rows.len()
        )
    } else {
        let (v, m, name) = lowest.unwrap_or((f64::NAN, Method::MahaPr, "?"));
        format!(
            "{full} of {total} sensor–method pairs reach 100 % at both ±A_M ({full_rows} of {} \
             sensors with every method), {near_full} reach ≥ 99 %; the lowest is {} on {name} at \
             {v:.1} %",
            summary.rows.len(),
            method_label(m)
        )
    };
    PaperFinding {
        key: 'a',
        claim: "large faults are isolated on 100 % of the samples (FIP at ±A_M, §8)",
        holds: holds_if(full, total),
        evidence,
    }
}

fn transformed_beat_primary(ev: &Evaluation) -> PaperFinding {
    // Per sensor and pair (Maha, RBE): the transformed method's mean FIP over all amplitudes
    // against the primary one's.
    let mean_fip =
        |m: Method, i: usize| mean(ev.fip_curve(m, i).into_iter().map(|(_, v)| v)).unwrap_or(0.0);
    let (mut wins, mut total) = (0usize, 0usize);
    let mut parts = Vec::new();
    for (pr, tr) in [
        (Method::MahaPr, Method::MahaTr),
        (Method::RbePr, Method::RbeTr),
    ] {
        let (mut sum_pr, mut sum_tr) = (0.0, 0.0);
        for f in &ev.faults {
            let (p, t) = (mean_fip(pr, f.sensor), mean_fip(tr, f.sensor));
            sum_pr += p;
            sum_tr += t;
            total += 1;
            wins += usize::from(t >= p);
        }
        let k = ev.faults.len().max(1) as f64;
        parts.push(format!(
            "{} {:.1} % vs {} {:.1} %",
            method_label(tr),
            sum_tr / k,
            method_label(pr),
            sum_pr / k
        ));
    }
    PaperFinding {
        key: 'b',
        claim: "the transformed residuals isolate better than the primary ones (Fig. 4–6)",
        holds: holds_if(wins, total),
        evidence: format!(
            "the transformed method's mean FIP over all amplitudes is at least the primary one's \
             on {wins} of {total} sensor–pair comparisons; averaged over the sensors: {}",
            parts.join(", ")
        ),
    }
}

fn declared_within_seconds(ev: &Evaluation) -> PaperFinding {
    if ev.online.is_none() {
        return PaperFinding {
            key: 'c',
            claim: "medium–large faults are declared within 3–4 s (Fig. 13–15)",
            holds: Holds::NotChecked,
            evidence: "the online campaign was skipped".into(),
        };
    }
    let (mut within, mut total) = (0usize, 0usize);
    let mut slowest: Option<(f64, Method, &str)> = None;
    let mut never = Vec::new();
    for f in &ev.faults {
        for m in Method::ALL {
            total += 1;
            match medium_large_delay(ev, m, f) {
                Some(d) => {
                    within += usize::from(d <= PAPER_DELAY_S);
                    if slowest.is_none_or(|(s, ..)| d > s) {
                        slowest = Some((d, m, f.name.as_str()));
                    }
                }
                None => never.push(format!("{} on {}", method_label(m), f.name)),
            }
        }
    }
    let isolated = mean(
        ev.faults
            .iter()
            .flat_map(|f| Method::ALL.map(|m| medium_large_isolated(ev, m, f)))
            .flatten(),
    )
    .unwrap_or(0.0);
    let mut evidence = format!(
        "for |A| ≥ A_M/2, {within} of {total} sensor–method pairs have a mean delay ≤ \
         {PAPER_DELAY_S} s"
    );
    if let Some((d, m, name)) = slowest {
        evidence += &format!("; the slowest is {} on {name} at {d:.2} s", method_label(m));
    }
    if !never.is_empty() {
        evidence += &format!("; never declared: {}", never.join(", "));
    }
    evidence += &format!(
        "; {isolated:.1} % of these onsets are declared within the {} s window (ideal detection)",
        ev.window_samples as f64 * ev.sample_time
    );
    PaperFinding {
        key: 'c',
        claim: "medium–large faults are declared within 3–4 s (Fig. 13–15)",
        holds: holds_if(within, total),
        evidence,
    }
}

fn rbe_tr_fastest(ev: &Evaluation) -> PaperFinding {
    let claim = "RBE-Tr has the shortest isolation delays (§9)";
    if ev.online.is_none() {
        return PaperFinding {
            key: 'd',
            claim,
            holds: Holds::NotChecked,
            evidence: "the online campaign was skipped".into(),
        };
    }
    let mut fastest = [0usize; Method::COUNT];
    let mut delay_sums = [(0.0, 0usize); Method::COUNT];
    for f in &ev.faults {
        let delays = Method::ALL.map(|m| medium_large_delay(ev, m, f));
        let best = delays
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        for m in Method::ALL {
            if let Some(d) = delays[m.index()] {
                fastest[m.index()] += usize::from(d == best);
                delay_sums[m.index()].0 += d;
                delay_sums[m.index()].1 += 1;
            }
        }
    }
    let parts: Vec<String> = Method::ALL
        .into_iter()
        .map(|m| {
            let (sum, count) = delay_sums[m.index()];
            let mean = if count > 0 {
                format!("{:.2} s", sum / count as f64)
            } else {
                "—".to_string()
            };
            format!(
                "{} fastest on {}, mean {mean} over the {count} sensor(s) it declares",
                method_label(m),
                fastest[m.index()]
            )
        })
        .collect();
    let rbe_tr = fastest[Method::RbeTr.index()];
    let holds = holds_if(rbe_tr, ev.faults.len());
    let mut evidence = format!(
        "RBE-Tr is the fastest on {rbe_tr} of {} sensors (mean delay for |A| ≥ A_M/2, per \
         sensor in the summary table): {}",
        ev.faults.len(),
        parts.join("; ")
    );
    let maha_fastest = fastest[Method::MahaPr.index()] + fastest[Method::MahaTr.index()];
    let rbe_fastest = fastest[Method::RbePr.index()] + rbe_tr;
    // The explanation below is that of distance methods faster than RBE: only then is it given.
    if holds != Holds::Yes && maha_fastest > rbe_fastest {
        let shares: Vec<String> = Method::ALL
            .into_iter()
            .map(|m| {
                let wrong = mean(
                    ev.faults
                        .iter()
                        .filter_map(|f| medium_large_wrong(ev, m, f)),
                );
                format!("{} {:.1} %", method_label(m), wrong.unwrap_or(f64::NAN))
            })
            .collect();
        evidence += &format!(
            ". Why: the distance methods' errors are squared distances divided by their mean \
             fault-free value (eq 41, ẽ = e/ē), so under a fault ẽ of the faulty sensor falls \
             far below 1 and its belief reaches the threshold within a few samples; the RBE \
             errors are norms divided by the second-smallest error of the same sample, a ratio \
             that stays near the sine ratio of neighbouring fault directions. Share of the \
             onsets with |A| ≥ A_M/2 where another sensor is declared first: {}",
            shares.join(", ")
        );
    }
    PaperFinding {
        key: 'd',
        claim,
        holds,
        evidence,
    }
}
