//! Demonstrations: sampled paths `(t_n, x_n)`, `x_n ∈ R^D` with D = 2 (handwriting) or
//! D = 3 (pick-and-place) (ALGORITHM.md §1).
//!
//! A [`DemoSet`] is validated once, when it is built: every demo has the same D, at least two
//! samples, finite values, strictly increasing times and a positive duration. Everything
//! downstream (alignment, EM, transfer) can then trust it.

use nalgebra::DMatrix;

/// Fewest samples a demonstration may have.
pub const MIN_SAMPLES_PER_DEMO: usize = 2;

/// Why a set of demonstrations is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// The set holds no demonstration at all.
    #[error("no demonstrations were given; give at least one demonstration")]
    Empty,
    /// The spatial dimension is not 2 or 3.
    #[error("demo {demo}: points have {dim} coordinates; MKT-GMM works on 2D (x, y) or 3D (x, y, z) positions")]
    UnsupportedDimension {
        /// Index of the demo (0-based).
        demo: usize,
        /// Its dimension.
        dim: usize,
    },
    /// Two demos have different dimensions.
    #[error("demo {demo} has {dim} coordinates per point but demo 0 has {expected}; every demo must have the same dimension")]
    MixedDimensions {
        /// Index of the offending demo.
        demo: usize,
        /// Its dimension.
        dim: usize,
        /// The dimension of demo 0.
        expected: usize,
    },
    /// A point row has the wrong number of coordinates.
    #[error(
        "demo {demo}, sample {sample}: point has {got} coordinates, expected {expected}; every point of a demo must have the same length"
    )]
    RaggedPoint {
        /// Demo index.
        demo: usize,
        /// Sample index.
        sample: usize,
        /// Coordinates found.
        got: usize,
        /// Coordinates expected.
        expected: usize,
    },
    /// Too few samples.
    #[error("demo {demo} has {samples} sample(s); a demonstration needs at least {MIN_SAMPLES_PER_DEMO}")]
    TooShort {
        /// Demo index.
        demo: usize,
        /// Its sample count.
        samples: usize,
    },
    /// `t` and `x` differ in length.
    #[error("demo {demo}: {times} time stamps for {points} points; give one time per point or omit `t`")]
    TimeLengthMismatch {
        /// Demo index.
        demo: usize,
        /// Number of time stamps.
        times: usize,
        /// Number of points.
        points: usize,
    },
    /// A NaN or infinite value.
    #[error("demo {demo}, sample {sample}: {field} is {value}; remove or interpolate non-finite samples")]
    NonFinite {
        /// Demo index.
        demo: usize,
        /// Sample index.
        sample: usize,
        /// `"t"`, `"x"`, `"y"` or `"z"`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Times that do not increase.
    #[error("demo {demo}, sample {sample}: time {time} does not come after {previous}; times must be strictly increasing (sort the samples and drop duplicates)")]
    TimeNotIncreasing {
        /// Demo index.
        demo: usize,
        /// Sample index.
        sample: usize,
        /// Its time.
        time: f64,
        /// The time of the previous sample.
        previous: f64,
    },
    /// The sampling period is not a positive finite number.
    #[error("dt is {0}; the sampling period must be a positive number of seconds (or null)")]
    BadDt(f64),
}

/// One demonstration: `n` time stamps and an `n × D` matrix of positions (row `i` is sample `i`).
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// Time stamps, strictly increasing, in the demo's own units (seconds, or sample index).
    pub t: Vec<f64>,
    /// Positions, `n × D`, one row per sample.
    pub x: DMatrix<f64>,
}

