//! `auto`'s shape fit (beyond the paper; docs/auto-method.md, "Shape fit"): the exact via-point
//! refinement that, among all shifts of the component means and slopes that hit the
//! via-points, takes the one whose GMR mean is closest, over the output samples, to the
//! shape-kept deformation of the source that the residual shears describe.
//!
//! Each component of a segment gets one map, so where components of two segments overlap in
//! time, GMR blends two maps and the reproduction leaves the deformation the maps stand for;
//! the minimum-norm refinement of [`super::exact`] then restores the via-points with bumps
//! at the via times. When every segment is in shear mode (2D), that deformation is known
//! sample by sample,
//!
//! ```text
//! R(t) = W_s u(t) + Σ_m φ_m(t) q_m,      u(t) = x(t) − Σ_m φ_m(t) p_m           (t in segment s)
//! ```
//!
//! (the source reproduction x(t) about the piecewise-linear interpolation of its via-points p_m,
//! carried by the segment's planar similarity W_s of [`super::alignment::ShapeMoments::refine`],
//! plus the interpolated target via-points q_m; φ_m are the hat functions of the via times). At
//! the source priors the GMR mean is linear in z = (δ_k, σ_t,k ε_k) per axis, m(t) = m₀(t) + A(t) z
//! with A the row of [`super::exact`]'s C at time t, and the fit is, per axis,
//!
//! ```text
//! min ‖A z − (R − m₀)‖² + μ zᵀ P z + λ ‖z‖²   subject to   C z = q − m₀(t_j)       (n samples, M via-points)
//! P = Σ_t Σ_k w_k β_k (u_k − a)(u_k − a)ᵀ,   u_k = e_k + τ_k e_{K+k},   a = Σ_k β_k u_k (A's row)
//! H = AᵀA + μ P + λ I,   z₀ = H⁻¹ Aᵀ(R − m₀),   z = z₀ + H⁻¹Cᵀ (C H⁻¹ Cᵀ)⁻¹ (q − m₀(t_j) − C z₀)
//! ```
//!
//! with λ = [`RIDGE`] × tr(AᵀA + μ P) / 2K and μ = [`SPREAD_WEIGHT`]: zᵀ P z is the spread the
//! shifts add, Σ_t Σ_k w_k β_k (Δm_k(t) − Δm(t))² of the components' shifts about their mean,
//! with w_k = max(1, 1/(K · mean_t β_k)) ([`super::exact::spread_matrix`]: a component below the
//! even share of the activation counts as if it had it; docs/continuity.md, "Conditioning").
//! Without it, shifts whose predictions cancel in the mean cost nothing and inflated the GMR
//! covariance; with w_k = 1, a split half of small prior could still be sheared off the path. A, C, H and C H⁻¹ Cᵀ depend on the source only, so they
//! are factored once; AᵀR is linear in W_s and q_m through the fixed moments Aᵀ(1_s u) and
//! Aᵀφ_m, and Aᵀm₀ = AᵀA z_c for the components' own z_c = (μ'_k, σ_t,k b'_k), so an update
//! costs O(K (K + S + M)) per axis (its buffers made per call; AᵀA and the factor of H are kept
//! as packed lower triangles). The minimum-norm refinement then polishes
//! what rounding leaves at the via-points.

use super::alignment::detail;
use super::exact::{cholesky_in_place, cholesky_solve, design_row, max_shift, max_slope_shift, spread_matrix, RIDGE as EXACT_RIDGE};
use super::map::{Vec3, MAX_D};

/// Ridge of H, relative to its mean diagonal entry: keeps components with little support on
/// the output samples at their place.
pub const RIDGE: f64 = 1e-6;

/// Weight μ of the spread penalty against the shape error (both sums of squared lengths over
/// the output samples; docs/continuity.md, "Conditioning"). Without it the fit moved D's
/// components by up to 6.7 × the size, whose predictions cancelled in the GMR mean but not in
/// its covariance (a spread 12.7 × the source's). 0.5: the largest of 0.3, 0.5, 1, 3, 10 that
/// keeps `auto`'s median shape distance on `mkt eval` within the README's 0.02.
pub const SPREAD_WEIGHT: f64 = 0.5;

