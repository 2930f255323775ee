//! The `auto` method (beyond the paper; docs/auto-method.md). The source is first aligned to
//! the via-points by one least-squares similarity S ([`super::alignment`]; in 2D its planar
//! part, and a factor per segment, then replaced by the shape-optimal ones of
//! [`super::alignment::ShapeMoments`]); then each segment,
//! from (S p_a, S p_b) to (q_a, q_b), is mapped by the residual shear ([`residual_shear`]) where
//! its residual fraction ([`residual_fraction`]) is at most [`RESIDUAL_BOUND`] (in 3D always),
//! and otherwise, by the rule below, by the paper's diagonal A_k where it is well conditioned
//! or the similarity map ([`super::similarity`]) where it is not. Without an alignment (a guard
//! of [`super::alignment::fit`]) the rule alone applies, on the source itself.
//!
//! The per-axis scale of Eq. 5, γ_d = Δ^tar_d / Δ^src_d, is ill-conditioned when the source
//! segment is nearly aligned with an axis (Δ^src_d small against the chord) and it hooks the
//! stroke when it flips the axis against the rest of the motion. Reported case: letter N's
//! stem, Δx = −0.93 on a 13.4 extent, its top moved 3 units right: γ_x = −2.2, a hooked stem.
//! With the planar chord Δ^src = (Δ^src_x, Δ^src_y) and the motion's orientation per axis
//!
//! ```text
//! o_d = sign Σ_m Δ^src_m,d Δ^tar_m,d        (over all segments m; +1 when 0; a mirror gives −1)
//! ```
//!
//! a segment switches to the similarity when, on the planar axes (x, y; z is scaled alone in
//! both modes), in this order:
//!
//! 1. **axis-aligned**: |Δ^src_d| < [`ALIGNED_FRACTION`] · ‖Δ^src‖ for an axis d;
//! 2. **sign flip**: sign γ_d ≠ o_d for an axis d (a mirror of the whole motion keeps the
//!    diagonal; a flip of one segment against the others does not);
//! 3. **scale ratio**: max_d |γ_d| / min_d |γ_d| > [`RATIO_BOUND`].
//!
//! A segment whose planar chord is below the degenerate threshold keeps the diagonal (and its
//! time-shear fallback). Each segment's mode goes into the knowledge output, and each switch
//! into a `mode_switched` warning naming the segment and the reason.
//!
//! **Continuity (issue 23; docs/continuity.md).** None of these tests is a switch any more: a
//! segment's map is the blend σ · shear + (1 − σ) ((1 − v) · diagonal + v · similarity) of the
//! candidate maps ([`super::map::ComponentMap::lerp`]), with σ = [`shear_weight`] of the residual
//! fraction and v = [`similarity_weight`], C¹ ramps that start at the thresholds above (the
//! orientation soft: [`soft_orientation`]). The tests that depend on the source alone (the
//! aligned-axis fraction, the degenerate chord) stay tests. The knowledge output reports the
//! mode of largest weight; the warning is given where the similarity's weight is at least ½.

use nalgebra::Complex;
use serde::Serialize;

use super::map::{norm, sub, ComponentMap, Vec3, MAX_D};
use super::paper::segments::Case;

/// An axis whose source step is below this fraction of the planar chord counts as aligned.
pub const ALIGNED_FRACTION: f64 = 0.15;
/// … and the aligned-axis rule fades out between [`ALIGNED_FRACTION`] and this fraction.
pub const ALIGNED_FRACTION_FADE: f64 = 0.2;
/// An aligned axis switches only if its γ differs from the other axis's by more than this
/// fraction (an unchanged or uniformly scaled segment keeps the diagonal).
pub const ALIGNED_GAMMA_SPREAD: f64 = 0.25;
/// Largest ratio of the per-axis scales |γ_x| / |γ_y| (either way) kept diagonal.
pub const RATIO_BOUND: f64 = 4.0;

/// Largest residual fraction ([`residual_fraction`]) of a globally aligned 2D segment mapped by
/// the residual shear; above it the stroke is reshaped by the diagonal A_k. In 3D every aligned
/// segment takes the shear: a pick-and-place arc is carried by its height profile, which the
/// shear keeps, while A_k of a short demo stretched to a long move scales its sideways wobble
/// by the same factor (out of the UR5's workspace: `tests/issue_12_defaults.rs`). Chosen from the
/// sweep in docs/auto-method.md (median shape distance over the `mkt eval` tasks).
pub const RESIDUAL_BOUND: f64 = 2.0;

