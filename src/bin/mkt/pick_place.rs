//! `mkt pick-place`: the app's pick-and-place pipeline in one command: the demonstrations
//! fitted (moved into the workspace, K = 6), the motion transferred to the pick and the place,
//! the carry planned (lift-off, carry clear of the surfaces, set-down; docs/safety.md) and the
//! joint path exported, with every option of `mkt ur5 path`.
//!
//! The planning and export options are `mkt ur5 path`'s own definitions ([`PathOptionArgs`]);
//! `--pick` / `--place` take their pick-and-place form x,y,z[,yaw] (the base frame).

use std::path::PathBuf;

use clap::Args;
use mkt_gmm::kinematics::pick_place::{pick_place_scene, plan_pick_place};
use mkt_gmm::transfer::Method;

use crate::flags::in_cli_words;
use crate::io::{read_demos, CliError, CliResult};
use crate::ur5::PathOptionArgs;

/// A pick or a place: x,y,z (m) and an optional yaw (rad) about the vertical.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointYaw {
    /// The point (m, base frame).
    pub point: [f64; 3],
    /// The gripper's yaw there (rad), when given.
    pub yaw: Option<f64>,
}

fn parse_point_yaw(s: &str) -> Result<PointYaw, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("`{}` is not a finite number", v.trim())))
        .collect::<Result<_, _>>()?;
    match v.len() {
        3 | 4 => Ok(PointYaw { point: [v[0], v[1], v[2]], yaw: v.get(3).copied() }),
        n => Err(format!("{n} values given; expected x,y,z or x,y,z,yaw (m, rad)")),
    }
}

fn parse_method(s: &str) -> Result<Method, String> {
    Method::every()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("unknown method `{s}`; use one of {}", Method::every().map(Method::name).collect::<Vec<_>>().join(", ")))
}

/// Arguments of `mkt pick-place`: the demonstrations, the pick and the place, the method, and
/// every planning and export option of `mkt ur5 path` (one definition, [`PathOptionArgs`]).
#[derive(Debug, Args)]
pub struct PickPlaceArgs {
    /// Demonstration files (3D: JSON, CSV, MATLAB .mat or UR RTDE recordings); several files are several demonstrations.
    #[arg(long, value_name = "FILE", num_args = 1.., required = true)]
    pub demos: Vec<PathBuf>,
    /// Pick x,y,z[,yaw] in the base frame (m, rad): where the object stands; the grasp is there exactly.
    #[arg(long, value_name = "X,Y,Z[,YAW]", allow_hyphen_values = true, value_parser = parse_point_yaw)]
    pub pick: PointYaw,
    /// Place x,y,z[,yaw] in the base frame (m, rad): where the object is set down exactly.
    #[arg(long, value_name = "X,Y,Z[,YAW]", allow_hyphen_values = true, value_parser = parse_point_yaw)]
    pub place: PointYaw,
    /// Transfer method of the carry's horizontal shape (auto, mkt, mkt-similarity, direct, affine, promp, ...).
    #[arg(long, value_name = "METHOD", default_value = "auto", value_parser = parse_method)]
    pub method: Method,
    /// The planning and export options of `mkt ur5 path`.
    #[command(flatten)]
    pub export: PathOptionArgs,
}

/// Runs `mkt pick-place`: the files are checked first, and nothing is written unless every step
/// succeeds.
pub fn pick_place(a: &PickPlaceArgs) -> CliResult<()> {
    let inputs: Vec<(&str, &std::path::Path)> = a.demos.iter().map(|d| ("--demos", d.as_path())).collect();
    a.export.check_files(&inputs)?;
    let mut options = a.export.options(None, None);
    for (flag, yaw_flag, p, yaw) in
        [("--pick", "--pick-yaw", a.pick, &mut options.pick_yaw), ("--place", "--place-yaw", a.place, &mut options.place_yaw)]
    {
        if let Some(y) = p.yaw {
            if *yaw != 0.0 && *yaw != y {
                return Err(CliError::BadInput(format!("{flag} gives the yaw {y} and {yaw_flag} {}: give it once", *yaw)));
            }
            *yaw = y;
        }
    }
    let set = read_demos(&a.demos)?;
    let scene = pick_place_scene(&set).map_err(|e| CliError::BadInput(format!("--demos: {}", in_cli_words(&e.to_string()))))?;
    let plan = plan_pick_place(&scene, a.method, a.pick.point, a.place.point, &options)
        .map_err(|e| CliError::BadInput(in_cli_words(&e.to_string())))?;
    a.export.write(&options, &plan.path)
}
