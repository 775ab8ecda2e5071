//! The online scheme on a real Citation flight: a +2 deg step on the angle-of-attack vane,
//! injected half-way into the flight the model was not fitted on.

use crate::common;

use std::path::Path;

use aerofdi::data::read_flight;
use aerofdi::inject::{FaultSpec, Shape, inject_csv};
use aerofdi::stream::{Output, StreamSettings, monitor_csv};
use aerofdi_core::Method;

#[test]
fn a_vane_step_is_declared_on_the_vane_with_its_amplitude() {
    let Some((a, b)) = common::citation() else {
        return;
    };
    let config = common::citation_config();
    let model = aerofdi::fit(
        &config,
        &[read_flight(&a, &config).unwrap()],
        &[read_flight(&b, &config).unwrap()],
    )
    .unwrap();
    let onset = 2350.0; // half-way through the airborne part of the 2019 flight
    let fault = FaultSpec {
        sensor: "vane_AOA".into(),
        at: onset,
        until: None,
        shape: Shape::Step { amplitude: 2.0 },
    };
    let mut faulty = Vec::new();
    let clean = std::fs::read(&b).unwrap();
    inject_csv(clean.as_slice(), &mut faulty, &b, "time_s", &fault).unwrap();

    // Ideal detection at the onset, as in the paper's online study (§9), with RBE-Pr.
    let settings = StreamSettings {
        method: Method::RbePr,
        trigger_at: Some(onset),
        output: Output::Summary,
    };
    let mut out = Vec::new();
    let summary = monitor_csv(
        &model,
        Path::new("model.json"),
        settings,
        faulty.as_slice(),
        &mut out,
        Path::new("faulty.csv"),
    )
    .unwrap();
    let declared = summary.first_declaration().expect("a fault is declared");
    assert_eq!(declared.sensor, "vane_AOA");
    assert_eq!(declared.detected_at, onset);
    let delay = declared.time - onset;
    assert!((0.0..10.0).contains(&delay), "declared after {delay} s");
    // A single sample's estimate: it carries the unseen flight's residual noise (the vane
    // residual's std is 0.53 deg there), so within two of those stds.
    let amplitude = declared.amplitude.unwrap();
    assert!((amplitude - 2.0).abs() < 1.06, "amplitude {amplitude}");
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("fault declared on vane_AOA"), "{text}");

    // Without the fault, the same monitor from the same time on declares something else or
    // nothing, but never the vane with a 2 deg amplitude.
    let mut out = Vec::new();
    let clean_summary = monitor_csv(
        &model,
        Path::new("model.json"),
        settings,
        clean.as_slice(),
        &mut out,
        Path::new("clean.csv"),
    )
    .unwrap();
    if let Some(d) = clean_summary.first_declaration() {
        assert!(d.sensor != "vane_AOA" || (d.amplitude.unwrap() - 2.0).abs() > 1.0);
    }
}
