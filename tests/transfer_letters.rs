//! MKT-GMM on the built-in real demonstrations (PbDlib letters, ds-opt pick-and-place), over
//! 24 seeded random target perturbations each: every target via-point moves by up to ±10 % of
//! the source reproduction's extent on each axis. Each trial asserts that the mean via-point
//! error is at most 1 % of the trajectory's bounding-box diagonal and below that of `direct`
//! (the source model unchanged).
//!
//! Source via-points are taken from the source reproduction (200 samples), as a user would:
//! - W (Case 1, K = 4): the start, the three inner corners — the interior local extrema of y
//!   (bottom, top, bottom) — and the end: five via-points, one component per segment;
//! - C (Case 2, K = 3): the start and the end only: one segment with three components;
//! - D (mixed, K = 4): the start, the top of the stem (the maximum of y) and the end: a Case-1
//!   stem and a Case-2 bowl;
//! - 3D-pick-box (Case 2, K = 3): start and end, moved in the horizontal plane with the height
//!   kept, and moved in all three axes (height changed).

mod common;

use common::*;
use mkt_gmm::transfer::{paper::segments::Case, transfer, Method};

const TRIALS: u64 = 24;

struct Stats {
    worst_ratio: f64,
    mean_ratio: f64,
    worst_vs_direct: f64,
}

/// Runs the trials and returns (worst error / diagonal, mean error / diagonal, worst mkt/direct ratio).
fn run(model: &mkt_gmm::model::Model, source_via: &[Vec<f64>], frozen: &[usize], method: &str, expect_cases: &[Case], seed: u64) -> Stats {
    let path = reproduction(model, 200);
    let (ext, diag) = extent(&path);
    let mut rng = rng(seed);
    let mut s = Stats { worst_ratio: 0.0, mean_ratio: 0.0, worst_vs_direct: 0.0 };
    for trial in 0..TRIALS {
        let target = perturb(source_via, &ext, 0.1, frozen, &mut rng);
        let t = task(source_via.to_vec(), target, method);
        let r = transfer(model, &t).expect("transfer");
        let cases: Vec<Case> = r.knowledge.iter().map(|k| k.case).collect();
        assert_eq!(cases, expect_cases, "segmentation");
        let mut td = t.clone();
        td.method = Method::Direct;
        let direct = transfer(model, &td).expect("direct");
        let e = r.metrics.via_error_mean;
        assert!(e <= 0.01 * diag, "trial {trial}: mean via error {e} > 1% of the diagonal {diag}");
        assert!(e < direct.metrics.via_error_mean, "trial {trial}: {e} is not below direct's {}", direct.metrics.via_error_mean);
        assert!(r.target_trajectory.mean.iter().all(|v| v.is_finite()));
        s.worst_ratio = s.worst_ratio.max(e / diag);
        s.mean_ratio += e / diag / TRIALS as f64;
        s.worst_vs_direct = s.worst_vs_direct.max(e / direct.metrics.via_error_mean);
    }
    s
}

fn report(name: &str, s: &Stats) {
    println!(
        "{name}: via error / diagonal: mean {:.3e}, worst {:.3e}; worst mkt/direct ratio {:.3e}",
        s.mean_ratio, s.worst_ratio, s.worst_vs_direct
    );
}

#[test]
fn letter_w_case1_five_via_points() {
    let model = fit("data/letters/W.json", 4);
    let path = reproduction(&model, 200);
    let corners = interior_extrema(&path, 1);
    assert_eq!(corners.len(), 3, "W has three inner corners");
    let mut via = vec![path[0].clone()];
    via.extend(corners.iter().map(|&i| path[i].clone()));
    via.push(path[199].clone());
    for method in ["mkt", "mkt-similarity"] {
        let s = run(&model, &via, &[], method, &[Case::One; 4], 1);
        report(&format!("W {method}"), &s);
    }
}

#[test]
fn letter_c_case2_start_and_end() {
    let model = fit("data/letters/C.json", 3);
    let path = reproduction(&model, 200);
    let via = vec![path[0].clone(), path[199].clone()];
    for method in ["mkt", "mkt-similarity"] {
        let s = run(&model, &via, &[], method, &[Case::Two; 3], 2);
        report(&format!("C {method}"), &s);
    }
}

#[test]
fn letter_d_mixed() {
    let model = fit("data/letters/D.json", 4);
    let path = reproduction(&model, 200);
    let top = (0..200).max_by(|&a, &b| path[a][1].total_cmp(&path[b][1])).unwrap();
    let via = vec![path[0].clone(), path[top].clone(), path[199].clone()];
    for method in ["mkt", "mkt-similarity"] {
        let s = run(&model, &via, &[], method, &[Case::One, Case::Two, Case::Two, Case::Two], 3);
        report(&format!("D {method}"), &s);
    }
}

#[test]
fn pick_and_place_3d_height_kept_and_changed() {
    let model = fit("data/pick-place/3D-pick-box.json", 3);
    let path = reproduction(&model, 200);
    let via = vec![path[0].clone(), path[199].clone()];
    for method in ["mkt", "mkt-similarity"] {
        let kept = run(&model, &via, &[2], method, &[Case::Two; 3], 4);
        report(&format!("pick-box {method}, height kept"), &kept);
        let changed = run(&model, &via, &[], method, &[Case::Two; 3], 5);
        report(&format!("pick-box {method}, height changed"), &changed);
    }
}
