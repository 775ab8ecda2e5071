//! `fit` on synthetic flights with a known linear structure, and its input errors.

mod common;

use std::path::{Path, PathBuf};

use aerofdi::model::SizeRule;
use aerofdi::{Config, Flight, Model};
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
    let msg = aerofdi::fit(&config(), &[f], &[]).unwrap_err().to_string();
    assert!(msg.contains("column `v` is constant"), "{msg}");
}

#[test]
fn too_few_samples_for_the_regressors_is_an_error() {
    let msg = aerofdi::fit(&config(), &[flight(4, 5)], &[])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("4 used training samples") && msg.contains("4 regressors"),
        "{msg}"
    );
}

#[test]
fn no_training_flight_is_an_error() {
    let msg = aerofdi::fit(&config(), &[], &[]).unwrap_err().to_string();
    assert!(msg.contains("no training flight"), "{msg}");
}

fn model() -> Model {
    aerofdi::fit(&config(), &[flight(800, 6)], &[flight(800, 7)]).unwrap()
}

#[test]
fn the_model_file_round_trips() {
    let model = model();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    model.write(&path).unwrap();
    let again = Model::read(&path).unwrap();
    assert_eq!(again, model);
    let bytes = std::fs::read(&path).unwrap();
    again.write(&path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

fn read_error(json: &str) -> String {
    Model::from_json(json, Path::new("bad.json"))
        .unwrap_err()
        .to_string()
}

#[test]
fn another_version_or_format_is_refused_clearly() {
    let json = model().to_json().unwrap();
    // Version 1 (before the directional detector) must be refitted.
    let msg = read_error(&json.replace("\"version\": 2", "\"version\": 1"));
    assert!(
        msg.contains("bad.json") && msg.contains("version 1 is not supported"),
        "{msg}"
    );
    let msg = read_error(&json.replace("\"aerofdi-model\"", "\"other\""));
    assert!(msg.contains("format is `other`"), "{msg}");
    let msg = read_error("{\"version\": 1}");
    assert!(msg.contains("no `format` key"), "{msg}");
    let msg = read_error("not json");
    assert!(msg.contains("not valid JSON"), "{msg}");
}

#[test]
fn missing_keys_and_wrong_shapes_are_named() {
    let model = model();
    let mut value: serde_json::Value = serde_json::from_str(&model.to_json().unwrap()).unwrap();
    value.as_object_mut().unwrap().remove("wx");
    let msg = read_error(&value.to_string());
    assert!(msg.contains("missing field `wx`"), "{msg}");

    let mut short = model.clone();
    short.wu.pop();
    let msg = read_error(&short.to_json().unwrap());
    assert!(msg.contains("`wu` has 2 rows, expected 3"), "{msg}");

    let mut diagonal = model;
    diagonal.wx[1][1] = 0.5;
    let msg = read_error(&diagonal.to_json().unwrap());
    assert!(msg.contains("zero diagonal"), "{msg}");
}

#[test]
fn the_same_flights_give_the_same_model_bytes() {
    let first = model().to_json().unwrap();
    let second = model().to_json().unwrap();
    assert_eq!(first, second);
}
