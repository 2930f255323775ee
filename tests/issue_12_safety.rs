//! Issue 12, the safety model (docs/safety.md): the cases reported as tried, as regression
//! tests. Each one planned before with a link under the table (or accepted a bad input); now it
//! plans with every link clear of the table by the default 0.05 m, or is refused with the time
//! and the link named.
//!
//! Inputs: the built-in letter W (`data/letters/W.json`, demo 0, the `w.traj.json` of the
//! report is a reproduction of it), `data/pick-place/3D-cube-pick.json` demo 0 and a smooth
//! synthetic pick-and-place arc.

// 1.5707963 is the value the report typed on the command line (`--pen-yaw 1.5707963`).
#![allow(clippy::approx_constant)]

mod common;
use common::demo;

use mkt_gmm::kinematics::{
    plan_path, plan_path_safe, JointPath, KinematicsError, MotionParams, Placement, Pose, Robot, Safety, SafetyPlane, SampleProblem, Task,
    TaskParams, WritingParams, DEFAULT_LINK_MARGIN, MAX_PRESS, ROBOTS,
};

/// A smooth pick-and-place arc in the ds-opt (KUKA) frame of the shipped 3D demos: 200
/// samples over 3.5 s, lifting 0.18 m between a pick and a place 0.7 m apart (as in ur5_path).
fn arc() -> (Vec<f64>, Vec<f64>) {
    let n = 200;
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let u = s * s * (3.0 - 2.0 * s);
        t.push(3.5 * s);
        x.extend([-0.55 + 0.15 * u, -0.35 + 0.7 * u, 0.37 + 0.18 * (std::f64::consts::PI * s).sin()]);
    }
    (t, x)
}

fn writing_task(plane: [f64; 6], pen_yaw: f64) -> TaskParams {
    TaskParams {
        task: Task::Writing(WritingParams { plane: Pose::from_ur_pose(&plane), pen_yaw, ..WritingParams::default() }),
        ..TaskParams::writing()
    }
}

/// A planned path is clear; a refusal is the safety model's (or an unreachable stretch) and
/// names the time and the link.
fn clear_or_refused(r: Result<JointPath, KinematicsError>, what: &str) -> Option<JointPath> {
    match r {
        Ok(p) => {
            common::assert_links_clear(&p, DEFAULT_LINK_MARGIN);
            Some(p)
        }
        Err(e @ KinematicsError::Unsafe { .. }) => {
            let text = e.to_string();
            assert!(text.contains("t = ") && (text.contains("table") || text.contains("collide")), "{what}: {text}");
            None
        }
        Err(e @ KinematicsError::Unreachable { .. }) => {
            assert!(e.to_string().contains("t = "), "{what}: {e}");
            None
        }
        Err(e) => panic!("{what}: unexpected error {e}"),
    }
}

#[test]
fn pen_yaw_quarter_turn_no_longer_puts_the_elbow_under_the_table() {
    // Reported: `--pen-yaw 1.5707963` picked branch 6 with the elbow 11–15 cm below z = 0.
    let (t, x) = demo("letters/W.json", 0);
    for robot in ROBOTS {
        let task = writing_task([-0.45, -0.10, 0.0, 0.0, 0.0, 0.0], 1.5707963);
        let p = plan_path(&robot, &task, &MotionParams::default(), &t, &x).unwrap();
        let lowest = common::assert_links_clear(&p, DEFAULT_LINK_MARGIN);
        assert!(lowest >= DEFAULT_LINK_MARGIN, "{}: {lowest}", robot.name);
        // The branch chosen before (6, nearest the home seed), when asked for, is refused,
        // with the time and the link.
        let six = MotionParams { branch: Some(6), ..MotionParams::default() };
        match plan_path(&robot, &task, &six, &t, &x) {
            Err(e @ KinematicsError::Unsafe { .. }) => assert!(e.to_string().contains("upper arm (elbow)"), "{e}"),
            Err(e) => panic!("{}: {e}", robot.name),
            Ok(p) => panic!("{}: branch 6 planned, lowest {}", robot.name, common::assert_links_clear(&p, 0.0)),
        }
    }
}

