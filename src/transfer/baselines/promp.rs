//! The ProMP baseline, `"method": "promp"` (beyond the paper; the competitor of issue 11; the
//! mathematics is in `docs/promp.md`).
//!
//! A probabilistic movement primitive learned from the same aligned demos as the GMM:
//!
//! 1. **Basis.** N normalised Gaussian RBFs over the model's time range [t₀, t₁] (default
//!    N = [`DEFAULT_BASIS`] per axis): centres c_i = t₀ + i (t₁ − t₀) / (N − 1), width
//!    h = [`WIDTH_FACTOR`] · (t₁ − t₀) / (N − 1) (the standard deviation, in time units),
//!    b_i(t) = exp(−(t − c_i)² / (2h²)), φ_i(t) = b_i(t) / Σ_j b_j(t). The basis sums to 1, so
//!    a weight is a position and x(t) = Σ_i φ_i(t) w_{a,i} on axis a.
//! 2. **Weights per demo** by ridge least squares on its aligned samples, axis by axis:
//!    w_a = (ΦᵀΦ + λ I)⁻¹ Φᵀ y_a with λ = [`RIDGE`] · tr(ΦᵀΦ) / N (Cholesky).
//! 3. **Weight distribution.** The stacked weights w = [w_x; w_y(; w_z)] ∈ R^{DN} of the L demos
//!    give the empirical mean μ_w and covariance Σ_emp (divided by L − 1; zero for one demo).
//! 4. **Similarity first.** The least-squares similarity S x = G (x − p̄^src) + p̄^tar from the
//!    source to the target via-points ([`least_squares_similarity`]: rotation + uniform scale in
//!    2D; about z plus a z scale in 3D) maps every basis weight, μ_{w,i} ↦ S μ_{w,i} (exact for
//!    the mean trajectory, since the basis sums to 1), and Σ_emp ↦ B Σ_emp Bᵀ, B = G ⊗ I_N.
//! 5. **Prior.** Σ_w = B Σ_emp Bᵀ + σ_p² I with σ_p = `prior` × size, `prior` =
//!    [`DEFAULT_PRIOR`] and size = s · diag, diag the bounding-box diagonal of the source GMR
//!    mean (the size every metric uses) and s the similarity's scale (|det G|^{1/2} in the
//!    plane). σ_p is in position units, a standard deviation of every weight (σ_p² is added to
//!    the diagonal). So the method is equivariant under similarities of the targets.
//! 6. **Exact conditioning** on y(t_j) = q_j for every via-point: H (MD × ND) stacks
//!    φ(t_j)ᵀ per axis, S = H Σ_w Hᵀ + σ_y² I (σ_y = `observation_noise` × size, default 0),
//!    μ⁺ = μ_w + Σ_w Hᵀ S⁻¹ (y − H μ_w), by a Cholesky factorisation of S (a tiny diagonal
//!    jitter, 1e-12 of its largest diagonal entry, is added only if S is numerically singular).
//!
//! Re-timing (`target_via_times`, `"retime"`, [`super::super::retime`]) reads the conditioned
//! trajectory at w⁻¹(τ) over the warped range (exact: ProMP has no mixture to warp).
//!
//! The via times t_j are those of the GMM methods (closest approach along the source GMR
//! mean, or `source_via_times`), so every method is conditioned at the same times. The model
//! JSON holds no demos: [`promp_transfer`] takes the aligned demos, and [`super::super::transfer`]
//! refuses `promp` with [`TransferError::NeedsDemos`].

use nalgebra::{DMatrix, DVector};

use super::super::error::TransferError;
use super::super::map::{vec3, Vec3};
use super::super::retime::readout;
use super::super::task::{Method, Task};
use super::least_squares_similarity;
use super::trajectory::{trajectory_metrics, BaselineParameters, BaselineResult};
use crate::align::Aligned;
use crate::gmr::{linspace, Gmr};
use crate::model::Model;

/// Default number of basis functions per axis.
pub const DEFAULT_BASIS: usize = 48;

/// Default isotropic prior standard deviation of the weights, as a fraction of the size.
pub const DEFAULT_PRIOR: f64 = 3.0;

