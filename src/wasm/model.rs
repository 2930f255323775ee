//! Fitting ([`fit`]), the `Model` handle, GMR reproduction and model JSON.

use serde::Deserialize;
use wasm_bindgen::prelude::*;

use super::demos::DemoSetHandle;
use super::{
    check_finite, check_output_size, js_error, js_number, output_buffer, whole_number, FitOptionsJs, FitReportJs, JsError, OptionReader,
    TrajectoryJs, MAX_FIT_CELLS,
};
use crate::align::AlignParams;
use crate::gmm::{EmParams, Init, KChoice, Regularization};
use crate::gmr::{linspace, Gmr, Reproduction};
use crate::model::{FitParams, Model};
use crate::transfer::paper::case2::junction_times;

/// Largest K the bindings accept (fixed or as the top of an `auto` range).
pub const MAX_COMPONENTS: usize = 100;

/// The message of every refused `k`.
const K_MESSAGE: &str = "`k` must be a whole number ≥ 1, \"auto\" or {min, max} with 1 ≤ min ≤ max";

/// `k` as JS gives it: a number, `"auto"` or `{min, max}`. Read from the JS value itself, with
/// what serde-wasm-bindgen accepted for `#[serde(untagged)] enum { Fixed(usize), Word(String),
/// Range { min: usize, max: usize } }`, but without the buffering into serde's `Content` that an
/// untagged enum needs (its code: kilobytes of the start module): a whole number (a safe integer
/// or a BigInt), `"auto"` (also as UTF-8 bytes: a `Uint8Array` or an `ArrayBuffer`), or
/// `{min, max}` (an object or a Map, other fields ignored if serde could read them; not an
/// array). Every refusal has one message.
fn read_k(value: JsValue) -> Result<KChoice, serde_wasm_bindgen::Error> {
    let bad = || serde::de::Error::custom(K_MESSAGE);
    if let Some(k) = js_usize(&value) {
        return Ok(KChoice::Fixed(k));
    }
    if value.as_string().is_some_and(|w| w == "auto") || js_bytes(&value).is_some_and(|b| b == b"auto") {
        return Ok(KChoice::AUTO);
    }
    let entries = js_entries(&value).ok_or_else(bad)?;
    let (mut min, mut max) = (None, None);
    for entry in entries.iter() {
        let entry: &js_sys::Array = entry.unchecked_ref();
        let (key, field) = (entry.get(0), entry.get(1));
        check_content(&key).map_err(|_| bad())?;
        check_content(&field).map_err(|_| bad())?;
        // A key as a derived field identifier reads it from `Content`: a string or bytes (a
        // field's name), or a BigInt ≥ 2⁶³ (a field index, none of the two); nothing else.
        let name = match key.as_string() {
            Some(name) => name.into_bytes(),
            None => match js_bytes(&key) {
                Some(bytes) => bytes,
                None if key.is_bigint() && i64::try_from(key.clone()).is_err() => continue,
                None => return Err(bad()),
            },
        };
        let slot = match name.as_slice() {
            b"min" => &mut min,
            b"max" => &mut max,
            _ => continue,
        };
        if slot.replace(js_usize(&field)).is_some() {
            return Err(bad());
        }
    }
    match (min.flatten(), max.flatten()) {
        (Some(min), Some(max)) => Ok(KChoice::Auto { min, max }),
        _ => Err(bad()),
    }
}

/// A JS value as serde-wasm-bindgen gives a `usize` from its `Content`: a safe integer or a
/// BigInt, in range.
fn js_usize(value: &JsValue) -> Option<usize> {
    if value.is_bigint() {
        return match i64::try_from(value.clone()) {
            Ok(v) => usize::try_from(v).ok(),
            Err(v) => u64::try_from(v).ok().and_then(|v| usize::try_from(v).ok()),
        };
    }
    if js_sys::Number::is_safe_integer(value) {
        return value.as_f64().and_then(|v| usize::try_from(v as i64).ok());
    }
    None
}

/// The bytes of a `Uint8Array` or an `ArrayBuffer` (serde-wasm-bindgen's bytes).
fn js_bytes(value: &JsValue) -> Option<Vec<u8>> {
    if let Some(bytes) = value.dyn_ref::<js_sys::Uint8Array>() {
        return Some(bytes.to_vec());
    }
    value.dyn_ref::<js_sys::ArrayBuffer>().map(|buffer| js_sys::Uint8Array::new(buffer).to_vec())
}

