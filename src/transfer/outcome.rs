//! One method's outcome on one task, whichever kind of method it is: a mixture method
//! ([`super::transfer`], a target GMM) or the ProMP baseline ([`super::baselines::promp`], a conditioned
//! trajectory). `mkt compare`, `mkt eval` and `compareMethods` run every method through
//! [`run_method`].

use nalgebra::DMatrix;

use super::baselines::promp::{promp_transfer, PrompParams, PrompResult};
use super::{transfer_with, Method, Metrics, Task, TransferError, TransferResult, TransferWarning};
use crate::align::Aligned;
use crate::model::Model;

/// What one method produced.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A mixture method: the full transfer result.
    Mixture(Box<TransferResult>),
    /// The ProMP baseline.
    Promp(Box<PrompResult>),
}

impl Outcome {
    /// The method run.
    pub fn method(&self) -> Method {
        match self {
            Self::Mixture(r) => r.method,
            Self::Promp(_) => Method::Promp,
        }
    }

    /// Its metrics.
    pub fn metrics(&self) -> &Metrics {
        match self {
            Self::Mixture(r) => &r.metrics,
            Self::Promp(r) => &r.metrics,
        }
    }

    /// Its metrics, to fill in the run time.
    pub fn metrics_mut(&mut self) -> &mut Metrics {
        match self {
            Self::Mixture(r) => &mut r.metrics,
            Self::Promp(r) => &mut r.metrics,
        }
    }

    /// The output times.
    pub fn times(&self) -> &[f64] {
        match self {
            Self::Mixture(r) => &r.target_trajectory.t,
            Self::Promp(r) => &r.times,
        }
    }

    /// The target mean trajectory, `n × D`.
    pub fn target_mean(&self) -> &DMatrix<f64> {
        match self {
            Self::Mixture(r) => &r.target_trajectory.mean,
            Self::Promp(r) => &r.trajectory,
        }
    }

    /// The source GMR mean at the same times, `n × D`.
    pub fn source_mean(&self) -> &DMatrix<f64> {
        match self {
            Self::Mixture(r) => &r.source_trajectory.mean,
            Self::Promp(r) => &r.source_trajectory.mean,
        }
    }

    /// The via-point times.
    pub fn via_times(&self) -> &[f64] {
        match self {
            Self::Mixture(r) => &r.via_times,
            Self::Promp(r) => &r.via_times,
        }
    }

    /// The warnings (none for ProMP).
    pub fn warnings(&self) -> &[TransferWarning] {
        match self {
            Self::Mixture(r) => &r.warnings,
            Self::Promp(_) => &[],
        }
    }
}

/// Runs `method` on `task` over `model`; `aligned` are the demos `model` was fitted on, needed
/// by [`Method::NEEDS_DEMOS`].
///
/// # Errors
/// As [`transfer_with`] and [`promp_transfer`]; [`TransferError::NeedsDemos`] for ProMP
/// without demos.
pub fn run_method(model: &Model, aligned: Option<&Aligned>, task: &Task, method: Method) -> Result<Outcome, TransferError> {
    match (method, aligned) {
        (Method::Promp, Some(aligned)) => Ok(Outcome::Promp(Box::new(promp_transfer(model, aligned, task, &PrompParams::default())?))),
        (Method::Promp, None) => Err(TransferError::NeedsDemos { method: method.name() }),
        _ => Ok(Outcome::Mixture(Box::new(transfer_with(model, task, method)?))),
    }
}
