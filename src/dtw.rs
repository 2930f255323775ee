//! Dynamic time warping onto a reference demonstration, for demos recorded by hand (mouse,
//! pen, kinesthetic teaching), whose speed profiles differ (ALGORITHM.md §1).
//!
//! Each demo and the reference are first resampled to m samples over their own durations.
//! The DTW cost is D(i, j) = ‖a_i − b_j‖ + min(D(i−1, j), D(i, j−1), D(i−1, j−1)); the
//! optimal path, traced back from (m−1, m−1), matches every reference index i with one or
//! more demo samples, whose mean becomes the warped demo's sample i. The warped demo is then
//! resampled to the requested N. m is capped at [`DTW_MAX_SAMPLES`], since the table is m².

use nalgebra::DMatrix;

use crate::demos::{Demo, DemoSet};
use crate::linalg::argsort_by_key;

/// Largest m of the DTW table (m² cells).
pub const DTW_MAX_SAMPLES: usize = 1000;

/// The reference demo: the given one, or the one of median duration.
fn reference_index(set: &DemoSet, reference: Option<usize>) -> usize {
    reference.unwrap_or_else(|| {
        let order = argsort_by_key(set.len(), |i| set.demos()[i].duration());
        order[order.len() / 2]
    })
}

/// Warps `demo` (m × D) onto `reference` (m × D).
pub fn warp(demo: &DMatrix<f64>, reference: &DMatrix<f64>) -> DMatrix<f64> {
    let m = reference.nrows();
    let dist = |i: usize, j: usize| (reference.row(i) - demo.row(j)).norm();
    let mut cost = vec![f64::INFINITY; m * m];
    cost[0] = dist(0, 0);
    for i in 0..m {
        for j in 0..m {
            if i == 0 && j == 0 {
                continue;
            }
            let mut best = f64::INFINITY;
            if i > 0 {
                best = best.min(cost[(i - 1) * m + j]);
            }
            if j > 0 {
                best = best.min(cost[i * m + j - 1]);
            }
            if i > 0 && j > 0 {
                best = best.min(cost[(i - 1) * m + j - 1]);
            }
            cost[i * m + j] = best + dist(i, j);
        }
    }
    let dim = reference.ncols();
    let mut sum = DMatrix::zeros(m, dim);
    let mut count = vec![0usize; m];
    let (mut i, mut j) = (m - 1, m - 1);
    loop {
        for d in 0..dim {
            sum[(i, d)] += demo[(j, d)];
        }
        count[i] += 1;
        if i == 0 && j == 0 {
            break;
        }
        let diag = if i > 0 && j > 0 { cost[(i - 1) * m + j - 1] } else { f64::INFINITY };
        let up = if i > 0 { cost[(i - 1) * m + j] } else { f64::INFINITY };
        let left = if j > 0 { cost[i * m + j - 1] } else { f64::INFINITY };
        if diag <= up && diag <= left {
            i -= 1;
            j -= 1;
        } else if up <= left {
            i -= 1;
        } else {
            j -= 1;
        }
    }
    for (r, &c) in count.iter().enumerate() {
        for d in 0..dim {
            sum[(r, d)] /= c as f64;
        }
    }
    sum
}

/// Aligns every demo of `set` onto the reference by DTW and resamples it to `n` samples.
pub fn align_to_reference(set: &DemoSet, reference: Option<usize>, n: usize) -> Vec<DMatrix<f64>> {
    let m = n.clamp(2, DTW_MAX_SAMPLES);
    let r = reference_index(set, reference);
    let reference = set.demos()[r].resampled(m);
    set.demos()
        .iter()
        .map(|d| {
            let warped = warp(&d.resampled(m), &reference);
            if m == n {
                warped
            } else {
                let t = crate::gmr::linspace(0.0, 1.0, m);
                Demo { t, x: warped }.resampled(n)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn warping_a_time_distorted_copy_recovers_the_reference() {
        let m = 120;
        let path = |s: f64| [s.cos(), (2.0 * s).sin()];
        let reference = DMatrix::from_fn(m, 2, |i, d| path(i as f64 / (m - 1) as f64 * 3.0)[d]);
        // The same path, traversed slowly first and fast later.
        let distorted = DMatrix::from_fn(m, 2, |i, d| path((i as f64 / (m - 1) as f64).powi(2) * 3.0)[d]);
        let warped = warp(&distorted, &reference);
        let before = (&distorted - &reference).norm() / (m as f64).sqrt();
        let after = (&warped - &reference).norm() / (m as f64).sqrt();
        assert!(after < 0.2 * before, "rms error {before} before, {after} after warping");
    }
}
