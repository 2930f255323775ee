//! Mapping a Cartesian trajectory onto the robot (UR5.md §9).
//!
//! **Handwriting** (2D). A letter point (x, y) lands on the writing plane (origin o_W, rotation
//! R_W = [u v n], n out of the paper towards the pen) at
//!
//! ```text
//! p_tip = o_W + s (x − c_x) u + s (y − c_y) v + h n          (h = −press pen down, hover pen up)
//! R_tcp = R_W · Rx(π) · Rz(ψ)                                 (tool z = −n, pen yaw ψ)
//! ```
//!
//! where, with [`Scale::Fit`], c is the centre of the letter's bounding box and s fits the box
//! into the given height (and width); with [`Scale::Fixed`], c = 0. The sequence is: hover above
//! the first point → descend along −n → the stroke → rise along +n to hover.
//!
//! **Pick-and-place** (3D). The path is moved into the base frame by a translation and yaw
//! ([`Placement::Pose`]), unchanged ([`Placement::AsIs`]), or by [`Placement::Fit`], a
//! translation (no scaling) that puts as many points as possible into the comfortable box of
//! UR5.md §9.2: horizontal radius 0.30–0.65 m from the base axis, TCP height 0–0.30 m. The tool
//! points down: R_tcp = Rz(ψ) · Rx(π) · Rz(tool_yaw), ψ the gripper's yaw about the vertical,
//! the pick yaw up to the carry, turned to the place yaw along it by a smoothstep of its
//! progress (the shorter way), the place yaw after. Sequence (docs/pick-place.md):
//! above(pick) → pick (descent) → grasp → lift-off to pick + lift ẑ (and on up when the carry
//! was raised) → the carry ([`super::carry::plan_carry`]: the path mapped onto the lifted pick
//! and place, its object's bottom ≥ max(z_pick, z_place, 0) + clearance, routed around the
//! base) → set-down onto the place → release → above(place); every move but the carry is a
//! vertical straight line. The pick and the place are passed exactly; a pick or place given
//! more than [`END_TOLERANCE`] from the path's first or last point (after the placement) is
//! an error, and neither may be below the table z = 0.
//!
//! Straight segments follow a minimum-jerk profile u = 10 s³ − 15 s⁴ + 6 s⁵ (at rest at both
//! ends, peak speed 1.875 × mean, so the duration is 1.875 · distance / speed). The trajectory
//! itself is interpolated by a natural cubic spline over its own time stamps (C², so the joint
//! accelerations stay bounded) and played at a mean TCP speed `speed`, with smooth ramps in and
//! out so that it starts and ends at rest.

use nalgebra::{Matrix3, Vector3};

use super::carry::{plan_carry, CarryParams};
use super::error::KinematicsError;
use super::phase::Phase;
use super::robot::{rot_x, rot_z, Pose};
use super::workspace::{fit_translation, out_of_workspace_points, FIT_HEIGHT, FIT_RADIUS};

/// How a letter is scaled onto the writing plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Centre the bounding box on the plane origin and scale uniformly so the letter is `height`
    /// metres tall, or narrower than `width` metres when given (aspect ratio kept).
    Fit {
        /// Letter height (m).
        height: f64,
        /// Largest width (m), if any.
        width: Option<f64>,
    },
    /// Metres per trajectory unit; the letter's (0, 0) lands on the plane origin.
    Fixed(f64),
}

/// Handwriting parameters (UR5.md §9.1). The defaults reach on the UR5 and the UR5e.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WritingParams {
    /// Writing-plane pose in the base frame: origin = where the letter lands, rotation columns
    /// [u v n] = letter +x, letter +y, normal out of the paper. Default: origin (−0.45, −0.10,
    /// 0.00) m, identity rotation (a horizontal table).
    pub plane: Pose,
    /// Scale; default fit to 0.10 m tall.
    pub scale: Scale,
    /// Pen yaw ψ about the pen axis (rad); default −π/2 (the tool-down home orientation).
    pub pen_yaw: f64,
    /// Pen-up height along n (m); default 0.020.
    pub hover: f64,
    /// Extra depth along −n when the pen is down (m); default 0.
    pub press: f64,
    /// Pen-down and pen-up peak speed along n (m/s); default 0.02.
    pub approach_speed: f64,
    /// Mean pen speed while writing (m/s); default 0.05. Ignored when `duration` is given.
    pub speed: f64,
    /// Writing time (s) before any time scaling; default from `speed`.
    pub duration: Option<f64>,
}

