//! The transfer engine, built once per (model, task) and updated per target move.
//!
//! [`InteractiveTransfer::new`] does everything that does not depend on the target positions:
//! the via-point times (§7), the segmentation, the junction times and source pseudo via-points
//! of Case 2 (Eq. 11), the steps Δ_k, the degenerate thresholds and the fixed parts of the
//! refinements. What depends only on the model and the output samples (the times, the
//! components, and the scaled activations a_k(t) = N(t; μ_t,k, s_k) / max_j N(t; μ_t,j, s_j) at
//! every output sample: time means and variances are not changed by a transfer) is the model's
//! [`super::source_grid::SourceGrid`], shared by all its transfers at that sample count
//! (issue 25: 10 000 prepared transfers of one model keep one copy). [`InteractiveTransfer::set_target`]
//! then recomputes the component maps (Eqs. 5–9, 12–14), the target means and GMR slopes, and π
//! by Eq. 10 — O(K D) plus two tiny iterative solves, whose few K-sized buffers are made per
//! call rather than kept. [`InteractiveTransfer::trajectory_into`] writes the GMR mean at the
//! output samples: K multiplications for β and K·D multiply-adds a sample, no exponential.
//!
//! **Eq. 10 runs on every move** (except under `auto` with exact via-points, below), because π^tar depends on the target positions (it is part of
//! the result, not a cosmetic refinement). It starts every time from π^src rather than from the
//! previous solution: then a drag gives exactly what `mkt transfer` gives for the same targets
//! (no hysteresis, reproducible), and the cost stays small (K ≤ 15 variables, a few dozen BFGS
//! iterations over M + pseudo via-points; see the `transfer` benchmark for the measured time).
//! The exception is `auto` with exact via-points, which keeps the source priors (its shape fit,
//! [`super::shape_fit`], and the minimum-norm refinement hit the via-points themselves, and
//! Eq. 10's optimum moved discontinuously during a drag: docs/continuity.md). `auto`'s maps are
//! the blend of up to three variants (no alignment, the rotation, the reflection) and, per
//! segment, of its modes, with continuous weights; only the variants and modes of positive
//! weight are computed.
//!
//! **Pieces** (`auto` with exact via-points closer in time than the components are wide:
//! [`super::split::split_for_resolution`], docs/exact-transfer.md §3). The segments, pseudo
//! via-points and maps are those of the mixture before the resolution split, its components the
//! pieces' parents; each piece takes the blend of their maps weighted by their activations at
//! its time mean, and only the shape fit and the exact refinement see the pieces.

use nalgebra::{Complex, DMatrix};

use super::alignment::{self, GlobalAlignment, ShapeMoments};
use super::auto::{
    aligned_residual_fraction, case1_map_blended, residual_shear, shear_weight, short_chord_weight, similarity_weight, soft_orientation,
    SegmentMode,
};
use super::baselines::affine_map;
use super::error::TransferError;
use super::exact::ExactRefinement;
use super::map::{norm, sub, vec3, ComponentMap, Vec3, MAX_D};
use super::metrics::{normalised_jerk, procrustes_disparity, spread_ratio, via_error, Metrics};
use super::paper::case1::{case1_map, DEGENERATE_FRACTION};
use super::paper::case2::{axis_plan, feasible_start, junction_time, solve_scale_energy_with, AxisPlan, ScaleEnergy};
use super::paper::knowledge::knowledge;
use super::paper::priors::{softmax_into, PriorInputs, PriorProblem};
use super::paper::segments::{segment, Case, Segment};
use super::paper::via::source_via_times;
use super::result::{TimedPoints, TransferResult, TransferWarning, WarningKind};
use super::shape_fit::ShapeFit;
use super::similarity::similarity_map;
use super::source_grid::SourceGrid;
use super::split::{split_for_resolution, split_for_segments, SplitKinds};
use super::task::{Method, Task};
use crate::gmm::Gmm;
use crate::gmr::Gmr;
use crate::model::Model;
use std::sync::Arc;

/// A via-point missed by more than this fraction of the size after the exact refinement gets a
/// `via_points_missed` warning.
pub const MISS_FRACTION: f64 = 1e-6;
/// A correction (largest mean or slope shift of the refinements) above this fraction of the
/// size gets a `large_correction` warning.
pub const LARGE_CORRECTION: f64 = 1.0;

/// A target GMR spread above this multiple of the source's ([`spread_ratio`]) gets a
/// `spread_inflated` warning in the result (issue 23's conditioning bound).
pub const SPREAD_BOUND: f64 = 3.0;

/// Target via-points closer than this fraction of the source's size count as coincident.
pub const COINCIDENT_FRACTION: f64 = 1e-6;

/// A source pseudo via-point of a Case-2 segment.
#[derive(Debug, Clone, Copy)]
struct Pseudo {
    time: f64,
    source: Vec3,
    target: Vec3,
}

#[derive(Debug, Clone)]
struct SegmentPlan {
    seg: Segment,
    /// Indices into `pseudo` (n − 1 of them for n components).
    pseudo: std::ops::Range<usize>,
}

/// A transfer kept ready for cheap target updates (see the module docs).
#[derive(Debug, Clone)]
pub struct InteractiveTransfer {
    method: Method,
    /// The Case-2 scale energy.
    energy: ScaleEnergy,
    /// The exact via-point refinement, when the task asks for it.
    exact: Option<ExactRefinement>,
    d: usize,
    /// The source on the output samples (times, components, activations), shared with every
    /// transfer of the model at this sample count ([`super::source_grid`]).
    source: Arc<SourceGrid>,
    size: f64,
    tol: Vec3,
    via_times: Vec<f64>,
    source_via: Vec<Vec3>,
    target_via: Vec<Vec3>,
    segments: Option<Vec<SegmentPlan>>,
    /// Each segment's mode (set by `auto`; the similarity mode maps every segment so).
    modes: Vec<SegmentMode>,
    /// `auto`'s global similarity of the current targets ([`alignment`]), if one applies.
    alignment: Option<GlobalAlignment>,
    /// `auto`'s moments of the source for the shape-optimal alignment (2D).
    shape: Option<ShapeMoments>,
    /// `auto` in 2D with source via-points too close for the alignment's span guard: every
    /// segment is sheared (docs/continuity.md, "Short spans").
    short_span: bool,
    /// The detail factor w_s of the shape-optimal alignment on each segment (1 without one).
    detail: Vec<Complex<f64>>,
    /// `auto`'s shape fit (2D, exact).
    shape_fit: Option<ShapeFit>,
    /// The planar map W_s = w_s W of each segment's detail, for the shape fit (blended over
    /// the aligned variants).
    segment_planar: Vec<[[f64; 2]; 2]>,
    /// The weight of the shape fit: Σ over the aligned variants of their weight times the
    /// product of their segments' shear weights (docs/continuity.md).
    shape_weight: f64,
    /// Π_s of the shear weights of the segments, for the variant being built.
    shear_product: f64,
    /// The largest mean and slope shifts of the refinements (the `correction` metrics, before
    /// dividing by the size).
    correction: (f64, f64),
    pseudo: Vec<Pseudo>,
    /// Each component's map: its segment's (a piece: the blend of its parents', below), then the
    /// refinements' shifts.
    maps: Vec<ComponentMap>,
    /// The number of the segments' components, the parents of the components (the same unless
    /// the resolution split replaced components by pieces: docs/exact-transfer.md §3).
    parents: usize,
    /// For each component, the parents whose maps it blends and their weights (empty: each its
    /// own).
    map_blend: Vec<Vec<(usize, f64)>>,
    tar_mu_s: Vec<Vec3>,
    tar_slope: Vec<Vec3>,
    z: Vec<f64>,
    priors: Vec<f64>,
    problem: PriorProblem,
    static_warnings: Vec<TransferWarning>,
    warnings: Vec<TransferWarning>,
}

