//! The global alignment of `auto` (beyond the paper; docs/auto-method.md, "Global alignment").
//!
//! The per-segment maps of the paper (Eqs. 5–9, 11–14) see one segment at a time, so a target
//! that is the whole source rotated, scaled or mirrored is rebuilt from per-axis stretches of
//! each stroke, and the letter's shape is lost (rotated by 90°, W's diagonal strokes become
//! axis-swapped stretches). Before its segment maps, `auto` therefore fits one similarity to
//! all M via-points by least squares (Umeyama's method; in the plane in complex form):
//!
//! ```text
//! S(x) = q̄ + W (x − p̄),   W = s R                  (2D)
//! s R = argmin Σ_m ‖s R (p_m − p̄) − (q_m − q̄)‖²    over rotations R, or reflections when
//!                                                   that fits clearly better (below)
//! W = [R 0; 0 1]                                    (3D: rigid, R of the same fit)
//! ```
//!
//! with p̄, q̄ the centroids of the source and target via-points (over x, y; in 3D z is only
//! translated by its centroids). In 3D the alignment is rigid: a pick-and-place arc keeps its
//! height and its sideways clearance, and the residual shear of the segments stretches it
//! between the new pick and place (a planar scale s of the 36 mm pick-box demo stretched to a
//! free pick and place on the table swung the arc out of the UR5's reach:
//! `tests/issue_12_defaults.rs`). The segment maps then take
//! S(p_m) to q_m: when the target is a similarity of the source, every segment's γ of Eq. 5 is 1
//! and the transfer is S itself (the shape is kept exactly); otherwise the segments carry only
//! the residual. Each component's final map is the segment map composed with S
//! ([`ComponentMap::compose`]), so GMR, Eq. 10 and the exact refinement see one affine map per
//! component as before.
//!
//! **Reflections.** With two via-points, or collinear ones, a rotation and a reflection fit
//! equally well; a reflection is taken only when its residual is below
//! [`REFLECTION_RATIO`] × the rotation's and the rotation misses by more than
//! [`REFLECTION_MIN_RMS`] × size (root mean square over the via-points), so noise on a few
//! via-points never mirrors a letter.
//!
//! **Guards.** No alignment (S = identity, the segment maps alone as before) when the source
//! via-points have no planar spread, or in 2D when the scale s lies outside
//! [1 / [`MAX_SCALE`], [`MAX_SCALE`]] (a short source stretched far, or target via-points piled
//! up: the segment maps and their fallbacks handle those).

use super::map::{ComponentMap, Vec3};
use super::similarity::{fit_reflection_2d, fit_similarity_2d};
use serde::Serialize;

/// Bounds of the planar scale of the alignment (2D).
pub const MAX_SCALE: f64 = 4.0;
/// The source via-points must reach this fraction of the size from their centroid (in the
/// plane), or their rotation is not determined by the motion.
pub const MIN_SPAN: f64 = 0.15;
/// A reflection must have less than this fraction of the rotation's residual.
pub const REFLECTION_RATIO: f64 = 0.25;
/// … and the rotation must miss by more than this fraction of the size (RMS over via-points).
pub const REFLECTION_MIN_RMS: f64 = 0.05;

/// The similarity S fitted to the via-points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GlobalAlignment {
    /// Planar scale s (1 in 3D, where the alignment is rigid).
    pub scale: f64,
    /// Planar rotation angle in degrees (of the reflected source when `reflected`).
    pub angle_deg: f64,
    /// Whether the plane is mirrored (about the source's x axis, then rotated).
    pub reflected: bool,
    /// S as a component map.
    #[serde(skip)]
    pub map: ComponentMap,
}

fn planar_residual(g: &[[f64; 2]; 2], ps: &[f64; 2], pt: &[f64; 2], src: &[Vec3], tar: &[Vec3]) -> f64 {
    src.iter()
        .zip(tar)
        .map(|(p, q)| {
            let x = pt[0] + g[0][0] * (p[0] - ps[0]) + g[0][1] * (p[1] - ps[1]) - q[0];
            let y = pt[1] + g[1][0] * (p[0] - ps[0]) + g[1][1] * (p[1] - ps[1]) - q[1];
            x * x + y * y
        })
        .sum()
}

