//! Exact via-points: a least-change refinement of the target components after any method's
//! transfer (beyond the paper; the mathematics is in `docs/exact-transfer.md`).
//!
//! At fixed priors and time marginals the activations β_k(t) are fixed, and the GMR mean
//!
//! ```text
//! m(t) = Σ_k β_k(t) (μ_x,k + b_k (t − μ_t,k)),      b_k = Σ_xt,k / Σ_tt,k      (Eq. 15 of the paper)
//! ```
//!
//! is linear in the spatial means μ_x,k and the slopes b_k. The refinement shifts them by
//! δ_k and ε_k (per axis, independently); with z = (δ_k, σ_t,k ε_k) (σ_t,k ε_k is the slope
//! shift's displacement one time standard deviation away from μ_t,k, so every entry is a
//! length), component k's prediction moves by d_k(t) = u_k(t)ᵀ z, u_k = e_k + τ_k(t) e_{K+k}.
//! Among the shifts with m(t_j) = p^tar_j at every real via-point j it takes the one with the
//! least plain norm plus added spread (the GMR covariance's between-component term grows with
//! Σ_k β_k (d_k − d̄)², d̄ = Σ_k β_k d_k; docs/exact-transfer.md):
//!
//! ```text
//! min zᵀ (I + (μ/n) Q) z   s.t.   C z = r
//! C_j,k = β_k(t_j),   C_j,K+k = β_k(t_j) τ_jk,   τ_jk = (t_j − μ_t,k) / σ_t,k       (M × 2K)
//! r_j   = p^tar_j − m(t_j)                                                          (per axis)
//! Q     = Σ_i Σ_k w_k β_k(t_i) (u_k − a)(u_k − a)ᵀ,   a = Σ_k β_k u_k   (n = SPREAD_SAMPLES t_i)
//! w_k   = max(1, 1 / (K · mean_i β_k(t_i)))          (a component below the even share 1/K
//!                                                      counts as if it had that share)
//! W = I + (μ/n) Q,   y = (C W⁻¹ Cᵀ)⁻¹ r,   z = W⁻¹ Cᵀ y                     (μ = SPREAD_WEIGHT)
//! ```
//!
//! W (2K × 2K, SPD since Q is a sum of squares) depends on the priors, so it is built and
//! factored on every update from activations cached on the spread grid. With μ = 0 this is
//! the plain minimum-norm shift y = (C Cᵀ)⁻¹ r, z = Cᵀ y.
//!
//! C W⁻¹ Cᵀ is factored by Cholesky once per update (the same matrix serves every axis), with a
//! ridge of [`RIDGE`] × its largest diagonal entry, followed by up to [`POLISH_STEPS`] steps of
//! iterative refinement against the unregularised matrix, so the residual is ≈ 1e-15 of the
//! size whenever C has full row rank. A slope shift is a time-shear of the component,
//! Σ'_xt = Σ_xt + ε Σ_tt, Σ'_xx = Σ_xx + ε Σ_txᵀ + Σ_xt εᵀ + ε εᵀ Σ_tt, which keeps the
//! conditional covariance Σ_xx − Σ_xt Σ_tt⁻¹ Σ_tx, so every covariance stays positive definite.
//! Pseudo via-points are not constraints. The solve's buffers (C, C Cᵀ, its factor: M × 2K and
//! M × M) are made per call, so a prepared transfer keeps only the fixed part.

use super::map::{Vec3, MAX_D};

