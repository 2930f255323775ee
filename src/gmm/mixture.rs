//! The mixture Θ = {π_k, μ_k, Σ_k} over ξ = [t; x] and the samples it is fitted to.

use nalgebra::{DMatrix, DVector};

use super::error::FitError;
use crate::linalg::{argsort_by_key, is_symmetric_positive_definite, log_sum_exp, FactoredGaussian, MAX_JOINT_DIM};

/// Row-major samples: `len × dim` values, column 0 is the time.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    dim: usize,
    data: Vec<f64>,
}

impl Samples {
    /// Wraps row-major data of `data.len() / dim` rows.
    ///
    /// # Errors
    /// [`FitError::InvalidParameter`] if `dim` is 0, over [`MAX_JOINT_DIM`], or does not
    /// divide the length, or if a value is not finite.
    pub fn new(dim: usize, data: Vec<f64>) -> Result<Self, FitError> {
        if dim == 0 || dim > MAX_JOINT_DIM || !data.len().is_multiple_of(dim) {
            return Err(FitError::InvalidParameter {
                name: "samples",
                reason: format!("{} values do not make rows of dimension {dim} (1 ≤ dim ≤ {})", data.len(), MAX_JOINT_DIM),
            });
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(FitError::InvalidParameter {
                name: "samples",
                reason: format!("value {} of sample {} is not finite", data[i], i / dim),
            });
        }
        Ok(Self { dim, data })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.len() / self.dim
    }

    /// `true` with no sample.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Joint dimension 1 + D.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Sample `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }

    /// All values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Iterator over the rows.
    pub fn rows(&self) -> std::slice::ChunksExact<'_, f64> {
        self.data.chunks_exact(self.dim)
    }

    /// Per-dimension mean and (population) variance.
    pub fn mean_and_variance(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.len().max(1) as f64;
        let mut mean = vec![0.0; self.dim];
        for r in self.rows() {
            for (m, v) in mean.iter_mut().zip(r) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; self.dim];
        for r in self.rows() {
            for d in 0..self.dim {
                var[d] += (r[d] - mean[d]).powi(2);
            }
        }
        var.iter_mut().for_each(|v| *v /= n);
        (mean, var)
    }
}

/// A Gaussian mixture over ξ = [t; x], components in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Gmm {
    priors: Vec<f64>,
    means: Vec<DVector<f64>>,
    covariances: Vec<DMatrix<f64>>,
}

/// Tolerance on Σ π_k = 1 when a mixture is checked.
pub const PRIOR_SUM_TOLERANCE: f64 = 1e-6;

impl Gmm {
    /// Builds a checked mixture and sorts it by time mean.
    ///
    /// # Errors
    /// [`FitError::InvalidMixture`] unless: K ≥ 1; all parts agree in count and dimension
    /// (2 ≤ dim ≤ [`MAX_JOINT_DIM`]); priors are finite, in (0, 1] and sum to 1 within
    /// [`PRIOR_SUM_TOLERANCE`]; means are finite; covariances are symmetric positive definite.
    pub fn new(priors: Vec<f64>, means: Vec<DVector<f64>>, covariances: Vec<DMatrix<f64>>) -> Result<Self, FitError> {
        let bad = |s: String| Err(FitError::InvalidMixture(s));
        let k = priors.len();
        if k == 0 {
            return Err(FitError::ZeroComponents);
        }
        if means.len() != k || covariances.len() != k {
            return bad(format!("{k} priors, {} means and {} covariances; give one of each per component", means.len(), covariances.len()));
        }
        let dim = means[0].len();
        if !(2..=MAX_JOINT_DIM).contains(&dim) {
            return bad(format!("means have {dim} entries; expected 1 + D = 3 or 4 ([t, x, y(, z)])"));
        }
        for (i, &p) in priors.iter().enumerate() {
            if !(p.is_finite() && p > 0.0 && p <= 1.0) {
                return bad(format!("prior {i} is {p}; priors must lie in (0, 1]"));
            }
        }
        let sum: f64 = priors.iter().sum();
        if (sum - 1.0).abs() > PRIOR_SUM_TOLERANCE {
            return bad(format!("priors sum to {sum}, not 1; normalise them"));
        }
        for i in 0..k {
            if means[i].len() != dim {
                return bad(format!("mean {i} has {} entries, mean 0 has {dim}", means[i].len()));
            }
            if means[i].iter().any(|v| !v.is_finite()) {
                return bad(format!("mean {i} holds a non-finite value"));
            }
            if covariances[i].shape() != (dim, dim) {
                return bad(format!("covariance {i} is {}×{}, expected {dim}×{dim}", covariances[i].nrows(), covariances[i].ncols()));
            }
            if !is_symmetric_positive_definite(&covariances[i]) {
                return bad(format!("covariance {i} is not symmetric positive definite"));
            }
        }
        let mut gmm = Self { priors, means, covariances };
        gmm.sort_by_time();
        Ok(gmm)
    }

    /// Builds a mixture without checks (the caller guarantees what [`Gmm::new`] checks).
    /// The components are still sorted by time mean.
    pub fn from_parts_unchecked(priors: Vec<f64>, means: Vec<DVector<f64>>, covariances: Vec<DMatrix<f64>>) -> Self {
        let mut gmm = Self { priors, means, covariances };
        gmm.sort_by_time();
        gmm
    }

