//! The drag sweep (issue 23; docs/continuity.md): one target via-point moved along a straight
//! line in small steps, as a browser drag does, with the target trajectory read after every
//! step, and the conditioning of the target mixture at every state.
//!
//! **Jump.** With steps of length δ = L · size / n (L the drag's length as a fraction of the
//! source's size, n steps) and target trajectories x⁽ⁱ⁾ at the output samples,
//!
//! ```text
//! jump = max_i max_s ‖x⁽ⁱ⁾_s − x⁽ⁱ⁻¹⁾_s‖ / δ
//! ```
//!
//! the largest move of any sample between two consecutive positions, in units of the cursor's
//! step: 1 for a translation of the whole curve, about the moved via-point's own weight for a
//! local deformation, and large where the result jumps.
//!
//! **Conditioning.** With σ(t) the largest standard deviation of the GMR covariance at t and
//! `size` the bounding-box diagonal of the mean,
//!
//! ```text
//! spread ratio = (max_t σ^tar(t) / size^tar) / (max_t σ^src(t) / size^src)
//! mean distance = max_k min_t ‖μ_x,k − x^tar(t)‖ / size^tar
//! ```
//!
//! Each state is read from an [`InteractiveTransfer`] moved step by step: it gives the same
//! result as a fresh transfer at the same targets (tested in `tests/transfer_continuity.rs`),
//! so the sweep measures what both the CLI and the browser show.
//!
//! **Tasks** ([`TaskKind`]): the via-points at the start, the end and the junction times of the
//! source mixture (Eq. 11; [`crate::transfer::paper::case2::junction_times`]), with their times given:
//! Case 1 (every junction: one component per segment), Case 2 (start and end only) and mixed
//! (start, the first junction, end: one Case-1 segment, then a Case-2 one).

use nalgebra::DMatrix;

use crate::gmr::Gmr;
use crate::model::Model;
use crate::transfer::metrics::bounding_diagonal;
use crate::transfer::paper::case2::junction_times;
use crate::transfer::{InteractiveTransfer, Method, Task, TransferError};

/// Which via-points a sweep task has (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// Start, every junction, end.
    Case1,
    /// Start and end.
    Case2,
    /// Start, the first junction, end.
    Mixed,
}

impl TaskKind {
    /// Every kind, in table order.
    pub const ALL: [TaskKind; 3] = [TaskKind::Case1, TaskKind::Case2, TaskKind::Mixed];

    /// Its name in tables and messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Case1 => "case 1",
            Self::Case2 => "case 2",
            Self::Mixed => "mixed",
        }
    }
}

/// Default drag length, as a fraction of the source's size.
pub const DRAG_LENGTH: f64 = 0.6;
/// Default number of steps of a drag.
pub const DRAG_STEPS: usize = 200;

/// The task of `kind` on `model` with `method`, its targets at the source via-points (`None`
/// when the mixture has too few components for the kind: Case 1 and mixed need K ≥ 2).
pub fn sweep_task(model: &Model, kind: TaskKind, method: Method, exact: Option<bool>, samples: usize) -> Option<Task> {
    let gmm = &model.gmm;
    let junctions = junction_times(gmm, &Gmr::new(gmm));
    let (t0, t1) = model.time_range;
    let mut times = vec![t0];
    match kind {
        TaskKind::Case1 => times.extend(junctions.iter().copied()),
        TaskKind::Case2 => {}
        TaskKind::Mixed => times.extend(junctions.first().copied()),
    }
    if kind != TaskKind::Case2 && junctions.is_empty() {
        return None;
    }
    times.push(t1);
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return None;
    }
    let gmr = Gmr::new(gmm);
    let via: Vec<Vec<f64>> = times.iter().map(|&t| gmr.mean_at(t).iter().copied().collect()).collect();
    let mut doc = serde_json::json!({"k": gmm.n_components(), "samples": samples, "method": method, "source_via": via, "source_via_times": times, "target_via": via});
    if let Some(e) = exact {
        doc["exact"] = serde_json::Value::Bool(e);
    }
    Some(Task::from_json(&doc.to_string()).expect("a sweep task is a valid task document"))
}

/// One drag: via-point `via` moved from its target in `task` along the unit vector
/// `direction` by `length` × size in `steps` steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Drag {
    /// The via-point dragged.
    pub via: usize,
    /// The direction (normalised here).
    pub direction: Vec<f64>,
    /// Length as a fraction of the source's size.
    pub length: f64,
    /// Number of steps.
    pub steps: usize,
}

