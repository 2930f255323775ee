//! A joint path as few `movel` targets, and the check of what the robot does between them.
//!
//! The decimated URScript program ([`super::export::urscript_decimated`]) sends the controller
//! `movel` targets: joint vectors of the planned path, between which the controller moves the
//! TCP along straight lines (orientation slerped) with its own IK, blending each corner within
//! a radius r. This module chooses the targets and asks the safety model about those lines,
//! since the robot follows them and not the dense path the planner checked:
//!
//! 1. **Targets.** Per moving run (between the gripper waits, whose ends are always kept),
//!    Ramer–Douglas–Peucker on the TCP positions with threshold ε = tolerance/2 ([`rdp`]): every
//!    planned sample lies within ε of the polyline of the kept ones. Blends
//!    r_k = min(ε, ½|p_k − p_{k−1}|, ½|p_{k+1} − p_k|) keep every blend within r_k ≤ ε of its
//!    corner (a planned point), so the TCP stays within ε + ε = the tolerance of the path.
//! 2. **Lines.** Each straight line between consecutive targets a → b is sampled every
//!    [`LINE_STEP`] (at least as densely as the planned samples between them); at each sample
//!    the closed-form IK on the planned branch, lifted to the 2π-equivalent nearest the
//!    previous sample ([`super::path`]'s rule), must exist within the joint limits, move no
//!    joint more than [`MAX_LINE_JOINT_STEP`] per sample (no branch flip, no spin near a
//!    singularity), end in the planned configuration of b, and pass
//!    [`Safety::check_carrying`] (table, safety planes, link clearance, self-collision, and the
//!    carried object where the gripper holds it at a or b, as the planner checked it).
//! 3. **Refinement.** A line that fails gets the planned sample halfway between a and b as a
//!    new target, and both halves are checked again; lines between neighbouring samples are
//!    what the servoj stream itself executes, so a failure there is an error that points to it.
//!
//! The blends are not sampled: each lies within r ≤ ε (≤ 50 mm at the largest tolerance, 0.25 mm
//! at the default) of a checked line point.

use nalgebra::{Rotation3, UnitQuaternion};

use super::ik::ik_branch;
use super::path::{lift, JointPath};
use super::phase::Phase;

use super::error::KinematicsError;
use super::robot::Pose;
use super::safety::Safety;

/// Largest TCP step (m) between the checked points of a straight `movel` line.
pub const LINE_STEP: f64 = 0.5e-3;

/// Largest change of any joint (rad) between neighbouring checked points of a line: a larger
/// one is a branch flip or a spin near a singularity, which the controller would refuse or
/// execute violently.
pub const MAX_LINE_JOINT_STEP: f64 = 0.05;

/// Distance between two points (m).
pub(crate) fn distance(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Distance of `p` from the segment `a`–`b`.
pub(crate) fn segment_distance(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let s = if len2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    distance(p, &[a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]])
}

