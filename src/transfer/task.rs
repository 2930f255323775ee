//! A transfer task (`task.json`) and its method: the fields, their defaults and their checks
//! against a model.

use serde::{Deserialize, Serialize};

use super::auto;
use super::error::{TransferError, MAX_RELATIVE_REACH};
use super::paper;
use crate::gmm::{EmParams, Init, KChoice};
use crate::model::FitParams;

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
    /// The ProMP baseline ([`baselines::promp`]): learned from the demos, similarity, exact conditioning.
    #[serde(rename = "promp")]
    Promp,
    /// The KMP baseline ([`baselines::kmp`]): the source GMR as reference, similarity, via-points as
    /// desired points of a kernelized movement primitive.
    #[serde(rename = "kmp")]
    Kmp,
}

impl Method {
    /// The mixture methods, in the order `mkt compare` prints them (then [`Method::TRAJECTORY_BASELINES`]).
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
            Self::Kmp => "kmp",
        }
    }

    /// The baselines that give a trajectory, not a mixture ([`baselines::kmp::kmp_transfer`],
    /// [`baselines::promp::promp_transfer`]; [`outcome::run_method`] runs them); `mkt compare` and
    /// `mkt eval` run them after [`Method::ALL`] (those of [`Method::NEEDS_DEMOS`] only when
    /// the demos are given).
    pub const TRAJECTORY_BASELINES: [Method; 2] = [Method::Kmp, Method::Promp];

    /// The methods that need the demonstrations, not only a model ([`baselines::promp::promp_transfer`]).
    pub const NEEDS_DEMOS: [Method; 1] = [Method::Promp];

    /// Every method: [`Method::ALL`], then [`Method::TRAJECTORY_BASELINES`].
    pub fn every() -> impl Iterator<Item = Method> {
        Self::ALL.into_iter().chain(Self::TRAJECTORY_BASELINES)
    }

    /// `true` for the methods with a target mixture ([`transfer`], [`InteractiveTransfer`]).
    pub fn has_mixture(self) -> bool {
        !Self::TRAJECTORY_BASELINES.contains(&self)
    }

    /// Why [`InteractiveTransfer`] cannot run this method ([`TransferError::NeedsDemos`],
    /// [`TransferError::NoMixture`]), or `None` for a mixture method.
    pub fn mixture_refusal(self) -> Option<TransferError> {
        if Self::NEEDS_DEMOS.contains(&self) {
            Some(TransferError::NeedsDemos { method: self.name() })
        } else if !self.has_mixture() {
            Some(TransferError::NoMixture { method: self.name() })
        } else {
            None
        }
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
    pub retime: Retime,
    /// Exact via-points ([`exact`]): after the method's transfer, shift the target components
    /// by the least amount that makes the GMR mean pass through every target via-point.
    /// Absent: `true` for every method except `direct`; `false` runs each method as published.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exact: Option<bool>,
    /// The Case-2 scale energy ([`paper::case2::ScaleEnergy`]): `"lncosh"` (the paper's) or
    /// `"log-square"`. Absent: [`auto::AUTO_SCALE_ENERGY`] for `auto`, `"lncosh"` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_energy: Option<paper::case2::ScaleEnergy>,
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
            reason: crate::json_reason::json_reason(&e),
        })
    }

    /// Whether the exact via-point refinement runs (the `exact` field or its default).
    pub fn is_exact(&self) -> bool {
        self.exact.unwrap_or(self.method != Method::Direct)
    }

    /// The Case-2 scale energy (the `scale_energy` field or its default).
    pub fn scale_energy(&self) -> paper::case2::ScaleEnergy {
        self.scale_energy.unwrap_or(if self.method == Method::Auto { auto::AUTO_SCALE_ENERGY } else { paper::case2::ScaleEnergy::LnCosh })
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

/// Re-timing kind (task field `retime`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Retime {
    /// No re-timing (default), unless `target_via_times` are given.
    #[default]
    #[serde(rename = "none")]
    None,
    /// Each segment's duration scaled by its target/source path-length ratio.
    #[serde(rename = "arc-length")]
    ArcLength,
}
