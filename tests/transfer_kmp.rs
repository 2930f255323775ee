//! The KMP baseline (src/transfer/kmp.rs, docs/kmp.md), on shipped letters and a 3D set:
//! - it passes through every via-point (tiny via covariance: 1e-4 of the size) and, with the
//!   targets on the source via-points, stays near the source GMR mean (its reference);
//! - it is equivariant under a similarity of the targets (rotation, scale, shift);
//! - the mean prediction matches the formula c̄ + k*(K + λΣ)⁻¹(μ − c̄) solved by LU;
//! - re-timing keeps its path and meets the via-points at the new times;
//! - degenerate and bad input: λ = 0, via-points very close in time, coincident targets give
//!   finite output; bad parameters are errors naming the field; an interactive transfer (no
//!   mixture) is refused with an error naming where kmp runs.

mod common;

use common::*;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::baselines::kmp::{desired_points, kmp_transfer, Desired, KmpParams};
use mkt_gmm::transfer::{InteractiveTransfer, Task, TransferError};

fn via_task(model: &Model, moved: f64, seed: u64) -> (Task, f64) {
    let path = reproduction(model, 200);
    let axis = model.dim() - 1;
    let mut idx = vec![0];
    idx.extend(interior_extrema(&path, axis).into_iter().filter(|&i| (8..192).contains(&i)).take(4));
    idx.push(199);
    idx.dedup();
    let src: Vec<Vec<f64>> = idx.iter().map(|&i| path[i].clone()).collect();
    let (ext, size) = extent(&path);
    let tar = if moved > 0.0 { perturb(&src, &ext, moved, &[], &mut rng(seed)) } else { src.clone() };
    (task(src, tar, "kmp"), size)
}

#[test]
fn kmp_meets_the_via_points_and_keeps_its_reference() {
    for (file, k) in [("data/letters/W.json", 4), ("data/letters/G.json", 5), ("data/pick-place/3D-pick-box.json", 3)] {
        let model = fit(file, k);
        for seed in 0..3 {
            let (t, size) = via_task(&model, 0.15, seed);
            let r = kmp_transfer(&model, &t, &KmpParams::default()).unwrap();
            assert!(r.metrics.via_error_max <= 1e-4 * size, "{file}: via error {:.2e} of the size", r.metrics.via_error_max / size);
            assert!(r.trajectory.iter().all(|v| v.is_finite()));
        }
        // Targets on the source via-points: the prediction stays near the source mean.
        let (mut t, size) = via_task(&model, 0.0, 0);
        t.target_via = t.source_via.clone();
        let r = kmp_transfer(&model, &t, &KmpParams::default()).unwrap();
        let worst = (0..r.trajectory.nrows()).map(|i| (r.trajectory.row(i) - r.source_trajectory.mean.row(i)).norm()).fold(0.0, f64::max);
        println!("{file}: KMP on the source via-points strays {:.2e} of the size from the source mean", worst / size);
        assert!(worst <= 2e-2 * size, "{file}: {worst} of {size}");
    }
}

#[test]
fn kmp_is_equivariant_under_a_similarity_of_the_targets() {
    let model = fit("data/letters/W.json", 4);
    let (t, size) = via_task(&model, 0.15, 3);
    let r = kmp_transfer(&model, &t, &KmpParams::default()).unwrap();
    let (c, s, k) = (0.6f64.cos(), 0.6f64.sin(), 2.5);
    let map = |p: &[f64]| vec![k * (c * p[0] - s * p[1]) + 4.0, k * (s * p[0] + c * p[1]) - 7.0];
    let mut moved = t.clone();
    moved.target_via = t.target_via.iter().map(|p| map(p)).collect();
    moved.source_via_times = Some(r.source_via_times.clone());
    let mut plain = t.clone();
    plain.source_via_times = Some(r.source_via_times.clone());
    let a = kmp_transfer(&model, &plain, &KmpParams::default()).unwrap();
    let b = kmp_transfer(&model, &moved, &KmpParams::default()).unwrap();
    for i in 0..a.trajectory.nrows() {
        let want = map(&[a.trajectory[(i, 0)], a.trajectory[(i, 1)]]);
        let e = ((b.trajectory[(i, 0)] - want[0]).powi(2) + (b.trajectory[(i, 1)] - want[1]).powi(2)).sqrt();
        assert!(e <= 1e-7 * k * size, "sample {i}: {e}");
    }
}

