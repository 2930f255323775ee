//! Case 2: several components between two via-points (paper §3.4, Eqs. 11–14, Appendix A;
//! ALGORITHM.md §6).
//!
//! Segment (p_a, p_b) holds components i..j (n ≥ 2). No via-point is given between them, so:
//!
//! 1. **Junction times** (Eq. 11): τ_k with β_k(τ_k) = β_{k+1}(τ_k). The shared denominator of β
//!    cancels, leaving `ln π_k − ½ ln s_k − (τ−μ_k)²/(2 s_k) = ln π_{k+1} − ½ ln s_{k+1} − (τ−μ_{k+1})²/(2 s_{k+1})`,
//!    the quadratic (App. A) `(1/s_{k+1} − 1/s_k) τ² + 2 (μ_k/s_k − μ_{k+1}/s_{k+1}) τ + μ_{k+1}²/s_{k+1} − μ_k²/s_k + 2c = 0`
//!    with c = ln π_k − ½ ln s_k − ln π_{k+1} + ½ ln s_{k+1} (linear when s_k = s_{k+1}); the root in
//!    [μ_k, μ_{k+1}] is taken ([`junction_time`]). With none there, the point of the interval where
//!    min(β_k, β_{k+1}) is largest is used and a warning is given.
//! 2. **Source pseudo via-points** p̂_k = ξ̂^src(τ_k): the chain q_0 = p_a, q_1..q_{n−1} = p̂, q_n = p_b,
//!    steps Δ_k = q_k − q_{k−1}.
//! 3. **Scale energy** (Eqs. 12–13) per axis d: min Σ_k f(γ_k), f(γ) = ln(½(γ² + γ⁻²)), subject to
//!    Σ_k γ_k Δ_k,d = (p^tar_b − p^tar_a)_d — Eq. 14's constraint, since each component's step
//!    scales by its γ (√Σ^tar = |γ| σ). With γ_k = κ_k g_k, g_k > 0, the constraint is linear in g.
//!    [`solve_scale_energy`] runs a damped Newton iteration on the KKT system
//!    `f'(g_k) = ν a_k, Σ a_k g_k = D` (a_k = κ_k Δ_k) from a feasible start: each step solves the
//!    equality-constrained Newton system with the diagonal Hessian floored at [`HESSIAN_FLOOR`]
//!    (f'' < 0 for g > 1.688, where f is concave), so it is a descent direction that keeps the
//!    constraint exactly; a fraction-to-boundary rule keeps g > 0 (the signs κ fixed) and an
//!    Armijo backtracking search makes the energy decrease. It stops when the KKT residual
//!    max_k |f'(g_k) − ν a_k| is below [`KKT_TOLERANCE`]. f is convex only for |γ| < 1.688, so for
//!    large stretches the problem has several local minima; the iteration starts from the
//!    uniform scaling when the source is monotone on d (ALGORITHM.md's start) and returns the KKT
//!    point reached from there. That point is **not** the uniform scaling unless the steps are
//!    equal: f'(γ_k) = ν a_k makes the larger steps take more of the stretch (f' is increasing
//!    near 1). Letter C × 3 about its start (K = 3) gives γ_y = (1.05, 3.89, 1.02), its middle
//!    step being the largest (tested in `tests/transfer_auto.rs`). The uniform scale of a
//!    segment is what `mkt-similarity` gives. [`ScaleEnergy::LogSquare`] (the default of
//!    `auto`) has the same KKT structure; it grows where ln cosh flattens out.
//!
//!    **Signs.** κ = +1 (orientation kept) unless the axis is monotone in the source and the
//!    target reverses it (κ = −1). A monotone source axis with (almost) no target rise is
//!    infeasible; so is an axis with (almost) no source extent: both get γ = 1 plus the
//!    time-shear of Case 1, with a warning.
//!
//!    **Feasible start.** For a monotone axis the uniform scaling g = D / Σ a_k (ALGORITHM.md);
//!    otherwise g = 1, then the residual r = D − Σ a_k is spread over the components whose a_k
//!    has the sign of r, in proportion to |a_k|, which keeps g > 0.
//! 4. **Target pseudo via-points** q^tar_0 = p^tar_a, q^tar_k = q^tar_{k−1} + γ_k ⊙ Δ_k (+ the shear
//!    of a degenerate axis); the chain ends at p^tar_b by construction. τ_k are kept.
//! 5. Case 1 for each component with its pair (q^tar_{k−1}, q^tar_k).