/// The `[key, value]` pairs of what serde-wasm-bindgen reads as a map (a Map, or an object that
/// is neither iterable nor an array nor bytes), else `None`.
fn js_entries(value: &JsValue) -> Option<js_sys::Array> {
    if value.is_object() && !js_sys::Array::is_array(value) && js_bytes(value).is_none() {
        if let Some(map) = value.dyn_ref::<js_sys::Map>() {
            return Some(js_sys::Array::from(&map.entries()));
        }
        if !js_sys::Symbol::iterator().js_in(value) {
            return Some(js_sys::Object::entries(value.unchecked_ref()));
        }
    }
    None
}

/// Whether serde-wasm-bindgen can read `value` as serde's `Content` (any value), with its
/// error if not: it refuses functions, symbols, iterables other than arrays and Maps (a Set),
/// BigInts outside i64::MIN..u64::MAX, and what contains them.
fn check_content(value: &JsValue) -> Result<(), serde_wasm_bindgen::Error> {
    if value.is_undefined() || value.is_null() || value.as_bool().is_some() || value.as_f64().is_some() || value.is_string() {
        return Ok(());
    }
    if value.is_bigint() {
        return match i64::try_from(value.clone()).is_ok() || u64::try_from(value.clone()).is_ok() {
            true => Ok(()),
            false => Err(serde::de::Error::custom("Couldn't deserialize i64 or u64 from a BigInt outside i64::MIN..u64::MAX bounds")),
        };
    }
    if js_sys::Array::is_array(value) {
        return value.unchecked_ref::<js_sys::Array>().iter().try_for_each(|v| check_content(&v));
    }
    if js_bytes(value).is_some() {
        return Ok(());
    }
    match js_entries(value) {
        Some(entries) => entries.iter().try_for_each(|entry| {
            let entry: &js_sys::Array = entry.unchecked_ref();
            check_content(&entry.get(0))?;
            check_content(&entry.get(1))
        }),
        None => Err(serde::de::Error::invalid_type(serde::de::Unexpected::Other(&format!("{value:?}")), &"any value")),
    }
}

/// `regularization` as JS gives it: `{kind, value}`, read as serde-wasm-bindgen read the
/// derived (adjacently tagged) `Deserialize` of [`Regularization`] (the fields `kind` then
/// `value` of any object, the same errors), without the code of that derive's buffering of a
/// `value` met before its `kind` (which serde-wasm-bindgen never does).
fn read_regularization(value: JsValue) -> Result<Regularization, serde_wasm_bindgen::Error> {
    /// The `kind`, read as the derive reads it (the same identifiers and messages).
    #[derive(Deserialize)]
    #[serde(rename_all = "lowercase", expecting = "variant of enum Regularization")]
    enum Kind {
        Relative,
        Absolute,
    }
    /// What serde-wasm-bindgen says of a value that is not an object.
    struct NotAnObject;
    impl<'de> Deserialize<'de> for NotAnObject {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl serde::de::Visitor<'_> for V {
                type Value = NotAnObject;
                fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                    f.write_str("adjacently tagged enum Regularization")
                }
            }
            d.deserialize_struct("Regularization", &["kind", "value"], V)
        }
    }
    if !value.is_object() {
        return serde_wasm_bindgen::from_value::<NotAnObject>(value).and(Err(serde::de::Error::custom("expected an object")));
    }
    // A field as serde-wasm-bindgen's struct access reads it: given unless `undefined` and not
    // `in` the object; a getter's exception propagates as thrown.
    let field = |name: &str| {
        let key = JsValue::from_str(name);
        let v = js_sys::Reflect::get(&value, &key).unwrap_or_else(|e| wasm_bindgen::throw_val(e));
        Some(v).filter(|v| !v.is_undefined() || key.js_in(&value))
    };
    let Some(kind) = field("kind") else {
        if let Some(v) = field("value") {
            check_content(&v)?;
        }
        return Err(serde::de::Error::missing_field("kind"));
    };
    let kind = serde_wasm_bindgen::from_value::<Kind>(kind)?;
    let v = serde_wasm_bindgen::from_value::<f64>(
        field("value").ok_or_else(|| <serde_wasm_bindgen::Error as serde::de::Error>::missing_field("value"))?,
    )?;
    Ok(match kind {
        Kind::Relative => Regularization::Relative(v),
        Kind::Absolute => Regularization::Absolute(v),
    })
}

