//! Metrics, computed for every method on the same task (ALGORITHM.md §8).
//!
//! - **Via-point error**: mean and max of ‖p^tar_m − ξ̂(t_m)‖ over the real via-points.
//! - **Shape distance**: the Procrustes disparity of the reproduction to the source
//!   reproduction, both sampled at the same times: centre both, scale each to unit Frobenius
//!   norm, align by the optimal orthogonal map (rotation or reflection) and uniform scale (SVD
//!   of the D × D cross-covariance); the disparity is the residual sum of squares
//!   `1 − (Σ_i σ_i)²` ∈ [0, 1] (0 = same shape up to a similarity, mirror images included), as
//!   `scipy.spatial.procrustes`, whose orthogonal Procrustes step also allows reflections. A
//!   mirrored target via-point set asks for the mirrored letter, which then scores 0.
//! - **Jerk**: the normalised integrated squared jerk `J = (T⁵ / L²) ∫₀ᵀ ‖d³x/dt³‖² dt`, T the
//!   duration and L the path length of the trajectory itself: dimensionless, so it compares
//!   shapes of any size and speed (720 for a minimum-jerk straight line, whatever its
//!   length and duration; 0 for a point). The third derivative is the third finite
//!   difference of the uniformly sampled trajectory and the integral the rectangle rule.
//! - **Correction** (with `exact`): max_k ‖Δμ_k‖ / size of the exact refinement's mean
//!   shifts, and `correction_slope`, max_k σ_t,k ‖Δb_k‖ / size of its slope shifts
//!   (size = the bounding-box diagonal of the source reproduction). For `auto` with its shape
//!   fit (docs/auto-method.md) these are the shape fit's shifts, which also reshape the motion
//!   towards the shape-kept deformation, so they are larger than a minimum-norm correction and
//!   not comparable with other methods' (the larger of the fit's and the polish's, which is at
//!   rounding level).
//! - **Run time** in milliseconds, measured by the caller (CLI, bindings): the core reads no
//!   clock (`std::time::Instant` panics on wasm32-unknown-unknown).

use nalgebra::DMatrix;
use serde::Serialize;

use crate::linalg::argsort_by_key;

/// The metrics of one method on one task.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Metrics {
    /// Mean via-point error.
    pub via_error_mean: f64,
    /// Largest via-point error.
    pub via_error_max: f64,
    /// Procrustes disparity to the source reproduction.
    pub shape_distance: f64,
    /// Normalised integrated squared jerk.
    pub jerk: f64,
    /// Size of the exact via-point refinement: max_k ‖Δμ_k‖ / size (0 without `exact`).
    pub correction: f64,
    /// Its slope part: max_k σ_t,k ‖Δb_k‖ / size (0 without `exact`).
    pub correction_slope: f64,
    /// Run time in milliseconds (0 until the caller fills it in).
    pub time_ms: f64,
}

/// max_t of the largest standard deviation of the GMR covariance Σ̂(t), over the bounding-box
/// diagonal of the mean: the relative spread of a reproduction (issue 23's conditioning
/// measure; docs/continuity.md).
pub fn relative_spread(r: &crate::gmr::Reproduction) -> f64 {
    let size = bounding_diagonal(&r.mean);
    let top = r.covariance.iter().map(|c| c.symmetric_eigenvalues().max().max(0.0).sqrt()).fold(0.0, f64::max);
    top / size
}

/// The spread ratio of issue 23's conditioning bound: the target's [`relative_spread`] over the
/// source's (docs/continuity.md, "Conditioning").
pub fn spread_ratio(target: &crate::gmr::Reproduction, source: &crate::gmr::Reproduction) -> f64 {
    relative_spread(target) / relative_spread(source)
}

