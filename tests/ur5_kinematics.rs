//! UR5 / UR5e forward and inverse kinematics against the public test vectors of UR5.md §12
//! (`shared/data/ur5_fk_examples.json`, copied to `tests/fixtures/`), FK/IK round trips as
//! property tests over random joint vectors, singular poses, and the Jacobian determinant.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use mkt_gmm::kinematics::singularity::jacobian_determinant;
use mkt_gmm::kinematics::{fk, ik, ik_branch, proximity, Pose, Robot, SingularityKind, SingularityThresholds, HOME};
use proptest::prelude::*;

/// The test vectors: the shared copy when `../shared` is beside the repository (so a change
/// there is noticed), else the committed fixture.
fn vectors() -> serde_json::Value {
    let manifest = env!("CARGO_MANIFEST_DIR");
    let fixture = std::fs::read_to_string(format!("{manifest}/tests/fixtures/ur5_fk_examples.json")).expect("committed fixture");
    match std::fs::read_to_string(format!("{manifest}/../shared/data/ur5_fk_examples.json")) {
        Ok(shared) => {
            let (a, b): (serde_json::Value, serde_json::Value) =
                (serde_json::from_str(&shared).unwrap(), serde_json::from_str(&fixture).unwrap());
            assert_eq!(a, b, "tests/fixtures/ur5_fk_examples.json differs from ../shared/data/ur5_fk_examples.json; copy it again");
            a
        }
        Err(_) => {
            println!("note: ../shared/data/ur5_fk_examples.json not found; using the committed fixture");
            serde_json::from_str(&fixture).unwrap()
        }
    }
}

fn arr<const N: usize>(v: &serde_json::Value) -> [f64; N] {
    let list: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    list.try_into().unwrap()
}

fn pose_of(t: &serde_json::Value) -> Pose {
    let rows: Vec<[f64; 4]> = t.as_array().unwrap().iter().map(arr::<4>).collect();
    let flat = [
        rows[0][0], rows[0][1], rows[0][2], rows[0][3], rows[1][0], rows[1][1], rows[1][2], rows[1][3], rows[2][0], rows[2][1], rows[2][2],
        rows[2][3],
    ];
    Pose::from_row_major_3x4(&flat).unwrap()
}

fn robot(name: &str) -> Robot {
    Robot::by_name(name).unwrap()
}

/// Equal modulo 2π, joint by joint.
fn same_angles(a: &[f64; 6], b: &[f64; 6], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y) / TAU;
        (d - d.round()).abs() * TAU < tol
    })
}

#[test]
fn robot_tables_match_the_vectors_file() {
    let v = vectors();
    for (name, dh) in v["robots"].as_object().unwrap() {
        let r = robot(name).dh;
        for (key, value) in [("d1", r.d1), ("a2", r.a2), ("a3", r.a3), ("d4", r.d4), ("d5", r.d5), ("d6", r.d6)] {
            assert_eq!(dh[key].as_f64().unwrap(), value, "{name}.{key}");
        }
    }
}

#[test]
fn fk_matches_every_public_vector_to_1e_9() {
    let v = vectors();
    let tol = v["suggested_tolerance"]["T_abs"].as_f64().unwrap();
    assert_eq!(tol, 1e-9);
    let list = v["vectors"].as_array().unwrap();
    assert_eq!(list.len(), 10);
    for vec in list {
        let r = robot(vec["robot"].as_str().unwrap());
        let t = fk(&r.dh, &arr::<6>(&vec["q"]));
        let rows = t.to_rows();
        let expected: Vec<[f64; 4]> = vec["T"].as_array().unwrap().iter().map(arr::<4>).collect();
        for i in 0..4 {
            for j in 0..4 {
                assert!((rows[i][j] - expected[i][j]).abs() <= tol, "{} T[{i}][{j}]: {} vs {}", vec["id"], rows[i][j], expected[i][j]);
            }
        }
    }
}