/// The JS `FitOptions` (see the `.d.ts`); absent fields take the CLI's defaults.
#[derive(Debug, Default)]
struct FitOptions {
    k: Option<KChoice>,
    init: Option<Init>,
    seed: Option<u64>,
    samples: Option<usize>,
    dtw: Option<bool>,
    reference: Option<usize>,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
    regularization: Option<Regularization>,
}

impl FitOptions {
    /// The JS field names, as in the `.d.ts`.
    const FIELDS: &'static [&'static str] =
        &["k", "init", "seed", "samples", "dtw", "reference", "tolerance", "maxIterations", "regularization"];

    fn params(&self) -> FitParams {
        let d = FitParams::default();
        let mut em = EmParams::default();
        em.init = self.init.unwrap_or(em.init);
        em.seed = self.seed.unwrap_or(em.seed);
        em.tolerance = self.tolerance.unwrap_or(em.tolerance);
        em.max_iterations = self.max_iterations.unwrap_or(em.max_iterations);
        em.regularization = self.regularization.unwrap_or(em.regularization);
        FitParams {
            align: AlignParams {
                samples: self.samples.unwrap_or(d.align.samples),
                dtw: self.dtw.unwrap_or(d.align.dtw),
                reference: self.reference.or(d.align.reference),
            },
            k: self.k.unwrap_or(d.k),
            em,
        }
    }
}

/// Refuses a K or a problem size that would only exhaust memory or time.
fn check_fit_size(set: &DemoSetHandle, params: &FitParams) -> Result<(), JsError> {
    let k_max = match params.k {
        KChoice::Fixed(k) => k,
        KChoice::Auto { max, .. } => max,
    };
    if k_max > MAX_COMPONENTS {
        return Err(JsError::with_code(
            "invalid_options",
            format!("fit options: `k`: K = {k_max} is over the limit of {MAX_COMPONENTS} components; use a smaller K or `auto`"),
        ));
    }
    let cells = set.set.len().checked_mul(params.align.samples).and_then(|n| n.checked_mul(k_max + 1 + set.set.dim()));
    match cells {
        Some(c) if c <= MAX_FIT_CELLS => Ok(()),
        _ => Err(JsError::with_code("invalid_options", format!(
            "fit options: {} demos × {} samples with up to {k_max} components is too large for the browser; use fewer `samples` or a smaller K",
            set.set.len(),
            params.align.samples
        ))),
    }
}

/// Aligns the demonstrations and fits a GMM over (t, x, y[, z]), K given or chosen by BIC.
///
/// `demos`: a `DemoSet`, or plain demonstrations `number[][][]` (demo → point → `[x, y(, z)]`,
/// sampled evenly; the package's JS layer makes the `DemoSet` and frees it).
///
/// `options` (all optional): see `FitOptions`. The result is a `Model` handle; its
/// `fitReport()` lists the BIC of every K tried. Throws on bad options, K too large for the
/// data, or data EM cannot fit (the message says which and what to change).
#[wasm_bindgen]
pub fn fit(
    #[wasm_bindgen(unchecked_param_type = "DemoSet | readonly (readonly (readonly number[])[])[]")] demos: &DemoSetHandle,
    options: Option<FitOptionsJs>,
) -> Result<ModelHandle, JsError> {
    let options = (|| -> Result<FitOptions, JsError> {
        let value = options.map_or(JsValue::UNDEFINED, Into::into);
        let mut reader = OptionReader::new("invalid_options", "fit options", value, FitOptions::FIELDS)?;
        let mut options = FitOptions::default();
        reader.read_with("k", &mut options.k, read_k);
        reader.read("init", &mut options.init);
        reader.read("seed", &mut options.seed);
        reader.read("samples", &mut options.samples);
        reader.read("dtw", &mut options.dtw);
        reader.read("reference", &mut options.reference);
        reader.read("tolerance", &mut options.tolerance);
        reader.read("max_iterations", &mut options.max_iterations);
        reader.read_with("regularization", &mut options.regularization, read_regularization);
        reader.finish().map(|()| options)
    })()?;
    let params = options.params();
    check_fit_size(demos, &params)?;
    // The core names its parameters in snake case (`max_iterations`); JS users wrote camelCase.
    let (model, _aligned) = Model::fit(&demos.set, &params).map_err(|e| JsError::from(e).with_js_fields(FitOptions::FIELDS))?;
    Ok(ModelHandle::new(model))
}

