//! EM invariants (ALGORITHM.md §2, §9): the log-likelihood never decreases between
//! iterations, responsibilities sum to 1, every covariance is symmetric positive definite,
//! priors are a distribution and components come out in time order. Checked on a real letter
//! and, by proptest, on random data for both initialisations.
//!
//! Monotonicity is exact for EM itself, so it is checked with a negligible regulariser
//! (ε = 1e-10 of each dimension's variance). With the default ε = 1e-4 the M-step is not the
//! maximiser of a fixed objective (src/gmm/em.rs explains) and ln L may fall slightly late in a
//! fit (proptest found 1.8e-4 of |L|), so there only the other invariants are checked.

use mkt_gmm::align::{align, AlignParams};
use mkt_gmm::gmm::{fit, EmParams, Gmm, Init, Regularization, Samples};
use mkt_gmm::import::import_bytes;
use mkt_gmm::linalg::is_symmetric_positive_definite;
use proptest::prelude::*;

fn letter(name: &str, samples: usize) -> Samples {
    let path = format!("{}/data/letters/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let set = import_bytes(&path, &std::fs::read(&path).unwrap()).unwrap();
    align(&set, &AlignParams { samples, ..Default::default() }).unwrap().samples()
}

/// EM with a regulariser too small to matter, for which the ascent of ln L is exact.
fn plain_em() -> EmParams {
    EmParams::default().with_regularization(Regularization::Relative(1e-10))
}

/// Every invariant of a fitted mixture; `Err` names the first one broken. `fall` is how much
/// of |L| the log-likelihood may lose in one iteration: for plain EM 1e-9 (rounding), plus
/// 1e-6 nats per sample for what the negligible ε still moves.
fn check_invariants(samples: &Samples, gmm: &Gmm, history: &[f64], fall: f64) -> Result<(), String> {
    let slack = |l: f64| fall * l.abs().max(1.0) + 1e-6 * samples.len() as f64;
    for (i, w) in history.windows(2).enumerate() {
        if w[1] < w[0] - slack(w[0]) {
            return Err(format!("log-likelihood fell from {} to {} at iteration {}", w[0], w[1], i + 1));
        }
    }
    let k = gmm.n_components();
    let resp = gmm.responsibilities(samples).map_err(|e| e.to_string())?;
    for (n, r) in resp.chunks_exact(k).enumerate() {
        let sum: f64 = r.iter().sum();
        if (sum - 1.0).abs() > 1e-12 || r.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(format!("responsibilities of sample {n} are {r:?} (sum {sum})"));
        }
    }
    if let Some(c) = gmm.covariances().iter().position(|c| !is_symmetric_positive_definite(c) || c != &c.transpose()) {
        return Err(format!("covariance {c} is not symmetric positive definite: {}", gmm.covariances()[c]));
    }
    let prior_sum: f64 = gmm.priors().iter().sum();
    if (prior_sum - 1.0).abs() > 1e-12 || gmm.priors().iter().any(|p| p.is_nan() || *p <= 0.0) {
        return Err(format!("priors {:?} are not a distribution", gmm.priors()));
    }
    let t = gmm.time_means();
    if t.windows(2).any(|w| w[0] > w[1]) {
        return Err(format!("time means {t:?} are not in order"));
    }
    let ll = gmm.log_likelihood(samples).map_err(|e| e.to_string())?;
    let last = *history.last().ok_or("empty history")?;
    if (ll - last).abs() > 1e-9 * ll.abs().max(1.0) {
        return Err(format!("history ends at {last} but the returned mixture scores {ll}"));
    }
    Ok(())
}

#[test]
fn em_on_letter_w_keeps_every_invariant() {
    let s = letter("W", 100);
    for init in [Init::Time, Init::Kmeans] {
        for k in [1, 3, 6, 10] {
            for (params, fall) in [(plain_em(), 1e-9), (EmParams::default(), f64::INFINITY)] {
                let (gmm, report) = fit(&s, k, &params.with_init(init).with_seed(3)).unwrap();
                assert!(report.history.len() >= 2, "{init:?} K={k}: {} iterations", report.history.len());
                check_invariants(&s, &gmm, &report.history, fall).unwrap_or_else(|e| panic!("{init:?}, K = {k}, fall {fall}: {e}"));
            }
        }
    }
}

#[test]
fn k_means_initialisation_is_deterministic_per_seed() {
    let s = letter("C", 60);
    let params = EmParams::default().with_init(Init::Kmeans);
    let a = fit(&s, 5, &params.clone().with_seed(11)).unwrap().0;
    let b = fit(&s, 5, &params.clone().with_seed(11)).unwrap().0;
    assert_eq!(a, b);
}

#[test]
fn stops_at_max_iterations_and_reports_it() {
    let s = letter("V", 50);
    let (_, report) = fit(&s, 4, &EmParams::default().with_tolerance(0.0).with_max_iterations(7)).unwrap();
    assert_eq!(report.iterations, 7);
    assert!(!report.converged);
    // Seven E-steps score the initial mixture and six M-steps; the last entry scores the seventh.
    assert_eq!(report.history.len(), 8);
}

/// Random samples: a few noisy strokes in (t, x, y) or (t, x, y, z), with random scales.
fn random_samples() -> impl Strategy<Value = Samples> {
    (2usize..=3, 20usize..120, proptest::collection::vec(-5.0f64..5.0, 12), 0.01f64..100.0, any::<u64>()).prop_map(
        |(d, n, coef, scale, seed)| {
            let mut state = seed | 1;
            let mut noise = move || {
                // xorshift: reproducible noise from the proptest seed.
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let mut data = Vec::new();
            for i in 0..n {
                let t = i as f64;
                data.push(t);
                for a in 0..d {
                    let u = t / n as f64;
                    data.push(scale * (coef[a] + coef[a + 3] * u + coef[a + 6] * (6.0 * u).sin()) + scale * 0.05 * noise());
                }
            }
            Samples::new(d + 1, data).unwrap()
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn em_invariants_hold_on_random_data(s in random_samples(), k in 1usize..6, kmeans in any::<bool>(), seed in 0u64..1000) {
        let init = if kmeans { Init::Kmeans } else { Init::Time };
        for (params, fall) in [(plain_em(), 1e-9), (EmParams::default(), f64::INFINITY)] {
            match fit(&s, k, &params.with_init(init).with_seed(seed)) {
                Ok((gmm, report)) => {
                    prop_assert!(report.log_likelihood.is_finite());
                    if let Err(e) = check_invariants(&s, &gmm, &report.history, fall) {
                        return Err(TestCaseError::fail(format!("fall {fall}: {e}")));
                    }
                }
                // A collapsed k-means cluster is a named error, never a panic or a NaN model.
                Err(e) => prop_assert!(kmeans, "time-based init failed: {e}"),
            }
        }
    }
}
