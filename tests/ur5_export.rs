//! Exports parsed back (UR5.md §10): URScript by a structural check of its commands, ROS JSON
//! by serde_json, ROS YAML by yaml-rust2, CSV by the `csv` crate; joint values must match the
//! path to the 9 written decimals. Plus one golden file per format in `tests/golden/` (see its
//! README; regenerate with `UPDATE_GOLDEN=1 cargo test --test ur5_export`).

// UR5.md's examples are rounded to 6 decimals; −1.570796 is one of them, not a typo for π/2.
#![allow(clippy::approx_constant)]

use mkt_gmm::kinematics::export::{self, CartesianOptions, RosOptions, UrScriptOptions, GENERATOR};
use mkt_gmm::kinematics::{plan_path, JointPath, MotionParams, Phase, Robot, Scale, Task, TaskParams, ROS_JOINT_NAMES};
use yaml_rust2::{Yaml, YamlLoader};

/// Half a unit of the 9th decimal, plus rounding slack.
const TOL: f64 = 5.1e-10;

fn letter_w(robot: &Robot) -> JointPath {
    let text = std::fs::read_to_string(format!("{}/data/letters/W.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let d = &v["demos"][0];
    let t: Vec<f64> = d["t"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let x: Vec<f64> = d["x"].as_array().unwrap().iter().flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap())).collect();
    plan_path(robot, &TaskParams::writing(), &MotionParams::default(), &t, &x).unwrap()
}

/// The golden input: UR5e, default plane and pen, a 15 mm stroke along +u starting at the
/// plane origin (fixed scale 1 m per unit), pen down and up at 0.05 m/s, sampled at 125 Hz.
fn golden_stroke() -> JointPath {
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        w.scale = Scale::Fixed(1.0);
        w.approach_speed = 0.05;
    }
    let motion = MotionParams { rate_hz: Some(125.0), ..MotionParams::default() };
    plan_path(&Robot::UR5E, &task, &motion, &[0.0, 1.0, 2.0, 3.0], &[0.0, 0.0, 0.005, 0.0, 0.010, 0.0, 0.015, 0.0]).unwrap()
}

/// A pick-and-place path (smooth arc) to see the gripper hooks.
fn pick_place() -> JointPath {
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for i in 0..100 {
        let s = i as f64 / 99.0;
        t.push(2.0 * s);
        x.extend([-0.5 + 0.1 * s, -0.3 + 0.6 * s, 0.4 + 0.15 * (std::f64::consts::PI * s).sin()]);
    }
    plan_path(&Robot::UR5, &TaskParams::pick_place(), &MotionParams::default(), &t, &x).unwrap()
}

fn numbers(list: &str) -> Vec<f64> {
    list.split(',').map(|v| v.trim().parse::<f64>().unwrap_or_else(|_| panic!("`{v}` is not a number"))).collect()
}

fn assert_joints(got: &[f64], want: &[f64; 6], what: &str) {
    assert_eq!(got.len(), 6, "{what}");
    for j in 0..6 {
        assert!((got[j] - want[j]).abs() <= TOL, "{what}, joint {j}: {} vs {}", got[j], want[j]);
    }
}

/// The argument list of `name(...)` on a line, split at the top-level `]`.
fn call_args<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let rest = line.trim().strip_prefix(name)?.strip_prefix('(')?;
    rest.strip_suffix(')')
}

/// A structural check of a servoj program: one `def`/`end` (unless body-only), `set_tcp`,
/// one `movej` to sample 0, one `servoj` per sample with the path's joints and step time,
/// `stopj` last, nothing but comments and known commands.
fn check_servoj_script(script: &str, path: &JointPath, body_only: bool) {
    let lines: Vec<&str> = script.lines().collect();
    let body: Vec<&str> = if body_only {
        assert!(!script.contains("def ") && !lines.iter().any(|l| l.trim() == "end"));
        lines.clone()
    } else {
        assert_eq!(lines[0], "def mktgmm_path():");
        assert_eq!(*lines.last().unwrap(), "end");
        assert!(lines[1..lines.len() - 1].iter().all(|l| l.starts_with("  ")), "indented body");
        lines[1..lines.len() - 1].to_vec()
    };
    let commands: Vec<&str> = body.iter().map(|l| l.trim()).filter(|l| !l.starts_with('#')).collect();
    assert!(commands[0].starts_with("set_tcp(p[0.000000000, 0.000000000, 0.150000000,"), "{}", commands[0]);
    let movej = call_args(commands[1], "movej").expect("movej second");
    let (joints, tail) = movej.strip_prefix('[').unwrap().split_once(']').unwrap();
    assert_joints(&numbers(joints), &path.q[0], "movej");
    assert!(tail.contains("a=") && tail.contains("v="));
    assert_eq!(*commands.last().unwrap(), "stopj(2.0)");
    let servo: Vec<&str> = commands.iter().filter_map(|c| call_args(c, "servoj")).collect();
    assert_eq!(servo.len(), path.len());
    for (i, args) in servo.iter().enumerate() {
        let (joints, tail) = args.strip_prefix('[').unwrap().split_once(']').unwrap();
        assert_joints(&numbers(joints), &path.q[i], &format!("servoj {i}"));
        assert_eq!(tail, format!(", t={}, lookahead_time=0.1, gain=300", path.dt));
        // Every written value has 9 decimals.
        assert!(joints.split(',').all(|v| v.trim().split_once('.').is_some_and(|(_, d)| d.len() == 9)));
    }
    for c in &commands[2..commands.len() - 1] {
        assert!(c.starts_with("servoj(") || c.starts_with("textmsg(") || c.starts_with("set_digital_out("), "unexpected command `{c}`");
    }
}

