//! The WASM bindings called from Rust inside the wasm32 module (`wasm-pack test --node`):
//! the conversions (row-major arrays, option objects, result objects) and the error paths,
//! each followed by a valid call. The JS-side tests of the built package are in `tests/js/`.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Float64Array, Object, Reflect};
use mkt_gmm::wasm::demos::{import_demos, DemoSetHandle};
use mkt_gmm::wasm::model::{fit, ModelHandle};
use mkt_gmm::wasm::{FitOptionsJs, JsError};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test as test;

/// Three noisy copies of (t, sin t, cos t), 60 samples each, flattened as `fromArrays` takes them.
fn wave_set() -> DemoSetHandle {
    let (n, demos) = (60usize, 3usize);
    let mut points = Vec::new();
    for d in 0..demos {
        for i in 0..n {
            let t = i as f64 / 10.0;
            let e = ((i * 31 + d * 17) % 13) as f64 / 13.0 - 0.5;
            points.extend([t.sin() + 0.05 * e, t.cos() - 0.05 * e]);
        }
    }
    DemoSetHandle::from_arrays("wave", 2.into(), &[n as u32; 3], &points, None, Some(0.1)).unwrap()
}

fn options(pairs: &[(&str, JsValue)]) -> Option<FitOptionsJs> {
    let o = Object::new();
    for (k, v) in pairs {
        Reflect::set(&o, &(*k).into(), v).unwrap();
    }
    Some(JsValue::from(o).unchecked_into())
}

fn message(e: JsError) -> String {
    js_sys::Error::from(JsValue::from(e)).message().into()
}

fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &key.into()).unwrap()
}

fn valid_call(set: &DemoSetHandle) {
    let model = fit(set, options(&[("k", 2.into())])).unwrap();
    let r: JsValue = model.reproduce_evenly(10.into()).unwrap().into();
    assert_eq!(get(&r, "mean").unchecked_into::<Float64Array>().length(), 20);
}

