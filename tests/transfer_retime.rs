//! Re-timing (src/transfer/retime.rs, docs/retime.md) on the letter W (K = 4, five via-points:
//! start, the three inner corners, end):
//! - `target_via_times`: the warp maps every via time to its new time; the re-timed target GMR
//!   at the new via time equals the un-warped target at the old one (to a tolerance stated
//!   below: the warp is exact inside a piece, and only components straddling a via time see
//!   the neighbouring slope: 1e-2 of the size for segment slopes 1.5, 0.75, 1, 1.25, measured
//!   5.5e-3); a uniform warp maps the whole reproduction exactly (1e-9 of the size);
//! - `"retime": "arc-length"`: with the target W stretched ×3 in x on its first half, the mean
//!   speed of every segment stays within [0.8, 1.25] of the source's (without re-timing it
//!   does not);
//! - bad input: wrong length, not increasing, outside the range, an unknown kind, both given.

mod common;

use common::*;
use mkt_gmm::gmr::Gmr;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, Task, TransferError};

fn w_task(model: &Model, extra: serde_json::Value, stretch: f64) -> (Task, Vec<Vec<f64>>) {
    let path = reproduction(model, 200);
    let mut idx = vec![0];
    idx.extend(interior_extrema(&path, 1));
    idx.push(path.len() - 1);
    let src: Vec<Vec<f64>> = idx.iter().map(|&i| path[i].clone()).collect();
    let x0 = src[0][0];
    let mid = src[2][0];
    // Stretch x by `stretch` up to the middle corner, shift the rest to stay continuous.
    let tar: Vec<Vec<f64>> = src
        .iter()
        .map(|p| vec![if p[0] <= mid { x0 + stretch * (p[0] - x0) } else { p[0] + (stretch - 1.0) * (mid - x0) }, p[1]])
        .collect();
    let mut doc = serde_json::json!({"samples": 200, "method": "mkt", "source_via": src, "target_via": tar});
    for (k, v) in extra.as_object().unwrap() {
        doc[k] = v.clone();
    }
    (Task::from_json(&doc.to_string()).expect("task"), src)
}

fn segment_length(gmr: &Gmr, a: f64, b: f64) -> f64 {
    let n = 400;
    (1..=n).map(|i| (gmr.mean_at(a + (b - a) * i as f64 / n as f64) - gmr.mean_at(a + (b - a) * (i - 1) as f64 / n as f64)).norm()).sum()
}

#[test]
fn target_via_times_are_met() {
    let model = fit("data/letters/W.json", 4);
    let (plain, _) = w_task(&model, serde_json::json!({}), 1.2);
    let base = transfer(&model, &plain).unwrap();
    let t = &base.via_times;
    // Segment slopes 1.5, 0.75, 1, 1.25.
    let slopes = [1.5, 0.75, 1.0, 1.25];
    let mut new = vec![t[0]];
    for j in 0..4 {
        new.push(new[j] + slopes[j] * (t[j + 1] - t[j]));
    }
    let (task, _) = w_task(&model, serde_json::json!({"target_via_times": new}), 1.2);
    let r = transfer(&model, &task).unwrap();
    let (_, size) = extent(&reproduction(&model, 200));
    let (g0, g1) = (Gmr::new(&base.target), Gmr::new(&r.target));
    let mut worst = 0.0f64;
    for j in 0..new.len() {
        let e = (g1.mean_at(new[j]) - g0.mean_at(t[j])).norm() / size;
        worst = worst.max(e);
    }
    println!("re-timed vs un-warped target at the via times: worst {worst:.3e} of the size");
    assert!(worst <= 1e-2, "re-timed reproduction at the new via times differs by {worst} of the size");
    // The output covers the warped range.
    let tt = &r.target_trajectory.t;
    assert!((tt[0] - (model.time_range.0 + new[0] - t[0])).abs() < 1e-12);
    assert!((tt[tt.len() - 1] - (model.time_range.1 + new[4] - t[4])).abs() < 1e-9);
    // A uniform warp maps the whole reproduction exactly.
    let uniform: Vec<f64> = t.iter().map(|v| 2.0 * v + 0.5).collect();
    let (task, _) = w_task(&model, serde_json::json!({"target_via_times": uniform}), 1.2);
    let u = Gmr::new(&transfer(&model, &task).unwrap().target);
    for i in 0..=50 {
        let s = model.time_range.1 * i as f64 / 50.0;
        assert!((u.mean_at(2.0 * s + 0.5) - g0.mean_at(s)).norm() <= 1e-9 * size);
    }
}

#[test]
fn arc_length_keeps_segment_speeds_near_the_source() {
    let model = fit("data/letters/W.json", 4);
    let src = Gmr::new(&model.gmm);
    let ratios = |task: &Task| {
        let r = transfer(&model, task).unwrap();
        let g = Gmr::new(&r.target);
        let (t, tau) = (&r.via_times, r.target_trajectory.t.clone());
        // New via times: the warp of the old ones, read back from the output range.
        let shift = tau[0] - model.time_range.0;
        let unwarped = Gmr::new(&transfer(&model, &Task { retime: Default::default(), ..task.clone() }).unwrap().target);
        let new = mkt_gmm::transfer::retime::arc_length_times(&|t| src.mean_at(t), &|t| unwarped.mean_at(t), t);
        assert!((new[0] - t[0] - shift).abs() < 1e-12);
        (0..t.len() - 1)
            .map(|j| {
                let (a, b) = if task.retime == Default::default() { (t[j], t[j + 1]) } else { (new[j], new[j + 1]) };
                (segment_length(&g, a, b) / (b - a)) / (segment_length(&src, t[j], t[j + 1]) / (t[j + 1] - t[j]))
            })
            .collect::<Vec<f64>>()
    };
    let (plain, _) = w_task(&model, serde_json::json!({}), 3.0);
    let (arc, _) = w_task(&model, serde_json::json!({"retime": "arc-length"}), 3.0);
    let before = ratios(&plain);
    let after = ratios(&arc);
    println!("speed ratios per segment: without re-timing {before:.3?}, arc-length {after:.3?}");
    assert!(before.iter().any(|r| !(0.8..=1.25).contains(r)), "the stretched W should change the speeds without re-timing");
    assert!(after.iter().all(|r| (0.8..=1.25).contains(r)), "arc-length speed ratios {after:?}");
}

