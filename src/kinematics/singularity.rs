//! Singularity detection by kind (UR5.md §3, §5).
//!
//! The Jacobian determinant factors as
//!
//! ```text
//! det J = a2 · a3 · sin q3 · sin q5 · (a2 c2 + a3 c23 + d5 s234)
//! ```
//!
//! so there are three independent singularities: the **elbow** (sin q3 = 0, arm stretched or
//! folded), the **wrist** (sin q5 = 0, wrist-3 axis parallel to the shoulder axes) and the
//! **shoulder** (a2 c2 + a3 c23 + d5 s234 = 0, wrist centre p5 on the cylinder of radius d4
//! around the base axis). Proximity is measured by |sin q3|, |sin q5| and ρ − d4 (metres, where
//! ρ = |p5_xy| = √(r² + d4²) with r the shoulder factor above).

use super::robot::DhParams;

/// A kind of singularity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SingularityKind {
    /// The wrist centre is on the shoulder cylinder (ρ = d4): q1 and q6 swing fast.
    Shoulder,
    /// The elbow is stretched or folded (sin q3 = 0): the edge of the workspace.
    Elbow,
    /// The wrist-3 axis is parallel to the other three (sin q5 = 0): q4 and q6 spin.
    Wrist,
}

impl SingularityKind {
    /// Lower-case name (`shoulder`, `elbow`, `wrist`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Shoulder => "shoulder",
            Self::Elbow => "elbow",
            Self::Wrist => "wrist",
        }
    }
}

/// Warning thresholds of UR5.md §5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityThresholds {
    /// Warn when |sin q5| is below this (0.10, about 6°).
    pub wrist: f64,
    /// Warn when |sin q3| is below this (0.10).
    pub elbow: f64,
    /// Warn when ρ − d4 is below this many metres (0.05).
    pub shoulder_m: f64,
}

impl Default for SingularityThresholds {
    fn default() -> Self {
        Self { wrist: 0.10, elbow: 0.10, shoulder_m: 0.05 }
    }
}

impl SingularityThresholds {
    /// Thresholds for "exactly singular" (numerical tolerance 1e-9).
    pub const EXACT: SingularityThresholds = SingularityThresholds { wrist: 1e-9, elbow: 1e-9, shoulder_m: 1e-9 };
}

/// How far a joint vector is from each singularity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityProximity {
    /// sin q3 (elbow).
    pub sin_q3: f64,
    /// sin q5 (wrist).
    pub sin_q5: f64,
    /// The shoulder factor r = a2 c2 + a3 c23 + d5 s234 (m), the radial offset of p5.
    pub shoulder_r: f64,
    /// ρ − d4 (m): the wrist centre's horizontal distance outside the shoulder cylinder.
    pub shoulder_margin: f64,
}

impl SingularityProximity {
    /// The kinds whose measure is under the thresholds, in the order shoulder, elbow, wrist.
    pub fn kinds(&self, th: &SingularityThresholds) -> impl Iterator<Item = SingularityKind> {
        [
            (self.shoulder_margin < th.shoulder_m, SingularityKind::Shoulder),
            (self.sin_q3.abs() < th.elbow, SingularityKind::Elbow),
            (self.sin_q5.abs() < th.wrist, SingularityKind::Wrist),
        ]
        .into_iter()
        .filter_map(|(near, kind)| near.then_some(kind))
    }

    /// True if any measure is under the thresholds.
    pub fn is_near(&self, th: &SingularityThresholds) -> bool {
        self.kinds(th).next().is_some()
    }
}

/// The singularity measures of joint vector `q`.
pub fn proximity(dh: &DhParams, q: &[f64; 6]) -> SingularityProximity {
    let q23 = q[1] + q[2];
    let shoulder_r = dh.a2 * q[1].cos() + dh.a3 * q23.cos() + dh.d5 * (q23 + q[3]).sin();
    SingularityProximity { sin_q3: q[2].sin(), sin_q5: q[4].sin(), shoulder_r, shoulder_margin: shoulder_r.hypot(dh.d4) - dh.d4 }
}

/// The determinant of the geometric Jacobian at the flange (UR5.md §3).
pub fn jacobian_determinant(dh: &DhParams, q: &[f64; 6]) -> f64 {
    let p = proximity(dh, q);
    dh.a2 * dh.a3 * p.sin_q3 * p.sin_q5 * p.shoulder_r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::robot::{Robot, HOME};
    use std::f64::consts::FRAC_PI_2;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn upright_pose_is_singular_in_all_three_ways_and_home_in_none() {
        let dh = Robot::UR5E.dh;
        let upright = [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0];
        let kinds: Vec<_> = proximity(&dh, &upright).kinds(&SingularityThresholds::EXACT).collect();
        assert_eq!(kinds, [SingularityKind::Shoulder, SingularityKind::Elbow, SingularityKind::Wrist]);
        assert!(!proximity(&dh, &HOME).is_near(&SingularityThresholds::default()));
    }
}
