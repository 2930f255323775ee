//! Issue 24, pick-and-place semantics: grasp at the pick exactly, lift off vertically, carry
//! the object clear of the table and of both surfaces, set it down vertically onto the place,
//! for any pick and place a user chooses (kinematics::carry, docs/safety.md).
//!
//! Every joint path is checked with an independent forward kinematics written here from the
//! DH tables of /work/shared/UR5.md §2 (not the crate's `fk`): the TCP is the flange moved
//! 0.15 m along flange z, the link heights are the DH frame origins minus the capsule radii
//! of docs/safety.md.

mod common;

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::import_bytes;
use mkt_gmm::kinematics::pick_place::{pick_place_scene, plan_pick_place, transfer_pick_place, PickPlaceScene};
use mkt_gmm::kinematics::{JointPath, PathOptions, Phase, Placement, ROBOTS};
use mkt_gmm::transfer::Method;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

// ---- independent FK (UR5.md §2: standard DH, A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i)) ----

type M4 = [[f64; 4]; 4];

/// (d1, a2, a3, d4, d5, d6) of UR5.md §2.
fn dh_of(robot: &str) -> [f64; 6] {
    match robot {
        "ur5" => [0.089159, -0.42500, -0.39225, 0.10915, 0.09465, 0.0823],
        "ur5e" => [0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996],
        other => panic!("no DH table for {other}"),
    }
}

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn link(q: f64, d: f64, a: f64, alpha: f64) -> M4 {
    let (cq, sq, ca, sa) = (q.cos(), q.sin(), alpha.cos(), alpha.sin());
    [[cq, -sq * ca, sq * sa, a * cq], [sq, cq * ca, -cq * sa, a * sq], [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]]
}

/// The DH frames F_0 … F_6 and the TCP (flange + 0.15 m along flange z).
fn frames(robot: &str, q: &[f64; 6]) -> ([M4; 7], M4) {
    let [d1, a2, a3, d4, d5, d6] = dh_of(robot);
    let h = std::f64::consts::FRAC_PI_2;
    let table = [(d1, 0.0, h), (0.0, a2, 0.0), (0.0, a3, 0.0), (d4, 0.0, h), (d5, 0.0, -h), (d6, 0.0, 0.0)];
    let mut f = [[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]; 7];
    for i in 0..6 {
        let (d, a, alpha) = table[i];
        f[i + 1] = mul(&f[i], &link(q[i], d, a, alpha));
    }
    let tool = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.15], [0.0, 0.0, 0.0, 1.0]];
    (f, mul(&f[6], &tool))
}

fn position(m: &M4) -> [f64; 3] {
    [m[0][3], m[1][3], m[2][3]]
}

// ---- the checks ----

/// What a planned pick and place must satisfy, checked by the independent FK.
struct Expect {
    robot: &'static str,
    pick: [f64; 3],
    place: [f64; 3],
    /// Gripper yaw at the pick and the place (rad, about the vertical).
    yaw: [f64; 2],
    clearance: f64,
}

fn horizontal_miss(p: &[f64; 3], at: &[f64; 3]) -> f64 {
    (p[0] - at[0]).hypot(p[1] - at[1])
}

fn distance(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * (a / t).round()
}

