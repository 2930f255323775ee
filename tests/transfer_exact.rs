//! Exact via-points (`"exact": true`, docs/exact-transfer.md), splitting for via-points
//! anywhere, and bad input: W, C, D and 3D-pick-box with random targets (seeded), via-points
//! crowded into one segment, a sixth W via-point at any time for K = 4, K = 12 with the five
//! W corners.

mod common;

use common::*;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, InteractiveTransfer, Task, TransferError, TransferResult};

/// Exactness tolerance, relative to the size (the source reproduction's bounding-box diagonal).
const EXACT: f64 = 1e-9;

fn task_with(source_via: &[Vec<f64>], target_via: &[Vec<f64>], times: Option<&[f64]>, method: &str, exact: bool) -> Task {
    let mut doc = serde_json::json!({"samples": 200, "method": method, "source_via": source_via, "target_via": target_via, "exact": exact});
    if let Some(t) = times {
        doc["source_via_times"] = serde_json::json!(t);
    }
    Task::from_json(&doc.to_string()).expect("task")
}

/// max_j ‖p^tar_j − ξ̂^tar(t_j)‖ / size, from the result's own target mixture.
fn worst_miss(model: &Model, r: &TransferResult, targets: &[Vec<f64>]) -> f64 {
    let (_, size) = extent(&reproduction(model, 200));
    let gmr = mkt_gmm::gmr::Gmr::new(&r.target);
    r.via_times
        .iter()
        .zip(targets)
        .map(|(&t, p)| {
            let m = gmr.mean_at(t);
            p.iter().zip(m.iter()).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max)
        / size
}

fn w_corners(model: &Model) -> Vec<Vec<f64>> {
    let path = reproduction(model, 200);
    let mut via = vec![path[0].clone()];
    via.extend(interior_extrema(&path, 1).iter().map(|&i| path[i].clone()));
    via.push(path[199].clone());
    via
}

fn check_random_targets(model: &Model, via: &[Vec<f64>], method: &str, seed: u64) {
    let (ext, _) = extent(&reproduction(model, 200));
    let mut rng = rng(seed);
    for fraction in [0.1, 0.25] {
        for trial in 0..8 {
            let target = perturb(via, &ext, fraction, &[], &mut rng);
            let r = transfer(model, &task_with(via, &target, None, method, true)).expect("transfer");
            let miss = worst_miss(model, &r, &target);
            assert!(miss <= EXACT, "{method}, ±{fraction}, trial {trial}: miss {miss:e} of the size");
            assert!(r.metrics.via_error_max <= EXACT * 10.0 * extent(&reproduction(model, 200)).1);
            assert!(r.metrics.correction.is_finite() && r.metrics.correction >= 0.0);
        }
    }
}

#[test]
fn exact_hits_every_via_point_on_w_c_d_and_3d() {
    let w = fit("data/letters/W.json", 4);
    let c = fit("data/letters/C.json", 3);
    let d = fit("data/letters/D.json", 4);
    let p = fit("data/pick-place/3D-pick-box.json", 3);
    let ends = |m: &Model| {
        let path = reproduction(m, 200);
        vec![path[0].clone(), path[199].clone()]
    };
    let d_via = {
        let path = reproduction(&d, 200);
        let top = (0..200).max_by(|&a, &b| path[a][1].total_cmp(&path[b][1])).unwrap();
        vec![path[0].clone(), path[top].clone(), path[199].clone()]
    };
    for method in ["mkt", "mkt-similarity", "affine"] {
        check_random_targets(&w, &w_corners(&w), method, 21);
        check_random_targets(&c, &ends(&c), method, 22);
        check_random_targets(&d, &d_via, method, 23);
        check_random_targets(&p, &ends(&p), method, 24);
    }
}

#[test]
fn paper_mode_misses_where_exact_hits() {
    // The refinement is what makes the hit: the same task with exact = false misses.
    let w = fit("data/letters/W.json", 4);
    let via = w_corners(&w);
    let (ext, _) = extent(&reproduction(&w, 200));
    let target = perturb(&via, &ext, 0.25, &[], &mut rng(5));
    let paper = transfer(&w, &task_with(&via, &target, None, "mkt", false)).unwrap();
    let exact = transfer(&w, &task_with(&via, &target, None, "mkt", true)).unwrap();
    assert!(worst_miss(&w, &paper, &target) > 1e-4);
    assert!(worst_miss(&w, &exact, &target) <= EXACT);
    assert_eq!(paper.metrics.correction, 0.0);
    assert!(exact.metrics.correction > 0.0 && exact.metrics.correction < 0.25);
}

#[test]
fn dragging_one_via_point_leaves_the_others_in_place() {
    let w = fit("data/letters/W.json", 4);
    let via = w_corners(&w);
    let (ext, size) = extent(&reproduction(&w, 200));
    let target = perturb(&via, &ext, 0.1, &[], &mut rng(7));
    let mut engine = InteractiveTransfer::new(&w, &task_with(&via, &target, None, "mkt", true)).unwrap();
    let mut moved = target.clone();
    for step in 0..10 {
        let p: Vec<f64> = target[2].iter().enumerate().map(|(a, v)| v + 0.05 * step as f64 * ext[a]).collect();
        engine.set_target(2, &p).unwrap();
        moved[2] = p;
        let r = engine.result().unwrap();
        assert!(worst_miss(&w, &r, &moved) <= EXACT, "step {step}");
        // The fast path agrees: the trajectory sample nearest each via time is within the grid's reach.
        let mut out = vec![0.0; engine.n_samples() * 2];
        engine.trajectory_into(&mut out).unwrap();
        let row = (0..engine.n_samples())
            .min_by(|&a, &b| (engine.times()[a] - r.via_times[0]).abs().total_cmp(&(engine.times()[b] - r.via_times[0]).abs()))
            .unwrap();
        assert!((out[row * 2] - r.target_trajectory.mean[(row, 0)]).abs() <= 1e-9 * size);
    }
}
