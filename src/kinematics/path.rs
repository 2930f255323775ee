//! Joint paths: one IK solution per sample, continuous, within limits, time-scaled
//! (UR5.md §6–8).
//!
//! For each sample k (TCP pose T_k, flange pose T_k · T_tcp⁻¹) the IK gives up to 8 solutions
//! (q6 of the previous sample is passed as the free q6 at a wrist singularity). Each joint is
//! lifted to the 2π-equivalent nearest the previous sample and shifted by ±2π into the joint
//! limits (solutions still outside are discarded). The branch is chosen at the first sample
//! (the user's `branch`, or the solution nearest the seed) and locked by default. The choice is
//!
//! ```text
//! s* = argmin_s max_j |s_j − prev_j| / v_max,j        (ties: smaller Σ_j (s_j − prev_j)²)
//! ```
//!
//! Then velocities (central differences) and accelerations (second differences) are checked
//! against the planning limits v_plan = speed_fraction · v_max and a_max. When exceeded, the
//! whole plan is slowed uniformly by
//!
//! ```text
//! k = max(1, max_j |q̇_j| / v_plan,j, √(max_j |q̈_j| / a_max))
//! ```
//!
//! resampled at the same dt and checked again (UR5.md §8). Only the motion is slowed: the
//! gripper holds (grasp, release) keep their duration in seconds.
//!
//! Safety (docs/safety.md, [`super::safety`]): every solution must keep the links and the tool
//! clear of the table and the safety planes, without self-collision; without a requested
//! branch, each first-sample branch is tried in the order of the choice rule until one is
//! reachable, safe and within the limits at every sample. A jump (a branch or wrist flip) does
//! not shrink with k, so it ends in [`KinematicsError::OverLimit`] naming the sample times:
//! there is never a silent jump. Unreachable samples end in [`KinematicsError::Unreachable`].

use nalgebra::Vector3;

use super::error::KinematicsError;
use super::ik::{ik, ik_branch, BranchFailure};
use super::phase::Phase;
use super::robot::{Pose, Robot, HOME};
use super::safety::Safety;
use super::sample_issue::{SampleIssue, SampleProblem};
use super::singularity::{proximity, SingularityKind, SingularityThresholds};
use super::task::{build_plan, check_trajectory, CartesianPlan, Task, TaskParams, TaskSummary};

/// Whether the IK branch may change along the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchPolicy {
    /// Keep the first sample's branch (the default; a configuration change mid-stroke is an error).
    Locked,
    /// Any branch, if the speed check passes (for exploration).
    Free,
}

/// Motion and limit parameters of [`plan_path`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionParams {
    /// Sample rate in Hz; `None` = the controller's (125 Hz CB3, 500 Hz e-Series). It may not
    /// exceed the controller's rate.
    pub rate_hz: Option<f64>,
    /// Fraction of the hard joint speed limit to plan with (0 < f ≤ 1); default 0.5 (π/2 rad/s).
    pub speed_fraction: f64,
    /// Planning joint acceleration limit (rad/s²); default 1.4. Above 1.4 a warning, above 5
    /// an error unless `force`.
    pub a_max: f64,
    /// Allow `a_max` above 5 rad/s².
    pub force: bool,
    /// Branch of the first sample (0..8); `None` = the one nearest `seed`.
    pub branch: Option<u8>,
    /// Branch policy; default locked.
    pub branch_policy: BranchPolicy,
    /// Joint vector the first sample is chosen near (rad); default the tool-down home.
    pub seed: [f64; 6],
    /// Largest slow-down of a move allowed before giving up (default 20).
    pub max_time_scale: f64,
}

impl Default for MotionParams {
    fn default() -> Self {
        Self {
            rate_hz: None,
            speed_fraction: 0.5,
            a_max: DEFAULT_ACCELERATION,
            force: false,
            branch: None,
            branch_policy: BranchPolicy::Locked,
            seed: HOME,
            max_time_scale: 20.0,
        }
    }
}

/// Most samples a path may have (2.2 h at 125 Hz, 33 min at 500 Hz): a longer one is refused
/// before anything is allocated.
pub const MAX_PATH_SAMPLES: usize = 1_000_000;

/// Planning acceleration (rad/s²), the URScript `movej` default (UR5.md §7).
pub const DEFAULT_ACCELERATION: f64 = 1.4;
/// Acceleration above which a path is rejected unless forced (rad/s², UR ROS 2 MoveIt default).
pub const HARD_ACCELERATION: f64 = 5.0;

/// A warning about a path: a stretch of it ([`WarningSpan`]) or the whole plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWarning {
    /// The stretch of the path it concerns; `None` for a warning about the whole plan (the
    /// task mapping's, a planning acceleration above the default).
    pub span: Option<WarningSpan>,
    /// The singularity, when the warning is about one.
    pub singularity: Option<SingularityKind>,
    /// What and why.
    pub message: String,
}

/// The stretch of a path a [`PathWarning`] concerns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarningSpan {
    /// First time (s).
    pub t_start: f64,
    /// Last time (s).
    pub t_end: f64,
    /// Number of samples concerned.
    pub samples: usize,
}

