//! Exact via-points (`"exact": true`, docs/exact-transfer.md), splitting for via-points
//! anywhere, and bad input: W, C, D and 3D-pick-box with random targets (seeded), via-points
//! crowded into one segment, a sixth W via-point at any time for K = 4, K = 12 with the five
//! W corners.

mod common;

use common::*;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::split::SPLIT_TOLERANCE;
use mkt_gmm::transfer::{transfer, InteractiveTransfer, Method, Task, TransferError, TransferResult, WarningKind};
use rand::Rng;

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
    for method in ["auto", "mkt", "mkt-similarity", "affine"] {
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
    // The reported bug, in paper mode: dragging via-point 2 moves the reproduction at an
    // untouched via-point (Eq. 10's priors are shared by all components).
    let at = |r: &TransferResult, j: usize| mkt_gmm::gmr::Gmr::new(&r.target).mean_at(r.via_times[j]);
    let mut paper = InteractiveTransfer::new(&w, &task_with(&via, &target, None, "mkt", false)).unwrap();
    let before = paper.result().unwrap();
    let p: Vec<f64> = target[2].iter().enumerate().map(|(a, v)| v + 0.3 * ext[a]).collect();
    paper.set_target(2, &p).unwrap();
    let after = paper.result().unwrap();
    let drift = (0..via.len()).filter(|&j| j != 2).map(|j| (at(&after, j) - at(&before, j)).norm()).fold(0.0, f64::max);
    println!("paper mode: dragging via-point 2 moves an untouched one by {:.3e} of the size", drift / size);
    assert!(drift > 1e-6 * size, "paper mode drift {drift:e}");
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

/// max_t |ξ̂_split(t) − ξ̂_model(t)| / size over 1000 times: what splitting changed in the source.
fn split_change(model: &Model, r: &TransferResult) -> f64 {
    let (_, size) = extent(&reproduction(model, 200));
    let times = mkt_gmm::gmr::linspace(model.time_range.0, model.time_range.1, 1000);
    let (a, b) = (mkt_gmm::gmr::Gmr::new(&model.gmm), mkt_gmm::gmr::Gmr::new(&r.source));
    times.iter().map(|&t| (a.mean_at(t) - b.mean_at(t)).norm()).fold(0.0, f64::max) / size
}

/// W with `k` components, the five corners plus one more via-point at a random place of the
/// source reproduction (as the app's click on the red line), targets moved by ±10 %.
fn sixth_via_point(k: usize, tries: usize, seed: u64) -> (usize, f64) {
    let w = fit("data/letters/W.json", k);
    let path = reproduction(&w, 200);
    let corners = w_corners(&w);
    let corner_rows: Vec<usize> = corners.iter().map(|p| path.iter().position(|q| q == p).unwrap()).collect();
    let (ext, _) = extent(&path);
    let mut rng = rng(seed);
    let (mut splits, mut worst_change) = (0, 0.0f64);
    for _ in 0..tries {
        let row = loop {
            let r = rng.random_range(2..198usize);
            if corner_rows.iter().all(|&c| c.abs_diff(r) > 2) {
                break r;
            }
        };
        let mut via = corners.clone();
        let at = via.iter().position(|p| path.iter().position(|q| q == p).unwrap() > row).unwrap();
        via.insert(at, path[row].clone());
        let target = perturb(&via, &ext, 0.1, &[], &mut rng);
        let r = transfer(&w, &task_with(&via, &target, None, "mkt", true)).unwrap_or_else(|e| panic!("K = {k}, row {row}: {e}"));
        let miss = worst_miss(&w, &r, &target);
        assert!(miss <= EXACT, "K = {k}, row {row}: miss {miss:e}");
        assert!(r.target_trajectory.mean.iter().all(|v| v.is_finite()));
        let n_split = r.warnings.iter().filter(|w| matches!(w.kind, WarningKind::ComponentSplit { .. })).count();
        let added: usize =
            r.warnings.iter().map(|w| if let WarningKind::ComponentSplit { pieces, .. } = w.kind { pieces - 1 } else { 0 }).sum();
        assert_eq!(r.source.n_components(), k + added);
        splits += n_split;
        worst_change = worst_change.max(split_change(&w, &r));
    }
    (splits, worst_change)
}

#[test]
fn w_k4_takes_a_sixth_via_point_anywhere() {
    // Before splitting, 35 of 35 such tries failed with "segment … holds no Gaussian component".
    let (splits, change) = sixth_via_point(4, 20, 31);
    println!("W K = 4: {splits} splits over 20 tries, worst source change {change:.3e} of the size");
    assert!(splits >= 20, "every try needs a split at K = 4");
    assert!(change <= SPLIT_TOLERANCE, "splitting changed the source GMR by {change:e} of the size");
}

#[test]
fn w_k8_takes_a_sixth_via_point_anywhere() {
    let (splits, change) = sixth_via_point(8, 12, 32);
    println!("W K = 8: {splits} splits over 12 tries, worst source change {change:.3e} of the size");
    assert!(change <= SPLIT_TOLERANCE);
}

#[test]
fn w_k12_with_the_five_corners_works() {
    let w = fit("data/letters/W.json", 12);
    let via = w_corners(&w);
    let (ext, _) = extent(&reproduction(&w, 200));
    let target = perturb(&via, &ext, 0.1, &[], &mut rng(33));
    for exact in [false, true] {
        let r = transfer(&w, &task_with(&via, &target, None, "mkt", exact)).expect("K = 12 with the five corners");
        assert!(split_change(&w, &r) <= SPLIT_TOLERANCE);
        if exact {
            assert!(worst_miss(&w, &r, &target) <= EXACT);
        }
    }
}

#[test]
fn via_points_crowded_into_one_segment_are_hit_exactly() {
    // Five via-points within the first fifth of C (K = 3) plus the end: splits make room,
    // the refinement makes the hits.
    let c = fit("data/letters/C.json", 3);
    let path = reproduction(&c, 200);
    let (ext, _) = extent(&path);
    let rows = [0usize, 8, 16, 24, 32, 199];
    let via: Vec<Vec<f64>> = rows.iter().map(|&i| path[i].clone()).collect();
    let times: Vec<f64> = rows.iter().map(|&i| c.time_range.1 * i as f64 / 199.0).collect();
    let mut rng = rng(34);
    for trial in 0..6 {
        let target = perturb(&via, &ext, 0.05, &[], &mut rng);
        for explicit in [false, true] {
            let r = transfer(&c, &task_with(&via, &target, explicit.then_some(&times[..]), "mkt", true)).expect("crowded");
            let miss = worst_miss(&c, &r, &target);
            assert!(miss <= EXACT, "trial {trial}: miss {miss:e}");
        }
    }
}

#[test]
fn impossible_via_points_name_the_fix() {
    let c = fit("data/letters/C.json", 3);
    let path = reproduction(&c, 200);
    let via = vec![path[0].clone(), path[100].clone(), path[199].clone()];
    let t1 = c.time_range.1;
    let same = transfer(&c, &task_with(&via, &via, Some(&[0.0, 0.5 * t1, 0.5 * t1]), "mkt", true)).unwrap_err();
    assert!(matches!(same, TransferError::TimesNotIncreasing { .. }), "{same}");
    assert!(same.to_string().contains("must increase strictly"));
    let outside = transfer(&c, &task_with(&via, &via, Some(&[0.0, 0.5 * t1, 1.5 * t1]), "mkt", true)).unwrap_err();
    assert!(matches!(outside, TransferError::ViaTimeOutsideRange { .. }), "{outside}");
    assert!(outside.to_string().contains("give times within it"));
    let doubled = vec![path[0].clone(), path[100].clone(), path[100].clone(), path[199].clone()];
    let same_place = transfer(&c, &task_with(&doubled, &doubled, None, "mkt", true)).unwrap_err();
    assert!(matches!(same_place, TransferError::ViaPointsAtSameTime { .. }), "{same_place}");
    assert!(same_place.to_string().contains("move one of them apart"));
}

fn w4() -> &'static (Model, Vec<Vec<f64>>, Vec<f64>) {
    static W: std::sync::OnceLock<(Model, Vec<Vec<f64>>, Vec<f64>)> = std::sync::OnceLock::new();
    W.get_or_init(|| {
        let w = fit("data/letters/W.json", 4);
        let path = reproduction(&w, 200);
        let rows: Vec<usize> = std::iter::once(0).chain(interior_extrema(&path, 1)).chain(std::iter::once(199)).collect();
        let times = rows.iter().map(|&i| w.time_range.1 * i as f64 / 199.0).collect();
        let via = rows.iter().map(|&i| path[i].clone()).collect();
        (w, via, times)
    })
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..proptest::prelude::ProptestConfig::default() })]

    /// W, K = 4: a sixth via-point at any explicit time (at least 0.5 % of the range from the
    /// others), every target moved by up to ±25 % of the size: the transfer succeeds and hits
    /// all six via-points to 1e-9 of the size.
    #[test]
    fn a_sixth_via_point_at_any_time_is_hit_exactly(u in 0.0..1.0f64, dx in -0.25..0.25f64, dy in -0.25..0.25f64, method in 0..3usize) {
        let (w, via, times) = w4();
        let t_end = w.time_range.1;
        let t = u * t_end;
        proptest::prop_assume!(times.iter().all(|&s| (s - t).abs() > 0.005 * t_end));
        let at = times.iter().position(|&s| s > t).unwrap();
        let gmr = mkt_gmm::gmr::Gmr::new(&w.gmm);
        let mut v = via.clone();
        v.insert(at, gmr.mean_at(t).iter().copied().collect());
        let mut ts = times.clone();
        ts.insert(at, t);
        let (ext, _) = extent(&reproduction(w, 200));
        let target: Vec<Vec<f64>> = v.iter().enumerate().map(|(i, p)| {
            let s = if i == at { 1.0 } else { 0.3 };
            vec![p[0] + s * dx * ext[0], p[1] + s * dy * ext[1]]
        }).collect();
        let name = ["auto", "mkt", "mkt-similarity"][method];
        let r = transfer(w, &task_with(&v, &target, Some(&ts), name, true)).unwrap();
        let miss = worst_miss(w, &r, &target);
        proptest::prop_assert!(miss <= EXACT, "{name}, t = {t}: miss {miss:e}");
        proptest::prop_assert!(r.target_trajectory.mean.iter().all(|x| x.is_finite()));
    }
}

