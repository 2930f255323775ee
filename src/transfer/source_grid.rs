//! What a transfer needs of its source mixture on its output samples, computed once per
//! (mixture, time range, sample count) and shared by every [`super::InteractiveTransfer`] of
//! that model through an [`Arc`] (issue 25: 10 000 prepared transfers of one model hold one
//! copy, not 10 000).
//!
//! None of it depends on the via-points or the targets: the output times t_i (evenly over the
//! model's time range), the source GMR mean x(t_i), each component's time mean μ_t,k, time
//! variance s_k = Σ_tt,k, spatial mean and GMR slope Σ_st,k / s_k, the constant −½ (ln 2π + ln s_k)
//! of ln N(t; μ_t,k, s_k), and the scaled activations
//!
//! ```text
//! a_k(t_i) = N(t_i; μ_t,k, s_k) / max_j N(t_i; μ_t,j, s_j)        (n × K, in log space: never all 0)
//! ```
//!
//! of the GMR mean (Eq. 15: β_k(t) = π_k a_k(t) / Σ_j π_j a_j(t); the time marginals are not
//! changed by a transfer, so only π moves them). A trajectory read is then K + K·D
//! multiply-adds a sample, no exponential.
//!
//! [`TransferCache`] is the [`Model`](crate::model::Model)'s store of these grids. It keeps the
//! [`CACHED_GRIDS`] most recently used ones, each keyed by its content (the mixture compared
//! value by value, the time range and the sample count), so a model whose `gmm` is replaced
//! after a transfer never serves a stale grid. A transfer whose source was split
//! ([`super::split`]) uses a grid of the split mixture, found in (or added to) the same store;
//! transfers of different models share nothing.

use std::sync::{Arc, Mutex};

use super::map::{Vec3, MAX_D};
use crate::gmm::Gmm;
use crate::gmr::{linspace, Gmr};
use crate::linalg::LN_2PI;

/// A component's time mean, spatial mean and GMR slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// μ_t,k.
    pub mu_t: f64,
    /// The spatial part of μ_k.
    pub mu_s: Vec3,
    /// Σ_st,k / s_k.
    pub slope: Vec3,
}

/// The source side of a transfer on its output samples (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceGrid {
    gmm: Gmm,
    time_range: (f64, f64),
    /// t_i, evenly over the time range.
    pub times: Vec<f64>,
    /// The source GMR mean x(t_i), row-major n × D.
    pub means: Vec<f64>,
    /// The components in time order.
    pub components: Vec<Component>,
    /// μ_t,k.
    pub mu_t: Vec<f64>,
    /// s_k = σ²_t,k.
    pub var_t: Vec<f64>,
    /// −½ (ln 2π + ln s_k).
    pub log_norm: Vec<f64>,
    /// a_k(t_i), row-major n × K.
    pub activation: Vec<f64>,
}

/// −½ (ln 2π + ln s), the constant of ln N(t; μ, s).
pub fn log_gauss_norm(s: f64) -> f64 {
    -0.5 * (LN_2PI + s.ln())
}

impl SourceGrid {
    /// Computes the grid of `gmm` over `time_range` at `samples` output times.
    pub fn new(gmm: Gmm, time_range: (f64, f64), samples: usize) -> Self {
        let d = gmm.spatial_dim();
        let times = linspace(time_range.0, time_range.1, samples);
        let mut means = vec![0.0; times.len() * d];
        Gmr::new(&gmm).means_into(&times, &mut means);
        let components: Vec<Component> = gmm
            .means()
            .iter()
            .zip(gmm.covariances())
            .map(|(m, c)| {
                let s = c[(0, 0)];
                let mut mu_s = [0.0; MAX_D];
                let mut slope = [0.0; MAX_D];
                for i in 0..d {
                    mu_s[i] = m[i + 1];
                    slope[i] = c[(i + 1, 0)] / s;
                }
                Component { mu_t: m[0], mu_s, slope }
            })
            .collect();
        let mu_t: Vec<f64> = components.iter().map(|c| c.mu_t).collect();
        let var_t: Vec<f64> = gmm.covariances().iter().map(|c| c[(0, 0)]).collect();
        let log_norm: Vec<f64> = var_t.iter().map(|&s| log_gauss_norm(s)).collect();
        let k = components.len();
        let mut activation = vec![0.0; times.len() * k];
        if k > 0 {
            for (&t, row) in times.iter().zip(activation.chunks_exact_mut(k)) {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = log_norm[c] - 0.5 * (t - mu_t[c]) * (t - mu_t[c]) / var_t[c];
                }
                let mx = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                row.iter_mut().for_each(|v| *v = (*v - mx).exp());
            }
        }
        Self { gmm, time_range, times, means, components, mu_t, var_t, log_norm, activation }
    }

    /// The source mixture.
    pub fn gmm(&self) -> &Gmm {
        &self.gmm
    }

    /// Number of output samples n.
    pub fn samples(&self) -> usize {
        self.times.len()
    }

    fn is_for(&self, gmm: &Gmm, time_range: (f64, f64), samples: usize) -> bool {
        self.times.len() == samples && self.time_range == time_range && self.gmm == *gmm
    }
}