/// A planned joint path, uniformly sampled.
///
/// Shapes: every per-sample vector has `len()` entries; joint vectors are in the order of
/// [`super::robot::ROS_JOINT_NAMES`], radians (rad/s, rad/s²). `t[0] = 0` and `t[i] = i · dt` seconds.
/// Sample 0 is the first pose of the plan (the hover or above-pick point), which the robot must
/// reach by a separate joint move first; the path starts and ends at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath {
    /// The robot.
    pub robot: Robot,
    /// Sample period (s).
    pub dt: f64,
    /// Times from the start (s).
    pub t: Vec<f64>,
    /// Joint angles (rad).
    pub q: Vec<[f64; 6]>,
    /// Joint velocities (rad/s), central differences.
    pub qd: Vec<[f64; 6]>,
    /// Joint accelerations (rad/s²), second differences.
    pub qdd: Vec<[f64; 6]>,
    /// TCP positions in the base frame (m).
    pub tcp_position: Vec<[f64; 3]>,
    /// The trajectory's own time at each sample of the task phase.
    pub source_t: Vec<Option<f64>>,
    /// Phase of each sample.
    pub phase: Vec<Phase>,
    /// IK branch of each sample.
    pub branch: Vec<u8>,
    /// The object the gripper carries (pick and place; `None` for writing).
    pub object: Option<super::safety::CarriedObject>,
    /// Whether the gripper holds [`Self::object`] at each sample (from the grasp to the
    /// release): the safety model checks the object there, as the planner did.
    pub carrying: Vec<bool>,
    /// TCP orientation in the base frame at yaw 0 (see `tcp_yaw`).
    pub tcp_rotation: nalgebra::Matrix3<f64>,
    /// The gripper's yaw about the vertical at each sample (rad): the TCP orientation there is
    /// `Rz(tcp_yaw[i])` · tcp_rotation (pick and place: from the pick yaw to the place yaw along
    /// the carry; 0 elsewhere).
    pub tcp_yaw: Vec<f64>,
    /// Flange → TCP transform.
    pub tcp: Pose,
    /// The largest slow-down of a move of the nominal plan (≥ 1): each move (a stroke, an
    /// approach, a transfer) is slowed by its own factor, only as much as its joint limits need.
    pub time_scale: f64,
    /// Planning speed limit per joint (rad/s).
    pub velocity_limit: [f64; 6],
    /// Planning acceleration limit (rad/s²).
    pub acceleration_limit: f64,
    /// Largest |q̇_j| per joint (rad/s).
    pub peak_velocity: [f64; 6],
    /// Largest |q̈_j| per joint (rad/s²).
    pub peak_acceleration: [f64; 6],
    /// Warnings (singularity proximity, time scaling, acceleration setting, task fit).
    pub warnings: Vec<PathWarning>,
    /// What the task mapping did.
    pub task: TaskSummary,
}

impl JointPath {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True for an empty path (never returned by [`plan_path`]).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// The object held at sample `i`, if any (what the safety model checks with the arm there).
    pub fn held(&self, i: usize) -> Option<&super::safety::CarriedObject> {
        self.object.as_ref().filter(|_| self.carrying.get(i).copied().unwrap_or(false))
    }

    /// The TCP pose of sample `i` in the base frame.
    pub fn tcp_pose(&self, i: usize) -> Pose {
        let yaw = self.tcp_yaw.get(i).copied().unwrap_or(0.0);
        Pose { rotation: super::robot::rot_z(yaw) * self.tcp_rotation, translation: Vector3::from(self.tcp_position[i]) }
    }

    /// The IK branch of the first sample.
    pub fn first_branch(&self) -> u8 {
        self.branch[0]
    }
}

/// Plans a joint path for `task` on `robot` from a trajectory.
///
/// - `times`: n ≥ 2 strictly increasing times, in the trajectory's own units (sample index,
///   seconds: only their spacing matters; the duration comes from the task's speed or duration).
/// - `positions`: row-major n × D, D = 2 for writing (letter units), 3 for pick-and-place (m).
///
/// # Errors
/// [`KinematicsError::InvalidParam`] / [`KinematicsError::InvalidTrajectory`] for bad input;
/// [`KinematicsError::Unreachable`] when samples have no solution on the branch within the joint
/// limits; [`KinematicsError::OverLimit`] when speed or acceleration stay over the limits after
/// slowing down by `motion.max_time_scale`. Both list the offending sample times.
pub fn plan_path(
    robot: &Robot,
    task: &TaskParams,
    motion: &MotionParams,
    times: &[f64],
    positions: &[f64],
) -> Result<JointPath, KinematicsError> {
    plan_path_safe(robot, task, motion, &Safety::default(), times, positions)
}

/// [`plan_path`] under the safety model `safety` ([`super::safety`]): the table, the extra
/// safety planes, link clearance and the coarse self-collision check.
///
/// Branch choice: without a requested `branch`, the first sample's solutions are tried in the
/// order of the choice rule above (nearest the seed first), each locked for the whole path and
/// time-scaled, and the first one that is reachable, safe at every sample and within the limits
/// is kept. When none is, the error is the first branch's that is only too fast
/// ([`KinematicsError::OverLimit`]), else the first that only breaks the safety model
/// ([`KinematicsError::Unsafe`], naming the times, the link and its clearance), else the
/// preferred branch's ([`KinematicsError::Unreachable`]).
///
/// # Errors
/// As [`plan_path`], plus [`KinematicsError::Unsafe`] and [`KinematicsError::InvalidParam`] for
/// bad safety settings.
pub fn plan_path_safe(
    robot: &Robot,
    task: &TaskParams,
    motion: &MotionParams,
    safety: &Safety,
    times: &[f64],
    positions: &[f64],
) -> Result<JointPath, KinematicsError> {
    let dt = validate_motion(robot, motion)?;
    task.validate()?;
    safety.validate()?;
    check_trajectory(times, positions, task.task.dim(), task.task.name())?;
    let plan = build_plan(task, times, positions)?;
    let v_plan = robot.limits.velocity.map(|v| v * motion.speed_fraction);
    let warnings = plan_warnings(motion, &plan);
    if motion.branch.is_some() {
        return time_scaled(robot, task, motion, safety, &plan, dt, &v_plan, warnings);
    }
    // Each first-sample branch in turn, locked (or free after it): the first that is
    // reachable, safe and within the limits wins. Otherwise the most telling failure: a branch
    // that is only too fast, else one that is only unsafe, else the preferred branch's.
    let rank = |e: &KinematicsError| match e {
        KinematicsError::OverLimit { .. } => 3,
        KinematicsError::Unsafe { .. } => 2,
        _ => 1,
    };
    let mut best: Option<KinematicsError> = None;
    for b in branch_order(robot, task, motion, &plan) {
        let m = MotionParams { branch: Some(b), ..*motion };
        match time_scaled(robot, task, &m, safety, &plan, dt, &v_plan, warnings.clone()) {
            Ok(path) => return Ok(path),
            Err(e @ (KinematicsError::Unreachable { .. } | KinematicsError::Unsafe { .. } | KinematicsError::OverLimit { .. })) => {
                if best.as_ref().is_none_or(|old| rank(&e) > rank(old)) {
                    best = Some(e);
                }
            }
            Err(e) => return Err(e),
        }
    }
    Err(best.expect("branch_order returns at least one branch"))
}

