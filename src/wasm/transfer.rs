//! Motion knowledge transfer from JS: the interactive `Transfer` handle over the core's
//! [`InteractiveTransfer`] (one code path with `mkt transfer`), and [`compare_methods`], every
//! method on one task.

use wasm_bindgen::prelude::*;

use super::demos::DemoSetHandle;
use super::model::{trajectory_object, ModelHandle};
use super::{
    check_output_size, js_error, output_buffer, performance_now, read_options, to_js, whole_number, JsError, TrajectoryJs,
    TransferResultJs, TransferTaskJs, TransferWarningsJs,
};
use crate::gmr::Gmr;
use crate::model::Model;
use crate::transfer::outcome::{run_method, Outcome};
use crate::transfer::paper::case2::junction_times;
use crate::transfer::retime::retime_result;
use crate::transfer::Retime;
use crate::transfer::{InteractiveTransfer, Method, Task, TaskK, TransferError, TransferResult};

/// The JS `TransferTask` (see the `.d.ts`).
#[derive(Debug, Default)]
struct TransferTask {
    source_via: Vec<Vec<f64>>,
    target_via: Vec<Vec<f64>>,
    source_via_times: Option<Vec<f64>>,
    method: Option<Method>,
    samples: Option<usize>,
    target_via_times: Option<Vec<f64>>,
    retime: Option<Retime>,
    exact: Option<bool>,
    scale_energy: Option<crate::transfer::paper::case2::ScaleEnergy>,
}

impl TransferTask {
    const FIELDS: &'static [&'static str] =
        &["sourceVia", "targetVia", "sourceViaTimes", "method", "samples", "targetViaTimes", "retime", "exact", "scaleEnergy"];

    /// The task object of `what` (code `"invalid_task"`), every field of [`Self::FIELDS`] in its order.
    fn read(what: &str, task: JsValue) -> Result<Self, JsError> {
        read_options!(
            "invalid_task",
            what,
            task,
            Self::FIELDS,
            Self { source_via, target_via, source_via_times, method, samples, target_via_times, retime, exact, scale_energy }
        )
    }

    fn task(self) -> Task {
        Task {
            k: TaskK::default(),
            init: crate::gmm::Init::Time,
            seed: 0,
            samples: self.samples.unwrap_or(crate::align::DEFAULT_SAMPLES),
            method: self.method.unwrap_or_default(),
            source_via: self.source_via,
            source_via_times: self.source_via_times,
            target_via: self.target_via,
            target_via_times: self.target_via_times,
            retime: self.retime.unwrap_or_default(),
            exact: self.exact,
            scale_energy: self.scale_energy,
        }
    }
}

/// A transfer kept ready for interactive use (JS class `Transfer`): the via-points and every
/// quantity that does not depend on the target positions (what depends only on the model and
/// the samples, the activations included, is shared with the model's other transfers). Moving
/// one target via-point (`setTarget`) allocates only its few K-sized buffers, for the call;
/// reading the trajectory (`trajectoryInto`) fills the caller's `Float64Array` (through one
/// n × D scratch vector). Call `.free()` when done, or use `using`.
#[wasm_bindgen(js_name = Transfer)]
#[derive(Debug)]
pub struct TransferHandle {
    engine: InteractiveTransfer,
    /// The source model and the task, kept only for the re-timing step ([`retime_result`]) of
    /// a task that re-times (a prepared transfer holds as little as it can: issue 25).
    retime: Option<Box<(Model, Task)>>,
    /// The source model's time range and alignment, for [`TransferHandle::target_model`].
    time_range: (f64, f64),
    alignment: crate::align::AlignParams,
}

/// Refuses output grids that could not be allocated (n samples × (K + D) values).
fn check_task_size(model: &Model, task: &Task) -> Result<(), JsError> {
    let per_sample = model.gmm.n_components() + model.dim() * (model.dim() + 2) + 2;
    check_output_size("Transfer: samples", task.samples.checked_mul(per_sample)).map_err(|e| e.recoded("invalid_task"))
}