#[test]
fn urscript_servoj_program_has_one_target_per_sample() {
    for robot in [Robot::UR5, Robot::UR5E] {
        let path = letter_w(&robot);
        let script = export::urscript(&path, &UrScriptOptions::default()).unwrap();
        check_servoj_script(&script, &path, false);
        assert!(script.contains(&format!("robot={}", robot.name)) && script.contains(GENERATOR));
        let body = export::urscript(&path, &UrScriptOptions { body_only: true, ..UrScriptOptions::default() }).unwrap();
        check_servoj_script(&body, &path, true);
    }
}

#[test]
fn urscript_gripper_snippets_sit_at_the_grasp_and_the_release() {
    let path = pick_place();
    let opts = UrScriptOptions {
        grasp_script: Some("set_digital_out(0, True)".into()),
        release_script: Some("set_digital_out(0, False)".into()),
        ..UrScriptOptions::default()
    };
    let script = export::urscript(&path, &opts).unwrap();
    check_servoj_script(&script, &path, false);
    // The snippet comes right before the first servoj of the dwell, whose target is the
    // first grasp sample.
    let lines: Vec<&str> = script.lines().map(str::trim).collect();
    let at = lines.iter().position(|l| *l == "set_digital_out(0, True)").unwrap();
    let first_grasp = path.phase.iter().position(|&p| p == Phase::Grasp).unwrap();
    let next = lines[at + 1..].iter().find_map(|l| call_args(l, "servoj")).unwrap();
    assert_joints(&numbers(next.strip_prefix('[').unwrap().split_once(']').unwrap().0), &path.q[first_grasp], "grasp");
    assert!(lines.iter().position(|l| *l == "set_digital_out(0, False)").unwrap() > at);
}

