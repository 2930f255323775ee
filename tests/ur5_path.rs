//! Joint paths (UR5.md §6–9): continuity, limits after time scaling, task mapping, rejection of
//! unreachable tasks and of jumps with the sample times named.
//!
//! Inputs: the built-in letter W (`data/letters/W.json`, demo 0, PbDlib, t = sample index), the
//! built-in `data/pick-place/3D-cube-pick.json` demo 0 (raw, with a 7.6 cm recording glitch
//! between samples 82 and 83), and a smooth synthetic pick-and-place arc.

// UR5.md's examples are rounded to 6 decimals; −1.570796 is one of them, not a typo for π/2.
#![allow(clippy::approx_constant)]

use std::f64::consts::PI;

mod common;
use common::demo;

use mkt_gmm::kinematics::{
    fk, ik, plan_path, AddApproach, BranchPolicy, JointPath, KinematicsError, MotionParams, Phase, Placement, Pose, Robot, SampleProblem,
    Scale, Task, TaskParams, WritingParams,
};
use nalgebra::{Matrix3, Vector3};

/// A smooth pick-and-place arc in the ds-opt (KUKA) frame: 200 samples over 3.5 s, lifting
/// 0.18 m between a pick and a place 0.7 m apart.
fn arc() -> (Vec<f64>, Vec<f64>) {
    let n = 200;
    let mut t = Vec::new();
    let mut x = Vec::new();
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let u = s * s * (3.0 - 2.0 * s);
        t.push(3.5 * s);
        x.extend([-0.55 + 0.15 * u, -0.35 + 0.7 * u, 0.37 + 0.18 * (PI * s).sin()]);
    }
    (t, x)
}

/// The error of a planning call that must fail (without printing a whole path when it does not).
fn expect_err(r: Result<JointPath, KinematicsError>) -> KinematicsError {
    match r {
        Ok(p) => panic!("planned {} samples where an error was expected", p.len()),
        Err(e) => e,
    }
}

fn writing(robot: &Robot) -> JointPath {
    let (t, x) = demo("letters/W.json", 0);
    plan_path(robot, &TaskParams::writing(), &MotionParams::default(), &t, &x).unwrap()
}

/// Every property a planned path must have.
fn check_path(p: &JointPath, task: &TaskParams) {
    let n = p.len();
    assert!(n > 10);
    assert!((p.dt - p.t[1]).abs() < 1e-12);
    for i in 0..n {
        assert!((p.t[i] - i as f64 * p.dt).abs() < 1e-9);
        for j in 0..6 {
            assert!(p.q[i][j] >= p.robot.limits.lower[j] && p.q[i][j] <= p.robot.limits.upper[j], "joint {j} out of limits at {i}");
            assert!(p.qd[i][j].abs() <= p.velocity_limit[j] + 1e-9, "speed at {i}, joint {j}: {}", p.qd[i][j]);
            assert!(p.qdd[i][j].abs() <= p.acceleration_limit + 1e-9, "acceleration at {i}, joint {j}: {}", p.qdd[i][j]);
            if i > 0 {
                // No jump: one step never moves a joint further than the speed limit allows.
                let step = (p.q[i][j] - p.q[i - 1][j]).abs();
                assert!(step <= p.velocity_limit[j] * p.dt + 1e-12, "jump of {step} rad at {i}, joint {j}");
            }
        }
        // The joints put the TCP where the plan says, to 1e-9.
        let tcp = fk(&p.robot.dh, &p.q[i]).then(&task.tcp);
        assert!(tcp.max_abs_diff(&p.tcp_pose(i)) < 1e-9, "FK of sample {i} is off the planned TCP pose");
        assert!(p.q[i].iter().chain(&p.qd[i]).chain(&p.qdd[i]).all(|v| v.is_finite()));
    }
    // Starts and ends at rest.
    assert!(p.qd[0].iter().chain(&p.qd[n - 1]).all(|v| v.abs() < 1e-3), "{:?} {:?}", p.qd[0], p.qd[n - 1]);
    // Locked branch.
    assert!(p.branch.iter().all(|&b| b == p.branch[0]));
    // Every link above the table with the default clearance (FK, frame by frame).
    common::assert_links_clear(p, mkt_gmm::kinematics::DEFAULT_LINK_MARGIN);
}

