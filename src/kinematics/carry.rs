//! The carry of a pick and place: a demonstrated (or transferred) path mapped onto a new pick
//! and place, so that the object is lifted off vertically, carried clear of the table and of
//! both surfaces, and set down vertically (docs/safety.md, "Pick-and-place semantics").
//!
//! Beyond the paper: a separate, named step that uses the GMR reproduction and the transfer
//! (paper Eqs. 1–3 and §3) as a library and adds the geometry of a carried object.
//!
//! **Decomposition.** A source path p_0 … p_{n−1} with chord c = p_{n−1} − p_0 (horizontal
//! part c_h, vertical c_z) is written, per point, as a progress u_i along the chord, a lift
//! h_i above the chord line and a sideways part:
//!
//! ```text
//! aligned (|c_h| ≥ |c_z| and |C_h| ≥ |C_z|):  u_i = (p_i − p_0)_h · c_h / |c_h|²,
//!                                               w_i = (p_i − p_0)_h · n̂,  n̂ = ẑ × ĉ_h
//! otherwise:                                    u_i = s_i / s_{n−1}   (s the arc length),
//!                                               e_i = (p_i − p_0)_h − u_i c_h   (a vector)
//! both:                                         h_i = z_i − (z_0 + u_i c_z)
//! ```
//!
//! The target chord from a to b (C = b − a) gets
//!
//! ```text
//! x_i = β(u_i) + σ(w_i) N̂(u_i)          (aligned: a rigid rotation ĉ_h → Ĉ_h of the sideways part)
//! x_i = β(u_i) + σ(|e_i|) e_i / |e_i|    (otherwise: no rotation at all)
//! z_i = a_z + u_i C_z + h_i              (the lift in metres, never scaled by the distance)
//! ```
//!
//! with β the horizontal base curve (the straight chord a_h + u C_h; or, when that chord
//! passes within [`ROUTE_RADIUS`] of the base axis, the polar arc r(u) = r_a + u (r_b − r_a),
//! θ(u) = θ_a + u · wrap(θ_b − θ_a), which goes around the base), N̂ its left normal, and σ a
//! soft bound of the sideways excursion to ±L (`max_lateral`): σ(w) = w for |w| ≤ L/2,
//! else sign(w) (L/2 + L/2 · tanh((|w| − L/2) / (L/2))), C² and |σ| ≤ L. At u = 0 and 1 the
//! sideways part and the lift vanish, so x_0 = a and x_{n−1} = b exactly.
//!
//! **Clearance.** The object (a box of height h_o standing on its surface, its bottom centre
//! at the TCP, [`CarriedObject`]) must stay `clearance` above the table and above both
//! surfaces: f = max(z_pick, z_place, 0) + clearance + [`SPLINE_MARGIN`], deficit d_i = max(0, f − z_i), raised by
//! the smooth D ≥ d of `task::smooth_lift` (C¹; only z changes, so where D > 0 at an
//! end the lift-off or set-down simply goes higher, still vertical). A carry that still comes
//! closer than [`ROUTE_RADIUS`] (or the nearer end's radius) to the base axis is pushed out
//! radially by the same smooth dilation, tapered to zero at the ends.

use nalgebra::{Vector2, Vector3};

use super::safety::CarriedObject;

/// The carry's distance from the base axis below which the straight chord is replaced by the
/// arc around the base (m): UR5.md §9.2's comfortable radius starts at 0.30 m.
pub const ROUTE_RADIUS: f64 = 0.30;
/// What the carry is raised by above the clearance floor (m): the planner plays the carry
/// through a natural cubic spline (task.rs), which between its knots can undershoot a raised
/// flat stretch (by at most 0.03 mm over the 100 pairs of tests/pick_place_semantics.rs).
pub const SPLINE_MARGIN: f64 = 5e-4;
/// Default vertical lift-off and set-down height (m).
pub const DEFAULT_LIFT: f64 = 0.05;
/// Default clearance of the carried object above the table and both surfaces (m).
pub const DEFAULT_CARRY_CLEARANCE: f64 = 0.02;
/// Default bound of the carry's sideways excursion from its base curve (m).
pub const DEFAULT_MAX_LATERAL: f64 = 0.15;

