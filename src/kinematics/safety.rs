//! Safety model of the planner: the table, extra safety planes, link and tool capsules, floor
//! clearance and a coarse self-collision check (docs/safety.md).
//!
//! **Planes.** A safety plane is a point o and a unit normal n pointing to the free side; the
//! signed distance of a point x is d(x) = n · (x − o). The table (mounting plane) is always
//! there: o = 0, n = +z of the base frame.
//!
//! **Capsules.** The arm is seven capsules (segment [a, b], radius r) between the origins of
//! the DH frames of [`super::fk::link_frames`] (F_0 … F_6) and the TCP:
//!
//! ```text
//! base     F_0 → F_1   (fixed: exempt from every check against planes)
//! upper    F_1 → F_2   (the shoulder end F_1 is fixed on the base: only the elbow end counts)
//! forearm  F_2 → F_3
//! wrist 1  F_3 → F_4
//! wrist 2  F_4 → F_5
//! wrist 3  F_5 → F_6   (the flange)
//! tool     F_6 → p_tcp − r_tool · (p_tcp − F_6)/|p_tcp − F_6|   (its round end touches the TCP)
//! ```
//!
//! The lateral DH offsets (d4) are horizontal, so heights of the DH origins are those of the
//! physical joints; the capsules are coarse for self-collision (the real links are offset
//! sideways by up to 0.14 m).
//!
//! **Floor clearance.** d(x) is affine, so the lowest point of a capsule on the free side of a
//! plane is at an end: c = min(d(a), d(b)) − r. A link is clear when c ≥ m_link (default
//! 0.05 m), the tool when c ≥ −[`MAX_PRESS`] (the tip may touch the surface and press into it by
//! at most that much).
//!
//! **Self-collision** (coarse). For every pair of capsules (i, j) with j ≥ i + 2 (not adjacent),
//! the segment-segment distance δ_ij (closest points, clamped to both segments) must satisfy
//! δ_ij − r_i − r_j ≥ 0.
//!
//! Radii (metres, both robots): base 0.076 (half the Ø149 mm / Ø151 mm footprint of the UR5 /
//! UR5e data sheets), upper arm 0.060, forearm 0.050, wrist links 0.045 (the joint housings of
//! the UR5/UR5e technical drawings, rounded up; not measured, so replace them with the cell's
//! real geometry where it matters), tool 0.020 (a pen or a slim gripper; configurable).
//!
//! The settings' checks ([`Safety::validate`], [`SafetyPlane::new`], [`CarriedObject::validate`])
//! are in `checks.rs`, above the error: this model has no error path.

use nalgebra::Vector3;

use super::fk::link_frames;
use super::robot::{Pose, Robot};

/// Largest pen depth into the surface (`press`), and how far the tool tip may go below a
/// safety plane (m).
pub const MAX_PRESS: f64 = 0.005;

/// Default clearance of every link above the table and the extra planes (m).
pub const DEFAULT_LINK_MARGIN: f64 = 0.05;

/// Default tool capsule radius (m).
pub const DEFAULT_TOOL_RADIUS: f64 = 0.02;

/// Largest link margin accepted (m): more than this leaves no useful workspace.
pub const MAX_LINK_MARGIN: f64 = 0.5;

/// The object a pick and place carries: a box standing on its surface, its bottom face centre
/// at the TCP (where the gripper holds it at the pick and the place), its footprint turning
/// with the gripper's yaw. Default: 0.05 m tall, 0.05 m × 0.05 m.
///
/// The safety model checks it while it is held, from the grasp to the release: its eight
/// corners against every plane (it may touch a surface, as the tool tip, by at most
/// [`MAX_PRESS`]: it stands on one at the grasp and the release), and a capsule along its
/// vertical axis (radius half its footprint's diagonal) against the base, upper-arm and
/// forearm capsules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarriedObject {
    /// Height (m).
    pub height: f64,
    /// Footprint along the tool x and y axes (m).
    pub footprint: [f64; 2],
}

impl Default for CarriedObject {
    fn default() -> Self {
        Self { height: 0.05, footprint: [0.05, 0.05] }
    }
}

impl CarriedObject {
    /// Largest size accepted in any direction (m).
    pub const MAX_SIZE: f64 = 0.5;

