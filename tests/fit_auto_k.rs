//! `--k auto` (BIC with the effective sample count, src/gmm/select.rs) picks 3 ≤ K ≤ 12 on
//! real handwriting: every PbDlib letter shipped in data/letters, and every LASA shape when
//! ../shared/data/json/lasa is present (LASA never enters the repository; the test says so and
//! checks only the letters when it is absent; /work/shared is tried too, for worktrees). Plain BIC over all samples, for comparison,
//! sits at the top of the 2..=15 range on most of them; the test prints both.

use std::path::{Path, PathBuf};

use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};

/// The LASA JSON folder: `$CARGO_MANIFEST_DIR/../shared` (CI: shared/ beside the clone), else
/// `/work/shared` (a git worktree on the development machine).
fn lasa_dir() -> Option<PathBuf> {
    [Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"), PathBuf::from("/work/shared")]
        .into_iter()
        .map(|p| p.join("data/json/lasa"))
        .find(|p| p.is_dir())
}

fn json_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "json")).collect();
    files.sort();
    files
}

/// (name, chosen K, K of least plain BIC) for every file, fitted on two threads.
fn choices(files: &[PathBuf]) -> Vec<(String, usize, usize)> {
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    let chunks: Vec<&[PathBuf]> = files.chunks(files.len().div_ceil(threads).max(1)).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|f| {
                            let set = import_bytes(&f.display().to_string(), &std::fs::read(f).unwrap()).unwrap();
                            let (model, _) = Model::fit(&set, &FitParams::default()).unwrap();
                            let fit = model.fit.unwrap();
                            let plain = fit.bic.iter().min_by(|a, b| a.bic.total_cmp(&b.bic)).unwrap().k;
                            (f.file_stem().unwrap().to_string_lossy().into_owned(), fit.k, plain)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    })
}

fn check(files: &[PathBuf], what: &str) {
    assert!(!files.is_empty(), "no JSON files for {what}");
    let picked = choices(files);
    for (name, k, plain) in &picked {
        println!("{what} {name}: K = {k} (plain BIC would pick {plain} among the K scanned)");
    }
    let bad: Vec<_> = picked.iter().filter(|(_, k, _)| !(3..=12).contains(k)).collect();
    assert!(bad.is_empty(), "{what}: K outside 3..=12 for {bad:?}");
}

#[test]
fn auto_k_is_between_3_and_12_for_every_letter() {
    check(&json_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters")), "letter");
}

#[test]
fn auto_k_is_between_3_and_12_for_every_lasa_shape() {
    let Some(dir) = lasa_dir() else {
        println!("skipped: ../shared/data/json/lasa is absent (LASA is not redistributed; put the shared data beside the repository)");
        return;
    };
    let files = json_files(&dir);
    assert_eq!(files.len(), 24, "the LASA set has 24 shapes");
    check(&files, "LASA");
}