#[test]
fn bad_retiming_input_names_the_fix() {
    let model = fit("data/letters/W.json", 4);
    let err = |extra: serde_json::Value| {
        let (task, _) = w_task(&model, extra, 1.0);
        transfer(&model, &task).unwrap_err().to_string()
    };
    let e = err(serde_json::json!({"target_via_times": [0.0, 1.0]}));
    assert!(e.contains("target_via_times") && e.contains("2 times for 5 via-points") && e.contains("one new time per via-point"), "{e}");
    let e = err(serde_json::json!({"target_via_times": [0.0, 1.0, 0.5, 2.0, 3.0]}));
    assert!(e.contains("increase strictly"), "{e}");
    let e = err(serde_json::json!({"target_via_times": [-1.0, 1.0, 2.0, 3.0, 4.0]}));
    assert!(e.contains("outside") && e.contains("give times in that range"), "{e}");
    let e = err(serde_json::json!({"target_via_times": [0.0, 1.0, 2.0, 3.0, 4.0], "retime": "arc-length"}));
    assert!(e.contains("give one of them"), "{e}");
    let doc = serde_json::json!({"retime": "speed", "source_via": [[0, 0], [1, 1]], "target_via": [[0, 0], [1, 1]]});
    let e = Task::from_json(&doc.to_string()).unwrap_err();
    assert!(matches!(e, TransferError::Json { .. }));
    assert!(e.to_string().contains("none") && e.to_string().contains("arc-length"), "{e}");
}

#[test]
fn promp_is_re_timed_exactly() {
    let bytes = std::fs::read(root().join("data/letters/W.json")).unwrap();
    let set = mkt_gmm::import::import_bytes("W.json", &bytes).unwrap();
    let params = mkt_gmm::model::FitParams { k: mkt_gmm::gmm::KChoice::Fixed(4), ..Default::default() };
    let (model, aligned) = Model::fit(&set, &params).unwrap();
    let (plain, _) = w_task(&model, serde_json::json!({"method": "promp"}), 1.2);
    let p = mkt_gmm::transfer::baselines::promp::PrompParams::default();
    let base = mkt_gmm::transfer::baselines::promp::promp_transfer(&model, &aligned, &plain, &p).unwrap();
    let new: Vec<f64> = base.via_times.iter().map(|t| t * t / 100.0 + t).collect();
    let (task, _) = w_task(&model, serde_json::json!({"method": "promp", "target_via_times": new}), 1.2);
    let r = mkt_gmm::transfer::baselines::promp::promp_transfer(&model, &aligned, &task, &p).unwrap();
    let (_, size) = extent(&reproduction(&model, 200));
    assert_eq!(r.via_times, new);
    assert!(r.metrics.via_error_max <= 1e-9 * size, "{}", r.metrics.via_error_max);
    assert!((r.times[0] - new[0]).abs() < 1e-9 && (r.times[r.times.len() - 1] - new[new.len() - 1]).abs() < 1e-9);
}

/// An exact task stays exact under re-timing: the warped mixture is refined again at the new
/// via times (src/transfer/exact.rs, `refine_gmm`), so the one-slope approximation of
/// straddling components (above: up to 5.5e-3 of the size) no longer shows at the via-points.
#[test]
fn exact_via_points_survive_re_timing() {
    let model = fit("data/letters/W.json", 4);
    let (plain, _) = w_task(&model, serde_json::json!({}), 1.2);
    let t = transfer(&model, &plain).unwrap().via_times;
    let slopes = [2.0, 0.5, 1.0, 1.5];
    let mut new = vec![t[0]];
    for j in 0..4 {
        new.push(new[j] + slopes[j] * (t[j + 1] - t[j]));
    }
    let (_, size) = extent(&reproduction(&model, 200));
    for method in ["auto", "mkt", "mkt-similarity", "affine"] {
        for extra in
            [serde_json::json!({"target_via_times": new, "method": method}), serde_json::json!({"retime": "arc-length", "method": method})]
        {
            let (task, _) = w_task(&model, extra.clone(), 1.2);
            let r = transfer(&model, &task).unwrap();
            assert!(r.metrics.via_error_max <= 1e-9 * size, "{extra}: via error {:.3e} of the size", r.metrics.via_error_max / size);
            if extra.get("target_via_times").is_some() {
                let g = Gmr::new(&r.target);
                for (j, &tj) in new.iter().enumerate() {
                    let e = (g.mean_at(tj) - nalgebra::DVector::from_vec(task.target_via[j].clone())).norm();
                    assert!(e <= 1e-9 * size, "{extra}: via-point {j} missed by {:.3e} of the size", e / size);
                }
            }
        }
    }
    // The paper's mode is left as the warp makes it (no refinement): it misses by more.
    let (task, _) = w_task(&model, serde_json::json!({"target_via_times": new, "method": "mkt", "exact": false}), 1.2);
    let r = transfer(&model, &task).unwrap();
    assert!(r.metrics.via_error_max > 1e-6 * size, "paper mode under re-timing: {:.3e}", r.metrics.via_error_max / size);
}