#[test]
fn ur5_md_pen_and_hover_examples_are_reproduced_by_the_ik() {
    // UR5.md §9.1 (UR5e, defaults): pen tip at the plane origin, flange at (−0.45, −0.10, 0.15),
    // branch 2 gives q = [−0.074689, −1.292036, 2.252956, −2.531717, −1.570796, −0.074689];
    // 20 mm higher: [−0.074689, −1.340324, 2.238036, −2.468509, −1.570796, −0.074689].
    // §10.2: 5 mm along +u: [−0.075544, −1.300910, 2.266394, −2.536280, −1.570796, −0.075544].
    let pen = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    let cases = [
        ([-0.45, -0.10, 0.15], [-0.074689, -1.292036, 2.252956, -2.531717, -1.570796, -0.074689]),
        ([-0.45, -0.10, 0.17], [-0.074689, -1.340324, 2.238036, -2.468509, -1.570796, -0.074689]),
        ([-0.445, -0.10, 0.15], [-0.075544, -1.300910, 2.266394, -2.536280, -1.570796, -0.075544]),
    ];
    for (p, expected) in cases {
        let flange = Pose { rotation: pen, translation: Vector3::from(p) };
        let q = ik(&Robot::UR5E.dh, &flange, 0.0).branch(2).unwrap();
        assert!(q.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6), "{p:?}: {q:?}");
    }
}

#[test]
fn the_letter_w_plans_on_both_robots_within_every_limit() {
    for robot in [Robot::UR5, Robot::UR5E] {
        let p = writing(&robot);
        check_path(&p, &TaskParams::writing());
        assert_eq!(p.first_branch(), 2, "the default seed (tool-down home) picks branch 2");
        assert!((p.dt - robot.step_time).abs() < 1e-15);
        // Hover → pen down → letter → pen up; the letter is on the plane (z = 0), 0.10 m tall.
        let (first, last) = (p.tcp_position[0], p.tcp_position[p.len() - 1]);
        assert!((first[2] - 0.02).abs() < 1e-12 && (last[2] - 0.02).abs() < 1e-12);
        let task: Vec<_> = (0..p.len()).filter(|&i| p.phase[i] == Phase::Task).collect();
        assert!(task.iter().all(|&i| p.tcp_position[i][2].abs() < 1e-12));
        let ys: Vec<f64> = task.iter().map(|&i| p.tcp_position[i][1]).collect();
        let height = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - ys.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((height - 0.10).abs() < 2e-3, "letter height {height}");
        assert_eq!(p.phase[0], Phase::Approach);
        assert_eq!(p.phase[p.len() - 1], Phase::Retreat);
    }
}

#[test]
fn peak_base_speed_of_a_five_second_w_matches_ur5_md() {
    // UR5.md §8: the 10 cm W (2Dletters demo 0) on the default UR5e plane, drawn in 5 s, needs
    // at most 0.62 rad/s on the base joint (and the same on wrist 3); in 2 s, 1.56 rad/s. Our
    // stroke adds 0.5 s ramps and interpolates by a spline, so allow 5 %.
    let (t, x) = demo("letters/W.json", 0);
    for (duration, reference) in [(5.0, 0.62), (2.0, 1.56)] {
        let mut task = TaskParams::writing();
        if let Task::Writing(w) = &mut task.task {
            w.duration = Some(duration);
        }
        let motion = MotionParams { speed_fraction: 1.0, a_max: 100.0, force: true, ..MotionParams::default() };
        let p = plan_path(&Robot::UR5E, &task, &motion, &t, &x).unwrap();
        assert!((p.time_scale - 1.0).abs() < 1e-3);
        let base = p.peak_velocity[0];
        assert!((base / reference - 1.0).abs() < 0.05, "{duration} s: {base} rad/s vs {reference}");
        assert!((p.peak_velocity[5] - base).abs() < 1e-6, "wrist 3 follows the base joint");
    }
}

#[test]
fn a_fast_request_is_slowed_down_and_reported() {
    let (t, x) = demo("letters/W.json", 0);
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        w.duration = Some(0.5);
    }
    let p = plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x).unwrap();
    check_path(&p, &task);
    assert!(p.time_scale > 2.0, "time scale {}", p.time_scale);
    assert!(p.warnings.iter().any(|w| w.message.contains("time scaled")));
}

