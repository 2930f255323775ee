//! `mkt fit` and `mkt reproduce` end to end, through the built binary: on the built-in letter
//! W (fit, then reproduce; the reproduction follows the mean of the aligned demos), on a LASA
//! shape from ../shared when present (K = 6), `--help` on every command, and exit codes for
//! bad input (2) with one line on stderr naming the file, and no output file left behind.
// The CLI is native only: nothing to run under wasm32 (`wasm-pack test`).
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mkt_gmm::align::{align, AlignParams};
use mkt_gmm::gmr::TrajectoryJson;
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::Model;

fn mkt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mkt")).args(args).output().expect("the mkt binary runs")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fits `demos` with `k`, reproduces at the alignment's samples and returns the RMS distance
/// between the reproduction and the mean aligned demo, relative to the letter's size (the
/// diagonal of its bounding box).
fn fit_and_reproduce(demos: &Path, k: &str, dir: &Path) -> f64 {
    let model = dir.join("model.json");
    let traj = dir.join("traj.json");
    let fit = mkt(&["fit", "--demos", demos.to_str().unwrap(), "--k", k, "--out", model.to_str().unwrap()]);
    assert!(fit.status.success(), "fit failed: {}", stderr(&fit));
    let loaded = Model::from_json(&std::fs::read_to_string(&model).unwrap()).unwrap();
    if k != "auto" {
        assert_eq!(loaded.gmm.n_components().to_string(), k);
    }
    let rep = mkt(&["reproduce", "--model", model.to_str().unwrap(), "--samples", "200", "--out", traj.to_str().unwrap()]);
    assert!(rep.status.success(), "reproduce failed: {}", stderr(&rep));
    let text = std::fs::read_to_string(&traj).unwrap();
    assert_eq!(text.lines().count(), 1, "the trajectory is compact JSON on one line");
    let t: TrajectoryJson = serde_json::from_str(&text).unwrap();
    let k = loaded.gmm.n_components();
    assert_eq!((t.t.len(), t.x.len()), (200, 200));
    assert!(t.covariance.as_ref().unwrap().iter().all(|c| c.len() == 2 && c[0][1] == c[1][0] && c[0][0] > 0.0));
    assert!(t.beta.as_ref().unwrap().iter().all(|b| b.len() == k && (b.iter().sum::<f64>() - 1.0).abs() < 1e-9));
    // Stdout gives the same document when --out is absent.
    let stdout = mkt(&["reproduce", "--model", model.to_str().unwrap(), "--samples", "200"]);
    assert_eq!(String::from_utf8(stdout.stdout).unwrap(), text);

    let set = import_bytes(&demos.display().to_string(), &std::fs::read(demos).unwrap()).unwrap();
    let aligned = align(&set, &AlignParams::default()).unwrap();
    let mean = aligned.mean_demo();
    assert_eq!(aligned.time, t.t);
    let (lo, hi) = (
        mean.row_iter().fold([f64::INFINITY; 2], |a, r| [a[0].min(r[0]), a[1].min(r[1])]),
        mean.row_iter().fold([f64::NEG_INFINITY; 2], |a, r| [a[0].max(r[0]), a[1].max(r[1])]),
    );
    let size = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
    let sq: f64 = t.x.iter().enumerate().map(|(i, x)| (x[0] - mean[(i, 0)]).powi(2) + (x[1] - mean[(i, 1)]).powi(2)).sum();
    (sq / 200.0).sqrt() / size
}

#[test]
fn fit_then_reproduce_letter_w_follows_the_mean_demo() {
    let dir = tempfile::tempdir().unwrap();
    let w = root().join("data/letters/W.json");
    let auto = fit_and_reproduce(&w, "auto", dir.path());
    assert!(auto < 0.02, "RMS distance to the mean demo is {auto} of the letter's size");
    let six = fit_and_reproduce(&w, "6", dir.path());
    assert!(six < 0.04, "K = 6: RMS distance to the mean demo is {six} of the letter's size");
}