/// Ridge of the Gram matrix C W⁻¹ Cᵀ, relative to its largest diagonal entry.
pub const RIDGE: f64 = 1e-12;
/// Most iterative-refinement steps after the regularised solve; they stop earlier once the
/// residual of C Cᵀ y = r (the linearised via-point error) is at most [`POLISH_TOLERANCE`] of
/// the largest target coordinate |p^tar_j| on that axis. Each step shrinks the error by about
/// ridge / (ridge + λ) per eigenvalue λ of C Cᵀ, so a Gram matrix as ill-conditioned as the
/// ridge needs tens of steps. 3D-pick-box with an inserted via-point under `mkt` (a transfer
/// with a jerk ratio of 172): three steps left a via error of 1.2e-4 of the size, this rule
/// leaves 1.2e-6 (the shifts are so large that their rounding, not the linear residual, is
/// what remains; `mkt eval`).
pub const POLISH_STEPS: usize = 30;
/// Relative residual below which the polish stops.
pub const POLISH_TOLERANCE: f64 = 1e-14;
/// Weight μ of the added spread (averaged over the spread samples) against the plain norm
/// (module docs): both are squared lengths, so 1 is the scale-free choice. Measured on the
/// conditioning test's long run (docs/continuity.md, "Conditioning").
pub const SPREAD_WEIGHT: f64 = 1.0;
/// Samples of the output time range over which the added spread is averaged (50 and 100 gave
/// the same conditioning figures; 50 halves the cost of building W on every update).
pub const SPREAD_SAMPLES: usize = 50;

/// The refinement's fixed inputs for one (model, via times); its work buffers, W included, are
/// made per solve, so a prepared transfer keeps only these (issue 25).
#[derive(Debug, Clone)]
pub struct ExactRefinement {
    m: usize,
    k: usize,
    /// s_k = σ²_t,k.
    var_t: Vec<f64>,
    /// σ_t,k.
    sigma_t: Vec<f64>,
    /// μ_t,k.
    mu_t: Vec<f64>,
    /// t_j.
    via_times: Vec<f64>,
    /// The output time range over which the added spread is measured.
    span: (f64, f64),
    /// Shifts δ_k of the spatial means.
    pub shift: Vec<Vec3>,
    /// Shifts ε_k of the slopes (position per unit time).
    pub slope_shift: Vec<Vec3>,
}

impl ExactRefinement {
    /// Prepares the refinement for via-points at `via_times` and components with time means
    /// `mu_t` and time variances `var_t`, the added spread measured over `span` (the output
    /// time range, sampled at [`SPREAD_SAMPLES`] points).
    pub fn new(via_times: &[f64], span: (f64, f64), mu_t: &[f64], var_t: &[f64]) -> Self {
        let (m, k) = (via_times.len(), mu_t.len());
        Self {
            m,
            k,
            var_t: var_t.to_vec(),
            sigma_t: var_t.iter().map(|v| v.sqrt()).collect(),
            mu_t: mu_t.to_vec(),
            via_times: via_times.to_vec(),
            span,
            shift: vec![[0.0; MAX_D]; k],
            slope_shift: vec![[0.0; MAX_D]; k],
        }
    }

