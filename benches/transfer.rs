//! Cost of one interactive move: `InteractiveTransfer::set_target` (maps, Case-2 scale energy,
//! Eq. 10 priors) plus `trajectory_into` (GMR mean at 1000 samples), on the letter W fitted with
//! K = 8 and five via-points (segments of two components: Case 2), and the one-shot
//! `transfer`, with and without the exact via-point refinement. Plain `std::time::Instant` timing (native only), no harness: run with
//! `cargo bench --bench transfer` (or `--profile test` for a quicker, pessimistic build).

use std::time::Instant;

use mkt_gmm::gmm::KChoice;
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::{transfer, InteractiveTransfer, Task};

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/letters/W.json");
    let set = import_bytes("W.json", &std::fs::read(path).expect("data/letters/W.json")).expect("W");
    for (k, exact) in [(4usize, false), (4, true), (8, false), (8, true)] {
        let (model, _) = Model::fit(&set, &FitParams { k: KChoice::Fixed(k), ..FitParams::default() }).expect("fit");
        let path: Vec<Vec<f64>> = model.reproduce(200).mean.row_iter().map(|r| r.iter().copied().collect()).collect();
        let mut via = vec![path[0].clone()];
        via.extend((1..199).filter(|&i| (path[i][1] - path[i - 1][1]) * (path[i + 1][1] - path[i][1]) < 0.0).map(|i| path[i].clone()));
        via.push(path[199].clone());
        let doc = serde_json::json!({"samples": 1000, "method": "mkt", "exact": exact, "source_via": via, "target_via": via});
        let task = Task::from_json(&doc.to_string()).expect("task");
        let mut it = InteractiveTransfer::new(&model, &task).expect("transfer");
        let mut out = vec![0.0; it.n_samples() * it.dim()];
        let moves = 2000;
        let start = Instant::now();
        for i in 0..moves {
            let a = i as f64 * 0.01;
            it.set_target(2, &[via[2][0] + a.sin(), via[2][1] + a.cos()]).expect("move");
            it.trajectory_into(&mut out).expect("trajectory");
        }
        let per_move = start.elapsed().as_secs_f64() * 1e6 / moves as f64;
        let start = Instant::now();
        for _ in 0..moves {
            it.trajectory_into(&mut out).expect("trajectory");
        }
        let per_traj = start.elapsed().as_secs_f64() * 1e6 / moves as f64;
        let start = Instant::now();
        for i in 0..moves {
            let a = i as f64 * 0.01;
            it.set_target(2, &[via[2][0] + a.sin(), via[2][1] + a.cos()]).expect("move");
        }
        let per_set = start.elapsed().as_secs_f64() * 1e6 / moves as f64;
        let start = Instant::now();
        let runs = 20;
        for _ in 0..runs {
            std::hint::black_box(transfer(&model, &task).expect("transfer"));
        }
        let one_shot = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
        println!(
            "W, K = {k}, exact {exact}, {} via-points, {} pseudo, 1000 samples: move + trajectory {per_move:.1} µs, set_target alone {per_set:.1} µs, trajectory alone {per_traj:.1} µs, one-shot transfer {one_shot:.2} ms",
            via.len(),
            it.n_pseudo()
        );
    }
}
