//! WebAssembly bindings: the JavaScript face of the core, built by
//! `wasm-pack build --target web` into the npm package `mkt-gmm` (`pkg/`).
//!
//! This module only **converts**: typed arrays ⇄ core types, small option and result objects
//! through serde-wasm-bindgen, core errors → `JsError` (a JS `Error` whose `message` is the
//! core's text). It holds no algorithm. It is the only place that imports wasm-bindgen and
//! compiles only for `wasm32`.
//!
//! Conventions shared by every binding:
//! - bulk data crosses as **row-major `Float64Array`**: an `n × D` array holds sample `i`,
//!   coordinate `d` at index `i·D + d`; an `n × D × D` array holds matrix `i`, entry `(r, c)`
//!   at `i·D² + r·D + c`. Every `///` doc states the shape (they become the `.d.ts` comments);
//! - lengths and shapes are checked here, before the core is touched, and so are the sizes of
//!   what a call would allocate ([`MAX_OUTPUT_VALUES`], [`MAX_FIT_CELLS`]): no input from JS,
//!   however bad, may trap the module; after an error the next valid call works;
//! - handles ([`demos::DemoSetHandle`] = JS `DemoSet`, [`model::ModelHandle`] = JS `Model`)
//!   keep their data in WASM memory; JS calls `.free()` when it drops or replaces one (a
//!   `FinalizationRegistry` frees forgotten ones eventually).
//!
//! Layout, one file per concept: [`demos`] (import, demo sets), [`model`] (fit, GMR, junction
//! times, model JSON), [`transfer`] (the interactive transfer handle, every method compared),
//! [`trajectory`] (trajectory CSV / JSON text), [`ur5`] (UR5 / UR5e FK, IK, singularities, link
//! frames), [`path`] (joint paths and their export).
#![cfg(target_arch = "wasm32")]

pub mod demos;
pub mod model;
pub mod path;
pub mod trajectory;
pub mod transfer;
pub mod ur5;

use wasm_bindgen::prelude::*;

/// Largest number of `f64` values a single result may hold (64 Mi values = 512 MiB).
pub const MAX_OUTPUT_VALUES: usize = 64 * 1024 * 1024;

/// Largest `samples per demo × demos × (largest K + 1 + D)` a fit may need (EM keeps one
/// responsibility per sample and component): 32 Mi values = 256 MiB.
pub const MAX_FIT_CELLS: usize = 32 * 1024 * 1024;

/// Installs `console_error_panic_hook` when the module is instantiated (`init`/`initSync`),
/// so that a bug that panics prints its Rust message on the console.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version, e.g. `"0.1.0"`.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_owned()
}

/// A `JsError` with `message`.
pub(crate) fn js_error(message: impl std::fmt::Display) -> JsError {
    JsError::new(&message.to_string())
}

/// Checks that every value is finite; `cols` locates the bad one as (row, column).
pub(crate) fn check_finite(what: &str, values: &[f64], cols: usize) -> Result<(), JsError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(js_error(format!(
            "{what}: value {} at index {i} (row {}, column {}) is not a finite number; remove or replace NaN and ±Infinity",
            js_number(values[i]),
            i / cols.max(1),
            i % cols.max(1)
        ))),
    }
}

/// `v` as JavaScript would print it (`NaN`, `Infinity`, `1e+300` style for huge values).
pub(crate) fn js_number(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_owned()
    } else if v.is_infinite() {
        if v > 0.0 { "Infinity" } else { "-Infinity" }.to_owned()
    } else if v != 0.0 && !(1e-6..1e21).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Checks that a result of `count` values may be allocated.
pub(crate) fn check_output_size(what: &str, count: Option<usize>) -> Result<(), JsError> {
    match count {
        Some(c) if c <= MAX_OUTPUT_VALUES => Ok(()),
        _ => Err(js_error(format!("{what}: the result would hold more than {MAX_OUTPUT_VALUES} numbers; ask for fewer samples at a time"))),
    }
}