/// The buffers of one update ([`InteractiveTransfer::set_target`]), made per call rather than
/// kept per transfer (issue 25: a prepared transfer holds only its state; these are a few
/// K- and P-sized vectors).
struct Scratch {
    /// The maps of the segments' components (the parents, when the resolution split made pieces).
    parent_maps: Vec<ComponentMap>,
    /// Blend buffers: the maps and pseudo targets of the variants so far, and of a segment's
    /// modes so far, and the modes of the dominant variant.
    blend_maps: Vec<ComponentMap>,
    blend_pseudo: Vec<Vec3>,
    mode_maps: Vec<ComponentMap>,
    mode_pseudo: Vec<Vec3>,
    best_modes: Vec<SegmentMode>,
    /// The source via-points and pseudo sources while they are replaced by their aligned images.
    saved_via: Vec<Vec3>,
    saved_pseudo: Vec<Vec3>,
    /// Case 2's per-axis buffers (Δ_k, κ Δ_k, γ) and the component scales γ_k.
    buf_a: Vec<f64>,
    buf_g: Vec<f64>,
    buf_w: Vec<f64>,
    gammas: Vec<Vec3>,
}

impl Scratch {
    /// Buffers for K components, M via-points and P pseudo via-points; `auto`'s blends only
    /// under `auto`, Case 2's only for a segmented method.
    fn new(method: Method, k: usize, m: usize, p: usize) -> Self {
        let blends = method == Method::Auto;
        let segmented = method.is_mkt();
        let sized = |yes: bool, n: usize| if yes { n } else { 0 };
        Self {
            parent_maps: vec![ComponentMap::identity(); k],
            blend_maps: vec![ComponentMap::identity(); sized(blends, k)],
            blend_pseudo: vec![[0.0; MAX_D]; sized(blends, p)],
            mode_maps: vec![ComponentMap::identity(); sized(segmented, k)],
            mode_pseudo: vec![[0.0; MAX_D]; sized(segmented, p)],
            best_modes: vec![SegmentMode::Diagonal; sized(blends, m.saturating_sub(1))],
            saved_via: vec![[0.0; MAX_D]; sized(blends, m)],
            saved_pseudo: vec![[0.0; MAX_D]; sized(blends, p)],
            buf_a: vec![0.0; sized(segmented, k)],
            buf_g: vec![0.0; sized(segmented, k)],
            buf_w: vec![0.0; sized(segmented, k)],
            gammas: vec![[1.0; MAX_D]; sized(segmented, k)],
        }
    }
}

/// Shifts each component's mean by δ_k and its slope by ε_k, folded into its map as a
/// translation and a time-shear about μ_t,k (the refinements of [`super::exact`] and
/// [`super::shape_fit`]).
fn shift_components(d: usize, maps: &mut [ComponentMap], mu: &mut [Vec3], slope: &mut [Vec3], mu_t: &[f64], delta: &[Vec3], eps: &[Vec3]) {
    for c in 0..maps.len() {
        let map = &mut maps[c];
        for i in 0..d {
            map.anchor_tar[i] += delta[c][i] - eps[c][i] * (mu_t[c] - map.t0);
            map.h[i] += eps[c][i];
            mu[c][i] += delta[c][i];
            slope[c][i] += eps[c][i];
        }
    }
}

/// (1 − w) a + w b.
fn lerp3(a: &Vec3, b: &Vec3, w: f64) -> Vec3 {
    [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])]
}