/// The app's click-to-add on the red line: for letters of every kind and K = 1, 2, 12, the
/// start, three points of the source reproduction at random places and the end, moved by ±10 %:
/// every transfer succeeds and hits all five via-points to 1e-9 of the size.
#[test]
fn click_to_add_works_for_any_letter_and_k() {
    let mut rng = rng(35);
    for name in ["A", "C", "G", "M", "O", "Z"] {
        for k in [1usize, 2, 12] {
            let model = fit(&format!("data/letters/{name}.json"), k);
            let path = reproduction(&model, 200);
            let (ext, _) = extent(&path);
            let mut rows: Vec<usize> = (0..3).map(|_| rng.random_range(5..195usize)).collect();
            rows.sort();
            rows.dedup();
            if rows.windows(2).any(|w| w[1] - w[0] < 3) {
                continue;
            }
            let via: Vec<Vec<f64>> =
                std::iter::once(0).chain(rows.iter().copied()).chain(std::iter::once(199)).map(|i| path[i].clone()).collect();
            let target = perturb(&via, &ext, 0.1, &[], &mut rng);
            let times: Vec<f64> = std::iter::once(0)
                .chain(rows.iter().copied())
                .chain(std::iter::once(199))
                .map(|i| model.time_range.1 * i as f64 / 199.0)
                .collect();
            for method in ["auto", "mkt"] {
                let r = transfer(&model, &task_with(&via, &target, Some(&times), method, true))
                    .unwrap_or_else(|e| panic!("{name}, K = {k}, {method}: {e}"));
                let miss = worst_miss(&model, &r, &target);
                assert!(miss <= EXACT, "{name}, K = {k}, {method}: miss {miss:e}");
            }
        }
    }
}