/// RBF width h as a multiple of the spacing of the centres.
pub const WIDTH_FACTOR: f64 = 1.0;

/// Ridge of the per-demo weight fit, relative to tr(ΦᵀΦ) / N.
pub const RIDGE: f64 = 1e-8;

/// Parameters of the ProMP baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrompParams {
    /// Basis functions per axis (N ≥ 2).
    pub basis: usize,
    /// Isotropic prior standard deviation σ_p / size.
    pub prior: f64,
    /// Observation noise σ_y / size (0: exact conditioning).
    pub observation_noise: f64,
}

impl Default for PrompParams {
    fn default() -> Self {
        Self { basis: DEFAULT_BASIS, prior: DEFAULT_PRIOR, observation_noise: 0.0 }
    }
}

/// A normalised Gaussian RBF basis over a time range.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    centres: Vec<f64>,
    width: f64,
}

impl Basis {
    /// `n` (≥ 2) RBFs over `[t0, t1]`, width [`WIDTH_FACTOR`] × spacing.
    pub fn new(n: usize, (t0, t1): (f64, f64)) -> Self {
        let centres = linspace(t0, t1, n);
        let width = WIDTH_FACTOR * (t1 - t0) / (n - 1) as f64;
        Self { centres, width }
    }

    /// Number of basis functions N.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// `true` for no basis function (never, from [`Basis::new`]).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// φ(t) into `out` (length N); the exponents are shifted by their maximum, so the sum is
    /// never 0.
    pub fn eval_into(&self, t: f64, out: &mut [f64]) {
        let inv = 1.0 / (2.0 * self.width * self.width);
        let mut mx = f64::NEG_INFINITY;
        for (o, c) in out.iter_mut().zip(&self.centres) {
            *o = -(t - c) * (t - c) * inv;
            mx = mx.max(*o);
        }
        let mut sum = 0.0;
        for o in out.iter_mut() {
            *o = (*o - mx).exp();
            sum += *o;
        }
        out.iter_mut().for_each(|o| *o /= sum);
    }

    /// Φ, `times.len() × N`.
    pub fn matrix(&self, times: &[f64]) -> DMatrix<f64> {
        let n = self.len();
        let mut m = DMatrix::zeros(times.len(), n);
        let mut row = vec![0.0; n];
        for (i, &t) in times.iter().enumerate() {
            self.eval_into(t, &mut row);
            for j in 0..n {
                m[(i, j)] = row[j];
            }
        }
        m
    }
}

/// The learned weight distribution: mean and empirical covariance over R^{DN} (axis-major:
/// entry a·N + i is weight i of axis a).
#[derive(Debug, Clone, PartialEq)]
pub struct WeightDistribution {
    /// The basis.
    pub basis: Basis,
    /// Spatial dimension D.
    pub dim: usize,
    /// μ_w.
    pub mean: DVector<f64>,
    /// Σ_emp (no prior).
    pub covariance: DMatrix<f64>,
}

/// Fits the per-demo weights and their mean and covariance (steps 1–3 of the module docs).
///
/// # Errors
/// [`TransferError::InvalidField`] for fewer than 2 basis functions, or more than the demos
/// have samples.
pub fn learn(aligned: &Aligned, time_range: (f64, f64), basis: usize) -> Result<WeightDistribution, TransferError> {
    let samples = aligned.time.len();
    if basis < 2 || basis > samples {
        return Err(TransferError::InvalidField {
            field: "promp basis",
            reason: format!("is {basis}; give 2..={samples} basis functions (at most the aligned samples per demo)"),
        });
    }
    let b = Basis::new(basis, time_range);
    let phi = b.matrix(&aligned.time);
    let mut gram = phi.transpose() * &phi;
    let lambda = RIDGE * gram.trace() / basis as f64;
    for i in 0..basis {
        gram[(i, i)] += lambda;
    }
    let chol = gram.cholesky().ok_or_else(|| TransferError::InvalidTarget("the ProMP Gram matrix is not positive definite".into()))?;
    let d = aligned.dim();
    let weights: Vec<DVector<f64>> = aligned
        .demos
        .iter()
        .map(|demo| {
            let mut w = DVector::zeros(d * basis);
            for a in 0..d {
                let wa = chol.solve(&(phi.transpose() * demo.column(a)));
                w.rows_mut(a * basis, basis).copy_from(&wa);
            }
            w
        })
        .collect();
    let l = weights.len();
    let mean = weights.iter().fold(DVector::zeros(d * basis), |acc, w| acc + w) / l as f64;
    let mut covariance = DMatrix::zeros(d * basis, d * basis);
    if l > 1 {
        for w in &weights {
            let e = w - &mean;
            covariance += &e * e.transpose();
        }
        covariance /= (l - 1) as f64;
    }
    Ok(WeightDistribution { basis: b, dim: d, mean, covariance })
}