#[test]
fn an_unreachable_plane_is_rejected_with_the_sample_times() {
    let (t, x) = demo("letters/W.json", 0);
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        // 0.85 m out: the letter's far part is beyond reach, the near part is not.
        w.plane = Pose::from_translation(-0.85, -0.10, 0.0);
    }
    let err = expect_err(plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x));
    let KinematicsError::Unreachable { samples, total, .. } = &err else { panic!("{err}") };
    assert!(!samples.is_empty() && samples.len() < *total, "{} of {total}", samples.len());
    assert!(samples.iter().all(|s| matches!(s.problem, SampleProblem::Unreachable(_) | SampleProblem::BranchUnreachable { .. })));
    let msg = err.to_string();
    let first = &samples[0];
    assert!(msg.contains(&format!("t = {:.3}", first.t)), "{msg}");
    assert!(msg.contains("trajectory t = ") || first.source_t.is_none(), "{msg}");
    assert!(msg.contains("out of reach"), "{msg}");
}

#[test]
fn a_jump_in_the_trajectory_is_never_passed_on_silently() {
    // The raw cube demo 0 jumps 7.6 cm between two samples (a recording glitch).
    let (t, x) = demo("pick-place/3D-cube-pick.json", 0);
    for robot in [Robot::UR5, Robot::UR5E] {
        let err = expect_err(plan_path(&robot, &TaskParams::pick_place(), &MotionParams::default(), &t, &x));
        let KinematicsError::OverLimit { samples, .. } = &err else { panic!("{err}") };
        assert!(samples.iter().all(|s| s.phase == Phase::Task));
        // The glitch is at trajectory t ≈ 0.848–0.858 s; the offending samples include it.
        assert!(samples.iter().any(|s| s.source_t.is_some_and(|st| (0.84..0.87).contains(&st))), "{err}");
        assert!(err.to_string().contains("t = "), "{err}");
    }
}

