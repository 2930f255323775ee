//! Via-points anywhere: splitting a component so that every segment holds one, and refining
//! components that are wider than the segments they take part in (beyond the paper; the
//! mathematics is in `docs/exact-transfer.md` §2 and §3).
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
//!
//! **Resolution split** ([`split_for_resolution`], `auto` with exact via-points). A component
//! whose time standard deviation exceeds [`RESOLUTION_GAP_RATIO`] × the shortest segment it
//! takes part in is replaced by a Gaussian comb of the same form: N(t; μ, s) = N(·; 0, v) *
//! N(·; μ, s') sampled at a_i = i h,
//!
//! ```text
//! w_i ∝ N(a_i; 0, v),   |a_i| ≤ 3.5 √v,   s' = 0.08 s,   v = s − s',   h = 1.25 √s'
//! ```
//!
//! (21 pieces; by Poisson summation the time density's relative error is about
//! 2 exp(−2π² s' v / ((v + s') h²)) ≈ 2e-5, plus the 4.7e-4 of the mass beyond the reach). Narrow pieces let
//! the exact refinement bend the mean between via-points closer in time than the components are
//! wide without pulling whole components apart, which inflated the target's GMR covariance
//! (issue 23, item 2).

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
    /// The segment that held no component (a resolution split: the shortest it takes part in).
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
    replace_components(gmm, &[Replacement { component: c, pieces, s_piece }]).map(|(g, _)| g)
}

/// One component to replace: its pieces (w_i, a_i) and their time variance.
struct Replacement<'a> {
    component: usize,
    pieces: &'a [(f64, f64)],
    s_piece: f64,
}