/// The Case-2 scale energy of `auto`: measured by
/// `tests/transfer_auto.rs::autos_scale_energy_is_the_better_of_the_two_on_case2_letters`
/// (median shape distance over 65 Case-2 tasks: log-square 4.383e-3, lncosh 4.387e-3).
pub const AUTO_SCALE_ENERGY: super::paper::case2::ScaleEnergy = super::paper::case2::ScaleEnergy::LogSquare;

/// How a segment is mapped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SegmentMode {
    /// The paper's diagonal A_k (Eqs. 5–9, or 11–14 for Case 2).
    #[default]
    Diagonal,
    /// Rotation plus uniform scale of the segment (`mkt-similarity`).
    Similarity,
    /// The globally aligned stroke kept (in 2D turned and scaled by the segment's factor of the
    /// shape-optimal alignment, [`super::alignment::ShapeMoments`]), plus a displacement linear
    /// in time from the residual at its first via-point to that at its last ([`residual_shear`]).
    Shear,
}

/// Why `auto` chose the similarity for a segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SwitchReason {
    /// The source segment is nearly aligned with an axis.
    AxisAligned {
        /// The axis with (almost) no source step.
        axis: usize,
        /// |Δ^src_axis| / ‖Δ^src‖.
        fraction: f64,
    },
    /// γ on an axis has the opposite sign of the motion's orientation there.
    SignFlip {
        /// The axis.
        axis: usize,
        /// Its γ.
        gamma: f64,
    },
    /// The per-axis scales differ by more than [`RATIO_BOUND`].
    ScaleRatio {
        /// max |γ| / min |γ|.
        ratio: f64,
    },
}

impl SwitchReason {
    /// A short description.
    pub fn describe(&self) -> String {
        const AXES: [&str; 3] = ["x", "y", "z"];
        match *self {
            Self::AxisAligned { axis, fraction } => {
                format!("the source segment is nearly aligned with an axis (|Δ{}| is {:.1} % of its chord)", AXES[axis], 100.0 * fraction)
            }
            Self::SignFlip { axis, gamma } => {
                format!("Eq. 5 would flip {} against the rest of the motion (γ_{} = {gamma:.3})", AXES[axis], AXES[axis])
            }
            Self::ScaleRatio { ratio } => format!("the per-axis scales of Eq. 5 differ by a factor {ratio:.2} (bound {RATIO_BOUND})"),
        }
    }
}

/// ‖Δ^tar − Δ^src‖ / ‖Δ^src‖ of a segment (p_a, p_b) → (q_a, q_b): how much of the stroke the
/// target changes (∞ for a source segment of no extent).
pub fn residual_fraction(d: usize, pa: &Vec3, pb: &Vec3, qa: &Vec3, qb: &Vec3) -> f64 {
    let ds = sub(pb, pa);
    let change = norm(d, &sub(&sub(qb, qa), &ds));
    let chord = norm(d, &ds);
    if chord > 0.0 {
        change / chord
    } else {
        f64::INFINITY
    }
}

/// [`residual_fraction`] of an aligned segment (S p_a, S p_b) → (q_a, q_b), over the larger of
/// its aligned chord and `source_chord`, the chord ‖p_b − p_a‖ of the source itself. Over the
/// aligned chord alone, an alignment that shrinks the source (scale s < 1, the targets closing
/// up) made every segment's fraction grow as 1 / s, and its diagonal and similarity modes over
/// the collapsed chords took over and jumped (O, a mixed task: 28 × the step;
/// docs/continuity.md). For s ≥ 1 it is [`residual_fraction`].
pub fn aligned_residual_fraction(d: usize, pa: &Vec3, pb: &Vec3, qa: &Vec3, qb: &Vec3, source_chord: f64) -> f64 {
    let ds = sub(pb, pa);
    let change = norm(d, &sub(&sub(qb, qa), &ds));
    let chord = norm(d, &ds).max(source_chord);
    if chord > 0.0 {
        change / chord
    } else {
        f64::INFINITY
    }
}