#[test]
fn ik_gives_the_listed_count_and_branch_and_every_solution_round_trips() {
    let v = vectors();
    for vec in v["vectors"].as_array().unwrap() {
        let r = robot(vec["robot"].as_str().unwrap());
        let q = arr::<6>(&vec["q"]);
        let target = pose_of(&vec["T"]);
        let sols = ik(&r.dh, &target, q[5]);
        for s in sols.iter() {
            let err = fk(&r.dh, &s.q).max_abs_diff(&target);
            assert!(err < 1e-9, "{} branch {}: FK round trip off by {err:e}", vec["id"], s.branch);
        }
        match vec.get("ik_solution_count") {
            Some(count) => {
                assert_eq!(sols.len() as u64, count.as_u64().unwrap(), "{}", vec["id"]);
                let branch = vec["branch"].as_u64().unwrap() as u8;
                let found = sols.branch(branch).unwrap_or_else(|e| panic!("{}: branch {branch} missing ({e:?})", vec["id"]));
                assert!(same_angles(&found, &q, 1e-9), "{}: branch {branch} gives {found:?}, expected {q:?}", vec["id"]);
            }
            None => {
                // Singular vectors (UR5.md §12): at least one solution reproduces T with the vector's own q6.
                assert!(!sols.is_empty(), "{}: no solution at a singular pose", vec["id"]);
            }
        }
    }
}

/// `ik_branch(b)` is bit for bit branch b of the full solve (solution or failure), for every
/// branch, at `q6_if_singular` values that matter only at wrist-singular poses.
fn assert_single_branch_is_the_full_solve(dh: &mkt_gmm::kinematics::DhParams, target: &Pose, what: &str) {
    for q6 in [0.0, 1.25, -2.5] {
        let all = ik(dh, target, q6);
        for b in 0..8u8 {
            let one = ik_branch(dh, target, b, q6);
            let same = match (one, all.branch(b)) {
                (Ok(a), Ok(c)) => a.iter().zip(&c).all(|(x, y)| x.to_bits() == y.to_bits()),
                (a, c) => a == c,
            };
            assert!(same, "{what}, branch {b}, q6 {q6}: ik_branch {one:?} but ik {:?}", all.branch(b));
        }
    }
}

#[test]
fn the_single_branch_solve_equals_the_full_solve_on_the_public_vectors() {
    let v = vectors();
    for vec in v["vectors"].as_array().unwrap() {
        let r = robot(vec["robot"].as_str().unwrap());
        assert_single_branch_is_the_full_solve(&r.dh, &pose_of(&vec["T"]), vec["id"].as_str().unwrap());
    }
    // Out of reach and inside the shoulder cylinder.
    for target in [Pose::from_translation(2.0, 0.0, 0.3), Pose::from_translation(0.0, 0.0, 0.5)] {
        assert_single_branch_is_the_full_solve(&Robot::UR5.dh, &target, "unreachable pose");
    }
}

#[test]
fn singularity_kinds_of_the_public_vectors() {
    let v = vectors();
    for vec in v["vectors"].as_array().unwrap() {
        let r = robot(vec["robot"].as_str().unwrap());
        let p = proximity(&r.dh, &arr::<6>(&vec["q"]));
        let s = &vec["singularity"];
        assert!((p.sin_q3 - s["sin_q3"].as_f64().unwrap()).abs() < 1e-12, "{}", vec["id"]);
        assert!((p.sin_q5 - s["sin_q5"].as_f64().unwrap()).abs() < 1e-12, "{}", vec["id"]);
        assert!((p.shoulder_r - s["shoulder_r_m"].as_f64().unwrap()).abs() < 1e-12, "{}", vec["id"]);
        let kinds: Vec<_> = p.kinds(&SingularityThresholds::EXACT).collect();
        match vec["kind"].as_str().unwrap() {
            "zero_singular" => assert_eq!(kinds, [SingularityKind::Elbow, SingularityKind::Wrist]),
            "upright_singular" => assert_eq!(kinds, [SingularityKind::Shoulder, SingularityKind::Elbow, SingularityKind::Wrist]),
            _ => assert!(kinds.is_empty(), "{}: {kinds:?}", vec["id"]),
        }
    }
}

#[test]
fn at_an_exact_wrist_singularity_any_free_q6_gives_exact_solutions() {
    // UR5.md §13: with q5 = 0, any q6 passed in gives 8 exact solutions; q4 absorbs the rest.
    for r in [Robot::UR5, Robot::UR5E] {
        let q = [0.4, -1.2, 1.3, -0.7, 0.0, 0.9];
        let target = fk(&r.dh, &q);
        for free in [-2.0, 0.0, 0.9, 3.0] {
            let sols = ik(&r.dh, &target, free);
            assert_eq!(sols.len(), 8, "{} q6 = {free}", r.name);
            for s in sols.iter() {
                assert!(fk(&r.dh, &s.q).max_abs_diff(&target) < 1e-9, "{} q6 = {free}, branch {}", r.name, s.branch);
                if s.q[4].sin().abs() < 1e-12 {
                    assert!(same_angles(&[s.q[5]; 6], &[free; 6], 1e-12), "the free q6 is used");
                }
            }
        }
    }
}

