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
use crate::model::{FitParams, Model};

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
#[derive(Debug)]
pub struct AppDemoSet(DemoSet);

#[wasm_bindgen(js_class = AppDemoSet)]
impl AppDemoSet {
    /// Spatial dimension D.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> usize {
        self.0.dim()
    }

    /// Number of demonstrations.
    #[wasm_bindgen(getter, js_name = demoCount)]
    pub fn demo_count(&self) -> usize {
        self.0.len()
    }

    /// Time stamps of demo `index` (length n).
    pub fn times(&self, index: usize) -> Result<Vec<f64>, JsError> {
        Ok(self.demo(index)?.t.clone())
    }

    /// Points of demo `index`, row-major n × D.
    pub fn points(&self, index: usize) -> Result<Vec<f64>, JsError> {
        Ok(row_major(&self.demo(index)?.x))
    }
}

impl AppDemoSet {
    fn demo(&self, i: usize) -> Result<&crate::demos::Demo, JsError> {
        self.0.demos().get(i).ok_or_else(|| js_err(format!("demo {i} does not exist; the set has {}", self.0.len())))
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
#[derive(Debug)]
pub struct AppModel {
    model: Model,
    gmr: Gmr,
}

/// Fits a GMM to `demos`. `options`: `{k: number | "auto", dtw?: bool, samples?: number}`.
#[wasm_bindgen(js_name = appFit)]
pub fn app_fit(demos: &AppDemoSet, options: JsValue) -> Result<AppModel, JsError> {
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
#[serde(rename_all = "camelCase")]
struct FitReport {
    k: usize,
    iterations: usize,
    converged: bool,
    log_likelihood: f64,
    bic: Vec<KScore>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct KScore {
    k: usize,
    bic: f64,
    log_likelihood: f64,
}

#[wasm_bindgen(js_class = AppModel)]
impl AppModel {
    /// Spatial dimension D.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> usize {
        self.model.dim()
    }

    /// Number of components K.
    #[wasm_bindgen(getter, js_name = componentCount)]
    pub fn component_count(&self) -> usize {
        self.model.gmm.n_components()
    }

    /// π_k (length K).
    pub fn priors(&self) -> Vec<f64> {
        self.model.gmm.priors().to_vec()
    }

    /// μ_k over (t, x…), row-major K × (1 + D).
    pub fn means(&self) -> Vec<f64> {
        self.model.gmm.means().iter().flat_map(|m| m.iter().copied().collect::<Vec<_>>()).collect()
    }

    /// Σ_k, row-major K × (1 + D) × (1 + D).
    pub fn covariances(&self) -> Vec<f64> {
        self.model.gmm.covariances().iter().flat_map(row_major).collect()
    }

    /// `{k, iterations, converged, logLikelihood, bic: [{k, bic, logLikelihood}]}`, or undefined.
    #[wasm_bindgen(js_name = fitReport)]
    pub fn fit_report(&self) -> Result<JsValue, JsError> {
        let Some(f) = &self.model.fit else { return Ok(JsValue::UNDEFINED) };
        let report = FitReport {
            k: f.k,
            iterations: f.iterations,
            converged: f.converged,
            log_likelihood: f.log_likelihood,
            bic: f.bic.iter().map(|s| KScore { k: s.k, bic: s.bic, log_likelihood: s.log_likelihood }).collect(),
        };
        serde_wasm_bindgen::to_value(&report).map_err(js_err)
    }

    /// `[t0, t1]`.
    #[wasm_bindgen(js_name = timeRange)]
    pub fn time_range(&self) -> Vec<f64> {
        vec![self.model.time_range.0, self.model.time_range.1]
    }

    /// GMR at `samples` even times: `{t: [n], mean: [n × D], covariance: [n × D × D], beta: [n × K]}`
    /// as Float64Arrays.
    #[wasm_bindgen(js_name = reproduceEvenly)]
    pub fn reproduce_evenly(&self, samples: usize) -> Result<JsValue, JsError> {
        if !(2..=100_000).contains(&samples) {
            return Err(js_err(format!("samples is {samples}; use 2..=100000")));
        }
        let r = self.gmr.predict(&linspace(self.model.time_range.0, self.model.time_range.1, samples));
        let covariance: Vec<f64> = r.covariance.iter().flat_map(row_major).collect();
        let obj = js_sys::Object::new();
        let arr = |v: &[f64]| JsValue::from(Float64Array::from(v));
        for (key, value) in [("t", arr(&r.t)), ("mean", arr(&row_major(&r.mean))), ("covariance", arr(&covariance)), ("beta", arr(&row_major(&r.beta)))] {
            js_sys::Reflect::set(&obj, &key.into(), &value).map_err(|_| js_err("reproduce: could not build the result"))?;
        }
        Ok(obj.into())
    }

    /// GMR means at `times`: `n × D`, row-major.
    pub fn mean(&self, times: &[f64]) -> Result<Vec<f64>, JsError> {
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(js_err(format!("time {t} is not a finite number")));
        }
        let mut out = vec![0.0; times.len() * self.model.dim()];
        self.gmr.means_into(times, &mut out);
        Ok(out)
    }

    /// The model JSON document.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.model.to_json()
    }
}
