//! SVG figures of a fitted model: RMSE against the number of regressors (Fig. 2) and the RMSE of
//! each sensor's model (Fig. 3).

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::{Error, FigureErrorKind, Result};
use crate::model::ModelFile;

/// Colour of the training flights.
pub const TRAIN: RGBColor = RGBColor(31, 119, 180);
/// Colour of the validation flights.
pub const VALIDATION: RGBColor = RGBColor(214, 39, 40);

/// The largest magnitude an axis reaches: values beyond it (a 1e308 amplitude, an infinite
/// RMSE) are drawn at the edge, so the axis width stays finite.
const AXIS_LIMIT: f64 = 1e300;

/// The range of an axis from the data's `lo` and `hi`, safe for plotters whatever the input: the
/// range itself when both ends are finite and it is wide enough for tick marks; otherwise
/// non-finite ends are clamped to ±[`AXIS_LIMIT`] (NaN to the other end) and a range narrower
/// than a millionth of its magnitude is widened about its centre. Without it a huge or infinite
/// value sends plotters' tick search into an endless loop (ticks that no longer move the value).
pub(crate) fn axis(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let clamp = |v: f64, other: f64| {
        let v = if v.is_nan() { other } else { v };
        if v.is_nan() {
            0.0
        } else {
            v.clamp(-AXIS_LIMIT, AXIS_LIMIT)
        }
    };
    let (lo, hi) = (clamp(lo, hi), clamp(hi, lo));
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let magnitude = lo.abs().max(hi.abs());
    let least = (1e-6 * magnitude).max(1e-12);
    if hi - lo >= least {
        return lo..hi;
    }
    let centre = 0.5 * (lo + hi);
    let half = least.max(1e-6 * centre.abs()).max(0.5 * (hi - lo));
    (centre - half).max(-AXIS_LIMIT)..(centre + half).min(AXIS_LIMIT)
}

/// `v` drawn on an axis `range` from [`axis`]: clamped to it (plotters panics or loops on points
/// far outside its range); NaN at the bottom.
pub(crate) fn within(range: &std::ops::Range<f64>, v: f64) -> f64 {
    if v.is_nan() {
        range.start
    } else {
        v.clamp(range.start, range.end)
    }
}

/// Writes both fit figures next to `model_path` and returns their paths.
pub fn write_fit_figures(model: &ModelFile, model_path: &Path) -> Result<Vec<PathBuf>> {
    let stem = model_path
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    let dir = model_path.parent().unwrap_or(Path::new("."));
    let fig2 = dir.join(format!("{stem}.rmse-vs-regressors.svg"));
    let fig3 = dir.join(format!("{stem}.rmse-per-sensor.svg"));
    rmse_vs_regressors(model, &fig2)?;
    rmse_per_sensor(model, &fig3)?;
    Ok(vec![fig2, fig3])
}

fn figure_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Figure {
        path: path.to_path_buf(),
        kind: FigureErrorKind::Drawing { message },
    }
}

/// Fig. 2 written to `path` (see [`rmse_vs_regressors_svg`]).
pub fn rmse_vs_regressors(model: &ModelFile, path: &Path) -> Result<()> {
    let svg = rmse_vs_regressors_svg(model).map_err(|e| relocate(e, path))?;
    std::fs::write(path, svg).map_err(|e| Error::io(path, e))
}

/// Fig. 3 written to `path` (see [`rmse_per_sensor_svg`]).
pub fn rmse_per_sensor(model: &ModelFile, path: &Path) -> Result<()> {
    let svg = rmse_per_sensor_svg(model).map_err(|e| relocate(e, path))?;
    std::fs::write(path, svg).map_err(|e| Error::io(path, e))
}

/// A figure error of an SVG drawn in memory, renamed after the file it was meant for.
fn relocate(e: Error, path: &Path) -> Error {
    match e {
        Error::Figure { kind, .. } => Error::Figure {
            path: path.to_path_buf(),
            kind,
        },
        other => other,
    }
}

/// Fig. 2 as an SVG document: one panel per sensor, training and validation RMSE of the nested
/// models along the entering order, with the chosen size marked.
pub fn rmse_vs_regressors_svg(model: &ModelFile) -> Result<String> {
    let n = model.selection.len();
    let cols = 4.min(n.max(1));
    let rows = n.div_ceil(cols);
    let size = (300 * cols as u32, 230 * rows as u32 + 40);
    let path = Path::new("rmse-vs-regressors.svg");
    let err = figure_error(path);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (title, body) = root.split_vertically(40);
        title
            .titled(
                "RMSE of the nested models vs number of regressors (blue: training, red: validation)",
                ("sans-serif", 18),
            )
            .map_err(|e| err(e.to_string()))?;
        let panels = body.split_evenly((rows, cols));
        for (s, area) in model.selection.iter().zip(panels.iter()) {
            let k_max = s.train_rmse_by_size.len().saturating_sub(1).max(1);
            let y_max = s
                .train_rmse_by_size
                .iter()
                .chain(&s.validation_rmse_by_size)
                .fold(0.0f64, |m, &v| m.max(v))
                .max(1e-6)
                * 1.05;
            let y = axis(0.0, y_max);
            let mut chart = ChartBuilder::on(area)
                .caption(&s.sensor, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(45)
                .build_cartesian_2d(0f64..k_max as f64, y.clone())
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("regressors")
                .y_desc("RMSE")
                .x_labels(k_max.min(10) + 1)
                .x_label_formatter(&|x| format!("{x:.0}"))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for (values, color) in [
                (&s.train_rmse_by_size, TRAIN),
                (&s.validation_rmse_by_size, VALIDATION),
            ] {
                let points: Vec<(f64, f64)> = values
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| (k as f64, within(&y, v)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?;
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 2, color.filled())))
                    .map_err(|e| err(e.to_string()))?;
            }
            let chosen = s.regressors.len() as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(chosen, 0.0), (chosen, y.end)],
                    BLACK.mix(0.4).stroke_width(1),
                )))
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}

