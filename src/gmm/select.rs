//! Choosing K (ALGORITHM.md §2; the paper mentions BIC/AIC but never uses them).
//!
//! **Plain BIC** `= −2 ln L + P ln N`, `P = (K−1) + K(1+D) + K(1+D)(2+D)/2`
//! ([`Gmm::n_parameters`]), N the number of aligned samples. It is always reported
//! ([`KScore::bic`]), but `auto` does not minimise it: BIC assumes N independent
//! observations, and aligned demos are nothing like that. N = M·n samples of M smooth paths,
//! each sample all but determined by its neighbours; resampling at 2n instead of n doubles
//! ln L while the penalty grows by only P ln 2, so plain BIC buys components for as long as
//! the range lasts. On the 24 LASA shapes at n = 200 it picks 12–15 of 2..=15 (15 for 18).
//!
//! **BIC with the effective sample count** (what `auto` minimises, [`effective_bic`]): if the
//! N samples carry the information of N_eff independent observations, each sample's
//! log-likelihood counts N_eff / N of one:
//!
//! ```text
//! BIC_eff = −2 (N_eff / N) ln L + P ln N_eff
//! ```
//!
//! EM is unchanged (uniform weights do not move its maximiser); only the comparison of K
//! changes. **N_eff** ([`effective_sample_count`]) counts the positions along the demos that
//! the data can tell apart: two points of a demo closer together than the demos' spread σ
//! about their mean lie inside each other's uncertainty, so a demo of path length L_d pins
//! down about L_d / σ positions, and `N_eff = Σ_d clamp(L_d / σ, 1, n)`, with σ the RMS
//! distance of a demo from the mean demo at the same time. It uses only the data's own length
//! and noise scales (no tuning constant), does not depend on n or on the units, grows with
//! more demos and with more consistent ones, and gives a wide-spread set (LASA's
//! Multi_Models, whose demos start far apart) few positions and so few components. With one
//! demo (or identical demos) σ = 0 and N_eff = N: plain BIC.
//!
//! Results at the defaults (n = 200, time-based initialisation, range 2..=15), measured when
//! this was written:
//! - LASA (7 demos each): Angle 8, BendedLine 4, CShape 5, DoubleBendedLine 9, GShape 7,
//!   JShape 5, JShape_2 5, LShape 5, Leaf_1 6, Line 3, Multi_Models_1 3, Multi_Models_2 3,
//!   Multi_Models_3 4, Multi_Models_4 4, NShape 7, PShape 6, RShape 5, Saeghe 5, Sine 7,
//!   Snake 8, Sshape 7, WShape 5, Worm 6, heee 7 (N_eff ≈ 15–360);
//! - PbDlib letters (10–16 demos): A 7, B 9, C 6, D 7, E 8, F 8, G 8, H 7, I 5, K 9, L 5,
//!   M 7, O 6, Q 9, T 5, U 5, V 5, W 8, X 8, Z 6.
//!
//! tests/fit_auto_k.rs asserts 3 ≤ K ≤ 12 on all of them.
//!
//! Two other fixes were tried on the same data and rejected:
//! - N_eff = N / τ with τ the integrated autocorrelation time of the demos' deviations from
//!   the mean demo (τ ≈ 30–65 samples, N_eff ≈ 20–45; of their velocity deviations,
//!   τ ≈ 15–50): K = 2–5, and 2 for Angle, LShape and Line. Handwriting deviates from its mean
//!   by slow, smooth warps; their decorrelation length counts independent *deviations*, not
//!   how much of the path's shape the demos fix.
//! - Held-out demonstrations (leave-demos-out log-likelihood, 5 folds or leave-one-out):
//!   K = 2–7, and 2 for Line and JShape_2: with 5–6 training demos each component's spread is
//!   under-estimated and the one held-out demo furthest from the rest decides the score. It
//!   also costs (folds + 1) fits per K.

use super::em::{self, EmParams, EmReport};
use super::error::FitError;
use super::mixture::{Gmm, Samples};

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
    /// The Ks to try, `min..=max`, with `max` capped at the number of samples.
    ///
    /// # Errors
    /// [`FitError::InvalidParameter`] for an empty `auto` range.
    fn range(self, n_samples: usize) -> Result<(usize, usize), FitError> {
        match self {
            Self::Fixed(k) => Ok((k, k)),
            Self::Auto { min, max } if min == 0 || min > max => {
                Err(FitError::InvalidParameter { name: "k", reason: format!("auto range {min}..={max} is empty; use 1 ≤ min ≤ max") })
            }
            Self::Auto { min, max } => Ok((min, max.min(n_samples))),
        }
    }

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
    let (min, max) = choice.range(samples.len())?;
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
    if n == 0 || samples.is_empty() || !samples.len().is_multiple_of(n) {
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
    if sigma.is_nan() || sigma <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
        return Ok(samples.len() as f64);
    }
    let length =
        |d: usize| (1..n).map(|i| at(d, i).iter().zip(at(d, i - 1)).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt()).sum::<f64>();
    Ok((0..demos).map(|d| (length(d) / sigma).clamp(1.0, n as f64)).sum())
}

/// Relative log-likelihood change that stops EM during the **search** of [`select_k`] (the
/// contenders then go on to the caller's tolerance).
pub const SEARCH_TOLERANCE: f64 = 1e-4;

