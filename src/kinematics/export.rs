//! Export of a [`JointPath`] as URScript, ROS `JointTrajectory` (JSON, YAML) and CSV
//! (UR5.md §10). Every function returns the file's text; nothing here writes files.
//!
//! - Joint values are written with 9 decimals (rad), in the joint order of
//!   [`ROS_JOINT_NAMES`]; times in seconds.
//! - [`urscript`]: `set_tcp`, a `movej` to sample 0 (the hover / above-pick point, not part of
//!   the task), then one `servoj` per sample at the path's step time (0.008 s CB3, 0.002 s
//!   e-Series), then `stopj`. Gripper snippets are inserted where the grasp and release dwells
//!   begin; the dwell samples hold the arm still meanwhile. `body_only` drops `def … end`
//!   for a PolyScope Script node.
//! - [`urscript_cartesian`]: the same task as `movel` (approach, retreat) and `movep`
//!   (waypoints every `spacing` metres with blend radius `blend`); the controller does the IK,
//!   and the first `movej` fixes the configuration.
//! - [`ros_json`], [`ros_yaml`]: `trajectory_msgs/JointTrajectory` with positions and
//!   velocities every `stride` samples (≈ `rate_hz`, 50 Hz by default) plus the last one;
//!   `time_from_start` = `start_time` + t. ROS 2 `{sec, nanosec}` by default, ROS 1
//!   `{secs, nsecs}` with `header.seq` on request.
//! - [`csv_plain`] (`t,shoulder_pan,…`, comma-separated) and [`csv_rtde`] (RTDE recorder style:
//!   space-separated `timestamp target_q_0 … target_q_5`), one row per sample; [`meta_json`] is
//!   the `.meta.json` sidecar (robot, rate, TCP, plane, branch, generator, limits, warnings).

use std::fmt::Write as _;

use super::path::{JointPath, Phase};
use super::robot::{HOME, JOINT_NAMES, ROS_JOINT_NAMES};
use super::KinematicsError;

/// Largest chord error allowed between consecutive exported samples or points (m): how far the
/// TCP path may stray from the straight line joining two consecutive targets (see
/// `docs/ur5-export.md`).
pub const CHORD_TOLERANCE: f64 = 0.5e-3;

/// The generator name and version written into every export.
pub const GENERATOR: &str = concat!("mkt-gmm ", env!("CARGO_PKG_VERSION"));

/// Options of the URScript exporters.
#[derive(Debug, Clone, PartialEq)]
pub struct UrScriptOptions {
    /// Program name (`def <name>():`); letters, digits and `_`, not starting with a digit.
    pub program_name: String,
    /// Leave out `def …():` and `end` (for a PolyScope Script node).
    pub body_only: bool,
    /// `servoj` lookahead time (s), 0.03–0.2; default 0.1.
    pub lookahead_time: f64,
    /// `servoj` gain, 100–2000; default 300.
    pub gain: f64,
    /// Acceleration (rad/s²) and speed (rad/s) of the first `movej`; default 0.8 and 0.5.
    pub movej_a: f64,
    /// See `movej_a`.
    pub movej_v: f64,
    /// URScript lines run when the grasp dwell begins (pick-and-place); default a comment.
    pub grasp_script: Option<String>,
    /// URScript lines run when the release dwell begins.
    pub release_script: Option<String>,
}

impl Default for UrScriptOptions {
    fn default() -> Self {
        Self {
            program_name: "mktgmm_path".into(),
            body_only: false,
            lookahead_time: 0.1,
            gain: 300.0,
            movej_a: 0.8,
            movej_v: 0.5,
            grasp_script: None,
            release_script: None,
        }
    }
}

/// Options of [`urscript_cartesian`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianOptions {
    /// Waypoint spacing along the task (m), 0.002–0.005 recommended; default 0.003.
    pub spacing: f64,
    /// `movep` blend radius (m), at most half the spacing; default 0.001.
    pub blend: f64,
    /// Tool acceleration of `movel`/`movep` (m/s²); default 0.5.
    pub acceleration: f64,
}

impl Default for CartesianOptions {
    fn default() -> Self {
        Self { spacing: 0.003, blend: 0.001, acceleration: 0.5 }
    }
}

