//! Why the planner rejects a sample ([`SampleIssue`], [`SampleProblem`]) and how a list of
//! them reads in an error message (`describe_issues`).
//!
//! The problems are the robot model's own verdicts: no IK solution ([`BranchFailure`]), a
//! joint outside its limits or over its speed or acceleration, a safety violation
//! ([`Violation`]), near a singularity ([`SingularityKind`]). This file sits below the error
//! ([`super::error::KinematicsError`] carries the rejected samples) and above the robot model,
//! so neither reaches back to the other.

use std::fmt::Write as _;

use super::ik::BranchFailure;
use super::phase::Phase;
use super::robot::JOINT_NAMES;
use super::safety::Violation;
use super::singularity::SingularityKind;

/// Why a sample is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SampleProblem {
    /// No solution on any branch.
    Unreachable(BranchFailure),
    /// The locked (or requested) branch has no solution here.
    BranchUnreachable {
        /// The branch.
        branch: u8,
        /// Why.
        reason: BranchFailure,
    },
    /// The branch's solution is outside the limits of joint `joint` (0-based).
    JointLimit {
        /// Joint index.
        joint: usize,
        /// The angle (rad).
        value: f64,
    },
    /// Joint speed over the planning limit (a jump).
    Speed {
        /// Joint index.
        joint: usize,
        /// Speed needed (rad/s).
        value: f64,
        /// Limit (rad/s).
        limit: f64,
    },
    /// A link or the tool too close to the table or a safety plane, or a self-collision
    /// (the safety model, [`super::safety`]).
    Clearance(Violation),
    /// Joint acceleration over the planning limit.
    Acceleration {
        /// Joint index.
        joint: usize,
        /// Acceleration needed (rad/s²).
        value: f64,
        /// Limit (rad/s²).
        limit: f64,
    },
}

impl SampleProblem {
    pub(crate) fn describe(&self, near: &str) -> String {
        match *self {
            Self::Unreachable(r) => format!("unreachable: {}", r.describe()),
            Self::BranchUnreachable { branch, reason } => format!("no solution on the locked branch {branch}: {}", reason.describe()),
            Self::JointLimit { joint, value } => {
                format!("{} would be at {value:.3} rad, outside its limits", JOINT_NAMES[joint])
            }
            Self::Speed { joint, value, limit } => {
                format!("{} needs {value:.2} rad/s (limit {limit:.2}){near}", JOINT_NAMES[joint])
            }
            Self::Acceleration { joint, value, limit } => {
                format!("{} needs {value:.2} rad/s² (limit {limit:.2}){near}", JOINT_NAMES[joint])
            }
            Self::Clearance(v) => v.describe(),
        }
    }

    fn same_kind(&self, other: &Self) -> bool {
        use SampleProblem::*;
        match (self, other) {
            (Unreachable(a), Unreachable(b)) => a == b,
            (BranchUnreachable { reason: a, .. }, BranchUnreachable { reason: b, .. }) => a == b,
            (JointLimit { joint: a, .. }, JointLimit { joint: b, .. }) => a == b,
            (Speed { joint: a, .. }, Speed { joint: b, .. }) | (Acceleration { joint: a, .. }, Acceleration { joint: b, .. }) => a == b,
            (Clearance(a), Clearance(b)) => a.link() == b.link(),
            _ => false,
        }
    }
}

/// One rejected sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleIssue {
    /// Sample index in the planned path.
    pub index: usize,
    /// Time from the path start (s).
    pub t: f64,
    /// The trajectory's own time at this sample (its `t` units), for samples of the task phase.
    pub source_t: Option<f64>,
    /// The phase.
    pub phase: Phase,
    /// TCP position in the base frame (m).
    pub point: [f64; 3],
    /// Why.
    pub problem: SampleProblem,
    /// Singularities near this sample (for speed problems).
    pub near: Vec<SingularityKind>,
}

/// Runs of consecutive samples with the same problem, as text naming their times (at most 6
/// runs, then a count).
pub(crate) fn describe_issues(samples: &[SampleIssue]) -> String {
    let mut runs: Vec<(&SampleIssue, &SampleIssue, usize)> = Vec::new();
    for s in samples {
        match runs.last_mut() {
            Some((_, last, count)) if s.index == last.index + 1 && s.phase == last.phase && s.problem.same_kind(&last.problem) => {
                *last = s;
                *count += 1;
            }
            _ => runs.push((s, s, 1)),
        }
    }
    let mut out = String::new();
    for (i, (first, last, count)) in runs.iter().enumerate() {
        if i == 6 {
            let _ = write!(out, "; and {} more runs", runs.len() - 6);
            break;
        }
        if i > 0 {
            out.push_str("; ");
        }
        let when =
            if count > &1 { format!("t = {:.3}–{:.3} s ({count} samples)", first.t, last.t) } else { format!("t = {:.3} s", first.t) };
        let source = match (first.source_t, last.source_t) {
            (Some(a), Some(b)) if count > &1 => format!(", trajectory t = {a}–{b}"),
            (Some(a), _) => format!(", trajectory t = {a}"),
            _ => String::new(),
        };
        let near = if first.near.is_empty() {
            String::new()
        } else {
            format!(" near the {} singularity", first.near.iter().map(|k| k.name()).collect::<Vec<_>>().join(" and "))
        };
        let p = first.point;
        let _ = write!(
            out,
            "{when} ({}{source}, TCP at ({:.3}, {:.3}, {:.3}) m): {}",
            first.phase.name(),
            p[0],
            p[1],
            p[2],
            first.problem.describe(&near)
        );
    }
    out
}
