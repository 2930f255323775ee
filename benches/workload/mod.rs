//! Workloads shared by the criterion benches (`benches/*.rs`) and `mkt bench`
//! (`src/bin/mkt/bench.rs` includes this file), so both time exactly the same stages on the
//! same data. Everything here is built outside the timed code; nothing here reads a clock.
//!
//! - EM data: the first `demos` demonstrations of a set, aligned to `samples` per demo
//!   (the default, 7 × 1000 of the letter W, is "LASA-sized": LASA has 7 demos × 1000 samples).
//! - EM settings: the library defaults, except that the regulariser is one scalar ε added to
//!   every diagonal entry (ε = 1e-4 × the smallest per-dimension variance), because that is what
//!   scikit-learn's `reg_covar` can express; `bench/peer_bench.py` passes the same ε.
//! - Transfer tasks for Case 1 (one component per segment), Case 2 (all components in one
//!   segment) and mixed, with explicit via-point times taken from the time means.
//! - An IK path: a reproduction mapped onto the default writing plane (0.10 m tall letter, pen
//!   down, tool-down orientation), solved pose by pose on the first pose's branch.

#![allow(dead_code)] // each including crate uses a different part

use mkt_gmm::align::{align, AlignParams, Aligned};
use mkt_gmm::demos::{DemoSet, RawDemo};
use mkt_gmm::gmm::{EmParams, FitError, Gmm, Regularization, Samples};
use mkt_gmm::gmr::{linspace, Gmr};
use mkt_gmm::kinematics::ik::wrap_angle;
use mkt_gmm::kinematics::{ik, ik_branch, Pose, Robot, HOME};
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{Method, Task, TaskK};
use nalgebra::{Matrix3, Vector3};

/// The built-in letter the benchmarks use by default.
pub const DEFAULT_LETTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/letters/W.json");

/// The first `n` demos of `set` (all of them when `n` is larger).
pub fn first_demos(set: &DemoSet, n: usize) -> DemoSet {
    if n >= set.len() {
        return set.clone();
    }
    let raw = set.demos()[..n]
        .iter()
        .map(|d| RawDemo { t: Some(d.t.clone()), x: d.x.row_iter().map(|r| r.iter().copied().collect()).collect() })
        .collect();
    DemoSet::new(set.name.clone(), set.dt, raw).expect("a subset of a valid set is valid")
}

/// `set` aligned to `samples` per demo, and its samples [t, x, y(, z)].
pub fn aligned(set: &DemoSet, samples: usize) -> Result<(Aligned, Samples), FitError> {
    let a = align(set, &AlignParams { samples, dtw: false, reference: None })?;
    let s = a.samples();
    Ok((a, s))
}

/// The scalar regulariser of the benchmarks: 1e-4 × the smallest per-dimension variance.
pub fn scalar_regularizer(samples: &Samples) -> f64 {
    let (_, var) = samples.mean_and_variance();
    1e-4 * var.iter().copied().fold(f64::INFINITY, f64::min).max(1e-12)
}

/// The EM settings of the benchmarks (library defaults with [`scalar_regularizer`]).
pub fn em_params(samples: &Samples) -> EmParams {
    EmParams::default().with_regularization(Regularization::Absolute(scalar_regularizer(samples)))
}

/// A model from a fitted mixture and its alignment.
pub fn model(gmm: Gmm, aligned: &Aligned, samples: usize) -> Model {
    Model::new(gmm, (0.0, aligned.duration()), AlignParams { samples, dtw: false, reference: None }, None)
}

/// Which segmentation a benchmark task produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskCase {
    /// A via-point between every pair of consecutive components: K segments of one component.
    One,
    /// Via-points at the start and the end only: one segment holding all K components.
    Two,
    /// The first component alone, the others together (K ≥ 3).
    Mixed,
}

impl TaskCase {
    /// Name in benchmark output.
    pub fn name(self) -> &'static str {
        match self {
            Self::One => "case1",
            Self::Two => "case2",
            Self::Mixed => "mixed",
        }
    }
}