/// Gaussian conditioning of N(μ, Σ) on H w = y with observation covariance σ_y² I:
/// μ + Σ Hᵀ (H Σ Hᵀ + σ_y² I)⁻¹ (y − H μ), by Cholesky (step 6 of the module docs).
///
/// # Errors
/// [`TransferError::InvalidTarget`] when H Σ Hᵀ stays singular after the jitter.
pub fn condition(
    mean: &DVector<f64>,
    cov: &DMatrix<f64>,
    h: &DMatrix<f64>,
    y: &DVector<f64>,
    noise_variance: f64,
) -> Result<DVector<f64>, TransferError> {
    let sh = cov * h.transpose();
    let mut s = h * &sh;
    for i in 0..s.nrows() {
        s[(i, i)] += noise_variance;
    }
    let residual = y - h * mean;
    let chol = match s.clone().cholesky() {
        Some(c) => c,
        None => {
            let jitter = 1e-12 * s.diagonal().amax().max(f64::MIN_POSITIVE);
            for i in 0..s.nrows() {
                s[(i, i)] += jitter;
            }
            s.cholesky().ok_or_else(|| {
                TransferError::InvalidTarget("the ProMP via-point system is singular (via-points too close in time?)".into())
            })?
        }
    };
    Ok(mean + sh * chol.solve(&residual))
}

/// The observation matrix H (MD × ND) of positions at `times`.
pub fn observation_matrix(basis: &Basis, dim: usize, times: &[f64]) -> DMatrix<f64> {
    let n = basis.len();
    let phi = basis.matrix(times);
    let mut h = DMatrix::zeros(times.len() * dim, n * dim);
    for (j, _) in times.iter().enumerate() {
        for a in 0..dim {
            h.view_mut((j * dim + a, a * n), (1, n)).copy_from(&phi.row(j));
        }
    }
    h
}

/// Positions Φ(t) w at `times`, `times.len() × D`.
pub fn positions(basis: &Basis, dim: usize, w: &DVector<f64>, times: &[f64]) -> DMatrix<f64> {
    let n = basis.len();
    let phi = basis.matrix(times);
    let mut x = DMatrix::zeros(times.len(), dim);
    for a in 0..dim {
        x.set_column(a, &(&phi * w.rows(a * n, n)));
    }
    x
}

/// What ProMP fits besides the trajectory ([`PrompResult`]'s `parameters`).
#[derive(Debug, Clone)]
pub struct PrompWeights {
    /// The similarity-mapped prior weight mean (before conditioning).
    pub prior_mean: DVector<f64>,
    /// The prior weight covariance Σ_w (similarity-mapped Σ_emp plus σ_p² I).
    pub prior_covariance: DMatrix<f64>,
    /// The conditioned weight mean μ⁺.
    pub weights: DVector<f64>,
}

impl BaselineParameters for PrompWeights {
    const METHOD: Method = Method::Promp;
}

/// What the ProMP baseline produces.
pub type PrompResult = BaselineResult<PrompWeights>;

