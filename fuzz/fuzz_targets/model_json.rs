//! Model JSON on arbitrary text: an error, or a model whose JSON round-trips and whose
//! reproduction is either finite or detected as not finite (the CLI refuses it then).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mkt_gmm::model::Model;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = Model::from_json(text) else { return };
    let again = Model::from_json(&model.to_json()).expect("a loaded model re-loads from its own JSON");
    assert_eq!(again, model, "model JSON round trip changed the model");
    let g = &model.gmm;
    let total: f64 = g.priors().iter().sum();
    assert!((total - 1.0).abs() < 1e-6, "priors sum to {total}");
    for c in g.covariances() {
        assert!(c.iter().all(|v| v.is_finite()));
        assert!((c - c.transpose()).amax() <= 1e-9 * c.amax().max(1.0), "asymmetric covariance");
        assert!(c.clone().cholesky().is_some(), "a loaded covariance is not positive definite");
    }
    let r = model.reproduce(16);
    if r.is_finite() {
        for s in &r.covariance {
            assert!((s - s.transpose()).amax() <= 1e-6 * s.amax().max(1e-300), "GMR covariance not symmetric");
        }
    }
});
