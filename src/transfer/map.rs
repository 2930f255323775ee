//! The time-preserving affine map that every transfer mode applies to a component.
//!
//! All modes (the paper's diagonal A_k, the similarity mode, the degenerate-axis time-shear,
//! the global affine baseline) move a component by one map of ξ = [t; x] that keeps time:
//!
//! ```text
//! x' = q^tar + G (x − q^src) + h (t − t₀),      t' = t
//! A  = [1 0; h G]                                (the paper's A_k, Eq. 6, when h = 0, G = diag γ)
//! μ'  = [μ_t; q^tar + G (μ_s − q^src) + h (μ_t − t₀)]                                  (Eq. 9)
//! Σ'  = A Σ Aᵀ                                                                          (Eq. 7)
//! ```
//!
//! Because the map is affine in ξ and keeps t, the GMR conditional mean of a mapped component is
//! the mapped conditional mean: m'_k(t) = q^tar + G (m_k(t) − q^src) + h (t − t₀), whose slope is
//! G Σ_st/s + h. That is what makes the interactive path cheap. Its conditional covariance is
//! the mapped one, Σ'_{x|t} = G Σ_{x|t} Gᵀ (the shear h moves along t only), so the least a
//! direction's conditional variance is scaled by is λ_min(GᵀG) ([`ComponentMap::min_gain_squared`]).

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3};

/// Largest spatial dimension.
pub const MAX_D: usize = 3;

/// A spatial vector (entries past D are zero).
pub type Vec3 = [f64; MAX_D];

/// x' = q^tar + G (x − q^src) + h (t − t₀), t' = t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComponentMap {
    /// Spatial linear part G (row-major; only the leading D×D block is used).
    pub g: [[f64; MAX_D]; MAX_D],
    /// Time-shear rates h (position per unit time).
    pub h: Vec3,
    /// Source anchor q^src.
    pub anchor_src: Vec3,
    /// Target anchor q^tar.
    pub anchor_tar: Vec3,
    /// Anchor time t₀ of the shear.
    pub t0: f64,
}

impl ComponentMap {
    /// The identity map.
    pub fn identity() -> Self {
        let mut g = [[0.0; MAX_D]; MAX_D];
        for (i, row) in g.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        Self { g, h: [0.0; MAX_D], anchor_src: [0.0; MAX_D], anchor_tar: [0.0; MAX_D], t0: 0.0 }
    }

    /// A diagonal map: scale γ_d (or shear h_d) per axis about the anchors.
    pub fn diagonal(d: usize, gamma: &Vec3, h: &Vec3, anchor_src: &Vec3, anchor_tar: &Vec3, t0: f64) -> Self {
        let mut m = Self::identity();
        for i in 0..d {
            m.g[i][i] = gamma[i];
        }
        m.h = *h;
        m.anchor_src = *anchor_src;
        m.anchor_tar = *anchor_tar;
        m.t0 = t0;
        m
    }

    /// The image of the point (t, x).
    #[inline]
    pub fn apply(&self, d: usize, t: f64, x: &Vec3) -> Vec3 {
        let mut out = [0.0; MAX_D];
        for i in 0..d {
            let mut v = self.anchor_tar[i] + self.h[i] * (t - self.t0);
            for j in 0..d {
                v += self.g[i][j] * (x[j] - self.anchor_src[j]);
            }
            out[i] = v;
        }
        out
    }

    /// The image of a direction (dt, dx) (no translation): G dx + h dt.
    #[inline]
    pub fn apply_direction(&self, d: usize, dt: f64, dx: &Vec3) -> Vec3 {
        let mut out = [0.0; MAX_D];
        for i in 0..d {
            let mut v = self.h[i] * dt;
            for j in 0..d {
                v += self.g[i][j] * dx[j];
            }
            out[i] = v;
        }
        out
    }

