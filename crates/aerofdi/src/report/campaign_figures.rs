//! SVG figures of the campaigns, as strings (for files and for inlining in the report): FIP and
//! RFRE against the amplitude (Fig. 4–9), the isolation delay against the amplitude
//! (Fig. 13–15) and the belief traces (Fig. 10–12).

use aerofdi_core::Method;
use plotters::prelude::*;

use super::figures::{axis, within};
use crate::error::{Error, EvaluateErrorKind, FigureErrorKind, Result};
use crate::evaluate::{Evaluation, FaultySensor};

/// One colour per method, in [`Method::ALL`] order.
pub const METHOD_COLORS: [RGBColor; Method::COUNT] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Colours of the six trace amplitudes.
const TRACE_COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
];

/// A line of a figure: label, colour, width and points; `None` values break the line.
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    pub width: u32,
    pub points: Vec<(f64, Option<f64>)>,
}

/// Axes and texts of a line figure.
pub struct LineFigure<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    pub x_range: (f64, f64),
    /// Values above the top are drawn at the top (the title says so when it matters).
    pub y_range: (f64, f64),
    pub series: Vec<Series>,
}

fn figure_error(name: &str) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Figure {
        path: name.into(),
        kind: FigureErrorKind::Drawing { message },
    }
}

/// Draws `fig` as an SVG document of 640 × 400 pixels.
pub fn line_svg(fig: &LineFigure<'_>) -> Result<String> {
    let err = figure_error(fig.title);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (x0, x1) = fig.x_range;
        let (y0, y1) = fig.y_range;
        let (xr, yr) = (axis(x0, x1), axis(y0, y1));
        let mut chart = ChartBuilder::on(&root)
            .caption(fig.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(55)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(fig.x_desc)
            .y_desc(fig.y_desc)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for s in &fig.series {
            let (color, width) = (s.color, s.width);
            let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &(x, y) in &s.points {
                match y {
                    Some(y) if y.is_finite() && x.is_finite() => {
                        if let Some(seg) = segments.last_mut() {
                            seg.push((within(&xr, x), within(&yr, y)));
                        }
                    }
                    _ => segments.push(Vec::new()),
                }
            }
            segments.retain(|seg| !seg.is_empty());
            // The first segment carries the legend entry; an empty series still gets one.
            let first = segments.first().cloned().unwrap_or_default();
            chart
                .draw_series(LineSeries::new(first, color.stroke_width(s.width)))
                .map_err(|e| err(e.to_string()))?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(width))
                });
            for seg in segments.iter().skip(1) {
                chart
                    .draw_series(LineSeries::new(seg.clone(), color.stroke_width(s.width)))
                    .map_err(|e| err(e.to_string()))?;
            }
            let dots = segments.iter().flatten().copied();
            chart
                .draw_series(dots.map(|p| Circle::new(p, 2, color.filled())))
                .map_err(|e| err(e.to_string()))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}

/// Line width per method in the FIP figures: Maha-Tr is drawn wide under RBE-Tr, since the two
/// isolate alike (docs/method.md) and their FIP curves coincide.
fn method_width(m: Method) -> u32 {
    if m == Method::MahaTr { 5 } else { 2 }
}

/// The display name of a method (`Maha-Pr`, …).
pub fn method_label(method: Method) -> String {
    match method {
        Method::MahaPr => "Maha-Pr",
        Method::MahaTr => "Maha-Tr",
        Method::RbePr => "RBE-Pr",
        Method::RbeTr => "RBE-Tr",
    }
    .to_string()
}

fn unit_suffix(f: &FaultySensor) -> String {
    if f.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", f.unit)
    }
}