/// Every property of the "Done when" for one planned path; the first broken one.
#[allow(clippy::needless_range_loop)] // `i` indexes the path's times, phases and the FK positions at once
fn check(path: &JointPath, e: &Expect) -> Result<(), String> {
    let n = path.len();
    let tcp: Vec<[f64; 3]> = path.q.iter().map(|q| position(&frames(e.robot, q).1)).collect();
    let grasp: Vec<usize> = (0..n).filter(|&i| path.phase[i] == Phase::Grasp).collect();
    let release: Vec<usize> = (0..n).filter(|&i| path.phase[i] == Phase::Release).collect();
    let (Some(&g_end), Some(&r_start)) = (grasp.last(), release.first()) else {
        return Err("no grasp or no release phase".into());
    };
    for &i in &grasp {
        if distance(&tcp[i], &e.pick) > 1e-3 {
            return Err(format!("grasp at t = {:.3} s is {:.2} mm from the pick", path.t[i], distance(&tcp[i], &e.pick) * 1e3));
        }
    }
    for &i in &release {
        if distance(&tcp[i], &e.place) > 1e-3 {
            return Err(format!("release at t = {:.3} s is {:.2} mm from the place", path.t[i], distance(&tcp[i], &e.place) * 1e3));
        }
    }
    // The gripper's yaw at the grasp and the release: tool x is Rz(ψ)(0, 1, 0) at
    // toolYaw = −π/2 (UR5.md §9.1: Rx(π)·Rz(−π/2) puts tool x on base +y).
    for (i, want, what) in [(g_end, e.yaw[0], "pick"), (r_start, e.yaw[1], "place")] {
        let (_, t) = frames(e.robot, &path.q[i]);
        let yaw = (-t[0][0]).atan2(t[1][0]);
        if wrap(yaw - want).abs() > 1e-3 {
            return Err(format!("gripper yaw {yaw:.4} rad at the {what}, asked {want:.4}"));
        }
    }
    let first_task = (g_end..n).find(|&i| path.phase[i] == Phase::Task).ok_or("no carry")?;
    let last_task = (0..r_start).rev().find(|&i| path.phase[i] == Phase::Task).ok_or("no carry")?;
    // Lift-off: from the grasp up to the carry, straight above the pick; set-down likewise.
    for i in g_end..first_task {
        if horizontal_miss(&tcp[i], &e.pick) > 1e-3 || tcp[i][2] < e.pick[2] - 1e-3 {
            return Err(format!(
                "the lift-off at t = {:.3} s leaves the vertical by {:.2} mm",
                path.t[i],
                horizontal_miss(&tcp[i], &e.pick) * 1e3
            ));
        }
    }
    for i in last_task + 1..r_start {
        if horizontal_miss(&tcp[i], &e.place) > 1e-3 || tcp[i][2] < e.place[2] - 1e-3 {
            return Err(format!(
                "the set-down at t = {:.3} s leaves the vertical by {:.2} mm",
                path.t[i],
                horizontal_miss(&tcp[i], &e.place) * 1e3
            ));
        }
    }
    // The carry: the object's bottom (at the TCP) clear of the table and both surfaces.
    let floor = e.pick[2].max(e.place[2]).max(0.0) + e.clearance;
    for i in first_task..=last_task {
        if tcp[i][2] < floor - 1e-6 {
            return Err(format!("the object is {:.3} mm below {floor:.4} m at t = {:.3} s", (floor - tcp[i][2]) * 1e3, path.t[i]));
        }
    }
    // Links ≥ 0.05 m above the table (origin heights minus the capsule radii of
    // docs/safety.md: F_2 ends the upper arm (0.060), F_3 the forearm (0.050), F_4–F_6 the
    // wrists (0.045)), the TCP ≥ 0.
    let radius = [0.0, 0.0, 0.060, 0.050, 0.045, 0.045, 0.045];
    for (i, q) in path.q.iter().enumerate() {
        let (f, t) = frames(e.robot, q);
        for j in 2..7 {
            let h = f[j][2][3] - radius[j];
            if h < 0.05 - 1e-6 {
                return Err(format!("frame {j} surface {h:.4} m above the table at t = {:.3} s", path.t[i]));
            }
        }
        if t[2][3] < -1e-9 {
            return Err(format!("TCP below the table at t = {:.3} s", path.t[i]));
        }
    }
    Ok(())
}

fn load(rel: &str) -> DemoSet {
    let bytes = std::fs::read(common::root().join(rel)).unwrap();
    import_bytes(rel, &bytes).unwrap()
}