    /// Computes [`Self::shift`] and [`Self::slope_shift`] so that the GMR mean of components
    /// with priors `priors`, spatial means `mu` and slopes `slope` (D axes) passes through
    /// `targets` at the via times, with the least norm plus added spread (module docs).
    /// Returns `false` (and zero shifts) if W or C W⁻¹ Cᵀ cannot be factored.
    pub fn solve(&mut self, d: usize, priors: &[f64], mu: &[Vec3], slope: &[Vec3], targets: &[Vec3]) -> bool {
        let (m, k) = (self.m, self.k);
        let k2 = 2 * k;
        for c in 0..k {
            self.shift[c] = [0.0; MAX_D];
            self.slope_shift[c] = [0.0; MAX_D];
        }
        // The buffers of this solve (made per call: a prepared transfer keeps only the fixed part).
        let mut design = vec![0.0; m * k2];
        for (j, &t) in self.via_times.iter().enumerate() {
            design_row(t, priors, &self.mu_t, &self.var_t, &mut design[j * k2..(j + 1) * k2]);
        }
        let Some(weight) = self.spread_weight(priors) else { return false };
        // W⁻¹ Cᵀ (2K × M, column j = W⁻¹ C_jᵀ), then the Gram matrix C W⁻¹ Cᵀ (symmetric, M × M).
        let mut w_ct = vec![0.0; k2 * m];
        let mut row = vec![0.0; k2];
        for j in 0..m {
            row.copy_from_slice(&design[j * k2..(j + 1) * k2]);
            cholesky_solve(&weight, k2, &mut row);
            for i in 0..k2 {
                w_ct[i * m + j] = row[i];
            }
        }
        let (mut gram, mut factor) = (vec![0.0; m * m], vec![0.0; m * m]);
        let (mut rhs, mut y, mut dy) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut top = 0.0f64;
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = (0..k2).map(|q| design[i * k2 + q] * w_ct[q * m + j]).sum();
                gram[i * m + j] = v;
                gram[j * m + i] = v;
            }
            top = top.max(gram[i * m + i]);
        }
        factor.copy_from_slice(&gram);
        for i in 0..m {
            factor[i * m + i] += RIDGE * top;
        }
        if !cholesky_in_place(&mut factor, m) {
            return false;
        }
        for axis in 0..d {
            // (C W⁻¹ Cᵀ) y = r.
            for j in 0..m {
                let t = self.via_times[j];
                let mean: f64 = (0..k).map(|c| design[j * k2 + c] * (mu[c][axis] + slope[c][axis] * (t - self.mu_t[c]))).sum();
                rhs[j] = targets[j][axis] - mean;
            }
            y.copy_from_slice(&rhs);
            cholesky_solve(&factor, m, &mut y);
            let scale = targets[..m].iter().fold(0.0f64, |a, q| a.max(q[axis].abs()));
            for _ in 0..POLISH_STEPS {
                let mut residual = 0.0f64;
                for i in 0..m {
                    let gy: f64 = (0..m).map(|j| gram[i * m + j] * y[j]).sum();
                    dy[i] = rhs[i] - gy;
                    residual = residual.max(dy[i].abs());
                }
                if residual <= POLISH_TOLERANCE * scale {
                    break;
                }
                cholesky_solve(&factor, m, &mut dy);
                for i in 0..m {
                    y[i] += dy[i];
                }
            }
            // z = W⁻¹ Cᵀ y.
            for c in 0..k {
                let (mut dm, mut ds) = (0.0, 0.0);
                for j in 0..m {
                    dm += w_ct[c * m + j] * y[j];
                    ds += w_ct[(k + c) * m + j] * y[j];
                }
                self.shift[c][axis] = dm;
                self.slope_shift[c][axis] = ds / self.sigma_t[c];
            }
        }
        true
    }

    /// The Cholesky factor of W = I + (μ/n) Q at `priors` over the n spread samples of
    /// [`Self::span`] (module docs), row-major `2K × 2K`; `None` if W is not positive definite
    /// (a NaN input).
    fn spread_weight(&self, priors: &[f64]) -> Option<Vec<f64>> {
        let (k, n) = (self.k, SPREAD_SAMPLES);
        let k2 = 2 * k;
        let grid = (0..n).map(|i| self.span.0 + (self.span.1 - self.span.0) * i as f64 / (n - 1) as f64);
        let (mut rows, mut tau) = (vec![0.0; n * k2], vec![0.0; n * k]);
        for (i, t) in grid.enumerate() {
            design_row(t, priors, &self.mu_t, &self.var_t, &mut rows[i * k2..(i + 1) * k2]);
            for c in 0..k {
                tau[i * k + c] = (t - self.mu_t[c]) / self.sigma_t[c];
            }
        }
        let (mut mass, mut pull, mut weight) = (vec![0.0; k], vec![0.0; k2], vec![0.0; k2 * k2]);
        spread_matrix(k, &rows, &tau, &mut mass, &mut pull, &mut weight);
        let mu = SPREAD_WEIGHT / n as f64;
        for a in 0..k2 {
            for b in 0..k2 {
                weight[a * k2 + b] *= mu;
            }
            weight[a * k2 + a] += 1.0;
        }
        cholesky_in_place(&mut weight, k2).then_some(weight)
    }

    /// max_k ‖δ_k‖ (the largest mean shift).
    pub fn max_shift(&self, d: usize) -> f64 {
        max_shift(d, &self.shift)
    }

    /// max_k σ_t,k ‖ε_k‖ (the largest slope shift, as a displacement one time σ away).
    pub fn max_slope_shift(&self, d: usize) -> f64 {
        max_slope_shift(d, &self.slope_shift, &self.sigma_t)
    }
}