/// Fig. 4–6: FIP of the four methods against the amplitude for `fault`.
pub fn fip_svg(ev: &Evaluation, fault: &FaultySensor) -> Result<String> {
    let series = Method::ALL
        .into_iter()
        .map(|m| Series {
            label: method_label(m),
            color: METHOD_COLORS[m.index()],
            width: method_width(m),
            points: ev
                .fip_curve(m, fault.sensor)
                .into_iter()
                .map(|(a, f)| (a, Some(f)))
                .collect(),
        })
        .collect();
    line_svg(&LineFigure {
        title: &format!("Fault isolation percentage, faults on {}", fault.name),
        x_desc: &format!("fault amplitude{}", unit_suffix(fault)),
        y_desc: "FIP [%]",
        x_range: (-fault.max_fault * 1.02, fault.max_fault * 1.02),
        y_range: (0.0, 100.5),
        series,
    })
}

/// Largest RFRE drawn; larger values are drawn at this level.
pub const RFRE_TOP: f64 = 100.0;

/// Fig. 7–9: RFRE of the four methods against the amplitude for `fault`.
pub fn rfre_svg(ev: &Evaluation, fault: &FaultySensor) -> Result<String> {
    let series = Method::ALL
        .into_iter()
        .map(|m| Series {
            label: method_label(m),
            color: METHOD_COLORS[m.index()],
            width: 2,
            points: ev
                .offline
                .iter()
                .filter(|p| p.method == m && p.sensor == fault.sensor)
                .map(|p| (p.amplitude, p.rfre_percent()))
                .collect(),
        })
        .collect();
    line_svg(&LineFigure {
        title: &format!(
            "Relative fault reconstruction error, {} (clipped at {RFRE_TOP} %)",
            fault.name
        ),
        x_desc: &format!("fault amplitude{}", unit_suffix(fault)),
        y_desc: "RFRE [%]",
        x_range: (-fault.max_fault * 1.02, fault.max_fault * 1.02),
        y_range: (0.0, RFRE_TOP),
        series,
    })
}

/// Fig. 13–15: mean isolation delay against the amplitude (no point: nothing isolated).
pub fn delay_svg(ev: &Evaluation, fault: &FaultySensor) -> Result<String> {
    let Some(online) = &ev.online else {
        return Err(Error::evaluate(EvaluateErrorKind::NoOnlineCampaign));
    };
    let window = ev.window_samples as f64 * ev.sample_time;
    let series = Method::ALL
        .into_iter()
        .map(|m| Series {
            label: method_label(m),
            color: METHOD_COLORS[m.index()],
            width: 2,
            points: online
                .iter()
                .filter(|p| p.method == m && p.sensor == fault.sensor)
                .map(|p| (p.amplitude, p.mean_delay_s()))
                .collect(),
        })
        .collect();
    line_svg(&LineFigure {
        title: &format!("Mean isolation delay, faults on {}", fault.name),
        x_desc: &format!("fault amplitude{}", unit_suffix(fault)),
        y_desc: "delay [s]",
        x_range: (-fault.max_fault * 1.02, fault.max_fault * 1.02),
        y_range: (0.0, window),
        series,
    })
}

/// Fig. 10–12: the faulty sensor's belief after the onset for the trace amplitudes.
pub fn trace_svg(ev: &Evaluation, fault: &FaultySensor) -> Result<String> {
    let window = ev.window_samples as f64 * ev.sample_time;
    let traces: Vec<_> = ev
        .traces
        .iter()
        .filter(|t| t.sensor == fault.sensor)
        .collect();
    let method = traces
        .first()
        .map_or(ev.settings.trace_method, |t| t.method);
    let onset = traces.first().map_or(0.0, |t| t.onset_time);
    let series = traces
        .iter()
        .zip(TRACE_COLORS)
        .map(|(t, color)| Series {
            label: format!("A = {:.4} {}", t.amplitude, fault.unit),
            color,
            width: 2,
            points: t
                .points
                .iter()
                .map(|&(x, b)| (x, Some(100.0 * b)))
                .collect(),
        })
        .collect();
    line_svg(&LineFigure {
        title: &format!(
            "Belief in a fault on {} ({}, onset t = {onset:.1} s)",
            fault.name,
            method_label(method)
        ),
        x_desc: "time since the onset [s]",
        y_desc: "belief [%]",
        x_range: (0.0, window),
        y_range: (0.0, 100.5),
        series,
    })
}
