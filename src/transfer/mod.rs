//! Motion knowledge transfer: from a source GMM and new via-points to a target GMM
//! (paper §3.2–§3.4, Eqs. 3–14 and Appendix A; ALGORITHM.md §4–§9).
//!
//! The pipeline, one module per step:
//!
//! 1. [`via`]: the times t_m of the source via-points, by closest approach along the source
//!    reproduction, in order (§7), or given explicitly.
//! 2. [`segments`]: component k belongs to the segment (p_m, p_{m+1}) that holds its time mean;
//!    one component → Case 1, several → Case 2; an empty segment is an error naming its
//!    via-points.
//! 3. [`case1`]: per-axis scale γ (Eq. 5), A_k = diag(1, γ) (Eq. 6), Σ^tar = A Σ Aᵀ (Eq. 7),
//!    κ = sign γ (Eq. 8), μ^tar = p^tar + κ λ^f 3σ^tar (Eq. 9), with the degenerate-axis time-shear.
//! 4. [`case2`]: junction times β_k = β_{k+1} (Eq. 11, App. A), source pseudo via-points, the
//!    scale energy (Eqs. 12–14) per axis, the target pseudo-via chain.
//! 5. [`similarity`]: the `mkt-similarity` mode (rotation + uniform scale per segment).
//! 6. [`priors`]: π^tar by Eq. 10, π = softmax(z), analytic gradient.
//! 7. [`baselines`] (`direct`, global `affine`), [`metrics`], [`knowledge`] (Tables 3–5).
//!
//! Beyond the paper, each its own step (docs/exact-transfer.md, docs/auto-method.md):
//! [`split`] (a segment without a component gets one by splitting, so via-points may lie
//! anywhere), [`alignment`] (`auto`'s global least-squares similarity of the source onto the
//! via-points, in 2D then the shape-optimal one), [`auto`] (the default method: after the
//! alignment, per segment the residual shear, the diagonal A_k or the similarity),
//! [`shape_fit`] (`auto`'s exact refinement when every segment is sheared, 2D),
//! [`exact`] (`"exact": true`, the default except for `direct`: a minimum-norm shift of the
//! component means and slopes at fixed β so that the GMR passes through every via-point).
//! `"method": "mkt", "exact": false` is the paper bit for bit (tests/transfer_golden.rs).
//!
//! [`InteractiveTransfer`] holds everything that does not depend on the target positions, so
//! moving one target via-point and re-reading the trajectory is cheap and allocation-free;
//! [`transfer`] is the one-shot form built on it (one code path for the CLI, the browser and
//! the tests).
//!
//! **Where this goes beyond the paper** (all from ALGORITHM.md): degenerate axes (time-shear),
//! the similarity mode, the sign rule and infeasible axes of Case 2, the no-root fallback of the
//! junction, π as softmax(z), and components before the first / after the last via-point, which
//! join the first / last segment.

// Index loops over axes and components mirror the equations (x_d, γ_d,k); iterator chains
// over three parallel fixed-size arrays would hide them.
#![allow(clippy::needless_range_loop)]

pub mod alignment;
pub mod auto;
pub mod baselines;
pub mod case1;
pub mod case2;
pub mod exact;
pub mod interactive;
pub mod knowledge;
pub mod map;
pub mod metrics;
pub mod outcome;
pub mod priors;
pub mod promp;
pub mod retime;
pub mod segments;
pub mod shape_fit;
pub mod similarity;
pub mod split;
pub mod via;

use serde::{Deserialize, Serialize};

use crate::gmm::{EmParams, Init, KChoice};
use crate::model::{FitParams, GmmJson, Model};

pub use interactive::InteractiveTransfer;
pub use knowledge::Knowledge;
pub use metrics::Metrics;

