//! Via-points anywhere: splitting a component so that every segment holds one (beyond the
//! paper; the mathematics is in `docs/exact-transfer.md` §2).
//!
//! A segment (t_a, t_b) between two via-points that holds no component's time mean cannot be
//! adapted by Eqs. 5–14. The component c with the largest activation β_c(τ*) at the segment's
//! centre τ* = (t_a + t_b)/2 is replaced by two halves on its regression line, with the same
//! slope b = Σ_xt/Σ_tt and the same conditional covariance Σ_x|t = Σ_xx − b bᵀ Σ_tt:
//!
//! ```text
//! a_2 = τ* − μ_t,            w_2 = min(1/2, ρ s / (ρ s + a_2²)),   w_1 = 1 − w_2,   a_1 = −w_2 a_2 / w_1
//! π_i = w_i π,   μ_t,i = μ_t + a_i,   μ_x,i = μ_x + b a_i,
//! s'  = s − (w_1 a_1² + w_2 a_2²)  (≥ (1 − ρ) s),     Σ_xt,i = b s',     Σ_xx,i = Σ_x|t + b bᵀ s'
//! ```
//!
//! with s = Σ_tt and ρ the first of [`VARIANCE_SHARES`] (0.9 down to 0.05) whose mixture keeps
//! max_t ‖ξ̂_split(t) − ξ̂(t)‖ ≤ ½ [`SPLIT_TOLERANCE`] × size on the output grid. The pair's time marginal keeps the mean and the
//! variance of the original (w_1 a_1 + w_2 a_2 = 0, s' + Σ w_i a_i² = s), and wherever the
//! pair dominates the GMR it gives exactly the original conditional mean and covariance (both
//! halves predict the same line with the same spread). Only where the pair overlaps another
//! component do the activations change a little (the pair's time marginal is not exactly
//! Gaussian); [`SPLIT_TOLERANCE`] bounds the change of the source GMR mean, relative to the
//! size, that the tests check on the shipped letters. Half 2 lies at τ*, inside the empty
//! segment; splitting repeats until no segment is empty (at most [`MAX_SPLITS`] splits).

use nalgebra::{DMatrix, DVector};

use super::error::TransferError;
use super::paper::segments::segment;
use crate::gmm::Gmm;
use crate::gmr::Gmr;
use crate::linalg::argsort_by_key;

/// The shares ρ of the time variance that a split may move into the halves' separation, tried
/// in this order: the first whose mixture keeps the source GMR mean within [`SPLIT_TOLERANCE`]
/// is taken (a large ρ localises the halves, which the exact refinement needs; a small ρ keeps
/// the source closest), else the last.
pub const VARIANCE_SHARES: [f64; 6] = [0.9, 0.6, 0.4, 0.25, 0.1, 0.05];
/// Bound on max_t |Δ GMR mean| / size of the source after the splits (tested).
pub const SPLIT_TOLERANCE: f64 = 0.005;
/// Most splits per task, relative to the number of via-points.
pub const MAX_SPLITS: usize = 4;

/// One split: the component (index in the mixture before that split) and the segment it serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Split {
    /// The component split.
    pub component: usize,
    /// The segment that held no component.
    pub segment: usize,
}

/// `gmm` with components split until every segment of `via_times` holds a component, and
/// the splits made (empty when none was needed: then the mixture is `gmm` itself). `grid` are
/// the times where the change of the GMR mean is measured, `size` the source's size.
///
/// # Errors
/// [`TransferError::EmptySegment`] if a segment is still empty after [`MAX_SPLITS`] × M splits
/// (not expected for increasing via times).
pub fn split_for_segments(gmm: &Gmm, via_times: &[f64], grid: &[f64], size: f64) -> Result<(Gmm, Vec<Split>), TransferError> {
    let d = gmm.spatial_dim();
    let mut original = vec![0.0; grid.len() * d];
    Gmr::new(gmm).means_into(grid, &mut original);
    let mut trial = vec![0.0; grid.len() * d];
    let mut change = |g: &Gmm| {
        Gmr::new(g).means_into(grid, &mut trial);
        trial
            .chunks_exact(d)
            .zip(original.chunks_exact(d))
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    };
    let mut current = gmm.clone();
    let mut splits = Vec::new();
    loop {
        let err = match segment(via_times, &current.time_means()) {
            Ok(_) => return Ok((current, splits)),
            Err(e) => e,
        };
        let TransferError::EmptySegment { segment: seg, t_before, t_after, .. } = err else { return Err(err) };
        if splits.len() >= MAX_SPLITS * via_times.len() {
            return Err(err);
        }
        let centre = 0.5 * (t_before + t_after);
        let mut beta = vec![0.0; current.n_components()];
        Gmr::new(&current).beta_into(centre, &mut beta);
        let c = (0..beta.len()).max_by(|&a, &b| beta[a].total_cmp(&beta[b])).unwrap_or(0);
        let mut next = None;
        for &rho in &VARIANCE_SHARES {
            let candidate = split_component(&current, c, centre, rho).map_err(|_| err.clone())?;
            let ok = change(&candidate) <= 0.5 * SPLIT_TOLERANCE * size; // half: a margin for times between the grid points
            next = Some(candidate);
            if ok {
                break;
            }
        }
        current = next.ok_or(err)?;
        splits.push(Split { component: c, segment: seg });
    }
}

