//! Motion knowledge transfer: from a source GMM and new via-points to a target GMM
//! (paper §3.2–§3.4, Eqs. 3–14 and Appendix A; ALGORITHM.md §4–§9).
//!
//! The layout follows the pipeline. **[`paper`]** holds the published steps, in order:
//!
//! 1. [`paper::via`]: the times t_m of the source via-points, by closest approach along the
//!    source reproduction, in order (§7), or given explicitly.
//! 2. [`paper::segments`]: component k belongs to the segment (p_m, p_{m+1}) that holds its
//!    time mean; one component → Case 1, several → Case 2; an empty segment is an error naming
//!    its via-points.
//! 3. [`paper::case1`]: per-axis scale γ (Eq. 5), A_k = diag(1, γ) (Eq. 6), Σ^tar = A Σ Aᵀ
//!    (Eq. 7), κ = sign γ (Eq. 8), μ^tar = p^tar + κ λ^f 3σ^tar (Eq. 9), with the degenerate-axis
//!    time-shear.
//! 4. [`paper::case2`]: junction times β_k = β_{k+1} (Eq. 11, App. A), source pseudo
//!    via-points, the scale energy (Eqs. 12–14) per axis, the target pseudo-via chain.
//! 5. [`paper::priors`]: π^tar by Eq. 10, π = softmax(z), analytic gradient.
//! 6. [`paper::knowledge`]: the motion knowledge per component (Tables 3–5).
//!
//! Every mode moves a component by one time-preserving affine map, [`map`] (the paper's A_k of
//! Eq. 6 is its diagonal case).
//!
//! **Beyond the paper**, each a step of its own with its mathematics in `docs/`:
//! [`similarity`] (the `mkt-similarity` mode: rotation + uniform scale per segment),
//! [`split`] (a segment without a component gets one by splitting, so via-points may lie
//! anywhere), [`alignment`] (`auto`'s global least-squares similarity of the source onto the
//! via-points, in 2D then the shape-optimal one), [`auto`] (the default method: after the
//! alignment, per segment the residual shear, the diagonal A_k or the similarity),
//! [`shape_fit`] (`auto`'s exact refinement when every segment is sheared, 2D),
//! [`exact`] (`"exact": true`, the default except for `direct`: a minimum-norm shift of the
//! component means and slopes at fixed β so that the GMR passes through every via-point),
//! [`retime`] (`target_via_times` and `"retime": "arc-length"`).
//! `"method": "mkt", "exact": false` is the paper bit for bit (tests/transfer_golden.rs).
//!
//! **[`baselines`]**: what a user would otherwise try, on the same tasks: `direct` (the source
//! unchanged), the global `affine` map, and the ProMP baseline ([`baselines::promp`]).
//!
//! **Running a transfer**: [`InteractiveTransfer`] holds everything that does not depend on the
//! target positions, so moving one target via-point and re-reading the trajectory is cheap (the
//! read allocates nothing), and shares with the other transfers of its model what depends only
//! on the model and the output samples ([`source_grid`]); [`transfer`] is the one-shot form built on it (one code path for the CLI,
//! the browser and the tests); [`outcome`] runs any method, mixture or ProMP, for `compare` and
//! `eval`; [`metrics`] scores every method alike.
//!
//! **Where the paper's own steps go beyond it** (all from ALGORITHM.md): degenerate axes
//! (time-shear), the sign rule and infeasible axes of Case 2, the no-root fallback of the
//! junction, π as softmax(z), and components before the first / after the last via-point, which
//! join the first / last segment.

// Index loops over axes and components mirror the equations (x_d, γ_d,k); iterator chains
// over three parallel fixed-size arrays would hide them.
#![allow(clippy::needless_range_loop)]

pub mod alignment;
pub mod auto;
pub mod baselines;
pub mod error;
pub mod exact;
pub mod interactive;
pub mod map;
pub mod metrics;
pub mod outcome;
pub mod paper;
pub mod result;
pub mod retime;
pub mod shape_fit;
pub mod similarity;
pub mod source_grid;
pub mod split;
pub mod task;

pub use error::{TransferError, MAX_RELATIVE_REACH};
pub use interactive::InteractiveTransfer;
pub use metrics::Metrics;
pub use paper::knowledge::Knowledge;
pub use result::{ResultJson, SourceJson, TargetJson, TimedPoints, TransferResult, TransferWarning, WarningKind};
pub(crate) use task::check_reach;
pub use task::{Method, Retime, Task, TaskK};

use crate::model::Model;

/// Runs the task's method on `model`.
///
/// # Errors
/// [`TransferError`] for a task that does not fit the model (see [`Task::validate`]) or an
/// empty segment.
pub fn transfer(model: &Model, task: &Task) -> Result<TransferResult, TransferError> {
    retime::retime_result(model, task, InteractiveTransfer::new(model, task)?.result()?)
}

/// Runs `method` instead of the task's.
///
/// # Errors
/// As [`transfer`].
pub fn transfer_with(model: &Model, task: &Task, method: Method) -> Result<TransferResult, TransferError> {
    let mut t = task.clone();
    t.method = method;
    transfer(model, &t)
}