/// max_k ‖δ_k‖ over the first `d` axes.
pub(super) fn max_shift(d: usize, shift: &[Vec3]) -> f64 {
    shift.iter().map(|s| s[..d].iter().map(|v| v * v).sum::<f64>().sqrt()).fold(0.0, f64::max)
}

/// max_k σ_t,k ‖ε_k‖ over the first `d` axes.
pub(super) fn max_slope_shift(d: usize, slope_shift: &[Vec3], sigma_t: &[f64]) -> f64 {
    slope_shift.iter().zip(sigma_t).map(|(s, sd)| sd * s[..d].iter().map(|v| v * v).sum::<f64>().sqrt()).fold(0.0, f64::max)
}

/// The added-spread matrix Q = Σ_i Σ_k w_k β_k (u_k − a)(u_k − a)ᵀ over n samples, into the
/// row-major `2K × 2K` `q` (module docs): `rows` holds each sample's (β_k, β_k τ_k) = a
/// (`n × 2K`), `tau` its τ_k (`n × K`); w_k = max(1, n / (K max(Σ_i β_k(t_i), 1))) goes into
/// `weights` (length K), and `pull` (length 2K) is a buffer. zᵀ Q z = Σ_i Σ_k w_k β_k (d_k − d̄)²
/// is the spread the shifts d_k add about their GMR mean d̄; a component with less than the
/// even share 1/K of the activation counts as if it had that share.
pub(super) fn spread_matrix(k: usize, rows: &[f64], tau: &[f64], weights: &mut [f64], pull: &mut [f64], q: &mut [f64]) {
    let k2 = 2 * k;
    let n = rows.len() / k2;
    weights.iter_mut().for_each(|w| *w = 0.0);
    for row in rows.chunks_exact(k2) {
        for c in 0..k {
            weights[c] += row[c];
        }
    }
    weights.iter_mut().for_each(|w| *w = (n as f64 / (k as f64 * w.max(1.0))).max(1.0));
    q.iter_mut().for_each(|v| *v = 0.0);
    for (row, tau) in rows.chunks_exact(k2).zip(tau.chunks_exact(k)) {
        let mut total = 0.0;
        for c in 0..k {
            pull[c] = weights[c] * row[c];
            pull[k + c] = weights[c] * row[k + c];
            total += pull[c];
        }
        // Σ_k w_k β_k u_k u_kᵀ (u_k has two entries) − s aᵀ − a sᵀ + (Σ_k w_k β_k) a aᵀ,
        // s = Σ_k w_k β_k u_k = pull; lower triangle.
        for c in 0..k {
            q[c * k2 + c] += pull[c];
            q[(k + c) * k2 + c] += pull[k + c];
            q[(k + c) * k2 + k + c] += pull[k + c] * tau[c];
        }
        for a in 0..k2 {
            for b in 0..=a {
                q[a * k2 + b] += total * row[a] * row[b] - pull[a] * row[b] - row[a] * pull[b];
            }
        }
    }
    for a in 0..k2 {
        for b in 0..a {
            q[b * k2 + a] = q[a * k2 + b];
        }
    }
}