/// `gmm` with component `c` split into two halves, one with its time mean at `at`, with
/// variance share `rho` (see the module docs), components kept in time order.
///
/// # Errors
/// The mixture error if the result is not a valid mixture (not expected).
pub fn split_component(gmm: &Gmm, c: usize, at: f64, rho: f64) -> Result<Gmm, crate::gmm::FitError> {
    let (mean, sigma, prior) = (&gmm.means()[c], &gmm.covariances()[c], gmm.priors()[c]);
    let n = mean.len();
    let s = sigma[(0, 0)];
    let b = DVector::from_fn(n - 1, |i, _| sigma[(i + 1, 0)] / s);
    let conditional = sigma.view((1, 1), (n - 1, n - 1)) - &b * b.transpose() * s;
    let a2 = at - mean[0];
    let w2 = (0.5f64).min(rho * s / (rho * s + a2 * a2));
    let w1 = 1.0 - w2;
    let a1 = -w2 * a2 / w1;
    let s_half = s - (w1 * a1 * a1 + w2 * a2 * a2);
    let half = |a: f64| {
        let mut mu = mean.clone();
        mu[0] += a;
        for i in 1..n {
            mu[i] += b[i - 1] * a;
        }
        let mut cov = DMatrix::zeros(n, n);
        cov[(0, 0)] = s_half;
        for i in 1..n {
            cov[(i, 0)] = b[i - 1] * s_half;
            cov[(0, i)] = b[i - 1] * s_half;
            for j in 1..n {
                cov[(i, j)] = conditional[(i - 1, j - 1)] + b[i - 1] * b[j - 1] * s_half;
            }
        }
        crate::linalg::symmetrize(&mut cov);
        (mu, cov)
    };
    let mut parts: Vec<(f64, DVector<f64>, DMatrix<f64>)> = Vec::with_capacity(gmm.n_components() + 1);
    for k in 0..gmm.n_components() {
        if k == c {
            let (m1, c1) = half(a1);
            let (m2, c2) = half(a2);
            parts.push((w1 * prior, m1, c1));
            parts.push((w2 * prior, m2, c2));
        } else {
            parts.push((gmm.priors()[k], gmm.means()[k].clone(), gmm.covariances()[k].clone()));
        }
    }
    let order = argsort_by_key(parts.len(), |i| parts[i].1[0]);
    let mut parts: Vec<Option<_>> = parts.into_iter().map(Some).collect();
    let (mut priors, mut means, mut covs) = (Vec::new(), Vec::new(), Vec::new());
    for (p, m, s) in order.into_iter().filter_map(|i| parts[i].take()) {
        priors.push(p);
        means.push(m);
        covs.push(s);
    }
    Gmm::new(priors, means, covs)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn one_component() -> Gmm {
        let mean = DVector::from_vec(vec![5.0, 1.0, 2.0]);
        let cov = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, -0.5, 1.0, 1.0, 0.1, -0.5, 0.1, 0.5]);
        Gmm::new(vec![1.0], vec![mean], vec![cov]).unwrap()
    }

    #[test]
    fn a_lone_component_split_keeps_its_gmr_exactly_and_its_time_moments() {
        let g = one_component();
        for at in [5.5, 7.0, 12.0] {
            let s = split_component(&g, 0, at, 0.5).unwrap();
            assert_eq!(s.n_components(), 2);
            let (p, m) = (s.priors(), s.time_means());
            let mean: f64 = p[0] * m[0] + p[1] * m[1];
            let var: f64 = (0..2).map(|i| p[i] * (s.covariances()[i][(0, 0)] + (m[i] - 5.0).powi(2))).sum();
            assert!((mean - 5.0).abs() < 1e-12 && (var - 4.0).abs() < 1e-12, "at {at}: {mean} {var}");
            assert!(m.iter().any(|&t| (t - at).abs() < 1e-12));
            let (a, b) = (Gmr::new(&g), Gmr::new(&s));
            for i in 0..=40 {
                let t = i as f64 * 0.5;
                let (ma, mb) = (a.mean_at(t), b.mean_at(t));
                assert!((ma - mb).amax() < 1e-12, "t = {t}");
            }
        }
    }

    #[test]
    fn every_segment_gets_a_component() {
        let g = one_component();
        let grid: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        let (s, splits) = split_for_segments(&g, &[0.0, 3.0, 4.0, 9.0, 10.0], &grid, 5.0).unwrap();
        assert!(segment(&[0.0, 3.0, 4.0, 9.0, 10.0], &s.time_means()).is_ok());
        assert_eq!(s.n_components(), 1 + splits.len());
    }
}