use crate::gmm::Gmm;
use crate::gmr::Gmr;

/// Smallest curvature used in the Newton step (f''(1) = 4).
pub const HESSIAN_FLOOR: f64 = 1e-2;
/// Stop when max_k |f'(g_k) − ν a_k| is below this (f' is dimensionless).
pub const KKT_TOLERANCE: f64 = 1e-11;
/// Below this KKT residual (and where f'' > 0) full Newton steps are taken.
pub const NEWTON_REGION: f64 = 1e-4;
/// Most Newton iterations.
pub const MAX_NEWTON_ITERATIONS: usize = 100;
/// Grid of the no-root fallback.
const FALLBACK_GRID: usize = 512;

/// The scale energy f(γ) = ln(½(γ² + γ⁻²)) (Eq. 12).
#[inline]
pub fn scale_energy(g: f64) -> f64 {
    let g2 = g * g;
    (0.5 * (g2 + 1.0 / g2)).ln() // Eq. (12)
}

/// f'(γ) = 2(γ⁴ − 1) / (γ (γ⁴ + 1)).
#[inline]
pub fn scale_energy_derivative(g: f64) -> f64 {
    let g4 = g.powi(4);
    2.0 * (g4 - 1.0) / (g * (g4 + 1.0))
}

/// f''(γ) = 4γ²(3 − γ⁴)/(γ⁴ + 1)² + 2/γ².
#[inline]
pub fn scale_energy_second_derivative(g: f64) -> f64 {
    let g2 = g * g;
    let g4 = g2 * g2;
    4.0 * g2 * (3.0 - g4) / ((g4 + 1.0) * (g4 + 1.0)) + 2.0 / g2
}

/// The junction time of components k and k + 1 of `gmm` (Eq. 11, App. A): `Ok(τ)` for the root
/// in [μ_t,k, μ_t,k+1], `Err(τ)` for the fallback where min(β_k, β_{k+1}) is largest.
pub fn junction_time(gmm: &Gmm, gmr: &Gmr, k: usize, beta: &mut [f64]) -> Result<f64, f64> {
    let (p1, p2) = (gmm.priors()[k], gmm.priors()[k + 1]);
    let (m1, m2) = (gmm.means()[k][0], gmm.means()[k + 1][0]);
    let (s1, s2) = (gmm.covariances()[k][(0, 0)], gmm.covariances()[k + 1][(0, 0)]);
    let c = p1.ln() - 0.5 * s1.ln() - p2.ln() + 0.5 * s2.ln();
    // Eq. (11) as a τ² + b τ + c0 = 0 (Appendix A).
    let a = 1.0 / s2 - 1.0 / s1;
    let b = 2.0 * (m1 / s1 - m2 / s2);
    let c0 = m2 * m2 / s2 - m1 * m1 / s1 + 2.0 * c;
    let (lo, hi) = (m1.min(m2), m1.max(m2));
    let slack = 1e-12 * (hi - lo).max(m1.abs().max(m2.abs())).max(1e-300);
    let inside = |t: f64| t.is_finite() && t >= lo - slack && t <= hi + slack;
    for root in quadratic_roots(a, b, c0).into_iter().flatten() {
        if inside(root) {
            return Ok(root.clamp(lo, hi));
        }
    }
    // Fallback: where the weaker of the two is strongest.
    let mut best = (f64::NEG_INFINITY, 0.5 * (lo + hi));
    for i in 0..=FALLBACK_GRID {
        let t = lo + (hi - lo) * i as f64 / FALLBACK_GRID as f64;
        gmr.beta_into(t, beta);
        let v = beta[k].min(beta[k + 1]);
        if v > best.0 {
            best = (v, t);
        }
    }
    Err(best.1)
}