impl Default for WritingParams {
    fn default() -> Self {
        Self {
            plane: Pose::from_translation(-0.45, -0.10, 0.0),
            scale: Scale::Fit { height: 0.10, width: None },
            pen_yaw: -std::f64::consts::FRAC_PI_2,
            hover: 0.020,
            press: 0.0,
            approach_speed: 0.02,
            speed: 0.05,
            duration: None,
        }
    }
}

/// Where a pick-and-place path goes in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// Translate (no scaling, no rotation) into the comfortable box of UR5.md §9.2.
    Fit,
    /// p_base = Rz(yaw) · p + translation.
    Pose {
        /// Translation (m).
        translation: [f64; 3],
        /// Rotation about the base z axis (rad).
        yaw: f64,
    },
    /// The trajectory is already in the base frame.
    AsIs,
}

/// Whether to add the straight approach and retreat moves of a pick-and-place task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AddApproach {
    /// As `On` (the path is mapped onto the pick and the place, so it always starts there; issue 24).
    Auto,
    /// Always: above(pick) → pick → grasp → path → place → release → above(place).
    On,
    /// No hover approach above the pick nor retreat above the place: the grasp, the vertical
    /// lift-off, the carry, the set-down and the release only.
    Off,
}

/// Pick-and-place parameters (UR5.md §9.2). The defaults reach on the UR5 and the UR5e for
/// the built-in demonstrations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickPlaceParams {
    /// How the path is placed; default [`Placement::Fit`].
    pub placement: Placement,
    /// Grasp point in the trajectory's frame; default the path's first point.
    pub pick: Option<[f64; 3]>,
    /// Release point in the trajectory's frame; default the path's last point.
    pub place: Option<[f64; 3]>,
    /// Tool yaw about the (downward) tool axis (rad); default −π/2.
    pub tool_yaw: f64,
    /// Height of the approach and retreat points above pick and place (m); default 0.10.
    pub approach_height: f64,
    /// Peak speed of the straight approach and retreat moves (m/s); default 0.05.
    pub approach_speed: f64,
    /// Wait for the gripper at the grasp and at the release (s); default 0.5.
    pub dwell: f64,
    /// Approach and retreat moves; default [`AddApproach::Auto`].
    pub add_approach: AddApproach,
    /// Mean TCP speed along the path (m/s); default 0.15. Ignored when `duration` is given.
    pub speed: f64,
    /// Path time (s) before any time scaling; default from `speed`.
    pub duration: Option<f64>,
    /// Gripper yaw at the pick about the vertical (rad), added to `tool_yaw`; default 0.
    pub pick_yaw: f64,
    /// Gripper yaw at the place about the vertical (rad); default 0. The carry turns from the
    /// pick yaw to it the shorter way (wrap(ψ_place − ψ_pick) ∈ (−π, π]).
    pub place_yaw: f64,
    /// The carry: lift-off and set-down height, the object's clearance and size, the bound of
    /// its sideways excursion ([`super::carry`]).
    pub carry: CarryParams,
}

impl Default for PickPlaceParams {
    fn default() -> Self {
        Self {
            placement: Placement::Fit,
            pick: None,
            place: None,
            tool_yaw: -std::f64::consts::FRAC_PI_2,
            approach_height: 0.10,
            approach_speed: 0.05,
            dwell: 0.5,
            add_approach: AddApproach::Auto,
            speed: 0.15,
            duration: None,
            pick_yaw: 0.0,
            place_yaw: 0.0,
            carry: CarryParams::default(),
        }
    }
}

/// The task: what the trajectory means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Task {
    /// A 2D letter written on a plane.
    Writing(WritingParams),
    /// A 3D pick-and-place path.
    PickPlace(PickPlaceParams),
}

impl Task {
    /// Spatial dimension of the trajectory this task takes (2 or 3).
    pub fn dim(&self) -> usize {
        match self {
            Self::Writing(_) => 2,
            Self::PickPlace(_) => 3,
        }
    }

