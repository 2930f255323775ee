//! Alignment: linear time normalisation puts every demo on [0, T] with T the mean duration,
//! and DTW undoes hand-made distortions of the speed profile (demos drawn slowly here and fast
//! there), which linear normalisation cannot.

use mkt_gmm::align::{align, AlignParams};
use mkt_gmm::demos::{DemoSet, RawDemo};

/// A figure-eight-like path, at path parameter s ∈ [0, 1].
fn path(s: f64) -> [f64; 2] {
    let a = 2.0 * std::f64::consts::PI * s;
    [3.0 * a.sin(), 2.0 * (2.0 * a).sin() + s]
}

/// The same path drawn with a different speed profile: s = warp(u), u uniform in time.
fn drawn(warp: impl Fn(f64) -> f64, samples: usize, duration: f64) -> RawDemo {
    let u: Vec<f64> = (0..samples).map(|i| i as f64 / (samples - 1) as f64).collect();
    RawDemo { t: Some(u.iter().map(|u| u * duration).collect()), x: u.iter().map(|&u| path(warp(u)).to_vec()).collect() }
}

fn hand_distorted() -> DemoSet {
    let demos = vec![
        drawn(|u| u, 300, 2.0),                                                 // the reference speed
        drawn(|u| u * u, 250, 3.0),                                             // slow start, fast end
        drawn(|u| u.sqrt(), 410, 2.5),                                          // fast start
        drawn(|u| u + 0.08 * (2.0 * std::f64::consts::PI * u).sin(), 333, 1.5), // hesitations
        drawn(|u| 0.5 - 0.5 * (std::f64::consts::PI * u).cos(), 280, 2.2),      // slow at both ends
    ];
    DemoSet::new("distorted", None, demos).unwrap()
}

/// RMS distance of each aligned demo from the undistorted path at the same sample.
fn rms_from_path(aligned: &mkt_gmm::align::Aligned) -> Vec<f64> {
    let n = aligned.time.len();
    aligned
        .demos
        .iter()
        .map(|d| {
            let sum: f64 = (0..n)
                .map(|i| {
                    let p = path(i as f64 / (n - 1) as f64);
                    (d[(i, 0)] - p[0]).powi(2) + (d[(i, 1)] - p[1]).powi(2)
                })
                .sum();
            (sum / n as f64).sqrt()
        })
        .collect()
}

#[test]
fn dtw_undoes_hand_made_speed_distortions() {
    let set = hand_distorted();
    let linear = align(&set, &AlignParams { samples: 200, dtw: false, reference: Some(0) }).unwrap();
    let warped = align(&set, &AlignParams { samples: 200, dtw: true, reference: Some(0) }).unwrap();
    assert_eq!(linear.time, warped.time);
    assert!((warped.duration() - 2.24).abs() < 1e-12, "mean duration, got {}", warped.duration());
    let before = rms_from_path(&linear);
    let after = rms_from_path(&warped);
    // The reference only carries the error of resampling 300 samples to 200.
    assert!(before[0] < 1e-3 && after[0] < 1e-3, "the reference is unchanged: {before:?} {after:?}");
    for d in 1..set.len() {
        assert!(before[d] > 0.5, "demo {d} should be visibly distorted before DTW: {}", before[d]);
        // DTW matches samples at the reference's pace; what remains is the discretisation.
        assert!(after[d] < 0.15 * before[d] && after[d] < 0.2, "demo {d}: RMS {} before, {} after DTW", before[d], after[d]);
    }
}

#[test]
fn dtw_with_the_median_reference_also_brings_demos_together() {
    let set = hand_distorted();
    let spread = |a: &mkt_gmm::align::Aligned| {
        let mean = a.mean_demo();
        a.demos.iter().map(|d| (d - &mean).norm_squared()).sum::<f64>().sqrt()
    };
    let linear = align(&set, &AlignParams { samples: 120, ..Default::default() }).unwrap();
    let warped = align(&set, &AlignParams { samples: 120, dtw: true, reference: None }).unwrap();
    assert!(spread(&warped) < 0.25 * spread(&linear), "spread {} after DTW vs {} before", spread(&warped), spread(&linear));
}
