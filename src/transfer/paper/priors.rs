//! The target priors by Eq. 10 (paper §3.3; ALGORITHM.md §5).
//!
//! μ^tar and Σ^tar are analytic; π^tar minimises the via-point error of the reproduction over
//! all via-points, real and pseudo:
//!
//! ```text
//! min_π Σ_e ‖p^tar_e − ξ̂^tar(t_e; π)‖   s.t. Σ π_k = 1, 0 < π_k < 1          (Eq. 10)
//! ```
//!
//! With π = softmax(z) the constraints hold by construction. Since m_k(t) does not depend on π,
//! `β(t) = softmax(z + ℓ(t))` with ℓ_k(t) = ln N(t; μ_t,k, s_k), and `∂β_k/∂z_j = β_k (δ_kj − β_j)`,
//! so `∂ξ̂(t)/∂z_j = β_j(t) (m_j(t) − ξ̂(t))`: the gradient is analytic. The norm is smoothed,
//! `ρ_e = sqrt(‖r_e‖² + ε²)` with ε = [`SMOOTHING`] × the source's size, and a weak ridge
//! `w ‖z − z₀‖²` (w = [`RIDGE`] × size) fixes softmax's free additive constant and keeps every
//! π_k away from 0 when the error could be driven further by an extreme weight:
//!
//! ```text
//! F(z)    = Σ_e ρ_e + w ‖z − z₀‖²,     z₀ = ln π^src (the start)
//! ∂F/∂z_j = −Σ_e β_ej (r_eᵀ (m_ej − ξ̂_e)) / ρ_e + 2 w (z_j − z₀_j)
//! ```
//!
//! **Solver.** A dense BFGS quasi-Newton method with an Armijo backtracking line search,
//! written here (≈ 80 lines) rather than taken from a crate: the problem has K ≤ 15 smooth
//! variables and an analytic gradient, so dense BFGS is the textbook choice; the interactive
//! path must stay cheap (K ≤ 15: its buffers are made per solve); and the core must build for
//! wasm32-unknown-unknown without clocks. `argmin` (the well-kept Rust optimisation crate) was
//! considered: its `Executor` clones the parameter vector every iteration and keeps timing
//! state (wasm32 needs its `wasm-bindgen` feature for that), which buys nothing at this size.
//! Tolerances: stop when ‖∇F‖∞ < [`GRADIENT_TOLERANCE`] × size, when a step lowers F by less
//! than [`VALUE_TOLERANCE`] relative, or after [`MAX_ITERATIONS`] iterations. Every iterate
//! lowers F, so the result is never worse than π^src on Eq. 10's objective.

use mkt_gmm_kernels::priors::Objective;

/// ε of the smoothed norm, relative to the source's size.
pub const SMOOTHING: f64 = 1e-4;
/// Ridge weight on ‖z − z₀‖², relative to the source's size.
pub const RIDGE: f64 = 1e-6;
/// Gradient tolerance, relative to the source's size.
pub const GRADIENT_TOLERANCE: f64 = 1e-10;
/// Relative decrease of F below which the iteration stops.
pub const VALUE_TOLERANCE: f64 = 1e-13;
/// Most BFGS iterations.
pub const MAX_ITERATIONS: usize = 200;

/// What the optimisation did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PriorReport {
    /// Iterations run.
    pub iterations: usize,
    /// Whether a tolerance was met.
    pub converged: bool,
    /// F at π^src.
    pub start_value: f64,
    /// F at the result.
    pub final_value: f64,
}

/// Eq. 10 for one model: its sizes, start and tolerances. The inputs at the evaluation
/// points ([`PriorInputs`]) and the solver's buffers are made per [`PriorProblem::solve`]
/// (issue 25: a prepared transfer keeps only this).
#[derive(Debug, Clone)]
pub struct PriorProblem {
    k: usize,
    d: usize,
    e: usize,
    /// z₀ = ln π^src.
    pub z0: Vec<f64>,
    eps: f64,
    ridge: f64,
    gtol: f64,
}

/// The inputs of Eq. 10 at its E evaluation points.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorInputs {
    /// ℓ_k(t_e) = ln N(t_e; μ_t,k, s_k), `E × K`.
    pub log_activation: Vec<f64>,
    /// m_k(t_e) of the target components, `E × K × D`.
    pub cond_mean: Vec<f64>,
    /// p^tar_e, `E × D`.
    pub targets: Vec<f64>,
}

