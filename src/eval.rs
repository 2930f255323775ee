//! The evaluation behind `mkt eval` (issue 11): every method on seeded perturbed tasks over
//! demo sets, with summary measures. No printing, no files, no clock: the CLI reads the sets
//! and prints the tables.
//!
//! **Tasks.** Each set is fitted with the default settings (K by BIC, 200 samples). Its source
//! via-points are samples of the source GMR mean: the start, the interior extrema of y (of z
//! for 3D sets; at most [`MAX_INTERIOR`], at least [`MIN_GAP`] samples apart and from the
//! ends) and the end, with their sample times as `source_via_times`. Size = the
//! bounding-box diagonal of the source mean. Perturbations ([`Perturbation::ALL`]) of the
//! target via-points:
//! - `move 0.1`, `move 0.25`: every via-point moved by N(0, (σ · size)²) per axis (seeded);
//! - `rotate 90`: rotated by 90° about their centroid (in the plane; about z in 3D);
//! - `mirror`: x ↦ −x about their centroid;
//! - `x3`, `x0.3`: scaled about their centroid;
//! - `insert`: a new via-point at a random sample time (at least [`MIN_GAP`] samples from the
//!   others), its target moved by N(0, (0.1 · size)²), the other targets left in place.
//!
//! Random perturbations run `trials` times per set, the fixed ones once.
//!
//! **Measures** per task and method: the largest via error / size; the Procrustes shape
//! distance to the source mean ([`crate::transfer::metrics::procrustes_disparity`]); the jerk
//! ratio J^tar / J^src ([`crate::transfer::metrics::normalised_jerk`]); extra self-crossings
//! max(0, c^tar − c^src), c the number of proper crossings of non-adjacent segments of the
//! polyline (projected on (x, y) in 3D; [`self_crossings`]). A task that errors is a failure,
//! listed with its error. Summaries: median, p90 (nearest rank) and max over the successful
//! tasks, success rate over all; and, per method, the largest jump of a drag sweep over the
//! unperturbed tasks ([`drag`]: each via-point dragged in two directions over 0.6 × size in
//! 200 steps, the largest move of the trajectory between two steps over the step).

pub mod drag;

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::align::Aligned;
use crate::demos::DemoSet;
use crate::gmm::FitError;
use crate::model::{FitParams, Model};
use crate::transfer::metrics::bounding_diagonal;
use crate::transfer::metrics::normalised_jerk;
use crate::transfer::outcome::{run_method_with, BaselineParams};
use crate::transfer::{Method, Task};

/// Most interior extrema taken as via-points.
pub const MAX_INTERIOR: usize = 6;

/// Fewest samples between two via-points (and from the ends).
pub const MIN_GAP: usize = 6;

/// Output samples of every task.
pub const SAMPLES: usize = 200;

/// A perturbation of the target via-points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Perturbation {
    /// Every via-point moved by N(0, (σ size)²) per axis.
    Move(f64),
    /// Rotation by 90° about the centroid.
    Rotate90,
    /// x ↦ −x about the centroid.
    Mirror,
    /// Uniform scale about the centroid.
    Scale(f64),
    /// A new via-point at a random time.
    Insert,
}

impl Perturbation {
    /// Every perturbation, in table order.
    pub const ALL: [Perturbation; 7] = [
        Perturbation::Move(0.1),
        Perturbation::Move(0.25),
        Perturbation::Rotate90,
        Perturbation::Mirror,
        Perturbation::Scale(3.0),
        Perturbation::Scale(0.3),
        Perturbation::Insert,
    ];

    /// Its name in the tables.
    pub fn name(&self) -> String {
        match self {
            Self::Move(s) => format!("move {s}"),
            Self::Rotate90 => "rotate 90".into(),
            Self::Mirror => "mirror".into(),
            Self::Scale(s) => format!("x{s}"),
            Self::Insert => "insert".into(),
        }
    }

    /// `true` for the seeded random ones (run `trials` times).
    pub fn is_random(&self) -> bool {
        matches!(self, Self::Move(_) | Self::Insert)
    }
}

/// Settings of an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalParams {
    /// Trials of every random perturbation per set.
    pub trials: usize,
    /// Seed of the perturbations.
    pub seed: u64,
    /// The methods (default: [`Method::every`]: [`Method::ALL`] then the trajectory baselines).
    pub methods: Vec<Method>,
    /// The perturbations (default: [`Perturbation::ALL`]).
    pub perturbations: Vec<Perturbation>,
    /// Steps of each drag of the drag sweep ([`drag`]; 0: no sweep). Default [`drag::DRAG_STEPS`].
    pub drag_steps: usize,
    /// The parameters of the trajectory baselines (default: their defaults; docs/kmp.md tunes
    /// them through this).
    pub baselines: BaselineParams,
}