    /// `writing` or `pick-place`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Writing(_) => "writing",
            Self::PickPlace(_) => "pick-place",
        }
    }
}

/// A task with its tool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskParams {
    /// The task mapping.
    pub task: Task,
    /// Flange → TCP transform (the pen tip, the gripper point); default a 0.15 m pen along
    /// flange z, i.e. URScript `set_tcp(p[0, 0, 0.15, 0, 0, 0])`.
    pub tcp: Pose,
}

impl TaskParams {
    /// Default writing task with a 0.15 m pen.
    pub fn writing() -> Self {
        Self { task: Task::Writing(WritingParams::default()), tcp: Pose::from_translation(0.0, 0.0, 0.15) }
    }

    /// Default pick-and-place task with a 0.15 m gripper.
    pub fn pick_place() -> Self {
        Self { task: Task::PickPlace(PickPlaceParams::default()), tcp: Pose::from_translation(0.0, 0.0, 0.15) }
    }
}

/// What the task mapping did, for reports and export metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSummary {
    /// `writing` or `pick-place`.
    pub kind: &'static str,
    /// Metres per trajectory unit (writing), 1 for pick-and-place.
    pub scale: f64,
    /// Writing plane as a UR pose (writing only).
    pub plane: Option<[f64; 6]>,
    /// Translation applied to the trajectory (pick-and-place, m).
    pub translation: Option<[f64; 3]>,
    /// Yaw applied to the trajectory (pick-and-place, rad).
    pub yaw: Option<f64>,
    /// Grasp point in the base frame (pick-and-place with approach).
    pub pick: Option<[f64; 3]>,
    /// Release point in the base frame (pick-and-place with approach).
    pub place: Option<[f64; 3]>,
    /// TCP path length of the trajectory part (m).
    pub path_length: f64,
    /// The trajectory's time range [t0, t1] in its own units.
    pub source_time: [f64; 2],
    /// Warnings of the mapping (e.g. points outside the comfortable box).
    pub warnings: Vec<String>,
}

/// A natural cubic spline through 3D points over knots u_0 < … < u_{n−1} in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spline3 {
    u: Vec<f64>,
    p: Vec<Vector3<f64>>,
    /// Second derivatives at the knots.
    m: Vec<Vector3<f64>>,
}

impl Spline3 {
    /// Natural spline (zero second derivative at the ends) by the Thomas algorithm.
    fn new(u: Vec<f64>, p: Vec<Vector3<f64>>) -> Self {
        let n = u.len();
        let mut m = vec![Vector3::zeros(); n];
        if n > 2 {
            let mut c_prime = vec![0.0; n];
            let mut d_prime = vec![Vector3::zeros(); n];
            for i in 1..n - 1 {
                let (h0, h1) = (u[i] - u[i - 1], u[i + 1] - u[i]);
                let (a, b, c) = (h0 / 6.0, (h0 + h1) / 3.0, h1 / 6.0);
                let d = (p[i + 1] - p[i]) / h1 - (p[i] - p[i - 1]) / h0;
                let denom = b - a * c_prime[i - 1];
                c_prime[i] = c / denom;
                d_prime[i] = (d - a * d_prime[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d_prime[i] - c_prime[i] * m[i + 1];
            }
        }
        Self { u, p, m }
    }

    fn eval(&self, u: f64) -> Vector3<f64> {
        let n = self.u.len();
        let i = self.u.partition_point(|&k| k <= u).clamp(1, n - 1) - 1;
        let h = self.u[i + 1] - self.u[i];
        let (a, b) = ((self.u[i + 1] - u) / h, (u - self.u[i]) / h);
        a * self.p[i] + b * self.p[i + 1] + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * (h * h / 6.0)
    }
}

/// How a segment moves.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Motion {
    /// Straight line with a minimum-jerk profile.
    Line { from: Vector3<f64>, to: Vector3<f64> },
    /// Stand still.
    Hold { at: Vector3<f64> },
    /// The trajectory, with ramps of `ramp` seconds in and out.
    Stroke { spline: Spline3, ramp: f64, source_time: [f64; 2] },
}

/// One segment of the Cartesian plan, of nominal duration `duration` seconds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Segment {
    pub phase: Phase,
    pub duration: f64,
    pub motion: Motion,
    /// The gripper's yaw about the vertical at the start and the end (rad; the plan's rotation
    /// turned by Rz(yaw)); it turns by a smoothstep of the segment's progress.
    pub yaw: [f64; 2],
    /// True while the gripper holds the object (the safety model then checks it too).
    pub carrying: bool,
}