/// Why a transfer task cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TransferError {
    /// Not JSON of the task schema.
    #[error("task JSON, line {line}, column {column}: {reason}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// A task field with a bad value.
    #[error("task: `{field}` {reason}")]
    InvalidField {
        /// The field.
        field: &'static str,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// Fewer than two via-points.
    #[error("task: {count} source via-point(s); give at least two (the start and the end)")]
    TooFewViaPoints {
        /// How many were given.
        count: usize,
    },
    /// Source and target via-point counts differ.
    #[error("task: {source_count} source via-points but {target_count} target via-points; give one target per source via-point")]
    ViaCountMismatch {
        /// Source count.
        source_count: usize,
        /// Target count.
        target_count: usize,
    },
    /// A via-point with the wrong number of coordinates.
    #[error("task: {list}[{index}] has {got} coordinates but the model is {expected}D; give [x, y{}] points", if *.expected == 3 { ", z" } else { "" })]
    WrongDimension {
        /// `source_via` or `target_via`.
        list: &'static str,
        /// Via-point index.
        index: usize,
        /// Coordinates given.
        got: usize,
        /// The model's D.
        expected: usize,
    },
    /// A NaN or infinite coordinate or time.
    #[error("task: {list}[{index}] holds {value}, which is not a finite number")]
    NonFinite {
        /// `source_via`, `target_via` or `source_via_times`.
        list: &'static str,
        /// Via-point index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A target via-point so far from the source via-points, relative to their size, that the
    /// transferred covariances (scaled by the square of the similarity) would lose all
    /// precision in double arithmetic.
    #[error(
        "task: target_via[{index}] is {distance:.3e} from the source via-points, more than {MAX_RELATIVE_REACH:e} times their size ({size:.3e}); \
         give target via-points at the motion's own scale (in the demonstrations' units)"
    )]
    TooFar {
        /// Via-point index.
        index: usize,
        /// Its distance from the centroid of the source via-points.
        distance: f64,
        /// The diagonal of the source via-points' bounding box.
        size: f64,
    },
    /// Explicit via-point times that do not increase.
    #[error("task: source_via_times[{index}] = {time} does not come after {previous}; via-point times must increase strictly")]
    TimesNotIncreasing {
        /// Index.
        index: usize,
        /// Its time.
        time: f64,
        /// The previous time.
        previous: f64,
    },
    /// More via-points than the source reproduction can place in order.
    #[error("task: {count} via-points cannot be placed in order along the source reproduction; give fewer via-points or explicit source_via_times")]
    TooManyViaPoints {
        /// How many were given.
        count: usize,
    },
    /// A segment between two via-points that holds no component.
    #[error(
        "segment {segment} between via-point {via_before} (t = {t_before:.4}) and via-point {via_after} (t = {t_after:.4}) holds no \
         Gaussian component, so it cannot be adapted; remove one of these via-points, move it, or use a larger K"
    )]
    EmptySegment {
        /// Segment index.
        segment: usize,
        /// Via-point before it.
        via_before: usize,
        /// Via-point after it.
        via_after: usize,
        /// Its time.
        t_before: f64,
        /// Its time.
        t_after: f64,
    },
    /// A given via-point time outside the model's time range.
    #[error(
        "task: source_via_times[{index}] = {time} lies outside the model's time range [{start}, {end}]; give times within it, or omit \
         source_via_times to find them along the motion"
    )]
    ViaTimeOutsideRange {
        /// Index of the time.
        index: usize,
        /// The time given.
        time: f64,
        /// Start of the model's time range.
        start: f64,
        /// End of the model's time range.
        end: f64,
    },
    /// Two source via-points that land on the same place of the source motion.
    #[error(
        "task: source via-points {first} and {} both lie closest to the source motion at t = {time:.4}, so the segment between them \
         is empty; move one of them apart along the motion, or give source_via_times",
        first + 1
    )]
    ViaPointsAtSameTime {
        /// The first of the two.
        first: usize,
        /// Their time.
        time: f64,
    },
    /// A via-point index out of range (interactive API).
    #[error("via-point index {index} is out of range; the task has {count} via-points")]
    IndexOutOfRange {
        /// Index given.
        index: usize,
        /// Number of via-points.
        count: usize,
    },
    /// A buffer of the wrong length (interactive API).
    #[error("buffer of {got} values given; {expected} are needed ({what})")]
    BufferLength {
        /// Values needed.
        expected: usize,
        /// Values given.
        got: usize,
        /// What the buffer is for.
        what: &'static str,
    },
    /// A method that learns from the demos, run on a model alone.
    #[error(
        "method \"{method}\" learns from the demonstrations, which a model JSON does not hold; give the demos (`mkt transfer --demos`, \
         `mkt compare --demos`, or compareMethodsWithDemos in WASM), or pick another method"
    )]
    NeedsDemos {
        /// The method's name.
        method: &'static str,
    },
    /// The target mixture came out invalid (a bug; please report the task).
    #[error("the transferred mixture is invalid ({0}); please report this task")]
    InvalidTarget(String),
}

