//! `mkt transfer` and `mkt compare` end to end: the result.json schema, the compare table,
//! and exit code 2 with one clear line for bad tasks (wrong counts, wrong dimension, NaN,
//! an empty segment), with no output file written.
// The CLI is native only: nothing to run under wasm32 (`wasm-pack test`).
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mkt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mkt")).args(args).output().expect("run mkt")
}

fn letter() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters/C.json").display().to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Start and end of the C reproduction (K = 3), found with `mkt reproduce`.
fn model_and_ends(dir: &Path) -> (PathBuf, Vec<f64>, Vec<f64>) {
    let model = dir.join("model.json");
    let o = mkt(&["fit", "--demos", &letter(), "--k", "3", "--out", model.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = mkt(&["reproduce", "--model", model.to_str().unwrap(), "--samples", "200"]);
    let traj: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let x = traj["x"].as_array().unwrap();
    let p = |v: &serde_json::Value| v.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect::<Vec<f64>>();
    (model, p(&x[0]), p(&x[x.len() - 1]))
}

#[test]
fn transfer_writes_the_result_schema_and_compare_prints_every_method() {
    let dir = tempfile::tempdir().unwrap();
    let (model, a, b) = model_and_ends(dir.path());
    let task = serde_json::json!({"k": 3, "init": "time", "samples": 150, "method": "mkt",
        "source_via": [a, b], "target_via": [[a[0] + 1.0, a[1] - 0.5], [b[0] - 2.0, b[1] + 1.0]]});
    let task = write(dir.path(), "task.json", &task.to_string());
    let out = dir.path().join("result.json");
    let o = mkt(&[
        "transfer",
        "--model",
        model.to_str().unwrap(),
        "--task",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--knowledge",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("lf_x"), "knowledge table on stderr");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(r["method"], "mkt");
    assert_eq!(r["k"], 3);
    assert_eq!(r["source"]["gmm"]["means"][0].as_array().unwrap().len(), 3);
    assert_eq!(r["source"]["via_times"].as_array().unwrap().len(), 2);
    assert_eq!(r["source"]["trajectory"]["x"].as_array().unwrap().len(), 150);
    assert_eq!(r["target"]["trajectory"]["covariance"].as_array().unwrap().len(), 150);
    assert_eq!(r["target"]["pseudo_via"]["t"].as_array().unwrap().len(), 2);
    assert_eq!(r["target"]["knowledge"].as_array().unwrap().len(), 3);
    for key in ["via_error_mean", "via_error_max", "shape_distance", "jerk", "time_ms"] {
        assert!(r["metrics"][key].as_f64().unwrap().is_finite(), "{key}");
    }
    assert!(r["warnings"].is_array());

    // From demos directly, result on stdout.
    let o = mkt(&["transfer", "--demos", &letter(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r2: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r2["k"], 3);

    let o = mkt(&["compare", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success());
    let table = String::from_utf8_lossy(&o.stdout);
    for m in ["auto ", "mkt ", "mkt-similarity", "affine", "direct", "kmp "] {
        assert!(table.contains(m), "{table}");
    }
    let o = mkt(&["compare", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap(), "--json"]);
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 6, "the five mixture methods and kmp (promp needs --demos)");
    let err = |name: &str| rows.iter().find(|r| r["method"] == name).unwrap()["metrics"]["via_error_mean"].as_f64().unwrap();
    assert!(err("mkt") < err("direct"));
    assert!(err("auto") < 1e-9, "auto is exact by default");
}

#[test]
fn bad_tasks_exit_2_with_one_clear_line_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let (model, a, b) = model_and_ends(dir.path());
    let cases: Vec<(serde_json::Value, &str)> = vec![
        (serde_json::json!({"source_via": [a, b], "target_via": [a]}), "2 source via-points but 1 target"),
        (serde_json::json!({"source_via": [a, b], "target_via": [a, [1.0, 2.0, 3.0]]}), "target_via[1] has 3 coordinates"),
        (serde_json::json!({"source_via": [a], "target_via": [a]}), "at least two"),
        (serde_json::json!({"source_via": [a, b], "target_via": [a, b], "source_via_times": [0.0, 50.0, 60.0, 199.0]}), "source_via_times"),
        (
            serde_json::json!({"source_via": [a, b, a, b], "target_via": [a, b, a, b], "source_via_times": [0.0, 50.0, 50.1, 5000.0]}),
            "lies outside the model's time range",
        ),
        (serde_json::json!({"source_via": [a, b], "target_via": [a, b], "method": "magic"}), "unknown variant `magic`"),
    ];
    for (task, needle) in cases {
        let task = write(dir.path(), "bad.json", &task.to_string());
        let out = dir.path().join("never.json");
        let o = mkt(&["transfer", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {stderr}");
        assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
        assert!(!out.exists(), "no partial output");
    }
    // NaN cannot be written in JSON; a literal NaN is a JSON error at its place.
    let task =
        write(dir.path(), "nan.json", &format!("{{\"source_via\": [[{}, {}], [1, 2]], \"target_via\": [[NaN, 0], [1, 2]]}}", a[0], a[1]));
    let o = mkt(&["transfer", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("line 1"));
    // Neither --demos nor --model: a usage error.
    let o = mkt(&["compare", "--task", task.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}
