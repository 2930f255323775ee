//! Times of the source via-points (ALGORITHM.md §7).
//!
//! Users give source via-points as positions p_1..p_M. Their times are where the source
//! reproduction ξ̂^src passes closest to them, **in order**: the times t_1 < … < t_M minimise
//! Σ_m ‖p_m − ξ̂^src(t_m)‖² over increasing times. This is solved exactly on a grid of
//! [`VIA_GRID`] times over the model's time range by dynamic programming (O(M·N)),
//! `C_m(i) = ‖p_m − ξ̂(g_i)‖² + min_{j<i} C_{m−1}(j)`, then each time is refined by a
//! golden-section search on the continuous ξ̂ within one grid step, keeping the order. A greedy
//! "nearest point after the previous one" search can jump past a later via-point on a closed
//! or self-crossing shape (O, a loop); the joint minimisation cannot. The start and the end of
//! a motion are found like any other via-point (they land at t ≈ 0 and t ≈ T when they are the
//! reproduction's ends). Target via-points keep these times.

use super::super::error::TransferError;
use super::super::map::{Vec3, MAX_D};
use crate::gmr::{linspace, Gmr};

/// Grid size of the closest-approach search.
pub const VIA_GRID: usize = 2001;

/// Golden-section iterations of the refinement (the bracket shrinks by 0.618 each).
const REFINE_ITERATIONS: usize = 40;

fn dist2(gmr: &Gmr, t: f64, p: &Vec3, beta: &mut [f64]) -> f64 {
    let d = gmr.spatial_dim();
    let mut x = [0.0; MAX_D];
    gmr.mean_into(t, beta, &mut x[..d]);
    (0..d).map(|i| (x[i] - p[i]).powi(2)).sum()
}

/// The times of `points` along the reproduction of `gmr` over `time_range`, increasing.
///
/// # Errors
/// [`TransferError::TooManyViaPoints`] when there are more via-points than grid times.
pub fn closest_approach_times(gmr: &Gmr, time_range: (f64, f64), points: &[Vec3]) -> Result<Vec<f64>, TransferError> {
    let m = points.len();
    let n = VIA_GRID;
    if m > n {
        return Err(TransferError::TooManyViaPoints { count: m });
    }
    let d = gmr.spatial_dim();
    let grid = linspace(time_range.0, time_range.1, n);
    let mut xs = vec![0.0; n * d];
    gmr.means_into(&grid, &mut xs);
    let cost = |mi: usize, i: usize| (0..d).map(|a| (xs[i * d + a] - points[mi][a]).powi(2)).sum::<f64>();
    // total[m][i]: best cost of via-points 0..=m with via m at grid i; from[m][i]: where via m−1 sits.
    let mut total = vec![f64::INFINITY; m * n];
    let mut from = vec![0usize; m * n];
    for i in 0..n {
        total[i] = cost(0, i);
    }
    for mi in 1..m {
        let (mut best, mut arg) = (f64::INFINITY, 0);
        for i in mi..n {
            // prefix minimum over j < i of the previous row
            let prev = total[(mi - 1) * n + i - 1];
            if prev < best {
                best = prev;
                arg = i - 1;
            }
            total[mi * n + i] = cost(mi, i) + best;
            from[mi * n + i] = arg;
        }
    }
    let mut idx = vec![0usize; m];
    let last = &total[(m - 1) * n..];
    idx[m - 1] = (0..n).min_by(|&a, &b| last[a].total_cmp(&last[b])).unwrap_or(n - 1);
    for mi in (1..m).rev() {
        idx[mi - 1] = from[mi * n + idx[mi]];
    }
    // Refine each time on the continuous reproduction, within one grid step, keeping the order.
    let step = grid[1] - grid[0];
    let mut beta = vec![0.0; gmr.n_components()];
    let mut times = Vec::with_capacity(m);
    for (mi, &i) in idx.iter().enumerate() {
        let mut lo = grid[i.saturating_sub(1)];
        let mut hi = grid[(i + 1).min(n - 1)];
        if let Some(&prev) = times.last() {
            lo = lo.max(prev + 1e-6 * step);
        }
        if mi + 1 < m {
            hi = hi.min(grid[idx[mi + 1]] - 1e-6 * step);
        }
        let t = if hi > lo { golden_min(|t| dist2(gmr, t, &points[mi], &mut beta), lo, hi, grid[i]) } else { grid[i] };
        times.push(t);
    }
    Ok(times)
}

