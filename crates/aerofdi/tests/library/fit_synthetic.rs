//! `fit` on synthetic flights with a known linear structure, and its input errors.

use crate::common;

use std::path::{Path, PathBuf};

use aerofdi::error::{IdentifyErrorKind, ModelErrorKind};
use aerofdi::identify::Step;
use aerofdi::model::SizeRule;
use aerofdi::{Config, Flight, ModelFile};
use common::Noise;

const CONFIG: &str = r#"
name = "synthetic"
[data]
time_column = "t"
sample_time = 0.1
[[sensors]]
name = "a"
[[sensors]]
name = "b"
[[sensors]]
name = "c"
[[inputs]]
name = "u"
[[inputs]]
name = "v"
"#;

fn config() -> Config {
    Config::parse(CONFIG, Path::new("synthetic.toml")).unwrap()
}

/// a = u + 0.5 v, b = a − u, c = 2 v, each with small noise; `rows` samples.
fn flight(rows: usize, seed: u64) -> Flight {
    let mut noise = Noise::new(seed);
    let mut f = Flight {
        path: PathBuf::from(format!("synthetic-{seed}.csv")),
        time: (0..rows).map(|k| k as f64 * 0.1).collect(),
        x: Vec::new(),
        u: Vec::new(),
        used: vec![true; rows],
        missing: vec![false; rows],
        n_x: 3,
        n_u: 2,
    };
    for _ in 0..rows {
        let (u, v) = (noise.next(), noise.next());
        let a = u + 0.5 * v + 0.01 * noise.next();
        let b = a - u + 0.01 * noise.next();
        let c = 2.0 * v + 0.01 * noise.next();
        f.x.extend([a, b, c]);
        f.u.extend([u, v]);
    }
    f
}

#[test]
fn the_models_use_the_true_regressors_first() {
    let model = aerofdi::fit(&config(), &[flight(3000, 1)], &[flight(3000, 2)]).unwrap();
    assert_eq!(model.size_rule, SizeRule::MinimumValidationRmse);
    // The strongest explanation of each sensor enters first.
    for s in &model.selection {
        assert!(!s.regressors.is_empty(), "{}", s.sensor);
        assert!(s.train_rmse < 0.1, "{} {}", s.sensor, s.train_rmse);
        assert!(s.validation_rmse.unwrap() < 0.1);
    }
    assert_eq!(model.selection[0].regressors[0], "u");
    assert_eq!(model.selection[2].regressors[0], "v");
    // c = 2 v + noise: in normalised units the coefficient on v is 2 σ_v / σ_c ≈ 1.
    let expected = 2.0 * model.inputs[1].std / model.sensors[2].std;
    assert!(
        (model.wu[2][1] - expected).abs() < 0.01,
        "{} vs {expected}",
        model.wu[2][1]
    );
    for i in 0..3 {
        assert_eq!(model.wx[i][i], 0.0);
    }
}

#[test]
fn without_validation_flights_the_stepwise_result_is_kept() {
    let model = aerofdi::fit(&config(), &[flight(2000, 3)], &[]).unwrap();
    assert_eq!(model.size_rule, SizeRule::Stepwise);
    for s in &model.selection {
        assert_eq!(s.regressors, s.stepwise_order);
        assert!(s.validation_rmse_by_size.is_empty() && s.validation_rmse.is_none());
    }
    let text = aerofdi::report::fit_tables(&model);
    assert!(text.contains("no validation flights"), "{text}");
}

#[test]
fn a_constant_column_is_named() {
    let mut f = flight(500, 4);
    for k in 0..f.rows() {
        f.u[k * 2 + 1] = 3.0;
    }
    let e = aerofdi::fit(&config(), &[f], &[]).unwrap_err();
    assert!(
        matches!(e.identify_kind(), Some(IdentifyErrorKind::ConstantColumn { column, count: 500, .. }) if column == "v"),
        "{e:?}"
    );
}

