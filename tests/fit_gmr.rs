//! GMR (ALGORITHM.md §3): a one-component model reproduces the least-squares regression line
//! of its samples, β sums to 1 everywhere (also far from every component), and the
//! reproduction's covariance is symmetric positive semi-definite.

use approx::assert_relative_eq;
use mkt_gmm::gmm::{fit, EmParams, Regularization, Samples};
use mkt_gmm::gmr::{linspace, Gmr};
use proptest::prelude::*;

/// Samples scattered about x = a + b t, y = c − d t, and ordinary least squares of each axis.
fn scattered_line(n: usize) -> (Samples, Vec<(f64, f64)>) {
    let mut data = Vec::new();
    for i in 0..n {
        let t = 0.5 + 2.0 * i as f64 / (n - 1) as f64;
        let e = ((i * 37) % 17) as f64 / 17.0 - 0.5;
        let f = ((i * 53) % 23) as f64 / 23.0 - 0.5;
        data.extend([t, 2.0 + 3.0 * t + 0.3 * e, 1.0 - t + 0.2 * f + 0.1 * e]);
    }
    let s = Samples::new(3, data).unwrap();
    let len = s.len() as f64;
    let mt = s.rows().map(|r| r[0]).sum::<f64>() / len;
    let lines = (1..3)
        .map(|a| {
            let my = s.rows().map(|r| r[a]).sum::<f64>() / len;
            let sty: f64 = s.rows().map(|r| (r[0] - mt) * (r[a] - my)).sum();
            let stt: f64 = s.rows().map(|r| (r[0] - mt).powi(2)).sum();
            let slope = sty / stt;
            (my - slope * mt, slope)
        })
        .collect();
    (s, lines)
}

#[test]
fn one_component_gmr_is_the_least_squares_line() {
    let (s, lines) = scattered_line(150);
    // A regulariser far below the data's variance, so the fit is the plain sample covariance.
    let params = EmParams::default().with_regularization(Regularization::Absolute(1e-13));
    let (gmm, _) = fit(&s, 1, &params).unwrap();
    let gmr = Gmr::new(&gmm);
    for t in linspace(-1.0, 4.0, 11) {
        let m = gmr.mean_at(t);
        for (a, (intercept, slope)) in lines.iter().enumerate() {
            assert_relative_eq!(m[a], intercept + slope * t, epsilon = 1e-9, max_relative = 1e-9);
        }
    }
    // Its covariance is the residual covariance of the regression, the same at every t.
    let r = gmr.predict(&[0.0, 1.0, 3.0]);
    assert_relative_eq!(r.covariance[0], r.covariance[2], epsilon = 1e-12);
    let len = s.len() as f64;
    let resid: Vec<[f64; 2]> = s.rows().map(|row| [0, 1].map(|a| row[a + 1] - lines[a].0 - lines[a].1 * row[0])).collect();
    for (i, j) in [(0, 0), (0, 1), (1, 1)] {
        let c = resid.iter().map(|r| r[i] * r[j]).sum::<f64>() / len;
        assert_relative_eq!(r.covariance[1][(i, j)], c, epsilon = 1e-10, max_relative = 1e-8);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn beta_sums_to_one_and_covariance_is_psd(k in 1usize..6, t in -1e6f64..1e6, stretch in 0.1f64..10.0) {
        let (s, _) = scattered_line(90);
        let stretched = Samples::new(3, s.rows().flat_map(|r| [r[0], stretch * r[1], r[2] / stretch]).collect()).unwrap();
        let (gmm, _) = fit(&stretched, k, &EmParams::default()).unwrap();
        let r = Gmr::new(&gmm).predict(&[t, 1.5]);
        prop_assert!(r.is_finite());
        for i in 0..2 {
            prop_assert!((r.beta.row(i).sum() - 1.0).abs() < 1e-12);
            let c = &r.covariance[i];
            prop_assert!((c[(0, 1)] - c[(1, 0)]).abs() == 0.0);
            let eig = c.symmetric_eigenvalues();
            prop_assert!(eig.iter().all(|&e| e >= -1e-9 * c.amax()), "eigenvalues {eig}");
        }
    }
}