#[test]
fn fit_then_reproduce_a_lasa_shape_with_k_6() {
    // shared/ sits beside the clone in CI; /work/shared serves git worktrees here.
    let Some(shape) = [root().join("../shared"), PathBuf::from("/work/shared")]
        .into_iter()
        .map(|p| p.join("data/json/lasa/GShape.json"))
        .find(|p| p.exists())
    else {
        println!("skipped: ../shared/data/json/lasa/GShape.json is absent (LASA is not redistributed)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let rms = fit_and_reproduce(&shape, "6", dir.path());
    assert!(rms < 0.03, "RMS distance to the mean demo is {rms} of the shape's size");
}

#[test]
fn every_command_has_help() {
    for args in [&["--help"][..], &["fit", "--help"], &["reproduce", "--help"]] {
        let o = mkt(args);
        assert!(o.status.success(), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stdout).contains("Usage"), "{args:?}");
    }
}

/// Runs a failing command: exit code 2, one line on stderr containing `mention`, no output.
fn fails(args: &[&str], out: &Path, mention: &str) {
    let o = mkt(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    // One error line (clap adds a blank line and "For more information, try '--help'." to
    // errors in the arguments themselves).
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error: ") && err.lines().filter(|l| l.starts_with("error")).count() == 1,
        "{args:?}: one error line, got {err:?}"
    );
    assert!(err.contains(mention), "{args:?}: `{err}` does not mention `{mention}`");
    assert!(!out.exists(), "{args:?}: {} was left behind", out.display());
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(leftovers.iter().all(|f| !f.to_string_lossy().starts_with(".tmp")), "temporary files left: {leftovers:?}");
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("model.json");
    let o = out.to_str().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"demos\": [ {\"x\": [[0, 0], [1]] } ]}").unwrap();
    let nan = dir.path().join("nan.json");
    std::fs::write(&nan, "{\"demos\": [ {\"x\": [[0, 0], [1, NaN]] } ]}").unwrap();
    let w = root().join("data/letters/W.json");
    let w = w.to_str().unwrap();
    fails(&["fit", "--demos", "/no/such/file.json", "--out", o], &out, "/no/such/file.json");
    fails(&["fit", "--demos", bad.to_str().unwrap(), "--out", o], &out, "bad.json: demo 0, sample 1");
    fails(&["fit", "--demos", nan.to_str().unwrap(), "--out", o], &out, "nan.json");
    fails(&["fit", "--demos", w, "--k", "0", "--out", o], &out, "K = 0");
    fails(&["fit", "--demos", w, "--k", "many", "--out", o], &out, "many");
    fails(&["fit", "--demos", w, "--samples", "1", "--out", o], &out, "samples");
    fails(&["fit", "--demos", w, "--out", dir.path().join("no/such/dir/m.json").to_str().unwrap()], &out, "no/such/dir");
    fails(&["fit", "--out", o], &out, "--demos");

    // reproduce: a missing or invalid model, and bad --samples.
    let traj = dir.path().join("traj.json");
    let t = traj.to_str().unwrap();
    fails(&["reproduce", "--model", "/no/such/model.json", "--out", t], &traj, "/no/such/model.json");
    fails(&["reproduce", "--model", bad.to_str().unwrap(), "--out", t], &traj, "bad.json: model JSON");
    let ok = mkt(&["fit", "--demos", w, "--k", "3", "--samples", "50", "--out", o]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    fails(&["reproduce", "--model", o, "--samples", "1", "--out", t], &traj, "--samples 1");
    let mut doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    doc["gmm"]["priors"][0] = serde_json::json!(0.99);
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, doc.to_string()).unwrap();
    fails(&["reproduce", "--model", broken.to_str().unwrap(), "--out", t], &traj, "priors sum to");
}

#[test]
fn a_failed_fit_leaves_an_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("model.json");
    std::fs::write(&out, "previous contents").unwrap();
    let o = mkt(&["fit", "--demos", "/no/such/file.json", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous contents");
}
