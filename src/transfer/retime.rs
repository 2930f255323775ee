//! Re-timing (beyond the paper; issue 11; the mathematics is in `docs/retime.md`): a separate
//! step after any method that warps the target's time axis piecewise linearly, so a segment
//! can be slowed down or sped up.
//!
//! **The warp.** Knots: the source via times t_0 < … < t_{M−1} and new target times
//! τ_0 < … < τ_{M−1}. On [t_j, t_{j+1}], w(t) = τ_j + a_j (t − t_j) with slope
//! a_j = (τ_{j+1} − τ_j) / (t_{j+1} − t_j); before t_0 and after t_{M−1} the slope is 1 (a shift).
//! The new times come from the task:
//! - `target_via_times` (one per via-point, strictly increasing, finite, not before the model's
//!   start t₀ and not later than t₀ + [`MAX_STRETCH`] × its duration), or
//! - `"retime": "arc-length"`: τ_0 = t_0 and τ_{j+1} − τ_j = (t_{j+1} − t_j) · r_j with
//!   r_j = L^tar_j / L^src_j, L the path length of the GMR mean between t_j and t_{j+1}
//!   ([`LENGTH_SAMPLES`] samples per segment) of the target (before the warp) and the source,
//!   r_j clamped to [[`MIN_RATIO`], 1 / [`MIN_RATIO`]] (1 where the source has no length), so the
//!   mean speed of every segment stays the source's.
//!
//! **The trajectory: the un-retimed one read at w⁻¹(τ)** (issue 23). The re-timed
//! reproduction at an output time τ is the un-retimed target reproduction at w⁻¹(τ), mean,
//! covariance and activations alike: x^ret(τ) = x(w⁻¹(τ)). So the path, as a curve, is the
//! un-retimed path exactly (only the samples fall elsewhere on it), and via-point j is met at
//! τ_j because w⁻¹(τ_j) = t_j. With `arc-length` segment j then has the length L^tar_j over
//! the duration (t_{j+1} − t_j) r_j: its mean speed is L^src_j / (t_{j+1} − t_j), the source's.
//! The output is sampled at the task's samples over [w(t_start), w(t_end)]. The via error is
//! taken at the new times, the jerk on the re-timed samples; the shape distance compares
//! positions at corresponding times of the source, so it is the un-retimed one.
//!
//! **The target GMM (`target.gmm`, `--model-out`, `targetModel()`): the un-retimed mixture
//! warped component by component.** Component k, whose time mean μ_t,k lies in piece j(k)
//! (the pieces are closed on the left; the extensions beyond the first/last knot count as
//! pieces of slope 1), with slope a = a_{j(k)}:
//!
//! ```text
//! μ'_t = w(μ_t),   Σ'_tt = a² Σ_tt,   Σ'_tx = a Σ_tx,   Σ'_xx = Σ_xx,   π'_k ∝ π_k a
//! ```
//!
//! i.e. Σ' = A Σ Aᵀ with A = diag(a, 1, …, 1). Then N(w(t); μ'_t, Σ'_tt) = N(t; μ_t, Σ_tt) / a and
//! the GMR slope Σ'_xt / Σ'_tt = (Σ_xt / Σ_tt) / a: the mixture's GMR at τ is the un-retimed
//! GMR with each component read at its own w_k⁻¹(τ) (w_k the linear extension of its piece)
//! instead of the common w⁻¹(τ). Where every active component lies in the piece of τ it equals
//! the trajectory; a component active across a knot departs from it (a GMR of K Gaussians cannot
//! follow a warp with kinks exactly). An exact task then refines the warped mixture at the new
//! via times ([`super::exact::refine_gmm`]), so it passes through the via-points there. How far
//! its GMR mean strays from the trajectory over the output samples, / size, is reported with
//! every re-timed result ([`Retiming::model_deviation`], `target.model_deviation`).

use super::error::TransferError;
use super::result::{TimedPoints, TransferResult};
use super::task::{Retime, Task};
use nalgebra::DVector;

use crate::gmm::Gmm;
use crate::gmr::{linspace, Gmr};
use crate::model::Model;

/// Samples of the GMR mean per segment for the path lengths of `arc-length`.
pub const LENGTH_SAMPLES: usize = 64;

