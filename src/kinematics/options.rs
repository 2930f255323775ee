//! The options of `mkt ur5 path` as one serde document ([`PathOptions`]), shared by the CLI
//! (which fills it from its flags) and the WASM package (which reads it from a JS object): the
//! same names (the CLI flag in camelCase: `--letter-height` → `letterHeight`), the same
//! defaults, and one conversion into the core's [`TaskParams`], [`MotionParams`] and export
//! options, so that both front ends plan and export identically.
//!
//! Value shapes: poses as UR pose vectors `[x, y, z, rx, ry, rz]` (m, rotation vector in rad);
//! the TCP also as `[x, y, z]`; `rate` and `branch` a number or `"auto"`; `taskPose` `"fit"`,
//! `"as-is"` or `[x, y, z(, yaw)]`; `addApproach` `"auto"`, `"on"` or `"off"`.

use std::f64::consts::FRAC_PI_2;
use std::str::FromStr;

use serde::{Deserialize, Deserializer};

use super::error::KinematicsError;
use super::export::{self, CartesianOptions, Decimation, Gripper, RosOptions, UrScriptOptions};
use super::path::{plan_path_partial, plan_path_safe, BranchPolicy, JointPath, MotionParams, PartialPath};
use super::robot::{Pose, Robot, HOME, ROBOTS};
use super::safety::{Safety, SafetyPlane};
use super::task::{AddApproach, PickPlaceParams, Placement, Scale, Task, TaskParams, WritingParams};

/// What a trajectory means to the robot: `writing` (2D letter on a plane) or `pick-place` (3D).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// A 2D letter written with a pen on a plane.
    Writing,
    /// A 3D pick-and-place path.
    PickPlace,
}

impl TaskKind {
    /// `writing` or `pick-place`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Writing => "writing",
            Self::PickPlace => "pick-place",
        }
    }

    /// Spatial dimension of the trajectory this task takes.
    pub fn dim(self) -> usize {
        match self {
            Self::Writing => 2,
            Self::PickPlace => 3,
        }
    }
}

impl FromStr for TaskKind {
    type Err = KinematicsError;
    fn from_str(s: &str) -> Result<Self, KinematicsError> {
        match s {
            "writing" => Ok(Self::Writing),
            "pick-place" => Ok(Self::PickPlace),
            _ => Err(KinematicsError::InvalidParam { name: "task", reason: format!("`{s}`; use `writing` or `pick-place`") }),
        }
    }
}

/// An export format of a joint path (UR5.md §10).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// URScript: `movej` to the hover point, then `servoj` streaming at the controller rate.
    UrScript,
    /// URScript with `movel`/`movep` Cartesian waypoints (the controller does the IK).
    UrScriptCartesian,
    /// ROS `JointTrajectory` as JSON.
    RosJson,
    /// ROS `JointTrajectory` as YAML.
    RosYaml,
    /// Plain CSV (t, six joints), with a `.meta.json` sidecar.
    Csv,
    /// RTDE-recorder-style CSV (space-separated `timestamp target_q_0..5`), with a sidecar.
    CsvRtde,
}

impl ExportFormat {
    /// Every format, in the order of the CLI's `--format` list.
    pub const ALL: [ExportFormat; 6] = [Self::UrScript, Self::UrScriptCartesian, Self::RosJson, Self::RosYaml, Self::Csv, Self::CsvRtde];

    /// The name as `--format` takes it (`urscript`, `urscript-cartesian`, `ros-json`, `ros-yaml`,
    /// `csv`, `csv-rtde`).
    pub fn name(self) -> &'static str {
        match self {
            Self::UrScript => "urscript",
            Self::UrScriptCartesian => "urscript-cartesian",
            Self::RosJson => "ros-json",
            Self::RosYaml => "ros-yaml",
            Self::Csv => "csv",
            Self::CsvRtde => "csv-rtde",
        }
    }

    /// True for the CSV formats (they come with a `.meta.json` sidecar).
    pub fn is_csv(self) -> bool {
        matches!(self, Self::Csv | Self::CsvRtde)
    }
}

impl FromStr for ExportFormat {
    type Err = KinematicsError;
    fn from_str(s: &str) -> Result<Self, KinematicsError> {
        Self::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| KinematicsError::InvalidParam {
            name: "format",
            reason: format!("`{s}`; use one of {}", Self::ALL.map(Self::name).join(", ")),
        })
    }
}

/// `"auto"` or a value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AutoOr<T>(pub Option<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for AutoOr<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw<T> {
            Value(T),
            Word(String),
        }
        match Raw::<T>::deserialize(d).map_err(|_| serde::de::Error::custom("expected \"auto\" or a number"))? {
            Raw::Value(v) => Ok(Self(Some(v))),
            Raw::Word(w) if w == "auto" => Ok(Self(None)),
            Raw::Word(w) => Err(serde::de::Error::custom(format!("`{w}` is neither \"auto\" nor a number"))),
        }
    }
}

