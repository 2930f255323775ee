//! Shared helpers of the transfer tests: the built-in data, fitted models, via-points found on
//! the source reproduction, and seeded target perturbations.
#![allow(dead_code)]

use mkt_gmm::gmm::{KChoice, Samples};
use mkt_gmm::import::import_bytes;
use mkt_gmm::model::{FitParams, Model};
use mkt_gmm::transfer::Task;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The crate's own folder.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Fits a built-in data file (`data/...`) with K components (time-based initialisation).
pub fn fit(rel: &str, k: usize) -> Model {
    let bytes = std::fs::read(root().join(rel)).expect("built-in data file");
    let set = import_bytes(rel, &bytes).expect("valid data");
    let params = FitParams { k: KChoice::Fixed(k), ..FitParams::default() };
    Model::fit(&set, &params).expect("fit").0
}

/// The source reproduction's mean at `n` samples, one row per sample.
pub fn reproduction(model: &Model, n: usize) -> Vec<Vec<f64>> {
    let r = model.reproduce(n);
    r.mean.row_iter().map(|row| row.iter().copied().collect()).collect()
}

/// Extent (max − min) of each axis and the bounding-box diagonal of a path.
pub fn extent(path: &[Vec<f64>]) -> (Vec<f64>, f64) {
    let d = path[0].len();
    let ext: Vec<f64> = (0..d)
        .map(|j| {
            let (lo, hi) = path.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[j]), hi.max(p[j])));
            hi - lo
        })
        .collect();
    let diag = ext.iter().map(|e| e * e).sum::<f64>().sqrt();
    (ext, diag)
}

/// Indices of the interior local extrema of coordinate `axis` along a path.
pub fn interior_extrema(path: &[Vec<f64>], axis: usize) -> Vec<usize> {
    (1..path.len() - 1).filter(|&i| (path[i][axis] - path[i - 1][axis]) * (path[i + 1][axis] - path[i][axis]) < 0.0).collect()
}

/// Every target via-point moved by up to ±`fraction` of each axis's extent (uniform, seeded);
/// axes listed in `frozen` are not moved.
pub fn perturb(source: &[Vec<f64>], ext: &[f64], fraction: f64, frozen: &[usize], rng: &mut Pcg64) -> Vec<Vec<f64>> {
    source
        .iter()
        .map(|p| {
            p.iter()
                .enumerate()
                .map(|(j, v)| if frozen.contains(&j) { *v } else { v + rng.random_range(-fraction..fraction) * ext[j] })
                .collect()
        })
        .collect()
}

/// A seeded generator.
pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// A task with given via-points and method name.
pub fn task(source_via: Vec<Vec<f64>>, target_via: Vec<Vec<f64>>, method: &str) -> Task {
    let doc = serde_json::json!({"samples": 200, "method": method, "source_via": source_via, "target_via": target_via});
    Task::from_json(&doc.to_string()).expect("task")
}

/// [`task`] with `"exact": false`: the method as published (the paper's invariants).
pub fn paper_task(source_via: Vec<Vec<f64>>, target_via: Vec<Vec<f64>>, method: &str) -> Task {
    let mut t = task(source_via, target_via, method);
    t.exact = Some(false);
    t
}

/// A model with a given mixture over a time range (for synthetic tests).
pub fn samples(dim: usize, data: Vec<f64>) -> Samples {
    Samples::new(dim, data).unwrap()
}

/// Capsule radii (m) of the UR5/UR5e links from the upper arm to wrist 3, as docs/safety.md
/// states them (upper arm 0.060, forearm 0.050, wrist links 0.045).
pub const LINK_RADII: [f64; 5] = [0.060, 0.050, 0.045, 0.045, 0.045];

/// The FK-based clearance check of every planned path: at every sample, the joint origins of
/// the elbow, wrist 1, wrist 2, wrist 3 and the flange (DH frames 2 to 6 of `link_frames`,
/// recomputed here from the joint angles) stay `margin` plus the radius of the links they
/// join above the table z = 0, and the TCP no lower than the largest press below it. Returns
/// the lowest link surface height seen (m).
pub fn assert_links_clear(path: &mkt_gmm::kinematics::JointPath, margin: f64) -> f64 {
    use mkt_gmm::kinematics::{link_frames, MAX_PRESS};
    let mut lowest = f64::INFINITY;
    for (i, q) in path.q.iter().enumerate() {
        let f = link_frames(&path.robot.dh, q);
        for k in 2..=6 {
            // Frame k ends link k−1 (radius LINK_RADII[k−2]) and starts link k.
            let r = LINK_RADII[k - 2].max(LINK_RADII[(k - 1).min(4)]);
            let h = f[k].translation.z - r;
            lowest = lowest.min(h);
            assert!(
                h >= margin - 1e-9,
                "t = {:.3} s ({:?}): DH frame {k} surface at z = {h:.4} m, under the {margin} m clearance (branch {})",
                path.t[i],
                path.phase[i],
                path.branch[i]
            );
        }
        let tcp = f[6].then(&path.tcp).translation.z;
        assert!(tcp >= -MAX_PRESS - 1e-9, "t = {:.3} s: the TCP is at z = {tcp:.4} m, under the table", path.t[i]);
    }
    lowest
}

/// (t, row-major x) of demo `i` of a built-in data file (`data/<file>`, the JSON demo-set
/// schema), for the UR5 path tests.
pub fn demo(file: &str, i: usize) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(root().join("data").join(file)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let d = &v["demos"][i];
    let t = d["t"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let x = d["x"].as_array().unwrap().iter().flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap())).collect();
    (t, x)
}

/// Every shipped set, in the order `mkt eval` reads them (letters/, then pick-place/, sorted).
pub fn shipped_sets() -> Vec<mkt_gmm::demos::DemoSet> {
    let data = root().join("data");
    let mut sets = Vec::new();
    for sub in ["letters", "pick-place"] {
        let mut files: Vec<_> = std::fs::read_dir(data.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        files.sort();
        for f in files {
            let mut s = import_bytes(&f.display().to_string(), &std::fs::read(&f).unwrap()).unwrap();
            s.name = f.file_stem().unwrap().to_string_lossy().into_owned();
            sets.push(s);
        }
    }
    sets
}