/// Adaptation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Method {
    /// MKT-GMM, per segment the paper's diagonal A_k or, where that is ill-conditioned, the
    /// similarity ([`auto`]; default).
    #[default]
    #[serde(rename = "auto")]
    Auto,
    /// MKT-GMM with the paper's diagonal A_k.
    #[serde(rename = "mkt")]
    Mkt,
    /// MKT-GMM with a rotation plus uniform scale per segment.
    #[serde(rename = "mkt-similarity")]
    MktSimilarity,
    /// The source model unchanged.
    #[serde(rename = "direct")]
    Direct,
    /// One least-squares affine map of all components.
    #[serde(rename = "affine")]
    Affine,
    /// The ProMP baseline ([`promp`]): learned from the demos, similarity, exact conditioning.
    #[serde(rename = "promp")]
    Promp,
}

impl Method {
    /// Every method, in the order `mkt compare` prints them.
    pub const ALL: [Method; 5] = [Method::Auto, Method::Mkt, Method::MktSimilarity, Method::Affine, Method::Direct];

    /// The name used in task and result JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Mkt => "mkt",
            Self::MktSimilarity => "mkt-similarity",
            Self::Direct => "direct",
            Self::Affine => "affine",
            Self::Promp => "promp",
        }
    }

    /// The methods that need the demonstrations, not only a model ([`promp::promp_transfer`]);
    /// `mkt compare` and `mkt eval` run them after [`Method::ALL`] when the demos are given.
    pub const NEEDS_DEMOS: [Method; 1] = [Method::Promp];

    /// Every method: [`Method::ALL`], then [`Method::NEEDS_DEMOS`].
    pub fn every() -> impl Iterator<Item = Method> {
        Self::ALL.into_iter().chain(Self::NEEDS_DEMOS)
    }

    /// `true` for the MKT-GMM modes (segmentation, pseudo via-points, Eq. 10).
    pub fn is_mkt(self) -> bool {
        matches!(self, Self::Auto | Self::Mkt | Self::MktSimilarity)
    }
}

/// K in a task: a number or `"auto"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TaskK {
    /// This many components.
    Fixed(usize),
    /// `"auto"`: chosen by BIC.
    Word(String),
}

impl Default for TaskK {
    fn default() -> Self {
        Self::Word("auto".into())
    }
}

fn default_samples() -> usize {
    crate::align::DEFAULT_SAMPLES
}

