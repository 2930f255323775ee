//! UR5 / UR5e kinematics and joint paths (UR5.md; paper §4, the UR5 experiments).
//!
//! - [`robot`]: DH tables as data ([`Robot::UR5`] CB3, [`Robot::UR5E`]), joint limits, the
//!   [`Pose`] type. Frames: base = the controller's Base frame (ROS `base`), end = the flange
//!   (ROS `tool0`); a TCP is a separate flange → TCP [`Pose`].
//! - [`fk()`]: closed-form forward kinematics; [`ik()`]: all (up to 8) closed-form inverse
//!   solutions with their branch index; [`singularity`]: shoulder, elbow and wrist proximity.
//! - [`task`]: a Cartesian trajectory (2D letter or 3D pick-and-place path) mapped onto the robot
//!   with approach, retreat and dwell segments (UR5.md §9).
//! - [`carry`]: the carry of a pick and place (lift-off, the demonstrated path mapped onto
//!   the pick and the place, the object clear of both surfaces, set-down).
//! - [`path`]: [`plan_path`] turns it into one continuous joint path sampled at the control rate,
//!   within position, speed and acceleration limits, time-scaled when needed (UR5.md §6–8).
//! - [`export`]: URScript, ROS `JointTrajectory` (JSON/YAML) and CSV text (UR5.md §10).
//! - [`options`]: the options of `mkt ur5 path` as one serde document ([`PathOptions`]), read
//!   by the CLI and the WASM package alike.
//!
//! Units: metres, radians, seconds. Nothing here reads files or prints; exporters return
//! `String`s. The kinematics never allocates per sample (fixed-size arrays).

pub mod carry;
pub mod decimate;
pub mod export;
pub mod fk;
pub mod ik;
pub mod options;
pub mod path;
pub mod pick_place;
pub mod robot;
pub mod safety;
pub mod singularity;
pub mod task;

pub use carry::{CarryMode, CarryParams};
pub use fk::{fk, link_frames};
pub use ik::{ik, ik_branch, BranchFailure, IkSolution, IkSolutions};
pub use options::{robot_by_name, ExportFormat, PathOptions, TaskKind};
pub use path::{
    plan_path, plan_path_partial, plan_path_safe, BranchPolicy, InfeasibleInterval, InfeasibleReason, JointPath, MotionParams, PartialPath,
    PathWarning, Phase, SampleIssue, SampleProblem, WarningSpan,
};
pub use robot::{DhParams, JointLimits, Pose, Robot, HOME, JOINT_NAMES, ROBOTS, ROS_JOINT_NAMES};
pub use safety::{CarriedObject, Link, Safety, SafetyPlane, Violation, DEFAULT_LINK_MARGIN, MAX_PRESS};
pub use singularity::{proximity, SingularityKind, SingularityProximity, SingularityThresholds};
pub use task::{fit_demos_to_workspace, AddApproach, PickPlaceParams, Placement, Scale, Task, TaskParams, TaskSummary, WritingParams};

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
        /// The parameter, as the options documents and the JS API name it ([`PathOptions::FIELDS`];
        /// the CLI shows it as its flag).
        name: &'static str,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The transfer of a pick and place failed ([`pick_place::transfer_pick_place`]).
    #[error("transfer: {0}")]
    Transfer(crate::transfer::TransferError),
    /// The trajectory cannot be used (shape, NaN, time stamps).
    #[error("invalid trajectory: {reason}")]
    InvalidTrajectory {
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Some samples have no IK solution within the joint limits on the chosen branch.
    #[error("{} of {total} samples cannot be reached: {}; {hint}", samples.len(), path::describe_issues(samples))]
    Unreachable {
        /// The offending samples (sample index, time, point, reason).
        samples: Vec<SampleIssue>,
        /// Number of samples in the path.
        total: usize,
        /// How to fix it.
        hint: String,
    },
    /// Every IK branch puts a link or the tool too close to the table or a safety plane, or
    /// into a self-collision, at some samples (the safety model, [`safety`]).
    #[error("{} of {total} samples break the safety model: {}; {hint}", samples.len(), path::describe_issues(samples))]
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
    #[error("{} of {total} samples exceed the joint limits at time scale {time_scale:.2}, and {needed:.1}× slower would still be needed (the limit is {max_time_scale}×): {}; {hint}", samples.len(), path::describe_issues(samples))]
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