/// The junction times τ_1 … τ_{K−1} of every adjacent pair of components, in time order
/// (Eq. 11 via [`junction_time`]; its fallback time where no root lies between two means).
/// For a Case-1 letter, start, these and end are the default via-points (W, K = 4: its corners).
pub fn junction_times(gmm: &Gmm, gmr: &Gmr) -> Vec<f64> {
    let k = gmm.n_components();
    let mut beta = vec![0.0; k];
    (0..k.saturating_sub(1)).map(|j| junction_time(gmm, gmr, j, &mut beta).unwrap_or_else(|t| t)).collect()
}

/// Real roots of a x² + b x + c = 0, numerically stable; linear when a is negligible.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return [None, None];
    }
    if a.abs() <= 1e-14 * b.abs().max(c.abs()) {
        return [if b != 0.0 { Some(-c / b) } else { None }, None];
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None];
    }
    let sign = if b >= 0.0 { 1.0 } else { -1.0 };
    let q = -0.5 * (b + sign * disc.sqrt());
    let r1 = q / a;
    let r2 = if q != 0.0 { c / q } else { r1 };
    [Some(r1), Some(r2)]
}

/// How one axis of a Case-2 segment is adapted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisPlan {
    /// Scale the steps with signs κ (the same for every component of the segment).
    Scale {
        /// κ.
        kappa: f64,
    },
    /// Almost no source extent: γ = 1 plus time-shear.
    Degenerate,
    /// Monotone source, (almost) no target rise: γ = 1 plus time-shear.
    Infeasible,
}

/// The sign rule of ALGORITHM.md §6 for steps `delta` (one axis) and target rise `rise`;
/// `tol` is the degenerate threshold on the source extent and on the target rise.
pub fn axis_plan(delta: &[f64], rise: f64, tol: f64) -> AxisPlan {
    let total: f64 = delta.iter().map(|v| v.abs()).sum();
    if total <= tol {
        return AxisPlan::Degenerate;
    }
    let significant = |v: &&f64| v.abs() > 1e-9 * total;
    let pos = delta.iter().filter(significant).all(|&v| v > 0.0);
    let neg = delta.iter().filter(significant).all(|&v| v < 0.0);
    if pos || neg {
        if rise.abs() <= tol {
            return AxisPlan::Infeasible;
        }
        let s = if pos { 1.0 } else { -1.0 };
        return AxisPlan::Scale { kappa: if rise * s > 0.0 { 1.0 } else { -1.0 } };
    }
    AxisPlan::Scale { kappa: 1.0 }
}

/// A feasible g > 0 with Σ a_k g_k = target (see the module docs); `false` if none exists.
pub fn feasible_start(a: &[f64], target: f64, g: &mut [f64]) -> bool {
    let sum: f64 = a.iter().sum();
    if target != 0.0 && a.iter().all(|&v| v * target >= 0.0) {
        // Monotone (after κ): the uniform scaling D / Σ a_k.
        let u = target / sum;
        g.iter_mut().for_each(|v| *v = u);
        return u > 0.0 && u.is_finite();
    }
    // Mixed signs: g = 1, then spread the residual over the steps of its sign.
    g.iter_mut().for_each(|v| *v = 1.0);
    let r = target - sum;
    if r == 0.0 {
        return true;
    }
    let same: f64 = a.iter().filter(|&&v| v * r > 0.0).map(|v| v.abs()).sum();
    if same <= 0.0 {
        return false;
    }
    for (gk, &ak) in g.iter_mut().zip(a) {
        if ak * r > 0.0 {
            *gk += r.abs() / same;
        }
    }
    true
}

/// Outcome of [`solve_scale_energy`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleSolution {
    /// The Lagrange multiplier ν of f'(g_k) = ν a_k.
    pub multiplier: f64,
    /// Newton iterations run.
    pub iterations: usize,
    /// Whether the KKT residual met [`KKT_TOLERANCE`].
    pub converged: bool,
}