impl Default for EvalParams {
    fn default() -> Self {
        Self {
            trials: 4,
            seed: 0,
            methods: Method::every().collect(),
            perturbations: Perturbation::ALL.to_vec(),
            drag_steps: drag::DRAG_STEPS,
            baselines: BaselineParams::default(),
        }
    }
}

/// The measures of one successful task.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Measures {
    /// Largest via error / size.
    pub via_error: f64,
    /// Procrustes shape distance to the source.
    pub shape_distance: f64,
    /// J^tar / J^src.
    pub jerk_ratio: f64,
    /// max(0, crossings of the target − crossings of the source).
    pub extra_crossings: usize,
    /// The target GMR's spread over the source's ([`drag::relative_spread`] of each; `None`
    /// for `promp` and `kmp`, which have no mixture).
    pub spread_ratio: Option<f64>,
}

/// One task of one method.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Record {
    /// Set name.
    pub set: String,
    /// Perturbation name.
    pub perturbation: String,
    /// Trial index.
    pub trial: usize,
    /// Method name.
    pub method: &'static str,
    /// The measures, or the error message.
    pub outcome: Result<Measures, String>,
}

/// Summary of one method over a group of tasks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Method name.
    pub method: &'static str,
    /// Tasks run.
    pub tasks: usize,
    /// Tasks that succeeded.
    pub successes: usize,
    /// Via error / size: median, p90, max.
    pub via_error: [f64; 3],
    /// Shape distance: median, p90.
    pub shape_distance: [f64; 2],
    /// Median jerk ratio.
    pub jerk_ratio_median: f64,
    /// Extra self-crossings, mean per successful task.
    pub extra_crossings_mean: f64,
    /// The largest spread ratio over the tasks (`None` for the methods without a mixture).
    pub spread_max: Option<f64>,
    /// The largest jump of the drag sweep, in cursor steps ([`drag`]; in the overall summary
    /// only, `None` elsewhere and for the methods that need the demos).
    pub drag_jump: Option<f64>,
    /// The largest spread ratio over the drag sweep's states (as [`Self::drag_jump`]).
    pub drag_spread: Option<f64>,
}

/// Everything an evaluation produces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// Every task of every method.
    pub records: Vec<Record>,
    /// One summary per method over all tasks.
    pub overall: Vec<Summary>,
    /// Per perturbation (name), one summary per method.
    pub by_perturbation: Vec<(String, Vec<Summary>)>,
}

/// Proper crossings between non-adjacent segments of the polyline through the rows of `x`
/// (first two coordinates).
pub fn self_crossings(x: &DMatrix<f64>) -> usize {
    let n = x.nrows();
    let p = |i: usize| (x[(i, 0)], x[(i, 1)]);
    let orient = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    let mut count = 0;
    for i in 0..n.saturating_sub(1) {
        let (a, b) = (p(i), p(i + 1));
        for j in i + 2..n - 1 {
            let (c, d) = (p(j), p(j + 1));
            let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                count += 1;
            }
        }
    }
    count
}

/// Source via-point sample indices (see the module docs).
pub fn via_indices(mean: &DMatrix<f64>) -> Vec<usize> {
    let n = mean.nrows();
    let axis = mean.ncols() - 1; // y in 2D, z in 3D
    let mut idx = vec![0];
    for i in 1..n - 1 {
        let (a, b, c) = (mean[(i - 1, axis)], mean[(i, axis)], mean[(i + 1, axis)]);
        if (b - a) * (c - b) < 0.0 && i >= MIN_GAP && i + MIN_GAP < n && i >= idx[idx.len() - 1] + MIN_GAP && idx.len() <= MAX_INTERIOR {
            idx.push(i);
        }
    }
    idx.push(n - 1);
    idx
}