/// Checks the via-point times against the model's `time_range`: times given in the task must
/// lie within it (up to 1e-9 of its length), and times found by closest approach must lie at
/// least half a grid step apart: nearer, two via-points sit on the same place of the motion
/// (coincident source via-points), which leaves an empty segment between them.
///
/// # Errors
/// [`TransferError::ViaTimeOutsideRange`] or [`TransferError::ViaPointsAtSameTime`].
pub fn check_via_times(times: &[f64], time_range: (f64, f64), given: bool) -> Result<(), TransferError> {
    let (start, end) = time_range;
    let length = end - start;
    if given {
        let slack = 1e-9 * length.abs().max(f64::MIN_POSITIVE);
        if let Some((index, &time)) = times.iter().enumerate().find(|(_, &t)| t < start - slack || t > end + slack) {
            return Err(TransferError::ViaTimeOutsideRange { index, time, start, end });
        }
        return Ok(());
    }
    let half_step = 0.5 * length / (VIA_GRID - 1) as f64;
    match times.windows(2).position(|w| w[1] - w[0] < half_step) {
        Some(first) => Err(TransferError::ViaPointsAtSameTime { first, time: times[first] }),
        None => Ok(()),
    }
}

/// Golden-section minimum of `f` on [lo, hi]; returns `fallback` if it is better than the result.
fn golden_min(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64, fallback: f64) -> f64 {
    const R: f64 = 0.618_033_988_749_894_9;
    let mut a = hi - R * (hi - lo);
    let mut b = lo + R * (hi - lo);
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..REFINE_ITERATIONS {
        if fa < fb {
            hi = b;
            b = a;
            fb = fa;
            a = hi - R * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + R * (hi - lo);
            fb = f(b);
        }
    }
    let t = 0.5 * (lo + hi);
    if (lo..=hi).contains(&fallback) && f(fallback) < f(t) {
        fallback
    } else {
        t
    }
}

/// The times of the task's source via-points: `source_via_times` when given, else by closest
/// approach along the source reproduction `gmr` ([`closest_approach_times`]); checked by
/// [`check_via_times`]. One place for every method (the mixture transfer and ProMP).
///
/// # Errors
/// As [`closest_approach_times`] and [`check_via_times`].
pub fn source_via_times(
    gmr: &Gmr,
    time_range: (f64, f64),
    task: &super::super::task::Task,
    source_via: &[Vec3],
) -> Result<Vec<f64>, TransferError> {
    let via_times = match &task.source_via_times {
        Some(t) => t.clone(),
        None => closest_approach_times(gmr, time_range, source_via)?,
    };
    check_via_times(&via_times, time_range, task.source_via_times.is_some())?;
    Ok(via_times)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gmm::Gmm;
    use nalgebra::{DMatrix, DVector};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn line_model() -> Gmm {
        // One component along x = t, y = 0 over t ∈ [0, 10].
        let cov = DMatrix::from_row_slice(3, 3, &[9.0, 9.0, 0.0, 9.0, 9.01, 0.0, 0.0, 0.0, 0.01]);
        Gmm::new(vec![1.0], vec![DVector::from_vec(vec![5.0, 5.0, 0.0])], vec![cov]).unwrap()
    }

    #[test]
    fn closest_approach_finds_the_time_of_points_on_the_path_in_order() {
        let gmr = Gmr::new(&line_model());
        let pts = [[0.0, 0.0, 0.0], [3.3, 0.5, 0.0], [7.25, -0.2, 0.0], [10.0, 0.0, 0.0]];
        let t = closest_approach_times(&gmr, (0.0, 10.0), &pts).unwrap();
        for (ti, p) in t.iter().zip(&pts) {
            assert!((ti - p[0]).abs() < 1e-6, "{t:?}");
        }
    }

    #[test]
    fn order_is_kept_even_when_a_later_point_is_nearer_earlier() {
        let gmr = Gmr::new(&line_model());
        // The second point lies before the first along the path: it must still come after it.
        let t = closest_approach_times(&gmr, (0.0, 10.0), &[[6.0, 0.0, 0.0], [2.0, 0.0, 0.0]]).unwrap();
        assert!(t[1] > t[0]);
    }
}
