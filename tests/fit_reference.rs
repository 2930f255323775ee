//! Reference values from scikit-learn's `GaussianMixture` and the `gmr` package
//! (tests/fixtures/reference/: `make_reference.py` made `em_gmr_w.json`; its README says how).
//!
//! Both sides start from the same mixture (our time-based initialisation, handed to sklearn as
//! weights/means/precisions_init) with the same absolute regulariser (sklearn's `reg_covar`,
//! our `Regularization::Absolute`), so EM follows the same sequence of mixtures:
//! - after exactly 10 iterations the parameters agree to 1e-9 (relative to each matrix's size);
//! - run to convergence (sklearn: |Δ mean log-likelihood| < 1e-13; we: |ΔL| ≤ 1e-15 |L|) they
//!   agree to 1e-6. The stopping rules differ in form (sklearn's is absolute on the per-sample
//!   mean, ours relative on the total), so both are run far past the point where it matters.
//!   sklearn also adds 10·ε_machine to every N_k, which changes nothing at these tolerances.
//!
//! GMR of the converged sklearn mixture, on a time grid that reaches 20 samples beyond the
//! data at both ends, agrees with `gmr.GMM.predict` / `condition(...).to_mvn()` to 1e-9.

use mkt_gmm::align::{align, AlignParams};
use mkt_gmm::demos::DemoSet;
use mkt_gmm::gmm::{em, init, EmParams, Gmm, Regularization, Samples};
use mkt_gmm::gmr::Gmr;
use mkt_gmm::import::import_bytes;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/reference/em_gmr_w.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(floats).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn mixture(v: &Value) -> Gmm {
    let priors = floats(&v["priors"]);
    let means = v["means"].as_array().unwrap().iter().map(|m| DVector::from_vec(floats(m))).collect();
    let covs = v["covariances"].as_array().unwrap().iter().map(matrix).collect();
    Gmm::new(priors, means, covs).unwrap()
}

/// |a − b| ≤ tol · max(1, |b|_max) entry by entry, for every part of two mixtures.
fn assert_same_mixture(ours: &Gmm, theirs: &Gmm, tol: f64, what: &str) {
    assert_eq!(ours.n_components(), theirs.n_components());
    for k in 0..ours.n_components() {
        assert!((ours.priors()[k] - theirs.priors()[k]).abs() <= tol, "{what}: prior {k}: {} vs {}", ours.priors()[k], theirs.priors()[k]);
        let scale = theirs.means()[k].amax().max(1.0);
        let dm = (&ours.means()[k] - &theirs.means()[k]).amax();
        assert!(dm <= tol * scale, "{what}: mean {k} differs by {dm}: {} vs {}", ours.means()[k], theirs.means()[k]);
        let scale = theirs.covariances()[k].amax().max(1.0);
        let dc = (&ours.covariances()[k] - &theirs.covariances()[k]).amax();
        assert!(dc <= tol * scale, "{what}: covariance {k} differs by {dc}");
    }
}

fn setup() -> (Value, Samples, EmParams, Vec<f64>) {
    let f = fixture();
    let rows: Vec<Vec<f64>> = f["samples"].as_array().unwrap().iter().map(floats).collect();
    let samples = Samples::new(3, rows.concat()).unwrap();
    let reg = f["settings"]["reg_covar"].as_f64().unwrap();
    let params = EmParams::default().with_regularization(Regularization::Absolute(reg));
    let eps = vec![reg; 3];
    (f, samples, params, eps)
}

#[test]
fn fixture_samples_are_our_alignment_of_letter_w() {
    let (f, samples, _, _) = setup();
    let demos = f["settings"]["demos"].as_u64().unwrap() as usize;
    let n = f["settings"]["samples_per_demo"].as_u64().unwrap() as usize;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/letters/W.json");
    let set = import_bytes(path, &std::fs::read(path).unwrap()).unwrap();
    let raw: Vec<_> = set.demos()[..demos]
        .iter()
        .map(|d| mkt_gmm::demos::RawDemo { t: Some(d.t.clone()), x: d.x.row_iter().map(|r| r.iter().copied().collect()).collect() })
        .collect();
    let subset = DemoSet::new("W", None, raw).unwrap();
    let ours = align(&subset, &AlignParams { samples: n, ..Default::default() }).unwrap().samples();
    assert_eq!(ours.len(), samples.len());
    for (a, b) in ours.as_slice().iter().zip(samples.as_slice()) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn time_based_initialisation_matches_the_script() {
    let (f, samples, _, eps) = setup();
    let k = f["settings"]["k"].as_u64().unwrap() as usize;
    let ours = init::time_bins(&samples, k, &eps).unwrap();
    assert_same_mixture(&ours, &mixture(&f["init"]), 1e-12, "initial mixture");
}

#[test]
fn em_matches_sklearn_after_ten_iterations() {
    let (f, samples, params, eps) = setup();
    let k = f["settings"]["k"].as_u64().unwrap() as usize;
    let iterations = f["settings"]["fixed_iterations"].as_u64().unwrap() as usize;
    let start = init::time_bins(&samples, k, &eps).unwrap();
    let (ours, report) = em::run(&samples, start, &params.with_tolerance(0.0).with_max_iterations(iterations), eps).unwrap();
    let theirs = &f["sklearn_fixed_iterations"];
    assert_eq!(theirs["n_iter"].as_u64().unwrap() as usize, report.iterations);
    assert_same_mixture(&ours, &mixture(theirs), 1e-9, "after 10 iterations");
    let ll = theirs["log_likelihood"].as_f64().unwrap();
    assert!((report.log_likelihood - ll).abs() <= 1e-9 * ll.abs(), "{} vs {ll}", report.log_likelihood);
}

#[test]
fn em_matches_sklearn_at_convergence() {
    let (f, samples, params, _) = setup();
    let k = f["settings"]["k"].as_u64().unwrap() as usize;
    let (ours, report) = em::fit(&samples, k, &params.with_tolerance(1e-15).with_max_iterations(100_000)).unwrap();
    assert!(report.converged);
    let theirs = &f["sklearn_converged"];
    assert_same_mixture(&ours, &mixture(theirs), 1e-6, "converged");
    let ll = theirs["log_likelihood"].as_f64().unwrap();
    assert!((report.log_likelihood - ll).abs() <= 1e-9 * ll.abs(), "{} vs {ll}", report.log_likelihood);
}

#[test]
fn gmr_matches_the_gmr_package() {
    let f = fixture();
    let gmm = mixture(&f["sklearn_converged"]);
    let g = &f["gmr"];
    let t = floats(&g["t"]);
    let r = Gmr::new(&gmm).predict(&t);
    for (i, ti) in t.iter().enumerate() {
        let mean = floats(&g["mean"][i]);
        let cov = matrix(&g["covariance"][i]);
        let beta = floats(&g["beta"][i]);
        for (a, m) in mean.iter().enumerate() {
            assert!((r.mean[(i, a)] - m).abs() <= 1e-9 * m.abs().max(1.0), "t = {ti}: mean {} vs {m}", r.mean[(i, a)]);
        }
        let dc = (&r.covariance[i] - &cov).amax();
        assert!(dc <= 1e-9 * cov.amax().max(1.0), "t = {ti}: covariance differs by {dc}");
        for (k, b) in beta.iter().enumerate() {
            assert!((r.beta[(i, k)] - b).abs() <= 1e-9, "t = {ti}: β_{k} {} vs {b}", r.beta[(i, k)]);
        }
    }
}