impl Segment {
    /// False for a hold (the gripper dwell), whose duration is in seconds and is not stretched
    /// by the planner's time scaling.
    pub fn scales(&self) -> bool {
        !matches!(self.motion, Motion::Hold { .. })
    }

    /// The TCP position at local time τ ∈ [0, duration], the trajectory's own time there, and
    /// the gripper's yaw.
    pub fn at(&self, tau: f64) -> (Vector3<f64>, Option<f64>, f64) {
        let d = self.duration;
        let (p, source, u) = match &self.motion {
            Motion::Hold { at } => (*at, None, 0.0),
            Motion::Line { from, to } => {
                let s = (tau / d).clamp(0.0, 1.0);
                let u = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
                (from + (to - from) * u, None, u)
            }
            Motion::Stroke { spline, ramp, source_time } => {
                let u = ramped_progress(tau.clamp(0.0, d), d, *ramp);
                (spline.eval(u), Some(source_time[0] + u * (source_time[1] - source_time[0])), u)
            }
        };
        let turn = u * u * (3.0 - 2.0 * u);
        (p, source, self.yaw[0] + (self.yaw[1] - self.yaw[0]) * turn)
    }
}

/// Progress u ∈ [0, 1] at time τ of a stroke of total time `total` = T + r whose speed ramps up
/// over `r` seconds by a smoothstep, stays at 1/T, and ramps down symmetrically.
fn ramped_progress(tau: f64, total: f64, r: f64) -> f64 {
    let t = total - r;
    if r <= 0.0 {
        return tau / t;
    }
    // ∫₀^s (3x² − 2x³) dx · r = r (s³ − s⁴/2)
    let ramp_integral = |s: f64| r * (s * s * s - 0.5 * s * s * s * s);
    if tau < r {
        ramp_integral(tau / r) / t
    } else if tau <= t {
        (0.5 * r + tau - r) / t
    } else {
        1.0 - ramp_integral((total - tau) / r) / t
    }
}

/// The Cartesian plan of a task: segments of TCP positions under one constant TCP rotation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CartesianPlan {
    pub rotation: Matrix3<f64>,
    pub segments: Vec<Segment>,
    pub summary: TaskSummary,
}

/// Shortest straight move (s).
const MIN_LINE_DURATION: f64 = 0.3;

/// Ramp time at each end of the trajectory (s), at most a quarter of its duration.
const RAMP: f64 = 0.5;

fn check_positive(name: &'static str, v: f64) -> Result<(), KinematicsError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(KinematicsError::InvalidParam { name, reason: format!("{v} must be a positive number") })
    }
}

fn check_non_negative(name: &'static str, v: f64) -> Result<(), KinematicsError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(KinematicsError::InvalidParam { name, reason: format!("{v} must be zero or a positive number") })
    }
}

fn check_finite(name: &'static str, v: &[f64]) -> Result<(), KinematicsError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(KinematicsError::InvalidParam { name, reason: "every value must be a finite number".into() })
    }
}

fn check_pose(name: &'static str, p: &Pose) -> Result<(), KinematicsError> {
    check_finite(name, p.rotation.as_slice())?;
    check_finite(name, p.translation.as_slice())?;
    if (p.rotation.transpose() * p.rotation - Matrix3::identity()).amax() > 1e-6 || (p.rotation.determinant() - 1.0).abs() > 1e-6 {
        return Err(KinematicsError::InvalidParam { name, reason: "the rotation is not a proper rotation matrix".into() });
    }
    Ok(())
}

