//! `mkt pick-place`: the app's pick-and-place pipeline in one command: the demonstrations
//! fitted (moved into the workspace, K = 6), the motion transferred to the pick and the place,
//! the carry planned (lift-off, carry clear of the surfaces, set-down; docs/safety.md) and the
//! joint path exported, with every option of `mkt ur5 path`.
//!
//! The options are `mkt ur5 path`'s own definitions ([`PathArgs`]): this command takes them
//! as they are, hides `--trajectory` and `--task` (it makes the trajectory, a pick and place)
//! and gives `--pick` / `--place` their pick-and-place form x,y,z[,yaw].

use std::path::PathBuf;

use clap::{Arg, ArgAction, ArgMatches, Args, Command, FromArgMatches};
use mkt_gmm::kinematics::pick_place::{pick_place_scene, plan_pick_place};
use mkt_gmm::transfer::Method;

use crate::flags::in_cli_words;
use crate::io::{read_demos, CliError, CliResult};
use crate::ur5::{path_options, write_planned, PathArgs};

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

/// Arguments of `mkt pick-place`.
#[derive(Debug)]
pub struct PickPlaceArgs {
    /// The demonstration files (3D; several files, several demonstrations).
    pub demos: Vec<PathBuf>,
    /// The pick.
    pub pick: PointYaw,
    /// The place.
    pub place: PointYaw,
    /// The transfer method.
    pub method: Method,
    /// Every option of `mkt ur5 path`.
    pub path: PathArgs,
}

/// The ids of `mkt ur5 path`'s own `--pick` / `--place` (x,y,z in the trajectory's frame),
/// hidden here under other names so that this command's `--pick` / `--place` take their place.
const HIDDEN: [(&str, &str); 2] = [("pick", "trajectory-pick"), ("place", "trajectory-place")];

impl Args for PickPlaceArgs {
    fn augment_args(cmd: Command) -> Command {
        let mut cmd = PathArgs::augment_args(cmd)
            .mut_arg("trajectory", |a| a.required(false).default_value("-").hide(true))
            .mut_arg("task", |a| a.required(false).default_value("pick-place").hide(true));
        for (id, long) in HIDDEN {
            cmd = cmd.mut_arg(id, |a| a.long(long).hide(true));
        }
        cmd.arg(
            Arg::new("demos")
                .long("demos")
                .value_name("FILE")
                .num_args(1..)
                .required(true)
                .value_parser(clap::value_parser!(PathBuf))
                .help("Demonstration files (3D: JSON, CSV or MATLAB .mat); several files are several demonstrations"),
        )
        .arg(
            Arg::new("pick_point")
                .long("pick")
                .value_name("X,Y,Z[,YAW]")
                .required(true)
                .allow_hyphen_values(true)
                .value_parser(parse_point_yaw)
                .help("Pick x,y,z[,yaw] in the base frame (m, rad): where the object stands; the grasp is there exactly"),
        )
        .arg(
            Arg::new("place_point")
                .long("place")
                .value_name("X,Y,Z[,YAW]")
                .required(true)
                .allow_hyphen_values(true)
                .value_parser(parse_point_yaw)
                .help("Place x,y,z[,yaw] in the base frame (m, rad): where the object is set down exactly"),
        )
        .arg(
            Arg::new("method")
                .long("method")
                .value_name("METHOD")
                .default_value("auto")
                .value_parser(parse_method)
                .action(ArgAction::Set)
                .help("Transfer method of the carry's horizontal shape (auto, mkt, mkt-similarity, direct, affine, promp)"),
        )
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl FromArgMatches for PickPlaceArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let path = PathArgs::from_arg_matches(m)?;
        let get = |id: &str| m.get_one::<PointYaw>(id).copied().expect("required");
        Ok(Self {
            demos: m.get_many::<PathBuf>("demos").map(|v| v.cloned().collect()).unwrap_or_default(),
            pick: get("pick_point"),
            place: get("place_point"),
            method: m.get_one::<Method>("method").copied().unwrap_or_default(),
            path,
        })
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// Runs `mkt pick-place`: nothing is written unless every step succeeds.
pub fn pick_place(a: &PickPlaceArgs) -> CliResult<()> {
    let mut options = path_options(&a.path);
    for (flag, given) in [("--trajectory-pick", options.pick.is_some()), ("--trajectory-place", options.place.is_some())] {
        if given {
            return Err(CliError::BadInput(format!("{flag}: not an option of `mkt pick-place`; give --pick and --place")));
        }
    }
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
    write_planned(&a.path, &options, &plan.path)
}