/// A flange → TCP offset: `[x, y, z]` (m) or `[x, y, z, rx, ry, rz]` (rotation vector, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TcpOffset(pub [f64; 6]);

impl<'de> Deserialize<'de> for TcpOffset {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        match v.len() {
            3 => Ok(Self([v[0], v[1], v[2], 0.0, 0.0, 0.0])),
            6 => Ok(Self([v[0], v[1], v[2], v[3], v[4], v[5]])),
            n => Err(serde::de::Error::custom(format!("{n} values given; expected [x, y, z] or [x, y, z, rx, ry, rz]"))),
        }
    }
}

/// Where a pick-and-place path goes: `"fit"`, `"as-is"` or `[x, y, z(, yaw)]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementOption(pub Placement);

impl<'de> Deserialize<'de> for PlacementOption {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Word(String),
            Numbers(Vec<f64>),
        }
        let bad = |what: String| serde::de::Error::custom(format!("{what}; expected \"fit\", \"as-is\" or [x, y, z(, yaw)]"));
        match Raw::deserialize(d).map_err(|_| bad("neither a word nor numbers".into()))? {
            Raw::Word(w) => match w.as_str() {
                "fit" => Ok(Self(Placement::Fit)),
                "as-is" | "asis" | "none" => Ok(Self(Placement::AsIs)),
                _ => Err(bad(format!("`{w}`"))),
            },
            Raw::Numbers(v) if v.len() == 3 || v.len() == 4 => {
                Ok(Self(Placement::Pose { translation: [v[0], v[1], v[2]], yaw: v.get(3).copied().unwrap_or(0.0) }))
            }
            Raw::Numbers(v) => Err(bad(format!("{} values given", v.len()))),
        }
    }
}

/// `addApproach`: `"auto"`, `"on"` or `"off"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AddApproachOption {
    /// As `On` (the path is mapped onto the pick and the place, so it always starts there; issue 24).
    Auto,
    /// Always add the approach and retreat moves.
    On,
    /// Never.
    Off,
}

impl From<AddApproachOption> for AddApproach {
    fn from(a: AddApproachOption) -> Self {
        match a {
            AddApproachOption::Auto => AddApproach::Auto,
            AddApproachOption::On => AddApproach::On,
            AddApproachOption::Off => AddApproach::Off,
        }
    }
}

