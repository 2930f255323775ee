//! Gaussian mixture regression: the reproduction ξ̂(t) of a GMM (paper §3, "execution";
//! ALGORITHM.md §3).
//!
//! For input time t, with s_k = Σ_tt,k:
//!
//! ```text
//! β_k(t) = π_k N(t; μ_t,k, s_k) / Σ_j π_j N(t; μ_t,j, s_j)          (responsibility)
//! m_k(t) = μ_s,k + Σ_st,k (t − μ_t,k) / s_k                          (conditional mean)
//! ξ̂(t)   = Σ_k β_k(t) m_k(t)
//! Σ̂(t)   = Σ_k β_k(t) (Σ_ss,k − Σ_st,k Σ_ts,k / s_k + m_k m_kᵀ) − ξ̂ ξ̂ᵀ
//! ```
//!
//! β is computed in log space (log-sum-exp): far from every component the plain form
//! underflows to 0/0. [`Gmr`] precomputes everything that does not depend on t, so one query
//! costs O(K D²) with no allocation. β and ξ̂ are evaluated by [`mkt_gmm_kernels::gmr`] (built at
//! opt-level 3 in every build), whose exponentials are [`crate::linalg::exp_inline`] (within
//! 1e-15 relative of libm's; inlined, so the loop over components vectorises).

use nalgebra::{DMatrix, DVector};

use crate::gmm::Gmm;
use mkt_gmm_kernels::gmr::TimeConditionals;

use crate::linalg::LN_2PI;

/// One component conditioned on time.
#[derive(Debug, Clone, PartialEq)]
struct Conditional {
    mu_t: f64,
    /// 1 / s_k.
    inv_s: f64,
    /// ln π_k − ½ ln(2π s_k).
    log_weight: f64,
    mu_s: DVector<f64>,
    /// Σ_st,k / s_k.
    slope: DVector<f64>,
    /// Σ_ss,k − Σ_st,k Σ_ts,k / s_k.
    covariance: DMatrix<f64>,
}

/// A GMM prepared for regression of position on time.
#[derive(Debug, Clone, PartialEq)]
pub struct Gmr {
    parts: Vec<Conditional>,
    spatial_dim: usize,
    /// The per-query fields of `parts` again, laid out by field (struct of arrays) so that
    /// the loops over components in [`Gmr::mean_into`] vectorise: μ_t,k, 1 / s_k, ln π_k − ½ ln(2π s_k),
    /// and row-major K × D μ_s,k and Σ_st,k / s_k.
    mu_t: Vec<f64>,
    inv_s: Vec<f64>,
    log_weight: Vec<f64>,
    mu_s: Vec<f64>,
    slope: Vec<f64>,
}

/// A reproduction sampled at given times.
#[derive(Debug, Clone, PartialEq)]
pub struct Reproduction {
    /// Query times.
    pub t: Vec<f64>,
    /// Means ξ̂(t), `n × D`.
    pub mean: DMatrix<f64>,
    /// Covariances Σ̂(t), one `D × D` per time.
    pub covariance: Vec<DMatrix<f64>>,
    /// Activations β_k(t), `n × K`.
    pub beta: DMatrix<f64>,
}

impl Gmr {
    /// Prepares `gmm` for regression.
    pub fn new(gmm: &Gmm) -> Self {
        let d = gmm.spatial_dim();
        let parts = gmm
            .priors()
            .iter()
            .zip(gmm.means())
            .zip(gmm.covariances())
            .map(|((&pi, mu), sigma)| {
                let s = sigma[(0, 0)];
                let sigma_st = sigma.view((1, 0), (d, 1)).column(0).into_owned();
                let slope = &sigma_st / s;
                let covariance = sigma.view((1, 1), (d, d)) - &slope * sigma_st.transpose();
                Conditional {
                    mu_t: mu[0],
                    inv_s: 1.0 / s,
                    log_weight: pi.ln() - 0.5 * (LN_2PI + s.ln()),
                    mu_s: mu.rows(1, d).into_owned(),
                    slope,
                    covariance,
                }
            })
            .collect::<Vec<Conditional>>();
        Self {
            mu_t: parts.iter().map(|p| p.mu_t).collect(),
            inv_s: parts.iter().map(|p| p.inv_s).collect(),
            log_weight: parts.iter().map(|p| p.log_weight).collect(),
            mu_s: parts.iter().flat_map(|p| p.mu_s.iter().copied()).collect(),
            slope: parts.iter().flat_map(|p| p.slope.iter().copied()).collect(),
            parts,
            spatial_dim: d,
        }
    }

    /// Number of components K.
    pub fn n_components(&self) -> usize {
        self.parts.len()
    }

    /// Spatial dimension D.
    pub fn spatial_dim(&self) -> usize {
        self.spatial_dim
    }