    /// The eight corners of the box held at TCP pose `tcp` (tool z pointing down).
    pub fn corners(&self, tcp: &Pose) -> [Vector3<f64>; 8] {
        let (a, b, h) = (0.5 * self.footprint[0], 0.5 * self.footprint[1], self.height);
        let mut out = [Vector3::zeros(); 8];
        for (k, c) in out.iter_mut().enumerate() {
            let local = Vector3::new(if k & 1 == 0 { -a } else { a }, if k & 2 == 0 { -b } else { b }, if k & 4 == 0 { 0.0 } else { -h });
            *c = tcp.translation + tcp.rotation * local;
        }
        out
    }

    /// The capsule around the box: its vertical axis (bottom to top centre) and half the
    /// footprint's diagonal.
    fn capsule(&self, tcp: &Pose) -> Capsule {
        let top = tcp.translation + tcp.rotation * Vector3::new(0.0, 0.0, -self.height);
        (tcp.translation, top, 0.5 * self.footprint[0].hypot(self.footprint[1]))
    }
}

/// A part of the arm, as named in clearance reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Link {
    /// Base (shoulder pan housing).
    Base,
    /// Upper arm, shoulder to elbow.
    UpperArm,
    /// Forearm, elbow to wrist 1.
    Forearm,
    /// Wrist 1 to wrist 2.
    Wrist1,
    /// Wrist 2 to wrist 3.
    Wrist2,
    /// Wrist 3 to the flange.
    Wrist3,
    /// The tool (flange to TCP).
    Tool,
    /// The carried object (pick and place, from the grasp to the release).
    Object,
}

impl Link {
    /// Every part, in chain order.
    pub const ALL: [Link; 7] = [Self::Base, Self::UpperArm, Self::Forearm, Self::Wrist1, Self::Wrist2, Self::Wrist3, Self::Tool];

    /// Lower-case name, as in messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Base => "base",
            Self::UpperArm => "upper arm (elbow)",
            Self::Forearm => "forearm",
            Self::Wrist1 => "wrist 1",
            Self::Wrist2 => "wrist 2",
            Self::Wrist3 => "wrist 3",
            Self::Tool => "tool",
            Self::Object => "carried object",
        }
    }
}

/// A safety plane: the free side is where n · (x − o) > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyPlane {
    /// A point of the plane (m, base frame).
    pub point: Vector3<f64>,
    /// Unit normal towards the free side.
    pub normal: Vector3<f64>,
}

impl SafetyPlane {
    /// The table / mounting plane z = 0, free side up.
    pub const TABLE: SafetyPlane = SafetyPlane { point: Vector3::new(0.0, 0.0, 0.0), normal: Vector3::new(0.0, 0.0, 1.0) };

    /// Signed distance of `x` (positive on the free side).
    pub fn distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.point))
    }
}

/// The safety model's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Safety {
    /// Extra safety planes besides the table (walls, fixtures).
    pub planes: Vec<SafetyPlane>,
    /// Clearance of every link from the table and the planes (m); default 0.05.
    pub link_margin: f64,
    /// Tool capsule radius (m); default 0.02.
    pub tool_radius: f64,
    /// Check capsule-capsule distances of non-adjacent links; default on.
    pub self_collision: bool,
}

impl Default for Safety {
    fn default() -> Self {
        Self { planes: Vec::new(), link_margin: DEFAULT_LINK_MARGIN, tool_radius: DEFAULT_TOOL_RADIUS, self_collision: true }
    }
}

/// Capsule radii of a robot's links in [`Link::ALL`] order except the tool (m); see the module
/// docs for their source.
pub fn link_radii(robot: &Robot) -> [f64; 6] {
    // Same housings on the UR5 and UR5e within a few millimetres; the base is half the larger
    // footprint (Ø151 mm, UR5e), rounded up.
    let _ = robot;
    [0.076, 0.060, 0.050, 0.045, 0.045, 0.045]
}