/// A transfer task (`task.json`):
/// `{"k": 4 | "auto", "init": "time" | "kmeans", "samples": 200, "method": "mkt", "source_via": [[x, y], ...],
///   "source_via_times": [t, ...] (optional), "target_via": [[x, y], ...]}`.
///
/// `k`, `init`, `samples` (samples per demo when fitting, and samples of the output trajectories),
/// `method` and `exact` may be omitted (`auto`, `time`, 200, `auto`, true except for `direct`); `seed` seeds k-means++ (default 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// K for fitting.
    #[serde(default)]
    pub k: TaskK,
    /// EM initialisation for fitting.
    #[serde(default = "default_init")]
    pub init: Init,
    /// Seed of the k-means++ initialisation.
    #[serde(default)]
    pub seed: u64,
    /// Samples per demo when fitting, and of the output trajectories.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Adaptation method.
    #[serde(default)]
    pub method: Method,
    /// Source via-points (positions).
    pub source_via: Vec<Vec<f64>>,
    /// Their times, when not found by closest approach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_via_times: Option<Vec<f64>>,
    /// Target via-points, one per source via-point.
    pub target_via: Vec<Vec<f64>>,
    /// New times of the target via-points ([`retime`]), one per via-point, strictly increasing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_via_times: Option<Vec<f64>>,
    /// Re-timing kind ([`retime`]): `"none"` (default) or `"arc-length"`.
    #[serde(default)]
    pub retime: retime::Retime,
    /// Exact via-points ([`exact`]): after the method's transfer, shift the target components
    /// by the least amount that makes the GMR mean pass through every target via-point.
    /// Absent: `true` for every method except `direct`; `false` runs each method as published.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exact: Option<bool>,
    /// The Case-2 scale energy ([`case2::ScaleEnergy`]): `"lncosh"` (the paper's) or
    /// `"log-square"`. Absent: [`auto::AUTO_SCALE_ENERGY`] for `auto`, `"lncosh"` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_energy: Option<case2::ScaleEnergy>,
}

fn default_init() -> Init {
    Init::Time
}

impl Task {
    /// Parses a task document (it is checked against a model by [`Task::validate`]).
    ///
    /// # Errors
    /// [`TransferError::Json`] naming the place.
    pub fn from_json(text: &str) -> Result<Self, TransferError> {
        // from_slice: one reader type for all JSON parsing (see `Model::from_json`).
        serde_json::from_slice(text.as_bytes()).map_err(|e| TransferError::Json {
            line: e.line(),
            column: e.column(),
            reason: crate::error::json_reason(&e),
        })
    }

    /// Whether the exact via-point refinement runs (the `exact` field or its default).
    pub fn is_exact(&self) -> bool {
        self.exact.unwrap_or(self.method != Method::Direct)
    }

    /// The Case-2 scale energy (the `scale_energy` field or its default).
    pub fn scale_energy(&self) -> case2::ScaleEnergy {
        self.scale_energy.unwrap_or(if self.method == Method::Auto { auto::AUTO_SCALE_ENERGY } else { case2::ScaleEnergy::LnCosh })
    }

    /// K as the fitting pipeline takes it.
    ///
    /// # Errors
    /// [`TransferError::InvalidField`] for a word other than `auto`.
    pub fn k_choice(&self) -> Result<KChoice, TransferError> {
        match &self.k {
            TaskK::Fixed(k) => Ok(KChoice::Fixed(*k)),
            TaskK::Word(w) if w == "auto" => Ok(KChoice::AUTO),
            TaskK::Word(w) => {
                Err(TransferError::InvalidField { field: "k", reason: format!("is \"{w}\"; give a number of components or \"auto\"") })
            }
        }
    }

    /// The fitting parameters this task asks for (used with `--demos`).
    ///
    /// # Errors
    /// As [`Task::k_choice`], and for `samples` out of range.
    pub fn fit_params(&self) -> Result<FitParams, TransferError> {
        self.check_samples()?;
        Ok(FitParams {
            align: crate::align::AlignParams { samples: self.samples, dtw: false, reference: None },
            k: self.k_choice()?,
            em: EmParams::default().with_init(self.init).with_seed(self.seed),
        })
    }

