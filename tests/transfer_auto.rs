//! `"method": "auto"` (transfer::auto, transfer::alignment): the reported N-stem case, where
//! the paper's per-axis γ hooks the stem without a warning, the global alignment, and what
//! `auto` keeps of the other methods.

mod common;

use common::*;
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::auto::SegmentMode;
use mkt_gmm::transfer::{transfer, Task, WarningKind};

/// A synthetic N (no N ships with the data): stem (0, 0) → (−0.93, 13.4), diagonal down to
/// (7, 0), stem up to (7.5, 13.4); five demos of 200 samples with small seeded wobbles, K = 3.
fn letter_n() -> Model {
    let corners = [[0.0, 0.0], [-0.93, 13.4], [7.0, 0.0], [7.5, 13.4]];
    let demos: Vec<serde_json::Value> = (0..5)
        .map(|dm| {
            let (t, x): (Vec<f64>, Vec<Vec<f64>>) = (0..200)
                .map(|i| {
                    let u = i as f64 / 199.0 * 3.0;
                    let seg = (u.floor() as usize).min(2);
                    let f = u - seg as f64;
                    let (a, b) = (corners[seg], corners[seg + 1]);
                    let w = 0.05 * ((dm as f64 + 1.0) * (i as f64) * 0.05).sin();
                    (i as f64, vec![a[0] + f * (b[0] - a[0]) + w, a[1] + f * (b[1] - a[1]) - w])
                })
                .unzip();
            serde_json::json!({"t": t, "x": x})
        })
        .collect();
    let doc = serde_json::json!({"name": "N", "demos": demos});
    let set = import_bytes("N.json", doc.to_string().as_bytes()).expect("synthetic N");
    let params = FitParams { k: mkt_gmm::gmm::KChoice::Fixed(3), ..FitParams::default() };
    Model::fit(&set, &params).expect("fit N").0
}

fn n_task(model: &Model, method: &str, exact: bool) -> (Task, Vec<Vec<f64>>) {
    let path = reproduction(model, 200);
    let mut via = vec![path[0].clone()];
    via.extend(interior_extrema(&path, 1).iter().map(|&i| path[i].clone()));
    via.push(path[199].clone());
    assert_eq!(via.len(), 4, "N: start, two corners, end");
    let mut target = via.clone();
    target[1][0] += 3.0; // the top of the stem, 3 units right
    let doc = serde_json::json!({"samples": 200, "method": method, "exact": exact, "source_via": via, "target_via": target});
    (Task::from_json(&doc.to_string()).unwrap(), target)
}

/// How far the first stroke's x goes outside the interval between its ends (the hook), over the size.
fn hook(model: &Model, r: &mkt_gmm::transfer::TransferResult, target: &[Vec<f64>]) -> f64 {
    let (_, size) = extent(&reproduction(model, 200));
    let (lo, hi) = (target[0][0].min(target[1][0]), target[0][0].max(target[1][0]));
    let t1 = r.via_times[1];
    (0..r.target_trajectory.mean.nrows())
        .filter(|&i| r.target_trajectory.t[i] <= t1)
        .map(|i| {
            let x = r.target_trajectory.mean[(i, 0)];
            (lo - x).max(x - hi).max(0.0)
        })
        .fold(0.0, f64::max)
        / size
}

#[test]
fn auto_keeps_the_n_stem_straight_and_exact() {
    let model = letter_n();
    let (paper, target) = n_task(&model, "mkt", false);
    let p = transfer(&model, &paper).unwrap();
    // The reported failure: γ_x < 0 on the stem (κ = −1), and no warning at all.
    assert_eq!(p.knowledge[0].kappa[0], -1.0, "{:?}", p.knowledge[0]);
    assert!(p.knowledge[0].a[1][1] < -1.0, "γ_x = {}", p.knowledge[0].a[1][1]);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let (auto, _) = n_task(&model, "auto", true);
    let a = transfer(&model, &auto).unwrap();
    // auto aligns the whole N to the via-points, then shears each stroke by its residual:
    // a straight stem stays straight (no γ at all on it).
    let alignment = a.alignment.expect("auto aligns the N");
    // (Its scale: the shape-optimal one lies just past twice the least-squares one here, the
    // edge of its band, which since issue 23 fades out continuously instead of being cut:
    // docs/continuity.md. The least-squares scale is 1.)
    assert!(!alignment.reflected && alignment.scale > 0.8 && alignment.scale < 2.5, "{alignment:?}");
    assert_eq!(a.knowledge[0].mode, SegmentMode::Shear, "{:?}", a.knowledge);
    let json = serde_json::to_string(&a.to_json()).unwrap();
    assert!(json.contains("\"mode\":\"shear\"") && json.contains("\"alignment\":{"), "{json}");
    let (_, size) = extent(&reproduction(&model, 200));
    assert!(a.metrics.via_error_max <= 1e-9 * size);
    let (hp, ha) = (hook(&model, &p, &target), hook(&model, &a, &target));
    println!(
        "N stem: hook / size: mkt {hp:.3e}, auto {ha:.3e}; via error max / size: mkt {:.3e}, auto {:.3e}",
        p.metrics.via_error_max / size,
        a.metrics.via_error_max / size
    );
    assert!(ha < 0.1 * hp, "auto's stem hooks {ha:e}, the paper's {hp:e}");
}