fn scene(rel: &str) -> PickPlaceScene {
    pick_place_scene(&load(rel)).unwrap()
}

fn opts(robot: &str) -> PathOptions {
    PathOptions { robot: robot.into(), ..PathOptions::default() }
}

fn expect(robot: &'static str, pick: [f64; 3], place: [f64; 3]) -> Expect {
    Expect { robot, pick, place, yaw: [0.0, 0.0], clearance: 0.02 }
}

// ---- (a) the README's two-step route grasped in the air ----

#[test]
fn the_two_step_route_grasps_at_the_pick_not_27_to_42_mm_above_it() {
    // The app case of issue 24: 3D-pick-box, pick (−0.3149, −0.2296, 0.0317) → place
    // (−0.4752, 0.3525, 0.0441); before, the first phase was `grasp`, at TCP z = 0.0649.
    let s = scene("data/pick-place/3D-pick-box.json");
    let (pick, place) = ([-0.3149, -0.2296, 0.0317], [-0.4752, 0.3525, 0.0441]);
    let outcome = transfer_pick_place(&s, Method::Auto, pick, place).unwrap();
    let rows: Vec<Vec<f64>> = outcome.target_mean().row_iter().map(|r| r.iter().copied().collect()).collect();
    for robot in ["ur5", "ur5e"] {
        let options = PathOptions {
            task_pose: mkt_gmm::kinematics::options::PlacementOption(Placement::AsIs),
            pick: Some(pick),
            place: Some(place),
            ..opts(robot)
        };
        let path = options.plan(mkt_gmm::kinematics::TaskKind::PickPlace, outcome.times(), &rows).unwrap();
        assert_eq!(path.phase[0], Phase::Approach, "{robot}: the path starts above the pick");
        check(&path, &expect(if robot == "ur5" { "ur5" } else { "ur5e" }, pick, place)).unwrap_or_else(|e| panic!("two-step {robot}: {e}"));
        assert_eq!(path.task.pick, Some(pick), "the summary names the pick (it was null)");
    }
    // The one-command pipeline on the same pair.
    for robot in ["ur5", "ur5e"] {
        let plan = plan_pick_place(&s, Method::Auto, pick, place, &opts(robot)).unwrap();
        check(&plan.path, &expect(if robot == "ur5" { "ur5" } else { "ur5e" }, pick, place))
            .unwrap_or_else(|e| panic!("pipeline {robot}: {e}"));
    }
}

// ---- (b) dragged along the table ----

#[test]
fn the_object_is_lifted_off_and_carried_clear_not_dragged_at_the_pick_height() {
    // Before: the TCP stayed at z = 0.038 for the whole 0.71 m.
    let s = scene("data/pick-place/3D-pick-box.json");
    let (pick, place) = ([-0.4268, -0.083, 0.038], [-0.5083, 0.3355, 0.038]);
    for robot in ["ur5", "ur5e"] {
        let plan = plan_pick_place(&s, Method::Auto, pick, place, &opts(robot)).unwrap();
        check(&plan.path, &expect(if robot == "ur5" { "ur5" } else { "ur5e" }, pick, place)).unwrap_or_else(|e| panic!("{robot}: {e}"));
        let carry_low = plan
            .path
            .tcp_position
            .iter()
            .zip(&plan.path.phase)
            .filter(|(_, p)| **p == Phase::Task)
            .map(|(x, _)| x[2])
            .fold(f64::INFINITY, f64::min);
        assert!(carry_low >= 0.058 - 1e-9, "{robot}: the carry goes down to z = {carry_low}");
    }
}

// ---- (c) a vertical lift turned sideways and blown up ----

