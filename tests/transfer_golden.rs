//! The paper's method pinned bit for bit: `"method": "mkt", "exact": false` must reproduce the
//! result documents stored in `tests/golden/transfer/` (written by the commit named in
//! `tests/golden/README.md`, before any of the Transfer 2.0 work). Every number is compared
//! with exact f64 equality (serde_json's `float_roundtrip` makes the files bit-exact); fields
//! added to the result document since then are ignored (the golden document must be a subset).
//!
//! Each golden file holds the source model (so a change of the fitting does not move the
//! transfer's pin), the task and the result. Regenerate only after an intended change of the
//! paper mode (which should never happen): `MKT_BLESS_GOLDEN=1 cargo test --test transfer_golden -- --ignored`.

mod common;

use common::*;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, Task};
use serde_json::Value;

const CASES: [&str; 4] = ["w_case1", "c_case2", "d_mixed", "pick_box_3d"];

fn golden_path(name: &str) -> std::path::PathBuf {
    root().join("tests/golden/transfer").join(format!("{name}.json"))
}

/// The tasks, built as the transfer_letters tests build them (via-points on the source
/// reproduction, targets moved by up to ±10 % of each axis's extent, seeded).
fn make_case(name: &str) -> (Model, Value) {
    let (file, k, seed) = match name {
        "w_case1" => ("data/letters/W.json", 4, 11),
        "c_case2" => ("data/letters/C.json", 3, 12),
        "d_mixed" => ("data/letters/D.json", 4, 13),
        "pick_box_3d" => ("data/pick-place/3D-pick-box.json", 3, 14),
        _ => unreachable!(),
    };
    let model = fit(file, k);
    let path = reproduction(&model, 200);
    let via = match name {
        "w_case1" => {
            let mut v = vec![path[0].clone()];
            v.extend(interior_extrema(&path, 1).iter().map(|&i| path[i].clone()));
            v.push(path[199].clone());
            v
        }
        "d_mixed" => {
            let top = (0..200).max_by(|&a, &b| path[a][1].total_cmp(&path[b][1])).unwrap();
            vec![path[0].clone(), path[top].clone(), path[199].clone()]
        }
        _ => vec![path[0].clone(), path[199].clone()],
    };
    let (ext, _) = extent(&path);
    let target = perturb(&via, &ext, 0.1, &[], &mut rng(seed));
    let task = serde_json::json!({"samples": 100, "method": "mkt", "source_via": via, "target_via": target});
    (model, task)
}

fn result_value(model: &Model, task: &Value) -> Value {
    let t = Task::from_json(&task.to_string()).expect("task");
    let r = transfer(model, &t).expect("transfer");
    serde_json::to_value(r.to_json()).expect("result serialises")
}

/// `golden` ⊆ `actual`: every key of every golden object present and equal, arrays equal in
/// length and element-wise, numbers equal as f64 bit patterns (no tolerance).
fn assert_subset(golden: &Value, actual: &Value, at: &str) {
    match (golden, actual) {
        (Value::Object(g), Value::Object(a)) => {
            for (k, gv) in g {
                let av = a.get(k).unwrap_or_else(|| panic!("{at}.{k}: missing"));
                assert_subset(gv, av, &format!("{at}.{k}"));
            }
        }
        (Value::Array(g), Value::Array(a)) => {
            assert_eq!(g.len(), a.len(), "{at}: length");
            for (i, (gv, av)) in g.iter().zip(a).enumerate() {
                assert_subset(gv, av, &format!("{at}[{i}]"));
            }
        }
        (Value::Number(g), Value::Number(a)) => {
            let (g, a) = (g.as_f64().unwrap(), a.as_f64().unwrap());
            assert!(g.to_bits() == a.to_bits(), "{at}: golden {g:e}, now {a:e}");
        }
        _ => assert_eq!(golden, actual, "{at}"),
    }
}

#[test]
fn paper_mode_reproduces_the_golden_results_bit_for_bit() {
    for name in CASES {
        let text = std::fs::read_to_string(golden_path(name)).expect("golden file");
        let doc: Value = serde_json::from_str(&text).expect("golden JSON");
        let model = Model::from_json(&doc["model"].to_string()).expect("golden model");
        let mut task = doc["task"].clone();
        task["exact"] = Value::Bool(false);
        let actual = result_value(&model, &task);
        assert_subset(&doc["result"], &actual, name);
    }
}

/// Writes the golden files (run explicitly, see the module docs).
#[test]
#[ignore]
fn bless_golden() {
    if std::env::var_os("MKT_BLESS_GOLDEN").is_none() {
        return;
    }
    for name in CASES {
        let (model, task) = make_case(name);
        let result = result_value(&model, &task);
        let model_value: Value = serde_json::from_str(&model.to_json()).unwrap();
        let doc = serde_json::json!({"model": model_value, "task": task, "result": result});
        std::fs::write(golden_path(name), serde_json::to_string(&doc).unwrap()).unwrap();
    }
}