    /// A = [1 0; h G], `(1+D) × (1+D)`.
    pub fn matrix(&self, d: usize) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(d + 1, d + 1);
        a[(0, 0)] = 1.0;
        for i in 0..d {
            a[(i + 1, 0)] = self.h[i];
            for j in 0..d {
                a[(i + 1, j + 1)] = self.g[i][j];
            }
        }
        a
    }

    /// λ_min(GᵀG) of the leading D×D block: the square of G's smallest singular value, the
    /// least factor by which the map scales a direction's conditional variance (1 for a
    /// rotation, s² for a similarity of scale s, 0 when target via-points coincide).
    pub fn min_gain_squared(&self, d: usize) -> f64 {
        let g = &self.g;
        match d {
            1 => g[0][0] * g[0][0],
            2 => {
                let m = Matrix2::new(g[0][0], g[0][1], g[1][0], g[1][1]);
                (m.transpose() * m).symmetric_eigenvalues().min()
            }
            _ => {
                let m = Matrix3::from_fn(|i, j| g[i][j]);
                (m.transpose() * m).symmetric_eigenvalues().min()
            }
        }
    }

    /// The mapped component: μ' (Eq. 9) and Σ' = A Σ Aᵀ (Eq. 7), made exactly symmetric.
    pub fn apply_component(&self, mean: &DVector<f64>, sigma: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let d = mean.len() - 1;
        let mut x = [0.0; MAX_D];
        for i in 0..d {
            x[i] = mean[i + 1];
        }
        let y = self.apply(d, mean[0], &x);
        let mut mu = mean.clone();
        for i in 0..d {
            mu[i + 1] = y[i];
        }
        let a = self.matrix(d);
        let mut s = &a * sigma * a.transpose(); // Eq. (7)
        crate::linalg::symmetrize(&mut s);
        (mu, s)
    }

    /// The composition `self ∘ inner`: x ↦ self(t, inner(t, x)). With inner = (G₁, h₁, p₁, a₁, t₁)
    /// and self = (G₂, h₂, p₂, a₂, t₂):
    ///
    /// ```text
    /// G = G₂ G₁,  h = G₂ h₁ + h₂,  q^src = p₁,  t₀ = t₁,
    /// q^tar = a₂ + G₂ (a₁ − p₂) + h₂ (t₁ − t₂)
    /// ```
    pub fn compose(&self, d: usize, inner: &ComponentMap) -> ComponentMap {
        let mut out = ComponentMap::identity();
        for i in 0..d {
            let mut h = self.h[i];
            let mut a = self.anchor_tar[i] + self.h[i] * (inner.t0 - self.t0);
            for j in 0..d {
                out.g[i][j] = (0..d).map(|l| self.g[i][l] * inner.g[l][j]).sum();
                h += self.g[i][j] * inner.h[j];
                a += self.g[i][j] * (inner.anchor_tar[j] - self.anchor_src[j]);
            }
            out.h[i] = h;
            out.anchor_tar[i] = a;
        }
        out.anchor_src = inner.anchor_src;
        out.t0 = inner.t0;
        out
    }

    /// The blend (1 − w) self + w other of the two maps as affine functions of (t, x): with
    /// `other` re-anchored at self's anchors, a₂' = other(t₀, q^src),
    ///
    /// ```text
    /// G = (1 − w) G₁ + w G₂,   h = (1 − w) h₁ + w h₂,   q^tar = (1 − w) q^tar₁ + w a₂'
    /// ```
    ///
    /// so the blend's image of every point is the blend of the two images (the continuous
    /// choices of `auto`, docs/continuity.md). `self` itself for w = 0, `other` for w = 1.
    pub fn lerp(&self, d: usize, other: &ComponentMap, w: f64) -> ComponentMap {
        if w <= 0.0 {
            return *self;
        }
        if w >= 1.0 {
            return *other;
        }
        let at = other.apply(d, self.t0, &self.anchor_src);
        let mut out = *self;
        for i in 0..d {
            for j in 0..d {
                out.g[i][j] = (1.0 - w) * self.g[i][j] + w * other.g[i][j];
            }
            out.h[i] = (1.0 - w) * self.h[i] + w * other.h[i];
            out.anchor_tar[i] = (1.0 - w) * self.anchor_tar[i] + w * at[i];
        }
        out
    }

    /// `true` when the spatial part is (numerically) the identity with no shear.
    pub fn is_identity_linear(&self, d: usize) -> bool {
        (0..d).all(|i| self.h[i] == 0.0 && (0..d).all(|j| self.g[i][j] == if i == j { 1.0 } else { 0.0 }))
    }
}