    fn check_samples(&self) -> Result<(), TransferError> {
        if !(2..=crate::align::MAX_SAMPLES).contains(&self.samples) {
            return Err(TransferError::InvalidField {
                field: "samples",
                reason: format!("is {}; give a number in 2..={}", self.samples, crate::align::MAX_SAMPLES),
            });
        }
        Ok(())
    }

    /// Checks the task against a model of dimension `dim`.
    ///
    /// # Errors
    /// The [`TransferError`] naming the first problem: counts, dimensions, non-finite values,
    /// times that do not increase, `samples` out of range.
    pub fn validate(&self, dim: usize) -> Result<(), TransferError> {
        self.check_samples()?;
        self.k_choice()?;
        let m = self.source_via.len();
        if m < 2 {
            return Err(TransferError::TooFewViaPoints { count: m });
        }
        if self.target_via.len() != m {
            return Err(TransferError::ViaCountMismatch { source_count: m, target_count: self.target_via.len() });
        }
        for (list, pts) in [("source_via", &self.source_via), ("target_via", &self.target_via)] {
            for (index, p) in pts.iter().enumerate() {
                if p.len() != dim {
                    return Err(TransferError::WrongDimension { list, index, got: p.len(), expected: dim });
                }
                if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
                    return Err(TransferError::NonFinite { list, index, value });
                }
            }
        }
        for (index, p) in self.target_via.iter().enumerate() {
            check_reach(self.source_via.iter().map(Vec::as_slice), index, p)?;
        }
        if let Some(times) = &self.source_via_times {
            if times.len() != m {
                return Err(TransferError::InvalidField {
                    field: "source_via_times",
                    reason: format!("has {} times for {m} via-points; give one time per via-point or omit it", times.len()),
                });
            }
            for (index, &t) in times.iter().enumerate() {
                if !t.is_finite() {
                    return Err(TransferError::NonFinite { list: "source_via_times", index, value: t });
                }
                if index > 0 && t <= times[index - 1] {
                    return Err(TransferError::TimesNotIncreasing { index, time: t, previous: times[index - 1] });
                }
            }
        }
        Ok(())
    }
}

/// How far a target via-point may be from the source via-points' centroid, in multiples of
/// their bounding-box diagonal ([`TransferError::TooFar`]). A segment's similarity scales
/// covariances by the square of its factor: beyond 10¹², next to a time variance of order 1,
/// their condition number passes 10²⁴ and the target mixture's factorisation loses all
/// meaning (a target at 10¹² on the letter C, 9·10¹⁰ times its via-points' size, transfers
/// with finite outputs: the bad-input catalogue's `via-1e12`).
pub const MAX_RELATIVE_REACH: f64 = 1e12;

/// [`TransferError::TooFar`] when `position` (target via-point `index`) is more than
/// [`MAX_RELATIVE_REACH`] times the size of the `source` via-points from their centroid.
/// Source via-points that all coincide have no size and bound nothing.
pub(crate) fn check_reach<'a>(
    source: impl Iterator<Item = &'a [f64]> + Clone,
    index: usize,
    position: &[f64],
) -> Result<(), TransferError> {
    let d = position.len();
    let count = source.clone().count().max(1) as f64;
    let mut size2 = 0.0;
    let mut distance2 = 0.0;
    for j in 0..d {
        let (lo, hi, sum) =
            source.clone().fold((f64::INFINITY, f64::NEG_INFINITY, 0.0), |(lo, hi, sum), p| (lo.min(p[j]), hi.max(p[j]), sum + p[j]));
        size2 += (hi - lo) * (hi - lo);
        distance2 += (position[j] - sum / count).powi(2);
    }
    let (size, distance) = (size2.sqrt(), distance2.sqrt());
    if size > 0.0 && distance > MAX_RELATIVE_REACH * size {
        return Err(TransferError::TooFar { index, distance, size });
    }
    Ok(())
}