/// The interactive update (`mkt bench`'s drag: K = 8, the default `auto` with exact via-points)
/// is a pure function of the current targets: after every move of a drag, the engine's result
/// equals a fresh full transfer to the same targets bit for bit (the Eq. 10 solve starts from
/// π^src every time, so speeding the update up must not make it depend on the previous move),
/// and its fast trajectory agrees with the fresh reproduction to 1e-12 of the size.
#[test]
fn a_drag_at_k_8_equals_a_fresh_transfer_after_every_move() {
    let w = fit("data/letters/W.json", 8);
    let via = w_corners(&w);
    let (ext, size) = extent(&reproduction(&w, 200));
    let mut target = perturb(&via, &ext, 0.1, &[], &mut rng(13));
    let mut engine = InteractiveTransfer::new(&w, &task_with(&via, &target, None, "auto", true)).unwrap();
    let mut out = vec![0.0; engine.n_samples() * 2];
    for step in 0..12 {
        let a = step as f64 * 0.7;
        let p = vec![target[2][0] + 0.05 * ext[0] * a.cos(), target[2][1] + 0.05 * ext[1] * a.sin()];
        engine.set_target(2, &p).unwrap();
        target[2] = p;
        let dragged = engine.result().unwrap();
        let mut fresh = transfer(&w, &task_with(&via, &target, None, "auto", true)).unwrap();
        fresh.metrics.time_ms = dragged.metrics.time_ms;
        assert_eq!(dragged.target, fresh.target, "step {step}: target mixture");
        assert_eq!(dragged.target_trajectory, fresh.target_trajectory, "step {step}: reproduction");
        assert_eq!(dragged.metrics, fresh.metrics, "step {step}: metrics");
        assert_eq!(dragged.knowledge, fresh.knowledge, "step {step}: knowledge");
        engine.trajectory_into(&mut out).unwrap();
        for (i, row) in out.chunks_exact(2).enumerate() {
            for (j, &fast) in row.iter().enumerate() {
                let full = fresh.target_trajectory.mean[(i, j)];
                assert!((fast - full).abs() <= 1e-12 * size, "step {step}, sample {i}: {fast} vs {full}");
            }
        }
    }
}