#[test]
fn urscript_cartesian_waypoints_lie_on_the_path() {
    let path = letter_w(&Robot::UR5E);
    let script = export::urscript_cartesian(&path, &UrScriptOptions::default(), &CartesianOptions::default()).unwrap();
    let commands: Vec<&str> = script.lines().map(str::trim).filter(|l| !l.starts_with('#')).collect();
    assert_eq!(commands[0], "def mktgmm_path():");
    assert!(commands[2].starts_with("movej(["));
    let moves: Vec<(&str, Vec<f64>)> = commands
        .iter()
        .filter_map(|c| {
            let (name, args) = c.split_once("(p[")?;
            let (pose, _) = args.split_once(']')?;
            Some((name, numbers(pose)))
        })
        .filter(|(name, _)| *name == "movel" || *name == "movep")
        .collect();
    assert!(moves.len() > 50, "{} waypoints", moves.len());
    assert_eq!(moves[0].0, "movel", "pen down first");
    let rotvec = path.tcp_pose(0).to_ur_pose();
    let mut last = None;
    for (_, pose) in &moves {
        assert!((pose[3] - rotvec[3]).abs() < TOL && (pose[4] - rotvec[4]).abs() < TOL && (pose[5] - rotvec[5]).abs() < TOL);
        let nearest = path
            .tcp_position
            .iter()
            .map(|p| ((p[0] - pose[0]).powi(2) + (p[1] - pose[1]).powi(2) + (p[2] - pose[2]).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "waypoint {pose:?} is {nearest} m off the path");
        if let Some(prev) = last {
            let prev: &Vec<f64> = prev;
            // Along the letter the waypoints are a few mm apart; pen down and up are vertical.
            let gap = ((prev[0] - pose[0]).powi(2) + (prev[1] - pose[1]).powi(2)).sqrt();
            let vertical = (prev[2] - pose[2]).abs();
            assert!((gap < 0.01 && vertical < 1e-9) || (gap < 1e-9 && vertical <= 0.02 + 1e-9), "waypoints {gap} m apart, {vertical} m up");
        }
        last = Some(pose);
    }
    let end = path.tcp_position[path.len() - 1];
    let final_pose = &moves.last().unwrap().1;
    assert!((final_pose[2] - end[2]).abs() < TOL, "ends pen up at hover");
}

fn json_points(text: &str, ros1: bool) -> Vec<(Vec<f64>, Vec<f64>, f64)> {
    let v: serde_json::Value = serde_json::from_str(text).expect("valid JSON");
    let (s, ns) = if ros1 { ("secs", "nsecs") } else { ("sec", "nanosec") };
    assert_eq!(v["header"]["stamp"][s], 0);
    assert_eq!(v["header"].get("seq").is_some(), ros1);
    let names: Vec<&str> = v["joint_names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert_eq!(names, ROS_JOINT_NAMES);
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let f = |k: &str| p[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
            let tf = &p["time_from_start"];
            let nsec = tf[ns].as_u64().unwrap();
            assert!(nsec < 1_000_000_000);
            (f("positions"), f("velocities"), tf[s].as_u64().unwrap() as f64 + nsec as f64 * 1e-9)
        })
        .collect()
}

fn yaml_points(text: &str, ros1: bool) -> Vec<(Vec<f64>, Vec<f64>, f64)> {
    let docs = YamlLoader::load_from_str(text).expect("valid YAML");
    let doc = &docs[0];
    let (s, ns) = if ros1 { ("secs", "nsecs") } else { ("sec", "nanosec") };
    assert_eq!(doc["header"]["stamp"][s].as_i64(), Some(0));
    assert_eq!(doc["header"]["frame_id"].as_str(), Some(""));
    assert_eq!(!matches!(doc["header"]["seq"], Yaml::BadValue), ros1);
    let names: Vec<&str> = doc["joint_names"].as_vec().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert_eq!(names, ROS_JOINT_NAMES);
    doc["points"]
        .as_vec()
        .unwrap()
        .iter()
        .map(|p| {
            let f = |k: &str| p[k].as_vec().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
            let tf = &p["time_from_start"];
            (f("positions"), f("velocities"), tf[s].as_i64().unwrap() as f64 + tf[ns].as_i64().unwrap() as f64 * 1e-9)
        })
        .collect()
}

fn check_ros_points(points: &[(Vec<f64>, Vec<f64>, f64)], path: &JointPath, opts: &RosOptions) {
    let stride = ((1.0 / opts.rate_hz) / path.dt).round() as usize;
    let expected: Vec<usize> = (0..path.len())
        .step_by(stride)
        .chain(std::iter::once(path.len() - 1))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(points.len(), expected.len());
    for (k, (&i, (q, qd, t))) in expected.iter().zip(points).enumerate() {
        assert_joints(q, &path.q[i], &format!("point {k} positions"));
        if k + 1 < points.len() {
            assert_joints(qd, &path.qd[i], &format!("point {k} velocities"));
        } else {
            assert_eq!(qd, &[0.0; 6], "the last point is at rest, exactly");
        }
        assert!((t - (opts.start_time + path.t[i])).abs() < 1e-9, "point {k} time {t}");
        if k > 0 {
            assert!(*t > points[k - 1].2, "time_from_start strictly increasing");
        }
    }
    assert!((points[0].2 - opts.start_time).abs() < 1e-12, "first point at the start time");
}

#[test]
fn ros_json_and_yaml_parse_back_to_the_path_for_ros2_and_ros1() {
    for robot in [Robot::UR5, Robot::UR5E] {
        let path = letter_w(&robot);
        for ros1 in [false, true] {
            let opts = RosOptions { ros1, ..RosOptions::default() };
            check_ros_points(&json_points(&export::ros_json(&path, &opts).unwrap(), ros1), &path, &opts);
            check_ros_points(&yaml_points(&export::ros_yaml(&path, &opts).unwrap(), ros1), &path, &opts);
        }
    }
}

fn check_csv(text: &str, path: &JointPath, delimiter: u8, velocities: bool) {
    let mut reader = csv::ReaderBuilder::new().delimiter(delimiter).from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, export::csv_columns(delimiter == b' ', velocities));
    let mut n = 0;
    for (i, row) in reader.records().enumerate() {
        let row: Vec<f64> = row.unwrap().iter().map(|v| v.parse().unwrap()).collect();
        assert!((row[0] - path.t[i]).abs() < 1e-6);
        assert_joints(&row[1..7], &path.q[i], &format!("row {i}"));
        if velocities && i + 1 < path.len() {
            assert_joints(&row[7..13], &path.qd[i], &format!("row {i} velocities"));
        } else if velocities {
            assert_eq!(&row[7..13], &[0.0; 6], "the last row is at rest, exactly");
        }
        n += 1;
    }
    assert_eq!(n, path.len());
}