impl InteractiveTransfer {
    /// Prepares `task` (with its method) on `model`, and applies the task's target via-points.
    ///
    /// # Errors
    /// [`TransferError`] for a task that does not fit the model, or an empty segment (MKT-GMM
    /// methods only; the baselines need no segmentation).
    pub fn new(model: &Model, task: &Task) -> Result<Self, TransferError> {
        let d = model.dim();
        task.validate(d)?;
        if let Some(refusal) = task.method.mixture_refusal() {
            return Err(refusal);
        }
        // The model's grid: its times, its GMR mean xs and its activations, shared.
        let model_grid = model.transfer_cache.grid(&model.gmm, model.time_range, task.samples);
        let (grid, xs) = (&model_grid.times, &model_grid.means);
        let mut source = Arc::clone(&model_grid);
        let mut gmr = Gmr::new(source.gmm());
        let mut lo = [f64::INFINITY; MAX_D];
        let mut hi = [f64::NEG_INFINITY; MAX_D];
        for row in xs.chunks_exact(d) {
            for i in 0..d {
                lo[i] = lo[i].min(row[i]);
                hi[i] = hi[i].max(row[i]);
            }
        }
        let size = (0..d).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
        let mut tol = [0.0; MAX_D];
        for i in 0..d {
            tol[i] = DEGENERATE_FRACTION * (hi[i] - lo[i]).max(1e-3 * size);
        }
        let source_via: Vec<Vec3> = task.source_via.iter().map(|p| vec3(p)).collect();
        let target_via: Vec<Vec3> = task.target_via.iter().map(|p| vec3(p)).collect();
        let via_times = source_via_times(&gmr, model.time_range, task, &source_via)?;
        let mut static_warnings = Vec::new();
        // The MKT methods need a component per segment; `affine` with exact via-points splits
        // too, so that its refinement has a component near every via-point (without, from
        // about 2K − 4 via-points it missed them by up to 0.15 × size).
        let splits = task.method.is_mkt() || (task.method == Method::Affine && task.is_exact());
        let segmented = match (segment(&via_times, &source.mu_t), splits) {
            (Ok(s), _) => Some(s),
            (Err(TransferError::EmptySegment { .. }), true) => {
                // Via-points anywhere: split components until every segment holds one (the
                // split mixture's grid is the model's store too, so equal splits share it).
                let kinds = if matches!(task.method, Method::Mkt | Method::MktSimilarity) {
                    SplitKinds::Pair
                } else {
                    SplitKinds::QuadratureOrPair
                };
                let (split, splits) = split_for_segments(source.gmm(), &via_times, grid, size, kinds)?;
                for sp in splits {
                    static_warnings.push(TransferWarning {
                        kind: WarningKind::ComponentSplit { component: sp.component, segment: sp.segment, pieces: sp.pieces },
                    });
                }
                source = model.transfer_cache.grid(&split, model.time_range, task.samples);
                gmr = Gmr::new(source.gmm());
                Some(segment(&via_times, &source.mu_t)?)
            }
            (Err(e), true) if task.method.is_mkt() => return Err(e),
            (Err(_), _) => None,
        };
        // The baselines need no segmentation.
        let segmented = segmented.filter(|_| task.method.is_mkt());
        let k = source.components.len();
        // Case 2: junction times (Eq. 11) and source pseudo via-points.
        let mut pseudo = Vec::new();
        let mut beta = vec![0.0; k];
        let segments = segmented.map(|segs| {
            segs.into_iter()
                .map(|seg| {
                    let start = pseudo.len();
                    if seg.case() == Case::Two {
                        for c in seg.components.start..seg.components.end - 1 {
                            let time = match junction_time(source.gmm(), &gmr, c, &mut beta) {
                                Ok(t) => t,
                                Err(t) => {
                                    static_warnings.push(TransferWarning { kind: WarningKind::NoJunctionRoot { component: c, time: t } });
                                    t
                                }
                            };
                            let p = vec3(gmr.mean_at(time).as_slice());
                            pseudo.push(Pseudo { time, source: p, target: p });
                        }
                    }
                    SegmentPlan { seg, pseudo: start..pseudo.len() }
                })
                .collect::<Vec<_>>()
        });
        pseudo.shrink_to_fit();
        // `auto`'s exact via-points closer in time than the components are wide: the resolution
        // split (docs/exact-transfer.md §3). The segments, pseudo via-points and maps stay those
        // of the mixture above (its components are the pieces' parents; a piece blends their
        // maps); only the refinements see the pieces.
        let parents = k;
        let mut map_blend = Vec::new();
        if task.method == Method::Auto && task.is_exact() {
            let refined = split_for_resolution(source.gmm(), &via_times)?;
            if !refined.splits.is_empty() {
                for sp in &refined.splits {
                    static_warnings.push(TransferWarning {
                        kind: WarningKind::ComponentRefined { component: sp.component, segment: sp.segment, pieces: sp.pieces },
                    });
                }
                source = model.transfer_cache.grid(&refined.gmm, model.time_range, task.samples);
                map_blend = refined.maps;
            }
        }
        let k = source.components.len();
        static_warnings.shrink_to_fit();
        // Eq. 10's evaluation points: the real via-points, then the pseudo ones.
        let m = via_times.len();
        let e = m + pseudo.len();
        let z0: Vec<f64> = source.gmm().priors().iter().map(|p| p.ln()).collect();
        let problem = PriorProblem::new(k, e, d, z0.clone(), size);
        let exact = task.is_exact().then(|| ExactRefinement::new(&via_times, model.time_range, &source.mu_t, &source.var_t));
        let shape = if task.method == Method::Auto { ShapeMoments::new(d, grid, xs, &via_times, &source_via) } else { None };
        let shape_fit = (task.method == Method::Auto && d == 2 && task.is_exact())
            .then(|| ShapeFit::new(grid, xs, &via_times, &source_via, &source.mu_t, &source.var_t, source.gmm().priors()))
            .flatten();
        let short_span = task.method == Method::Auto && d == 2 && alignment::span_weight(&source_via, size) <= 0.0;
        let mut this = Self {
            method: task.method,
            energy: task.scale_energy(),
            exact,
            d,
            size,
            tol,
            via_times,
            source_via,
            target_via,
            modes: vec![SegmentMode::Diagonal; m.saturating_sub(1)],
            alignment: None,
            short_span,
            shape,
            detail: vec![Complex::new(1.0, 0.0); m.saturating_sub(1)],
            shape_fit,
            segment_planar: vec![[[1.0, 0.0], [0.0, 1.0]]; m.saturating_sub(1)],
            shape_weight: 0.0,
            shear_product: 1.0,
            correction: (0.0, 0.0),
            segments,
            pseudo,
            maps: vec![ComponentMap::identity(); k],
            parents,
            map_blend,
            tar_mu_s: source.components.iter().map(|c| c.mu_s).collect(),
            tar_slope: source.components.iter().map(|c| c.slope).collect(),
            priors: source.gmm().priors().to_vec(),
            z: z0,
            problem,
            warnings: Vec::new(),
            static_warnings,
            source,
        };
        this.update();
        Ok(this)
    }

    /// Spatial dimension D.
    pub fn dim(&self) -> usize {
        self.d
    }

    /// Number of real via-points M.
    pub fn n_via(&self) -> usize {
        self.via_times.len()
    }

    /// Number of output samples n.
    pub fn n_samples(&self) -> usize {
        self.source.samples()
    }

    /// The output sample times.
    pub fn times(&self) -> &[f64] {
        &self.source.times
    }

    /// The via-point times.
    pub fn via_times(&self) -> &[f64] {
        &self.via_times
    }

    /// The current target priors π^tar.
    pub fn priors(&self) -> &[f64] {
        &self.priors
    }

    /// The current warnings.
    pub fn warnings(&self) -> &[TransferWarning] {
        &self.warnings
    }

