//! UR5 joint paths from JS: [`ur5_path`] maps a trajectory onto the robot (writing on a plane,
//! or pick-and-place) and plans one continuous joint path within the joint, speed and
//! acceleration limits (the core's `PathOptions::plan`, the code path of `mkt ur5 path`); the
//! `JointPath` handle reads it back and exports it in every format the CLI writes.
//!
//! The options object is the CLI's flags in camelCase (`--letter-height` → `letterHeight`,
//! `--task-pose` → `taskPose`), with the same defaults; see `PathOptions` in the `.d.ts`.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::{check_output_size, js_error, read_options, to_js, JsError};
use crate::kinematics::{ExportFormat, InfeasibleInterval, JointPath, PathOptions, Phase, Placement, TaskKind};

/// A planned joint path (JS class `JointPath`), with the options it was planned with (they
/// also hold the export options). Call `.free()` when done.
#[wasm_bindgen(js_name = JointPath)]
#[derive(Debug)]
pub struct JointPathHandle {
    path: JointPath,
    options: PathOptions,
    /// Per sample, whether it is feasible (all true from `ur5Path`).
    feasible: Vec<bool>,
    /// The infeasible intervals (empty from `ur5Path`).
    intervals: Vec<InfeasibleInterval>,
}

/// Plans the UR5 / UR5e joint path of a trajectory.
///
/// - `t`: n ≥ 2 strictly increasing times (the trajectory's own units; the duration comes from
///   `speed` or `duration`);
/// - `x`: row-major n × 2 (`"writing"`: a letter in its own units, scaled onto the plane) or
///   n × 3 (`"pick-place"`: metres, placed by `taskPose`);
/// - `task`: `"writing"` or `"pick-place"`;
/// - `options` (optional): `PathOptions`, the flags of `mkt ur5 path` in camelCase.
///
/// Throws an `Error` with the core's text on bad options or a bad trajectory, and when samples
/// are unreachable, singular or over a joint limit: the message lists their times (s), phase
/// and TCP position, and how to fix it.
#[wasm_bindgen(js_name = ur5Path)]
pub fn ur5_path(
    t: &[f64],
    x: &[f64],
    #[wasm_bindgen(unchecked_param_type = "PathTask")] task: &str,
    options: Option<PathOptionsJs>,
) -> Result<JointPathHandle, JsError> {
    let (kind, options, rows) = path_input("ur5Path", t, x, task, options)?;
    let path = options.plan(kind, t, &rows)?;
    let feasible = vec![true; path.len()];
    Ok(JointPathHandle { path, options, feasible, intervals: Vec::new() })
}

/// As [`ur5_path`], but a path that is infeasible in parts is returned rather than thrown:
/// the arm holds its last feasible pose over an infeasible stretch, `feasible()` flags each
/// sample and `intervals()` lists the infeasible runs (times, reason `"unreachable"` |
/// `"limit"` | `"clearance"` | `"speed"`, the joint or link, a message). Such a path cannot
/// be exported. Throws only on bad options or a bad trajectory.
#[wasm_bindgen(js_name = ur5PathPartial)]
pub fn ur5_path_partial(
    t: &[f64],
    x: &[f64],
    #[wasm_bindgen(unchecked_param_type = "\"writing\" | \"pick-place\"")] task: &str,
    options: Option<PathOptionsJs>,
) -> Result<JointPathHandle, JsError> {
    let (kind, options, rows) = path_input("ur5PathPartial", t, x, task, options)?;
    let partial = options.plan_partial(kind, t, &rows)?;
    Ok(JointPathHandle { path: partial.path, options, feasible: partial.feasible, intervals: partial.intervals })
}

/// The task kind, the options and the rows of a `ur5Path` / `ur5PathPartial` call (`name`),
/// with `x` checked to hold a whole row per time.
fn path_input(
    name: &str,
    t: &[f64],
    x: &[f64],
    task: &str,
    options: Option<PathOptionsJs>,
) -> Result<(TaskKind, PathOptions, Vec<Vec<f64>>), JsError> {
    let kind: TaskKind = task.parse()?;
    let options = path_options(&format!("{name} options"), options.map_or(JsValue::UNDEFINED, Into::into))?;
    let n = t.len();
    let cols = x.len().checked_div(n).unwrap_or(kind.dim());
    if n > 0 && x.len() != n * cols {
        return Err(js_error(format!(
            "{name}: x holds {} numbers, which is not a whole row per time for {n} times; give x row-major n × {} for the {} task",
            x.len(),
            kind.dim(),
            kind.name()
        )));
    }
    Ok((kind, options, x.chunks(cols.max(1)).map(<[f64]>::to_vec).collect()))
}