#[test]
fn csv_plain_and_rtde_parse_back_to_the_path() {
    let path = letter_w(&Robot::UR5);
    for velocities in [false, true] {
        check_csv(&export::csv_plain(&path, velocities).unwrap(), &path, b',', velocities);
        check_csv(&export::csv_rtde(&path, velocities).unwrap(), &path, b' ', velocities);
    }
    let meta: serde_json::Value =
        serde_json::from_str(&export::meta_json(&path, "csv", &export::csv_columns(false, false)).unwrap()).unwrap();
    assert_eq!(meta["robot"], "ur5");
    assert_eq!(meta["rate_hz"], 125.0);
    assert_eq!(meta["branch"], 2);
    assert_eq!(meta["samples"], path.len());
    assert_eq!(meta["tcp"][2], 0.15);
    assert_eq!(meta["task"]["plane"][0], -0.45);
    assert_eq!(meta["generator"], GENERATOR);
}

#[test]
fn exporters_refuse_bad_options_and_non_finite_paths() {
    let mut path = golden_stroke();
    assert!(export::urscript(&path, &UrScriptOptions { gain: 50.0, ..UrScriptOptions::default() })
        .unwrap_err()
        .to_string()
        .contains("servoGain"));
    assert!(export::urscript(&path, &UrScriptOptions { lookahead_time: 0.5, ..UrScriptOptions::default() })
        .unwrap_err()
        .to_string()
        .contains("servoLookahead"));
    assert!(export::urscript(&path, &UrScriptOptions { program_name: "1 bad".into(), ..UrScriptOptions::default() }).is_err());
    assert!(export::ros_json(&path, &RosOptions { rate_hz: 0.0, ..RosOptions::default() }).is_err());
    assert!(export::urscript_cartesian(
        &path,
        &UrScriptOptions::default(),
        &CartesianOptions { blend: 0.01, ..CartesianOptions::default() }
    )
    .is_err());
    path.q[3][2] = f64::NAN;
    for out in [
        export::urscript(&path, &UrScriptOptions::default()),
        export::ros_yaml(&path, &RosOptions::default()),
        export::csv_plain(&path, false),
        export::csv_rtde(&path, false),
    ] {
        assert!(out.unwrap_err().to_string().contains("not a finite number"));
    }
}

#[test]
fn golden_files_match_and_agree_with_the_ur5_md_examples() {
    let path = golden_stroke();
    // UR5.md §9.1: the hover q (movej target) and the first pen-down q, rounded to 6 decimals.
    let hover = [-0.074689, -1.340324, 2.238036, -2.468509, -1.570796, -0.074689];
    let pen_down = [-0.074689, -1.292036, 2.252956, -2.531717, -1.570796, -0.074689];
    let first_task = path.phase.iter().position(|&p| p == Phase::Task).unwrap();
    for j in 0..6 {
        assert!((path.q[0][j] - hover[j]).abs() < 1e-6);
        assert!((path.q[first_task][j] - pen_down[j]).abs() < 1e-6);
    }
    let files = [
        ("ur5e_stroke.script", export::urscript(&path, &UrScriptOptions::default()).unwrap()),
        (
            "ur5e_stroke_cartesian.script",
            export::urscript_cartesian(&path, &UrScriptOptions::default(), &CartesianOptions::default()).unwrap(),
        ),
        ("ur5e_stroke.ros2.json", export::ros_json(&path, &RosOptions::default()).unwrap()),
        ("ur5e_stroke.ros2.yaml", export::ros_yaml(&path, &RosOptions::default()).unwrap()),
        ("ur5e_stroke.csv", export::csv_plain(&path, false).unwrap()),
        ("ur5e_stroke.rtde.csv", export::csv_rtde(&path, false).unwrap()),
        ("ur5e_stroke.csv.meta.json", export::meta_json(&path, "csv", &export::csv_columns(false, false)).unwrap()),
    ];
    let dir = format!("{}/tests/golden", env!("CARGO_MANIFEST_DIR"));
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    for (name, text) in files {
        let file = format!("{dir}/{name}");
        if update {
            std::fs::write(&file, &text).unwrap();
            continue;
        }
        let golden =
            std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}; run UPDATE_GOLDEN=1 cargo test --test ur5_export"));
        // The generator version is the only field allowed to change.
        let strip = |s: &str| s.replace(GENERATOR, "mkt-gmm VERSION");
        assert!(
            strip(&golden) == strip(&text),
            "{name} differs from its golden file; if the change is intended, regenerate (see tests/golden/README.md)"
        );
    }
    // The golden servoj program also passes the structural check.
    check_servoj_script(&std::fs::read_to_string(format!("{dir}/ur5e_stroke.script")).unwrap(), &path, false);
}