/// Ramer–Douglas–Peucker on a polyline: the indices kept (the first, the last, and every
/// point farther than `eps` from the chord of its kept neighbours), so every point lies within
/// `eps` of the polyline of the kept ones.
pub(crate) fn rdp(points: &[[f64; 3]], eps: f64) -> Vec<usize> {
    let n = points.len();
    if n < 3 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let far =
            (a + 1..b).map(|i| (i, segment_distance(&points[i], &points[a], &points[b]))).fold(
                (a, 0.0),
                |m, x| {
                    if x.1 > m.1 {
                        x
                    } else {
                        m
                    }
                },
            );
        if far.1 > eps {
            keep[far.0] = true;
            stack.push((a, far.0));
            stack.push((far.0, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// The moving runs of a path (between the gripper dwells), as (start, end) sample indices;
/// `start` is where the arm already is (sample 0, or the last sample of a dwell).
pub(crate) fn moving_runs(path: &JointPath) -> Vec<(usize, usize)> {
    let dwell = |i: usize| matches!(path.phase[i], Phase::Grasp | Phase::Release);
    let mut runs = Vec::new();
    let mut i = 0;
    while i < path.len() {
        if dwell(i) {
            i += 1;
            continue;
        }
        let start = i.saturating_sub(1);
        while i + 1 < path.len() && !dwell(i + 1) {
            i += 1;
        }
        runs.push((start, i));
        i += 1;
    }
    runs
}

/// The kept sample indices of every moving run for the RDP threshold `eps` (without each
/// run's start, where the arm already is).
pub(crate) fn decimate(path: &JointPath, eps: f64) -> Vec<Vec<usize>> {
    moving_runs(path).into_iter().map(|(a, b)| rdp(&path.tcp_position[a..=b], eps).into_iter().skip(1).map(|k| a + k).collect()).collect()
}

/// Why a straight line between two targets is refused: at which point, and what happens.
#[derive(Debug, Clone, PartialEq)]
pub struct LineFailure {
    /// The fraction of the line (0..1) where it happens.
    pub at: f64,
    /// What happens there.
    pub reason: String,
}

/// Checks the straight `movel` line from sample `a` (where the arm is, in `path.q[a]`) to the
/// target sample `b` (step 2 of the module doc).
///
/// # Errors
/// The first point of the line that fails, and why.
pub fn check_line(path: &JointPath, safety: &Safety, a: usize, b: usize) -> Result<(), LineFailure> {
    let (pa, pb) = (path.tcp_pose(a), path.tcp_pose(b));
    let length = (pb.translation - pa.translation).norm();
    let steps = ((length / LINE_STEP).ceil() as usize).max(b.saturating_sub(a)).max(1);
    let quaternion = |p: &Pose| UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(p.rotation));
    let (qa, qb) = (quaternion(&pa), quaternion(&pb));
    let flange_of_tcp = path.tcp.inverse();
    let branch = path.branch[a];
    let held = path.held(a).or(path.held(b));
    let mut prev = path.q[a];
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let fail = |reason: String| LineFailure { at: s, reason };
        let rotation = qa.try_slerp(&qb, s, 1e-12).unwrap_or(qa).to_rotation_matrix().into_inner();
        let tcp = Pose { rotation, translation: pa.translation.lerp(&pb.translation, s) };
        let flange = tcp.then(&flange_of_tcp);
        let q = ik_branch(&path.robot.dh, &flange, branch, prev[5]).map_err(|f| fail(f.describe().into()))?;
        let q = lift(&q, &prev, &path.robot).map_err(|_| fail("a joint would leave its limits".into()))?;
        if (0..6).any(|j| (q[j] - prev[j]).abs() > MAX_LINE_JOINT_STEP) {
            return Err(fail("a joint would jump (a branch change or a singularity)".into()));
        }
        if let Some(v) = safety.check_carrying(&path.robot, &q, &path.tcp, held) {
            return Err(fail(v.describe()));
        }
        prev = q;
    }
    if (0..6).any(|j| (prev[j] - path.q[b][j]).abs() > 1e-6) {
        return Err(LineFailure { at: 1.0, reason: "the line ends away from the planned configuration".into() });
    }
    Ok(())
}

/// Refines the kept targets of every moving run (`runs`, as [`decimate`] returns them) until
/// `check(a, b)` accepts every line between consecutive ones (step 3 of the module doc).
///
/// # Errors
/// [`KinematicsError::InvalidParam`] (`tolerance`) naming the time and the reason of a line
/// between neighbouring samples that `check` refuses.
pub(crate) fn refine(
    path: &JointPath,
    mut runs: Vec<Vec<usize>>,
    check: impl Fn(usize, usize) -> Result<(), LineFailure>,
) -> Result<Vec<Vec<usize>>, KinematicsError> {
    for ((start, _), kept) in moving_runs(path).into_iter().zip(runs.iter_mut()) {
        let mut out = Vec::with_capacity(kept.len());
        let mut from = start;
        // Targets still to reach, nearest last.
        let mut todo: Vec<usize> = kept.iter().rev().copied().collect();
        while let Some(to) = todo.pop() {
            match check(from, to) {
                Ok(()) => {
                    out.push(to);
                    from = to;
                }
                Err(_) if to > from + 1 => {
                    todo.push(to);
                    todo.push(from + (to - from) / 2);
                }
                Err(f) => {
                    return Err(KinematicsError::InvalidParam {
                        name: "tolerance",
                        reason: format!(
                            "a straight movel line from the sample at t = {:.3} s to the next would fail ({}); write the servoj stream (`servoj`)",
                            path.t[from],
                            f.reason
                        ),
                    })
                }
            }
        }
        *kept = out;
    }
    Ok(runs)
}

/// The targets of the decimated program at RDP threshold `eps` (m), refined until every
/// straight line between them passes [`check_line`] under `safety`.
///
/// # Errors
/// As [`refine`].
pub fn safe_targets(path: &JointPath, eps: f64, safety: &Safety) -> Result<Vec<Vec<usize>>, KinematicsError> {
    refine(path, decimate(path, eps), |a, b| check_line(path, safety, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::options::{PathOptions, TaskKind};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn letter() -> JointPath {
        let n = 200;
        let times: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64 * std::f64::consts::TAU;
                vec![s.sin(), (2.0 * s).sin() * 0.5]
            })
            .collect();
        PathOptions::default().plan(TaskKind::Writing, &times, &rows).unwrap()
    }

    #[test]
    fn a_refused_line_gets_the_sample_halfway_as_a_new_target() {
        let path = letter();
        let runs = decimate(&path, 0.01);
        let before: usize = runs.iter().map(Vec::len).sum();
        // Refuse every line longer than 40 samples: each is split until none is.
        let refined =
            refine(&path, runs, |a, b| if b - a > 40 { Err(LineFailure { at: 0.5, reason: "too long".into() }) } else { Ok(()) }).unwrap();
        let after: usize = refined.iter().map(Vec::len).sum();
        assert!(after > before, "{before} → {after}");
        for ((start, end), kept) in moving_runs(&path).into_iter().zip(&refined) {
            let mut from = start;
            for &k in kept {
                assert!(k > from && k - from <= 40, "{from} → {k}");
                from = k;
            }
            assert_eq!(from, end, "the run still ends at its last sample");
        }
        // A line between neighbouring samples that is refused is an error naming servoj.
        let e = refine(&path, decimate(&path, 0.01), |_, _| Err(LineFailure { at: 0.5, reason: "never".into() })).unwrap_err().to_string();
        assert!(e.contains("`servoj`") && e.contains("never"), "{e}");
    }

    #[test]
    fn a_line_of_the_carry_is_checked_with_the_object_held() {
        use crate::kinematics::safety::{CarriedObject, SafetyPlane};
        // A pick and place 0.4 m above the table, carried 0.15 m higher in the middle.
        let n = 100;
        let times: Vec<f64> = (0..n).map(|i| 2.0 * i as f64 / (n - 1) as f64).collect();
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                vec![-0.5 + 0.1 * s, -0.3 + 0.6 * s, 0.4 + 0.15 * (std::f64::consts::PI * s).sin()]
            })
            .collect();
        let mut path = PathOptions::default().plan(TaskKind::PickPlace, &times, &rows).unwrap();
        let carried: Vec<usize> = (0..path.len()).filter(|&i| path.carrying[i]).collect();
        assert!(carried.len() > 10 && !path.carrying[0] && !path.carrying[path.len() - 1], "held from the grasp to the release only");
        let safety = PathOptions::default().safety().unwrap();
        let (a, b) = (carried[carried.len() / 2], carried[carried.len() / 2] + 1);
        assert_eq!(check_line(&path, &safety, a, b), Ok(()));
        // A wall 0.12 m beyond the TCP (away from the base): the arm stays on the base's side
        // of it; an object with a 0.4 m footprint reaches 0.2 m out and crosses it, and only a
        // check that holds the object says so.
        let tcp = path.tcp_pose(a).translation;
        let out = nalgebra::Vector3::new(tcp.x, tcp.y, 0.0).normalize();
        let wall_at = tcp + 0.12 * out;
        let wall = SafetyPlane::new([wall_at.x, wall_at.y, wall_at.z], [-out.x, -out.y, 0.0]).unwrap();
        let walled = Safety { planes: vec![wall], ..safety.clone() };
        path.object = Some(CarriedObject { height: 0.05, footprint: [0.4, 0.4] });
        let arm_alone = (0..=1).all(|k| walled.check(&path.robot, &path.q[a + k], &path.tcp).is_none());
        assert!(arm_alone, "the arm alone is clear of the wall");
        let e = check_line(&path, &walled, a, b).unwrap_err();
        assert!(e.reason.contains("carried object"), "{e:?}");
        path.carrying.iter_mut().for_each(|c| *c = false);
        assert_eq!(check_line(&path, &walled, a, b), Ok(()), "not held: the arm alone decides");
    }

    #[test]
    fn the_lines_of_a_planned_letter_pass_and_a_safety_plane_across_them_is_found() {
        let path = letter();
        let safety = PathOptions::default().safety().unwrap();
        let targets = safe_targets(&path, 0.25e-3, &safety).unwrap();
        assert!(targets.iter().map(Vec::len).sum::<usize>() < path.len() / 2);
        // A plane the whole arm is on the wrong side of refuses the first line already.
        let wall = crate::kinematics::safety::SafetyPlane::new([0.0, 0.0, 2.0], [0.0, 0.0, 1.0]).unwrap();
        let walled = Safety { planes: vec![wall], ..safety };
        let (start, _) = moving_runs(&path)[0];
        let e = check_line(&path, &walled, start, start + 1).unwrap_err();
        assert!(e.reason.contains("clearance") || e.reason.contains("plane"), "{e:?}");
    }
}