/// A slice of length ≤ 3 as a [`Vec3`].
#[inline]
pub fn vec3(x: &[f64]) -> Vec3 {
    let mut v = [0.0; MAX_D];
    v[..x.len()].copy_from_slice(x);
    v
}

/// Euclidean norm of the first `d` entries.
#[inline]
pub fn norm(d: usize, x: &Vec3) -> f64 {
    x[..d].iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// a − b.
#[inline]
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn composition_applies_the_inner_map_first() {
        let mut inner = ComponentMap::diagonal(3, &[0.5, 2.0, -1.0], &[0.1, 0.0, -0.2], &[1.0, 2.0, 3.0], &[-1.0, 0.5, 2.0], 0.7);
        inner.g[0][1] = 0.3;
        let mut outer = ComponentMap::diagonal(3, &[1.5, -0.4, 2.0], &[0.0, 0.25, 0.05], &[0.2, -0.3, 1.0], &[4.0, 1.0, -2.0], 2.5);
        outer.g[2][0] = -0.6;
        let both = outer.compose(3, &inner);
        for (t, x) in [(0.0, [0.0, 0.0, 0.0]), (3.2, [1.0, -2.0, 0.5]), (-1.5, [7.0, 3.0, -4.0])] {
            let want = outer.apply(3, t, &inner.apply(3, t, &x));
            let got = both.apply(3, t, &x);
            let dir_want = outer.apply_direction(3, t, &inner.apply_direction(3, t, &x));
            let dir_got = both.apply_direction(3, t, &x);
            for i in 0..3 {
                assert_relative_eq!(got[i], want[i], epsilon = 1e-12);
                assert_relative_eq!(dir_got[i], dir_want[i], epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn a_blend_of_two_maps_maps_every_point_to_the_blend_of_its_images() {
        let mut a = ComponentMap::diagonal(3, &[0.5, 2.0, -1.0], &[0.1, 0.0, -0.2], &[1.0, 2.0, 3.0], &[-1.0, 0.5, 2.0], 0.7);
        a.g[0][1] = 0.3;
        let b = ComponentMap::diagonal(3, &[1.5, -0.4, 2.0], &[0.0, 0.25, 0.05], &[0.2, -0.3, 1.0], &[4.0, 1.0, -2.0], 2.5);
        for w in [0.0, 0.3, 1.0] {
            let m = a.lerp(3, &b, w);
            for (t, x) in [(0.0, [0.0, 0.0, 0.0]), (3.2, [1.0, -2.0, 0.5])] {
                let (ya, yb, y) = (a.apply(3, t, &x), b.apply(3, t, &x), m.apply(3, t, &x));
                for i in 0..3 {
                    assert_relative_eq!(y[i], (1.0 - w) * ya[i] + w * yb[i], epsilon = 1e-12);
                }
            }
        }
    }

    #[test]
    fn component_map_moves_the_conditional_mean_like_a_point() {
        let m = ComponentMap::diagonal(2, &[2.0, -0.5, 0.0], &[0.3, 0.0, 0.0], &[1.0, 2.0, 0.0], &[-1.0, 4.0, 0.0], 5.0);
        let mean = DVector::from_vec(vec![7.0, 2.0, 3.0]);
        let sigma = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, -0.5, 1.0, 2.0, 0.3, -0.5, 0.3, 1.0]);
        let (mu, s) = m.apply_component(&mean, &sigma);
        // Conditional mean at t: μ_s + Σ_st/s (t − μ_t); its image must equal the mapped component's.
        for t in [0.0, 7.0, 11.0] {
            let before =
                [mean[1] + sigma[(1, 0)] / sigma[(0, 0)] * (t - mean[0]), mean[2] + sigma[(2, 0)] / sigma[(0, 0)] * (t - mean[0]), 0.0];
            let img = m.apply(2, t, &before);
            for i in 0..2 {
                assert_relative_eq!(img[i], mu[i + 1] + s[(i + 1, 0)] / s[(0, 0)] * (t - mu[0]), epsilon = 1e-12);
            }
        }
        assert_relative_eq!(s[(0, 0)], sigma[(0, 0)]);
    }
}