/// Smallest path-length ratio of `arc-length` (and 1 / it the largest).
pub const MIN_RATIO: f64 = 1e-3;

/// Latest target via time, as a multiple of the model's duration after its start.
pub const MAX_STRETCH: f64 = 1000.0;

/// A piecewise-linear, increasing time warp through knots (t_j, τ_j), slope 1 outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Warp {
    source: Vec<f64>,
    target: Vec<f64>,
}

impl Warp {
    /// The warp through `source[j] ↦ target[j]` (both strictly increasing, same length ≥ 1).
    pub fn new(source: Vec<f64>, target: Vec<f64>) -> Self {
        Self { source, target }
    }

    /// The piece holding `t`: 0 before the first knot, j + 1 on [t_j, t_{j+1}), M after the last.
    fn piece(&self, t: f64) -> usize {
        self.source.partition_point(|&s| s <= t)
    }

    /// The slope of the piece holding `t`.
    pub fn slope(&self, t: f64) -> f64 {
        let p = self.piece(t);
        let m = self.source.len();
        if p == 0 || p == m {
            return 1.0;
        }
        (self.target[p] - self.target[p - 1]) / (self.source[p] - self.source[p - 1])
    }

    /// The inverse warp w⁻¹ (the knots swapped).
    pub fn inverse(&self) -> Self {
        Self { source: self.target.clone(), target: self.source.clone() }
    }

    /// w(t).
    pub fn apply(&self, t: f64) -> f64 {
        let p = self.piece(t);
        if p == 0 {
            return self.target[0] + (t - self.source[0]);
        }
        self.target[p - 1] + self.slope(t) * (t - self.source[p - 1])
    }
}

/// The new via times of `task` (None: no re-timing asked for); `via_times` are the source
/// via times and `target_mean` the target's mean position at a time (before the warp).
///
/// # Errors
/// [`TransferError::InvalidField`] naming the fix for `target_via_times` of the wrong length,
/// not increasing, non-finite, out of range, or given together with `"retime": "arc-length"`.
pub fn target_times(
    model: &Model,
    task: &Task,
    via_times: &[f64],
    target_mean: &dyn Fn(f64) -> DVector<f64>,
) -> Result<Option<Vec<f64>>, TransferError> {
    match (&task.target_via_times, task.retime) {
        (None, Retime::None) => Ok(None),
        (Some(_), Retime::ArcLength) => Err(TransferError::InvalidField {
            field: "target_via_times",
            reason: "is given together with \"retime\": \"arc-length\"; give one of them".into(),
        }),
        (Some(times), Retime::None) => {
            check_target_times(model, times, via_times.len())?;
            Ok(Some(times.clone()))
        }
        (None, Retime::ArcLength) => {
            let source = Gmr::new(&model.gmm);
            Ok(Some(arc_length_times(&|t| source.mean_at(t), target_mean, via_times)))
        }
    }
}

/// Checks explicit target via times against the via-point count and the model's time range.
///
/// # Errors
/// As [`target_times`].
pub fn check_target_times(model: &Model, times: &[f64], count: usize) -> Result<(), TransferError> {
    let bad = |reason: String| Err(TransferError::InvalidField { field: "target_via_times", reason });
    if times.len() != count {
        return bad(format!("has {} times for {count} via-points; give one new time per via-point, or omit it", times.len()));
    }
    let (t0, t1) = model.time_range;
    let latest = t0 + MAX_STRETCH * (t1 - t0);
    for (i, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return bad(format!("[{i}] is {t}; give finite times"));
        }
        if t < t0 || t > latest {
            return bad(format!(
                "[{i}] = {t} lies outside [{t0}, {latest}] (the model's start to {MAX_STRETCH} × its duration); give times in that range"
            ));
        }
        if i > 0 && t <= times[i - 1] {
            return bad(format!("[{i}] = {t} does not come after {}; the new via times must increase strictly", times[i - 1]));
        }
    }
    Ok(())
}

/// Path length of the curve `f` over [a, b] ([`LENGTH_SAMPLES`] samples).
fn path_length(f: &dyn Fn(f64) -> DVector<f64>, a: f64, b: f64) -> f64 {
    let ts = linspace(a, b, LENGTH_SAMPLES);
    let mut prev = f(ts[0]);
    let mut len = 0.0;
    for &t in &ts[1..] {
        let x = f(t);
        len += (&x - &prev).norm();
        prev = x;
    }
    len
}

