//! The checks of the robot model's parameters: a pose read from 12 numbers, the singularity
//! thresholds, the safety planes and settings, the carried object.
//!
//! Each returns [`KinematicsError::InvalidParam`] (or `InvalidPose`) naming the parameter as
//! the options document and the JS API name it (`safetyPlanes`, `linkClearance`, `objectSize`,
//! …) and how to fix it. They are methods of the model's types ([`Pose`], [`Safety`], …) but sit
//! here, above the error, so the model itself ([`super::robot`], [`super::fk`], [`super::ik`],
//! [`super::singularity`], [`super::safety`]) has no error path and lies below the sample issues
//! ([`super::sample_issue`]) that the error carries.

use nalgebra::{Matrix3, Vector3};

use super::error::KinematicsError;
use super::robot::Pose;
use super::safety::{CarriedObject, Safety, SafetyPlane, DEFAULT_LINK_MARGIN, DEFAULT_TOOL_RADIUS, MAX_LINK_MARGIN};
use super::singularity::SingularityThresholds;

impl Pose {
    /// From a row-major 3×4 matrix `[r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z]`.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidPose`] if a value is not finite or the rotation is not
    /// orthonormal with determinant +1 (tolerance 1e-6).
    pub fn from_row_major_3x4(v: &[f64; 12]) -> Result<Self, KinematicsError> {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(KinematicsError::InvalidPose { reason: format!("value {} is not a finite number", i + 1) });
        }
        let rotation = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
        let orthonormality = (rotation.transpose() * rotation - Matrix3::identity()).amax();
        let det = rotation.determinant();
        if orthonormality > 1e-6 || (det - 1.0).abs() > 1e-6 {
            return Err(KinematicsError::InvalidPose {
                reason: format!(
                    "the rotation part is not a rotation matrix (‖RᵀR − I‖∞ = {orthonormality:.2e}, det = {det:.6}); give an orthonormal R with det +1"
                ),
            });
        }
        Ok(Self { rotation, translation: Vector3::new(v[3], v[7], v[11]) })
    }
}

impl SingularityThresholds {
    /// Checks every threshold is a finite number ≥ 0 (a negative one would never warn).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] naming the first bad threshold (`wrist`,
    /// `elbow`, `shoulder`).
    pub fn validate(&self) -> Result<(), KinematicsError> {
        for (name, v) in [("wrist", self.wrist), ("elbow", self.elbow), ("shoulder", self.shoulder_m)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(KinematicsError::InvalidParam { name, reason: format!("is {v}; give a finite threshold ≥ 0") });
            }
        }
        Ok(())
    }
}

impl SafetyPlane {
    /// A plane through `point` with normal `normal` (normalised here).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] (`safetyPlanes`) for a non-finite value or a zero normal.
    pub fn new(point: [f64; 3], normal: [f64; 3]) -> Result<Self, KinematicsError> {
        let (p, n) = (Vector3::from(point), Vector3::from(normal));
        if !(p.iter().chain(n.iter()).all(|x| x.is_finite())) || n.norm() < 1e-9 {
            return Err(KinematicsError::InvalidParam {
                name: "safetyPlanes",
                reason: format!("point {point:?}, normal {normal:?}: give six finite numbers px,py,pz,nx,ny,nz with a non-zero normal"),
            });
        }
        Ok(Self { point: p, normal: n.normalize() })
    }
}

impl Safety {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] naming the bad setting.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        if !(self.link_margin.is_finite() && (0.0..=MAX_LINK_MARGIN).contains(&self.link_margin)) {
            return Err(KinematicsError::InvalidParam {
                name: "linkClearance",
                reason: format!("{} m; use 0 to {MAX_LINK_MARGIN} m (default {DEFAULT_LINK_MARGIN} m)", self.link_margin),
            });
        }
        if !(self.tool_radius.is_finite() && (0.0..=0.2).contains(&self.tool_radius)) {
            return Err(KinematicsError::InvalidParam {
                name: "toolRadius",
                reason: format!("{} m; use 0 to 0.2 m (default {DEFAULT_TOOL_RADIUS} m)", self.tool_radius),
            });
        }
        for (i, p) in self.planes.iter().enumerate() {
            if !(p.point.iter().chain(p.normal.iter()).all(|x| x.is_finite())) || (p.normal.norm() - 1.0).abs() > 1e-9 {
                return Err(KinematicsError::InvalidParam {
                    name: "safetyPlanes",
                    reason: format!("plane {}: give a finite point and a unit normal (SafetyPlane::new normalises it)", i + 1),
                });
            }
            // The base stands on the table: a plane that cuts the shoulder leaves no motion.
            let shoulder = p.distance(&Vector3::zeros());
            if shoulder < self.link_margin {
                return Err(KinematicsError::InvalidParam {
                    name: "safetyPlanes",
                    reason: format!(
                        "plane {} passes {shoulder:.3} m from the robot base (the base must be on its free side by at least the {:.3} m link clearance); point its normal towards the robot or move it away",
                        i + 1,
                        self.link_margin
                    ),
                });
            }
        }
        Ok(())
    }
}

impl CarriedObject {
    /// Checks the sizes.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidParam`] (`objectHeight`, `objectSize`).
    pub fn validate(&self) -> Result<(), KinematicsError> {
        let ok = |v: f64| v.is_finite() && (0.0..=Self::MAX_SIZE).contains(&v);
        if !ok(self.height) {
            return Err(KinematicsError::InvalidParam {
                name: "objectHeight",
                reason: format!("{} m; give the carried object's height, 0 to {} m (default 0.05)", self.height, Self::MAX_SIZE),
            });
        }
        if !self.footprint.iter().all(|&v| ok(v)) {
            return Err(KinematicsError::InvalidParam {
                name: "objectSize",
                reason: format!(
                    "{:?} m; give the object's footprint as two sizes, 0 to {} m each (default 0.05,0.05)",
                    self.footprint,
                    Self::MAX_SIZE
                ),
            });
        }
        Ok(())
    }
}
