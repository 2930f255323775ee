//! Choosing K by the Bayesian information criterion (ALGORITHM.md §2; the paper mentions
//! BIC/AIC but never uses them):
//!
//! BIC = −2 ln L + P ln N, with P = (K−1) + K(1+D) + K(1+D)(2+D)/2 free parameters
//! ([`Gmm::n_parameters`]) and N the number of samples. The K of least BIC wins; every K tried
//! is reported so a user can see the curve.

use super::{em, EmParams, EmReport, FitError, Gmm, Samples};

/// K as a user gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KChoice {
    /// This many components.
    Fixed(usize),
    /// The K of least BIC in `min..=max`.
    Auto {
        /// Smallest K tried.
        min: usize,
        /// Largest K tried.
        max: usize,
    },
}

impl KChoice {
    /// The default range of `auto`: 2 to 15 components.
    pub const AUTO: Self = Self::Auto { min: 2, max: 15 };
}

/// The scores of one K.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KScore {
    /// Number of components.
    pub k: usize,
    /// Its BIC over all aligned samples (lower is better; reported, see the module docs for
    /// why `auto` does not minimise it).
    pub bic: f64,
    /// Its total log-likelihood on all aligned samples.
    pub log_likelihood: f64,
    /// Its BIC with the effective sample count, [`effective_bic`] (lower is better): the
    /// criterion of `auto` in [`select_k`]. Equal to `bic` when the effective count is N.
    #[serde(default)]
    pub effective_bic: f64,
}

/// BIC of a fitted mixture on `n_samples` samples.
pub fn bic(gmm: &Gmm, log_likelihood: f64, n_samples: usize) -> f64 {
    -2.0 * log_likelihood + gmm.n_parameters() as f64 * (n_samples as f64).ln()
}