#[test]
fn pick_and_place_fits_into_the_workspace_on_both_robots() {
    let (t, x) = arc();
    for robot in [Robot::UR5, Robot::UR5E] {
        let task = TaskParams::pick_place();
        let p = plan_path(&robot, &task, &MotionParams::default(), &t, &x).unwrap();
        check_path(&p, &task);
        // above(pick) → pick → grasp → lift-off → the carry → set-down → release → above(place)
        // (issue 24: the lift-off is a retreat from the pick, the set-down an approach to the place).
        let mut phases: Vec<Phase> = p.phase.clone();
        phases.dedup();
        assert_eq!(phases, [Phase::Approach, Phase::Grasp, Phase::Retreat, Phase::Task, Phase::Approach, Phase::Release, Phase::Retreat]);
        let shift = Vector3::from(p.task.translation.unwrap());
        let pick = Vector3::from(p.task.pick.unwrap());
        assert!((pick - (Vector3::new(x[0], x[1], x[2]) + shift)).norm() < 1e-12, "the pick point is the placed first point");
        assert!((Vector3::from(p.tcp_position[0]) - pick - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-12, "starts 0.10 m above the pick");
        // A pure translation: every task sample is the input curve shifted.
        for i in (0..p.len()).filter(|&i| p.phase[i] == Phase::Task) {
            let z = p.tcp_position[i][2];
            assert!((0.0..=0.30 + 1e-9).contains(&z), "height {z}");
        }
        // The grasp dwell holds still for 0.5 s, whatever the time scale (issue 12).
        let grasp = p.phase.iter().filter(|&&ph| ph == Phase::Grasp).count() as f64 * p.dt;
        assert!((grasp - 0.5).abs() < 3.0 * p.dt, "grasp {grasp} s at time scale {}", p.time_scale);
    }
}

#[test]
fn pick_and_place_as_is_far_away_is_unreachable() {
    let (t, x) = arc();
    let mut task = TaskParams::pick_place();
    if let Task::PickPlace(pp) = &mut task.task {
        pp.placement = Placement::Pose { translation: [1.5, 0.0, 0.0], yaw: 0.0 };
        pp.add_approach = AddApproach::Off;
    }
    let err = expect_err(plan_path(&Robot::UR5E, &task, &MotionParams::default(), &t, &x));
    assert!(matches!(err, KinematicsError::Unreachable { .. }), "{err}");
}

#[test]
fn bad_input_is_refused_with_a_named_reason() {
    let (t, x) = demo("letters/W.json", 0);
    let task = TaskParams::writing();
    let m = MotionParams::default();
    let r = Robot::UR5;
    type Plan<'a> = Box<dyn Fn() -> Result<JointPath, KinematicsError> + 'a>;
    let cases: Vec<(Plan<'_>, &str)> = vec![
        (Box::new(|| plan_path(&r, &task, &m, &t[..1], &x[..2])), "at least 2"),
        (Box::new(|| plan_path(&r, &task, &m, &t, &x[..x.len() - 1])), "2D positions"),
        (Box::new(|| plan_path(&r, &TaskParams::pick_place(), &m, &t, &x)), "3D positions"),
        (
            Box::new(|| {
                let mut x = x.clone();
                x[10] = f64::NAN;
                plan_path(&r, &task, &m, &t, &x)
            }),
            "not a finite number",
        ),
        (
            Box::new(|| {
                let mut t = t.clone();
                t[5] = t[4];
                plan_path(&r, &task, &m, &t, &x)
            }),
            "increase strictly",
        ),
        (Box::new(|| plan_path(&r, &task, &MotionParams { rate_hz: Some(500.0), ..m }, &t, &x)), "controller rate"),
        (Box::new(|| plan_path(&r, &task, &MotionParams { a_max: 6.0, ..m }, &t, &x)), "set `force`"),
        (Box::new(|| plan_path(&r, &task, &MotionParams { speed_fraction: 1.5, ..m }, &t, &x)), "vmaxScale"),
        (Box::new(|| plan_path(&r, &task, &MotionParams { branch: Some(9), ..m }, &t, &x)), "0..7"),
        (
            Box::new(|| {
                let mut task = task;
                if let Task::Writing(w) = &mut task.task {
                    w.scale = Scale::Fit { height: -1.0, width: None };
                }
                plan_path(&r, &task, &m, &t, &x)
            }),
            "letterHeight",
        ),
    ];
    for (run, needle) in cases {
        let e = expect_err(run()).to_string();
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
    // Forced, a higher acceleration is allowed (with a warning).
    let p = plan_path(&r, &task, &MotionParams { a_max: 6.0, force: true, ..m }, &t, &x).unwrap();
    assert!(p.warnings.iter().any(|w| w.message.contains("above the 1.4")));
}

#[test]
fn a_requested_branch_is_used_and_planning_is_deterministic() {
    let (t, x) = demo("letters/W.json", 0);
    let task = TaskParams::writing();
    let a = plan_path(&Robot::UR5E, &task, &MotionParams::default(), &t, &x).unwrap();
    let b = plan_path(&Robot::UR5E, &task, &MotionParams::default(), &t, &x).unwrap();
    assert_eq!(a, b);
    // Branch 0 (the other wrist) reaches the default plane too, with the wrist flipped.
    let other = plan_path(&Robot::UR5E, &task, &MotionParams { branch: Some(0), ..MotionParams::default() }, &t, &x).unwrap();
    check_path(&other, &task);
    assert!(other.branch.iter().all(|&b| b == 0));
    // Free branch policy still never jumps.
    let free =
        plan_path(&Robot::UR5E, &task, &MotionParams { branch_policy: BranchPolicy::Free, ..MotionParams::default() }, &t, &x).unwrap();
    check_path(&free, &task);
}

#[test]
fn a_tilted_writing_plane_keeps_the_pen_normal_to_it() {
    // A plane tilted 30° about base x: the pen (tool z) must point along −n everywhere.
    let (t, x) = demo("letters/W.json", 0);
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        w.plane = Pose::from_ur_pose(&[-0.45, -0.10, 0.10, PI / 6.0, 0.0, 0.0]);
    }
    let p = plan_path(&Robot::UR5E, &task, &MotionParams::default(), &t, &x).unwrap();
    check_path(&p, &task);
    let Task::Writing(WritingParams { plane, .. }) = task.task else { unreachable!() };
    let n = plane.rotation.column(2).into_owned();
    for i in 0..p.len() {
        let tool_z = fk(&p.robot.dh, &p.q[i]).then(&task.tcp).rotation.column(2).into_owned();
        assert!((tool_z + n).norm() < 1e-9);
    }
}

#[test]
fn the_default_plane_is_fine_over_the_whole_suggested_square() {
    // UR5.md §9.1: over a 0.2 m × 0.2 m square around the default plane centre, on both robots,
    // L = 0.15 m, branch 2: |sin q3| ≥ 0.56 and sin q5 = ±1. A square traced as a "letter".
    let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]];
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for k in 0..4 {
        for s in 0..50 {
            let u = s as f64 / 50.0;
            t.push((k * 50 + s) as f64);
            x.push(corners[k][0] + u * (corners[k + 1][0] - corners[k][0]));
            x.push(corners[k][1] + u * (corners[k + 1][1] - corners[k][1]));
        }
    }
    let mut task = TaskParams::writing();
    if let Task::Writing(w) = &mut task.task {
        w.scale = Scale::Fit { height: 0.2, width: None };
    }
    for robot in [Robot::UR5, Robot::UR5E] {
        let p = plan_path(&robot, &task, &MotionParams::default(), &t, &x).unwrap();
        check_path(&p, &task);
        for q in &p.q {
            assert!(q[2].sin().abs() >= 0.55, "{}: |sin q3| = {}", robot.name, q[2].sin().abs());
            assert!((q[4].sin().abs() - 1.0).abs() < 1e-9);
        }
        assert!(p.warnings.iter().all(|w| w.singularity.is_none()));
    }
}

