//! Via-points anywhere: splitting a component so that every segment holds one (beyond the
//! paper; the mathematics is in `docs/exact-transfer.md` §2).
//!
//! A segment (t_a, t_b) between two via-points that holds no component's time mean cannot be
//! adapted by Eqs. 5–14. The component c with the largest activation β_c(τ*) at the segment's
//! centre τ* = (t_a + t_b)/2 is replaced by pieces on its regression line, each with the same
//! slope b = Σ_xt/Σ_tt and the same conditional covariance Σ_x|t = Σ_xx − b bᵀ Σ_tt, and a
//! narrower time variance s' (s = Σ_tt, a = τ* − μ_t):
//!
//! ```text
//! π_i = w_i π,   μ_t,i = μ_t + a_i,   μ_x,i = μ_x + b a_i,   Σ_xt,i = b s',   Σ_xx,i = Σ_x|t + b bᵀ s'
//! ```
//!
//! Of the two kinds below, the one whose piece at τ* is narrower is taken, among those that keep
//! the source within the tolerance ([`SplitKinds`]: `mkt` and `mkt-similarity` take the pair
//! only).
//!
//! **Quadrature split.** A Gaussian is a mixture of narrower ones,
//! N(t; μ, s) = ∫ N(t; μ + a', s − v) N(a'; 0, v) da', and the Gauss–Hermite rule of
//! [`QUADRATURE_NODES`] nodes x_i with weights w_i discretises it:
//!
//! ```text
//! a_i = x_i √v,   s' = s − v,   v = (a / x_anchor)²          (x_anchor = the first node above 0)
//! ```
//!
//! so one piece lies at τ*, inside the empty segment. The rule integrates polynomials up to
//! degree 2·5 − 1 exactly, so the pieces' time marginal keeps the first nine moments of the
//! original, and the source GMR mean changes only where the pieces overlap a neighbour.
//! Where the pair below must take a small ρ to keep the source (v = 0.54 a² > ρ s), the pieces
//! are the narrower, so the piece in the segment dominates it and the refinements need not
//! pull overlapping components apart to meet its via-points: that tug of war was what
//! inflated the target's GMR covariance (issue 23, item 2; docs/continuity.md,
//! "Conditioning"). It needs s' ≥ [`MIN_PIECE_SHARE`] · s, so a pair with ρ = 0.9 within the
//! tolerance (s' = 0.1 s) is always the narrower.
//!
//! **Pair split.** Two halves, the second at τ*:
//!
//! ```text
//! a_2 = a,   w_2 = min(1/2, ρ s / (ρ s + a_2²)),   w_1 = 1 − w_2,   a_1 = −w_2 a_2 / w_1,
//! s'  = s − (w_1 a_1² + w_2 a_2²)  (≥ (1 − ρ) s)
//! ```
//!
//! with ρ the first of [`VARIANCE_SHARES`] (0.9 down to 0.05) whose mixture keeps the source
//! GMR mean within the tolerance (else the last). The pair keeps the time marginal's mean and variance
//! (w_1 a_1 + w_2 a_2 = 0, s' + Σ w_i a_i² = s).
//!
//! Wherever the pieces dominate the GMR they give exactly the original conditional mean and
//! covariance (all predict the same line with the same spread). Only where they overlap
//! another component do the activations change a little (the pieces' time marginal is not
//! exactly Gaussian); max_t ‖ξ̂_split(t) − ξ̂(t)‖ ≤ ½ [`SPLIT_TOLERANCE`] × size on the output
//! grid bounds the change of the source GMR mean, which the tests check on the shipped
//! letters. Splitting repeats until no segment is empty (at most [`MAX_SPLITS`] splits per
//! via-point). The splits depend on the source and the via times only, never on the target
//! positions, so a drag does not change them.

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
/// The Gauss–Hermite rule of the quadrature split: nodes x_i (in units of √v) and weights w_i
/// for N(0, v), 5 points (Abramowitz & Stegun, Table 25.10, scaled from e^(−x²) to N(0, 1)).
pub const QUADRATURE_NODES: [(f64, f64); 5] = [
    (-2.856_970_013_872_806, 0.011_257_411_327_721),
    (-1.355_626_179_974_266, 0.222_075_922_005_613),
    (0.0, 0.533_333_333_333_333),
    (1.355_626_179_974_266, 0.222_075_922_005_613),
    (2.856_970_013_872_806, 0.011_257_411_327_721),
];
/// The least share s'/s of the time variance a quadrature piece keeps (else the pair split).
pub const MIN_PIECE_SHARE: f64 = 0.2;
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
    /// The pieces it was replaced by.
    pub pieces: usize,
}

