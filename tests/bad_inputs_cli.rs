//! The bad-input catalogue (`tests/bad_inputs/catalogue.json`, described in the README beside
//! it) against the built `mkt` binary. For every error case: exit code 2, exactly one line on
//! stderr that starts with `error: ` and holds the case's `expect` text, nothing on stdout, and
//! the output folder (the `--out` target, also the working directory) still empty afterwards:
//! no partial file, no leftover temporary file. For the few `"outcome": "ok"` cases (huge but
//! finite inputs the pipeline handles): exit code 0 and no non-finite number in the output.
#![cfg(not(target_arch = "wasm32"))] // runs the native `mkt` binary (wasm-pack test builds every test for wasm32)

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn catalogue() -> Value {
    let path = root().join("tests/bad_inputs/catalogue.json");
    serde_json::from_str(&std::fs::read_to_string(&path).expect("read the catalogue")).expect("the catalogue is JSON")
}

fn mkt(args: &[String], cwd: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mkt")).args(args).current_dir(cwd).output().expect("run mkt")
}

/// The shared valid inputs: `{model}` (letter C, K = 3, 100 samples per demo) and `{traj}`
/// (its reproduction at 200 samples), made once with the binary itself.
struct Fixtures {
    _dir: tempfile::TempDir,
    model: PathBuf,
    traj: PathBuf,
}

fn fixtures() -> &'static Fixtures {
    static F: OnceLock<Fixtures> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let model = dir.path().join("model-C-k3.json");
        let traj = dir.path().join("trajectory-C.json");
        let letter = root().join("data/letters/C.json");
        let s = |p: &Path| p.display().to_string();
        let o = mkt(&["fit", "--demos", &s(&letter), "--k", "3", "--samples", "100", "--out", &s(&model)].map(String::from), dir.path());
        assert!(o.status.success(), "fixture fit: {}", String::from_utf8_lossy(&o.stderr));
        let o = mkt(&["reproduce", "--model", &s(&model), "--samples", "200", "--out", &s(&traj)].map(String::from), dir.path());
        assert!(o.status.success(), "fixture reproduce: {}", String::from_utf8_lossy(&o.stderr));
        Fixtures { _dir: dir, model, traj }
    })
}

/// Writes the case's input files into `dir`.
fn write_files(case: &Value, dir: &Path) {
    let Some(files) = case.get("files").and_then(Value::as_object) else { return };
    for (name, spec) in files {
        let path = dir.join(name);
        if let Some(text) = spec.get("text").and_then(Value::as_str) {
            std::fs::write(&path, text).unwrap();
        } else if let Some(json) = spec.get("json") {
            std::fs::write(&path, json.to_string()).unwrap();
        } else if let Some(copy) = spec.get("copy").and_then(Value::as_str) {
            std::fs::copy(root().join("tests/bad_inputs/files").join(copy), &path).unwrap();
        } else if let Some(hex) = spec.get("hex").and_then(Value::as_str) {
            let bytes: Vec<u8> = (0..hex.len()).step_by(2).map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap()).collect();
            std::fs::write(&path, bytes).unwrap();
        } else if let Some(size) = spec.get("size").and_then(Value::as_u64) {
            // Sparse: the CLI must refuse it from its size, before reading it.
            std::fs::File::create(&path).unwrap().set_len(size).unwrap();
        } else {
            panic!("{}: file {name} has no text, json, copy, hex or size", case["id"]);
        }
    }
}

fn expand(arg: &str, input: &Path, out: &Path) -> String {
    let f = fixtures();
    arg.replace("{in}", &input.display().to_string())
        .replace("{out}", &out.display().to_string())
        .replace("{model}", &f.model.display().to_string())
        .replace("{traj}", &f.traj.display().to_string())
        .replace("{letter}", &root().join("data/letters/C.json").display().to_string())
}