/// The scale energy f of Eqs. 12–14 (task field `scale_energy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ScaleEnergy {
    /// The paper's f(γ) = ln(½(γ² + γ⁻²)) = ln cosh(2 ln γ) (Eq. 12).
    #[default]
    #[serde(rename = "lncosh")]
    LnCosh,
    /// f(γ) = 2 (ln γ)², convex in ln γ, equal to the paper's to second order at γ = 1; it
    /// grows without bound where ln cosh flattens out, so large stretches are spread more evenly.
    #[serde(rename = "log-square")]
    LogSquare,
}

impl ScaleEnergy {
    /// f(γ).
    #[inline]
    pub fn value(self, g: f64) -> f64 {
        match self {
            Self::LnCosh => scale_energy(g),
            Self::LogSquare => 2.0 * g.ln().powi(2),
        }
    }

    /// f'(γ).
    #[inline]
    pub fn derivative(self, g: f64) -> f64 {
        match self {
            Self::LnCosh => scale_energy_derivative(g),
            Self::LogSquare => 4.0 * g.ln() / g,
        }
    }

    /// f''(γ).
    #[inline]
    pub fn second_derivative(self, g: f64) -> f64 {
        match self {
            Self::LnCosh => scale_energy_second_derivative(g),
            Self::LogSquare => 4.0 * (1.0 - g.ln()) / (g * g),
        }
    }

    /// The name used in task JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::LnCosh => "lncosh",
            Self::LogSquare => "log-square",
        }
    }
}

/// Minimises Σ f(g_k) s.t. Σ a_k g_k = `target`, g > 0, by damped Newton on the KKT system
/// (Eqs. 12–14; see the module docs), from the feasible `g` given (updated in place).
/// `work` is scratch space of the same length. Allocation-free.
pub fn solve_scale_energy(a: &[f64], target: f64, g: &mut [f64], work: &mut [f64]) -> ScaleSolution {
    solve_scale_energy_with(ScaleEnergy::LnCosh, a, target, g, work)
}