/// A fitted model (JS class `Model`): the GMM over (t, x, y[, z]) and its GMR, kept in WASM
/// memory so that repeated reproductions cost no re-serialisation. Call `.free()` when it is
/// replaced.
#[wasm_bindgen(js_name = Model)]
#[derive(Debug)]
pub struct ModelHandle {
    pub(crate) model: Model,
    pub(crate) gmr: Gmr,
}

impl ModelHandle {
    pub(crate) fn new(model: Model) -> Self {
        let gmr = Gmr::new(&model.gmm);
        Self { model, gmr }
    }

    /// Checks query times: finite, and a result of `per_time` values each may be allocated.
    fn check_times(&self, what: &str, times: &[f64], per_time: usize) -> Result<(), JsError> {
        check_output_size(what, times.len().checked_mul(per_time))?;
        check_finite(what, times, 1)
    }
}

/// The first non-finite value of a result, as an error naming its time.
fn check_result(what: &str, times: &[f64], values: &[f64], per_time: usize) -> Result<(), JsError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(js_error(format!(
            "{what}: time {} is too far from the model's time range for a finite result; query times near it",
            js_number(times[i / per_time.max(1)])
        ))),
    }
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

#[wasm_bindgen(js_class = Model)]
impl ModelHandle {
    /// Reads a model JSON document (as written by `toJson()` or `mkt fit`). Throws naming the
    /// line and column, or the invalid part (priors, a covariance that is not positive
    /// definite, ...).
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json(text: &str) -> Result<ModelHandle, JsError> {
        Ok(Self::new(Model::from_json(text)?))
    }

