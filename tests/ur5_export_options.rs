//! Issue 24, "Exports and options": each case the issue found, as a test.
//!
//! - Program length: a servoj stream over 2 000 lines becomes a decimated `movel` program by
//!   default (CLI and core alike), `--servoj` keeps the stream; the default program is checked
//!   here against the dense path with a DH forward kinematics of this file's own (tolerance,
//!   joint limits, and the straight lines the controller drives between the targets: every
//!   link above the table by the clearance).
//! - Payload: `set_target_payload(m, cog)` on the UR5e, `set_payload(m, cog)` on the UR5, and
//!   no number with more digits than it was given in any export.
//! - `--ros-start`: at the smallest accepted start time, the controller's cubic start segment
//!   stays within the acceleration limit.
//! - Files: `--meta` = `--out`, `--out` = `--trajectory`, a FIFO, a symbolic link or a device
//!   as `--out`: exit code 2, the option named, nothing written or replaced.
//! - Risky options refused: `--hover 0`, `--approach-height 0`, `--dwell 0` with a gripper, a
//!   `--seed` outside ±2π, a grasp or release script with a `def` or `end` keyword.
//! - Negative numbers are values: `--rate -5` gets the validation's message.
//!
//! `MKT_BIN` may name another `mkt` binary (to see these cases fail on an older build).
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mkt_gmm::kinematics::export::{self, RosOptions};
use mkt_gmm::kinematics::{ik, ExportFormat, JointPath, PathOptions, Pose, TaskKind, HOME};
use rand::Rng;

fn mkt(args: &[&str]) -> Output {
    let bin = std::env::var("MKT_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_mkt").to_owned());
    Command::new(bin).args(args).output().expect("run mkt")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `mkt ur5 path --trajectory TRAJ --task TASK --robot ROBOT EXTRA…`.
fn ur5_path(traj: &Path, task: &str, robot: &str, extra: &[&str]) -> Output {
    let mut args = vec!["ur5", "path", "--trajectory", traj.to_str().unwrap(), "--task", task, "--robot", robot];
    args.extend(extra);
    mkt(&args)
}

/// The letter W of the shipped letters, as `mkt reproduce` writes a trajectory.
fn write_w(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("data/letters/W.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let file = dir.join("w.json");
    std::fs::write(&file, serde_json::json!({"t": v["demos"][0]["t"], "x": v["demos"][0]["x"]}).to_string()).unwrap();
    file
}

/// A smooth 3D arc (m) of `n` samples, the pick-and-place trajectory of these tests.
fn arc(n: usize, lift: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let t = (0..n).map(|i| 2.0 * i as f64 / (n - 1) as f64).collect();
    let x = (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            vec![-0.5 + 0.1 * s, -0.3 + 0.6 * s, 0.1 + lift * (std::f64::consts::PI * s).sin()]
        })
        .collect();
    (t, x)
}

fn write_arc(dir: &Path) -> PathBuf {
    let (t, x) = arc(100, 0.15);
    let file = dir.join("arc.json");
    std::fs::write(&file, serde_json::json!({"t": t, "x": x}).to_string()).unwrap();
    file
}

// ---------------------------------------------------------------------------------------------
// An FK of this file's own (standard DH, UR5.md §2), for the independent checks.

