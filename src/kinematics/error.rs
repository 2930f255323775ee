//! The error of the kinematics, path planning and export: every message names what is wrong and
//! how to fix it.

use super::sample_issue::{describe_issues, SampleIssue};

/// Errors of the kinematics, path planning and export.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A pose that is not a rigid transform.
    #[error("invalid pose: {reason}")]
    InvalidPose {
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A parameter outside its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParam {
        /// The parameter, as the options documents and the JS API name it ([`super::options::PathOptions::FIELDS`];
        /// the CLI shows it as its flag).
        name: &'static str,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The transfer of a pick and place failed ([`super::pick_place::transfer_pick_place`]).
    #[error("transfer: {0}")]
    Transfer(crate::transfer::TransferError),
    /// The trajectory cannot be used (shape, NaN, time stamps).
    #[error("invalid trajectory: {reason}")]
    InvalidTrajectory {
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Some samples have no IK solution within the joint limits on the chosen branch.
    #[error("{} of {total} samples cannot be reached: {}; {hint}", samples.len(), describe_issues(samples))]
    Unreachable {
        /// The offending samples (sample index, time, point, reason).
        samples: Vec<SampleIssue>,
        /// Number of samples in the path.
        total: usize,
        /// How to fix it.
        hint: String,
    },
    /// Every IK branch puts a link or the tool too close to the table or a safety plane, or
    /// into a self-collision, at some samples (the safety model, [`super::safety`]).
    #[error("{} of {total} samples break the safety model: {}; {hint}", samples.len(), describe_issues(samples))]
    Unsafe {
        /// The offending samples (time, point, link and clearance).
        samples: Vec<SampleIssue>,
        /// Number of samples in the path.
        total: usize,
        /// How to fix it.
        hint: String,
    },
    /// Joint speed or acceleration stays over the limit even after time scaling (a jump, in
    /// practice near a singularity or at a branch change).
    #[error("{} of {total} samples exceed the joint limits at time scale {time_scale:.2}, and {needed:.1}× slower would still be needed (the limit is {max_time_scale}×): {}; {hint}", samples.len(), describe_issues(samples))]
    OverLimit {
        /// The offending samples.
        samples: Vec<SampleIssue>,
        /// Number of samples in the path.
        total: usize,
        /// The time scale reached.
        time_scale: f64,
        /// The further slow-down that would be needed.
        needed: f64,
        /// The largest time scale allowed.
        max_time_scale: f64,
        /// How to fix it.
        hint: String,
    },
}