/// What is wrong at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// A link or the tool is closer to a plane than allowed.
    Clearance {
        /// The part.
        link: Link,
        /// Index of the plane: 0 = the table, i ≥ 1 = `planes[i − 1]`.
        plane: usize,
        /// Its clearance (m; negative = through the plane).
        clearance: f64,
        /// The clearance required (m).
        required: f64,
    },
    /// Two non-adjacent capsules overlap.
    SelfCollision {
        /// One part.
        a: Link,
        /// The other.
        b: Link,
        /// Surface distance (m, negative = overlap).
        distance: f64,
    },
}

impl Violation {
    /// Text for reports.
    pub fn describe(&self) -> String {
        match *self {
            Self::Clearance { link, plane, clearance, required } => {
                let what = if plane == 0 { "the table (z = 0)".to_owned() } else { format!("safety plane {plane}") };
                format!("the {} is {:.3} m from {what} (it must stay ≥ {:.3} m)", link.name(), clearance, required)
            }
            Self::SelfCollision { a, b, distance } => {
                format!("the {} and the {} would collide ({:.3} m apart)", a.name(), b.name(), distance)
            }
        }
    }

    /// The part named first.
    pub fn link(&self) -> Link {
        match *self {
            Self::Clearance { link, .. } => link,
            Self::SelfCollision { a, .. } => a,
        }
    }
}

impl Safety {
    /// The seven capsules (segment ends and radius) of configuration `q` with TCP `tcp`.
    pub fn capsules(&self, robot: &Robot, q: &[f64; 6], tcp: &Pose) -> [(Vector3<f64>, Vector3<f64>, f64); 7] {
        let f = link_frames(&robot.dh, q);
        let r = link_radii(robot);
        let o = |i: usize| f[i].translation;
        let tip = f[6].then(tcp).translation;
        let len = (tip - o(6)).norm();
        let tool_end = if len > self.tool_radius { o(6) + (tip - o(6)) * (1.0 - self.tool_radius / len) } else { o(6) };
        [
            (o(0), o(1), r[0]),
            (o(1), o(2), r[1]),
            (o(2), o(3), r[2]),
            (o(3), o(4), r[3]),
            (o(4), o(5), r[4]),
            (o(5), o(6), r[5]),
            (o(6), tool_end, self.tool_radius),
        ]
    }

    /// The worst violation at configuration `q` (the smallest clearance minus its requirement),
    /// or `None` when every check passes.
    pub fn check(&self, robot: &Robot, q: &[f64; 6], tcp: &Pose) -> Option<Violation> {
        let caps = self.capsules(robot, q, tcp);
        let planes = self.worst_plane(&caps);
        let own = if self.self_collision { worst_self_collision(&caps) } else { None };
        match (planes, own) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a.1 } else { b.1 }),
            (a, b) => a.or(b).map(|(_, v)| v),
        }
    }

    /// [`Safety::check`] with the carried `object` held at the TCP (the planner asks this from
    /// the grasp to the release): also its corners against the planes (≥ −[`MAX_PRESS`]) and
    /// its capsule against the base, upper arm and forearm.
    pub fn check_carrying(&self, robot: &Robot, q: &[f64; 6], tcp: &Pose, object: Option<&CarriedObject>) -> Option<Violation> {
        let arm = self.check(robot, q, tcp);
        let Some(object) = object else { return arm };
        let tcp_pose = super::fk::fk(&robot.dh, q).then(tcp);
        let mut worst: Option<(f64, Violation)> = None;
        let planes = std::iter::once(&SafetyPlane::TABLE).chain(self.planes.iter());
        for (pi, plane) in planes.enumerate() {
            let lowest = object.corners(&tcp_pose).iter().map(|c| plane.distance(c)).fold(f64::INFINITY, f64::min);
            let excess = lowest + MAX_PRESS;
            if excess < -1e-9 && worst.is_none_or(|(w, _)| excess < w) {
                worst = Some((excess, Violation::Clearance { link: Link::Object, plane: pi, clearance: lowest, required: -MAX_PRESS }));
            }
        }
        if self.self_collision {
            let caps = self.capsules(robot, q, tcp);
            let (a, b, r) = object.capsule(&tcp_pose);
            for (li, cap) in caps.iter().enumerate().take(3) {
                let d = segment_distance(&a, &b, &cap.0, &cap.1) - r - cap.2;
                if d < -1e-9 && worst.is_none_or(|(w, _)| d < w) {
                    worst = Some((d, Violation::SelfCollision { a: Link::Object, b: Link::ALL[li], distance: d }));
                }
            }
        }
        match (arm, worst) {
            (Some(v), _) => Some(v),
            (None, w) => w.map(|(_, v)| v),
        }
    }

    /// The worst self-collision at `q` alone (whatever `self_collision` says), if any.
    pub fn self_collision(&self, robot: &Robot, q: &[f64; 6], tcp: &Pose) -> Option<Violation> {
        worst_self_collision(&self.capsules(robot, q, tcp)).map(|(_, v)| v)
    }

    /// The worst plane clearance violation with its shortfall (negative).
    fn worst_plane(&self, caps: &[Capsule; 7]) -> Option<(f64, Violation)> {
        let mut worst: Option<(f64, Violation)> = None;
        let planes = std::iter::once(&SafetyPlane::TABLE).chain(self.planes.iter());
        for (pi, plane) in planes.enumerate() {
            for (li, (a, b, r)) in caps.iter().enumerate().skip(1) {
                let link = Link::ALL[li];
                // The shoulder end of the upper arm is fixed on the base.
                let lowest = if link == Link::UpperArm { plane.distance(b) } else { plane.distance(a).min(plane.distance(b)) };
                let clearance = lowest - r;
                let required = if link == Link::Tool { -MAX_PRESS } else { self.link_margin };
                let excess = clearance - required;
                if excess < -1e-9 && worst.is_none_or(|(w, _)| excess < w) {
                    worst = Some((excess, Violation::Clearance { link, plane: pi, clearance, required }));
                }
            }
        }
        worst
    }

    /// The lowest height above the table (z) of each part's capsule surface at `q` (m), in
    /// [`Link::ALL`] order: the figure the clearance check compares with its margins.
    pub fn link_heights(&self, robot: &Robot, q: &[f64; 6], tcp: &Pose) -> [f64; 7] {
        self.capsules(robot, q, tcp).map(|(a, b, r)| a.z.min(b.z) - r)
    }
}

