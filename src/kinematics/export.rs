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
//! - [`urscript_decimated`]: `movel` through joint targets kept by Ramer–Douglas–Peucker on the
//!   TCP path (ε = tolerance/2), blends r_k = min(ε, ½|p_k − p_{k−1}|, ½|p_{k+1} − p_k|), so the
//!   TCP stays within the tolerance; [`long_program_warning`] over 2 000 lines.
//! - The last point of every export with velocities is exactly at rest (q̇ = 0; ROS 2 Jazzy
//!   refuses more than 1.19e-7); the ROS start time must cover [`cubic_move_time`] from the
//!   start configuration; ROS point rates whose chord error exceeds [`CHORD_TOLERANCE`]
//!   (0.5 mm) are refused, and [`sample_chord_error`] estimates it for the sample rate.
//! - Gripper ([`Gripper::DigitalOut`]: `set_standard_digital_out`) and `set_payload` lines at
//!   the grasp and the release; program names that are URScript keywords
//!   ([`URSCRIPT_RESERVED`]) are refused.
//!
//! The equations are in `docs/ur5-export.md`.

use std::fmt::Write as _;

use super::decimate::{decimate, distance, moving_runs, safe_targets, segment_distance};
use super::error::KinematicsError;
use super::path::JointPath;
use super::phase::Phase;
use super::robot::{HOME, JOINT_NAMES, ROS_JOINT_NAMES};
use super::safety::Safety;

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
    /// A gripper driven by a standard digital output: `set_standard_digital_out(N, True)`
    /// when the grasp dwell begins, `False` when the release dwell begins (the dwell is the
    /// wait); beside the free-text lines, which follow it.
    pub gripper: Option<Gripper>,
    /// Mass of the carried object (kg): the payload becomes `tool_payload + payload` (with
    /// centre of gravity `payload_cog`) once the grasp dwell is over, and `tool_payload` (with
    /// `tool_payload_cog`) once the release dwell is over: `set_target_payload(m, cog)` on the
    /// e-Series, `set_payload(m, cog)` on CB3 ([`payload_line`]).
    pub payload: Option<f64>,
    /// Mass of the tool alone (kg), as set in the robot's installation; default 0.
    pub tool_payload: f64,
    /// Centre of gravity of the tool with the carried object, in the flange frame (m); default 0.
    pub payload_cog: [f64; 3],
    /// Centre of gravity of the tool alone, in the flange frame (m), as in the installation;
    /// default 0.
    pub tool_payload_cog: [f64; 3],
}

/// A gripper form of [`UrScriptOptions::gripper`], as `--gripper` takes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gripper {
    /// `digital-out:N`: standard digital output N (0..7), True closes.
    DigitalOut(u8),
}

impl std::str::FromStr for Gripper {
    type Err = KinematicsError;
    fn from_str(s: &str) -> Result<Self, KinematicsError> {
        let n = s.strip_prefix("digital-out:").and_then(|n| n.parse::<u8>().ok()).filter(|&n| n <= 7);
        n.map(Self::DigitalOut).ok_or_else(|| {
            bad(
                "gripper",
                format!(
                    "`{s}`; the accepted form is `digital-out:N` (N = 0..7, a standard digital output); for any other gripper give `graspScript` and `releaseScript`"
                ),
            )
        })
    }
}

/// The rated payload of the UR5 and the UR5e (kg, UR5.md §1).
pub const MAX_PAYLOAD: f64 = 5.0;

/// Largest distance of a payload's centre of gravity from the flange (m): beyond it the
/// numbers are not a tool's (a typo in millimetres, say).
pub const MAX_COG_DISTANCE: f64 = 1.0;