/// Plans on the branch fixed in `motion`, slowing down each move that breaks a limit until
/// every sample is within them.
///
/// Every move of a plan starts and ends at rest (minimum-jerk lines, strokes with smoothstep
/// ramps), so each can be slowed by its own factor f_s ≥ 1 without a jump at the junctions:
/// a move whose samples need `need_s` > 1 (the largest ratio of joint speed to its limit, or
/// the square root of acceleration to its limit) gets f_s ← f_s · need_s · 1.02, the others
/// keep theirs. So a too-short `duration` slows the stroke or transfer move it times, not the
/// approach and retreat moves, which keep their own speed. Holds (the gripper dwell) keep
/// their seconds.
#[allow(clippy::too_many_arguments)]
fn time_scaled(
    robot: &Robot,
    task: &TaskParams,
    motion: &MotionParams,
    safety: &Safety,
    plan: &CartesianPlan,
    dt: f64,
    v_plan: &[f64; 6],
    mut warnings: Vec<PathWarning>,
) -> Result<JointPath, KinematicsError> {
    let v_plan = *v_plan;
    let mut factors = vec![1.0_f64; plan.segments.len()];
    let mut attempt = 0;
    loop {
        let timing = Timing::new(plan, &factors, dt, task)?;
        let (mut path, segment_of, issues) = sample_and_solve(robot, task, motion, safety, plan, dt, &timing);
        if !issues.is_empty() {
            return Err(unreachable(task, path.len(), issues));
        }
        differentiate(&mut path);
        let slowest = timing.largest_factor();
        let (need, issues) = limit_check(&path, &v_plan, motion.a_max);
        if need <= 1.0 + 1e-9 {
            if slowest > 1.001 {
                warnings.push(PathWarning {
                    span: Some(WarningSpan { t_start: 0.0, t_end: path.duration(), samples: path.len() }),
                    singularity: None,
                    message: format!(
                        "time scaled by up to {slowest:.3} to keep joint speed ≤ {:.3} rad/s and acceleration ≤ {} rad/s²; duration {:.3} s",
                        v_plan.iter().cloned().fold(f64::INFINITY, f64::min),
                        motion.a_max,
                        path.duration()
                    ),
                });
            }
            warnings.extend(singularity_warnings(robot, &path));
            path.warnings = warnings;
            path.time_scale = slowest;
            path.velocity_limit = v_plan;
            path.acceleration_limit = motion.a_max;
            return Ok(path);
        }
        attempt += 1;
        // Each move's own need: the worst sample within it.
        let mut need_of = vec![0.0_f64; factors.len()];
        for (i, &s) in segment_of.iter().enumerate() {
            need_of[s] = need_of[s].max(sample_need(&path, i, &v_plan, motion.a_max));
        }
        let next: Vec<f64> = timing
            .asked
            .iter()
            .zip(&need_of)
            .zip(&plan.segments)
            .map(|((&f, &n), segment)| if segment.scales() && n > 1.0 + 1e-9 { f * n * 1.02 } else { f })
            .collect();
        let next_largest = next.iter().cloned().fold(1.0, f64::max);
        if next_largest > motion.max_time_scale || attempt > 6 {
            return Err(KinematicsError::OverLimit {
                total: path.len(),
                time_scale: slowest,
                needed: need,
                max_time_scale: motion.max_time_scale,
                samples: issues,
                hint: "either a joint jumps there (a jump in the trajectory itself, or a flip near a singularity, which slowing down cannot fix: smooth the trajectory, move the task away from the singular region, or choose another `branch`) or the path is only fast (give a longer `duration`, a lower `speed` or a larger `maxTimeScale`)".into(),
            });
        }
        factors = next;
    }
}

/// Sample `i`'s need for slowing down: the largest ratio of a joint's speed to its limit, or
/// the square root of its acceleration to the limit ([`limit_check`]'s measure).
fn sample_need(path: &JointPath, i: usize, v_plan: &[f64; 6], a_max: f64) -> f64 {
    (0..6).map(|j| limit_ratios(path, i, j, v_plan, a_max)).fold(0.0f64, |need, (_, rv, ra)| need.max(rv).max(ra))
}

/// Joint `j` at sample `i`: its speed (the larger of the derivative and the step from the
/// previous sample), the speed over its limit, and √(acceleration over its limit).
fn limit_ratios(path: &JointPath, i: usize, j: usize, v_plan: &[f64; 6], a_max: f64) -> (f64, f64, f64) {
    let step = if i > 0 { (path.q[i][j] - path.q[i - 1][j]).abs() / path.dt } else { 0.0 };
    let v = path.qd[i][j].abs().max(step);
    (v, v / v_plan[j], (path.qdd[i][j].abs() / a_max).sqrt())
}