fn start(model: &ModelHandle, task: Task) -> Result<TransferHandle, JsError> {
    check_task_size(&model.model, &task)?;
    let engine = InteractiveTransfer::new(&model.model, &task)?;
    let retimed = task.target_via_times.is_some() || task.retime != Retime::None;
    let (time_range, alignment) = (model.model.time_range, model.model.alignment);
    let retime = retimed.then(|| Box::new((Model { fit: None, ..model.model.clone() }, task)));
    let handle = TransferHandle { engine, retime, time_range, alignment };
    if handle.retimed() {
        handle.result_checked()?; // a bad re-timing throws here, as a bad task does
    }
    Ok(handle)
}

impl TransferHandle {
    /// The target GMR mean (row-major n × D) into `out`: the interactive engine's, or with
    /// re-timing the re-timed reproduction (computed in full).
    fn fill_trajectory(&self, out: &mut [f64]) -> Result<(), JsError> {
        if !self.retimed() {
            return Ok(self.engine.trajectory_into(out)?);
        }
        let r = self.result_checked()?;
        let mean = &r.target_trajectory.mean;
        if out.len() != mean.len() {
            return Err(TransferError::BufferLength { expected: mean.len(), got: out.len(), what: "trajectory, n × D" }.into());
        }
        for (i, row) in mean.row_iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                out[i * mean.ncols() + j] = *v;
            }
        }
        Ok(())
    }

    /// `true` when the task re-times the target (`targetViaTimes` or `retime`).
    fn retimed(&self) -> bool {
        self.retime.is_some()
    }

    /// The full result for the current targets, re-timed as the task asks.
    fn result_checked(&self) -> Result<TransferResult, TransferError> {
        let result = self.engine.result()?;
        match self.retime.as_deref() {
            Some((model, task)) => retime_result(model, task, result),
            None => Ok(result),
        }
    }
}

#[wasm_bindgen(js_class = Transfer)]
impl TransferHandle {
    /// Prepares a transfer of `model` to new via-points and applies the task's targets.
    ///
    /// `task`: `{ sourceVia: [[x, y(, z)], ...] (M ≥ 2 points on the source motion),
    /// targetVia: [[x, y(, z)], ...] (M), sourceViaTimes?: [t, ...] (M, increasing; default:
    /// by closest approach along the source reproduction), method?: "auto" | "mkt" |
    /// "mkt-similarity" | "direct" | "affine" (default "auto"), samples?: number (output samples, default 200),
    /// exact?: boolean (exact via-points; default true except for "direct"), scaleEnergy?:
    /// "lncosh" | "log-square" (Case-2 scale energy) }`; method "auto" (the default) chooses
    /// per segment between the diagonal A_k and the similarity.
    ///
    /// Throws on a bad task (counts, dimensions, NaN, times; the message names the fix). A
    /// segment between two via-points that holds no component gets a split component.
    #[wasm_bindgen(constructor)]
    pub fn new(model: &ModelHandle, task: TransferTaskJs) -> Result<TransferHandle, JsError> {
        let task = TransferTask::read("Transfer task", task.into())?;
        start(model, task.task()).map_err(|e| e.with_js_fields(TransferTask::FIELDS))
    }

    /// Prepares a transfer from a task document in the `mkt transfer --task` JSON schema
    /// (`{"method", "samples", "source_via", "source_via_times"?, "target_via"}`; `k`, `init`
    /// and `seed` are for fitting and are ignored here).
    #[wasm_bindgen(js_name = fromTaskJson)]
    pub fn from_task_json(model: &ModelHandle, text: &str) -> Result<TransferHandle, JsError> {
        start(model, Task::from_json(text)?)
    }

    /// Moves target via-point `index` (0-based, a whole number) to `position` (length D) and
    /// updates the transfer (component maps, target means, priors by Eq. 10). Throws on a bad
    /// index, length or value; the transfer is then unchanged.
    #[wasm_bindgen(js_name = setTarget)]
    pub fn set_target(&mut self, #[wasm_bindgen(unchecked_param_type = "number")] index: JsValue, position: &[f64]) -> Result<(), JsError> {
        let index = whole_number("Transfer.setTarget: index", &index)?;
        self.engine.set_target(index, position).map_err(|e| JsError::from(e).with_js_fields(TransferTask::FIELDS))
    }

    /// The target GMR mean at the output times `times()`: row-major n × D.
    pub fn trajectory(&self) -> Result<Vec<f64>, JsError> {
        let mut out = vec![0.0; self.engine.n_samples() * self.engine.dim()];
        self.fill_trajectory(&mut out)?;
        Ok(out)
    }