/// `gmm` with each listed component `c` replaced by its pieces (w_i, a_i) on its regression
/// line with time variance `s_piece` (module docs), components kept in time order, and for each
/// component of the result the component of `gmm` it came from.
#[inline(never)]
fn replace_components(gmm: &Gmm, replaced: &[Replacement<'_>]) -> Result<(Gmm, Vec<usize>), crate::gmm::FitError> {
    let piece = |c: usize, a: f64, s_piece: f64| {
        let (mean, sigma) = (&gmm.means()[c], &gmm.covariances()[c]);
        let n = mean.len();
        let s = sigma[(0, 0)];
        let b = DVector::from_fn(n - 1, |i, _| sigma[(i + 1, 0)] / s);
        let conditional = sigma.view((1, 1), (n - 1, n - 1)) - &b * b.transpose() * s;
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
    let mut parts: Vec<(f64, DVector<f64>, DMatrix<f64>, usize)> = Vec::with_capacity(gmm.n_components());
    for k in 0..gmm.n_components() {
        if let Some(r) = replaced.iter().find(|r| r.component == k) {
            for &(w, a) in r.pieces {
                let (m, cv) = piece(k, a, r.s_piece);
                parts.push((w * gmm.priors()[k], m, cv, k));
            }
        } else {
            parts.push((gmm.priors()[k], gmm.means()[k].clone(), gmm.covariances()[k].clone(), k));
        }
    }
    let order = argsort_by_key(parts.len(), |i| parts[i].1[0]);
    let mut parts: Vec<Option<_>> = parts.into_iter().map(Some).collect();
    let (mut priors, mut means, mut covs, mut parents) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (p, m, s, k) in order.into_iter().filter_map(|i| parts[i].take()) {
        priors.push(p);
        means.push(m);
        covs.push(s);
        parents.push(k);
    }
    Ok((Gmm::new(priors, means, covs)?, parents))
}

/// The time-variance share s'/s of a resolution piece ([`split_for_resolution`]): pieces of
/// 0.28 × the width (with 0.1 and 0.12, I's close via-points reached 3.19 and 3.26, over the
/// bound of 3; docs/exact-transfer.md §3).
pub const RESOLUTION_SHARE: f64 = 0.08;
/// The spacing h of the resolution pieces, in units of their time standard deviation √s'.
pub const RESOLUTION_SPACING: f64 = 1.25;
/// The resolution pieces reach this many √v either side of the component's time mean.
pub const RESOLUTION_REACH: f64 = 3.5;
/// A component takes part in a segment where its activation reaches this at the segment's
/// ends or centre.
pub const RESOLUTION_ACTIVE: f64 = 0.05;
/// A component is refined when its time standard deviation exceeds this × the shortest segment
/// it takes part in.
pub const RESOLUTION_GAP_RATIO: f64 = 0.7;

/// What [`split_for_resolution`] made: the mixture, the splits, and for each of its components
/// the blend of the given mixture's maps it takes.
#[derive(Debug, Clone)]
pub struct Resolution {
    /// The refined mixture (the model's own when nothing was refined).
    pub gmm: Gmm,
    /// One per refined component: the component, the shortest segment it takes part in, its pieces.
    pub splits: Vec<Split>,
    /// For each component of `gmm`, the components of the mixture given whose maps it takes and
    /// their weights: a component kept whole its own; a piece the activations β_k(μ_t) of the
    /// given mixture at its time mean (those ≥ [`MAP_SHARE_MIN`], renormalised), so a piece far
    /// out in its parent's tail follows the segment it lies in, and neighbouring pieces blend.
    pub maps: Vec<Vec<(usize, f64)>>,
}

/// The least activation with which a component lends its map to a piece.
pub const MAP_SHARE_MIN: f64 = 1e-3;

/// `gmm` with every component wider in time than [`RESOLUTION_GAP_RATIO`] × the shortest
/// segment of `via_times` it takes part in replaced by the narrower pieces of a Gaussian comb
/// on its regression line (docs/exact-transfer.md §3). Depends on the source and the via times
/// only, so a drag does not change it.
///
/// # Errors
/// [`TransferError::InvalidTarget`] if the pieces are not a valid mixture (not expected).
pub fn split_for_resolution(gmm: &Gmm, via_times: &[f64]) -> Result<Resolution, TransferError> {
    let k = gmm.n_components();
    let gmr = Gmr::new(gmm);
    let mut beta = vec![0.0; k];
    // For each component, the shortest segment it takes part in.
    let mut shortest: Vec<Option<(usize, f64)>> = vec![None; k];
    for (j, w) in via_times.windows(2).enumerate() {
        let gap = w[1] - w[0];
        for t in [w[0], 0.5 * (w[0] + w[1]), w[1]] {
            gmr.beta_into(t, &mut beta);
            for c in 0..k {
                if beta[c] >= RESOLUTION_ACTIVE && shortest[c].is_none_or(|(_, g)| gap < g) {
                    shortest[c] = Some((j, gap));
                }
            }
        }
    }
    let mut combs = Vec::new();
    let mut splits = Vec::new();
    for (c, found) in shortest.iter().enumerate() {
        let s = gmm.covariances()[c][(0, 0)];
        let Some((segment, gap)) = *found else { continue };
        if s.sqrt() <= RESOLUTION_GAP_RATIO * gap {
            continue;
        }
        let (pieces, s_piece) = comb_pieces(s);
        splits.push(Split { component: c, segment, pieces: pieces.len() });
        combs.push((c, pieces, s_piece));
    }
    if combs.is_empty() {
        return Ok(Resolution { gmm: gmm.clone(), splits, maps: (0..k).map(|c| vec![(c, 1.0)]).collect() });
    }
    let replaced: Vec<Replacement<'_>> = combs.iter().map(|(c, p, s)| Replacement { component: *c, pieces: p, s_piece: *s }).collect();
    let (refined, parents) = replace_components(gmm, &replaced).map_err(|e| TransferError::InvalidTarget(e.to_string()))?;
    let maps = parents
        .iter()
        .zip(refined.time_means())
        .map(|(&parent, t)| {
            if !combs.iter().any(|(c, ..)| *c == parent) {
                return vec![(parent, 1.0)];
            }
            gmr.beta_into(t, &mut beta);
            let lent: Vec<(usize, f64)> = (0..k).filter(|&j| beta[j] >= MAP_SHARE_MIN).map(|j| (j, beta[j])).collect();
            let total: f64 = lent.iter().map(|l| l.1).sum();
            lent.into_iter().map(|(j, b)| (j, b / total)).collect()
        })
        .collect();
    Ok(Resolution { gmm: refined, splits, maps })
}

/// The comb of a component with time variance `s`: pieces (w_i, a_i) at a_i = i h,
/// |a_i| ≤ [`RESOLUTION_REACH`] √v, with w_i ∝ N(a_i; 0, v), and their time variance
/// s' = [`RESOLUTION_SHARE`] s (v = s − s', h = [`RESOLUTION_SPACING`] √s').
fn comb_pieces(s: f64) -> (Vec<(f64, f64)>, f64) {
    let s_piece = RESOLUTION_SHARE * s;
    let v = s - s_piece;
    let h = RESOLUTION_SPACING * s_piece.sqrt();
    let n = (RESOLUTION_REACH * v.sqrt() / h).ceil() as i64;
    let weights: Vec<f64> = (-n..=n).map(|i| (-(i as f64 * h).powi(2) / (2.0 * v)).exp()).collect();
    let total: f64 = weights.iter().sum();
    ((-n..=n).zip(&weights).map(|(i, w)| (w / total, i as f64 * h)).collect(), s_piece)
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

    fn two_components() -> Gmm {
        let cov = |s: f64, b: f64| DMatrix::from_row_slice(3, 3, &[s, b * s, 0.0, b * s, 0.5 + b * b * s, 0.0, 0.0, 0.0, 0.3]);
        Gmm::new(
            vec![0.4, 0.6],
            vec![DVector::from_vec(vec![30.0, 1.0, 2.0]), DVector::from_vec(vec![70.0, -1.0, 0.0])],
            vec![cov(100.0, 0.05), cov(144.0, -0.02)],
        )
        .unwrap()
    }

    #[test]
    fn a_lone_component_comb_keeps_its_gmr_exactly_and_its_time_density() {
        let g = one_component();
        let (pieces, s_piece) = comb_pieces(4.0);
        // s' = 0.08 s; h = 1.25 √s'; n = ⌈3.5 √(0.92 s) / h⌉ = 10 either side.
        assert_eq!(pieces.len(), 21);
        assert!((s_piece - 0.32).abs() < 1e-15);
        let (c, parents) = replace_components(&g, &[Replacement { component: 0, pieces: &pieces, s_piece }]).unwrap();
        assert_eq!(parents, vec![0; 21]);
        let (a, b) = (Gmr::new(&g), Gmr::new(&c));
        let density = |m: &Gmm, t: f64| -> f64 {
            (0..m.n_components())
                .map(|i| {
                    let (mu, v) = (m.time_means()[i], m.covariances()[i][(0, 0)]);
                    m.priors()[i] * (-(t - mu).powi(2) / (2.0 * v)).exp() / (std::f64::consts::TAU * v).sqrt()
                })
                .sum()
        };
        let peak = density(&g, 5.0);
        for i in 0..=80 {
            let t = 5.0 + (i as f64 - 40.0) * 0.15; // ±3 σ
            assert!((a.mean_at(t) - b.mean_at(t)).amax() < 1e-12, "t = {t}");
            // The comb's truncation at ±3.5 √v (4.7e-4 of the mass) and its spacing (Poisson
            // summation: 2 exp(−2π² s' v / ((v + s') h²)) ≈ 2e-5) bound the change of the density.
            assert!((density(&g, t) - density(&c, t)).abs() <= 1e-3 * peak, "t = {t}: {} against {}", density(&c, t), density(&g, t));
        }
    }

    #[test]
    fn the_resolution_split_refines_the_components_wider_than_their_short_segments() {
        let g = two_components();
        // Segments of 40 and 30 samples: both components (σ_t = 10, 12) are narrower than 0.7 × the gap.
        let wide = split_for_resolution(&g, &[0.0, 40.0, 70.0, 100.0]).unwrap();
        assert!(wide.splits.is_empty() && wide.gmm == g && wide.maps == vec![vec![(0, 1.0)], vec![(1, 1.0)]]);
        // A 10-sample segment at 60–70, where only the second component is active (β_1 < 0.05).
        let short = split_for_resolution(&g, &[0.0, 40.0, 60.0, 70.0, 100.0]).unwrap();
        assert_eq!(short.splits, vec![Split { component: 1, segment: 2, pieces: 21 }], "{:?}", short.splits);
        assert_eq!(short.gmm.n_components(), 22);
        // The component kept whole keeps its map; each piece blends the maps by the activations
        // at its time mean, which sum to 1.
        assert_eq!(short.maps.iter().filter(|m| m.as_slice() == [(0, 1.0)]).count(), 1);
        for (c, lent) in short.maps.iter().enumerate() {
            assert!((lent.iter().map(|l| l.1).sum::<f64>() - 1.0).abs() < 1e-12, "component {c}: {lent:?}");
        }
        // The refined mixture keeps the GMR mean (where the first component is far) and the priors.
        assert!((short.gmm.priors().iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let (a, b) = (Gmr::new(&g), Gmr::new(&short.gmm));
        let worst = (0..=100).map(|t| (a.mean_at(t as f64) - b.mean_at(t as f64)).amax()).fold(0.0, f64::max);
        assert!(worst < 1e-3, "{worst}");
    }
}
