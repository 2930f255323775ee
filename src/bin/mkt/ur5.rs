//! `mkt ur5 fk|ik|path`: UR5 / UR5e forward and inverse kinematics, and a trajectory turned
//! into a joint path exported as URScript, ROS JointTrajectory or CSV (UR5.md §10.4).

use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::{Args, Subcommand, ValueEnum};
use mkt_gmm::gmr::TrajectoryJson;
use mkt_gmm::kinematics::options::{self, ExportFormat, PathOptions, TaskKind};
use mkt_gmm::kinematics::{fk, ik, JointPath, Placement, Pose, Robot};

use crate::flags::in_cli_words;
use crate::io::{check_output_files, read_text, to_json_line, write_atomic, write_output, CliError, CliResult};

/// `mkt ur5`.
#[derive(Debug, Args)]
pub struct Ur5Args {
    #[command(subcommand)]
    pub command: Ur5Command,
}

/// The `mkt ur5` subcommands.
#[derive(Debug, Subcommand)]
pub enum Ur5Command {
    /// Forward kinematics: prints {"T": 4×4 base→flange pose, row-major}.
    Fk(Box<FkArgs>),
    /// Inverse kinematics: prints {"solutions": [{"branch", "q"}, ...]} (up to 8).
    Ik(Box<IkArgs>),
    /// Turn a trajectory (of `mkt reproduce` or `mkt transfer`) into a joint path and export it.
    Path(Box<PathArgs>),
}

/// A robot name on the command line.
#[derive(Debug, Clone, Copy)]
pub struct RobotArg(pub Robot);

impl FromStr for RobotArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Robot::by_name(s).map(Self).ok_or_else(|| {
            format!("unknown robot `{s}`; use one of {}", mkt_gmm::kinematics::ROBOTS.iter().map(|r| r.name).collect::<Vec<_>>().join(", "))
        })
    }
}

/// A comma-separated list of N numbers.
#[derive(Debug, Clone, Copy)]
pub struct Numbers<const N: usize>(pub [f64; N]);

fn parse_numbers(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("`{v}` is not a finite number"))
        })
        .collect()
}

impl<const N: usize> FromStr for Numbers<N> {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = parse_numbers(s)?;
        <[f64; N]>::try_from(v.as_slice()).map(Self).map_err(|_| format!("{} values given; expected {N}, comma-separated", v.len()))
    }
}

/// A TCP offset: x,y,z (m) or x,y,z,rx,ry,rz (rotation vector, rad).
#[derive(Debug, Clone, Copy)]
pub struct TcpArg(pub [f64; 6]);

impl FromStr for TcpArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = parse_numbers(s)?;
        match v.len() {
            3 => Ok(Self([v[0], v[1], v[2], 0.0, 0.0, 0.0])),
            6 => Ok(Self([v[0], v[1], v[2], v[3], v[4], v[5]])),
            n => Err(format!("{n} values given; expected x,y,z or x,y,z,rx,ry,rz")),
        }
    }
}

/// `auto` or a number.
#[derive(Debug, Clone, Copy)]
pub struct AutoOr<T>(pub Option<T>);

impl<T: FromStr> FromStr for AutoOr<T> {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Self(None));
        }
        s.parse::<T>().map(|v| Self(Some(v))).map_err(|_| format!("`{s}` is neither `auto` nor a valid value"))
    }
}

/// Placement of a pick-and-place path: `fit`, `as-is`, or x,y,z[,yaw].
#[derive(Debug, Clone, Copy)]
pub struct PlacementArg(pub Placement);

impl FromStr for PlacementArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "fit" => return Ok(Self(Placement::Fit)),
            "as-is" | "asis" | "none" => return Ok(Self(Placement::AsIs)),
            _ => {}
        }
        let v = parse_numbers(s)?;
        match v.len() {
            3 | 4 => Ok(Self(Placement::Pose { translation: [v[0], v[1], v[2]], yaw: v.get(3).copied().unwrap_or(0.0) })),
            n => Err(format!("{n} values given; expected `fit`, `as-is`, or x,y,z[,yaw]")),
        }
    }
}

/// Arguments of `mkt ur5 fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// Robot model.
    #[arg(long, default_value = "ur5")]
    pub robot: RobotArg,
    /// Joint angles q1..q6 in rad, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub q: Numbers<6>,
}