/// The `arc-length` via times (see the module docs) for the source and target mean curves.
pub fn arc_length_times(source: &dyn Fn(f64) -> DVector<f64>, target: &dyn Fn(f64) -> DVector<f64>, via_times: &[f64]) -> Vec<f64> {
    let (gs, gt) = (source, target);
    let mut out = Vec::with_capacity(via_times.len());
    out.push(via_times[0]);
    for j in 0..via_times.len() - 1 {
        let (a, b) = (via_times[j], via_times[j + 1]);
        let (ls, lt) = (path_length(gs, a, b), path_length(gt, a, b));
        let ratio = if ls > 0.0 && ls.is_finite() && lt.is_finite() { (lt / ls).clamp(MIN_RATIO, 1.0 / MIN_RATIO) } else { 1.0 };
        out.push(out[j] + (b - a) * ratio);
    }
    out
}

/// Where a trajectory-only method (ProMP, KMP: no mixture to warp) is sampled: the output
/// times τ_i and the times w⁻¹(τ_i) at which its un-retimed mean is read (the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Readout {
    /// Output times: the task's samples over the model's time range, or over its image by w.
    pub times: Vec<f64>,
    /// w⁻¹ of each output time (the output times themselves without re-timing).
    pub read_at: Vec<f64>,
    /// The times at which the output passes the via-points (the new ones with re-timing).
    pub via_times: Vec<f64>,
}

/// The [`Readout`] of `task` for a method with source via times `via_times` and un-retimed
/// mean `mean_at` (used by `arc-length`).
///
/// # Errors
/// As [`target_times`].
pub fn readout(model: &Model, task: &Task, via_times: &[f64], mean_at: &dyn Fn(f64) -> DVector<f64>) -> Result<Readout, TransferError> {
    let (t0, t1) = model.time_range;
    match target_times(model, task, via_times, mean_at)? {
        None => {
            let times = linspace(t0, t1, task.samples);
            Ok(Readout { read_at: times.clone(), times, via_times: via_times.to_vec() })
        }
        Some(new) => {
            let warp = Warp::new(via_times.to_vec(), new.clone());
            let times = linspace(warp.apply(t0), warp.apply(t1), task.samples);
            let unwarp = warp.inverse();
            Ok(Readout { read_at: times.iter().map(|&t| unwarp.apply(t)).collect(), times, via_times: new })
        }
    }
}

/// The target GMM through `warp` (see the module docs).
pub fn warp_gmm(gmm: &Gmm, warp: &Warp) -> Result<Gmm, TransferError> {
    let mut priors = Vec::with_capacity(gmm.n_components());
    let mut means = Vec::with_capacity(gmm.n_components());
    let mut covs = Vec::with_capacity(gmm.n_components());
    for ((p, m), c) in gmm.priors().iter().zip(gmm.means()).zip(gmm.covariances()) {
        let a = warp.slope(m[0]);
        let mut m = m.clone();
        m[0] = warp.apply(m[0]);
        let mut c = c.clone();
        for i in 0..c.nrows() {
            c[(0, i)] *= a;
            c[(i, 0)] *= a;
        }
        priors.push(p * a);
        means.push(m);
        covs.push(c);
    }
    let sum: f64 = priors.iter().sum();
    priors.iter_mut().for_each(|p| *p /= sum);
    Gmm::new(priors, means, covs).map_err(|e| TransferError::InvalidTarget(format!("re-timed mixture: {e}")))
}

/// What re-timing did to a result ([`TransferResult::retiming`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Retiming {
    /// The new via times τ_j (given, or chosen by `arc-length`).
    pub via_times: Vec<f64>,
    /// How far the re-timed mixture's GMR mean strays from the reported (exactly re-timed)
    /// trajectory: the largest distance over the output samples, / size (see the module docs).
    pub model_deviation: f64,
}

