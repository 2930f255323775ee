//! Model JSON: a fitted model saves and loads to the same model, and loading rejects what is
//! not a valid mixture (non-PD covariance, priors not summing to 1, wrong dimensions, NaN,
//! numbers too large for GMR to stay finite) with a message naming the problem.

use mkt_gmm::gmm::KChoice;
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use serde_json::{json, Value};

fn fitted() -> Model {
    let path = format!("{}/data/letters/V.json", env!("CARGO_MANIFEST_DIR"));
    let set = import_bytes(&path, &std::fs::read(&path).unwrap()).unwrap();
    let mut params = FitParams { k: KChoice::Fixed(4), ..Default::default() };
    params.align.samples = 60;
    Model::fit(&set, &params).unwrap().0
}

#[test]
fn save_then_load_gives_the_same_model() {
    let model = fitted();
    let text = model.to_json();
    let again = Model::from_json(&text).unwrap();
    assert_eq!(again, model);
    assert_eq!(again.to_json(), text);
    // And so does its reproduction.
    assert_eq!(again.reproduce(50), model.reproduce(50));
}

/// The model JSON with one edit applied; the error message must contain `expect`.
fn rejects(edit: impl Fn(&mut Value), expect: &str) {
    let mut doc: Value = serde_json::from_str(&fitted().to_json()).unwrap();
    edit(&mut doc);
    let err = Model::from_json(&doc.to_string()).expect_err("an invalid model must be refused").to_string();
    assert!(err.contains(expect), "message `{err}` does not mention `{expect}`");
}

#[test]
fn rejects_a_covariance_that_is_not_positive_definite() {
    rejects(|d| d["gmm"]["covariances"][1][1][2] = json!(1e6), "covariance 1 is not symmetric positive definite");
    rejects(|d| d["gmm"]["covariances"][0][0][0] = json!(-1.0), "covariance 0 is not symmetric positive definite");
    rejects(|d| d["gmm"]["covariances"][2][0][1] = json!(123.0), "covariance 2 is not symmetric positive definite");
}

#[test]
fn rejects_priors_that_are_not_a_distribution() {
    rejects(|d| d["gmm"]["priors"][0] = json!(0.9), "priors sum to");
    rejects(|d| d["gmm"]["priors"][0] = json!(-0.1), "prior 0 is -0.1");
    rejects(|d| d["gmm"]["priors"].as_array_mut().unwrap().push(json!(0.0)), "priors");
}

#[test]
fn rejects_wrong_dimensions() {
    rejects(|d| d["dimension"] = json!(3), "`dimension` is 3");
    rejects(|d| d["dimension"] = json!(1), "`dimension` is 1");
    rejects(|d| d["gmm"]["means"][1].as_array_mut().unwrap().push(json!(0.0)), "mean 1 has 4 entries, mean 0 has 3");
    rejects(|d| d["gmm"]["covariances"][1].as_array_mut().unwrap().pop().map(|_| ()).unwrap(), "covariance 1 is not square");
    rejects(|d| d["gmm"]["means"].as_array_mut().unwrap().truncate(2), "4 priors, 2 means");
}

#[test]
fn rejects_nan_and_numbers_too_large() {
    // JSON has no NaN: serde_json refuses the literal, with its line and column.
    let text = fitted().to_json();
    let nan = text.replacen("\"priors\": [\n      ", "\"priors\": [\n      NaN, ", 1);
    assert_ne!(nan, text);
    let err = Model::from_json(&nan).unwrap_err().to_string();
    assert!(err.starts_with("model JSON, line"), "{err}");
    rejects(|d| d["gmm"]["means"][1][2] = json!(1e300), "gmm.means[1][2] is 1e300");
    rejects(|d| d["gmm"]["covariances"][0][1][1] = json!(1e200), "gmm.covariances[0][1][1]");
    rejects(|d| d["time_range"][1] = json!(1e120), "time_range[1]");
    // Beyond f64: refused by the parser.
    let huge = text.replacen("\"time_range\": [\n    0.0,", "\"time_range\": [\n    1e400,", 1);
    assert_ne!(huge, text);
    assert!(Model::from_json(&huge).unwrap_err().to_string().contains("out of range"));
}

#[test]
fn rejects_other_schema_versions_and_unknown_fields() {
    rejects(|d| d["schema_version"] = json!(2), "schema version 2 is not supported");
    rejects(|d| d["gmm"]["weights"] = json!([1.0]), "unknown field `weights`");
    rejects(|d| d["time_range"] = json!([5.0, 1.0]), "must be finite and increasing");
}
