//! One fused EM pass (E-step and M-step statistics in a single sweep over the samples).
//!
//! For the current mixture, per sample ξ_n: ln r_nk by Cholesky solves and log-sum-exp, exactly
//! as [`super::em`]'s E-step; then, without storing the n × K responsibilities, the M-step's
//! sufficient statistics are accumulated about the current mean c_k of each component:
//!
//! ```text
//! N_k = Σ_n r_nk,   s_k = Σ_n r_nk (ξ_n − c_k),   S_k = Σ_n r_nk (ξ_n − c_k)(ξ_n − c_k)ᵀ
//! μ_k' = c_k + s_k / N_k,   Σ_k' = S_k / N_k − (μ_k' − c_k)(μ_k' − c_k)ᵀ + diag(ε)
//! ```
//!
//! which is the M-step of ALGORITHM.md §2 rewritten about c_k (c_k is close to μ_k', so the
//! subtraction loses no digits). Memory is O(K) beyond the samples, so a 1M-sample fit needs no
//! n × K array. The dimension is a const generic (1 + D = 2, 3 or 4: fixed-size arrays, no bounds
//! checks), and natively the samples are split into fixed chunks of [`CHUNK`] whose statistics
//! are added in chunk order, on rayon's threads: the result does not depend on the thread count.
//! Components whose responsibility for a sample is below e^−50 of the largest are skipped for
//! it (trajectory components are local in time, so most are). The
//! per-chunk loop is [`mkt_gmm_kernels::em`] (built at opt-level 3 in every build); the
//! exponentials use [`crate::linalg::exp_inline`] (within 1e-15 relative of libm's), which the
//! compiler inlines and vectorises over the components.

// Index loops over the fixed dimension read like the formulas above.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

use mkt_gmm_kernels::em::{chunk_pass_2, chunk_pass_3, chunk_pass_4, ByField, Prepared, Stats};

use super::error::FitError;
use super::mixture::{Gmm, Samples};
use crate::linalg::{symmetrize, FactoredGaussian};

/// Samples per chunk (the unit of parallel work and of the ordered reduction).
pub const CHUNK: usize = 4096;

/// Log-likelihood of `gmm` on `samples` and the next mixture (EM's M-step), in one pass.
pub(crate) fn em_pass(samples: &Samples, gmm: &Gmm, reg: &[f64]) -> Result<(f64, Result<Gmm, FitError>), FitError> {
    match samples.dim() {
        2 => em_pass_n::<2>(samples, gmm, reg, chunk_pass_2),
        3 => em_pass_n::<3>(samples, gmm, reg, chunk_pass_3),
        4 => em_pass_n::<4>(samples, gmm, reg, chunk_pass_4),
        d => Err(FitError::InvalidParameter { name: "samples", reason: format!("dimension {d}; EM takes 1 + D = 2, 3 or 4") }),
    }
}

fn prepare<const N: usize>(gmm: &Gmm, reg: &[f64]) -> Result<Vec<Prepared<N>>, FitError> {
    gmm.means()
        .iter()
        .zip(gmm.covariances())
        .zip(gmm.priors())
        .enumerate()
        .map(|(c, ((m, s), &p))| {
            let f = FactoredGaussian::new(m, s).ok_or(FitError::NotPositiveDefinite { component: c, regularizer: reg[0] })?;
            let (l, log_norm) = f.parts();
            let mut out = Prepared { mean: [0.0; N], chol: [[0.0; N]; N], inv_diag: [0.0; N], log_weight: p.ln() + log_norm };
            for i in 0..N {
                out.mean[i] = m[i];
                for j in 0..=i {
                    out.chol[i][j] = l[i * N + j];
                }
                out.inv_diag[i] = 1.0 / l[i * N + i];
            }
            Ok(out)
        })
        .collect()
}

/// The pass over one chunk, N = 1 + D ([`mkt_gmm_kernels::em::chunk_pass`] instantiated in the
/// kernels crate, which is built at opt-level 3 whatever this crate's).
type ChunkPass<const N: usize> = fn(&[f64], &[Prepared<N>], &ByField<N>, &mut [Stats<N>], &mut Vec<f64>) -> f64;

fn em_pass_n<const N: usize>(
    samples: &Samples,
    gmm: &Gmm,
    reg: &[f64],
    chunk_pass: ChunkPass<N>,
) -> Result<(f64, Result<Gmm, FitError>), FitError> {
    let comps = prepare::<N>(gmm, reg)?;
    let by_field = ByField::new(&comps);
    let k = comps.len();
    let data = samples.as_slice();
    let chunks: Vec<&[f64]> = data.chunks(CHUNK * N).collect();
    let run = |rows: &&[f64]| {
        let mut stats = vec![Stats::<N>::ZERO; k];
        let mut heap = Vec::new();
        let ll = chunk_pass(rows, &comps, &by_field, &mut stats, &mut heap);
        (ll, stats)
    };
    #[cfg(not(target_arch = "wasm32"))]
    let parts: Vec<(f64, Vec<Stats<N>>)> = {
        use rayon::prelude::*;
        if chunks.len() > 1 {
            chunks.par_iter().map(run).collect()
        } else {
            chunks.iter().map(run).collect()
        }
    };
    #[cfg(target_arch = "wasm32")]
    let parts: Vec<(f64, Vec<Stats<N>>)> = chunks.iter().map(run).collect();

    // Ordered reduction: the same sums whatever the number of threads.
    let mut ll = 0.0;
    let mut stats = vec![Stats::<N>::ZERO; k];
    for (l, s) in &parts {
        ll += l;
        for (a, b) in stats.iter_mut().zip(s) {
            a.add(b);
        }
    }
    Ok((ll, next_mixture(samples.len(), &comps, &stats, reg)))
}

/// The M-step from the statistics about the current means.
fn next_mixture<const N: usize>(n: usize, comps: &[Prepared<N>], stats: &[Stats<N>], reg: &[f64]) -> Result<Gmm, FitError> {
    let n = n as f64;
    let mut priors = Vec::with_capacity(comps.len());
    let mut means = Vec::with_capacity(comps.len());
    let mut covs = Vec::with_capacity(comps.len());
    for (c, (p, s)) in comps.iter().zip(stats).enumerate() {
        // A component with (almost) no responsibility left has collapsed (see em::m_step);
        // written so that a NaN weight fails too.
        if s.weight.partial_cmp(&(1e-10 * n)) != Some(std::cmp::Ordering::Greater) {
            return Err(FitError::EmptyComponent { component: c });
        }
        let mut shift = [0.0; N];
        for i in 0..N {
            shift[i] = s.first[i] / s.weight;
        }
        let mut cov = DMatrix::<f64>::zeros(N, N);
        for i in 0..N {
            for j in 0..=i {
                let v = s.second[i][j] / s.weight - shift[i] * shift[j];
                cov[(i, j)] = v;
                cov[(j, i)] = v;
            }
            cov[(i, i)] += reg[i];
        }
        symmetrize(&mut cov);
        priors.push(s.weight / n);
        means.push(DVector::from_iterator(N, (0..N).map(|i| p.mean[i] + shift[i])));
        covs.push(cov);
    }
    Ok(Gmm::from_parts_unchecked(priors, means, covs))
}