/// The first `def` or `end` written as a URScript keyword in `script` (a word of its own,
/// outside comments `# …` and string literals), if any: such a line would end the program's
/// function early or start a new one inside it. `send`, `end_force_mode()` or `# the end` are
/// not keywords.
pub fn structure_keyword(script: &str) -> Option<&'static str> {
    for line in script.lines() {
        // The code of the line: up to a `#` outside strings, with string literals blanked.
        let mut code = String::with_capacity(line.len());
        let mut quote = None;
        for c in line.chars() {
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None if c == '"' || c == '\'' => quote = Some(c),
                None if c == '#' => break,
                None => code.push(c),
            }
            if quote.is_some() {
                code.push(' ');
            }
        }
        let word = code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).find(|w| *w == "def" || *w == "end");
        if let Some(w) = word {
            return Some(if w == "def" { "def" } else { "end" });
        }
    }
    None
}

/// Words a URScript program may not be named (they are the language's own): the keywords of
/// the URScript manual (CB3 3.5 and e-Series 5.8, "The URScript Programming Language" §1.3
/// types, §1.4 flow of control and its special keywords, §1.5 functions, §1.7 scoping,
/// §1.8 threads), plus Python's `pass`, `in` and `for` that the manual's examples use.
pub const URSCRIPT_RESERVED: &[&str] = &[
    "def",
    "end",
    "if",
    "elif",
    "else",
    "while",
    "for",
    "in",
    "return",
    "break",
    "continue",
    "pass",
    "thread",
    "run",
    "join",
    "kill",
    "global",
    "local",
    "True",
    "False",
    "and",
    "or",
    "not",
    "xor",
    "halt",
    "enter_critical",
    "exit_critical",
];

/// Programs longer than this many lines get a warning ([`long_program_warning`]); a servoj
/// stream longer than this is replaced by the decimated program unless asked for.
pub const URSCRIPT_LINE_WARNING: usize = 2000;

/// The tolerance (m) of the default decimated program: the TCP stays within 0.5 mm of the
/// planned path, the [`CHORD_TOLERANCE`] the sample and ROS point rates are held to.
pub const DEFAULT_TOLERANCE: f64 = CHORD_TOLERANCE;

/// A decimated URScript program ([`urscript_decimated`]): a tolerance or a target count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decimation {
    /// The TCP stays within this distance (m) of the planned path.
    Tolerance(f64),
    /// At most this many `movel` targets, with the smallest tolerance that allows it.
    Waypoints(usize),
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
            gripper: None,
            payload: None,
            tool_payload: 0.0,
            payload_cog: [0.0; 3],
            tool_payload_cog: [0.0; 3],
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
    /// point at the path's limits as the controller interpolates it ([`cubic_move_time`]). `None` skips the check.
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

/// Shortest duration T (s) of the ROS controller's first segment, from `from` (at rest) to the
/// first point `to` (at rest: the path starts at rest), as `joint_trajectory_controller`
/// interpolates it with velocities given: the cubic q(s) = q_a + d·(3s² − 2s³), s = t/T, whose
/// peak speed is 1.5·d/T (at s = ½) and peak acceleration 6·d/T² (at both ends). So per joint
/// T ≥ max(1.5·d/v, √(6·d/a)), and the slowest joint sets the time. (A trapezoid of the same
/// limits is shorter, d/v + v/a or 2·√(d/a): at the triangle's time the cubic would need 1.5·a,
/// which is what the start time was sized by before.)
pub fn cubic_move_time(from: &[f64; 6], to: &[f64; 6], v: &[f64; 6], a: f64) -> f64 {
    (0..6)
        .map(|j| {
            let d = (to[j] - from[j]).abs();
            (1.5 * d / v[j]).max((6.0 * d / a).sqrt())
        })
        .fold(0.0, f64::max)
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

/// A number as the shortest decimal that reads back as it, after rounding to 9 decimals (so a
/// sum such as 0.4 + 1.5 prints `1.9`, not `1.9000000000000001`), never `-0`: the form of every
/// option value (masses, centres of gravity, times, gains) written into a program.
pub fn decimal(x: f64) -> String {
    let r = (x * 1e9).round() / 1e9;
    let r = if r == 0.0 || !r.is_finite() {
        if x.is_finite() {
            0.0
        } else {
            x
        }
    } else {
        r
    };
    format!("{r}")
}

/// `[a, b, c]` of [`decimal`]s.
fn decimal_list(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|&x| decimal(x)).collect::<Vec<_>>().join(", "))
}