/// Applies the task's re-timing to a transfer result (see the module docs): the trajectory is
/// the un-retimed target reproduction read at w⁻¹(τ) (its mean, covariance and activations),
/// so the path and the via-points are kept exactly; the target mixture is the un-retimed one
/// warped component by component (refined at the new via times for an exact task), whose
/// departure from that trajectory is reported in [`Retiming::model_deviation`]. The via error
/// is taken at the new times, the jerk on the re-timed trajectory; the shape distance (a
/// comparison of positions at corresponding source times) is the un-retimed one. Without
/// re-timing the result is returned unchanged.
///
/// # Errors
/// As [`target_times`].
pub fn retime_result(model: &Model, task: &Task, mut result: TransferResult) -> Result<TransferResult, TransferError> {
    let before = Gmr::new(&result.target);
    let Some(times) = target_times(model, task, &result.via_times, &|t| before.mean_at(t))? else { return Ok(result) };
    let warp = Warp::new(result.via_times.clone(), times.clone());
    let grid = linspace(warp.apply(model.time_range.0), warp.apply(model.time_range.1), task.samples);
    // The trajectory: the un-retimed reproduction at w⁻¹(τ), re-labelled with τ.
    let unwarp = warp.inverse();
    let read_at: Vec<f64> = grid.iter().map(|&t| unwarp.apply(t)).collect();
    let mut trajectory = before.predict(&read_at);
    trajectory.t = grid.clone();
    if !trajectory.is_finite() {
        return Err(TransferError::InvalidTarget("a non-finite value in the re-timed target".into()));
    }
    // The mixture: warped component by component; an exact task refines it at the new times.
    let mut target = warp_gmm(&result.target, &warp)?;
    let d = model.dim();
    let size = super::metrics::bounding_diagonal(&result.source_trajectory.mean);
    if task.is_exact() {
        if let Some((refined, refinement)) = super::exact::refine_gmm(&target, (grid[0], grid[grid.len() - 1]), &times, &task.target_via) {
            if size > 0.0 {
                result.metrics.correction = result.metrics.correction.max(refinement.max_shift(d) / size);
                result.metrics.correction_slope = result.metrics.correction_slope.max(refinement.max_slope_shift(d) / size);
            }
            target = refined;
        }
    }
    let mixture = Gmr::new(&target);
    let mut deviation = 0.0f64;
    for (i, &t) in grid.iter().enumerate() {
        let e = (mixture.mean_at(t) - trajectory.mean.row(i).transpose()).norm();
        deviation = deviation.max(e);
    }
    let model_deviation = if size > 0.0 { deviation / size } else { deviation };
    if !model_deviation.is_finite() {
        return Err(TransferError::InvalidTarget("a non-finite value in the re-timed mixture".into()));
    }
    // The via-points at their new times: w⁻¹(τ_j) = t_j, so the un-retimed reproduction's.
    let targets = nalgebra::DMatrix::from_fn(times.len(), d, |i, j| task.target_via[i][j]);
    let predicted = nalgebra::DMatrix::from_fn(times.len(), d, |i, j| before.mean_at(unwarp.apply(times[i]))[j]);
    let (mean, max) = super::metrics::via_error(&targets, &predicted);
    result.metrics.via_error_mean = mean;
    result.metrics.via_error_max = max;
    result.metrics.jerk = super::metrics::normalised_jerk(&grid, &trajectory.mean);
    let pseudo = &result.target_pseudo_via;
    result.target_pseudo_via = TimedPoints { t: pseudo.t.iter().map(|&t| warp.apply(t)).collect(), x: pseudo.x.clone() };
    result.target = target;
    result.target_trajectory = trajectory;
    result.retiming = Some(Retiming { via_times: times, model_deviation });
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_warp_maps_knots_and_is_continuous() {
        let w = Warp::new(vec![0.0, 1.0, 3.0], vec![0.5, 3.0, 3.5]);
        for (s, t) in [(0.0, 0.5), (1.0, 3.0), (3.0, 3.5)] {
            assert!((w.apply(s) - t).abs() < 1e-15);
        }
        assert!((w.apply(-1.0) - -0.5).abs() < 1e-15);
        assert!((w.apply(4.0) - 4.5).abs() < 1e-15);
        assert!((w.slope(0.5) - 2.5).abs() < 1e-15 && (w.slope(2.0) - 0.25).abs() < 1e-15);
        for t in [1.0 - 1e-12, 3.0 - 1e-12] {
            assert!((w.apply(t) - w.apply(t + 2e-12)).abs() < 1e-10);
        }
    }
}
