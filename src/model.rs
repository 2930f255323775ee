//! A fitted model: the GMM with everything needed to use it again, and its JSON form.
//!
//! [`Model::fit`] runs the learning pipeline: alignment ([`crate::align`]), then EM with K
//! given or chosen by BIC ([`crate::gmm`]). [`Model::to_json`] / [`Model::from_json`] save and
//! load it; loading checks that the mixture is valid (priors a distribution, covariances
//! symmetric positive definite), so a hand-edited file cannot smuggle in a broken model.
//!
//! JSON (schema version [`SCHEMA_VERSION`]):
//! ```text
//! {"schema_version": 1, "dimension": D, "time_range": [0, T],
//!  "alignment": {"samples": N, "dtw": false, "reference": null},
//!  "gmm": {"priors": [K], "means": [K × (1+D)], "covariances": [K × (1+D) × (1+D)]},
//!  "fit": {"k": K, "em": {...}, "iterations": .., "converged": .., "log_likelihood": ..,
//!          "bic": [{"k": .., "bic": .., "log_likelihood": ..}, ...]}}
//! ```
//! Means and covariances are over (t, x, y[, z]), in the demos' own time units.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::align::{align, AlignParams, Aligned};
use crate::demos::DemoSet;
use crate::gmm::select::effective_sample_count;
use crate::gmm::{select_k, EmParams, FitError, Gmm, KChoice, KScore};
use crate::gmr::{linspace, Gmr, Reproduction};
use crate::transfer::source_grid::TransferCache;

/// The model JSON's schema version.
pub const SCHEMA_VERSION: u32 = 1;

/// Largest magnitude a model number (mean, covariance entry, time) may have when loaded.
///
/// GMR squares differences of means and multiplies covariance entries; a model of finite
/// numbers up to `f64::MAX` could still overflow there and put Inf or NaN into a reproduction.
/// 1e100 leaves every such product far from overflow and is far beyond any real trajectory.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// Why a model document could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// Not JSON of the model schema.
    #[error("model JSON, line {line}, column {column}: {reason}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// A schema version this build does not read.
    #[error("model schema version {0} is not supported; this build reads version {SCHEMA_VERSION} (refit with `mkt fit`)")]
    Version(u32),
    /// The document parsed but is not a valid model.
    #[error("model JSON: {0}")]
    Invalid(String),
}

/// The mixture as plain nested arrays (the `gmm` object of the model and result JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GmmJson {
    /// π_k.
    pub priors: Vec<f64>,
    /// μ_k over (t, x, y[, z]).
    pub means: Vec<Vec<f64>>,
    /// Σ_k, row by row.
    pub covariances: Vec<Vec<Vec<f64>>>,
}

impl From<&Gmm> for GmmJson {
    fn from(g: &Gmm) -> Self {
        Self {
            priors: g.priors().to_vec(),
            means: g.means().iter().map(|m| m.iter().copied().collect()).collect(),
            covariances: g.covariances().iter().map(|c| c.row_iter().map(|r| r.iter().copied().collect()).collect()).collect(),
        }
    }
}

impl TryFrom<&GmmJson> for Gmm {
    type Error = FitError;
    fn try_from(j: &GmmJson) -> Result<Self, FitError> {
        let means = j.means.iter().map(|m| DVector::from_row_slice(m)).collect();
        let mut covs = Vec::with_capacity(j.covariances.len());
        for (k, c) in j.covariances.iter().enumerate() {
            let n = c.len();
            if c.iter().any(|r| r.len() != n) {
                return Err(FitError::InvalidMixture(format!("covariance {k} is not square")));
            }
            covs.push(DMatrix::from_fn(n, n, |r, col| c[r][col]));
        }
        Gmm::new(j.priors.clone(), means, covs)
    }
}