/// Options of the ROS exporters.
#[derive(Debug, Clone, PartialEq)]
pub struct RosOptions {
    /// ROS 1 field names (`secs`/`nsecs`, `header.seq`) instead of ROS 2 (`sec`/`nanosec`).
    pub ros1: bool,
    /// Point rate (Hz); default 50 (the controller's spline needs 10–100 Hz).
    pub rate_hz: f64,
    /// `time_from_start` of the first point (s), time to reach it from the current state;
    /// default 3.
    pub start_time: f64,
    /// `header.frame_id`; default empty.
    pub frame_id: String,
    /// The joint configuration the robot is in when the trajectory starts (default the
    /// tool-down [`HOME`]); `start_time` must be at least the joint move from it to the first
    /// point at the path's limits ([`joint_move_time`]). `None` skips the check.
    pub start_from: Option<[f64; 6]>,
}

impl Default for RosOptions {
    fn default() -> Self {
        Self { ros1: false, rate_hz: 50.0, start_time: 3.0, frame_id: String::new(), start_from: Some(HOME) }
    }
}

fn bad(name: &'static str, reason: String) -> KinematicsError {
    KinematicsError::InvalidParam { name, reason }
}

/// Refuses a path with a non-finite value, so no NaN ever reaches a robot.
fn check_path(path: &JointPath) -> Result<(), KinematicsError> {
    let n = path.len();
    if n == 0 || path.q.len() != n || path.qd.len() != n || path.tcp_position.len() != n || path.phase.len() != n || path.branch.len() != n
    {
        return Err(bad("path", "the joint path is empty or its per-sample vectors differ in length".into()));
    }
    let finite = path
        .t
        .iter()
        .chain(path.q.iter().flatten())
        .chain(path.qd.iter().flatten())
        .chain(path.tcp_position.iter().flatten())
        .all(|v| v.is_finite());
    if !(finite && path.dt.is_finite() && path.dt > 0.0) {
        return Err(bad("path", "the joint path holds a value that is not a finite number".into()));
    }
    Ok(())
}

/// The velocity written for sample `i`: the planned one, except exactly 0 at the last sample.
/// The path ends at rest; the planner's backward difference there is only the residual of the
/// last step (up to ~1e-5 rad/s), and ROS 2 Jazzy's `joint_trajectory_controller` refuses a
/// last point whose velocity exceeds 1.19e-7 (f32 epsilon).
fn export_velocity(path: &JointPath, i: usize) -> [f64; 6] {
    if i + 1 == path.len() {
        [0.0; 6]
    } else {
        path.qd[i]
    }
}

/// Shortest time (s) of a joint move from `from` to `to` with every joint within its speed
/// limit `v` (rad/s) and the acceleration limit `a` (rad/s²): per joint a trapezoidal profile,
/// t = d/v + v/a when d ≥ v²/a, else the triangle 2·√(d/a); the slowest joint sets the time.
pub fn joint_move_time(from: &[f64; 6], to: &[f64; 6], v: &[f64; 6], a: f64) -> f64 {
    (0..6)
        .map(|j| {
            let d = (to[j] - from[j]).abs();
            if d * a >= v[j] * v[j] {
                d / v[j] + v[j] / a
            } else {
                2.0 * (d / a).sqrt()
            }
        })
        .fold(0.0, f64::max)
}

fn distance(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Distance of `p` from the segment `a`–`b`.
fn segment_distance(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let s = if len2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    distance(p, &[a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]])
}

/// Chord error of a subsequence of samples: the largest distance of a TCP sample between two
/// consecutive indices of `idx` from the segment joining them (m).
fn chord_error(path: &JointPath, idx: &[usize]) -> f64 {
    let p = &path.tcp_position;
    idx.windows(2).map(|w| (w[0] + 1..w[1]).map(|i| segment_distance(&p[i], &p[w[0]], &p[w[1]])).fold(0.0, f64::max)).fold(0.0, f64::max)
}

