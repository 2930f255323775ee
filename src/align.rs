//! Temporal alignment of demonstrations (paper §2.1: "demonstrations are temporally aligned";
//! ALGORITHM.md §1).
//!
//! Every demo is resampled to N samples on one time axis t ∈ [0, T], T the mean duration of
//! the demos (linear time normalisation: sample i of demo d sits at t_i = i T / (N − 1), and
//! its position is the linear interpolation of the demo at the same fraction of its own
//! duration). Optionally, demos recorded by hand are first warped onto a reference demo by
//! dynamic time warping ([`crate::dtw`]).

use nalgebra::DMatrix;

use crate::demos::{Demo, DemoSet};
use crate::gmm::{FitError, Samples};

/// Default number of samples per aligned demo.
pub const DEFAULT_SAMPLES: usize = 200;

/// Most samples per aligned demo.
pub const MAX_SAMPLES: usize = 1_000_000;

/// How demonstrations are aligned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AlignParams {
    /// Samples per demo after resampling (N).
    pub samples: usize,
    /// Warp every demo onto a reference by DTW before resampling.
    pub dtw: bool,
    /// The DTW reference demo; `None` picks the demo of median duration.
    pub reference: Option<usize>,
}

impl Default for AlignParams {
    fn default() -> Self {
        Self { samples: DEFAULT_SAMPLES, dtw: false, reference: None }
    }
}

/// Demonstrations on one common time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Aligned {
    /// The common time axis, N values over [0, T].
    pub time: Vec<f64>,
    /// One `N × D` matrix per demo.
    pub demos: Vec<DMatrix<f64>>,
}

impl Aligned {
    /// Duration T of the common axis.
    pub fn duration(&self) -> f64 {
        self.time.last().copied().unwrap_or(0.0)
    }

    /// Spatial dimension D.
    pub fn dim(&self) -> usize {
        self.demos[0].ncols()
    }

    /// All samples as rows [t, x, y(, z)], demo after demo.
    pub fn samples(&self) -> Samples {
        let dim = 1 + self.dim();
        let mut data = Vec::with_capacity(self.demos.len() * self.time.len() * dim);
        for demo in &self.demos {
            for (i, &t) in self.time.iter().enumerate() {
                data.push(t);
                data.extend(demo.row(i).iter());
            }
        }
        Samples::new(dim, data).expect("aligned demos are finite with 1 + D columns")
    }

    /// The mean of the aligned demos at each sample, `N × D`.
    pub fn mean_demo(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.time.len(), self.dim());
        for d in &self.demos {
            m += d;
        }
        m / self.demos.len() as f64
    }
}

/// Aligns a demo set.
///
/// # Errors
/// [`FitError::InvalidParameter`] for `samples` outside `2..=`[`MAX_SAMPLES`] or a reference
/// index out of range.
pub fn align(set: &DemoSet, params: &AlignParams) -> Result<Aligned, FitError> {
    let n = params.samples;
    if !(2..=MAX_SAMPLES).contains(&n) {
        return Err(FitError::InvalidParameter { name: "samples", reason: format!("{n} is outside 2..={MAX_SAMPLES}") });
    }
    if let Some(r) = params.reference {
        if r >= set.len() {
            return Err(FitError::InvalidParameter {
                name: "reference",
                reason: format!("demo {r} does not exist; the set has {} demos (0-based)", set.len()),
            });
        }
    }
    let duration = set.demos().iter().map(Demo::duration).sum::<f64>() / set.len() as f64;
    let time = crate::gmr::linspace(0.0, duration, n);
    let demos = if params.dtw {
        crate::dtw::align_to_reference(set, params.reference, n)
    } else {
        set.demos().iter().map(|d| d.resampled(n)).collect()
    };
    Ok(Aligned { time, demos })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos::RawDemo;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn demos_of_different_lengths_and_durations_share_one_axis() {
        let a = RawDemo { t: Some(vec![0.0, 1.0, 2.0]), x: vec![vec![0.0, 0.0], vec![1.0, 2.0], vec![2.0, 4.0]] };
        let b = RawDemo { t: Some(vec![10.0, 14.0]), x: vec![vec![0.0, 0.0], vec![2.0, 4.0]] };
        let set = DemoSet::new("s", None, vec![a, b]).unwrap();
        let al = align(&set, &AlignParams { samples: 5, ..Default::default() }).unwrap();
        assert_eq!(al.time, vec![0.0, 0.75, 1.5, 2.25, 3.0]); // mean duration (2 + 4) / 2
        for d in &al.demos {
            assert_eq!(d.nrows(), 5);
            assert!((d[(2, 0)] - 1.0).abs() < 1e-12 && (d[(4, 1)] - 4.0).abs() < 1e-12);
        }
        assert!(align(&set, &AlignParams { samples: 1, ..Default::default() }).is_err());
    }
}