/// Every option of `mkt ur5 path` except the files and the format, named as the CLI's flags in
/// camelCase, with the same defaults (UR5.md §10.4). Unknown fields are refused.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct PathOptions {
    /// Robot model: `ur5` (default) or `ur5e`.
    pub robot: String,
    /// Sample rate (Hz), at most the controller's; `auto` = the controller's (125 / 500 Hz).
    pub rate: AutoOr<f64>,
    /// Flange → TCP offset (the pen or gripper); default `[0, 0, 0.15]`.
    pub tcp: TcpOffset,
    /// Mean TCP speed along the trajectory (m/s); default 0.05 writing, 0.15 pick-place.
    pub speed: Option<f64>,
    /// Duration of the trajectory part (s), instead of `speed`.
    pub duration: Option<f64>,
    /// Peak speed of pen down/up and of approach/retreat moves (m/s); default 0.02 / 0.05.
    pub approach_speed: Option<f64>,

    /// Writing plane pose in the base frame; default `[-0.45, -0.10, 0, 0, 0, 0]`.
    pub plane: [f64; 6],
    /// Letter height when fitting (m); default 0.10.
    pub letter_height: f64,
    /// Largest letter width when fitting (m).
    pub letter_width: Option<f64>,
    /// Fixed scale (m per trajectory unit) instead of fitting.
    pub scale: Option<f64>,
    /// Pen-up hover height above the plane (m); default 0.020.
    pub hover: f64,
    /// Extra pen depth into the plane when writing (m); default 0.
    pub press: f64,
    /// Pen yaw about its axis (rad); default −π/2.
    pub pen_yaw: f64,

    /// Pick-and-place placement; default `"fit"`.
    pub task_pose: PlacementOption,
    /// Grasp point in the trajectory's frame; default its first point.
    pub pick: Option<[f64; 3]>,
    /// Release point in the trajectory's frame; default its last point.
    pub place: Option<[f64; 3]>,
    /// Height of the approach/retreat points above pick and place (m); default 0.10.
    pub approach_height: f64,
    /// Approach and retreat moves around pick and place; default `"auto"`.
    pub add_approach: AddApproachOption,
    /// Gripper wait at grasp and release (s); default 0.5.
    pub dwell: f64,
    /// Gripper yaw about the downward tool axis (rad); default −π/2.
    pub tool_yaw: f64,

    /// IK branch of the first sample (0..7); `auto` = the one nearest `seed`.
    pub branch: AutoOr<u8>,
    /// Allow branch changes along the path; default false.
    pub free_branch: bool,
    /// Seed joint vector (rad) the first sample is chosen near; default the tool-down home.
    pub seed: Option<[f64; 6]>,
    /// Fraction of the π rad/s joint speed limit to plan with; default 0.5.
    pub vmax_scale: f64,
    /// Planning joint acceleration limit (rad/s²); default 1.4; above 5 needs `force`.
    pub amax: f64,
    /// Allow `amax` above 5 rad/s².
    pub force: bool,
    /// Largest slow-down of a move before giving up; default 20.
    pub max_time_scale: f64,
    /// Extra safety planes `[px, py, pz, nx, ny, nz]` (point, normal towards the robot) besides
    /// the table (docs/safety.md); default none.
    pub safety_planes: Vec<[f64; 6]>,
    /// Clearance of every link from the table and the safety planes (m); default 0.05.
    pub link_clearance: f64,
    /// Radius of the tool capsule (m); default 0.02.
    pub tool_radius: f64,

    /// `servoj` lookahead time (s), 0.03–0.2; default 0.1.
    pub servo_lookahead: f64,
    /// `servoj` gain, 100–2000; default 300.
    pub servo_gain: f64,
    /// URScript without `def …():`/`end`, for a PolyScope Script node.
    pub body_only: bool,
    /// URScript program name; default `mktgmm_path`.
    pub program_name: String,
    /// URScript lines for the grasp.
    pub grasp_script: Option<String>,
    /// URScript lines for the release.
    pub release_script: Option<String>,
    /// Cartesian variant: waypoint spacing (m); default 0.003.
    pub spacing: f64,
    /// Cartesian variant: `movep` blend radius (m); default 0.001.
    pub blend: f64,

    /// ROS 1 time fields (`secs`/`nsecs`, `header.seq`) instead of ROS 2.
    pub ros1: bool,
    /// ROS point rate (Hz); default 50.
    pub ros_rate: f64,
    /// `time_from_start` of the first ROS point (s); default 3.
    pub ros_start: f64,
    /// ROS `header.frame_id`; default empty.
    pub frame_id: String,
    /// CSV: add joint velocity columns.
    pub velocities: bool,

    /// URScript gripper form: `digital-out:N` (standard digital output N, True at the grasp,
    /// False at the release), beside `graspScript` / `releaseScript`.
    pub gripper: Option<String>,
    /// URScript: mass of the carried object (kg); `set_payload` after the grasp and the release.
    pub payload: Option<f64>,
    /// URScript: mass of the tool alone (kg), as in the installation; default 0.
    pub tool_payload: f64,
    /// URScript: write a decimated, blended `movel` program of at most this many targets.
    pub waypoints: Option<usize>,
    /// URScript: write a decimated, blended `movel` program within this tolerance (mm).
    pub tolerance: Option<f64>,
    /// URScript: the servoj stream whatever its length. Without it (and without `waypoints`
    /// or `tolerance`), a path whose servoj stream would be over 2 000 lines is written as the
    /// decimated `movel` program within 0.5 mm ([`export::DEFAULT_TOLERANCE`]).
    pub servoj: bool,
    /// URScript: centre of gravity (m, flange frame) of the tool with the carried object.
    pub payload_cog: [f64; 3],
    /// URScript: centre of gravity (m, flange frame) of the tool alone, as in the installation.
    pub tool_payload_cog: [f64; 3],

    // Pick-and-place carry (issue 24; `kinematics::carry`, docs/safety.md).
    /// Pick-place: gripper yaw at the pick about the vertical (rad), on top of `toolYaw`; default 0.
    pub pick_yaw: f64,
    /// Pick-place: gripper yaw at the place (rad); the carry turns the shorter way; default 0.
    pub place_yaw: f64,
    /// Pick-place: vertical lift-off above the pick and set-down above the place (m); default 0.05.
    pub lift_height: f64,
    /// Pick-place: clearance of the carried object above the table and both surfaces (m); default 0.02.
    pub carry_clearance: f64,
    /// Pick-place: height of the carried object (m); default 0.05.
    pub object_height: f64,
    /// Pick-place: footprint of the carried object along tool x and y (m); default `[0.05, 0.05]`.
    pub object_size: [f64; 2],
    /// Pick-place: bound of the carry's sideways excursion (m); default 0.15.
    pub max_lateral: f64,
}

