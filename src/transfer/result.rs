//! What a transfer produces: the target mixture and trajectory, the metrics, the warnings, and
//! `result.json`.

use serde::{Deserialize, Serialize};

use super::alignment;
use super::auto;
use super::metrics::Metrics;
use super::paper::knowledge::Knowledge;
use super::retime;
use super::task::Method;
use crate::model::GmmJson;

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
    /// A component split into pieces so that a segment without one can be adapted ([`split`]).
    ComponentSplit {
        /// The source component split (index before the split).
        component: usize,
        /// The segment that held no component.
        segment: usize,
        /// The pieces it was split into (5 for the quadrature split, 2 for the pair).
        pieces: usize,
    },
    /// A source component wider in time than a segment it takes part in was replaced by
    /// narrower pieces on its regression line (docs/exact-transfer.md §3).
    ComponentRefined {
        /// The source component (index in the mixture after the splits for empty segments).
        component: usize,
        /// The shortest segment it takes part in.
        segment: usize,
        /// The pieces it was replaced by.
        pieces: usize,
    },
    /// The exact refinement could not hit every via-point (more via-points than the
    /// components can carry: their rows of the refinement's matrix are nearly dependent).
    ViaPointsMissed {
        /// The largest miss, as a fraction of the size.
        error: f64,
    },
    /// The exact refinement (or the shape fit) moved a component mean or slope by more than
    /// the size: the via-points ask for much more than the method's maps give.
    LargeCorrection {
        /// max_k ‖δ_k‖ (or σ_t,k ‖ε_k‖, the larger) over the size.
        correction: f64,
    },
    /// The target GMR's spread (largest standard deviation over the size) is more than
    /// [`interactive::SPREAD_BOUND`] × the source's: the maps or the refinement widened the
    /// mixture's tube more than they scaled the path.
    SpreadInflated {
        /// Target spread over source spread.
        ratio: f64,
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
            WarningKind::ComponentSplit { component, segment, pieces } => format!(
                "segment {segment} (via-points {segment}–{}) held no Gaussian component: source component {component} was split into \
                 {pieces} pieces along its regression line (the source reproduction is kept; see docs/exact-transfer.md)",
                segment + 1
            ),
            WarningKind::ComponentRefined { component, segment, pieces } => format!(
                "segment {segment} (via-points {segment}–{}) is shorter than source component {component} is wide: it was replaced by \
                 {pieces} narrower pieces (docs/exact-transfer.md §3)",
                segment + 1
            ),
            WarningKind::ViaPointsMissed { error } => format!(
                "the exact refinement misses a via-point by {error:.2e} × the size: these via-points ask for more than the \
                 components can carry; remove via-points, move them apart in time, or use a larger K"
            ),
            WarningKind::LargeCorrection { correction } => format!(
                "the exact refinement moved a component by {correction:.2} × the size: the via-points ask for much more than the \
                 method's maps give, so the target's shape and spread may be far from the source's; try \"method\": \"auto\", fewer \
                 via-points, or a larger K"
            ),
            WarningKind::SpreadInflated { ratio } => format!(
                "the target's variance tube is {ratio:.2} × as wide (relative to its size) as the source's: the via-points ask for a \
                 deformation the components cannot follow smoothly; the covariances are less meaningful than the mean"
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
    /// The re-timing applied ([`retime`]): the new via times and how closely the re-timed
    /// mixture follows the trajectory; `None` without re-timing.
    pub retiming: Option<retime::Retiming>,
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
    /// The times at which the target passes its via-points: the source via times, or the new
    /// ones with re-timing ([`retime`]).
    pub via_times: Vec<f64>,
    /// With re-timing: the largest distance of the target mixture's GMR mean from the
    /// trajectory over the output samples, / size ([`retime::Retiming::model_deviation`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_deviation: Option<f64>,
    /// Motion knowledge per component.
    pub knowledge: Vec<Knowledge>,
    /// `auto`'s global alignment (absent when none applied).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alignment: Option<alignment::GlobalAlignment>,
}

impl TransferResult {
    /// The times at which the target passes its via-points: [`TransferResult::via_times`], or
    /// the new ones with re-timing.
    pub fn target_via_times(&self) -> &[f64] {
        self.retiming.as_ref().map_or(&self.via_times, |r| &r.via_times)
    }

    /// The time range of the target: the model's, or its image through the re-timing warp
    /// (the ends of the target trajectory). The range to give a model of the target mixture.
    pub fn target_time_range(&self, model_range: (f64, f64)) -> (f64, f64) {
        match (&self.retiming, self.target_trajectory.t.first(), self.target_trajectory.t.last()) {
            (Some(_), Some(&a), Some(&b)) => (a, b),
            _ => model_range,
        }
    }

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
                via_times: self.target_via_times().to_vec(),
                model_deviation: self.retiming.as_ref().map(|r| r.model_deviation),
                knowledge: self.knowledge.clone(),
                alignment: self.alignment,
            },
            metrics: self.metrics,
            warnings: self.warnings.clone(),
        }
    }
}