/// Arguments of `mkt ur5 ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    /// Robot model.
    #[arg(long, default_value = "ur5")]
    pub robot: RobotArg,
    /// Base→flange pose, the top 3 rows of the 4×4 matrix, row-major: r00,r01,r02,x,r10,r11,r12,y,r20,r21,r22,z (m).
    #[arg(long, allow_hyphen_values = true)]
    pub pose: Numbers<12>,
    /// Free wrist-3 angle (rad) used at an exact wrist singularity (sin q5 = 0).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub q6: f64,
}

/// The task of `mkt ur5 path`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TaskArg {
    /// A 2D letter written with a pen on a plane.
    Writing,
    /// A 3D pick-and-place path.
    PickPlace,
}

/// Export format.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum FormatArg {
    /// URScript: movej to the hover point, then servoj streaming at the controller rate.
    Urscript,
    /// URScript with movel/movep Cartesian waypoints (the controller does the IK).
    UrscriptCartesian,
    /// ROS JointTrajectory as JSON.
    RosJson,
    /// ROS JointTrajectory as YAML.
    RosYaml,
    /// Plain CSV (t, six joints), with a .meta.json sidecar.
    Csv,
    /// RTDE-recorder-style CSV (space-separated timestamp target_q_0..5), with a .meta.json sidecar.
    CsvRtde,
}

/// `--add-approach`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum AddApproachArg {
    /// As `On` (the path is mapped onto the pick and the place, so it always starts there; issue 24).
    Auto,
    /// Always add above(pick) → pick and place → above(place).
    On,
    /// Never (the demonstration has its own lift and descent).
    Off,
}

/// Arguments of `mkt ur5 path`: the trajectory, its task and its pick and place, then every
/// planning and export option ([`PathOptionArgs`]).
#[derive(Debug, Args)]
pub struct PathArgs {
    /// Trajectory JSON: the output of `mkt reproduce` ({"t", "x"}) or of `mkt transfer` (its target.trajectory is used).
    #[arg(long)]
    pub trajectory: PathBuf,
    /// What the trajectory is: a 2D letter or a 3D pick-and-place path.
    #[arg(long, value_enum)]
    pub task: TaskArg,
    /// Grasp point x,y,z in the trajectory's frame (default: its first point).
    #[arg(long, allow_hyphen_values = true)]
    pub pick: Option<Numbers<3>>,
    /// Release point x,y,z in the trajectory's frame (default: its last point).
    #[arg(long, allow_hyphen_values = true)]
    pub place: Option<Numbers<3>>,
    /// The planning and export options.
    #[command(flatten)]
    pub export: PathOptionArgs,
}

/// The options of `mkt ur5 path` besides the trajectory, its task and its pick and place:
/// robot, output files, planning, safety and export options. One definition for every command
/// that plans and exports a joint path (`mkt ur5 path`, `mkt pick-place`): flatten it, fill the
/// core's [`PathOptions`] with [`PathOptionArgs::options`], check the files with
/// [`PathOptionArgs::check_files`] before planning, and write with [`PathOptionArgs::write`].
/// Numbers may be negative (`--rate -5` reaches the validation, which names the option).
#[derive(Debug, Args)]
pub struct PathOptionArgs {
    /// Robot model.
    #[arg(long, default_value = "ur5")]
    pub robot: RobotArg,
    /// Export format.
    #[arg(long, value_enum, default_value = "urscript")]
    pub format: FormatArg,
    /// Output file (stdout when absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Metadata sidecar; default <out>.meta.json for the CSV formats (none for stdout).
    #[arg(long)]
    pub meta: Option<PathBuf>,

    /// Sample rate: `auto` (125 Hz UR5, 500 Hz UR5e) or Hz, at most the controller rate.
    #[arg(long, default_value = "auto", allow_negative_numbers = true)]
    pub rate: AutoOr<f64>,
    /// Flange→TCP offset x,y,z[,rx,ry,rz] (m, rad): the pen or gripper.
    #[arg(long, default_value = "0,0,0.15", allow_hyphen_values = true)]
    pub tcp: TcpArg,
    /// Mean TCP speed along the trajectory (m/s); default 0.05 writing, 0.15 pick-place.
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Duration of the trajectory part (s), instead of --speed.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Peak speed of pen down/up and of approach/retreat moves (m/s); default 0.02 writing, 0.05 pick-place.
    #[arg(long, allow_negative_numbers = true)]
    pub approach_speed: Option<f64>,