impl TaskParams {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        check_pose("tcp", &self.tcp)?;
        match &self.task {
            Task::Writing(w) => {
                check_pose("plane", &w.plane)?;
                match w.scale {
                    Scale::Fit { height, width } => {
                        check_positive("letterHeight", height)?;
                        if let Some(width) = width {
                            check_positive("letterWidth", width)?;
                        }
                    }
                    Scale::Fixed(s) => check_positive("scale", s)?,
                }
                check_finite("penYaw", &[w.pen_yaw])?;
                check_non_negative("hover", w.hover)?;
                check_non_negative("press", w.press)?;
                if w.press > super::safety::MAX_PRESS {
                    return Err(KinematicsError::InvalidParam {
                        name: "press",
                        reason: format!(
                            "{} m drives the pen {} mm into the surface; the largest press is {} m ({} mm): use 0 to {} m",
                            w.press,
                            w.press * 1e3,
                            super::safety::MAX_PRESS,
                            super::safety::MAX_PRESS * 1e3,
                            super::safety::MAX_PRESS
                        ),
                    });
                }
                if w.plane.translation.z < -1e-9 {
                    return Err(KinematicsError::InvalidParam {
                        name: "plane",
                        reason: format!(
                            "the writing plane's origin is at z = {:.3} m, below the mounting plane (the table, z = 0); give a plane at z ≥ 0",
                            w.plane.translation.z
                        ),
                    });
                }
                check_positive("approachSpeed", w.approach_speed)?;
                check_positive("speed", w.speed)?;
                if let Some(d) = w.duration {
                    check_positive("duration", d)?;
                }
            }
            Task::PickPlace(p) => {
                if let Placement::Pose { translation, yaw } = p.placement {
                    check_finite("taskPose", &[translation[0], translation[1], translation[2], yaw])?;
                }
                for (name, v) in [("pick", p.pick), ("place", p.place)] {
                    if let Some(v) = v {
                        check_finite(name, &v)?;
                    }
                }
                check_finite("toolYaw", &[p.tool_yaw])?;
                check_finite("pickYaw", &[p.pick_yaw])?;
                check_finite("placeYaw", &[p.place_yaw])?;
                for (name, v, what) in [
                    ("liftHeight", p.carry.lift, "the vertical lift-off and set-down height"),
                    ("carryClearance", p.carry.clearance, "the carried object's clearance above the table and both surfaces"),
                ] {
                    if !(v.is_finite() && (0.0..=0.5).contains(&v)) {
                        return Err(KinematicsError::InvalidParam { name, reason: format!("{v} m; give {what}, 0 to 0.5 m") });
                    }
                }
                check_positive("maxLateral", p.carry.max_lateral)?;
                p.carry.object.validate()?;
                check_non_negative("approachHeight", p.approach_height)?;
                check_positive("approachSpeed", p.approach_speed)?;
                check_non_negative("dwell", p.dwell)?;
                check_positive("speed", p.speed)?;
                if let Some(d) = p.duration {
                    check_positive("duration", d)?;
                }
            }
        }
        Ok(())
    }
}

/// Checks the trajectory's shape and values: n ≥ 2 strictly increasing finite times, n × dim
/// finite positions (row-major).
pub(crate) fn check_trajectory(times: &[f64], positions: &[f64], dim: usize, task: &str) -> Result<(), KinematicsError> {
    let bad = |reason: String| Err(KinematicsError::InvalidTrajectory { reason });
    let n = times.len();
    if n < 2 {
        return bad(format!("{n} samples; a path needs at least 2"));
    }
    if positions.len() != n * dim {
        let rows = positions.len() as f64 / n as f64;
        return bad(format!(
            "{n} times but {} position values ({rows:.1} per sample); the {task} task takes {dim}D positions ({}), one row per time",
            positions.len(),
            if dim == 2 { "x, y" } else { "x, y, z" }
        ));
    }
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return bad(format!("time {i} is not a finite number"));
    }
    if let Some(i) = positions.iter().position(|x| !x.is_finite()) {
        return bad(format!("sample {} (t = {}) has a position that is not a finite number", i / dim, times[i / dim]));
    }
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return bad(format!("times must increase strictly: t[{}] = {} is not after t[{i}] = {}", i + 1, times[i + 1], times[i]));
    }
    Ok(())
}

