//! Issue 12, defaults that work: every pick × place pair the app offers (3 × 3), on both
//! shipped 3D demonstration sets (`data/pick-place/3D-pick-box.json`, `3D-cube-pick.json`,
//! GPL, see data/README) and both robots, through the core pipeline (the one the app composes in www/pickplace.js)
//! ([`plan_pick_place`]: demos moved into the workspace, K = 6, transfer with the default
//! method `auto` with exact via-points, plan). Each plan is within the joint limits (checked by
//! the planner and again here), every link clear of the table, at most 30 s long at the default
//! speed, passes the pick and the place within 0.5 mm, and keeps its carried arc in the
//! workspace when the pick and the place are in it (flagged `out_of_workspace` otherwise).

mod common;

use mkt_gmm::import::import_bytes;
use mkt_gmm::kinematics::pick_place::{pick_place_scene, plan_pick_place, plan_pick_place_partial};
use mkt_gmm::kinematics::workspace::{WORKSPACE_HEIGHT, WORKSPACE_RADIUS};
use mkt_gmm::kinematics::{PathOptions, Phase, DEFAULT_LINK_MARGIN, ROBOTS};
use mkt_gmm::transfer::Method;

#[test]
fn all_36_default_cases_plan_within_limits_in_30_s_through_pick_and_place() {
    // The default transfer of the app and the CLI: method `auto`, exact via-points. Before it
    // (method `mkt`), 3D-cube-pick P2→L2 took 43.3 s on the UR5 and 42.5 s on the UR5e, its
    // carried arc reaching 0.72 m from the base axis although the pick (0.44 m) and the place
    // (0.28 m) are inside the 0.70 m workspace.
    let method = Method::default();
    assert_eq!(method, Method::Auto);
    let inside = |p: &[f64; 3]| {
        (WORKSPACE_RADIUS[0]..=WORKSPACE_RADIUS[1]).contains(&p[0].hypot(p[1]))
            && (WORKSPACE_HEIGHT[0]..=WORKSPACE_HEIGHT[1]).contains(&p[2])
    };
    let mut failures = Vec::new();
    for set in ["3D-pick-box", "3D-cube-pick"] {
        let rel = format!("data/pick-place/{set}.json");
        let bytes = std::fs::read(common::root().join(&rel)).unwrap();
        let demos = import_bytes(&rel, &bytes).unwrap();
        let scene = pick_place_scene(&demos).unwrap();
        for robot in ROBOTS {
            let options = PathOptions { robot: robot.name.into(), ..PathOptions::default() };
            for (i, pick) in scene.picks.iter().enumerate() {
                for (j, place) in scene.places.iter().enumerate() {
                    let case = format!("{set} {} P{}→L{}", robot.name, i + 1, j + 1);
                    let plan = match plan_pick_place(&scene, method, *pick, *place, &options) {
                        Ok(p) => p,
                        Err(e) => {
                            failures.push(format!("{case}: {}", e.to_string().chars().take(300).collect::<String>()));
                            continue;
                        }
                    };
                    let p = &plan.path;
                    common::assert_links_clear(p, DEFAULT_LINK_MARGIN);
                    for q in &p.q {
                        for (k, v) in q.iter().enumerate() {
                            assert!(*v >= p.robot.limits.lower[k] && *v <= p.robot.limits.upper[k], "{case}: joint {k}");
                        }
                    }
                    let miss = |target: &[f64; 3]| {
                        p.tcp_position
                            .iter()
                            .map(|x| (0..3).map(|k| (x[k] - target[k]).powi(2)).sum::<f64>().sqrt())
                            .fold(f64::INFINITY, f64::min)
                    };
                    let grasp = p.phase.iter().position(|&ph| ph == Phase::Grasp);
                    if p.duration() > 30.0 || miss(pick) > 5e-4 || miss(place) > 5e-4 || grasp.is_none() {
                        failures.push(format!(
                            "{case}: {:.1} s (time scale {:.2}), pick missed by {:.2} mm, place by {:.2} mm",
                            p.duration(),
                            p.time_scale,
                            miss(pick) * 1e3,
                            miss(place) * 1e3
                        ));
                    }
                    // Issue 12 item 3: the carried arc stays in the workspace whenever the pick
                    // and the place are in it; where it leaves (the offered P3 picks lie 0.706 m
                    // and 0.772 m from the base axis, beyond the 0.70 m edge), it is flagged.
                    let warned = p.warnings.iter().any(|w| w.message.starts_with("out_of_workspace"));
                    if inside(pick) && inside(place) {
                        if let Some(o) = &plan.out_of_workspace {
                            failures.push(format!("{case}: pick and place in the workspace, the arc leaves it: {}", o.message));
                        }
                    } else if plan.out_of_workspace.is_none() || !warned {
                        failures.push(format!("{case}: pick or place outside the workspace, not flagged out_of_workspace"));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} of 36 cases fail:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn similarity_no_longer_blows_the_pick_box_arc_up_and_affine_is_flagged() {
    // Reported: in 3D, `mkt-similarity` and `affine` sent the path to x = −2.2 m while
    // showing a via error of 5e-16. The 3D-pick-box demo picks and places 36 mm apart
    // horizontally; a target pair 0.30 m apart scaled the whole arc by ≈ 8.
    let rel = "data/pick-place/3D-pick-box.json";
    let demos = import_bytes(rel, &std::fs::read(common::root().join(rel)).unwrap()).unwrap();
    let scene = pick_place_scene(&demos).unwrap();
    let (pick, place) = (scene.picks[1], scene.places[1]);
    let radius = |m| {
        let t = mkt_gmm::transfer::transfer(
            &scene.model,
            &mkt_gmm::transfer::Task::from_json(
                &serde_json::json!({"samples": 200, "method": m, "source_via": [scene.start, scene.end],
                    "source_via_times": [scene.model.time_range.0, scene.model.time_range.1], "target_via": [pick, place]})
                .to_string(),
            )
            .unwrap(),
        )
        .unwrap();
        t.target_trajectory.mean.row_iter().map(|r| r[0].hypot(r[1])).fold(0.0f64, f64::max)
    };
    let similarity = radius("mkt-similarity");
    assert!(similarity <= WORKSPACE_RADIUS[1], "mkt-similarity reaches {similarity} m");
    let plan = plan_pick_place(&scene, Method::MktSimilarity, pick, place, &PathOptions::default()).unwrap();
    assert!(plan.out_of_workspace.is_none());
    // The affine baseline (one least-squares similarity for the whole motion) still leaves the
    // workspace: it is flagged, whether or not the robot can follow it.
    assert!(radius("affine") > WORKSPACE_RADIUS[1]);
    match plan_pick_place(&scene, Method::Affine, pick, place, &PathOptions::default()) {
        Ok(p) => assert!(p.out_of_workspace.is_some() && p.path.warnings.iter().any(|w| w.message.starts_with("out_of_workspace"))),
        Err(e) => assert!(e.to_string().contains("cannot be reached"), "{e}"),
    }
}

#[cfg(not(target_arch = "wasm32"))] // runs the native `mkt` binary (tempfile is a native dev-dependency)
#[test]
fn the_cli_warns_out_of_workspace_for_a_path_beyond_the_workspace() {
    // A reachable carried arc 0.72 m from the base axis (beyond the 0.70 m workspace edge).
    let dir = tempfile::tempdir().unwrap();
    let n = 100;
    let t: Vec<f64> = (0..n).map(|i| 4.0 * i as f64 / (n - 1) as f64).collect();
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            [0.72, -0.1 + 0.2 * s, 0.1 + 0.1 * (std::f64::consts::PI * s).sin()]
        })
        .collect();
    let traj = dir.path().join("far.json");
    std::fs::write(&traj, serde_json::json!({"t": t, "x": x}).to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mkt"))
        .args(["ur5", "path", "--trajectory", traj.to_str().unwrap(), "--task", "pick-place", "--task-pose", "as-is"])
        .args(["--out", dir.path().join("far.script").to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("warning: out_of_workspace: 100 of 100 points"), "{err}");
}

#[test]
fn the_partial_pipeline_equals_the_whole_one_where_feasible_and_reports_an_unreachable_place() {
    // `plan_pick_place_partial` is what the app plans with (WASM `planPickPlacePartial`).
    let rel = "data/pick-place/3D-cube-pick.json";
    let demos = import_bytes(rel, &std::fs::read(common::root().join(rel)).unwrap()).unwrap();
    let scene = pick_place_scene(&demos).unwrap();
    let options = PathOptions::default();
    let (pick, place) = (scene.picks[1], scene.places[1]);
    let whole = plan_pick_place(&scene, Method::Auto, pick, place, &options).unwrap();
    let partial = plan_pick_place_partial(&scene, Method::Auto, pick, place, &options).unwrap();
    assert!(partial.partial.intervals.is_empty() && partial.partial.feasible.iter().all(|&f| f));
    assert_eq!(partial.partial.path.q, whole.path.q);
    // A place 2.5 m out: the whole pipeline refuses, the partial one returns the feasible
    // samples and the infeasible intervals.
    let far = [2.5, 0.0, 0.1];
    assert!(plan_pick_place(&scene, Method::Auto, pick, far, &options).is_err());
    let p = plan_pick_place_partial(&scene, Method::Auto, pick, far, &options).unwrap();
    assert!(!p.partial.intervals.is_empty());
    assert!(p.partial.feasible.iter().any(|&f| f) && p.partial.feasible.iter().any(|&f| !f));
    assert!(p.out_of_workspace.is_some());
    assert!(p.partial.path.q.iter().flatten().all(|v| v.is_finite()));
}

/// A `duration` shorter than the joints allow slows only the transfer move it times: the
/// approach and retreat moves keep their own speed, so asking for less time gives about the
/// fastest path, within 10 % of the default speed's (the slowed move keeps its ramps'
/// proportions and a 2 % margin per step); a uniform slow-down of every move made 0.5 s take
/// 145 s here, against 18 s at the default speed.
#[test]
fn a_too_short_duration_slows_only_the_move_it_times() {
    let demos = import_bytes(
        "3D-pick-box.json",
        &std::fs::read(format!("{}/data/pick-place/3D-pick-box.json", env!("CARGO_MANIFEST_DIR"))).unwrap(),
    )
    .unwrap();
    let scene = pick_place_scene(&demos).unwrap();
    let (pick, place) = (scene.picks[1], scene.places[1]);
    let plan = |options: PathOptions| plan_pick_place(&scene, Method::Auto, pick, place, &options).unwrap().path;
    let default = plan(PathOptions::default());
    let duration_of =
        |path: &mkt_gmm::kinematics::JointPath, phase: Phase| path.phase.iter().filter(|&&p| p == phase).count() as f64 * path.dt;
    for asked in [0.5, 2.0] {
        let short = plan(PathOptions { duration: Some(asked), ..PathOptions::default() });
        assert!(
            short.duration() <= 1.1 * default.duration(),
            "duration {asked}: {} s, against {} s at the default speed",
            short.duration(),
            default.duration()
        );
        for phase in [Phase::Approach, Phase::Retreat] {
            let (a, b) = (duration_of(&short, phase), duration_of(&default, phase));
            assert!((a - b).abs() <= 2.0 * short.dt, "duration {asked}: the {phase:?} moves take {a} s, {b} s at the default speed");
        }
        assert!(short.time_scale > 1.0, "duration {asked}: the transfer move was not slowed");
    }
    // A path over the sample limit names what made it long, with its whole length.
    let e =
        plan_pick_place(&scene, Method::Auto, pick, place, &PathOptions { dwell: 1e6, ..PathOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("invalid parameter `dwell`: the path would last 2000") && e.ends_with("give a shorter `dwell`"), "{e}");
}

/// The scene of a shipped 3D set (the app's and `pickPlaceScene`'s).
fn scene_of(set: &str) -> mkt_gmm::kinematics::pick_place::PickPlaceScene {
    let rel = format!("data/pick-place/{set}.json");
    let bytes = std::fs::read(common::root().join(&rel)).unwrap();
    pick_place_scene(&import_bytes(&rel, &bytes).unwrap()).unwrap()
}

#[test]
fn the_promp_baseline_plans_a_pick_and_place_from_the_scene_demos_through_both_points() {
    // Before, `promp` failed here with "learns from the demonstrations, which a model JSON does
    // not hold; give the demos (`mkt transfer --demos` …)": the scene holds them. (On
    // 3D-pick-box, P2 and P3 with L2 and L3 swing out of reach: that set's lift is almost
    // vertical, so the baseline's least-squares similarity scales its (x, y) by about 7.5 — as
    // the `affine` baseline does; the planner says so.)
    let scene = scene_of("3D-cube-pick");
    for (pick, place) in scene.picks.iter().zip(&scene.places) {
        let plan = match plan_pick_place(&scene, Method::Promp, *pick, *place, &PathOptions::default()) {
            Ok(plan) => plan,
            Err(e) => panic!("{pick:?} → {place:?}: {}", e.to_string().chars().take(300).collect::<String>()),
        };
        assert_eq!(plan.transfer.method(), Method::Promp);
        // ProMP conditions on the via-points exactly (its default observation noise is 0).
        let mean = plan.transfer.target_mean();
        let last = mean.nrows() - 1;
        for d in 0..3 {
            assert!((mean[(0, d)] - pick[d]).abs() <= 1e-6 && (mean[(last, d)] - place[d]).abs() <= 1e-6, "{pick:?} → {place:?}");
        }
        assert!(plan.path.q.iter().flatten().all(|q| q.is_finite()));
    }
}

#[test]
fn a_pick_below_the_table_and_options_the_scene_sets_are_refused_by_name() {
    let scene = scene_of("3D-cube-pick");
    let (pick, place) = (scene.picks[1], scene.places[1]);
    let below = [pick[0], pick[1], -0.3];
    let e = plan_pick_place(&scene, Method::Auto, below, place, &PathOptions::default()).unwrap_err().to_string();
    assert!(e.starts_with("invalid parameter `pick`: is 0.300 m below the table") && !e.contains("taskPose"), "{e}");
    let e = plan_pick_place_partial(&scene, Method::Auto, pick, [place[0], place[1], f64::NAN], &PathOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("invalid parameter `place`: is [") && e.contains("finite"), "{e}");
    // On the table (z = 0) is allowed: before, the carry floor 5 mm under the pick and place
    // went below the table and the plan was refused as "`taskPose`: … below the mounting plane".
    for (p, q) in [([pick[0], pick[1], 0.0], [place[0], place[1], 0.0]), ([pick[0], pick[1], 0.002], place)] {
        if let Err(e) = plan_pick_place(&scene, Method::Auto, p, q, &PathOptions::default()) {
            panic!("{p:?} → {q:?}: {}", e.to_string().chars().take(300).collect::<String>());
        }
    }
    let given = PathOptions { pick: Some([0.4, 0.0, 0.1]), ..PathOptions::default() };
    let e = plan_pick_place(&scene, Method::Auto, pick, place, &given).unwrap_err().to_string();
    assert!(e.starts_with("invalid parameter `pick`: a pick and place of the scene sets the pick"), "{e}");
}

#[test]
fn export_options_its_urscript_would_refuse_are_refused_when_the_path_is_planned() {
    // Before, `gripper: "digital-out:9"` planned a path and failed only at its export.
    let scene = scene_of("3D-cube-pick");
    let (pick, place) = (scene.picks[0], scene.places[0]);
    for (options, name) in [
        (PathOptions { gripper: Some("digital-out:9".into()), ..PathOptions::default() }, "`gripper`"),
        (PathOptions { servo_gain: 5000.0, ..PathOptions::default() }, "`servoGain`"),
        (PathOptions { waypoints: Some(10), tolerance: Some(1.0), ..PathOptions::default() }, "`waypoints`"),
        (PathOptions { tolerance: Some(1000.0), ..PathOptions::default() }, "`tolerance`"),
        // The export checks the program name even for a body-only program.
        (PathOptions { body_only: true, program_name: "end".into(), ..PathOptions::default() }, "`programName`"),
        (PathOptions { spacing: 0.0, ..PathOptions::default() }, "`spacing`"),
        (PathOptions { ros_rate: -5.0, ..PathOptions::default() }, "`rosRate`"),
        (PathOptions { ros_start: -1.0, ..PathOptions::default() }, "`rosStart`"),
    ] {
        for e in [
            plan_pick_place(&scene, Method::Auto, pick, place, &options).map(drop).unwrap_err(),
            plan_pick_place_partial(&scene, Method::Auto, pick, place, &options).map(drop).unwrap_err(),
        ] {
            assert!(e.to_string().starts_with(&format!("invalid parameter {name}")), "{e}");
        }
    }
}