/// The prediction against k*(K + λΣ)⁻¹μ built here from the GMR and solved by LU.
#[test]
fn kmp_matches_the_textbook_formula() {
    let model = fit("data/letters/C.json", 3);
    let (t, _) = via_task(&model, 0.1, 1);
    let params = KmpParams { reference_points: 30, width: 0.1, lambda: 3.0 };
    let r = kmp_transfer(&model, &t, &params).unwrap();
    let gmr = mkt_gmm::gmr::Gmr::new(&model.gmm);
    let reference = mkt_gmm::gmr::linspace(model.time_range.0, model.time_range.1, 30);
    let points = desired_points(&reference, &r.source_via_times);
    assert_eq!(r.parameters.points, points.iter().map(|p| p.0).collect::<Vec<_>>());
    // The similarity, as kmp applies it: via the two-point fit's exact image of the reference.
    let src: Vec<[f64; 3]> = t.source_via.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let tar: Vec<[f64; 3]> = t.target_via.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let sim = mkt_gmm::transfer::baselines::least_squares_similarity(2, &src, &tar);
    let g = nalgebra::DMatrix::from_fn(2, 2, |i, j| sim.g[i][j]);
    let rep = gmr.predict(&reference);
    let mapped: Vec<Vec<f64>> = (0..30).map(|n| sim.apply(2, 0.0, &[rep.mean[(n, 0)], rep.mean[(n, 1)], 0.0])[..2].to_vec()).collect();
    let size = (sim.g[0][0].powi(2) + sim.g[1][0].powi(2)).sqrt() * mkt_gmm::transfer::metrics::bounding_diagonal(&rep.mean);
    let h = 0.1 * (model.time_range.1 - model.time_range.0);
    let kern = |a: f64, b: f64| (-(a - b) * (a - b) / (2.0 * h * h)).exp();
    let p = points.len();
    let mut big = nalgebra::DMatrix::zeros(2 * p, 2 * p);
    let mut mu = nalgebra::DVector::zeros(2 * p);
    let centre: Vec<f64> = (0..2).map(|a| mapped.iter().map(|m| m[a]).sum::<f64>() / 30.0).collect();
    for (a, &(s, kind)) in points.iter().enumerate() {
        for (b, &(q, _)) in points.iter().enumerate() {
            for i in 0..2 {
                big[(2 * a + i, 2 * b + i)] = kern(s, q);
            }
        }
        let (m, cov) = match kind {
            Desired::Via(j) => {
                (t.target_via[j].clone(), nalgebra::DMatrix::identity(2, 2) * mkt_gmm::transfer::baselines::kmp::VIA_VARIANCE)
            }
            Desired::Reference(n) => (mapped[n].clone(), &g * &rep.covariance[n] * g.transpose() / (size * size)),
        };
        for i in 0..2 {
            mu[2 * a + i] = m[i] - centre[i];
            for j in 0..2 {
                big[(2 * a + i, 2 * a + j)] += 3.0 * cov[(i, j)];
            }
            big[(2 * a + i, 2 * a + i)] += mkt_gmm::transfer::baselines::kmp::KERNEL_JITTER;
        }
    }
    let alpha = big.lu().solve(&mu).unwrap();
    for (i, &s) in r.times.iter().enumerate().step_by(7) {
        let mut x = [centre[0], centre[1]];
        for (a, &(q, _)) in points.iter().enumerate() {
            for d in 0..2 {
                x[d] += kern(s, q) * alpha[2 * a + d];
            }
        }
        for (d, xd) in x.iter().enumerate() {
            assert!((xd - r.trajectory[(i, d)]).abs() <= 1e-6 * size, "t = {s}: {xd} vs {}", r.trajectory[(i, d)]);
        }
    }
}

#[test]
fn re_timed_kmp_keeps_its_path_and_meets_the_via_points_at_the_new_times() {
    let model = fit("data/letters/W.json", 4);
    let (t, size) = via_task(&model, 0.1, 2);
    let base = kmp_transfer(&model, &t, &KmpParams::default()).unwrap();
    let slopes = [1.8, 0.6, 1.3, 0.7, 1.5, 1.0];
    let mut new = vec![base.via_times[0]];
    for j in 0..base.via_times.len() - 1 {
        new.push(new[j] + slopes[j] * (base.via_times[j + 1] - base.via_times[j]));
    }
    let mut timed = t.clone();
    timed.target_via_times = Some(new.clone());
    timed.samples = 2000;
    let r = kmp_transfer(&model, &timed, &KmpParams::default()).unwrap();
    assert_eq!(r.via_times, new);
    assert_eq!(r.metrics.via_error_max, base.metrics.via_error_max, "re-timing moves no via-point");
    // Every re-timed sample lies on the un-retimed path (a dense version of it).
    let mut dense_task = t.clone();
    dense_task.samples = 4000;
    let dense = kmp_transfer(&model, &dense_task, &KmpParams::default()).unwrap().trajectory;
    for i in 0..r.trajectory.nrows() {
        let near = (0..dense.nrows()).map(|j| (r.trajectory.row(i) - dense.row(j)).norm()).fold(f64::INFINITY, f64::min);
        assert!(near <= 1e-2 * size, "sample {i} is {near} off the path");
    }
    // The via-points at their new times: the nearest output sample to τ_j is near q_j.
    for (j, &tau) in new.iter().enumerate() {
        let i = r.times.partition_point(|&s| s < tau).min(r.times.len() - 1);
        let q = nalgebra::RowDVector::from_vec(t.target_via[j].clone());
        assert!((r.trajectory.row(i) - q).norm() <= 1e-2 * size, "via-point {j} at τ = {tau}");
    }
}