/// How many grids a [`TransferCache`] keeps (the most recently used).
pub const CACHED_GRIDS: usize = 4;

/// A model's store of [`SourceGrid`]s (module docs). Cloning a model shares its grids (they
/// are immutable); two stores always compare equal (a cache is not part of a model's value).
#[derive(Default)]
pub struct TransferCache {
    grids: Mutex<Vec<Arc<SourceGrid>>>,
}

impl TransferCache {
    /// The grid of `gmm` over `time_range` at `samples` times: the stored one, or a new one,
    /// then stored.
    pub fn grid(&self, gmm: &Gmm, time_range: (f64, f64), samples: usize) -> Arc<SourceGrid> {
        let Ok(mut grids) = self.grids.lock() else {
            return Arc::new(SourceGrid::new(gmm.clone(), time_range, samples));
        };
        if let Some(i) = grids.iter().position(|g| g.is_for(gmm, time_range, samples)) {
            let found = grids.remove(i);
            grids.insert(0, Arc::clone(&found));
            return found;
        }
        let made = Arc::new(SourceGrid::new(gmm.clone(), time_range, samples));
        grids.insert(0, Arc::clone(&made));
        grids.truncate(CACHED_GRIDS);
        made
    }

    /// Number of grids stored.
    pub fn len(&self) -> usize {
        self.grids.lock().map_or(0, |g| g.len())
    }

    /// `true` when no grid is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Clone for TransferCache {
    fn clone(&self) -> Self {
        Self { grids: Mutex::new(self.grids.lock().map(|g| g.clone()).unwrap_or_default()) }
    }
}

impl PartialEq for TransferCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for TransferCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TransferCache({} grids)", self.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn mixture(shift: f64) -> Gmm {
        let cov = DMatrix::from_row_slice(3, 3, &[1.0, 0.2, 0.1, 0.2, 1.0, 0.0, 0.1, 0.0, 1.0]);
        Gmm::new(
            vec![0.5, 0.5],
            vec![DVector::from_vec(vec![1.0, shift, 0.0]), DVector::from_vec(vec![3.0, 1.0, 2.0])],
            vec![cov.clone(), cov],
        )
        .expect("mixture")
    }

    #[test]
    fn one_grid_per_mixture_range_and_sample_count_shared_by_every_request() {
        let cache = TransferCache::default();
        let a = cache.grid(&mixture(0.0), (0.0, 4.0), 50);
        let b = cache.grid(&mixture(0.0), (0.0, 4.0), 50);
        assert!(Arc::ptr_eq(&a, &b));
        for other in [
            cache.grid(&mixture(1e-12), (0.0, 4.0), 50),
            cache.grid(&mixture(0.0), (0.0, 4.5), 50),
            cache.grid(&mixture(0.0), (0.0, 4.0), 51),
        ] {
            assert!(!Arc::ptr_eq(&a, &other));
        }
        assert_eq!(cache.len(), CACHED_GRIDS);
        // The least recently used goes first.
        let _ = cache.grid(&mixture(2.0), (0.0, 4.0), 50);
        assert!(!Arc::ptr_eq(&a, &cache.grid(&mixture(0.0), (0.0, 4.0), 50)));
    }

    #[test]
    fn a_model_whose_mixture_is_replaced_is_not_served_its_old_grid() {
        use crate::model::Model;
        use crate::transfer::{InteractiveTransfer, Task};
        let task = |via: &[[f64; 2]]| {
            let doc = serde_json::json!({"samples": 40, "method": "mkt", "source_via": via, "target_via": via});
            Task::from_json(&doc.to_string()).expect("task")
        };
        let via = [[0.0, 0.0], [1.0, 2.0]];
        let mut model = Model::new(mixture(0.0), (0.0, 4.0), Default::default(), None);
        let mut out = vec![0.0; 80];
        InteractiveTransfer::new(&model, &task(&via)).expect("transfer").trajectory_into(&mut out).expect("trajectory");
        model.gmm = mixture(0.5);
        let fresh = Model::new(mixture(0.5), (0.0, 4.0), Default::default(), None);
        let (mut kept, mut new) = (vec![0.0; 80], vec![0.0; 80]);
        InteractiveTransfer::new(&model, &task(&via)).expect("transfer").trajectory_into(&mut kept).expect("trajectory");
        InteractiveTransfer::new(&fresh, &task(&via)).expect("transfer").trajectory_into(&mut new).expect("trajectory");
        assert_eq!(kept, new);
        assert_ne!(kept, out);
        assert_eq!(model.transfer_cache.len(), 2);
    }

    #[test]
    fn activations_are_the_scaled_time_densities() {
        let g = SourceGrid::new(mixture(0.0), (0.0, 4.0), 9);
        for (i, &t) in g.times.iter().enumerate() {
            let dens: Vec<f64> = (0..2).map(|c| (-(t - g.mu_t[c]).powi(2) / (2.0 * g.var_t[c])).exp() / g.var_t[c].sqrt()).collect();
            let top = dens[0].max(dens[1]);
            for c in 0..2 {
                assert!((g.activation[i * 2 + c] - dens[c] / top).abs() < 1e-14);
            }
            assert!(g.activation[i * 2..i * 2 + 2].contains(&1.0));
        }
    }
}