/// How a model was fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitInfo {
    /// Number of components.
    pub k: usize,
    /// EM settings.
    pub em: EmParams,
    /// EM iterations run.
    pub iterations: usize,
    /// Whether EM met its tolerance.
    pub converged: bool,
    /// Final log-likelihood.
    pub log_likelihood: f64,
    /// BIC of every K tried.
    pub bic: Vec<KScore>,
    /// The effective sample count N_eff of the aligned demos that `auto` used
    /// ([`crate::gmm::select::effective_sample_count`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effective_samples: Option<f64>,
}

/// Settings of the learning pipeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitParams {
    /// Alignment.
    pub align: AlignParams,
    /// K, fixed or by BIC.
    pub k: KChoice,
    /// EM.
    pub em: EmParams,
}

impl Default for FitParams {
    fn default() -> Self {
        Self { align: AlignParams::default(), k: KChoice::AUTO, em: EmParams::default() }
    }
}

/// A fitted model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The mixture over (t, x, y[, z]).
    pub gmm: Gmm,
    /// Time range [0, T] of the aligned demos.
    pub time_range: (f64, f64),
    /// How the demos were aligned.
    pub alignment: AlignParams,
    /// How it was fitted (absent for a model built by hand or by transfer).
    pub fit: Option<FitInfo>,
    /// What its transfers share of it on their output samples ([`TransferCache`]: the source
    /// grid, activations included, computed once per sample count and shared by every
    /// prepared transfer of the model). Not part of the model's value: empty in a new model,
    /// shared by a clone, ignored by `==`.
    pub transfer_cache: TransferCache,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelJson {
    schema_version: u32,
    dimension: usize,
    time_range: [f64; 2],
    alignment: AlignParams,
    gmm: GmmJson,
    #[serde(default)]
    fit: Option<FitInfo>,
}

impl Model {
    /// A model of `gmm` over `time_range`, with an empty [`TransferCache`].
    pub fn new(gmm: Gmm, time_range: (f64, f64), alignment: AlignParams, fit: Option<FitInfo>) -> Self {
        Self { gmm, time_range, alignment, fit, transfer_cache: TransferCache::default() }
    }

    /// Aligns `set` and fits a GMM; returns the model and the aligned demos.
    ///
    /// # Errors
    /// [`FitError`] from alignment or EM.
    pub fn fit(set: &DemoSet, params: &FitParams) -> Result<(Self, Aligned), FitError> {
        check_motion(set)?;
        let aligned = align(set, &params.align)?;
        let samples = aligned.samples();
        let (gmm, report, bic) = select_k(&samples, aligned.time.len(), params.k, &params.em)?;
        let fit = FitInfo {
            k: gmm.n_components(),
            em: params.em.clone(),
            iterations: report.iterations,
            converged: report.converged,
            log_likelihood: report.log_likelihood,
            bic,
            effective_samples: Some(effective_sample_count(&samples, aligned.time.len())?),
        };
        let model = Self::new(gmm, (0.0, aligned.duration()), params.align, Some(fit));
        Ok((model, aligned))
    }

    /// The reproduction ξ̂, Σ̂, β at `samples` times evenly spread over the time range.
    pub fn reproduce(&self, samples: usize) -> Reproduction {
        Gmr::new(&self.gmm).predict(&linspace(self.time_range.0, self.time_range.1, samples))
    }

    /// Spatial dimension D.
    pub fn dim(&self) -> usize {
        self.gmm.spatial_dim()
    }

    /// The model as JSON.
    pub fn to_json(&self) -> String {
        let doc = ModelJson {
            schema_version: SCHEMA_VERSION,
            dimension: self.dim(),
            time_range: [self.time_range.0, self.time_range.1],
            alignment: self.alignment,
            gmm: GmmJson::from(&self.gmm),
            fit: self.fit.clone(),
        };
        serde_json::to_string_pretty(&doc).expect("a model of finite numbers always serialises")
    }

