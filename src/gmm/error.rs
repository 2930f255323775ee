//! Why EM could not fit a mixture, or why a mixture is invalid.

/// Why EM could not fit a mixture, or why a mixture is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// K is zero.
    #[error("K = 0: a mixture needs at least one component; use K ≥ 1 or `auto`")]
    ZeroComponents,
    /// More components than samples.
    #[error("K = {k} is more than the {samples} samples; use a smaller K (or `auto`) or more samples")]
    TooManyComponents {
        /// Requested K.
        k: usize,
        /// Available samples.
        samples: usize,
    },
    /// Every sample of every demonstration is at the same position: there is no motion.
    #[error("every sample of every demonstration is at ({position}); the demonstrations do not move, so there is no motion to learn; record demonstrations that move")]
    NoMotion {
        /// The one position, comma-separated.
        position: String,
    },
    /// A parameter is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What is wrong and which values are allowed.
        reason: String,
    },
    /// A time bin of the time-based initialisation holds no sample.
    #[error("time-based initialisation: time bin {bin} of {k} holds no sample; use a smaller K or more samples per demo")]
    EmptyTimeBin {
        /// Bin index.
        bin: usize,
        /// Number of bins (K).
        k: usize,
    },
    /// A component lost all its weight.
    #[error("component {component} lost all its samples during EM; use a smaller K or the time-based initialisation")]
    EmptyComponent {
        /// Component index.
        component: usize,
    },
    /// A covariance is not positive definite even after regularisation.
    #[error(
        "component {component}: covariance is not positive definite; increase the regulariser (now {regularizer:e}) or use a smaller K"
    )]
    NotPositiveDefinite {
        /// Component index.
        component: usize,
        /// The regulariser in force.
        regularizer: f64,
    },
    /// The data (or the model) produced a non-finite value.
    #[error("EM produced a non-finite log-likelihood at iteration {iteration}; the data may be degenerate (all samples identical?)")]
    NonFinite {
        /// Iteration.
        iteration: usize,
    },
    /// Parts of a mixture that do not fit together.
    #[error("invalid mixture: {0}")]
    InvalidMixture(String),
}