/// A `PathOptions` object (`what`: the call, for the messages), every field of
/// [`PathOptions::FIELDS`] in its order.
fn path_options(what: &str, options: JsValue) -> Result<PathOptions, JsError> {
    read_options!(
        "invalid_options",
        what,
        options,
        PathOptions::FIELDS,
        PathOptions {
            robot,
            rate,
            tcp,
            speed,
            duration,
            approach_speed,
            plane,
            letter_height,
            letter_width,
            scale,
            hover,
            press,
            pen_yaw,
            task_pose,
            pick,
            place,
            approach_height,
            add_approach,
            dwell,
            tool_yaw,
            branch,
            free_branch,
            seed,
            vmax_scale,
            amax,
            force,
            max_time_scale,
            safety_planes,
            link_clearance,
            tool_radius,
            servo_lookahead,
            servo_gain,
            body_only,
            program_name,
            grasp_script,
            release_script,
            spacing,
            blend,
            ros1,
            ros_rate,
            ros_start,
            frame_id,
            velocities,
            gripper,
            payload,
            tool_payload,
            waypoints,
            tolerance,
            servoj,
            payload_cog,
            tool_payload_cog,
            pick_yaw,
            place_yaw,
            lift_height,
            carry_clearance,
            object_height,
            object_size,
            max_lateral,
        }
    )
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct IntervalJs {
    t: f64,
    t_end: f64,
    first: usize,
    last: usize,
    phase: &'static str,
    reason: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    part: Option<&'static str>,
    message: String,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct WarningJs {
    #[serde(skip_serializing_if = "Option::is_none")]
    t: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    t_end: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    samples: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    singularity: Option<&'static str>,
    message: String,
}

#[derive(Serialize)]
struct EventsJs {
    #[serde(skip_serializing_if = "Option::is_none")]
    grasp: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    release: Option<f64>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SummaryJs<'a> {
    kind: &'static str,
    scale: f64,
    // The optional members are absent when unset (not own keys set to undefined), as the
    // `.d.ts` declares them: `"plane" in summary` tells the writing task from pick-and-place.
    #[serde(skip_serializing_if = "Option::is_none")]
    plane: Option<[f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translation: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    yaw: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pick: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    place: Option<[f64; 3]>,
    path_length: f64,
    source_time: [f64; 2],
    warnings: &'a [String],
}

fn flat<const N: usize>(rows: &[[f64; N]]) -> Vec<f64> {
    rows.iter().flatten().copied().collect()
}

#[wasm_bindgen(js_class = JointPath)]
impl JointPathHandle {
    /// Number of samples n (at the controller rate, or `rate`).
    #[wasm_bindgen(getter, js_name = sampleCount)]
    pub fn sample_count(&self) -> usize {
        self.path.len()
    }

    /// The robot's name (`"ur5"` or `"ur5e"`).
    #[wasm_bindgen(getter, unchecked_return_type = "Robot")]
    pub fn robot(&self) -> String {
        self.path.robot.name.to_owned()
    }

    /// Sample period (s).
    #[wasm_bindgen(getter)]
    pub fn dt(&self) -> f64 {
        self.path.dt
    }

    /// Duration (s), from the first sample to the last.
    #[wasm_bindgen(getter)]
    pub fn duration(&self) -> f64 {
        self.path.duration()
    }

    /// The largest slow-down of a move (≥ 1): each move (stroke, approach, transfer) is slowed by its own factor, only as much as the speed and acceleration limits need.
    #[wasm_bindgen(getter, js_name = timeScale)]
    pub fn time_scale(&self) -> f64 {
        self.path.time_scale
    }

    /// The IK branch of the first sample (0..7; constant along the path unless `freeBranch`).
    #[wasm_bindgen(getter, js_name = firstBranch)]
    pub fn first_branch(&self) -> u8 {
        self.path.first_branch()
    }

    /// The path's data for `JSON.stringify(path)`: `{ robot, dt, timeScale, times (n),
    /// joints (n rows of q1..q6, rad), warnings, summary, feasible, intervals }` (`feasible`
    /// is false for a path of `ur5PathPartial` / `planPickPlacePartial` with infeasible
    /// stretches, which `intervals` lists: such a path is for display, not for a robot).
    #[wasm_bindgen(js_name = toJSON, unchecked_return_type = "JointPathData")]
    pub fn to_plain(&self) -> Result<JsValue, JsError> {
        let data = js_sys::Object::new();
        let joints: Vec<Vec<f64>> = self.path.q.iter().map(|q| q.to_vec()).collect();
        let fields: [(&str, JsValue); 9] = [
            ("robot", self.robot().into()),
            ("dt", self.dt().into()),
            ("timeScale", self.time_scale().into()),
            ("times", to_js(&self.path.t)?),
            ("joints", to_js(&joints)?),
            ("warnings", self.warnings()?),
            ("summary", self.summary()?),
            ("feasible", self.intervals.is_empty().into()),
            ("intervals", self.intervals()?),
        ];
        for (key, value) in fields {
            // A fresh plain object: setting a field cannot fail.
            let _ = js_sys::Reflect::set(&data, &key.into(), &value);
        }
        Ok(data.into())
    }

    /// Sample times (s), length n, from 0.
    pub fn times(&self) -> Vec<f64> {
        self.path.t.clone()
    }

    /// Joint angles q1..q6 (rad), row-major n × 6.
    pub fn joints(&self) -> Vec<f64> {
        flat(&self.path.q)
    }

    /// Joint velocities (rad/s), row-major n × 6.
    pub fn velocities(&self) -> Vec<f64> {
        flat(&self.path.qd)
    }

    /// Joint accelerations (rad/s²), row-major n × 6.
    pub fn accelerations(&self) -> Vec<f64> {
        flat(&self.path.qdd)
    }

    /// TCP positions in the base frame (m), row-major n × 3.
    #[wasm_bindgen(js_name = tcpPositions)]
    pub fn tcp_positions(&self) -> Vec<f64> {
        flat(&self.path.tcp_position)
    }

    /// The phase of each sample: `"approach"`, `"task"`, `"retreat"`, `"grasp"` or `"release"`.
    #[wasm_bindgen(unchecked_return_type = "(\"approach\" | \"task\" | \"retreat\" | \"grasp\" | \"release\")[]")]
    pub fn phases(&self) -> Vec<String> {
        self.path.phase.iter().map(|p| p.name().to_owned()).collect()
    }

    /// Per sample, 1 where it is feasible and 0 where not (all 1 from `ur5Path`), length n.
    pub fn feasible(&self) -> Vec<u8> {
        self.feasible.iter().map(|&f| u8::from(f)).collect()
    }

    /// The infeasible runs (empty from `ur5Path`): `[{t, tEnd (s), first, last (sample
    /// indices), phase, reason: "unreachable" | "limit" | "clearance" | "speed", part (the
    /// joint or link; absent when the reason names none), message}]`.
    #[wasm_bindgen(unchecked_return_type = "PathInterval[]")]
    pub fn intervals(&self) -> Result<JsValue, JsError> {
        let v: Vec<IntervalJs> = self
            .intervals
            .iter()
            .map(|i| IntervalJs {
                t: i.t_start,
                t_end: i.t_end,
                first: i.samples[0],
                last: i.samples[1],
                phase: i.phase.name(),
                reason: i.reason.name(),
                part: i.part,
                message: i.message.clone(),
            })
            .collect();
        to_js(&v)
    }

    /// The IK branch of each sample, length n.
    pub fn branches(&self) -> Vec<u8> {
        self.path.branch.clone()
    }

    /// Peak |joint velocity| per joint (rad/s), 6 values.
    #[wasm_bindgen(js_name = peakVelocity)]
    pub fn peak_velocity(&self) -> Vec<f64> {
        self.path.peak_velocity.to_vec()
    }

    /// Peak |joint acceleration| per joint (rad/s²), 6 values.
    #[wasm_bindgen(js_name = peakAcceleration)]
    pub fn peak_acceleration(&self) -> Vec<f64> {
        self.path.peak_acceleration.to_vec()
    }

    /// The planning joint speed limits (rad/s), 6 values.
    #[wasm_bindgen(js_name = velocityLimit)]
    pub fn velocity_limit(&self) -> Vec<f64> {
        self.path.velocity_limit.to_vec()
    }

    /// What the path passed near and what was adjusted, at the times it happens:
    /// `[{t?, tEnd? (s), samples?, singularity?: "shoulder" | "elbow" | "wrist", message}]`
    /// (no times for a warning about the whole plan, such as the task mapping's).
    #[wasm_bindgen(unchecked_return_type = "PathWarning[]")]
    pub fn warnings(&self) -> Result<JsValue, JsError> {
        let w: Vec<WarningJs> = self
            .path
            .warnings
            .iter()
            .map(|w| WarningJs {
                t: w.span.map(|s| s.t_start),
                t_end: w.span.map(|s| s.t_end),
                samples: w.span.map(|s| s.samples),
                singularity: w.singularity.map(|s| s.name()),
                message: w.message.clone(),
            })
            .collect();
        to_js(&w)
    }

    /// Gripper events of a pick-and-place path (s): `{grasp, release}`, the end of the grasp
    /// wait and the start of the release wait (both absent on a writing path).
    #[wasm_bindgen(unchecked_return_type = "{ grasp?: number; release?: number }")]
    pub fn events(&self) -> Result<JsValue, JsError> {
        let p = &self.path;
        let grasp = p.phase.iter().rposition(|ph| *ph == Phase::Grasp).map(|i| p.t[i]);
        let release = p.phase.iter().position(|ph| *ph == Phase::Release).map(|i| p.t[i]);
        to_js(&EventsJs { grasp, release })
    }

    /// What the task mapping did: `{kind, scale (m per trajectory unit), plane?, translation?,
    /// yaw?, pick?, place? (m), pathLength (m), sourceTime: [t0, t1], warnings: string[]}`.
    #[wasm_bindgen(unchecked_return_type = "TaskSummary")]
    pub fn summary(&self) -> Result<JsValue, JsError> {
        let s = &self.path.task;
        to_js(&SummaryJs {
            kind: s.kind,
            scale: s.scale,
            plane: s.plane,
            translation: s.translation,
            yaw: s.yaw,
            pick: s.pick,
            place: s.place,
            path_length: s.path_length,
            source_time: s.source_time,
            warnings: &s.warnings,
        })
    }

    /// The path as text in `format`, as `mkt ur5 path --format` writes it, with the export
    /// options given to `ur5Path` (`servoLookahead`, `ros1`, `velocities`, `tolerance`,
    /// `waypoints`, `servoj`, ...): `"urscript"` (servoj stream; past 2 000 lines the
    /// decimated movel program unless `servoj`), `"urscript-cartesian"` (movel/movep), `"ros-json"`,
    /// `"ros-yaml"` (JointTrajectory), `"csv"` (t + six joints) or `"csv-rtde"`.
    pub fn export(&self, #[wasm_bindgen(unchecked_param_type = "ExportFormat")] format: &str) -> Result<String, JsError> {
        let format: ExportFormat = format.parse()?;
        self.check_exportable("JointPath.export")?;
        check_output_size("JointPath.export", self.path.len().checked_mul(64))?;
        Ok(self.options.export(&self.path, format)?)
    }

    /// Warnings about the export in `format`, as `mkt ur5 path` prints them: a URScript
    /// program over 2 000 lines (use `waypoints` or `tolerance`), a `payload` without
    /// `toolPayload`.
    #[wasm_bindgen(js_name = exportWarnings)]
    pub fn export_warnings(&self, #[wasm_bindgen(unchecked_param_type = "ExportFormat")] format: &str) -> Result<Vec<String>, JsError> {
        let format: ExportFormat = format.parse()?;
        self.check_exportable("JointPath.exportWarnings")?;
        check_output_size("JointPath.exportWarnings", self.path.len().checked_mul(64))?;
        let text = self.options.export(&self.path, format)?;
        Ok(self.options.export_warnings(&self.path, format, &text))
    }

    /// The `.meta.json` sidecar of an export in `format` (robot, rate, joint names, columns,
    /// limits), written beside the CSV formats by the CLI.
    #[wasm_bindgen(js_name = exportMeta)]
    pub fn export_meta(&self, #[wasm_bindgen(unchecked_param_type = "ExportFormat")] format: &str) -> Result<String, JsError> {
        let format: ExportFormat = format.parse()?;
        self.check_exportable("JointPath.exportMeta")?;
        Ok(self.options.export_meta(&self.path, format)?)
    }
}

impl JointPathHandle {
    /// Refuses every export of a path with infeasible stretches (`ur5PathPartial`,
    /// `planPickPlacePartial`), with the code `ur5Path` throws for the first one's reason.
    fn check_exportable(&self, what: &str) -> Result<(), JsError> {
        let Some(first) = self.intervals.first() else { return Ok(()) };
        Err(JsError::with_code(
            super::infeasible_code(first.reason),
            format!(
                "{what}: this path is infeasible in {} stretch(es), the first at t = {:.3}–{:.3} s ({}); it cannot be exported: move the stretch's points or plan with ur5Path",
                self.intervals.len(),
                first.t_start,
                first.t_end,
                first.message
            ),
        ))
    }
}

#[wasm_bindgen]
extern "C" {
    /// `PathOptions` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "PathOptions")]
    pub type PathOptionsJs;
}

#[wasm_bindgen(typescript_custom_section)]
const PATH_TYPES: &'static str = r#"
/**
 * Options of {@link ur5Path}: the flags of `mkt ur5 path` in camelCase, with the same defaults
 * (metres, radians, seconds). Poses are UR pose vectors `[x, y, z, rx, ry, rz]`.
 */
export interface PathOptions {
  /** `"ur5"` (default) or `"ur5e"`. */
  robot?: "ur5" | "ur5e";
  /** Sample rate (Hz), at most the controller's; `"auto"` (default) = 125 Hz UR5, 500 Hz UR5e. */
  rate?: number | "auto";
  /** Flange → TCP offset `[x, y, z]` or `[x, y, z, rx, ry, rz]`; default `[0, 0, 0.15]`. */
  tcp?: readonly number[];
  /** Mean TCP speed along the trajectory (m/s); default 0.05 writing, 0.15 pick-place. */
  speed?: number;
  /** Duration of the trajectory part (s), instead of `speed`. */
  duration?: number;
  /** Peak speed of pen down/up and approach/retreat moves (m/s); default 0.02 / 0.05. */
  approachSpeed?: number;
  /** Writing: plane pose in the base frame; default `[-0.45, -0.10, 0, 0, 0, 0]`. */
  plane?: readonly number[];
  /** Writing: letter height when fitting (m); default 0.10. */
  letterHeight?: number;
  /** Writing: largest letter width when fitting (m). */
  letterWidth?: number;
  /** Writing: fixed scale (m per trajectory unit) instead of fitting. */
  scale?: number;
  /** Writing: pen-up hover height (m); default 0.020. */
  hover?: number;
  /** Writing: extra pen depth (m); default 0. */
  press?: number;
  /** Writing: pen yaw (rad); default −π/2. */
  penYaw?: number;
  /** Pick-place: `"fit"` (default, into the comfortable box), `"as-is"` or `[x, y, z(, yaw)]`. */
  taskPose?: "fit" | "as-is" | readonly number[];
  /** Pick-place: grasp point in the trajectory's frame; default its first point. */
  pick?: readonly number[];
  /** Pick-place: release point in the trajectory's frame; default its last point. */
  place?: readonly number[];
  /** Pick-place: approach/retreat height above pick and place (m); default 0.10. */
  approachHeight?: number;
  /** Pick-place: approach and retreat moves; default `"auto"`. */
  addApproach?: "auto" | "on" | "off";
  /** Pick-place: gripper wait at grasp and release (s); default 0.5. */
  dwell?: number;
  /** Pick-place: gripper yaw (rad); default −π/2. */
  toolYaw?: number;
  /** IK branch of the first sample (0..7) or `"auto"` (default: nearest `seed`). */
  branch?: number | "auto";
  /** Allow branch changes along the path (default false). */
  freeBranch?: boolean;
  /** Joint vector (rad) the first sample is chosen near; default the tool-down home. */
  seed?: readonly number[];
  /** Fraction of the π rad/s joint speed limit to plan with; default 0.5. */
  vmaxScale?: number;
  /** Planning joint acceleration limit (rad/s²); default 1.4; above 5 needs `force`. */
  amax?: number;
  force?: boolean;
  /** Largest slow-down of a move before giving up; default 20. */
  maxTimeScale?: number;
  /** URScript servoj lookahead (s, 0.03–0.2; default 0.1) and gain (100–2000; default 300). */
  servoLookahead?: number;
  servoGain?: number;
  /** URScript without `def …():`/`end`, for a PolyScope Script node. */
  bodyOnly?: boolean;
  /** URScript program name; default `mktgmm_path`. */
  programName?: string;
  /** URScript lines for the grasp and the release. */
  graspScript?: string;
  releaseScript?: string;
  /** Cartesian URScript: waypoint spacing (m, default 0.003) and movep blend (m, default 0.001). */
  spacing?: number;
  blend?: number;
  /** ROS 1 time fields instead of ROS 2; point rate (Hz, default 50); first point time (s, default 3); frame_id. */
  ros1?: boolean;
  rosRate?: number;
  rosStart?: number;
  frameId?: string;
  /** CSV: add joint velocity columns. */
  velocities?: boolean;
  /** URScript gripper form: `"digital-out:N"` (standard digital output N, 0..7: True at the grasp, False at the release). */
  gripper?: string;
  /** URScript: mass of the carried object (kg), 0 or more; `set_target_payload` (UR5e) or `set_payload` (UR5) after the grasp and after the release. */
  payload?: number;
  /** URScript: mass of the tool alone (kg), as in the installation; default 0. */
  toolPayload?: number;
  /** URScript: a decimated, blended `movel` program of at most this many targets. */
  waypoints?: number;
  /** URScript: a decimated, blended `movel` program within this TCP tolerance (mm, 0.01–100). */
  tolerance?: number;
  /**
   * URScript: the servoj stream whatever its length. Without it (and without `waypoints` or
   * `tolerance`), a path whose servoj stream would be over 2 000 lines is exported as the
   * decimated `movel` program within 0.5 mm, its straight lines checked by the safety model.
   */
  servoj?: boolean;
  /** URScript: centre of gravity `[x, y, z]` (m, flange frame) of the tool with the carried object; default `[0, 0, 0]`. */
  payloadCog?: readonly number[];
  /** URScript: centre of gravity `[x, y, z]` (m, flange frame) of the tool alone; default `[0, 0, 0]`. */
  toolPayloadCog?: readonly number[];
  /** Pick-place: gripper yaw at the pick about the vertical (rad), on top of `toolYaw`; default 0. */
  pickYaw?: number;
  /** Pick-place: gripper yaw at the place (rad); the carry turns the shorter way; default 0. */
  placeYaw?: number;
  /** Pick-place: vertical lift-off above the pick and set-down above the place (m); default 0.05. */
  liftHeight?: number;
  /** Pick-place: clearance of the carried object above the table and both surfaces (m); default 0.02. */
  carryClearance?: number;
  /** Pick-place: height of the carried object (m), its bottom at the TCP; default 0.05. */
  objectHeight?: number;
  /** Pick-place: footprint of the carried object along tool x and y (m); default [0.05, 0.05]. */
  objectSize?: readonly [number, number] | readonly number[];
  /** Pick-place: bound of the carry's sideways excursion (m); default 0.15. */
  maxLateral?: number;
}

/** An export format of {@link JointPath.export}, as `mkt ur5 path --format` takes it. */
export type ExportFormat = "urscript" | "urscript-cartesian" | "ros-json" | "ros-yaml" | "csv" | "csv-rtde";

/** A path warning, at the time it happens. */
export interface PathWarning {
  /** Start (s) on the path's clock; absent for a warning about the whole plan (the task mapping's). */
  t?: number;
  /** End (s) on the path's clock; absent with `t`. */
  tEnd?: number;
  /** Number of samples concerned; absent with `t`. */
  samples?: number;
  /** The singularity passed near; absent for other warnings. */
  singularity?: "shoulder" | "elbow" | "wrist";
  /** What happened and what was done. */
  message: string;
}

/** An infeasible stretch of a joint path ({@link JointPath.intervals}). */
export interface PathInterval {
  /** Start (s) on the path's clock. */
  t: number;
  /** End (s). */
  tEnd: number;
  /** First sample index. */
  first: number;
  /** Last sample index. */
  last: number;
  /** The phase of the path it lies in. */
  phase: "approach" | "task" | "retreat" | "grasp" | "release";
  /** Why it is infeasible. */
  reason: "unreachable" | "limit" | "clearance" | "speed";
  /** The joint or link at fault; absent when the reason names none. */
  part?: string;
  /** What is wrong there, in words. */
  message: string;
}

/** A joint path's data (`JointPath.toJSON()`). */
export interface JointPathData {
  /** The robot. */
  robot: Robot;
  /** Sample period (s). */
  dt: number;
  /** The largest slow-down of a move (≥ 1). */
  timeScale: number;
  /** Sample times (s), n. */
  times: number[];
  /** Joint angles q1..q6 (rad), n rows of 6. */
  joints: number[][];
  /** Path warnings. */
  warnings: PathWarning[];
  /** What the task mapping did. */
  summary: TaskSummary;
  /** False for a path of `ur5PathPartial` / `planPickPlacePartial` with infeasible stretches: for display only. */
  feasible: boolean;
  /** Its infeasible stretches (empty when `feasible`). */
  intervals: PathInterval[];
}

/** A task of {@link ur5Path}. */
export type PathTask = "writing" | "pick-place";

/** What the task mapping did. */
export interface TaskSummary {
  /** The task. */
  kind: PathTask;
  /** Metres per trajectory unit. */
  scale: number;
  /** Writing: the plane pose `[x, y, z, rx, ry, rz]`. */
  plane?: number[];
  /** Pick-place: the translation applied (m). */
  translation?: number[];
  /** Pick-place: the yaw applied (rad). */
  yaw?: number;
  /** Pick-place: the grasp point (m). */
  pick?: number[];
  /** Pick-place: the release point (m). */
  place?: number[];
  /** Length of the TCP path (m). */
  pathLength: number;
  /** The trajectory's time span used, `[t0, t1]`. */
  sourceTime: number[];
  /** What the mapping adjusted. */
  warnings: string[];
}
"#;

/// Step 2 of `planPickPlace` / `planPickPlacePartial` (the package's entry runs step 1,
/// `_pickPlaceTransfer`, in the start module and passes its trajectory here): plans the joint
/// path of the transferred trajectory (`t`: n times, `mean`: row-major n × 3, m) for `pick` →
/// `place` with `options`, as the core's
/// [`crate::kinematics::pick_place::plan_pick_place`] does after its transfer (the options of
/// [`crate::kinematics::pick_place::pick_place_path_options`]). With `partial`, a path
/// infeasible in parts is returned (as [`ur5_path_partial`]), else thrown (as [`ur5_path`]).
/// `what` names the public call in error messages; `carry_warnings` (step 1's) join the path's.
// The arguments are the JS entry's call, one typed value each (a struct would be one more
// serde reader in the robot module).
#[allow(clippy::too_many_arguments)]
#[wasm_bindgen(js_name = _planPickPlacePath)]
pub fn plan_pick_place_path(
    what: &str,
    t: &[f64],
    mean: &[f64],
    pick: &[f64],
    place: &[f64],
    options: Option<PathOptionsJs>,
    partial: bool,
    carry_warnings: Option<Vec<String>>,
) -> Result<JointPathHandle, JsError> {
    let notes = carry_warnings.unwrap_or_default().into_iter().map(|message| crate::kinematics::PathWarning {
        span: None,
        singularity: None,
        message,
    });
    let (pick, place) = (super::point3(what, "pick", pick)?, super::point3(what, "place", place)?);
    let options = options.map_or(JsValue::UNDEFINED, Into::into);
    // A `taskPose` given as `"fit"` (the default, so the core cannot see it was given) would be
    // overridden by the as-is placement; `"as-is"` is what is used and is accepted.
    let task_pose_given = super::option_field(&options, "taskPose")?.is_some();
    let options = path_options(&format!("{what} options"), options)?;
    if task_pose_given && options.task_pose.0 != Placement::AsIs {
        return Err(crate::kinematics::pick_place::set_by_the_scene("taskPose").into());
    }
    if mean.len() != 3 * t.len() {
        return Err(js_error(format!("{what}: the trajectory holds {} numbers for {} times; give n × 3", mean.len(), t.len())));
    }
    let rows: Vec<Vec<f64>> = mean.chunks(3).map(<[f64]>::to_vec).collect();
    let opts = crate::kinematics::pick_place::pick_place_path_options(&options, pick, place)?;
    if partial {
        let mut partial = opts.plan_partial(TaskKind::PickPlace, t, &rows)?;
        partial.path.warnings.extend(notes);
        Ok(JointPathHandle { path: partial.path, options, feasible: partial.feasible, intervals: partial.intervals })
    } else {
        let mut path = opts.plan(TaskKind::PickPlace, t, &rows)?;
        path.warnings.extend(notes);
        let feasible = vec![true; path.len()];
        Ok(JointPathHandle { path, options, feasible, intervals: Vec::new() })
    }
}
