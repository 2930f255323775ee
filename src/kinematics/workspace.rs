//! The robot's workspace, as two boxes in cylindrical coordinates about the base axis: the
//! comfortable box of UR5.md §9.2 ([`FIT_RADIUS`], [`FIT_HEIGHT`]) that a path or a
//! demonstration set is moved into by one translation (`fit_translation`,
//! [`fit_demos_to_workspace`]), and the wider workspace a transferred pick-and-place arc is
//! checked against ([`WORKSPACE_RADIUS`], [`WORKSPACE_HEIGHT`], [`out_of_workspace`]).

use nalgebra::Vector3;

use crate::demos::{DemoSet, RawDemo};

use super::error::KinematicsError;
use super::ik::wrap_angle;

/// Comfortable horizontal radius from the base axis (m), UR5.md §9.2.
pub const FIT_RADIUS: [f64; 2] = [0.30, 0.65];
/// Comfortable TCP height (m), UR5.md §9.2.
pub const FIT_HEIGHT: [f64; 2] = [0.00, 0.30];

/// The translation that puts the most points into the comfortable box: the bounding box is
/// centred on height 0.15 m (or rests on height 0 when taller than 0.30 m), and its centre goes
/// to the best of a grid of horizontal positions (radius 0.30–0.65 m
/// by 0.025 m, direction by 5°); ties go to the direction nearest the default writing plane's
/// (in front of the home posture), then to the middle radius. Returns it with the number of
/// points left outside.
pub(crate) fn fit_translation(points: &[Vector3<f64>]) -> (Vector3<f64>, usize) {
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let centre = 0.5 * (lo + hi);
    // Centred in the height range when it fits, else the lowest point on its floor.
    let bottom = (0.5 * (FIT_HEIGHT[0] + FIT_HEIGHT[1]) - 0.5 * (hi.z - lo.z)).max(FIT_HEIGHT[0]);
    let dz = bottom - lo.z;
    let preferred = (-0.10f64).atan2(-0.45);
    let mut best = (usize::MAX, f64::INFINITY, Vector3::zeros());
    for ri in 0..=14 {
        let radius = FIT_RADIUS[0] + 0.025 * ri as f64;
        for ai in 0..72 {
            let angle = (ai as f64 * 5.0).to_radians() - std::f64::consts::PI;
            let target = Vector3::new(radius * angle.cos(), radius * angle.sin(), centre.z + dz);
            let shift = target - centre;
            let outside = points
                .iter()
                .filter(|p| {
                    let q = *p + shift;
                    let r = q.x.hypot(q.y);
                    !(FIT_RADIUS[0]..=FIT_RADIUS[1]).contains(&r) || !(FIT_HEIGHT[0]..=FIT_HEIGHT[1]).contains(&q.z)
                })
                .count();
            let d_angle = wrap_angle(angle - preferred).abs();
            let tie = d_angle + (radius - 0.475).abs();
            if outside < best.0 || (outside == best.0 && tie < best.1 - 1e-12) {
                best = (outside, tie, shift);
            }
        }
    }
    (best.2, best.0)
}

/// A 3D demonstration set moved into the comfortable box of UR5.md §9.2 by one translation
/// ([`fit_translation`] over every point of every demo; no scaling, times unchanged), for a
/// pick-and-place model fitted directly in the base frame. Returns the moved set and the
/// translation (m).
///
/// # Errors
/// [`KinematicsError::InvalidTrajectory`] when the set is not 3D.
pub fn fit_demos_to_workspace(set: &DemoSet) -> Result<(DemoSet, [f64; 3]), KinematicsError> {
    if set.dim() != 3 {
        return Err(KinematicsError::InvalidTrajectory {
            reason: format!("pick-and-place needs 3D demonstrations (x, y, z); `{}` has {} axes", set.name, set.dim()),
        });
    }
    let points: Vec<Vector3<f64>> =
        set.demos().iter().flat_map(|d| d.x.row_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect::<Vec<_>>()).collect();
    let (shift, _outside) = fit_translation(&points);
    let raw = set
        .demos()
        .iter()
        .map(|d| RawDemo { t: Some(d.t.clone()), x: d.x.row_iter().map(|r| (0..3).map(|j| r[j] + shift[j]).collect()).collect() })
        .collect();
    let moved = DemoSet::new(set.name.clone(), set.dt, raw)
        .map_err(|e| KinematicsError::InvalidTrajectory { reason: format!("the demonstrations moved into the workspace: {e}") })?;
    Ok((moved, [shift.x, shift.y, shift.z]))
}

/// The workspace a transferred pick-and-place arc should stay in: the comfortable box of
/// UR5.md §9.2 widened by 0.05 m (horizontal radius from the base axis, m).
pub const WORKSPACE_RADIUS: [f64; 2] = [0.25, 0.70];
/// Height range of the same workspace (m): the table to 0.10 m above the comfortable box.
pub const WORKSPACE_HEIGHT: [f64; 2] = [0.0, 0.40];

/// A transferred arc that leaves the workspace (`out_of_workspace`).
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfWorkspace {
    /// Samples of the transferred trajectory outside it.
    pub samples: usize,
    /// Of how many.
    pub total: usize,
    /// The farthest horizontal radius (m).
    pub max_radius: f64,
    /// The lowest height (m).
    pub min_height: f64,
    /// The message, in plain words.
    pub message: String,
}

/// Checks a transferred trajectory (`mean`, n × 3) against [`WORKSPACE_RADIUS`] and
/// [`WORKSPACE_HEIGHT`].
pub fn out_of_workspace(mean: &nalgebra::DMatrix<f64>) -> Option<OutOfWorkspace> {
    out_of_workspace_points(mean.row_iter().map(|r| [r[0], r[1], r[2]]))
}

/// [`out_of_workspace`] over points (m, base frame).
pub fn out_of_workspace_points(points: impl Iterator<Item = [f64; 3]>) -> Option<OutOfWorkspace> {
    let (mut outside, mut total, mut max_radius, mut min_height) = (0, 0, 0.0f64, f64::INFINITY);
    for r in points {
        let (radius, z) = (r[0].hypot(r[1]), r[2]);
        max_radius = max_radius.max(radius);
        min_height = min_height.min(z);
        let inside =
            (WORKSPACE_RADIUS[0]..=WORKSPACE_RADIUS[1]).contains(&radius) && (WORKSPACE_HEIGHT[0]..=WORKSPACE_HEIGHT[1]).contains(&z);
        outside += usize::from(!inside);
        total += 1;
    }
    (outside > 0).then(|| OutOfWorkspace {
        samples: outside,
        total,
        max_radius,
        min_height,
        message: format!(
            "out_of_workspace: {outside} of {total} points of the path leave the robot's workspace (radius {}–{} m from the base axis, height {}–{} m): it reaches {max_radius:.2} m out and {min_height:.2} m high at its lowest; try another transfer method or pick and place points closer together",
            WORKSPACE_RADIUS[0],
            WORKSPACE_RADIUS[1],
            WORKSPACE_HEIGHT[0],
            WORKSPACE_HEIGHT[1]
        ),
    })
}