#[test]
fn degenerate_kmp_input_stays_finite_and_bad_parameters_are_named() {
    let model = fit("data/letters/W.json", 4);
    let (t, _) = via_task(&model, 0.1, 0);
    // λ = 0: the kernel jitter alone regularises.
    let r = kmp_transfer(&model, &t, &KmpParams { lambda: 0.0, ..KmpParams::default() }).unwrap();
    assert!(r.trajectory.iter().all(|v| v.is_finite()));
    // Two via-points 1e-9 apart in time at different places, and coincident targets.
    let (t0, t1) = model.time_range;
    let mid = 0.5 * (t0 + t1);
    let close = Task::from_json(
        &serde_json::json!({"method": "kmp", "source_via_times": [t0, mid, mid + 1e-9, t1],
            "source_via": [[0, 0], [1, 1], [1, 1], [2, 2]], "target_via": [[0, 0], [1, 1], [3, 3], [3, 3]]})
        .to_string(),
    )
    .unwrap();
    match kmp_transfer(&model, &close, &KmpParams::default()) {
        Ok(r) => assert!(r.trajectory.iter().all(|v| v.is_finite())),
        Err(e) => assert!(matches!(e, TransferError::InvalidTarget(_)) && e.to_string().contains("kmp lambda"), "{e}"),
    }
    for (params, field) in [
        (KmpParams { reference_points: 1, ..KmpParams::default() }, "kmp reference_points"),
        (KmpParams { width: 0.0, ..KmpParams::default() }, "kmp width"),
        (KmpParams { width: f64::NAN, ..KmpParams::default() }, "kmp width"),
        (KmpParams { lambda: -1.0, ..KmpParams::default() }, "kmp lambda"),
    ] {
        let e = kmp_transfer(&model, &t, &params).unwrap_err();
        assert!(matches!(e, TransferError::InvalidField { field: f, .. } if f == field), "{e}");
    }
    // No mixture: an interactive transfer is refused, naming where kmp runs.
    let e = InteractiveTransfer::new(&model, &t).unwrap_err();
    assert!(matches!(e, TransferError::NoMixture { method: "kmp" }) && e.to_string().contains("mkt compare"), "{e}");
    let e = mkt_gmm::transfer::transfer(&model, &t).unwrap_err();
    assert!(matches!(e, TransferError::NoMixture { .. }), "{e}");
}

/// `planPickPlace(…, "kmp")`: the pick-and-place pipeline runs KMP from the scene's model and
/// plans a joint path through pick and place (finite, its TCP within 1 mm of both).
#[test]
fn kmp_plans_a_pick_and_place() {
    use mkt_gmm::kinematics::pick_place::{pick_place_scene, plan_pick_place};
    let rel = "data/pick-place/3D-pick-box.json";
    let demos = mkt_gmm::import::import_bytes(rel, &std::fs::read(root().join(rel)).unwrap()).unwrap();
    let scene = pick_place_scene(&demos).unwrap();
    let (pick, place) = (scene.picks[0], scene.places[0]);
    let plan = plan_pick_place(&scene, mkt_gmm::transfer::Method::Kmp, pick, place, &Default::default()).expect("kmp plans");
    let miss = |target: &[f64; 3]| {
        plan.path.tcp_position.iter().map(|x| (0..3).map(|k| (x[k] - target[k]).powi(2)).sum::<f64>().sqrt()).fold(f64::INFINITY, f64::min)
    };
    assert!(plan.path.q.iter().flatten().all(|v| v.is_finite()));
    assert!(miss(&pick) <= 1e-3 && miss(&place) <= 1e-3, "pick {:.2e} m, place {:.2e} m", miss(&pick), miss(&place));
}