#[test]
fn without_an_alignment_auto_maps_the_n_stem_by_a_similarity_and_says_so() {
    // The whole N ×10 about its start (beyond the alignment's scale bound of 4), then the top
    // of the stem 30 units right: no global alignment, so the per-segment rule of the issue
    // applies and the stem, nearly aligned with y, switches to the similarity.
    let model = letter_n();
    let (mut auto, _) = n_task(&model, "auto", true);
    let o = auto.source_via[0].clone();
    auto.target_via = auto.source_via.iter().map(|p| p.iter().zip(&o).map(|(v, o)| o + 10.0 * (v - o)).collect()).collect();
    auto.target_via[1][0] += 30.0;
    let a = transfer(&model, &auto).unwrap();
    assert!(a.alignment.is_none(), "{:?}", a.alignment);
    assert_eq!(a.knowledge[0].mode, SegmentMode::Similarity, "{:?}", a.knowledge);
    let switched: Vec<_> = a.warnings.iter().filter(|w| matches!(w.kind, WarningKind::ModeSwitched { segment: 0, .. })).collect();
    assert_eq!(switched.len(), 1, "{:?}", a.warnings);
    assert!(switched[0].message().contains("segment 0") && switched[0].message().contains("aligned"));
    let json = serde_json::to_string(&a.to_json()).unwrap();
    assert!(json.contains("\"kind\":\"mode_switched\"") && json.contains("\"mode\":\"similarity\"") && !json.contains("alignment"));
}

#[test]
fn auto_keeps_a_letter_whose_via_points_are_a_similarity_of_the_source() {
    // C (Case 2, K = 3), start and end only, target scaled 1.3 × 0.9 about the start: two
    // via-points fix a similarity exactly, so auto returns the source under that similarity
    // (shape distance 0, every segment sheared by a zero residual); the paper's diagonal
    // stretches the C instead.
    let c = fit("data/letters/C.json", 3);
    let path = reproduction(&c, 200);
    let via = vec![path[0].clone(), path[199].clone()];
    let target: Vec<Vec<f64>> =
        via.iter().map(|p| vec![path[0][0] + 1.3 * (p[0] - path[0][0]), path[0][1] + 0.9 * (p[1] - path[0][1])]).collect();
    let r = transfer(&c, &task(via.clone(), target.clone(), "auto")).unwrap();
    assert!(r.knowledge.iter().all(|k| k.mode == SegmentMode::Shear), "{:?}", r.knowledge);
    assert!(!r.warnings.iter().any(|w| matches!(w.kind, WarningKind::ModeSwitched { .. })));
    assert!(r.metrics.shape_distance < 1e-9, "{}", r.metrics.shape_distance);
    let paper = transfer(&c, &paper_task(via, target, "mkt")).unwrap();
    assert!(paper.metrics.shape_distance > 1e-4, "{}", paper.metrics.shape_distance);
}

#[test]
fn a_mirrored_letter_is_mirrored_whole_under_auto() {
    // Mirroring the whole W (x → −x): auto's alignment is a reflection, the result is W's
    // mirror image (shape distance 0, mirror images included) with no switch.
    let w = fit("data/letters/W.json", 4);
    let path = reproduction(&w, 200);
    let mut via = vec![path[0].clone()];
    via.extend(interior_extrema(&path, 1).iter().map(|&i| path[i].clone()));
    via.push(path[199].clone());
    let target: Vec<Vec<f64>> = via.iter().map(|p| vec![-p[0], p[1]]).collect();
    let r = transfer(&w, &task(via, target, "auto")).unwrap();
    assert!(r.alignment.expect("aligned").reflected);
    assert!(r.metrics.shape_distance < 1e-9, "{}", r.metrics.shape_distance);
    assert!(!r.warnings.iter().any(|w| matches!(w.kind, WarningKind::ModeSwitched { .. })), "{:?}", r.warnings);
}

