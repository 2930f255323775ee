//! Forward kinematics of a UR arm in closed form (UR5.md §3).
//!
//! With c_i = cos q_i, s_i = sin q_i, c23 = cos(q2+q3), c234 = cos(q2+q3+q4) (and s likewise),
//! and the base-frame unit vectors e_r = (c1, s1, 0), e_l = (s1, −c1, 0), e_z = (0, 0, 1):
//!
//! ```text
//! z6 = −c234 s5 e_r + c5 e_l − s234 s5 e_z
//! x6 = (c234 c5 c6 − s234 s6) e_r + s5 c6 e_l + (s234 c5 c6 + c234 s6) e_z
//! y6 = z6 × x6
//! p5 = (a2 c2 + a3 c23 + d5 s234) e_r + d4 e_l + (d1 + a2 s2 + a3 s23 − d5 c234) e_z
//! p  = p5 + d6 z6
//! ```
//!
//! This equals the product of the six standard DH link transforms A_1 ⋯ A_6 (checked in the
//! tests to 1e-12). The result is base → flange; add a TCP with [`Pose::then`].

use nalgebra::{Matrix3, Vector3};

use super::robot::{DhParams, Pose};

/// The base → flange pose for joint angles `q` (rad).
pub fn fk(dh: &DhParams, q: &[f64; 6]) -> Pose {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let (s234, c234) = (q[1] + q[2] + q[3]).sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let (s6, c6) = q[5].sin_cos();
    let e_r = Vector3::new(c1, s1, 0.0);
    let e_l = Vector3::new(s1, -c1, 0.0);
    let e_z = Vector3::new(0.0, 0.0, 1.0);
    let z6 = -c234 * s5 * e_r + c5 * e_l - s234 * s5 * e_z;
    let x6 = (c234 * c5 * c6 - s234 * s6) * e_r + s5 * c6 * e_l + (s234 * c5 * c6 + c234 * s6) * e_z;
    let y6 = (-c234 * c5 * s6 - s234 * c6) * e_r - s5 * s6 * e_l + (c234 * c6 - s234 * c5 * s6) * e_z;
    let radial = dh.a2 * c2 + dh.a3 * c23 + dh.d5 * s234;
    let p5 = radial * e_r + dh.d4 * e_l + (dh.d1 + dh.a2 * s2 + dh.a3 * s23 - dh.d5 * c234) * e_z;
    Pose { rotation: Matrix3::from_columns(&[x6, y6, z6]), translation: p5 + dh.d6 * z6 }
}

/// The base → flange pose as the product of the six DH link transforms (slow; a reference
/// for tests and for checking [`fk`]).
pub fn fk_dh_product(dh: &DhParams, q: &[f64; 6]) -> Pose {
    use std::f64::consts::FRAC_PI_2;
    let a = [0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0];
    let d = [dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    (0..6).fold(Pose::IDENTITY, |acc, i| {
        // A_i = Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)
        let rz = super::robot::rot_z(q[i]);
        let link = Pose {
            rotation: rz * super::robot::rot_x(alpha[i]),
            translation: rz * Vector3::new(a[i], 0.0, 0.0) + Vector3::new(0.0, 0.0, d[i]),
        };
        acc.then(&link)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Robot;

    #[test]
    fn zero_pose_flange_is_where_ur5_md_says() {
        // UR5.md §2: at q = 0 the UR5 flange origin is (a2+a3, −(d4+d6), d1−d5).
        let t = fk(&Robot::UR5.dh, &[0.0; 6]).translation;
        assert!((t - Vector3::new(-0.81725, -0.19145, -0.005491)).amax() < 1e-12, "{t}");
    }

    #[test]
    fn closed_form_equals_the_dh_product() {
        let mut x = 0.3_f64;
        for robot in crate::kinematics::ROBOTS {
            for _ in 0..200 {
                let mut q = [0.0; 6];
                for v in &mut q {
                    // A deterministic spread over [−2π, 2π].
                    x = (x * 3.7 + 0.61).fract();
                    *v = (x * 2.0 - 1.0) * std::f64::consts::TAU;
                }
                assert!(fk(&robot.dh, &q).max_abs_diff(&fk_dh_product(&robot.dh, &q)) < 1e-12);
            }
        }
    }
}