/// The residual shear of a segment: x' = q_a + W (x − p_a) + h (t − t_a) with
/// h = ((q_b − q_a) − W (p_b − p_a)) / (t_b − t_a), so (t_a, p_a) ↦ q_a and (t_b, p_b) ↦ q_b
/// and the stroke keeps its shape (the Case-1 time-shear of a degenerate axis, on every axis).
/// W is the identity, or in the plane the rotation and scale of the complex factor `detail`
/// (the shape-optimal per-segment factor of [`super::alignment::ShapeMoments::refine`]).
#[allow(clippy::too_many_arguments)]
pub fn residual_shear(d: usize, pa: &Vec3, pb: &Vec3, qa: &Vec3, qb: &Vec3, ta: f64, tb: f64, detail: Complex<f64>) -> ComponentMap {
    let mut map = ComponentMap::diagonal(d, &[1.0; MAX_D], &[0.0; MAX_D], pa, qa, ta);
    if d >= 2 {
        map.g[0][0] = detail.re;
        map.g[0][1] = -detail.im;
        map.g[1][0] = detail.im;
        map.g[1][1] = detail.re;
    }
    let step = map.apply_direction(d, 0.0, &sub(pb, pa));
    if tb > ta {
        for i in 0..d {
            map.h[i] = ((qb[i] - qa[i]) - step[i]) / (tb - ta);
        }
    }
    map
}

/// The motion's orientation o_d per axis from the source and target via-points.
pub fn orientation(d: usize, source: &[Vec3], target: &[Vec3]) -> Vec3 {
    let mut o = [1.0; 3];
    for axis in 0..d {
        let s: f64 = source.windows(2).zip(target.windows(2)).map(|(p, q)| (p[1][axis] - p[0][axis]) * (q[1][axis] - q[0][axis])).sum();
        if s < 0.0 {
            o[axis] = -1.0;
        }
    }
    o
}

/// The residual fractions over which a segment's shear weight falls from 1 to 0 (C¹ ramp
/// from [`RESIDUAL_BOUND`]; docs/continuity.md).
pub const RESIDUAL_FADE: f64 = 4.0;
/// The band of −γ_d o_d over which the sign-flip rule's weight rises from 0 to 1.
pub const SIGN_BAND: f64 = 0.5;
/// The band of the scale ratio over which its rule's weight rises (from [`RATIO_BOUND`]).
pub const RATIO_FADE: f64 = 4.0;
/// The band of the aligned axis's γ spread over which its rule's weight rises (from
/// [`ALIGNED_GAMMA_SPREAD`]).
pub const SPREAD_FADE: f64 = 0.1;
/// The orientation o_d is soft: Σ_m Δ^src_m,d Δ^tar_m,d over this fraction of
/// Σ_m |Δ^src_m,d| |Δ^tar_m,d|, clamped to [−1, 1].
pub const ORIENTATION_BAND: f64 = 0.1;

/// The Case-1 map (Eqs. 5–9) with its degenerate-axis test as a blend (`auto`; the paper's
/// [`super::paper::case1::case1_map`] keeps the test): on an axis whose source step |Δ^src_d| lies
/// between tol_d and [`DEGENERATE_FADE`] × tol_d, γ_d and the time-shear are blended with the
/// weight w = ramp(|Δ^src_d|; tol_d, 2 tol_d): G_dd = w γ_d + (1 − w), h_d = (1 − w) h_d^shear,
/// which still takes p_b to q_b. Under the alignment the source step is that of S p, which
/// moves with the targets (K, a stroke turning through an axis: a jump of 510 × the step).
#[allow(clippy::too_many_arguments)]
pub fn case1_map_blended(
    d: usize,
    pa: &Vec3,
    pb: &Vec3,
    qa: &Vec3,
    qb: &Vec3,
    ta: f64,
    tb: f64,
    tol: &Vec3,
) -> super::paper::case1::Case1Map {
    let mut out = super::paper::case1::case1_map(d, pa, pb, qa, qb, ta, tb, tol);
    let dt = tb - ta;
    for i in 0..d {
        let (ds, dq) = (pb[i] - pa[i], qb[i] - qa[i]);
        let w = super::alignment::ramp(ds.abs(), tol[i], DEGENERATE_FADE * tol[i]);
        if w > 0.0 && w < 1.0 {
            let shear = if dt > 0.0 { (dq - ds) / dt } else { 0.0 };
            out.map.g[i][i] = w * (dq / ds) + (1.0 - w);
            out.map.h[i] = (1.0 - w) * shear;
            out.degenerate[i] = w < 0.5;
        }
    }
    out
}

