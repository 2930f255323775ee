//! The ProMP baseline (`"method": "promp"`, src/transfer/promp.rs, docs/promp.md) on the shipped
//! letters and 3D set:
//! - its exact conditioning equals the textbook formula μ + Σ Hᵀ (H Σ Hᵀ)⁻¹ (y − H μ), computed
//!   here independently with nalgebra's LU solver, to 1e-9 (relative);
//! - it hits every via-point to 1e-9 of the size, after a similarity and for random moves;
//! - it is equivariant under a similarity of the targets (the prior scales with the mapped size);
//! - on a model alone it is refused with an error saying to give the demos.

mod common;

use common::*;
use mkt_gmm::align::align;
use mkt_gmm::gmm::KChoice;
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::baselines::promp::{observation_matrix, promp_transfer, PrompParams};
use mkt_gmm::transfer::{transfer, Method, TransferError};
use nalgebra::{DMatrix, DVector};

fn fitted(rel: &str, k: usize) -> (Model, mkt_gmm::align::Aligned) {
    let bytes = std::fs::read(root().join(rel)).expect("built-in data file");
    let set = import_bytes(rel, &bytes).expect("valid data");
    let params = FitParams { k: KChoice::Fixed(k), ..FitParams::default() };
    let (model, aligned) = Model::fit(&set, &params).expect("fit");
    assert_eq!(aligned, align(&set, &model.alignment).expect("align"), "the model's alignment gives the same demos");
    (model, aligned)
}

/// Start, the interior extrema of y, the end of the source reproduction.
fn corners(model: &Model) -> Vec<Vec<f64>> {
    let path = reproduction(model, 200);
    let mut idx = vec![0];
    idx.extend(interior_extrema(&path, 1));
    idx.push(path.len() - 1);
    idx.iter().map(|&i| path[i].clone()).collect()
}

#[test]
fn conditioning_equals_the_closed_form() {
    let (model, aligned) = fitted("data/letters/W.json", 4);
    let src = corners(&model);
    let (ext, _) = extent(&reproduction(&model, 200));
    let tar = perturb(&src, &ext, 0.25, &[], &mut rng(11));
    let r = promp_transfer(&model, &aligned, &task(src, tar.clone(), "promp"), &PrompParams::default()).expect("promp");
    let basis = mkt_gmm::transfer::baselines::promp::Basis::new(PrompParams::default().basis, model.time_range);
    let h = observation_matrix(&basis, 2, &r.via_times);
    let y = DVector::from_iterator(tar.len() * 2, tar.iter().flatten().copied());
    // Textbook: μ + Σ Hᵀ (H Σ Hᵀ)⁻¹ (y − H μ), with an LU solve (not the module's Cholesky).
    let (mu, sigma) = (&r.parameters.prior_mean, &r.parameters.prior_covariance);
    let s: DMatrix<f64> = &h * sigma * h.transpose();
    let gain = s.lu().solve(&(&y - &h * mu)).expect("S is invertible");
    let expected = mu + sigma * h.transpose() * gain;
    let scale = expected.amax();
    let diff = (&r.parameters.weights - &expected).amax();
    assert!(diff <= 1e-9 * scale, "conditioned weights differ from the closed form by {diff} (scale {scale})");
}

#[test]
fn via_points_are_hit_exactly_on_letters_and_3d() {
    for (rel, k) in
        [("data/letters/W.json", 4), ("data/letters/C.json", 3), ("data/letters/Z.json", 4), ("data/pick-place/3D-pick-box.json", 3)]
    {
        if !root().join(rel).exists() {
            continue;
        }
        let (model, aligned) = fitted(rel, k);
        let path = reproduction(&model, 200);
        let (ext, size) = extent(&path);
        let src = if model.dim() == 2 { corners(&model) } else { vec![path[0].clone(), path[100].clone(), path[199].clone()] };
        let mut g = rng(5);
        for trial in 0..6 {
            let tar = perturb(&src, &ext, if trial % 2 == 0 { 0.1 } else { 0.25 }, &[], &mut g);
            let r = promp_transfer(&model, &aligned, &task(src.clone(), tar, "promp"), &PrompParams::default()).expect("promp");
            assert!(r.metrics.via_error_max <= 1e-9 * size, "{rel} trial {trial}: via error {} of size {size}", r.metrics.via_error_max);
            assert!(r.trajectory.iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn a_similarity_of_the_targets_maps_the_trajectory() {
    let (model, aligned) = fitted("data/letters/W.json", 4);
    let src = corners(&model);
    let (ext, size) = extent(&reproduction(&model, 200));
    let tar = perturb(&src, &ext, 0.1, &[], &mut rng(3));
    let (c, s, k) = (0.3f64.cos(), 0.3f64.sin(), 2.5);
    let f = |p: &[f64]| vec![k * (c * p[0] - s * p[1]) + 7.0, k * (s * p[0] + c * p[1]) - 2.0];
    let moved: Vec<Vec<f64>> = tar.iter().map(|p| f(p)).collect();
    let a = promp_transfer(&model, &aligned, &task(src.clone(), tar, "promp"), &PrompParams::default()).unwrap();
    let b = promp_transfer(&model, &aligned, &task(src, moved, "promp"), &PrompParams::default()).unwrap();
    for (ra, rb) in a.trajectory.row_iter().zip(b.trajectory.row_iter()) {
        let e = f(&[ra[0], ra[1]]);
        assert!((rb[0] - e[0]).abs() + (rb[1] - e[1]).abs() <= 1e-8 * k * size);
    }
}

#[test]
fn promp_on_a_model_alone_says_to_give_the_demos() {
    let model = fit("data/letters/W.json", 4);
    let src = corners(&model);
    let e = transfer(&model, &task(src.clone(), src, "promp")).unwrap_err();
    assert_eq!(e, TransferError::NeedsDemos { method: Method::Promp.name() });
    assert!(e.to_string().contains("--demos"), "{e}");
}