#[test]
fn every_plane_and_pen_yaw_of_the_grid_is_clear_or_refused_with_the_link() {
    // Reported: 24 of 64 plane × pen-yaw combinations put a link under the table, among them
    // the default yaw with `--plane 0.45,0,0,0,0,0`. Grid: 8 plane origins on the table around
    // the base (radius 0.45 m, every 45°) × 8 pen yaws (every 45°), on the UR5.
    let (t, x) = demo("letters/W.json", 0);
    let mut planned = 0;
    for a in 0..8 {
        let angle = a as f64 * std::f64::consts::FRAC_PI_4;
        for y in 0..8 {
            let yaw = -std::f64::consts::PI + y as f64 * std::f64::consts::FRAC_PI_4;
            let task = writing_task([0.45 * angle.cos(), 0.45 * angle.sin(), 0.0, 0.0, 0.0, 0.0], yaw);
            let r = plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x);
            planned += usize::from(clear_or_refused(r, &format!("plane angle {angle:.2}, yaw {yaw:.2}")).is_some());
        }
    }
    // The default yaw on the plane at (0.45, 0, 0), as reported.
    let task = writing_task([0.45, 0.0, 0.0, 0.0, 0.0, 0.0], -std::f64::consts::FRAC_PI_2);
    assert!(clear_or_refused(plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x), "reported case").is_some());
    assert!(planned >= 32, "only {planned} of 64 combinations planned");
}

#[test]
fn the_reported_pick_place_task_pose_keeps_the_elbow_above_the_table() {
    // Reported: `--task-pose 0.97,-0.25,-0.33` gave an elbow at −0.10 m (on a path in the
    // demos' frame; the arc puts the TCP 0.04–0.22 m above the table there).
    let (t, x) = arc();
    let mut task = TaskParams::pick_place();
    if let Task::PickPlace(p) = &mut task.task {
        p.placement = Placement::Pose { translation: [0.97, -0.25, -0.33], yaw: 0.0 };
    }
    for robot in ROBOTS {
        let _ = clear_or_refused(plan_path(&robot, &task, &MotionParams::default(), &t, &x), robot.name);
    }
}

#[test]
fn press_beyond_the_maximum_and_planes_under_the_table_are_errors_naming_the_fix() {
    let (t, x) = demo("letters/W.json", 0);
    // `--press 0.3` drove the pen 0.30 m into the surface.
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        w.press = 0.3;
    }
    let e = plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x).unwrap_err();
    assert!(matches!(e, KinematicsError::InvalidParam { name: "press", .. }) && e.to_string().contains(&MAX_PRESS.to_string()), "{e}");
    // The largest press itself is fine.
    if let Task::Writing(w) = &mut task.task {
        w.press = MAX_PRESS;
    }
    plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x).unwrap();
    // A writing plane below the mounting plane.
    let e = plan_path(&Robot::UR5, &writing_task([-0.45, -0.10, -0.05, 0.0, 0.0, 0.0], -1.5707963), &MotionParams::default(), &t, &x)
        .unwrap_err();
    assert!(matches!(e, KinematicsError::InvalidParam { name: "plane", .. }) && e.to_string().contains("z ≥ 0"), "{e}");
    // A plane at z = 0 tilted so that half the letter is under the table.
    let e = plan_path(&Robot::UR5, &writing_task([-0.45, -0.10, 0.0, 0.5, 0.0, 0.0], -1.5707963), &MotionParams::default(), &t, &x)
        .unwrap_err();
    assert!(e.to_string().contains("below the mounting plane"), "{e}");
    // A pick-place pose that puts the path under the table.
    let (t3, x3) = demo("pick-place/3D-cube-pick.json", 0);
    let mut pp = TaskParams::pick_place();
    if let Task::PickPlace(p) = &mut pp.task {
        p.placement = Placement::Pose { translation: [0.97, -0.25, -0.6], yaw: 0.0 };
    }
    let e = plan_path(&Robot::UR5, &pp, &MotionParams::default(), &t3, &x3).unwrap_err();
    assert!(matches!(e, KinematicsError::InvalidParam { name: "taskPose", .. }) && e.to_string().contains("raise the task pose"), "{e}");
}

