//! Expectation–maximisation for a full-covariance GMM (paper Table 2, steps 1–2;
//! ALGORITHM.md §2).
//!
//! E-step, in log space: ln r_nk = ln π_k + ln N(ξ_n; μ_k, Σ_k) − ln Σ_j π_j N(ξ_n; μ_j, Σ_j),
//! with ln N from the Cholesky factor of Σ_k (no inverse) and the denominator by log-sum-exp.
//!
//! M-step: N_k = Σ_n r_nk, π_k = N_k / N, μ_k = Σ_n r_nk ξ_n / N_k,
//! Σ_k = Σ_n r_nk (ξ_n − μ_k)(ξ_n − μ_k)ᵀ / N_k + diag(ε), where ε is the regulariser
//! ([`Regularization`]): by default relative to each dimension's data variance, because time
//! and space have different units (ALGORITHM.md writes ε I; per-dimension ε is the same idea
//! made unit-safe), so no covariance can go singular. This is scikit-learn's `reg_covar`.
//!
//! Monotonicity: plain EM never decreases ln L. With ε the M-step is no longer the exact
//! maximiser of a fixed objective (it maximises the expected log-likelihood penalised by
//! −½ N_k tr(diag(ε) Σ_k⁻¹), a penalty weighted by the current N_k), so late in a fit ln L can
//! fall slightly (seen in tests: up to 1.8e-4 of |L|) while EM moves on to the regularised
//! fixed point, the one scikit-learn's `reg_covar` also reaches. Stopping at the first fall
//! would stop short of it (by 1e-3 in a prior on tests/fit_reference.rs's data), so EM goes on.
//! tests/fit_em.rs checks exact monotonicity with a negligible ε.
//!
//! Stop when the relative change of the log-likelihood |ΔL| / |L| falls below `tolerance`, or
//! after `max_iterations`. Components come out sorted by time mean.

use nalgebra::{DMatrix, DVector};

use super::error::FitError;
use super::init;
use super::mixture::{Gmm, Samples};
use crate::linalg::{log_sum_exp, symmetrize, FactoredGaussian};

/// How the initial mixture is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// Split [t_min, t_max] into K equal bins (deterministic; the default for trajectories).
    Time,
    /// k-means++ seeding then Lloyd iterations, with [`EmParams::seed`].
    Kmeans,
}

/// The covariance regulariser added to the diagonal after every M-step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind", content = "value")]
pub enum Regularization {
    /// ε_d = value · Var(ξ_d) per dimension d (default 1e-4).
    Relative(f64),
    /// ε_d = value for every dimension (scikit-learn's `reg_covar`).
    Absolute(f64),
}

/// EM settings. Build with [`EmParams::default`] and the `with_*` methods.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EmParams {
    /// Initialisation.
    pub init: Init,
    /// Seed of the k-means++ initialisation.
    pub seed: u64,
    /// Relative log-likelihood change that stops EM.
    pub tolerance: f64,
    /// Most EM iterations.
    pub max_iterations: usize,
    /// Covariance regulariser.
    pub regularization: Regularization,
}

impl Default for EmParams {
    fn default() -> Self {
        Self { init: Init::Time, seed: 0, tolerance: 1e-8, max_iterations: 500, regularization: Regularization::Relative(1e-4) }
    }
}

impl EmParams {
    /// Sets the initialisation.
    #[must_use]
    pub fn with_init(mut self, init: Init) -> Self {
        self.init = init;
        self
    }

    /// Sets the k-means++ seed.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Sets the stopping tolerance.
    #[must_use]
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Sets the iteration cap.
    #[must_use]
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// Sets the regulariser.
    #[must_use]
    pub fn with_regularization(mut self, regularization: Regularization) -> Self {
        self.regularization = regularization;
        self
    }

    /// Checks every parameter once, so the EM loop can trust them.
    ///
    /// # Errors
    /// [`FitError::InvalidParameter`] naming the parameter.
    pub fn validate(&self) -> Result<(), FitError> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(FitError::InvalidParameter { name: "tolerance", reason: format!("{} is not a number ≥ 0", self.tolerance) });
        }
        if self.max_iterations == 0 || self.max_iterations > 100_000 {
            return Err(FitError::InvalidParameter {
                name: "max_iterations",
                reason: format!("{} is outside 1..=100000", self.max_iterations),
            });
        }
        let (Regularization::Relative(r) | Regularization::Absolute(r)) = self.regularization;
        if !(r.is_finite() && r > 0.0) {
            return Err(FitError::InvalidParameter { name: "regularization", reason: format!("{r} is not a positive number") });
        }
        Ok(())
    }

    /// The regulariser ε_d for each dimension of `samples`.
    pub(crate) fn regularizer(&self, samples: &Samples) -> Vec<f64> {
        match self.regularization {
            Regularization::Absolute(r) => vec![r; samples.dim()],
            Regularization::Relative(r) => {
                let (_, var) = samples.mean_and_variance();
                // A dimension with no spread still gets a tiny positive ε.
                let floor = var.iter().copied().fold(0.0, f64::max).max(1.0) * 1e-12;
                var.iter().map(|&v| (r * v).max(floor)).collect()
            }
        }
    }
}

