//! What the trajectory baselines (ProMP, [`super::promp`]; KMP, [`super::kmp`]) share: they
//! produce a mean trajectory through the via-points and no mixture, so one result type with
//! each method's own fitted parameters, one `result.json` document and one set of metrics.

use nalgebra::DMatrix;

use super::super::map::Vec3;
use super::super::metrics::{normalised_jerk, procrustes_disparity, via_error, Metrics};
use super::super::task::Method;
use crate::gmr::Reproduction;

/// The fitted parameters of one trajectory baseline, named by its method.
pub trait BaselineParameters {
    /// The method whose parameters these are.
    const METHOD: Method;
}

/// What a trajectory baseline produces.
#[derive(Debug, Clone)]
pub struct BaselineResult<P> {
    /// Times of the via-points (the new ones when re-timed).
    pub via_times: Vec<f64>,
    /// The source via times t_j (closest approach or `source_via_times`).
    pub source_via_times: Vec<f64>,
    /// The source GMR reproduction at the task's samples over the model's time range (the
    /// reference of the shape distance, as for the other methods).
    pub source_trajectory: Reproduction,
    /// Output times.
    pub times: Vec<f64>,
    /// The mean trajectory through the via-points, `n × D`.
    pub trajectory: DMatrix<f64>,
    /// Metrics, as for the GMM methods (`time_ms` filled in by the caller).
    pub metrics: Metrics,
    /// What the method fitted (ProMP's weight distribution, KMP's points and weights).
    pub parameters: P,
}

impl<P: BaselineParameters> BaselineResult<P> {
    /// The `result.json` document (no mixture).
    pub fn to_json(&self) -> BaselineResultJson {
        BaselineResultJson::new(
            P::METHOD,
            &self.source_via_times,
            &self.source_trajectory,
            &self.via_times,
            &self.times,
            &self.trajectory,
            self.metrics,
        )
    }
}

/// The metrics of a trajectory-only baseline (ProMP, KMP), as for the mixture methods: the via
/// error of `at` (the un-retimed mean at given times) at the source via times `via_times`
/// (w⁻¹(τ_j) = t_j: where the re-timed output passes via-point j at τ_j), the shape distance of
/// the un-retimed trajectory `plain` to the source mean `source` (re-timing moves no position),
/// the jerk of the output `trajectory` at `times`.
pub(crate) fn trajectory_metrics(
    source: &DMatrix<f64>,
    plain: &DMatrix<f64>,
    times: &[f64],
    trajectory: &DMatrix<f64>,
    via_times: &[f64],
    target_via: &[Vec3],
    at: &dyn Fn(&[f64]) -> DMatrix<f64>,
) -> Metrics {
    let (m, d) = (target_via.len(), trajectory.ncols());
    let targets = DMatrix::from_fn(m, d, |i, j| target_via[i][j]);
    let (via_error_mean, via_error_max) = via_error(&targets, &at(via_times));
    Metrics {
        via_error_mean,
        via_error_max,
        shape_distance: procrustes_disparity(source, plain),
        jerk: normalised_jerk(times, trajectory),
        // Conditioning hits the via-points by construction: no mixture is corrected.
        ..Metrics::default()
    }
}

/// `result.json` of `mkt transfer` for a baseline without a mixture (`"promp"`, `"kmp"`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BaselineResultJson {
    /// `"promp"` or `"kmp"`.
    pub method: &'static str,
    /// `{via_times, trajectory: {t, x}}` of the source GMR.
    pub source: serde_json::Value,
    /// `{via_times, trajectory: {t, x}}` of the output (via_times: where it passes the
    /// via-points, the new times with re-timing).
    pub target: serde_json::Value,
    /// Metrics.
    pub metrics: Metrics,
    /// Always empty (kept for the shape of result.json).
    pub warnings: Vec<super::super::result::TransferWarning>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl BaselineResultJson {
    /// The document of `method` with source via times `source_via_times` and source mean
    /// `source`, output `trajectory` at `times` passing the via-points at `via_times`.
    pub fn new(
        method: Method,
        source_via_times: &[f64],
        source: &Reproduction,
        via_times: &[f64],
        times: &[f64],
        trajectory: &DMatrix<f64>,
        metrics: Metrics,
    ) -> Self {
        Self {
            method: method.name(),
            source: serde_json::json!({"via_times": source_via_times, "trajectory": {"t": source.t, "x": rows(&source.mean)}}),
            target: serde_json::json!({"via_times": via_times, "trajectory": {"t": times, "x": rows(trajectory)}}),
            metrics,
            warnings: Vec::new(),
        }
    }
}
