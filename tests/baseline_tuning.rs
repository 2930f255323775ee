//! The tuning rule of the trajectory baselines (docs/kmp.md, "Choosing h and λ"; docs/promp.md,
//! "Parameters"), run on the shipped sets: every `mkt eval` perturbation, 2 trials of the random
//! ones, seed 1 (the reported evaluation uses seed 0, so the baselines are not tuned on the
//! tasks they are scored on). Among the candidates of a grid, the one with the lowest median
//! shape distance whose median jerk ratio lies in [0.8, 1.25]; when none does, the one whose
//! median jerk ratio is nearest that band (in log ratio). The test prints the grid (the table of
//! docs/kmp.md) and checks that the defaults are the rule's choice.
//!
//! Long (minutes in release): `cargo test --release --test baseline_tuning -- --ignored --nocapture`.

mod common;

use common::shipped_sets;
use mkt_gmm::eval::{evaluate, EvalParams};
use mkt_gmm::transfer::baselines::kmp::KmpParams;
use mkt_gmm::transfer::baselines::promp::PrompParams;
use mkt_gmm::transfer::outcome::BaselineParams;
use mkt_gmm::transfer::Method;

/// The jerk band of the rule.
const BAND: (f64, f64) = (0.8, 1.25);

/// How far a median jerk ratio is from the band, in log ratio (0 inside).
fn band_distance(j: f64) -> f64 {
    if j.is_nan() {
        f64::INFINITY
    } else if j < BAND.0 {
        (BAND.0 / j).ln()
    } else if j > BAND.1 {
        (j / BAND.1).ln()
    } else {
        0.0
    }
}

/// The rule: index of the candidate (median shape, median jerk ratio) it picks.
fn choose(rows: &[(f64, f64)]) -> usize {
    let inside: Vec<usize> = (0..rows.len()).filter(|&i| band_distance(rows[i].1) == 0.0).collect();
    if inside.is_empty() {
        (0..rows.len()).min_by(|&a, &b| band_distance(rows[a].1).total_cmp(&band_distance(rows[b].1))).unwrap()
    } else {
        inside.into_iter().min_by(|&a, &b| rows[a].0.total_cmp(&rows[b].0)).unwrap()
    }
}

/// Runs `method` with each of `candidates` and returns (median shape, median jerk ratio,
/// extra loops per task) per candidate, printing the grid.
fn grid(method: Method, candidates: &[(String, BaselineParams)]) -> Vec<(f64, f64)> {
    let sets = shipped_sets();
    println!("| {} | shape median | shape p90 | jerk ratio median | extra loops / task | via err max | success |", method.name());
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    candidates
        .iter()
        .map(|(label, baselines)| {
            let params = EvalParams { trials: 2, seed: 1, methods: vec![method], baselines: *baselines, ..EvalParams::default() };
            let report = evaluate(&sets, &params).expect("eval");
            let s = &report.overall[0];
            println!(
                "| {label} | {:.4} | {:.4} | {:.3} | {:.3} | {:.1e} | {}/{} |",
                s.shape_distance[0], s.shape_distance[1], s.jerk_ratio_median, s.extra_crossings_mean, s.via_error[2], s.successes, s.tasks
            );
            (s.shape_distance[0], s.jerk_ratio_median)
        })
        .collect()
}

#[test]
#[ignore = "long: cargo test --release --test baseline_tuning -- --ignored --nocapture"]
fn kmp_defaults_follow_the_tuning_rule() {
    let mut candidates = Vec::new();
    for width in [0.03, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.12] {
        for lambda in [0.01, 0.1, 1.0, 10.0, 100.0, 1e3] {
            let kmp = KmpParams { width, lambda, ..KmpParams::default() };
            candidates.push((format!("h = {width} T, λ = {lambda:e}"), BaselineParams { kmp, ..BaselineParams::default() }));
        }
    }
    let rows = grid(Method::Kmp, &candidates);
    let best = candidates[choose(&rows)].1.kmp;
    println!("rule's choice: width {} T, λ {:e}", best.width, best.lambda);
    assert_eq!((best.width, best.lambda), (KmpParams::default().width, KmpParams::default().lambda));
}

#[test]
#[ignore = "long: cargo test --release --test baseline_tuning -- --ignored --nocapture"]
fn promp_defaults_follow_the_tuning_rule() {
    let mut candidates = Vec::new();
    for basis in [20, 30, 40, 44, 48, 52, 56, 60, 80] {
        for prior in [0.03, 0.1, 0.3, 1.0, 3.0] {
            let promp = PrompParams { basis, prior, ..PrompParams::default() };
            candidates.push((format!("N = {basis}, prior = {prior}"), BaselineParams { promp, ..BaselineParams::default() }));
        }
    }
    let rows = grid(Method::Promp, &candidates);
    let best = candidates[choose(&rows)].1.promp;
    println!("rule's choice: {} basis functions, prior {}", best.basis, best.prior);
    assert_eq!((best.basis, best.prior), (PrompParams::default().basis, PrompParams::default().prior));
}

#[test]
fn the_rule_prefers_the_band_then_the_shape() {
    // Inside the band the lowest shape wins, even against a better shape outside it.
    assert_eq!(choose(&[(0.01, 0.5), (0.05, 1.1), (0.03, 0.9), (0.02, 2.0)]), 2);
    // None inside: the nearest to the band.
    assert_eq!(choose(&[(0.01, 0.5), (0.05, 1.6), (0.03, 0.7)]), 2);
}