/// N(t; μ_t,k, σ²_t,k) / max_c N(t; μ_t,c, σ²_t,c) for every component, into `row` (scaled in
/// log space, so never all 0).
pub(super) fn scaled_activations(t: f64, mu_t: &[f64], var_t: &[f64], row: &mut [f64]) {
    for c in 0..mu_t.len() {
        row[c] = -0.5 * var_t[c].ln() - 0.5 * (t - mu_t[c]).powi(2) / var_t[c];
    }
    let mx = row[..mu_t.len()].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    row[..mu_t.len()].iter_mut().for_each(|v| *v = (*v - mx).exp());
}

/// The row (β_k(t), β_k(t) τ_k) of C (the GMR mean's linear model, module docs) at time `t`,
/// for components (μ_t, σ²_t) with `priors`, into `row` (length 2K).
pub(super) fn design_row(t: f64, priors: &[f64], mu_t: &[f64], var_t: &[f64], row: &mut [f64]) {
    let k = mu_t.len();
    scaled_activations(t, mu_t, var_t, &mut row[..k]);
    for c in 0..k {
        row[k + c] = (t - mu_t[c]) / var_t[c].sqrt();
    }
    weight_by_priors(priors, row);
}

/// Turns a row (scaled activations N_k, τ_k) into (β_k, β_k τ_k), β_k = π_k N_k / Σ_j π_j N_j,
/// in place.
fn weight_by_priors(priors: &[f64], row: &mut [f64]) {
    let k = priors.len();
    let sum: f64 = (0..k).map(|c| priors[c] * row[c]).sum();
    for c in 0..k {
        let beta = priors[c] * row[c] / sum;
        row[c] = beta;
        row[k + c] *= beta;
    }
}

/// The refinement applied to a whole mixture: `gmm` shifted (means and time-shears as in
/// [`ExactRefinement::solve`]) so that its GMR mean passes through `targets` (one row of D
/// values per via-point) at `via_times`. Used after a step that changes a finished target model,
/// such as re-timing ([`super::retime`]). Returns the refined mixture and the refinement, or
/// `None` where C Cᵀ cannot be factored.
pub fn refine_gmm(
    gmm: &crate::gmm::Gmm,
    span: (f64, f64),
    via_times: &[f64],
    targets: &[Vec<f64>],
) -> Option<(crate::gmm::Gmm, ExactRefinement)> {
    let d = gmm.spatial_dim();
    if d > MAX_D {
        return None;
    }
    let covs = gmm.covariances();
    let mu_t: Vec<f64> = gmm.means().iter().map(|m| m[0]).collect();
    let var_t: Vec<f64> = covs.iter().map(|c| c[(0, 0)]).collect();
    let mut mu = vec![[0.0; MAX_D]; mu_t.len()];
    let mut slope = vec![[0.0; MAX_D]; mu_t.len()];
    for (k, (m, c)) in gmm.means().iter().zip(covs).enumerate() {
        for a in 0..d {
            mu[k][a] = m[1 + a];
            slope[k][a] = c[(1 + a, 0)] / c[(0, 0)];
        }
    }
    let mut tar = vec![[0.0; MAX_D]; targets.len()];
    for (row, p) in tar.iter_mut().zip(targets) {
        row[..d].copy_from_slice(&p[..d]);
    }
    let mut refinement = ExactRefinement::new(via_times, span, &mu_t, &var_t);
    if !refinement.solve(d, gmm.priors(), &mu, &slope, &tar) {
        return None;
    }
    let mut means = gmm.means().to_vec();
    let mut covariances = covs.to_vec();
    for k in 0..means.len() {
        let (delta, eps) = (refinement.shift[k], refinement.slope_shift[k]);
        let c = &mut covariances[k];
        let stt = c[(0, 0)];
        let sxt: Vec<f64> = (0..d).map(|a| c[(1 + a, 0)]).collect();
        for a in 0..d {
            means[k][1 + a] += delta[a];
        }
        // Σ'_xx = Σ_xx + ε Σ_txᵀ + Σ_xt εᵀ + ε εᵀ Σ_tt, Σ'_xt = Σ_xt + ε Σ_tt (a time-shear).
        for a in 0..d {
            for b in 0..d {
                c[(1 + a, 1 + b)] += eps[a] * sxt[b] + sxt[a] * eps[b] + eps[a] * eps[b] * stt;
            }
        }
        for a in 0..d {
            c[(1 + a, 0)] = sxt[a] + eps[a] * stt;
            c[(0, 1 + a)] = c[(1 + a, 0)];
        }
    }
    let refined = crate::gmm::Gmm::new(gmm.priors().to_vec(), means, covariances).ok()?;
    Some((refined, refinement))
}