fn dh_fk(robot: &str, q: &[f64; 6]) -> Vec<[[f64; 4]; 4]> {
    let (d1, a2, a3, d4, d5, d6) = match robot {
        "ur5" => (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
        _ => (0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    };
    let h = std::f64::consts::FRAC_PI_2;
    let table = [(0.0, d1, h), (a2, 0.0, 0.0), (a3, 0.0, 0.0), (0.0, d4, h), (0.0, d5, -h), (0.0, d6, 0.0)];
    let mut t = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
    let mut frames = vec![t];
    for (j, &(a, d, alpha)) in table.iter().enumerate() {
        let (ct, st, ca, sa) = (q[j].cos(), q[j].sin(), f64::cos(alpha), f64::sin(alpha));
        let link = [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]];
        let mut next = [[0.0; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                next[r][c] = (0..4).map(|k| t[r][k] * link[k][c]).sum();
            }
        }
        t = next;
        frames.push(t);
    }
    frames
}

/// The TCP position of `q` with a TCP offset `tcp_z` along the flange z.
fn dh_tcp(robot: &str, q: &[f64; 6], tcp_z: f64) -> [f64; 3] {
    let f = dh_fk(robot, q)[6];
    [f[0][3] + tcp_z * f[0][2], f[1][3] + tcp_z * f[1][2], f[2][3] + tcp_z * f[2][2]]
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

fn seg_dist(p: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let ab: Vec<f64> = (0..3).map(|k| b[k] - a[k]).collect();
    let len2: f64 = ab.iter().map(|v| v * v).sum();
    let s = if len2 > 0.0 { ((0..3).map(|k| (p[k] - a[k]) * ab[k]).sum::<f64>() / len2).clamp(0.0, 1.0) } else { 0.0 };
    dist(p, &[a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]])
}

fn numbers(list: &str) -> Vec<f64> {
    list.split(',').map(|v| v.trim().parse::<f64>().unwrap_or_else(|_| panic!("`{v}` is not a number"))).collect()
}

/// The joint vector and blend radius of every `movej([…])` / `movel([…], …, r=R)` line.
fn joint_moves(script: &str, name: &str) -> Vec<([f64; 6], f64)> {
    script
        .lines()
        .filter_map(|l| l.trim().strip_prefix(&format!("{name}([")))
        .map(|args| {
            let (joints, tail) = args.split_once(']').unwrap();
            let r = tail.split("r=").nth(1).map_or(0.0, |r| r.trim_end_matches(')').parse().unwrap());
            (numbers(joints).try_into().unwrap(), r)
        })
        .collect()
}

/// The independent check of a decimated program against its dense path (`tcp_z`: the TCP
/// offset along the flange z), by this file's FK:
/// - it starts with a `movej` to the first sample, and every target is a path sample;
/// - every planned TCP sample lies within `tol`/2 of the polyline of the targets, and every
///   blend radius is at most `tol`/2 (so the blended path stays within `tol`);
/// - every target is within the joint limits (±2π, elbow ±π);
/// - along each straight line (sampled every 2 mm, IK by the crate, the solution nearest the
///   previous one), every DH frame from the elbow to the flange stays `margin` plus its link
///   radius above the table and the TCP above z = −1 mm, no joint jumps, and the line ends in
///   the target configuration.
///
/// Returns the number of targets.
fn check_program(script: &str, path: &JointPath, tcp_z: f64, tol: f64, margin: f64) -> usize {
    let robot = path.robot.name;
    let movej = joint_moves(script, "movej");
    assert_eq!(movej.len(), 1, "one movej");
    assert!((0..6).all(|j| (movej[0].0[j] - path.q[0][j]).abs() < 1e-8), "movej to the first sample");
    let targets = joint_moves(script, "movel");
    assert!(!targets.is_empty(), "movel targets");
    let mut configs = vec![movej[0].0];
    configs.extend(targets.iter().map(|(q, _)| *q));
    let points: Vec<[f64; 3]> = configs.iter().map(|q| dh_tcp(robot, q, tcp_z)).collect();
    for (k, (q, r)) in targets.iter().enumerate() {
        assert!(*r <= 0.5 * tol + 1e-12, "blend {k}: {r} m over half the tolerance {tol}");
        for (j, v) in q.iter().enumerate() {
            let limit = if j == 2 { std::f64::consts::PI } else { std::f64::consts::TAU };
            assert!(v.abs() <= limit + 1e-9, "target {k}: joint {j} at {v} rad");
        }
        let on = path.q.iter().map(|p| (0..6).map(|j| (p[j] - q[j]).abs()).fold(0.0, f64::max)).fold(f64::INFINITY, f64::min);
        assert!(on < 1e-8, "target {k} is not a path sample ({on} rad away)");
    }
    for (i, s) in path.tcp_position.iter().enumerate() {
        let d = points.windows(2).map(|w| seg_dist(s, &w[0], &w[1])).fold(f64::INFINITY, f64::min);
        assert!(
            d <= 0.5 * tol + 1e-9,
            "sample {i} (t = {:.3} s) is {:.4} mm from the program's lines (tolerance {} mm)",
            path.t[i],
            d * 1e3,
            tol * 1e3
        );
    }
    let flange_of_tcp = Pose::from_translation(0.0, 0.0, tcp_z).inverse();
    let rotation = path.tcp_pose(0).rotation;
    for (k, w) in configs.windows(2).enumerate() {
        let (a, b) = (points[k], points[k + 1]);
        let steps = ((dist(&a, &b) / 2e-3).ceil() as usize).max(1);
        let mut prev = w[0];
        for s in 1..=steps {
            let u = s as f64 / steps as f64;
            let p: Vec<f64> = (0..3).map(|c| a[c] + u * (b[c] - a[c])).collect();
            let tcp = Pose { rotation, translation: nalgebra::Vector3::new(p[0], p[1], p[2]) };
            let sols = ik(&path.robot.dh, &tcp.then(&flange_of_tcp), prev[5]);
            let lifted = |q: [f64; 6]| -> [f64; 6] {
                std::array::from_fn(|j| q[j] + std::f64::consts::TAU * ((prev[j] - q[j]) / std::f64::consts::TAU).round())
            };
            let q = sols
                .iter()
                .map(|sol| lifted(sol.q))
                .min_by(|x, y| {
                    let dx = (0..6).map(|j| (x[j] - prev[j]).abs()).fold(0.0, f64::max);
                    let dy = (0..6).map(|j| (y[j] - prev[j]).abs()).fold(0.0, f64::max);
                    dx.total_cmp(&dy)
                })
                .unwrap_or_else(|| panic!("line {k}: no IK solution at {u:.3}"));
            let jump = (0..6).map(|j| (q[j] - prev[j]).abs()).fold(0.0, f64::max);
            assert!(jump < 0.2, "line {k} at {u:.3}: a joint jumps {jump} rad");
            let frames = dh_fk(robot, &q);
            for (f, frame) in frames.iter().enumerate().take(7).skip(2) {
                let r = common::LINK_RADII[f - 2].max(common::LINK_RADII[(f - 1).min(4)]);
                let h = frame[2][3] - r;
                assert!(h >= margin - 1e-9, "line {k} at {u:.3}: DH frame {f} surface at z = {h:.4} m, under the {margin} m clearance");
            }
            assert!(dh_tcp(robot, &q, tcp_z)[2] >= -1e-3 - 1e-9, "line {k}: the TCP under the table");
            prev = q;
        }
        assert!((0..6).all(|j| (prev[j] - w[1][j]).abs() < 1e-6), "line {k} ends away from its target configuration");
    }
    targets.len()
}

// ---------------------------------------------------------------------------------------------
// 1. Program length.

#[test]
fn a_servoj_stream_over_2000_lines_becomes_a_decimated_movel_program_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    let arc = write_arc(dir.path());
    let mut decimated = 0;
    for (traj, task, robot) in [(&w, "writing", "ur5"), (&w, "writing", "ur5e"), (&arc, "pick-place", "ur5"), (&arc, "pick-place", "ur5e")]
    {
        let out = dir.path().join("p.script");
        let run = |extra: &[&str]| {
            let o = ur5_path(traj, task, robot, &[&["--out", out.to_str().unwrap()], extra].concat());
            assert!(o.status.success(), "{task} {robot} {extra:?}: {}", stderr(&o));
            (std::fs::read_to_string(&out).unwrap(), stderr(&o))
        };
        let (stream, warned) = run(&["--servoj"]);
        let stream_lines = stream.lines().count();
        assert!(stream.contains("servoj("), "{task} {robot}: --servoj gives the stream");
        let (script, warned_default) = run(&[]);
        if stream_lines <= 2000 {
            // A stream within the limit stays the default.
            assert_eq!(script, stream, "{task} {robot}: {stream_lines} lines");
            assert!(!warned.contains("over 2000"));
            eprintln!("{task} {robot}: {stream_lines} servoj lines, kept");
            continue;
        }
        assert!(warned.contains("over 2000"), "{warned}");
        let warned = warned_default;
        assert!(!script.contains("servoj(") && script.contains("movel(["), "{task} {robot}: the default is the movel program");
        assert!(script.lines().count() <= 2000 && !warned.contains("over 2000"), "{} lines: {warned}", script.lines().count());
        assert!(script.contains("within 0.500 mm"), "the header states the tolerance");
        // The same program the core (and so the WASM package) writes.
        let opts = PathOptions { robot: robot.into(), ..PathOptions::default() };
        let text: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(traj).unwrap()).unwrap();
        let t: Vec<f64> = serde_json::from_value(text["t"].clone()).unwrap();
        let x: Vec<Vec<f64>> = serde_json::from_value(text["x"].clone()).unwrap();
        let kind = if task == "writing" { TaskKind::Writing } else { TaskKind::PickPlace };
        let path = opts.plan(kind, &t, &x).unwrap();
        assert_eq!(opts.export(&path, ExportFormat::UrScript).unwrap(), script);
        let n = check_program(&script, &path, 0.15, export::DEFAULT_TOLERANCE, 0.05);
        eprintln!("{task} {robot}: {stream_lines} servoj lines → {n} movel targets, {} lines", script.lines().count());
        decimated += 1;
    }
    assert!(decimated >= 2, "{decimated} cases over 2000 lines");
}