impl Default for PathOptions {
    fn default() -> Self {
        let (writing, pick, script, cart, ros, motion) = (
            WritingParams::default(),
            PickPlaceParams::default(),
            UrScriptOptions::default(),
            CartesianOptions::default(),
            RosOptions::default(),
            MotionParams::default(),
        );
        Self {
            robot: Robot::UR5.name.to_owned(),
            rate: AutoOr(motion.rate_hz),
            tcp: TcpOffset([0.0, 0.0, 0.15, 0.0, 0.0, 0.0]),
            speed: None,
            duration: None,
            approach_speed: None,
            plane: writing.plane.to_ur_pose(),
            letter_height: 0.10,
            letter_width: None,
            scale: None,
            hover: writing.hover,
            press: writing.press,
            pen_yaw: -FRAC_PI_2,
            task_pose: PlacementOption(pick.placement),
            pick: None,
            place: None,
            approach_height: pick.approach_height,
            add_approach: AddApproachOption::Auto,
            dwell: pick.dwell,
            tool_yaw: -FRAC_PI_2,
            branch: AutoOr(None),
            free_branch: false,
            seed: None,
            vmax_scale: motion.speed_fraction,
            amax: motion.a_max,
            force: false,
            max_time_scale: motion.max_time_scale,
            safety_planes: Vec::new(),
            link_clearance: super::safety::DEFAULT_LINK_MARGIN,
            tool_radius: super::safety::DEFAULT_TOOL_RADIUS,
            servo_lookahead: script.lookahead_time,
            servo_gain: script.gain,
            body_only: false,
            program_name: script.program_name,
            grasp_script: None,
            release_script: None,
            spacing: cart.spacing,
            blend: cart.blend,
            ros1: false,
            ros_rate: ros.rate_hz,
            ros_start: ros.start_time,
            frame_id: ros.frame_id,
            velocities: false,
            gripper: None,
            payload: script.payload,
            tool_payload: script.tool_payload,
            waypoints: None,
            tolerance: None,
            servoj: false,
            payload_cog: script.payload_cog,
            tool_payload_cog: script.tool_payload_cog,
            pick_yaw: pick.pick_yaw,
            place_yaw: pick.place_yaw,
            lift_height: pick.carry.lift,
            carry_clearance: pick.carry.clearance,
            object_height: pick.carry.object.height,
            object_size: pick.carry.object.footprint,
            max_lateral: pick.carry.max_lateral,
        }
    }
}