    /// The model as JSON (schema version 1; the CLI's `mkt fit` format).
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.model.to_json()
    }

    /// Spatial dimension D (2 or 3).
    #[wasm_bindgen(getter, unchecked_return_type = "2 | 3")]
    pub fn dim(&self) -> usize {
        self.model.dim()
    }

    /// Number of components K.
    #[wasm_bindgen(getter, js_name = componentCount)]
    pub fn component_count(&self) -> usize {
        self.model.gmm.n_components()
    }

    /// The time range [t0, T] of the aligned demos, in the demos' time units: a
    /// `Float64Array` of length 2.
    #[wasm_bindgen(js_name = timeRange)]
    pub fn time_range(&self) -> Vec<f64> {
        vec![self.model.time_range.0, self.model.time_range.1]
    }

    /// How the model was fitted (K, EM iterations, convergence, log-likelihood and the BIC of
    /// every K tried), or `undefined` for a model without that record.
    #[wasm_bindgen(js_name = fitReport)]
    pub fn fit_report(&self) -> Result<FitReportJs, JsError> {
        Ok(fit_record(&self.document()?).into())
    }

    /// The junction times τ_1 … τ_{K−1} (Eq. 11): where the activations of adjacent components
    /// are equal, β_k(τ_k) = β_{k+1}(τ_k), in time order, length K − 1 (the time where the weaker
    /// of the two is strongest when no root lies between their time means). Start, these and
    /// end are the natural via-points of a letter (the five corners of W with K = 4).
    #[wasm_bindgen(js_name = junctionTimes)]
    pub fn junction_times(&self) -> Vec<f64> {
        junction_times(&self.model.gmm, &self.gmr)
    }

    /// Priors π_k, length K (they sum to 1; components sorted by time mean).
    pub fn priors(&self) -> Vec<f64> {
        self.model.gmm.priors().to_vec()
    }

    /// Means μ_k over (t, x, y[, z]), row-major K × (1 + D).
    pub fn means(&self) -> Vec<f64> {
        self.model.gmm.means().iter().flat_map(|m| m.iter().copied()).collect()
    }

    /// Covariances Σ_k over (t, x, y[, z]), row-major K × (1 + D) × (1 + D).
    pub fn covariances(&self) -> Vec<f64> {
        self.model.gmm.covariances().iter().flat_map(row_major).collect()
    }

    /// GMR at the given times (length n, finite): the mean ξ̂(t) (n × D), covariance Σ̂(t)
    /// (n × D × D) and activations β(t) (n × K), all row-major (see `Trajectory`).
    pub fn reproduce(&self, times: &[f64]) -> Result<TrajectoryJs, JsError> {
        let (d, k) = (self.dim(), self.component_count());
        self.check_times("Model.reproduce: times", times, d + d * d + k + 1)?;
        trajectory_object(&self.gmr.predict(times))
    }

    /// GMR at `samples` times evenly spread over `timeRange()` (both ends included), as
    /// `reproduce`. `samples` is a whole number in 2..=1000000.
    #[wasm_bindgen(js_name = reproduceEvenly)]
    pub fn reproduce_evenly(&self, #[wasm_bindgen(unchecked_param_type = "number")] samples: JsValue) -> Result<TrajectoryJs, JsError> {
        let samples = whole_number("Model.reproduceEvenly: samples", &samples)?;
        if !(2..=crate::align::MAX_SAMPLES).contains(&samples) {
            return Err(js_error(format!("Model.reproduceEvenly: samples is {samples}; use 2..={}", crate::align::MAX_SAMPLES)));
        }
        let (t0, t1) = self.model.time_range;
        self.reproduce(&linspace(t0, t1, samples))
    }

    /// The GMR mean only, at the given times (length n): row-major n × D. The cheap call for
    /// redrawing a curve.
    pub fn mean(&self, times: &[f64]) -> Result<Vec<f64>, JsError> {
        let d = self.dim();
        self.check_times("Model.mean: times", times, d)?;
        let mut out = vec![0.0; times.len() * d];
        self.gmr.means_into(times, &mut out);
        check_result("Model.mean", times, &out, d)?;
        Ok(out)
    }

    /// The GMR mean written into `out` (row-major n × D, `out.length` = `times.length · D`):
    /// no allocation per call, for a render loop.
    #[wasm_bindgen(js_name = meanInto)]
    pub fn mean_into(&self, times: &[f64], #[wasm_bindgen(unchecked_param_type = "Float64Array")] out: JsValue) -> Result<(), JsError> {
        let target = output_buffer("Model.meanInto: out", &out)?;
        let d = self.dim();
        if Some(target.length() as usize) != times.len().checked_mul(d) {
            return Err(js_error(format!(
                "Model.meanInto: out holds {} numbers; it must hold times.length × D = {} × {d}",
                target.length(),
                times.len()
            )));
        }
        check_finite("Model.meanInto: times", times, 1)?;
        let mut values = vec![0.0; times.len() * d];
        self.gmr.means_into(times, &mut values);
        check_result("Model.meanInto", times, &values, d)?;
        target.copy_from(&values);
        Ok(())
    }

    /// Builds a model from its mixture as nested arrays over (t, x, y[, z]), as in `toJSON()`
    /// and the model JSON: `priors` (K, summing to 1), `means` (K rows of 1 + D), `covariances`
    /// (K matrices (1 + D) × (1 + D), symmetric positive definite). `timeRange` `[t0, T]`
    /// defaults to the time means ± 2 standard deviations. Throws naming the invalid part.
    #[wasm_bindgen(js_name = fromArrays)]
    pub fn from_arrays(
        #[wasm_bindgen(unchecked_param_type = "readonly number[] | Float64Array")] priors: JsValue,
        #[wasm_bindgen(unchecked_param_type = "readonly (readonly number[] | Float64Array)[]")] means: JsValue,
        #[wasm_bindgen(unchecked_param_type = "readonly (readonly (readonly number[] | Float64Array)[])[]")] covariances: JsValue,
        #[wasm_bindgen(js_name = timeRange, unchecked_optional_param_type = "[number, number]")] time_range: Option<Vec<f64>>,
    ) -> Result<ModelHandle, JsError> {
        fn read<T: serde::de::DeserializeOwned>(what: &str, shape: &str, value: JsValue) -> Result<T, JsError> {
            serde_wasm_bindgen::from_value(value)
                .map_err(|_| JsError::with_code("invalid_model", format!("Model.fromArrays: {what} must be {shape}")))
        }
        let priors = read("priors", "an array of K numbers", priors)?;
        let means = read("means", "an array of K arrays of 1 + D numbers (t, x, y[, z])", means)?;
        let covariances = read("covariances", "an array of K arrays of 1 + D arrays of 1 + D numbers", covariances)?;
        let gmm = crate::model::GmmJson { priors, means, covariances };
        let gmm = crate::gmm::Gmm::try_from(&gmm).map_err(|e| JsError::with_code("invalid_model", format!("Model.fromArrays: {e}")))?;
        if !(2..=3).contains(&gmm.spatial_dim()) {
            return Err(JsError::with_code("invalid_model", format!("Model.fromArrays: the means have {} spatial entries; models are 2D or 3D (rows of 1 + D = 3 or 4 numbers: t, x, y[, z])", gmm.spatial_dim())));
        }
        let time_range = match time_range.as_deref() {
            Some(&[t0, t1]) if t0.is_finite() && t1.is_finite() && t1 > t0 => (t0, t1),
            Some(_) => return Err(JsError::with_code("invalid_model", "Model.fromArrays: timeRange must be [t0, T], finite, with T > t0")),
            None => {
                let spread = |k: usize| 2.0 * gmm.covariances()[k][(0, 0)].sqrt();
                let t = |k: usize| gmm.means()[k][0];
                let t0 = (0..gmm.n_components()).map(|k| t(k) - spread(k)).fold(f64::INFINITY, f64::min);
                let t1 = (0..gmm.n_components()).map(|k| t(k) + spread(k)).fold(f64::NEG_INFINITY, f64::max);
                (t0, t1)
            }
        };
        let model = Model::new(gmm, time_range, FitParams::default().align, None);
        Ok(Self::new(model))
    }

    /// The model's data as a plain object (`JSON.stringify(model)` calls it): `{ dim, timeRange,
    /// priors, means, covariances, alignment, fitReport? }` with nested arrays (`Model.fromJSON`
    /// takes it back, `Model.fromArrays` its mixture).
    #[wasm_bindgen(js_name = toJSON, unchecked_return_type = "ModelData")]
    pub fn to_plain(&self) -> Result<JsValue, JsError> {
        let doc = self.document()?;
        let get = |object: &JsValue, key: &str| js_sys::Reflect::get(object, &key.into()).unwrap_or(JsValue::UNDEFINED);
        let gmm = get(&doc, "gmm");
        let alignment = get(&doc, "alignment");
        if get(&alignment, "reference").is_null() {
            let _ = js_sys::Reflect::delete_property(alignment.unchecked_ref::<js_sys::Object>(), &"reference".into());
        }
        let data = js_sys::Object::new();
        let report = fit_record(&doc);
        let fields = [
            ("dim", get(&doc, "dimension")),
            ("timeRange", get(&doc, "time_range")),
            ("priors", get(&gmm, "priors")),
            ("means", get(&gmm, "means")),
            ("covariances", get(&gmm, "covariances")),
            ("alignment", alignment),
            ("fitReport", report),
        ];
        for (key, value) in fields.into_iter().filter(|(_, v)| !v.is_undefined()) {
            // Setting a field on a fresh plain object cannot fail.
            let _ = js_sys::Reflect::set(&data, &key.into(), &value);
        }
        Ok(data.into())
    }
}

