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
    // The paper's mode is not refined: its re-timed trajectory misses by what the un-retimed
    // one misses (re-timing changes the timing only).
    let (task, _) = w_task(&model, serde_json::json!({"target_via_times": new, "method": "mkt", "exact": false}), 1.2);
    let r = transfer(&model, &task).unwrap();
    assert!(r.metrics.via_error_max > 1e-6 * size, "paper mode under re-timing: {:.3e}", r.metrics.via_error_max / size);
}

// ---------------------------------------------------------------------------------------------
// Issue 23, item 3: re-timing changes the timing only. Over shipped sets (a seeded subset in
// the normal suite; every set with `MKT_LONG_SWEEPS=1`), random via times (segment slopes
// log-uniform in [0.5, 2]) and `"retime": "arc-length"`, for every mixture method:
// - the re-timed path, as a curve, stays within 1 % of the size (Hausdorff distance) of the
//   un-retimed one (before: median 0.045 × size, up to 2.0 × size; arc-length up to 2.7 × size);
// - the via-points are met at their new times (the trajectory and the re-timed mixture);
// - with arc-length, each segment's mean speed is 0.8–1.25× the source's (before: 0.44–14×);
// - result.json reports the new times as `target.via_times` (before: absent).

/// The sets of the sweep: a seeded subset, or every shipped one with `MKT_LONG_SWEEPS=1`.
fn sweep_sets() -> Vec<&'static str> {
    let all = [
        "letters/A",
        "letters/B",
        "letters/C",
        "letters/D",
        "letters/E",
        "letters/F",
        "letters/G",
        "letters/H",
        "letters/I",
        "letters/K",
        "letters/L",
        "letters/M",
        "letters/O",
        "letters/Q",
        "letters/T",
        "letters/U",
        "letters/V",
        "letters/W",
        "letters/X",
        "letters/Z",
        "pick-place/3D-cube-pick",
        "pick-place/3D-pick-box",
    ];
    if std::env::var_os("MKT_LONG_SWEEPS").is_some() {
        all.to_vec()
    } else {
        vec!["letters/B", "letters/G", "letters/M", "letters/W", "pick-place/3D-pick-box"]
    }
}

/// Source via-points as `mkt eval` takes them (start, interior extrema of the last axis at
/// least 6 samples apart, at most 4, end), with their sample times, and targets moved by up to
/// ±10 % of each axis's extent (seeded).
fn sweep_task(model: &Model, seed: u64) -> serde_json::Value {
    let r = model.reproduce(200);
    let path: Vec<Vec<f64>> = r.mean.row_iter().map(|row| row.iter().copied().collect()).collect();
    let axis = model.dim() - 1;
    let mut idx = vec![0];
    for i in interior_extrema(&path, axis) {
        if i >= 6 && i + 6 < 200 && i >= idx[idx.len() - 1] + 6 && idx.len() <= 4 {
            idx.push(i);
        }
    }
    idx.push(199);
    let src: Vec<Vec<f64>> = idx.iter().map(|&i| path[i].clone()).collect();
    let (ext, _) = extent(&path);
    let tar = perturb(&src, &ext, 0.1, &[], &mut rng(seed));
    let times: Vec<f64> = idx.iter().map(|&i| r.t[i]).collect();
    serde_json::json!({"samples": 200, "source_via": src, "source_via_times": times, "target_via": tar})
}

/// New via times: τ_0 = t_0, each segment's duration times a slope log-uniform in [0.5, 2].
fn random_via_times(times: &[f64], seed: u64) -> Vec<f64> {
    use rand::Rng;
    let mut g = rng(seed);
    let mut out = vec![times[0]];
    for j in 0..times.len() - 1 {
        let slope = (g.random_range(-1.0f64..1.0) * std::f64::consts::LN_2).exp();
        out.push(out[j] + slope * (times[j + 1] - times[j]));
    }
    out
}

fn point_segment(p: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let (mut ab2, mut dot) = (0.0, 0.0);
    for i in 0..p.len() {
        ab2 += (b[i] - a[i]) * (b[i] - a[i]);
        dot += (p[i] - a[i]) * (b[i] - a[i]);
    }
    let s = if ab2 > 0.0 { (dot / ab2).clamp(0.0, 1.0) } else { 0.0 };
    (0..p.len()).map(|i| (p[i] - a[i] - s * (b[i] - a[i])).powi(2)).sum::<f64>().sqrt()
}

/// The Hausdorff distance between two polylines (rows of points).
fn hausdorff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let one_sided = |p: &[Vec<f64>], q: &[Vec<f64>]| {
        p.iter().map(|x| q.windows(2).map(|w| point_segment(x, &w[0], &w[1])).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max)
    };
    one_sided(a, b).max(one_sided(b, a))
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Polyline length of the samples of `path` (at times `t`) within [a, b], the ends
/// interpolated linearly.
fn length_between(t: &[f64], path: &[Vec<f64>], a: f64, b: f64) -> f64 {
    let at = |s: f64| -> Vec<f64> {
        let i = t.partition_point(|&v| v <= s).clamp(1, t.len() - 1);
        let u = ((s - t[i - 1]) / (t[i] - t[i - 1])).clamp(0.0, 1.0);
        path[i - 1].iter().zip(&path[i]).map(|(x, y)| x + u * (y - x)).collect()
    };
    let mut pts = vec![at(a)];
    pts.extend(t.iter().zip(path).filter(|(s, _)| **s > a && **s < b).map(|(_, p)| p.clone()));
    pts.push(at(b));
    pts.windows(2).map(|w| w[0].iter().zip(&w[1]).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()).sum()
}