/// Refuses a task whose TCP points go below the table (z = 0) by more than `allowance`
/// (the pen press), naming the lowest point and the fix.
fn below_table(name: &'static str, points: &[Vector3<f64>], times: &[f64], allowance: f64, fix: &str) -> Result<(), KinematicsError> {
    let (i, low) = points.iter().enumerate().fold((0, f64::INFINITY), |(bi, bz), (i, p)| if p.z < bz { (i, p.z) } else { (bi, bz) });
    if low < -allowance - 1e-9 {
        return Err(KinematicsError::InvalidParam {
            name,
            reason: format!(
                "the task goes {:.3} m below the mounting plane (the table, z = 0) at trajectory t = {}: {fix}",
                -low,
                times[i.min(times.len() - 1)]
            ),
        });
    }
    Ok(())
}

fn polyline_length(p: &[Vector3<f64>]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

fn line(phase: Phase, from: Vector3<f64>, to: Vector3<f64>, speed: f64) -> Option<Segment> {
    let dist = (to - from).norm();
    // Minimum jerk peaks at 1.875 × the mean speed; a short move lasts at least
    // MIN_LINE_DURATION (its acceleration 5.77 · dist / T² would grow without bound).
    (dist > 1e-6).then(|| Segment {
        phase,
        duration: (1.875 * dist / speed).max(MIN_LINE_DURATION),
        motion: Motion::Line { from, to },
        yaw: [0.0; 2],
        carrying: false,
    })
}

fn stroke(times: &[f64], points: Vec<Vector3<f64>>, duration: f64) -> Segment {
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let u = times.iter().map(|t| (t - t0) / (t1 - t0)).collect();
    let ramp = RAMP.min(duration / 4.0);
    Segment {
        phase: Phase::Task,
        duration: duration + ramp,
        motion: Motion::Stroke { spline: Spline3::new(u, points), ramp, source_time: [t0, t1] },
        yaw: [0.0; 2],
        carrying: false,
    }
}

/// Builds the Cartesian plan of a task from a trajectory (`positions` row-major n × dim).
pub(crate) fn build_plan(task: &TaskParams, times: &[f64], positions: &[f64]) -> Result<CartesianPlan, KinematicsError> {
    let dim = task.task.dim();
    let n = times.len();
    let row = |i: usize| &positions[i * dim..(i + 1) * dim];
    match &task.task {
        Task::Writing(w) => {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for i in 0..n {
                for j in 0..2 {
                    lo[j] = lo[j].min(row(i)[j]);
                    hi[j] = hi[j].max(row(i)[j]);
                }
            }
            let (centre, scale) = match w.scale {
                Scale::Fixed(s) => ([0.0, 0.0], s),
                Scale::Fit { height, width } => {
                    let (ext_x, ext_y) = (hi[0] - lo[0], hi[1] - lo[1]);
                    let by_height = if ext_y > 1e-12 { height / ext_y } else { f64::INFINITY };
                    let by_width = match width {
                        Some(wd) if ext_x > 1e-12 => wd / ext_x,
                        _ => f64::INFINITY,
                    };
                    let s = by_height.min(by_width);
                    if !s.is_finite() {
                        return Err(KinematicsError::InvalidTrajectory {
                            reason: "the letter has no height (and no width limit applies), so it cannot be scaled to fit; give `scale` or `letterWidth`".into(),
                        });
                    }
                    ([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])], s)
                }
            };
            let (u, v, nrm) =
                (w.plane.rotation.column(0).into_owned(), w.plane.rotation.column(1).into_owned(), w.plane.rotation.column(2).into_owned());
            let tip = |x: f64, y: f64, h: f64| w.plane.translation + scale * (x - centre[0]) * u + scale * (y - centre[1]) * v + h * nrm;
            let points: Vec<_> = (0..n).map(|i| tip(row(i)[0], row(i)[1], -w.press)).collect();
            below_table(
                "plane",
                &points,
                times,
                w.press,
                "tilt or raise the writing plane so that the whole letter is on or above the table (z ≥ 0)",
            )?;
            let length = polyline_length(&points);
            let duration = w.duration.unwrap_or((length / w.speed).max(0.1));
            let (first, last) = (points[0], points[n - 1]);
            let rotation = w.plane.rotation * rot_x(std::f64::consts::PI) * rot_z(w.pen_yaw);
            let mut segments = Vec::with_capacity(3);
            segments.extend(line(Phase::Approach, first + (w.hover + w.press) * nrm, first, w.approach_speed));
            segments.push(stroke(times, points, duration));
            segments.extend(line(Phase::Retreat, last, last + (w.hover + w.press) * nrm, w.approach_speed));
            let summary = TaskSummary {
                kind: "writing",
                scale,
                plane: Some(w.plane.to_ur_pose()),
                translation: None,
                yaw: None,
                pick: None,
                place: None,
                path_length: length,
                source_time: [times[0], times[n - 1]],
                warnings: Vec::new(),
            };
            Ok(CartesianPlan { rotation, segments, summary })
        }
        Task::PickPlace(p) => {
            let raw: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(row(i)[0], row(i)[1], row(i)[2])).collect();
            let pick_raw = p.pick.map_or(raw[0], Vector3::from);
            let place_raw = p.place.map_or(raw[n - 1], Vector3::from);
            let mut warnings = Vec::new();
            let (translation, yaw) = match p.placement {
                Placement::AsIs => (Vector3::zeros(), 0.0),
                Placement::Pose { translation, yaw } => (Vector3::from(translation), yaw),
                Placement::Fit => {
                    let mut probe = raw.clone();
                    probe.push(pick_raw + Vector3::z() * p.approach_height);
                    probe.push(place_raw + Vector3::z() * p.approach_height);
                    let (t, outside) = fit_translation(&probe);
                    if outside > 0 {
                        warnings.push(format!(
                            "{outside} of {} points of the placed path lie outside the comfortable box (radius {}–{} m from the base axis, TCP height {}–{} m); reachability is still checked sample by sample",
                            probe.len(), FIT_RADIUS[0], FIT_RADIUS[1], FIT_HEIGHT[0], FIT_HEIGHT[1]
                        ));
                    }
                    (t, 0.0)
                }
            };
            let yaw_rot = rot_z(yaw);
            let place_point = |x: &Vector3<f64>| yaw_rot * x + translation;
            let points: Vec<_> = raw.iter().map(place_point).collect();
            let (pick, place) = (place_point(&pick_raw), place_point(&place_raw));
            let fix = match p.placement {
                Placement::Pose { .. } => "raise the task pose (its z) so that the path is on or above the table (z ≥ 0)",
                Placement::AsIs => "the trajectory is used as it is: move it above the table (z ≥ 0) or use the `fit` placement",
                Placement::Fit => "the path is taller than the workspace: scale it down",
            };
            // Named as what set the point: the pick / place given, else the placement.
            let name = |given: bool, what| if given { what } else { "taskPose" };
            below_table(name(p.pick.is_some(), "pick"), &[pick], &times[..1], 0.0, fix)?;
            below_table(name(p.place.is_some(), "place"), &[place], &times[n - 1..], 0.0, fix)?;
            // A pick or place given must be where the path starts or ends: the grasp happens
            // at the pick exactly, and a path that starts elsewhere was made for another one.
            for (name, given, end, which) in
                [("pick", p.pick.is_some(), points[0], "starts"), ("place", p.place.is_some(), points[n - 1], "ends")]
            {
                let target = if name == "pick" { pick } else { place };
                let miss = (end - target).norm();
                if given && miss > END_TOLERANCE {
                    return Err(KinematicsError::InvalidParam {
                        name,
                        reason: format!(
                            "({:.4}, {:.4}, {:.4}) m is {miss:.3} m from where the path {which} ({:.4}, {:.4}, {:.4}) m (at most {END_TOLERANCE} m): the path was made for another {name}; transfer the motion to this one (`mkt transfer` with it as a target via-point, or `mkt pick-place`), or drop `{name}`",
                            target.x, target.y, target.z, end.x, end.y, end.z
                        ),
                    });
                }
            }
            // The carry (carry.rs): lift-off, the path mapped onto the pick and the place,
            // clear of both surfaces, routed around the base, set-down.
            let carry = plan_carry(&points, pick, place, &p.carry);
            warnings.extend(carry.warnings);
            let carried = carry.points;
            if let Some(o) = out_of_workspace_points(carried.iter().map(|p| [p.x, p.y, p.z])) {
                warnings.push(o.message);
            }
            let length = polyline_length(&carried);
            let duration = p.duration.unwrap_or((length / p.speed).max(0.1));
            let (lift_top, set_top) = (carried[0], carried[n - 1]);
            let add = !matches!(p.add_approach, AddApproach::Off);
            let hover = Vector3::z() * p.approach_height;
            let (yaw_pick, yaw_place) = (p.pick_yaw, p.pick_yaw + super::ik::wrap_angle(p.place_yaw - p.pick_yaw));
            let with = |s: Segment, yaw: [f64; 2], carrying: bool| Segment { yaw, carrying, ..s };
            let hold = |phase, at, yaw: f64| {
                (p.dwell > 0.0).then_some(Segment { phase, duration: p.dwell, motion: Motion::Hold { at }, yaw: [yaw; 2], carrying: true })
            };
            let mut segments = Vec::with_capacity(7);
            if add {
                segments.extend(line(Phase::Approach, pick + hover, pick, p.approach_speed).map(|s| with(s, [yaw_pick; 2], false)));
            }
            // The lift-off: `lift` off the surface at the approach speed, then (when the carry
            // was raised higher) on up at twice that (at most the carry's speed), straight above
            // the pick; the set-down mirrors it above the place.
            let (lift_off, set_down) =
                (pick + Vector3::z() * p.carry.lift.min(lift_top.z - pick.z), place + Vector3::z() * p.carry.lift.min(set_top.z - place.z));
            segments.extend(hold(Phase::Grasp, pick, yaw_pick));
            segments.extend(line(Phase::Retreat, pick, lift_off, p.approach_speed).map(|s| with(s, [yaw_pick; 2], true)));
            let raised_speed = (2.0 * p.approach_speed).min(p.speed);
            segments.extend(line(Phase::Retreat, lift_off, lift_top, raised_speed).map(|s| with(s, [yaw_pick; 2], true)));
            segments.push(with(stroke(times, carried, duration), [yaw_pick, yaw_place], true));
            segments.extend(line(Phase::Approach, set_top, set_down, raised_speed).map(|s| with(s, [yaw_place; 2], true)));
            segments.extend(line(Phase::Approach, set_down, place, p.approach_speed).map(|s| with(s, [yaw_place; 2], true)));
            segments.extend(hold(Phase::Release, place, yaw_place));
            if add {
                segments.extend(line(Phase::Retreat, place, place + hover, p.approach_speed).map(|s| with(s, [yaw_place; 2], false)));
            }
            let summary = TaskSummary {
                kind: "pick-place",
                scale: 1.0,
                plane: None,
                translation: Some(translation.into()),
                yaw: Some(yaw),
                pick: Some(pick.into()),
                place: Some(place.into()),
                path_length: length,
                source_time: [times[0], times[n - 1]],
                warnings,
            };
            Ok(CartesianPlan { rotation: rot_x(std::f64::consts::PI) * rot_z(p.tool_yaw), segments, summary })
        }
    }
}

/// How far a given pick or place may be from the path's first or last point (m, after the
/// placement); farther is an error naming both.
pub const END_TOLERANCE: f64 = 0.02;

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn natural_spline_interpolates_its_knots_and_a_line_exactly() {
        let u = vec![0.0, 0.2, 0.5, 1.0];
        let p: Vec<_> = u.iter().map(|&s| Vector3::new(2.0 * s, -s, 0.5)).collect();
        let sp = Spline3::new(u.clone(), p.clone());
        for (s, q) in u.iter().zip(&p) {
            assert!((sp.eval(*s) - q).amax() < 1e-12);
        }
        assert!((sp.eval(0.37) - Vector3::new(0.74, -0.37, 0.5)).amax() < 1e-12);
    }

    #[test]
    fn ramped_progress_is_monotone_and_reaches_one() {
        let (t, r) = (3.0, 0.5);
        let mut last = 0.0;
        for i in 0..=350 {
            let u = ramped_progress(i as f64 * 0.01, t + r, r);
            assert!(u >= last - 1e-15 && u <= 1.0 + 1e-12);
            last = u;
        }
        assert!((last - 1.0).abs() < 1e-12);
    }
}