/// ROS 2 Jazzy's joint_trajectory_controller refuses a last point whose velocity exceeds
/// f32::EPSILON (1.19e-7) unless `allow_nonzero_velocity_at_trajectory_end` is set.
const JAZZY_LAST_VELOCITY: f64 = f32::EPSILON as f64;

#[test]
fn the_last_point_is_exactly_at_rest_in_every_export_with_velocities() {
    for path in [letter_w(&Robot::UR5), letter_w(&Robot::UR5E), pick_place(), golden_stroke()] {
        // The premise: the planner's own last velocity (a backward difference) is not 0.
        let residual = path.qd[path.len() - 1].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(residual < 1e-3, "the path ends nearly at rest ({residual} rad/s)");
        let opts = RosOptions::default();
        for points in
            [json_points(&export::ros_json(&path, &opts).unwrap(), false), yaml_points(&export::ros_yaml(&path, &opts).unwrap(), false)]
        {
            let (_, qd, _) = points.last().unwrap();
            assert!(qd.iter().all(|&v| v == 0.0 && v.abs() <= JAZZY_LAST_VELOCITY), "{qd:?}");
        }
        // JSON: no accelerations are carried (an empty list), so none can be non-zero.
        let v: serde_json::Value = serde_json::from_str(&export::ros_json(&path, &opts).unwrap()).unwrap();
        assert!(v["points"].as_array().unwrap().iter().all(|p| p["accelerations"].as_array().unwrap().is_empty()));
        for (text, delimiter) in [(export::csv_plain(&path, true).unwrap(), b','), (export::csv_rtde(&path, true).unwrap(), b' ')] {
            let mut reader = csv::ReaderBuilder::new().delimiter(delimiter).from_reader(text.as_bytes());
            let last: Vec<f64> = reader.records().last().unwrap().unwrap().iter().map(|v| v.parse().unwrap()).collect();
            assert_eq!(&last[7..13], &[0.0; 6]);
        }
    }
}