/// The timing of a plan on a uniform grid of period dt. Every segment lasts a whole number of
/// samples, so that each starts exactly on a sample (its first sample is its first point: the
/// pen-down point, the grasp): a move slowed by its factor f_s lasts ⌈d_s f_s / dt⌉ samples
/// (its factor grows to fit), a hold ⌈d_s / dt⌉ (at least its seconds).
struct Timing {
    /// The slow-down asked of each segment (≥ 1; holds 1): what the limits need.
    asked: Vec<f64>,
    /// The factor each segment gets (≥ `asked`: it lasts whole samples; holds exactly 1).
    factors: Vec<f64>,
    /// Index of the first sample of each segment.
    starts: Vec<usize>,
    /// Number of sample steps (samples − 1).
    steps: usize,
}

impl Timing {
    /// The timing for `factors` (one per segment of `plan`).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] (`duration`, `speed` or `dwell`) for a path over
    /// [`MAX_PATH_SAMPLES`] samples.
    fn new(plan: &CartesianPlan, factors: &[f64], dt: f64, task: &TaskParams) -> Result<Self, KinematicsError> {
        let moving: f64 = plan.segments.iter().zip(factors).filter(|(s, _)| s.scales()).map(|(s, f)| s.duration * f).sum();
        let held: f64 = plan.segments.iter().filter(|s| !s.scales()).map(|s| s.duration).sum();
        let wanted = (moving + held) / dt + plan.segments.len() as f64;
        if wanted.is_nan() || wanted > MAX_PATH_SAMPLES as f64 {
            // The option that set the moves' time: `duration` when given, otherwise `speed`;
            // or the gripper dwell when the holds alone are too long.
            let given_duration = match &task.task {
                Task::Writing(w) => w.duration.is_some(),
                Task::PickPlace(p) => p.duration.is_some(),
            };
            let (name, fix) = if held / dt > MAX_PATH_SAMPLES as f64 / 2.0 {
                ("dwell", "give a shorter `dwell`")
            } else if given_duration {
                ("duration", "give a shorter `duration`")
            } else {
                ("speed", "give a higher `speed`")
            };
            return Err(KinematicsError::InvalidParam {
                name,
                reason: format!(
                    "the path would last {:.0} s, {wanted:.0} samples at {:.0} Hz, over the limit of {MAX_PATH_SAMPLES} samples; {fix}",
                    moving + held,
                    1.0 / dt
                ),
            });
        }
        let (mut starts, mut out) = (Vec::with_capacity(factors.len()), Vec::with_capacity(factors.len()));
        let mut at = 0usize;
        for (s, &f) in plan.segments.iter().zip(factors) {
            let real = if s.scales() { s.duration * f } else { s.duration };
            let samples = (real / dt - 1e-9).ceil().max(0.0) as usize;
            starts.push(at);
            at += samples;
            out.push(if s.scales() && s.duration > 0.0 { (samples as f64 * dt / s.duration).max(f) } else { 1.0 });
        }
        Ok(Self { asked: factors.to_vec(), factors: out, starts, steps: at.max(1) })
    }

    /// A uniform timing: every move slowed by `scale` (the partial planner's).
    fn uniform(plan: &CartesianPlan, scale: f64, dt: f64, task: &TaskParams) -> Result<Self, KinematicsError> {
        let factors: Vec<f64> = plan.segments.iter().map(|s| if s.scales() { scale } else { 1.0 }).collect();
        Self::new(plan, &factors, dt, task)
    }

    /// The largest slow-down asked of a move (1 without moves; the rounding to whole samples
    /// is not counted).
    fn largest_factor(&self) -> f64 {
        self.asked.iter().cloned().fold(1.0, f64::max)
    }
}

/// Checks the motion parameters; returns the sample period.
fn validate_motion(robot: &Robot, m: &MotionParams) -> Result<f64, KinematicsError> {
    let bad = |name, reason: String| Err(KinematicsError::InvalidParam { name, reason });
    let rate = m.rate_hz.unwrap_or(robot.rate_hz());
    if !(rate.is_finite() && rate >= 1.0 && rate <= robot.rate_hz() * (1.0 + 1e-9)) {
        return bad("rate", format!("{rate} Hz; use 1 to {} Hz (the {} controller rate)", robot.rate_hz(), robot.label));
    }
    if !(m.speed_fraction.is_finite() && m.speed_fraction > 0.0 && m.speed_fraction <= 1.0) {
        return bad(
            "vmaxScale",
            format!("{}; use a fraction in (0, 1] of the {} rad/s joint speed limit", m.speed_fraction, robot.limits.velocity[0]),
        );
    }
    if !(m.a_max.is_finite() && m.a_max > 0.0) {
        return bad("amax", format!("{} rad/s² must be positive", m.a_max));
    }
    if m.a_max > HARD_ACCELERATION && !m.force {
        return bad("amax", format!("{} rad/s² is above {HARD_ACCELERATION} rad/s² (no UR acceleration limit is published; 5 is the UR ROS 2 default); set `force` to allow it", m.a_max));
    }
    if let Some(b) = m.branch {
        if b >= 8 {
            return bad("branch", format!("{b}; branches are 0..7"));
        }
    }
    if m.seed.iter().any(|x| !x.is_finite()) {
        return bad("seed", "every joint value must be a finite number".into());
    }
    if !(m.max_time_scale.is_finite() && m.max_time_scale >= 1.0) {
        return bad("maxTimeScale", format!("{} must be ≥ 1", m.max_time_scale));
    }
    Ok(1.0 / rate)
}