/// The least-squares similarity from `source` to `target` via-points (see the module docs), or
/// `None` where a guard applies. `size` is the source's size (bounding-box diagonal).
pub fn fit(d: usize, source: &[Vec3], target: &[Vec3], size: f64) -> Option<GlobalAlignment> {
    let m = source.len();
    if m < 2 || d < 2 {
        return None;
    }
    let n = m as f64;
    let (g_rotation, ps, pt) = fit_similarity_2d(source, target);
    let span = source.iter().map(|p| (p[0] - ps[0]).hypot(p[1] - ps[1])).fold(0.0, f64::max);
    if span.is_nan() || span < MIN_SPAN * size {
        return None;
    }
    let (g_reflected, _, _) = fit_reflection_2d(source, target);
    let r_rot = planar_residual(&g_rotation, &ps, &pt, source, target);
    let r_ref = planar_residual(&g_reflected, &ps, &pt, source, target);
    let reflected = r_ref < REFLECTION_RATIO * r_rot && r_rot > n * (REFLECTION_MIN_RMS * size).powi(2);
    let w = if reflected { g_reflected } else { g_rotation };
    // W's first column is s (cos θ, sin θ) for both kinds (F = diag(1, −1) keeps it).
    let fitted_scale = w[0][0].hypot(w[1][0]);
    if !(fitted_scale.is_finite() && fitted_scale > 0.0) {
        return None;
    }
    // 2D: the similarity, within the scale guard. 3D: rigid, the rotation alone.
    let scale = if d == 3 { 1.0 } else { fitted_scale };
    if d == 2 && !(1.0 / MAX_SCALE..=MAX_SCALE).contains(&scale) {
        return None;
    }
    let mut map = ComponentMap::identity();
    for i in 0..2 {
        for j in 0..2 {
            map.g[i][j] = w[i][j] * scale / fitted_scale;
        }
        map.anchor_src[i] = ps[i];
        map.anchor_tar[i] = pt[i];
    }
    if d == 3 {
        map.anchor_src[2] = source.iter().map(|p| p[2]).sum::<f64>() / n;
        map.anchor_tar[2] = target.iter().map(|p| p[2]).sum::<f64>() / n;
    }
    let angle_deg = w[1][0].atan2(w[0][0]).to_degrees();
    Some(GlobalAlignment { scale, angle_deg, reflected, map })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    const SRC: [Vec3; 5] = [[0.0, 0.0, 0.0], [1.0, 3.0, 0.0], [2.0, 1.0, 0.0], [3.0, 3.0, 0.0], [4.0, 0.0, 0.0]];

    #[test]
    fn recovers_a_rotation_and_scale_exactly() {
        let (c, s) = (30f64.to_radians().cos() * 1.5, 30f64.to_radians().sin() * 1.5);
        let tar: Vec<Vec3> = SRC.iter().map(|p| [c * p[0] - s * p[1] + 2.0, s * p[0] + c * p[1] - 1.0, 0.0]).collect();
        let a = fit(2, &SRC, &tar, 5.0).unwrap();
        assert!(!a.reflected);
        assert_relative_eq!(a.scale, 1.5, epsilon = 1e-12);
        assert_relative_eq!(a.angle_deg, 30.0, epsilon = 1e-9);
        for (p, q) in SRC.iter().zip(&tar) {
            let y = a.map.apply(2, 0.0, p);
            assert_relative_eq!(y[0], q[0], epsilon = 1e-12);
            assert_relative_eq!(y[1], q[1], epsilon = 1e-12);
        }
    }

    #[test]
    fn mirrors_only_when_the_target_is_clearly_a_mirror() {
        // W mirrored about a vertical line: the reflection fits exactly, the rotation cannot.
        let tar: Vec<Vec3> = SRC.iter().map(|p| [4.0 - p[0], p[1], 0.0]).collect();
        let a = fit(2, &SRC, &tar, 5.0).unwrap();
        assert!(a.reflected);
        for (p, q) in SRC.iter().zip(&tar) {
            let y = a.map.apply(2, 0.0, p);
            assert_relative_eq!(y[0], q[0], epsilon = 1e-12);
            assert_relative_eq!(y[1], q[1], epsilon = 1e-12);
        }
        // Two via-points: both fit exactly, the rotation is kept.
        let b = fit(2, &SRC[..2], &tar[..2], 5.0).unwrap();
        assert!(!b.reflected);
        // One via-point moved by 0.2: still a rotation.
        let mut moved = SRC.to_vec();
        moved[2][1] += 0.2;
        assert!(!fit(2, &SRC, &moved, 5.0).unwrap().reflected);
    }

    #[test]
    fn guards_refuse_extreme_scales_and_no_spread() {
        let far: Vec<Vec3> = SRC.iter().map(|p| [10.0 * p[0], 10.0 * p[1], 0.0]).collect();
        assert!(fit(2, &SRC, &far, 5.0).is_none());
        let same = [[1.0, 1.0, 0.0]; 3];
        assert!(fit(2, &same, &SRC[..3], 5.0).is_none());
        // 3D: rigid. The plane rotated by 90° and scaled by 2 gives the rotation alone; z is translated.
        let src3: Vec<Vec3> = SRC.iter().map(|p| [p[0], p[1], p[1]]).collect();
        let tar3: Vec<Vec3> = src3.iter().map(|p| [-2.0 * p[1], 2.0 * p[0], p[2] + 1.0]).collect();
        let a = fit(3, &src3, &tar3, 5.0).unwrap();
        assert_relative_eq!(a.scale, 1.0);
        assert_relative_eq!(a.angle_deg, 90.0, epsilon = 1e-9);
        let y = a.map.apply(3, 0.0, &src3[1]);
        let along = a.map.apply_direction(3, 0.0, &[1.0, 0.0, 0.0]);
        assert_relative_eq!(along[0], 0.0, epsilon = 1e-12);
        assert_relative_eq!(along[1], 1.0, epsilon = 1e-12);
        assert_relative_eq!(y[2] - src3[1][2], 1.0, epsilon = 1e-12);
    }
}