fn normal(rng: &mut Pcg64) -> f64 {
    // Box–Muller.
    let u: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Source and target via-points and the source via times for one perturbation.
fn perturbed(
    p: Perturbation,
    mean: &DMatrix<f64>,
    times: &[f64],
    base: &[usize],
    size: f64,
    rng: &mut Pcg64,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let d = mean.ncols();
    let mut idx = base.to_vec();
    let mut inserted = None;
    if p == Perturbation::Insert {
        let n = mean.nrows();
        let free: Vec<usize> = (MIN_GAP..n - MIN_GAP).filter(|i| idx.iter().all(|j| i.abs_diff(*j) >= MIN_GAP)).collect();
        if !free.is_empty() {
            let i = free[rng.random_range(0..free.len())];
            idx.push(i);
            idx.sort_unstable();
            inserted = Some(i);
        }
    }
    let src: Vec<Vec<f64>> = idx.iter().map(|&i| mean.row(i).iter().copied().collect()).collect();
    let centroid: Vec<f64> = (0..d).map(|a| src.iter().map(|q| q[a]).sum::<f64>() / src.len() as f64).collect();
    let tar = idx
        .iter()
        .zip(&src)
        .map(|(&i, q)| {
            let c: Vec<f64> = (0..d).map(|a| q[a] - centroid[a]).collect();
            let mut out = q.clone();
            match p {
                Perturbation::Move(s) => (0..d).for_each(|a| out[a] += s * size * normal(rng)),
                Perturbation::Rotate90 => {
                    out[0] = centroid[0] - c[1];
                    out[1] = centroid[1] + c[0];
                }
                Perturbation::Mirror => out[0] = centroid[0] - c[0],
                Perturbation::Scale(s) => (0..d).for_each(|a| out[a] = centroid[a] + s * c[a]),
                Perturbation::Insert => {
                    if inserted == Some(i) {
                        (0..d).for_each(|a| out[a] += 0.1 * size * normal(rng));
                    }
                }
            }
            out
        })
        .collect();
    (src, tar, idx.iter().map(|&i| times[i]).collect())
}

fn measures(outcome: &crate::transfer::outcome::Outcome, size: f64, source_jerk: f64, source_crossings: usize) -> Measures {
    let m = outcome.metrics();
    let jerk = normalised_jerk(outcome.times(), outcome.target_mean());
    Measures {
        via_error: m.via_error_max / size,
        shape_distance: m.shape_distance,
        jerk_ratio: if source_jerk > 0.0 { jerk / source_jerk } else { f64::NAN },
        extra_crossings: self_crossings(outcome.target_mean()).saturating_sub(source_crossings),
        spread_ratio: outcome.spread_ratio(),
    }
}

/// Runs every method of `params` on every perturbed task of every set (name, demos).
///
/// # Errors
/// [`FitError`] when a set cannot be fitted (the set's name is in the message).
pub fn evaluate(sets: &[DemoSet], params: &EvalParams) -> Result<Report, FitError> {
    let mut records = Vec::new();
    let mut jumps: Vec<(&'static str, drag::DragFigures)> = Vec::new();
    let mut rng = Pcg64::seed_from_u64(params.seed);
    for set in sets {
        let fit = FitParams::default();
        let (model, aligned): (Model, Aligned) = Model::fit(set, &fit)?;
        let source = model.reproduce(SAMPLES);
        let size = bounding_diagonal(&source.mean);
        let base = via_indices(&source.mean);
        let source_jerk = normalised_jerk(&source.t, &source.mean);
        let source_crossings = self_crossings(&source.mean);
        if params.drag_steps > 0 {
            jumps.extend(drag_jumps(&model, &source, &base, params));
        }
        for &p in &params.perturbations {
            let trials = if p.is_random() { params.trials } else { 1 };
            for trial in 0..trials {
                let (src, tar, times) = perturbed(p, &source.mean, &source.t, &base, size, &mut rng);
                let doc = serde_json::json!({"samples": SAMPLES, "source_via": src, "source_via_times": times, "target_via": tar});
                let task = Task::from_json(&doc.to_string()).expect("the evaluation's task documents are valid JSON of the schema");
                for &method in &params.methods {
                    let outcome = run_method_with(&model, Some(&aligned), &task, method, &params.baselines)
                        .map(|o| measures(&o, size, source_jerk, source_crossings))
                        .map_err(|e| e.to_string());
                    records.push(Record { set: set.name.clone(), perturbation: p.name(), trial, method: method.name(), outcome });
                }
            }
        }
    }
    let mut overall = summarise(&records, &params.methods, |_| true);
    if params.drag_steps > 0 {
        for s in overall.iter_mut() {
            let figures = || jumps.iter().filter(|(m, _)| *m == s.method).map(|(_, f)| f);
            s.drag_jump = figures().map(|f| f.jump).reduce(f64::max);
            s.drag_spread = figures().map(|f| f.spread_ratio).reduce(f64::max);
        }
    }
    let by_perturbation = params
        .perturbations
        .iter()
        .map(|p| {
            let name = p.name();
            let s = summarise(&records, &params.methods, |r| r.perturbation == name);
            (name, s)
        })
        .collect();
    Ok(Report { records, overall, by_perturbation })
}

/// The drag sweep measures the spread of every this many states (and of the first and the last):
/// a full result per measured state made `mkt eval` 4 × slower (24 → 106 s) when every state was measured, 2.6 × every 5th.
pub const DRAG_MEASURE_EVERY: usize = 10;

/// The drag sweep of one set: the unperturbed task (targets at the source via-points), each
/// via-point dragged in two directions over [`drag::DRAG_LENGTH`] × size, per method (the
/// methods without a mixture, `promp` and `kmp`, have no interactive session and are skipped:
/// `kmp` was counted as an infinite jump), with the spread ratio of every state. A drag that
/// errors counts as an infinite jump and spread.
fn drag_jumps(
    model: &Model,
    source: &crate::gmr::Reproduction,
    base: &[usize],
    params: &EvalParams,
) -> Vec<(&'static str, drag::DragFigures)> {
    let failed = drag::DragFigures {
        jump: f64::INFINITY,
        jump_step: 0,
        spread_ratio: f64::INFINITY,
        mean_distance: f64::INFINITY,
        via_error: f64::INFINITY,
    };
    let mut out = Vec::new();
    for &method in params.methods.iter().filter(|m| m.mixture_refusal().is_none()) {
        let task = unperturbed_task(source, base, method);
        for i in 0..base.len() {
            for direction in drag::directions(model.dim(), 2) {
                let spec = drag::Drag { via: i, direction, length: drag::DRAG_LENGTH, steps: params.drag_steps };
                out.push((method.name(), drag::drag(model, &task, &spec, DRAG_MEASURE_EVERY).unwrap_or(failed)));
            }
        }
    }
    out
}

/// The unperturbed task of the drag sweep: `method` with the source and target via-points both
/// at the rows `base` of the source reproduction `source` ([`via_indices`]).
pub fn unperturbed_task(source: &crate::gmr::Reproduction, base: &[usize], method: Method) -> Task {
    let via: Vec<Vec<f64>> = base.iter().map(|&i| source.mean.row(i).iter().copied().collect()).collect();
    let times: Vec<f64> = base.iter().map(|&i| source.t[i]).collect();
    let doc = serde_json::json!({"samples": SAMPLES, "method": method, "source_via": via, "source_via_times": times, "target_via": via});
    Task::from_json(&doc.to_string()).expect("the evaluation's task documents are valid JSON of the schema")
}

/// Nearest-rank quantile of sorted values (NaN for none).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn summarise(records: &[Record], methods: &[Method], keep: impl Fn(&Record) -> bool) -> Vec<Summary> {
    methods
        .iter()
        .map(|m| {
            let rows: Vec<&Record> = records.iter().filter(|r| r.method == m.name() && keep(r)).collect();
            let ok: Vec<&Measures> = rows.iter().filter_map(|r| r.outcome.as_ref().ok()).collect();
            let sorted = |f: &dyn Fn(&Measures) -> f64| {
                let mut v: Vec<f64> = ok.iter().map(|x| f(x)).filter(|v| v.is_finite()).collect();
                v.sort_by(f64::total_cmp);
                v
            };
            let via = sorted(&|x| x.via_error);
            let shape = sorted(&|x| x.shape_distance);
            let jerk = sorted(&|x| x.jerk_ratio);
            Summary {
                method: m.name(),
                tasks: rows.len(),
                successes: ok.len(),
                via_error: [quantile(&via, 0.5), quantile(&via, 0.9), via.last().copied().unwrap_or(f64::NAN)],
                shape_distance: [quantile(&shape, 0.5), quantile(&shape, 0.9)],
                jerk_ratio_median: quantile(&jerk, 0.5),
                extra_crossings_mean: if ok.is_empty() {
                    f64::NAN
                } else {
                    ok.iter().map(|x| x.extra_crossings as f64).sum::<f64>() / ok.len() as f64
                },
                spread_max: ok.iter().filter_map(|x| x.spread_ratio).reduce(f64::max),
                drag_jump: None,
                drag_spread: None,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_figure_eight_crosses_itself_once_and_a_circle_never() {
        let n = 400;
        let eight = DMatrix::from_fn(n, 2, |i, j| {
            // From the left tip through the origin (s = 0, π) to just before the left tip again.
            let s = -std::f64::consts::FRAC_PI_2 + (std::f64::consts::TAU - 0.1) * i as f64 / (n - 1) as f64;
            if j == 0 {
                s.sin()
            } else {
                (2.0 * s).sin() / 2.0
            }
        });
        assert_eq!(self_crossings(&eight), 1);
        let arc = DMatrix::from_fn(n, 2, |i, j| {
            let s = 0.9 * std::f64::consts::TAU * i as f64 / (n - 1) as f64;
            if j == 0 {
                s.cos()
            } else {
                s.sin()
            }
        });
        assert_eq!(self_crossings(&arc), 0);
    }

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 5.0);
        assert_eq!(quantile(&v, 0.9), 9.0);
        assert_eq!(quantile(&v, 1.0), 10.0);
    }
}