    /// The per-query fields, for the kernels crate (built at opt-level 3 in every build).
    fn conditionals(&self) -> TimeConditionals<'_> {
        TimeConditionals {
            d: self.spatial_dim,
            mu_t: &self.mu_t,
            inv_s: &self.inv_s,
            log_weight: &self.log_weight,
            mu_s: &self.mu_s,
            slope: &self.slope,
        }
    }

    /// ln(π_k N(t; μ_t,k, s_k)) for every k, written into `out` (length K).
    pub fn log_activations_into(&self, t: f64, out: &mut [f64]) {
        self.conditionals().log_activations_into(t, out);
    }

    /// β_k(t) for every k, written into `out` (length K); they sum to 1.
    ///
    /// Normalised by log-sum-exp. When even the largest activation is not representable (t so
    /// far from every component, in its standard deviations, that (t − μ_t,k)² / s_k overflows),
    /// β is the limit of the formula there: all weight on the component nearest to t in
    /// standard deviations.
    pub fn beta_into(&self, t: f64, out: &mut [f64]) {
        self.conditionals().beta_into(t, out);
    }

    /// Conditional mean m_k(t) of component k, written into `out` (length D).
    #[inline]
    pub fn component_mean_into(&self, k: usize, t: f64, out: &mut [f64]) {
        let p = &self.parts[k];
        let dt = t - p.mu_t;
        for (d, o) in out.iter_mut().enumerate() {
            *o = p.mu_s[d] + p.slope[d] * dt;
        }
    }

    /// ξ̂(t), written into `out` (length D); `beta` is scratch space of length K.
    pub fn mean_into(&self, t: f64, beta: &mut [f64], out: &mut [f64]) {
        self.conditionals().mean_into(t, beta, out);
    }

    /// ξ̂(t) at one time.
    pub fn mean_at(&self, t: f64) -> DVector<f64> {
        let mut beta = vec![0.0; self.parts.len()];
        let mut out = DVector::zeros(self.spatial_dim);
        self.mean_into(t, &mut beta, out.as_mut_slice());
        out
    }

    /// Means at many times, row-major `n × D`, into `out` (length n·D).
    pub fn means_into(&self, times: &[f64], out: &mut [f64]) {
        let mut beta = vec![0.0; self.parts.len()];
        self.conditionals().means_into(times, &mut beta, out);
    }

    /// ξ̂(t) and Σ̂(t) at one time, with no allocation: `beta` (length K) receives β(t),
    /// `mean` (length D) ξ̂(t) and `covariance` (length D², row-major) Σ̂(t).
    ///
    /// Σ̂ is accumulated in the centred form
    /// `Σ_k β_k (Σ_ss,k − Σ_st,k Σ_ts,k / s_k + (m_k − ξ̂)(m_k − ξ̂)ᵀ)`, which equals
    /// ALGORITHM.md §3's `Σ_k β_k (… + m_k m_kᵀ) − ξ̂ ξ̂ᵀ` but does not cancel digits when the
    /// positions are large compared with their spread, and is positive semi-definite by
    /// construction.
    pub fn moments_into(&self, t: f64, beta: &mut [f64], mean: &mut [f64], covariance: &mut [f64]) {
        let d = self.spatial_dim;
        self.mean_into(t, beta, mean);
        covariance.iter_mut().for_each(|v| *v = 0.0);
        let mut m = [0.0f64; crate::linalg::MAX_JOINT_DIM];
        for (c, p) in self.parts.iter().enumerate() {
            self.component_mean_into(c, t, &mut m[..d]);
            for r in 0..d {
                let dr = m[r] - mean[r];
                for s in 0..=r {
                    covariance[r * d + s] += beta[c] * (p.covariance[(r, s)] + dr * (m[s] - mean[s]));
                }
            }
        }
        for r in 0..d {
            for s in 0..r {
                covariance[s * d + r] = covariance[r * d + s];
            }
        }
    }

    /// Mean, covariance and β at every time in `times`.
    pub fn predict(&self, times: &[f64]) -> Reproduction {
        let (d, k) = (self.spatial_dim, self.parts.len());
        let mut mean = DMatrix::zeros(times.len(), d);
        let mut beta = DMatrix::zeros(times.len(), k);
        let mut covariance = Vec::with_capacity(times.len());
        let mut b = vec![0.0; k];
        let mut xi = vec![0.0; d];
        let mut cov = vec![0.0; d * d];
        for (i, &t) in times.iter().enumerate() {
            self.moments_into(t, &mut b, &mut xi, &mut cov);
            for a in 0..d {
                mean[(i, a)] = xi[a];
            }
            for c in 0..k {
                beta[(i, c)] = b[c];
            }
            covariance.push(DMatrix::from_row_slice(d, d, &cov));
        }
        Reproduction { t: times.to_vec(), mean, covariance, beta }
    }
}

impl Reproduction {
    /// `true` when every time, mean, covariance and activation is a finite number.
    pub fn is_finite(&self) -> bool {
        self.t
            .iter()
            .chain(self.mean.iter())
            .chain(self.beta.iter())
            .chain(self.covariance.iter().flat_map(|c| c.iter()))
            .all(|v| v.is_finite())
    }
}