/// The fixed part of the shape fit for one (model, via times) and its buffers.
#[derive(Debug, Clone)]
pub struct ShapeFit {
    k: usize,
    m: usize,
    sigma_t: Vec<f64>,
    /// AᵀA (symmetric), its lower triangle packed by rows ([`pack_lower`]).
    ata: Vec<f64>,
    /// The Cholesky factor L of H = AᵀA + μ P + λ I, packed by rows.
    h_factor: Vec<f64>,
    /// C (source priors), `M × 2K`.
    c: Vec<f64>,
    /// H⁻¹ Cᵀ, `2K × M` (column j = H⁻¹ C_jᵀ).
    h_ct: Vec<f64>,
    /// Cholesky factor of C H⁻¹ Cᵀ, `M × M`.
    s_factor: Vec<f64>,
    /// Aᵀ(1_s u_x) and Aᵀ(1_s u_y), `S × 2K` each (S = M − 1 segments).
    a_ux: Vec<f64>,
    a_uy: Vec<f64>,
    /// Aᵀφ_m, `M × 2K`.
    a_phi: Vec<f64>,
    /// Shifts δ_k of the spatial means.
    pub shift: Vec<Vec3>,
    /// Shifts ε_k of the slopes (position per unit time).
    pub slope_shift: Vec<Vec3>,
}

