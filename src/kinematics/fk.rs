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
    link_frames(dh, q)[6]
}

/// Every partial DH product: frame 0 is the base, frame i (1..=6) is A_1 ⋯ A_i, the frame whose
/// z axis is joint i+1's axis; frame 6 is the flange. Used to draw the arm link by link.
pub fn link_frames(dh: &DhParams, q: &[f64; 6]) -> [Pose; 7] {
    use std::f64::consts::FRAC_PI_2;
    let a = [0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0];
    let d = [dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let mut frames = [Pose::IDENTITY; 7];
    for i in 0..6 {
        // A_i = Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)
        let rz = super::robot::rot_z(q[i]);
        let link = Pose {
            rotation: rz * super::robot::rot_x(alpha[i]),
            translation: rz * Vector3::new(a[i], 0.0, 0.0) + Vector3::new(0.0, 0.0, d[i]),
        };
        frames[i + 1] = frames[i].then(&link);
    }
    frames
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::robot::Robot;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn zero_pose_flange_is_where_ur5_md_says() {
        // UR5.md §2: at q = 0 the UR5 flange origin is (a2+a3, −(d4+d6), d1−d5).
        let t = fk(&Robot::UR5.dh, &[0.0; 6]).translation;
        assert!((t - Vector3::new(-0.81725, -0.19145, -0.005491)).amax() < 1e-12, "{t}");
    }

    #[test]
    fn closed_form_equals_the_dh_product() {
        let mut x = 0.3_f64;
        for robot in crate::kinematics::robot::ROBOTS {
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

    #[test]
    fn link_frames_start_at_the_base_and_place_the_shoulder_at_d1() {
        for robot in crate::kinematics::robot::ROBOTS {
            let q = [0.3, -1.2, 1.9, -2.2, -std::f64::consts::FRAC_PI_2, 0.4];
            let f = link_frames(&robot.dh, &q);
            assert!(f[0].max_abs_diff(&Pose::IDENTITY) < 1e-15);
            // Joint 2 sits on the base axis at height d1, whatever q1 is.
            assert!((f[1].translation - Vector3::new(0.0, 0.0, robot.dh.d1)).amax() < 1e-12);
            // The upper arm is |a2| long and the forearm |a3|.
            assert!(((f[2].translation - f[1].translation).norm() - robot.dh.a2.abs()).abs() < 1e-12);
            assert!(((f[3].translation - f[2].translation).norm() - robot.dh.a3.abs()).abs() < 1e-12);
            assert!(f[6].max_abs_diff(&fk(&robot.dh, &q)) < 1e-12);
        }
    }
}