/// What a fit did.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EmReport {
    /// EM iterations run.
    pub iterations: usize,
    /// `true` when the tolerance was met before `max_iterations`.
    pub converged: bool,
    /// Final total log-likelihood.
    pub log_likelihood: f64,
    /// Log-likelihood of each mixture EM went through, the initial one first: entry i is
    /// scored by iteration i's E-step, before its M-step; the last entry is always the
    /// returned mixture's ([`EmReport::log_likelihood`]).
    pub history: Vec<f64>,
    /// The regulariser used, per dimension.
    pub regularizer: Vec<f64>,
}

/// Where a running fit is, reported to the callback of [`fit_with_progress`] after every E-step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmProgress {
    /// Iterations done so far (1 after the first E-step).
    pub iteration: usize,
    /// The iteration cap ([`EmParams::max_iterations`]).
    pub max_iterations: usize,
    /// Total log-likelihood of the mixture just scored.
    pub log_likelihood: f64,
    /// Relative change |ΔL| / |L| from the previous iteration (`None` at the first).
    pub relative_change: Option<f64>,
}

/// Checks K against the data.
pub(crate) fn check_k(k: usize, samples: &Samples) -> Result<(), FitError> {
    if k == 0 {
        return Err(FitError::ZeroComponents);
    }
    if k > samples.len() {
        return Err(FitError::TooManyComponents { k, samples: samples.len() });
    }
    Ok(())
}

/// Fits a K-component GMM to `samples` by EM.
///
/// # Errors
/// [`FitError`] for bad K or parameters, or data that EM cannot fit (empty time bin,
/// collapsed component, non-finite log-likelihood).
pub fn fit(samples: &Samples, k: usize, params: &EmParams) -> Result<(Gmm, EmReport), FitError> {
    fit_with_progress(samples, k, params, &mut |_| {})
}

/// [`fit`], calling `progress` after every E-step (for long fits: the caller prints or draws;
/// the core never does).
///
/// # Errors
/// As [`fit`].
pub fn fit_with_progress(
    samples: &Samples,
    k: usize,
    params: &EmParams,
    progress: &mut dyn FnMut(EmProgress),
) -> Result<(Gmm, EmReport), FitError> {
    let mut run = start(samples, k, params)?;
    let converged = run.advance(params.tolerance, params.max_iterations, progress)?;
    run.report(converged)
}

/// The EM run of [`fit`] before its first pass: parameters and K checked, the regulariser and
/// the initial mixture made.
///
/// # Errors
/// As [`fit`].
pub(crate) fn start<'s>(samples: &'s Samples, k: usize, params: &EmParams) -> Result<Run<'s>, FitError> {
    params.validate()?;
    check_k(k, samples)?;
    let reg = params.regularizer(samples);
    let start = match params.init {
        Init::Time => init::time_bins(samples, k, &reg)?,
        Init::Kmeans => init::kmeans_plus_plus(samples, k, &reg, params.seed)?,
    };
    Ok(Run::new(samples, start, reg))
}

/// EM iterations from a given mixture.
///
/// # Errors
/// As [`fit`].
pub fn run(samples: &Samples, gmm: Gmm, params: &EmParams, reg: Vec<f64>) -> Result<(Gmm, EmReport), FitError> {
    run_with_progress(samples, gmm, params, reg, &mut |_| {})
}

/// [`run`] with a progress callback, as [`fit_with_progress`].
///
/// # Errors
/// As [`fit`].
pub fn run_with_progress(
    samples: &Samples,
    gmm: Gmm,
    params: &EmParams,
    reg: Vec<f64>,
    progress: &mut dyn FnMut(EmProgress),
) -> Result<(Gmm, EmReport), FitError> {
    let mut run = Run::new(samples, gmm, reg);
    let converged = run.advance(params.tolerance, params.max_iterations, progress)?;
    run.report(converged)
}