    /// `auto`'s global alignment for the current targets, if one applies.
    pub fn alignment(&self) -> Option<&GlobalAlignment> {
        self.alignment.as_ref()
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of pseudo via-points.
    pub fn n_pseudo(&self) -> usize {
        self.pseudo.len()
    }

    /// Target pseudo via-points, row-major `n_pseudo × D`, into `out`.
    ///
    /// # Errors
    /// [`TransferError::BufferLength`] for a buffer of the wrong length.
    pub fn pseudo_via_into(&self, out: &mut [f64]) -> Result<(), TransferError> {
        let d = self.d;
        if out.len() != self.pseudo.len() * d {
            return Err(TransferError::BufferLength {
                expected: self.pseudo.len() * d,
                got: out.len(),
                what: "pseudo via-points, n_pseudo × D",
            });
        }
        for (o, p) in out.chunks_exact_mut(d).zip(&self.pseudo) {
            o.copy_from_slice(&p.target[..d]);
        }
        Ok(())
    }

    /// Moves target via-point `index` to `position` (length D) and updates the transfer.
    ///
    /// # Errors
    /// [`TransferError::IndexOutOfRange`], [`TransferError::WrongDimension`] or
    /// [`TransferError::NonFinite`]; the transfer is unchanged then.
    pub fn set_target(&mut self, index: usize, position: &[f64]) -> Result<(), TransferError> {
        let m = self.via_times.len();
        if index >= m {
            return Err(TransferError::IndexOutOfRange { index, count: m });
        }
        if position.len() != self.d {
            return Err(TransferError::WrongDimension { list: "target_via", index, got: position.len(), expected: self.d });
        }
        if let Some(&value) = position.iter().find(|v| !v.is_finite()) {
            return Err(TransferError::NonFinite { list: "target_via", index, value });
        }
        super::check_reach(self.source_via.iter().map(|p| &p[..self.d]), index, position)?;
        self.target_via[index] = vec3(position);
        self.update();
        Ok(())
    }

    /// The GMR mean of the target at the output samples, row-major `n × D`, into `out`.
    /// Allocation-free: K + K·D multiply-adds per sample, from the shared activations (the loop is
    /// [`mkt_gmm_kernels::mixture_mean`], built at opt-level 3 in every build).
    ///
    /// # Errors
    /// [`TransferError::BufferLength`] unless `out.len() == n · D`.
    pub fn trajectory_into(&self, out: &mut [f64]) -> Result<(), TransferError> {
        let (d, k) = (self.d, self.source.components.len());
        let grid = &self.source.times;
        if out.len() != grid.len() * d {
            return Err(TransferError::BufferLength { expected: grid.len() * d, got: out.len(), what: "trajectory, n × D" });
        }
        if k == 0 {
            out.iter_mut().for_each(|v| *v = 0.0);
            return Ok(());
        }
        let mixture = mkt_gmm_kernels::mixture_mean::Mixture {
            d,
            priors: &self.priors[..k],
            mu_t: &self.source.mu_t,
            mu: &self.tar_mu_s[..k],
            slope: &self.tar_slope[..k],
        };
        mixture.mean_into(grid, &self.source.activation, out);
        Ok(())
    }

    fn warn(&mut self, kind: WarningKind) {
        self.warnings.push(TransferWarning { kind });
    }

    /// Recomputes maps, target components and π for the current targets.
    fn update(&mut self) {
        let d = self.d;
        let mut scratch = Scratch::new(self.method, self.parents, self.via_times.len(), self.pseudo.len());
        self.warnings.clear();
        for i in 0..self.static_warnings.len() {
            let w = self.static_warnings[i];
            self.warnings.push(w);
        }
        for m in 0..self.target_via.len().saturating_sub(1) {
            if norm(d, &sub(&self.target_via[m + 1], &self.target_via[m])) <= COINCIDENT_FRACTION * self.size {
                self.warn(WarningKind::CoincidentViaPoints { first: m, source: false });
            }
        }
        match self.method {
            Method::Direct | Method::Promp | Method::Kmp => scratch.parent_maps.iter_mut().for_each(|m| *m = ComponentMap::identity()),
            Method::Affine => {
                let map = affine_map(d, &self.source_via, &self.target_via);
                scratch.parent_maps.iter_mut().for_each(|m| *m = map);
            }
            Method::Auto | Method::Mkt | Method::MktSimilarity => self.segment_maps(&mut scratch),
        }
        for (c, map) in self.maps.iter_mut().enumerate() {
            *map = match self.map_blend.get(c).and_then(|lent| lent.split_first()) {
                None => scratch.parent_maps[c],
                Some((&(first, w0), rest)) => {
                    // The weighted blend, one lerp at a time (as the variants' blend).
                    let (mut out, mut total) = (scratch.parent_maps[first], w0);
                    for &(j, w) in rest {
                        total += w;
                        out = out.lerp(d, &scratch.parent_maps[j], w / total);
                    }
                    out
                }
            };
        }
        for c in 0..self.source.components.len() {
            let comp = self.source.components[c];
            self.tar_mu_s[c] = self.maps[c].apply(d, comp.mu_t, &comp.mu_s);
            self.tar_slope[c] = self.maps[c].apply_direction(d, 1.0, &comp.slope);
        }
        // `auto` with exact via-points keeps the source priors: the refinements hit the
        // via-points themselves, and Eq. 10 (a non-convex fit over the via-points and the
        // pseudo ones, nearly flat along some directions) moved the priors by up to 0.2 between
        // two drag positions 0.003 × size apart (docs/continuity.md). Its shape fit applies
        // when every segment is sheared (2D): its weight φ (the shape weight of the variants)
        // blends its shifts (times φ) with the minimum-norm refinement, which follows at the
        // same priors.
        let phi = if self.shape_fit.is_some() { self.shape_weight } else { 0.0 };
        if self.method.is_mkt() && !(self.method == Method::Auto && self.exact.is_some()) {
            self.optimise_priors();
        } else {
            self.priors.copy_from_slice(self.source.gmm().priors());
            for (z, p) in self.z.iter_mut().zip(&self.priors) {
                *z = p.ln();
            }
        }
        self.correction = (0.0, 0.0);
        if phi > 0.0 {
            self.fit_shape(phi);
        }
        self.refine_exact();
        if self.exact.is_some() {
            let miss = self.via_miss() / self.size;
            if miss > MISS_FRACTION {
                self.warn(WarningKind::ViaPointsMissed { error: miss });
            }
            let correction = self.correction.0.max(self.correction.1) / self.size;
            if correction > LARGE_CORRECTION {
                self.warn(WarningKind::LargeCorrection { correction });
            }
        }
    }

    /// ln N(t; μ_t,k, s_k) of every component into `row` (length K): ℓ_k(t) of Eq. 10.
    fn log_activation_into(&self, t: f64, row: &mut [f64]) {
        let g = &self.source;
        for (c, l) in row.iter_mut().enumerate() {
            *l = g.log_norm[c] - 0.5 * (t - g.mu_t[c]) * (t - g.mu_t[c]) / g.var_t[c];
        }
    }

    /// The largest distance between the target GMR mean and a target via-point, at the via
    /// times.
    fn via_miss(&self) -> f64 {
        let (d, k) = (self.d, self.source.components.len());
        let mut worst = 0.0f64;
        let mut row = vec![0.0; k];
        for (j, &t) in self.via_times.iter().enumerate() {
            self.log_activation_into(t, &mut row);
            let top = row.iter().zip(&self.priors).map(|(l, p)| l + p.ln()).fold(f64::NEG_INFINITY, f64::max);
            let mut mean = [0.0; MAX_D];
            let mut sum = 0.0;
            for c in 0..k {
                let w = self.priors[c] * (row[c] - top).exp();
                sum += w;
                for a in 0..d {
                    mean[a] += w * (self.tar_mu_s[c][a] + self.tar_slope[c][a] * (t - self.source.mu_t[c]));
                }
            }
            let miss = (0..d).map(|a| (mean[a] / sum - self.target_via[j][a]).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(if miss.is_nan() { f64::INFINITY } else { miss });
        }
        worst
    }

    /// `auto`'s shape fit ([`super::shape_fit`]): the shifts that hit the via-points with the
    /// GMR mean closest to the shape-kept deformation of the source, times the weight `phi`,
    /// folded into the maps.
    fn fit_shape(&mut self, phi: f64) {
        let Some(fit) = self.shape_fit.as_mut() else { return };
        fit.solve(&self.tar_mu_s, &self.tar_slope, &self.segment_planar, &self.target_via);
        if phi < 1.0 {
            for (a, b) in fit.shift.iter_mut().zip(fit.slope_shift.iter_mut()) {
                for i in 0..MAX_D {
                    a[i] *= phi;
                    b[i] *= phi;
                }
            }
        }
        shift_components(self.d, &mut self.maps, &mut self.tar_mu_s, &mut self.tar_slope, &self.source.mu_t, &fit.shift, &fit.slope_shift);
        self.correction = (fit.max_shift(self.d), fit.max_slope_shift(self.d));
    }

    /// The exact via-point refinement ([`super::exact`]): at the final priors, shift each
    /// component's mean by δ_k and its slope by ε_k, folded into its map as a translation and
    /// a time-shear about μ_t,k.
    fn refine_exact(&mut self) {
        let d = self.d;
        let Some(exact) = self.exact.as_mut() else { return };
        let mu_t: &[f64] = &self.source.mu_t;
        if !exact.solve(d, &self.priors, &self.tar_mu_s, &self.tar_slope, &self.target_via) {
            return;
        }
        shift_components(d, &mut self.maps, &mut self.tar_mu_s, &mut self.tar_slope, mu_t, &exact.shift, &exact.slope_shift);
        self.correction.0 = self.correction.0.max(exact.max_shift(d));
        self.correction.1 = self.correction.1.max(exact.max_slope_shift(d));
    }

    /// The segment maps; for `auto`, the blend over its variants (no alignment, the rotation,
    /// the reflection; [`alignment::candidates`]) by their continuous weights, each from the
    /// globally aligned source S(p) ([`alignment`]), then composed with S (docs/continuity.md).
    fn segment_maps(&mut self, scratch: &mut Scratch) {
        let d = self.d;
        self.shape_weight = 0.0;
        if self.method != Method::Auto {
            self.alignment = None;
            return self.segment_maps_from_source(scratch);
        }
        let candidates = alignment::candidates(d, &self.source_via, &self.target_via, self.size);
        let weights = match &candidates {
            None => [1.0, 0.0, 0.0],
            Some(c) => [1.0 - c.weight, c.weight * (1.0 - c.mirror), c.weight * c.mirror],
        };
        let (mut total, mut aligned_total) = (0.0, 0.0);
        let mut best: (f64, Option<GlobalAlignment>) = (-1.0, None);
        for (variant, &w) in weights.iter().enumerate() {
            if w <= 0.0 {
                continue;
            }
            let fitted = match (variant, &candidates) {
                (1, Some(c)) => Some(c.rotation),
                (2, Some(c)) => Some(c.reflection),
                _ => None,
            };
            self.detail.iter_mut().for_each(|f| *f = Complex::new(1.0, 0.0));
            self.alignment = match (&mut self.shape, fitted) {
                (Some(shape), Some(a)) => Some(shape.refine(a, &self.target_via, &mut self.detail)),
                (_, a) => a,
            };
            self.maps_for_alignment(scratch);
            let first = total == 0.0;
            let share = w / (total + w);
            for c in 0..scratch.parent_maps.len() {
                scratch.blend_maps[c] =
                    if first { scratch.parent_maps[c] } else { scratch.blend_maps[c].lerp(d, &scratch.parent_maps[c], share) };
            }
            for (b, p) in scratch.blend_pseudo.iter_mut().zip(&self.pseudo) {
                *b = if first { p.target } else { lerp3(b, &p.target, share) };
            }
            total += w;
            if let Some(global) = self.alignment {
                // W_s = w_s W of this variant, blended over the aligned variants.
                let g = global.map.g;
                let share = w / (aligned_total + w);
                for (planar, f) in self.segment_planar.iter_mut().zip(&self.detail) {
                    for j in 0..2 {
                        let (r0, r1) = (f.re * g[0][j] - f.im * g[1][j], f.im * g[0][j] + f.re * g[1][j]);
                        if aligned_total == 0.0 {
                            planar[0][j] = r0;
                            planar[1][j] = r1;
                        } else {
                            planar[0][j] += share * (r0 - planar[0][j]);
                            planar[1][j] += share * (r1 - planar[1][j]);
                        }
                    }
                }
                aligned_total += w;
                self.shape_weight += w * self.shear_product;
            }
            if w > best.0 {
                best = (w, self.alignment);
                scratch.best_modes.copy_from_slice(&self.modes);
            }
        }
        scratch.parent_maps.copy_from_slice(&scratch.blend_maps);
        for (p, b) in self.pseudo.iter_mut().zip(&scratch.blend_pseudo) {
            p.target = *b;
        }
        self.alignment = best.1;
        self.modes.copy_from_slice(&scratch.best_modes);
    }

    /// The segment maps of one variant: from the globally aligned source S(p) when
    /// `self.alignment` holds one, composed with S; from the source itself otherwise.
    fn maps_for_alignment(&mut self, scratch: &mut Scratch) {
        let d = self.d;
        let Some(global) = self.alignment else { return self.segment_maps_from_source(scratch) };
        // The source side in S-space; the originals wait in the scratch buffers.
        let tol = self.tol;
        scratch.saved_via.copy_from_slice(&self.source_via);
        for (saved, ps) in scratch.saved_pseudo.iter_mut().zip(self.pseudo.iter_mut()) {
            *saved = ps.source;
            ps.source = global.map.apply(d, ps.time, &ps.source);
        }
        for p in self.source_via.iter_mut() {
            *p = global.map.apply(d, 0.0, p);
        }
        let planar = global.scale * (tol[0].hypot(tol[1]) / std::f64::consts::SQRT_2);
        self.tol = [planar, planar, tol[2]];
        self.segment_maps_from_source(scratch);
        self.tol = tol;
        self.source_via.copy_from_slice(&scratch.saved_via);
        for (saved, ps) in scratch.saved_pseudo.iter().zip(self.pseudo.iter_mut()) {
            ps.source = *saved;
        }
        for map in scratch.parent_maps.iter_mut() {
            *map = map.compose(d, &global.map);
        }
    }

    /// The segment maps from `source_via` (and the pseudo sources) as they stand: the source
    /// itself, or its image under `auto`'s alignment.
    fn segment_maps_from_source(&mut self, scratch: &mut Scratch) {
        let d = self.d;
        self.shear_product = 1.0;
        let Some(segments) = self.segments.take() else { return };
        let orient = soft_orientation(d, &self.source_via, &self.target_via);
        let tol_plane = self.tol[0].hypot(self.tol[1]);
        for plan in &segments {
            let s = plan.seg.index;
            let (pa, pb) = (self.source_via[s], self.source_via[s + 1]);
            let (qa, qb) = (self.target_via[s], self.target_via[s + 1]);
            let (ta, tb) = (self.via_times[s], self.via_times[s + 1]);
            // The weights of the modes (docs/continuity.md): the shear σ (aligned `auto`), then
            // of the rest the similarity v and the diagonal 1 − v.
            let (sigma, v) = match self.method {
                Method::MktSimilarity => (0.0, 1.0),
                Method::Auto => {
                    let sigma = match self.alignment {
                        Some(_) if d == 3 => 1.0,
                        // (`scratch.saved_via` holds the source via-points while they are aligned.)
                        Some(_) => {
                            let source_chord = norm(d, &sub(&scratch.saved_via[s + 1], &scratch.saved_via[s]));
                            shear_weight(aligned_residual_fraction(d, &pa, &pb, &qa, &qb, source_chord))
                        }
                        // The span guard is off (a closed letter's start and end): the
                        // rotation and scales that the via-points determine are ill-posed, and
                        // the diagonal and similarity jumped between each other (Q, Case 2:
                        // 111 × the step); the shear carries the stroke whole.
                        None if self.short_span => 1.0,
                        None => 0.0,
                    };
                    // A planar chord short against the extent (a closed letter's start and
                    // end) makes Eq. 5's γ and the similarity's scale explode: shear it.
                    let sigma = sigma.max(short_chord_weight(sub(&pb, &pa)[0].hypot(sub(&pb, &pa)[1]), tol_plane));
                    let (v, reason) =
                        if sigma < 1.0 { similarity_weight(plan.seg.case(), &pa, &pb, &qa, &qb, &orient, tol_plane) } else { (0.0, None) };
                    if let (Some(reason), true) = (reason, (1.0 - sigma) * v >= 0.5) {
                        self.warn(WarningKind::ModeSwitched { segment: s, reason });
                    }
                    (sigma, v)
                }
                _ => (0.0, 0.0),
            };
            self.shear_product *= sigma;
            let weights = [
                (SegmentMode::Shear, sigma),
                (SegmentMode::Similarity, (1.0 - sigma) * v),
                (SegmentMode::Diagonal, (1.0 - sigma) * (1.0 - v)),
            ];
            self.modes[s] = weights.iter().fold((SegmentMode::Diagonal, -1.0), |b, &(m, w)| if w > b.1 { (m, w) } else { b }).0;
            let mut total = 0.0;
            for (mode, w) in weights {
                if w <= 0.0 {
                    continue;
                }
                self.mode_map(scratch, plan, mode, pa, pb, qa, qb, ta, tb);
                let share = w / (total + w);
                for c in plan.seg.components.clone() {
                    scratch.mode_maps[c] =
                        if total == 0.0 { scratch.parent_maps[c] } else { scratch.mode_maps[c].lerp(d, &scratch.parent_maps[c], share) };
                }
                for p in plan.pseudo.clone() {
                    let t = self.pseudo[p].target;
                    scratch.mode_pseudo[p] = if total == 0.0 { t } else { lerp3(&scratch.mode_pseudo[p], &t, share) };
                }
                total += w;
            }
            for c in plan.seg.components.clone() {
                scratch.parent_maps[c] = scratch.mode_maps[c];
            }
            for p in plan.pseudo.clone() {
                self.pseudo[p].target = scratch.mode_pseudo[p];
            }
        }
        self.segments = Some(segments);
    }

    /// The maps of one segment's components in one mode (and its pseudo targets).
    #[allow(clippy::too_many_arguments)]
    fn mode_map(
        &mut self,
        scratch: &mut Scratch,
        plan: &SegmentPlan,
        mode: SegmentMode,
        pa: Vec3,
        pb: Vec3,
        qa: Vec3,
        qb: Vec3,
        ta: f64,
        tb: f64,
    ) {
        let (d, s) = (self.d, plan.seg.index);
        match mode {
            SegmentMode::Shear => {
                let map = residual_shear(d, &pa, &pb, &qa, &qb, ta, tb, self.detail[s]);
                self.set_segment_map(scratch, plan, map);
            }
            SegmentMode::Similarity => {
                let tol_plane = self.tol[0].hypot(self.tol[1]);
                let (map, degenerate) = similarity_map(d, &pa, &pb, &qa, &qb, ta, tb, tol_plane, self.tol[2]);
                self.report_degenerate(s, &degenerate);
                self.set_segment_map(scratch, plan, map);
            }
            SegmentMode::Diagonal if plan.seg.case() == Case::One => {
                let c = if self.method == Method::Auto {
                    case1_map_blended(d, &pa, &pb, &qa, &qb, ta, tb, &self.tol)
                } else {
                    case1_map(d, &pa, &pb, &qa, &qb, ta, tb, &self.tol)
                };
                self.report_degenerate(s, &c.degenerate);
                self.set_segment_map(scratch, plan, c.map);
            }
            SegmentMode::Diagonal => self.case2_maps(scratch, plan, pa, pb, qa, qb, ta, tb),
        }
    }

    /// One map for every component of a segment; its pseudo via-points follow it.
    fn set_segment_map(&mut self, scratch: &mut Scratch, plan: &SegmentPlan, map: ComponentMap) {
        for c in plan.seg.components.clone() {
            scratch.parent_maps[c] = map;
        }
        for p in plan.pseudo.clone() {
            let ps = self.pseudo[p];
            self.pseudo[p].target = map.apply(self.d, ps.time, &ps.source);
        }
    }

    fn report_degenerate(&mut self, s: usize, degenerate: &[bool; 3]) {
        let d = self.d;
        if degenerate[..d].iter().all(|&b| b) {
            self.warn(WarningKind::CoincidentViaPoints { first: s, source: true });
        } else {
            for (axis, _) in degenerate[..d].iter().enumerate().filter(|(_, &b)| b) {
                self.warn(WarningKind::DegenerateAxis { segment: s, axis });
            }
        }
    }

    /// Case 2 (Eqs. 11–14) for one segment: γ per component and axis, then the target chain.
    #[allow(clippy::too_many_arguments)]
    fn case2_maps(&mut self, scratch: &mut Scratch, plan: &SegmentPlan, pa: Vec3, pb: Vec3, qa: Vec3, qb: Vec3, ta: f64, tb: f64) {
        let d = self.d;
        let comps = plan.seg.components.clone();
        let n = comps.len();
        // Source chain q_0 = p_a, pseudo…, q_n = p_b.
        let point = |this: &Self, j: usize| -> Vec3 {
            if j == 0 {
                pa
            } else if j == n {
                pb
            } else {
                this.pseudo[plan.pseudo.start + j - 1].source
            }
        };
        let time = |this: &Self, j: usize| -> f64 {
            if j == 0 {
                ta
            } else if j == n {
                tb
            } else {
                this.pseudo[plan.pseudo.start + j - 1].time
            }
        };
        let mut h = [0.0; MAX_D];
        for axis in 0..d {
            for j in 0..n {
                scratch.buf_w[j] = point(self, j + 1)[axis] - point(self, j)[axis];
                // Δ_k
            }
            let rise = qb[axis] - qa[axis];
            let plan_axis = axis_plan(&scratch.buf_w[..n], rise, self.tol[axis]);
            let kappa = match plan_axis {
                AxisPlan::Scale { kappa } => {
                    for j in 0..n {
                        scratch.buf_a[j] = kappa * scratch.buf_w[j];
                    }
                    if feasible_start(&scratch.buf_a[..n], rise, &mut scratch.buf_g[..n]) {
                        Some(kappa)
                    } else {
                        None
                    }
                }
                AxisPlan::Degenerate => {
                    self.warn(WarningKind::DegenerateAxis { segment: plan.seg.index, axis });
                    None
                }
                AxisPlan::Infeasible => None,
            };
            match kappa {
                Some(kappa) => {
                    solve_scale_energy_with(self.energy, &scratch.buf_a[..n], rise, &mut scratch.buf_g[..n], &mut scratch.buf_w[..n]); // Eqs. (12)–(14)
                    for (j, c) in comps.clone().enumerate() {
                        scratch.gammas[c][axis] = kappa * scratch.buf_g[j];
                    }
                }
                None => {
                    if plan_axis != AxisPlan::Degenerate {
                        self.warn(WarningKind::InfeasibleAxis { segment: plan.seg.index, axis });
                    }
                    h[axis] = (rise - (pb[axis] - pa[axis])) / (tb - ta);
                    for c in comps.clone() {
                        scratch.gammas[c][axis] = 1.0;
                    }
                }
            }
        }
        // Target chain q^tar_k = q^tar_{k−1} + γ_k ⊙ Δ_k + h (τ_k − τ_{k−1}), and Case 1 per component.
        let mut q_prev = qa;
        for (j, c) in comps.enumerate() {
            let (src_prev, src_next) = (point(self, j), point(self, j + 1));
            let (t_prev, t_next) = (time(self, j), time(self, j + 1));
            let map = ComponentMap::diagonal(d, &scratch.gammas[c], &h, &src_prev, &q_prev, t_prev);
            scratch.parent_maps[c] = map;
            let q_next = if j + 1 == n { qb } else { map.apply(d, t_next, &src_next) };
            if j + 1 < n {
                self.pseudo[plan.pseudo.start + j].target = q_next;
            }
            q_prev = q_next;
        }
    }

    fn optimise_priors(&mut self) {
        let (d, k) = (self.d, self.source.components.len());
        let m = self.via_times.len();
        let mut at = PriorInputs::new(k, m + self.pseudo.len(), d);
        for ei in 0..m + self.pseudo.len() {
            let (t, target) =
                if ei < m { (self.via_times[ei], self.target_via[ei]) } else { (self.pseudo[ei - m].time, self.pseudo[ei - m].target) };
            self.log_activation_into(t, &mut at.log_activation[ei * k..(ei + 1) * k]);
            for a in 0..d {
                at.targets[ei * d + a] = target[a];
            }
            for c in 0..k {
                let dt = t - self.source.components[c].mu_t;
                for a in 0..d {
                    at.cond_mean[(ei * k + c) * d + a] = self.tar_mu_s[c][a] + self.tar_slope[c][a] * dt;
                }
            }
        }
        self.z.copy_from_slice(&self.problem.z0);
        self.problem.solve(&at, &mut self.z); // Eq. (10)
        softmax_into(&self.z, &mut self.priors);
        for (z, p) in self.z.iter_mut().zip(&self.priors) {
            *z = p.ln();
        }
    }

    /// The full result for the current targets: target GMM, reproductions, pseudo via-points,
    /// knowledge, metrics (run time 0: the caller measures it) and warnings.
    ///
    /// # Errors
    /// [`TransferError::InvalidTarget`] if the target mixture is not valid (a bug).
    pub fn result(&self) -> Result<TransferResult, TransferError> {
        let d = self.d;
        let source = self.source.gmm();
        let grid = &self.source.times;
        let mut means = Vec::with_capacity(self.maps.len());
        let mut covs = Vec::with_capacity(self.maps.len());
        for (c, map) in self.maps.iter().enumerate() {
            let (mu, mut sigma) = map.apply_component(&source.means()[c], &source.covariances()[c]);
            regularise(&mut sigma, &source.covariances()[c], map.min_gain_squared(d));
            means.push(mu);
            covs.push(sigma);
        }
        let target = Gmm::new(self.priors.clone(), means, covs).map_err(|e| TransferError::InvalidTarget(e.to_string()))?;
        let source_trajectory = Gmr::new(source).predict(grid);
        let tgmr = Gmr::new(&target);
        let target_trajectory = tgmr.predict(grid);
        let m = self.via_times.len();
        let targets = DMatrix::from_fn(m, d, |i, j| self.target_via[i][j]);
        let predicted = DMatrix::from_fn(m, d, |i, j| tgmr.mean_at(self.via_times[i])[j]);
        let (via_error_mean, via_error_max) = via_error(&targets, &predicted);
        let metrics = Metrics {
            via_error_mean,
            via_error_max,
            shape_distance: procrustes_disparity(&source_trajectory.mean, &target_trajectory.mean),
            jerk: normalised_jerk(grid, &target_trajectory.mean),
            correction: self.correction.0 / self.size,
            correction_slope: self.correction.1 / self.size,
            time_ms: 0.0,
        };
        let rows = |f: &dyn Fn(&Pseudo) -> Vec3| self.pseudo.iter().map(|p| f(p)[..d].to_vec()).collect::<Vec<_>>();
        let times: Vec<f64> = self.pseudo.iter().map(|p| p.time).collect();
        let (source_pseudo_via, target_pseudo_via) = if self.method.is_mkt() {
            (TimedPoints { t: times.clone(), x: rows(&|p| p.source) }, TimedPoints { t: times, x: rows(&|p| p.target) })
        } else {
            (TimedPoints { t: times, x: rows(&|p| p.source) }, TimedPoints::default())
        };
        let knowledge = self.knowledge();
        let mut warnings = self.warnings.clone();
        let spread = spread_ratio(&target_trajectory, &source_trajectory);
        if spread > SPREAD_BOUND {
            warnings.push(TransferWarning { kind: WarningKind::SpreadInflated { ratio: spread } });
        }
        let all_finite = target.means().iter().all(|m| m.iter().all(|v| v.is_finite()))
            && target_trajectory.mean.iter().all(|v| v.is_finite())
            && target_trajectory.covariance.iter().all(|c| c.iter().all(|v| v.is_finite()));
        if !all_finite {
            return Err(TransferError::InvalidTarget("a non-finite value in the target".into()));
        }
        Ok(TransferResult {
            method: self.method,
            source: source.clone(),
            via_times: self.via_times.clone(),
            target,
            source_trajectory,
            target_trajectory,
            source_pseudo_via,
            target_pseudo_via,
            knowledge,
            alignment: self.alignment,
            metrics,
            warnings,
            retiming: None,
        })
    }

    /// Motion knowledge per component (empty when no segmentation exists, for a baseline). After
    /// the resolution split, one row per piece, with the segment and via-point pair of the parent
    /// whose map dominates its blend.
    pub fn knowledge(&self) -> Vec<super::Knowledge> {
        let Some(segments) = &self.segments else { return Vec::new() };
        // Each segment component's plan and place in it; a row per component, in time order.
        let mut place = vec![None; self.parents];
        for plan in segments {
            for (j, c) in plan.seg.components.clone().enumerate() {
                place[c] = Some((plan, j));
            }
        }
        let mut out = Vec::with_capacity(self.maps.len());
        for c in 0..self.maps.len() {
            let parent = self.map_blend.get(c).and_then(|lent| lent.iter().max_by(|a, b| a.1.total_cmp(&b.1))).map_or(c, |l| l.0);
            let Some(Some((plan, j))) = place.get(parent).copied() else { continue };
            let s = plan.seg.index;
            let n = plan.seg.components.len();
            // The component's pair: its via-points (Case 1) or its links of the pseudo chain (Case 2).
            let chain = |j: usize| -> Vec3 {
                match j {
                    0 => self.source_via[s],
                    j if j == n => self.source_via[s + 1],
                    j => self.pseudo[plan.pseudo.start + j - 1].source,
                }
            };
            let (qa, qb) = if n == 1 { (self.source_via[s], self.source_via[s + 1]) } else { (chain(j), chain(j + 1)) };
            let mut kn = knowledge(
                c,
                s,
                plan.seg.case(),
                &self.source.gmm().means()[c],
                &self.source.gmm().covariances()[c],
                &qa,
                &qb,
                &self.maps[c],
            );
            kn.mode = self.modes[s];
            out.push(kn);
        }
        out
    }
}

/// Below this λ_min(GᵀG) (a gain under 3e-5) a map has collapsed a direction of a component.
const COLLAPSED_GAIN_SQUARED: f64 = 1e-9;

/// Keeps Σ^tar positive definite when its map collapses a direction (coincident target
/// via-points, γ = 0, a similarity of scale 1e-22), and so also the GMR covariances of the
/// target mixture. The map scales the component's conditional covariance to G Σ_{x|t} Gᵀ
/// ([`ComponentMap::min_gain_squared`]); when it shrinks a direction by more than
/// [`COLLAPSED_GAIN_SQUARED`], each spatial axis gets the ridge ε_d = 1e-9 Σ^src_dd. Without it,
/// variances of 1e-67 passed Cholesky while the GMR covariances Σ_ss − Σ_st Σ_tt⁻¹ Σ_ts cancelled
/// to rounding noise and did not. The ridge is at most what such a direction's variance would be
/// at the threshold; a map that collapses nothing (a rotation, any scale above 3e-5) leaves Σ^tar
/// as it is. Then, should the factor still fail, ε_d = 1e-9 max(Σ^src_dd, Σ^tar_dd) (×100 per
/// retry) is added to the spatial diagonal until the Cholesky factor exists.
fn regularise(sigma: &mut DMatrix<f64>, source: &DMatrix<f64>, min_gain_squared: f64) {
    let d = sigma.nrows() - 1;
    if min_gain_squared.is_nan() || min_gain_squared < COLLAPSED_GAIN_SQUARED {
        for i in 1..=d {
            sigma[(i, i)] += 1e-9 * source[(i, i)];
        }
    }
    let mut eps = 1e-9;
    for _ in 0..6 {
        if crate::linalg::cholesky_lower(sigma).is_some() && crate::linalg::is_symmetric_positive_definite(sigma) {
            return;
        }
        for i in 1..=d {
            // Relative to the larger of the source's and the target's own variance, so that a
            // target scaled far beyond the source (10¹⁰) gets a ridge at its own scale.
            sigma[(i, i)] += eps * source[(i, i)].max(sigma[(i, i)]);
        }
        eps *= 100.0;
    }
}