/// Estimated chord error between consecutive samples of the path itself (m): for a curve of
/// curvature κ sampled every L metres the one-step sagitta is κL²/8, and the distance of a
/// sample from the chord of its two neighbours is the two-step sagitta, 4× that; so the
/// estimate is a quarter of the largest such distance. It scales with 1/rate².
pub fn sample_chord_error(path: &JointPath) -> f64 {
    let p = &path.tcp_position;
    (1..p.len().saturating_sub(1)).map(|i| segment_distance(&p[i], &p[i - 1], &p[i + 1]) / 4.0).fold(0.0, f64::max)
}

/// A number with 9 decimals, never `-0.000000000`.
fn f9(x: f64) -> String {
    let s = format!("{x:.9}");
    if s.starts_with('-') && s[1..].bytes().all(|b| b == b'0' || b == b'.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn list9(v: &[f64]) -> String {
    v.iter().map(|&x| f9(x)).collect::<Vec<_>>().join(", ")
}

fn ur_pose(p: &[f64; 6]) -> String {
    format!("p[{}]", list9(p))
}

fn header_comment(path: &JointPath, variant: &str) -> String {
    format!(
        "generated by {GENERATOR} ({variant}); robot={}; rate={} Hz; tcp={}; branch={}; task={}; duration={:.3} s; time scale={:.3}",
        path.robot.name,
        fmt_rate(1.0 / path.dt),
        ur_pose(&path.tcp.to_ur_pose()),
        path.first_branch(),
        path.task.kind,
        path.duration(),
        path.time_scale
    )
}

fn fmt_rate(hz: f64) -> String {
    if (hz - hz.round()).abs() < 1e-9 {
        format!("{}", hz.round())
    } else {
        format!("{hz:.3}")
    }
}

fn check_program_name(name: &str) -> Result<(), KinematicsError> {
    let ok = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(bad("program-name", format!("`{name}`: use letters, digits and `_`, not starting with a digit")))
    }
}

/// Lines of URScript being built, indented inside `def` unless body-only.
struct Script {
    out: String,
    indent: &'static str,
}

impl Script {
    fn new(opts: &UrScriptOptions) -> Result<Self, KinematicsError> {
        check_program_name(&opts.program_name)?;
        let mut s = Self { out: String::new(), indent: if opts.body_only { "" } else { "  " } };
        if !opts.body_only {
            let _ = writeln!(s.out, "def {}():", opts.program_name);
        }
        Ok(s)
    }

    fn line(&mut self, l: &str) {
        let _ = writeln!(self.out, "{}{l}", self.indent);
    }

    fn snippet(&mut self, phase: Phase, opts: &UrScriptOptions) {
        let (text, default) = match phase {
            Phase::Grasp => (&opts.grasp_script, "# grasp: insert your gripper's close command here (--grasp-script)"),
            _ => (&opts.release_script, "# release: insert your gripper's open command here (--release-script)"),
        };
        match text {
            Some(t) => t.lines().for_each(|l| self.line(l.trim_end())),
            None => self.line(default),
        }
    }

    fn finish(mut self, opts: &UrScriptOptions) -> String {
        if !opts.body_only {
            self.out.push_str("end\n");
        }
        self.out
    }
}

fn movej_target(path: &JointPath, opts: &UrScriptOptions) -> String {
    format!("movej([{}], a={}, v={})", list9(&path.q[0]), opts.movej_a, opts.movej_v)
}

fn phase_comment(phase: Phase) -> &'static str {
    match phase {
        Phase::Approach => "# approach",
        Phase::Task => "# task: the generated trajectory",
        Phase::Retreat => "# retreat",
        Phase::Grasp => "# grasp: hold still",
        Phase::Release => "# release: hold still",
    }
}

fn check_script_options(opts: &UrScriptOptions) -> Result<(), KinematicsError> {
    if !(0.03..=0.2).contains(&opts.lookahead_time) {
        return Err(bad("servo-lookahead", format!("{} s; servoj accepts 0.03 to 0.2 s", opts.lookahead_time)));
    }
    if !(100.0..=2000.0).contains(&opts.gain) {
        return Err(bad("servo-gain", format!("{}; servoj accepts 100 to 2000", opts.gain)));
    }
    if !(opts.movej_a.is_finite() && opts.movej_a > 0.0 && opts.movej_v.is_finite() && opts.movej_v > 0.0) {
        return Err(bad("movej", "acceleration and speed must be positive".into()));
    }
    Ok(())
}