/// The URScript line setting the payload to `mass` (kg) with centre of gravity `cog` (m, flange
/// frame): `set_target_payload(m, cog)` on the e-Series (its `set_payload` is deprecated since
/// PolyScope 5.10), `set_payload(m, cog)` on CB3 (which has no `set_target_payload`).
pub fn payload_line(robot: &super::robot::Robot, mass: f64, cog: &[f64; 3]) -> String {
    let function = if is_e_series(robot) { "set_target_payload" } else { "set_payload" };
    format!("{function}({}, {})", decimal(mass), decimal_list(cog))
}

/// An e-Series controller (500 Hz, step 0.002 s), as opposed to CB3 (125 Hz).
fn is_e_series(robot: &super::robot::Robot) -> bool {
    robot.step_time < 0.005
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
    if !ok {
        Err(bad("programName", format!("`{name}`: use letters, digits and `_`, not starting with a digit")))
    } else if URSCRIPT_RESERVED.contains(&name) {
        Err(bad("programName", format!("`{name}` is a reserved URScript word; choose another name (e.g. `{name}_path`)")))
    } else {
        Ok(())
    }
}

/// Lines of URScript being built, indented inside `def` unless body-only.
struct Script {
    out: String,
    indent: &'static str,
    robot: super::robot::Robot,
}

impl Script {
    fn new(opts: &UrScriptOptions, path: &JointPath) -> Result<Self, KinematicsError> {
        check_program_name(&opts.program_name)?;
        let mut s = Self { out: String::new(), indent: if opts.body_only { "" } else { "  " }, robot: path.robot };
        if !opts.body_only {
            let _ = writeln!(s.out, "def {}():", opts.program_name);
        }
        Ok(s)
    }

    fn line(&mut self, l: &str) {
        let _ = writeln!(self.out, "{}{l}", self.indent);
    }

    /// The gripper lines where a grasp or release dwell begins: the digital output (if any),
    /// then the free-text lines (or a comment asking for them).
    fn snippet(&mut self, phase: Phase, opts: &UrScriptOptions) {
        let (text, default, close) = match phase {
            Phase::Grasp => (&opts.grasp_script, "# grasp: insert your gripper's close command here (or give a grasp script)", true),
            _ => (&opts.release_script, "# release: insert your gripper's open command here (or give a release script)", false),
        };
        if let Some(Gripper::DigitalOut(n)) = opts.gripper {
            self.line(&format!("set_standard_digital_out({n}, {})", if close { "True" } else { "False" }));
        }
        match text {
            Some(t) => t.lines().for_each(|l| self.line(l.trim_end())),
            None if opts.gripper.is_none() => self.line(default),
            None => {}
        }
    }

