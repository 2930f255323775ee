//! Closed-form inverse kinematics of a UR arm: all up to 8 solutions with their branch index
//! (UR5.md §4).
//!
//! Input: the base → flange pose T = [x̂ ŷ ẑ p]. Steps (each branch sign σ ∈ {+1, −1}):
//!
//! ```text
//! 1. p5 = p − d6 ẑ,  ρ = |p5_xy|;  ρ < d4 − ε ⇒ no solution (shoulder cylinder)
//!    q1 = atan2(p5y, p5x) + π/2 + σ_s acos(d4/ρ)
//! 2. cos q5 = ẑ·e_l = ẑx s1 − ẑy c1,     q5 = σ_w acos(cos q5)
//! 3. q6 = atan2(−(ŷx s1 − ŷy c1)/s5, (x̂x s1 − x̂y c1)/s5)   (the caller's q6 if |s5| < 1e-12)
//! 4. x4 = c5 c6 x̂ − c5 s6 ŷ − s5 ẑ,      q234 = atan2(x4·e_z, x4·e_r)
//! 5. X = p5·e_r − d5 sin q234,  Y = p5z − d1 + d5 cos q234
//!    cos q3 = (X² + Y² − a2² − a3²)/(2 a2 a3);  |cos q3| > 1 + ε ⇒ no solution (out of reach)
//!    q3 = σ_e acos(cos q3),  q2 = atan2(Y, X) − atan2(a3 s3, a2 + a3 c3),  q4 = q234 − q2 − q3
//! 6. wrap every angle into (−π, π]
//! ```
//!
//! Branch index = 4·s + 2·w + e with s = 0 for σ_s = +1, w = 0 for σ_w = +1 (q5 ≥ 0) and e = 0
//! for σ_e = +1 (q3 ≥ 0), the nesting of ROS `ur_kin.cpp`. The tool-down home posture is
//! branch 2 on both robots. Nothing here allocates: the result is a fixed-size array.
//! [`ik_branch`] runs the same steps for one branch only (the locked branch of a path), with
//! the same code, so its result is bit for bit that branch of [`ik`].

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Vector3;

use super::robot::{DhParams, Pose};

/// Tolerance of the reachability tests (m for ρ − d4; dimensionless for |cos q3| − 1).
pub const REACH_EPS: f64 = 1e-9;
/// |sin q5| below this is an exact wrist singularity: q6 is free and taken from the caller.
pub const WRIST_EXACT_EPS: f64 = 1e-12;

/// Why one IK branch has no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchFailure {
    /// The wrist centre lies inside the cylinder of radius d4 around the base axis.
    ShoulderCylinder,
    /// The wrist centre is beyond the reach of the upper arm and forearm on this branch.
    OutOfReach,
}

impl BranchFailure {
    /// A short human-readable reason.
    pub fn describe(self) -> &'static str {
        match self {
            Self::ShoulderCylinder => "wrist centre inside the shoulder cylinder (too close to the base axis)",
            Self::OutOfReach => "out of reach (the arm cannot stretch that far on this branch)",
        }
    }
}

/// One IK solution: its branch index (0..8) and the joint angles (rad, each in (−π, π]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Branch index 4·s + 2·w + e.
    pub branch: u8,
    /// Joint angles, rad.
    pub q: [f64; 6],
}

/// All eight IK branches of one pose: a solution or the reason there is none, by branch index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolutions {
    branches: [Result<[f64; 6], BranchFailure>; 8],
}

impl IkSolutions {
    /// The solution of branch `b` (0..8), or why there is none.
    ///
    /// # Panics
    /// If `b >= 8`.
    pub fn branch(&self, b: u8) -> Result<[f64; 6], BranchFailure> {
        self.branches[b as usize]
    }

    /// The existing solutions, in branch order.
    pub fn iter(&self) -> impl Iterator<Item = IkSolution> + '_ {
        self.branches.iter().enumerate().filter_map(|(b, r)| r.ok().map(|q| IkSolution { branch: b as u8, q }))
    }

    /// Number of solutions (0..=8). Duplicates at singular poses are kept, so indices stay stable.
    pub fn len(&self) -> usize {
        self.branches.iter().filter(|r| r.is_ok()).count()
    }

    /// True when the pose is unreachable on every branch.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The solutions as a vector (for callers that keep them).
    pub fn to_vec(&self) -> Vec<IkSolution> {
        self.iter().collect()
    }
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a - TAU * (a / TAU).round();
    if w <= -PI {
        w + TAU
    } else if w > PI {
        w - TAU
    } else {
        w
    }
}

