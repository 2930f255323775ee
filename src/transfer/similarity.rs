//! The `mkt-similarity` mode (beyond the paper; ALGORITHM.md §5).
//!
//! The paper's A_k is diagonal, so a stroke cannot be rotated. In this mode each segment gets
//! `A = diag(1, s R)`, R the minimal rotation taking the source segment direction Δ^src to the
//! target one Δ^tar and s = |Δ^tar| / |Δ^src|, so `μ^tar_s = p^tar_a + s R (μ^src_s − p^src_a)`.
//! In 2D, with complex numbers, s R is multiplication by w = Δ^tar / Δ^src, i.e.
//! `s R = [[c, −σ], [σ, c]] / |Δ^src|²` with c = Δ^src · Δ^tar and σ = Δ^src × Δ^tar: no angles.
//! In 3D (pick-and-place) the rotation is planar, about the vertical z axis: (x, y) as in 2D,
//! and z scaled alone as in Case 1 (Eq. 5). A Case-2 segment is mapped as a whole, so its pseudo
//! via-points are the images of the source ones and no scale energy is needed. A segment with
//! (almost) no source extent in the plane (or on z) falls back to the time-shear of Case 1, and
//! so does a plane whose scale s would exceed [`MAX_PLANAR_SCALE`] (a short source segment
//! stretched to a long target one would blow the whole stroke up by s).
//!
//! [`fit_similarity_2d`] is the least-squares similarity (Umeyama, in complex form) used by the
//! `affine` baseline when an affine map is under-determined.

use super::map::{ComponentMap, Vec3};

/// Largest planar scale s of a segment's similarity; above it the plane takes the time-shear.
pub const MAX_PLANAR_SCALE: f64 = 4.0;
/// The scales over which the similarity fades into the time-shear, below [`MAX_PLANAR_SCALE`]
/// (so that from it on the plane is the time-shear alone, as before: a fade beyond it swung
/// 3D-pick-box's arc out of the UR5's workspace, `tests/issue_12_defaults.rs`).
pub const PLANAR_SCALE_FADE: f64 = 1.0;

/// The similarity map of a segment and the axes that fell back to the time-shear.
#[allow(clippy::too_many_arguments)]
pub fn similarity_map(
    d: usize,
    src_a: &Vec3,
    src_b: &Vec3,
    tar_a: &Vec3,
    tar_b: &Vec3,
    t_a: f64,
    t_b: f64,
    tol_plane: f64,
    tol_z: f64,
) -> (ComponentMap, [bool; 3]) {
    let mut m = ComponentMap::identity();
    m.anchor_src = *src_a;
    m.anchor_tar = *tar_a;
    m.t0 = t_a;
    let mut degenerate = [false; 3];
    let dt = t_b - t_a;
    let ds = [src_b[0] - src_a[0], src_b[1] - src_a[1]];
    let dq = [tar_b[0] - tar_a[0], tar_b[1] - tar_a[1]];
    let n2 = ds[0] * ds[0] + ds[1] * ds[1];
    // A source segment much shorter in the plane than its target would be blown up by
    // s = |Δ^tar| / |Δ^src| (the 3D-pick-box demo picks and places 36 mm apart: a target
    // 0.3 m apart made s ≈ 8 and sent the arc to x = −2.2 m while passing both via-points).
    // Above MAX_PLANAR_SCALE the plane falls back to the time-shear, as for a degenerate axis.
    // The guard is a C¹ blend (docs/continuity.md): the similarity's weight falls from 1 at
    // s = MAX_PLANAR_SCALE − PLANAR_SCALE_FADE to 0 at s = MAX_PLANAR_SCALE, and the rest goes
    // to the time-shear (both maps share the anchors, so G and h blend linearly).
    let scale = (dq[0] * dq[0] + dq[1] * dq[1]).sqrt() / n2.sqrt();
    // A chord at the degenerate threshold fades in the same way (from tol to 2 tol).
    let weight = if n2.sqrt() > tol_plane {
        (1.0 - super::alignment::ramp(scale, MAX_PLANAR_SCALE - PLANAR_SCALE_FADE, MAX_PLANAR_SCALE))
            * super::alignment::ramp(n2.sqrt(), tol_plane, 2.0 * tol_plane)
    } else {
        0.0
    };
    if weight > 0.0 {
        let c = ds[0] * dq[0] + ds[1] * dq[1];
        let s = ds[0] * dq[1] - ds[1] * dq[0];
        m.g[0][0] = c / n2;
        m.g[0][1] = -s / n2;
        m.g[1][0] = s / n2;
        m.g[1][1] = c / n2;
    }
    if weight < 1.0 {
        for i in 0..2 {
            degenerate[i] = weight < 0.5;
            let h = if dt > 0.0 { (dq[i] - ds[i]) / dt } else { 0.0 };
            m.h[i] = (1.0 - weight) * h;
            for j in 0..2 {
                let identity = if i == j { 1.0 } else { 0.0 };
                m.g[i][j] = if weight > 0.0 { weight * m.g[i][j] + (1.0 - weight) * identity } else { identity };
            }
        }
    }
    if d == 3 {
        let (zs, zq) = (src_b[2] - src_a[2], tar_b[2] - tar_a[2]);
        if zs.abs() > tol_z {
            m.g[2][2] = zq / zs; // Eq. (5) on z
        } else {
            degenerate[2] = true;
            m.h[2] = if dt > 0.0 { (zq - zs) / dt } else { 0.0 };
        }
    }
    (m, degenerate)
}