/// A transfer task on `model`: via-points on the source reproduction at times chosen for
/// `case`, each target moved by a fixed, via-dependent offset (a few percent of the size) and
/// the whole motion stretched by 20 % in x. `samples` output samples.
pub fn task(model: &Model, case: TaskCase, samples: usize) -> Task {
    let (t0, t1) = model.time_range;
    let mu: Vec<f64> = model.gmm.time_means();
    let mid = |i: usize| 0.5 * (mu[i] + mu[i + 1]);
    let times: Vec<f64> = match case {
        TaskCase::One => std::iter::once(t0).chain((0..mu.len() - 1).map(mid)).chain(std::iter::once(t1)).collect(),
        TaskCase::Two => vec![t0, t1],
        TaskCase::Mixed => vec![t0, mid(0), t1],
    };
    let gmr = Gmr::new(&model.gmm);
    let source: Vec<Vec<f64>> = times.iter().map(|&t| gmr.mean_at(t).iter().copied().collect()).collect();
    let size = source_size(&gmr, model);
    let target = source
        .iter()
        .enumerate()
        .map(|(i, p)| p.iter().enumerate().map(|(a, &v)| if a == 0 { 1.2 * v } else { v } + 0.03 * size * ((i + a) as f64).sin()).collect())
        .collect();
    Task {
        k: TaskK::Fixed(model.gmm.n_components()),
        init: mkt_gmm::gmm::Init::Time,
        seed: 0,
        samples,
        // The defaults a user gets: `auto`, exact via-points.
        method: Method::Auto,
        source_via: source,
        source_via_times: Some(times),
        target_via: target,
        target_via_times: None,
        retime: Default::default(),
        exact: None,
        scale_energy: None,
    }
}

fn source_size(gmr: &Gmr, model: &Model) -> f64 {
    let d = gmr.spatial_dim();
    let times = linspace(model.time_range.0, model.time_range.1, 200);
    let mut xs = vec![0.0; times.len() * d];
    gmr.means_into(&times, &mut xs);
    (0..d)
        .map(|a| {
            let (lo, hi) = xs.iter().skip(a).step_by(d).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            (hi - lo).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// `n` flange poses writing `model`'s reproduction on the default writing plane of
/// [`mkt_gmm::kinematics::WritingParams`]: letter centred at (−0.45, −0.10, 0) m, 0.10 m tall,
/// pen tip 0.15 m along the flange z axis, tool pointing down with pen yaw −π/2 (x and y only
/// for a 3D model).
pub fn writing_poses(model: &Model, n: usize) -> Vec<Pose> {
    let gmr = Gmr::new(&model.gmm);
    let times = linspace(model.time_range.0, model.time_range.1, n);
    let d = gmr.spatial_dim();
    let mut all = vec![0.0; n * d];
    gmr.means_into(&times, &mut all);
    // A 3D reproduction is written by its x and y.
    let xs: Vec<f64> = all.chunks_exact(d).flat_map(|p| [p[0], p[1]]).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in xs.chunks_exact(2) {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let scale = 0.10 / (hi[1] - lo[1]).max(1e-9);
    let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    // R_tcp = Rx(π) · Rz(−π/2): tool z points down.
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    let rz = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let rotation = rx * rz;
    let tcp_offset = 0.15;
    xs.chunks_exact(2)
        .map(|p| {
            let tip = Vector3::new(-0.45 + scale * (p[0] - centre[0]), -0.10 + scale * (p[1] - centre[1]), 0.0);
            // Flange = TCP · (flange → TCP)⁻¹: back along the tool z axis.
            Pose { rotation, translation: tip - tcp_offset * rotation.column(2) }
        })
        .collect()
}

/// The joint path through `poses` on `robot`: all IK branches of the first pose, the branch
/// nearest the tool-down home, kept for every pose (the locked branch policy of
/// [`mkt_gmm::kinematics::plan_path`]: only that branch's closed form is solved, `ik_branch`),
/// each joint unwrapped to the previous sample.
/// `None` if a pose has no solution on that branch.
pub fn ik_path(robot: &Robot, poses: &[Pose], out: &mut Vec<[f64; 6]>) -> Option<()> {
    out.clear();
    let first = ik(&robot.dh, poses.first()?, 0.0);
    let branch = first.iter().min_by(|a, b| distance(&a.q, &HOME).total_cmp(&distance(&b.q, &HOME))).map(|s| s.branch)?;
    let mut previous = first.branch(branch).ok()?;
    for pose in poses {
        let mut q = ik_branch(&robot.dh, pose, branch, previous[5]).ok()?;
        for (a, p) in q.iter_mut().zip(&previous) {
            *a = p + wrap_angle(*a - p);
        }
        out.push(q);
        previous = q;
    }
    Some(())
}

fn distance(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| wrap_angle(x - y).powi(2)).sum()
}