/// Runs the ProMP baseline (see the module docs) on `aligned`, the demos `model` was fitted
/// on (its time range is the basis's).
///
/// # Errors
/// [`TransferError`] for a task that does not fit the model, demos of another dimension, or a
/// singular via-point system.
pub fn promp_transfer(model: &Model, aligned: &Aligned, task: &Task, params: &PrompParams) -> Result<PrompResult, TransferError> {
    let d = model.dim();
    task.validate(d)?;
    if aligned.demos.is_empty() || aligned.dim() != d {
        return Err(TransferError::InvalidField {
            field: "demos",
            reason: format!("are {}D but the model is {d}D; give the demos the model was fitted on", aligned.dim()),
        });
    }
    for (field, v) in [("promp prior", params.prior), ("promp observation_noise", params.observation_noise)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(TransferError::InvalidField { field, reason: format!("is {v}; give a finite number ≥ 0") });
        }
    }
    let gmr = Gmr::new(&model.gmm);
    let source_via: Vec<Vec3> = task.source_via.iter().map(|p| vec3(p)).collect();
    let target_via: Vec<Vec3> = task.target_via.iter().map(|p| vec3(p)).collect();
    let via_times = super::super::paper::via::source_via_times(&gmr, model.time_range, task, &source_via)?;
    let dist = learn(aligned, model.time_range, params.basis)?;
    let n = dist.basis.len();
    // Step 4: the similarity, on every basis weight and on Σ_emp.
    let sim = least_squares_similarity(d, &source_via, &target_via);
    let mut prior_mean = dist.mean.clone();
    for i in 0..n {
        let w: Vec<f64> = (0..d).map(|a| dist.mean[a * n + i]).collect();
        let mapped = sim.apply(d, 0.0, &vec3(&w));
        for a in 0..d {
            prior_mean[a * n + i] = mapped[a];
        }
    }
    let b = DMatrix::from_fn(d * n, d * n, |r, c| if r % n == c % n { sim.g[r / n][c / n] } else { 0.0 });
    let mut prior_covariance = &b * &dist.covariance * b.transpose();
    // Step 5: the isotropic prior, relative to the source size times the similarity's scale.
    let grid = linspace(model.time_range.0, model.time_range.1, task.samples);
    let source_trajectory = gmr.predict(&grid);
    let scale = (sim.g[0][0] * sim.g[0][0] + sim.g[1][0] * sim.g[1][0]).sqrt();
    let size = (scale * super::super::metrics::bounding_diagonal(&source_trajectory.mean)).max(f64::MIN_POSITIVE);
    let sigma_p = params.prior * size;
    for i in 0..d * n {
        prior_covariance[(i, i)] += sigma_p * sigma_p;
    }
    // Step 6: exact conditioning.
    let h = observation_matrix(&dist.basis, d, &via_times);
    let y = DVector::from_iterator(via_times.len() * d, target_via.iter().flat_map(|q| q[..d].to_vec()));
    let noise = (params.observation_noise * size).powi(2);
    let weights = condition(&prior_mean, &prior_covariance, &h, &y, noise)?;
    // Re-timing (src/transfer/retime.rs): the conditioned trajectory read at w⁻¹(τ), exact.
    let mean_at = |t: f64| DVector::from_iterator(d, positions(&dist.basis, d, &weights, &[t]).iter().copied());
    let out = readout(model, task, &via_times, &mean_at)?;
    let trajectory = positions(&dist.basis, d, &weights, &out.read_at);
    let plain = if out.read_at == grid { trajectory.clone() } else { positions(&dist.basis, d, &weights, &grid) };
    let at = |ts: &[f64]| positions(&dist.basis, d, &weights, ts);
    let metrics = trajectory_metrics(&source_trajectory.mean, &plain, &out.times, &trajectory, &via_times, &target_via, &at);
    if !trajectory.iter().all(|v| v.is_finite()) {
        return Err(TransferError::InvalidTarget("a non-finite value in the ProMP trajectory".into()));
    }
    Ok(PrompResult {
        via_times: out.via_times,
        source_via_times: via_times,
        source_trajectory,
        times: out.times,
        trajectory,
        metrics,
        parameters: PrompWeights { prior_mean, prior_covariance, weights },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_basis_sums_to_one() {
        let b = Basis::new(20, (0.0, 3.0));
        let mut phi = vec![0.0; 20];
        for t in [0.0, 0.1, 1.234, 3.0, 5.0] {
            b.eval_into(t, &mut phi);
            assert!((phi.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        }
    }
}
