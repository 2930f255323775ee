//! The GMR mean of the interactive transfer on its output grid (`mkt_gmm::transfer::interactive`
//! prepares the inputs):
//!
//! ```text
//! β_k(t) = π_k a_k(t) / Σ_j π_j a_j(t),   ξ̂(t) = Σ_k β_k(t) (μ_k + slope_k (t − μ_t,k))
//! ```
//!
//! with a_k(t) = N(t; μ_t,k, s_k) / max_j N(t; μ_t,j, s_j) precomputed per grid time: no
//! exponential here, and no 0/0 (the largest term is π_max-weighted 1).

/// The target components (K of each; rows of 3 values, the first D used).
#[derive(Debug, Clone, Copy)]
pub struct Mixture<'a> {
    /// Spatial dimension D (1 to 3).
    pub d: usize,
    /// π_k.
    pub priors: &'a [f64],
    /// μ_t,k.
    pub mu_t: &'a [f64],
    /// μ_k (spatial part).
    pub mu: &'a [[f64; 3]],
    /// slope_k = Σ_st,k / s_k.
    pub slope: &'a [[f64; 3]],
}

impl Mixture<'_> {
    /// ξ̂(t) at every `grid` time into `out` (row-major n × D); `activation` holds a_k(t_i),
    /// `n × K`. K ≥ 1.
    pub fn mean_into(&self, grid: &[f64], activation: &[f64], out: &mut [f64]) {
        match self.d {
            1 => self.mean_into_d::<1>(grid, activation, out),
            2 => self.mean_into_d::<2>(grid, activation, out),
            _ => self.mean_into_d::<3>(grid, activation, out),
        }
    }

    /// [`Mixture::mean_into`] for D = `D` (fixed-size rows, no bounds checks in the loop; the
    /// same operations in the same order whatever D).
    fn mean_into_d<const D: usize>(&self, grid: &[f64], activation: &[f64], out: &mut [f64]) {
        let k = self.priors.len();
        let components = self.priors.iter().zip(self.mu_t).zip(self.mu).zip(self.slope);
        for ((o, &t), e) in out.chunks_exact_mut(D).zip(grid).zip(activation.chunks_exact(k)) {
            let sum: f64 = self.priors.iter().zip(e).map(|(p, e)| p * e).sum();
            o.iter_mut().for_each(|v| *v = 0.0);
            for ((((&p, &mu_t), mu), sl), &ec) in components.clone().zip(e) {
                let b = p * ec / sum;
                if b > 0.0 {
                    let dt = t - mu_t;
                    for j in 0..D {
                        o[j] += b * (mu[j] + sl[j] * dt);
                    }
                }
            }
        }
    }
}