#[test]
fn the_upright_shoulder_singular_pose_is_solved_thanks_to_the_epsilon() {
    for r in [Robot::UR5, Robot::UR5E] {
        let q = [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0];
        let target = fk(&r.dh, &q);
        let sols = ik(&r.dh, &target, 0.0);
        assert!(!sols.is_empty());
        assert!(sols.iter().any(|s| same_angles(&s.q, &q, 1e-6)));
    }
}

/// Numerical geometric Jacobian at the flange by central differences of FK.
fn numeric_jacobian_det(r: &Robot, q: &[f64; 6]) -> f64 {
    let h = 1e-6;
    let mut j = nalgebra::Matrix6::<f64>::zeros();
    for i in 0..6 {
        let (mut a, mut b) = (*q, *q);
        a[i] += h;
        b[i] -= h;
        let (ta, tb, t0) = (fk(&r.dh, &a), fk(&r.dh, &b), fk(&r.dh, q));
        let v = (ta.translation - tb.translation) / (2.0 * h);
        let w = (ta.rotation - tb.rotation) / (2.0 * h) * t0.rotation.transpose();
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&nalgebra::Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]));
    }
    j.determinant()
}

#[test]
fn jacobian_determinant_formula_matches_the_numerical_jacobian() {
    for r in [Robot::UR5, Robot::UR5E] {
        for q in [HOME, [0.3, -1.0, 1.9, -0.4, 1.1, 0.2], [-2.0, 0.5, -1.2, 2.2, -0.6, 1.5]] {
            let (formula, numeric) = (jacobian_determinant(&r.dh, &q), numeric_jacobian_det(&r, &q));
            assert!((formula / numeric - 1.0).abs() < 1e-5, "{}: {formula} vs {numeric}", r.name);
        }
    }
}

fn joint_vector() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(-TAU..TAU)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]

    #[test]
    fn ik_of_fk_contains_q_and_every_solution_round_trips(q in joint_vector(), which in 0usize..2) {
        let r = [Robot::UR5, Robot::UR5E][which];
        let target = fk(&r.dh, &q);
        let sols = ik(&r.dh, &target, q[5]);
        prop_assert!(matches!(sols.len(), 2 | 4 | 6 | 8), "{} solutions", sols.len());
        for s in sols.iter() {
            let err = fk(&r.dh, &s.q).max_abs_diff(&target);
            prop_assert!(err < 1e-9, "branch {} off by {err:e}", s.branch);
            prop_assert!(s.q.iter().all(|a| *a > -PI && *a <= PI));
        }
        let p = proximity(&r.dh, &q);
        if p.sin_q3.abs() > 1e-4 && p.sin_q5.abs() > 1e-4 && p.shoulder_margin > 1e-6 {
            prop_assert!(sols.iter().any(|s| same_angles(&s.q, &q, 1e-7)), "the generating q is among the solutions");
        }
    }

    #[test]
    fn the_single_branch_solve_equals_the_full_solve(q in joint_vector(), which in 0usize..2, wrist_singular in 0usize..4) {
        let r = [Robot::UR5, Robot::UR5E][which];
        let mut q = q;
        if wrist_singular == 0 {
            q[4] = 0.0; // an exact wrist singularity: q6 comes from the caller
        }
        assert_single_branch_is_the_full_solve(&r.dh, &fk(&r.dh, &q), &format!("{q:?}"));
    }

    #[test]
    fn arbitrary_poses_never_give_nan(x in -1.5..1.5f64, y in -1.5..1.5f64, z in -1.5..1.5f64, rv in prop::array::uniform3(-3.2..3.2f64)) {
        let target = Pose::from_ur_pose(&[x, y, z, rv[0], rv[1], rv[2]]);
        for r in [Robot::UR5, Robot::UR5E] {
            for s in ik(&r.dh, &target, 0.0).iter() {
                prop_assert!(s.q.iter().all(|a| a.is_finite()));
                prop_assert!(fk(&r.dh, &s.q).max_abs_diff(&target) < 1e-8);
            }
        }
    }
}