#[test]
fn fit_and_reproduce_cross_as_row_major_arrays() {
    let set = wave_set();
    assert_eq!((set.dim(), set.demo_count(), set.dt()), (2, 3, Some(0.1)));
    assert_eq!(set.points(1.into()).unwrap().len(), 120);
    let model = fit(&set, options(&[("k", 4.into())])).unwrap();
    assert_eq!((model.dim(), model.component_count()), (2, 4));
    assert_eq!(model.means().len(), 4 * 3);
    assert_eq!(model.covariances().len(), 4 * 9);
    let range = model.time_range();
    assert_eq!(range.len(), 2);
    assert_eq!(range[0], 0.0);
    assert!((range[1] - 5.9).abs() < 1e-12, "T = {}: 59 periods of 0.1 s", range[1]);
    let times: Vec<f64> = (0..7).map(|i| i as f64 * 0.9).collect();
    let r: JsValue = model.reproduce(&times).unwrap().into();
    let mean = get(&r, "mean").unchecked_into::<Float64Array>().to_vec();
    let cov = get(&r, "covariance").unchecked_into::<Float64Array>().to_vec();
    let beta = get(&r, "beta").unchecked_into::<Float64Array>().to_vec();
    assert_eq!((mean.len(), cov.len(), beta.len()), (14, 28, 28));
    assert_eq!(get(&r, "n").as_f64(), Some(7.0));
    // Row-major: sample i is mean[2i..2i+2], equal to the cheap path and near (sin t, cos t)
    // (within 0.25: four linear pieces over most of a period; swapped axes would miss by ~1).
    assert_eq!(model.mean(&times).unwrap(), mean);
    for (i, t) in times.iter().enumerate() {
        let (x, y) = (mean[2 * i], mean[2 * i + 1]);
        assert!((x - t.sin()).abs() < 0.25 && (y - t.cos()).abs() < 0.25, "t = {t}: ({x}, {y})");
        assert!((beta[4 * i..4 * i + 4].iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(cov[4 * i + 1], cov[4 * i + 2]);
    }
}

#[test]
fn fit_report_lists_the_bic_of_every_k_with_camel_case_keys() {
    let set = wave_set();
    let range = Object::new();
    Reflect::set(&range, &"min".into(), &2.into()).unwrap();
    Reflect::set(&range, &"max".into(), &5.into()).unwrap();
    let model = fit(&set, options(&[("k", range.into())])).unwrap();
    let report: JsValue = model.fit_report().unwrap().into();
    let bic: Array = get(&report, "bic").unchecked_into();
    assert_eq!(bic.length(), 4);
    let ks: Vec<f64> = bic.iter().map(|s| get(&s, "k").as_f64().unwrap()).collect();
    assert_eq!(ks, vec![2.0, 3.0, 4.0, 5.0]);
    assert!(get(&bic.get(0), "logLikelihood").as_f64().unwrap().is_finite());
    assert_eq!(get(&report, "k").as_f64(), Some(model.component_count() as f64));
    // A loaded model keeps its report; a model without one reports `undefined`.
    let again = ModelHandle::from_json(&model.to_json()).unwrap();
    assert_eq!(again.to_json(), model.to_json());
    let mut doc: serde_json::Value = serde_json::from_str(&model.to_json()).unwrap();
    doc.as_object_mut().unwrap().remove("fit");
    let bare = ModelHandle::from_json(&doc.to_string()).unwrap();
    assert!(JsValue::from(bare.fit_report().unwrap()).is_undefined());
}

#[test]
fn errors_carry_the_message_and_the_next_call_works() {
    let set = wave_set();
    let cases: Vec<(Result<(), JsError>, &str)> = vec![
        (import_demos("g.bin", &[0, 1, 2]).map(drop), "g.bin: unknown format"),
        (import_demos("e.json", b"").map(drop), "e.json: the file is empty"),
        (DemoSetHandle::from_arrays("d", 2.into(), &[3], &[0.0; 4], None, None).map(drop), "3 × 2 numbers (row-major), got 4"),
        (DemoSetHandle::from_arrays("d", 2.into(), &[2], &[0.0, f64::NAN, 1.0, 1.0], None, None).map(drop), "value NaN at index 1"),
        (fit(&set, options(&[("k", 0.into())])).map(drop), "K = 0"),
        (fit(&set, options(&[("k", "lots".into())])).map(drop), "`k` must be a whole number"),
        (fit(&set, options(&[("samples", 1.into())])).map(drop), "`samples`: 1 is outside"),
        (fit(&set, options(&[("tolerance", f64::NAN.into())])).map(drop), "`tolerance`: NaN"),
        (fit(&set, options(&[("bogus", true.into())])).map(drop), "unknown field `bogus`"),
        (ModelHandle::from_json("{").map(drop), "model JSON, line 1"),
    ];
    for (result, expected) in cases {
        let m = message(result.expect_err(expected));
        assert!(m.contains(expected), "{m:?} should contain {expected:?}");
        valid_call(&set);
    }
    let model = fit(&set, options(&[("k", 2.into())])).unwrap();
    for bad in [f64::NAN, f64::INFINITY, 1e300] {
        assert!(model.reproduce(&[0.0, bad]).is_err(), "{bad}");
        valid_call(&set);
    }
    let out = Float64Array::new_with_length(3);
    assert!(message(model.mean_into(&[0.0, 1.0], out.into()).unwrap_err()).contains("out holds 3 numbers"));
    let out = Float64Array::new_with_length(4);
    model.mean_into(&[0.0, 1.0], out.clone().into()).unwrap();
    assert_eq!(out.to_vec(), model.mean(&[0.0, 1.0]).unwrap());
}

fn object(pairs: &[(&str, JsValue)]) -> JsValue {
    let o = Object::new();
    for (k, v) in pairs {
        Reflect::set(&o, &(*k).into(), v).unwrap();
    }
    o.into()
}

fn numbers(values: &[f64]) -> JsValue {
    values.iter().map(|&v| JsValue::from(v)).collect::<Array>().into()
}

#[test]
fn ur5_bindings_convert_poses_and_path_options_as_the_core_takes_them() {
    use mkt_gmm::kinematics::{fk, plan_path, PathOptions, Robot, TaskKind, HOME};
    use mkt_gmm::wasm::path::ur5_path;
    use mkt_gmm::wasm::ur5::{ur5_fk, ur5_ik};
    // FK: the core's pose, row-major.
    let t = ur5_fk("ur5e", &HOME, None).unwrap();
    let rows = fk(&Robot::UR5E.dh, &HOME).to_rows();
    assert_eq!(t, rows.iter().flatten().copied().collect::<Vec<_>>());
    // IK of it: 8 solutions, one of them HOME on branch 2.
    let ik: JsValue = ur5_ik("ur5e", &t, None).unwrap().into();
    let solutions = get(&ik, "solutions").unchecked_into::<Array>();
    assert_eq!(solutions.length(), 8);
    let home = solutions.iter().find(|s| get(s, "branch").as_f64() == Some(2.0)).unwrap();
    let q: Vec<f64> = get(&home, "q").unchecked_into::<Array>().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(q.iter().zip(HOME).all(|(a, b)| (a - b).abs() < 1e-9), "{q:?}");
    // A path from camelCase options equals the core's plan with the same option document.
    let times: Vec<f64> = (0..30).map(f64::from).collect();
    let xy: Vec<f64> = (0..30).flat_map(|i| [f64::from(i).sin(), f64::from(i) * 0.1]).collect();
    let opts = object(&[("robot", "ur5e".into()), ("letterHeight", 0.08.into()), ("plane", numbers(&[-0.4, -0.1, 0.0, 0.0, 0.0, 0.0]))]);
    let path = ur5_path(&times, &xy, "writing", Some(opts.unchecked_into())).unwrap();
    let doc: PathOptions = serde_json::from_str(r#"{"robot": "ur5e", "letterHeight": 0.08, "plane": [-0.4, -0.1, 0, 0, 0, 0]}"#).unwrap();
    let core = plan_path(&Robot::UR5E, &doc.task_params(TaskKind::Writing), &doc.motion_params(), &times, &xy).unwrap();
    assert_eq!(path.joints(), core.q.iter().flatten().copied().collect::<Vec<_>>());
    assert_eq!(path.export("ros-yaml").unwrap(), doc.export(&core, "ros-yaml".parse().unwrap()).unwrap());
    // Errors carry the core's text, and the next call works.
    let bad = object(&[("rate", 1000.into())]);
    let e = message(ur5_path(&times, &xy, "writing", Some(bad.unchecked_into())).unwrap_err());
    assert!(e.contains("invalid parameter `rate`: 1000 Hz; use 1 to 125 Hz (the UR5 (CB3) controller rate)"), "{e}");
    assert!(message(ur5_ik("ur5", &[1.0; 12], None).err().expect("a bad pose is refused")).contains("invalid pose"));
    assert_eq!(ur5_fk("ur5e", &HOME, None).unwrap(), t);
}

#[test]
fn compare_with_demos_adds_promp_and_transfer_re_times() {
    use mkt_gmm::wasm::transfer::{compare_methods, compare_methods_with_demos, TransferHandle};
    let set = wave_set();
    let model = fit(&set, options(&[("k", 3.into())])).unwrap();
    let ends = model.mean(&[0.0, 5.9]).unwrap();
    let task = |extra: &[(&str, JsValue)]| {
        let src = Array::of2(&numbers(&ends[0..2]), &numbers(&ends[2..4]));
        let tar = Array::of2(&numbers(&[ends[0] + 0.3, ends[1]]), &numbers(&[ends[2], ends[3] - 0.2]));
        let mut pairs = vec![("sourceVia", JsValue::from(src)), ("targetVia", JsValue::from(tar))];
        pairs.extend(extra.iter().cloned());
        object(&pairs).unchecked_into::<mkt_gmm::wasm::TransferTaskJs>()
    };
    let rows: Array = compare_methods(&model, task(&[])).unwrap().unchecked_into();
    let names: Vec<String> = rows.iter().map(|r| get(&r, "method").as_string().unwrap()).collect();
    assert!(!names.contains(&"promp".to_string()));
    let rows: Array = compare_methods_with_demos(&model, task(&[]), &set).unwrap().unchecked_into();
    let promp = rows.iter().find(|r| get(r, "method").as_string().as_deref() == Some("promp")).expect("a promp row");
    assert!(get(&get(&promp, "metrics"), "viaErrorMax").as_f64().unwrap() < 1e-9);
    assert_eq!(get(&get(&promp, "trajectory"), "mean").unchecked_into::<Float64Array>().length(), 400);
    // Re-timing: the output times span the warped range [0, 11.8].
    let h = TransferHandle::new(&model, task(&[("targetViaTimes", numbers(&[0.0, 11.8]))])).unwrap();
    let times = h.times().unwrap();
    assert!((times[times.len() - 1] - 11.8).abs() < 1e-9);
    assert_eq!(h.trajectory().unwrap().len(), 400);
    let e = TransferHandle::new(&model, task(&[("targetViaTimes", numbers(&[0.0]))])).unwrap_err();
    assert!(message(e).contains("one new time per via-point"));
}