/// What kind of degenerate case a warning reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum WarningKind {
    /// A segment with (almost) no source extent on an axis: γ = 1 plus a time-shear.
    DegenerateAxis {
        /// Segment index.
        segment: usize,
        /// Axis (0 = x).
        axis: usize,
    },
    /// Two consecutive via-points at (almost) the same position.
    CoincidentViaPoints {
        /// The first of the two.
        first: usize,
        /// `true` for the source via-points, `false` for the target ones.
        source: bool,
    },
    /// A Case-2 axis whose source is monotone while the target asks for no rise: γ = 1 plus a time-shear.
    InfeasibleAxis {
        /// Segment index.
        segment: usize,
        /// Axis.
        axis: usize,
    },
    /// `auto` mapped a segment by the similarity instead of the diagonal A_k.
    ModeSwitched {
        /// Segment index.
        segment: usize,
        /// Why.
        reason: auto::SwitchReason,
    },
    /// A component split in two so that a segment without one can be adapted ([`split`]).
    ComponentSplit {
        /// The source component split (index before the split).
        component: usize,
        /// The segment that held no component.
        segment: usize,
    },
    /// No root of the junction quadratic between two time means: the fallback time is used.
    NoJunctionRoot {
        /// The earlier component of the pair.
        component: usize,
        /// The fallback junction time.
        time: f64,
    },
}

/// A degenerate case met during a transfer (never an Inf or NaN: each is handled and reported).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferWarning {
    /// What happened and where.
    pub kind: WarningKind,
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl TransferWarning {
    /// A human-readable message.
    pub fn message(&self) -> String {
        match self.kind {
            WarningKind::DegenerateAxis { segment, axis } => format!(
                "segment {segment} (via-points {segment}–{}): the source has almost no extent on {}, so Eq. 5 is undefined; used γ = 1 \
                 with a time-shear carrying the target's rise",
                segment + 1,
                AXES[axis]
            ),
            WarningKind::CoincidentViaPoints { first, source } => format!(
                "{} via-points {first} and {} (almost) coincide; {}",
                if source { "source" } else { "target" },
                first + 1,
                if source {
                    "the segment between them is moved by a translation and time-shear only"
                } else {
                    "the segment between them collapses to a point (its covariance is regularised)"
                }
            ),
            WarningKind::InfeasibleAxis { segment, axis } => format!(
                "segment {segment}: the source is monotone on {} but the target asks for no rise, which no scaling can give; used γ = 1 \
                 with a time-shear",
                AXES[axis]
            ),
            WarningKind::ModeSwitched { segment, reason } => format!(
                "segment {segment} (via-points {segment}–{}): mapped by a rotation and uniform scale instead of the diagonal A_k, \
                 because {}",
                segment + 1,
                reason.describe()
            ),
            WarningKind::ComponentSplit { component, segment } => format!(
                "segment {segment} (via-points {segment}–{}) held no Gaussian component: source component {component} was split in two \
                 along its regression line (the source reproduction is kept; see docs/exact-transfer.md)",
                segment + 1
            ),
            WarningKind::NoJunctionRoot { component, time } => format!(
                "components {component} and {}: β_k = β_{{k+1}} has no root between their time means; used t = {time:.4}, where \
                 min(β_k, β_{{k+1}}) is largest",
                component + 1
            ),
        }
    }
}

impl Serialize for TransferWarning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct W<'a> {
            #[serde(flatten)]
            kind: &'a WarningKind,
            message: String,
        }
        W { kind: &self.kind, message: self.message() }.serialize(s)
    }
}

/// Via-points with times: `{"t": [...], "x": [[...], ...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TimedPoints {
    /// Times.
    pub t: Vec<f64>,
    /// Positions.
    pub x: Vec<Vec<f64>>,
}

