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
    /// Mean log-likelihood of a held-out demonstration (higher is better): the criterion of
    /// [`select_k`]. `None` for a fixed K, a single demo, or a K whose fold fits failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_out_log_likelihood: Option<f64>,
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
            held_out_log_likelihood: None,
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
                scores.push(KScore { k, bic: b, log_likelihood: report.log_likelihood, held_out_log_likelihood: None });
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

/// Most folds of the held-out criterion: demo i is held out in fold i mod F.
pub const MAX_FOLDS: usize = 5;

/// `auto` stops trying larger K once this many K in a row have not improved the held-out
/// log-likelihood (its curve is unimodal up to noise: see the module docs).
pub const PATIENCE: usize = 3;

/// One fold: the demos it trains on and the demos it holds out.
struct Fold {
    train: Samples,
    test: Samples,
}

/// Splits demo-after-demo samples into [`MAX_FOLDS`] (or fewer) train/test pairs by demo.
fn folds(samples: &Samples, samples_per_demo: usize) -> Vec<Fold> {
    let dim = samples.dim();
    let demos = samples.len() / samples_per_demo;
    let n_folds = demos.min(MAX_FOLDS);
    let demo_rows = |d: usize| &samples.as_slice()[d * samples_per_demo * dim..(d + 1) * samples_per_demo * dim];
    (0..n_folds)
        .map(|f| {
            let (mut train, mut test) = (Vec::new(), Vec::new());
            for d in 0..demos {
                if d % n_folds == f { &mut test } else { &mut train }.extend_from_slice(demo_rows(d));
            }
            let wrap = |v| Samples::new(dim, v).expect("rows of finite samples");
            Fold { train: wrap(train), test: wrap(test) }
        })
        .collect()
}

/// Mean held-out log-likelihood per demo of K components, or `None` if a fold cannot be fitted.
fn held_out(folds: &[Fold], k: usize, params: &EmParams, reg: &[f64], demos: usize) -> Option<f64> {
    let mut total = 0.0;
    for fold in folds {
        let start = match params.init {
            em::Init::Time => super::init::time_bins(&fold.train, k, reg),
            em::Init::Kmeans => super::init::kmeans_plus_plus(&fold.train, k, reg, params.seed),
        }
        .ok()?;
        let (gmm, _) = em::run(&fold.train, start, params, reg.to_vec()).ok()?;
        total += gmm.log_likelihood(&fold.test).ok()?;
    }
    let mean = total / demos as f64;
    mean.is_finite().then_some(mean)
}

/// Fits with K given, or chosen by the held-out-demonstration criterion (module docs).
///
/// `samples` must hold the aligned demos one after the other, `samples_per_demo` rows each
/// (as [`crate::align::Aligned::samples`] makes them). Returns the model fitted on all
/// samples at the chosen K, its EM report and the scores of every K tried: BIC and
/// log-likelihood on all samples, and the held-out log-likelihood that chose K.
///
/// With a single demonstration nothing can be held out, and `auto` falls back to plain BIC
/// ([`fit_auto_k`]).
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
    if samples_per_demo == 0 || samples.len() % samples_per_demo != 0 {
        return Err(FitError::InvalidParameter {
            name: "samples_per_demo",
            reason: format!("{samples_per_demo} does not divide the {} samples into whole demos", samples.len()),
        });
    }
    let demos = samples.len() / samples_per_demo;
    let KChoice::Auto { min, max } = choice else {
        return fit_auto_k(samples, choice, params);
    };
    if demos < 2 {
        return fit_auto_k(samples, choice, params);
    }
    if min == 0 || min > max {
        return Err(FitError::InvalidParameter { name: "k", reason: format!("auto range {min}..={max} is empty; use 1 ≤ min ≤ max") });
    }
    params.validate()?;
    let reg = params.regularizer(samples);
    let folds = folds(samples, samples_per_demo);
    // The largest K every training fold can hold.
    let max = max.min(folds.iter().map(|f| f.train.len()).min().unwrap_or(0));
    let mut scores = Vec::new();
    let mut best: Option<(Gmm, EmReport, f64)> = None;
    let mut best_k = 0;
    let mut first_error = None;
    for k in min..=max {
        if best.is_some() && k >= best_k + PATIENCE {
            break;
        }
        let (gmm, report) = match em::fit(samples, k, params) {
            Ok(fitted) => fitted,
            Err(e) => {
                first_error.get_or_insert(e);
                continue;
            }
        };
        let held = held_out(&folds, k, params, &reg, demos);
        scores.push(KScore {
            k,
            bic: bic(&gmm, report.log_likelihood, samples.len()),
            log_likelihood: report.log_likelihood,
            held_out_log_likelihood: held,
        });
        if let Some(h) = held {
            if best.as_ref().is_none_or(|(_, _, b)| h > *b) {
                best = Some((gmm, report, h));
                best_k = k;
            }
        }
    }
    match best {
        Some((gmm, report, _)) => Ok((gmm, report, scores)),
        None => Err(first_error.unwrap_or(FitError::TooManyComponents { k: min, samples: samples.len() })),
    }
}