    /// The target GMR mean written into `out`, a `Float64Array` (row-major n × D,
    /// `out.length` = `sampleCount · dim`): no new JS array per call, for a drag loop (with
    /// re-timing, the re-timed reproduction, which is computed in full).
    #[wasm_bindgen(js_name = trajectoryInto)]
    pub fn trajectory_into(&self, #[wasm_bindgen(unchecked_param_type = "Float64Array")] out: JsValue) -> Result<(), JsError> {
        let target = output_buffer("Transfer.trajectoryInto: out", &out)?;
        let mut values = vec![0.0; target.length() as usize];
        self.fill_trajectory(&mut values)?;
        target.copy_from(&values);
        Ok(())
    }

    /// Spatial dimension D.
    #[wasm_bindgen(getter, unchecked_return_type = "2 | 3")]
    pub fn dim(&self) -> usize {
        self.engine.dim()
    }

    /// Number of via-points M.
    #[wasm_bindgen(getter, js_name = viaCount)]
    pub fn via_count(&self) -> usize {
        self.engine.n_via()
    }

    /// Number of output samples n.
    #[wasm_bindgen(getter, js_name = sampleCount)]
    pub fn sample_count(&self) -> usize {
        self.engine.n_samples()
    }

    /// The method it runs (`TransferMethod`): `"auto"`, `"mkt"`, `"mkt-similarity"`, `"direct"` or `"affine"`.
    #[wasm_bindgen(getter, unchecked_return_type = "TransferMethod")]
    pub fn method(&self) -> String {
        self.engine.method().name().to_owned()
    }

    /// The output times, length n (evenly over the model's time range, or over the warped
    /// range with re-timing).
    pub fn times(&self) -> Result<Vec<f64>, JsError> {
        if !self.retimed() {
            return Ok(self.engine.times().to_vec());
        }
        Ok(self.result_checked()?.target_trajectory.t)
    }

    /// The via-point times t_m, length M.
    #[wasm_bindgen(js_name = viaTimes)]
    pub fn via_times(&self) -> Vec<f64> {
        self.engine.via_times().to_vec()
    }

    /// The current target priors π^tar (Eq. 10), length K.
    pub fn priors(&self) -> Vec<f64> {
        self.engine.priors().to_vec()
    }

    /// The current target pseudo via-points (Case 2), row-major P × D.
    #[wasm_bindgen(js_name = pseudoVia)]
    pub fn pseudo_via(&self) -> Result<Vec<f64>, JsError> {
        let mut out = vec![0.0; self.engine.n_pseudo() * self.engine.dim()];
        self.engine.pseudo_via_into(&mut out)?;
        Ok(out)
    }

    /// The current warnings (degenerate cases handled): `[{ kind, ..., message }]`.
    pub fn warnings(&self) -> Result<TransferWarningsJs, JsError> {
        Ok(to_js(&self.engine.warnings())?.into())
    }

    /// The full result for the current targets as the `mkt transfer` result.json document
    /// (target GMM, both reproductions, pseudo via-points, motion knowledge, metrics with
    /// `time_ms` 0, warnings).
    #[wasm_bindgen(js_name = resultJson)]
    pub fn result_json(&self) -> Result<String, JsError> {
        let result = self.result_checked()?;
        serde_json::to_string(&result.to_json()).map_err(js_error)
    }

    /// The full result as a plain object with the fields of `resultJson()`, named in camelCase
    /// (`pseudoVia`, `viaErrorMax`; `resultJson()` keeps result.json's snake_case).
    pub fn result(&self) -> Result<TransferResultJs, JsError> {
        Ok(to_js(&self.result_checked()?.to_json())?.into())
    }

    /// The target reproduction for the current targets at the output times `times()`: the
    /// mean (n × D), covariance (n × D × D) and activations β (n × K), row-major, as
    /// `Model.reproduce` gives them (see `Trajectory`).
    #[wasm_bindgen(js_name = targetTrajectory)]
    pub fn target_trajectory(&self) -> Result<TrajectoryJs, JsError> {
        trajectory_object(&self.result_checked()?.target_trajectory)
    }