    /// Writing plane pose x,y,z,rx,ry,rz in the base frame (origin where the letter lands; rotation vector, rad).
    #[arg(long, default_value = "-0.45,-0.10,0,0,0,0", allow_hyphen_values = true)]
    pub plane: Numbers<6>,
    /// Letter height when fitting (m).
    #[arg(long, default_value_t = 0.10, allow_negative_numbers = true)]
    pub letter_height: f64,
    /// Largest letter width when fitting (m).
    #[arg(long, allow_negative_numbers = true)]
    pub letter_width: Option<f64>,
    /// Fixed scale (m per trajectory unit) instead of fitting; the letter's (0,0) lands on the plane origin.
    #[arg(long, allow_negative_numbers = true)]
    pub scale: Option<f64>,
    /// Pen-up hover height above the plane (m).
    #[arg(long, default_value_t = 0.020, allow_negative_numbers = true)]
    pub hover: f64,
    /// Extra pen depth into the plane when writing (m).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub press: f64,
    /// Pen yaw about its axis (rad); −π/2 keeps q6 near q1 as in the tool-down home.
    #[arg(long, default_value_t = -std::f64::consts::FRAC_PI_2, allow_hyphen_values = true)]
    pub pen_yaw: f64,

    /// Pick-and-place placement: `fit` (translate into the comfortable box), `as-is`, or x,y,z[,yaw].
    #[arg(long, default_value = "fit", allow_hyphen_values = true)]
    pub task_pose: PlacementArg,
    /// Height of the approach/retreat points above pick and place (m).
    #[arg(long, default_value_t = 0.10, allow_negative_numbers = true)]
    pub approach_height: f64,
    /// Approach and retreat moves around pick and place.
    #[arg(long, value_enum, default_value = "auto")]
    pub add_approach: AddApproachArg,
    /// Gripper wait at grasp and release (s).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub dwell: f64,
    /// Gripper yaw about the downward tool axis (rad).
    #[arg(long, default_value_t = -std::f64::consts::FRAC_PI_2, allow_hyphen_values = true)]
    pub tool_yaw: f64,

    /// IK branch of the first sample: `auto` (nearest --seed) or 0..7.
    #[arg(long, default_value = "auto", allow_negative_numbers = true)]
    pub branch: AutoOr<u8>,
    /// Allow branch changes along the path (only if the speed check passes).
    #[arg(long)]
    pub free_branch: bool,
    /// Seed joint vector q1..q6 (rad) that the first sample is chosen near; default the tool-down home.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<Numbers<6>>,
    /// Fraction of the π rad/s joint speed limit to plan with.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub vmax_scale: f64,
    /// Planning joint acceleration limit (rad/s²); above 5 needs --force.
    #[arg(long, default_value_t = 1.4, allow_negative_numbers = true)]
    pub amax: f64,
    /// Allow --amax above 5 rad/s².
    #[arg(long)]
    pub force: bool,
    /// Largest slow-down of a move before giving up.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub max_time_scale: f64,
    /// Extra safety plane px,py,pz,nx,ny,nz (a point and the normal towards the robot), besides the table z = 0; repeat for more.
    #[arg(long, allow_hyphen_values = true)]
    pub safety_plane: Vec<Numbers<6>>,
    /// Clearance of every link from the table and the safety planes (m), 0 to 0.5.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub link_clearance: f64,
    /// Radius of the tool capsule (m), 0 to 0.2.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub tool_radius: f64,

    /// servoj lookahead time (s), 0.03–0.2.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub servo_lookahead: f64,
    /// servoj gain, 100–2000.
    #[arg(long, default_value_t = 300.0, allow_negative_numbers = true)]
    pub servo_gain: f64,
    /// URScript without `def …():`/`end`, for a PolyScope Script node.
    #[arg(long)]
    pub body_only: bool,
    /// URScript program name.
    #[arg(long, default_value = "mktgmm_path")]
    pub program_name: String,
    /// URScript lines for the grasp (e.g. "set_digital_out(0, True)").
    #[arg(long)]
    pub grasp_script: Option<String>,
    /// URScript lines for the release.
    #[arg(long)]
    pub release_script: Option<String>,
    /// Cartesian variant: waypoint spacing (m).
    #[arg(long, default_value_t = 0.003, allow_negative_numbers = true)]
    pub spacing: f64,
    /// Cartesian variant: movep blend radius (m).
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    pub blend: f64,