/// Step 1, shared by every branch: the wrist centre p5, and the base angle and shoulder offset
/// of q1 = base + σ_s · shoulder; `None` inside the shoulder cylinder.
#[inline(always)]
fn shoulder_step(dh: &DhParams, flange: &Pose) -> Option<(Vector3<f64>, f64, f64)> {
    let p5: Vector3<f64> = flange.translation - dh.d6 * flange.rotation.column(2);
    let rho = p5.x.hypot(p5.y);
    // The ε keeps the exactly shoulder-singular pose (ρ − d4 ≈ −5e-17).
    if rho < dh.d4 - REACH_EPS {
        return None;
    }
    Some((p5, p5.y.atan2(p5.x) + FRAC_PI_2, (dh.d4 / rho).min(1.0).acos()))
}

/// What one shoulder branch σ_s shares between its wrist branches.
struct ShoulderBranch {
    q1: f64,
    s1: f64,
    c1: f64,
    cos5: f64,
    sin5_abs: f64,
    /// x̂ · e_l and ŷ · e_l.
    xl: f64,
    yl: f64,
}

/// Step 2 for shoulder sign `sigma_s`.
#[inline(always)]
fn shoulder_branch(flange: &Pose, base_angle: f64, shoulder: f64, sigma_s: f64) -> ShoulderBranch {
    let r = &flange.rotation;
    let (xh, yh, zh) = (r.column(0), r.column(1), r.column(2));
    let q1 = base_angle + sigma_s * shoulder;
    let (s1, c1) = q1.sin_cos();
    // The wrist 2 angle from the approach axis, cos q5 = ẑ · e_l.
    let cos5 = (zh.x * s1 - zh.y * c1).clamp(-1.0, 1.0);
    let sin5_abs = (1.0 - cos5 * cos5).max(0.0).sqrt();
    ShoulderBranch { q1, s1, c1, cos5, sin5_abs, xl: xh.x * s1 - xh.y * c1, yl: yh.x * s1 - yh.y * c1 }
}

/// What one (shoulder, wrist) branch shares between its elbow branches.
struct WristBranch {
    q5: f64,
    q6: f64,
    q234: f64,
    c3: f64,
    elbow: f64,
    sin3_abs: f64,
    target_angle: f64,
}

/// Steps 3–5 (up to the elbow sign) for wrist sign `sigma_w`; `Err` when out of reach.
#[inline(always)]
fn wrist_branch(
    dh: &DhParams,
    flange: &Pose,
    p5: &Vector3<f64>,
    sb: &ShoulderBranch,
    sigma_w: f64,
    q6_if_singular: f64,
) -> Result<WristBranch, BranchFailure> {
    let r = &flange.rotation;
    let (xh, yh, zh) = (r.column(0), r.column(1), r.column(2));
    let ShoulderBranch { s1, c1, cos5, sin5_abs, xl, yl, .. } = *sb;
    // Sines and cosines come from the geometry rather than from sin_cos of the angles
    // (the same values, fewer transcendental calls).
    let (q5, s5, c5) = (sigma_w * cos5.acos(), sigma_w * sin5_abs, cos5);
    // Step 3: wrist 3 from x̂ · e_l = s5 c6 and ŷ · e_l = −s5 s6.
    let (q6, s6, c6) = if s5.abs() < WRIST_EXACT_EPS {
        let (s6, c6) = q6_if_singular.sin_cos();
        (q6_if_singular, s6, c6)
    } else {
        let (sn, cs) = (-yl / s5, xl / s5);
        let norm = sn.hypot(cs).max(f64::MIN_POSITIVE);
        (sn.atan2(cs), sn / norm, cs / norm)
    };
    // Step 4: q234 from the x axis of frame 4 (a unit vector in the arm plane).
    let x4 = c5 * c6 * xh - c5 * s6 * yh - s5 * zh;
    let x4_r = x4.x * c1 + x4.y * s1;
    let q234 = x4.z.atan2(x4_r);
    let norm = x4.z.hypot(x4_r).max(f64::MIN_POSITIVE);
    let (s234, c234) = (x4.z / norm, x4_r / norm);
    // Step 5: the planar 2R chain of the shoulder lift and the elbow.
    let x = p5.x * c1 + p5.y * s1 - dh.d5 * s234;
    let y = p5.z - dh.d1 + dh.d5 * c234;
    let cos3 = (x * x + y * y - dh.a2 * dh.a2 - dh.a3 * dh.a3) / (2.0 * dh.a2 * dh.a3);
    if cos3.abs() > 1.0 + REACH_EPS {
        return Err(BranchFailure::OutOfReach);
    }
    let c3 = cos3.clamp(-1.0, 1.0);
    Ok(WristBranch { q5, q6, q234, c3, elbow: c3.acos(), sin3_abs: (1.0 - c3 * c3).max(0.0).sqrt(), target_angle: y.atan2(x) })
}

