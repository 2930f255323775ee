//! The two-stage search of `k: auto` (src/gmm/select.rs `select_k`: a loose-tolerance fit of
//! every K, then full fits of the K near the best) chooses the same K as fitting every K at
//! full tolerance (`select_k_exhaustive`), and returns the same model bit for bit, on every
//! shipped data set: the 20 PbDlib letters and the 3D pick-and-place sets, at the defaults.
//! The search stops once the BIC has clearly turned (`SEARCH_STOP_AFTER` K in a row more than
//! `SEARCH_MARGIN` above the best); the last test checks that it does stop, and where.

use mkt_gmm::align::align;
use mkt_gmm::gmm::select::{SEARCH_MARGIN, SEARCH_STOP_AFTER};
use mkt_gmm::gmm::{select_k, select_k_exhaustive, KChoice};
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::FitParams;

fn shipped_sets() -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for dir in ["data/letters", "data/pick-place"] {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "json")));
    }
    files.sort();
    files
}

#[test]
fn the_search_chooses_the_exhaustive_k_on_every_shipped_set() {
    let params = FitParams::default();
    let files = shipped_sets();
    assert!(files.len() >= 20, "expected the 20 letters and the 3D sets, found {}", files.len());
    let threads = 2;
    let chunks: Vec<_> = files.chunks(files.len().div_ceil(threads)).collect();
    let rows: Vec<(String, usize, usize, bool)> = std::thread::scope(|scope| {
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                let params = &params;
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|f| {
                            let set = import_bytes(&f.display().to_string(), &std::fs::read(f).unwrap()).unwrap();
                            let aligned = align(&set, &params.align).unwrap();
                            let samples = aligned.samples();
                            let n = aligned.time.len();
                            let (fast, _, _) = select_k(&samples, n, params.k, &params.em).unwrap();
                            let (full, _, _) = select_k_exhaustive(&samples, n, params.k, &params.em).unwrap();
                            let name = f.file_name().unwrap().to_string_lossy().into_owned();
                            (name, fast.n_components(), full.n_components(), fast == full)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    for (name, fast, full, same) in &rows {
        println!("{name}: search K = {fast}, exhaustive K = {full}, same model: {same}");
    }
    let differing: Vec<_> = rows.iter().filter(|(_, fast, full, same)| fast != full || !same).collect();
    assert!(differing.is_empty(), "the search differs from the exhaustive fit on {differing:?}");
}

#[test]
fn the_search_stops_once_the_bic_has_clearly_turned() {
    let params = FitParams::default();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters/W.json");
    let set = import_bytes("W.json", &std::fs::read(path).unwrap()).unwrap();
    let aligned = align(&set, &params.align).unwrap();
    let samples = aligned.samples();
    let (gmm, _, scores) = select_k(&samples, aligned.time.len(), params.k, &params.em).unwrap();
    let ks: Vec<usize> = scores.iter().map(|s| s.k).collect();
    let KChoice::Auto { min, max } = params.k else { panic!("the default K is auto") };
    let last = *ks.last().unwrap();
    // Every K from the bottom of the range up to where the search stopped, short of the top.
    assert_eq!(ks, (min..=last).collect::<Vec<_>>());
    assert!(last < max, "the search went through the whole range {min}..={max}");
    // It stopped because the last SEARCH_STOP_AFTER K are all clearly worse than the chosen K
    // (whose full score is at most the best search score), and not earlier than that.
    let chosen = scores.iter().find(|s| s.k == gmm.n_components()).unwrap().effective_bic;
    let tail = &scores[scores.len() - SEARCH_STOP_AFTER..];
    assert!(tail.iter().all(|s| s.effective_bic > chosen + SEARCH_MARGIN), "{scores:?}");
    assert!(tail[0].k > gmm.n_components());
}