/// Lifts joint values of `s` to the 2π-equivalents nearest `prev`, within the limits; the
/// first joint outside them otherwise.
pub(crate) fn lift(s: &[f64; 6], prev: &[f64; 6], robot: &Robot) -> Result<[f64; 6], (usize, f64)> {
    use std::f64::consts::TAU;
    let mut out = *s;
    for j in 0..6 {
        let mut v = s[j] + TAU * ((prev[j] - s[j]) / TAU).round();
        if v > robot.limits.upper[j] {
            v -= TAU;
        }
        if v < robot.limits.lower[j] {
            v += TAU;
        }
        if v < robot.limits.lower[j] || v > robot.limits.upper[j] {
            return Err((j, v));
        }
        out[j] = v;
    }
    Ok(out)
}

/// Solves every sample; returns the path (failed samples hold the previous joint vector) and
/// the failed samples.
#[allow(clippy::too_many_arguments)]
fn sample_and_solve(
    robot: &Robot,
    task: &TaskParams,
    motion: &MotionParams,
    safety: &Safety,
    plan: &CartesianPlan,
    dt: f64,
    timing: &Timing,
) -> (JointPath, Vec<usize>, Vec<SampleIssue>) {
    let n = timing.steps + 1;
    let tcp_inv = task.tcp.inverse();
    let object = match &task.task {
        Task::PickPlace(p) => Some(p.carry.object),
        Task::Writing(_) => None,
    };
    let weights = robot.limits.velocity.map(|v| 1.0 / v);
    let mut path = JointPath {
        robot: *robot,
        dt,
        t: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        qd: Vec::new(),
        qdd: Vec::new(),
        tcp_position: Vec::with_capacity(n),
        source_t: Vec::with_capacity(n),
        phase: Vec::with_capacity(n),
        branch: Vec::with_capacity(n),
        object,
        carrying: Vec::with_capacity(n),
        tcp_rotation: plan.rotation,
        tcp_yaw: Vec::with_capacity(n),
        tcp: task.tcp,
        time_scale: timing.largest_factor(),
        velocity_limit: [0.0; 6],
        acceleration_limit: 0.0,
        peak_velocity: [0.0; 6],
        peak_acceleration: [0.0; 6],
        warnings: Vec::new(),
        task: plan.summary.clone(),
    };
    let mut issues = Vec::new();
    let mut prev = motion.seed;
    let mut locked: Option<u8> = None;
    let mut segment_of = Vec::with_capacity(n);
    let mut seg = 0usize;
    for i in 0..n {
        let t = i as f64 * dt;
        // This sample's segment (a sample on a boundary starts the next one; the last sample
        // ends the last one), and its local time there: the real time since the segment's
        // first sample, over the segment's factor.
        while seg + 1 < plan.segments.len() && i >= timing.starts[seg + 1] && i < timing.steps {
            seg += 1;
        }
        let segment = &plan.segments[seg];
        let local = (i - timing.starts[seg]) as f64 * dt / timing.factors[seg];
        let (tip, source_t, yaw) = segment.at(local.min(segment.duration));
        segment_of.push(seg);
        let rotation = super::robot::rot_z(yaw) * plan.rotation;
        let flange = Pose { rotation: rotation * tcp_inv.rotation, translation: tip + rotation * tcp_inv.translation };
        let held = object.as_ref().filter(|_| segment.carrying);
        let wanted = if i == 0 { motion.branch } else { locked.filter(|_| motion.branch_policy == BranchPolicy::Locked) };
        // With one wanted branch (locked, or the user's at the first sample) only its closed
        // form is solved; all eight only when the choice needs them or a failure is explained.
        let fast = wanted.and_then(|b| ik_branch(&robot.dh, &flange, b, prev[5]).ok().map(|q| (b, q)));
        let sols = if fast.is_some() { None } else { Some(ik(&robot.dh, &flange, prev[5])) };
        let candidates = fast.into_iter().chain(sols.iter().flat_map(|s| s.iter().map(|s| (s.branch, s.q))));
        let mut best: Option<(f64, f64, u8, [f64; 6])> = None;
        let mut limit_hit = None;
        let mut clearance_hit = None;
        for (branch, q) in candidates {
            if wanted.is_some_and(|b| b != branch) {
                continue;
            }
            match lift(&q, &prev, robot) {
                Ok(q) if safety_violation(safety, robot, &q, &task.tcp, held, &mut clearance_hit) => {}
                Ok(q) => {
                    let (mut worst, mut sum) = (0.0f64, 0.0);
                    for j in 0..6 {
                        let d = q[j] - prev[j];
                        worst = worst.max(d.abs() * weights[j]);
                        sum += d * d;
                    }
                    if best.is_none_or(|(w, ss, _, _)| worst < w - 1e-12 || (worst <= w + 1e-12 && sum < ss)) {
                        best = Some((worst, sum, branch, q));
                    }
                }
                Err((joint, value)) => limit_hit = Some(SampleProblem::JointLimit { joint, value }),
            }
        }
        let chosen = match best {
            Some((_, _, b, q)) => Some((b, q)),
            None => {
                // No candidate: the fast path found none, so `sols` holds the full solve.
                let sols = sols.unwrap_or_else(|| ik(&robot.dh, &flange, prev[5]));
                let problem = match (wanted, clearance_hit.or(limit_hit)) {
                    (_, Some(p)) => p,
                    (Some(b), None) if !sols.is_empty() => {
                        SampleProblem::BranchUnreachable { branch: b, reason: sols.branch(b).err().unwrap_or(BranchFailure::OutOfReach) }
                    }
                    _ => SampleProblem::Unreachable(sols.branch(wanted.unwrap_or(0)).err().unwrap_or(BranchFailure::OutOfReach)),
                };
                issues.push(SampleIssue { index: i, t, source_t, phase: segment.phase, point: tip.into(), problem, near: Vec::new() });
                None
            }
        };
        let (b, q) = chosen.unwrap_or((locked.unwrap_or(0), prev));
        if i == 0 || locked.is_none() && chosen.is_some() {
            locked = chosen.map(|(b, _)| b);
        }
        prev = q;
        path.t.push(t);
        path.q.push(q);
        path.tcp_position.push(tip.into());
        path.tcp_yaw.push(yaw);
        path.source_t.push(source_t);
        path.phase.push(segment.phase);
        path.branch.push(b);
        path.carrying.push(held.is_some());
    }
    (path, segment_of, issues)
}