/// A capsule: segment ends and radius (m).
type Capsule = (Vector3<f64>, Vector3<f64>, f64);

/// The most overlapping pair of non-adjacent capsules, with its (negative) surface distance.
fn worst_self_collision(caps: &[Capsule; 7]) -> Option<(f64, Violation)> {
    let mut worst: Option<(f64, Violation)> = None;
    for i in 0..caps.len() {
        for j in i + 2..caps.len() {
            let d = segment_distance(&caps[i].0, &caps[i].1, &caps[j].0, &caps[j].1) - caps[i].2 - caps[j].2;
            if d < -1e-9 && worst.is_none_or(|(w, _)| d < w) {
                worst = Some((d, Violation::SelfCollision { a: Link::ALL[i], b: Link::ALL[j], distance: d }));
            }
        }
    }
    worst
}

/// Distance between the segments [p0, p1] and [q0, q1] (closest points clamped to both;
/// Ericson, Real-Time Collision Detection, §5.1.9).
pub fn segment_distance(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    const EPS: f64 = 1e-18;
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.norm();
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::robot::HOME;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn segment_distance_matches_hand_cases() {
        let v = |x, y, z| Vector3::new(x, y, z);
        // Crossing skew lines 1 apart.
        assert!((segment_distance(&v(-1., 0., 0.), &v(1., 0., 0.), &v(0., -1., 1.), &v(0., 1., 1.)) - 1.0).abs() < 1e-12);
        // Parallel, offset 2, overlapping.
        assert!((segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(0.5, 2., 0.), &v(3., 2., 0.)) - 2.0).abs() < 1e-12);
        // End to end: (1,0,0) to (2,0,0).
        assert!((segment_distance(&v(0., 0., 0.), &v(1., 0., 0.), &v(2., 0., 0.), &v(3., 0., 0.)) - 1.0).abs() < 1e-12);
        // A point and a segment.
        assert!((segment_distance(&v(0., 3., 0.), &v(0., 3., 0.), &v(-1., 0., 0.), &v(1., 0., 0.)) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn home_is_clear_and_an_arm_folded_under_the_table_is_not() {
        let tcp = Pose::from_translation(0.0, 0.0, 0.15);
        for robot in crate::kinematics::robot::ROBOTS {
            let s = Safety::default();
            assert_eq!(s.check(&robot, &HOME, &tcp), None, "{}", robot.name);
            // Upper arm pointing 60° below the horizontal: the elbow is 0.37 m under the table.
            let q = [0.0, 1.05, 0.0, -1.5, -1.57, 0.0];
            let v = s.check(&robot, &q, &tcp).expect("a violation");
            assert!(matches!(v, Violation::Clearance { plane: 0, .. }), "{v:?}");
            assert!(v.describe().contains("table"), "{}", v.describe());
        }
    }

    #[test]
    fn an_extra_plane_is_checked_and_a_plane_through_the_base_is_refused() {
        let tcp = Pose::from_translation(0.0, 0.0, 0.15);
        // A wall at x = −0.2 (free side towards +x); home reaches to x ≈ −0.82 m.
        let wall = SafetyPlane::new([-0.2, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
        let s = Safety { planes: vec![wall], ..Safety::default() };
        s.validate().unwrap();
        assert!(matches!(s.check(&Robot::UR5, &HOME, &tcp), Some(Violation::Clearance { plane: 1, .. })));
        let through = Safety { planes: vec![SafetyPlane::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap()], ..Safety::default() };
        assert!(through.validate().unwrap_err().to_string().contains("base"));
        assert!(SafetyPlane::new([0.0; 3], [0.0; 3]).is_err());
        assert!(Safety { link_margin: -0.1, ..Safety::default() }.validate().is_err());
        assert!(Safety { link_margin: f64::NAN, ..Safety::default() }.validate().is_err());
    }

    #[test]
    fn the_carried_object_stands_on_the_tcp_and_is_checked_against_the_arm() {
        let tcp = Pose::from_translation(0.0, 0.0, 0.15);
        for robot in crate::kinematics::robot::ROBOTS {
            let s = Safety::default();
            let at = crate::kinematics::fk(&robot.dh, &HOME).then(&tcp);
            let small = CarriedObject::default();
            // Tool down: the box's bottom face is at the TCP, its top 0.05 m above it.
            let corners = small.corners(&at);
            let (low, high) = corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), c| (l.min(c.z), h.max(c.z)));
            assert!((low - at.translation.z).abs() < 1e-12 && (high - at.translation.z - 0.05).abs() < 1e-12, "{}", robot.name);
            assert_eq!(s.check_carrying(&robot, &HOME, &tcp, Some(&small)), None, "{}", robot.name);
            // A 0.5 m tall, 0.3 m wide object held at home reaches into the forearm.
            let big = CarriedObject { height: 0.5, footprint: [0.3, 0.3] };
            let v = s.check_carrying(&robot, &HOME, &tcp, Some(&big));
            assert!(matches!(v, Some(Violation::SelfCollision { a: Link::Object, .. })), "{}: {v:?}", robot.name);
            assert!(v.unwrap().describe().contains("carried object"));
            // Off (the approach and the retreat): the arm alone.
            assert_eq!(s.check_carrying(&robot, &HOME, &tcp, None), s.check(&robot, &HOME, &tcp));
        }
        assert!(CarriedObject { height: -0.1, footprint: [0.05, 0.05] }.validate().is_err());
        assert!(CarriedObject { height: 0.05, footprint: [f64::NAN, 0.05] }.validate().unwrap_err().to_string().contains("objectSize"));
    }

    #[test]
    fn folding_the_elbow_onto_the_upper_arm_is_a_self_collision() {
        let tcp = Pose::from_translation(0.0, 0.0, 0.15);
        // Upper arm straight up, q3 = 2.9 rad folds the forearm back down along it: wrist 1 ends 0.09 m from the upper arm axis.
        let q = [0.0, -std::f64::consts::FRAC_PI_2, 2.9, 0.0, std::f64::consts::FRAC_PI_2, 0.0];
        let s = Safety::default();
        let v = s.self_collision(&Robot::UR5, &q, &tcp);
        assert!(matches!(v, Some(Violation::SelfCollision { .. })), "{v:?}");
        // Home has no self-collision.
        assert_eq!(s.self_collision(&Robot::UR5, &HOME, &tcp), None);
    }
}
