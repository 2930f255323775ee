//! The baselines the paper compares against (§4–§5; ALGORITHM.md §8).
//!
//! - **direct**: Θ^tar = Θ^src.
//! - **affine**: one map p ↦ M p + c fitted by least squares from C^src to C^tar,
//!   `M = Q̃ᵀ P̃ (P̃ᵀ P̃)⁻¹` on the centred via-points, applied to every component
//!   (μ_s ← M μ_s + c, Σ ← diag(1, M) Σ diag(1, M)ᵀ). When it is under-determined (fewer than
//!   D + 1 via-points, or via-points on a line / in a plane: λ_min(P̃ᵀP̃) below
//!   [`RANK_TOLERANCE`] λ_max), the least-squares similarity is used instead: in 2D a rotation and
//!   uniform scale; in 3D a rotation about z with a uniform scale in (x, y) and a separate
//!   least-squares scale and offset on z. Neither baseline optimises the priors.
//! - **promp** ([`promp`]): Probabilistic Movement Primitives learned from the demonstrations,
//!   conditioned on the via-points.
//! - **kmp** ([`kmp`]): Kernelized Movement Primitives on the source GMR's reference.
//!
//! The two trajectory baselines share one result type, `result.json` document and metrics
//! ([`trajectory`]).

pub mod kmp;
pub mod promp;
pub mod trajectory;

use nalgebra::{Matrix2, Matrix3};

use super::map::{ComponentMap, Vec3};
use super::similarity::fit_similarity_2d;

/// Relative eigenvalue below which P̃ᵀP̃ counts as singular.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// The global least-squares map from `src` to `tar` via-points, as a [`ComponentMap`].
pub fn affine_map(d: usize, src: &[Vec3], tar: &[Vec3]) -> ComponentMap {
    let n = src.len() as f64;
    let mut ps = [0.0; 3];
    let mut pt = [0.0; 3];
    for (p, q) in src.iter().zip(tar) {
        for i in 0..d {
            ps[i] += p[i] / n;
            pt[i] += q[i] / n;
        }
    }
    let mut s = [[0.0; 3]; 3]; // P̃ᵀP̃
    let mut c = [[0.0; 3]; 3]; // Q̃ᵀP̃
    for (p, q) in src.iter().zip(tar) {
        for i in 0..d {
            for j in 0..d {
                s[i][j] += (p[i] - ps[i]) * (p[j] - ps[j]);
                c[i][j] += (q[i] - pt[i]) * (p[j] - ps[j]);
            }
        }
    }
    let mut map = ComponentMap::identity();
    map.anchor_src = ps;
    map.anchor_tar = pt;
    if let Some(inv) = determined_inverse(d, &s) {
        for i in 0..d {
            for j in 0..d {
                map.g[i][j] = (0..d).map(|l| c[i][l] * inv[l][j]).sum();
            }
        }
        return map;
    }
    least_squares_similarity(d, src, tar)
}

/// The least-squares similarity from `src` to `tar` via-points, as a [`ComponentMap`]: in 2D a
/// rotation and uniform scale ([`fit_similarity_2d`]); in 3D a rotation about z with a uniform
/// scale in (x, y) and a separate least-squares scale and offset on z (1 when the source has no
/// spread on z). It maps the centroid of `src` onto the centroid of `tar`. Used by [`affine_map`]
/// when the affine map is under-determined, and by the `promp` baseline.
pub fn least_squares_similarity(d: usize, src: &[Vec3], tar: &[Vec3]) -> ComponentMap {
    let n = src.len().max(1) as f64;
    let mut ps = [0.0; 3];
    let mut pt = [0.0; 3];
    for (p, q) in src.iter().zip(tar) {
        for i in 0..d {
            ps[i] += p[i] / n;
            pt[i] += q[i] / n;
        }
    }
    let mut map = ComponentMap::identity();
    map.anchor_src = ps;
    map.anchor_tar = pt;
    // Least-squares similarity in the plane (about z in 3D) …
    let (g, _, _) = fit_similarity_2d(src, tar);
    for i in 0..2 {
        for j in 0..2 {
            map.g[i][j] = g[i][j];
        }
    }
    // … and z scaled alone.
    if d == 3 {
        let (mut szz, mut czz, mut sxy) = (0.0, 0.0, 0.0);
        for (p, q) in src.iter().zip(tar) {
            szz += (p[2] - ps[2]) * (p[2] - ps[2]);
            czz += (q[2] - pt[2]) * (p[2] - ps[2]);
            sxy += (p[0] - ps[0]).powi(2) + (p[1] - ps[1]).powi(2);
        }
        map.g[2][2] = if szz > 0.0 && szz > RANK_TOLERANCE * sxy { czz / szz } else { 1.0 };
    }
    map
}

/// (P̃ᵀP̃)⁻¹ when it is well determined.
fn determined_inverse(d: usize, s: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let mut out = [[0.0; 3]; 3];
    if d == 2 {
        let m = Matrix2::new(s[0][0], s[0][1], s[1][0], s[1][1]);
        let e = m.symmetric_eigenvalues();
        if !(e.min() > RANK_TOLERANCE * e.max() && e.max() > 0.0) {
            return None;
        }
        let inv = m.try_inverse()?;
        for i in 0..2 {
            for j in 0..2 {
                out[i][j] = inv[(i, j)];
            }
        }
    } else {
        let m = Matrix3::from_fn(|i, j| s[i][j]);
        let e = m.symmetric_eigenvalues();
        if !(e.min() > RANK_TOLERANCE * e.max() && e.max() > 0.0) {
            return None;
        }
        let inv = m.try_inverse()?;
        for i in 0..3 {
            for j in 0..3 {
                out[i][j] = inv[(i, j)];
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn an_exact_affine_map_is_recovered() {
        let src = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 3.0, 0.0]];
        let f = |p: &Vec3| [2.0 * p[0] + 0.5 * p[1] + 1.0, -p[0] + 3.0 * p[1] - 2.0, 0.0];
        let tar: Vec<Vec3> = src.iter().map(f).collect();
        let m = affine_map(2, &src, &tar);
        let x = [0.7, -1.3, 0.0];
        let y = m.apply(2, 0.0, &x);
        let e = f(&x);
        assert_relative_eq!(y[0], e[0], epsilon = 1e-12);
        assert_relative_eq!(y[1], e[1], epsilon = 1e-12);
    }

    #[test]
    fn two_via_points_give_a_similarity_through_both() {
        let src = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let tar = [[1.0, 1.0, 0.0], [1.0, 5.0, 0.0]];
        let m = affine_map(2, &src, &tar);
        for (p, q) in src.iter().zip(&tar) {
            let y = m.apply(2, 0.0, p);
            assert_relative_eq!(y[0], q[0], epsilon = 1e-12);
            assert_relative_eq!(y[1], q[1], epsilon = 1e-12);
        }
    }
}