    /// The junction times of the target model for the current targets (Eq. 11), K − 1
    /// values in time order (see `Model.junctionTimes`).
    #[wasm_bindgen(js_name = junctionTimes)]
    pub fn junction_times(&self) -> Result<Vec<f64>, JsError> {
        let target = self.result_checked()?.target;
        Ok(junction_times(&target, &Gmr::new(&target)))
    }

    /// The transfer's data for `JSON.stringify(transfer)`: the same object as `result()`.
    #[wasm_bindgen(js_name = toJSON)]
    pub fn to_plain(&self) -> Result<TransferResultJs, JsError> {
        self.result()
    }

    /// The target model for the current targets, as a `Model` (to reproduce with covariance
    /// and β, or to save as JSON).
    #[wasm_bindgen(js_name = targetModel)]
    pub fn target_model(&self) -> Result<ModelHandle, JsError> {
        let result = self.result_checked()?;
        let time_range = result.target_time_range(self.time_range);
        let model = Model::new(result.target, time_range, self.alignment, None);
        Ok(ModelHandle::new(model))
    }
}

/// Runs every method (`"auto"`, `"mkt"`, `"mkt-similarity"`, `"affine"`, `"direct"`, then the
/// KMP baseline `"kmp"`) on the same task (the task's own `method` is ignored), for an overlay
/// and a metrics table. `"promp"` learns from the demos, which a model does not hold: use
/// [`compare_methods_with_demos`] for it.
///
/// Returns `[{method, trajectory: Trajectory (the target reproduction at the task's samples:
/// typed arrays, row-major), metrics (with `timeMs`, the wall time of that method's call
/// measured here by `performance.now()`), warnings}]`, one per method. Throws as `new Transfer` on a bad task.
#[wasm_bindgen(js_name = compareMethods, unchecked_return_type = "MethodComparison[]")]
pub fn compare_methods(model: &ModelHandle, task: TransferTaskJs) -> Result<JsValue, JsError> {
    compare(model, task, None)
}

/// As [`compare_methods`], plus `"promp"` (the ProMP baseline) learned from `demos`, the demo
/// set the model was fitted on (aligned with the model's own alignment settings).
#[wasm_bindgen(js_name = compareMethodsWithDemos, unchecked_return_type = "MethodComparison[]")]
pub fn compare_methods_with_demos(model: &ModelHandle, task: TransferTaskJs, demos: &DemoSetHandle) -> Result<JsValue, JsError> {
    let aligned = crate::align::align(&demos.set, &model.model.alignment)?;
    if aligned.dim() != model.model.dim() {
        return Err(js_error(format!(
            "compareMethodsWithDemos: the demos are {}D but the model is {}D; give the demos the model was fitted on",
            aligned.dim(),
            model.model.dim()
        )));
    }
    compare(model, task, Some(&aligned))
}

fn compare(model: &ModelHandle, task: TransferTaskJs, aligned: Option<&crate::align::Aligned>) -> Result<JsValue, JsError> {
    let task = TransferTask::read("compareMethods task", task.into())?;
    let task = task.task();
    check_task_size(&model.model, &task)?;
    compare_all(model, aligned, &task).map_err(|e| e.with_js_fields(TransferTask::FIELDS))
}

/// The target trajectory of one method's outcome as the JS `Trajectory` object: a mixture
/// method's whole GMR reproduction; a trajectory baseline's (ProMP, KMP) only `t`, `mean`, `n`
/// and `dim` (it has no mixture, so no covariance by component nor activations).
pub(crate) fn outcome_trajectory(outcome: &Outcome) -> Result<JsValue, JsError> {
    if let Outcome::Mixture(r) = outcome {
        return Ok(trajectory_object(&r.target_trajectory)?.into());
    }
    let (times, trajectory) = (outcome.times(), outcome.target_mean());
    let d = trajectory.ncols();
    let mean: Vec<f64> = trajectory.row_iter().flat_map(|row| row.iter().copied().collect::<Vec<_>>()).collect();
    let obj = js_sys::Object::new();
    let put = |k: &str, v: &JsValue| js_sys::Reflect::set(&obj, &k.into(), v).map(drop);
    put("t", &js_sys::Float64Array::from(times).into())
        .and_then(|_| put("mean", &js_sys::Float64Array::from(&mean[..]).into()))
        .and_then(|_| put("n", &JsValue::from(times.len() as u32)))
        .and_then(|_| put("dim", &JsValue::from(d as u32)))
        .map_err(|_| js_error(format!("could not build the {} trajectory", outcome.method().name())))?;
    Ok(obj.into())
}