/// True (and the problem recorded) when `q` breaks the safety model.
fn safety_violation(
    safety: &Safety,
    robot: &Robot,
    q: &[f64; 6],
    tcp: &Pose,
    object: Option<&super::safety::CarriedObject>,
    hit: &mut Option<SampleProblem>,
) -> bool {
    match safety.check_carrying(robot, q, tcp, object) {
        Some(v) => {
            *hit = Some(SampleProblem::Clearance(v));
            true
        }
        None => false,
    }
}

/// The warnings about the whole plan ([`PathWarning::span`] `None`): a planning acceleration
/// above the default, and the task mapping's (`out_of_workspace`, a raised carry, …).
fn plan_warnings(motion: &MotionParams, plan: &CartesianPlan) -> Vec<PathWarning> {
    let mut warnings = Vec::new();
    if motion.a_max > DEFAULT_ACCELERATION {
        warnings.push(PathWarning {
            span: None,
            singularity: None,
            message: format!("planning acceleration {} rad/s² is above the {DEFAULT_ACCELERATION} rad/s² default", motion.a_max),
        });
    }
    for message in &plan.summary.warnings {
        warnings.push(PathWarning { span: None, singularity: None, message: message.clone() });
    }
    warnings
}

/// The error for failed samples of `task`: [`KinematicsError::Unsafe`] when every one fails
/// only the safety model, else [`KinematicsError::Unreachable`], with a fix in the task's terms.
fn unreachable(task: &TaskParams, total: usize, samples: Vec<SampleIssue>) -> KinematicsError {
    if samples.iter().all(|s| matches!(s.problem, SampleProblem::Clearance(_))) {
        let hint = match task.task {
            Task::Writing(_) => "no IK branch keeps every link above the table and the safety planes with the clearance there: raise the task (a higher plane or task pose), move it closer to the comfortable region (0.30–0.65 m from the base axis), or change the tool yaw",
            Task::PickPlace(_) => "no IK branch keeps every link and the carried object above the table and the safety planes with the clearance there: move the pick or the place away from the plane named, give a smaller object (`objectHeight`, `objectSize`), or change the gripper yaw (`pickYaw`, `placeYaw`, `toolYaw`)",
        };
        KinematicsError::Unsafe { total, samples, hint: hint.into() }
    } else {
        let hint = match task.task {
            Task::Writing(_) => "move the writing plane or the task closer to the comfortable region (0.30–0.65 m from the base axis, 0–0.30 m high), shrink it, or try another `branch`".into(),
            Task::PickPlace(_) => pick_place_hint(&samples),
        };
        KinematicsError::Unreachable { total, samples, hint }
    }
}

/// The fix for unreachable samples of a pick and place, from their real cause: the TCP's
/// horizontal distance from the base axis and its height where they fail.
fn pick_place_hint(samples: &[SampleIssue]) -> String {
    let radius = |s: &SampleIssue| s.point[0].hypot(s.point[1]);
    let cause = |s: &SampleIssue| match s.problem {
        SampleProblem::Unreachable(r) | SampleProblem::BranchUnreachable { reason: r, .. } => Some(r),
        _ => None,
    };
    let near: Vec<&SampleIssue> = samples.iter().filter(|s| cause(s) == Some(BranchFailure::ShoulderCylinder)).collect();
    let far: Vec<&SampleIssue> = samples.iter().filter(|s| cause(s) == Some(BranchFailure::OutOfReach)).collect();
    let fold = |v: &[&SampleIssue], f: fn(f64, f64) -> f64, init: f64| v.iter().map(|s| radius(s)).fold(init, f);
    if !near.is_empty() {
        format!(
            "the TCP passes {:.3} m from the base axis there (the carry is routed around the base only as far as {} m and as the pick and the place allow), so the wrist centre enters the shoulder cylinder: put the pick or the place farther from the base axis (at least 0.30 m), or split the move into two pick-and-places that do not cross behind the base",
            fold(&near, f64::min, f64::INFINITY),
            super::carry::ROUTE_RADIUS
        )
    } else if !far.is_empty() {
        let high = far.iter().map(|s| s.point[2]).fold(f64::NEG_INFINITY, f64::max);
        format!(
            "the TCP is {:.3} m from the base axis and up to {high:.3} m high there, beyond the arm's reach with the tool pointing down: move the pick or the place closer to the base axis (0.30–0.65 m), lower the carry (`liftHeight`, `carryClearance`), or bound its sideways excursion (`maxLateral`)",
            fold(&far, f64::max, 0.0)
        )
    } else {
        "a joint leaves its limits there: change the gripper yaw (`pickYaw`, `placeYaw`, `toolYaw`), or try another `branch`".into()
    }
}