impl PathOptions {
    /// The JS / JSON field names, in declaration order (for "unknown field" messages).
    pub const FIELDS: &'static [&'static str] = &[
        "robot",
        "rate",
        "tcp",
        "speed",
        "duration",
        "approachSpeed",
        "plane",
        "letterHeight",
        "letterWidth",
        "scale",
        "hover",
        "press",
        "penYaw",
        "taskPose",
        "pick",
        "place",
        "approachHeight",
        "addApproach",
        "dwell",
        "toolYaw",
        "branch",
        "freeBranch",
        "seed",
        "vmaxScale",
        "amax",
        "force",
        "maxTimeScale",
        "safetyPlanes",
        "linkClearance",
        "toolRadius",
        "servoLookahead",
        "servoGain",
        "bodyOnly",
        "programName",
        "graspScript",
        "releaseScript",
        "spacing",
        "blend",
        "ros1",
        "rosRate",
        "rosStart",
        "frameId",
        "velocities",
        "gripper",
        "payload",
        "toolPayload",
        "waypoints",
        "tolerance",
        "servoj",
        "payloadCog",
        "toolPayloadCog",
        "pickYaw",
        "placeYaw",
        "liftHeight",
        "carryClearance",
        "objectHeight",
        "objectSize",
        "maxLateral",
    ];

    /// The robot named by `robot`.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] for an unknown name.
    pub fn robot(&self) -> Result<Robot, KinematicsError> {
        robot_by_name(&self.robot)
    }

    /// The task mapping and tool for `kind`.
    pub fn task_params(&self, kind: TaskKind) -> TaskParams {
        let tcp = Pose::from_ur_pose(&self.tcp.0);
        let task = match kind {
            TaskKind::Writing => {
                let d = WritingParams::default();
                Task::Writing(WritingParams {
                    plane: Pose::from_ur_pose(&self.plane),
                    scale: self.scale.map_or(Scale::Fit { height: self.letter_height, width: self.letter_width }, Scale::Fixed),
                    pen_yaw: self.pen_yaw,
                    hover: self.hover,
                    press: self.press,
                    approach_speed: self.approach_speed.unwrap_or(d.approach_speed),
                    speed: self.speed.unwrap_or(d.speed),
                    duration: self.duration,
                })
            }
            TaskKind::PickPlace => {
                let d = PickPlaceParams::default();
                Task::PickPlace(PickPlaceParams {
                    placement: self.task_pose.0,
                    pick: self.pick,
                    place: self.place,
                    tool_yaw: self.tool_yaw,
                    approach_height: self.approach_height,
                    approach_speed: self.approach_speed.unwrap_or(d.approach_speed),
                    dwell: self.dwell,
                    add_approach: self.add_approach.into(),
                    speed: self.speed.unwrap_or(d.speed),
                    duration: self.duration,
                    pick_yaw: self.pick_yaw,
                    place_yaw: self.place_yaw,
                    carry: super::carry::CarryParams {
                        lift: self.lift_height,
                        clearance: self.carry_clearance,
                        max_lateral: self.max_lateral,
                        object: super::safety::CarriedObject { height: self.object_height, footprint: self.object_size },
                    },
                })
            }
        };
        TaskParams { task, tcp }
    }

    /// The motion and limit parameters.
    pub fn motion_params(&self) -> MotionParams {
        MotionParams {
            rate_hz: self.rate.0,
            speed_fraction: self.vmax_scale,
            a_max: self.amax,
            force: self.force,
            branch: self.branch.0,
            branch_policy: if self.free_branch { BranchPolicy::Free } else { BranchPolicy::Locked },
            seed: self.seed.unwrap_or(HOME),
            max_time_scale: self.max_time_scale,
        }
    }

    /// The safety model: the table, `safetyPlanes`, `linkClearance` and `toolRadius`.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] for a plane with a zero or non-finite normal.
    pub fn safety(&self) -> Result<Safety, KinematicsError> {
        let planes =
            self.safety_planes.iter().map(|p| SafetyPlane::new([p[0], p[1], p[2]], [p[3], p[4], p[5]])).collect::<Result<Vec<_>, _>>()?;
        Ok(Safety { planes, link_margin: self.link_clearance, tool_radius: self.tool_radius, ..Safety::default() })
    }

    /// Plans the joint path of a trajectory (`times`: n, `rows`: n positions of the task's
    /// dimension, 2 for writing, 3 for pick-and-place).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidTrajectory`] naming the first row of the wrong length,
    /// [`KinematicsError::InvalidParam`] for an export option its URScript export would refuse,
    /// and every error of [`plan_path_safe`] (bad parameters, unreachable, singular or over-limit
    /// samples with their times).
    pub fn plan(&self, kind: TaskKind, times: &[f64], rows: &[Vec<f64>]) -> Result<JointPath, KinematicsError> {
        let robot = self.robot()?;
        self.check_export_options()?;
        self.check_risky_options(kind)?;
        let dim = kind.dim();
        if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != dim) {
            return Err(KinematicsError::InvalidTrajectory {
                reason: format!(
                    "x[{i}] has {} values; the {} task takes {dim}D positions ({}); use the {} task",
                    row.len(),
                    kind.name(),
                    if dim == 2 { "x, y" } else { "x, y, z" },
                    if row.len() == 3 { "pick-place" } else { "writing" }
                ),
            });
        }
        let positions: Vec<f64> = rows.iter().flatten().copied().collect();
        let safety = self.safety()?;
        let path = plan_path_safe(&robot, &self.task_params(kind), &self.motion_params(), &safety, times, &positions)?;
        self.check_sample_rate(&robot, kind, &safety, times, &positions, &path)?;
        Ok(path)
    }

    /// Refuses a sample rate at which the TCP strays more than [`export::CHORD_TOLERANCE`]
    /// from the straight line between consecutive samples ([`export::sample_chord_error`]),
    /// naming the smallest rate that keeps within it. That rate comes from a plan at the
    /// controller rate, where the estimate resolves the curvature: the error scales with
    /// 1/rate², so r_min = r_controller·√(e_controller / tolerance).
    fn check_sample_rate(
        &self,
        robot: &Robot,
        kind: TaskKind,
        safety: &Safety,
        times: &[f64],
        positions: &[f64],
        path: &JointPath,
    ) -> Result<(), KinematicsError> {
        let err = export::sample_chord_error(path);
        if err <= export::CHORD_TOLERANCE {
            return Ok(());
        }
        let rate = 1.0 / path.dt;
        let dense = MotionParams { rate_hz: None, ..self.motion_params() };
        let fix = match plan_path_safe(robot, &self.task_params(kind), &dense, safety, times, positions) {
            Ok(d) if export::sample_chord_error(&d) <= export::CHORD_TOLERANCE => {
                let min = (1.0 / d.dt) * (export::sample_chord_error(&d) / export::CHORD_TOLERANCE).sqrt();
                format!("use a rate of at least {} Hz (or `auto`, {} Hz)", min.ceil().max(1.0), robot.rate_hz())
            }
            _ => "even the controller rate is not enough: lower the speed or make the path longer".to_string(),
        };
        Err(KinematicsError::InvalidParam {
            name: "rate",
            reason: format!(
                "{} Hz: the TCP path strays about {:.2} mm from the straight line between consecutive samples (tolerance {} mm); {fix}",
                (rate * 1000.0).round() / 1000.0,
                err * 1e3,
                export::CHORD_TOLERANCE * 1e3
            ),
        })
    }

    /// [`PathOptions::plan`], but a path infeasible in parts comes back with its infeasible
    /// intervals ([`plan_path_partial`]) rather than as an error.
    ///
    /// # Errors
    /// Bad options (the export options too, as [`PathOptions::plan`]) or a bad trajectory.
    pub fn plan_partial(&self, kind: TaskKind, times: &[f64], rows: &[Vec<f64>]) -> Result<PartialPath, KinematicsError> {
        let robot = self.robot()?;
        self.check_export_options()?;
        self.check_risky_options(kind)?;
        let dim = kind.dim();
        if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != dim) {
            return Err(KinematicsError::InvalidTrajectory {
                reason: format!("x[{i}] has {} values; the {} task takes {dim}D positions", row.len(), kind.name()),
            });
        }
        let positions: Vec<f64> = rows.iter().flatten().copied().collect();
        plan_path_partial(&robot, &self.task_params(kind), &self.motion_params(), &self.safety()?, times, &positions)
    }

    /// The export text of `path` in `format`, with this document's export options.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] for a bad export option (program name, lookahead,
    /// gain, spacing, ROS rate, ...).
    pub fn export(&self, path: &JointPath, format: ExportFormat) -> Result<String, KinematicsError> {
        let script = self.urscript_options()?;
        let mut decimation = self.decimation()?;
        if decimation.is_some() && self.servoj {
            return Err(KinematicsError::InvalidParam {
                name: "servoj",
                reason: format!(
                    "asks for the servoj stream, and `{}` for a decimated movel program: give one of them",
                    if self.waypoints.is_some() { "waypoints" } else { "tolerance" }
                ),
            });
        }
        if decimation.is_none() && format == ExportFormat::UrScript && !self.servoj {
            let stream = export::urscript(path, &script)?;
            if stream.lines().count() <= export::URSCRIPT_LINE_WARNING {
                return Ok(stream);
            }
            decimation = Some(Decimation::Tolerance(export::DEFAULT_TOLERANCE));
        }
        if let Some(d) = decimation {
            return match format {
                ExportFormat::UrScript | ExportFormat::UrScriptCartesian => {
                    export::urscript_decimated(path, &script, d, CartesianOptions::default().acceleration, &self.safety()?)
                }
                _ => Err(KinematicsError::InvalidParam {
                    name: if self.waypoints.is_some() { "waypoints" } else { "tolerance" },
                    reason: format!("decimation is for the URScript formats, not {}", format.name()),
                }),
            };
        }
        let ros = self.ros_options();
        match format {
            ExportFormat::UrScript => export::urscript(path, &script),
            ExportFormat::UrScriptCartesian => export::urscript_cartesian(path, &script, &self.cartesian_options()),
            ExportFormat::RosJson => export::ros_json(path, &ros),
            ExportFormat::RosYaml => export::ros_yaml(path, &ros),
            ExportFormat::Csv => export::csv_plain(path, self.velocities),
            ExportFormat::CsvRtde => export::csv_rtde(path, self.velocities),
        }
    }

    /// The URScript options of this document.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] for an unknown `gripper` form.
    fn urscript_options(&self) -> Result<UrScriptOptions, KinematicsError> {
        Ok(UrScriptOptions {
            program_name: self.program_name.clone(),
            body_only: self.body_only,
            lookahead_time: self.servo_lookahead,
            gain: self.servo_gain,
            grasp_script: self.grasp_script.clone(),
            release_script: self.release_script.clone(),
            gripper: self.gripper.as_deref().map(str::parse::<Gripper>).transpose()?,
            payload: self.payload,
            tool_payload: self.tool_payload,
            payload_cog: self.payload_cog,
            tool_payload_cog: self.tool_payload_cog,
            ..UrScriptOptions::default()
        })
    }

    /// The ROS exports' options of this document.
    fn ros_options(&self) -> RosOptions {
        RosOptions {
            ros1: self.ros1,
            rate_hz: self.ros_rate,
            start_time: self.ros_start,
            frame_id: self.frame_id.clone(),
            start_from: Some(self.seed.unwrap_or(HOME)),
        }
    }

    /// The Cartesian URScript export's options of this document.
    fn cartesian_options(&self) -> CartesianOptions {
        CartesianOptions { spacing: self.spacing, blend: self.blend, ..CartesianOptions::default() }
    }

    /// The URScript decimation asked for (`waypoints` or `tolerance`, mm), if any.
    fn decimation(&self) -> Result<Option<Decimation>, KinematicsError> {
        match (self.waypoints, self.tolerance) {
            (Some(_), Some(_)) => {
                Err(KinematicsError::InvalidParam { name: "waypoints", reason: "give `waypoints` or `tolerance`, not both".into() })
            }
            (Some(n), None) => Ok(Some(Decimation::Waypoints(n))),
            (None, Some(mm)) => Ok(Some(Decimation::Tolerance(mm * 1e-3))),
            (None, None) => Ok(None),
        }
    }

    /// Refuses, when a path is planned, the export options its exports would refuse whatever
    /// the path (a `gripper` form, the program name, servoj's lookahead and gain, the payloads,
    /// both `waypoints` and `tolerance`, a `tolerance` out of range, the Cartesian `spacing` and
    /// `blend`, `rosRate`, `rosStart`), so that a bad one is named at once rather than after the
    /// plan. (What depends on the path, such as too few `waypoints`, is checked by its export.)
    fn check_export_options(&self) -> Result<(), KinematicsError> {
        export::check_urscript_options(&self.urscript_options()?)?;
        if let Some(Decimation::Tolerance(tol)) = self.decimation()? {
            export::check_tolerance(tol)?;
        }
        export::check_cartesian_options(&self.cartesian_options())?;
        export::check_ros_options(&self.ros_options())
    }

    /// Refuses options that plan without an error but would make the robot do something no one
    /// asks for: a writing `hover` (or pick-and-place `approachHeight`, with the approach
    /// moves on) under [`MIN_CLEARANCE_MOVE`], so the pen drags over the plane (the gripper
    /// sweeps over the table to the pick); a `dwell` of 0 with a gripper (`gripper`,
    /// `graspScript`, `releaseScript`), so the arm leaves before it closes; a `seed` outside the
    /// joint limits ±2π (no configuration is there, and the nearest-seed rule would pick a
    /// branch by a value the robot cannot have).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] naming the option and the fix.
    pub fn check_risky_options(&self, kind: TaskKind) -> Result<(), KinematicsError> {
        let bad = |name: &'static str, reason: String| Err(KinematicsError::InvalidParam { name, reason });
        match kind {
            TaskKind::Writing if (0.0..MIN_CLEARANCE_MOVE).contains(&self.hover) => {
                return bad("hover", "under 1 mm, the pen-up moves would drag the pen over the plane; give at least 0.001 m (default 0.02 m)".into())
            }
            TaskKind::PickPlace if self.add_approach != AddApproachOption::Off && (0.0..MIN_CLEARANCE_MOVE).contains(&self.approach_height) => {
                return bad(
                    "approachHeight",
                    "under 1 mm, the gripper would reach the pick and place sideways over the table; give at least 0.001 m (default 0.10 m), or `addApproach` off".into(),
                )
            }
            TaskKind::PickPlace
                if self.dwell == 0.0 && (self.gripper.is_some() || self.grasp_script.is_some() || self.release_script.is_some()) =>
            {
                return bad("dwell", "0 s with a gripper: the arm would leave before it closes; give the time it needs (default 0.5 s)".into())
            }
            _ => {}
        }
        if let Some(seed) = &self.seed {
            if seed.iter().any(|v| v.abs() > std::f64::consts::TAU + 1e-9) {
                return bad("seed", "a joint is outside the limits ±2π (±6.283 rad); give the arm's configuration in radians".into());
            }
        }
        Ok(())
    }

    /// Warnings about an export `text` of `path` in `format`: a URScript program over
    /// [`export::URSCRIPT_LINE_WARNING`] lines, a payload given without the tool's own mass,
    /// and gripper or payload options on a path without a grasp (writing).
    pub fn export_warnings(&self, path: &JointPath, format: ExportFormat, text: &str) -> Vec<String> {
        let mut w = Vec::new();
        if matches!(format, ExportFormat::UrScript | ExportFormat::UrScriptCartesian) {
            w.extend(export::long_program_warning(text));
            if (self.gripper.is_some() || self.payload.is_some()) && !path.phase.contains(&super::phase::Phase::Grasp) {
                w.push(
                    "`gripper` and `payload` act at the grasp and the release, and this path has none: they are for the pick-place task"
                        .into(),
                );
            }
            if self.payload.is_some() && self.tool_payload == 0.0 {
                w.push("the payload after the release is a tool payload of 0 kg: give the tool's own mass (as in the installation) with `toolPayload`".into());
            }
        }
        w
    }

    /// The `.meta.json` sidecar text of an export of `path` in `format` (robot, rates, limits,
    /// columns; written beside the CSV formats).
    ///
    /// # Errors
    /// As [`export::meta_json`].
    pub fn export_meta(&self, path: &JointPath, format: ExportFormat) -> Result<String, KinematicsError> {
        export::meta_json(path, format.name(), &export::csv_columns(format == ExportFormat::CsvRtde, self.velocities))
    }
}

