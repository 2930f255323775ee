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
//! **Shape-optimal alignment (2D).** With every segment sheared the result is, sample by
//! sample, R(t) = W_s u(t) + Σ_m φ_m(t) q_m: the source's detail u(t) = x(t) − Σ_m φ_m(t) p_m
//! about the piecewise-linear interpolation of its via-points (φ_m the hat functions of the via
//! times), carried by a planar similarity W_s, plus the interpolated targets. [`ShapeMoments`]
//! replaces the least-squares W by the one that minimises the Procrustes disparity of R to x,
//! the maximiser of the Rayleigh quotient |cᴴ g|² / cᴴ G c over R = c₁ u + c₂ v
//! (v = Σ_m φ_m q_m, G their Gram matrix, g their products with x; c = G⁻¹ g, W = c₁ / c₂ in
//! complex form), then gives each segment with detail its own factor W_s = w_s W by the same
//! quotient over the segments' details (docs/auto-method.md, "Shape-optimal alignment").
//!
//! **Guards.** No alignment (S = identity, the segment maps alone as before) when the source
//! via-points have no planar spread, or in 2D when the scale s lies outside
//! [1 / [`MAX_SCALE`], [`MAX_SCALE`]] (a short source stretched far, or target via-points piled
//! up: the segment maps and their fallbacks handle those), each as a continuous fade
//! ([`scale_weight`]; none on the low side for two via-points); no reflection with fewer than
//! [`REFLECTION_MIN_VIA`] via-points (docs/continuity.md).

use super::exact::{cholesky_in_place, cholesky_solve};
use super::map::{ComponentMap, Vec3};
use super::similarity::{fit_reflection_2d, fit_similarity_2d};
use nalgebra::Complex;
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

/// The fewest via-points for which `auto` considers a reflection. With three, a planar
/// similarity (4 parameters) leaves two residual coordinates, and the ratio of the reflection's
/// residual to the rotation's swings by an octave while a via-point moves by 0.03 × size: the
/// blend of the two variants (whose curves differ by about the size) then moved the whole curve
/// by up to 42 × the cursor's step (D, start / first junction / end, start dragged;
/// docs/continuity.md). Two via-points never decided a reflection (both fit exactly).
pub const REFLECTION_MIN_VIA: usize = 4;

/// The detail must carry this fraction of the source's spread (RMS) for the shape-optimal
/// alignment to steer it.
pub const DETAIL_FRACTION: f64 = 0.01;
/// The shape-optimal scale stays within this factor of the least-squares one.
pub const REFINE_SCALE: f64 = 2.0;
/// The shape-optimal factor's weight is 1 within this turn (radians) of the least-squares one
/// and fades to 0 at twice it (docs/continuity.md).
pub const REFINE_ANGLE: f64 = std::f64::consts::FRAC_PI_4;
/// The shape-optimal scale's weight fades from 1 at [`REFINE_SCALE`] to 0 at this factor beyond
/// it (7 × the least-squares scale). It was 2 (to 4 ×): the fade then fell by 5 % per cursor
/// step on O (a mixed task, the end dragged) and moved the curve by 16 × the step. Measured
/// (docs/continuity.md): 3 leaves one drag of the full sweep over its bound (5.2 against 5),
/// 4 costs extra loops on `mkt eval` (0.446 per task, over tests/eval.rs's bound of 0.444).
pub const REFINE_FADE: f64 = 3.5;

/// The similarity S of the alignment: fitted to the via-points by least squares, in 2D then
/// with the planar part of [`ShapeMoments::refine`] where that applies.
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

/// The two least-squares alignments of the via-points (a rotation and a reflection, each a
/// similarity in 2D, rigid in 3D) and the continuous weights that blend them
/// (docs/continuity.md): `weight` ∈ [0, 1] of the alignment against none (the span guard and,
/// in 2D, the scale guard of the rotation, each a C¹ ramp), and `mirror` ∈ [0, 1] of the
/// reflection against the rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidates {
    /// Weight of the alignment (1 − the weight of no alignment).
    pub weight: f64,
    /// Weight of the reflection within the alignment.
    pub mirror: f64,
    /// The rotation (a proper similarity).
    pub rotation: GlobalAlignment,
    /// The reflection.
    pub reflection: GlobalAlignment,
}

