//! The crate's error type.
//!
//! Every module that can fail on user input owns a small error enum whose messages name what is
//! wrong, where, and how to fix it (they reach users verbatim: on the CLI's stderr and as the
//! `message` of a JS `Error`). [`Error`] gathers them so that callers can use one `Result`.
//!
//! This module sits at the top of the crate: it depends on every module that fails, and none of
//! them depends on it (each returns its own error type).

use crate::demos::DemoError;
use crate::gmm::FitError;
use crate::import::ImportError;
use crate::kinematics::KinematicsError;
use crate::model::ModelError;
use crate::transfer::TransferError;

/// Any error of the MKT-GMM pipeline.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or byte buffer could not be read as demonstrations.
    #[error(transparent)]
    Import(#[from] ImportError),
    /// Demonstrations that are not usable (dimension, NaN, time stamps, too short).
    #[error(transparent)]
    Demos(#[from] DemoError),
    /// EM could not fit a mixture (bad K, bad parameters, degenerate data).
    #[error(transparent)]
    Fit(#[from] FitError),
    /// A model (JSON) that is malformed or not a valid mixture.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A transfer task that does not fit the model, or an empty segment.
    #[error(transparent)]
    Transfer(#[from] TransferError),
    /// UR kinematics, joint-path planning or export failed (unreachable, over a limit, bad parameter).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