/// The diagonal of the bounding box of the rows of `x`.
pub fn bounding_diagonal(x: &DMatrix<f64>) -> f64 {
    (0..x.ncols())
        .map(|j| {
            let c = x.column(j);
            (c.max() - c.min()).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// Mean and max of ‖target_m − predicted_m‖ (rows of `n × D` matrices).
pub fn via_error(targets: &DMatrix<f64>, predicted: &DMatrix<f64>) -> (f64, f64) {
    let n = targets.nrows();
    if n == 0 {
        return (0.0, 0.0);
    }
    let errs = (0..n).map(|i| (targets.row(i) - predicted.row(i)).norm());
    let (sum, max) = errs.fold((0.0, 0.0f64), |(s, m), e| (s + e, m.max(e)));
    (sum / n as f64, max)
}

/// Procrustes disparity between two `n × D` point sets (see the module docs).
pub fn procrustes_disparity(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let centre = |m: &DMatrix<f64>| {
        let mut c = m.clone();
        for j in 0..m.ncols() {
            let mean = m.column(j).mean();
            c.column_mut(j).add_scalar_mut(-mean);
        }
        let norm = c.norm();
        (c, norm)
    };
    let (x, nx) = centre(a);
    let (y, ny) = centre(b);
    let tiny = 1e-12 * (nx.max(ny)).max(f64::MIN_POSITIVE);
    if nx <= tiny || ny <= tiny {
        return if nx <= tiny && ny <= tiny { 0.0 } else { 1.0 };
    }
    let m = (x / nx).transpose() * (y / ny);
    // The optimal orthogonal map (rotation or reflection) is U Vᵀ; its trace term is Σ σ_i
    // (summed largest first, as before reflections were allowed: the same bits when U Vᵀ is a
    // rotation, tests/transfer_golden.rs).
    let s = nalgebra::SVD::new_unordered(m, true, true).singular_values;
    let trace: f64 = argsort_by_key(s.len(), |i| -s[i]).into_iter().map(|i| s[i]).sum();
    (1.0 - trace * trace).clamp(0.0, 1.0)
}

/// Normalised integrated squared jerk of an `n × D` trajectory sampled uniformly at `t`.
pub fn normalised_jerk(t: &[f64], x: &DMatrix<f64>) -> f64 {
    let n = t.len();
    if n < 4 {
        return 0.0;
    }
    let duration = t[n - 1] - t[0];
    let dt = duration / (n - 1) as f64;
    let length: f64 = (1..n).map(|i| (x.row(i) - x.row(i - 1)).norm()).sum();
    if duration.is_nan() || duration <= 0.0 || length <= 1e-12 * (1.0 + x.amax()) {
        return 0.0;
    }
    let mut integral = 0.0;
    for i in 0..n - 3 {
        let j = (x.row(i + 3) - 3.0 * x.row(i + 2) + 3.0 * x.row(i + 1) - x.row(i)) / (dt * dt * dt);
        integral += j.norm_squared() * dt;
    }
    let v = duration.powi(5) / (length * length) * integral;
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn procrustes_ignores_similarity_and_sees_shape() {
        let a = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 0.0, 1.0]);
        // Rotated by 30°, scaled by 3, shifted.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let b =
            DMatrix::from_fn(4, 2, |i, j| 3.0 * if j == 0 { c * a[(i, 0)] - s * a[(i, 1)] } else { s * a[(i, 0)] + c * a[(i, 1)] } + 5.0);
        assert!(procrustes_disparity(&a, &b) < 1e-12);
        // A mirror image is the same shape (as in scipy.spatial.procrustes).
        let mirrored = DMatrix::from_fn(4, 2, |i, j| if j == 0 { -a[(i, 0)] } else { a[(i, 1)] });
        assert!(procrustes_disparity(&a, &mirrored) < 1e-12);
        // Reference value: scipy 1.17.1, `scipy.spatial.procrustes(a, b)[2]` for this shear of a
        // (printed 0.08602150537634407).
        let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 1.0, 0.5, 1.5, 2.0, 0.0, 1.0]);
        assert_relative_eq!(procrustes_disparity(&a, &b), 0.08602150537634407, max_relative = 1e-12);
    }

    #[test]
    fn minimum_jerk_line_has_jerk_one_over_720() {
        // x(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on a straight line: ∫ x‴² = 720 for unit T and L.
        let n = 4001;
        let t: Vec<f64> = (0..n).map(|i| 2.0 * i as f64 / (n - 1) as f64).collect();
        let x = DMatrix::from_fn(n, 2, |i, j| {
            let tau = t[i] / 2.0;
            let s = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
            if j == 0 {
                3.0 * s
            } else {
                4.0 * s
            }
        });
        assert_relative_eq!(normalised_jerk(&t, &x), 720.0, max_relative = 1e-2);
    }
}
