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

/// The BIC of one K.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KScore {
    /// Number of components.
    pub k: usize,
    /// Its BIC (lower is better).
    pub bic: f64,
    /// Its total log-likelihood.
    pub log_likelihood: f64,
}

/// BIC of a fitted mixture on `n_samples` samples.
pub fn bic(gmm: &Gmm, log_likelihood: f64, n_samples: usize) -> f64 {
    -2.0 * log_likelihood + gmm.n_parameters() as f64 * (n_samples as f64).ln()
}

/// Fits with K given or chosen by BIC. Returns the model, its EM report and the BIC of every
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
        let score = KScore { k, bic: bic(&gmm, report.log_likelihood, samples.len()), log_likelihood: report.log_likelihood };
        return Ok((gmm, report, vec![score]));
    }
    let mut best: Option<(Gmm, EmReport, f64)> = None;
    let mut scores = Vec::new();
    let mut first_error = None;
    for k in min..=max {
        match em::fit(samples, k, params) {
            Ok((gmm, report)) => {
                let b = bic(&gmm, report.log_likelihood, samples.len());
                scores.push(KScore { k, bic: b, log_likelihood: report.log_likelihood });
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