/// Step 5 (the elbow sign `sigma_e`) and step 6.
#[inline(always)]
fn elbow_branch(dh: &DhParams, q1: f64, wb: &WristBranch, sigma_e: f64) -> [f64; 6] {
    let (q3, s3) = (sigma_e * wb.elbow, sigma_e * wb.sin3_abs);
    let q2 = wb.target_angle - (dh.a3 * s3).atan2(dh.a2 + dh.a3 * wb.c3);
    let q4 = wb.q234 - q2 - q3;
    [q1, q2, q3, q4, wb.q5, wb.q6].map(wrap_angle)
}

/// The sign (+1 or −1) of branch bit `bit` of `branch`: bit clear → +1.
fn branch_sign(branch: u8, bit: u8) -> f64 {
    if branch & bit == 0 {
        1.0
    } else {
        -1.0
    }
}

/// Every IK solution of the base → flange pose `flange`. At an exact wrist singularity
/// (|sin q5| < [`WRIST_EXACT_EPS`]) q6 is set to `q6_if_singular` and q4 takes up the rest.
pub fn ik(dh: &DhParams, flange: &Pose, q6_if_singular: f64) -> IkSolutions {
    let mut branches = [Err(BranchFailure::ShoulderCylinder); 8];
    let Some((p5, base_angle, shoulder)) = shoulder_step(dh, flange) else {
        return IkSolutions { branches };
    };
    for (s, sigma_s) in [(0usize, 1.0), (1, -1.0)] {
        let sb = shoulder_branch(flange, base_angle, shoulder, sigma_s);
        for (w, sigma_w) in [(0usize, 1.0), (1, -1.0)] {
            match wrist_branch(dh, flange, &p5, &sb, sigma_w, q6_if_singular) {
                Err(failure) => {
                    branches[4 * s + 2 * w] = Err(failure);
                    branches[4 * s + 2 * w + 1] = Err(failure);
                }
                Ok(wb) => {
                    for (e, sigma_e) in [(0usize, 1.0), (1, -1.0)] {
                        branches[4 * s + 2 * w + e] = Ok(elbow_branch(dh, sb.q1, &wb, sigma_e));
                    }
                }
            }
        }
    }
    IkSolutions { branches }
}

/// The solution of one branch (0..8) only: bit for bit `ik(dh, flange, q6_if_singular).branch(branch)`
/// (the same steps, shared code), at about an eighth of the cost. The path planner uses it
/// for the locked branch (UR5.md §6).
///
/// # Panics
/// If `branch >= 8`.
pub fn ik_branch(dh: &DhParams, flange: &Pose, branch: u8, q6_if_singular: f64) -> Result<[f64; 6], BranchFailure> {
    assert!(branch < 8, "IK branch {branch} is not in 0..8");
    let (p5, base_angle, shoulder) = shoulder_step(dh, flange).ok_or(BranchFailure::ShoulderCylinder)?;
    let sb = shoulder_branch(flange, base_angle, shoulder, branch_sign(branch, 4));
    let wb = wrist_branch(dh, flange, &p5, &sb, branch_sign(branch, 2), q6_if_singular)?;
    Ok(elbow_branch(dh, sb.q1, &wb, branch_sign(branch, 1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::fk;
    use crate::kinematics::robot::{Robot, HOME};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn home_posture_is_branch_2_with_eight_solutions_on_both_robots() {
        for robot in crate::kinematics::robot::ROBOTS {
            let sols = ik(&robot.dh, &fk(&robot.dh, &HOME), 0.0);
            assert_eq!(sols.len(), 8);
            let q = sols.branch(2).unwrap();
            assert!(q.iter().zip(HOME).all(|(a, b)| (a - b).abs() < 1e-9), "{q:?}");
            for s in sols.iter() {
                assert!(fk(&robot.dh, &s.q).max_abs_diff(&fk(&robot.dh, &HOME)) < 1e-9);
            }
        }
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        for a in [-PI, PI, 3.0 * PI, -3.0 * PI, 0.0, 7.0, -7.0] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI && ((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-12, "{a} → {w}");
        }
    }

    #[test]
    fn a_far_pose_is_out_of_reach_and_a_pose_on_the_axis_is_in_the_cylinder() {
        let dh = Robot::UR5.dh;
        let far = ik(&dh, &Pose::from_translation(2.0, 0.0, 0.3), 0.0);
        assert!(far.is_empty() && far.branch(0) == Err(BranchFailure::OutOfReach));
        let axis = ik(&dh, &Pose::from_translation(0.0, 0.0, 0.5), 0.0);
        assert!(axis.is_empty() && axis.branch(3) == Err(BranchFailure::ShoulderCylinder));
    }
}