/// The default URScript program: `movej` to sample 0, then `servoj` streaming every sample at
/// the path's step time, then `stopj`.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] for options outside the controller's ranges or a path
/// with a non-finite value.
pub fn urscript(path: &JointPath, opts: &UrScriptOptions) -> Result<String, KinematicsError> {
    check_path(path)?;
    check_script_options(opts)?;
    let mut s = Script::new(opts)?;
    s.line(&format!("# {}", header_comment(path, "servoj stream")));
    s.line("# frames: base = controller Base (ROS `base`), joints in rad, order shoulder_pan..wrist_3");
    s.line(&format!("set_tcp({})", ur_pose(&path.tcp.to_ur_pose())));
    s.line("# 1) joint move to the first sample (hover / above the pick point): not part of the task");
    s.line(&movej_target(path, opts));
    s.line(&format!("# 2) {} samples, one servoj target per {} s", path.len(), path.dt));
    let servo_tail = format!("t={}, lookahead_time={}, gain={})", path.dt, opts.lookahead_time, opts.gain);
    let mut last_phase = None;
    for (q, &phase) in path.q.iter().zip(&path.phase) {
        if last_phase != Some(phase) {
            s.line(phase_comment(phase));
            if matches!(phase, Phase::Grasp | Phase::Release) {
                s.snippet(phase, opts);
            }
            last_phase = Some(phase);
        }
        s.line(&format!("servoj([{}], {servo_tail}", list9(q)));
    }
    s.line("stopj(2.0)");
    Ok(s.finish(opts))
}