impl PriorInputs {
    /// Zeros for K components, E evaluation points, dimension D.
    pub fn new(k: usize, e: usize, d: usize) -> Self {
        Self { log_activation: vec![0.0; e * k], cond_mean: vec![0.0; e * k * d], targets: vec![0.0; e * d] }
    }
}

#[derive(Debug, Clone)]
struct Work {
    beta: Vec<f64>,
    grad: Vec<f64>,
    grad_new: Vec<f64>,
    z_new: Vec<f64>,
    dir: Vec<f64>,
    s: Vec<f64>,
    y: Vec<f64>,
    hy: Vec<f64>,
    hinv: Vec<f64>,
}

impl PriorProblem {
    /// The problem for K components, E evaluation points, dimension D; `size` is the source's size
    /// (bounding-box diagonal) that scales ε, the ridge and the tolerance.
    pub fn new(k: usize, e: usize, d: usize, z0: Vec<f64>, size: f64) -> Self {
        let size = if size > 0.0 && size.is_finite() { size } else { 1.0 };
        Self { k, d, e, z0, eps: SMOOTHING * size, ridge: RIDGE * size, gtol: GRADIENT_TOLERANCE * size }
    }

    /// F(z) and its gradient into `grad` (the loop is [`mkt_gmm_kernels::priors`], built at
    /// opt-level 3 in every build; `beta` is a buffer of K).
    pub fn value_and_gradient(&self, at: &PriorInputs, z: &[f64], grad: &mut [f64], beta: &mut [f64]) -> f64 {
        let objective = Objective {
            k: self.k,
            e: self.e,
            d: self.d,
            log_activation: &at.log_activation,
            cond_mean: &at.cond_mean,
            targets: &at.targets,
            z0: &self.z0,
            eps: self.eps,
            ridge: self.ridge,
        };
        objective.value_and_gradient(z, grad, beta)
    }