/// Which splits [`split_for_segments`] may make.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplitKinds {
    /// The quadrature split where its pieces are narrower, else the pair (`auto`, `affine`).
    QuadratureOrPair,
    /// The pair split only (`mkt`, `mkt-similarity`: their per-segment maps of the paper's
    /// kind turned the quadrature pieces apart; `mkt-similarity`'s worst moved task went from
    /// 4.03 to 7.11 × the source's spread: docs/continuity.md, "Conditioning").
    Pair,
}

/// `gmm` with components split until every segment of `via_times` holds a component, and
/// the splits made (empty when none was needed: then the mixture is `gmm` itself). `grid` are
/// the times where the change of the GMR mean is measured, `size` the source's size, `kinds`
/// the splits allowed.
///
/// # Errors
/// [`TransferError::EmptySegment`] if a segment is still empty after [`MAX_SPLITS`] × M splits
/// (not expected for increasing via times).
pub fn split_for_segments(
    gmm: &Gmm,
    via_times: &[f64],
    grid: &[f64],
    size: f64,
    kinds: SplitKinds,
) -> Result<(Gmm, Vec<Split>), TransferError> {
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
        // Half the tolerance: a margin for times between the grid points.
        let mut within = |g: &Gmm| change(g) <= 0.5 * SPLIT_TOLERANCE * size;
        let (s, a) = (current.covariances()[c][(0, 0)], centre - current.means()[c][0]);
        // The narrowest pieces within the tolerance: the pair with the largest ρ that keeps it
        // (else the last), or the quadrature split where its pieces are narrower.
        let mut next = None;
        let (mut pair_ok, mut pair_variance) = (false, f64::INFINITY);
        for &rho in &VARIANCE_SHARES {
            let (halves, s_half) = pair_pieces(s, a, rho);
            let candidate = replace_by_pieces(&current, c, &halves, s_half).map_err(|_| err.clone())?;
            (pair_ok, pair_variance) = (within(&candidate), s_half);
            next = Some(candidate);
            if pair_ok {
                break;
            }
        }
        let quadrature =
            quadrature_pieces(s, a).filter(|&(_, s_piece)| kinds == SplitKinds::QuadratureOrPair && (!pair_ok || s_piece < pair_variance));
        if let Some((pieces, s_piece)) = quadrature {
            if let Some(q) = replace_by_pieces(&current, c, &pieces, s_piece).ok().filter(|q| within(q)) {
                next = Some(q);
            }
        }
        let next = next.ok_or(err)?;
        let pieces = next.n_components() + 1 - current.n_components();
        current = next;
        splits.push(Split { component: c, segment: seg, pieces });
    }
}

/// `gmm` with component `c` split into two halves, one with its time mean at `at`, with
/// variance share `rho` (see the module docs), components kept in time order.
///
/// # Errors
/// The mixture error if the result is not a valid mixture (not expected).
pub fn split_component(gmm: &Gmm, c: usize, at: f64, rho: f64) -> Result<Gmm, crate::gmm::FitError> {
    let (halves, s_half) = pair_pieces(gmm.covariances()[c][(0, 0)], at - gmm.means()[c][0], rho);
    replace_by_pieces(gmm, c, &halves, s_half)
}

/// `gmm` with component `c` replaced by the Gauss–Hermite pieces of [`QUADRATURE_NODES`], one at
/// `at` (see the module docs); `None` when the pieces would keep less than
/// [`MIN_PIECE_SHARE`] of the time variance (`at` too far out in the component's tail).
pub fn split_quadrature(gmm: &Gmm, c: usize, at: f64) -> Option<Gmm> {
    let (pieces, s_piece) = quadrature_pieces(gmm.covariances()[c][(0, 0)], at - gmm.means()[c][0])?;
    replace_by_pieces(gmm, c, &pieces, s_piece).ok()
}

/// The pair split of a component with time variance `s` whose second half lies `a` from its
/// time mean, with variance share `rho`: the halves (w_i, a_i) and their time variance s'.
fn pair_pieces(s: f64, a: f64, rho: f64) -> ([(f64, f64); 2], f64) {
    let w2 = (0.5f64).min(rho * s / (rho * s + a * a));
    let w1 = 1.0 - w2;
    let a1 = -w2 * a / w1;
    ([(w1, a1), (w2, a)], s - (w1 * a1 * a1 + w2 * a * a))
}

/// The quadrature split of a component with time variance `s` with a piece `a` from its time
/// mean: the pieces (w_i, a_i) and their time variance s' = s − v; `None` below
/// [`MIN_PIECE_SHARE`].
fn quadrature_pieces(s: f64, a: f64) -> Option<([(f64, f64); QUADRATURE_NODES.len()], f64)> {
    let anchor = QUADRATURE_NODES.iter().map(|&(x, _)| x).find(|&x| x > 0.0)?;
    let v = (a / anchor).powi(2);
    if v.is_nan() || s - v < MIN_PIECE_SHARE * s {
        return None;
    }
    // √v (the nodes are symmetric, so the sign of `a` only orders them).
    let sd = a / anchor;
    Some((QUADRATURE_NODES.map(|(x, w)| (w, x * sd)), s - v))
}