/// The smallest writing `hover` and pick-and-place `approachHeight` (m) accepted: 1 mm.
pub const MIN_CLEARANCE_MOVE: f64 = 1e-3;

/// The robot of a name (`ur5`, `ur5e`).
///
/// # Errors
/// [`KinematicsError::InvalidParam`] naming the robots there are.
pub fn robot_by_name(name: &str) -> Result<Robot, KinematicsError> {
    Robot::by_name(name).ok_or_else(|| KinematicsError::InvalidParam {
        name: "robot",
        reason: format!("unknown robot `{name}`; use one of {}", ROBOTS.iter().map(|r| r.name).collect::<Vec<_>>().join(", ")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn parse(text: &str) -> Result<PathOptions, serde_json::Error> {
        serde_json::from_str(text)
    }

    #[test]
    fn the_empty_document_gives_the_core_defaults() {
        let o = parse("{}").unwrap();
        assert_eq!(o, PathOptions::default());
        assert_eq!(o.task_params(TaskKind::Writing), TaskParams::writing());
        assert_eq!(o.task_params(TaskKind::PickPlace), TaskParams::pick_place());
        assert_eq!(o.motion_params(), MotionParams::default());
    }

    #[test]
    fn values_reach_the_core_structs() {
        let o = parse(
            r#"{"robot": "ur5e", "rate": 250, "tcp": [0, 0, 0.2], "taskPose": [0.4, 0, 0.1, 0.5], "addApproach": "off",
                "branch": 3, "freeBranch": true, "letterHeight": 0.2, "scale": 0.01, "maxTimeScale": 2}"#,
        )
        .unwrap();
        assert_eq!(o.robot().unwrap(), Robot::UR5E);
        let m = o.motion_params();
        assert_eq!((m.rate_hz, m.branch, m.branch_policy, m.max_time_scale), (Some(250.0), Some(3), BranchPolicy::Free, 2.0));
        let TaskParams { task: Task::PickPlace(p), tcp } = o.task_params(TaskKind::PickPlace) else { panic!("pick-place") };
        assert_eq!(tcp, Pose::from_translation(0.0, 0.0, 0.2));
        assert_eq!((p.placement, p.add_approach), (Placement::Pose { translation: [0.4, 0.0, 0.1], yaw: 0.5 }, AddApproach::Off));
        let Task::Writing(w) = o.task_params(TaskKind::Writing).task else { panic!("writing") };
        assert_eq!(w.scale, Scale::Fixed(0.01));
        assert_eq!(parse(r#"{"rate": "auto", "taskPose": "as-is"}"#).unwrap().task_pose.0, Placement::AsIs);
    }

    #[test]
    fn bad_documents_say_what_is_wrong() {
        let e = |t: &str| parse(t).unwrap_err().to_string();
        assert!(e(r#"{"tcp": [0, 0]}"#).contains("2 values given; expected [x, y, z]"));
        assert!(e(r#"{"taskPose": "nowhere"}"#).contains("`nowhere`; expected \"fit\""));
        assert!(e(r#"{"rate": "fast"}"#).contains("`fast` is neither \"auto\" nor a number"));
        assert!(e(r#"{"rate": true}"#).contains("expected \"auto\" or a number"));
        assert!(e(r#"{"lettrHeight": 1}"#).contains("unknown field `lettrHeight`"));
        let o = parse(r#"{"robot": "ur10"}"#).unwrap();
        assert!(o.robot().unwrap_err().to_string().contains("unknown robot `ur10`; use one of ur5, ur5e"));
        assert!("writting".parse::<TaskKind>().is_err());
        assert_eq!("csv-rtde".parse::<ExportFormat>().unwrap(), ExportFormat::CsvRtde);
        assert!("pdf".parse::<ExportFormat>().unwrap_err().to_string().contains("use one of urscript, urscript-cartesian"));
    }

    #[test]
    fn a_row_of_the_wrong_length_is_named() {
        let rows = vec![vec![0.0, 0.0], vec![1.0, 1.0]];
        let e = PathOptions::default().plan(TaskKind::PickPlace, &[0.0, 1.0], &rows).unwrap_err().to_string();
        assert!(e.contains("x[0] has 2 values; the pick-place task takes 3D positions (x, y, z); use the writing task"), "{e}");
    }

    #[test]
    fn field_list_matches_the_struct() {
        // Every listed name is accepted (a typo in FIELDS would be refused here).
        for f in PathOptions::FIELDS {
            let text = format!("{{\"{f}\": null}}");
            let err = parse(&text).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(!err.contains("unknown field"), "{f}: {err}");
        }
    }
}
