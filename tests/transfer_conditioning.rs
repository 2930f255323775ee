//! Conditioning of the target mixture (issue 23, item 2): the exact refinement and the shape
//! fit must not inflate it. Over seeded tasks with randomly moved via-points (as `mkt eval`'s
//! `move 0.25`) and over the states of `mkt eval`'s drag sweeps, the target GMR's largest
//! standard deviation over the target's size stays within 3 × the source's (the spread ratio
//! of `mkt_gmm::eval::drag::relative_spread`) for `auto`, which the resolution split of
//! `transfer::split` gets there (docs/exact-transfer.md §3); the component means stay within a
//! few sizes of the path, and every via-point is hit or a warning says it is not.
//! `MKT_LONG_SWEEPS=1` runs every shipped set, more trials and every drag step.

mod common;

use common::*;
use mkt_gmm::eval::drag::{directions, drag, mean_distance, relative_spread, sweep_task, Drag, TaskKind, DRAG_LENGTH, DRAG_STEPS};
use mkt_gmm::transfer::{transfer, Method, Task, WarningKind};

const SPREAD_BOUND: f64 = 3.0;
const MEAN_BOUND: f64 = 3.0;

/// `v ≤ bound`, false for NaN.
fn within(v: f64, bound: f64) -> bool {
    v <= bound
}

fn long() -> bool {
    std::env::var("MKT_LONG_SWEEPS").is_ok_and(|v| v == "1")
}

fn sets() -> Vec<String> {
    let all: Vec<String> = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "K", "L", "M", "O", "Q", "T", "U", "V", "W", "X", "Z"]
        .iter()
        .map(|l| format!("data/letters/{l}.json"))
        .chain(["data/pick-place/3D-cube-pick.json".to_string(), "data/pick-place/3D-pick-box.json".to_string()])
        .collect();
    if long() {
        all
    } else {
        all.into_iter().filter(|s| ["/D.", "/L.", "/M.", "/W.", "/Z.", "3D-pick-box"].iter().any(|k| s.contains(k))).collect()
    }
}

const METHODS: [Method; 4] = [Method::Auto, Method::Mkt, Method::MktSimilarity, Method::Affine];

/// The source via-points of `mkt eval` (start, interior extrema of the last axis, end) with
/// their times, or (for `crowded`) start, end and every 12th sample between them.
fn via(model: &mkt_gmm::model::Model, crowded: bool) -> (Vec<Vec<f64>>, Vec<f64>) {
    let r = model.reproduce(200);
    let path: Vec<Vec<f64>> = r.mean.row_iter().map(|row| row.iter().copied().collect()).collect();
    let idx: Vec<usize> = if crowded {
        (0..200).step_by(12).chain([199]).collect()
    } else {
        let axis = model.dim() - 1;
        let mut v = vec![0];
        v.extend(interior_extrema(&path, axis).into_iter().filter(|&i| (6..194).contains(&i)).take(6));
        v.push(199);
        v.dedup_by(|a, b| a.abs_diff(*b) < 6);
        v
    };
    (idx.iter().map(|&i| path[i].clone()).collect(), idx.iter().map(|&i| r.t[i]).collect())
}

