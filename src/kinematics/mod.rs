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
//!
//! This file only names the parts; each part imports the others directly (`super::robot::Robot`),
//! never through here, and the error type is in `error.rs`.

pub mod carry;
pub mod decimate;
mod error;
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
pub use error::KinematicsError;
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