/// The C¹ ramp (smoothstep) from 0 at or below `lo` to 1 at or above `hi` (0 for NaN).
#[inline]
pub fn ramp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() || x <= lo {
        return 0.0;
    }
    if x >= hi {
        return 1.0;
    }
    let u = (x - lo) / (hi - lo);
    u * u * (3.0 - 2.0 * u)
}

/// The planar scales where the alignment's weight starts to fall ([`MAX_SCALE`] and its
/// inverse) reach 0 at this factor beyond them: weight = 1 − ramp(|ln s|; ln 4, ln 8).
pub const SCALE_FADE: f64 = 2.0;
/// The span guard's ramp: from 0 at this fraction of [`MIN_SPAN`] to 1 at [`MIN_SPAN`]. 1: a
/// hard test, which depends on the source via-points alone (constant during a drag of the
/// targets; a fade admitted a partial alignment of 3D-pick-box, whose 36 mm span is the case
/// the guard exists for: `tests/issue_12_defaults.rs`).
pub const SPAN_FADE: f64 = 1.0;

/// The weight of a planar scale s under the scale guard of an alignment to `m` via-points
/// (docs/continuity.md): 1 inside [1/4, 4]; above, fading to 0 at 8; below, to 0 at 1/16
/// ([`SCALE_FADE`]² beyond ¼); 0 for a scale that is not finite and positive.
/// With two via-points the low side has no guard: the alignment is then the exact similarity
/// of the two (the global map of the `affine` baseline), continuous down to s → 0, while the
/// guard's fade blended it with the Case-2 maps of an unaligned source over the chord the
/// targets collapse, two results a size apart, as fast as ln s changes, which is ever faster
/// as the target chord shrinks (C, start and end dragged together: 8.9 × the step; affine's
/// figure 1.2). With three or more, a small scale collapses the aligned source, and its segment
/// maps over the collapsed chords jumped without the guard (O, mixed task: 66 × the step), so
/// the guard stays there, its fade twice as long as before (1/8 → 1/16: the fade to 1/8 fell
/// by 5.5 % per cursor step on O and moved the curve by 15 × the step).
pub fn scale_weight(s: f64, m: usize) -> f64 {
    if !(s.is_finite() && s > 0.0) {
        return 0.0;
    }
    if m <= 2 || s >= 1.0 {
        return 1.0 - ramp(s.ln(), MAX_SCALE.ln(), (MAX_SCALE * SCALE_FADE).ln());
    }
    1.0 - ramp(-s.ln(), MAX_SCALE.ln(), (MAX_SCALE * SCALE_FADE * SCALE_FADE).ln())
}

