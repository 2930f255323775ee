//! Gaussian mixture models on the joint vector ξ = [t; x] ∈ R^{1+D} (ALGORITHM.md §1–§2).
//!
//! A [`Gmm`] is `Θ = {π_k, μ_k, Σ_k}`, k = 1..K, with full covariances. Components are always
//! kept sorted by their time mean μ_t,k: the paper's index k is a position in time.
//!
//! - [`em`]: EM fitting (paper Table 2, steps 1–2), time-based or k-means++ initialisation.
//! - [`select`]: the number of components K, given or chosen by BIC.
//!
//! This file only names the parts: the mixture and its samples (`mixture.rs`), the error
//! (`error.rs`); each part imports the others directly, never through here.

pub mod em;
mod error;
pub mod init;
mod mixture;
mod pass;
pub mod select;

pub use em::{fit, fit_with_progress, EmParams, EmProgress, EmReport, Init, Regularization};
pub use error::FitError;
pub use mixture::{Gmm, Samples, PRIOR_SUM_TOLERANCE};
pub use select::{fit_auto_k, select_k, select_k_exhaustive, KChoice, KScore};
