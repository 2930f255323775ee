//! Property tests over the whole pipeline (issue 8): random demonstrations → fit → GMR →
//! transfer → result JSON, at scales from 1e-6 to 1e9, with flat axes, few samples and
//! near-degenerate targets (coincident, tiny extents, huge offsets).
//!
//! Whatever the input, each step either fails with an error that has a message, or its output
//! holds no NaN/Inf, every covariance (mixture, GMR, transferred mixture) is symmetric positive
//! definite (a Cholesky factor exists), priors and activations sum to 1, and result.json holds
//! no null (serde_json's NaN). For the MKT-GMM method on a non-degenerate task, the target
//! reproduction also passes the target via-points (the transfer's defining invariant).

use mkt_gmm::align::AlignParams;
use mkt_gmm::demos::{DemoSet, RawDemo};
use mkt_gmm::gmm::{EmParams, Gmm, KChoice};
use mkt_gmm::gmr::Reproduction;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::{transfer, Method, Task, TaskK};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// Symmetric to `rel` of its largest entry, and positive definite (Cholesky succeeds).
fn check_spd(what: &str, c: &DMatrix<f64>, rel: f64) -> Result<(), TestCaseError> {
    prop_assert!(c.iter().all(|v| v.is_finite()), "{what}: non-finite entry in {c}");
    let asym = (c - c.transpose()).amax();
    prop_assert!(asym <= rel * c.amax().max(f64::MIN_POSITIVE), "{what}: asymmetric by {asym:e} in {c}");
    prop_assert!(c.clone().cholesky().is_some(), "{what}: not positive definite: {c}");
    Ok(())
}

fn check_gmm(what: &str, g: &Gmm) -> Result<(), TestCaseError> {
    let total: f64 = g.priors().iter().sum();
    prop_assert!(g.priors().iter().all(|p| p.is_finite() && *p >= 0.0), "{what}: priors {:?}", g.priors());
    prop_assert!((total - 1.0).abs() < 1e-9, "{what}: priors sum to {total}");
    prop_assert!(g.means().iter().all(|m| m.iter().all(|v| v.is_finite())), "{what}: non-finite mean");
    for (k, c) in g.covariances().iter().enumerate() {
        check_spd(&format!("{what} covariance {k}"), c, 1e-12)?;
    }
    Ok(())
}

fn check_reproduction(what: &str, r: &Reproduction) -> Result<(), TestCaseError> {
    prop_assert!(r.is_finite(), "{what}: non-finite reproduction");
    for (i, c) in r.covariance.iter().enumerate() {
        check_spd(&format!("{what} GMR covariance at sample {i}"), c, 1e-9)?;
    }
    for row in r.beta.row_iter() {
        prop_assert!((row.sum() - 1.0).abs() < 1e-9, "{what}: activations sum to {}", row.sum());
    }
    Ok(())
}

/// `true` when some JSON array holds a null.
fn null_in_array(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Array(a) => a.iter().any(|x| x.is_null() || null_in_array(x)),
        serde_json::Value::Object(o) => o.values().any(null_in_array),
        _ => false,
    }
}

/// Random demonstrations: D = 2 or 3, 1–4 demos of 4–40 samples, a smooth path with noise at
/// `10^exponent` units, optionally one axis flattened to 1e-9 of the scale.
#[derive(Debug, Clone)]
struct Demos {
    set: DemoSet,
    scale: f64,
}

fn demos() -> impl Strategy<Value = Demos> {
    (2..=3usize, 1..=4usize, 4..=40usize, -6..=9i32, proptest::option::of(0..3usize), any::<u64>()).prop_map(
        |(d, n_demos, n, exponent, flat, seed)| {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let scale = 10f64.powi(exponent);
            let shape: Vec<(f64, f64, f64)> =
                (0..d).map(|_| (rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0), rng.random_range(0.5..6.0))).collect();
            let raw = (0..n_demos)
                .map(|_| {
                    let x = (0..n)
                        .map(|i| {
                            let s = i as f64 / (n - 1) as f64;
                            (0..d)
                                .map(|j| {
                                    let (a, b, c) = shape[j];
                                    let v = a * s + b * (c * s).sin() + 0.02 * rng.random_range(-1.0..1.0);
                                    scale * if flat == Some(j) { 1e-9 * v } else { v }
                                })
                                .collect()
                        })
                        .collect();
                    RawDemo { t: None, x }
                })
                .collect();
            Demos { set: DemoSet::new("random", Some(0.01), raw).expect("valid random demos"), scale }
        },
    )
}

fn fit(d: &Demos, k: usize) -> Result<Model, String> {
    let params = FitParams {
        align: AlignParams { samples: 30, dtw: false, reference: None },
        k: KChoice::Fixed(k),
        em: EmParams::default().with_seed(1),
    };
    Model::fit(&d.set, &params).map(|(m, _)| m).map_err(|e| e.to_string())
}