/// Every K whose search score lies within this many BIC units of the best search score is
/// taken on to full tolerance before the choice (a BIC difference of 10 is "very strong"
/// evidence on Kass and Raftery's scale). A K whose search score is more than this above the
/// best so far counts as clearly worse for [`SEARCH_STOP_AFTER`].
pub const SEARCH_MARGIN: f64 = 10.0;

/// The search of [`select_k`] stops, in increasing K, after this many K in a row whose search
/// scores are each more than [`SEARCH_MARGIN`] above the best search score so far (the BIC has
/// clearly turned; docs/auto-k.md gives the rule and its check on the shipped sets).
pub const SEARCH_STOP_AFTER: usize = 3;

/// Fits with K given, or chosen by the BIC with the effective sample count (module docs).
///
/// The search is in two stages (docs/auto-k.md): each K, in increasing order, is fitted with
/// EM stopped at [`SEARCH_TOLERANCE`], until [`SEARCH_STOP_AFTER`] K in a row score more than
/// [`SEARCH_MARGIN`] above the best so far (or the range ends); then every K searched whose
/// score is within [`SEARCH_MARGIN`] of the best goes on from where its search stopped to the
/// caller's tolerance (the same EM iterates, so exactly the full fit), and the least of those
/// full scores chooses K. The model returned is the full-tolerance fit of the chosen K, bit for
/// bit what [`select_k_exhaustive`] returns when both choose the same K (the tests check that
/// they do on every shipped set). The scores of the K not taken on are their search scores;
/// the K beyond where the search stopped have none.
///
/// # Errors
/// As [`select_k_exhaustive`].
pub fn select_k(
    samples: &Samples,
    samples_per_demo: usize,
    choice: KChoice,
    params: &EmParams,
) -> Result<(Gmm, EmReport, Vec<KScore>), FitError> {
    if matches!(choice, KChoice::Fixed(_)) || params.tolerance >= SEARCH_TOLERANCE {
        return select_k_exhaustive(samples, samples_per_demo, choice, params);
    }
    let effective = effective_sample_count(samples, samples_per_demo)?;
    let (min, max) = choice.range(samples.len())?;
    let score_of = |k: usize, gmm: &Gmm, ll: f64| KScore {
        k,
        bic: bic(gmm, ll, samples.len()),
        log_likelihood: ll,
        effective_bic: effective_bic(gmm, ll, samples.len(), effective),
    };
    let search = |k: usize| -> Result<(em::Run<'_>, KScore), FitError> {
        let mut run = em::start(samples, k, params)?;
        let converged = run.advance(SEARCH_TOLERANCE, params.max_iterations, &mut |_| {})?;
        let score = score_of(k, run.gmm(), run.log_likelihood(converged)?);
        Ok((run, score))
    };
    let mut searched = Vec::new();
    let mut first_error = None;
    let mut least = f64::INFINITY;
    let mut worse_in_a_row = 0;
    for k in min..=max {
        match search(k) {
            Ok((run, score)) => {
                least = least.min(score.effective_bic);
                worse_in_a_row = if score.effective_bic > least + SEARCH_MARGIN { worse_in_a_row + 1 } else { 0 };
                searched.push((run, score));
                if worse_in_a_row >= SEARCH_STOP_AFTER {
                    break;
                }
            }
            // A K that cannot be fitted is skipped, as in the exhaustive search.
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    if searched.is_empty() {
        return Err(first_error.unwrap_or(FitError::TooManyComponents { k: min, samples: samples.len() }));
    }
    let mut best: Option<(Gmm, EmReport, f64)> = None;
    for (run, score) in searched.iter_mut().filter(|(_, s)| s.effective_bic <= least + SEARCH_MARGIN) {
        // A K that converged loosely may still fail at full tolerance: skip it as the
        // exhaustive search would.
        let Ok(converged) = run.advance(params.tolerance, params.max_iterations, &mut |_| {}) else { continue };
        let Ok((gmm, report)) = run.report(converged) else { continue };
        *score = score_of(score.k, &gmm, report.log_likelihood);
        if best.as_ref().is_none_or(|(_, _, b)| score.effective_bic < *b) {
            best = Some((gmm, report, score.effective_bic));
        }
    }
    let scores = searched.into_iter().map(|(_, s)| s).collect();
    match best {
        Some((gmm, report, _)) => Ok((gmm, report, scores)),
        None => select_k_exhaustive(samples, samples_per_demo, choice, params),
    }
}

/// Fits with K given, or chosen by the BIC with the effective sample count (module docs), by
/// fitting every K of the range at the caller's tolerance: the reference [`select_k`] is
/// checked against.
///
/// `samples` must hold the aligned demos one after the other, `samples_per_demo` rows each
/// (as [`crate::align::Aligned::samples`] makes them). Returns the model fitted at the chosen
/// K, its EM report and the scores of every K tried (plain BIC, log-likelihood and the
/// effective BIC that chose K).
///
/// # Errors
/// [`FitError::InvalidParameter`] when `samples_per_demo` does not divide the samples or the
/// range is empty; otherwise as [`fit_auto_k`].
pub fn select_k_exhaustive(
    samples: &Samples,
    samples_per_demo: usize,
    choice: KChoice,
    params: &EmParams,
) -> Result<(Gmm, EmReport, Vec<KScore>), FitError> {
    let effective = effective_sample_count(samples, samples_per_demo)?;
    let (min, max) = choice.range(samples.len())?;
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