/// Median of a list.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The measurement behind `auto`'s Case-2 scale energy: on the Case-2 letters C, G, O, U and
/// 3D-pick-box (start and end only), targets moved by ±10 % and ±25 % (seeded) and scaled
/// × 3, `auto` (exact) with each energy; the median shape distance and median jerk ratio to
/// the source are printed, and the energy `auto` uses must have the lower median shape distance.
#[test]
fn autos_scale_energy_is_the_better_of_the_two_on_case2_letters() {
    use mkt_gmm::transfer::auto::AUTO_SCALE_ENERGY;
    use mkt_gmm::transfer::metrics::normalised_jerk;
    use mkt_gmm::transfer::paper::case2::ScaleEnergy;
    let sets =
        ["data/letters/C.json", "data/letters/G.json", "data/letters/O.json", "data/letters/U.json", "data/pick-place/3D-pick-box.json"];
    let mut shape = [Vec::new(), Vec::new()];
    let mut jerk = [Vec::new(), Vec::new()];
    let energies = [ScaleEnergy::LnCosh, ScaleEnergy::LogSquare];
    for (si, file) in sets.iter().enumerate() {
        let model = fit(file, 4);
        let path = reproduction(&model, 200);
        let via = vec![path[0].clone(), path[199].clone()];
        let (ext, _) = extent(&path);
        let src = model.reproduce(200);
        let j0 = normalised_jerk(&src.t, &src.mean);
        let mut rng = rng(40 + si as u64);
        let mut targets = Vec::new();
        for fraction in [0.1, 0.25] {
            for _ in 0..6 {
                targets.push(perturb(&via, &ext, fraction, &[], &mut rng));
            }
        }
        targets.push(via.iter().map(|p| p.iter().zip(&via[0]).map(|(v, o)| o + 3.0 * (v - o)).collect()).collect());
        for target in targets {
            for (e, energy) in energies.iter().enumerate() {
                let mut t = task(via.clone(), target.clone(), "auto");
                t.scale_energy = Some(*energy);
                let Ok(r) = transfer(&model, &t) else { continue };
                shape[e].push(r.metrics.shape_distance);
                jerk[e].push(r.metrics.jerk / j0);
            }
        }
    }
    let s: Vec<f64> = shape.iter().map(|v| median(v.clone())).collect();
    let p90 = |v: &Vec<f64>| {
        let mut v = v.clone();
        v.sort_by(f64::total_cmp);
        v[v.len() * 9 / 10]
    };
    println!("p90 shape distance: lncosh {:.4e}, log-square {:.4e}", p90(&shape[0]), p90(&shape[1]));
    let j: Vec<f64> = jerk.iter().map(|v| median(v.clone())).collect();
    println!(
        "auto, Case 2 ({} tasks): median shape distance lncosh {:.4e}, log-square {:.4e}; median jerk ratio lncosh {:.3}, log-square {:.3}",
        shape[0].len(),
        s[0],
        s[1],
        j[0],
        j[1]
    );
    let chosen = energies.iter().position(|&e| e == AUTO_SCALE_ENERGY).unwrap();
    assert!(s[chosen] <= s[1 - chosen], "auto uses {AUTO_SCALE_ENERGY:?} but the other energy has the lower median shape distance");
}

/// What case2.rs's doc says: from the uniform start the solver returns a KKT point of
/// Σ f(γ_k) s.t. Σ γ_k Δ_k = rise, which is not uniform for unequal steps; the largest step
/// takes the largest γ. Letter C × 3 about its start, K = 3, paper mode.
#[test]
fn case2_c_times_3_spreads_the_stretch_by_the_kkt_condition() {
    use mkt_gmm::transfer::paper::case2::scale_energy_derivative;
    let c = fit("data/letters/C.json", 3);
    let path = reproduction(&c, 200);
    let via = vec![path[0].clone(), path[199].clone()];
    let target: Vec<Vec<f64>> = via.iter().map(|p| p.iter().zip(&via[0]).map(|(v, o)| o + 3.0 * (v - o)).collect()).collect();
    let r = transfer(&c, &paper_task(via.clone(), target, "mkt")).unwrap();
    let chain: Vec<f64> =
        std::iter::once(via[0][1]).chain(r.source_pseudo_via.x.iter().map(|p| p[1])).chain(std::iter::once(via[1][1])).collect();
    let steps: Vec<f64> = chain.windows(2).map(|w| w[1] - w[0]).collect();
    let gamma: Vec<f64> = r.knowledge.iter().map(|k| k.a[2][2]).collect();
    println!("C × 3: steps Δ_y = {steps:?}, γ_y = {gamma:?}");
    assert_eq!(gamma.len(), 3);
    // The constraint: Σ γ_k Δ_k = 3 Σ Δ_k.
    let rise: f64 = steps.iter().sum();
    assert!((gamma.iter().zip(&steps).map(|(g, d)| g * d).sum::<f64>() - 3.0 * rise).abs() < 1e-9 * rise.abs());
    // Not uniform, and ordered like the steps.
    assert!(gamma.iter().fold(0.0f64, |m, g| m.max((g - 3.0).abs())) > 0.5, "{gamma:?}");
    let largest = (0..3).max_by(|&a, &b| steps[a].abs().total_cmp(&steps[b].abs())).unwrap();
    assert!((0..3).all(|k| gamma[k] <= gamma[largest]));
    // KKT: f'(γ_k) / Δ_k is the same multiplier ν for every component.
    let nu: Vec<f64> = (0..3).map(|k| scale_energy_derivative(gamma[k]) / steps[k]).collect();
    assert!(nu.iter().all(|v| (v - nu[0]).abs() < 1e-6 * nu[0].abs()), "{nu:?}");
}