/// The first-sample branches in the order of the choice rule (nearest the seed first), or the
/// requested one.
fn branch_order(robot: &Robot, task: &TaskParams, motion: &MotionParams, plan: &CartesianPlan) -> Vec<u8> {
    if let Some(b) = motion.branch {
        return vec![b];
    }
    let tcp_inv = task.tcp.inverse();
    let (tip, _, yaw) = plan.segments[0].at(0.0);
    let rotation = super::robot::rot_z(yaw) * plan.rotation;
    let flange = Pose { rotation: rotation * tcp_inv.rotation, translation: tip + rotation * tcp_inv.translation };
    let weights = robot.limits.velocity.map(|v| 1.0 / v);
    let mut scored: Vec<(f64, f64, u8)> = ik(&robot.dh, &flange, motion.seed[5])
        .iter()
        .filter_map(|s| {
            let q = lift(&s.q, &motion.seed, robot).ok()?;
            let (mut worst, mut sum) = (0.0f64, 0.0);
            for j in 0..6 {
                let d = q[j] - motion.seed[j];
                worst = worst.max(d.abs() * weights[j]);
                sum += d * d;
            }
            Some((worst, sum, s.branch))
        })
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut order: Vec<u8> = scored.into_iter().map(|(_, _, b)| b).collect();
    if order.is_empty() {
        // Nothing at the first sample: let the solve report why.
        order.push(0);
    }
    order
}

/// Central-difference velocities and second-difference accelerations (the path starts and
/// ends at rest, so one-sided values at the ends).
fn differentiate(path: &mut JointPath) {
    let (n, dt) = (path.q.len(), path.dt);
    path.qd = vec![[0.0; 6]; n];
    path.qdd = vec![[0.0; 6]; n];
    if n < 3 {
        return;
    }
    for i in 1..n - 1 {
        for j in 0..6 {
            let (a, b, c) = (path.q[i - 1][j], path.q[i][j], path.q[i + 1][j]);
            path.qd[i][j] = (c - a) / (2.0 * dt);
            path.qdd[i][j] = (c - 2.0 * b + a) / (dt * dt);
        }
    }
    for j in 0..6 {
        path.qd[0][j] = (path.q[1][j] - path.q[0][j]) / dt;
        path.qd[n - 1][j] = (path.q[n - 1][j] - path.q[n - 2][j]) / dt;
        path.qdd[0][j] = path.qdd[1][j];
        path.qdd[n - 1][j] = path.qdd[n - 2][j];
    }
    for i in 0..n {
        for j in 0..6 {
            path.peak_velocity[j] = path.peak_velocity[j].max(path.qd[i][j].abs());
            path.peak_acceleration[j] = path.peak_acceleration[j].max(path.qdd[i][j].abs());
        }
    }
}

/// The slow-down needed (≤ 1 when within limits), and the samples over a limit. The speed
/// test includes the one-step differences |Δq|/dt, so a jump between two samples is caught.
#[allow(clippy::needless_range_loop)] // joint j indexes several per-joint arrays at once
fn limit_check(path: &JointPath, v_plan: &[f64; 6], a_max: f64) -> (f64, Vec<SampleIssue>) {
    let mut need = 0.0f64;
    let mut issues = Vec::new();
    for i in 0..path.len() {
        let mut worst: Option<(f64, SampleProblem)> = None;
        for j in 0..6 {
            let (v, rv, ra) = limit_ratios(path, i, j, v_plan, a_max);
            need = need.max(rv).max(ra);
            if rv > 1.0 + 1e-9 && worst.is_none_or(|(w, _)| rv > w) {
                worst = Some((rv, SampleProblem::Speed { joint: j, value: v, limit: v_plan[j] }));
            }
            if ra > 1.0 + 1e-9 && worst.is_none_or(|(w, _)| ra > w) {
                worst = Some((ra, SampleProblem::Acceleration { joint: j, value: path.qdd[i][j].abs(), limit: a_max }));
            }
        }
        if let Some((_, problem)) = worst {
            let near = proximity(&path.robot.dh, &path.q[i]).kinds(&SingularityThresholds::default()).collect();
            issues.push(SampleIssue {
                index: i,
                t: path.t[i],
                source_t: path.source_t[i],
                phase: path.phase[i],
                point: path.tcp_position[i],
                problem,
                near,
            });
        }
    }
    (need, issues)
}

/// One warning per run of consecutive samples near each kind of singularity (UR5.md §5).
fn singularity_warnings(robot: &Robot, path: &JointPath) -> Vec<PathWarning> {
    let th = SingularityThresholds::default();
    let mut out = Vec::new();
    for kind in [SingularityKind::Shoulder, SingularityKind::Elbow, SingularityKind::Wrist] {
        let mut run: Option<(usize, usize, f64)> = None;
        let flush = |run: &mut Option<(usize, usize, f64)>, out: &mut Vec<PathWarning>| {
            if let Some((a, b, worst)) = run.take() {
                let measure = match kind {
                    SingularityKind::Shoulder => {
                        format!("wrist centre {worst:.3} m outside the shoulder cylinder (warn below {} m)", th.shoulder_m)
                    }
                    SingularityKind::Elbow => format!("|sin q3| down to {worst:.3} (warn below {})", th.elbow),
                    SingularityKind::Wrist => format!("|sin q5| down to {worst:.3} (warn below {})", th.wrist),
                };
                out.push(PathWarning {
                    span: Some(WarningSpan { t_start: path.t[a], t_end: path.t[b], samples: b - a + 1 }),
                    singularity: Some(kind),
                    message: format!("near the {} singularity at t = {:.3}–{:.3} s: {measure}", kind.name(), path.t[a], path.t[b]),
                });
            }
        };
        for (i, q) in path.q.iter().enumerate() {
            let p = proximity(&robot.dh, q);
            let measure = match kind {
                SingularityKind::Shoulder => p.shoulder_margin,
                SingularityKind::Elbow => p.sin_q3.abs(),
                SingularityKind::Wrist => p.sin_q5.abs(),
            };
            if p.kinds(&th).any(|k| k == kind) {
                run = Some(match run {
                    Some((a, _, w)) => (a, i, w.min(measure)),
                    None => (i, i, measure),
                });
            } else {
                flush(&mut run, &mut out);
            }
        }
        flush(&mut run, &mut out);
    }
    out
}

