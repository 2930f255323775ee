//! Demonstrations from JS: file bytes ([`import_demos`]) or typed arrays
//! ([`DemoSetHandle::from_arrays`]) → a `DemoSet` handle.

use wasm_bindgen::prelude::*;

use super::{check_finite, js_error, whole_number, JsError};
use crate::demos::{DemoSet, RawDemo};

/// A validated set of demonstrations (JS class `DemoSet`), kept in WASM memory.
///
/// Every demo has the same spatial dimension D (2 or 3), at least two samples, finite values
/// and strictly increasing times. Call `.free()` when done with it.
#[wasm_bindgen(js_name = DemoSet)]
#[derive(Debug)]
pub struct DemoSetHandle {
    pub(crate) set: DemoSet,
}

/// Reads demonstrations from the bytes of a file: JSON (`{"name", "dt", "demos": [{"t"?, "x"}]}`),
/// CSV (one demo, header `t,x,y[,z]`) or MATLAB v5 `.mat` (LASA, PbDlib 2Dletters, ds-opt 3D).
///
/// `name` is the file name: its extension picks the format (otherwise the content does) and it
/// names the file in error messages. `bytes` is the whole file (at most 64 MiB).
///
/// Throws an `Error` naming the file, the place in it and a fix when the bytes are not usable.
///
/// Only JSON is read here (this is the start module's code, which must not call the robot
/// module's): CSV and MAT files throw code `"needs_robot"`, and the package's entry then reads
/// them with the robot module's `_importDemosArrays` (its CSV and MAT readers) and builds the
/// set from the numbers with `DemoSet.fromArrays`.
#[wasm_bindgen(js_name = importDemos)]
pub fn import_demos(name: &str, bytes: &[u8]) -> Result<DemoSetHandle, JsError> {
    let set = match crate::import::check_size(name, bytes).map(|()| crate::import::Format::detect(name, bytes))? {
        None => return Err(crate::import::ImportError::UnknownFormat { file: name.to_owned() }.into()),
        Some(crate::import::Format::Json) => crate::import::from_json(name, bytes)?,
        Some(format) => {
            return Err(JsError::with_code(
                "needs_robot",
                format!(
                    "importDemos: {name} is a {} file, which the package's second module reads: `await loadRobot()` first (Node loads it by itself)",
                    match format {
                        crate::import::Format::Csv => "CSV",
                        crate::import::Format::Rtde => "UR RTDE recorder",
                        _ => "MAT",
                    }
                ),
            ))
        }
    };
    Ok(DemoSetHandle { set })
}

#[wasm_bindgen(js_class = DemoSet)]
impl DemoSetHandle {
    /// Builds a set from typed arrays (for example demos drawn with the mouse).
    ///
    /// - `dim`: spatial dimension D, 2 or 3;
    /// - `lengths`: samples per demo, one entry per demo (`lengths.length` demos);
    /// - `points`: every demo's points one after another, row-major, `Σ lengths × D`;
    /// - `times`: optional time stamps, `Σ lengths`, strictly increasing within each demo;
    ///   without them sample `i` of a demo sits at `i·dt` (or at `i` when `dt` is absent);
    /// - `dt`: optional sampling period in seconds (> 0).
    ///
    /// Throws on a length that does not match, a non-finite value, fewer than two samples in a
    /// demo or times that do not increase.
    #[wasm_bindgen(js_name = fromArrays)]
    pub fn from_arrays(
        name: &str,
        #[wasm_bindgen(unchecked_param_type = "2 | 3")] dim: JsValue,
        lengths: &[u32],
        points: &[f64],
        times: Option<Vec<f64>>,
        dt: Option<f64>,
    ) -> Result<DemoSetHandle, JsError> {
        let dim = whole_number("DemoSet.fromArrays: dim", &dim)?;
        if !(2..=3).contains(&dim) {
            return Err(js_error(format!("DemoSet.fromArrays: dim is {dim}; MKT-GMM works on 2D (x, y) or 3D (x, y, z) points")));
        }
        let total = lengths.iter().try_fold(0usize, |s, &n| s.checked_add(n as usize));
        let total = total.ok_or_else(|| js_error("DemoSet.fromArrays: the lengths add up to more than memory can hold"))?;
        if Some(points.len()) != total.checked_mul(dim) {
            return Err(js_error(format!(
                "DemoSet.fromArrays: lengths add up to {total} samples, so points needs {total} × {dim} numbers (row-major), got {}",
                points.len()
            )));
        }
        check_finite("DemoSet.fromArrays: points", points, dim)?;
        if let Some(t) = &times {
            if t.len() != total {
                return Err(js_error(format!("DemoSet.fromArrays: times needs one number per sample ({total}), got {}", t.len())));
            }
        }
        let mut raw = Vec::with_capacity(lengths.len());
        let mut start = 0;
        for &n in lengths {
            let n = n as usize;
            let x = points[start * dim..(start + n) * dim].chunks_exact(dim).map(<[f64]>::to_vec).collect();
            let t = times.as_ref().map(|t| t[start..start + n].to_vec());
            raw.push(RawDemo { t, x });
            start += n;
        }
        Ok(DemoSetHandle { set: DemoSet::new(name, dt, raw)? })
    }

