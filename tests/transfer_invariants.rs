//! The invariants of ALGORITHM.md §9 as property tests, on models fitted to the built-in
//! letters (W: Case 1 with five via-points; C: Case 2 with start and end; D: mixed), over
//! random via-point perturbations, per-axis scalings and translations, and mirrorings
//! (sign flips through κ).
//!
//! Scope of the scaling/mirroring invariant: it is exact for Case-1 segments (γ = S). On a
//! Case-2 segment the paper's scale energy (Eqs. 12–14) spreads a uniform stretch unevenly
//! (its KKT condition f'(γ_k) = ν Δ_k gives equal γ only for equal steps), so there it holds
//! for a mirroring of a monotone axis (κ = −1, γ = 1 is then optimal) and for any uniform S in
//! the similarity mode, which is what is tested.

#![allow(clippy::needless_range_loop)] // axis loops mirror the equations

mod common;

use std::sync::OnceLock;

use common::*;
use mkt_gmm::gmr::Gmr;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, InteractiveTransfer, Method, WarningKind};
use nalgebra::DMatrix;
use proptest::prelude::*;

struct Letter {
    model: Model,
    via: Vec<Vec<f64>>,
    ext: Vec<f64>,
    diag: f64,
}

fn letter(name: &str, k: usize, pick: fn(&[Vec<f64>]) -> Vec<usize>) -> Letter {
    let model = fit(&format!("data/letters/{name}.json"), k);
    let path = reproduction(&model, 200);
    let via = pick(&path).into_iter().map(|i| path[i].clone()).collect();
    let (ext, diag) = extent(&path);
    Letter { model, via, ext, diag }
}

fn w() -> &'static Letter {
    static W: OnceLock<Letter> = OnceLock::new();
    W.get_or_init(|| {
        letter("W", 4, |p| {
            let mut v = vec![0];
            v.extend(interior_extrema(p, 1));
            v.push(199);
            v
        })
    })
}

fn c() -> &'static Letter {
    static C: OnceLock<Letter> = OnceLock::new();
    C.get_or_init(|| letter("C", 3, |_| vec![0, 199]))
}

fn d() -> &'static Letter {
    static D: OnceLock<Letter> = OnceLock::new();
    D.get_or_init(|| letter("D", 4, |p| vec![0, (0..200).max_by(|&a, &b| p[a][1].total_cmp(&p[b][1])).unwrap(), 199]))
}

fn letters() -> [&'static Letter; 3] {
    [w(), c(), d()]
}

fn map_points(via: &[Vec<f64>], f: impl Fn(usize, f64) -> f64) -> Vec<Vec<f64>> {
    via.iter().map(|p| p.iter().enumerate().map(|(j, &v)| f(j, v)).collect()).collect()
}

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol
}

#[test]
fn identical_targets_leave_every_mean_and_covariance_unchanged() {
    for l in letters() {
        for method in ["mkt", "mkt-similarity"] {
            let r = transfer(&l.model, &paper_task(l.via.clone(), l.via.clone(), method)).unwrap();
            for k in 0..r.source.n_components() {
                assert!((&r.target.means()[k] - &r.source.means()[k]).amax() < 1e-9 * l.diag);
                assert!(close(&r.target.covariances()[k], &r.source.covariances()[k], 1e-9 * l.diag * l.diag));
            }
            // γ = 1: every A_k is the identity.
            for kn in &r.knowledge {
                for (i, row) in kn.a.iter().enumerate() {
                    for (j, v) in row.iter().enumerate() {
                        assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-9);
                    }
                }
            }
        }
    }
}

