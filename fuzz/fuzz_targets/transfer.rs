//! Transfer with arbitrary floats and counts: a model of K = 1..=6 components in 2D or 3D
//! (read through the model JSON loader, with its checks, as `mkt transfer --model` does), and a
//! task with 0..=8 via-points of any dimension, optional times, any method (with `exact` on or
//! off and arc-length re-timing) and sample count.
//! The outcome is an error, or a result whose every number is finite and whose target
//! covariances are symmetric positive definite.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::Retime;
use mkt_gmm::transfer::{transfer, Method, Task, TaskK};

#[derive(Debug, Arbitrary)]
struct Input {
    dim3: bool,
    /// Components: time mean, spatial means, and a lower-triangular factor per covariance.
    components: Vec<([f64; 4], [f64; 10], u8)>,
    duration: f64,
    source_via: Vec<Vec<f64>>,
    target_via: Vec<Vec<f64>>,
    times: Option<Vec<f64>>,
    method: u8,
    samples: u16,
}

fn model(input: &Input) -> Option<Model> {
    let d = if input.dim3 { 3 } else { 2 };
    let n = d + 1;
    let comps = &input.components[..input.components.len().min(6)];
    if comps.is_empty() {
        return None;
    }
    let mut means = Vec::new();
    let mut covs = Vec::new();
    let mut priors = Vec::new();
    for (mean, factor, weight) in comps {
        means.push(mean[..n].to_vec());
        // Σ = L Lᵀ from the factor's first n(n+1)/2 entries: symmetric PSD by construction (the
        // loader decides whether it is PD enough).
        let mut l = vec![vec![0.0; n]; n];
        let mut it = factor.iter();
        for (r, row) in l.iter_mut().enumerate() {
            for v in row.iter_mut().take(r + 1) {
                *v = *it.next().unwrap_or(&1.0);
            }
        }
        let cov: Vec<Vec<f64>> = (0..n).map(|r| (0..n).map(|c| (0..n).map(|j| l[r][j] * l[c][j]).sum()).collect()).collect();
        covs.push(cov);
        priors.push(f64::from(*weight) + 1.0);
    }
    let total: f64 = priors.iter().sum();
    let priors: Vec<f64> = priors.iter().map(|p| p / total).collect();
    let doc = serde_json::json!({
        "schema_version": 1, "dimension": d, "time_range": [0.0, input.duration],
        "alignment": {"samples": 100, "dtw": false, "reference": null},
        "gmm": {"priors": priors, "means": means, "covariances": covs},
    });
    Model::from_json(&doc.to_string()).ok()
}

fuzz_target!(|input: Input| {
    let Some(model) = model(&input) else { return };
    let methods = [Method::Auto, Method::Mkt, Method::MktSimilarity, Method::Direct, Method::Affine];
    // The bits above the method pick `exact` on or off and arc-length re-timing.
    let (exact, arc_length) = (input.method & 0x40 != 0, input.method & 0x80 != 0);
    let clip = |v: &Vec<Vec<f64>>| v.iter().take(8).map(|p| p.iter().take(4).copied().collect()).collect();
    let task = Task {
        k: TaskK::Fixed(model.gmm.n_components()),
        init: mkt_gmm::gmm::Init::Time,
        seed: 0,
        samples: usize::from(input.samples % 400),
        method: methods[usize::from(input.method & 0x3f) % methods.len()],
        source_via: clip(&input.source_via),
        source_via_times: input.times.as_ref().map(|t| t.iter().take(8).copied().collect()),
        target_via: clip(&input.target_via),
        target_via_times: None,
        retime: if arc_length { Retime::ArcLength } else { Retime::None },
        exact: Some(exact),
        scale_energy: None,
    };
    let Ok(result) = transfer(&model, &task) else { return };
    // serde_json writes NaN and ±Inf as null: no array of result.json may hold one.
    let json = serde_json::to_value(result.to_json()).expect("result serialises");
    assert!(!null_in_array(&json), "result.json holds a non-finite number for {task:?}");
    assert!(result.target_trajectory.is_finite(), "non-finite target trajectory for {task:?}");
    assert!(result.source_trajectory.is_finite(), "non-finite source trajectory");
    assert!(result.via_times.iter().all(|t| t.is_finite()));
    for c in result.target.covariances() {
        assert!(c.iter().all(|v| v.is_finite()), "non-finite target covariance");
        assert!((c - c.transpose()).amax() <= 1e-9 * c.amax().max(f64::MIN_POSITIVE), "asymmetric target covariance");
        assert!(c.clone().cholesky().is_some(), "target covariance not positive definite");
    }
    let total: f64 = result.target.priors().iter().sum();
    assert!(result.target.priors().iter().all(|p| p.is_finite() && *p >= 0.0) && (total - 1.0).abs() < 1e-9, "target priors {total}");
    let m = &result.metrics;
    assert!([m.via_error_mean, m.via_error_max, m.shape_distance, m.jerk].iter().all(|v| v.is_finite()), "non-finite metrics {m:?}");
});

fn null_in_array(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Array(a) => a.iter().any(|x| x.is_null() || null_in_array(x)),
        serde_json::Value::Object(o) => o.values().any(null_in_array),
        _ => false,
    }
}