    /// Number of components K.
    pub fn n_components(&self) -> usize {
        self.priors.len()
    }

    /// Joint dimension 1 + D.
    pub fn dim(&self) -> usize {
        self.means[0].len()
    }

    /// Spatial dimension D.
    pub fn spatial_dim(&self) -> usize {
        self.dim() - 1
    }

    /// Priors π_k.
    pub fn priors(&self) -> &[f64] {
        &self.priors
    }

    /// Means μ_k = [μ_t; μ_s].
    pub fn means(&self) -> &[DVector<f64>] {
        &self.means
    }

    /// Covariances Σ_k.
    pub fn covariances(&self) -> &[DMatrix<f64>] {
        &self.covariances
    }

    /// Replaces the priors (used by the Eq. 10 optimisation); they must stay a distribution.
    pub fn set_priors(&mut self, priors: Vec<f64>) {
        debug_assert_eq!(priors.len(), self.priors.len());
        self.priors = priors;
    }

    /// Mutable access to the means and covariances, for transfer. The caller keeps the
    /// time means in order and the covariances positive definite.
    pub fn parts_mut(&mut self) -> (&mut [f64], &mut [DVector<f64>], &mut [DMatrix<f64>]) {
        (&mut self.priors, &mut self.means, &mut self.covariances)
    }

    /// Time means μ_t,k.
    pub fn time_means(&self) -> Vec<f64> {
        self.means.iter().map(|m| m[0]).collect()
    }

    fn sort_by_time(&mut self) {
        let order = argsort_by_key(self.priors.len(), |i| self.means[i][0]);
        if order.iter().enumerate().all(|(i, &o)| i == o) {
            return;
        }
        self.priors = order.iter().map(|&i| self.priors[i]).collect();
        self.means = order.iter().map(|&i| self.means[i].clone()).collect();
        self.covariances = order.iter().map(|&i| self.covariances[i].clone()).collect();
    }

    /// Factored components, for many density evaluations.
    ///
    /// # Errors
    /// [`FitError::NotPositiveDefinite`] naming the first bad component.
    pub fn factored(&self) -> Result<Vec<FactoredGaussian>, FitError> {
        self.means
            .iter()
            .zip(&self.covariances)
            .enumerate()
            .map(|(k, (m, s))| FactoredGaussian::new(m, s).ok_or(FitError::NotPositiveDefinite { component: k, regularizer: 0.0 }))
            .collect()
    }

    /// Total log-likelihood Σ_n ln Σ_k π_k N(ξ_n; μ_k, Σ_k).
    ///
    /// # Errors
    /// As [`Gmm::factored`].
    pub fn log_likelihood(&self, samples: &Samples) -> Result<f64, FitError> {
        let f = self.factored()?;
        let log_priors: Vec<f64> = self.priors.iter().map(|p| p.ln()).collect();
        let mut buf = vec![0.0; f.len()];
        Ok(samples
            .rows()
            .map(|x| {
                for (k, g) in f.iter().enumerate() {
                    buf[k] = log_priors[k] + g.log_pdf(x);
                }
                log_sum_exp(&buf)
            })
            .sum())
    }

    /// Responsibilities r_nk = π_k N(ξ_n; μ_k, Σ_k) / Σ_j π_j N(ξ_n; μ_j, Σ_j), row-major `n × K`,
    /// computed in log space (the E-step of [`super::em`]).
    ///
    /// # Errors
    /// As [`Gmm::factored`].
    pub fn responsibilities(&self, samples: &Samples) -> Result<Vec<f64>, FitError> {
        let f = self.factored()?;
        let log_priors: Vec<f64> = self.priors.iter().map(|p| p.ln()).collect();
        let k = f.len();
        let mut resp = vec![0.0; samples.len() * k];
        for (x, r) in samples.rows().zip(resp.chunks_exact_mut(k)) {
            for (c, g) in f.iter().enumerate() {
                r[c] = log_priors[c] + g.log_pdf(x);
            }
            let norm = log_sum_exp(r);
            r.iter_mut().for_each(|v| *v = (*v - norm).exp());
        }
        Ok(resp)
    }

    /// Number of free parameters: (K−1) + K(1+D) + K(1+D)(2+D)/2 (ALGORITHM.md §2).
    pub fn n_parameters(&self) -> usize {
        let (k, d) = (self.n_components(), self.dim());
        (k - 1) + k * d + k * d * (d + 1) / 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn new_sorts_by_time_and_checks_parts() {
        let eye = DMatrix::identity(3, 3);
        let gmm = Gmm::new(
            vec![0.25, 0.75],
            vec![DVector::from_vec(vec![5.0, 0.0, 0.0]), DVector::from_vec(vec![1.0, 0.0, 0.0])],
            vec![eye.clone() * 2.0, eye.clone()],
        )
        .unwrap();
        assert_eq!(gmm.time_means(), vec![1.0, 5.0]);
        assert_eq!(gmm.priors(), &[0.75, 0.25]);
        assert_eq!(gmm.covariances()[1][(0, 0)], 2.0);
        let not_pd = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert!(Gmm::new(vec![1.0], vec![DVector::zeros(3)], vec![not_pd]).is_err());
        assert!(Gmm::new(vec![0.5], vec![DVector::zeros(3)], vec![eye]).is_err());
    }
}
