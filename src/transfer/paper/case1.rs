//! Case 1: one component between two via-points (paper §3.3, Eqs. 5–9; ALGORITHM.md §5).
//!
//! For component k in segment (p_k, p_{k+1}), per spatial axis d:
//!
//! ```text
//! γ_d,k   = (p^tar_{k+1} − p^tar_k)_d / (p^src_{k+1} − p^src_k)_d          (Eq. 5)
//! A_k     = diag(1, γ_1,k, …, γ_D,k)                                       (Eq. 6)
//! Σ^tar_k = A_k Σ^src_k A_kᵀ                                               (Eq. 7)
//! κ_k     = sign(γ_k)                                                      (Eq. 8)
//! μ^tar_s,k = p^tar_k + κ_k ⊙ λ^f_k ⊙ 3 sqrt(diag Σ^tar_s,k)               (Eq. 9)
//! ```
//!
//! Since sqrt(Σ^tar_dd) = |γ_d| σ_d and λ^f = (μ^src − p^src_k)/(3σ), Eq. 9 is the per-axis
//! scaling μ^tar_s = p^tar_k + γ ⊙ (μ^src_s − p^src_k) about the first via-point, which is how
//! it is computed ([`super::super::map::ComponentMap`]); [`eq9_lambda_form`] is the paper's form, kept
//! for the test that the two agree.
//!
//! **Degenerate axes (beyond the paper).** When |Δ^src_d| is below [`DEGENERATE_FRACTION`] of
//! the whole source reproduction's extent on d, Eq. 5 divides by ~0. Then γ_d = 1 and the
//! component gets the time-shear x_d ← x_d + (Δ^tar_d − Δ^src_d)(t − t_k)/(t_{k+1} − t_k), an
//! affine map of ξ, so the segment still carries the target's rise; the caller reports a
//! warning.

use super::super::map::{ComponentMap, Vec3};

/// A segment axis is degenerate when its source extent is below this fraction of the source
/// reproduction's extent on that axis.
pub const DEGENERATE_FRACTION: f64 = 0.02;

/// The Case-1 map of a segment and which axes fell back to the time-shear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case1Map {
    /// The map (anchored at p^src_k → p^tar_k, t_k).
    pub map: ComponentMap,
    /// Axes handled by the time-shear fallback.
    pub degenerate: [bool; 3],
}

/// Eqs. 5–9 for a segment from (p^src_a, p^src_b) to (p^tar_a, p^tar_b) over [t_a, t_b];
/// `tol[d]` is the degenerate-axis threshold on |Δ^src_d|.
#[allow(clippy::too_many_arguments)]
pub fn case1_map(d: usize, src_a: &Vec3, src_b: &Vec3, tar_a: &Vec3, tar_b: &Vec3, t_a: f64, t_b: f64, tol: &Vec3) -> Case1Map {
    let mut gamma = [1.0; 3];
    let mut h = [0.0; 3];
    let mut degenerate = [false; 3];
    let dt = t_b - t_a;
    for i in 0..d {
        let ds = src_b[i] - src_a[i];
        let dtar = tar_b[i] - tar_a[i];
        if ds.abs() > tol[i] {
            gamma[i] = dtar / ds; // Eq. (5)
        } else {
            degenerate[i] = true;
            // γ = 1 plus the time-shear that carries the target's rise across the segment.
            h[i] = if dt > 0.0 { (dtar - ds) / dt } else { 0.0 };
        }
    }
    Case1Map { map: ComponentMap::diagonal(d, &gamma, &h, src_a, tar_a, t_a), degenerate }
}

/// κ = sign(γ) per axis (Eq. 8), with sign(0) = +1.
pub fn kappa(gamma: f64) -> f64 {
    if gamma < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// The paper's form of Eq. 9: μ^tar_s = p^tar_k + κ ⊙ λ^f ⊙ 3 sqrt(diag Σ^tar_s).
pub fn eq9_lambda_form(d: usize, tar_a: &Vec3, kappa: &Vec3, lambda_f: &Vec3, sigma_tar_diag: &Vec3) -> Vec3 {
    let mut mu = [0.0; 3];
    for i in 0..d {
        mu[i] = tar_a[i] + kappa[i] * lambda_f[i] * 3.0 * sigma_tar_diag[i].sqrt();
        // Eq. (9)
    }
    mu
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    proptest! {
        #[test]
        fn eq9_equals_its_lambda_form(
            g in prop::array::uniform2(prop_oneof![-3.0..-0.1f64, 0.1..3.0f64]),
            mu in prop::array::uniform2(-5.0..5.0f64),
            pa in prop::array::uniform2(-5.0..5.0f64),
            ta in prop::array::uniform2(-5.0..5.0f64),
            rho in -0.9..0.9f64,
        ) {
            let sigma = DMatrix::from_row_slice(3, 3, &[4.0, 0.5, 0.2, 0.5, 2.0, rho * 2f64.sqrt() * 1.5, 0.2, rho * 2f64.sqrt() * 1.5, 2.25]);
            let mean = DVector::from_vec(vec![3.0, mu[0], mu[1]]);
            let src_a = [pa[0], pa[1], 0.0];
            // A target segment whose γ is g: p^tar_b = p^tar_a + g ⊙ Δ^src with Δ^src = (1, −2).
            let src_b = [pa[0] + 1.0, pa[1] - 2.0, 0.0];
            let tar_a = [ta[0], ta[1], 0.0];
            let tar_b = [ta[0] + g[0], ta[1] - 2.0 * g[1], 0.0];
            let c = case1_map(2, &src_a, &src_b, &tar_a, &tar_b, 0.0, 6.0, &[1e-9; 3]);
            let (mu_t, sig_t) = c.map.apply_component(&mean, &sigma);
            let lambda_f = [(mu[0] - pa[0]) / (3.0 * 2f64.sqrt()), (mu[1] - pa[1]) / (3.0 * 1.5), 0.0];
            let k = [kappa(g[0]), kappa(g[1]), 0.0];
            let lam = eq9_lambda_form(2, &tar_a, &k, &lambda_f, &[sig_t[(1, 1)], sig_t[(2, 2)], 0.0]);
            prop_assert!((lam[0] - mu_t[1]).abs() < 1e-9 && (lam[1] - mu_t[2]).abs() < 1e-9);
            // λ^f and λ^b are kept up to κ.
            let lf_tar = (mu_t[1] - tar_a[0]) / (3.0 * sig_t[(1, 1)].sqrt());
            prop_assert!((lf_tar - k[0] * lambda_f[0]).abs() < 1e-9);
            let lb_src = (src_b[1] - mu[1]) / (3.0 * 1.5);
            let lb_tar = (tar_b[1] - mu_t[2]) / (3.0 * sig_t[(2, 2)].sqrt());
            prop_assert!((lb_tar - k[1] * lb_src).abs() < 1e-9);
        }
    }

    #[test]
    fn a_flat_axis_gets_the_time_shear() {
        // Δ^src_y = 0: γ_y = 1 and y rises by the target's 3 over the 10 time units.
        let c = case1_map(2, &[0.0, 1.0, 0.0], &[4.0, 1.0, 0.0], &[0.0, 1.0, 0.0], &[8.0, 4.0, 0.0], 0.0, 10.0, &[0.1; 3]);
        assert_eq!(c.degenerate, [false, true, false]);
        let end = c.map.apply(2, 10.0, &[4.0, 1.0, 0.0]);
        assert_relative_eq!(end[0], 8.0);
        assert_relative_eq!(end[1], 4.0);
    }
}