#[test]
fn too_few_samples_for_the_regressors_is_an_error() {
    let e = aerofdi::fit(&config(), &[flight(4, 5)], &[]).unwrap_err();
    assert_eq!(
        e.identify_kind(),
        Some(&IdentifyErrorKind::FewerSamplesThanRegressors {
            samples: 4,
            regressors: 4
        }),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "identification: 4 used training samples for models of up to 4 regressors: more \
         samples than regressors are needed"
    );
}

#[test]
fn no_training_flight_is_an_error() {
    let e = aerofdi::fit(&config(), &[], &[]).unwrap_err();
    assert_eq!(
        e.identify_kind(),
        Some(&IdentifyErrorKind::NoTrainingFlight),
        "{e:?}"
    );
}

fn model() -> ModelFile {
    aerofdi::fit(&config(), &[flight(800, 6)], &[flight(800, 7)]).unwrap()
}

#[test]
fn the_model_file_round_trips() {
    let model = model();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    model.write(&path).unwrap();
    let again = ModelFile::read(&path).unwrap();
    assert_eq!(again, model);
    let bytes = std::fs::read(&path).unwrap();
    again.write(&path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

fn read_error(json: &str) -> aerofdi::Error {
    ModelFile::from_json(json, Path::new("bad.json")).unwrap_err()
}

fn read_kind(json: &str) -> ModelErrorKind {
    let e = read_error(json);
    e.model_kind().cloned().unwrap_or_else(|| panic!("{e:?}"))
}

#[test]
fn another_version_or_format_is_refused_clearly() {
    let json = model().to_json().unwrap();
    // Version 1 (before the directional detector) must be refitted.
    let msg = read_error(&json.replace("\"version\": 2", "\"version\": 1")).to_string();
    assert_eq!(
        msg,
        "bad.json: model format version 1 is not supported: this aerofdi reads version 2"
    );
    assert_eq!(
        read_kind(&json.replace("\"aerofdi-model\"", "\"other\"")),
        ModelErrorKind::OtherFormat {
            format: "other".into()
        }
    );
    assert_eq!(read_kind("{\"version\": 1}"), ModelErrorKind::NoFormat);
    assert!(matches!(
        read_kind("not json"),
        ModelErrorKind::NotJson { .. }
    ));
}

#[test]
fn missing_keys_and_wrong_shapes_are_named() {
    let model = model();
    let mut value: serde_json::Value = serde_json::from_str(&model.to_json().unwrap()).unwrap();
    value.as_object_mut().unwrap().remove("wx");
    let kind = read_kind(&value.to_string());
    assert!(
        matches!(&kind, ModelErrorKind::Schema { message } if message.contains("missing field `wx`")),
        "{kind:?}"
    );

    let mut short = model.clone();
    short.wu.pop();
    assert_eq!(
        read_kind(&short.to_json().unwrap()),
        ModelErrorKind::MatrixRows {
            key: "wu",
            rows: 2,
            expected: 3
        }
    );

    let mut diagonal = model;
    diagonal.wx[1][1] = 0.5;
    assert_eq!(
        read_kind(&diagonal.to_json().unwrap()),
        ModelErrorKind::NonZeroDiagonal {
            index: 1,
            value: 0.5
        }
    );
}

#[test]
fn the_same_flights_give_the_same_model_bytes() {
    let first = model().to_json().unwrap();
    let second = model().to_json().unwrap();
    assert_eq!(first, second);
}

/// Runs the steps of `aerofdi::identify::stages` as another process would: the state and every
/// flight summary through JSON, the flights of a step mapped in reverse order.
fn fit_by_stages(config: &Config, train: &[Flight], validate: &[Flight]) -> ModelFile {
    use aerofdi::identify::{Fitting, FlightSummary, Role};
    let mut state = aerofdi::FitParams::new(config.clone())
        .check()
        .unwrap()
        .fitting()
        .to_json()
        .unwrap();
    loop {
        let fitting = Fitting::from_json(&state).unwrap();
        let Some(step) = fitting.step() else {
            return fitting.into_model().unwrap();
        };
        let map = |flights: &[Flight], role| -> Vec<FlightSummary> {
            let mut out: Vec<String> = flights
                .iter()
                .rev()
                .map(|f| fitting.map(f, role).unwrap().to_json().unwrap())
                .collect();
            out.reverse();
            out.iter()
                .map(|s| FlightSummary::from_json(s).unwrap())
                .collect()
        };
        let t = map(train, Role::Train);
        let v = if step.reads_validation() {
            map(validate, Role::Validate)
        } else {
            Vec::new()
        };
        state = fitting.reduce(&t, &v).unwrap().to_json().unwrap();
    }
}

#[test]
fn the_stages_mapped_elsewhere_give_the_bytes_of_fit() {
    let train = [flight(700, 11), flight(400, 12), flight(900, 13)];
    let validate = [flight(500, 14), flight(300, 15)];
    let serial = aerofdi::fit(&config(), &train, &validate).unwrap();
    let staged = fit_by_stages(&config(), &train, &validate);
    assert_eq!(staged.to_json().unwrap(), serial.to_json().unwrap());
    let no_validation = aerofdi::fit(&config(), &train, &[]).unwrap();
    assert_eq!(
        fit_by_stages(&config(), &train, &[]).to_json().unwrap(),
        no_validation.to_json().unwrap()
    );
    // Pooling reorders the sums, not what they estimate: the model of the same rows as one
    // flight is the same to rounding.
    let joined = {
        let mut all = train[0].clone();
        for f in &train[1..] {
            let shift = all.time.last().unwrap() + 0.1;
            all.time.extend(f.time.iter().map(|t| t + shift));
            all.x.extend(&f.x);
            all.u.extend(&f.u);
            all.used.extend(&f.used);
            all.missing.extend(&f.missing);
        }
        all
    };
    let one = aerofdi::fit(&config(), &[joined], &validate).unwrap();
    for (a, b) in one.sensors.iter().zip(&serial.sensors) {
        assert!(
            (a.mean - b.mean).abs() <= 1e-12 * b.std,
            "{} {}",
            a.mean,
            b.mean
        );
        assert!(
            (a.std - b.std).abs() <= 1e-12 * b.std,
            "{} {}",
            a.std,
            b.std
        );
    }
    for (ra, rb) in one.wx.iter().zip(&serial.wx) {
        for (a, b) in ra.iter().zip(rb) {
            assert!((a - b).abs() <= 1e-9, "W_x {a} vs {b}");
        }
    }
}

#[test]
fn a_staged_fit_refuses_summaries_of_other_flights_or_steps() {
    use aerofdi::identify::{Fitting, Role};
    let train = [flight(300, 21), flight(300, 22)];
    let kind = |r: aerofdi::Result<Fitting>| {
        let e = r.unwrap_err();
        e.identify_kind()
            .cloned()
            .unwrap_or_else(|| panic!("{e:?}"))
    };
    let fitting = aerofdi::FitParams::new(config()).check().unwrap().fitting();
    assert_eq!(
        kind(fitting.clone().reduce(&[], &[])),
        IdentifyErrorKind::NoTrainingFlight
    );
    let extent: Vec<_> = train
        .iter()
        .map(|f| fitting.map(f, Role::Train).unwrap())
        .collect();
    // A summary of the first step given to the second.
    let next = fitting.reduce(&extent, &[]).unwrap();
    let k = kind(next.clone().reduce(&extent, &[]));
    assert_eq!(
        k,
        IdentifyErrorKind::SummaryOfStep {
            path: train[0].path.clone(),
            step: Step::Extent,
            expected: Some(Step::Moments)
        }
    );
    // The same flights in another order.
    let mut swapped: Vec<_> = train
        .iter()
        .map(|f| next.map(f, Role::Train).unwrap())
        .collect();
    swapped.reverse();
    let k = kind(next.clone().reduce(&swapped, &[]));
    assert!(
        matches!(&k, IdentifyErrorKind::OtherFlight { set: "training", index: 0, step: Step::Moments, flight, expected }
            if flight.path == train[1].path && expected.path == train[0].path),
        "{k:?}"
    );
    // Validation summaries at a step that reads training flights only.
    let k = kind(next.clone().reduce(&swapped[..1], &swapped[1..]));
    assert_eq!(
        k,
        IdentifyErrorKind::ValidationGiven {
            step: Step::Moments,
            given: 1
        }
    );
    let k = kind(Fitting::from_json("{\"stage\": 1}"));
    assert!(
        matches!(
            k,
            IdentifyErrorKind::NotOfThisVersion {
                what: "a fit state",
                ..
            }
        ),
        "{k:?}"
    );
    assert_eq!(
        aerofdi::FitParams::new(config())
            .check()
            .unwrap()
            .fitting()
            .into_model()
            .unwrap_err()
            .to_string(),
        "identification: the fit is not complete: step extent is next"
    );
}

#[test]
fn fit_params_check_a_configuration_built_in_code_before_any_flight() {
    use aerofdi::FitParams;
    use aerofdi::config::{BayesConfig, StepwiseConfig};
    use aerofdi::error::{Allowed, ConfigErrorKind};
    let bayes = BayesConfig {
        threshold: 1.5,
        ..config().bayes
    };
    let e = FitParams::new(config())
        .bayes(bayes.clone())
        .check()
        .unwrap_err();
    assert!(
        matches!(&e, aerofdi::Error::Config { path: None, key, kind: ConfigErrorKind::OutOfRange { value, allowed: Allowed::UnitInterval } } if key == "bayes.threshold" && *value == 1.5),
        "{e:?}"
    );
    // `fit` takes the same path, so a bad configuration in memory fails before the flights
    // are looked at (here there are none).
    let mut bad = config();
    bad.bayes = bayes;
    assert!(matches!(
        aerofdi::fit(&bad, &[], &[]).unwrap_err().config_kind(),
        Some(ConfigErrorKind::OutOfRange { .. })
    ));
    let stepwise = StepwiseConfig {
        max_steps: 0,
        ..StepwiseConfig::default()
    };
    let e = FitParams::new(config())
        .stepwise(stepwise)
        .check()
        .unwrap_err();
    assert_eq!(e.config_kind(), Some(&ConfigErrorKind::Zero), "{e}");
}

#[test]
fn fit_params_with_a_section_replaced_fit_the_configuration_with_that_section() {
    use aerofdi::FitParams;
    use aerofdi::config::StepwiseConfig;
    let stepwise = StepwiseConfig {
        p_enter: 0.01,
        p_remove: 0.02,
        max_steps: 3,
    };
    let mut edited = config();
    edited.stepwise = stepwise.clone();
    let (train, validate) = ([flight(800, 6)], [flight(800, 7)]);
    let by_params = FitParams::new(config())
        .stepwise(stepwise)
        .check()
        .unwrap()
        .fit(&train, &validate)
        .unwrap();
    let by_config = aerofdi::fit(&edited, &train, &validate).unwrap();
    assert_eq!(by_params.to_json().unwrap(), by_config.to_json().unwrap());
    assert_eq!(by_params.stepwise.max_steps, 3);
    // The model is complete: every threshold is calibrated (finite and positive).
    assert!(
        by_params
            .detection
            .direction_thresholds
            .iter()
            .all(|h| h.is_finite() && *h > 0.0)
    );
}

#[test]
fn a_fit_state_with_an_invalid_configuration_is_refused() {
    let fitting = aerofdi::FitParams::new(config()).check().unwrap().fitting();
    let text = fitting.to_json().unwrap();
    let mut state: serde_json::Value = serde_json::from_str(&text).unwrap();
    state["config"]["bayes"]["threshold"] = serde_json::json!(7.0);
    let e = aerofdi::identify::Fitting::from_json(&state.to_string()).unwrap_err();
    assert!(
        matches!(&e, aerofdi::Error::Config { key, .. } if key == "bayes.threshold"),
        "a fit state's configuration is checked: {e}"
    );
}
