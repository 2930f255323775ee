//! `mkt transfer --model-out`, `mkt reproduce` on a result.json, and `promp` in the CLI:
//! - transfer → --model-out → reproduce gives the target trajectory of result.json bit for bit;
//! - `mkt reproduce --model result.json` is refused with a line saying to use --model-out;
//! - `promp` runs with --demos, is refused with --model alone (naming --demos), and is skipped
//!   by `mkt compare --model` with a note; --model-out with promp is refused, no file written.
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

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `mkt transfer --model MODEL --task TASK --out DIR/result.json --model-out DIR/target.json`:
/// the two output paths and the run.
fn transfer_with_model_out(dir: &Path, model: &Path, task: &Path) -> (PathBuf, PathBuf, Output) {
    let (out, target) = (dir.join("result.json"), dir.join("target.json"));
    let o = mkt(&[
        "transfer",
        "--model",
        model.to_str().unwrap(),
        "--task",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--model-out",
        target.to_str().unwrap(),
    ]);
    (out, target, o)
}

/// A model of C (K = 3) and a task moving its start and end.
fn setup(dir: &Path, method: &str) -> (PathBuf, PathBuf) {
    let model = dir.join("model.json");
    let o = mkt(&["fit", "--demos", &letter(), "--k", "3", "--out", model.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mkt(&["reproduce", "--model", model.to_str().unwrap(), "--samples", "200"]);
    let traj: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let x = traj["x"].as_array().unwrap();
    let (a, b) = (&x[0], &x[x.len() - 1]);
    let f = |v: &serde_json::Value, i: usize| v[i].as_f64().unwrap();
    let task = serde_json::json!({"k": 3, "samples": 150, "method": method, "source_via": [a, b],
        "target_via": [[f(a, 0) + 1.0, f(a, 1) - 0.5], [f(b, 0) - 2.0, f(b, 1) + 1.0]]});
    let path = dir.join("task.json");
    std::fs::write(&path, task.to_string()).unwrap();
    (model, path)
}

#[test]
fn model_out_round_trips_through_reproduce_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (model, task) = setup(dir.path(), "mkt");
    let (out, target, o) = transfer_with_model_out(dir.path(), &model, &task);
    assert!(o.status.success(), "{}", stderr(&o));
    let result: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let o = mkt(&["reproduce", "--model", target.to_str().unwrap(), "--samples", "150"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let expected = &result["target"]["trajectory"];
    assert_eq!(rep["t"], expected["t"]);
    let (xa, xb) = (rep["x"].as_array().unwrap(), expected["x"].as_array().unwrap());
    assert_eq!(xa.len(), 150);
    for (a, b) in xa.iter().zip(xb) {
        for (u, v) in a.as_array().unwrap().iter().zip(b.as_array().unwrap()) {
            assert_eq!(u.as_f64().unwrap().to_bits(), v.as_f64().unwrap().to_bits(), "reproduction differs from result.json");
        }
    }
    // The result itself is not a model: the error says what to do.
    let o = mkt(&["reproduce", "--model", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--model-out"), "{}", stderr(&o));
}

#[test]
fn promp_needs_the_demos_in_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let (model, task) = setup(dir.path(), "promp");
    let o = mkt(&["transfer", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--demos"), "{}", stderr(&o));
    let o = mkt(&["transfer", "--demos", &letter(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["method"], "promp");
    assert!(r["metrics"]["via_error_max"].as_f64().unwrap() < 1e-9);
    assert_eq!(r["target"]["trajectory"]["x"].as_array().unwrap().len(), 150);
    let target = dir.path().join("target.json");
    let o = mkt(&["transfer", "--demos", &letter(), "--task", task.to_str().unwrap(), "--model-out", target.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--model-out"), "{}", stderr(&o));
    assert!(!target.exists(), "no partial output");
    // compare: promp with --demos, skipped with a note on --model.
    let o = mkt(&["compare", "--demos", &letter(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).lines().any(|l| l.starts_with("promp ")));
    let o = mkt(&["compare", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("promp"));
    assert!(stderr(&o).contains("promp skipped"), "{}", stderr(&o));
}

/// Issue 23: `kmp` in the CLI. It needs no demos: `mkt transfer --model` runs it (result.json
/// with `target.via_times`), `mkt compare --model` lists it, `mkt batch --model` runs its
/// tasks; --model-out is refused (no mixture), exit code 2, nothing written.
#[test]
fn kmp_runs_from_a_model_in_transfer_compare_and_batch() {
    let dir = tempfile::tempdir().unwrap();
    let (model, task) = setup(dir.path(), "kmp");
    let o = mkt(&["transfer", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["method"], "kmp");
    assert!(r["metrics"]["via_error_max"].as_f64().unwrap() < 1e-4, "{}", r["metrics"]);
    assert_eq!(r["target"]["trajectory"]["x"].as_array().unwrap().len(), 150);
    assert_eq!(r["target"]["via_times"], r["source"]["via_times"]);
    let target = dir.path().join("target.json");
    let o =
        mkt(&["transfer", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap(), "--model-out", target.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--model-out") && stderr(&o).contains("\"kmp\""), "{}", stderr(&o));
    assert!(!target.exists(), "no partial output");
    let o = mkt(&["compare", "--model", model.to_str().unwrap(), "--task", task.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).lines().any(|l| l.starts_with("kmp ")), "{}", String::from_utf8_lossy(&o.stdout));
    // batch: one kmp line and one promp line (which needs --demos: an error line).
    let line = std::fs::read_to_string(&task).unwrap();
    let promp = line.replace("\"kmp\"", "\"promp\"");
    let tasks = dir.path().join("tasks.jsonl");
    std::fs::write(&tasks, format!("{line}\n{promp}\n")).unwrap();
    let out = dir.path().join("out.jsonl");
    let o = mkt(&["batch", "--model", model.to_str().unwrap(), "--tasks", tasks.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[0]["result"]["method"], "kmp");
    assert_eq!(lines[0]["result"]["target"]["trajectory"], r["target"]["trajectory"], "batch gives mkt transfer's result");
    assert!(lines[1]["error"].as_str().unwrap().contains("--demos"), "{}", lines[1]);
    let o = mkt(&["batch", "--demos", &letter(), "--k", "3", "--tasks", tasks.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[1]["result"]["method"], "promp", "{}", lines[1]);
}

/// Issue 23: a re-timed `--model-out` model covers the re-timed range (it had the source's),
/// and the CLI warns when the mixture departs from the re-timed trajectory (docs/retime.md).
#[test]
fn re_timed_model_out_covers_the_new_time_range() {
    let dir = tempfile::tempdir().unwrap();
    let (model, task) = setup(dir.path(), "mkt");
    let mut doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&task).unwrap()).unwrap();
    let source: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    let (t0, t1) = (source["time_range"][0].as_f64().unwrap(), source["time_range"][1].as_f64().unwrap());
    doc["source_via_times"] = serde_json::json!([t0, t1]);
    doc["target_via_times"] = serde_json::json!([t0, t0 + 2.0 * (t1 - t0)]);
    std::fs::write(&task, doc.to_string()).unwrap();
    let (out, target, o) = transfer_with_model_out(dir.path(), &model, &task);
    assert!(o.status.success(), "{}", stderr(&o));
    let result: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(result["target"]["via_times"], doc["target_via_times"]);
    // A uniform warp (one slope): the mixture follows the trajectory exactly, so no warning.
    assert!(result["target"]["model_deviation"].as_f64().unwrap() < 1e-9, "{}", result["target"]["model_deviation"]);
    assert!(!stderr(&o).contains("departs"), "{}", stderr(&o));
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    let t = result["target"]["trajectory"]["t"].as_array().unwrap();
    assert_eq!(m["time_range"], serde_json::json!([t[0], t[t.len() - 1]]), "{}", m["time_range"]);
}
