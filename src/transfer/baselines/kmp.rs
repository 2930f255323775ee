//! The KMP baseline, `"method": "kmp"` (beyond the paper; issue 23; the mathematics is in
//! `docs/kmp.md`): kernelized movement primitives (Huang, Rozo, Silvério, Caldwell, "Kernelized
//! movement primitives", IJRR 38(7), 2019), the mean prediction of their §3 with the source GMR
//! as the reference distribution, adapted to the via-points by their §4 (via-points as new
//! desired points).
//!
//! 1. **Reference.** N = [`KmpParams::reference_points`] times s_n evenly over the model's time
//!    range [t₀, t₁]; at each, the source GMR's mean μ̂_n and covariance Σ̂_n (Eqs. 2–3 of the
//!    paper's §2, here the GMR of ALGORITHM.md §3).
//! 2. **Similarity first**, as for ProMP (`super::promp`, step 4): the least-squares similarity
//!    S x = G (x − p̄^src) + p̄^tar from the source to the target via-points maps the reference,
//!    μ̂_n ↦ S μ̂_n, Σ̂_n ↦ G Σ̂_n Gᵀ, so both trajectory baselines start from the same map.
//! 3. **Via-points** (the paper's Eq. 50 and its update rule): each via-point (t_j, q_j) with the
//!    tiny covariance Σ* = [`VIA_VARIANCE`] · size² I replaces the reference point nearest in
//!    time when that one lies within half a reference spacing and was not replaced already;
//!    otherwise it is added. The P ≥ N points (s_p, μ_p, Σ_p) are the desired distribution.
//! 4. **Mean prediction** (the paper's Eq. 34, position only): with the squared-exponential
//!    kernel k(s, s') = exp(−(s − s')² / (2 h²)), h = [`KmpParams::width`] · (t₁ − t₀),
//!
//!    ```text
//!    𝐊 = [k(s_p, s_q) I_D]_{p,q} + ε I,   𝚺 = blockdiag(Σ_p / size²),   μ = [μ_1 − c̄; …; μ_P − c̄]
//!    α = (𝐊 + λ 𝚺)⁻¹ μ   (Cholesky),     x(s) = c̄ + Σ_p k(s, s_p) α_p
//!    ```
//!
//!    with c̄ the mean of the mapped reference means: the positions are taken relative to it,
//!    so the prediction is equivariant under translations as well (a zero-mean kernel
//!    predictor shrinks towards the origin where the points thin out, at the range's ends).
//!
//!    λ = [`KmpParams::lambda`]; ε = [`KERNEL_JITTER`] regularises 𝐊 (it is positive
//!    semi-definite only: the Gaussian kernel matrix of dense points is numerically singular).
//!    The covariances are divided by size² (size = s · the bounding-box diagonal of the source
//!    reference, s the similarity's planar scale, as for ProMP's prior) so that λ is
//!    dimensionless and the method is equivariant under a similarity of the targets.
//!
//! The via times t_j are those of every other method (closest approach along the source GMR
//! mean, or `source_via_times`). Re-timing reads x at w⁻¹(τ) (`super::super::retime::readout`).
//! KMP has no mixture: it gives a trajectory, like ProMP, but learns from the model alone.
//! The defaults of h and λ were chosen on the shipped sets by the rule of docs/kmp.md.

use nalgebra::{DMatrix, DVector};

use super::super::error::TransferError;
use super::super::map::{vec3, Vec3};
use super::super::metrics::bounding_diagonal;
use super::super::retime::readout;
use super::super::task::{Method, Task};
use super::least_squares_similarity;
use super::trajectory::{trajectory_metrics, BaselineParameters, BaselineResult};
use crate::gmr::{linspace, Gmr};
use crate::model::Model;

/// Default number of reference points N.
pub const DEFAULT_REFERENCE_POINTS: usize = 100;

/// Default kernel width h as a fraction of the model's duration (docs/kmp.md, the tuning rule).
pub const DEFAULT_WIDTH: f64 = 0.07;

/// Default λ (docs/kmp.md, the tuning rule).
pub const DEFAULT_LAMBDA: f64 = 10.0;

/// The covariance of a via-point, relative to size²: "a tiny covariance" (the paper's §4).
pub const VIA_VARIANCE: f64 = 1e-10;

/// The ridge ε added to the kernel matrix's diagonal.
pub const KERNEL_JITTER: f64 = 1e-10;

/// Parameters of the KMP baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KmpParams {
    /// Reference points N (≥ 2).
    pub reference_points: usize,
    /// Kernel width h / (t₁ − t₀), > 0.
    pub width: f64,
    /// λ ≥ 0 (with λ = 0 the prediction interpolates the reference means).
    pub lambda: f64,
}