/// The source steps over which `auto`'s degenerate-axis test fades: from tol to this × tol.
pub const DEGENERATE_FADE: f64 = 2.0;

/// The planar chords (in multiples of the degenerate threshold tol, which is 2 % of the
/// extent) over which `auto`'s short-chord shear fades out: weight 1 up to 5 tol (10 % of the
/// extent), 0 from 10 tol.
pub const SHORT_CHORD: [f64; 2] = [5.0, 10.0];

/// The shear's weight for a segment whose planar source chord is `chord` (degenerate threshold
/// `tol_plane`): 1 − ramp(chord; 5 tol, 10 tol). On a chord this short against the motion
/// (start and end of a closed letter: D, O, Q) Eq. 5's γ and the similarity's scale divide by
/// almost nothing and the modes' results swing with the target's direction (a jump of 87 × the
/// step on D, Case 2); the residual shear carries the stroke whole instead.
pub fn short_chord_weight(chord: f64, tol_plane: f64) -> f64 {
    1.0 - super::alignment::ramp(chord, SHORT_CHORD[0] * tol_plane, SHORT_CHORD[1] * tol_plane)
}

/// The weight of the shear for a segment of residual fraction `rho` (1 up to
/// [`RESIDUAL_BOUND`], 0 from [`RESIDUAL_BOUND`] + [`RESIDUAL_FADE`]).
pub fn shear_weight(rho: f64) -> f64 {
    1.0 - super::alignment::ramp(rho, RESIDUAL_BOUND, RESIDUAL_BOUND + RESIDUAL_FADE)
}

/// The soft orientation o_d ∈ [−1, 1] per axis (see [`ORIENTATION_BAND`]): ±1 where
/// [`orientation`] is clearly ±1, continuous in the targets.
pub fn soft_orientation(d: usize, source: &[Vec3], target: &[Vec3]) -> Vec3 {
    let mut o = [1.0; 3];
    for axis in 0..d {
        let (mut s, mut a) = (0.0, 0.0);
        for (p, q) in source.windows(2).zip(target.windows(2)) {
            let v = (p[1][axis] - p[0][axis]) * (q[1][axis] - q[0][axis]);
            s += v;
            a += v.abs();
        }
        if a > 0.0 {
            o[axis] = (s / (ORIENTATION_BAND * a)).clamp(-1.0, 1.0);
        }
    }
    o
}

/// The continuous form of [`choose`] (docs/continuity.md): the weight v ∈ [0, 1] of the
/// similarity against the diagonal A_k for a segment (p_a, p_b) → (q_a, q_b) of `case`, and
/// the reason of the largest rule. Each rule's test becomes a C¹ ramp of its measure (the
/// aligned-axis fraction and the degenerate chord depend on the source alone and stay tests):
/// v = ramp(spread) for an aligned axis of Case 1 (0 in Case 2), else
/// max(ramp(−γ_x o_x), ramp(−γ_y o_y), ramp(ratio)), with `orientation` soft
/// ([`soft_orientation`]).
pub fn similarity_weight(
    case: Case,
    pa: &Vec3,
    pb: &Vec3,
    qa: &Vec3,
    qb: &Vec3,
    orientation: &Vec3,
    tol_plane: f64,
) -> (f64, Option<SwitchReason>) {
    use super::alignment::ramp;
    let ds = [pb[0] - pa[0], pb[1] - pa[1]];
    let dq = [qb[0] - qa[0], qb[1] - qa[1]];
    let chord = ds[0].hypot(ds[1]);
    // Under the alignment the source chord is S p, which moves with the targets, so its tests
    // are ramps too: the degenerate chord (weight from tol to 2 tol) and the aligned axis.
    let chord_weight = ramp(chord, tol_plane, 2.0 * tol_plane);
    if chord_weight <= 0.0 {
        return (0.0, None);
    }
    let gamma = [dq[0] / ds[0], dq[1] / ds[1]];
    let (rules, reason) = sign_and_ratio(&gamma, orientation);
    let axis = if ds[0].abs() <= ds[1].abs() { 0 } else { 1 };
    let fraction = ds[axis].abs() / chord;
    // The aligned-axis rule's weight: 1 below ALIGNED_FRACTION, 0 from ALIGNED_FRACTION_FADE.
    let aligned = 1.0 - ramp(fraction, ALIGNED_FRACTION, ALIGNED_FRACTION_FADE);
    let v_aligned = if aligned > 0.0 && case == Case::One {
        let other = gamma[1 - axis];
        let spread = (gamma[axis] - other).abs() / other.abs();
        if spread.is_nan() {
            0.0
        } else {
            ramp(spread, ALIGNED_GAMMA_SPREAD, ALIGNED_GAMMA_SPREAD + SPREAD_FADE)
        }
    } else {
        0.0
    };
    let v = chord_weight * (aligned * v_aligned + (1.0 - aligned) * rules);
    let reason = if aligned * v_aligned >= (1.0 - aligned) * rules {
        (v_aligned > 0.0).then_some(SwitchReason::AxisAligned { axis, fraction })
    } else {
        reason
    };
    (v, reason)
}