/// Fits with K given or chosen by plain BIC over all samples (which over-estimates K on
/// trajectories; prefer [`select_k`]). Returns the model, its EM report and the BIC of every
/// K tried (one entry for a fixed K).
///
/// # Errors
/// [`FitError`] from EM for a fixed K; for `auto`, only when no K of the range could be fitted
/// (a K that fails, for instance with an empty time bin, is skipped).
pub fn fit_auto_k(samples: &Samples, choice: KChoice, params: &EmParams) -> Result<(Gmm, EmReport, Vec<KScore>), FitError> {
    let (min, max) = match choice {
        KChoice::Fixed(k) => (k, k),
        KChoice::Auto { min, max } => {
            if min == 0 || min > max {
                return Err(FitError::InvalidParameter {
                    name: "k",
                    reason: format!("auto range {min}..={max} is empty; use 1 ≤ min ≤ max"),
                });
            }
            (min, max.min(samples.len()))
        }
    };
    if let KChoice::Fixed(k) = choice {
        let (gmm, report) = em::fit(samples, k, params)?;
        let score = KScore {
            k,
            bic: bic(&gmm, report.log_likelihood, samples.len()),
            log_likelihood: report.log_likelihood,
            effective_bic: bic(&gmm, report.log_likelihood, samples.len()),
        };
        return Ok((gmm, report, vec![score]));
    }
    let mut best: Option<(Gmm, EmReport, f64)> = None;
    let mut scores = Vec::new();
    let mut first_error = None;
    for k in min..=max {
        match em::fit(samples, k, params) {
            Ok((gmm, report)) => {
                let b = bic(&gmm, report.log_likelihood, samples.len());
                scores.push(KScore { k, bic: b, log_likelihood: report.log_likelihood, effective_bic: b });
                if best.as_ref().is_none_or(|(_, _, bb)| b < *bb) {
                    best = Some((gmm, report, b));
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match best {
        Some((gmm, report, _)) => Ok((gmm, report, scores)),
        None => Err(first_error.unwrap_or(FitError::TooManyComponents { k: min, samples: samples.len() })),
    }
}

/// BIC of a mixture whose `n_samples` samples carry the information of `effective_samples`
/// independent ones: −2 (N_eff / N) ln L + P ln N_eff.
pub fn effective_bic(gmm: &Gmm, log_likelihood: f64, n_samples: usize, effective_samples: f64) -> f64 {
    -2.0 * (effective_samples / n_samples as f64) * log_likelihood + gmm.n_parameters() as f64 * effective_samples.ln()
}

/// The effective sample count N_eff = Σ_d clamp(L_d / σ, 1, n) of aligned demos (module docs).
///
/// `samples` holds the demos one after the other, `samples_per_demo` (n) rows each. L_d is the
/// path length of demo d, σ the RMS distance of a demo from the mean demo at the same time.
/// When σ is 0 (one demo, or identical demos) nothing tells the samples apart as noisy
/// observations and N_eff = N, so the criterion is plain BIC.
///
/// # Errors
/// [`FitError::InvalidParameter`] when `samples_per_demo` does not divide the samples.
pub fn effective_sample_count(samples: &Samples, samples_per_demo: usize) -> Result<f64, FitError> {
    let n = samples_per_demo;
    if n == 0 || samples.is_empty() || samples.len() % n != 0 {
        return Err(FitError::InvalidParameter {
            name: "samples_per_demo",
            reason: format!("{n} does not divide the {} samples into whole demos", samples.len()),
        });
    }
    let demos = samples.len() / n;
    let dim = samples.dim();
    let at = |d: usize, i: usize| &samples.row(d * n + i)[1..];
    let mut mean = vec![0.0; n * (dim - 1)];
    for d in 0..demos {
        for i in 0..n {
            for (m, v) in mean[i * (dim - 1)..(i + 1) * (dim - 1)].iter_mut().zip(at(d, i)) {
                *m += v / demos as f64;
            }
        }
    }
    let mut squared = 0.0;
    for d in 0..demos {
        for i in 0..n {
            squared += at(d, i).iter().zip(&mean[i * (dim - 1)..]).map(|(v, m)| (v - m) * (v - m)).sum::<f64>();
        }
    }
    let sigma = (squared / samples.len() as f64).sqrt();
    let scale = samples.rows().flat_map(|r| r[1..].iter()).fold(0.0f64, |a, v| a.max(v.abs()));
    if !(sigma > 1e-12 * scale.max(f64::MIN_POSITIVE)) {
        return Ok(samples.len() as f64);
    }
    let length =
        |d: usize| (1..n).map(|i| at(d, i).iter().zip(at(d, i - 1)).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt()).sum::<f64>();
    Ok((0..demos).map(|d| (length(d) / sigma).clamp(1.0, n as f64)).sum())
}

/// Fits with K given, or chosen by the BIC with the effective sample count (module docs).
///
/// `samples` must hold the aligned demos one after the other, `samples_per_demo` rows each
/// (as [`crate::align::Aligned::samples`] makes them). Returns the model fitted at the chosen
/// K, its EM report and the scores of every K tried (plain BIC, log-likelihood and the
/// effective BIC that chose K).
///
/// # Errors
/// [`FitError::InvalidParameter`] when `samples_per_demo` does not divide the samples or the
/// range is empty; otherwise as [`fit_auto_k`].
pub fn select_k(
    samples: &Samples,
    samples_per_demo: usize,
    choice: KChoice,
    params: &EmParams,
) -> Result<(Gmm, EmReport, Vec<KScore>), FitError> {
    let effective = effective_sample_count(samples, samples_per_demo)?;
    let (min, max) = match choice {
        KChoice::Fixed(k) => (k, k),
        KChoice::Auto { min, max } => {
            if min == 0 || min > max {
                return Err(FitError::InvalidParameter {
                    name: "k",
                    reason: format!("auto range {min}..={max} is empty; use 1 ≤ min ≤ max"),
                });
            }
            (min, max.min(samples.len()))
        }
    };
    let mut best: Option<(Gmm, EmReport, f64)> = None;
    let mut scores = Vec::new();
    let mut first_error = None;
    for k in min..=max {
        match em::fit(samples, k, params) {
            Ok((gmm, report)) => {
                let ll = report.log_likelihood;
                let score = effective_bic(&gmm, ll, samples.len(), effective);
                scores.push(KScore { k, bic: bic(&gmm, ll, samples.len()), log_likelihood: ll, effective_bic: score });
                if best.as_ref().is_none_or(|(_, _, b)| score < *b) {
                    best = Some((gmm, report, score));
                }
            }
            // A fixed K must fit; in a range, a K that cannot be fitted is skipped.
            Err(e) if matches!(choice, KChoice::Fixed(_)) => return Err(e),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match best {
        Some((gmm, report, _)) => Ok((gmm, report, scores)),
        None => Err(first_error.unwrap_or(FitError::TooManyComponents { k: min, samples: samples.len() })),
    }
}