impl ShapeFit {
    /// Prepares the fit for the source reproduction `xs` (row-major n × 2) at `grid`, source
    /// via-points `source` at `via_times`, and components (μ_t, σ_t², π); `None` where the
    /// matrices cannot be factored (then the minimum-norm refinement alone applies).
    pub fn new(grid: &[f64], xs: &[f64], via_times: &[f64], source: &[Vec3], mu_t: &[f64], var_t: &[f64], priors: &[f64]) -> Option<Self> {
        let (k, m) = (mu_t.len(), via_times.len());
        if m < 2 || k == 0 || xs.len() != 2 * grid.len() || source.len() != m {
            return None;
        }
        let k2 = 2 * k;
        let mut row = vec![0.0; k2];
        let mut ata = vec![0.0; k2 * k2];
        let mut spread = vec![0.0; k2 * k2];
        let mut a_ux = vec![0.0; (m - 1) * k2];
        let mut a_uy = vec![0.0; (m - 1) * k2];
        let mut a_phi = vec![0.0; m * k2];
        let n = grid.len();
        let mut rows = vec![0.0; n * k2];
        let mut tau = vec![0.0; n * k];
        for (i, &t) in grid.iter().enumerate() {
            design_row(t, priors, mu_t, var_t, &mut rows[i * k2..(i + 1) * k2]);
            for c in 0..k {
                tau[i * k + c] = (t - mu_t[c]) / var_t[c].sqrt();
            }
        }
        // The spread penalty P = Σ_t Σ_k w_k β_k (u_k − a)(u_k − a)ᵀ ([`spread_matrix`]).
        spread_matrix(k, &rows, &tau, &mut vec![0.0; k], &mut row, &mut spread);
        for ((row, &t), x) in rows.chunks_exact(k2).zip(grid).zip(xs.chunks_exact(2)) {
            let (s, l, u) = detail(via_times, source, t, x);
            for i in 0..k2 {
                for j in 0..=i {
                    ata[i * k2 + j] += row[i] * row[j];
                }
                a_ux[s * k2 + i] += row[i] * u[0];
                a_uy[s * k2 + i] += row[i] * u[1];
                a_phi[s * k2 + i] += row[i] * (1.0 - l);
                a_phi[(s + 1) * k2 + i] += row[i] * l;
            }
        }
        // AᵀA is symmetric: the lower triangle was summed, the upper is its mirror. Then
        // H = AᵀA + μ P + λ I (module docs).
        for i in 0..k2 {
            for j in 0..i {
                ata[j * k2 + i] = ata[i * k2 + j];
            }
        }
        let mut h_factor = ata.clone();
        for i in 0..k2 {
            for j in 0..k2 {
                h_factor[i * k2 + j] += SPREAD_WEIGHT * spread[i * k2 + j];
            }
        }
        let ridge = RIDGE * (0..k2).map(|i| h_factor[i * k2 + i]).sum::<f64>() / k2 as f64;
        for i in 0..k2 {
            h_factor[i * k2 + i] += ridge;
        }
        if !(ridge > 0.0 && cholesky_in_place(&mut h_factor, k2)) {
            return None;
        }
        let mut c = vec![0.0; m * k2];
        for (j, &t) in via_times.iter().enumerate() {
            design_row(t, priors, mu_t, var_t, &mut c[j * k2..(j + 1) * k2]);
        }
        let mut h_ct = vec![0.0; k2 * m];
        let mut col = vec![0.0; k2];
        for j in 0..m {
            col.copy_from_slice(&c[j * k2..(j + 1) * k2]);
            cholesky_solve(&h_factor, k2, &mut col);
            for i in 0..k2 {
                h_ct[i * m + j] = col[i];
            }
        }
        let mut s_factor = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                s_factor[i * m + j] = (0..k2).map(|q| c[i * k2 + q] * h_ct[q * m + j]).sum();
            }
        }
        // The ridge of the minimum-norm refinement (via times close together make C H⁻¹ Cᵀ
        // near singular); that refinement's polish then removes what the ridge leaves.
        let top = (0..m).map(|i| s_factor[i * m + i]).fold(0.0, f64::max);
        for i in 0..m {
            s_factor[i * m + i] += EXACT_RIDGE * top;
        }
        if !cholesky_in_place(&mut s_factor, m) {
            return None;
        }
        Some(Self {
            k,
            m,
            sigma_t: var_t.iter().map(|v| v.sqrt()).collect(),
            ata: pack_lower(&ata, k2),
            h_factor: pack_lower(&h_factor, k2),
            c,
            h_ct,
            s_factor,
            a_ux,
            a_uy,
            a_phi,
            shift: vec![[0.0; MAX_D]; k],
            slope_shift: vec![[0.0; MAX_D]; k],
        })
    }

    /// Computes [`Self::shift`] and [`Self::slope_shift`] for components with spatial means
    /// `mu` and slopes `slope`, the planar maps `w` of the detail on each segment (W_s,
    /// row-major 2 × 2) and the
    /// target via-points `targets` (see the module docs).
    pub fn solve(&mut self, mu: &[Vec3], slope: &[Vec3], w: &[[[f64; 2]; 2]], targets: &[Vec3]) {
        let (k, m) = (self.k, self.m);
        debug_assert!(mu.len() == k && slope.len() == k && w.len() == m - 1 && targets.len() == m, "shape fit: inputs of the wrong length");
        let k2 = 2 * k;
        // The square matrices unpacked, and the solve's vectors (made per call: a prepared
        // transfer keeps the packed triangles; the same values, so the same bits).
        let (ata, h_factor) = (unpack_symmetric(&self.ata, k2), unpack_symmetric(&self.h_factor, k2));
        let (mut f, mut z, mut r) = (vec![0.0; k2], vec![0.0; k2], vec![0.0; m]);
        for axis in 0..2 {
            // f = Aᵀ R − AᵀA z_c.
            for i in 0..k2 {
                let mut v = 0.0;
                for (seg, ws) in w.iter().enumerate().take(m - 1) {
                    v += ws[axis][0] * self.a_ux[seg * k2 + i] + ws[axis][1] * self.a_uy[seg * k2 + i];
                }
                for (j, q) in targets.iter().enumerate().take(m) {
                    v += q[axis] * self.a_phi[j * k2 + i];
                }
                for c in 0..k {
                    v -= ata[i * k2 + c] * mu[c][axis] + ata[i * k2 + k + c] * self.sigma_t[c] * slope[c][axis];
                }
                f[i] = v;
            }
            z.copy_from_slice(&f);
            cholesky_solve(&h_factor, k2, &mut z);
            // r = q − C (z_c + z₀), then z = z₀ + H⁻¹Cᵀ (C H⁻¹ Cᵀ)⁻¹ r.
            for j in 0..m {
                let row = &self.c[j * k2..(j + 1) * k2];
                let mut v = targets[j][axis];
                for c in 0..k {
                    v -= row[c] * (mu[c][axis] + z[c]) + row[k + c] * (self.sigma_t[c] * slope[c][axis] + z[k + c]);
                }
                r[j] = v;
            }
            cholesky_solve(&self.s_factor, m, &mut r);
            for i in 0..k2 {
                z[i] += (0..m).map(|j| self.h_ct[i * m + j] * r[j]).sum::<f64>();
            }
            for c in 0..k {
                self.shift[c][axis] = z[c];
                self.slope_shift[c][axis] = z[k + c] / self.sigma_t[c];
            }
        }
    }

    /// max_k ‖δ_k‖ (the largest mean shift).
    pub fn max_shift(&self, d: usize) -> f64 {
        max_shift(d, &self.shift)
    }

    /// max_k σ_t,k ‖ε_k‖ (the largest slope shift, as a displacement one time σ away).
    pub fn max_slope_shift(&self, d: usize) -> f64 {
        max_slope_shift(d, &self.slope_shift, &self.sigma_t)
    }
}