    /// ROS 1 time fields (secs/nsecs, header.seq) instead of ROS 2.
    #[arg(long)]
    pub ros1: bool,
    /// ROS point rate (Hz).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    pub ros_rate: f64,
    /// time_from_start of the first ROS point (s).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub ros_start: f64,
    /// ROS header.frame_id.
    #[arg(long, default_value = "")]
    pub frame_id: String,
    /// CSV: add joint velocity columns.
    #[arg(long)]
    pub velocities: bool,

    /// URScript gripper: `digital-out:N` sets standard digital output N True at the grasp and False at the release.
    #[arg(long)]
    pub gripper: Option<String>,
    /// URScript: mass of the carried object (kg); set_payload after the grasp and after the release.
    #[arg(long, allow_hyphen_values = true)]
    pub payload: Option<f64>,
    /// URScript: mass of the tool alone (kg), as in the robot's installation.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub tool_payload: f64,
    /// URScript: write a decimated, blended movel program of at most N targets.
    #[arg(long, allow_negative_numbers = true)]
    pub waypoints: Option<usize>,
    /// URScript: write a decimated, blended movel program within this TCP tolerance (mm).
    #[arg(long, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// URScript: write the servoj stream even when it is over 2 000 lines (then a decimated movel program within 0.5 mm is the default).
    #[arg(long)]
    pub servoj: bool,
    /// URScript: centre of gravity x,y,z (m, flange frame) of the tool with the carried object, for set_target_payload / set_payload.
    #[arg(long, default_value = "0,0,0", allow_hyphen_values = true)]
    pub payload_cog: Numbers<3>,
    /// URScript: centre of gravity x,y,z (m, flange frame) of the tool alone, as in the installation.
    #[arg(long, default_value = "0,0,0", allow_hyphen_values = true)]
    pub tool_payload_cog: Numbers<3>,

    #[command(flatten)]
    pub carry: CarryArgs,
}

/// The carry options of a pick and place (issue 24; docs/safety.md), shared by `mkt ur5 path`
/// and `mkt pick-place`.
#[derive(Debug, Args)]
pub struct CarryArgs {
    /// Pick-place: gripper yaw at the pick about the vertical (rad), on top of --tool-yaw.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub pick_yaw: f64,
    /// Pick-place: gripper yaw at the place (rad); the carry turns the shorter way.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub place_yaw: f64,
    /// Pick-place: vertical lift-off above the pick and set-down above the place (m).
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    pub lift_height: f64,
    /// Pick-place: clearance of the carried object above the table and both surfaces (m).
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    pub carry_clearance: f64,
    /// Pick-place: height of the carried object (m); its bottom is at the TCP.
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    pub object_height: f64,
    /// Pick-place: footprint of the carried object along tool x,y (m).
    #[arg(long, default_value = "0.05,0.05", allow_hyphen_values = true)]
    pub object_size: Numbers<2>,
    /// Pick-place: bound of the carry's sideways excursion from its base curve (m).
    #[arg(long, default_value_t = 0.15, allow_hyphen_values = true)]
    pub max_lateral: f64,
}

/// Runs `mkt ur5 ...`.
pub fn run(args: &Ur5Args) -> CliResult<()> {
    match &args.command {
        Ur5Command::Fk(a) => {
            let t = fk(&a.robot.0.dh, &a.q.0);
            write_output(None, &to_json_line(&serde_json::json!({ "T": t.to_rows() }))?)
        }
        Ur5Command::Ik(a) => {
            let pose = Pose::from_row_major_3x4(&a.pose.0).map_err(|e| CliError::BadInput(format!("--pose: {e}")))?;
            if !a.q6.is_finite() {
                return Err(CliError::BadInput("--q6 must be a finite number".into()));
            }
            let sols = ik(&a.robot.0.dh, &pose, a.q6);
            if sols.is_empty() {
                eprintln!(
                    "note: no IK solution on {}: {}",
                    a.robot.0.label,
                    sols.branch(0).err().map(|r| r.describe()).unwrap_or_default()
                );
            }
            let list: Vec<_> = sols.iter().map(|s| serde_json::json!({ "branch": s.branch, "q": s.q })).collect();
            write_output(None, &to_json_line(&serde_json::json!({ "solutions": list }))?)
        }
        Ur5Command::Path(a) => path(a),
    }
}