#[test]
fn an_impossible_clearance_is_refused_and_a_wall_is_respected() {
    let (t, x) = demo("letters/W.json", 0);
    let task = TaskParams::writing();
    let m = MotionParams::default();
    for margin in [-0.01, f64::NAN, 2.0] {
        let s = Safety { link_margin: margin, ..Safety::default() };
        let e = plan_path_safe(&Robot::UR5, &task, &m, &s, &t, &x).unwrap_err();
        assert!(matches!(e, KinematicsError::InvalidParam { name: "linkClearance", .. }), "{e}");
    }
    // A clearance no branch can keep over a letter on the table: refused, with time and link.
    let s = Safety { link_margin: 0.3, ..Safety::default() };
    let e = plan_path_safe(&Robot::UR5, &task, &m, &s, &t, &x).unwrap_err();
    let KinematicsError::Unsafe { samples, .. } = &e else { panic!("{e}") };
    assert!(samples.iter().all(|s| matches!(s.problem, SampleProblem::Clearance(_))));
    assert!(e.to_string().contains("t = 0.000"), "{e}");
    // A wall 0.2 m behind the base (free side towards the letter at x < 0): the letter at
    // x ≈ −0.45 plans, and no sample puts a link through the wall.
    let wall = SafetyPlane::new([0.2, 0.0, 0.0], [-1.0, 0.0, 0.0]).unwrap();
    let s = Safety { planes: vec![wall], ..Safety::default() };
    let p = plan_path_safe(&Robot::UR5, &task, &m, &s, &t, &x).unwrap();
    for q in &p.q {
        assert_eq!(s.check(&p.robot, q, &p.tcp), None);
    }
    // A wall across the letter is refused sample by sample.
    let across = SafetyPlane::new([-0.40, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    let s = Safety { planes: vec![across], ..Safety::default() };
    let e = plan_path_safe(&Robot::UR5, &task, &m, &s, &t, &x).unwrap_err();
    assert!(e.to_string().contains("safety plane 1"), "{e}");
}

#[cfg(not(target_arch = "wasm32"))] // runs the native `mkt` binary (tempfile is a native dev-dependency)
#[test]
fn the_cli_refuses_unsafe_input_with_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::root().join("data/letters/W.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let traj = dir.path().join("w.traj.json");
    std::fs::write(&traj, serde_json::json!({"t": v["demos"][0]["t"], "x": v["demos"][0]["x"]}).to_string()).unwrap();
    let out_file = dir.path().join("out.script");
    let (traj_s, out_s) = (traj.to_str().unwrap(), out_file.to_str().unwrap());
    let cases: [(Vec<&str>, &str); 5] = [
        (vec!["--press", "0.3"], "largest press"),
        (vec!["--plane=-0.45,-0.10,-0.05,0,0,0"], "below the mounting plane"),
        (vec!["--link-clearance", "0.3"], "break the safety model"),
        (vec!["--link-clearance=-1"], "link-clearance"),
        (vec!["--safety-plane=-0.40,0,0,1,0,0"], "safety plane 1"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["ur5", "path", "--trajectory", traj_s, "--task", "writing", "--out", out_s];
        args.extend(extra.iter().copied());
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mkt")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out_file.exists(), "{extra:?}: output written");
    }
    // The reported pen yaw now plans, on a branch other than 6.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mkt"))
        .args(["ur5", "path", "--trajectory", traj_s, "--task", "writing", "--pen-yaw", "1.5707963", "--out", out_s])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("branch 6"));
}
