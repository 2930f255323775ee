//! Robot descriptions as data: standard DH tables, joint limits and controller step times
//! (UR5.md §2 and §7), and the rigid [`Pose`] type used for flange and TCP frames.
//!
//! Every UR arm shares one DH pattern (α = [π/2, 0, 0, π/2, −π/2, 0], a₁ = a₄ = a₅ = a₆ = 0,
//! d₂ = d₃ = 0), so a model is six lengths; adding a UR model is one entry in [`ROBOTS`].
//! Units: metres, radians, seconds. A pose read from 12 numbers is checked by
//! [`Pose::from_row_major_3x4`] in `checks.rs`.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The six lengths of a UR arm's standard (distal) DH table (UR5.md §2), in metres.
///
/// The link transform is A_i(q_i) = Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(α_i); a2 and a3 are
/// negative (at q = 0 the arm lies along −x of the base).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhParams {
    /// Base to shoulder height.
    pub d1: f64,
    /// Upper-arm length (negative).
    pub a2: f64,
    /// Forearm length (negative).
    pub a3: f64,
    /// Shoulder-to-wrist lateral offset (radius of the shoulder-singular cylinder).
    pub d4: f64,
    /// Wrist 1 to wrist 2 offset.
    pub d5: f64,
    /// Wrist 2 to flange offset.
    pub d6: f64,
}

/// Joint position and velocity limits, in joint order (UR5.md §1, §7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest allowed angle per joint (rad).
    pub lower: [f64; 6],
    /// Highest allowed angle per joint (rad).
    pub upper: [f64; 6],
    /// Hard maximum speed per joint (rad/s).
    pub velocity: [f64; 6],
}

impl JointLimits {
    /// ±2π on every joint except the elbow (±π, self-collision), π rad/s everywhere: the
    /// UR5 and UR5e values of UR5.md §7.
    pub const UR_DEFAULT: JointLimits =
        JointLimits { lower: [-TAU, -TAU, -PI, -TAU, -TAU, -TAU], upper: [TAU, TAU, PI, TAU, TAU, TAU], velocity: [PI; 6] };
}

const PI: f64 = std::f64::consts::PI;
const TAU: f64 = std::f64::consts::TAU;

/// A UR arm: its name, DH table, joint limits and controller step time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robot {
    /// Short name used on the command line and in exports (`ur5`, `ur5e`).
    pub name: &'static str,
    /// Human-readable model name.
    pub label: &'static str,
    /// Nominal kinematics.
    pub dh: DhParams,
    /// Joint limits.
    pub limits: JointLimits,
    /// Controller step time in seconds (0.008 s = 125 Hz on CB3, 0.002 s = 500 Hz on e-Series).
    pub step_time: f64,
}

impl Robot {
    /// UR5 CB3 ("UR5 series 3"), 125 Hz.
    pub const UR5: Robot = Robot {
        name: "ur5",
        label: "UR5 (CB3)",
        dh: DhParams { d1: 0.089159, a2: -0.425, a3: -0.39225, d4: 0.10915, d5: 0.09465, d6: 0.0823 },
        limits: JointLimits::UR_DEFAULT,
        step_time: 0.008,
    };

    /// UR5e (e-Series), 500 Hz.
    pub const UR5E: Robot = Robot {
        name: "ur5e",
        label: "UR5e (e-Series)",
        dh: DhParams { d1: 0.1625, a2: -0.425, a3: -0.3922, d4: 0.1333, d5: 0.0997, d6: 0.0996 },
        limits: JointLimits::UR_DEFAULT,
        step_time: 0.002,
    };

    /// The robot called `name` (exactly: `"ur5"`, not `"UR5"`, as every enum string of the
    /// package and the CLI), if it is in [`ROBOTS`].
    pub fn by_name(name: &str) -> Option<Robot> {
        ROBOTS.iter().copied().find(|r| r.name == name)
    }

    /// Controller rate in Hz.
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.step_time
    }
}

/// Every supported robot. Another UR model is one more entry here.
pub const ROBOTS: [Robot; 2] = [Robot::UR5, Robot::UR5E];