/// Deserialises a small options object (`undefined`/`null` → the defaults). `fields` lists its
/// JS field names: serde-wasm-bindgen reads only the fields it knows, so a misspelt option
/// would otherwise be ignored silently.
pub(crate) fn options_from<T: serde::de::DeserializeOwned + Default>(what: &str, value: JsValue, fields: &[&str]) -> Result<T, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(T::default());
    }
    if !value.is_object() || js_sys::Array::is_array(&value) {
        return Err(js_error(format!("{what}: expected an object, got {}", describe(&value))));
    }
    let object: &js_sys::Object = value.unchecked_ref();
    for key in js_sys::Object::keys(object).iter() {
        let key = key.as_string().unwrap_or_default();
        if !fields.contains(&key.as_str()) {
            return Err(js_error(format!("{what}: unknown field `{key}`; the fields are {}", fields.join(", "))));
        }
    }
    serde_wasm_bindgen::from_value(value).map_err(|e| js_error(format!("{what}: {}", serde_message(e))))
}

/// The text of a serde-wasm-bindgen error (its `Display` adds a JS `Error: ` prefix).
fn serde_message(e: serde_wasm_bindgen::Error) -> String {
    let value = JsValue::from(e);
    match value.dyn_ref::<js_sys::Error>() {
        Some(error) => error.message().into(),
        None => value.as_string().unwrap_or_else(|| "invalid value".to_owned()),
    }
}

/// A short description of a JS value for error messages.
fn describe(value: &JsValue) -> String {
    if js_sys::Array::is_array(value) {
        return "an array".to_owned();
    }
    value.js_typeof().as_string().unwrap_or_else(|| "a value".to_owned())
}

/// Serialises a small result to a plain JS object.
pub(crate) fn to_js<T: serde::Serialize>(value: &T) -> Result<JsValue, JsError> {
    value.serialize(&serde_wasm_bindgen::Serializer::new().serialize_maps_as_objects(true)).map_err(|e| js_error(serde_message(e)))
}

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &'static str = r#"
/** Number of components: a whole number ≥ 1, `"auto"` (BIC over 2..=15) or a BIC range. */
export type KOption = number | "auto" | { min: number; max: number };

/** Options of {@link fit}; every field is optional (defaults as the CLI's `mkt fit`). */
export interface FitOptions {
  /** Number of components K (default `"auto"`: the least BIC over K = 2..=15). */
  k?: KOption;
  /** EM initialisation: `"time"` (K equal time bins, default) or `"kmeans"` (k-means++). */
  init?: "time" | "kmeans";
  /** Seed of the k-means++ initialisation (default 0). */
  seed?: number;
  /** Samples per demo after alignment, 2..=1000000 (default 200). */
  samples?: number;
  /** Warp every demo onto a reference by DTW before resampling (default false). */
  dtw?: boolean;
  /** The DTW reference demo (0-based); default: the demo of median duration. */
  reference?: number;
  /** Relative log-likelihood change that stops EM (default 1e-8). */
  tolerance?: number;
  /** Most EM iterations, 1..=100000 (default 500). */
  maxIterations?: number;
  /** Covariance regulariser: ε_d = value·Var(ξ_d) (`"relative"`, default 1e-4) or ε_d = value. */
  regularization?: { kind: "relative" | "absolute"; value: number };
}

/** The BIC of one K tried. */
export interface KScore {
  k: number;
  /** −2 ln L + P ln N (lower is better). */
  bic: number;
  logLikelihood: number;
  /**
   * The BIC with the effective sample count (N over the demos' autocorrelation), the criterion
   * `k: "auto"` minimises: the chosen K has the least `effectiveBic`, not always the least `bic`.
   */
  effectiveBic: number;
}

/** How a model was fitted. */
export interface FitReport {
  /** The K chosen. */
  k: number;
  /** EM iterations run for that K. */
  iterations: number;
  /** Whether EM met its tolerance. */
  converged: boolean;
  /** Final total log-likelihood. */
  logLikelihood: number;
  /** The BIC of every K tried, by increasing K (one entry for a fixed K). */
  bic: KScore[];
}

/**
 * A GMR reproduction at n times, D spatial dimensions (2 or 3), K components.
 * All arrays are row-major.
 */
export interface Trajectory {
  /** Query times, length n. */
  t: Float64Array;
  /** Mean ξ̂(t), n × D: `mean[i*D + d]`. */
  mean: Float64Array;
  /** Covariance Σ̂(t), n × D × D: `covariance[i*D*D + r*D + c]`. */
  covariance: Float64Array;
  /** Activations β_k(t), n × K: `beta[i*K + k]`; each row sums to 1. */
  beta: Float64Array;
  n: number;
  dim: number;
  k: number;
}