#[derive(Default)]
struct Worst {
    path: Vec<f64>,
    via: f64,
    speed: (f64, f64),
    unreported: usize,
    model_deviation: Vec<f64>,
}

/// One re-timed task against its un-retimed twin: the Hausdorff distance of the paths and
/// the via error at the new times (both / size), and the new times as result.json reports them.
fn check_retimed(
    model: &Model,
    doc: &serde_json::Value,
    method: &str,
    extra: serde_json::Value,
    worst: &mut Worst,
) -> (Vec<f64>, mkt_gmm::transfer::TransferResult) {
    let mut plain = doc.clone();
    plain["method"] = method.into();
    let mut timed = plain.clone();
    for (k, v) in extra.as_object().unwrap() {
        timed[k] = v.clone();
    }
    let base = transfer(model, &Task::from_json(&plain.to_string()).unwrap()).unwrap();
    let task = Task::from_json(&timed.to_string()).unwrap();
    let r = transfer(model, &task).unwrap();
    let size = mkt_gmm::transfer::metrics::bounding_diagonal(&base.source_trajectory.mean);
    let dense = Gmr::new(&base.target).predict(&mkt_gmm::gmr::linspace(model.time_range.0, model.time_range.1, 1000));
    let d = hausdorff(&rows(&r.target_trajectory.mean), &rows(&dense.mean)) / size;
    worst.path.push(d);
    let json = serde_json::to_value(r.to_json()).unwrap();
    let reported: Vec<f64> = match json["target"]["via_times"].as_array() {
        Some(a) => a.iter().map(|v| v.as_f64().unwrap()).collect(),
        None => {
            // Not reported (before issue 23): the times the step used, recomputed.
            worst.unreported += 1;
            match extra.get("target_via_times") {
                Some(t) => t.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect(),
                None => {
                    let (src, tar) = (Gmr::new(&model.gmm), Gmr::new(&base.target));
                    mkt_gmm::transfer::retime::arc_length_times(&|t| src.mean_at(t), &|t| tar.mean_at(t), &base.via_times)
                }
            }
        }
    };
    assert_eq!(reported.len(), task.target_via.len());
    if let Some(m) = json["target"]["model_deviation"].as_f64() {
        worst.model_deviation.push(m);
    }
    if task.is_exact() {
        // The via-points at their new times: the trajectory (metrics) and the re-timed mixture.
        let g = Gmr::new(&r.target);
        let mut e = r.metrics.via_error_max / size;
        for (j, &tj) in reported.iter().enumerate() {
            e = e.max((g.mean_at(tj) - nalgebra::DVector::from_vec(task.target_via[j].clone())).norm() / size);
        }
        worst.via = worst.via.max(e);
    }
    (reported, r)
}

#[test]
fn re_timing_keeps_the_path() {
    let mut worst = Worst { speed: (f64::INFINITY, 0.0), ..Worst::default() };
    for (s, set) in sweep_sets().into_iter().enumerate() {
        let model = fit(&format!("data/{set}.json"), 5);
        let src = Gmr::new(&model.gmm);
        for trial in 0..2u64 {
            let doc = sweep_task(&model, 100 * s as u64 + trial);
            let times: Vec<f64> = doc["source_via_times"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let new = random_via_times(&times, 7 + 100 * s as u64 + trial);
            for method in ["auto", "mkt", "mkt-similarity", "affine", "direct"] {
                let (reported, _) = check_retimed(&model, &doc, method, serde_json::json!({"target_via_times": new}), &mut worst);
                assert_eq!(reported, new, "{set} {method}: target.via_times");
                let mut arc = doc.clone();
                arc["samples"] = 1000.into();
                let (reported, r) = check_retimed(&model, &arc, method, serde_json::json!({"retime": "arc-length"}), &mut worst);
                // Each segment's mean speed against the source's, on the re-timed output.
                let path = rows(&r.target_trajectory.mean);
                for j in 0..times.len() - 1 {
                    let target_speed =
                        length_between(&r.target_trajectory.t, &path, reported[j], reported[j + 1]) / (reported[j + 1] - reported[j]);
                    let source_speed = segment_length(&src, times[j], times[j + 1]) / (times[j + 1] - times[j]);
                    if source_speed > 1e-6 {
                        let ratio = target_speed / source_speed;
                        worst.speed = (worst.speed.0.min(ratio), worst.speed.1.max(ratio));
                    }
                }
            }
        }
    }
    let mut sorted = worst.path.clone();
    sorted.sort_by(f64::total_cmp);
    let mut dev = worst.model_deviation.clone();
    dev.sort_by(f64::total_cmp);
    if let (Some(m), Some(x)) = (dev.get(dev.len() / 2), dev.last()) {
        println!("re-timed mixture (--model-out) against the trajectory: deviation / size median {m:.2e}, max {x:.2e}");
    }
    println!(
        "re-timing sweep: path Hausdorff / size median {:.2e}, max {:.2e}; via error at the new times {:.2e} of the size; arc-length segment speed / source's in [{:.3}, {:.3}]",
        sorted[sorted.len() / 2],
        sorted[sorted.len() - 1],
        worst.via,
        worst.speed.0,
        worst.speed.1
    );
    assert_eq!(worst.unreported, 0, "results without target.via_times");
    assert_eq!(dev.len(), worst.path.len(), "every re-timed result reports target.model_deviation");
    assert!(sorted[sorted.len() - 1] <= 1e-2, "a re-timed path moved by {:.3} of the size", sorted[sorted.len() - 1]);
    assert!(worst.via <= 1e-9, "a via-point missed at its new time by {:.3e} of the size", worst.via);
    assert!(worst.speed.0 >= 0.8 && worst.speed.1 <= 1.25, "arc-length segment speeds {:?} of the source's", worst.speed);
}