    /// The payload line ([`payload_line`]) once a grasp (object carried) or release (tool
    /// alone) dwell is over.
    fn payload_after(&mut self, phase: Phase, opts: &UrScriptOptions) {
        if let Some(m) = opts.payload {
            match phase {
                Phase::Grasp => self.line(&payload_line(&self.robot, opts.tool_payload + m, &opts.payload_cog)),
                Phase::Release => self.line(&payload_line(&self.robot, opts.tool_payload, &opts.tool_payload_cog)),
                _ => {}
            }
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
    format!("movej([{}], a={}, v={})", list9(&path.q[0]), decimal(opts.movej_a), decimal(opts.movej_v))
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

/// Checks the Cartesian export's options: a spacing of 0.5–50 mm, a blend of at most half of
/// it, a positive acceleration.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] naming the first bad option.
pub fn check_cartesian_options(cart: &CartesianOptions) -> Result<(), KinematicsError> {
    if !(0.0005..=0.05).contains(&cart.spacing) {
        return Err(bad("spacing", format!("{} m; use 0.0005 to 0.05 m (2–5 mm recommended)", cart.spacing)));
    }
    if !(cart.blend >= 0.0 && cart.blend <= 0.5 * cart.spacing) {
        return Err(bad("blend", format!("{} m; use 0 to half the spacing ({} m)", cart.blend, 0.5 * cart.spacing)));
    }
    if !(cart.acceleration.is_finite() && cart.acceleration > 0.0) {
        return Err(bad("acceleration", format!("{} m/s² must be positive", cart.acceleration)));
    }
    Ok(())
}

/// Checks a decimation tolerance `tol` (m): 0.01 to 100 mm.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] (`tolerance`) outside that range.
pub fn check_tolerance(tol: f64) -> Result<(), KinematicsError> {
    if tol.is_finite() && (1e-5..=0.1).contains(&tol) {
        Ok(())
    } else {
        Err(bad("tolerance", format!("{} mm; use 0.01 to 100 mm", tol * 1e3)))
    }
}

/// Checks the ROS exports' rate (positive) and start time (0 to 3600 s).
///
/// # Errors
/// [`KinematicsError::InvalidParam`] (`rosRate`, `rosStart`) naming the bad one.
pub fn check_ros_options(opts: &RosOptions) -> Result<(), KinematicsError> {
    if !(opts.rate_hz.is_finite() && opts.rate_hz > 0.0) {
        return Err(bad("rosRate", format!("{} Hz must be positive", opts.rate_hz)));
    }
    if !(opts.start_time.is_finite() && opts.start_time >= 0.0 && opts.start_time < 3600.0) {
        return Err(bad("rosStart", format!("{} s; use 0 to 3600 s", opts.start_time)));
    }
    Ok(())
}

/// Checks the URScript options as every URScript export does: the program name (checked even
/// for a body-only program, as [`Script::new`] does), servoj's lookahead and gain, movej's
/// speed and acceleration, the payloads.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] naming the first bad option.
pub fn check_urscript_options(opts: &UrScriptOptions) -> Result<(), KinematicsError> {
    check_program_name(&opts.program_name)?;
    check_script_options(opts)
}

fn check_script_options(opts: &UrScriptOptions) -> Result<(), KinematicsError> {
    if !(0.03..=0.2).contains(&opts.lookahead_time) {
        return Err(bad("servoLookahead", format!("{} s; servoj accepts 0.03 to 0.2 s", opts.lookahead_time)));
    }
    if !(100.0..=2000.0).contains(&opts.gain) {
        return Err(bad("servoGain", format!("{}; servoj accepts 100 to 2000", opts.gain)));
    }
    if !(opts.movej_a.is_finite() && opts.movej_a > 0.0 && opts.movej_v.is_finite() && opts.movej_v > 0.0) {
        return Err(bad("movej", "acceleration and speed must be positive".into()));
    }
    for (name, m) in [("payload", opts.payload.unwrap_or(0.0)), ("toolPayload", opts.tool_payload)] {
        if !(m.is_finite() && m >= 0.0) {
            return Err(bad(name, format!("{m} kg; give a mass of 0 kg or more")));
        }
    }
    if opts.payload.unwrap_or(0.0) + opts.tool_payload > MAX_PAYLOAD {
        return Err(bad(
            "payload",
            format!(
                "{} kg with the tool is over the {MAX_PAYLOAD} kg rated payload of the UR5 and UR5e",
                decimal(opts.payload.unwrap_or(0.0) + opts.tool_payload)
            ),
        ));
    }
    for (name, cog) in [("payloadCog", &opts.payload_cog), ("toolPayloadCog", &opts.tool_payload_cog)] {
        let norm = cog.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm <= MAX_COG_DISTANCE) {
            return Err(bad(name, "give x,y,z (m, flange frame) within 1 m of the flange".into()));
        }
    }
    for (name, script) in [("graspScript", &opts.grasp_script), ("releaseScript", &opts.release_script)] {
        if let Some(word) = script.as_deref().and_then(structure_keyword) {
            return Err(bad(
                name,
                format!("contains the keyword `{word}`, which would end or start a function inside the program; give only statements"),
            ));
        }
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
    let mut s = Script::new(opts, path)?;
    s.line(&format!("# {}", header_comment(path, "servoj stream")));
    s.line("# frames: base = controller Base (ROS `base`), joints in rad, order shoulder_pan..wrist_3");
    s.line(&format!("set_tcp({})", ur_pose(&path.tcp.to_ur_pose())));
    s.line("# 1) joint move to the first sample (hover / above the pick point): not part of the task");
    s.line(&movej_target(path, opts));
    s.line(&format!("# 2) {} samples, one servoj target per {} s", path.len(), decimal(path.dt)));
    let servo_tail = format!("t={}, lookahead_time={}, gain={})", decimal(path.dt), decimal(opts.lookahead_time), decimal(opts.gain));
    let mut last_phase = None;
    for (q, &phase) in path.q.iter().zip(&path.phase) {
        if last_phase != Some(phase) {
            if let Some(done) = last_phase {
                s.payload_after(done, opts);
            }
            s.line(phase_comment(phase));
            if matches!(phase, Phase::Grasp | Phase::Release) {
                s.snippet(phase, opts);
            }
            last_phase = Some(phase);
        }
        s.line(&format!("servoj([{}], {servo_tail}", list9(q)));
    }
    if let Some(done) = last_phase {
        s.payload_after(done, opts);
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
    check_cartesian_options(cart)?;
    let mut s = Script::new(opts, path)?;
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
                s.payload_after(phase, opts);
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
                let mut waypoints = Vec::new();
                for i in start..end {
                    along += dist(i.max(1) - 1, i);
                    if along >= cart.spacing && dist(last, i) > 0.5 * cart.spacing {
                        waypoints.push(i);
                        last = i;
                        along = 0.0;
                    }
                }
                // A blend never exceeds half the distance to either neighbour (the previous
                // waypoint, or the run's start; the next one, or the final target).
                for (k, &i) in waypoints.iter().enumerate() {
                    let prev = if k == 0 { from } else { waypoints[k - 1] };
                    let next = waypoints.get(k + 1).copied().unwrap_or(end);
                    let r = cart.blend.min(0.5 * dist(prev, i)).min(0.5 * dist(i, next));
                    s.line(&format!("movep({}, a={a}, v={v:.4}, r={})", pose(i), f9(r).trim_end_matches('0').trim_end_matches('.')));
                }
                s.line(&format!("movel({}, a={a}, v={v:.4})", pose(end)));
            }
        }
        start = end + 1;
    }
    Ok(s.finish(opts))
}

/// The warning for a URScript program over [`URSCRIPT_LINE_WARNING`] lines: controllers are
/// reported to refuse programs of a few thousand targets.
pub fn long_program_warning(text: &str) -> Option<String> {
    let lines = text.lines().count();
    (lines > URSCRIPT_LINE_WARNING).then(|| {
        format!(
            "the URScript program has {lines} lines, over {URSCRIPT_LINE_WARNING}; controllers are reported to refuse programs of a few thousand targets: write the decimated movel program (the default without `servoj`), or choose its size with `waypoints` (a count) or `tolerance` (mm)"
        )
    })
}

/// The decimated, blended URScript program: `set_tcp`, `movej` to sample 0, then per moving
/// run the `movel` targets (joint vectors, so the controller keeps the planned branch and
/// moves the TCP in straight lines) kept by Ramer–Douglas–Peucker on the TCP path with
/// threshold ε = tolerance/2, each blended with r = min(ε, half the distance to either
/// neighbour), r = 0 at the end of a run; the gripper lines, a `sleep` and `set_payload` at
/// each dwell. Every straight piece stays within ε of the path and every blend within r of
/// its target (a path point), so the TCP stays within the tolerance of the planned path.
/// With [`Decimation::Waypoints`] the smallest ε giving at most N targets is found by
/// bisection. The straight lines between the targets are then checked under `safety` and
/// refined where they fail ([`super::decimate`]), so the program may have a few more targets
/// than asked. Speeds per target: the planned mean TCP speed over the segment; timing is
/// approximate. This is the default URScript program of a path whose servoj stream would be
/// over [`URSCRIPT_LINE_WARNING`] lines ([`DEFAULT_TOLERANCE`]).
///
/// # Errors
/// As [`urscript`]; also for a tolerance outside 0.01–100 mm, fewer waypoints than a
/// 100 mm tolerance needs, or a line between neighbouring samples that fails the checks.
pub fn urscript_decimated(
    path: &JointPath,
    opts: &UrScriptOptions,
    target: Decimation,
    acceleration: f64,
    safety: &Safety,
) -> Result<String, KinematicsError> {
    check_path(path)?;
    check_script_options(opts)?;
    if !(acceleration.is_finite() && acceleration > 0.0) {
        return Err(bad("acceleration", format!("{acceleration} m/s² must be positive")));
    }
    let count = |eps: f64| decimate(path, eps).iter().map(Vec::len).sum::<usize>();
    let eps = match target {
        Decimation::Tolerance(tol) => {
            check_tolerance(tol)?;
            0.5 * tol
        }
        Decimation::Waypoints(n) => {
            // The coarsest decimation allowed is the largest tolerance, 100 mm (ε = 50 mm).
            let fewest = count(0.05);
            if n < fewest {
                return Err(bad(
                    "waypoints",
                    format!("{n}; this path needs at least {fewest} to stay within 100 mm of the planned path (and 2 per move between the gripper waits)"),
                ));
            }
            // log-space bisection: count(eps) falls as eps grows.
            let (mut lo, mut hi) = (1e-7f64, 1.0f64);
            if count(lo) <= n {
                hi = lo;
            } else {
                for _ in 0..60 {
                    let mid = (lo * hi).sqrt();
                    if count(mid) <= n {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
            }
            hi
        }
    };
    let runs = safe_targets(path, eps, safety)?;
    let total: usize = runs.iter().map(Vec::len).sum();
    let mut s = Script::new(opts, path)?;
    s.line(&format!("# {}", header_comment(path, "decimated movel program; the controller does the IK, timing is approximate")));
    s.line(&format!(
        "# {total} movel targets (Ramer-Douglas-Peucker on the TCP path, blends at most half the distance to a neighbour): the TCP stays within {:.3} mm of the planned path",
        2.0 * eps * 1e3
    ));
    s.line(&format!("set_tcp({})", ur_pose(&path.tcp.to_ur_pose())));
    s.line("# joint move to the first sample: this fixes the arm configuration (branch)");
    s.line(&movej_target(path, opts));
    let p = &path.tcp_position;
    let mut run_iter = moving_runs(path).into_iter().zip(runs).peekable();
    let mut i = 0;
    while i < path.len() {
        let phase = path.phase[i];
        if matches!(phase, Phase::Grasp | Phase::Release) {
            let mut end = i;
            while end + 1 < path.len() && path.phase[end + 1] == phase {
                end += 1;
            }
            s.line(phase_comment(phase));
            s.snippet(phase, opts);
            s.line(&format!("sleep({:.3})", (end + 1 - i) as f64 * path.dt));
            s.payload_after(phase, opts);
            i = end + 1;
            continue;
        }
        let Some(((start, end), kept)) = run_iter.next() else { break };
        let mut last_phase = None;
        for (k, &j) in kept.iter().enumerate() {
            if last_phase != Some(path.phase[j]) {
                s.line(phase_comment(path.phase[j]));
                last_phase = Some(path.phase[j]);
            }
            let prev = if k == 0 { start } else { kept[k - 1] };
            let r = match kept.get(k + 1) {
                Some(&next) => eps.min(0.5 * distance(&p[prev], &p[j])).min(0.5 * distance(&p[j], &p[next])),
                None => 0.0,
            };
            let v = (distance(&p[prev], &p[j]) / (path.t[j] - path.t[prev]).max(path.dt)).max(0.001);
            s.line(&format!(
                "movel([{}], a={acceleration}, v={v:.4}, r={})",
                list9(&path.q[j]),
                f9(r).trim_end_matches('0').trim_end_matches('.')
            ));
        }
        i = end + 1;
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
    check_ros_options(opts)?;
    if let Some(from) = &opts.start_from {
        let need = cubic_move_time(from, &path.q[0], &path.velocity_limit, path.acceleration_limit);
        if opts.start_time + 1e-9 < need {
            return Err(bad(
                "rosStart",
                format!(
                    "{} s is shorter than the {need:.3} s the joint move from the start configuration to the first point needs at the planning limits ({:.3} rad/s, {} rad/s²) as the controller interpolates it (a cubic from rest to rest); use at least {:.2} s",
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
            "rosRate",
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
    let (dh, task) = (&path.robot.dh, &path.task);
    let meta = Meta {
        branch: path.first_branch(),
        columns,
        dh: MetaDh { a2: dh.a2, a3: dh.a3, d1: dh.d1, d4: dh.d4, d5: dh.d5, d6: dh.d6 },
        dt: path.dt,
        duration_s: path.duration(),
        format,
        frames: MetaFrames {
            base: "UR controller Base frame (ROS `base`, not `base_link`)",
            end: "tool flange (ROS `tool0`)",
            tcp: "flange → TCP offset as a UR pose",
        },
        generator: GENERATOR,
        joint_names: ROS_JOINT_NAMES,
        limits: MetaLimits {
            acceleration_rad_s2: path.acceleration_limit,
            peak_acceleration_rad_s2: path.peak_acceleration,
            peak_velocity_rad_s: path.peak_velocity,
            velocity_rad_s: path.velocity_limit,
        },
        rate_hz: 1.0 / path.dt,
        robot: path.robot.name,
        robot_label: path.robot.label,
        samples: path.len(),
        task: MetaTask {
            kind: task.kind,
            path_length_m: task.path_length,
            pick: task.pick,
            place: task.place,
            plane: task.plane,
            scale_m_per_unit: task.scale,
            source_time: task.source_time,
            translation: task.translation,
            yaw: task.yaw,
        },
        tcp: path.tcp.to_ur_pose(),
        tcp_orientation_rotvec: [tcp_pose[3], tcp_pose[4], tcp_pose[5]],
        time_scale: path.time_scale,
        units: MetaUnits { position: "m", q: "rad", qd: "rad/s", t: "s" },
        warnings,
    };
    Ok(pretty_json(&meta) + "\n")
}

// The sidecar's document ([`meta_json`]), written by derived `Serialize` (a `json!` value took
// 4 KB more of the robot module's code); the fields in the order of their names, the order in
// which a `serde_json::Value` map writes them, so the text is as before.
#[derive(serde::Serialize)]
struct Meta<'a> {
    branch: u8,
    columns: &'a [String],
    dh: MetaDh,
    dt: f64,
    duration_s: f64,
    format: &'a str,
    frames: MetaFrames,
    generator: &'static str,
    joint_names: [&'static str; 6],
    limits: MetaLimits,
    rate_hz: f64,
    robot: &'static str,
    robot_label: &'static str,
    samples: usize,
    task: MetaTask,
    tcp: [f64; 6],
    tcp_orientation_rotvec: [f64; 3],
    time_scale: f64,
    units: MetaUnits,
    warnings: Vec<String>,
}

#[derive(serde::Serialize)]
struct MetaDh {
    a2: f64,
    a3: f64,
    d1: f64,
    d4: f64,
    d5: f64,
    d6: f64,
}

#[derive(serde::Serialize)]
struct MetaFrames {
    base: &'static str,
    end: &'static str,
    tcp: &'static str,
}

#[derive(serde::Serialize)]
struct MetaLimits {
    acceleration_rad_s2: f64,
    peak_acceleration_rad_s2: [f64; 6],
    peak_velocity_rad_s: [f64; 6],
    velocity_rad_s: [f64; 6],
}

#[derive(serde::Serialize)]
struct MetaTask {
    kind: &'static str,
    path_length_m: f64,
    pick: Option<[f64; 3]>,
    place: Option<[f64; 3]>,
    plane: Option<[f64; 6]>,
    scale_m_per_unit: f64,
    source_time: [f64; 2],
    translation: Option<[f64; 3]>,
    yaw: Option<f64>,
}

#[derive(serde::Serialize)]
struct MetaUnits {
    position: &'static str,
    q: &'static str,
    qd: &'static str,
    t: &'static str,
}

/// `value` as indented JSON (as `serde_json::to_string_pretty`), its numbers in their shortest
/// round-trip form written by `core::fmt` (`{:?}`: `0.008`, `125.0`, `1e-7`), which the
/// exporters use anyway, instead of serde_json's own float formatter: that one brings a 17 KB
/// table of powers of ten into the robot module, whose only JSON this is.
fn pretty_json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    let mut out = Vec::new();
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, CoreFloats(serde_json::ser::PrettyFormatter::new()));
    // Writing finite numbers into a Vec cannot fail (check_path refused the others).
    let _ = value.serialize(&mut serializer);
    String::from_utf8(out).unwrap_or_default()
}

/// serde_json's pretty formatter with floats written by `core::fmt` ([`pretty_json`]).
struct CoreFloats(serde_json::ser::PrettyFormatter<'static>);

impl serde_json::ser::Formatter for CoreFloats {
    fn write_f64<W: ?Sized + std::io::Write>(&mut self, writer: &mut W, value: f64) -> std::io::Result<()> {
        write!(writer, "{value:?}")
    }
    fn write_f32<W: ?Sized + std::io::Write>(&mut self, writer: &mut W, value: f32) -> std::io::Result<()> {
        write!(writer, "{value:?}")
    }
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.begin_array(writer)
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.end_array(writer)
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(&mut self, writer: &mut W, first: bool) -> std::io::Result<()> {
        self.0.begin_array_value(writer, first)
    }
    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.end_array_value(writer)
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.begin_object(writer)
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.end_object(writer)
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(&mut self, writer: &mut W, first: bool) -> std::io::Result<()> {
        self.0.begin_object_key(writer, first)
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.begin_object_value(writer)
    }
    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, writer: &mut W) -> std::io::Result<()> {
        self.0.end_object_value(writer)
    }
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
    fn the_sidecar_json_keeps_every_float_and_serde_jsons_layout() {
        let floats = [0.1, 125.0, 0.008, -0.425, 1e-7, 1e16, 1.5e300, -0.0, 5e-324, 123456.789, f64::MAX];
        let value = serde_json::json!({ "b": floats, "a": { "x": 1, "y": [] , "z": {} }, "s": "text" });
        let text = pretty_json(&value);
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        for (got, want) in back["b"].as_array().unwrap().iter().zip(floats) {
            assert_eq!(got.as_f64().unwrap().to_bits(), want.to_bits(), "{text}");
        }
        // The same text as serde_json's pretty printer where both write a number the same way.
        let plain = serde_json::json!({ "b": [0.1, 125.0, 0.008, -0.425, 123456.789], "a": { "x": 1, "y": [], "z": {} }, "s": "text" });
        assert_eq!(pretty_json(&plain), serde_json::to_string_pretty(&plain).unwrap());
    }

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