/// Joint names in joint order, as the ROS driver spells them (UR5.md §1).
pub const ROS_JOINT_NAMES: [&str; 6] =
    ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"];

/// Short joint names for CSV headers, in joint order.
pub const JOINT_NAMES: [&str; 6] = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"];

/// The tool-down home posture q = (0, −π/2, π/2, −π/2, −π/2, 0) (branch 2 on both robots).
pub const HOME: [f64; 6] = [0.0, -PI / 2.0, PI / 2.0, -PI / 2.0, -PI / 2.0, 0.0];

/// A rigid transform: rotation (columns = the frame's x, y, z axes in the parent frame) and
/// translation (metres). `a.then(&b)` is the product a · b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation matrix.
    pub rotation: Matrix3<f64>,
    /// Translation (m).
    pub translation: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose =
        Pose { rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), translation: Vector3::new(0.0, 0.0, 0.0) };

    /// A pure translation.
    pub fn from_translation(x: f64, y: f64, z: f64) -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::new(x, y, z) }
    }

    /// From a UR pose `[x, y, z, rx, ry, rz]`: translation in metres and rotation vector (unit
    /// axis × angle, rad), turned into a matrix by Rodrigues' formula (UR5.md §1).
    pub fn from_ur_pose(p: &[f64; 6]) -> Self {
        let rotation = Rotation3::new(Vector3::new(p[3], p[4], p[5])).into_inner();
        Self { rotation, translation: Vector3::new(p[0], p[1], p[2]) }
    }

    /// The UR pose `[x, y, z, rx, ry, rz]` of this transform. The rotation vector goes through a
    /// unit quaternion with w ≥ 0, so its angle is in [0, π] (UR5.md §1).
    pub fn to_ur_pose(&self) -> [f64; 6] {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation));
        let q = if q.w < 0.0 { UnitQuaternion::new_unchecked(-q.into_inner()) } else { q };
        let r = q.scaled_axis();
        let t = self.translation;
        [t.x, t.y, t.z, r.x, r.y, r.z]
    }

    /// The 4×4 homogeneous matrix, row-major.
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let (r, t) = (&self.rotation, &self.translation);
        [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)], t.x],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)], t.y],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)], t.z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// The product `self · other` (first this transform, then `other` in its frame).
    #[must_use]
    pub fn then(&self, other: &Pose) -> Pose {
        Pose { rotation: self.rotation * other.rotation, translation: self.translation + self.rotation * other.translation }
    }

    /// The inverse transform.
    #[must_use]
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Largest absolute difference between the 4×4 matrices of two poses.
    pub fn max_abs_diff(&self, other: &Pose) -> f64 {
        (self.rotation - other.rotation).amax().max((self.translation - other.translation).amax())
    }
}

/// Rotation about x by `a` rad.
pub(crate) fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about z by `a` rad.
pub(crate) fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn ur_pose_round_trips_and_matches_the_pen_down_rotation_vector() {
        // UR5.md §9.1: R_tcp = [[0,1,0],[1,0,0],[0,0,−1]] has rotation vector (2.221441, 2.221441, 0).
        let pen =
            Pose { rotation: Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0), translation: Vector3::new(-0.45, -0.1, 0.0) };
        let p = pen.to_ur_pose();
        assert!((p[3] - 2.221441).abs() < 1e-6 && (p[4] - 2.221441).abs() < 1e-6 && p[5].abs() < 1e-12, "{p:?}");
        assert!(Pose::from_ur_pose(&p).max_abs_diff(&pen) < 1e-12);
    }

    #[test]
    fn inverse_composes_to_identity() {
        let a = Pose::from_ur_pose(&[0.1, -0.2, 0.3, 0.4, -1.1, 2.0]);
        assert!(a.then(&a.inverse()).max_abs_diff(&Pose::IDENTITY) < 1e-12);
    }

    #[test]
    fn a_non_rotation_is_rejected_with_a_reason() {
        let e = Pose::from_row_major_3x4(&[1.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("rotation"), "{e}");
    }
}