#[test]
fn short_streams_stay_servoj_and_servoj_conflicts_with_a_decimation() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("stroke.json");
    // The golden stroke's size: 15 mm, a few hundred samples.
    std::fs::write(&file, r#"{"t": [0, 1, 2, 3], "x": [[0, 0], [0.005, 0], [0.01, 0], [0.015, 0]]}"#).unwrap();
    let o = mkt(&["ur5", "path", "--trajectory", file.to_str().unwrap(), "--task", "writing", "--scale", "1", "--robot", "ur5"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("servoj(") && text.lines().count() < 2000, "{}", stderr(&o));
    let o =
        mkt(&["ur5", "path", "--trajectory", file.to_str().unwrap(), "--task", "writing", "--scale", "1", "--servoj", "--tolerance", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`--servoj`"), "{}", stderr(&o));
}

#[test]
fn default_programs_of_seeded_random_pick_place_arcs_stay_within_the_tolerance_and_clear_of_the_table() {
    let mut rng = common::rng(24);
    let mut seen = 0;
    for case in 0..12 {
        let robot = if case % 2 == 0 { "ur5" } else { "ur5e" };
        let lift = rng.random_range(0.05..0.25);
        let (t, mut x) = arc(rng.random_range(60..160), lift);
        let (dx, dy) = (rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
        for p in &mut x {
            p[0] += dx;
            p[1] += dy;
        }
        let opts = PathOptions { robot: robot.into(), speed: Some(rng.random_range(0.05..0.2)), ..PathOptions::default() };
        let Ok(path) = opts.plan(TaskKind::PickPlace, &t, &x) else { continue };
        let script = opts.export(&path, ExportFormat::UrScript).unwrap();
        if script.contains("servoj(") {
            assert!(script.lines().count() <= 2000);
            continue;
        }
        check_program(&script, &path, 0.15, export::DEFAULT_TOLERANCE, 0.05);
        seen += 1;
    }
    assert!(seen >= 8, "only {seen} decimated programs checked");
}

// ---------------------------------------------------------------------------------------------
// 2. Payload, and the numbers of every export.

fn pick_place_script(robot: &str, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let arc = write_arc(dir.path());
    let o = ur5_path(&arc, "pick-place", robot, extra);
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn payloads_use_set_target_payload_on_the_e_series_and_set_payload_on_cb3_with_the_cog() {
    // 1.1 + 0.8 is 1.9000000000000001 in binary floating point.
    assert_ne!(format!("{}", 1.1 + 0.8), "1.9");
    let payload = ["--payload", "0.8", "--tool-payload", "1.1", "--payload-cog", "0,-0.01,0.05", "--tool-payload-cog", "0,0,0.03"];
    for (robot, function) in [("ur5e", "set_target_payload"), ("ur5", "set_payload")] {
        for program in [&["--servoj"][..], &[][..], &["--format", "urscript-cartesian"][..]] {
            let mut extra = payload.to_vec();
            extra.extend(program);
            let script = pick_place_script(robot, &extra);
            let lines: Vec<&str> = script.lines().map(str::trim).collect();
            let carried = lines.iter().position(|l| *l == format!("{function}(1.9, [0, -0.01, 0.05])"));
            let alone = lines.iter().position(|l| *l == format!("{function}(1.1, [0, 0, 0.03])"));
            assert!(matches!((carried, alone), (Some(a), Some(b)) if a < b), "{robot} {program:?}: {carried:?} {alone:?}");
            let other = if function == "set_payload" { "set_target_payload(" } else { "set_payload(" };
            assert!(!script.contains(other) && !script.contains("1.9000000000000001"), "{robot} {program:?}");
        }
    }
}

/// Every number in `text`: runs of digits with an optional point, sign and exponent.
fn number_tokens(text: &str) -> Vec<&str> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_')) {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            out.push(&text[start..i]);
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn no_export_prints_a_number_with_more_than_nine_decimals() {
    let extra = [
        "--payload",
        "0.8",
        "--tool-payload",
        "1.1",
        "--payload-cog",
        "0.1,0.2,0.3",
        "--servo-lookahead",
        "0.07",
        "--servo-gain",
        "350",
        "--rate",
        "300",
        "--ros-start",
        "3.3",
    ];
    for robot in ["ur5", "ur5e"] {
        for format in ["urscript", "urscript-cartesian", "ros-json", "ros-yaml", "csv", "csv-rtde"] {
            for servoj in [false, true] {
                if servoj && format != "urscript" {
                    continue;
                }
                let rate = if robot == "ur5" { "125" } else { "300" };
                let mut args: Vec<&str> = extra.iter().map(|a| if *a == "300" { rate } else { a }).collect();
                args.extend(["--format", format]);
                if servoj {
                    args.push("--servoj");
                }
                let text = pick_place_script(robot, &args);
                for token in number_tokens(&text) {
                    let decimals = token.split_once('.').map_or(0, |(_, d)| d.len());
                    assert!(decimals <= 9, "{robot} {format}: `{token}` has {decimals} decimals");
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. --ros-start: the controller's cubic.

/// Peak |q̈| (rad/s²) of the cubic Hermite segment from `qa` at rest to `qb` with velocity `vb`
/// over `t` seconds, sampled (the controller's interpolation of the start segment).
fn cubic_peak_acceleration(qa: &[f64; 6], qb: &[f64], vb: &[f64], t: f64) -> f64 {
    let mut peak: f64 = 0.0;
    for j in 0..6 {
        let (d, v) = (qb[j] - qa[j], vb[j] * t);
        // q(s) = qa + (3s² − 2s³)·d + (s³ − s²)·v; q'' = ((6 − 12s)·d + (6s − 2)·v) / t².
        for k in 0..=1000 {
            let s = f64::from(k) / 1000.0;
            peak = peak.max((((6.0 - 12.0 * s) * d + (6.0 * s - 2.0) * v) / (t * t)).abs());
        }
    }
    peak
}

#[test]
fn at_the_smallest_accepted_ros_start_the_cubic_start_segment_is_within_the_acceleration_limit() {
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    let arc = write_arc(dir.path());
    for (traj, task, robot) in [(&w, "writing", "ur5"), (&arc, "pick-place", "ur5e"), (&arc, "pick-place", "ur5")] {
        let run = |start: f64| ur5_path(traj, task, robot, &["--format", "ros-json", "--ros-start", &format!("{start}")]);
        // The smallest accepted start time, by bisection on what the command accepts.
        let (mut lo, mut hi) = (0.0, 10.0);
        assert!(run(hi).status.success());
        for _ in 0..14 {
            let mid = 0.5 * (lo + hi);
            if run(mid).status.success() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let msg: serde_json::Value = serde_json::from_slice(&run(hi).stdout).unwrap();
        let first = &msg["points"][0];
        let q: Vec<f64> = serde_json::from_value(first["positions"].clone()).unwrap();
        let v: Vec<f64> = serde_json::from_value(first["velocities"].clone()).unwrap();
        let t = first["time_from_start"]["sec"].as_f64().unwrap() + first["time_from_start"]["nanosec"].as_f64().unwrap() * 1e-9;
        let peak = cubic_peak_acceleration(&HOME, &q, &v, t);
        let limit = PathOptions::default().amax;
        assert!(peak <= limit * (1.0 + 1e-3), "{task} {robot}: at --ros-start {t:.4} s the cubic needs {peak:.3} rad/s², over {limit}");
        eprintln!("{task} {robot}: smallest --ros-start {t:.4} s, cubic peak {peak:.3} rad/s²");
    }
    // The core's rule, by hand on one joint: T = max(1.5·d/v, √(6·d/a)).
    let from = [0.0; 6];
    let to = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let need = export::cubic_move_time(&from, &to, &[1.0; 6], 1.5);
    assert!((need - 2.0).abs() < 1e-12, "{need}");
    let e = export::ros_json(&planned_w(), &RosOptions { start_time: 0.0, ..RosOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("cubic"), "{e}");
}

fn planned_w() -> JointPath {
    let text = std::fs::read_to_string(common::root().join("data/letters/W.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let t: Vec<f64> = serde_json::from_value(v["demos"][0]["t"].clone()).unwrap();
    let x: Vec<Vec<f64>> = serde_json::from_value(v["demos"][0]["x"].clone()).unwrap();
    PathOptions::default().plan(TaskKind::Writing, &t, &x).unwrap()
}

// ---------------------------------------------------------------------------------------------
// 4. Files.

fn path_cmd(traj: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["ur5", "path", "--trajectory", traj.to_str().unwrap(), "--task", "writing"];
    args.extend(extra);
    mkt(&args)
}

#[test]
fn meta_equal_to_out_and_out_equal_to_the_trajectory_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    let before = std::fs::read(&w).unwrap();
    let x = dir.path().join("x.csv");
    let xs = x.to_str().unwrap();
    for format in ["csv", "urscript", "ros-json"] {
        let o = path_cmd(&w, &["--format", format, "--out", xs, "--meta", xs]);
        assert_eq!(o.status.code(), Some(2), "{format}: {}", stderr(&o));
        assert!(stderr(&o).contains("--meta") && stderr(&o).contains("--out"), "{}", stderr(&o));
        assert!(!x.exists(), "{format}: nothing written");
    }
    // Another spelling of the same file.
    let dotted = dir.path().join(".").join("x.csv");
    let o = path_cmd(&w, &["--format", "csv", "--out", xs, "--meta", dotted.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // --out is the trajectory, or the trajectory is the CSV's default sidecar, or --meta is it.
    let ws = w.to_str().unwrap();
    let sidecar_named = dir.path().join("w");
    let w_meta = dir.path().join("w.meta.json");
    std::fs::copy(&w, &w_meta).unwrap();
    let meta_before = std::fs::read(&w_meta).unwrap();
    for (traj, extra) in [
        (w.clone(), vec!["--out", ws]),
        (w.clone(), vec!["--format", "csv", "--out", ws]),
        (w.clone(), vec!["--format", "csv", "--out", xs, "--meta", ws]),
        (w_meta.clone(), vec!["--format", "csv", "--out", sidecar_named.to_str().unwrap()]),
    ] {
        let o = path_cmd(&traj, &extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("--trajectory"), "{}", stderr(&o));
        assert_eq!(std::fs::read(&w).unwrap(), before, "{extra:?}: the trajectory is intact");
        assert_eq!(std::fs::read(&w_meta).unwrap(), meta_before);
        assert!(!x.exists() && !sidecar_named.exists());
    }
}

#[cfg(unix)]
#[test]
fn special_files_as_out_are_refused_and_left_as_they_are() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    // A FIFO.
    let fifo = dir.path().join("fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    // A symbolic link to a file (whose content must stay).
    let target = dir.path().join("target.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = dir.path().join("link.script");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    // A character device like /dev/null, made in the temporary folder when allowed (as root):
    // the test never points the command at a real device.
    let device = dir.path().join("null");
    let have_device = Command::new("mknod").arg(&device).args(["c", "1", "3"]).status().is_ok_and(|s| s.success());
    let mut cases = vec![(fifo.clone(), "FIFO"), (link.clone(), "symbolic link")];
    if have_device {
        cases.push((device.clone(), "device"));
    } else {
        eprintln!("mknod not allowed here: the device case is skipped");
    }
    for (out, kind) in &cases {
        for flag in ["--out", "--meta"] {
            let mut args = vec!["--format", "csv", flag, out.to_str().unwrap()];
            let plain = dir.path().join("plain.csv");
            if flag == "--meta" {
                args.extend(["--out", plain.to_str().unwrap()]);
            }
            let o = path_cmd(&w, &args);
            assert_eq!(o.status.code(), Some(2), "{kind} {flag}: {}", stderr(&o));
            assert!(stderr(&o).contains(flag) && stderr(&o).contains(kind), "{}", stderr(&o));
            assert!(!plain.exists());
        }
    }
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    if have_device {
        assert!(std::fs::symlink_metadata(&device).unwrap().file_type().is_char_device());
    }
    // A folder.
    let o = path_cmd(&w, &["--out", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("folder"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------------
// 5. Risky options, 6. negative numbers.

#[test]
fn risky_options_are_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    let arc = write_arc(dir.path());
    let out = dir.path().join("o.script");
    let os = out.to_str().unwrap();
    let cases: Vec<(&PathBuf, &str, Vec<&str>, &str)> = vec![
        (&w, "writing", vec!["--hover", "0"], "`--hover`"),
        (&arc, "pick-place", vec!["--approach-height", "0", "--add-approach", "on"], "`--approach-height`"),
        (&arc, "pick-place", vec!["--dwell", "0", "--gripper", "digital-out:0"], "`--dwell`"),
        (&arc, "pick-place", vec!["--dwell", "0", "--grasp-script", "rq_close()"], "`--dwell`"),
        (&w, "writing", vec!["--seed", "7,-1.57,1.57,-1.57,-1.57,0"], "`--seed`"),
        (&w, "writing", vec!["--seed=0,-1.57,1.57,-1.57,-1.57,-6.4"], "`--seed`"),
        (&arc, "pick-place", vec!["--grasp-script", "end"], "`--grasp-script`"),
        (&arc, "pick-place", vec!["--grasp-script", "set_digital_out(0, True)\n  end\ndef sneaky():"], "`--grasp-script`"),
        (&arc, "pick-place", vec!["--release-script", "def open_it():\n  set_digital_out(0, False)"], "`--release-script`"),
        (&arc, "pick-place", vec!["--release-script", "if True: end"], "`--release-script`"),
    ];
    for (traj, task, extra, needle) in &cases {
        let mut args = vec!["ur5", "path", "--trajectory", traj.to_str().unwrap(), "--task", task, "--out", os];
        args.extend(extra);
        let o = mkt(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
    // Words that contain `def` or `end` but are not the keywords, comments and strings pass.
    for script in
        ["send_gripper()", "gripper_end()", "end_force_mode()", "set_digital_out(0, True) # the end", "textmsg(\"end\")", "define = 1"]
    {
        let args = ["ur5", "path", "--trajectory", arc.to_str().unwrap(), "--task", "pick-place", "--grasp-script", script, "--out", os];
        let o = mkt(&args);
        assert!(o.status.success(), "{script}: {}", stderr(&o));
        assert!(std::fs::read_to_string(&out).unwrap().contains(script));
    }
    // The limits themselves are accepted (±2π seed; 1 mm hover).
    let o = path_cmd(&w, &["--seed=0,-1.57,1.57,-1.57,-1.57,6.283185307", "--hover", "0.001"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn negative_numbers_are_values_and_get_the_validations_message() {
    let dir = tempfile::tempdir().unwrap();
    let w = write_w(dir.path());
    for (flag, value) in [
        ("--rate", "-5"),
        ("--speed", "-0.1"),
        ("--duration", "-2"),
        ("--hover", "-0.01"),
        ("--letter-height", "-0.1"),
        ("--vmax-scale", "-0.5"),
        ("--amax", "-1"),
        ("--tolerance", "-1"),
        ("--ros-rate", "-50"),
        ("--ros-start", "-1"),
        ("--servo-gain", "-300"),
        ("--link-clearance", "-0.01"),
    ] {
        let o = path_cmd(&w, &[flag, value, "--format", if flag.starts_with("--ros") { "ros-json" } else { "urscript" }]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        let e = stderr(&o);
        assert!(!e.contains("unexpected argument"), "{flag} {value}: {e}");
        assert!(e.contains(&format!("`{flag}`")), "{flag} {value}: {e}");
    }
    let o = path_cmd(&w, &["--waypoints", "-3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--waypoints") && !stderr(&o).contains("unexpected argument"), "{}", stderr(&o));
}