/// Everything a transfer produces.
#[derive(Debug, Clone)]
pub struct TransferResult {
    /// The method run.
    pub method: Method,
    /// The source model.
    pub source: crate::gmm::Gmm,
    /// Times of the (real) via-points.
    pub via_times: Vec<f64>,
    /// The target model.
    pub target: crate::gmm::Gmm,
    /// Source reproduction at the task's samples.
    pub source_trajectory: crate::gmr::Reproduction,
    /// Target reproduction at the same times.
    pub target_trajectory: crate::gmr::Reproduction,
    /// Source pseudo via-points (Case 2), in time order of their segments.
    pub source_pseudo_via: TimedPoints,
    /// Target pseudo via-points.
    pub target_pseudo_via: TimedPoints,
    /// Motion knowledge per component (Tables 3–5).
    pub knowledge: Vec<Knowledge>,
    /// `auto`'s global alignment of the source to the via-points ([`alignment`]), if one applied.
    pub alignment: Option<alignment::GlobalAlignment>,
    /// Metrics (the run time is filled in by the caller; the core reads no clock).
    pub metrics: Metrics,
    /// Degenerate cases met.
    pub warnings: Vec<TransferWarning>,
}

/// `result.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ResultJson {
    /// Method name.
    pub method: &'static str,
    /// Number of components.
    pub k: usize,
    /// The source side.
    pub source: SourceJson,
    /// The target side.
    pub target: TargetJson,
    /// Metrics.
    pub metrics: Metrics,
    /// Warnings, each with a `message`.
    pub warnings: Vec<TransferWarning>,
}

/// The `source` object of `result.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SourceJson {
    /// Source mixture.
    pub gmm: GmmJson,
    /// Via-point times.
    pub via_times: Vec<f64>,
    /// Source reproduction `{t, x}`.
    pub trajectory: crate::gmr::TrajectoryJson,
    /// Source pseudo via-points.
    pub pseudo_via: TimedPoints,
}

/// The `target` object of `result.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TargetJson {
    /// Target mixture.
    pub gmm: GmmJson,
    /// Target reproduction `{t, x, covariance}`.
    pub trajectory: crate::gmr::TrajectoryJson,
    /// Target pseudo via-points.
    pub pseudo_via: TimedPoints,
    /// Motion knowledge per component.
    pub knowledge: Vec<Knowledge>,
    /// `auto`'s global alignment (absent when none applied).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alignment: Option<alignment::GlobalAlignment>,
}

impl TransferResult {
    /// The `result.json` document.
    pub fn to_json(&self) -> ResultJson {
        let mut src_traj = crate::gmr::TrajectoryJson::from(&self.source_trajectory);
        src_traj.covariance = None;
        src_traj.beta = None;
        let mut tar_traj = crate::gmr::TrajectoryJson::from(&self.target_trajectory);
        tar_traj.beta = None;
        ResultJson {
            method: self.method.name(),
            k: self.target.n_components(),
            source: SourceJson {
                gmm: GmmJson::from(&self.source),
                via_times: self.via_times.clone(),
                trajectory: src_traj,
                pseudo_via: self.source_pseudo_via.clone(),
            },
            target: TargetJson {
                gmm: GmmJson::from(&self.target),
                trajectory: tar_traj,
                pseudo_via: self.target_pseudo_via.clone(),
                knowledge: self.knowledge.clone(),
                alignment: self.alignment,
            },
            metrics: self.metrics,
            warnings: self.warnings.clone(),
        }
    }
}

/// Runs the task's method on `model`.
///
/// # Errors
/// [`TransferError`] for a task that does not fit the model (see [`Task::validate`]) or an
/// empty segment.
pub fn transfer(model: &Model, task: &Task) -> Result<TransferResult, TransferError> {
    retime::retime_result(model, task, InteractiveTransfer::new(model, task)?.result()?)
}

/// Runs `method` instead of the task's.
///
/// # Errors
/// As [`transfer`].
pub fn transfer_with(model: &Model, task: &Task, method: Method) -> Result<TransferResult, TransferError> {
    let mut t = task.clone();
    t.method = method;
    transfer(model, &t)
}