/// Fig. 3 as an SVG document: training and validation RMSE of each sensor's chosen model, as
/// grouped bars.
pub fn rmse_per_sensor_svg(model: &ModelFile) -> Result<String> {
    let n = model.selection.len();
    let path = Path::new("rmse-per-sensor.svg");
    let err = figure_error(path);
    let width = (115 * n as u32 + 140).max(500);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let y_max = model
            .selection
            .iter()
            .flat_map(|s| [Some(s.train_rmse), s.validation_rmse])
            .flatten()
            .fold(0.0f64, f64::max)
            .max(1e-6)
            * 1.1;
        let names: Vec<String> = model.selection.iter().map(|s| s.sensor.clone()).collect();
        let y = axis(0.0, y_max);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "RMSE of each sensor's model (blue: training, red: validation; normalised units)",
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), y.clone())
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 1e-6 && k >= 0.0 {
                    names.get(k as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_label_style(("sans-serif", 11))
            .y_desc("RMSE")
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for (k, s) in model.selection.iter().enumerate() {
            let x = k as f64;
            let mut bars = vec![Rectangle::new(
                [(x - 0.38, 0.0), (x - 0.02, within(&y, s.train_rmse))],
                TRAIN.filled(),
            )];
            if let Some(v) = s.validation_rmse {
                bars.push(Rectangle::new(
                    [(x + 0.02, 0.0), (x + 0.38, within(&y, v))],
                    VALIDATION.filled(),
                ));
            }
            chart.draw_series(bars).map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Draws a chart with its mesh and a line through `(x.0, y.0)`, `(x.1, y.1)` and the origin
    /// (each point [`within`] the axes) on `axis(x…)` × `axis(y…)`, as every figure does; fails
    /// if plotters errs, panics or does not finish within 20 s (a hang).
    fn draws(x: (f64, f64), y: (f64, f64)) {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut svg = String::new();
            let result = (|| -> std::result::Result<(), String> {
                let root = SVGBackend::with_string(&mut svg, (320, 200)).into_drawing_area();
                let (xr, yr) = (axis(x.0, x.1), axis(y.0, y.1));
                let mut chart = ChartBuilder::on(&root)
                    .x_label_area_size(30)
                    .y_label_area_size(40)
                    .build_cartesian_2d(xr.clone(), yr.clone())
                    .map_err(|e| e.to_string())?;
                chart
                    .configure_mesh()
                    .x_labels(5)
                    .y_labels(4)
                    .draw()
                    .map_err(|e| e.to_string())?;
                let line = [(x.0, y.0), (x.1, y.1), (0.0, 0.0)]
                    .map(|(a, b)| (within(&xr, a), within(&yr, b)));
                chart
                    .draw_series(LineSeries::new(line, BLACK.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                root.present().map_err(|e| e.to_string())
            })();
            let _ = tx.send(result);
        });
        match rx.recv_timeout(std::time::Duration::from_secs(20)) {
            Ok(result) => assert_eq!(result, Ok(()), "{x:?} {y:?}"),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                panic!("drawing {x:?} × {y:?} did not finish in 20 s")
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                panic!("drawing {x:?} × {y:?} panicked")
            }
        }
    }

    fn extreme() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::NAN),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(1e200),
            Just(-1e308),
            Just(0.0),
            Just(f64::MIN_POSITIVE),
            -1e300..1e300f64,
            -10.0..10.0f64,
        ]
    }

    #[test]
    fn an_axis_of_ordinary_data_is_the_data_range() {
        assert_eq!(axis(-2.0, 2.0), -2.0..2.0);
        assert_eq!(axis(0.0, 1e-6), 0.0..1e-6);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn an_axis_is_finite_ordered_and_wide(lo in extreme(), hi in extreme()) {
            let r = axis(lo, hi);
            prop_assert!(r.start.is_finite() && r.end.is_finite());
            prop_assert!(r.end > r.start);
            prop_assert!((r.end - r.start).is_finite());
            prop_assert!(r.end - r.start >= 1e-7 * r.start.abs().max(r.end.abs()));
        }

        #[test]
        fn figures_of_extreme_ranges_are_drawn_without_hanging(
            x0 in extreme(), x1 in extreme(), y0 in extreme(), y1 in extreme()
        ) {
            draws((x0, x1), (y0, y1));
        }
    }
}
