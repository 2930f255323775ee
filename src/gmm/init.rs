//! Initial mixtures for EM (ALGORITHM.md §2).
//!
//! - [`time_bins`]: split [t_min, t_max] into K equal bins; each bin's samples give one
//!   component (mean, covariance + ε, weight). Deterministic; the default for trajectories.
//! - [`kmeans_plus_plus`]: k-means++ seeding (Arthur & Vassilvitskii 2007) on the samples
//!   standardised per dimension, then Lloyd iterations; the hard clusters give the components.
//!   The RNG is PCG-64 seeded by the user, so a seed always gives the same model.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::error::FitError;
use super::mixture::{Gmm, Samples};

/// Lloyd iterations after the k-means++ seeding.
const LLOYD_ITERATIONS: usize = 50;

/// Mixture from hard labels `0..k`: per-cluster weight, mean and covariance + diag(ε).
fn from_labels(samples: &Samples, labels: &[usize], k: usize, reg: &[f64], empty: impl Fn(usize) -> FitError) -> Result<Gmm, FitError> {
    let dim = samples.dim();
    let mut count = vec![0usize; k];
    let mut means = vec![DVector::<f64>::zeros(dim); k];
    for (x, &l) in samples.rows().zip(labels) {
        count[l] += 1;
        for d in 0..dim {
            means[l][d] += x[d];
        }
    }
    for c in 0..k {
        if count[c] == 0 {
            return Err(empty(c));
        }
        means[c] /= count[c] as f64;
    }
    let mut covs = vec![DMatrix::<f64>::zeros(dim, dim); k];
    for (x, &l) in samples.rows().zip(labels) {
        let diff = DVector::from_row_slice(x) - &means[l];
        covs[l] += &diff * diff.transpose();
    }
    for c in 0..k {
        covs[c] /= count[c] as f64;
        for d in 0..dim {
            covs[c][(d, d)] += reg[d];
        }
    }
    let n = samples.len() as f64;
    Ok(Gmm::from_parts_unchecked(count.iter().map(|&c| c as f64 / n).collect(), means, covs))
}

/// Time-based initialisation: K equal time bins.
///
/// # Errors
/// [`FitError::EmptyTimeBin`] when a bin holds no sample.
pub fn time_bins(samples: &Samples, k: usize, reg: &[f64]) -> Result<Gmm, FitError> {
    let (t0, t1) = samples.rows().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(r[0]), b.max(r[0])));
    let span = (t1 - t0).max(f64::MIN_POSITIVE);
    let labels: Vec<usize> = samples.rows().map(|r| (((r[0] - t0) / span * k as f64) as usize).min(k - 1)).collect();
    from_labels(samples, &labels, k, reg, |bin| FitError::EmptyTimeBin { bin, k })
}

/// k-means++ initialisation with a seed.
///
/// # Errors
/// [`FitError::EmptyComponent`] when the data has fewer than K distinct points.
pub fn kmeans_plus_plus(samples: &Samples, k: usize, reg: &[f64], seed: u64) -> Result<Gmm, FitError> {
    let dim = samples.dim();
    let n = samples.len();
    let (mean, var) = samples.mean_and_variance();
    let scale: Vec<f64> = var.iter().map(|v| if *v > 0.0 { 1.0 / v.sqrt() } else { 1.0 }).collect();
    let z: Vec<f64> = samples.rows().flat_map(|r| (0..dim).map(|d| (r[d] - mean[d]) * scale[d]).collect::<Vec<_>>()).collect();
    let row = |i: usize| &z[i * dim..(i + 1) * dim];
    let dist2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();

    let mut rng = Pcg64::seed_from_u64(seed);
    let mut centres: Vec<Vec<f64>> = vec![row(rng.random_range(0..n)).to_vec()];
    let mut best: Vec<f64> = (0..n).map(|i| dist2(row(i), &centres[0])).collect();
    while centres.len() < k {
        let total: f64 = best.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return Err(FitError::EmptyComponent { component: centres.len() });
        }
        let mut target = rng.random::<f64>() * total;
        let mut pick = n - 1;
        for (i, &b) in best.iter().enumerate() {
            if target < b {
                pick = i;
                break;
            }
            target -= b;
        }
        centres.push(row(pick).to_vec());
        let c = centres.last().expect("just pushed");
        for (i, b) in best.iter_mut().enumerate() {
            *b = b.min(dist2(row(i), c));
        }
    }

    let mut labels = vec![0usize; n];
    for _ in 0..LLOYD_ITERATIONS {
        let mut changed = false;
        for (i, label) in labels.iter_mut().enumerate() {
            let nearest = (0..k).min_by(|&a, &b| dist2(row(i), &centres[a]).total_cmp(&dist2(row(i), &centres[b]))).unwrap_or(0);
            changed |= nearest != *label;
            *label = nearest;
        }
        let mut sums = vec![vec![0.0; dim]; k];
        let mut counts = vec![0usize; k];
        for (i, &l) in labels.iter().enumerate() {
            counts[l] += 1;
            sums[l].iter_mut().zip(row(i)).for_each(|(s, v)| *s += v);
        }
        for c in 0..k {
            if counts[c] > 0 {
                centres[c] = sums[c].iter().map(|s| s / counts[c] as f64).collect();
            }
        }
        if !changed {
            break;
        }
    }
    from_labels(samples, &labels, k, reg, |component| FitError::EmptyComponent { component })
}