/// Finds the trajectory object: a bare {t, x}, a transfer result's target.trajectory, or a
/// {"trajectory": …} wrapper.
fn find_trajectory(file: &Path, text: &str) -> CliResult<TrajectoryJson> {
    let shown = file.display();
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| CliError::BadInput(format!("{shown}: not valid JSON ({e})")))?;
    let traj = if value.get("t").is_some() {
        &value
    } else if let Some(t) = value.get("target").and_then(|t| t.get("trajectory")) {
        t
    } else if let Some(t) = value.get("trajectory") {
        t
    } else {
        return Err(CliError::BadInput(format!(
            "{shown}: neither a trajectory {{\"t\": [...], \"x\": [[...]]}} (mkt reproduce) nor a transfer result with target.trajectory (mkt transfer)"
        )));
    };
    serde_json::from_value(traj.clone()).map_err(|e| {
        CliError::BadInput(format!("{shown}: the trajectory object is malformed ({e}); it needs \"t\": [numbers] and \"x\": [[numbers]]"))
    })
}

impl PathOptionArgs {
    /// The flags as the core's option document, the one the WASM package reads from JS (the
    /// CLI only parses, the core plans and exports), with the pick and place of the command.
    pub fn options(&self, pick: Option<[f64; 3]>, place: Option<[f64; 3]>) -> PathOptions {
        let a = self;
        PathOptions {
            robot: a.robot.0.name.to_owned(),
            rate: options::AutoOr(a.rate.0),
            tcp: options::TcpOffset(a.tcp.0),
            speed: a.speed,
            duration: a.duration,
            approach_speed: a.approach_speed,
            plane: a.plane.0,
            letter_height: a.letter_height,
            letter_width: a.letter_width,
            scale: a.scale,
            hover: a.hover,
            press: a.press,
            pen_yaw: a.pen_yaw,
            task_pose: options::PlacementOption(a.task_pose.0),
            pick,
            place,
            approach_height: a.approach_height,
            add_approach: match a.add_approach {
                AddApproachArg::Auto => options::AddApproachOption::Auto,
                AddApproachArg::On => options::AddApproachOption::On,
                AddApproachArg::Off => options::AddApproachOption::Off,
            },
            dwell: a.dwell,
            tool_yaw: a.tool_yaw,
            branch: options::AutoOr(a.branch.0),
            free_branch: a.free_branch,
            seed: a.seed.map(|s| s.0),
            vmax_scale: a.vmax_scale,
            amax: a.amax,
            force: a.force,
            max_time_scale: a.max_time_scale,
            safety_planes: a.safety_plane.iter().map(|p| p.0).collect(),
            link_clearance: a.link_clearance,
            tool_radius: a.tool_radius,
            servo_lookahead: a.servo_lookahead,
            servo_gain: a.servo_gain,
            body_only: a.body_only,
            program_name: a.program_name.clone(),
            grasp_script: a.grasp_script.clone(),
            release_script: a.release_script.clone(),
            spacing: a.spacing,
            blend: a.blend,
            ros1: a.ros1,
            ros_rate: a.ros_rate,
            ros_start: a.ros_start,
            frame_id: a.frame_id.clone(),
            velocities: a.velocities,
            gripper: a.gripper.clone(),
            payload: a.payload,
            tool_payload: a.tool_payload,
            waypoints: a.waypoints,
            tolerance: a.tolerance,
            servoj: a.servoj,
            payload_cog: a.payload_cog.0,
            tool_payload_cog: a.tool_payload_cog.0,
            pick_yaw: a.carry.pick_yaw,
            place_yaw: a.carry.place_yaw,
            lift_height: a.carry.lift_height,
            carry_clearance: a.carry.carry_clearance,
            object_height: a.carry.object_height,
            object_size: a.carry.object_size.0,
            max_lateral: a.carry.max_lateral,
        }
    }

    /// The metadata sidecar's path: `--meta`, or `<out>.meta.json` for the CSV formats.
    fn meta_path(&self) -> Option<PathBuf> {
        self.meta.clone().or_else(|| {
            if export_format(self.format).is_csv() {
                self.out.as_ref().map(|o| PathBuf::from(format!("{}.meta.json", o.display())))
            } else {
                None
            }
        })
    }

    /// Refuses, before anything is planned or written, output files that would destroy an
    /// input or each other, or that are not regular files: `--out` or the sidecar naming one
    /// of `inputs` (`(flag, path)`: the trajectory, the demonstrations), `--meta` naming the
    /// same file as `--out`, and an output that exists as something other than a regular file
    /// (a FIFO, a symbolic link, a device, a folder: the atomic rename would replace it).
    ///
    /// # Errors
    /// [`CliError::BadInput`] naming the options and the fix.
    pub fn check_files(&self, inputs: &[(&str, &Path)]) -> CliResult<()> {
        let meta_flag = if self.meta.is_some() { "--meta" } else { "the sidecar (<out>.meta.json)" };
        let outputs: Vec<(&str, PathBuf)> =
            self.out.iter().map(|o| ("--out", o.clone())).chain(self.meta_path().map(|m| (meta_flag, m))).collect();
        check_output_files(&outputs, inputs)
    }