impl Demo {
    /// The demo resampled at `n` points evenly spread over its own duration (linear
    /// interpolation between the recorded samples).
    pub fn resampled(&self, n: usize) -> DMatrix<f64> {
        let (t0, dur) = (self.t[0], self.duration());
        let dim = self.dim();
        let mut out = DMatrix::zeros(n, dim);
        let mut j = 0;
        for i in 0..n {
            let target = t0 + dur * if n > 1 { i as f64 / (n - 1) as f64 } else { 0.0 };
            while j + 2 < self.len() && self.t[j + 1] < target {
                j += 1;
            }
            let (ta, tb) = (self.t[j], self.t[j + 1]);
            let w = ((target - ta) / (tb - ta)).clamp(0.0, 1.0);
            for d in 0..dim {
                out[(i, d)] = (1.0 - w) * self.x[(j, d)] + w * self.x[(j + 1, d)];
            }
        }
        out
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` when the demo has no sample (never the case in a validated [`DemoSet`]).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Spatial dimension D.
    pub fn dim(&self) -> usize {
        self.x.ncols()
    }

    /// Duration `t_last − t_first`.
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }
}

/// A validated set of demonstrations of one task.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSet {
    /// A name for the set (the letter, the file stem).
    pub name: String,
    /// Sampling period in seconds, when the source records one.
    pub dt: Option<f64>,
    demos: Vec<Demo>,
    dim: usize,
}

/// A demonstration as it comes out of a file, before validation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawDemo {
    /// Optional time stamps; without them the time is `index · dt` (or the sample index).
    pub t: Option<Vec<f64>>,
    /// Points, one `Vec` of D coordinates per sample.
    pub x: Vec<Vec<f64>>,
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

impl DemoSet {
    /// Validates raw demonstrations and builds the set.
    ///
    /// Missing time stamps become `i · dt` when `dt` is given, the sample index `i` otherwise
    /// (the PbDlib letters store no time).
    ///
    /// # Errors
    /// A [`DemoError`] naming the first demo and sample that is not usable.
    pub fn new(name: impl Into<String>, dt: Option<f64>, raw: Vec<RawDemo>) -> Result<Self, DemoError> {
        if let Some(dt) = dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(DemoError::BadDt(dt));
            }
        }
        if raw.is_empty() {
            return Err(DemoError::Empty);
        }
        let expected = raw[0].x.first().map_or(0, Vec::len);
        let mut demos = Vec::with_capacity(raw.len());
        for (d, demo) in raw.into_iter().enumerate() {
            let n = demo.x.len();
            if n < MIN_SAMPLES_PER_DEMO {
                return Err(DemoError::TooShort { demo: d, samples: n });
            }
            let dim = demo.x[0].len();
            if !(2..=3).contains(&dim) {
                return Err(DemoError::UnsupportedDimension { demo: d, dim });
            }
            if dim != expected {
                return Err(DemoError::MixedDimensions { demo: d, dim, expected });
            }
            let mut x = DMatrix::zeros(n, dim);
            for (i, p) in demo.x.iter().enumerate() {
                if p.len() != dim {
                    return Err(DemoError::RaggedPoint { demo: d, sample: i, got: p.len(), expected: dim });
                }
                for (a, &v) in p.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(DemoError::NonFinite { demo: d, sample: i, field: AXIS_NAMES[a], value: v });
                    }
                    x[(i, a)] = v;
                }
            }
            let t = match demo.t {
                Some(t) => {
                    if t.len() != n {
                        return Err(DemoError::TimeLengthMismatch { demo: d, times: t.len(), points: n });
                    }
                    t
                }
                None => (0..n).map(|i| i as f64 * dt.unwrap_or(1.0)).collect(),
            };
            for (i, &ti) in t.iter().enumerate() {
                if !ti.is_finite() {
                    return Err(DemoError::NonFinite { demo: d, sample: i, field: "t", value: ti });
                }
                if i > 0 && ti <= t[i - 1] {
                    return Err(DemoError::TimeNotIncreasing { demo: d, sample: i, time: ti, previous: t[i - 1] });
                }
            }
            demos.push(Demo { t, x });
        }
        Ok(Self { name: name.into(), dt, demos, dim: expected })
    }

    /// The demonstrations.
    pub fn demos(&self) -> &[Demo] {
        &self.demos
    }

    /// Spatial dimension D (2 or 3).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of demonstrations.
    pub fn len(&self) -> usize {
        self.demos.len()
    }

    /// Always `false`: a validated set holds at least one demo.
    pub fn is_empty(&self) -> bool {
        self.demos.is_empty()
    }

    /// Total number of samples over all demos.
    pub fn total_samples(&self) -> usize {
        self.demos.iter().map(Demo::len).sum()
    }

    /// Joins several sets (for example one CSV file per demo) into one.
    ///
    /// # Errors
    /// [`DemoError::Empty`] for no set, [`DemoError::MixedDimensions`] when their D differ.
    pub fn concat(name: impl Into<String>, sets: Vec<DemoSet>) -> Result<Self, DemoError> {
        let first = sets.first().ok_or(DemoError::Empty)?;
        let (dim, dt) = (first.dim, first.dt);
        let mut demos = Vec::new();
        for set in sets {
            if set.dim != dim {
                return Err(DemoError::MixedDimensions { demo: demos.len(), dim: set.dim, expected: dim });
            }
            demos.extend(set.demos);
        }
        Ok(Self { name: name.into(), dt, demos, dim })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn raw(points: &[[f64; 2]]) -> RawDemo {
        RawDemo { t: None, x: points.iter().map(|p| p.to_vec()).collect() }
    }

    #[test]
    fn missing_time_becomes_sample_index_or_dt_multiples() {
        let set = DemoSet::new("a", None, vec![raw(&[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])]).unwrap();
        assert_eq!(set.demos()[0].t, vec![0.0, 1.0, 2.0]);
        let set = DemoSet::new("a", Some(0.5), vec![raw(&[[0.0, 0.0], [1.0, 1.0]])]).unwrap();
        assert_eq!(set.demos()[0].t, vec![0.0, 0.5]);
    }

    #[test]
    fn rejects_each_kind_of_bad_demo() {
        assert_eq!(DemoSet::new("a", None, vec![]), Err(DemoError::Empty));
        assert!(matches!(DemoSet::new("a", None, vec![raw(&[[0.0, 0.0]])]), Err(DemoError::TooShort { .. })));
        let nan = raw(&[[0.0, f64::NAN], [1.0, 1.0]]);
        assert!(matches!(DemoSet::new("a", None, vec![nan]), Err(DemoError::NonFinite { field: "y", .. })));
        let unsorted = RawDemo { t: Some(vec![0.0, 0.0]), ..raw(&[[0.0, 0.0], [1.0, 1.0]]) };
        assert!(matches!(DemoSet::new("a", None, vec![unsorted]), Err(DemoError::TimeNotIncreasing { .. })));
        let d1 = RawDemo { t: None, x: vec![vec![0.0], vec![1.0]] };
        assert!(matches!(DemoSet::new("a", None, vec![d1]), Err(DemoError::UnsupportedDimension { dim: 1, .. })));
        let d3 = RawDemo { t: None, x: vec![vec![0.0; 3], vec![1.0; 3]] };
        let mixed = DemoSet::new("a", None, vec![raw(&[[0.0, 0.0], [1.0, 1.0]]), d3]);
        assert!(matches!(mixed, Err(DemoError::MixedDimensions { demo: 1, .. })));
        assert!(matches!(DemoSet::new("a", Some(0.0), vec![raw(&[[0.0, 0.0], [1.0, 1.0]])]), Err(DemoError::BadDt(_))));
    }
}