/// The span guard's weight (0 or 1 with [`SPAN_FADE`] = 1): whether the source via-points
/// reach [`MIN_SPAN`] × `size` from their planar centroid. It depends on the source alone.
pub fn span_weight(source: &[Vec3], size: f64) -> f64 {
    let n = source.len().max(1) as f64;
    let c = source.iter().fold([0.0; 2], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
    let span = source.iter().map(|p| (p[0] - c[0]).hypot(p[1] - c[1])).fold(0.0, f64::max);
    ramp(span, SPAN_FADE * MIN_SPAN * size, MIN_SPAN * size)
}

/// The least-squares alignments of `source` to `target` via-points with their weights (see
/// [`Candidates`]), or `None` where the alignment's weight is 0. `size` is the source's size.
pub fn candidates(d: usize, source: &[Vec3], target: &[Vec3], size: f64) -> Option<Candidates> {
    let m = source.len();
    if m < 2 || d < 2 {
        return None;
    }
    let n = m as f64;
    let span_weight = span_weight(source, size);
    if span_weight <= 0.0 {
        return None;
    }
    let (g_rotation, ps, pt) = fit_similarity_2d(source, target);
    let (g_reflected, _, _) = fit_reflection_2d(source, target);
    let r_rot = planar_residual(&g_rotation, &ps, &pt, source, target);
    let r_ref = planar_residual(&g_reflected, &ps, &pt, source, target);
    // The reflection's residual against the rotation's, in octaves about REFLECTION_RATIO, and
    // the rotation's RMS miss about REFLECTION_MIN_RMS: both C¹ ramps (a hard switch before).
    let ratio = if r_rot > 0.0 { r_ref / r_rot } else { 1.0 };
    let rms = (r_rot / n).sqrt() / size;
    // With fewer than REFLECTION_MIN_VIA via-points no reflection (see the constant).
    let mirror = if m < REFLECTION_MIN_VIA {
        0.0
    } else {
        (1.0 - ramp(ratio.log2(), REFLECTION_RATIO.log2() - 1.0, REFLECTION_RATIO.log2() + 1.0))
            * ramp(rms, 0.5 * REFLECTION_MIN_RMS, 1.5 * REFLECTION_MIN_RMS)
    };
    let build = |w: [[f64; 2]; 2], reflected: bool| -> Option<(GlobalAlignment, f64)> {
        // W's first column is s (cos θ, sin θ) for both kinds (F = diag(1, −1) keeps it).
        let fitted_scale = w[0][0].hypot(w[1][0]);
        if !(fitted_scale.is_finite() && fitted_scale > 0.0) {
            return None;
        }
        // 2D: the similarity, weighted by the scale guard. 3D: rigid, the rotation alone.
        let scale = if d == 3 { 1.0 } else { fitted_scale };
        let weight = if d == 3 { 1.0 } else { scale_weight(scale, m) };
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
        Some((GlobalAlignment { scale, angle_deg, reflected, map }, weight))
    };
    let (rotation, w_rot) = build(g_rotation, false)?;
    let (reflection, w_ref) = build(g_reflected, true).unwrap_or((rotation, w_rot));
    // The two kinds have their own scales (|Σ conj(p) q| and |Σ p q| over Σ |p|²); the
    // guard weighs their blend.
    let weight = span_weight * ((1.0 - mirror) * w_rot + mirror * w_ref);
    (weight > 0.0).then_some(Candidates { weight, mirror, rotation, reflection })
}

/// The dominant least-squares similarity from `source` to `target` via-points (see the module
/// docs and [`candidates`]): the reflection where its weight is at least ½, else the rotation;
/// `None` where the alignment's weight is 0 (a guard applies fully). `size` is the source's size.
pub fn fit(d: usize, source: &[Vec3], target: &[Vec3], size: f64) -> Option<GlobalAlignment> {
    candidates(d, source, target, size).map(|c| if c.mirror >= 0.5 { c.reflection } else { c.rotation })
}

/// The sufficient statistics of the shape-optimal alignment ([`ShapeMoments::refine`]), fixed
/// per source. In complex form (x + i y), over the n output samples: the source reproduction
/// x(t), the hat functions φ_m(t) of the via times (extended linearly past the first and last),
/// the detail u(t) = x(t) − Σ_m φ_m(t) p_m (the source about the piecewise-linear interpolation
/// of its via-points p_m) and its part e_s(t) = 1_s(t) u(t) on each segment s; all centred over
/// the samples.
#[derive(Debug, Clone)]
pub struct ShapeMoments {
    /// ⟨e_s, e_r⟩ = Σ conj(e_s,c) e_r,c, row-major S × S (S = M − 1 segments).
    ee: Vec<Complex<f64>>,
    /// ⟨e_s, x⟩.
    ex: Vec<Complex<f64>>,
    /// ⟨e_s, φ_m⟩, row-major S × M.
    ep: Vec<Complex<f64>>,
    /// ⟨φ_a, x⟩.
    px: Vec<Complex<f64>>,
    /// ⟨φ_a, φ_b⟩ (real), row-major M × M.
    pp: Vec<f64>,
    /// Σ |x_c|².
    xx: f64,
    /// Buffers of the per-segment solve: the real form of its Gram (2 (S + 1))², its right-hand
    /// side, and the segments with detail.
    gram: Vec<f64>,
    rhs: Vec<f64>,
    free: Vec<usize>,
}

/// The segment s and its hat weight λ at time `t` (φ_s = 1 − λ, φ_s+1 = λ; linear past the
/// ends).
pub(super) fn hat(via_times: &[f64], t: f64) -> (usize, f64) {
    debug_assert!(via_times.len() >= 2, "hat functions need two via times");
    let last = via_times.len() - 2;
    let s = via_times[1..=last].iter().take_while(|&&v| v <= t).count();
    let (ta, tb) = (via_times[s], via_times[s + 1]);
    (s, if tb > ta { (t - ta) / (tb - ta) } else { 0.0 })
}

/// The segment s, the hat weight λ and the detail u(t) = x(t) − ((1 − λ) p_s + λ p_s+1) of the
/// source sample `x` at time `t` (see [`ShapeMoments`]).
pub(super) fn detail(via_times: &[f64], source: &[Vec3], t: f64, x: &[f64]) -> (usize, f64, [f64; 2]) {
    let (s, l) = hat(via_times, t);
    let (pa, pb) = (&source[s], &source[s + 1]);
    (s, l, [x[0] - (1.0 - l) * pa[0] - l * pb[0], x[1] - (1.0 - l) * pa[1] - l * pb[1]])
}

impl ShapeMoments {
    /// The moments of the source reproduction `xs` (row-major n × `d`) at `grid`, with the
    /// source via-points `source` at `via_times`; `None` unless in 2D with two via-points or
    /// more, or when the source has no detail (straight strokes: nothing to steer).
    pub fn new(d: usize, grid: &[f64], xs: &[f64], via_times: &[f64], source: &[Vec3]) -> Option<Self> {
        let m = via_times.len();
        if d != 2 || m < 2 || grid.is_empty() || source.len() != m || xs.len() != d * grid.len() {
            return None;
        }
        let n = grid.len() as f64;
        let zero = Complex::new(0.0, 0.0);
        let x_mean = xs.chunks_exact(d).map(|v| Complex::new(v[0], v[1])).sum::<Complex<f64>>() / n;
        let segments = m - 1;
        let mut e_mean = vec![zero; segments];
        let mut phi_mean = vec![0.0; m];
        let mut xx = 0.0;
        let mut ee = vec![zero; segments * segments];
        let mut ex = vec![zero; segments];
        let mut ep = vec![zero; segments * m];
        let mut px = vec![zero; m];
        let mut pp = vec![0.0; m * m];
        for (&t, xt) in grid.iter().zip(xs.chunks_exact(d)) {
            let (s, l, u) = detail(via_times, source, t, xt);
            let u = Complex::new(u[0], u[1]);
            e_mean[s] += u / n;
            phi_mean[s] += (1.0 - l) / n;
            phi_mean[s + 1] += l / n;
            let xc = Complex::new(xt[0], xt[1]) - x_mean;
            xx += xc.norm_sqr();
            ee[s * segments + s] += u.norm_sqr();
            ex[s] += u.conj() * xc;
            let hats = [(s, 1.0 - l), (s + 1, l)];
            for (a, wa) in hats {
                ep[s * m + a] += u.conj() * wa;
                px[a] += xc * wa;
                for (b, wb) in hats {
                    pp[a * m + b] += wa * wb;
                }
            }
        }
        // Centring: ⟨a_c, b_c⟩ = ⟨a, b⟩ − n conj(ā) b̄ (x_c is centred already).
        for r in 0..segments {
            for q in 0..segments {
                ee[r * segments + q] -= e_mean[r].conj() * e_mean[q] * n;
            }
            for a in 0..m {
                ep[r * m + a] -= e_mean[r].conj() * (n * phi_mean[a]);
            }
        }
        for a in 0..m {
            for b in 0..m {
                pp[a * m + b] -= n * phi_mean[a] * phi_mean[b];
            }
        }
        let energy: f64 = (0..segments).map(|a| ee[a * segments + a].re).sum();
        (xx > 0.0 && energy > DETAIL_FRACTION * DETAIL_FRACTION * xx).then_some(Self {
            ee,
            ex,
            ep,
            px,
            pp,
            xx,
            gram: vec![0.0; 4 * m * m],
            rhs: vec![0.0; 2 * m],
            free: Vec::with_capacity(segments),
        })
    }

    /// The alignment `a` with its planar linear part W replaced by the one under which the
    /// all-shear result R = W u + Σ_m φ_m q_m (the aligned detail plus the interpolated target
    /// via-points q_m) is closest in shape to the source, and the per-segment factors w_s of
    /// W_s = w_s W that bring it closer still (docs/auto-method.md, "Shape-optimal alignment").
    /// `a` itself, with factors 1, where the optimum is not determined or leaves
    /// [1 / [`REFINE_SCALE`], [`REFINE_SCALE`]] × the least-squares scale.
    pub fn refine(&mut self, a: GlobalAlignment, target: &[Vec3], factors: &mut [Complex<f64>]) -> GlobalAlignment {
        let m = self.px.len();
        let s_n = self.ex.len();
        let one = Complex::new(1.0, 0.0);
        factors.iter_mut().for_each(|f| *f = one);
        if target.len() != m || factors.len() != s_n {
            return a;
        }
        let zero = Complex::new(0.0, 0.0);
        let q = |i: usize| Complex::new(target[i][0], target[i][1]);
        // The Gram of the columns (w_s…, v) with w_s = u_s (or conj u_s for a mirrored
        // alignment) and v = Σ φ_m q_m, and their products g with x of the metric's kind
        // (⟨·, x⟩, or conj Σ (·) x for a mirror).
        let mirror = a.reflected;
        let f_uu = |r: usize, c: usize| if mirror { self.ee[r * s_n + c].conj() } else { self.ee[r * s_n + c] };
        let f_uv = |r: usize| -> Complex<f64> {
            (0..m).map(|i| if mirror { self.ep[r * m + i].conj() * q(i) } else { self.ep[r * m + i] * q(i) }).sum()
        };
        let g_u = |r: usize| if mirror { self.ex[r].conj() } else { self.ex[r] };
        let mut vv = 0.0;
        let mut g_v = zero;
        for i in 0..m {
            g_v += if mirror { (q(i) * self.px[i]).conj() } else { q(i).conj() * self.px[i] };
            for j in 0..m {
                vv += self.pp[i * m + j] * (q(i).conj() * q(j)).re;
            }
        }
        // One factor for the whole detail: the 2 × 2 Rayleigh quotient |cᴴ g|² / cᴴ G c is
        // largest at c = G⁻¹ g, and R = c₁ w + c₂ v with the targets' coefficient 1 gives
        // α = c₁ / c₂ (the determinant cancels).
        let (mut ww, mut wv, mut g1) = (0.0, zero, zero);
        for r in 0..s_n {
            for c in 0..s_n {
                ww += f_uu(r, c).re;
            }
            wv += f_uv(r);
            g1 += g_u(r);
        }
        let alpha = (g1 * vv - wv * g_v) / (g_v * ww - wv.conj() * g1);
        let ls_scale = a.map.g[0][0].hypot(a.map.g[1][0]);
        let ls_alpha = Complex::new(a.map.g[0][0], a.map.g[1][0]);
        // The guard band as a weight (docs/continuity.md): 1 within [½, 2] × the least-squares
        // scale and within the alignment's scale guard, fading to 0 at [¼, 4] × it (0 when
        // undetermined: 0, ∞, NaN). Outside, the least-squares W is kept, as before; in the
        // fade, the blend of the two. (Clamping the scale into the band was measured and gave
        // more self-crossings: docs/auto-method.md.)
        // The band covers the turn too: 1 within REFINE_ANGLE of the least-squares W, 0 from
        // twice it, and the blends are geometric (in ln α), so that a blend of two factors of
        // about opposite directions never passes through 0 (W, Case 1: a linear blend of
        // α_ls and an optimum turned by 160° shrank the alignment to 0.02 and the curve jumped
        // by 15 × the step). The turn's branch cut (±180°) lies where the weight is 0.
        let within = |w: Complex<f64>| {
            let s = w.norm();
            if !(s.is_finite() && s > 0.0) {
                return 0.0;
            }
            let turn = (w / ls_alpha).arg().abs();
            (1.0 - ramp((s / ls_scale).ln().abs(), REFINE_SCALE.ln(), (REFINE_SCALE * REFINE_FADE).ln()))
                * (1.0 - ramp(turn, REFINE_ANGLE, 2.0 * REFINE_ANGLE))
                * scale_weight(s, m)
        };
        let band = within(alpha);
        if band <= 0.0 {
            return a;
        }
        let mix = |a: Complex<f64>, b: Complex<f64>, w: f64| if w >= 1.0 { b } else { a * ((b / a).ln() * w).exp() };
        let optimum = alpha;
        let alpha = mix(ls_alpha, optimum, band);
        let mut out = a;
        let (c, s) = (alpha.re, alpha.im);
        out.map.g[0][0] = c;
        out.map.g[1][0] = s;
        out.map.g[0][1] = if mirror { s } else { -s };
        out.map.g[1][1] = if mirror { -c } else { c };
        out.scale = alpha.norm();
        out.angle_deg = s.atan2(c).to_degrees();
        // One factor per segment with detail (the others keep α): the same quotient over the
        // columns (w_s free…, v' = v + α Σ_fixed w_s), solved as the real system
        // [Re G −Im G; Im G Re G] [Re c; Im c] = [Re g; Im g] by Cholesky.
        let energy_floor = DETAIL_FRACTION * DETAIL_FRACTION * self.xx;
        self.free.clear();
        self.free.extend((0..s_n).filter(|&r| self.ee[r * s_n + r].re > energy_floor));
        let k = self.free.len();
        if k < 2 {
            return out;
        }
        let fixed = |r: &usize| self.ee[r * s_n + r].re <= energy_floor;
        let n2 = 2 * (k + 1);
        let put = |gram: &mut [f64], i: usize, j: usize, v: Complex<f64>| {
            gram[i * n2 + j] = v.re;
            gram[(i + k + 1) * n2 + j + k + 1] = v.re;
            gram[(i + k + 1) * n2 + j] = v.im;
            gram[i * n2 + j + k + 1] = -v.im;
        };
        let mut gram = std::mem::take(&mut self.gram);
        let mut rhs = std::mem::take(&mut self.rhs);
        for (i, &r) in self.free.iter().enumerate() {
            for (j, &c) in self.free.iter().enumerate() {
                put(&mut gram, i, j, f_uu(r, c));
            }
            let rv = f_uv(r) + (0..s_n).filter(fixed).map(|c| alpha * f_uu(r, c)).sum::<Complex<f64>>();
            put(&mut gram, i, k, rv);
            put(&mut gram, k, i, rv.conj());
            let g = g_u(r);
            rhs[i] = g.re;
            rhs[i + k + 1] = g.im;
        }
        let mut vv2 = vv;
        for r in (0..s_n).filter(fixed) {
            vv2 += 2.0 * (alpha * f_uv(r).conj()).re;
            for c in (0..s_n).filter(fixed) {
                vv2 += (alpha.conj() * alpha * f_uu(r, c)).re;
            }
        }
        put(&mut gram, k, k, Complex::new(vv2, 0.0));
        let gv = g_v + (0..s_n).filter(fixed).map(|r| alpha.conj() * g_u(r)).sum::<Complex<f64>>();
        rhs[k] = gv.re;
        rhs[2 * k + 1] = gv.im;
        if cholesky_in_place(&mut gram[..n2 * n2], n2) {
            cholesky_solve(&gram[..n2 * n2], n2, &mut rhs[..n2]);
            let cv = Complex::new(rhs[k], rhs[2 * k + 1]);
            let factor = |i: usize| Complex::new(rhs[i], rhs[i + k + 1]) / cv;
            // Each segment's W_s, blended with α by the least band weight of the factors (one
            // factor outside the band keeps α for every segment), then as α itself with the
            // least-squares W.
            let each = (0..k).map(|i| within(factor(i))).fold(1.0, f64::min);
            if each > 0.0 {
                for (i, &r) in self.free.iter().enumerate() {
                    factors[r] = mix(ls_alpha, mix(optimum, factor(i), each), band) / alpha;
                }
            }
        }
        self.gram = gram;
        self.rhs = rhs;
        out
    }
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
        // Scale 10: beyond the guard's fade (4 × 2 = 8); scale 6 is within it, weighted.
        let far: Vec<Vec3> = SRC.iter().map(|p| [10.0 * p[0], 10.0 * p[1], 0.0]).collect();
        assert!(fit(2, &SRC, &far, 5.0).is_none());
        let farish: Vec<Vec3> = SRC.iter().map(|p| [6.0 * p[0], 6.0 * p[1], 0.0]).collect();
        let w = candidates(2, &SRC, &farish, 5.0).unwrap().weight;
        assert!(w > 0.0 && w < 1.0, "{w}");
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

    /// A wavy 2D stroke sampled at 201 times on [0, 10], its via-points at five of them.
    fn wavy() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Vec3>) {
        let grid: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
        let xs: Vec<f64> = grid.iter().flat_map(|&t| [t + 0.8 * (1.3 * t).sin(), 2.0 * (0.9 * t).cos() + 0.3 * t]).collect();
        let via_times = vec![0.0, 2.5, 5.0, 7.5, 10.0];
        let via = via_times.iter().map(|&t: &f64| [t + 0.8 * (1.3 * t).sin(), 2.0 * (0.9 * t).cos() + 0.3 * t, 0.0]).collect();
        (grid, xs, via_times, via)
    }

    /// 1 − |⟨R_c, x_c⟩|² / (‖R_c‖² ‖x_c‖²): the proper-similarity Procrustes disparity, in
    /// complex form, computed sample by sample (with `mirror`, |Σ R_c x_c|: the disparity to
    /// the mirrored source).
    fn disparity_of(r: &[Complex<f64>], x: &[Complex<f64>], mirror: bool) -> f64 {
        let n = r.len() as f64;
        let (rm, xm) = (r.iter().sum::<Complex<f64>>() / n, x.iter().sum::<Complex<f64>>() / n);
        let dot: Complex<f64> = r.iter().zip(x).map(|(a, b)| if mirror { (a - rm) * (b - xm) } else { (a - rm).conj() * (b - xm) }).sum();
        let (rr, xx): (f64, f64) = (r.iter().map(|a| (a - rm).norm_sqr()).sum(), x.iter().map(|b| (b - xm).norm_sqr()).sum());
        1.0 - dot.norm_sqr() / (rr * xx)
    }

    #[test]
    fn the_shape_optimal_alignment_beats_every_other_detail_similarity() {
        let (_, _, _, via) = wavy();
        let mut target = via.clone();
        target[1][0] += 0.9;
        target[3][1] -= 1.2;
        target[4][0] += 0.5;
        shape_optimal_beats_its_neighbours(&target, false);
        // Mirrored (x ↦ −x) and moved: the same, with conj u as the detail and the mirrored metric.
        let mirrored: Vec<Vec3> = target.iter().map(|p| [-p[0], p[1], 0.0]).collect();
        shape_optimal_beats_its_neighbours(&mirrored, true);
    }

    fn shape_optimal_beats_its_neighbours(target: &[Vec3], mirror: bool) {
        let (grid, xs, via_times, via) = wavy();
        let mut moments = ShapeMoments::new(2, &grid, &xs, &via_times, &via).unwrap();
        let disparity = |r: &[Complex<f64>], x: &[Complex<f64>]| disparity_of(r, x, mirror);
        let ls = fit(2, &via, target, 12.0).unwrap();
        assert_eq!(ls.reflected, mirror);
        let mut factors = vec![Complex::new(0.0, 0.0); 4];
        let opt = moments.refine(ls, target, &mut factors);
        // R(t) = W_s u(t) + Σ φ_m q_m (W_s u = α_s conj u when mirrored), built sample by sample.
        let x: Vec<Complex<f64>> = xs.chunks_exact(2).map(|p| Complex::new(p[0], p[1])).collect();
        let c = |p: &Vec3| Complex::new(p[0], p[1]);
        let result = |w: &dyn Fn(usize) -> Complex<f64>| -> Vec<Complex<f64>> {
            grid.iter()
                .zip(&x)
                .map(|(&t, &xt)| {
                    let (s, l) = hat(&via_times, t);
                    let u = xt - c(&via[s]) * (1.0 - l) - c(&via[s + 1]) * l;
                    w(s) * if mirror { u.conj() } else { u } + c(&target[s]) * (1.0 - l) + c(&target[s + 1]) * l
                })
                .collect()
        };
        let alpha = Complex::new(opt.map.g[0][0], opt.map.g[1][0]);
        let best = disparity(&result(&|_| alpha), &x);
        let least_squares = disparity(&result(&|_| Complex::new(ls.map.g[0][0], ls.map.g[1][0])), &x);
        assert!(best < least_squares, "{best} vs the least-squares alignment's {least_squares}");
        // A search over scale and angle around α finds nothing better.
        for i in 0..=40 {
            for j in 0..=40 {
                let w = alpha * Complex::from_polar(0.8 + 0.01 * i as f64, -0.2 + 0.01 * j as f64);
                assert!(disparity(&result(&|_| w), &x) >= best - 1e-12, "scale {i}, angle {j}");
            }
        }
        // The per-segment factors bring it closer still, and each of them is optimal given the others.
        let per_segment = |s: usize| alpha * factors[s];
        let closer = disparity(&result(&per_segment), &x);
        assert!(factors.iter().any(|f| (f - Complex::new(1.0, 0.0)).norm() > 1e-3), "{factors:?}");
        assert!(closer < best, "{closer} vs {best}");
        for seg in 0..4 {
            for step in [Complex::new(1.01, 0.0), Complex::new(0.99, 0.0), Complex::from_polar(1.0, 0.01), Complex::from_polar(1.0, -0.01)]
            {
                let nudged = disparity(&result(&|s| if s == seg { per_segment(s) * step } else { per_segment(s) }), &x);
                assert!(nudged >= closer - 1e-12, "segment {seg}: {nudged} < {closer}");
            }
        }
    }

    #[test]
    fn a_target_that_is_a_similarity_of_the_source_keeps_the_alignment() {
        let (grid, xs, via_times, via) = wavy();
        let mut moments = ShapeMoments::new(2, &grid, &xs, &via_times, &via).unwrap();
        let (co, si) = (0.6f64.cos() * 1.4, 0.6f64.sin() * 1.4);
        let target: Vec<Vec3> = via.iter().map(|p| [co * p[0] - si * p[1] + 3.0, si * p[0] + co * p[1] - 2.0, 0.0]).collect();
        let ls = fit(2, &via, &target, 12.0).unwrap();
        let mut factors = vec![Complex::new(0.0, 0.0); 4];
        let opt = moments.refine(ls, &target, &mut factors);
        for i in 0..2 {
            for j in 0..2 {
                assert_relative_eq!(opt.map.g[i][j], ls.map.g[i][j], epsilon = 1e-9);
            }
        }
        for f in &factors {
            assert_relative_eq!(f.re, 1.0, epsilon = 1e-9);
            assert_relative_eq!(f.im, 0.0, epsilon = 1e-9);
        }
    }
}
