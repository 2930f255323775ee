//! UR5 / UR5e kinematics from JS: forward kinematics ([`ur5_fk`]), every closed-form IK
//! solution with its branch ([`ur5_ik`]), singularity measures by kind ([`ur5_singularities`]),
//! the link frames for drawing the arm ([`ur5_link_frames`]), the robot's data
//! ([`ur5_robot`]). (3D demos moved into the workspace, `fitDemosToWorkspace`, are in the start
//! module: [`super::pick_place`].)
//!
//! Units: metres, radians, seconds. Poses cross as row-major 4×4 matrices (`Float64Array(16)`,
//! entry (r, c) at `4r + c`, last row `0 0 0 1`); `ur5Ik` also takes the top 3 rows (12 values),
//! as `mkt ur5 ik --pose` does. Robots are named `"ur5"` (CB3) or `"ur5e"`.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::{check_finite, js_error, read_options, to_js, JsError};
use crate::kinematics::options::TcpOffset;
use crate::kinematics::singularity::jacobian_determinant;
use crate::kinematics::{fk, ik, link_frames, proximity, robot_by_name, Pose, Robot, SingularityThresholds};

/// Six joint angles (rad), finite.
pub(crate) fn joints(what: &str, q: &[f64]) -> Result<[f64; 6], JsError> {
    let q6: [f64; 6] =
        q.try_into().map_err(|_| js_error(format!("{what}: q has {} values; give the 6 joint angles q1..q6 in radians", q.len())))?;
    check_finite(&format!("{what}: q"), q, 6)?;
    Ok(q6)
}

fn robot_named(name: &str) -> Result<Robot, JsError> {
    Ok(robot_by_name(name)?)
}

fn pose_rows(p: &Pose) -> Vec<f64> {
    p.to_rows().into_iter().flatten().collect()
}

/// A pose from 12 (top 3 rows) or 16 (4×4, last row 0 0 0 1) row-major values.
fn pose_from(what: &str, values: &[f64]) -> Result<Pose, JsError> {
    check_finite(&format!("{what}: pose"), values, 4)?;
    match values.len() {
        12 => {}
        16 => {
            let last = &values[12..];
            if last != [0.0, 0.0, 0.0, 1.0] {
                return Err(js_error(format!(
                    "{what}: the last row of the 4×4 pose is {last:?}; a rigid transform ends with [0, 0, 0, 1]"
                )));
            }
        }
        n => {
            return Err(js_error(format!(
                "{what}: pose has {n} values; give the 4×4 matrix row-major (16) or its top 3 rows (12: r00,r01,r02,x,r10,…,z)"
            )))
        }
    }
    let mut top = [0.0; 12];
    top.copy_from_slice(&values[..12]);
    Ok(Pose::from_row_major_3x4(&top)?)
}

/// The options of `ur5Fk` and `ur5Ik`.
#[derive(Debug, Default)]
struct KinematicsOptions {
    tcp: Option<TcpOffset>,
    q6: Option<f64>,
}

impl KinematicsOptions {
    fn read(what: &str, value: Option<Ur5OptionsJs>, fields: &[&str]) -> Result<Self, JsError> {
        let o = read_options!("invalid_options", what, value.map_or(JsValue::UNDEFINED, Into::into), fields, Self { tcp, q6 })?;
        if let Some(tcp) = &o.tcp {
            check_finite(&format!("{what}: tcp"), &tcp.0, 6)?;
        }
        Ok(o)
    }

    fn tcp(&self) -> Option<Pose> {
        self.tcp.map(|t| Pose::from_ur_pose(&t.0))
    }
}