/// What one drag measured (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DragFigures {
    /// The largest jump, in units of the cursor's step.
    pub jump: f64,
    /// The step (1..=steps) where it happened.
    pub jump_step: usize,
    /// The largest spread ratio over the states (NaN when not measured).
    pub spread_ratio: f64,
    /// The largest mean distance over the states (NaN when not measured).
    pub mean_distance: f64,
    /// The largest via error over the states, as a fraction of the size (NaN when not measured).
    pub via_error: f64,
}

pub use crate::transfer::metrics::relative_spread;

/// max_k of the distance of component k's spatial mean from the closest sample of `mean`, over
/// its size.
pub fn mean_distance(gmm: &crate::gmm::Gmm, mean: &DMatrix<f64>) -> f64 {
    let size = bounding_diagonal(mean);
    let d = mean.ncols();
    gmm.means()
        .iter()
        .map(|mu| {
            (0..mean.nrows()).map(|i| (0..d).map(|a| (mu[1 + a] - mean[(i, a)]).powi(2)).sum::<f64>()).fold(f64::INFINITY, f64::min).sqrt()
        })
        .fold(0.0, f64::max)
        / size
}

/// Runs `drag` on `task` over `model`. With `measure_every` = n > 0, the spread ratio, mean
/// distance and via error of the first state, of every n-th and of the last are measured too
/// (a full result per measured state; 1 measures every state).
///
/// # Errors
/// The first [`TransferError`] of a state (the task, or a target along the drag).
pub fn drag(model: &Model, task: &Task, drag: &Drag, measure_every: usize) -> Result<DragFigures, TransferError> {
    let mut session = InteractiveTransfer::new(model, task)?;
    let d = session.dim();
    let source = model.reproduce(task.samples);
    let size = bounding_diagonal(&source.mean);
    let source_spread = relative_spread(&source);
    let norm = drag.direction.iter().map(|v| v * v).sum::<f64>().sqrt();
    let step = drag.length * size / drag.steps as f64;
    let start = task.target_via[drag.via].clone();
    let n = session.n_samples();
    let (mut previous, mut current) = (vec![0.0; n * d], vec![0.0; n * d]);
    session.trajectory_into(&mut previous)?;
    let mut out = DragFigures { jump: 0.0, jump_step: 0, spread_ratio: f64::NAN, mean_distance: f64::NAN, via_error: f64::NAN };
    let measure = |session: &InteractiveTransfer, out: &mut DragFigures| -> Result<(), TransferError> {
        let r = session.result()?;
        // The largest so far, NaN once any state is NaN (f64::max would drop it).
        let worst = |a: f64, b: f64| if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) };
        out.spread_ratio = worst(out.spread_ratio, relative_spread(&r.target_trajectory) / source_spread);
        out.mean_distance = worst(out.mean_distance, mean_distance(&r.target, &r.target_trajectory.mean));
        out.via_error = worst(out.via_error, r.metrics.via_error_max / size);
        Ok(())
    };
    if measure_every > 0 {
        out.spread_ratio = 0.0;
        out.mean_distance = 0.0;
        out.via_error = 0.0;
        measure(&session, &mut out)?;
    }
    let mut target = start.clone();
    for i in 1..=drag.steps {
        for a in 0..d {
            target[a] = start[a] + i as f64 * step * drag.direction[a] / norm;
        }
        session.set_target(drag.via, &target)?;
        session.trajectory_into(&mut current)?;
        let moved = current
            .chunks_exact(d)
            .zip(previous.chunks_exact(d))
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
            / step;
        // A NaN move (never expected: the transfer refuses non-finite results) counts as a jump.
        if moved.is_nan() || moved > out.jump {
            out.jump = moved;
            out.jump_step = i;
        }
        if measure_every > 0 && (i % measure_every == 0 || i == drag.steps) {
            measure(&session, &mut out)?;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    Ok(out)
}

/// Unit directions of a sweep: `count` angles evenly spread in the plane (z = 0 in 3D), and
/// in 3D one vertical direction more.
pub fn directions(d: usize, count: usize) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = (0..count)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / count as f64 + 0.3;
            let mut v = vec![a.cos(), a.sin()];
            v.resize(d, 0.0);
            v
        })
        .collect();
    if d == 3 {
        out.push(vec![0.0, 0.0, 1.0]);
    }
    out
}