/// The sign-flip and scale-ratio rules as one weight (the larger) and its reason.
fn sign_and_ratio(gamma: &[f64; 2], orientation: &Vec3) -> (f64, Option<SwitchReason>) {
    use super::alignment::ramp;
    let mut best = (0.0, None);
    for axis in 0..2 {
        let v = ramp(-gamma[axis] * orientation[axis], 0.0, SIGN_BAND);
        if v > best.0 {
            best = (v, Some(SwitchReason::SignFlip { axis, gamma: gamma[axis] }));
        }
    }
    let (a, b) = (gamma[0].abs(), gamma[1].abs());
    let ratio = a.max(b) / a.min(b).max(f64::MIN_POSITIVE);
    let v = ramp(ratio, RATIO_BOUND, RATIO_BOUND + RATIO_FADE);
    if v > best.0 {
        best = (v, Some(SwitchReason::ScaleRatio { ratio }));
    }
    best
}

/// `None` to keep the diagonal, or the reason to switch a segment (p_a, p_b) → (q_a, q_b) of
/// `case` to the similarity; `tol_plane` is the degenerate threshold of the planar chord: the
/// rule as a test (the old hard switch), which is where [`similarity_weight`]'s weight is above
/// 0 (each of its bands starts at the rule's threshold).
pub fn choose(case: Case, pa: &Vec3, pb: &Vec3, qa: &Vec3, qb: &Vec3, orientation: &Vec3, tol_plane: f64) -> Option<SwitchReason> {
    let (v, reason) = similarity_weight(case, pa, pb, qa, qb, orientation, tol_plane);
    if v > 0.0 {
        reason
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_n_stem_switches_and_a_plain_stretch_does_not() {
        let o = [1.0, 1.0, 1.0];
        // N's stem: Δx = −0.93, Δy = 13.4, top moved 3 units right.
        let r = choose(Case::One, &[0.0, 0.0, 0.0], &[-0.93, 13.4, 0.0], &[0.0, 0.0, 0.0], &[2.07, 13.4, 0.0], &o, 1e-3);
        assert!(matches!(r, Some(SwitchReason::AxisAligned { axis: 0, .. })), "{r:?}");
        // A diagonal stroke stretched by 1.5 × 1.2 stays diagonal.
        assert_eq!(choose(Case::One, &[0.0; 3], &[4.0, 3.0, 0.0], &[0.0; 3], &[6.0, 3.6, 0.0], &o, 1e-3), None);
        // Flipping one stroke's x against the motion switches; the same flip in a mirrored motion does not.
        assert!(matches!(
            choose(Case::One, &[0.0; 3], &[4.0, 3.0, 0.0], &[0.0; 3], &[-4.0, 3.0, 0.0], &o, 1e-3),
            Some(SwitchReason::SignFlip { axis: 0, .. })
        ));
        assert_eq!(choose(Case::One, &[0.0; 3], &[4.0, 3.0, 0.0], &[0.0; 3], &[-4.0, 3.0, 0.0], &[-1.0, 1.0, 1.0], 1e-3), None);
        // Scale ratio.
        assert!(matches!(
            choose(Case::One, &[0.0; 3], &[4.0, 3.0, 0.0], &[0.0; 3], &[20.0, 3.0, 0.0], &o, 1e-3),
            Some(SwitchReason::ScaleRatio { .. })
        ));
    }
}