/// Lower Cholesky factor of the row-major `n × n` SPD matrix `a`, in place (upper part left
/// as is). `false` if a pivot is not positive.
pub(super) fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut s = a[j * n + j];
        for p in 0..j {
            s -= a[j * n + p] * a[j * n + p];
        }
        if s.is_nan() || s <= 0.0 || !s.is_finite() {
            return false;
        }
        let l = s.sqrt();
        a[j * n + j] = l;
        for i in j + 1..n {
            let mut v = a[i * n + j];
            for p in 0..j {
                v -= a[i * n + p] * a[j * n + p];
            }
            a[i * n + j] = v / l;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place with the factor of [`cholesky_in_place`].
pub(super) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut v = b[i];
        for p in 0..i {
            v -= l[i * n + p] * b[p];
        }
        b[i] = v / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for p in i + 1..n {
            v -= l[p * n + i] * b[p];
        }
        b[i] = v / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn cholesky_solves_a_small_spd_system() {
        let a = [4.0, 2.0, 0.4, 2.0, 3.0, 0.5, 0.4, 0.5, 2.0];
        let mut l = a;
        assert!(cholesky_in_place(&mut l, 3));
        let mut x = [1.0, 2.0, 3.0];
        cholesky_solve(&l, 3, &mut x);
        for i in 0..3 {
            let ax: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!((ax - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
        }
    }

    /// The shifts against a direct solve of the KKT system [W Cᵀ; C 0] [z; ν] = [0; r] of
    /// min zᵀ W z s.t. C z = r, with W = I + (μ/n) Q and Q, C built here from the definitions
    /// in the module docs.
    #[test]
    fn the_shifts_solve_the_spread_weighted_least_change_problem() {
        use nalgebra::{DMatrix, DVector};
        let (mu_t, var_t, priors) = ([1.0, 3.5, 6.0, 9.0], [1.5, 2.0, 0.6, 1.8], [0.3, 0.35, 0.05, 0.3]);
        let times = [0.0, 3.0, 6.5, 10.0];
        let mu = [[0.0, 1.0, 0.0], [1.0, 0.5, 0.0], [0.5, -0.2, 0.0], [2.0, 0.0, 0.0]];
        let slope = [[0.1, 0.0, 0.0], [-0.2, 0.3, 0.0], [0.4, 0.1, 0.0], [0.0, -0.1, 0.0]];
        let targets = [[0.2, 1.1, 0.0], [1.5, 0.2, 0.0], [0.0, 0.4, 0.0], [0.9, -0.3, 0.0]];
        let mut r = ExactRefinement::new(&times, (0.0, 10.0), &mu_t, &var_t);
        assert!(r.solve(2, &priors, &mu, &slope, &targets));
        let k = 4;
        let row = |t: f64| {
            let act: Vec<f64> = (0..k).map(|c| priors[c] * (-(t - mu_t[c]).powi(2) / (2.0 * var_t[c])).exp() / var_t[c].sqrt()).collect();
            let sum: f64 = act.iter().sum();
            (0..2 * k)
                .map(|j| if j < k { act[j] / sum } else { act[j - k] / sum * (t - mu_t[j - k]) / var_t[j - k].sqrt() })
                .collect::<Vec<f64>>()
        };
        let n = SPREAD_SAMPLES;
        let grid: Vec<f64> = (0..n).map(|i| 10.0 * i as f64 / (n - 1) as f64).collect();
        let weights: Vec<f64> =
            (0..k).map(|c| (n as f64 / (k as f64 * grid.iter().map(|&t| row(t)[c]).sum::<f64>().max(1.0))).max(1.0)).collect();
        assert!(weights[2] > 1.0, "the small component is weighted up");
        let mut q = DMatrix::zeros(2 * k, 2 * k);
        for &t in &grid {
            let a = DVector::from_vec(row(t));
            for c in 0..k {
                let mut u = DVector::zeros(2 * k);
                u[c] = 1.0;
                u[k + c] = (t - mu_t[c]) / var_t[c].sqrt();
                let dev = &u - &a;
                q += &dev * dev.transpose() * (weights[c] * a[c]);
            }
        }
        let w = DMatrix::identity(2 * k, 2 * k) + q * (SPREAD_WEIGHT / n as f64);
        let cm = DMatrix::from_fn(4, 2 * k, |j, i| row(times[j])[i]);
        for axis in 0..2 {
            let mut kkt = DMatrix::zeros(2 * k + 4, 2 * k + 4);
            kkt.view_mut((0, 0), (2 * k, 2 * k)).copy_from(&w);
            kkt.view_mut((0, 2 * k), (2 * k, 4)).copy_from(&cm.transpose());
            kkt.view_mut((2 * k, 0), (4, 2 * k)).copy_from(&cm);
            let mut rhs = DVector::zeros(2 * k + 4);
            for j in 0..4 {
                let b = row(times[j]);
                let mean: f64 = (0..k).map(|c| b[c] * (mu[c][axis] + slope[c][axis] * (times[j] - mu_t[c]))).sum();
                rhs[2 * k + j] = targets[j][axis] - mean;
            }
            let z = kkt.lu().solve(&rhs).unwrap();
            for c in 0..k {
                assert!((r.shift[c][axis] - z[c]).abs() < 1e-9, "axis {axis}, δ_{c}: {} vs {}", r.shift[c][axis], z[c]);
                let eps = z[k + c] / var_t[c].sqrt();
                assert!((r.slope_shift[c][axis] - eps).abs() < 1e-9, "axis {axis}, ε_{c}: {} vs {eps}", r.slope_shift[c][axis]);
            }
        }
    }

    #[test]
    fn the_shifted_mixture_passes_through_the_targets() {
        // Three components along t, 1D positions; four via-points.
        let (mu_t, var_t) = ([0.0, 5.0, 10.0], [4.0, 4.0, 4.0]);
        let times = [0.0, 3.0, 7.0, 10.0];
        let mut r = ExactRefinement::new(&times, (0.0, 10.0), &mu_t, &var_t);
        let priors = [0.3, 0.4, 0.3];
        let mu = [[0.0; 3], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]];
        let slope = [[0.1, 0.0, 0.0]; 3];
        let targets = [[0.2, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0, 0.0, 0.0], [0.9, 0.0, 0.0]];
        assert!(r.solve(1, &priors, &mu, &slope, &targets));
        for (j, &t) in times.iter().enumerate() {
            let a: Vec<f64> = (0..3).map(|c| priors[c] * (-(t - mu_t[c]).powi(2) / 8.0).exp()).collect();
            let s: f64 = a.iter().sum();
            let m: f64 = (0..3).map(|c| a[c] / s * (mu[c][0] + r.shift[c][0] + (slope[c][0] + r.slope_shift[c][0]) * (t - mu_t[c]))).sum();
            assert!((m - targets[j][0]).abs() < 1e-12, "via {j}: {m} vs {}", targets[j][0]);
        }
    }
}
