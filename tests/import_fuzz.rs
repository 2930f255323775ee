//! Random byte mutations of valid `.mat` and CSV files: the importers must return `Ok` or `Err`,
//! never panic, and an `Ok` set must hold only finite values.

mod support;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::{from_csv, from_mat, import_bytes};
use proptest::prelude::*;
use support::mat_writer::{cell, compress_element, header, matrix_element, num, record, scalar, M};

/// A LASA-like file's variables as raw `miMATRIX` elements (tags included).
fn elements() -> Vec<Vec<u8>> {
    let demos: Vec<M> = (0..2)
        .map(|d| {
            let t = 4 + d;
            record(&[
                ("pos", num(2, t, (0..2 * t).map(|k| f64::from(k) * 0.5).collect())),
                ("t", num(1, t, (0..t).map(|k| f64::from(k) * 0.1).collect())),
                ("vel", num(2, 1, vec![0.0, 1.0])),
            ])
        })
        .collect();
    vec![matrix_element("dt", &scalar(0.1), false), matrix_element("demos", &cell(1, 2, demos), false)]
}

/// Applies `(position, byte)` mutations (positions taken modulo the length) and a truncation.
fn mutate(mut bytes: Vec<u8>, edits: &[(usize, u8)], keep: Option<usize>) -> Vec<u8> {
    if bytes.is_empty() {
        return bytes;
    }
    for &(at, b) in edits {
        let n = bytes.len();
        bytes[at % n] = b;
    }
    if let Some(keep) = keep {
        bytes.truncate(keep % (bytes.len() + 1));
    }
    bytes
}

fn check(result: Result<DemoSet, mkt_gmm::import::ImportError>) {
    if let Ok(set) = result {
        assert!(set.demos().iter().all(|d| d.t.iter().chain(d.x.iter()).all(|v| v.is_finite())));
    }
}

const CSV: &str = "t,x,y\n0,0.5,1.5\n0.1,0.75,1.25\n0.2,1.0,1e-3\n0.3,-2,4\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn mutated_uncompressed_mat_never_panics(edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..12), keep in prop::option::of(any::<usize>())) {
        let mut file = header(false);
        elements().iter().for_each(|e| file.extend(e));
        let bytes = mutate(file, &edits, keep);
        check(from_mat("f.mat", &bytes));
        check(import_bytes("f", &bytes));
    }

    /// Mutates the variables before compressing them, so that the mutated bytes get past zlib's
    /// checksum and reach the parser through the `miCOMPRESSED` path.
    #[test]
    fn mutated_compressed_mat_never_panics(edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..12), raw_edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..3)) {
        let mut file = header(false);
        for element in elements() {
            file.extend(compress_element(&mutate(element, &edits, None), false));
        }
        let bytes = mutate(file, &raw_edits, None);
        check(from_mat("f.mat", &bytes));
    }

    #[test]
    fn mutated_csv_never_panics(edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..8), keep in prop::option::of(any::<usize>())) {
        let bytes = mutate(CSV.as_bytes().to_vec(), &edits, keep);
        check(from_csv("f.csv", &bytes));
        check(import_bytes("f", &bytes));
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        for name in ["a.mat", "a.csv", "a.json", "a"] {
            check(import_bytes(name, &bytes));
        }
    }
}

#[test]
fn the_unmutated_inputs_import() {
    let mut file = header(false);
    elements().iter().for_each(|e| file.extend(e));
    assert_eq!(from_mat("f.mat", &file).unwrap().len(), 2);
    assert_eq!(from_csv("f.csv", CSV.as_bytes()).unwrap().demos()[0].len(), 4);
}