#[test]
fn direct_returns_the_source_model() {
    let l = w();
    let mut rng = rng(7);
    let r = transfer(&l.model, &paper_task(l.via.clone(), perturb(&l.via, &l.ext, 0.2, &[], &mut rng), "direct")).unwrap();
    assert_eq!(r.target, r.source);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn a_translation_shifts_means_and_reproduction_and_keeps_covariances(which in 0..3usize, vx in -20.0..20.0f64, vy in -20.0..20.0f64, sim in any::<bool>()) {
        let l = letters()[which];
        let method = if sim { "mkt-similarity" } else { "mkt" };
        let v = [vx, vy];
        let base = transfer(&l.model, &paper_task(l.via.clone(), l.via.clone(), method)).unwrap();
        let r = transfer(&l.model, &paper_task(l.via.clone(), map_points(&l.via, |j, x| x + v[j]), method)).unwrap();
        let tol = 1e-8 * (l.diag + 40.0);
        for k in 0..r.source.n_components() {
            for j in 0..2 {
                prop_assert!((r.target.means()[k][j + 1] - r.source.means()[k][j + 1] - v[j]).abs() < tol);
            }
            prop_assert!(close(&r.target.covariances()[k], &r.source.covariances()[k], 1e-8 * l.diag * l.diag));
        }
        let shifted = DMatrix::from_fn(200, 2, |i, j| base.target_trajectory.mean[(i, j)] + v[j]);
        prop_assert!(close(&r.target_trajectory.mean, &shifted, tol));
    }

    #[test]
    fn a_per_axis_scaling_scales_case1_components(sx in prop_oneof![-2.5..-0.3f64, 0.3..2.5f64], sy in prop_oneof![-2.5..-0.3f64, 0.3..2.5f64]) {
        // W: every segment is Case 1, so μ^tar_s = S μ^src_s and Σ^tar = diag(1,S) Σ diag(1,S); mirrorings (S < 0) included.
        let l = w();
        let s = [sx, sy];
        let r = transfer(&l.model, &paper_task(l.via.clone(), map_points(&l.via, |j, x| s[j] * x), "mkt")).unwrap();
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, sx, sy]));
        for k in 0..r.source.n_components() {
            for j in 0..2 {
                prop_assert!((r.target.means()[k][j + 1] - s[j] * r.source.means()[k][j + 1]).abs() < 1e-8 * l.diag);
            }
            prop_assert!(close(&r.target.covariances()[k], &(&a * &r.source.covariances()[k] * &a), 1e-8 * l.diag * l.diag));
        }
        for kn in &r.knowledge {
            prop_assert_eq!(&kn.kappa, &vec![sx.signum(), sy.signum()]);
        }
    }

    #[test]
    fn mirroring_the_monotone_axis_of_a_case2_segment_mirrors_it(flip_x in any::<bool>()) {
        // C: y is monotone over the one Case-2 segment, so S = diag(±1, −1) gives κ_y = −1, γ_y = 1.
        let l = c();
        let s = [if flip_x { -1.0 } else { 1.0 }, -1.0];
        let r = transfer(&l.model, &paper_task(l.via.clone(), map_points(&l.via, |j, x| s[j] * x), "mkt")).unwrap();
        for k in 0..r.source.n_components() {
            prop_assert!((r.target.means()[k][2] + r.source.means()[k][2]).abs() < 1e-8 * l.diag);
        }
    }

    #[test]
    fn a_uniform_scaling_and_rotation_is_exact_in_the_similarity_mode(which in 0..3usize, scale in 0.3..2.5f64, angle in -3.0..3.0f64) {
        let l = letters()[which];
        let (c, s) = (angle.cos() * scale, angle.sin() * scale);
        let target: Vec<Vec<f64>> = l.via.iter().map(|p| vec![c * p[0] - s * p[1], s * p[0] + c * p[1]]).collect();
        let r = transfer(&l.model, &paper_task(l.via.clone(), target, "mkt-similarity")).unwrap();
        for k in 0..r.source.n_components() {
            let m = &r.source.means()[k];
            prop_assert!((r.target.means()[k][1] - (c * m[1] - s * m[2])).abs() < 1e-8 * l.diag * scale);
            prop_assert!((r.target.means()[k][2] - (s * m[1] + c * m[2])).abs() < 1e-8 * l.diag * scale);
        }
    }

    #[test]
    fn case1_keeps_lambda_up_to_kappa(seed in 0..1000u64) {
        let l = w();
        let mut g = rng(seed);
        let target = perturb(&l.via, &l.ext, 0.3, &[], &mut g);
        let r = transfer(&l.model, &paper_task(l.via.clone(), target.clone(), "mkt")).unwrap();
        for kn in &r.knowledge {
            let (k, m) = (kn.component, kn.segment);
            for j in 0..2 {
                let sd = r.target.covariances()[k][(j + 1, j + 1)].sqrt();
                let lf = (r.target.means()[k][j + 1] - target[m][j]) / (3.0 * sd);
                let lb = (target[m + 1][j] - r.target.means()[k][j + 1]) / (3.0 * sd);
                prop_assert!((lf - kn.kappa[j] * kn.lambda_f[j]).abs() < 1e-6, "λ^f {lf} vs {}", kn.kappa[j] * kn.lambda_f[j]);
                prop_assert!((lb - kn.kappa[j] * kn.lambda_b[j]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn case2_chain_ends_at_the_target_end_and_pseudo_times_balance_beta(which in 1..3usize, seed in 0..1000u64) {
        let l = letters()[which];
        let mut g = rng(seed);
        let target = perturb(&l.via, &l.ext, 0.3, &[], &mut g);
        let r = transfer(&l.model, &paper_task(l.via.clone(), target.clone(), "mkt")).unwrap();
        let gmr = Gmr::new(&r.source);
        let mut beta = vec![0.0; r.source.n_components()];
        // The Case-2 components, and the pseudo via-points between them, in time order.
        let case2: Vec<_> = r.knowledge.iter().filter(|k| k.case == mkt_gmm::transfer::paper::segments::Case::Two).collect();
        prop_assert_eq!(r.target_pseudo_via.t.len(), case2.len() - 1);
        for (j, &tau) in r.source_pseudo_via.t.iter().enumerate() {
            let k = case2[j].component;
            gmr.beta_into(tau, &mut beta);
            prop_assert!((beta[k] - beta[k + 1]).abs() < 1e-9, "β_k − β_(k+1) = {}", beta[k] - beta[k + 1]);
        }
        // Walk the chain link by link with each component's A_k: q^tar_j = q^tar_(j−1) + A_j (q^src_j − q^src_(j−1)).
        let seg = case2[0].segment;
        let n = case2.len();
        let t_of = |j: usize| if j == 0 { r.via_times[seg] } else if j == n { r.via_times[seg + 1] } else { r.source_pseudo_via.t[j - 1] };
        let src_of = |j: usize| if j == 0 { l.via[seg].clone() } else if j == n { l.via[seg + 1].clone() } else { r.source_pseudo_via.x[j - 1].clone() };
        let mut q = target[seg].clone();
        for (j, kn) in case2.iter().enumerate() {
            let (a, b) = (src_of(j), src_of(j + 1));
            let dt = t_of(j + 1) - t_of(j);
            q = (0..2).map(|i| q[i] + kn.a[i + 1][0] * dt + (0..2).map(|c| kn.a[i + 1][c + 1] * (b[c] - a[c])).sum::<f64>()).collect();
            if j + 1 < n {
                for i in 0..2 {
                    prop_assert!((q[i] - r.target_pseudo_via.x[j][i]).abs() < 1e-9 * l.diag);
                }
            }
        }
        for i in 0..2 {
            prop_assert!((q[i] - target[seg + 1][i]).abs() < 1e-9 * l.diag, "chain ends at {q:?}, target {:?}", target[seg + 1]);
        }
    }

    #[test]
    fn extreme_targets_never_give_inf_or_nan(which in 0..3usize, seed in 0..1000u64, spread in prop_oneof![Just(0.0), 1e-9..1e-6f64, 0.5..50.0f64]) {
        let l = letters()[which];
        let mut g = rng(seed);
        let target = perturb(&l.via, &l.ext, spread.max(1e-12), &[], &mut g);
        for method in Method::ALL {
            let mut t = paper_task(l.via.clone(), target.clone(), method.name());
            t.method = method;
            let r = transfer(&l.model, &t).unwrap();
            prop_assert!(r.target.means().iter().all(|m| m.iter().all(|v| v.is_finite())));
            prop_assert!(r.target_trajectory.mean.iter().all(|v| v.is_finite()));
            prop_assert!(r.target_trajectory.covariance.iter().all(|c| c.iter().all(|v| v.is_finite())));
            prop_assert!(r.metrics.via_error_mean.is_finite() && r.metrics.jerk.is_finite() && r.metrics.shape_distance.is_finite());
        }
    }
}

#[test]
fn collapsed_targets_are_reported_and_stay_finite() {
    let l = w();
    let p = l.via[0].clone();
    let target = vec![p.clone(); l.via.len()];
    let r = transfer(&l.model, &paper_task(l.via.clone(), target, "mkt")).unwrap();
    assert!(r.warnings.iter().any(|w| matches!(w.kind, WarningKind::CoincidentViaPoints { source: false, .. })));
    assert!(r.target_trajectory.mean.iter().all(|v| v.is_finite()));
}

#[test]
fn a_flat_source_axis_falls_back_to_the_time_shear_with_a_warning() {
    // W's first corner given at the start's height (times kept explicitly): segment 0 then has
    // no source rise in y.
    let l = w();
    let times = transfer(&l.model, &paper_task(l.via.clone(), l.via.clone(), "mkt")).unwrap().via_times;
    let mut via = l.via.clone();
    via[1][1] = via[0][1];
    let mut target = via.clone();
    target[1][1] += 3.0;
    let mut t = paper_task(via, target, "mkt");
    t.source_via_times = Some(times);
    let r = transfer(&l.model, &t).unwrap();
    assert!(r.warnings.iter().any(|w| w.kind == WarningKind::DegenerateAxis { segment: 0, axis: 1 }), "{:?}", r.warnings);
    assert!(r.target_trajectory.mean.iter().all(|v| v.is_finite()));
    let json = serde_json::to_string(&r.to_json()).unwrap();
    assert!(json.contains("\"kind\":\"degenerate_axis\"") && json.contains("time-shear"));
}

#[test]
fn an_empty_segment_gets_a_split_component() {
    // Two via-points of W at nearly the same time: no component's time mean lies between them,
    // so a component is split (transfer::split) and the segment is adapted like any other.
    let l = w();
    let mut via = l.via.clone();
    let times = vec![0.0, 60.0, 60.5, 140.0, 199.0];
    via.truncate(5);
    let mut t = paper_task(via.clone(), via, "mkt");
    t.source_via_times = Some(times);
    let r = transfer(&l.model, &t).unwrap();
    let pieces: Vec<usize> = r
        .warnings
        .iter()
        .filter_map(|w| if let WarningKind::ComponentSplit { segment: 1, pieces, .. } = w.kind { Some(pieces) } else { None })
        .collect();
    assert_eq!(pieces.len(), 1, "{:?}", r.warnings);
    assert_eq!(r.source.n_components(), l.model.gmm.n_components() + pieces[0] - 1);
    // The baselines need no segmentation.
    t.method = Method::Affine;
    assert!(transfer(&l.model, &t).is_ok());
}

#[test]
fn the_interactive_path_matches_the_one_shot_transfer() {
    for l in letters() {
        for method in ["mkt", "mkt-similarity", "affine"] {
            let t = paper_task(l.via.clone(), l.via.clone(), method);
            let mut it = InteractiveTransfer::new(&l.model, &t).unwrap();
            let mut g = rng(11);
            let target = perturb(&l.via, &l.ext, 0.2, &[], &mut g);
            for (i, p) in target.iter().enumerate() {
                it.set_target(i, p).unwrap();
            }
            let mut out = vec![0.0; it.n_samples() * 2];
            it.trajectory_into(&mut out).unwrap();
            let r = transfer(&l.model, &paper_task(l.via.clone(), target.clone(), method)).unwrap();
            for i in 0..it.n_samples() {
                for j in 0..2 {
                    assert!((out[i * 2 + j] - r.target_trajectory.mean[(i, j)]).abs() < 1e-9 * l.diag);
                }
            }
            assert!(it.set_target(99, &[0.0, 0.0]).is_err());
            assert!(it.set_target(0, &[f64::NAN, 0.0]).is_err());
            assert!(it.trajectory_into(&mut [0.0; 3]).is_err());
        }
    }
}