impl Default for KmpParams {
    fn default() -> Self {
        Self { reference_points: DEFAULT_REFERENCE_POINTS, width: DEFAULT_WIDTH, lambda: DEFAULT_LAMBDA }
    }
}

/// What KMP fits besides the trajectory ([`KmpResult`]'s `parameters`).
#[derive(Debug, Clone)]
pub struct KmpWeights {
    /// The desired points' times s_p (the reference with the via-points in).
    pub points: Vec<f64>,
    /// The weights α, P × D (row p: α_p).
    pub weights: DMatrix<f64>,
}

impl BaselineParameters for KmpWeights {
    const METHOD: Method = Method::Kmp;
}

/// What the KMP baseline produces.
pub type KmpResult = BaselineResult<KmpWeights>;

/// The squared-exponential kernel of width `h`.
fn kernel(s: f64, r: f64, h: f64) -> f64 {
    (-(s - r) * (s - r) / (2.0 * h * h)).exp()
}

/// Where a desired point comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Desired {
    /// Reference point n (the source GMR at s_n).
    Reference(usize),
    /// Via-point j.
    Via(usize),
}

/// The desired points: the reference times with the via-points put in (step 3 of the module
/// docs), in time order.
pub fn desired_points(reference: &[f64], via_times: &[f64]) -> Vec<(f64, Desired)> {
    let mut points: Vec<(f64, Desired)> = reference.iter().enumerate().map(|(n, &s)| (s, Desired::Reference(n))).collect();
    let spacing = if reference.len() > 1 { reference[1] - reference[0] } else { f64::INFINITY };
    let mut added = Vec::new();
    for (j, &t) in via_times.iter().enumerate() {
        let nearest = reference.partition_point(|&s| s < t);
        let candidates = [nearest.checked_sub(1), (nearest < reference.len()).then_some(nearest)];
        let best = candidates.into_iter().flatten().min_by(|&a, &b| (reference[a] - t).abs().total_cmp(&(reference[b] - t).abs()));
        match best {
            Some(n) if (reference[n] - t).abs() <= 0.5 * spacing && matches!(points[n].1, Desired::Reference(_)) => {
                points[n] = (t, Desired::Via(j))
            }
            _ => added.push((t, Desired::Via(j))),
        }
    }
    points.extend(added);
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// Runs the KMP baseline (see the module docs) on `model`.
///
/// # Errors
/// [`TransferError`] for a task that does not fit the model, parameters out of range, or a
/// kernel system that cannot be factored.
pub fn kmp_transfer(model: &Model, task: &Task, params: &KmpParams) -> Result<KmpResult, TransferError> {
    let d = model.dim();
    task.validate(d)?;
    if params.reference_points < 2 {
        return Err(TransferError::InvalidField {
            field: "kmp reference_points",
            reason: format!("is {}; give at least 2 reference points", params.reference_points),
        });
    }
    for (field, v, low) in [("kmp width", params.width, f64::MIN_POSITIVE), ("kmp lambda", params.lambda, 0.0)] {
        if !(v.is_finite() && v >= low) {
            return Err(TransferError::InvalidField { field, reason: format!("is {v}; give a finite number > 0 (λ: ≥ 0)") });
        }
    }
    let (t0, t1) = model.time_range;
    let duration = t1 - t0;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(TransferError::InvalidField {
            field: "time_range",
            reason: format!("of the model is [{t0}, {t1}]; KMP needs a positive duration"),
        });
    }
    let gmr = Gmr::new(&model.gmm);
    let source_via: Vec<Vec3> = task.source_via.iter().map(|p| vec3(p)).collect();
    let target_via: Vec<Vec3> = task.target_via.iter().map(|p| vec3(p)).collect();
    let via_times = super::super::paper::via::source_via_times(&gmr, model.time_range, task, &source_via)?;
    let grid = linspace(t0, t1, task.samples);
    let source_trajectory = gmr.predict(&grid);
    // Steps 1–2: the reference, mapped by the similarity.
    let sim = least_squares_similarity(d, &source_via, &target_via);
    let reference_times = linspace(t0, t1, params.reference_points);
    let reference = gmr.predict(&reference_times);
    let g = DMatrix::from_fn(d, d, |i, j| sim.g[i][j]);
    let mapped_mean = DMatrix::from_fn(reference_times.len(), d, |n, a| {
        let x: Vec<f64> = reference.mean.row(n).iter().copied().collect();
        sim.apply(d, 0.0, &vec3(&x))[a]
    });
    // size = s · the bounding-box diagonal of the source reference, s the similarity's planar
    // scale (as ProMP's prior): a rotation of the targets does not change it.
    let scale = (sim.g[0][0] * sim.g[0][0] + sim.g[1][0] * sim.g[1][0]).sqrt();
    let size = scale * bounding_diagonal(&reference.mean);
    // The centre c̄ of the mapped reference: KMP runs on positions relative to it, so that the
    // prediction is equivariant under translations too (a zero-mean kernel predictor shrinks
    // towards the origin where the points thin out, at the ends of the time range).
    let centre: Vec<f64> = (0..d).map(|a| mapped_mean.column(a).mean()).collect();
    let size2 = if size > 0.0 && size.is_finite() { size * size } else { 1.0 };
    // Step 3: the desired points.
    let points = desired_points(&reference_times, &via_times);
    let p = points.len();
    let h = params.width * duration;
    // Step 4: (𝐊 + λ 𝚺) α = μ by Cholesky.
    let mut system = DMatrix::zeros(p * d, p * d);
    let mut rhs = DMatrix::zeros(p * d, 1);
    for (a, &(s, kind)) in points.iter().enumerate() {
        for (b, &(r, _)) in points.iter().enumerate() {
            let k = kernel(s, r, h);
            for i in 0..d {
                system[(a * d + i, b * d + i)] = k;
            }
        }
        let (mean, cov): (Vec<f64>, DMatrix<f64>) = match kind {
            Desired::Via(j) => (target_via[j][..d].to_vec(), DMatrix::identity(d, d) * VIA_VARIANCE),
            Desired::Reference(n) => {
                let c = &g * &reference.covariance[n] * g.transpose() / size2;
                (mapped_mean.row(n).iter().copied().collect(), c)
            }
        };
        for i in 0..d {
            rhs[(a * d + i, 0)] = mean[i] - centre[i];
            for j in 0..d {
                system[(a * d + i, a * d + j)] += params.lambda * cov[(i, j)];
            }
            system[(a * d + i, a * d + i)] += KERNEL_JITTER;
        }
    }
    if !system.iter().chain(rhs.iter()).all(|v| v.is_finite()) {
        return Err(TransferError::InvalidTarget("a non-finite value in the KMP kernel system".into()));
    }
    let chol = system.cholesky().ok_or_else(|| {
        TransferError::InvalidTarget(format!(
            "the KMP kernel system (𝐊 + λ𝚺, {p} points) is not positive definite; give a larger kmp lambda or fewer via-points"
        ))
    })?;
    let alpha = chol.solve(&rhs);
    let weights = DMatrix::from_fn(p, d, |a, i| alpha[(a * d + i, 0)]);
    let at = |ts: &[f64]| {
        let kmat = DMatrix::from_fn(ts.len(), p, |i, a| kernel(ts[i], points[a].0, h));
        let mut x = kmat * &weights;
        for mut row in x.row_iter_mut() {
            for a in 0..d {
                row[a] += centre[a];
            }
        }
        x
    };
    let mean_at = |t: f64| DVector::from_iterator(d, at(&[t]).iter().copied());
    let out = readout(model, task, &via_times, &mean_at)?;
    let trajectory = at(&out.read_at);
    let plain = if out.read_at == grid { trajectory.clone() } else { at(&grid) };
    if !trajectory.iter().all(|v| v.is_finite()) {
        return Err(TransferError::InvalidTarget("a non-finite value in the KMP trajectory".into()));
    }
    let metrics = trajectory_metrics(&source_trajectory.mean, &plain, &out.times, &trajectory, &via_times, &target_via, &at);
    Ok(KmpResult {
        via_times: out.via_times,
        source_via_times: via_times,
        source_trajectory,
        times: out.times,
        trajectory,
        metrics,
        parameters: KmpWeights { points: points.iter().map(|q| q.0).collect(), weights },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_via_point_replaces_the_nearest_reference_point_once_then_is_added() {
        let reference = linspace(0.0, 1.0, 11);
        let pts = desired_points(&reference, &[0.0, 0.31, 0.33, 1.0]);
        // 0.31 replaces 0.3; 0.33 (nearest 0.3 too, taken) is added; 0 and 1 replace the ends.
        assert_eq!(pts.len(), 12);
        assert_eq!(pts[0], (0.0, Desired::Via(0)));
        assert_eq!(pts[3], (0.31, Desired::Via(1)));
        assert_eq!(pts[4], (0.33, Desired::Via(2)));
        assert_eq!(pts[11], (1.0, Desired::Via(3)));
        assert_eq!(pts[5], (0.4, Desired::Reference(4)));
        assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0));
    }
}
