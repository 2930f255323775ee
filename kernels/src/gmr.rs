//! The GMR activations and mean of a mixture over (t, x) at a time t (`mkt_gmm::gmr` has the
//! equations and prepares the fields):
//!
//! ```text
//! ln a_k(t) = ln π_k − ½ ln(2π s_k) − ½ (t − μ_t,k)² / s_k
//! β_k(t)    = a_k(t) / Σ_j a_j(t)          (log-sum-exp)
//! ξ̂(t)      = Σ_k β_k(t) (μ_s,k + slope_k (t − μ_t,k))
//! ```

use crate::exp_inline;

/// The per-query fields of K components, by field (struct of arrays, so that the loops over
/// components vectorise).
#[derive(Debug, Clone, Copy)]
pub struct TimeConditionals<'a> {
    /// Spatial dimension D.
    pub d: usize,
    /// μ_t,k.
    pub mu_t: &'a [f64],
    /// 1 / s_k.
    pub inv_s: &'a [f64],
    /// ln π_k − ½ ln(2π s_k).
    pub log_weight: &'a [f64],
    /// μ_s,k, row-major K × D.
    pub mu_s: &'a [f64],
    /// slope_k = Σ_st,k / s_k, row-major K × D.
    pub slope: &'a [f64],
}

impl TimeConditionals<'_> {
    /// ln a_k(t) for every k into `out` (length K).
    pub fn log_activations_into(&self, t: f64, out: &mut [f64]) {
        for (((o, &mu_t), &inv_s), &log_weight) in out.iter_mut().zip(self.mu_t).zip(self.inv_s).zip(self.log_weight) {
            let dt = t - mu_t;
            *o = log_weight - 0.5 * dt * dt * inv_s;
        }
    }

    /// β_k(t) for every k into `out` (length K); they sum to 1. When even the largest
    /// activation is not representable ((t − μ_t,k)² / s_k overflows), β is the limit of the
    /// formula there: all weight on the component nearest to t in standard deviations.
    pub fn beta_into(&self, t: f64, out: &mut [f64]) {
        self.log_activations_into(t, out);
        let m = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !m.is_finite() {
            let distance = |k: usize| (t - self.mu_t[k]).abs() * self.inv_s[k].sqrt();
            let nearest = (0..self.mu_t.len()).min_by(|&a, &b| distance(a).total_cmp(&distance(b))).unwrap_or(0);
            out.iter_mut().enumerate().for_each(|(k, v)| *v = if k == nearest { 1.0 } else { 0.0 });
            return;
        }
        // Separate loops so that the exponentials (inlined, branch-free) vectorise.
        for v in out.iter_mut() {
            *v = exp_inline(*v - m);
        }
        let inv_sum = 1.0 / out.iter().sum::<f64>();
        for v in out.iter_mut() {
            *v *= inv_sum;
        }
    }

    /// ξ̂(t) into `out` (length D); `beta` (length K) receives β(t).
    pub fn mean_into(&self, t: f64, beta: &mut [f64], out: &mut [f64]) {
        self.beta_into(t, beta);
        out.iter_mut().for_each(|o| *o = 0.0);
        let d = self.d;
        for (((&b, &mu_t), mu_s), slope) in beta.iter().zip(self.mu_t).zip(self.mu_s.chunks_exact(d)).zip(self.slope.chunks_exact(d)) {
            let dt = t - mu_t;
            for ((o, &m), &sl) in out.iter_mut().zip(mu_s).zip(slope) {
                *o += b * (m + sl * dt);
            }
        }
    }

    /// ξ̂ at every time of `times` into `out` (row-major n × D); `beta` is a buffer of K.
    pub fn means_into(&self, times: &[f64], beta: &mut [f64], out: &mut [f64]) {
        for (t, o) in times.iter().zip(out.chunks_exact_mut(self.d)) {
            self.mean_into(*t, beta, o);
        }
    }
}
