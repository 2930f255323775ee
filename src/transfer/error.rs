//! Why a transfer task cannot be run: every message names the field or via-point and the fix.

/// Why a transfer task cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TransferError {
    /// Not JSON of the task schema.
    #[error("task JSON, line {line}, column {column}: {reason}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// A task field with a bad value.
    #[error("task: `{field}` {reason}")]
    InvalidField {
        /// The field.
        field: &'static str,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// Fewer than two via-points.
    #[error("task: {count} source via-point(s); give at least two (the start and the end)")]
    TooFewViaPoints {
        /// How many were given.
        count: usize,
    },
    /// Source and target via-point counts differ.
    #[error("task: {source_count} source via-points but {target_count} target via-points; give one target per source via-point")]
    ViaCountMismatch {
        /// Source count.
        source_count: usize,
        /// Target count.
        target_count: usize,
    },
    /// A via-point with the wrong number of coordinates.
    #[error("task: {list}[{index}] has {got} coordinates but the model is {expected}D; give [x, y{}] points", if *.expected == 3 { ", z" } else { "" })]
    WrongDimension {
        /// `source_via` or `target_via`.
        list: &'static str,
        /// Via-point index.
        index: usize,
        /// Coordinates given.
        got: usize,
        /// The model's D.
        expected: usize,
    },
    /// A NaN or infinite coordinate or time.
    #[error("task: {list}[{index}] holds {value}, which is not a finite number")]
    NonFinite {
        /// `source_via`, `target_via` or `source_via_times`.
        list: &'static str,
        /// Via-point index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A target via-point so far from the source via-points, relative to their size, that the
    /// transferred covariances (scaled by the square of the similarity) would lose all
    /// precision in double arithmetic.
    #[error(
        "task: target_via[{index}] is {distance:.3e} from the source via-points, more than {MAX_RELATIVE_REACH:e} times their size ({size:.3e}); \
         give target via-points at the motion's own scale (in the demonstrations' units)"
    )]
    TooFar {
        /// Via-point index.
        index: usize,
        /// Its distance from the centroid of the source via-points.
        distance: f64,
        /// The diagonal of the source via-points' bounding box.
        size: f64,
    },
    /// Explicit via-point times that do not increase.
    #[error("task: source_via_times[{index}] = {time} does not come after {previous}; via-point times must increase strictly")]
    TimesNotIncreasing {
        /// Index.
        index: usize,
        /// Its time.
        time: f64,
        /// The previous time.
        previous: f64,
    },
    /// More via-points than the source reproduction can place in order.
    #[error("task: {count} via-points cannot be placed in order along the source reproduction; give fewer via-points or explicit source_via_times")]
    TooManyViaPoints {
        /// How many were given.
        count: usize,
    },
    /// A segment between two via-points that holds no component.
    #[error(
        "segment {segment} between via-point {via_before} (t = {t_before:.4}) and via-point {via_after} (t = {t_after:.4}) holds no \
         Gaussian component, so it cannot be adapted; remove one of these via-points, move it, or use a larger K"
    )]
    EmptySegment {
        /// Segment index.
        segment: usize,
        /// Via-point before it.
        via_before: usize,
        /// Via-point after it.
        via_after: usize,
        /// Its time.
        t_before: f64,
        /// Its time.
        t_after: f64,
    },
    /// A given via-point time outside the model's time range.
    #[error(
        "task: source_via_times[{index}] = {time} lies outside the model's time range [{start}, {end}]; give times within it, or omit \
         source_via_times to find them along the motion"
    )]
    ViaTimeOutsideRange {
        /// Index of the time.
        index: usize,
        /// The time given.
        time: f64,
        /// Start of the model's time range.
        start: f64,
        /// End of the model's time range.
        end: f64,
    },
    /// Two source via-points that land on the same place of the source motion.
    #[error(
        "task: source via-points {first} and {} both lie closest to the source motion at t = {time:.4}, so the segment between them \
         is empty; move one of them apart along the motion, or give source_via_times",
        first + 1
    )]
    ViaPointsAtSameTime {
        /// The first of the two.
        first: usize,
        /// Their time.
        time: f64,
    },
    /// A via-point index out of range (interactive API).
    #[error("via-point index {index} is out of range; the task has {count} via-points")]
    IndexOutOfRange {
        /// Index given.
        index: usize,
        /// Number of via-points.
        count: usize,
    },
    /// A buffer of the wrong length (interactive API).
    #[error("buffer of {got} values given; {expected} are needed ({what})")]
    BufferLength {
        /// Values needed.
        expected: usize,
        /// Values given.
        got: usize,
        /// What the buffer is for.
        what: &'static str,
    },
    /// A method that learns from the demos, run on a model alone.
    #[error(
        "method \"{method}\" learns from the demonstrations, which a model JSON does not hold; give the demos (`mkt transfer --demos`, \
         `mkt compare --demos`, or compareMethodsWithDemos in WASM), or pick another method"
    )]
    NeedsDemos {
        /// The method's name.
        method: &'static str,
    },
    /// A method without a target mixture, asked for one (an interactive transfer, a model).
    #[error(
        "method \"{method}\" gives a trajectory, not a target mixture, so it cannot run as an interactive transfer nor give a target \
         model; run it with `mkt transfer` (without --model-out), `mkt compare`, `mkt batch` or compareMethods in WASM, or pick a \
         mixture method"
    )]
    NoMixture {
        /// The method's name.
        method: &'static str,
    },
    /// The target mixture came out invalid (a bug; please report the task).
    #[error("the transferred mixture is invalid ({0}); please report this task")]
    InvalidTarget(String),
}

/// How far a target via-point may be from the source via-points' centroid, in multiples of
/// their bounding-box diagonal ([`TransferError::TooFar`]). A segment's similarity scales
/// covariances by the square of its factor: beyond 10¹², next to a time variance of order 1,
/// their condition number passes 10²⁴ and the target mixture's factorisation loses all
/// meaning (a target at 10¹² on the letter C, 9·10¹⁰ times its via-points' size, transfers
/// with finite outputs: the bad-input catalogue's `via-1e12`).
pub const MAX_RELATIVE_REACH: f64 = 1e12;