#[test]
fn randomly_moved_via_points_keep_the_mixture_well_conditioned() {
    let mut worst = vec![(0.0f64, String::new()); METHODS.len()];
    let mut over = vec![0usize; METHODS.len()];
    let mut tasks = 0usize;
    let mut failures = Vec::new();
    let trials = if long() { 8 } else { 3 };
    for set in sets() {
        let model = fit(&set, 4);
        let (_, size) = extent(&reproduction(&model, 200));
        let source_spread = relative_spread(&model.reproduce(200));
        let mut g = rng(7);
        for crowded in [false, true] {
            let (src, times) = via(&model, crowded);
            for trial in 0..trials {
                tasks += usize::from(!crowded);
                let ext = vec![size; model.dim()];
                let target = perturb(&src, &ext, 0.25, &[], &mut g);
                for (mi, method) in METHODS.iter().enumerate() {
                    let doc = serde_json::json!({"samples": 200, "method": method, "source_via": src, "source_via_times": times, "target_via": target});
                    let task = Task::from_json(&doc.to_string()).unwrap();
                    let label = format!("{set} crowded={crowded} trial {trial} {}", method.name());
                    let r = match transfer(&model, &task) {
                        Ok(r) => r,
                        Err(e) => {
                            failures.push(format!("{label}: {e}"));
                            continue;
                        }
                    };
                    let mut paper = task.clone();
                    paper.exact = Some(false);
                    let published = relative_spread(&transfer(&model, &paper).unwrap().target_trajectory) / source_spread;
                    let ratio = relative_spread(&r.target_trajectory) / source_spread;
                    let means = mean_distance(&r.target, &r.target_trajectory.mean);
                    if !crowded && ratio > worst[mi].0 {
                        worst[mi] = (ratio, format!("{label}; {published:.2} with exact false"));
                    }
                    // `auto` on the `mkt eval` kind of task keeps the spread within SPREAD_BOUND ×
                    // the source's and the means near the path; above SPREAD_BOUND a
                    // `spread_inflated` warning says so (checked for every method below). Crowded
                    // via-points (a via-point every 12 samples) are only held to the warning.
                    let inflated = r.warnings.iter().any(|w| matches!(w.kind, WarningKind::SpreadInflated { .. }));
                    if (ratio > SPREAD_BOUND) != inflated {
                        failures.push(format!("{label}: spread ratio {ratio:.2} but the spread_inflated warning is {inflated}"));
                    }
                    if inflated && !crowded {
                        over[mi] += 1;
                    }
                    let checked = *method == Method::Auto && !crowded;
                    if checked && !within(ratio, SPREAD_BOUND) {
                        failures.push(format!("{label}: spread ratio {ratio:.2} ({published:.2} with exact false)"));
                    }
                    if checked && !within(means, MEAN_BOUND) {
                        failures.push(format!("{label}: a component mean {means:.2} sizes from the path"));
                    }
                    let missed = r.metrics.via_error_max / size > 1e-6;
                    let warned = r.warnings.iter().any(|w| matches!(w.kind, WarningKind::ViaPointsMissed { .. }));
                    if missed && !warned {
                        failures.push(format!(
                            "{label}: misses a via-point by {:.3e} × size without a warning",
                            r.metrics.via_error_max / size
                        ));
                    }
                    let large = r.metrics.correction > 1.0;
                    let said = r.warnings.iter().any(|w| matches!(w.kind, WarningKind::LargeCorrection { .. }));
                    if large && !said {
                        failures.push(format!("{label}: correction {:.2} × size without a warning", r.metrics.correction));
                    }
                }
            }
        }
    }
    for ((m, (v, l)), n) in METHODS.iter().zip(&worst).zip(&over) {
        eprintln!("{}: worst spread ratio {v:.2} ({l}); {n} of {tasks} tasks over {SPREAD_BOUND}", m.name());
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

/// `auto`'s spread ratio on one `move 0.25`-like task of [`randomly_moved_via_points_keep_the_mixture_well_conditioned`]
/// (the same seed and order: trial `trial` of `set`, not crowded).
fn moved_task(set: &str, trial: usize) -> (f64, mkt_gmm::transfer::TransferResult, f64) {
    let model = fit(set, 4);
    let (_, size) = extent(&reproduction(&model, 200));
    let (src, times) = via(&model, false);
    let mut g = rng(7);
    let ext = vec![size; model.dim()];
    let target = (0..=trial).map(|_| perturb(&src, &ext, 0.25, &[], &mut g)).last().unwrap();
    let doc = serde_json::json!({"samples": 200, "method": "auto", "source_via": src, "source_via_times": times, "target_via": target});
    let r = transfer(&model, &Task::from_json(&doc.to_string()).unwrap()).unwrap();
    (relative_spread(&r.target_trajectory) / relative_spread(&model.reproduce(200)), r, size)
}

/// The long run's worst tasks for `auto` (docs/continuity.md, "Conditioning"): C, trial 2 was
/// 4.21 × the source's spread before the quadrature split (a split half with 5 % of its
/// component's prior and the same width as its twin, pulled against it at the end); T, trial 1
/// was 4.04 before it and 3.31 after, before the resolution split.
#[test]
fn the_worst_moved_tasks_stay_within_the_bound() {
    for (set, trial) in [("data/letters/C.json", 2), ("data/letters/T.json", 1)] {
        let (ratio, r, size) = moved_task(set, trial);
        assert!(within(ratio, SPREAD_BOUND), "{set}, trial {trial}: spread ratio {ratio:.2}");
        assert!(r.metrics.via_error_max <= 1e-9 * size, "{set}, trial {trial}: via error {:e}", r.metrics.via_error_max / size);
    }
}

/// Every task of `mkt eval --trials 4 --seed 0` (22 sets, 352 tasks; the same perturbations in
/// the same order) meets its via-points and keeps `auto`'s spread within the bound. Before the
/// resolution split, 3 tasks were over 3: F's `move 0.25` trials 3 and 0 (4.82, 3.49: seven
/// via-points 8–17 samples apart on components of σ_t ≈ 10) and L's trial 0 (3.33).
#[test]
fn every_eval_task_keeps_autos_spread_within_the_bound() {
    let params = mkt_gmm::eval::EvalParams { methods: vec![Method::Auto], drag_steps: 0, ..Default::default() };
    let report = mkt_gmm::eval::evaluate(&shipped_sets(), &params).unwrap();
    assert_eq!(report.records.len(), 352);
    let mut failures = Vec::new();
    for r in &report.records {
        match &r.outcome {
            Ok(m) if within(m.spread_ratio.unwrap_or(f64::NAN), SPREAD_BOUND) && m.via_error <= 1e-9 => {}
            other => failures.push(format!("{} {} trial {}: {other:?}", r.set, r.perturbation, r.trial)),
        }
    }
    let worst = report.overall[0].spread_max.unwrap();
    eprintln!("auto's worst spread ratio over mkt eval's tasks: {worst:.2}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `mkt eval`'s drag sweep of one shipped set under `method` (K by BIC, the unperturbed task
/// on its via-points, each via-point dragged in two directions over [`DRAG_LENGTH`] × size):
/// per drag, its label, the worst spread ratio over its measured states and its worst jump.
fn eval_drags(set: &mkt_gmm::demos::DemoSet, method: Method, steps: usize, measure_every: usize) -> Vec<(String, f64, f64)> {
    let model = mkt_gmm::model::Model::fit(set, &mkt_gmm::model::FitParams::default()).unwrap().0;
    let source = model.reproduce(200);
    let base = mkt_gmm::eval::via_indices(&source.mean);
    let task = mkt_gmm::eval::unperturbed_task(&source, &base, method);
    let mut out = Vec::new();
    for i in 0..base.len() {
        for (di, direction) in directions(model.dim(), 2).into_iter().enumerate() {
            let spec = Drag { via: i, direction, length: DRAG_LENGTH, steps };
            let f = drag(&model, &task, &spec, measure_every).unwrap();
            out.push((format!("{} {} via {i} direction {di}", set.name, method.name()), f.spread_ratio, f.jump));
        }
    }
    out
}

/// The drag that inflated most before the quadrature split: C's fourth via-point (t = 187)
/// dragged by 0.6 × size took the spread to 6.04 × the source's (the split half at t = 193 had
/// 5 % of its component's prior and the same width, so at the end the two were pulled apart).
#[test]
fn dragging_cs_fourth_via_point_keeps_the_tube() {
    let set = shipped_sets().into_iter().find(|s| s.name == "C").unwrap();
    let drags: Vec<_> = eval_drags(&set, Method::Auto, 200, 1).into_iter().filter(|(l, ..)| l.contains("via 3 ")).collect();
    assert_eq!(drags.len(), 2, "two directions");
    for (label, spread, jump) in drags {
        assert!(within(spread, SPREAD_BOUND) && within(jump, 5.0), "{label}: spread ratio {spread:.2}, jump {jump:.2}");
    }
    // The split that does it: the quadrature split's five pieces (and the resolution split
    // refines the first segment's component).
    let model = mkt_gmm::model::Model::fit(&set, &mkt_gmm::model::FitParams::default()).unwrap().0;
    let source = model.reproduce(200);
    let r = transfer(&model, &mkt_gmm::eval::unperturbed_task(&source, &mkt_gmm::eval::via_indices(&source.mean), Method::Auto)).unwrap();
    let pieces: Vec<usize> = r
        .warnings
        .iter()
        .filter_map(|w| if let WarningKind::ComponentSplit { pieces, .. } = w.kind { Some(pieces) } else { None })
        .collect();
    assert_eq!(pieces, vec![5], "{:?}", r.warnings);
}

/// Every state of `mkt eval`'s drag sweeps (the sets where the spread was over the bound
/// before the quadrature split, and one 3D set; every set with `MKT_LONG_SWEEPS=1`) stays
/// within [`SPREAD_BOUND`] for `auto`, and its drags continuous (issue 23's ≤ 5 × the cursor step).
#[test]
fn eval_drag_states_keep_the_mixture_well_conditioned() {
    let names = ["B", "C", "E", "F", "L", "3D-pick-box"];
    let steps = if long() { DRAG_STEPS } else { 40 };
    let mut failures = Vec::new();
    let mut worst = (0.0f64, String::new());
    for set in shipped_sets().into_iter().filter(|s| long() || names.contains(&s.name.as_str())) {
        for (label, spread, jump) in eval_drags(&set, Method::Auto, steps, 1) {
            if spread > worst.0 {
                worst = (spread, label.clone());
            }
            if !within(spread, SPREAD_BOUND) {
                failures.push(format!("{label}: spread ratio {spread:.2}"));
            }
            if !within(jump, 5.0) {
                failures.push(format!("{label}: jump {jump:.2} × the cursor step"));
            }
        }
    }
    eprintln!("worst spread ratio over the eval drag states: {:.2} ({})", worst.0, worst.1);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn drag_states_keep_the_mixture_well_conditioned() {
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for set in sets() {
        let model = fit(&set, 4);
        for kind in TaskKind::ALL {
            let Some(task) = sweep_task(&model, kind, Method::Auto, None, 200) else { continue };
            let last = task.source_via.len() - 1;
            for dir in directions(model.dim(), 2) {
                let spec = Drag { via: last, direction: dir, length: DRAG_LENGTH, steps: if long() { DRAG_STEPS } else { 40 } };
                let f = drag(&model, &task, &spec, 1).unwrap();
                worst = worst.max(f.spread_ratio);
                if !(within(f.spread_ratio, SPREAD_BOUND) && within(f.mean_distance, MEAN_BOUND)) {
                    failures.push(format!(
                        "{set} {}: spread ratio {:.2}, mean distance {:.2}",
                        kind.name(),
                        f.spread_ratio,
                        f.mean_distance
                    ));
                }
            }
        }
    }
    eprintln!("worst spread ratio over the drag states: {worst:.2}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The states of the continuity sweep (`tests/transfer_continuity.rs`: every via-point of every
/// shipped set, six directions, Case 1, Case 2 and mixed, K = 4; 1 340 drags, every 10th state
/// measured), long run only (`MKT_LONG_SWEEPS=1`, about 60 s): every drag stays within 3 × the
/// source's spread. Before the resolution split, I's Case-1 via-points 2 and 3 (t = 121 and 133,
/// a 12-sample segment between components of σ_t = 25–37) reached 8.55 ([`dragging_is_close_via_points_keeps_the_tube`]).
#[test]
fn continuity_sweep_states_stay_within_the_bound() {
    if !long() {
        return;
    }
    let mut failures = Vec::new();
    let mut worst = (0.0f64, String::new());
    for set in sets() {
        let model = fit(&set, 4);
        for kind in TaskKind::ALL {
            let Some(task) = sweep_task(&model, kind, Method::Auto, None, 200) else { continue };
            for via in 0..task.source_via.len() {
                for (di, dir) in directions(model.dim(), 6).into_iter().enumerate() {
                    let spec = Drag { via, direction: dir, length: DRAG_LENGTH, steps: DRAG_STEPS };
                    let spread = drag(&model, &task, &spec, 10).unwrap().spread_ratio;
                    let label = format!("{set} {} via {via} direction {di}", kind.name());
                    if spread > worst.0 {
                        worst = (spread, label.clone());
                    }
                    if !within(spread, SPREAD_BOUND) {
                        failures.push(format!("{label}: spread ratio {spread:.2}"));
                    }
                }
            }
        }
    }
    eprintln!("worst spread ratio over the continuity sweep's states: {:.2} ({})", worst.0, worst.1);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// I's Case-1 via-points 2 and 3 (t = 121 and 133, K = 4): a 12-sample segment inside
/// components of σ_t = 25–37. Dragging either by 0.6 × size took the spread to 5.9–8.55 × the
/// source's (the wide third component, sheared to meet both, carried 15 % of the activation at
/// the end, 3 sizes off the path). The resolution split replaces the components by pieces of
/// 0.28 × their width, and every 5th state stays within the bound, the drag continuous.
#[test]
fn dragging_is_close_via_points_keeps_the_tube() {
    let model = fit("data/letters/I.json", 4);
    let task = sweep_task(&model, TaskKind::Case1, Method::Auto, None, 200).unwrap();
    let times = task.source_via_times.clone().unwrap();
    assert!((times[2] - 121.0).abs() < 1.0 && (times[3] - 133.4).abs() < 1.0, "{times:?}");
    // What does it: the resolution split refines the components around the short segment.
    let r = transfer(&model, &task).unwrap();
    assert!(r.warnings.iter().any(|w| matches!(w.kind, WarningKind::ComponentRefined { segment: 2, .. })), "{:?}", r.warnings);
    let steps = if long() { DRAG_STEPS } else { 50 };
    for via in [2, 3] {
        for (di, dir) in directions(model.dim(), if long() { 6 } else { 2 }).into_iter().enumerate() {
            let spec = Drag { via, direction: dir, length: DRAG_LENGTH, steps };
            let f = drag(&model, &task, &spec, 5).unwrap();
            assert!(
                within(f.spread_ratio, SPREAD_BOUND) && within(f.jump, 5.0),
                "via {via} direction {di}: spread ratio {:.2}, jump {:.2}",
                f.spread_ratio,
                f.jump
            );
        }
    }
}