/// The Cartesian URScript variant: `movej` to sample 0, `movel` for approach and retreat,
/// `movep` through waypoints along the task, the gripper snippets with a `sleep` for each dwell.
///
/// # Errors
/// As [`urscript`]; also for a spacing outside 0.5–50 mm or a blend over half the spacing.
pub fn urscript_cartesian(path: &JointPath, opts: &UrScriptOptions, cart: &CartesianOptions) -> Result<String, KinematicsError> {
    check_path(path)?;
    check_script_options(opts)?;
    if !(0.0005..=0.05).contains(&cart.spacing) {
        return Err(bad("spacing", format!("{} m; use 0.0005 to 0.05 m (2–5 mm recommended)", cart.spacing)));
    }
    if !(cart.blend >= 0.0 && cart.blend <= 0.5 * cart.spacing) {
        return Err(bad("blend", format!("{} m; use 0 to half the spacing ({} m)", cart.blend, 0.5 * cart.spacing)));
    }
    if !(cart.acceleration.is_finite() && cart.acceleration > 0.0) {
        return Err(bad("acceleration", format!("{} m/s² must be positive", cart.acceleration)));
    }
    let mut s = Script::new(opts)?;
    s.line(&format!("# {}", header_comment(path, "Cartesian movel/movep; the controller does the IK, timing is approximate")));
    s.line(&format!("set_tcp({})", ur_pose(&path.tcp.to_ur_pose())));
    s.line("# joint move to the first sample: this fixes the arm configuration (branch) the controller keeps");
    s.line(&movej_target(path, opts));
    let a = cart.acceleration;
    // Runs of samples with the same phase.
    let mut start = 0;
    while start < path.len() {
        let phase = path.phase[start];
        let mut end = start;
        while end + 1 < path.len() && path.phase[end + 1] == phase {
            end += 1;
        }
        s.line(phase_comment(phase));
        let pose = |i: usize| ur_pose(&path.tcp_pose(i).to_ur_pose());
        let dist = |i: usize, j: usize| {
            let (p, q) = (path.tcp_position[i], path.tcp_position[j]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        // Peak TCP speed of the run, from the run's own samples and the one before it.
        let from = start.saturating_sub(1);
        let peak = (from..end).map(|i| dist(i, i + 1) / path.dt).fold(0.0, f64::max).max(0.001);
        match phase {
            Phase::Grasp | Phase::Release => {
                s.snippet(phase, opts);
                s.line(&format!("sleep({:.3})", (end + 1 - start) as f64 * path.dt));
            }
            // An approach ends where the next phase starts (the sample grid need not hit it).
            Phase::Approach | Phase::Retreat => {
                s.line(&format!("movel({}, a={a}, v={:.4})", pose(if end + 1 < path.len() { end + 1 } else { end }), peak))
            }
            Phase::Task => {
                let length: f64 = (from..end).map(|i| dist(i, i + 1)).sum();
                let v = (length / ((end - from).max(1) as f64 * path.dt)).max(0.001);
                let mut last = from;
                let mut along = 0.0;
                for i in start..end {
                    along += dist(i.max(1) - 1, i);
                    if along >= cart.spacing && dist(last, i) > 0.5 * cart.spacing {
                        s.line(&format!("movep({}, a={a}, v={v:.4}, r={})", pose(i), cart.blend));
                        last = i;
                        along = 0.0;
                    }
                }
                s.line(&format!("movel({}, a={a}, v={v:.4})", pose(end)));
            }
        }
        start = end + 1;
    }
    Ok(s.finish(opts))
}

/// Indices of the ROS points: every `stride` samples, plus the last.
fn strided(path: &JointPath, stride: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..path.len()).step_by(stride.max(1)).collect();
    if idx.last() != Some(&(path.len() - 1)) {
        idx.push(path.len() - 1);
    }
    idx
}

/// Indices of the ROS points: every `stride` samples (≈ `rate_hz`), plus the last; refuses a
/// rate whose chord error exceeds [`CHORD_TOLERANCE`] and a start time shorter than the joint
/// move from `start_from` to the first point.
fn ros_points(path: &JointPath, opts: &RosOptions) -> Result<Vec<usize>, KinematicsError> {
    if !(opts.rate_hz.is_finite() && opts.rate_hz > 0.0) {
        return Err(bad("ros-rate", format!("{} Hz must be positive", opts.rate_hz)));
    }
    if !(opts.start_time.is_finite() && opts.start_time >= 0.0 && opts.start_time < 3600.0) {
        return Err(bad("ros-start", format!("{} s; use 0 to 3600 s", opts.start_time)));
    }
    if let Some(from) = &opts.start_from {
        let need = joint_move_time(from, &path.q[0], &path.velocity_limit, path.acceleration_limit);
        if opts.start_time + 1e-9 < need {
            return Err(bad(
                "ros-start",
                format!(
                    "{} s is shorter than the {need:.3} s the joint move from the start configuration to the first point needs at the planning limits ({:.3} rad/s, {} rad/s²); use at least {:.2} s",
                    opts.start_time,
                    path.velocity_limit.iter().cloned().fold(f64::INFINITY, f64::min),
                    path.acceleration_limit,
                    (need * 100.0).ceil() / 100.0
                ),
            ));
        }
    }
    let stride = ((1.0 / opts.rate_hz) / path.dt).round().clamp(1.0, path.len() as f64) as usize;
    let idx = strided(path, stride);
    let err = chord_error(path, &idx);
    if err > CHORD_TOLERANCE {
        // The largest stride within the tolerance (the error grows with the stride).
        let (mut ok, mut over) = (1, stride);
        while over - ok > 1 {
            let mid = (ok + over) / 2;
            if chord_error(path, &strided(path, mid)) <= CHORD_TOLERANCE {
                ok = mid;
            } else {
                over = mid;
            }
        }
        let min_rate = 1.0 / (ok as f64 * path.dt);
        return Err(bad(
            "ros-rate",
            format!(
                "{} Hz: the TCP path strays up to {:.2} mm from the straight line between consecutive points (tolerance {} mm); use at least {} Hz",
                opts.rate_hz,
                err * 1e3,
                CHORD_TOLERANCE * 1e3,
                (min_rate * 1000.0).ceil() / 1000.0
            ),
        ));
    }
    Ok(idx)
}

/// Seconds as (whole seconds, nanoseconds).
fn sec_nsec(t: f64) -> (u64, u64) {
    let ns = (t * 1e9).round() as u64;
    (ns / 1_000_000_000, ns % 1_000_000_000)
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// A ROS `trajectory_msgs/JointTrajectory` message as JSON (rosbridge field names). For the
/// `FollowJointTrajectory` action, wrap it as `{"trajectory": …}`.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] for a bad rate or start time, or a non-finite path.
pub fn ros_json(path: &JointPath, opts: &RosOptions) -> Result<String, KinematicsError> {
    check_path(path)?;
    let idx = ros_points(path, opts)?;
    let (s_key, ns_key) = if opts.ros1 { ("secs", "nsecs") } else { ("sec", "nanosec") };
    let mut out = String::new();
    let seq = if opts.ros1 { "\"seq\": 0, " } else { "" };
    let _ = writeln!(
        out,
        "{{\"header\": {{{seq}\"stamp\": {{\"{s_key}\": 0, \"{ns_key}\": 0}}, \"frame_id\": {}}},",
        json_string(&opts.frame_id)
    );
    let names = ROS_JOINT_NAMES.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ");
    let _ = writeln!(out, " \"joint_names\": [{names}],");
    out.push_str(" \"points\": [\n");
    for (k, &i) in idx.iter().enumerate() {
        let (sec, nsec) = sec_nsec(opts.start_time + path.t[i]);
        let _ = write!(
            out,
            "  {{\"positions\": [{}], \"velocities\": [{}], \"accelerations\": [], \"effort\": [], \"time_from_start\": {{\"{s_key}\": {sec}, \"{ns_key}\": {nsec}}}}}",
            list9(&path.q[i]),
            list9(&export_velocity(path, i))
        );
        out.push_str(if k + 1 < idx.len() { ",\n" } else { "\n" });
    }
    out.push_str(" ]}\n");
    Ok(out)
}

/// The same message as YAML (as `ros2 topic pub` / `ros2 action send_goal` take it).
///
/// # Errors
/// As [`ros_json`].
pub fn ros_yaml(path: &JointPath, opts: &RosOptions) -> Result<String, KinematicsError> {
    check_path(path)?;
    let idx = ros_points(path, opts)?;
    let (s_key, ns_key) = if opts.ros1 { ("secs", "nsecs") } else { ("sec", "nanosec") };
    let mut out = String::new();
    let _ = writeln!(out, "# {}", header_comment(path, "ROS trajectory_msgs/JointTrajectory"));
    out.push_str("header:\n");
    if opts.ros1 {
        out.push_str("  seq: 0\n");
    }
    let _ = writeln!(out, "  stamp: {{{s_key}: 0, {ns_key}: 0}}");
    let _ = writeln!(out, "  frame_id: {}", json_string(&opts.frame_id));
    let _ = writeln!(out, "joint_names: [{}]", ROS_JOINT_NAMES.join(", "));
    out.push_str("points:\n");
    for &i in &idx {
        let (sec, nsec) = sec_nsec(opts.start_time + path.t[i]);
        let _ = writeln!(out, "- positions: [{}]", list9(&path.q[i]));
        let _ = writeln!(out, "  velocities: [{}]", list9(&export_velocity(path, i)));
        let _ = writeln!(out, "  time_from_start: {{{s_key}: {sec}, {ns_key}: {nsec}}}");
    }
    Ok(out)
}

/// Plain CSV: `t,shoulder_pan,…,wrist_3` (and `qd_<joint>` columns with `velocities`), one row
/// per sample, t in seconds from the start, radians (rad/s).
///
/// # Errors
/// [`KinematicsError::InvalidParam`] for a non-finite path.
pub fn csv_plain(path: &JointPath, velocities: bool) -> Result<String, KinematicsError> {
    check_path(path)?;
    let mut out = String::from("t");
    for n in JOINT_NAMES {
        let _ = write!(out, ",{n}");
    }
    if velocities {
        for n in JOINT_NAMES {
            let _ = write!(out, ",qd_{n}");
        }
    }
    out.push('\n');
    for i in 0..path.len() {
        let _ = write!(out, "{:.6}", path.t[i]);
        let qd = export_velocity(path, i);
        for v in path.q[i].iter().chain(if velocities { qd.iter() } else { [].iter() }) {
            let _ = write!(out, ",{}", f9(*v));
        }
        out.push('\n');
    }
    Ok(out)
}

/// RTDE-recorder style CSV: space-separated, `timestamp target_q_0 … target_q_5` (and
/// `target_qd_0 …` with `velocities`), as UR's RTDE `record.py` writes it.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] for a non-finite path.
pub fn csv_rtde(path: &JointPath, velocities: bool) -> Result<String, KinematicsError> {
    check_path(path)?;
    let mut cols: Vec<String> = vec!["timestamp".into()];
    cols.extend((0..6).map(|j| format!("target_q_{j}")));
    if velocities {
        cols.extend((0..6).map(|j| format!("target_qd_{j}")));
    }
    let mut out = cols.join(" ") + "\n";
    for i in 0..path.len() {
        let _ = write!(out, "{:.6}", path.t[i]);
        let qd = export_velocity(path, i);
        for v in path.q[i].iter().chain(if velocities { qd.iter() } else { [].iter() }) {
            let _ = write!(out, " {}", f9(*v));
        }
        out.push('\n');
    }
    Ok(out)
}

/// The `.meta.json` sidecar of a CSV export (or of any export): robot, rate, TCP, task
/// mapping, branch, limits, warnings, columns and generator.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] for a non-finite path.
pub fn meta_json(path: &JointPath, format: &str, columns: &[String]) -> Result<String, KinematicsError> {
    check_path(path)?;
    let warnings: Vec<_> = path.warnings.iter().map(|w| w.message.clone()).collect();
    let tcp_pose = path.tcp_pose(0).to_ur_pose();
    let meta = serde_json::json!({
        "generator": GENERATOR,
        "format": format,
        "robot": path.robot.name,
        "robot_label": path.robot.label,
        "dh": {"d1": path.robot.dh.d1, "a2": path.robot.dh.a2, "a3": path.robot.dh.a3, "d4": path.robot.dh.d4, "d5": path.robot.dh.d5, "d6": path.robot.dh.d6},
        "rate_hz": 1.0 / path.dt,
        "dt": path.dt,
        "samples": path.len(),
        "duration_s": path.duration(),
        "time_scale": path.time_scale,
        "branch": path.first_branch(),
        "tcp": path.tcp.to_ur_pose(),
        "tcp_orientation_rotvec": [tcp_pose[3], tcp_pose[4], tcp_pose[5]],
        "task": {
            "kind": path.task.kind,
            "scale_m_per_unit": path.task.scale,
            "plane": path.task.plane,
            "translation": path.task.translation,
            "yaw": path.task.yaw,
            "pick": path.task.pick,
            "place": path.task.place,
            "path_length_m": path.task.path_length,
            "source_time": path.task.source_time,
        },
        "limits": {
            "velocity_rad_s": path.velocity_limit,
            "acceleration_rad_s2": path.acceleration_limit,
            "peak_velocity_rad_s": path.peak_velocity,
            "peak_acceleration_rad_s2": path.peak_acceleration,
        },
        "joint_names": ROS_JOINT_NAMES,
        "columns": columns,
        "units": {"t": "s", "q": "rad", "qd": "rad/s", "position": "m"},
        "frames": {"base": "UR controller Base frame (ROS `base`, not `base_link`)", "end": "tool flange (ROS `tool0`)", "tcp": "flange → TCP offset as a UR pose"},
        "warnings": warnings,
    });
    Ok(serde_json::to_string_pretty(&meta).unwrap_or_default() + "\n")
}

/// Column names of a CSV export (for the sidecar).
pub fn csv_columns(rtde: bool, velocities: bool) -> Vec<String> {
    if rtde {
        let mut c = vec!["timestamp".to_string()];
        c.extend((0..6).map(|j| format!("target_q_{j}")));
        if velocities {
            c.extend((0..6).map(|j| format!("target_qd_{j}")));
        }
        c
    } else {
        let mut c = vec!["t".to_string()];
        c.extend(JOINT_NAMES.iter().map(|n| n.to_string()));
        if velocities {
            c.extend(JOINT_NAMES.iter().map(|n| format!("qd_{n}")));
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn nine_decimals_without_negative_zero() {
        assert_eq!(f9(-1e-12), "0.000000000");
        assert_eq!(f9(-0.0746891234567), "-0.074689123");
        assert_eq!(f9(2.0), "2.000000000");
    }

    #[test]
    fn ros_time_splits_into_seconds_and_nanoseconds() {
        assert_eq!(sec_nsec(3.1), (3, 100_000_000));
        assert_eq!(sec_nsec(2.9999999999), (3, 0));
    }
}
