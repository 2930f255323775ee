//! Small numerical helpers shared by EM, GMR and transfer.
//!
//! - `log_sum_exp`: ln Σ exp(a_i) = m + ln Σ exp(a_i − m), m = max a_i, so that responsibilities
//!   far from every component neither underflow to 0/0 nor overflow.
//! - Cholesky factors instead of inverses: a Gaussian log-density needs ln det Σ = 2 Σ ln L_ii
//!   and the Mahalanobis term ‖L⁻¹(x − μ)‖², one triangular solve.
//! - `exp_inline` (defined in the kernels crate `mkt_gmm_kernels`, re-exported here): e^x by
//!   Cody–Waite range reduction x = n ln 2 + r, |r| ≤ ln 2 / 2, and the degree-13 Taylor
//!   polynomial of e^r (truncation below 5e-18; Estrin's scheme), scaled by 2^n built from the
//!   exponent bits. Branch-free and inlined, so the loops over components that call it
//!   vectorise, unlike calls into libm. Maximum relative error against `f64::exp`: below
//!   [`EXP_MAX_RELATIVE_ERROR`] on [−708, 709] (tested on a dense grid); below −708 it returns
//!   0 (the true value is below 3.3e-308), above 709 it returns e^709.
//! - `argsort_by_key`: the one sort of the crate's core (indices by an f64 key, stable), so that
//!   the WASM module carries one copy of the standard sort instead of one per call site.

use nalgebra::{DMatrix, DVector};

/// Largest joint dimension 1 + D (D ≤ 3): fixed-size scratch arrays over ξ = [t; x] use it.
pub const MAX_JOINT_DIM: usize = 4;

/// ln 2π.
pub const LN_2PI: f64 = 1.837_877_066_409_345_5;

pub use mkt_gmm_kernels::{exp_inline, EXP_MAX_RELATIVE_ERROR};

/// ln Σ exp(a_i), stable for any finite inputs; `-inf` for an empty slice.
pub fn log_sum_exp(a: &[f64]) -> f64 {
    let m = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return m;
    }
    m + a.iter().map(|&v| (v - m).exp()).sum::<f64>().ln()
}

/// Lower Cholesky factor of a symmetric matrix, or `None` if it is not positive definite
/// (or holds a non-finite value, or its factor would: entries near `f64::MAX` overflow).
pub fn cholesky_lower(sigma: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if sigma.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let l = nalgebra::Cholesky::new(sigma.clone())?.unpack();
    let usable = l.iter().all(|v| v.is_finite()) && (0..l.nrows()).all(|i| l[(i, i)] > 0.0);
    usable.then_some(l)
}

/// `true` when `sigma` is square, symmetric to a relative `1e-9` and positive definite.
pub fn is_symmetric_positive_definite(sigma: &DMatrix<f64>) -> bool {
    if !sigma.is_square() {
        return false;
    }
    let scale = sigma.amax().max(f64::MIN_POSITIVE);
    let n = sigma.nrows();
    for i in 0..n {
        for j in 0..i {
            if (sigma[(i, j)] - sigma[(j, i)]).abs() > 1e-9 * scale {
                return false;
            }
        }
    }
    cholesky_lower(sigma).is_some()
}

/// Makes a matrix exactly symmetric: (Σ + Σᵀ)/2.
pub fn symmetrize(sigma: &mut DMatrix<f64>) {
    let n = sigma.nrows();
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (sigma[(i, j)] + sigma[(j, i)]);
            sigma[(i, j)] = v;
            sigma[(j, i)] = v;
        }
    }
}

