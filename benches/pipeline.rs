//! The stages after EM, on a model of the letter W (first 7 demos, 1000 samples each):
//! GMR of 1000 samples (K = 8), one full transfer for Case 1, Case 2 and mixed (K = 6:
//! segmentation, μ, Σ, the Eq. 10 π optimisation, both reproductions and the metrics), the
//! interactive update (one target via-point moved, then the GMR mean at 1000 samples, K = 8),
//! and a UR5 IK path of 1000 writing poses. Data: `benches/workload/mod.rs`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use mkt_gmm::gmm::em;
use mkt_gmm::gmr::{linspace, Gmr};
use mkt_gmm::kinematics::Robot;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, InteractiveTransfer};

mod workload;

use workload::TaskCase;

fn model(k: usize) -> Model {
    let bytes = std::fs::read(workload::DEFAULT_LETTER).expect("data/letters/W.json");
    let set = mkt_gmm::import::import_bytes("W.json", &bytes).expect("the built-in letter imports");
    let set = workload::first_demos(&set, 7);
    let (aligned, samples) = workload::aligned(&set, 1000).expect("aligns");
    let (gmm, _) = em::fit(&samples, k, &workload::em_params(&samples)).expect("fits");
    workload::model(gmm, &aligned, 1000)
}

fn stages(c: &mut Criterion) {
    let m8 = model(8);
    let times = linspace(m8.time_range.0, m8.time_range.1, 1000);
    c.bench_function("gmr_1000_k8_full", |b| b.iter(|| black_box(Gmr::new(black_box(&m8.gmm)).predict(black_box(&times)))));
    let mut means = vec![0.0; 2000];
    c.bench_function("gmr_1000_k8_means", |b| {
        b.iter(|| {
            Gmr::new(black_box(&m8.gmm)).means_into(black_box(&times), &mut means);
            black_box(&means);
        })
    });

    let m6 = model(6);
    for case in [TaskCase::One, TaskCase::Two, TaskCase::Mixed] {
        let task = workload::task(&m6, case, 1000);
        transfer(&m6, &task).expect("the benchmark task transfers");
        c.bench_function(&format!("transfer_{}_k6", case.name()), |b| b.iter(|| black_box(transfer(black_box(&m6), black_box(&task)))));
    }

    let task = workload::task(&m8, TaskCase::Mixed, 1000);
    let mut engine = InteractiveTransfer::new(&m8, &task).expect("the benchmark task transfers");
    let mut out = vec![0.0; engine.n_samples() * engine.dim()];
    let moved = task.target_via[1].clone();
    let mut step = 0usize;
    c.bench_function("interactive_update_k8_1000", |b| {
        b.iter(|| {
            step += 1;
            let a = step as f64 * 0.1;
            let p = [moved[0] + 0.5 * a.cos(), moved[1] + 0.5 * a.sin()];
            engine.set_target(1, &p).expect("finite");
            engine.trajectory_into(&mut out).expect("n × D");
            black_box(&out);
        })
    });

    let poses = workload::writing_poses(&m8, 1000);
    let mut path = Vec::with_capacity(1000);
    workload::ik_path(&Robot::UR5, &poses, &mut path).expect("the writing poses are reachable");
    c.bench_function("ik_path_1000_ur5", |b| b.iter(|| black_box(workload::ik_path(&Robot::UR5, black_box(&poses), &mut path))));
}

criterion_group!(benches, stages);
criterion_main!(benches);