/// The lower triangle (diagonal included) of the `n × n` row-major `a`, packed by rows:
/// entry (i, j ≤ i) at i (i + 1) / 2 + j.
fn pack_lower(a: &[f64], n: usize) -> Vec<f64> {
    let mut packed = Vec::with_capacity(n * (n + 1) / 2);
    for i in 0..n {
        packed.extend_from_slice(&a[i * n..i * n + i + 1]);
    }
    packed
}

/// The `n × n` row-major symmetric matrix of a [`pack_lower`] triangle (for a Cholesky factor,
/// whose solve reads only the lower triangle, its upper triangle is the mirror and unused).
fn unpack_symmetric(packed: &[f64], n: usize) -> Vec<f64> {
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let v = packed[i * (i + 1) / 2 + j];
            a[i * n + j] = v;
            a[j * n + i] = v;
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// The fit against a direct solve of its KKT system
    /// [H Cᵀ; C 0] [z; ν] = [Aᵀ(R − m₀); q − m₀(t_j)], with A, C, R and m₀ built here sample by
    /// sample from the definitions in the module docs.
    #[test]
    fn the_fit_solves_its_constrained_least_squares_problem() {
        let grid: Vec<f64> = (0..=120).map(|i| i as f64 / 12.0).collect();
        let curve = |t: f64| [t + (1.1 * t).sin(), (0.7 * t).cos() * 2.0];
        let xs: Vec<f64> = grid.iter().flat_map(|&t| curve(t)).collect();
        let via_times = [0.0, 3.0, 6.5, 10.0];
        let source: Vec<Vec3> = via_times.iter().map(|&t| [curve(t)[0], curve(t)[1], 0.0]).collect();
        let (mu_t, var_t, priors) = ([1.0, 3.5, 6.0, 9.0], [1.5, 2.0, 1.2, 1.8], [0.2, 0.3, 0.25, 0.25]);
        let mu: Vec<Vec3> = (0..4).map(|c| [curve(mu_t[c])[0] + 0.1, curve(mu_t[c])[1] - 0.2, 0.0]).collect();
        let slope: Vec<Vec3> = (0..4).map(|c| [0.9 + 0.1 * c as f64, -0.3, 0.0]).collect();
        let w = [[[1.1, -0.2], [0.2, 1.1]], [[0.9, 0.1], [-0.1, 0.9]], [[1.0, 0.0], [0.0, 1.0]]];
        let targets: Vec<Vec3> = source.iter().enumerate().map(|(j, p)| [p[0] + 0.3 * j as f64, p[1] - 0.4, 0.0]).collect();
        let mut fit = ShapeFit::new(&grid, &xs, &via_times, &source, &mu_t, &var_t, &priors).unwrap();
        fit.solve(&mu, &slope, &w, &targets);

        let (k, n, m) = (4, grid.len(), via_times.len());
        let row = |t: f64| {
            let act: Vec<f64> = (0..k).map(|c| priors[c] * (-(t - mu_t[c]).powi(2) / (2.0 * var_t[c])).exp() / var_t[c].sqrt()).collect();
            let sum: f64 = act.iter().sum();
            let mut r = vec![0.0; 2 * k];
            for c in 0..k {
                r[c] = act[c] / sum;
                r[k + c] = act[c] / sum * (t - mu_t[c]) / var_t[c].sqrt();
            }
            r
        };
        let a = DMatrix::from_fn(n, 2 * k, |i, j| row(grid[i])[j]);
        let cm = DMatrix::from_fn(m, 2 * k, |i, j| row(via_times[i])[j]);
        // Q = AᵀA + μ P with P = Σ_t Σ_k w_k β_k (u_k − a_t)(u_k − a_t)ᵀ, u_k = e_k + τ_k e_{K+k},
        // a_t = Σ_k β_k u_k (A's row), w_k = max(1, n / (K max(Σ_t β_k, 1))).
        let weights: Vec<f64> =
            (0..k).map(|c| (n as f64 / (k as f64 * grid.iter().map(|&t| row(t)[c]).sum::<f64>().max(1.0))).max(1.0)).collect();
        let mut p = DMatrix::zeros(2 * k, 2 * k);
        for &t in &grid {
            let r = row(t);
            let a_t = DVector::from_column_slice(&r);
            for c in 0..k {
                let beta = r[c];
                let tau = r[k + c] / beta;
                let u = DVector::from_fn(2 * k, |j, _| {
                    if j == c {
                        1.0
                    } else if j == k + c {
                        tau
                    } else {
                        0.0
                    }
                });
                let dev = &u - &a_t;
                p += &dev * dev.transpose() * (weights[c] * beta);
            }
        }
        let aa = a.transpose() * &a;
        let q = &aa + p * SPREAD_WEIGHT;
        let ridge = RIDGE * q.trace() / (2 * k) as f64;
        for axis in 0..2 {
            let zc = DVector::from_fn(2 * k, |j, _| if j < k { mu[j][axis] } else { var_t[j - k].sqrt() * slope[j - k][axis] });
            let ideal = DVector::from_fn(n, |i, _| {
                let t = grid[i];
                let s = via_times[1..m - 1].iter().filter(|&&v| v <= t).count();
                let l = (t - via_times[s]) / (via_times[s + 1] - via_times[s]);
                let x = curve(t);
                let u = [x[0] - (1.0 - l) * source[s][0] - l * source[s + 1][0], x[1] - (1.0 - l) * source[s][1] - l * source[s + 1][1]];
                w[s][axis][0] * u[0] + w[s][axis][1] * u[1] + (1.0 - l) * targets[s][axis] + l * targets[s + 1][axis]
            });
            let mut kkt = DMatrix::zeros(2 * k + m, 2 * k + m);
            kkt.view_mut((0, 0), (2 * k, 2 * k)).copy_from(&(&q + DMatrix::identity(2 * k, 2 * k) * ridge));
            kkt.view_mut((0, 2 * k), (2 * k, m)).copy_from(&cm.transpose());
            kkt.view_mut((2 * k, 0), (m, 2 * k)).copy_from(&cm);
            let mut rhs = DVector::zeros(2 * k + m);
            rhs.rows_mut(0, 2 * k).copy_from(&(a.transpose() * &ideal - &aa * &zc));
            let r = DVector::from_fn(m, |j, _| targets[j][axis]) - &cm * &zc;
            rhs.rows_mut(2 * k, m).copy_from(&r);
            let z = kkt.lu().solve(&rhs).unwrap();
            for c in 0..k {
                assert!((fit.shift[c][axis] - z[c]).abs() < 1e-9, "axis {axis}, δ_{c}: {} vs {}", fit.shift[c][axis], z[c]);
                let eps = z[k + c] / var_t[c].sqrt();
                assert!((fit.slope_shift[c][axis] - eps).abs() < 1e-9, "axis {axis}, ε_{c}: {} vs {eps}", fit.slope_shift[c][axis]);
            }
            // And the shifted mean passes through the targets.
            let mut shifted = zc.clone();
            for c in 0..k {
                shifted[c] += fit.shift[c][axis];
                shifted[k + c] += var_t[c].sqrt() * fit.slope_shift[c][axis];
            }
            let at_vias = &cm * shifted;
            for j in 0..m {
                assert!((at_vias[j] - targets[j][axis]).abs() < 1e-9, "via {j}");
            }
        }
    }
}