/// The indices `0..n` ordered by ascending `key(i)` (compared by [`f64::total_cmp`]); stable:
/// equal keys keep index order, as `slice::sort_by` would.
pub fn argsort_by_key(n: usize, key: impl Fn(usize) -> f64) -> Vec<usize> {
    let mut keyed: Vec<(f64, usize)> = (0..n).map(|i| (key(i), i)).collect();
    sort_keyed(&mut keyed);
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Sorts (key, index) pairs by key, then index (distinct indices: the unstable sort gives the
/// stable order). Not generic and not inlined, so it is compiled once.
#[inline(never)]
fn sort_keyed(keyed: &mut [(f64, usize)]) {
    keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
}

/// A Gaussian in factored form, ready for many log-density evaluations.
#[derive(Debug, Clone)]
pub struct FactoredGaussian {
    mean: DVector<f64>,
    /// Lower Cholesky factor, row-major, `dim × dim`.
    chol: Vec<f64>,
    /// −½ (dim ln 2π + ln det Σ).
    log_norm: f64,
}

impl FactoredGaussian {
    /// Factors N(μ, Σ); `None` when Σ is not positive definite.
    pub fn new(mean: &DVector<f64>, sigma: &DMatrix<f64>) -> Option<Self> {
        let l = cholesky_lower(sigma)?;
        let dim = mean.len();
        let mut chol = vec![0.0; dim * dim];
        let mut log_det = 0.0;
        for i in 0..dim {
            log_det += 2.0 * l[(i, i)].ln();
            for j in 0..=i {
                chol[i * dim + j] = l[(i, j)];
            }
        }
        Some(Self { mean: mean.clone(), chol, log_norm: -0.5 * (dim as f64 * LN_2PI + log_det) })
    }

    /// The row-major lower Cholesky factor (`dim × dim`) and −½ (dim ln 2π + ln det Σ).
    pub fn parts(&self) -> (&[f64], f64) {
        (&self.chol, self.log_norm)
    }

    /// ln N(x; μ, Σ) for a point given as a slice of length `dim`.
    #[inline]
    pub fn log_pdf(&self, x: &[f64]) -> f64 {
        let dim = self.mean.len();
        // Forward substitution L z = x − μ; the Mahalanobis distance is ‖z‖².
        let mut z = [0.0f64; MAX_JOINT_DIM];
        let mut maha = 0.0;
        for i in 0..dim {
            let row = &self.chol[i * dim..i * dim + i + 1];
            let mut s = x[i] - self.mean[i];
            for j in 0..i {
                s -= row[j] * z[j];
            }
            z[i] = s / row[i];
            maha += z[i] * z[i];
        }
        self.log_norm - 0.5 * maha
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn log_sum_exp_is_stable_far_out() {
        assert_relative_eq!(log_sum_exp(&[-1000.0, -1000.0]), -1000.0 + 2f64.ln(), epsilon = 1e-12);
        assert_relative_eq!(log_sum_exp(&[1000.0, 0.0]), 1000.0, epsilon = 1e-12);
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
    }

    #[test]
    fn argsort_by_key_is_the_stable_sort_by_total_cmp() {
        // Keys with many ties, both zeros, infinities and a NaN; lengths on both sides of the
        // standard sort's small-slice threshold.
        let pool = [3.0, -1.0, 0.0, -0.0, 3.0, f64::INFINITY, -1.0, f64::NAN, 2.5, f64::NEG_INFINITY, 0.0];
        for n in [0, 1, 2, 7, 20, 21, 64, 300] {
            let keys: Vec<f64> = (0..n).map(|i| pool[(i * 7 + i / 3) % pool.len()]).collect();
            let mut expected: Vec<usize> = (0..n).collect();
            expected.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
            assert_eq!(argsort_by_key(n, |i| keys[i]), expected, "n = {n}");
        }
    }

    #[test]
    fn factored_log_pdf_matches_the_closed_form() {
        let sigma = DMatrix::from_row_slice(2, 2, &[2.0, 0.6, 0.6, 1.0]);
        let mean = DVector::from_vec(vec![1.0, -1.0]);
        let g = FactoredGaussian::new(&mean, &sigma).unwrap();
        let x = [0.3, 0.2];
        let d = DVector::from_row_slice(&x) - &mean;
        let inv = sigma.clone().try_inverse().unwrap();
        let expected = -0.5 * (2.0 * LN_2PI + sigma.determinant().ln() + (d.transpose() * inv * &d)[(0, 0)]);
        assert_relative_eq!(g.log_pdf(&x), expected, epsilon = 1e-12);
        assert!(FactoredGaussian::new(&mean, &DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])).is_none());
    }

    #[test]
    fn exp_inline_is_within_its_bound_of_libm_over_the_range_used() {
        // A dense grid over [−708, 709] (the E-step uses [−50, 0], GMR any x ≤ 0), plus the ends
        // and the points where the reduction switches n.
        let mut worst: f64 = 0.0;
        let steps = 2_000_000;
        let grid = (0..=steps).map(|i| -708.0 + 1417.0 * i as f64 / steps as f64);
        let special = [0.0, -0.0, 1e-300, -1e-300, 0.5 * std::f64::consts::LN_2, -0.5 * std::f64::consts::LN_2, -50.0, -708.0, 709.0];
        for x in grid.chain(special) {
            let (ours, libm) = (exp_inline(x), x.exp());
            worst = worst.max((ours - libm).abs() / libm);
        }
        assert!(worst <= EXP_MAX_RELATIVE_ERROR, "max relative error {worst:e}");
        assert_eq!(exp_inline(0.0), 1.0);
        assert_eq!(exp_inline(-709.0), 0.0);
        assert_eq!(exp_inline(f64::NEG_INFINITY), 0.0);
        assert!(exp_inline(f64::NAN).is_nan());
    }
}