    /// Reads and checks a model JSON document.
    ///
    /// # Errors
    /// [`ModelError`] naming the place or the invalid part.
    pub fn from_json(text: &str) -> Result<Self, ModelError> {
        // (from_slice, not from_str: the crate parses JSON with one reader type only, so that the
        // WASM module carries one copy of serde_json's parser; the same result for any &str.)
        let doc: ModelJson = serde_json::from_slice(text.as_bytes()).map_err(|e| {
            if looks_like_transfer_result(text) {
                return ModelError::Invalid(
                    "this is a transfer result (result.json, with `method`, `source` and `target`), not a model; write the target model \
                     with `mkt transfer --model-out FILE` and give that file"
                        .into(),
                );
            }
            ModelError::Json { line: e.line(), column: e.column(), reason: crate::json_reason::json_reason(&e) }
        })?;
        if doc.schema_version != SCHEMA_VERSION {
            return Err(ModelError::Version(doc.schema_version));
        }
        if !(2..=3).contains(&doc.dimension) {
            return Err(ModelError::Invalid(format!("`dimension` is {}; models are 2D or 3D", doc.dimension)));
        }
        check_magnitudes(&doc)?;
        let align = doc.alignment;
        if !(2..=crate::align::MAX_SAMPLES).contains(&align.samples) {
            return Err(ModelError::Invalid(format!(
                "alignment.samples is {}; it must lie in 2..={}",
                align.samples,
                crate::align::MAX_SAMPLES
            )));
        }
        let gmm = Gmm::try_from(&doc.gmm).map_err(|e| ModelError::Invalid(e.to_string()))?;
        if gmm.spatial_dim() != doc.dimension {
            return Err(ModelError::Invalid(format!(
                "`dimension` is {} but the means have {} spatial entries",
                doc.dimension,
                gmm.spatial_dim()
            )));
        }
        let [t0, t1] = doc.time_range;
        if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
            return Err(ModelError::Invalid(format!("time_range [{t0}, {t1}] must be finite and increasing")));
        }
        Ok(Self::new(gmm, (t0, t1), doc.alignment, doc.fit))
    }
}

/// `true` for a `mkt transfer` result.json document (an object with `method` and `target`).
fn looks_like_transfer_result(text: &str) -> bool {
    // from_slice: one reader type for all JSON parsing (see `Model::from_json`).
    serde_json::from_slice::<serde_json::Value>(text.as_bytes())
        .ok()
        .and_then(|v| v.as_object().map(|o| o.contains_key("method") && o.contains_key("target")))
        .unwrap_or(false)
}

/// Refuses a set whose samples all sit at one position (within 1e-12 of its magnitude): EM
/// would only fit its regulariser, and transfer would have no extent to scale.
fn check_motion(set: &DemoSet) -> Result<(), FitError> {
    let first = set.demos()[0].x.row(0).clone_owned();
    let scale = first.amax().max(1.0);
    let moves = set.demos().iter().any(|d| d.x.row_iter().any(|r| (r - &first).amax() > 1e-12 * scale));
    if moves {
        return Ok(());
    }
    Err(FitError::NoMotion { position: first.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ") })
}

/// Refuses numbers beyond ±[`MAX_MAGNITUDE`], naming where they are.
fn check_magnitudes(doc: &ModelJson) -> Result<(), ModelError> {
    let too_big = |what: String, v: f64| {
        Err(ModelError::Invalid(format!("{what} is {v:e}, beyond ±{MAX_MAGNITUDE:e}; rescale the data (for example to metres or seconds)")))
    };
    for (i, &v) in doc.time_range.iter().enumerate() {
        if v.abs() > MAX_MAGNITUDE {
            return too_big(format!("time_range[{i}]"), v);
        }
    }
    for (k, m) in doc.gmm.means.iter().enumerate() {
        if let Some((i, &v)) = m.iter().enumerate().find(|(_, v)| v.abs() > MAX_MAGNITUDE) {
            return too_big(format!("gmm.means[{k}][{i}]"), v);
        }
    }
    for (k, c) in doc.gmm.covariances.iter().enumerate() {
        for (r, row) in c.iter().enumerate() {
            if let Some((col, &v)) = row.iter().enumerate().find(|(_, v)| v.abs() > MAX_MAGNITUDE) {
                return too_big(format!("gmm.covariances[{k}][{r}][{col}]"), v);
            }
        }
    }
    Ok(())
}