/// The continuity rule of UR5.md §6 with the full 8-solution solve at every sample, written out
/// independently of the planner: the planner solves only the locked branch's closed form where
/// the rule allows it (`ik_branch`), and must still choose exactly these solutions, bit for bit.
fn full_solve_selection(p: &JointPath, motion: &MotionParams) -> Vec<(u8, [f64; 6])> {
    use std::f64::consts::TAU;
    let (limits, weights) = (&p.robot.limits, p.robot.limits.velocity.map(|v| 1.0 / v));
    let tcp_inv = p.tcp.inverse();
    let mut prev = motion.seed;
    let mut locked = None;
    let mut out = Vec::new();
    for i in 0..p.len() {
        let flange = Pose {
            rotation: p.tcp_rotation * tcp_inv.rotation,
            translation: Vector3::from(p.tcp_position[i]) + p.tcp_rotation * tcp_inv.translation,
        };
        let wanted = if i == 0 { motion.branch } else { locked.filter(|_| motion.branch_policy == BranchPolicy::Locked) };
        let mut best: Option<(f64, f64, u8, [f64; 6])> = None;
        for s in ik(&p.robot.dh, &flange, prev[5]).iter().filter(|s| wanted.is_none_or(|b| b == s.branch)) {
            let mut q = s.q;
            let mut inside = true;
            for j in 0..6 {
                q[j] += TAU * ((prev[j] - q[j]) / TAU).round();
                if q[j] > limits.upper[j] {
                    q[j] -= TAU;
                }
                if q[j] < limits.lower[j] {
                    q[j] += TAU;
                }
                inside &= q[j] >= limits.lower[j] && q[j] <= limits.upper[j];
            }
            if !inside {
                continue;
            }
            let worst = (0..6).map(|j| (q[j] - prev[j]).abs() * weights[j]).fold(0.0, f64::max);
            let sum: f64 = (0..6).map(|j| (q[j] - prev[j]).powi(2)).sum();
            if best.is_none_or(|(w, ss, _, _)| worst < w - 1e-12 || (worst <= w + 1e-12 && sum < ss)) {
                best = Some((worst, sum, s.branch, q));
            }
        }
        let (_, _, b, q) = best.expect("a planned path has a solution at every sample");
        if i == 0 {
            locked = Some(b);
        }
        out.push((b, q));
        prev = q;
    }
    out
}

#[test]
fn the_locked_branch_fast_path_chooses_what_the_full_solve_chooses() {
    let (w_t, w_x) = demo("letters/W.json", 0);
    let (a_t, a_x) = arc();
    let (c_t, c_x) = demo("pick-place/3D-cube-pick.json", 0);
    let locked = MotionParams::default();
    let branch0 = MotionParams { branch: Some(0), ..MotionParams::default() };
    let free = MotionParams { branch_policy: BranchPolicy::Free, ..MotionParams::default() };
    let mut planned = 0;
    for robot in [Robot::UR5, Robot::UR5E] {
        for (task, t, x) in
            [(TaskParams::writing(), &w_t, &w_x), (TaskParams::pick_place(), &a_t, &a_x), (TaskParams::pick_place(), &c_t, &c_x)]
        {
            for motion in [locked, branch0, free] {
                // The glitchy cube demo may be refused (a jump); the others must plan.
                let Ok(p) = plan_path(&robot, &task, &motion, t, x) else { continue };
                planned += 1;
                let expected = full_solve_selection(&p, &motion);
                for (i, (b, q)) in expected.iter().enumerate() {
                    assert_eq!(p.branch[i], *b, "{} sample {i}: branch", robot.label);
                    assert!(
                        p.q[i].iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{} sample {i}: {:?} vs {q:?}",
                        robot.label,
                        p.q[i]
                    );
                }
            }
        }
    }
    assert!(planned >= 12, "only {planned} paths planned");
}