/// Near-degenerate targets for the source ends `a`, `b`.
#[derive(Debug, Clone, Copy)]
enum Targets {
    /// A plain move: shifted and scaled by O(1).
    Plain(f64, f64),
    /// Both targets at one point.
    Coincident,
    /// Targets 1e-9 of the scale apart.
    Tiny,
    /// Both moved 1e6× the scale away and stretched 1e3×.
    Huge,
}

fn targets() -> impl Strategy<Value = Targets> {
    prop_oneof![
        (0.3..3.0f64, -2.0..2.0f64).prop_map(|(s, o)| Targets::Plain(s, o)),
        Just(Targets::Coincident),
        Just(Targets::Tiny),
        Just(Targets::Huge)
    ]
}

fn target_points(a: &[f64], b: &[f64], scale: f64, t: Targets) -> Vec<Vec<f64>> {
    match t {
        Targets::Plain(s, o) => {
            vec![a.iter().map(|v| v + o * scale).collect(), b.iter().zip(a).map(|(v, a)| a + o * scale + s * (v - a)).collect()]
        }
        Targets::Coincident => vec![a.to_vec(), a.to_vec()],
        Targets::Tiny => vec![a.to_vec(), a.iter().map(|v| v + 1e-9 * scale).collect()],
        Targets::Huge => {
            vec![a.iter().map(|v| v + 1e6 * scale).collect(), b.iter().zip(a).map(|(v, a)| a + 1e6 * scale + 1e3 * (v - a)).collect()]
        }
    }
}

/// The task that moves the model's reproduced ends `a`, `b` (returned with it) to `t`, fitting
/// K = `k`; the source via-point times given or found.
fn end_task(model: &Model, d: &Demos, k: usize, method: Method, t: Targets, explicit_times: bool) -> (Task, Vec<f64>, Vec<f64>) {
    let ends = model.reproduce(2);
    let a: Vec<f64> = ends.mean.row(0).iter().copied().collect();
    let b: Vec<f64> = ends.mean.row(1).iter().copied().collect();
    let task = Task {
        k: TaskK::Fixed(k),
        init: mkt_gmm::gmm::Init::Time,
        seed: 0,
        samples: 80,
        method,
        source_via: vec![a.clone(), b.clone()],
        source_via_times: explicit_times.then(|| vec![model.time_range.0, model.time_range.1]),
        target_via: target_points(&a, &b, d.scale, t),
        target_via_times: None,
        retime: Default::default(),
        exact: None,
        scale_energy: None,
    };
    (task, a, b)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fit_and_gmr_outputs_are_finite_and_positive_definite(d in demos(), k in 1..=5usize) {
        let model = match fit(&d, k) {
            Ok(m) => m,
            Err(message) => {
                prop_assert!(!message.is_empty());
                return Ok(());
            }
        };
        check_gmm("fitted mixture", &model.gmm)?;
        check_reproduction("reproduction", &model.reproduce(57))?;
        let again = Model::from_json(&model.to_json()).map_err(|e| TestCaseError::fail(format!("model JSON does not load back: {e}")))?;
        prop_assert_eq!(&again, &model);
    }

    #[test]
    fn transfer_near_degenerate_cases_stays_finite_and_positive_definite(
        d in demos(),
        k in 1..=4usize,
        t in targets(),
        method in prop_oneof![Just(Method::Mkt), Just(Method::MktSimilarity), Just(Method::Affine), Just(Method::Direct)],
        explicit_times in any::<bool>(),
    ) {
        let Ok(model) = fit(&d, k) else { return Ok(()) };
        let (task, a, b) = end_task(&model, &d, k, method, t, explicit_times);
        let r = match transfer(&model, &task) {
            Ok(r) => r,
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                return Ok(());
            }
        };
        check_gmm("target mixture", &r.target)?;
        check_reproduction("target reproduction", &r.target_trajectory)?;
        check_reproduction("source reproduction", &r.source_trajectory)?;
        let m = &r.metrics;
        prop_assert!([m.via_error_mean, m.via_error_max, m.shape_distance, m.jerk].iter().all(|v| v.is_finite()), "metrics {m:?}");
        let json = serde_json::to_value(r.to_json()).unwrap();
        prop_assert!(!null_in_array(&json), "result.json holds a non-finite number");
        if method == Method::Mkt && matches!(t, Targets::Plain(..)) && r.warnings.is_empty() {
            // The target reproduction passes its via-points, to a tolerance of the motion's size.
            let size = task.target_via.iter().flatten().chain(&a).chain(&b).fold(0.0f64, |s, v| s.max(v.abs())).max(d.scale);
            prop_assert!(m.via_error_max <= 0.05 * size, "via error {} on a motion of size {size}", m.via_error_max);
        }
    }
}