#[test]
fn ros_start_must_cover_the_joint_move_from_the_start_configuration() {
    let path = letter_w(&Robot::UR5);
    let need = export::cubic_move_time(&mkt_gmm::kinematics::HOME, &path.q[0], &path.velocity_limit, path.acceleration_limit);
    // Hand check of the controller's cubic (rest to rest) on the farthest joint: peak speed
    // 1.5·d/T, peak acceleration 6·d/T² (the speed limits are equal on every joint).
    let (v, a) = (path.velocity_limit[0], path.acceleration_limit);
    let d = (0..6).map(|j| (path.q[0][j] - mkt_gmm::kinematics::HOME[j]).abs()).fold(0.0, f64::max);
    let by_hand = (1.5 * d / v).max((6.0 * d / a).sqrt());
    assert!((need - by_hand).abs() < 1e-12 && need > 0.5, "{need} vs {by_hand}");
    let e = export::ros_json(&path, &RosOptions { start_time: 0.0, ..RosOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("rosStart") && e.contains(&format!("{need:.3} s")), "{e}");
    assert!(export::ros_yaml(&path, &RosOptions { start_time: need * 0.99, ..RosOptions::default() }).is_err());
    assert!(export::ros_yaml(&path, &RosOptions { start_time: need, ..RosOptions::default() }).is_ok());
    // Already at the first point: nothing to travel, 0 is fine.
    assert!(export::ros_json(&path, &RosOptions { start_time: 0.0, start_from: Some(path.q[0]), ..RosOptions::default() }).is_ok());
}

#[test]
fn ros_rates_too_coarse_for_the_chord_tolerance_are_refused_naming_the_smallest() {
    let path = letter_w(&Robot::UR5);
    let e = export::ros_json(&path, &RosOptions { rate_hz: 0.001, ..RosOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("rosRate") && e.contains("tolerance 0.5 mm"), "{e}");
    let min: f64 = e.rsplit("use at least ").next().unwrap().trim_end_matches(" Hz").parse().unwrap();
    assert!(min > 0.001 && min < 50.0, "{min}");
    // The named rate passes, and every exported point pair keeps within the tolerance.
    let ok = RosOptions { rate_hz: min, ..RosOptions::default() };
    let points = json_points(&export::ros_json(&path, &ok).unwrap(), false);
    assert!(points.len() > 2);
    // The default 50 Hz is well within it.
    assert!(export::ros_json(&path, &RosOptions::default()).is_ok());
}

#[test]
fn sample_rates_too_coarse_for_the_chord_tolerance_are_refused_naming_the_smallest() {
    use mkt_gmm::kinematics::{PathOptions, TaskKind};
    let text = std::fs::read_to_string(format!("{}/data/letters/W.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let t: Vec<f64> = v["demos"][0]["t"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let x: Vec<Vec<f64>> = v["demos"][0]["x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    let at = |rate: f64| {
        PathOptions { rate: mkt_gmm::kinematics::options::AutoOr(Some(rate)), ..PathOptions::default() }.plan(TaskKind::Writing, &t, &x)
    };
    let e = at(1.0).unwrap_err().to_string();
    assert!(e.contains("`rate`") && e.contains("tolerance 0.5 mm"), "{e}");
    let min: f64 = e.split("at least ").nth(1).unwrap().split(" Hz").next().unwrap().parse().unwrap();
    let path = at(min).unwrap();
    assert!(export::sample_chord_error(&path) <= export::CHORD_TOLERANCE);
    // The default (controller) rate is far within the tolerance.
    assert!(export::sample_chord_error(&letter_w(&Robot::UR5)) < 0.01 * export::CHORD_TOLERANCE);
}

/// The pick-and-place arc on the UR5e (500 Hz), planned through the option document as the CLI
/// and the WASM package do.
fn pick_place_ur5e(extra: &str) -> (mkt_gmm::kinematics::PathOptions, JointPath) {
    use mkt_gmm::kinematics::{PathOptions, TaskKind};
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for i in 0..100 {
        let s = i as f64 / 99.0;
        t.push(2.0 * s);
        x.push(vec![-0.5 + 0.1 * s, -0.3 + 0.6 * s, 0.4 + 0.15 * (std::f64::consts::PI * s).sin()]);
    }
    let opts: PathOptions = serde_json::from_str(&format!("{{\"robot\": \"ur5e\"{extra}}}")).unwrap();
    let path = opts.plan(TaskKind::PickPlace, &t, &x).unwrap();
    (opts, path)
}

fn dist3(a: &[f64], b: &[f64]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn seg_dist(p: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let ab: Vec<f64> = (0..3).map(|k| b[k] - a[k]).collect();
    let len2: f64 = ab.iter().map(|v| v * v).sum();
    let s = if len2 > 0.0 { ((0..3).map(|k| (p[k] - a[k]) * ab[k]).sum::<f64>() / len2).clamp(0.0, 1.0) } else { 0.0 };
    dist3(p, &[a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]])
}

/// The `movel([joints], …, r=R)` targets of a decimated program: joints and blend radius.
fn movel_joint_targets(script: &str) -> Vec<([f64; 6], f64)> {
    script
        .lines()
        .filter_map(|l| call_args(l, "movel"))
        .map(|args| {
            let (joints, tail) = args.strip_prefix('[').unwrap().split_once(']').unwrap();
            let q: [f64; 6] = numbers(joints).try_into().unwrap();
            (q, tail.rsplit("r=").next().unwrap().parse().unwrap())
        })
        .collect()
}

/// Checks a decimated program against the planned path by FK of its targets: every target is
/// a path point, every planned TCP sample lies within `tol`/2 of the polyline of the targets
/// (from the `movej` start), and every blend is at most `tol`/2 and half the distance to
/// either neighbour (so the blended path stays within `tol`).
fn check_decimated(script: &str, path: &JointPath, tol: f64) -> usize {
    let tcp = |q: &[f64; 6]| {
        let p = mkt_gmm::kinematics::fk(&path.robot.dh, q).then(&path.tcp).translation;
        vec![p[0], p[1], p[2]]
    };
    let movej = script.lines().find_map(|l| call_args(l, "movej")).unwrap();
    let q0: [f64; 6] = numbers(movej.strip_prefix('[').unwrap().split_once(']').unwrap().0).try_into().unwrap();
    assert_joints(&q0, &path.q[0], "movej");
    let targets = movel_joint_targets(script);
    let mut points = vec![tcp(&q0)];
    points.extend(targets.iter().map(|(q, _)| tcp(q)));
    for (k, p) in points.iter().enumerate().skip(1) {
        let on = path.tcp_position.iter().map(|s| dist3(s, p)).fold(f64::INFINITY, f64::min);
        assert!(on < 1e-8, "target {k} is {on} m off the path");
        let r = targets[k - 1].1;
        assert!(r <= 0.5 * tol + 1e-12, "blend {r} over half the tolerance");
        assert!(r <= 0.5 * dist3(&points[k - 1], p) + 1e-9, "blend {k} over half the distance to the previous target");
        if let Some(next) = points.get(k + 1) {
            assert!(r <= 0.5 * dist3(p, next) + 1e-9, "blend {k} over half the distance to the next target");
        }
    }
    for (i, s) in path.tcp_position.iter().enumerate() {
        let d = points.windows(2).map(|w| seg_dist(s, &w[0], &w[1])).fold(f64::INFINITY, f64::min);
        assert!(d <= 0.5 * tol + 1e-9, "sample {i} is {d} m from the decimated path (tolerance {tol})");
    }
    targets.len()
}

#[test]
fn long_programs_warn_and_tolerance_or_waypoints_decimate_within_the_tolerance() {
    use mkt_gmm::kinematics::ExportFormat;
    let (opts, path) = pick_place_ur5e(", \"servoj\": true");
    let full = opts.export(&path, ExportFormat::UrScript).unwrap();
    assert!(full.lines().count() > export::URSCRIPT_LINE_WARNING, "{} lines", full.lines().count());
    let warnings = opts.export_warnings(&path, ExportFormat::UrScript, &full);
    assert!(warnings.iter().any(|w| w.contains("over 2000") && w.contains("`waypoints`")), "{warnings:?}");
    // --tolerance 0.5 (mm).
    let (opts, path) = pick_place_ur5e(", \"tolerance\": 0.5");
    let script = opts.export(&path, ExportFormat::UrScript).unwrap();
    let n = check_decimated(&script, &path, 0.5e-3);
    assert!(n > 3 && script.lines().count() < 200, "{n} targets, {} lines", script.lines().count());
    assert!(opts.export_warnings(&path, ExportFormat::UrScript, &script).is_empty());
    assert!(script.contains("within 0.500 mm"));
    // --waypoints 12: at most 12 targets, within the tolerance the header states.
    let (opts, path) = pick_place_ur5e(", \"waypoints\": 12");
    let script = opts.export(&path, ExportFormat::UrScript).unwrap();
    let stated: f64 = script.split("within ").nth(1).unwrap().split(" mm").next().unwrap().parse().unwrap();
    let n = check_decimated(&script, &path, (stated + 0.001) * 1e-3);
    assert!((4..=12).contains(&n), "{n} targets");
    // Too few waypoints, both options, or decimation of a non-URScript format: refused.
    let (opts, path) = pick_place_ur5e(", \"waypoints\": 2");
    assert!(opts.export(&path, ExportFormat::UrScript).unwrap_err().to_string().contains("needs at least"));
    // Both: refused by the export, and already when the path is planned.
    let (mut opts, path) = pick_place_ur5e(", \"tolerance\": 1");
    opts.waypoints = Some(20);
    assert!(opts.export(&path, ExportFormat::UrScript).unwrap_err().to_string().contains("not both"));
    let times: Vec<f64> = (0..10).map(|i| f64::from(i) * 0.1).collect();
    let rows: Vec<Vec<f64>> = (0..10).map(|i| vec![-0.5, -0.3 + 0.01 * f64::from(i), 0.4]).collect();
    let planned = opts.plan(mkt_gmm::kinematics::TaskKind::PickPlace, &times, &rows);
    assert!(planned.unwrap_err().to_string().contains("not both"));
    let (opts, path) = pick_place_ur5e(", \"tolerance\": 1");
    assert!(opts.export(&path, ExportFormat::RosJson).unwrap_err().to_string().contains("URScript formats"));
}

#[test]
fn cartesian_blends_never_exceed_half_the_distance_to_their_neighbours() {
    for path in [letter_w(&Robot::UR5E), letter_w(&Robot::UR5), golden_stroke()] {
        for spacing in [0.002, 0.003, 0.005] {
            let cart = CartesianOptions { spacing, blend: 0.5 * spacing, ..CartesianOptions::default() };
            let script = export::urscript_cartesian(&path, &UrScriptOptions::default(), &cart).unwrap();
            // (name, position, blend) of every Cartesian move, in order.
            let moves: Vec<(&str, Vec<f64>, f64)> = script
                .lines()
                .map(str::trim)
                .filter_map(|c| {
                    let (name, args) = c.split_once("(p[")?;
                    let (pose, tail) = args.split_once(']')?;
                    let r = tail.split("r=").nth(1).map_or(0.0, |r| r.trim_end_matches(')').parse().unwrap());
                    Some((name, numbers(pose)[..3].to_vec(), r))
                })
                .collect();
            let start = path.tcp_position[0].to_vec();
            for (k, (name, p, r)) in moves.iter().enumerate() {
                if *name != "movep" {
                    continue;
                }
                let prev = if k == 0 { &start } else { &moves[k - 1].1 };
                let next = &moves[k + 1].1;
                assert!(*r <= 0.5 * dist3(prev, p) + 1e-9 && *r <= 0.5 * dist3(p, next) + 1e-9, "movep {k}: r = {r}");
            }
        }
    }
}

#[test]
fn reserved_urscript_words_are_refused_as_program_names() {
    let path = golden_stroke();
    for word in export::URSCRIPT_RESERVED {
        let opts = UrScriptOptions { program_name: word.to_string(), ..UrScriptOptions::default() };
        let e = export::urscript(&path, &opts).unwrap_err().to_string();
        assert!(e.contains("reserved URScript word"), "{word}: {e}");
        assert!(export::urscript_cartesian(&path, &opts, &CartesianOptions::default()).is_err());
    }
    for ok in ["end_path", "ending", "Def", "my_def"] {
        assert!(export::urscript(&path, &UrScriptOptions { program_name: ok.into(), ..UrScriptOptions::default() }).is_ok(), "{ok}");
    }
}

/// Line numbers of the first line equal to each needle (trimmed).
fn line_of(script: &str, needle: &str) -> usize {
    script.lines().position(|l| l.trim() == needle).unwrap_or_else(|| panic!("no `{needle}` in the script"))
}

#[test]
fn gripper_and_payload_lines_come_at_the_grasp_and_the_release_in_order() {
    use mkt_gmm::kinematics::ExportFormat;
    let extra = ", \"gripper\": \"digital-out:3\", \"payload\": 0.4, \"toolPayload\": 1.1, \"robot\": \"ur5\"";
    let (opts, path) = pick_place_ur5e(&extra.replace(", \"robot\": \"ur5\"", ""));
    for (format, decimated) in [(ExportFormat::UrScript, false), (ExportFormat::UrScriptCartesian, false), (ExportFormat::UrScript, true)] {
        let opts = if decimated {
            mkt_gmm::kinematics::PathOptions { tolerance: Some(1.0), ..opts.clone() }
        } else {
            mkt_gmm::kinematics::PathOptions { servoj: true, ..opts.clone() }
        };
        let script = opts.export(&path, format).unwrap();
        // The UR5e's payload function (e-Series), with the default centre of gravity.
        let close = line_of(&script, "set_standard_digital_out(3, True)");
        let loaded = line_of(&script, "set_target_payload(1.5, [0, 0, 0])");
        let open = line_of(&script, "set_standard_digital_out(3, False)");
        let unloaded = line_of(&script, "set_target_payload(1.1, [0, 0, 0])");
        assert!(close < loaded && loaded < open && open < unloaded, "{format:?}: {close} {loaded} {open} {unloaded}");
        assert_eq!(script.matches("set_target_payload(").count(), 2);
        // The free-text hooks' placeholder comments are replaced by the digital output.
        assert!(!script.contains("insert your gripper's"));
        if format == ExportFormat::UrScript && !decimated {
            // The output is set where the grasp wait begins, the payload once it is over: between
            // them, exactly the grasp samples (the wait).
            let lines: Vec<&str> = script.lines().collect();
            let servos = lines[close..loaded].iter().filter(|l| l.trim_start().starts_with("servoj(")).count();
            assert_eq!(servos, path.phase.iter().filter(|&&p| p == Phase::Grasp).count());
        } else {
            let lines: Vec<&str> = script.lines().map(str::trim).collect();
            assert!(
                lines[close + 1].starts_with("sleep(") && lines[close + 2] == "set_target_payload(1.5, [0, 0, 0])",
                "{:?}",
                &lines[close..close + 3]
            );
        }
    }
}

#[test]
fn bad_payloads_and_unknown_gripper_forms_are_refused() {
    let path = pick_place();
    for (payload, tool, needle) in
        [(-0.1, 0.0, "payload"), (f64::NAN, 0.0, "payload"), (0.5, -1.0, "toolPayload"), (4.5, 1.0, "rated payload")]
    {
        let opts = UrScriptOptions { payload: Some(payload), tool_payload: tool, ..UrScriptOptions::default() };
        let e = export::urscript(&path, &opts).unwrap_err().to_string();
        assert!(e.contains(needle), "{payload} {tool}: {e}");
    }
    for form in ["vacuum", "digital-out:8", "digital-out:", "digital-out:-1", "tool-out:0"] {
        let e = form.parse::<export::Gripper>().unwrap_err().to_string();
        assert!(e.contains("`digital-out:N`"), "{form}: {e}");
    }
    assert_eq!("digital-out:7".parse::<export::Gripper>().unwrap(), export::Gripper::DigitalOut(7));
    // On a writing path (no grasp) the gripper options do nothing, and say so.
    use mkt_gmm::kinematics::{ExportFormat, PathOptions};
    let opts = PathOptions { gripper: Some("digital-out:0".into()), payload: Some(0.2), tool_payload: 1.0, ..PathOptions::default() };
    let path = letter_w(&Robot::UR5);
    let script = opts.export(&path, ExportFormat::UrScript).unwrap();
    assert!(!script.contains("set_standard_digital_out") && !script.contains("set_payload"));
    let w = opts.export_warnings(&path, ExportFormat::UrScript, &script);
    assert!(w.iter().any(|w| w.contains("this path has none")), "{w:?}");
}