/// A trajectory as JSON: `{"t": [n], "x": [n × D], "covariance"?: [n × D × D], "beta"?: [n × K]}`,
/// the output of `mkt reproduce` and the `trajectory` objects of `mkt transfer`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryJson {
    /// Times.
    pub t: Vec<f64>,
    /// Positions, one row per time.
    pub x: Vec<Vec<f64>>,
    /// Covariances Σ̂(t), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<Vec<Vec<Vec<f64>>>>,
    /// Activations β_k(t), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<Vec<Vec<f64>>>,
}

impl TrajectoryJson {
    /// The trajectory as CSV text: header `t,x,y[,z]` (axes beyond z are `x4`, `x5`, ...), one
    /// row per time, every number in Rust's shortest round-trip form, so that the demonstration
    /// CSV importer reads it back bit-exact. The covariance and β are not written.
    pub fn to_csv(&self) -> String {
        let dim = self.x.first().map_or(0, Vec::len);
        let mut out = String::from("t");
        for d in 0..dim {
            out.push(',');
            match ["x", "y", "z"].get(d) {
                Some(name) => out.push_str(name),
                None => out.push_str(&format!("x{}", d + 1)),
            }
        }
        out.push('\n');
        for (t, x) in self.t.iter().zip(&self.x) {
            out.push_str(&t.to_string());
            for v in x {
                out.push(',');
                out.push_str(&v.to_string());
            }
            out.push('\n');
        }
        out
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl From<&Reproduction> for TrajectoryJson {
    fn from(r: &Reproduction) -> Self {
        Self { t: r.t.clone(), x: rows(&r.mean), covariance: Some(r.covariance.iter().map(rows).collect()), beta: Some(rows(&r.beta)) }
    }
}

/// `n` times evenly spaced over `[t0, t1]` (both ends included; `n = 1` gives `t0`).
pub fn linspace(t0: f64, t1: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![t0],
        _ => (0..n).map(|i| t0 + (t1 - t0) * i as f64 / (n - 1) as f64).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gmm::{fit, EmParams, Samples};
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn trajectory_csv_reads_back_bit_exact_through_the_csv_importer() {
        let t: Vec<f64> = (0..5).map(|i| 0.1 * i as f64 + 1e-17).collect();
        let x: Vec<Vec<f64>> = t.iter().map(|&ti| vec![(3.0 * ti).sin() / 7.0, -ti * 1e-9, 1e5 * ti]).collect();
        let traj = TrajectoryJson { t: t.clone(), x: x.clone(), covariance: None, beta: None };
        let text = traj.to_csv();
        assert!(text.starts_with("t,x,y,z\n"), "{text}");
        assert_eq!(text.lines().count(), 6);
        let set = crate::import::import_bytes("back.csv", text.as_bytes()).unwrap();
        let demo = &set.demos()[0];
        assert_eq!(demo.t, t);
        for (i, row) in x.iter().enumerate() {
            for (d, v) in row.iter().enumerate() {
                assert_eq!(demo.x[(i, d)].to_bits(), v.to_bits(), "sample {i}, axis {d}");
            }
        }
    }

    #[test]
    fn one_component_gmr_is_the_regression_line_of_its_samples() {
        // Samples scattered about x = 2 + 3t, y = −t.
        let mut data = Vec::new();
        for i in 0..101 {
            let t = i as f64 / 100.0;
            let e = ((i * 37) % 17) as f64 / 17.0 - 0.5;
            data.extend([t, 2.0 + 3.0 * t + 0.1 * e, -t + 0.05 * e * e]);
        }
        let s = Samples::new(3, data).unwrap();
        let (gmm, _) = fit(&s, 1, &EmParams::default()).unwrap();
        let gmr = Gmr::new(&gmm);
        // Ordinary least squares of each axis on t.
        let n = s.len() as f64;
        let mt = s.rows().map(|r| r[0]).sum::<f64>() / n;
        for axis in 1..3 {
            let my = s.rows().map(|r| r[axis]).sum::<f64>() / n;
            let sty: f64 = s.rows().map(|r| (r[0] - mt) * (r[axis] - my)).sum();
            let stt: f64 = s.rows().map(|r| (r[0] - mt).powi(2)).sum();
            // The regulariser adds ε to s_tt, so the slope is OLS shrunk by stt/(stt + nε).
            let eps = EmParams::default().regularizer(&s)[0];
            let slope = sty / (stt + n * eps);
            for t in [0.0, 0.3, 1.0] {
                assert_relative_eq!(gmr.mean_at(t)[axis - 1], my + slope * (t - mt), epsilon = 1e-9);
            }
        }
    }

    #[test]
    fn beta_sums_to_one_even_far_from_every_component() {
        let s = Samples::new(3, (0..60).flat_map(|i| [i as f64, (i % 7) as f64, (i % 5) as f64]).collect()).unwrap();
        let (gmm, _) = fit(&s, 3, &EmParams::default()).unwrap();
        let gmr = Gmr::new(&gmm);
        let r = gmr.predict(&[-1e6, 0.0, 30.0, 1e6]);
        for i in 0..4 {
            assert_relative_eq!(r.beta.row(i).sum(), 1.0, epsilon = 1e-12);
            assert!(r.mean.row(i).iter().all(|v| v.is_finite()));
        }
    }
}