/// Forward kinematics: the base → flange pose at joint angles `q` (6 values, rad), as a
/// row-major 4×4 matrix (`Float64Array(16)`, metres). With `options.tcp` (`[x, y, z]` or
/// `[x, y, z, rx, ry, rz]`, the flange → TCP offset) it is the base → TCP pose.
///
/// Throws on an unknown robot, a `q` that is not 6 finite numbers, or a bad option.
#[wasm_bindgen(js_name = ur5Fk)]
pub fn ur5_fk(
    #[wasm_bindgen(unchecked_param_type = "Robot")] robot: &str,
    q: &[f64],
    options: Option<Ur5OptionsJs>,
) -> Result<Vec<f64>, JsError> {
    let robot = robot_named(robot)?;
    let q = joints("ur5Fk", q)?;
    let o = KinematicsOptions::read("ur5Fk options", options, &["tcp"])?;
    let flange = fk(&robot.dh, &q);
    Ok(pose_rows(&o.tcp().map_or(flange, |tcp| flange.then(&tcp))))
}

/// One IK solution.
#[derive(Serialize)]
struct SolutionJs {
    branch: u8,
    q: [f64; 6],
}

/// A branch without a solution.
#[derive(Serialize)]
struct FailureJs {
    branch: u8,
    reason: &'static str,
}

#[derive(Serialize)]
struct IkJs {
    solutions: Vec<SolutionJs>,
    unsolved: Vec<FailureJs>,
}

/// Closed-form inverse kinematics: every solution (up to 8) of the base → flange `pose`
/// (row-major 4×4, 16 values, or its top 3 rows, 12 values; metres), each with its branch index
/// 4·shoulder + 2·wrist + elbow (UR5.md §4), and the branches without one with the reason.
///
/// `options` (optional): `q6` the wrist-3 angle (rad) used at an exact wrist singularity, where
/// q6 is free (default 0); `tcp` the flange → TCP offset, when `pose` is the TCP's pose.
///
/// Returns `{solutions: [{branch, q: [6 angles in (−π, π]]}], unsolved: [{branch, reason}]}`;
/// an unreachable pose gives no solutions (not an error). Throws on a pose that is not a
/// rigid transform (the message says what is wrong with it).
#[wasm_bindgen(js_name = ur5Ik)]
pub fn ur5_ik(
    #[wasm_bindgen(unchecked_param_type = "Robot")] robot: &str,
    pose: &[f64],
    options: Option<Ur5OptionsJs>,
) -> Result<IkResultJs, JsError> {
    let robot = robot_named(robot)?;
    let target = pose_from("ur5Ik", pose)?;
    let o = KinematicsOptions::read("ur5Ik options", options, &["q6", "tcp"])?;
    let q6 = o.q6.unwrap_or(0.0);
    if !q6.is_finite() {
        return Err(js_error("ur5Ik options: q6 is not a finite number"));
    }
    let flange = o.tcp().map_or(target, |tcp| target.then(&tcp.inverse()));
    let sols = ik(&robot.dh, &flange, q6);
    let solutions = sols.iter().map(|s| SolutionJs { branch: s.branch, q: s.q }).collect();
    let unsolved = (0..8u8).filter_map(|b| sols.branch(b).err().map(|reason| FailureJs { branch: b, reason: reason.describe() })).collect();
    Ok(to_js(&IkJs { solutions, unsolved })?.into())
}

