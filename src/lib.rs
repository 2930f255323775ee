//! # mkt-gmm
//!
//! MKT-GMM (Motion Knowledge Transferring Gaussian Mixture Model; Ye et al., Biomimetics 2026)
//! learns a motion from a few demonstrations and adapts it to new via-points without new
//! demonstrations or retraining.
//!
//! The pipeline, one module per concept:
//!
//! 1. [`import`]: JSON, CSV and MATLAB `.mat` bytes → a validated [`demos::DemoSet`];
//! 2. [`align`] (and [`dtw`]): every demo on one time axis;
//! 3. [`gmm`]: EM over ξ = [t; x], K given or chosen by BIC; [`model`] saves and loads it;
//! 4. [`gmr`]: the reproduction ξ̂(t), Σ̂(t) and activations β_k(t);
//! 5. [`transfer`]: motion knowledge transfer to new via-points (Cases 1 and 2, Eq. 10 priors,
//!    baselines, metrics), one-shot or interactive.
//! 6. [`kinematics`]: UR5/UR5e FK and closed-form IK, continuous joint paths, URScript/ROS/CSV export.
//! 7. [`eval`]: every method on seeded perturbed tasks over demo sets (`mkt eval`).
//!
//! The core knows nothing of files, printing or JavaScript: the `mkt` binary and the WASM
//! bindings only convert.
#![warn(missing_docs, missing_debug_implementations, rust_2018_idioms)]

pub mod align;
pub mod demos;
pub mod dtw;
pub mod error;
pub mod eval;
pub mod gmm;
pub mod gmr;
pub mod import;
mod json_reason;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod transfer;
pub mod wasm;

pub use error::{Error, Result};
pub use linalg::MAX_JOINT_DIM;
