//! One method's outcome on one task, whichever kind of method it is: a mixture method
//! ([`super::transfer`], a target GMM) or a trajectory baseline (ProMP, [`super::baselines::promp`], a
//! conditioned trajectory; KMP, [`super::baselines::kmp`], a kernel prediction). `mkt compare`, `mkt eval` and `compareMethods` run every method through
//! [`run_method`].

use nalgebra::DMatrix;

use super::baselines::kmp::{kmp_transfer, KmpParams, KmpResult};
use super::baselines::promp::{promp_transfer, PrompParams, PrompResult};
use super::error::TransferError;
use super::metrics::Metrics;
use super::result::{TransferResult, TransferWarning};
use super::task::{Method, Task};
use super::transfer_with;
use crate::align::Aligned;
use crate::model::Model;

/// What one method produced.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A mixture method: the full transfer result.
    Mixture(Box<TransferResult>),
    /// The ProMP baseline.
    Promp(Box<PrompResult>),
    /// The KMP baseline.
    Kmp(Box<KmpResult>),
}

impl Outcome {
    /// The method run.
    pub fn method(&self) -> Method {
        match self {
            Self::Mixture(r) => r.method,
            Self::Promp(_) => Method::Promp,
            Self::Kmp(_) => Method::Kmp,
        }
    }

    /// Its metrics.
    pub fn metrics(&self) -> &Metrics {
        match self {
            Self::Mixture(r) => &r.metrics,
            Self::Promp(r) => &r.metrics,
            Self::Kmp(r) => &r.metrics,
        }
    }

    /// Its metrics, to fill in the run time.
    pub fn metrics_mut(&mut self) -> &mut Metrics {
        match self {
            Self::Mixture(r) => &mut r.metrics,
            Self::Promp(r) => &mut r.metrics,
            Self::Kmp(r) => &mut r.metrics,
        }
    }

    /// The output times.
    pub fn times(&self) -> &[f64] {
        match self {
            Self::Mixture(r) => &r.target_trajectory.t,
            Self::Promp(r) => &r.times,
            Self::Kmp(r) => &r.times,
        }
    }

    /// The target mean trajectory, `n × D`.
    pub fn target_mean(&self) -> &DMatrix<f64> {
        match self {
            Self::Mixture(r) => &r.target_trajectory.mean,
            Self::Promp(r) => &r.trajectory,
            Self::Kmp(r) => &r.trajectory,
        }
    }

    /// The source GMR mean at the same times, `n × D`.
    pub fn source_mean(&self) -> &DMatrix<f64> {
        match self {
            Self::Mixture(r) => &r.source_trajectory.mean,
            Self::Promp(r) => &r.source_trajectory.mean,
            Self::Kmp(r) => &r.source_trajectory.mean,
        }
    }

    /// The via-point times.
    pub fn via_times(&self) -> &[f64] {
        match self {
            Self::Mixture(r) => &r.via_times,
            Self::Promp(r) => &r.via_times,
            Self::Kmp(r) => &r.via_times,
        }
    }

    /// The target GMR's relative spread over the source's (issue 23's conditioning measure,
    /// [`super::metrics::spread_ratio`]); `None` for ProMP and KMP, which have no mixture.
    pub fn spread_ratio(&self) -> Option<f64> {
        match self {
            Self::Mixture(r) => Some(super::metrics::spread_ratio(&r.target_trajectory, &r.source_trajectory)),
            Self::Promp(_) | Self::Kmp(_) => None,
        }
    }

    /// The warnings (none for ProMP and KMP).
    pub fn warnings(&self) -> &[TransferWarning] {
        match self {
            Self::Mixture(r) => &r.warnings,
            Self::Promp(_) | Self::Kmp(_) => &[],
        }
    }
}

/// The parameters of the trajectory baselines (their defaults: docs/kmp.md, docs/promp.md).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaselineParams {
    /// ProMP's.
    pub promp: PrompParams,
    /// KMP's.
    pub kmp: KmpParams,
}

/// Runs `method` on `task` over `model`; `aligned` are the demos `model` was fitted on, needed
/// by [`Method::NEEDS_DEMOS`]. The baselines run with their default parameters.
///
/// # Errors
/// As [`transfer_with`], [`promp_transfer`] and [`kmp_transfer`]; [`TransferError::NeedsDemos`]
/// for ProMP without demos.
pub fn run_method(model: &Model, aligned: Option<&Aligned>, task: &Task, method: Method) -> Result<Outcome, TransferError> {
    run_method_with(model, aligned, task, method, &BaselineParams::default())
}

/// [`run_method`] with the baselines' parameters `params` (the tuning of docs/kmp.md).
///
/// # Errors
/// As [`run_method`].
pub fn run_method_with(
    model: &Model,
    aligned: Option<&Aligned>,
    task: &Task,
    method: Method,
    params: &BaselineParams,
) -> Result<Outcome, TransferError> {
    match (method, aligned) {
        (Method::Promp, Some(aligned)) => Ok(Outcome::Promp(Box::new(promp_transfer(model, aligned, task, &params.promp)?))),
        (Method::Promp, None) => Err(TransferError::NeedsDemos { method: method.name() }),
        (Method::Kmp, _) => Ok(Outcome::Kmp(Box::new(kmp_transfer(model, task, &params.kmp)?))),
        _ => Ok(Outcome::Mixture(Box::new(transfer_with(model, task, method)?))),
    }
}

impl Outcome {
    /// The `result.json` document (for a trajectory baseline, without mixtures).
    pub fn document(&self) -> serde_json::Value {
        let value = match self {
            Self::Mixture(r) => serde_json::to_value(r.to_json()),
            Self::Promp(r) => serde_json::to_value(r.to_json()),
            Self::Kmp(r) => serde_json::to_value(r.to_json()),
        };
        value.unwrap_or_else(|e| serde_json::json!({"serialisation_error": e.to_string()}))
    }
}
