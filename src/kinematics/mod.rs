//! UR5 / UR5e kinematics and joint paths (UR5.md; paper §4, the UR5 experiments).
//!
//! The files form layers; each imports only the layers above it in this list
//! (`tests/module_graph.rs` checks it):
//!
//! 1. **The robot model**, geometry with no error path:
//!    - [`robot`]: DH tables as data ([`Robot::UR5`] CB3, [`Robot::UR5E`]), joint limits, the
//!      [`Pose`] type. Frames: base = the controller's Base frame (ROS `base`), end = the flange
//!      (ROS `tool0`); a TCP is a separate flange → TCP [`Pose`].
//!    - [`fk()`]: closed-form forward kinematics; [`ik()`]: all (up to 8) closed-form inverse
//!      solutions with their branch index; [`singularity`]: shoulder, elbow and wrist proximity.
//!    - [`safety`]: the safety model the planner asks (table, safety planes, link and tool
//!      capsules, self-collision, the carried object).
//! 2. **What a sample is and what can be wrong at it:** [`phase`] ([`Phase`]: approach, task,
//!    retreat, grasp, release) and [`sample_issue`] ([`SampleIssue`], built from the model's
//!    verdicts).
//! 3. **The error** ([`KinematicsError`], `error.rs`), which carries the rejected samples, and
//!    `checks.rs`, the checks of the model's parameters that return it ([`Pose::from_row_major_3x4`],
//!    [`Safety::validate`], …).
//! 4. **The planning pipeline:**
//!    - [`workspace`]: the comfortable box demonstrations and paths are moved into, and the
//!      wider one a transferred pick-and-place arc is checked against;
//!    - [`carry`]: the carry of a pick and place (lift-off, the demonstrated path mapped onto
//!      the pick and the place, the object clear of both surfaces, set-down);
//!    - [`task`]: a Cartesian trajectory (2D letter or 3D pick-and-place path) mapped onto the
//!      robot with approach, retreat and dwell segments (UR5.md §9);
//!    - [`path`]: [`plan_path`] turns it into one continuous joint path sampled at the control
//!      rate, within position, speed and acceleration limits, time-scaled when needed (UR5.md
//!      §6–8);
//!    - [`decimate`] and [`export`]: URScript (the servoj stream or checked `movel` targets),
//!      ROS `JointTrajectory` (JSON/YAML) and CSV text (UR5.md §10).
//! 5. **The options and the pick-and-place pipeline:** [`options`], the options of `mkt ur5
//!    path` as one serde document ([`PathOptions`]), read by the CLI and the WASM package alike;
//!    [`pick_place`], the scene's transfer (`crate::transfer`) from a pick to a place, then the
//!    path with those options.
//!
//! Units: metres, radians, seconds. Nothing here reads files or prints; exporters return
//! `String`s. The kinematics never allocates per sample (fixed-size arrays).
//!
//! This file only names the parts; each part imports the others directly (`super::robot::Robot`),
//! never through here.

pub mod carry;
mod checks;
pub mod decimate;
mod error;
pub mod export;
pub mod fk;
pub mod ik;
pub mod options;
pub mod path;
pub mod phase;
pub mod pick_place;
pub mod robot;
pub mod safety;
pub mod sample_issue;
pub mod singularity;
pub mod task;
pub mod workspace;

pub use carry::{CarryMode, CarryParams};
pub use error::KinematicsError;
pub use fk::{fk, link_frames};
pub use ik::{ik, ik_branch, BranchFailure, IkSolution, IkSolutions};
pub use options::{robot_by_name, ExportFormat, PathOptions, TaskKind};
pub use path::{
    plan_path, plan_path_partial, plan_path_safe, BranchPolicy, InfeasibleInterval, InfeasibleReason, JointPath, MotionParams, PartialPath,
    PathWarning, WarningSpan,
};
pub use phase::Phase;
pub use robot::{DhParams, JointLimits, Pose, Robot, HOME, JOINT_NAMES, ROBOTS, ROS_JOINT_NAMES};
pub use safety::{CarriedObject, Link, Safety, SafetyPlane, Violation, DEFAULT_LINK_MARGIN, MAX_PRESS};
pub use sample_issue::{SampleIssue, SampleProblem};
pub use singularity::{proximity, SingularityKind, SingularityProximity, SingularityThresholds};
pub use task::{AddApproach, PickPlaceParams, Placement, Scale, Task, TaskParams, TaskSummary, WritingParams};
pub use workspace::fit_demos_to_workspace;
