//! The `.mat` importer on files written by scipy (`tests/fixtures/mat`, see its README): the
//! values must be those of the formula in `make_fixtures.py`, exactly (they are binary fractions).

use std::path::Path;

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::import_bytes;

const DT: f64 = 0.125;

/// Sample k of demo d: (x, y, z) of make_fixtures.py.
fn sample(d: usize, k: usize) -> [f64; 3] {
    let (d, k) = (d as f64, k as f64);
    [0.25 * k - d, k * k / 8.0 + 0.5 * d, 1.0 - 0.125 * k]
}

fn read(name: &str) -> DemoSet {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mat").join(name);
    import_bytes(&path.display().to_string(), &std::fs::read(&path).unwrap()).unwrap_or_else(|e| panic!("{e}"))
}

fn check(set: &DemoSet, dim: usize, time: impl Fn(usize, usize) -> f64) {
    assert_eq!((set.len(), set.dim()), (3, dim));
    for (d, demo) in set.demos().iter().enumerate() {
        assert_eq!(demo.len(), 5 + d);
        for k in 0..demo.len() {
            assert_eq!(demo.t[k], time(d, k), "demo {d} t[{k}]");
            assert_eq!(demo.x.row(k).iter().copied().collect::<Vec<_>>(), sample(d, k)[..dim].to_vec(), "demo {d} sample {k}");
        }
    }
}

#[test]
fn scipy_lasa_layout() {
    for file in ["lasa-plain.mat", "lasa-z.mat"] {
        let set = read(file);
        assert_eq!(set.dt, Some(DT));
        check(&set, 2, |d, k| 0.125 * k as f64 * (1 + d) as f64);
    }
}

#[test]
fn scipy_letters_layout() {
    for file in ["letters-plain.mat", "letters-z.mat"] {
        let set = read(file);
        assert_eq!(set.dt, None);
        check(&set, 2, |_, k| k as f64);
    }
}

#[test]
fn scipy_ds_opt_layout() {
    for file in ["dsopt-plain.mat", "dsopt-z.mat"] {
        let set = read(file);
        assert_eq!(set.dt, Some(DT));
        check(&set, 3, |_, k| k as f64 * DT);
    }
}