/// Parameters of the carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarryParams {
    /// Vertical lift-off above the pick and set-down above the place (m); default 0.05.
    pub lift: f64,
    /// Clearance of the object's bottom above the table and both surfaces (m); default 0.02.
    pub clearance: f64,
    /// Bound L of the sideways excursion (m); default 0.15.
    pub max_lateral: f64,
    /// The carried object.
    pub object: CarriedObject,
}

impl Default for CarryParams {
    fn default() -> Self {
        Self { lift: DEFAULT_LIFT, clearance: DEFAULT_CARRY_CLEARANCE, max_lateral: DEFAULT_MAX_LATERAL, object: CarriedObject::default() }
    }
}

/// How the source path was mapped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CarryMode {
    /// Both chords mostly horizontal: a rigid rotation in the horizontal plane, the progress
    /// stretched along the chord, the sideways part and the lift kept in metres.
    Aligned,
    /// The chords differ in direction (or one is too short): no rotation; the vertical profile
    /// kept, the horizontal residual kept unrotated and bounded.
    Unrotated,
}

/// A carry: the points from the lift-off top to the set-down top, and what was done.
#[derive(Debug, Clone, PartialEq)]
pub struct Carry {
    /// The carried path (m, base frame): `points[0]` is straight above the pick, the last
    /// straight above the place.
    pub points: Vec<Vector3<f64>>,
    /// The mapping used.
    pub mode: CarryMode,
    /// What was changed, in words (a raise to the clearance, a route around the base, an
    /// unrotated lift).
    pub warnings: Vec<String>,
}

/// Half-width (samples) of the smoothing of [`smooth_lift`].
pub(crate) const LIFT_RADIUS: usize = 6;

/// A smooth lift D ≥ d of a deficit sequence d: the running maximum over ±2r samples, then two
/// moving averages over ±r samples (each average of D_i reads only dilated values over
/// windows that contain i, hence D_i ≥ d_i; D is piecewise quadratic, C¹).
pub(crate) fn smooth_lift(d: &[f64], r: usize) -> Vec<f64> {
    let n = d.len();
    let window = |i: usize, h: usize| (i.saturating_sub(h), (i + h).min(n - 1));
    let dilated: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = window(i, 2 * r);
            d[a..=b].iter().copied().fold(0.0f64, f64::max)
        })
        .collect();
    let average = |v: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let (a, b) = window(i, r);
                v[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
            })
            .collect()
    };
    average(&average(&dilated))
}

/// The soft bound σ of the module docs.
fn soft_bound(w: f64, limit: f64) -> f64 {
    let half = 0.5 * limit;
    if w.abs() <= half {
        w
    } else {
        w.signum() * (half + half * ((w.abs() - half) / half).tanh())
    }
}

/// True when a chord is mostly horizontal.
fn horizontal(c: &Vector3<f64>) -> bool {
    c.xy().norm() >= c.z.abs()
}

/// The horizontal base curve β(u) and its left unit normal.
struct BaseCurve {
    a: Vector2<f64>,
    b: Vector2<f64>,
    /// Polar (r_a, θ_a, r_b − r_a, Δθ) when routed around the base.
    polar: Option<(f64, f64, f64, f64)>,
}