/// The splits keep the source: on every shipped set (K by BIC, as `mkt eval`), with the targets
/// on the source via-points (`mkt eval`'s, plus one inserted at t = 37, 91, 143 or 171), `auto`'s
/// target path stays within the split tolerance of the source reproduction. These tasks make
/// quadrature splits and resolution splits (docs/exact-transfer.md §2, §3); measured worst
/// 0.0023 × size before the resolution split.
#[test]
fn targets_on_the_source_via_points_keep_the_source_through_the_splits() {
    let mut worst = (0.0f64, String::new());
    let mut refined = 0;
    for set in shipped_sets() {
        let model = Model::fit(&set, &mkt_gmm::model::FitParams::default()).unwrap().0;
        let source = model.reproduce(200);
        let size = mkt_gmm::transfer::metrics::bounding_diagonal(&source.mean);
        let base = mkt_gmm::eval::via_indices(&source.mean);
        for extra in [None, Some(37usize), Some(91), Some(143), Some(171)] {
            let mut idx = base.clone();
            if let Some(e) = extra {
                if idx.iter().any(|&i| i.abs_diff(e) < 4) {
                    continue;
                }
                idx.push(e);
                idx.sort_unstable();
            }
            let task = mkt_gmm::eval::unperturbed_task(&source, &idx, Method::Auto);
            let r = transfer(&model, &task).unwrap();
            refined += r.warnings.iter().filter(|w| matches!(w.kind, WarningKind::ComponentRefined { .. })).count();
            // One knowledge row per target component, pieces included, in order.
            let rows: Vec<usize> = r.knowledge.iter().map(|kn| kn.component).collect();
            assert_eq!(rows, (0..r.target.n_components()).collect::<Vec<_>>(), "{} {extra:?}", set.name);
            let dev = (&r.target_trajectory.mean - &source.mean).row_iter().map(|row| row.norm()).fold(0.0, f64::max) / size;
            if dev > worst.0 {
                worst = (dev, format!("{} {extra:?}", set.name));
            }
        }
    }
    eprintln!("worst distance from the source: {:.2e} × size ({}); {refined} components refined", worst.0, worst.1);
    assert!(refined > 0, "the tasks exercise the resolution split");
    assert!(worst.0 <= SPLIT_TOLERANCE, "{:.2e} × size ({})", worst.0, worst.1);
}