    /// A new set: this set's demos followed by `other`'s (for example one CSV file per demo).
    /// Both stay valid; the new set keeps this set's name. Throws when their D differ.
    pub fn concat(&self, other: &DemoSetHandle) -> Result<DemoSetHandle, JsError> {
        Ok(DemoSetHandle { set: DemoSet::concat(self.set.name.clone(), vec![self.set.clone(), other.set.clone()])? })
    }

    /// The set's name (from the file, or as given).
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.set.name.clone()
    }

    /// Spatial dimension D (2 or 3).
    #[wasm_bindgen(getter, unchecked_return_type = "2 | 3")]
    pub fn dim(&self) -> usize {
        self.set.dim()
    }

    /// Number of demonstrations.
    #[wasm_bindgen(getter, js_name = demoCount)]
    pub fn demo_count(&self) -> usize {
        self.set.len()
    }

    /// Sampling period in seconds, when the source records one.
    #[wasm_bindgen(getter)]
    pub fn dt(&self) -> Option<f64> {
        self.set.dt
    }

    /// Samples per demo, length `demoCount`.
    #[wasm_bindgen(js_name = sampleCounts)]
    pub fn sample_counts(&self) -> Vec<u32> {
        self.set.demos().iter().map(|d| d.len() as u32).collect()
    }

    /// Time stamps of demo `index` (0-based, a whole number), length n.
    pub fn times(&self, #[wasm_bindgen(unchecked_param_type = "number")] index: JsValue) -> Result<Vec<f64>, JsError> {
        Ok(self.demo(whole_number("DemoSet.times: index", &index)?)?.t.clone())
    }

    /// Points of demo `index` (0-based, a whole number), row-major n × D.
    pub fn points(&self, #[wasm_bindgen(unchecked_param_type = "number")] index: JsValue) -> Result<Vec<f64>, JsError> {
        let x = &self.demo(whole_number("DemoSet.points: index", &index)?)?.x;
        Ok(x.row_iter().flat_map(|r| r.iter().copied().collect::<Vec<_>>()).collect())
    }

    /// The set's data as a plain object (`JSON.stringify(set)` calls it): the
    /// demonstration-set JSON document (`{ name, dt?, source?, license?, demos: [{ t, x }] }`) that `toJson()`
    /// writes and `importDemos` reads.
    #[wasm_bindgen(js_name = toJSON, unchecked_return_type = "DemoSetData")]
    pub fn to_plain(&self) -> Result<JsValue, JsError> {
        // from_slice: one reader type for all JSON parsing (see `Model::from_json`).
        let mut doc: serde_json::Value = serde_json::from_slice(self.to_json().as_bytes()).map_err(js_error)?;
        if let Some(fields) = doc.as_object_mut() {
            fields.retain(|_, v| !v.is_null()); // absent, not null, in JS
        }
        super::to_js(&doc)
    }

    /// The set as demonstration-set JSON (with explicit `t`), readable by `importDemos`.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        crate::import::to_json(&self.set)
    }

    fn demo(&self, index: usize) -> Result<&crate::demos::Demo, JsError> {
        self.set
            .demos()
            .get(index)
            .ok_or_else(|| js_error(format!("DemoSet: there is no demo {index}; the set has {} (0-based)", self.set.len())))
    }
}