impl BaseCurve {
    fn new(a: Vector2<f64>, b: Vector2<f64>) -> Self {
        let d = b - a;
        let u = if d.norm_squared() > 1e-18 { (-a.dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        let closest = (a + d * u).norm();
        let polar = (closest < ROUTE_RADIUS && a.norm() > 1e-6 && b.norm() > 1e-6).then(|| {
            let (ta, tb) = (a.y.atan2(a.x), b.y.atan2(b.x));
            (a.norm(), ta, b.norm() - a.norm(), super::ik::wrap_angle(tb - ta))
        });
        Self { a, b, polar }
    }

    fn at(&self, u: f64) -> (Vector2<f64>, Vector2<f64>) {
        let tangent;
        let point;
        match self.polar {
            None => {
                point = self.a + (self.b - self.a) * u;
                tangent = self.b - self.a;
            }
            Some((ra, ta, dr, dt)) => {
                let (r, t) = (ra + u * dr, ta + u * dt);
                let (radial, across) = (Vector2::new(t.cos(), t.sin()), Vector2::new(-t.sin(), t.cos()));
                point = radial * r;
                tangent = radial * dr + across * (r * dt);
            }
        }
        let normal = if tangent.norm() > 1e-12 { Vector2::new(-tangent.y, tangent.x).normalize() } else { Vector2::zeros() };
        (point, normal)
    }
}

/// The mapping of the module docs without bounds or clearance (σ = identity when
/// `max_lateral` is `None`, no route around the base unless `route`): `shape` (its vertical
/// profile) and `sideways` (its horizontal shape; default `shape`, same length) onto the chord
/// from `a` to `b`. Returns the points and the mode.
pub fn map_shape(
    shape: &[Vector3<f64>],
    sideways: Option<&[Vector3<f64>]>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    max_lateral: Option<f64>,
    route: bool,
) -> (Vec<Vector3<f64>>, CarryMode) {
    let n = shape.len();
    let sideways = sideways.filter(|s| s.len() == n).unwrap_or(shape);
    let chord = |p: &[Vector3<f64>]| p[p.len() - 1] - p[0];
    let (c, cz, target) = (chord(sideways), chord(shape), b - a);
    let aligned = horizontal(&c) && horizontal(&target) && c.xy().norm() > 1e-3 && target.xy().norm() > 1e-6;
    let mode = if aligned { CarryMode::Aligned } else { CarryMode::Unrotated };
    let bound = |w: f64| max_lateral.map_or(w, |l| soft_bound(w, l));
    let base = if route { BaseCurve::new(a.xy(), b.xy()) } else { BaseCurve { a: a.xy(), b: b.xy(), polar: None } };
    // Progress of the vertical profile along its own chord (the same rule as the sideways one).
    let progress = |p: &[Vector3<f64>], c: &Vector3<f64>, aligned: bool| -> Vec<f64> {
        if aligned {
            p.iter().map(|q| (q - p[0]).xy().dot(&c.xy()) / c.xy().norm_squared()).collect()
        } else {
            let mut s = vec![0.0; p.len()];
            for i in 1..p.len() {
                s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
            }
            let total = s[p.len() - 1];
            s.iter().enumerate().map(|(i, v)| if total > 1e-12 { v / total } else { i as f64 / (p.len() - 1) as f64 }).collect()
        }
    };
    let u_side = progress(sideways, &c, aligned);
    let lift_aligned = horizontal(&cz) && cz.xy().norm() > 1e-3 && aligned;
    let u_lift = progress(shape, &cz, lift_aligned);
    let points = (0..n)
        .map(|i| {
            let u = u_side[i];
            let h = shape[i].z - (shape[0].z + u_lift[i] * cz.z);
            let (point, normal) = base.at(u);
            let offset = (sideways[i] - sideways[0]).xy();
            let side = if aligned {
                let n_src = Vector2::new(-c.y, c.x).normalize();
                normal * bound(offset.dot(&n_src))
            } else {
                let e = offset - c.xy() * u;
                let len = e.norm();
                if len > 1e-12 {
                    e * (bound(len) / len)
                } else {
                    e
                }
            };
            let xy = point + side;
            Vector3::new(xy.x, xy.y, a.z + u * target.z + h)
        })
        .collect::<Vec<_>>();
    let mut points = points;
    // Exactly the ends (the formulas give them up to rounding).
    points[0] = a;
    points[n - 1] = b;
    (points, mode)
}

/// The carry for `pick` → `place` (m, base frame) from `shape` (the path to carry, its ends
/// its own pick and place): mapped onto `pick + lift ẑ` → `place + lift ẑ` with the sideways
/// excursion bounded and routed around the base, then raised to the clearance.
pub fn plan_carry(shape: &[Vector3<f64>], pick: Vector3<f64>, place: Vector3<f64>, params: &CarryParams) -> Carry {
    let up = Vector3::z() * params.lift;
    let (mut points, mode) = map_shape(shape, None, pick + up, place + up, Some(params.max_lateral), true);
    let mut warnings = Vec::new();
    let n = points.len();
    if BaseCurve::new((pick + up).xy(), (place + up).xy()).polar.is_some() {
        warnings.push(format!(
            "the straight carry from the pick to the place passes within {ROUTE_RADIUS} m of the base axis; it goes around the base instead (the radius interpolated from {:.3} to {:.3} m)",
            pick.xy().norm(),
            place.xy().norm()
        ));
    }
    // Radial push: a carry that still comes close to the base axis (a large sideways part).
    let floor_r = ROUTE_RADIUS.min(pick.xy().norm()).min(place.xy().norm());
    let deficit: Vec<f64> = points.iter().map(|p| (floor_r - p.xy().norm()).max(0.0)).collect();
    let worst_r = deficit.iter().copied().fold(0.0f64, f64::max);
    if worst_r > 0.0 && n > 2 {
        let push = smooth_lift(&deficit, LIFT_RADIUS);
        let taper = |i: usize| {
            let x = (i.min(n - 1 - i) as f64 / 18.0).min(1.0);
            x * x * (3.0 - 2.0 * x)
        };
        for (i, (p, d)) in points.iter_mut().zip(push).enumerate() {
            let r = p.xy().norm();
            if r > 1e-9 && d > 0.0 {
                let radial = p.xy() / r;
                let xy = p.xy() + radial * d * taper(i);
                p.x = xy.x;
                p.y = xy.y;
            }
        }
        warnings.push(format!("the carry came {:.0} mm inside {floor_r:.3} m of the base axis; it was pushed outwards", worst_r * 1e3));
    }
    // The object's bottom (the TCP) stays `clearance` above the table and both surfaces.
    let floor = pick.z.max(place.z).max(0.0) + params.clearance + SPLINE_MARGIN;
    let deficit: Vec<f64> = points.iter().map(|p| (floor - p.z).max(0.0)).collect();
    let dip = deficit.iter().copied().fold(0.0f64, f64::max);
    if dip > 0.0 {
        for (p, d) in points.iter_mut().zip(smooth_lift(&deficit, LIFT_RADIUS)) {
            p.z += d;
        }
        warnings.push(format!(
            "the carry went {:.1} mm lower than {:.0} mm above the higher of the pick and place surfaces (z = {:.3} m); it was raised smoothly to at least z = {:.3} m",
            dip * 1e3,
            params.clearance * 1e3,
            pick.z.max(place.z),
            floor - SPLINE_MARGIN
        ));
    }
    Carry { points, mode, warnings }
}

/// The carry's source for a pick and place of the app's pipeline: the demonstration's
/// reproduction `demo` (its vertical profile) with the horizontal shape of `transferred`
/// (the transfer to `pick` → `place`, same length) when both the demonstration and the target
/// move mostly horizontally; otherwise the demonstration alone, unrotated and unscaled (a
/// vertical lift is not turned sideways), with a warning saying so. The result runs from
/// `pick` to `place` exactly.
pub fn carry_source(
    demo: &[Vector3<f64>],
    transferred: &[Vector3<f64>],
    pick: Vector3<f64>,
    place: Vector3<f64>,
) -> (Vec<Vector3<f64>>, Vec<String>) {
    let c = demo[demo.len() - 1] - demo[0];
    let target = place - pick;
    let mut warnings = Vec::new();
    if horizontal(&c) && horizontal(&target) {
        let (points, _) = map_shape(demo, Some(transferred), pick, place, None, false);
        return (points, warnings);
    }
    let angle = |v: &Vector3<f64>| v.z.atan2(v.xy().norm()).to_degrees();
    warnings.push(format!(
        "the demonstration moves {:.0}° from the horizontal from its start to its end, the target pick → place {:.0}°: the carry keeps the demonstration's vertical profile in metres (not rotated sideways, not scaled by the distance) and its sideways motion unrotated and bounded, instead of the transfer",
        angle(&c),
        angle(&target)
    ));
    let (points, _) = map_shape(demo, None, pick, place, None, false);
    (points, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn arc(n: usize, from: Vector3<f64>, to: Vector3<f64>, height: f64, side: f64) -> Vec<Vector3<f64>> {
        let d = to - from;
        let normal = Vector3::new(-d.y, d.x, 0.0).normalize();
        (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                let bump = (std::f64::consts::PI * s).sin();
                from + d * s + Vector3::z() * (height * bump) + normal * (side * bump)
            })
            .collect()
    }

    #[test]
    fn the_lift_is_kept_in_metres_and_the_ends_are_exact() {
        let demo = arc(101, Vector3::new(-0.4, -0.1, 0.0), Vector3::new(-0.4, 0.1, 0.0), 0.08, 0.02);
        let (pick, place) = (Vector3::new(-0.3, -0.3, 0.02), Vector3::new(-0.5, 0.3, 0.04));
        let carry = plan_carry(&demo, pick, place, &CarryParams::default());
        assert_eq!(carry.mode, CarryMode::Aligned);
        let up = Vector3::z() * DEFAULT_LIFT;
        assert!((carry.points[0] - (pick + up)).norm() < 1e-12 && (carry.points[100] - (place + up)).norm() < 1e-12);
        // Mid-way: 0.05 lift + 0.08 of the demo above the chord's mid-height, not 0.08 × 3.2.
        let mid = carry.points[50];
        assert!((mid.z - (0.03 + DEFAULT_LIFT + 0.08)).abs() < 2e-3, "{mid:?}");
        assert!(carry.warnings.is_empty(), "{:?}", carry.warnings);
    }

    #[test]
    fn a_vertical_lift_is_not_turned_sideways_and_a_big_swing_is_bounded() {
        // A vertical lift (0.26 m up, 36 mm sideways) onto a horizontal 0.4 m move.
        let demo: Vec<_> = (0..101)
            .map(|i| {
                let s = i as f64 / 100.0;
                Vector3::new(-0.4 + 0.036 * s, 0.0, 0.26 * s * s * (3.0 - 2.0 * s))
            })
            .collect();
        let (pick, place) = (Vector3::new(-0.4, -0.2, 0.0), Vector3::new(-0.4, 0.2, 0.0));
        let (source, warnings) = carry_source(&demo, &demo, pick, place);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        let carry = plan_carry(&source, pick, place, &CarryParams::default());
        for p in &carry.points {
            assert!((p.x + 0.4).abs() < 0.04 && p.z >= DEFAULT_CARRY_CLEARANCE - 1e-12, "{p:?}");
        }
        let swing = arc(101, Vector3::new(-0.4, -0.1, 0.0), Vector3::new(-0.4, 0.1, 0.0), 0.05, 0.8);
        let carry = plan_carry(&swing, pick, place, &CarryParams::default());
        let off = carry.points.iter().map(|p| (p.x + 0.4).abs()).fold(0.0f64, f64::max);
        assert!(off < DEFAULT_MAX_LATERAL, "{off}");
    }

    #[test]
    fn the_soft_bound_is_the_identity_inside_half_the_limit_monotone_and_below_it() {
        let l = DEFAULT_MAX_LATERAL;
        let mut last = f64::NEG_INFINITY;
        for i in -4000..=4000 {
            let w = i as f64 * 1e-3;
            let s = soft_bound(w, l);
            assert!(s.abs() <= l && s >= last && (s + soft_bound(-w, l)).abs() < 1e-15, "{w}");
            if w.abs() <= 0.5 * l {
                assert_eq!(s, w);
            }
            last = s;
        }
    }

    #[test]
    fn a_carry_behind_the_base_goes_around_it() {
        let demo = arc(101, Vector3::new(-0.4, -0.1, 0.0), Vector3::new(-0.4, 0.1, 0.0), 0.05, 0.0);
        let (pick, place) = (Vector3::new(0.05, -0.4, 0.0), Vector3::new(-0.05, 0.4, 0.0));
        let carry = plan_carry(&demo, pick, place, &CarryParams::default());
        let closest = carry.points.iter().map(|p| p.xy().norm()).fold(f64::INFINITY, f64::min);
        assert!(closest >= ROUTE_RADIUS - 1e-9, "{closest}");
        assert!(carry.warnings.iter().any(|w| w.contains("around the base")), "{:?}", carry.warnings);
    }
}
