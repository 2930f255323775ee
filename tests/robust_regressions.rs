//! Regression tests for the bugs the bad-input catalogue found (issue 8), at the core's level:
//! - a transfer given source_via_times outside the model's time range ran and returned a
//!   plausible-looking but meaningless result; it is now an error naming the time and the range;
//! - coincident source via-points without times landed at the same time by closest approach
//!   (t = 0 and t = 1e-7) and the transfer missed the target end by 12 units with no warning;
//!   it is now an error saying why and how to fix it;
//! - demonstrations that never move were fitted (covariances of pure regulariser, 1e-12);
//!   `Model::fit` now refuses them.

use mkt_gmm::demos::{DemoSet, RawDemo};
use mkt_gmm::gmm::{FitError, KChoice};
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::{transfer, Task, TransferError};

fn letter_c() -> Model {
    let bytes = std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters/C.json")).unwrap();
    let set = import_bytes("C.json", &bytes).unwrap();
    let params = FitParams { k: KChoice::Fixed(3), ..FitParams::default() };
    Model::fit(&set, &params).unwrap().0
}

fn ends(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let r = model.reproduce(2);
    (r.mean.row(0).iter().copied().collect(), r.mean.row(1).iter().copied().collect())
}

fn task(source_via: Vec<Vec<f64>>, times: Option<Vec<f64>>) -> Task {
    let n = source_via.len();
    Task::from_json(
        &serde_json::json!({"source_via": source_via, "source_via_times": times, "target_via": vec![vec![8.0, 8.0]; n]}).to_string(),
    )
    .unwrap()
}

#[test]
fn via_times_outside_the_model_time_range_are_refused() {
    let model = letter_c();
    let (a, b) = ends(&model);
    let (t0, t1) = model.time_range;
    for (times, index) in [(vec![t0, t1 + 1.0], 1), (vec![t0 - 1.0, t1], 0), (vec![-500.0, -100.0], 0)] {
        match transfer(&model, &task(vec![a.clone(), b.clone()], Some(times.clone()))) {
            Err(TransferError::ViaTimeOutsideRange { index: i, time, .. }) => {
                assert_eq!((i, time), (index, times[index]));
            }
            other => panic!("{times:?}: expected ViaTimeOutsideRange, got {:?}", other.map(|r| r.via_times)),
        }
    }
    // The range's own ends are inside.
    let ok = transfer(&model, &task(vec![a, b], Some(vec![t0, t1]))).unwrap();
    assert_eq!(ok.via_times, vec![t0, t1]);
}

#[test]
fn coincident_source_via_points_without_times_are_refused_with_a_fix() {
    let model = letter_c();
    let (a, b) = ends(&model);
    let e = transfer(&model, &task(vec![a.clone(), a.clone()], None)).unwrap_err();
    assert!(matches!(e, TransferError::ViaPointsAtSameTime { first: 0, .. }), "{e:?}");
    assert!(e.to_string().contains("give source_via_times"), "{e}");
    // A via-point in between that repeats the start is refused the same way.
    let e = transfer(&model, &task(vec![a.clone(), a.clone(), b.clone()], None)).unwrap_err();
    assert!(matches!(e, TransferError::ViaPointsAtSameTime { first: 0, .. }), "{e:?}");
    // Distinct via-points still transfer, and land on their targets.
    let r = transfer(&model, &task(vec![a, b], None)).unwrap();
    assert!(r.metrics.via_error_max < 1e-6 * 20.0, "via error {}", r.metrics.via_error_max);
}

#[test]
fn demonstrations_that_never_move_are_refused_by_fit() {
    let still = |p: [f64; 2]| RawDemo { t: None, x: vec![p.to_vec(); 12] };
    let set = DemoSet::new("still", None, vec![still([1.0, 2.0]), still([1.0, 2.0])]).unwrap();
    let e = Model::fit(&set, &FitParams { k: KChoice::Fixed(2), ..FitParams::default() }).unwrap_err();
    assert!(matches!(e, FitError::NoMotion { .. }), "{e:?}");
    assert!(e.to_string().contains("at (1, 2)"), "{e}");
    // One demo that moves, even a little, is a motion.
    let mut moving = still([1.0, 2.0]);
    moving.x[5][1] = 2.001;
    let set = DemoSet::new("almost", None, vec![still([1.0, 2.0]), moving]).unwrap();
    assert!(Model::fit(&set, &FitParams { k: KChoice::Fixed(2), ..FitParams::default() }).is_ok());
}