/// Why part of a path is infeasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InfeasibleReason {
    /// No IK solution (out of reach, or none on the locked branch).
    Unreachable,
    /// A joint outside its position limits.
    Limit,
    /// A link or the tool too close to the table or a safety plane, or a self-collision.
    Clearance,
    /// Joint speed or acceleration over the limit even after slowing down.
    Speed,
}

impl InfeasibleReason {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Unreachable => "unreachable",
            Self::Limit => "limit",
            Self::Clearance => "clearance",
            Self::Speed => "speed",
        }
    }
}

/// A run of consecutive infeasible samples with one reason.
#[derive(Debug, Clone, PartialEq)]
pub struct InfeasibleInterval {
    /// First time (s).
    pub t_start: f64,
    /// Last time (s).
    pub t_end: f64,
    /// First and last sample index.
    pub samples: [usize; 2],
    /// The phase at its start.
    pub phase: Phase,
    /// Why.
    pub reason: InfeasibleReason,
    /// The joint (speed, limit) or the link (clearance), when one is to blame.
    pub part: Option<&'static str>,
    /// The first sample's problem, in words.
    pub message: String,
}

/// A path that may be infeasible in parts: every sample (an infeasible one holds the last
/// feasible joint vector, so the arm can be shown along the feasible part), a flag per
/// sample, and the infeasible intervals. Nothing of it is to be executed when `intervals` is
/// not empty.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialPath {
    /// The samples (velocities and accelerations from the held values).
    pub path: JointPath,
    /// True where the sample is feasible.
    pub feasible: Vec<bool>,
    /// The infeasible runs, in time order (empty: the whole path is feasible).
    pub intervals: Vec<InfeasibleInterval>,
}

fn classify(p: &SampleProblem) -> (InfeasibleReason, Option<&'static str>) {
    use super::robot::JOINT_NAMES;
    match *p {
        SampleProblem::Unreachable(_) | SampleProblem::BranchUnreachable { .. } => (InfeasibleReason::Unreachable, None),
        SampleProblem::JointLimit { joint, .. } => (InfeasibleReason::Limit, Some(JOINT_NAMES[joint])),
        SampleProblem::Speed { joint, .. } | SampleProblem::Acceleration { joint, .. } => {
            (InfeasibleReason::Speed, Some(JOINT_NAMES[joint]))
        }
        SampleProblem::Clearance(v) => (InfeasibleReason::Clearance, Some(v.link().name())),
    }
}

/// Runs of consecutive issues with the same reason and part.
pub fn infeasible_intervals(issues: &[SampleIssue]) -> Vec<InfeasibleInterval> {
    let mut out: Vec<InfeasibleInterval> = Vec::new();
    for s in issues {
        let (reason, part) = classify(&s.problem);
        match out.last_mut() {
            Some(last) if last.samples[1] + 1 == s.index && last.reason == reason && last.part == part => {
                last.samples[1] = s.index;
                last.t_end = s.t;
            }
            _ => out.push(InfeasibleInterval {
                t_start: s.t,
                t_end: s.t,
                samples: [s.index, s.index],
                phase: s.phase,
                reason,
                part,
                message: s.problem.describe(""),
            }),
        }
    }
    out
}

/// [`plan_path_safe`], but a path infeasible in parts is returned with its infeasible
/// intervals instead of an error: for unreachable, limit and clearance problems the samples of
/// the preferred first-sample branch at time scale 1; for speed problems the samples at the
/// largest time scale tried.
///
/// # Errors
/// Bad input ([`KinematicsError::InvalidParam`], [`KinematicsError::InvalidTrajectory`]).
pub fn plan_path_partial(
    robot: &Robot,
    task: &TaskParams,
    motion: &MotionParams,
    safety: &Safety,
    times: &[f64],
    positions: &[f64],
) -> Result<PartialPath, KinematicsError> {
    let scale = match plan_path_safe(robot, task, motion, safety, times, positions) {
        Ok(path) => {
            let n = path.len();
            return Ok(PartialPath { path, feasible: vec![true; n], intervals: Vec::new() });
        }
        Err(KinematicsError::OverLimit { time_scale, .. }) => time_scale,
        Err(KinematicsError::Unreachable { .. } | KinematicsError::Unsafe { .. }) => 1.0,
        Err(e) => return Err(e),
    };
    // Inputs were checked by plan_path_safe.
    let dt = validate_motion(robot, motion)?;
    let plan = build_plan(task, times, positions)?;
    let timing = Timing::uniform(&plan, scale, dt, task)?;
    let branch = motion.branch.unwrap_or_else(|| branch_order(robot, task, motion, &plan)[0]);
    let m = MotionParams { branch: Some(branch), ..*motion };
    let (mut path, _, mut issues) = sample_and_solve(robot, task, &m, safety, &plan, dt, &timing);
    differentiate(&mut path);
    if issues.is_empty() {
        issues = limit_check(&path, &robot.limits.velocity.map(|v| v * motion.speed_fraction), motion.a_max).1;
    }
    let mut feasible = vec![true; path.len()];
    for s in &issues {
        feasible[s.index] = false;
    }
    path.time_scale = timing.largest_factor();
    path.velocity_limit = robot.limits.velocity.map(|v| v * motion.speed_fraction);
    path.acceleration_limit = motion.a_max;
    // The whole plan's warnings (out_of_workspace …), as the feasible path carries them.
    path.warnings = plan_warnings(motion, &plan);
    let intervals = infeasible_intervals(&issues);
    Ok(PartialPath { path, feasible, intervals })
}