/// Every method on `task` (the mixture methods, `"kmp"`, and `"promp"` when the aligned demos
/// are given), as
/// `compareMethods` returns them.
fn compare_all(model: &ModelHandle, aligned: Option<&crate::align::Aligned>, task: &Task) -> Result<JsValue, JsError> {
    let methods: Vec<Method> = Method::every().filter(|m| aligned.is_some() || !Method::NEEDS_DEMOS.contains(m)).collect();
    let rows = js_sys::Array::new();
    for method in methods {
        let start = performance_now();
        let outcome = run_method(&model.model, aligned, task, method)?;
        let mut metrics = *outcome.metrics();
        metrics.time_ms = performance_now() - start;
        let trajectory = outcome_trajectory(&outcome)?;
        let (metrics, warnings) = (to_js(&metrics)?, to_js(&outcome.warnings())?);
        let row = js_sys::Object::new();
        let set = |key: &str, value: &JsValue| js_sys::Reflect::set(&row, &key.into(), value).map(drop);
        set("method", &method.name().into())
            .and_then(|_| set("trajectory", &trajectory))
            .and_then(|_| set("metrics", &metrics))
            .and_then(|_| set("warnings", &warnings))
            .map_err(|_| js_error("compareMethods: could not build the result object"))?;
        rows.push(&row);
    }
    Ok(rows.into())
}

#[wasm_bindgen(typescript_custom_section)]
const COMPARE_TYPES: &'static str = r#"
/** The target trajectory of a trajectory baseline (`"promp"`, `"kmp"`) in {@link compareMethods}: no mixture, so no covariance by component nor activations. */
export interface MeanTrajectory {
  /** Output times, length n. */
  t: Float64Array;
  /** Mean, n × D, row-major: `mean[i*D + d]`. */
  mean: Float64Array;
  /** Number of times n. */
  n: number;
  /** Spatial dimension D (2 or 3). */
  dim: 2 | 3;
  /** The same with plain arrays (`JSON.stringify` calls it). */
  toJSON(): { t: number[]; mean: number[]; n: number; dim: 2 | 3 };
}

/** One mixture method's result in {@link compareMethods} (every method but the trajectory baselines `"kmp"` and `"promp"`). */
export interface MixtureComparison {
  /** The method. */
  method: TransferMethod;
  /** The target reproduction at the task's samples. */
  trajectory: Trajectory;
  /** Via-point error, shape distance, jerk; `timeMs` measured around the method's call (performance.now()). */
  metrics: TransferMetrics;
  /** Degenerate cases handled. */
  warnings: TransferWarning[];
  /** The same with plain arrays (`JSON.stringify` calls it). */
  toJSON(): MethodComparisonData;
}

/** The row of a trajectory baseline (`"kmp"` in {@link compareMethods}, `"promp"` in {@link compareMethodsWithDemos}): its trajectory is a {@link MeanTrajectory}. */
export interface BaselineComparison {
  /** The method. */
  method: "kmp" | "promp";
  /** The target trajectory at the task's samples (mean only). */
  trajectory: MeanTrajectory;
  /** Via-point error, shape distance, jerk; `timeMs` measured around the method's call (performance.now()). */
  metrics: TransferMetrics;
  /** Degenerate cases handled. */
  warnings: TransferWarning[];
  /** The same with plain arrays (`JSON.stringify` calls it). */
  toJSON(): MethodComparisonData;
}

/** One method's result: test `row.method` (not `"kmp"` nor `"promp"`) before reading `row.trajectory.covariance`. */
// One member per baseline, so that `row.method !== "kmp" && row.method !== "promp"` narrows to
// a mixture's row (a member whose discriminant is a union of literals is never narrowed away).
export type MethodComparison = MixtureComparison | (BaselineComparison & { method: "kmp" }) | (BaselineComparison & { method: "promp" });

/** A {@link MethodComparison} as `toJSON()` gives it: typed arrays as plain arrays. */
export interface MethodComparisonData {
  method: Method;
  trajectory: { t: number[]; mean: number[]; n: number; dim: 2 | 3; covariance?: number[]; beta?: number[]; k?: number };
  metrics: TransferMetrics;
  warnings: TransferWarning[];
}
"#;