/// The case the property test above found (seeded runs did not: a random one did): a flat x
/// axis (1e-13 against 1e-3 on y), K = 2, both target via-points at the start, `mkt-similarity`.
/// The similarity's scale of about 1e-22 left spatial variances of 1e-67 that Cholesky accepted,
/// and GMR covariances that it did not; a component whose map collapses a direction now gets a
/// ridge (transfer::interactive, `regularise`).
#[test]
fn coincident_targets_on_a_flat_axis_keep_gmr_covariances_positive_definite() {
    const DEMOS: [&[[f64; 2]]; 2] = [
        &[
            [-6.350761983543389e-15, 5.773848590224403e-06],
            [-1.304910394752901e-13, 0.00015415608988279177],
            [-2.065600914133115e-13, 0.00024703903950196437],
            [-2.6970808742584665e-13, 0.00028309229068859774],
            [-2.618401811548223e-13, 0.00027422623589750463],
            [-2.1322684606510727e-13, 0.00012911169462993837],
            [-5.710577718947078e-14, -8.224324843885024e-05],
            [1.0842067613877435e-13, -0.00039435375782153524],
            [2.822368828338609e-13, -0.0007824899856217485],
            [4.855726567335947e-13, -0.0011773037907545708],
            [6.169357610616541e-13, -0.0016217885867982158],
            [7.279049966820964e-13, -0.0019977444106811185],
            [7.701585800413515e-13, -0.0023322401885392803],
        ],
        &[
            [-1.5945575430394857e-15, 5.022186150947671e-06],
            [-1.3199160784941995e-13, 0.00015982920943966158],
            [-2.2966699314982973e-13, 0.0002373941144894571],
            [-2.499405231215235e-13, 0.0003092407159077572],
            [-2.8228329575858064e-13, 0.0002508006173599392],
            [-1.829560900408006e-13, 0.00014800786179800245],
            [-7.668549825360167e-14, -0.00010922242870243905],
            [8.328467472503605e-14, -0.0003897065871653712],
            [2.6422833285325684e-13, -0.000778589451855816],
            [4.569839711183148e-13, -0.0011730142036118758],
            [6.336174954566376e-13, -0.0016198115518050891],
            [7.265728375989642e-13, -0.0019889405398776164],
            [7.881700743926991e-13, -0.002347681980993301],
        ],
    ];
    let raw = DEMOS.iter().map(|rows| RawDemo { t: None, x: rows.iter().map(|r| r.to_vec()).collect() }).collect();
    let d = Demos { set: DemoSet::new("random", Some(0.01), raw).unwrap(), scale: 1e-3 };
    let model = fit(&d, 2).unwrap();
    let (task, _, _) = end_task(&model, &d, 2, Method::MktSimilarity, Targets::Coincident, false);
    let r = transfer(&model, &task).unwrap();
    check_gmm("target mixture", &r.target).unwrap();
    check_reproduction("target reproduction", &r.target_trajectory).unwrap();
}

/// The spatial covariance of a component given t, Σ_ss − Σ_st Σ_ts / Σ_tt, and its eigenvalues
/// in increasing order.
fn conditional_eigenvalues(sigma: &DMatrix<f64>) -> Vec<f64> {
    let d = sigma.nrows() - 1;
    let c = DMatrix::from_fn(d, d, |i, j| sigma[(i + 1, j + 1)] - sigma[(i + 1, 0)] * sigma[(0, j + 1)] / sigma[(0, 0)]);
    let mut e: Vec<f64> = c.symmetric_eigenvalues().iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

/// A rotation collapses nothing, so the collapse ridge (transfer::interactive, `regularise`)
/// must leave its components as Eq. 7 maps them: a stroke along x, flat on y to 1e-6 of its
/// length, turned by 90° at scale 1, keeps each component's conditional variances (an earlier
/// ridge compared x with x and added 1e-9 of the source's x variance to the rotated one).
#[test]
fn a_rotation_keeps_the_conditional_variances_of_a_flat_stroke() {
    let raw = (0..3)
        .map(|k| RawDemo {
            t: None,
            x: (0..50)
                .map(|i| {
                    let s = i as f64 / 49.0;
                    vec![s + 0.01 * (7.0 * s + k as f64).sin(), 1e-6 * ((13.0 * s + 2.0 * k as f64).sin() + 0.3 * (29.0 * s).cos())]
                })
                .collect(),
        })
        .collect();
    let d = Demos { set: DemoSet::new("line", Some(0.01), raw).unwrap(), scale: 1.0 };
    let model = fit(&d, 4).unwrap();
    let (mut task, a, b) = end_task(&model, &d, 4, Method::MktSimilarity, Targets::Coincident, false);
    task.target_via[1] = vec![a[0] - (b[1] - a[1]), a[1] + (b[0] - a[0])];
    let r = transfer(&model, &task).unwrap();
    for (c, (source, target)) in model.gmm.covariances().iter().zip(r.target.covariances()).enumerate() {
        let (es, et) = (conditional_eigenvalues(source), conditional_eigenvalues(target));
        for (s, t) in es.iter().zip(&et) {
            assert!((t - s).abs() <= 1e-3 * s, "component {c}: conditional variances {es:?} became {et:?}");
        }
    }
}
