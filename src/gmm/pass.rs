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
//! it (trajectory components are local in time, so most are): see `NEGLIGIBLE`. The
//! exponentials use [`crate::linalg::exp_inline`] (within 1e-15 relative of libm's), which the
//! compiler inlines and vectorises over the components.

// Index loops over the fixed dimension read like the formulas above.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

use super::{FitError, Gmm, Samples};
use crate::linalg::{exp_inline, symmetrize, FactoredGaussian};

/// Samples per chunk (the unit of parallel work and of the ordered reduction).
pub const CHUNK: usize = 4096;

/// ln of the relative responsibility below which a component is skipped for a sample
/// (e^−50 ≈ 2e-22, far below the rounding of the sums it would enter).
const NEGLIGIBLE: f64 = 50.0;

/// Most components the stack buffers hold; larger K uses a heap buffer per chunk.
const STACK_K: usize = 32;

/// A component prepared for the pass: mean, row-major lower Cholesky factor with the inverse
/// diagonal, ln π_k + ln of the normalising constant.
#[derive(Clone, Copy)]
struct Prepared<const N: usize> {
    mean: [f64; N],
    chol: [[f64; N]; N],
    inv_diag: [f64; N],
    log_weight: f64,
}

/// Statistics of one component (lower triangle of S used).
#[derive(Clone, Copy)]
struct Stats<const N: usize> {
    weight: f64,
    first: [f64; N],
    second: [[f64; N]; N],
}

impl<const N: usize> Stats<N> {
    const ZERO: Self = Self { weight: 0.0, first: [0.0; N], second: [[0.0; N]; N] };

    fn add(&mut self, o: &Self) {
        self.weight += o.weight;
        for i in 0..N {
            self.first[i] += o.first[i];
            for j in 0..=i {
                self.second[i][j] += o.second[i][j];
            }
        }
    }
}

/// Log-likelihood of `gmm` on `samples` and the next mixture (EM's M-step), in one pass.
pub(crate) fn em_pass(samples: &Samples, gmm: &Gmm, reg: &[f64]) -> Result<(f64, Result<Gmm, FitError>), FitError> {
    match samples.dim() {
        2 => em_pass_n::<2>(samples, gmm, reg),
        3 => em_pass_n::<3>(samples, gmm, reg),
        4 => em_pass_n::<4>(samples, gmm, reg),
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

/// The prepared components again, field by field (struct of arrays: K values per field), so
/// that the loop over components in [`log_weighted_pdfs`] vectorises. Fields: the mean
/// entries i, the factor entries (i, j) (N + N i + j, lower triangle used), the inverse
/// diagonal entries (N + N² + i) and ln π_k + ln of the normalising constant (2N + N²).
struct ByField<const N: usize> {
    k: usize,
    values: Vec<f64>,
}

impl<const N: usize> ByField<N> {
    const FIELDS: usize = 2 * N + N * N + 1;

    fn new(comps: &[Prepared<N>]) -> Self {
        let k = comps.len();
        let mut values = vec![0.0; Self::FIELDS * k];
        for (c, p) in comps.iter().enumerate() {
            for i in 0..N {
                values[i * k + c] = p.mean[i];
                for j in 0..N {
                    values[(N + N * i + j) * k + c] = p.chol[i][j];
                }
                values[(N + N * N + i) * k + c] = p.inv_diag[i];
            }
            values[(2 * N + N * N) * k + c] = p.log_weight;
        }
        Self { k, values }
    }

    /// Field `f`: K values.
    fn field(&self, f: usize) -> &[f64] {
        &self.values[f * self.k..][..self.k]
    }
}

/// The fields of a [`ByField`] as slices of length K, made once per chunk.
struct Fields<'a, const N: usize> {
    mean: [&'a [f64]; N],
    chol: [[&'a [f64]; N]; N],
    inv_diag: [&'a [f64]; N],
    log_weight: &'a [f64],
}

impl<'a, const N: usize> Fields<'a, N> {
    fn new(b: &'a ByField<N>) -> Self {
        Self {
            mean: std::array::from_fn(|i| b.field(i)),
            chol: std::array::from_fn(|i| std::array::from_fn(|j| b.field(N + N * i + j))),
            inv_diag: std::array::from_fn(|i| b.field(N + N * N + i)),
            log_weight: b.field(2 * N + N * N),
        }
    }
}

/// ln π_k N(x; μ_k, Σ_k) for every k into `out` (length K): forward substitution L z = x − μ
/// (Eq. (2) of ALGORITHM.md §2 in log form), component by component in the same order of
/// operations as a per-component solve.
#[inline(always)]
fn log_weighted_pdfs<const N: usize>(f: &Fields<'_, N>, x: &[f64; N], out: &mut [f64]) {
    let out = &mut out[..f.log_weight.len()];
    for (c, o) in out.iter_mut().enumerate() {
        let mut z = [0.0; N];
        let mut maha = 0.0;
        for i in 0..N {
            let mut s = x[i] - f.mean[i][c];
            for j in 0..i {
                s -= f.chol[i][j][c] * z[j];
            }
            z[i] = s * f.inv_diag[i][c];
            maha += z[i] * z[i];
        }
        *o = f.log_weight[c] - 0.5 * maha;
    }
}

/// The pass over one chunk: its log-likelihood, and its statistics added into `stats`.
fn chunk_pass<const N: usize>(
    rows: &[f64],
    comps: &[Prepared<N>],
    by_field: &ByField<N>,
    stats: &mut [Stats<N>],
    heap: &mut Vec<f64>,
) -> f64 {
    let k = comps.len();
    let fields = Fields::new(by_field);
    let mut stack = [0.0f64; STACK_K];
    let r: &mut [f64] = if k <= STACK_K {
        &mut stack[..k]
    } else {
        heap.resize(k, 0.0);
        &mut heap[..]
    };
    let mut total = 0.0;
    for row in rows.chunks_exact(N) {
        let x: &[f64; N] = row.try_into().expect("rows of N values");
        log_weighted_pdfs(&fields, x, r);
        let max = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // Log-sum-exp; r becomes the responsibilities. A component more than NEGLIGIBLE below
        // the largest has r < e^−NEGLIGIBLE relative to it: it is set to exactly 0 and skipped
        // (no exp, no statistics), which changes no sum by more than ~1e-22 of its terms.
        // Two loops: the first (branch-free, inlined exp) vectorises; the sum keeps its order.
        for rc in r.iter_mut() {
            let a = *rc - max;
            *rc = if a < -NEGLIGIBLE { 0.0 } else { exp_inline(a) };
        }
        let sum: f64 = r.iter().sum();
        total += max + sum.ln();
        let inv = 1.0 / sum;
        for ((rc, p), s) in r.iter().zip(comps).zip(stats.iter_mut()) {
            if *rc == 0.0 {
                continue;
            }
            let w = rc * inv;
            let mut d = [0.0; N];
            for i in 0..N {
                d[i] = x[i] - p.mean[i];
            }
            s.weight += w;
            for i in 0..N {
                let wd = w * d[i];
                s.first[i] += wd;
                for j in 0..=i {
                    s.second[i][j] += wd * d[j];
                }
            }
        }
    }
    total
}

fn em_pass_n<const N: usize>(samples: &Samples, gmm: &Gmm, reg: &[f64]) -> Result<(f64, Result<Gmm, FitError>), FitError> {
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