impl ModelHandle {
    /// The model JSON document (`toJson()`) as a plain JS object: the one serialisation of a
    /// model, from which `toJSON()` and `fitReport()` take their parts (numbers round-trip
    /// exactly through the shortest form serde_json writes).
    fn document(&self) -> Result<JsValue, JsError> {
        js_sys::JSON::parse(&self.model.to_json()).map_err(|_| js_error("Model: its JSON document could not be read back"))
    }
}

/// The `fit` record of a model document in camelCase (`FitReport`), or `undefined`.
fn fit_record(doc: &JsValue) -> JsValue {
    let fit = js_sys::Reflect::get(doc, &"fit".into()).unwrap_or(JsValue::UNDEFINED);
    if fit.is_null() {
        return JsValue::UNDEFINED;
    }
    super::camel_case_keys(&fit);
    fit
}

/// A `Reproduction` as the JS `Trajectory` object (`Float64Array` fields, row-major).
pub(crate) fn trajectory_object(r: &Reproduction) -> Result<TrajectoryJs, JsError> {
    let (n, d, k) = (r.t.len(), r.mean.ncols(), r.beta.ncols());
    let mean = row_major(&r.mean);
    let covariance: Vec<f64> = r.covariance.iter().flat_map(row_major).collect();
    let beta = row_major(&r.beta);
    check_result("reproduce", &r.t, &mean, d)?;
    check_result("reproduce", &r.t, &covariance, d * d)?;
    check_result("reproduce", &r.t, &beta, k)?;
    let obj = js_sys::Object::new();
    let set = |key: &str, value: JsValue| js_sys::Reflect::set(&obj, &key.into(), &value).map(drop);
    let arr = |v: &[f64]| JsValue::from(js_sys::Float64Array::from(v));
    set("t", arr(&r.t))
        .and_then(|_| set("mean", arr(&mean)))
        .and_then(|_| set("covariance", arr(&covariance)))
        .and_then(|_| set("beta", arr(&beta)))
        .and_then(|_| set("n", n.into()))
        .and_then(|_| set("dim", d.into()))
        .and_then(|_| set("k", k.into()))
        .map_err(|_| js_error("reproduce: could not build the result object"))?;
    Ok(JsValue::from(obj).into())
}
