//! `mkt eval`'s core (src/eval.rs) on a small subset (letters W and C, one trial per random
//! perturbation), checking real properties:
//! - `direct` has a non-zero via error on every moved target (it ignores the targets);
//! - `promp` hits every via-point to 1e-6 of the size on every task;
//! - success is counted right: successes + listed failures = tasks, and a task that errors
//!   is a failure with its message;
//! - the records follow the seeded perturbations (same seed, same report).

mod common;

use common::shipped_sets;
use mkt_gmm::eval::{evaluate, EvalParams, Perturbation};
use mkt_gmm::import::import_bytes;

fn sets() -> Vec<mkt_gmm::demos::DemoSet> {
    ["W", "C"]
        .iter()
        .map(|n| {
            let rel = format!("data/letters/{n}.json");
            let bytes = std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel)).unwrap();
            let mut s = import_bytes(&rel, &bytes).unwrap();
            s.name = n.to_string();
            s
        })
        .collect()
}

#[test]
fn eval_on_a_subset_measures_what_it_says() {
    let params = EvalParams { trials: 1, seed: 7, ..EvalParams::default() };
    let report = evaluate(&sets(), &params).expect("eval");
    let per_set_tasks = params.perturbations.iter().map(|p| if p.is_random() { params.trials } else { 1 }).sum::<usize>();
    assert_eq!(report.records.len(), 2 * per_set_tasks * params.methods.len());
    for r in &report.records {
        match (r.method, &r.outcome) {
            ("direct", Ok(m)) if r.perturbation.starts_with("move") => assert!(m.via_error > 1e-6, "direct met moved targets: {r:?}"),
            ("promp", Ok(m)) => assert!(m.via_error <= 1e-6, "promp missed a via-point: {r:?}"),
            ("promp", Err(e)) => panic!("promp failed: {e}"),
            (_, Err(e)) => assert!(!e.is_empty()),
            _ => {}
        }
    }
    for s in &report.overall {
        let failures = report.records.iter().filter(|r| r.method == s.method && r.outcome.is_err()).count();
        assert_eq!(s.successes + failures, s.tasks, "{}", s.method);
        assert_eq!(s.tasks, 2 * per_set_tasks);
    }
    let direct = report.overall.iter().find(|s| s.method == "direct").unwrap();
    assert_eq!(direct.successes, direct.tasks, "direct never fails");
    assert!(direct.shape_distance[1] < 1e-9, "direct keeps the shape");
    // The spread ratio (issue 23, item 2): measured for every mixture, 1 for `direct` (its
    // target is the source), absent for the baselines without a mixture.
    for r in &report.records {
        let Ok(m) = &r.outcome else { continue };
        match r.method {
            "promp" | "kmp" => assert_eq!(m.spread_ratio, None, "{r:?}"),
            "direct" => assert!((m.spread_ratio.unwrap() - 1.0).abs() < 1e-12, "{r:?}"),
            _ => assert!(m.spread_ratio.is_some_and(|v| v.is_finite() && v > 0.0), "{r:?}"),
        }
    }
    for s in &report.overall {
        let worst =
            report.records.iter().filter(|r| r.method == s.method).filter_map(|r| r.outcome.as_ref().ok()?.spread_ratio).reduce(f64::max);
        assert_eq!(s.spread_max, worst, "{}", s.method);
        // The drag sweep's states: measured for every mixture method (1 for `direct`, whose
        // target is the source in every state), within issue 23's bound for `auto` (W and C:
        // C's fourth via-point took it to 6.04 before the quadrature split).
        match s.method {
            "promp" | "kmp" => assert_eq!(s.drag_spread, None),
            "direct" => assert!((s.drag_spread.unwrap() - 1.0).abs() < 1e-12),
            "auto" => assert!(s.drag_spread.is_some_and(|v| v <= 3.0), "{:?}", s.drag_spread),
            _ => assert!(s.drag_spread.is_some_and(|v| v.is_finite() && v > 0.0), "{}", s.method),
        }
    }
    // Seeded: the same report again.
    let again = evaluate(&sets(), &params).unwrap();
    assert_eq!(report, again);
    let mut other = params.clone();
    other.seed = 8;
    other.perturbations = vec![Perturbation::Move(0.1)];
    let b = evaluate(&sets(), &other).unwrap();
    let first_direct = |r: &mkt_gmm::eval::Report| r.records.iter().find(|x| x.method == "direct").unwrap().outcome.clone();
    assert_ne!(first_direct(&b), first_direct(&report), "another seed moves the targets elsewhere");
}

/// The targets issue #11 sets for the default (`auto`, exact) against issue 11's `promp`, on the
/// README's evaluation (`mkt eval --trials 4 --seed 0`: all 22 shipped sets, 352 tasks).
#[test]
fn auto_meets_the_readme_targets_against_promp() {
    use mkt_gmm::transfer::baselines::promp::PrompParams;
    use mkt_gmm::transfer::outcome::BaselineParams;
    use mkt_gmm::transfer::Method;
    let sets = shipped_sets();
    assert_eq!(sets.len(), 22, "20 letters and two 3D sets");
    // Issue 11's ProMP (20 basis functions, prior 0.3), which these targets were set against.
    // Against the ProMP re-tuned by issue 23 (48, 3: docs/promp.md) `auto` does not meet them
    // (median shape 0.018 against 0.013); docs/kmp.md tabulates that comparison.
    let issue_11_promp = PrompParams { basis: 20, prior: 0.3, ..PrompParams::default() };
    let params = EvalParams {
        trials: 4,
        seed: 0,
        methods: vec![Method::Auto, Method::Promp],
        baselines: BaselineParams { promp: issue_11_promp, ..BaselineParams::default() },
        ..EvalParams::default()
    };
    let report = evaluate(&sets, &params).expect("eval");
    let summary = |name: &str| report.overall.iter().find(|s| s.method == name).unwrap().clone();
    let (auto, promp) = (summary("auto"), summary("promp"));
    assert_eq!(auto.successes, auto.tasks, "every task succeeds");
    assert!(auto.via_error[2] <= 1e-6, "via error ≤ 1e-6 of the size on every task: {}", auto.via_error[2]);
    let (_, insert) = report.by_perturbation.iter().find(|(p, _)| p == "insert").unwrap();
    let inserted = insert.iter().find(|s| s.method == "auto").unwrap();
    assert_eq!(inserted.successes, inserted.tasks, "inserted via-points all succeed");
    assert!(auto.shape_distance[0] <= 0.02, "median shape distance ≤ 0.02: {}", auto.shape_distance[0]);
    assert!(auto.shape_distance[0] < promp.shape_distance[0], "below promp's: {} vs {}", auto.shape_distance[0], promp.shape_distance[0]);
    assert!((0.8..=1.25).contains(&auto.jerk_ratio_median), "median jerk ratio {}", auto.jerk_ratio_median);
    // Issue 23 puts continuity first: the blends of auto's guards (docs/continuity.md) cost
    // extra loops (0.406 → 0.440 per task on this evaluation, against promp's 0.409), and its
    // item 2, the resolution split (docs/exact-transfer.md §3), 0.429 → 0.460; item 5 compares
    // loops per perturbation against the re-tuned baselines (README). The bound here is issue
    // 11's promp's figure plus the measured 0.055.
    assert!(
        auto.extra_crossings_mean <= promp.extra_crossings_mean + 0.055,
        "extra loops {} vs promp's {}",
        auto.extra_crossings_mean,
        promp.extra_crossings_mean
    );
}