#[test]
fn a_lifting_demonstration_is_not_turned_sideways_nor_scaled_onto_a_horizontal_move() {
    // 3D-pick-box lifts 0.26 m and moves 36 mm sideways from its start to its end; `auto`
    // mapped it onto horizontal moves 0.1–0.4 m apart by a rotation and a uniform scale: the
    // arc swung 0.8 m sideways (TCP at y = 0.647 m for a pick and place at y ≈ −0.21 m) or
    // dipped 0.11 m under the table.
    let s = scene("data/pick-place/3D-pick-box.json");
    for gap in [0.1, 0.25, 0.4] {
        let pick = [-0.45, -0.21, 0.02];
        let place = [-0.45 - 0.29 * gap, -0.21 + 0.96 * gap, 0.02];
        let plan = plan_pick_place(&s, Method::Auto, pick, place, &opts("ur5e")).unwrap_or_else(|e| panic!("gap {gap}: {e}"));
        check(&plan.path, &expect("ur5e", pick, place)).unwrap_or_else(|e| panic!("gap {gap}: {e}"));
        // Sideways from the pick → place line, at most the 0.15 m bound.
        let (dx, dy) = (place[0] - pick[0], place[1] - pick[1]);
        let len = dx.hypot(dy);
        let side =
            plan.path.tcp_position.iter().map(|p| ((p[0] - pick[0]) * dy - (p[1] - pick[1]) * dx).abs() / len).fold(0.0f64, f64::max);
        assert!(side < 0.15, "gap {gap}: {side:.3} m sideways");
        assert!(
            plan.path.warnings.iter().any(|w| w.message.contains("not rotated sideways")),
            "gap {gap}: no warning saying what was done"
        );
    }
}

// ---- (d) a pick far from the path ignored ----

#[test]
fn a_pick_or_place_far_from_the_path_is_an_error_naming_it() {
    // Before: `"pick": null` in the meta and the grasp 0.23 m from the point asked for, exit 0.
    let s = scene("data/pick-place/3D-cube-pick.json");
    let (pick, place) = (s.picks[0], s.places[0]);
    let outcome = transfer_pick_place(&s, Method::Auto, pick, place).unwrap();
    let rows: Vec<Vec<f64>> = outcome.target_mean().row_iter().map(|r| r.iter().copied().collect()).collect();
    let far = [pick[0] + 0.23, pick[1], pick[2]];
    let asis = mkt_gmm::kinematics::options::PlacementOption(Placement::AsIs);
    let options = PathOptions { task_pose: asis, pick: Some(far), place: Some(place), ..opts("ur5") };
    let e = options.plan(mkt_gmm::kinematics::TaskKind::PickPlace, outcome.times(), &rows).unwrap_err().to_string();
    assert!(e.contains("`pick`") && e.contains("0.230 m from where the path starts"), "{e}");
    let options = PathOptions { task_pose: asis, pick: Some(pick), place: Some([place[0], place[1] - 0.1, place[2]]), ..opts("ur5") };
    let e = options.plan(mkt_gmm::kinematics::TaskKind::PickPlace, outcome.times(), &rows).unwrap_err().to_string();
    assert!(e.contains("`place`") && e.contains("where the path ends"), "{e}");
}