/// An EM run that can stop at one tolerance and later go on to a tighter one (the search of
/// `k: auto`, src/gmm/select.rs). EM's iterates do not depend on the tolerance, which only
/// says where to stop, so stopping at τ_s ≥ τ and going on to τ reaches exactly the mixture,
/// report and history of one run at τ (bit for bit: the same passes in the same order).
pub(crate) struct Run<'s> {
    samples: &'s Samples,
    reg: Vec<f64>,
    /// The mixture the next pass scores, or the one `scored` scored.
    gmm: Gmm,
    /// The last pass over `gmm`, when its stopping test has not moved EM on yet: its
    /// log-likelihood and the M-step's next mixture.
    scored: Option<(f64, Result<Gmm, FitError>)>,
    /// The log-likelihood of the mixture before `gmm`.
    previous: f64,
    history: Vec<f64>,
    iterations: usize,
}

impl<'s> Run<'s> {
    /// A run from `gmm`, no pass made yet.
    pub(crate) fn new(samples: &'s Samples, gmm: Gmm, reg: Vec<f64>) -> Self {
        Self { samples, reg, gmm, scored: None, previous: f64::NEG_INFINITY, history: Vec::new(), iterations: 0 }
    }

    /// Iterates until |ΔL| ≤ `tolerance` |L| (`Ok(true)`) or until `max_iterations` passes in
    /// all have been made (`Ok(false)`). Called again with a smaller tolerance, it first
    /// re-tests the last pass, then goes on.
    ///
    /// # Errors
    /// As [`fit`].
    pub(crate) fn advance(
        &mut self,
        tolerance: f64,
        max_iterations: usize,
        progress: &mut dyn FnMut(EmProgress),
    ) -> Result<bool, FitError> {
        loop {
            let ll = match &self.scored {
                Some((ll, _)) => *ll,
                None => {
                    if self.iterations >= max_iterations {
                        return Ok(false);
                    }
                    // E-step and M-step statistics in one pass (src/gmm/pass.rs); the same
                    // mixture as `e_step` then `m_step`, without the n × K responsibilities.
                    let (ll, next) = super::pass::em_pass(self.samples, &self.gmm, &self.reg)?;
                    if !ll.is_finite() {
                        return Err(FitError::NonFinite { iteration: self.iterations });
                    }
                    self.history.push(ll);
                    self.iterations += 1;
                    let change = (ll - self.previous).abs() / ll.abs().max(f64::MIN_POSITIVE);
                    progress(EmProgress {
                        iteration: self.iterations,
                        max_iterations,
                        log_likelihood: ll,
                        relative_change: (self.iterations > 1).then_some(change),
                    });
                    self.scored = Some((ll, next));
                    ll
                }
            };
            if self.iterations > 1 && (ll - self.previous).abs() <= tolerance * ll.abs().max(f64::MIN_POSITIVE) {
                return Ok(true);
            }
            let (ll, next) = self.scored.take().expect("scored above");
            self.previous = ll;
            self.gmm = next?;
        }
    }

    /// The mixture where the run stands (the one [`Run::report`] would return).
    pub(crate) fn gmm(&self) -> &Gmm {
        &self.gmm
    }

    /// The log-likelihood of the mixture [`Run::report`] would return.
    ///
    /// # Errors
    /// As [`fit`].
    pub(crate) fn log_likelihood(&self, converged: bool) -> Result<f64, FitError> {
        match (&self.scored, converged) {
            (Some((ll, _)), true) => Ok(*ll),
            // The last M-step's mixture has not been scored yet.
            _ => {
                let ll = self.gmm.log_likelihood(self.samples)?;
                if ll.is_finite() {
                    Ok(ll)
                } else {
                    Err(FitError::NonFinite { iteration: self.iterations })
                }
            }
        }
    }

    /// The mixture and report where the run stands (`converged` as [`Run::advance`] said).
    ///
    /// # Errors
    /// As [`fit`].
    pub(crate) fn report(&self, converged: bool) -> Result<(Gmm, EmReport), FitError> {
        let mut history = self.history.clone();
        if !converged {
            history.push(self.log_likelihood(false)?);
        }
        let log_likelihood = *history.last().expect("at least one iteration ran");
        let report = EmReport { iterations: self.iterations, converged, log_likelihood, history, regularizer: self.reg.clone() };
        Ok((self.gmm.clone(), report))
    }
}