/// Singularity thresholds as JS gives them.
#[derive(Debug, Default)]
struct ThresholdOptions {
    wrist: Option<f64>,
    elbow: Option<f64>,
    shoulder: Option<f64>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SingularityJs {
    kinds: Vec<&'static str>,
    sin_q3: f64,
    sin_q5: f64,
    shoulder_margin: f64,
    shoulder_r: f64,
    jacobian_determinant: f64,
}

/// How near joint vector `q` (6 values, rad) is to each singularity (UR5.md §5): `kinds` lists
/// those under the thresholds (`"shoulder"`, `"elbow"`, `"wrist"`), with the measures |sin q3|
/// (elbow), |sin q5| (wrist) and ρ − d4 (m, shoulder) as `sinQ3`, `sinQ5`, `shoulderMargin`,
/// plus the shoulder factor `shoulderR` (m) and the Jacobian determinant.
///
/// `thresholds` (optional): `{wrist, elbow, shoulder}`, default 0.10, 0.10 and 0.05 m.
#[wasm_bindgen(js_name = ur5Singularities)]
pub fn ur5_singularities(
    #[wasm_bindgen(unchecked_param_type = "Robot")] robot: &str,
    q: &[f64],
    thresholds: Option<SingularityThresholdsJs>,
) -> Result<SingularityReportJs, JsError> {
    let robot = robot_named(robot)?;
    let q = joints("ur5Singularities", q)?;
    let t = read_options!(
        "invalid_options",
        "ur5Singularities thresholds",
        thresholds.map_or(JsValue::UNDEFINED, Into::into),
        &["wrist", "elbow", "shoulder"],
        ThresholdOptions { wrist, elbow, shoulder }
    )?;
    let d = SingularityThresholds::default();
    let th = SingularityThresholds {
        wrist: t.wrist.unwrap_or(d.wrist),
        elbow: t.elbow.unwrap_or(d.elbow),
        shoulder_m: t.shoulder.unwrap_or(d.shoulder_m),
    };
    th.validate().map_err(|e| JsError::with_code("invalid_options", format!("ur5Singularities thresholds: {e}")))?;
    let p = proximity(&robot.dh, &q);
    let out = SingularityJs {
        kinds: p.kinds(&th).map(|k| k.name()).collect(),
        sin_q3: p.sin_q3,
        sin_q5: p.sin_q5,
        shoulder_margin: p.shoulder_margin,
        shoulder_r: p.shoulder_r,
        jacobian_determinant: jacobian_determinant(&robot.dh, &q),
    };
    Ok(to_js(&out)?.into())
}

/// The frames of the arm's links at joint angles `q` (6 values, rad), for drawing it:
/// 7 row-major 4×4 matrices one after another (`Float64Array(112)`): the base, then the frame
/// whose z axis is joint i+1's axis for i = 1..5, and last the flange (equal to `ur5Fk`).
#[wasm_bindgen(js_name = ur5LinkFrames)]
pub fn ur5_link_frames(#[wasm_bindgen(unchecked_param_type = "Robot")] robot: &str, q: &[f64]) -> Result<Vec<f64>, JsError> {
    let robot = robot_named(robot)?;
    let q = joints("ur5LinkFrames", q)?;
    Ok(link_frames(&robot.dh, &q).iter().flat_map(pose_rows).collect())
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct RobotJs {
    name: &'static str,
    label: &'static str,
    dh: DhJs,
    lower: [f64; 6],
    upper: [f64; 6],
    velocity: [f64; 6],
    step_time: f64,
    rate_hz: f64,
    joint_names: [&'static str; 6],
    ros_joint_names: [&'static str; 6],
    home: [f64; 6],
}

#[derive(Serialize)]
struct DhJs {
    d1: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    d5: f64,
    d6: f64,
}

/// The robot's data: `{name, label, dh: {d1, a2, a3, d4, d5, d6} (m, standard DH), lower,
/// upper (joint limits, rad), velocity (rad/s), stepTime (s), rateHz, jointNames,
/// rosJointNames, home (the tool-down home posture, rad)}`.
#[wasm_bindgen(js_name = ur5Robot)]
pub fn ur5_robot(#[wasm_bindgen(unchecked_param_type = "Robot")] robot: &str) -> Result<RobotInfoJs, JsError> {
    let r = robot_named(robot)?;
    let dh = DhJs { d1: r.dh.d1, a2: r.dh.a2, a3: r.dh.a3, d4: r.dh.d4, d5: r.dh.d5, d6: r.dh.d6 };
    let out = RobotJs {
        name: r.name,
        label: r.label,
        dh,
        lower: r.limits.lower,
        upper: r.limits.upper,
        velocity: r.limits.velocity,
        step_time: r.step_time,
        rate_hz: r.rate_hz(),
        joint_names: crate::kinematics::JOINT_NAMES,
        ros_joint_names: crate::kinematics::ROS_JOINT_NAMES,
        home: crate::kinematics::HOME,
    };
    Ok(to_js(&out)?.into())
}

#[wasm_bindgen]
extern "C" {
    /// `Ur5Options` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "Ur5Options")]
    pub type Ur5OptionsJs;
    /// `IkResult` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "IkResult")]
    pub type IkResultJs;
    /// `SingularityThresholds` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "SingularityThresholds")]
    pub type SingularityThresholdsJs;
    /// `SingularityReport` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "SingularityReport")]
    pub type SingularityReportJs;
    /// `RobotInfo` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "RobotInfo")]
    pub type RobotInfoJs;
}

#[wasm_bindgen(typescript_custom_section)]
const UR5_TYPES: &'static str = r#"
/** A robot the kinematics know. */
export type Robot = "ur5" | "ur5e";

/** Options of {@link ur5Fk} (`tcp`) and {@link ur5Ik} (`tcp`, `q6`). */
export interface Ur5Options {
  /** Flange → TCP offset: `[x, y, z]` (m) or `[x, y, z, rx, ry, rz]` (rotation vector, rad). */
  tcp?: readonly number[];
  /** IK only: the free wrist-3 angle (rad) at an exact wrist singularity (default 0). */
  q6?: number;
}

/** One IK solution: its branch 4·shoulder + 2·wrist + elbow (0..7) and q1..q6 in (−π, π]. */
export interface IkSolution {
  /** 4·shoulder + 2·wrist + elbow, 0..7. */
  branch: number;
  /** q1..q6 (rad). */
  q: number[];
}

/** Every IK solution of a pose, and the branches without one. */
export interface IkResult {
  /** Every solution found (up to 8). */
  solutions: IkSolution[];
  /** The branches without a solution, and why. */
  unsolved: {
    /** The branch, 0..7. */
    branch: number;
    /** Why it has no solution. */
    reason: string;
  }[];
}

/** Singularity warning thresholds (UR5.md §5). */
export interface SingularityThresholds {
  /** |sin q5| below this is near the wrist singularity (default 0.10). */
  wrist?: number;
  /** |sin q3| below this is near the elbow singularity (default 0.10). */
  elbow?: number;
  /** ρ − d4 below this many metres is near the shoulder singularity (default 0.05). */
  shoulder?: number;
}

/** How near a joint vector is to each singularity. */
export interface SingularityReport {
  /** The kinds under the thresholds, in the order shoulder, elbow, wrist. */
  kinds: ("shoulder" | "elbow" | "wrist")[];
  /** sin q3: 0 at the elbow singularity. */
  sinQ3: number;
  /** sin q5: 0 at the wrist singularity. */
  sinQ5: number;
  /** ρ − d4 (m): the wrist centre's distance outside the shoulder cylinder. */
  shoulderMargin: number;
  /** a2 c2 + a3 c23 + d5 s234 (m). */
  shoulderR: number;
  /** det J of the 6 × 6 geometric Jacobian: 0 at any singularity. */
  jacobianDeterminant: number;
}

/** A robot's kinematic data (metres, radians, seconds). */
export interface RobotInfo {
  /** `"ur5"` or `"ur5e"`. */
  name: Robot;
  /** A name for people, e.g. "UR5e". */
  label: string;
  /** The DH parameters (m). */
  dh: {
    /** Base height d1. */
    d1: number;
    /** Upper arm length a2 (negative in UR's convention). */
    a2: number;
    /** Forearm length a3 (negative in UR's convention). */
    a3: number;
    /** Shoulder offset d4. */
    d4: number;
    /** Wrist 2 offset d5. */
    d5: number;
    /** Flange offset d6. */
    d6: number;
  };
  /** Lower joint limits (rad), 6 values. */
  lower: number[];
  /** Upper joint limits (rad), 6 values. */
  upper: number[];
  /** Joint speed limits (rad/s), 6 values. */
  velocity: number[];
  /** Controller step (s). */
  stepTime: number;
  /** Controller rate (Hz). */
  rateHz: number;
  /** Joint names as UR labels them. */
  jointNames: string[];
  /** Joint names as the ROS driver does. */
  rosJointNames: string[];
  /** The tool-down home joint vector (rad). */
  home: number[];
}
"#;
