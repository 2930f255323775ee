//! The Eq. 10 objective of the target priors (`mkt_gmm::transfer::priors` has the method and
//! drives the BFGS solver):
//!
//! ```text
//! β_e     = softmax(z + ℓ(t_e)),   ξ̂_e = Σ_k β_ek m_ek,   r_e = p_e − ξ̂_e,   ρ_e = sqrt(‖r_e‖² + ε²)
//! F(z)    = Σ_e ρ_e + w ‖z − z₀‖²
//! ∂F/∂z_j = −Σ_e β_ej (r_eᵀ (m_ej − ξ̂_e)) / ρ_e + 2 w (z_j − z₀_j)
//! ```

/// The inputs of F that do not depend on z (layouts as `mkt_gmm::transfer::paper::priors::PriorInputs`).
#[derive(Debug, Clone, Copy)]
pub struct Objective<'a> {
    /// Components K.
    pub k: usize,
    /// Evaluation points E (via-points, real and pseudo).
    pub e: usize,
    /// Spatial dimension D (1 to 3).
    pub d: usize,
    /// ℓ_k(t_e) = ln N(t_e; μ_t,k, s_k), `E × K`.
    pub log_activation: &'a [f64],
    /// m_k(t_e), `E × K × D`.
    pub cond_mean: &'a [f64],
    /// p_e, `E × D`.
    pub targets: &'a [f64],
    /// z₀ (length K).
    pub z0: &'a [f64],
    /// ε of the smoothed norm.
    pub eps: f64,
    /// The ridge weight w.
    pub ridge: f64,
}

impl Objective<'_> {
    /// F(z), and its gradient into `grad`; `beta` is a buffer of K.
    pub fn value_and_gradient(&self, z: &[f64], grad: &mut [f64], beta: &mut [f64]) -> f64 {
        match self.d {
            1 => self.value_and_gradient_d::<1>(z, grad, beta),
            2 => self.value_and_gradient_d::<2>(z, grad, beta),
            _ => self.value_and_gradient_d::<3>(z, grad, beta),
        }
    }

    /// [`Objective::value_and_gradient`] for D = `D` (1 ≤ D ≤ 3, fixed-size rows: no
    /// bounds checks or loops over D in the inner loops). The same operations in the same
    /// order as the formulas in the module docs, so the same bits whatever D.
    fn value_and_gradient_d<const D: usize>(&self, z: &[f64], grad: &mut [f64], beta: &mut [f64]) -> f64 {
        let k = self.k;
        let (z, grad, beta, z0) = (&z[..k], &mut grad[..k], &mut beta[..k], &self.z0[..k]);
        let mut f = 0.0;
        for ((g, &zj), &z0j) in grad.iter_mut().zip(z).zip(z0) {
            let dz = zj - z0j;
            f += self.ridge * dz * dz;
            *g = 2.0 * self.ridge * dz;
        }
        debug_assert!(
            self.log_activation.len() == self.e * k && self.cond_mean.len() == self.e * k * D && self.targets.len() == self.e * D
        );
        // (K ≥ 1 for any mixture; `max` only keeps the chunk size legal.)
        let rows =
            self.log_activation.chunks_exact(k.max(1)).zip(self.cond_mean.chunks_exact(k.max(1) * D)).zip(self.targets.chunks_exact(D));
        for ((la, cm), target) in rows.take(self.e) {
            let mut m = f64::NEG_INFINITY;
            for ((b, &zj), &l) in beta.iter_mut().zip(z).zip(la) {
                *b = zj + l;
                m = m.max(*b);
            }
            let mut sum = 0.0;
            for b in beta.iter_mut() {
                *b = (*b - m).exp();
                sum += *b;
            }
            beta.iter_mut().for_each(|b| *b /= sum);
            let mut xi = [0.0; D];
            for (&b, row) in beta.iter().zip(cm.chunks_exact(D)) {
                for a in 0..D {
                    xi[a] += b * row[a];
                }
            }
            let mut r = [0.0; D];
            let mut r2 = 0.0;
            for a in 0..D {
                r[a] = target[a] - xi[a];
                r2 += r[a] * r[a];
            }
            let rho = (r2 + self.eps * self.eps).sqrt();
            f += rho;
            for ((g, &b), row) in grad.iter_mut().zip(beta.iter()).zip(cm.chunks_exact(D)) {
                let dot: f64 = (0..D).map(|a| r[a] * (row[a] - xi[a])).sum();
                *g -= b * dot / rho;
            }
        }
        f
    }
}
