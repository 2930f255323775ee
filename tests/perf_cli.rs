//! `mkt bench` and `mkt batch` end to end.
//!
//! - bench: `--json` prints exactly the keys, with finite non-negative figures and a
//!   positive iteration count (timings are printed, never compared with a budget here);
//!   `--dump-samples` writes the samples EM ran on, consistent with the settings it reports.
//! - batch: one line per task in input order (with several threads), a bad task recorded as an
//!   error line naming the problem while the others go on, each result equal to what
//!   `mkt transfer` gives for the same task (apart from the measured run time), the same output
//!   on one thread and on many, and no output file when the input is bad.
#![cfg(not(target_arch = "wasm32"))] // runs the native `mkt` binary (wasm-pack test builds every test for wasm32)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn mkt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mkt")).args(args).output().expect("run mkt")
}

fn letter(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters").join(name).display().to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Small enough for the test profile: 2 demos × 60 samples, K = 3, one repeat.
const SMALL: [&str; 8] = ["--samples", "60", "--k", "3", "--repeats", "1", "--demo-count", "2"];

#[test]
fn bench_json_has_exactly_the_documented_keys() {
    let mut args = vec!["bench", "--json"];
    args.extend(SMALL);
    let o = mkt(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let obj = doc.as_object().unwrap();
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        ["em_fit_ms", "em_iterations", "em_ms_per_iteration", "gmr_1000_ms", "ik_path_1000_ms", "interactive_update_ms", "transfer_ms"]
    );
    for (k, v) in obj {
        let v = v.as_f64().unwrap_or_else(|| panic!("{k} is not a number"));
        assert!(v.is_finite() && v >= 0.0, "{k} = {v}");
    }
    let iterations = obj["em_iterations"].as_u64().unwrap();
    assert!(iterations >= 1);
    let per = obj["em_ms_per_iteration"].as_f64().unwrap();
    let total = obj["em_fit_ms"].as_f64().unwrap();
    assert!((per * iterations as f64 - total).abs() <= 1e-9 * total.max(1.0), "{per} × {iterations} ≠ {total}");
}

#[test]
fn bench_dump_holds_the_aligned_samples_and_settings() {
    let dir = tempfile::tempdir().unwrap();
    let dump = dir.path().join("dump.json");
    let mut args = vec!["bench", "--fit-only", "--dump-samples", dump.to_str().unwrap()];
    args.extend(SMALL);
    let o = mkt(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let fit: Value = serde_json::from_slice(&o.stdout).unwrap();
    let d: Value = serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap();
    let samples = d["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 2 * 60);
    assert_eq!(fit["samples"].as_u64().unwrap(), 120);
    assert!(samples.iter().all(|r| r.as_array().unwrap().len() == 3));
    // Demo after demo on one time axis: each block of 60 starts at t = 0 and increases.
    for block in samples.chunks(60) {
        let t: Vec<f64> = block.iter().map(|r| r[0].as_f64().unwrap()).collect();
        assert_eq!(t[0], 0.0);
        assert!(t.windows(2).all(|w| w[1] > w[0]));
    }
    assert_eq!(d["k"], 3);
    assert_eq!(d["iterations"], fit["em_iterations"]);
    assert!(d["reg_covar"].as_f64().unwrap() > 0.0);
    for m in ["init", "fitted"] {
        assert_eq!(d[m]["priors"].as_array().unwrap().len(), 3);
        let sum: f64 = d[m]["priors"].as_array().unwrap().iter().map(|p| p.as_f64().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-9, "{m}: priors sum to {sum}");
    }
}

#[test]
fn bench_rejects_bad_options_with_exit_2() {
    let o = mkt(&["bench", "--k", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--k 0"), "{}", stderr(&o));
}

/// Start, middle and end of the C reproduction (K = 3, 100 samples per demo).
fn via_points(dir: &Path) -> Vec<Vec<f64>> {
    let model = dir.join("model.json");
    let o = mkt(&["fit", "--demos", &letter("C.json"), "--k", "3", "--samples", "100", "--out", model.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mkt(&["reproduce", "--model", model.to_str().unwrap(), "--samples", "101"]);
    let traj: Value = serde_json::from_slice(&o.stdout).unwrap();
    let x = traj["x"].as_array().unwrap();
    [0, 50, 100].iter().map(|&i| x[i].as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect()).collect()
}

fn task(via: &[Vec<f64>], shift: f64) -> Value {
    let target: Vec<Vec<f64>> = via.iter().enumerate().map(|(i, p)| vec![p[0] + shift * i as f64, p[1] - 0.5 * shift]).collect();
    serde_json::json!({"k": 3, "init": "time", "samples": 100, "method": "mkt", "source_via": [via[0], via[2]],
        "target_via": [target[0], target[2]]})
}

fn without_time(mut v: Value) -> Value {
    v["metrics"].as_object_mut().unwrap().remove("time_ms");
    v
}

#[test]
fn batch_keeps_order_records_errors_and_matches_transfer() {
    let dir = tempfile::tempdir().unwrap();
    let via = via_points(dir.path());
    let good: Vec<Value> = (0..6).map(|i| task(&via, 0.5 * i as f64)).collect();
    let mut wrong_dim = good[0].clone();
    wrong_dim["target_via"][1] = serde_json::json!([1.0, 2.0, 3.0]);
    let lines = [
        good[0].to_string(),
        "{not json".to_string(),
        String::new(),
        good[1].to_string(),
        wrong_dim.to_string(),
        good[2].to_string(),
        good[3].to_string(),
        good[4].to_string(),
        good[5].to_string(),
    ];
    let tasks = write(dir.path(), "tasks.jsonl", &(lines.join("\n") + "\n"));
    let run = |threads: &str, out: &str| {
        let out = dir.path().join(out);
        let o = batch_on_letter_c(&tasks, &out, &["--threads", threads]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("2 failed"), "{}", stderr(&o));
        std::fs::read_to_string(out).unwrap()
    };
    let text = run("4", "many.jsonl");
    let rows: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let numbers: Vec<u64> = rows.iter().map(|r| r["line"].as_u64().unwrap()).collect();
    assert_eq!(numbers, [1, 2, 4, 5, 6, 7, 8, 9], "one output line per task, in input order, blank line skipped");
    assert!(rows[1]["error"].as_str().unwrap().contains("task JSON"), "{}", rows[1]);
    assert!(rows[3]["error"].as_str().unwrap().contains("target_via[1] has 3 coordinates"), "{}", rows[3]);
    for i in [0, 2, 4, 5, 6, 7] {
        assert!(rows[i].get("error").is_none() && rows[i]["result"]["method"] == "mkt", "{}", rows[i]);
    }

    // Each result is what `mkt transfer` writes for the same task (the run time aside).
    for (row, task) in [(&rows[0], &good[0]), (&rows[7], &good[5])] {
        let path = write(dir.path(), "one.json", &task.to_string());
        let o = mkt(&["transfer", "--demos", &letter("C.json"), "--task", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let single: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(without_time(row["result"].clone()), without_time(single));
    }

    // One thread gives the same lines (apart from the run times).
    let one = run("1", "one.jsonl");
    let strip = |t: &str| -> Vec<Value> {
        t.lines()
            .map(|l| {
                let mut v: Value = serde_json::from_str(l).unwrap();
                if v.get("result").is_some() {
                    v["result"] = without_time(v["result"].clone());
                }
                v
            })
            .collect()
    };
    assert_eq!(strip(&one), strip(&text));
}

/// `mkt batch` over the letter C fitted with K = 3 at 100 samples, plus `extra` arguments.
fn batch_on_letter_c(tasks: &Path, out: &Path, extra: &[&str]) -> Output {
    let letter_c = letter("C.json");
    let mut args = vec!["batch", "--demos", &letter_c, "--k", "3", "--samples", "100"];
    args.extend(["--tasks", tasks.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    args.extend_from_slice(extra);
    mkt(&args)
}

#[test]
fn batch_metrics_only_and_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let via = via_points(dir.path());
    let tasks = write(dir.path(), "tasks.jsonl", &format!("{}\n", task(&via, 1.0)));
    let out = dir.path().join("m.jsonl");
    let o = batch_on_letter_c(&tasks, &out, &["--metrics-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let row: Value = serde_json::from_str(std::fs::read_to_string(&out).unwrap().trim()).unwrap();
    let keys: Vec<&String> = row["result"].as_object().unwrap().keys().collect();
    assert_eq!(keys, ["k", "method", "metrics", "warnings"]);
    assert!(row["result"]["metrics"]["via_error_max"].as_f64().unwrap().is_finite());

    // An empty task file and a missing model are bad input: exit 2 and no output file.
    let empty = write(dir.path(), "empty.jsonl", "\n\n");
    let none = dir.path().join("none.jsonl");
    for args in [
        vec!["batch", "--demos", &letter("C.json"), "--tasks", empty.to_str().unwrap(), "--out", none.to_str().unwrap()],
        vec!["batch", "--model", "/no/such/model.json", "--tasks", tasks.to_str().unwrap(), "--out", none.to_str().unwrap()],
    ] {
        let o = mkt(&args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(!none.exists());
    }
}
