//! The fused EM pass over one chunk of samples (`mkt_gmm::gmm::pass` has the equations and
//! drives it): per sample, ln π_k N(x; μ_k, Σ_k) by forward substitution with the Cholesky
//! factor, log-sum-exp into responsibilities, and the M-step statistics (weight, first and
//! second moments about the current mean) accumulated per component.

// Index loops over the fixed dimension read like the formulas.
#![allow(clippy::needless_range_loop)]

use crate::exp_inline;

/// ln of the relative responsibility below which a component is skipped for a sample
/// (e^−50 ≈ 2e-22, far below the rounding of the sums it would enter).
const NEGLIGIBLE: f64 = 50.0;

/// Most components the stack buffers hold; larger K uses a heap buffer per chunk.
const STACK_K: usize = 32;

/// A component prepared for the pass: mean, row-major lower Cholesky factor with the inverse
/// diagonal, ln π_k + ln of the normalising constant.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<const N: usize> {
    /// μ_k.
    pub mean: [f64; N],
    /// L_k, row-major, lower triangle used.
    pub chol: [[f64; N]; N],
    /// 1 / diag(L_k).
    pub inv_diag: [f64; N],
    /// ln π_k + ln of the normalising constant.
    pub log_weight: f64,
}

/// Statistics of one component (lower triangle of S used).
#[derive(Debug, Clone, Copy)]
pub struct Stats<const N: usize> {
    /// N_k = Σ_n r_nk.
    pub weight: f64,
    /// s_k = Σ_n r_nk (ξ_n − c_k).
    pub first: [f64; N],
    /// S_k = Σ_n r_nk (ξ_n − c_k)(ξ_n − c_k)ᵀ, lower triangle.
    pub second: [[f64; N]; N],
}

impl<const N: usize> Stats<N> {
    /// No samples yet.
    pub const ZERO: Self = Self { weight: 0.0, first: [0.0; N], second: [[0.0; N]; N] };

    /// Adds the statistics of another chunk.
    pub fn add(&mut self, o: &Self) {
        self.weight += o.weight;
        for i in 0..N {
            self.first[i] += o.first[i];
            for j in 0..=i {
                self.second[i][j] += o.second[i][j];
            }
        }
    }
}

/// The prepared components again, field by field (struct of arrays: K values per field), so
/// that the loop over components in `log_weighted_pdfs` vectorises. Fields: the mean
/// entries i, the factor entries (i, j) (N + N i + j, lower triangle used), the inverse
/// diagonal entries (N + N² + i) and ln π_k + ln of the normalising constant (2N + N²).
#[derive(Debug)]
pub struct ByField<const N: usize> {
    k: usize,
    values: Vec<f64>,
}

impl<const N: usize> ByField<N> {
    const FIELDS: usize = 2 * N + N * N + 1;

    /// The components' fields.
    pub fn new(comps: &[Prepared<N>]) -> Self {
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

/// The pass over one chunk (`rows`: samples of N values, row-major): its log-likelihood, and
/// its statistics added into `stats` (one per component). Generic: call the instantiations
/// [`chunk_pass_2`], [`chunk_pass_3`], [`chunk_pass_4`], compiled in this crate.
pub fn chunk_pass<const N: usize>(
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

/// [`chunk_pass`] for N = 1 + D = 2.
pub fn chunk_pass_2(rows: &[f64], comps: &[Prepared<2>], by_field: &ByField<2>, stats: &mut [Stats<2>], heap: &mut Vec<f64>) -> f64 {
    chunk_pass(rows, comps, by_field, stats, heap)
}

/// [`chunk_pass`] for N = 1 + D = 3.
pub fn chunk_pass_3(rows: &[f64], comps: &[Prepared<3>], by_field: &ByField<3>, stats: &mut [Stats<3>], heap: &mut Vec<f64>) -> f64 {
    chunk_pass(rows, comps, by_field, stats, heap)
}

/// [`chunk_pass`] for N = 1 + D = 4.
pub fn chunk_pass_4(rows: &[f64], comps: &[Prepared<4>], by_field: &ByField<4>, stats: &mut [Stats<4>], heap: &mut Vec<f64>) -> f64 {
    chunk_pass(rows, comps, by_field, stats, heap)
}