    /// Exports `planned` in `--format` with `options`, writes it (and its sidecar) and prints
    /// the summary and the warnings. Everything is computed before anything is written, the
    /// output and its sidecar go through temporary files, and a failed sidecar removes the
    /// output again.
    ///
    /// # Errors
    /// [`CliError::BadInput`] for an export option the export refuses, or a file that cannot be written.
    pub fn write(&self, options: &PathOptions, planned: &JointPath) -> CliResult<()> {
        let format = export_format(self.format);
        let text = options.export(planned, format).map_err(|e| CliError::BadInput(in_cli_words(&e.to_string())))?;
        let meta_path = self.meta_path();
        let meta = match &meta_path {
            Some(_) => Some(options.export_meta(planned, format).map_err(|e| CliError::BadInput(in_cli_words(&e.to_string())))?),
            None => None,
        };
        let export_warnings = options.export_warnings(planned, format, &text);
        write_output(self.out.as_deref(), &text)?;
        if let (Some(mp), Some(meta)) = (&meta_path, &meta) {
            if let Err(e) = write_atomic(mp, meta.as_bytes()) {
                if let Some(out) = &self.out {
                    let _ = std::fs::remove_file(out);
                }
                return Err(e);
            }
        }
        report(planned);
        for w in export_warnings {
            eprintln!("warning: {}", in_cli_words(&w));
        }
        Ok(())
    }
}

fn task_kind(t: TaskArg) -> TaskKind {
    match t {
        TaskArg::Writing => TaskKind::Writing,
        TaskArg::PickPlace => TaskKind::PickPlace,
    }
}

fn export_format(f: FormatArg) -> ExportFormat {
    match f {
        FormatArg::Urscript => ExportFormat::UrScript,
        FormatArg::UrscriptCartesian => ExportFormat::UrScriptCartesian,
        FormatArg::RosJson => ExportFormat::RosJson,
        FormatArg::RosYaml => ExportFormat::RosYaml,
        FormatArg::Csv => ExportFormat::Csv,
        FormatArg::CsvRtde => ExportFormat::CsvRtde,
    }
}

/// Runs `mkt ur5 path`: the files are checked first, then the path is planned and written
/// ([`PathOptionArgs::write`]).
fn path(a: &PathArgs) -> CliResult<()> {
    let shown = a.trajectory.display();
    a.export.check_files(&[("--trajectory", &a.trajectory)])?;
    let traj = find_trajectory(&a.trajectory, &read_text(&a.trajectory)?)?;
    let options = a.export.options(a.pick.map(|p| p.0), a.place.map(|p| p.0));
    let planned = options
        .plan(task_kind(a.task), &traj.t, &traj.x)
        .map_err(|e| CliError::BadInput(format!("{shown}: {}", in_cli_words(&e.to_string()))))?;
    a.export.write(&options, &planned)
}

/// A short summary on stderr.
fn report(p: &JointPath) {
    let peak = p.peak_velocity.iter().cloned().fold(0.0, f64::max);
    let peak_a = p.peak_acceleration.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "{}: {} samples at {} Hz, {:.3} s (time scale {:.3}), branch {}, peak joint speed {:.3} rad/s (limit {:.3}), peak acceleration {:.3} rad/s² (limit {})",
        p.robot.label,
        p.len(),
        (1.0 / p.dt).round(),
        p.duration(),
        p.time_scale,
        p.first_branch(),
        peak,
        p.velocity_limit.iter().cloned().fold(f64::INFINITY, f64::min),
        peak_a,
        p.acceleration_limit
    );
    for w in &p.warnings {
        eprintln!("warning: {}", in_cli_words(&w.message));
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        path: PathArgs,
    }

    #[test]
    fn the_flag_defaults_are_the_option_document_defaults() {
        // The CLI's clap defaults and the core's `PathOptions::default()` (what JS gets for `{}`)
        // must agree, or the two front ends would plan differently.
        let cli = Cli::try_parse_from(["path", "--trajectory", "t.json", "--task", "writing"]).unwrap();
        assert_eq!(cli.path.export.options(None, None), PathOptions::default());
    }
}