/// `true` when some JSON array holds a null (serde_json writes NaN and ±Inf as null).
fn null_in_array(v: &Value) -> bool {
    match v {
        Value::Array(a) => a.iter().any(|x| x.is_null() || null_in_array(x)),
        Value::Object(o) => o.values().any(null_in_array),
        _ => false,
    }
}

/// Runs one case; `Err` says how it failed.
fn run_case(case: &Value) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let (input, out) = (dir.path().join("in"), dir.path().join("out"));
    std::fs::create_dir(&input).unwrap();
    std::fs::create_dir(&out).unwrap();
    write_files(case, &input);
    let args: Vec<String> = case["cli"].as_array().unwrap().iter().map(|a| expand(a.as_str().unwrap(), &input, &out)).collect();
    let o = mkt(&args, &out);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let left: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    let expect = case.get("cli_expect").unwrap_or(&case["expect"]).as_str().unwrap();
    if case.get("outcome").and_then(Value::as_str) == Some("ok") {
        if !o.status.success() {
            return Err(format!("expected success, got {:?}: {stderr}", o.status.code()));
        }
        for name in &left {
            let text = std::fs::read_to_string(out.join(name)).unwrap();
            let doc: Value = serde_json::from_str(&text).map_err(|e| format!("{name} is not JSON: {e}"))?;
            if null_in_array(&doc) {
                return Err(format!("{name} holds a non-finite number (null in an array)"));
            }
        }
        return if left.is_empty() { Err("no output file written".into()) } else { Ok(()) };
    }
    let mut problems = Vec::new();
    if o.status.code() != Some(2) {
        problems.push(format!("exit code {:?}, expected 2", o.status.code()));
    }
    let lines: Vec<&str> = stderr.lines().collect();
    if lines.len() != 1 {
        problems.push(format!("{} lines on stderr, expected exactly one", lines.len()));
    }
    if !stderr.starts_with("error: ") {
        problems.push("stderr does not start with `error: `".into());
    }
    if !stderr.contains(expect) {
        problems.push(format!("stderr lacks the expected text `{expect}`"));
    }
    if !o.stdout.is_empty() {
        problems.push(format!("{} bytes on stdout", o.stdout.len()));
    }
    if !left.is_empty() {
        problems.push(format!("files left in the output folder: {left:?}"));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("{}\n      stderr: {}", problems.join("; "), stderr.trim_end()))
    }
}

#[test]
fn every_catalogue_case_fails_cleanly_on_the_cli() {
    let doc = catalogue();
    let cases = doc["cases"].as_array().unwrap();
    let mut failures = Vec::new();
    for case in cases {
        if let Err(e) = run_case(case) {
            failures.push(format!("  {}: {e}", case["id"].as_str().unwrap()));
        }
    }
    assert!(failures.is_empty(), "{} of {} catalogue cases failed on the CLI:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

#[test]
fn the_catalogue_covers_the_issue() {
    let doc = catalogue();
    let cases = doc["cases"].as_array().unwrap();
    let errors = cases.iter().filter(|c| c.get("outcome").is_none()).count();
    assert!(errors >= 40, "{errors} error cases; issue 8 asks for at least 40");
    let mut ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    ids.sort_unstable();
    let before = ids.len();
    ids.dedup();
    assert_eq!(ids.len(), before, "duplicate case ids");
    for group in ["files", "demos", "models", "via", "robot"] {
        assert!(cases.iter().filter(|c| c["group"] == group).count() >= 5, "group {group} has fewer than 5 cases");
    }
    for c in cases {
        let id = c["id"].as_str().unwrap();
        assert!(c["cli"].as_array().is_some_and(|a| !a.is_empty()), "{id}: no CLI command");
        assert!(c.get("outcome").is_some() || !c["expect"].as_str().unwrap().is_empty(), "{id}: an error case needs an expected text");
        assert!(!c["wasm"].is_null() || c.get("wasm_note").and_then(Value::as_str).is_some(), "{id}: no WASM call and no note saying why");
    }
}