    /// Minimises F at the targets `at` from `z` (updated in place) by BFGS. It allocates only
    /// its buffers (nine K-vectors and K × K). (Kept out of line, so that a profile of the
    /// interactive update shows the solver's own cost.)
    #[inline(never)]
    pub fn solve(&self, at: &PriorInputs, z: &mut [f64]) -> PriorReport {
        let k = self.k;
        if k == 0 {
            return PriorReport { converged: true, ..Default::default() };
        }
        let v = |n: usize| vec![0.0; n];
        let mut w = Work { beta: v(k), grad: v(k), grad_new: v(k), z_new: v(k), dir: v(k), s: v(k), y: v(k), hy: v(k), hinv: v(k * k) };
        let mut f = self.value_and_gradient(at, z, &mut w.grad, &mut w.beta);
        let mut report = PriorReport { start_value: f, final_value: f, ..Default::default() };
        set_identity(&mut w.hinv, k, 1.0);
        let mut scaled = false;
        while report.iterations < MAX_ITERATIONS {
            let gmax = w.grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
            if gmax < self.gtol {
                report.converged = true;
                break;
            }
            // d = −H g; the first step moves z by at most 1 (before H is scaled).
            for (d, row) in w.dir.iter_mut().zip(w.hinv.chunks_exact(k)) {
                *d = -row.iter().zip(&w.grad).map(|(h, g)| h * g).sum::<f64>();
            }
            if !scaled {
                w.dir.iter_mut().for_each(|v| *v /= gmax);
            }
            let mut slope: f64 = w.dir.iter().zip(&w.grad).map(|(a, b)| a * b).sum();
            if slope >= 0.0 {
                set_identity(&mut w.hinv, k, 1.0);
                for i in 0..k {
                    w.dir[i] = -w.grad[i] / gmax;
                }
                slope = w.dir.iter().zip(&w.grad).map(|(a, b)| a * b).sum();
            }
            report.iterations += 1;
            let mut alpha = 1.0;
            let mut f_new = f;
            let mut accepted = false;
            for _ in 0..50 {
                for i in 0..k {
                    w.z_new[i] = z[i] + alpha * w.dir[i];
                }
                f_new = self.value_and_gradient(at, &w.z_new, &mut w.grad_new, &mut w.beta);
                if f_new.is_finite() && f_new <= f + 1e-4 * alpha * slope {
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                report.converged = true; // no descent left at machine precision
                break;
            }
            let decrease = f - f_new;
            for i in 0..k {
                w.s[i] = w.z_new[i] - z[i];
                w.y[i] = w.grad_new[i] - w.grad[i];
                z[i] = w.z_new[i];
                w.grad[i] = w.grad_new[i];
            }
            f = f_new;
            let sy: f64 = w.s.iter().zip(&w.y).map(|(a, b)| a * b).sum();
            let yy: f64 = w.y.iter().map(|v| v * v).sum();
            if sy > 1e-12 * yy.sqrt() * w.s.iter().map(|v| v * v).sum::<f64>().sqrt() && sy > 0.0 {
                if !scaled {
                    set_identity(&mut w.hinv, k, sy / yy);
                    scaled = true;
                }
                bfgs_update(&mut w.hinv, &w.s, &w.y, &mut w.hy, sy, k);
            }
            if decrease <= VALUE_TOLERANCE * f.abs().max(self.eps) {
                report.converged = true;
                break;
            }
        }
        report.final_value = f;
        report
    }
}

fn set_identity(h: &mut [f64], k: usize, scale: f64) {
    h.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..k {
        h[i * k + i] = scale;
    }
}

/// H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, ρ = 1/(sᵀy), in the expanded form
/// H + ρ²(yᵀHy + sᵀy) s sᵀ − ρ (H y sᵀ + s yᵀ H).
fn bfgs_update(h: &mut [f64], s: &[f64], y: &[f64], hy: &mut [f64], sy: f64, k: usize) {
    let rho = 1.0 / sy;
    let (s, y, hy) = (&s[..k], &y[..k], &mut hy[..k]);
    for (v, row) in hy.iter_mut().zip(h.chunks_exact(k)) {
        *v = row.iter().zip(y).map(|(a, b)| a * b).sum();
    }
    let yhy: f64 = y.iter().zip(hy.iter()).map(|(a, b)| a * b).sum();
    let c = rho * rho * (yhy + sy);
    for ((row, &si), &hyi) in h.chunks_exact_mut(k).zip(s).zip(hy.iter()) {
        for ((hij, &sj), &hyj) in row.iter_mut().zip(s).zip(hy.iter()) {
            *hij += c * si * sj - rho * (hyi * sj + si * hyj);
        }
    }
}

/// π = softmax(z), written into `out`; every π_k > 0.
pub fn softmax_into(z: &[f64], out: &mut [f64]) {
    let m = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for (o, &v) in out.iter_mut().zip(z) {
        *o = (v - m).exp().max(1e-300);
        sum += *o;
    }
    out.iter_mut().for_each(|o| *o /= sum);
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn problem() -> (PriorProblem, PriorInputs) {
        // Two components on a line, three evaluation points.
        let p = PriorProblem::new(2, 3, 2, vec![0.5f64.ln(), 0.5f64.ln()], 10.0);
        let at = PriorInputs {
            log_activation: vec![-0.5, -3.0, -1.5, -1.5, -3.0, -0.5],
            cond_mean: vec![0.0, 0.0, 4.0, 1.0, 1.0, 0.5, 5.0, 1.5, 2.0, 1.0, 6.0, 2.0],
            targets: vec![0.5, 0.2, 4.0, 1.0, 5.5, 2.0],
        };
        (p, at)
    }

    #[test]
    fn analytic_gradient_matches_finite_differences() {
        let (p, at) = problem();
        let z = [0.3, -0.7];
        let mut g = [0.0; 2];
        let mut b = [0.0; 2];
        p.value_and_gradient(&at, &z, &mut g, &mut b);
        for j in 0..2 {
            let h = 1e-6;
            let (mut zp, mut zm) = (z, z);
            zp[j] += h;
            zm[j] -= h;
            let mut scratch = [0.0; 2];
            let fd =
                (p.value_and_gradient(&at, &zp, &mut scratch, &mut b) - p.value_and_gradient(&at, &zm, &mut scratch, &mut b)) / (2.0 * h);
            assert_relative_eq!(g[j], fd, epsilon = 1e-6);
        }
    }

    #[test]
    fn bfgs_lowers_the_objective_to_a_stationary_point() {
        let (p, at) = problem();
        let mut z = p.z0.clone();
        let r = p.solve(&at, &mut z);
        assert!(r.final_value < r.start_value);
        let mut g = [0.0; 2];
        p.value_and_gradient(&at, &z, &mut g, &mut [0.0; 2]);
        assert!(g.iter().all(|v| v.abs() < 1e-6), "{g:?} {r:?}");
    }
}
