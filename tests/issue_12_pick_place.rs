//! Issue 12, pick-and-place semantics: vertical approach and retreat at the pick and the place,
//! the carried path never lower than the higher of the pick and place surfaces plus the
//! object's clearance ([`DEFAULT_CARRY_CLEARANCE`], issue 24; it was the lower one minus 5 mm),
//! and the gripper dwell kept in seconds when the planner slows down.
//!
//! Input: a synthetic arc that leaves the pick point downwards (a 34 mm dip below the grasp
//! height right after the grasp, as reported for the fitted 3D-cube-pick path) before lifting.

mod common;

use mkt_gmm::kinematics::carry::DEFAULT_CARRY_CLEARANCE;
use mkt_gmm::kinematics::{plan_path, MotionParams, Phase, Placement, Robot, Task, TaskParams, DEFAULT_LINK_MARGIN, ROBOTS};

/// 300 samples over 4 s from (0.45, −0.25, 0.05) to (0.45, 0.25, 0.05) in the base frame,
/// z(s) = 0.05 + 1.8 s (1 − s)(s − 0.3): 34 mm below the pick at s ≈ 0.15, then a 0.14 m lift.
fn dipping_arc() -> (Vec<f64>, Vec<f64>) {
    let n = 300;
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        t.push(4.0 * s);
        x.extend([0.45, -0.25 + 0.5 * s, 0.05 + 1.8 * s * (1.0 - s) * (s - 0.3)]);
    }
    (t, x)
}

fn as_is() -> TaskParams {
    let mut task = TaskParams::pick_place();
    if let Task::PickPlace(p) = &mut task.task {
        p.placement = Placement::AsIs;
    }
    task
}

#[test]
fn the_carried_path_never_dips_below_the_pick_and_place_height() {
    let (t, x) = dipping_arc();
    for robot in ROBOTS {
        let p = plan_path(&robot, &as_is(), &MotionParams::default(), &t, &x).unwrap();
        common::assert_links_clear(&p, DEFAULT_LINK_MARGIN);
        let (pick, place) = (p.task.pick.unwrap(), p.task.place.unwrap());
        let floor = pick[2].max(place[2]) + DEFAULT_CARRY_CLEARANCE;
        // The carry (between the vertical lift-off and set-down), spline overshoot included.
        let lowest =
            p.tcp_position.iter().zip(&p.phase).filter(|(_, &ph)| ph == Phase::Task).map(|(q, _)| q[2]).fold(f64::INFINITY, f64::min);
        assert!(lowest >= floor - 1e-6, "{}: lowest {lowest}, floor {floor}", robot.name);
        assert!(p.warnings.iter().any(|w| w.message.contains("the carry went")), "{:?}", p.warnings);
        // The pick and the place themselves are passed exactly.
        let at = |phase| p.tcp_position[p.phase.iter().position(|&ph| ph == phase).unwrap()];
        assert!((0..3).all(|j| (at(Phase::Grasp)[j] - pick[j]).abs() < 1e-9));
        assert!((0..3).all(|j| (at(Phase::Release)[j] - place[j]).abs() < 1e-9));
    }
}

#[test]
fn approach_and_retreat_are_vertical() {
    let (t, x) = dipping_arc();
    let p = plan_path(&Robot::UR5, &as_is(), &MotionParams::default(), &t, &x).unwrap();
    let (pick, place) = (p.task.pick.unwrap(), p.task.place.unwrap());
    let first_grasp = p.phase.iter().position(|&ph| ph == Phase::Grasp).unwrap();
    let last_release = p.phase.iter().rposition(|&ph| ph == Phase::Release).unwrap();
    for i in 0..first_grasp {
        let q = p.tcp_position[i];
        assert!((q[0] - pick[0]).abs() < 1e-9 && (q[1] - pick[1]).abs() < 1e-9 && q[2] >= pick[2] - 1e-9, "approach sample {i}: {q:?}");
    }
    for i in last_release + 1..p.len() {
        let q = p.tcp_position[i];
        assert!((q[0] - place[0]).abs() < 1e-9 && (q[1] - place[1]).abs() < 1e-9 && q[2] >= place[2] - 1e-9, "retreat sample {i}: {q:?}");
    }
}

#[test]
fn the_dwell_keeps_its_seconds_when_the_path_is_slowed_down() {
    let (t, x) = dipping_arc();
    let mut task = as_is();
    if let Task::PickPlace(pp) = &mut task.task {
        // Far too fast: the planner must slow the motion down several times.
        pp.duration = Some(0.4);
        pp.dwell = 0.8;
    }
    let p = plan_path(&Robot::UR5, &task, &MotionParams::default(), &t, &x).unwrap();
    assert!(p.time_scale > 2.0, "time scale {}", p.time_scale);
    for phase in [Phase::Grasp, Phase::Release] {
        let held = p.phase.iter().filter(|&&ph| ph == phase).count() as f64 * p.dt;
        assert!((held - 0.8).abs() <= 2.0 * p.dt, "{phase:?} held {held} s at time scale {}", p.time_scale);
    }
}

#[test]
fn an_unreachable_retreat_keeps_the_feasible_part_and_names_the_intervals() {
    // Reported: in the app, one unreachable retreat made the arm vanish and the joint plot go
    // blank. Approach and retreat 0.6 m above pick and place: their upper parts are out of
    // reach (the flange would be ≈ 0.93 m from the shoulder), the carried path is not.
    use mkt_gmm::kinematics::{plan_path_partial, InfeasibleReason, Safety};
    let (t, x) = dipping_arc();
    let mut task = as_is();
    if let Task::PickPlace(pp) = &mut task.task {
        pp.approach_height = 0.6;
    }
    let m = MotionParams::default();
    assert!(plan_path(&Robot::UR5, &task, &m, &t, &x).is_err());
    let partial = plan_path_partial(&Robot::UR5, &task, &m, &Safety::default(), &t, &x).unwrap();
    let p = &partial.path;
    assert!(!partial.intervals.is_empty());
    assert_eq!(partial.feasible.len(), p.len());
    for iv in &partial.intervals {
        assert!(matches!(iv.phase, Phase::Approach | Phase::Retreat), "{iv:?}");
        assert!(matches!(iv.reason, InfeasibleReason::Unreachable | InfeasibleReason::Clearance | InfeasibleReason::Limit), "{iv:?}");
        assert!(iv.t_start <= iv.t_end && !iv.message.is_empty());
        assert!((iv.samples[0]..=iv.samples[1]).all(|i| !partial.feasible[i]));
    }
    // The carried path and the grasp and release are feasible, and the arm is where the plan
    // says on every feasible sample.
    for i in 0..p.len() {
        if matches!(p.phase[i], Phase::Task | Phase::Grasp | Phase::Release) {
            assert!(partial.feasible[i], "sample {i} ({:?})", p.phase[i]);
        }
        if partial.feasible[i] {
            let tcp = mkt_gmm::kinematics::fk(&p.robot.dh, &p.q[i]).then(&p.tcp).translation;
            assert!((0..3).all(|j| (tcp[j] - p.tcp_position[i][j]).abs() < 1e-9), "sample {i}");
        }
    }
    // A feasible path has no intervals.
    let ok = plan_path_partial(&Robot::UR5, &as_is(), &m, &Safety::default(), &t, &x).unwrap();
    assert!(ok.intervals.is_empty() && ok.feasible.iter().all(|&f| f));
}