/// The least-squares similarity q ≈ w p + b in the plane (w complex: scale and rotation), over
/// the first two coordinates of `src`/`tar`. Returns (G, centroid of src, centroid of tar);
/// with no spread in `src` it is the translation of the centroids.
pub fn fit_similarity_2d(src: &[Vec3], tar: &[Vec3]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    fit_2d(src, tar, false)
}

/// As [`fit_similarity_2d`], but W is a scaled reflection: the similarity fitted to the source
/// mirrored in y, times F = diag(1, −1), so q ≈ pt + W (p − ps) with the same centroids.
/// No copy of the source is made.
pub fn fit_reflection_2d(src: &[Vec3], tar: &[Vec3]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    fit_2d(src, tar, true)
}

/// Umeyama in complex form; with `mirror`, over a' = (a_x, −a_y), returning G̃ F.
fn fit_2d(src: &[Vec3], tar: &[Vec3], mirror: bool) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    let n = src.len().max(1) as f64;
    let sign = if mirror { -1.0 } else { 1.0 };
    let mut ps = [0.0; 2];
    let mut pt = [0.0; 2];
    for (p, q) in src.iter().zip(tar) {
        for i in 0..2 {
            ps[i] += p[i] / n;
            pt[i] += q[i] / n;
        }
    }
    let (mut c, mut s, mut nn) = (0.0, 0.0, 0.0);
    for (p, q) in src.iter().zip(tar) {
        let (a, b) = ([p[0] - ps[0], sign * (p[1] - ps[1])], [q[0] - pt[0], q[1] - pt[1]]);
        c += a[0] * b[0] + a[1] * b[1];
        s += a[0] * b[1] - a[1] * b[0];
        nn += a[0] * a[0] + a[1] * a[1];
    }
    let spread: f64 = src.iter().map(|p| (p[0] - ps[0]).abs() + (p[1] - ps[1]).abs()).fold(0.0, f64::max);
    let g = if nn <= (1e-12 * spread.max(1e-300)).powi(2) || nn == 0.0 {
        [[1.0, 0.0], [0.0, 1.0]]
    } else {
        [[c / nn, -s / nn], [s / nn, c / nn]]
    };
    // G̃ F: the second column negated.
    (if mirror { [[g[0][0], -g[0][1]], [g[1][0], -g[1][1]]] } else { g }, ps, pt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_horizontal_stroke_can_become_diagonal() {
        let (m, deg) = similarity_map(2, &[0.0, 0.0, 0.0], &[2.0, 0.0, 0.0], &[1.0, 1.0, 0.0], &[3.0, 3.0, 0.0], 0.0, 1.0, 1e-6, 1e-6);
        assert_eq!(deg, [false; 3]);
        let end = m.apply(2, 1.0, &[2.0, 0.0, 0.0]);
        assert_relative_eq!(end[0], 3.0, epsilon = 1e-12);
        assert_relative_eq!(end[1], 3.0, epsilon = 1e-12);
        // Uniform scale √2, rotation 45°: a point above the stroke stays on its left.
        let up = m.apply(2, 0.5, &[1.0, 1.0, 0.0]);
        assert_relative_eq!(up[0], 1.0, epsilon = 1e-12);
        assert_relative_eq!(up[1], 3.0, epsilon = 1e-12);
    }

    #[test]
    fn a_short_source_segment_is_not_blown_up() {
        // Source 36 mm apart in the plane (3D-pick-box), target 0.30 m: s ≈ 8 > 4, so the
        // plane takes the time-shear; a point 0.1 m off the stroke stays 0.1 m off.
        let (m, deg) = similarity_map(3, &[0.0, 0.0, 0.0], &[0.036, 0.0, 0.26], &[0.0, 0.0, 0.0], &[0.0, 0.30, 0.26], 0.0, 1.0, 1e-6, 1e-6);
        assert_eq!(deg, [true, true, false]);
        let end = m.apply(3, 1.0, &[0.036, 0.0, 0.26]);
        assert_relative_eq!(end[0], 0.0, epsilon = 1e-12);
        assert_relative_eq!(end[1], 0.30, epsilon = 1e-12);
        let off = m.apply(3, 0.5, &[0.018, 0.1, 0.13]);
        assert!((off[1] - 0.25).abs() < 1e-12 && (off[0] - 0.0).abs() < 1e-12, "{off:?}");
    }

    #[test]
    fn least_squares_similarity_recovers_an_exact_one() {
        let src = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 2.0, 0.0]];
        let w = [0.8, 0.6];
        let tar: Vec<Vec3> = src.iter().map(|p| [w[0] * p[0] - w[1] * p[1] + 5.0, w[1] * p[0] + w[0] * p[1] - 1.0, 0.0]).collect();
        let (g, ps, pt) = fit_similarity_2d(&src, &tar);
        for (p, q) in src.iter().zip(&tar) {
            let x = g[0][0] * (p[0] - ps[0]) + g[0][1] * (p[1] - ps[1]) + pt[0];
            let y = g[1][0] * (p[0] - ps[0]) + g[1][1] * (p[1] - ps[1]) + pt[1];
            assert_relative_eq!(x, q[0], epsilon = 1e-12);
            assert_relative_eq!(y, q[1], epsilon = 1e-12);
        }
    }
}