/// `gmm` with component `c` replaced by pieces (w_i, a_i) on its regression line with time
/// variance `s_piece` (module docs), components kept in time order.
fn replace_by_pieces(gmm: &Gmm, c: usize, pieces: &[(f64, f64)], s_piece: f64) -> Result<Gmm, crate::gmm::FitError> {
    let (mean, sigma, prior) = (&gmm.means()[c], &gmm.covariances()[c], gmm.priors()[c]);
    let n = mean.len();
    let s = sigma[(0, 0)];
    let b = DVector::from_fn(n - 1, |i, _| sigma[(i + 1, 0)] / s);
    let conditional = sigma.view((1, 1), (n - 1, n - 1)) - &b * b.transpose() * s;
    let piece = |a: f64| {
        let mut mu = mean.clone();
        mu[0] += a;
        for i in 1..n {
            mu[i] += b[i - 1] * a;
        }
        let mut cov = DMatrix::zeros(n, n);
        cov[(0, 0)] = s_piece;
        for i in 1..n {
            cov[(i, 0)] = b[i - 1] * s_piece;
            cov[(0, i)] = b[i - 1] * s_piece;
            for j in 1..n {
                cov[(i, j)] = conditional[(i - 1, j - 1)] + b[i - 1] * b[j - 1] * s_piece;
            }
        }
        crate::linalg::symmetrize(&mut cov);
        (mu, cov)
    };
    let mut parts: Vec<(f64, DVector<f64>, DMatrix<f64>)> = Vec::with_capacity(gmm.n_components() + pieces.len());
    for k in 0..gmm.n_components() {
        if k == c {
            for &(w, a) in pieces {
                let (m, cv) = piece(a);
                parts.push((w * prior, m, cv));
            }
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
    fn a_lone_component_quadrature_split_keeps_its_gmr_exactly_and_nine_time_moments() {
        let g = one_component();
        for at in [6.0, 7.3, 3.0] {
            let s = split_quadrature(&g, 0, at).expect("within the tail limit");
            assert_eq!(s.n_components(), QUADRATURE_NODES.len());
            assert!(s.time_means().iter().any(|&t| (t - at).abs() < 1e-12), "a piece at {at}");
            // Central moments of N(5, 4): 0, 4, 0, 3·4², 0, 15·4³, 0, 105·4⁴, 0.
            let exact = [0.0, 4.0, 0.0, 48.0, 0.0, 960.0, 0.0, 26880.0, 0.0];
            for (order, want) in (1..=9).zip(exact) {
                // E[(m + ε)^n] for ε ~ N(0, s') by the binomial sum of its central moments.
                let got: f64 = (0..s.n_components())
                    .map(|i| {
                        let (m, v) = (s.time_means()[i] - 5.0, s.covariances()[i][(0, 0)]);
                        let gauss = |j: u32| {
                            if j % 2 == 1 {
                                0.0
                            } else {
                                (1..j).step_by(2).map(|x| x as f64).product::<f64>() * v.powi(j as i32 / 2)
                            }
                        };
                        let binom = |n: u32, j: u32| (0..j).map(|x| (n - x) as f64 / (x + 1) as f64).product::<f64>();
                        s.priors()[i] * (0..=order).map(|j| binom(order, j) * m.powi((order - j) as i32) * gauss(j)).sum::<f64>()
                    })
                    .sum();
                assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "at {at}, moment {order}: {got} against {want}");
            }
            let (a, b) = (Gmr::new(&g), Gmr::new(&s));
            for i in 0..=40 {
                let t = i as f64 * 0.5;
                assert!((a.mean_at(t) - b.mean_at(t)).amax() < 1e-12, "t = {t}");
            }
        }
        // Too far out in the tail: a = 2.5 gives v = 3.40, s' = 0.6 = 0.15 s, below MIN_PIECE_SHARE.
        assert!(split_quadrature(&g, 0, 7.5).is_none());
    }

    #[test]
    fn every_segment_gets_a_component() {
        let g = one_component();
        let grid: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        let (s, splits) = split_for_segments(&g, &[0.0, 3.0, 4.0, 9.0, 10.0], &grid, 5.0, SplitKinds::QuadratureOrPair).unwrap();
        assert!(segment(&[0.0, 3.0, 4.0, 9.0, 10.0], &s.time_means()).is_ok());
        assert_eq!(s.n_components(), 1 + splits.iter().map(|sp| sp.pieces - 1).sum::<usize>());
    }
}