/// E-step: fills `resp` (row-major `n × K`) and returns the total log-likelihood.
/// (The reference form of the fused pass that [`run`] uses; kept for tests.)
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn e_step(samples: &Samples, gmm: &Gmm, resp: &mut [f64], reg: &[f64]) -> Result<f64, FitError> {
    let k = gmm.n_components();
    let factored: Vec<FactoredGaussian> = gmm
        .means()
        .iter()
        .zip(gmm.covariances())
        .enumerate()
        .map(|(c, (m, s))| FactoredGaussian::new(m, s).ok_or(FitError::NotPositiveDefinite { component: c, regularizer: reg[0] }))
        .collect::<Result<_, _>>()?;
    let log_priors: Vec<f64> = gmm.priors().iter().map(|p| p.ln()).collect();
    let mut total = 0.0;
    for (x, r) in samples.rows().zip(resp.chunks_exact_mut(k)) {
        for c in 0..k {
            r[c] = log_priors[c] + factored[c].log_pdf(x);
        }
        let norm = log_sum_exp(r);
        total += norm;
        for v in r.iter_mut() {
            *v = (*v - norm).exp();
        }
    }
    Ok(total)
}

/// M-step from responsibilities (row-major `n × K`) (the reference form, as [`e_step`]).
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn m_step(samples: &Samples, resp: &[f64], k: usize, reg: &[f64]) -> Result<Gmm, FitError> {
    let dim = samples.dim();
    let n = samples.len() as f64;
    let mut weight = vec![0.0; k];
    let mut means = vec![DVector::<f64>::zeros(dim); k];
    for (x, r) in samples.rows().zip(resp.chunks_exact(k)) {
        for c in 0..k {
            weight[c] += r[c];
            for d in 0..dim {
                means[c][d] += r[c] * x[d];
            }
        }
    }
    for c in 0..k {
        // A component with (almost) no responsibility left has collapsed: its mean would be
        // 0/0. (Its covariance could not go singular, thanks to ε, but it explains nothing.)
        if weight[c].is_nan() || weight[c] <= 1e-10 * n {
            return Err(FitError::EmptyComponent { component: c });
        }
        means[c] /= weight[c];
    }
    let mut covs = vec![DMatrix::<f64>::zeros(dim, dim); k];
    let mut diff = [0.0f64; crate::linalg::MAX_JOINT_DIM];
    for (x, r) in samples.rows().zip(resp.chunks_exact(k)) {
        for c in 0..k {
            for d in 0..dim {
                diff[d] = x[d] - means[c][d];
            }
            let cov = &mut covs[c];
            for i in 0..dim {
                let ri = r[c] * diff[i];
                for j in 0..=i {
                    cov[(i, j)] += ri * diff[j];
                }
            }
        }
    }
    for c in 0..k {
        let cov = &mut covs[c];
        for i in 0..dim {
            for j in 0..=i {
                let v = cov[(i, j)] / weight[c];
                cov[(i, j)] = v;
                cov[(j, i)] = v;
            }
            cov[(i, i)] += reg[i];
        }
        symmetrize(cov);
    }
    let priors = weight.iter().map(|w| w / n).collect();
    Ok(Gmm::from_parts_unchecked(priors, means, covs))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Two noisy line pieces in (t, x, y).
    fn two_strokes() -> Samples {
        let mut data = Vec::new();
        for i in 0..200 {
            let t = i as f64 / 199.0;
            let wiggle = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
            let (x, y) = if t < 0.5 { (t, 2.0 * t) } else { (t, 2.0 - 2.0 * t) };
            data.extend([t, x + 0.01 * wiggle, y - 0.01 * wiggle]);
        }
        Samples::new(3, data).unwrap()
    }

    #[test]
    fn log_likelihood_never_decreases_and_components_are_time_ordered() {
        let s = two_strokes();
        for init in [Init::Time, Init::Kmeans] {
            let (gmm, report) = fit(&s, 4, &EmParams::default().with_init(init).with_seed(7)).unwrap();
            for w in report.history.windows(2) {
                assert!(w[1] >= w[0] - 1e-9 * w[0].abs(), "{init:?}: {} then {}", w[0], w[1]);
            }
            let t = gmm.time_means();
            assert!(t.windows(2).all(|w| w[0] <= w[1]), "{t:?}");
            assert!((gmm.priors().iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(gmm.covariances().iter().all(crate::linalg::is_symmetric_positive_definite));
        }
    }

    #[test]
    fn responsibilities_sum_to_one() {
        let s = two_strokes();
        let (gmm, _) = fit(&s, 3, &EmParams::default()).unwrap();
        let mut resp = vec![0.0; s.len() * 3];
        let reg = EmParams::default().regularizer(&s);
        e_step(&s, &gmm, &mut resp, &reg).unwrap();
        for r in resp.chunks_exact(3) {
            assert!((r.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn progress_is_reported_once_per_iteration_with_the_history() {
        let s = two_strokes();
        let mut seen = Vec::new();
        let (_, report) = fit_with_progress(&s, 3, &EmParams::default(), &mut |p| seen.push(p)).unwrap();
        assert_eq!(seen.len(), report.iterations);
        for (i, p) in seen.iter().enumerate() {
            assert_eq!(p.iteration, i + 1);
            assert_eq!(p.log_likelihood, report.history[i]);
            assert_eq!(p.relative_change.is_some(), i > 0);
        }
        let (plain, _) = fit(&s, 3, &EmParams::default()).unwrap();
        assert_eq!(plain, fit_with_progress(&s, 3, &EmParams::default(), &mut |_| {}).unwrap().0);
    }

    #[test]
    fn a_run_stopped_loosely_then_taken_on_equals_one_run_at_the_tight_tolerance() {
        // The search of `k: auto` relies on it: the same mixture, report and history, bit for bit.
        let s = two_strokes();
        for (k, init) in [(3, Init::Time), (5, Init::Time), (4, Init::Kmeans)] {
            let params = EmParams::default().with_init(init).with_seed(3);
            let (direct, direct_report) = fit(&s, k, &params).unwrap();
            let mut run = start(&s, k, &params).unwrap();
            assert!(run.advance(1e-3, params.max_iterations, &mut |_| {}).unwrap());
            let loose = run.report(true).unwrap().1;
            assert!(
                loose.iterations < direct_report.iterations,
                "the loose stop is earlier: {} vs {}",
                loose.iterations,
                direct_report.iterations
            );
            let mut passes = 0;
            let converged = run.advance(params.tolerance, params.max_iterations, &mut |_| passes += 1).unwrap();
            assert_eq!(passes, direct_report.iterations - loose.iterations, "no pass is made twice");
            assert_eq!(run.report(converged).unwrap(), (direct, direct_report));
        }
        // At the iteration cap: unconverged both ways, the last mixture scored once more.
        let capped = EmParams::default().with_max_iterations(4);
        let mut run = start(&s, 5, &capped).unwrap();
        assert!(!run.advance(1e-3, 4, &mut |_| {}).unwrap());
        assert!(!run.advance(capped.tolerance, 4, &mut |_| {}).unwrap());
        assert_eq!(run.report(false).unwrap(), fit(&s, 5, &capped).unwrap());
    }

    #[test]
    fn fused_pass_equals_e_step_then_m_step() {
        // Long enough for several parallel chunks, in 2, 3 and 4 joint dimensions.
        for dim in 2..=4 {
            let n = 3 * super::super::pass::CHUNK + 17;
            let data: Vec<f64> = (0..n)
                .flat_map(|i| {
                    let t = i as f64;
                    (0..dim).map(move |d| if d == 0 { t } else { (t * 0.01 * d as f64).sin() * 10.0 + ((i * 31 + d) % 7) as f64 * 0.1 })
                })
                .collect();
            let s = Samples::new(dim, data).unwrap();
            let reg = EmParams::default().regularizer(&s);
            let gmm = init::time_bins(&s, 5, &reg).unwrap();
            let mut resp = vec![0.0; n * 5];
            let ll = e_step(&s, &gmm, &mut resp, &reg).unwrap();
            let reference = m_step(&s, &resp, 5, &reg).unwrap();
            let (fused_ll, fused) = super::super::pass::em_pass(&s, &gmm, &reg).unwrap();
            let fused = fused.unwrap();
            assert!((ll - fused_ll).abs() <= 1e-10 * ll.abs(), "{ll} vs {fused_ll}");
            for c in 0..5 {
                assert!((reference.priors()[c] - fused.priors()[c]).abs() < 1e-12);
                let scale = reference.covariances()[c].amax();
                assert!((&reference.means()[c] - &fused.means()[c]).amax() < 1e-9 * reference.means()[c].amax());
                assert!((&reference.covariances()[c] - &fused.covariances()[c]).amax() < 1e-9 * scale);
            }
        }
    }

    #[test]
    fn bad_k_and_parameters_are_named() {
        let s = two_strokes();
        assert_eq!(fit(&s, 0, &EmParams::default()).unwrap_err(), FitError::ZeroComponents);
        assert!(matches!(fit(&s, 201, &EmParams::default()), Err(FitError::TooManyComponents { k: 201, samples: 200 })));
        let bad = EmParams::default().with_tolerance(f64::NAN);
        assert!(matches!(fit(&s, 2, &bad), Err(FitError::InvalidParameter { name: "tolerance", .. })));
    }
}