#[test]
fn mkt_pick_place_plans_and_exports_in_one_command_and_refuses_a_bad_pick() {
    let dir = std::env::temp_dir().join(format!("mkt-pick-place-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("box.csv");
    let demos = common::root().join("data/pick-place/3D-pick-box.json");
    let run = |extra: &[&str], out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mkt"))
            .args(["pick-place", "--demos", demos.to_str().unwrap(), "--robot", "ur5e", "--format", "csv", "--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&["--pick=-0.4268,-0.083,0.038,0.5", "--place=-0.5083,0.3355,0.038,-0.4"], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<[f64; 6]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect();
    // The grasp is the first stop after the descent: some sample is at the pick within 1 mm,
    // with the gripper turned by the yaw given.
    let pick = [-0.4268, -0.083, 0.038];
    let at_pick = rows.iter().find(|q| distance(&position(&frames("ur5e", q).1), &pick) < 1e-3).expect("a sample at the pick");
    let (_, t) = frames("ur5e", at_pick);
    assert!(wrap((-t[0][0]).atan2(t[1][0]) - 0.5).abs() < 1e-3);
    let meta = std::fs::read_to_string(dir.join("box.csv.meta.json")).unwrap();
    assert!(!meta.contains("\"pick\": null") && !meta.contains("\"pick\":null"), "{meta}");
    // A pick under the table: exit 2, nothing written.
    let bad = dir.join("bad.csv");
    let o = run(&["--pick=-0.4268,-0.083,-0.01", "--place=-0.5083,0.3355,0.038"], &bad);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pick"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!bad.exists());
    // A yaw given twice, and an option the command sets itself: exit 2, nothing written.
    for (extra, says) in [
        (vec!["--pick=-0.4268,-0.083,0.038,0.5", "--pick-yaw", "0.3", "--place=-0.5083,0.3355,0.038"], "give it once"),
        (vec!["--pick=-0.4268,-0.083,0.038", "--place=-0.5083,0.3355,0.038", "--task-pose", "0,0,0"], "--task-pose"),
    ] {
        let o = run(&extra, &bad);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says) && !bad.exists(), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- (e) near the base ----

#[test]
fn a_carry_passing_the_base_is_routed_around_it() {
    // Pick and place on either side of the base (the straight carry passes 0.02 m from its
    // axis): before, "wrist centre inside the shoulder cylinder" with the advice to move
    // "closer to the comfortable region", although both are in it.
    let s = scene("data/pick-place/3D-cube-pick.json");
    for robot in ["ur5", "ur5e"] {
        for (pick, place) in [([-0.02, -0.42, 0.03], [0.02, 0.42, 0.01]), ([-0.35, -0.2, 0.0], [0.3, -0.25, 0.04])] {
            let plan = plan_pick_place(&s, Method::Auto, pick, place, &opts(robot))
                .unwrap_or_else(|e| panic!("{robot} {pick:?} → {place:?}: {e}"));
            check(&plan.path, &expect(if robot == "ur5" { "ur5" } else { "ur5e" }, pick, place)).unwrap_or_else(|e| panic!("{robot}: {e}"));
            let closest = plan.path.tcp_position.iter().map(|p| p[0].hypot(p[1])).fold(f64::INFINITY, f64::min);
            assert!(closest >= 0.29, "{robot}: the TCP comes {closest:.3} m from the base axis");
            assert!(plan.path.warnings.iter().any(|w| w.message.contains("around the base")));
        }
    }
}

#[test]
fn edge_of_workspace_pairs_plan_or_name_the_real_cause() {
    let s = scene("data/pick-place/3D-cube-pick.json");
    for robot in ["ur5", "ur5e"] {
        let mut failed = 0;
        for (pick, place) in
            [([-0.78, -0.1, 0.02], [-0.5, 0.3, 0.02]), ([-0.2, -0.05, 0.02], [-0.45, 0.2, 0.0]), ([-0.95, -0.1, 0.02], [-0.5, 0.3, 0.02])]
        {
            match plan_pick_place(&s, Method::Auto, pick, place, &opts(robot)) {
                Ok(plan) => check(&plan.path, &expect(if robot == "ur5" { "ur5" } else { "ur5e" }, pick, place)).unwrap(),
                Err(e) => {
                    let e = e.to_string();
                    assert!(!e.contains("closer to the comfortable region"), "{e}");
                    assert!(e.contains("from the base axis") && e.contains("beyond the arm's reach"), "{robot} {pick:?}: {e}");
                    failed += 1;
                }
            }
        }
        // The pick 0.955 m from the base axis is beyond both arms' reach.
        assert!(failed >= 1, "{robot}: no pair at the edge failed");
    }
}

// ---- the random-pair test of "Done when" ----

/// The 3D sets: the shipped ones, and ds-opt's via-point sets read from ../shared when present
/// (GPL data that the repository does not ship).
fn sets() -> Vec<(String, DemoSet)> {
    let mut out: Vec<(String, DemoSet)> =
        ["3D-pick-box", "3D-cube-pick"].iter().map(|n| (n.to_string(), load(&format!("data/pick-place/{n}.json")))).collect();
    let shared = [common::root().join("../shared/data/ds-opt-3d"), std::path::PathBuf::from("/work/shared/data/ds-opt-3d")];
    if let Some(dir) = shared.iter().find(|d| d.is_dir()) {
        for n in ["3D_viapoint_1", "3D_viapoint_2", "3D_viapoint_3"] {
            let file = dir.join(format!("{n}.mat"));
            if let Ok(bytes) = std::fs::read(&file) {
                out.push((n.to_string(), import_bytes(&file.to_string_lossy(), &bytes).unwrap()));
            }
        }
    } else {
        println!("note: ../shared/data/ds-opt-3d is absent; only the shipped sets are swept");
    }
    out
}

#[test]
fn random_pick_and_place_pairs_grasp_lift_carry_and_set_down_exactly() {
    let long = std::env::var("MKT_LONG_SWEEPS").is_ok_and(|v| v == "1");
    let cases = if long { 400 } else { 100 };
    let scenes: Vec<(String, PickPlaceScene)> = sets().into_iter().map(|(n, s)| (n, pick_place_scene(&s).unwrap())).collect();
    let mut rng = Pcg64::seed_from_u64(24);
    let mut failures = Vec::new();
    // Routed around the base, raised to the clearance, unrotated; shortest and longest path (s).
    let mut stats = (0, 0, 0, f64::INFINITY, 0.0f64);
    for i in 0..cases {
        let (name, s) = &scenes[i % scenes.len()];
        let robot = ROBOTS[(i / scenes.len()) % 2];
        let robot_name: &'static str = if robot.name == "ur5" { "ur5" } else { "ur5e" };
        let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let turn = rng.random_range(-2.4..2.4);
        let (r1, r2) = (rng.random_range(0.32..0.62), rng.random_range(0.32..0.62));
        let z1 = rng.random_range(0.0..0.06);
        let z2 = if i % 3 == 0 { z1 } else { rng.random_range(0.0..0.06) };
        let (y1, y2) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let pick = [r1 * theta.cos(), r1 * theta.sin(), z1];
        let place = [r2 * (theta + turn).cos(), r2 * (theta + turn).sin(), z2];
        let options = PathOptions { pick_yaw: y1, place_yaw: y2, ..opts(robot.name) };
        let case = format!("#{i} {name} {} {pick:.3?} → {place:.3?} yaw {y1:.2} → {y2:.2}", robot.name);
        match plan_pick_place(s, Method::Auto, pick, place, &options) {
            Ok(plan) => {
                let said = |what: &str| plan.path.warnings.iter().any(|w| w.message.contains(what));
                stats.0 += usize::from(said("around the base"));
                stats.1 += usize::from(said("raised smoothly"));
                stats.2 += usize::from(said("not rotated sideways"));
                stats.3 = stats.3.min(plan.path.duration());
                stats.4 = stats.4.max(plan.path.duration());
                let e = Expect { robot: robot_name, pick, place, yaw: [y1, y2], clearance: 0.02 };
                if let Err(e) = check(&plan.path, &e) {
                    failures.push(format!("{case}: {e}"));
                }
            }
            Err(e) => failures.push(format!("{case}: {e}")),
        }
    }
    println!(
        "{cases} pairs: {} routed around the base, {} raised to the clearance, {} unrotated; {:.1}–{:.1} s",
        stats.0, stats.1, stats.2, stats.3, stats.4
    );
    assert!(failures.is_empty(), "{} of {cases} cases fail:\n{}", failures.len(), failures.join("\n"));
}
