//! Interim WASM bindings for the browser app (`www/`), written by the `www` branch so the page
//! can run before the WASM package (issue 4, `src/wasm.rs`) lands. Conversion only: every call
//! goes straight to the core. When `src/wasm.rs` provides the same calls, this file goes away
//! (see `www/NEEDS.md`).
//!
//! Shapes: bulk arrays are row-major `Float64Array`s (`n × D` for positions, `n × D × D` for
//! covariances, `n × K` for activations); small structured values are plain JS objects.

use js_sys::Float64Array;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::align::AlignParams;
use crate::demos::DemoSet;
use crate::gmm::{EmParams, KChoice};
use crate::gmr::{linspace, Gmr};
use crate::model::{FitParams, GmmJson, Model};

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.len());
    for r in m.row_iter() {
        out.extend(r.iter().copied());
    }
    out
}

/// The crate version.
#[wasm_bindgen(js_name = appVersion)]
pub fn app_version() -> String {
    env!("CARGO_PKG_VERSION").to_owned()
}

/// A validated set of demonstrations.
#[wasm_bindgen(js_name = AppDemoSet)]
pub struct AppDemoSet(DemoSet);

/// One demonstration for drawing: `t` (n) and `x` (n × D, row-major).
#[derive(Serialize)]
struct DemoOut {
    t: Vec<f64>,
    x: Vec<f64>,
}

#[wasm_bindgen(js_class = AppDemoSet)]
impl AppDemoSet {
    /// Spatial dimension D.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> usize {
        self.0.dim()
    }

    /// Number of demonstrations.
    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Demo `i` as `{t: number[], x: number[] (n × D row-major)}`.
    pub fn demo(&self, i: usize) -> Result<JsValue, JsError> {
        let d = self.0.demos().get(i).ok_or_else(|| js_err(format!("demo {i} does not exist; the set has {}", self.0.len())))?;
        let out = DemoOut { t: d.t.clone(), x: row_major(&d.x) };
        serde_wasm_bindgen::to_value(&out).map_err(js_err)
    }
}

/// Reads demonstrations from the bytes of a file called `source` (JSON, CSV, `.mat`).
#[wasm_bindgen(js_name = appImportDemos)]
pub fn app_import_demos(source: &str, bytes: &[u8]) -> Result<AppDemoSet, JsError> {
    crate::import::import_bytes(source, bytes).map(AppDemoSet).map_err(js_err)
}

#[derive(Deserialize)]
#[serde(untagged)]
enum KOption {
    Fixed(f64),
    Named(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FitOptions {
    /// A number, or "auto".
    k: KOption,
    #[serde(default)]
    dtw: bool,
    #[serde(default)]
    samples: Option<usize>,
}

/// A fitted model.
#[wasm_bindgen(js_name = AppModel)]
pub struct AppModel {
    model: Model,
    gmr: Gmr,
}

/// Fits a GMM to `demos`. `options`: `{k: number | "auto", dtw?: bool, samples?: number}`.
#[wasm_bindgen(js_name = appFitModel)]
pub fn app_fit_model(demos: &AppDemoSet, options: JsValue) -> Result<AppModel, JsError> {
    let o: FitOptions = serde_wasm_bindgen::from_value(options).map_err(|e| js_err(format!("fit options: {e}")))?;
    let k = match o.k {
        KOption::Named(s) if s == "auto" => KChoice::AUTO,
        KOption::Fixed(k) if k >= 1.0 && k.fract() == 0.0 && k <= 1e6 => KChoice::Fixed(k as usize),
        KOption::Fixed(k) => return Err(js_err(format!("K must be a whole number ≥ 1 or \"auto\", got {k}"))),
        KOption::Named(s) => return Err(js_err(format!("K must be a whole number ≥ 1 or \"auto\", got \"{s}\""))),
    };
    let align = AlignParams { samples: o.samples.unwrap_or(crate::align::DEFAULT_SAMPLES), dtw: o.dtw, reference: None };
    let params = FitParams { align, k, em: EmParams::default() };
    let (model, _aligned) = Model::fit(&demos.0, &params).map_err(js_err)?;
    let gmr = Gmr::new(&model.gmm);
    Ok(AppModel { model, gmr })
}

#[derive(Serialize)]
struct ReproOut {
    t: Vec<f64>,
    mean: Vec<f64>,
    covariance: Vec<f64>,
    beta: Vec<f64>,
}

#[wasm_bindgen(js_class = AppModel)]
impl AppModel {
    /// Spatial dimension D.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> usize {
        self.model.dim()
    }

    /// The mixture `{priors: [K], means: [K][1+D], covariances: [K][1+D][1+D]}` over (t, x…).
    pub fn gmm(&self) -> Result<JsValue, JsError> {
        serde_wasm_bindgen::to_value(&GmmJson::from(&self.model.gmm)).map_err(js_err)
    }

    /// How it was fitted: `{k, iterations, converged, log_likelihood, bic: [{k, bic, log_likelihood}]}`.
    #[wasm_bindgen(js_name = fitInfo)]
    pub fn fit_info(&self) -> Result<JsValue, JsError> {
        serde_wasm_bindgen::to_value(&self.model.fit).map_err(js_err)
    }

    /// `[t0, t1]`.
    #[wasm_bindgen(js_name = timeRange)]
    pub fn time_range(&self) -> Vec<f64> {
        vec![self.model.time_range.0, self.model.time_range.1]
    }

    /// GMR at `samples` even times: `{t: [n], mean: [n × D], covariance: [n × D × D], beta: [n × K]}`.
    pub fn reproduce(&self, samples: usize) -> Result<JsValue, JsError> {
        let r = self.gmr.predict(&linspace(self.model.time_range.0, self.model.time_range.1, samples.clamp(2, 100_000)));
        let covariance = r.covariance.iter().flat_map(row_major).collect();
        let out = ReproOut { t: r.t.clone(), mean: row_major(&r.mean), covariance, beta: row_major(&r.beta) };
        serde_wasm_bindgen::to_value(&out).map_err(js_err)
    }

    /// GMR means at `times`: `n × D`, row-major.
    #[wasm_bindgen(js_name = meanAt)]
    pub fn mean_at(&self, times: &[f64]) -> Result<Float64Array, JsError> {
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(js_err(format!("time {t} is not a finite number")));
        }
        let mut out = vec![0.0; times.len() * self.model.dim()];
        self.gmr.means_into(times, &mut out);
        Ok(Float64Array::from(out.as_slice()))
    }

    /// The model JSON document.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.model.to_json()
    }
}
