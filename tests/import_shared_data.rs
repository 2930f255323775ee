//! The `.mat` importer on the real files of `../shared/data` (2Dletters, ds-opt 3D, LASA): each
//! imported set must equal its JSON conversion in `../shared/data/json` to the 10 significant
//! digits the JSON keeps. The files are read at run time and never copied into the repository
//! (LASA may not be redistributed); without `../shared/data` the test prints a note and passes.

use std::path::{Path, PathBuf};

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::{from_json, from_mat, import_bytes};

/// The JSON keeps 10 significant digits: a relative difference of at most 5e-10 (plus rounding).
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// `$CARGO_MANIFEST_DIR/../shared/data` (CI's layout), else `/work/shared/data` (a worktree
/// on the development machine).
fn shared_data() -> Option<PathBuf> {
    let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let found = [beside.clone(), PathBuf::from("/work/shared/data")].into_iter().find(|d| d.is_dir());
    if found.is_none() {
        println!("note: {} is absent; the real-file comparison is skipped", beside.display());
    }
    found
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= RELATIVE_TOLERANCE * a.abs().max(b.abs())
}

fn assert_same(mat: &DemoSet, json: &DemoSet, what: &str) {
    assert_eq!(mat.len(), json.len(), "{what}: number of demos");
    assert_eq!(mat.dim(), json.dim(), "{what}: dimension");
    match (mat.dt, json.dt) {
        (Some(a), Some(b)) => assert!(close(a, b), "{what}: dt {a} vs {b}"),
        (a, b) => assert_eq!(a, b, "{what}: dt"),
    }
    for (i, (m, j)) in mat.demos().iter().zip(json.demos()).enumerate() {
        assert_eq!(m.len(), j.len(), "{what}: demo {i} length");
        for (k, (a, b)) in m.t.iter().zip(&j.t).enumerate() {
            assert!(close(*a, *b), "{what}: demo {i} t[{k}] = {a}, JSON has {b}");
        }
        for (k, (a, b)) in m.x.iter().zip(j.x.iter()).enumerate() {
            assert!(close(*a, *b), "{what}: demo {i} x (column-major index {k}) = {a}, JSON has {b}");
        }
    }
}

/// Imports every `.mat` of `dataset` and compares it with `json/<dataset>/<stem>.json`.
fn compare_dataset(dataset: &str) -> usize {
    let Some(root) = shared_data() else { return 0 };
    let dir = root.join(dataset);
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "mat")).collect();
    files.sort();
    for path in &files {
        let stem = path.file_stem().unwrap().to_str().unwrap();
        let bytes = std::fs::read(path).unwrap();
        let mat = from_mat(&path.display().to_string(), &bytes).unwrap_or_else(|e| panic!("{e}"));
        // Content sniffing must find the MAT format without the extension too.
        assert_eq!(import_bytes(stem, &bytes).as_ref(), Ok(&mat), "{stem}: detection without extension");
        let json_path = root.join("json").join(dataset).join(format!("{stem}.json"));
        let json = from_json(&json_path.display().to_string(), &std::fs::read(&json_path).unwrap()).unwrap();
        assert_eq!(mat.name, stem);
        assert_same(&mat, &json, &path.display().to_string());
    }
    assert!(!files.is_empty(), "no .mat files in {}", dir.display());
    files.len()
}

#[test]
fn pbdlib_2dletters_equal_their_json() {
    let n = compare_dataset("2Dletters");
    println!("compared {n} 2Dletters files");
}

#[test]
fn ds_opt_3d_equal_their_json() {
    let n = compare_dataset("ds-opt-3d");
    println!("compared {n} ds-opt-3d files");
}

#[test]
fn lasa_shapes_equal_their_json() {
    if shared_data().is_some_and(|d| !d.join("lasa").is_dir()) {
        println!("note: ../shared/data/lasa is absent; skipped");
        return;
    }
    let n = compare_dataset("lasa");
    println!("compared {n} LASA files");
}