/// [`solve_scale_energy`] with a chosen energy f (the same damped Newton iteration).
pub fn solve_scale_energy_with(f: ScaleEnergy, a: &[f64], target: f64, g: &mut [f64], work: &mut [f64]) -> ScaleSolution {
    let n = a.len();
    let energy = |g: &[f64]| g.iter().map(|&v| f.value(v)).sum::<f64>();
    let mut nu = 0.0;
    let mut converged = false;
    let mut iterations = 0;
    let mut e = energy(g);
    while iterations < MAX_NEWTON_ITERATIONS {
        // The equality-constrained Newton step δ = −H⁻¹(∇f − ν a), aᵀδ = 0, first with the exact
        // diagonal Hessian (fast near a local minimum, even where f is concave, as long as the
        // reduced Hessian is positive: then ∇fᵀδ = −δᵀHδ < 0), else with H floored at
        // HESSIAN_FLOOR (always a descent direction).
        let mut exact = true;
        let (mut residual, mut slope) = (0.0f64, 0.0);
        for attempt in 0..2 {
            let curvature = |g: f64| {
                let c = f.second_derivative(g);
                if attempt == 0 {
                    c
                } else {
                    c.max(HESSIAN_FLOOR)
                }
            };
            let (mut num, mut den) = (0.0, 0.0);
            for k in 0..n {
                let hk = curvature(g[k]);
                num += a[k] * f.derivative(g[k]) / hk;
                den += a[k] * a[k] / hk;
            }
            nu = if den != 0.0 && den.is_finite() { num / den } else { 0.0 };
            residual = 0.0;
            slope = 0.0;
            for k in 0..n {
                let r = f.derivative(g[k]) - nu * a[k];
                residual = residual.max(r.abs());
                work[k] = -r / curvature(g[k]);
                // ∇fᵀδ = (∇f − ν a)ᵀδ since aᵀδ = 0; this form has no cancellation near the solution.
                slope += r * work[k];
            }
            if attempt == 0 && !(slope < 0.0 && slope.is_finite() && den.is_finite() && den != 0.0) {
                exact = false;
                continue;
            }
            break;
        }
        if exact {
            // ν from the exact system is the KKT multiplier at a solution; report that residual.
            residual = (0..n).map(|k| (f.derivative(g[k]) - nu * a[k]).abs()).fold(0.0, f64::max);
        }
        let mut alpha_max = 1.0f64;
        for k in 0..n {
            if work[k] < 0.0 {
                alpha_max = alpha_max.min(0.95 * g[k] / -work[k]); // fraction to the boundary g = 0
            }
        }
        if residual < KKT_TOLERANCE {
            converged = true;
            break;
        }
        iterations += 1;
        if residual < NEWTON_REGION && exact && alpha_max == 1.0 {
            // Close to a strict local minimum the energy's change is below its rounding, so the
            // line search cannot see it: take the full Newton step (quadratic convergence).
            for k in 0..n {
                g[k] += work[k];
            }
            e = energy(g);
            continue;
        }
        let mut alpha = alpha_max;
        let mut accepted = false;
        for _ in 0..60 {
            let trial: f64 = (0..n).map(|k| f.value(g[k] + alpha * work[k])).sum();
            if trial <= e + 1e-4 * alpha * slope {
                for k in 0..n {
                    g[k] += alpha * work[k];
                }
                e = trial;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    // Remove the rounding drift of the constraint on the component with the largest |a_k|.
    if let Some(j) = (0..n).max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs())) {
        let drift = target - (0..n).map(|k| a[k] * g[k]).sum::<f64>();
        let fixed = g[j] + drift / a[j];
        if fixed > 0.0 && fixed.is_finite() {
            g[j] = fixed;
        }
    }
    ScaleSolution { multiplier: nu, iterations, converged }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn log_square_derivatives_match_finite_differences() {
        let f = ScaleEnergy::LogSquare;
        for g in [0.3, 0.9, 1.0, 1.5, 2.5, 4.0] {
            let h = 1e-6;
            assert_relative_eq!(f.derivative(g), (f.value(g + h) - f.value(g - h)) / (2.0 * h), epsilon = 1e-6);
            assert_relative_eq!(f.second_derivative(g), (f.derivative(g + h) - f.derivative(g - h)) / (2.0 * h), epsilon = 1e-5);
        }
    }

    #[test]
    fn energy_derivatives_match_finite_differences() {
        for g in [0.3, 0.9, 1.0, 1.5, 2.5, 4.0] {
            let h = 1e-6;
            assert_relative_eq!(scale_energy_derivative(g), (scale_energy(g + h) - scale_energy(g - h)) / (2.0 * h), epsilon = 1e-6);
            assert_relative_eq!(
                scale_energy_second_derivative(g),
                (scale_energy_derivative(g + h) - scale_energy_derivative(g - h)) / (2.0 * h),
                epsilon = 1e-5
            );
        }
        assert_eq!(scale_energy(1.0), 0.0);
    }

    proptest! {
        #[test]
        fn scale_energy_solution_meets_its_kkt_conditions(
            delta in prop::collection::vec(prop_oneof![-3.0..-0.2f64, 0.2..3.0f64], 2..6),
            factor in 0.3..1.6f64,
            shift in -1.0..1.0f64,
        ) {
            let total: f64 = delta.iter().sum();
            let target = factor * total + shift;
            let plan = axis_plan(&delta, target, 1e-9);
            let AxisPlan::Scale { kappa } = plan else { return Ok(()) };
            let a: Vec<f64> = delta.iter().map(|d| kappa * d).collect();
            let mut g = vec![0.0; a.len()];
            prop_assume!(feasible_start(&a, target, &mut g));
            let mut work = vec![0.0; a.len()];
            let sol = solve_scale_energy(&a, target, &mut g, &mut work);
            prop_assert!(sol.converged, "{sol:?}");
            // Primal feasibility, positivity, stationarity f'(g_k) = ν a_k.
            let c: f64 = a.iter().zip(&g).map(|(a, g)| a * g).sum();
            prop_assert!((c - target).abs() < 1e-9 * (1.0 + target.abs()));
            for k in 0..a.len() {
                prop_assert!(g[k] > 0.0);
                prop_assert!((scale_energy_derivative(g[k]) - sol.multiplier * a[k]).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn a_monotone_axis_starts_from_the_uniform_scaling() {
        let a = [-1.0, -2.0, -0.5];
        let mut g = [0.0; 3];
        // Shrinking (the target rise is smaller than the source's) must be feasible too.
        assert!(feasible_start(&a, -1.75, &mut g));
        assert_eq!(g, [0.5; 3]);
        assert!(feasible_start(&a, -7.0, &mut g));
        assert_eq!(g, [2.0; 3]);
    }

    #[test]
    fn target_equal_to_source_gives_gamma_one() {
        let a = [1.0, -0.5, 2.0];
        let mut g = [0.0; 3];
        assert!(feasible_start(&a, 2.5, &mut g));
        let mut w = [0.0; 3];
        solve_scale_energy(&a, 2.5, &mut g, &mut w);
        for v in g {
            assert_relative_eq!(v, 1.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn the_junction_quadratic_agrees_with_a_numeric_root() {
        let cov = |s: f64| DMatrix::from_row_slice(3, 3, &[s, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        for (p, s1, s2) in [(0.5, 4.0, 4.0), (0.3, 2.0, 9.0), (0.7, 16.0, 3.0)] {
            let gmm = Gmm::new(
                vec![p, 1.0 - p],
                vec![DVector::from_vec(vec![2.0, 0.0, 0.0]), DVector::from_vec(vec![10.0, 1.0, 1.0])],
                vec![cov(s1), cov(s2)],
            )
            .unwrap();
            let gmr = Gmr::new(&gmm);
            let mut beta = [0.0; 2];
            let tau = junction_time(&gmm, &gmr, 0, &mut beta).unwrap();
            // Bisection on β_0 − β_1 over [μ_0, μ_1].
            let f = |t: f64, b: &mut [f64]| {
                gmr.beta_into(t, b);
                b[0] - b[1]
            };
            let (mut lo, mut hi) = (2.0, 10.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid, &mut beta) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert_relative_eq!(tau, 0.5 * (lo + hi), epsilon = 1e-9);
        }
    }

    #[test]
    fn a_dominant_component_leaves_no_root_and_the_fallback_is_used() {
        // Component 0 is so heavy and wide that β_0 > β_1 on all of [μ_0, μ_1].
        let c0 = DMatrix::from_row_slice(3, 3, &[400.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let c1 = DMatrix::from_row_slice(3, 3, &[0.01, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let gmm = Gmm::new(
            vec![0.999, 0.001],
            vec![DVector::from_vec(vec![0.0, 0.0, 0.0]), DVector::from_vec(vec![1.0, 0.0, 0.0])],
            vec![c0, c1],
        )
        .unwrap();
        let gmr = Gmr::new(&gmm);
        let t = junction_time(&gmm, &gmr, 0, &mut [0.0; 2]).unwrap_err();
        assert!((0.0..=1.0).contains(&t));
    }

    #[test]
    fn junction_times_lie_between_adjacent_means_where_the_two_activations_meet() {
        let cov = |s: f64| DMatrix::from_row_slice(3, 3, &[s, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let gmm = Gmm::new(
            vec![0.2, 0.5, 0.3],
            vec![DVector::from_vec(vec![0.0, 0.0, 0.0]), DVector::from_vec(vec![5.0, 1.0, 0.0]), DVector::from_vec(vec![9.0, 0.0, 1.0])],
            vec![cov(2.0), cov(3.0), cov(1.0)],
        )
        .unwrap();
        let gmr = Gmr::new(&gmm);
        let taus = junction_times(&gmm, &gmr);
        assert_eq!(taus.len(), 2);
        let mut beta = [0.0; 3];
        for (k, tau) in taus.iter().enumerate() {
            let (lo, hi) = (gmm.means()[k][0], gmm.means()[k + 1][0]);
            assert!(lo < *tau && *tau < hi, "τ_{k} = {tau} outside [{lo}, {hi}]");
            gmr.beta_into(*tau, &mut beta);
            assert_relative_eq!(beta[k], beta[k + 1], epsilon = 1e-9);
        }
        let one = Gmm::new(vec![1.0], vec![DVector::from_vec(vec![0.0, 0.0, 0.0])], vec![cov(1.0)]).unwrap();
        assert!(junction_times(&one, &Gmr::new(&one)).is_empty());
    }
}