/** A transfer task for `new Transfer(model, task)`; points are plain arrays `[x, y(, z)]`. */
export interface TransferTask {
  /** M ≥ 2 via-points on the source motion (start, end, and any in between), in time order. */
  sourceVia: number[][];
  /** Where each of them should go: M points. */
  targetVia: number[][];
  /** Their times (M, increasing); default: by closest approach along the source reproduction. */
  sourceViaTimes?: number[];
  /** `"auto"` (default: per segment the diagonal A_k or the similarity), `"mkt"` (the paper), `"mkt-similarity"`, or the baselines `"direct"` and `"affine"`. */
  method?: "auto" | "mkt" | "mkt-similarity" | "direct" | "affine";
  /** Output samples over the model's time range (default 200). */
  samples?: number;
  /** New times for the target via-points (M, strictly increasing): re-times the target piecewise linearly. */
  targetViaTimes?: number[];
  /** `"none"` (default) or `"arc-length"`: each segment's duration scaled by its target/source path-length ratio. */
  retime?: "none" | "arc-length";
  /** Exact via-points: the target passes through every via-point (default: true except for `"direct"`). */
  exact?: boolean;
  /** Case-2 scale energy: `"lncosh"` (the paper's) or `"log-square"` (default: auto's choice for `"auto"`, else `"lncosh"`). */
  scaleEnergy?: "lncosh" | "log-square";
}

/** A degenerate case met and handled by a transfer. */
export interface TransferWarning {
  kind: "degenerate_axis" | "coincident_via_points" | "infeasible_axis" | "no_junction_root" | "component_split" | "mode_switched";
  /** What happened and what was done. */
  message: string;
  segment?: number;
  axis?: number;
  first?: number;
  source?: boolean;
  component?: number;
  time?: number;
  /** `mode_switched`: why `auto` used the similarity for the segment. */
  reason?: { kind: "axis_aligned" | "sign_flip" | "scale_ratio"; axis?: number; fraction?: number; gamma?: number; ratio?: number };
}

/** The motion knowledge of one component (the paper's Tables 3–5). */
export interface Knowledge {
  component: number;
  segment: number;
  case: string;
  time_mean: number;
  eta: number[];
  lambda_f: number[];
  lambda_b: number[];
  kappa: number[];
  /** A_k, (1 + D) × (1 + D) over (t, x, y[, z]). */
  a: number[][];
  /** How its segment was mapped (`auto` chooses per segment). */
  mode: "diagonal" | "similarity";
}

/** Metrics of a transfer (`time_ms` is 0: measure it in JS). */
export interface TransferMetrics {
  via_error_mean: number;
  via_error_max: number;
  shape_distance: number;
  jerk: number;
  /** Exact refinement: max ‖Δμ_k‖ / size (0 without `exact`). */
  correction: number;
  /** Exact refinement: max σ_t,k ‖Δb_k‖ / size (0 without `exact`). */
  correction_slope: number;
  time_ms: number;
}

/** A mixture as nested arrays, over (t, x, y[, z]). */
export interface GmmJson {
  priors: number[];
  means: number[][];
  covariances: number[][][];
}

/** The `mkt transfer` result.json document (snake_case, nested arrays). */
export interface TransferResult {
  method: string;
  k: number;
  source: {
    gmm: GmmJson;
    via_times: number[];
    trajectory: { t: number[]; x: number[][] };
    pseudo_via: { t: number[]; x: number[][] };
  };
  target: {
    gmm: GmmJson;
    trajectory: { t: number[]; x: number[][]; covariance: number[][][] };
    pseudo_via: { t: number[]; x: number[][] };
    knowledge: Knowledge[];
  };
  metrics: TransferMetrics;
  warnings: TransferWarning[];
}
"#;

#[wasm_bindgen]
extern "C" {
    /// `FitOptions` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "FitOptions")]
    pub type FitOptionsJs;
    /// `FitReport | undefined` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "FitReport | undefined")]
    pub type FitReportJs;
    /// `Trajectory` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "Trajectory")]
    pub type TrajectoryJs;
    /// `TransferWarning[]` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferWarning[]")]
    pub type TransferWarningsJs;
    /// `TransferResult` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferResult")]
    pub type TransferResultJs;
    /// `TransferTask` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferTask")]
    pub type TransferTaskJs;
}
