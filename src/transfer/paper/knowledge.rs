//! Motion knowledge per component: the paper's Tables 3–5 (§3.2, Eqs. 1–4; ALGORITHM.md §4).
//!
//! For component k with its pair of (real or pseudo) source via-points (q_a, q_b), per axis d,
//! with σ_d = sqrt(Σ_dd,k):
//!
//! ```text
//! d^f = μ_s,k − q_a,   d^b = q_b − μ_s,k                     (distances, Eq. 2)
//! λ^f = d^f / (3σ),    λ^b = d^b / (3σ)                       (geometric factors, Eqs. 3–4)
//! η   = Σ_xy / (σ_x σ_y)                                      (correlation, Eq. 1; 3D: xy, xz, yz)
//! ```
//!
//! |λ| ≤ 1: the via-point lies inside the component's 3σ box on that axis. Tables 3–4 are
//! (η, λ^f, λ^b); Table 5 is A_k. κ (Eq. 8) is the sign of A_k's spatial diagonal.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::super::map::{ComponentMap, Vec3};
use super::segments::Case;

/// The knowledge of one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Knowledge {
    /// Component index (time order).
    pub component: usize,
    /// Its segment (between via-points `segment` and `segment + 1`).
    pub segment: usize,
    /// Case 1 or 2.
    pub case: Case,
    /// Time mean μ_t.
    pub time_mean: f64,
    /// Correlations η: [xy] in 2D, [xy, xz, yz] in 3D.
    pub eta: Vec<f64>,
    /// Forward factors λ^f per axis.
    pub lambda_f: Vec<f64>,
    /// Backward factors λ^b per axis.
    pub lambda_b: Vec<f64>,
    /// Signs κ per axis.
    pub kappa: Vec<f64>,
    /// The affine matrix A_k, `(1+D) × (1+D)`, over (t, x, y[, z]).
    pub a: Vec<Vec<f64>>,
    /// How its segment was mapped (`auto` chooses per segment; see [`super::super::auto`]).
    pub mode: super::super::auto::SegmentMode,
}

/// η, λ^f, λ^b of a source component between `q_a` and `q_b`, and κ, A of its map.
#[allow(clippy::too_many_arguments)]
pub fn knowledge(
    component: usize,
    segment: usize,
    case: Case,
    mean: &DVector<f64>,
    sigma: &DMatrix<f64>,
    q_a: &Vec3,
    q_b: &Vec3,
    map: &ComponentMap,
) -> Knowledge {
    let d = mean.len() - 1;
    let sd: Vec<f64> = (0..d).map(|i| sigma[(i + 1, i + 1)].sqrt()).collect();
    let pairs: &[(usize, usize)] = if d == 3 { &[(0, 1), (0, 2), (1, 2)] } else { &[(0, 1)] };
    let eta = pairs.iter().map(|&(i, j)| sigma[(i + 1, j + 1)] / (sd[i] * sd[j])).collect(); // Eq. (1)
    let lambda_f = (0..d).map(|i| (mean[i + 1] - q_a[i]) / (3.0 * sd[i])).collect(); // Eq. (3)
    let lambda_b = (0..d).map(|i| (q_b[i] - mean[i + 1]) / (3.0 * sd[i])).collect(); // Eq. (4)
    let kappa = (0..d).map(|i| super::case1::kappa(map.g[i][i])).collect(); // Eq. (8)
    let a = map.matrix(d);
    Knowledge {
        component,
        segment,
        case,
        time_mean: mean[0],
        eta,
        lambda_f,
        lambda_b,
        kappa,
        a: a.row_iter().map(|r| r.iter().copied().collect()).collect(),
        mode: super::super::auto::SegmentMode::Diagonal,
    }
}
