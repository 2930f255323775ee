//! The robot module's half of `importDemos`: the start module reads JSON demonstration files
//! and hands CSV and MAT files (and refuses UR RTDE recordings) to [`import_demos_arrays`], whose numbers it turns into a
//! `DemoSet` with `DemoSet.fromArrays` (exact: the numbers cross as typed arrays). The robot
//! module reads no JSON and writes none for this, so it carries no JSON parser (serde_json's
//! reader and float parser: 15 KB of the module gzipped).

use wasm_bindgen::prelude::*;

use super::{js_error, JsError};
use crate::import::{check_size, from_csv, from_mat, Format, ImportError};

/// Reads demonstrations from the bytes of a CSV or MAT file (as `importDemos`: `name` is the
/// file name, whose extension picks the format when the content does not) and returns them as
/// the arguments of `DemoSet.fromArrays`: `{name, dim, lengths: Uint32Array, points:
/// Float64Array (row-major), times: Float64Array, dt: number | undefined}`. Throws as
/// `importDemos`; a JSON file is refused (the start module's `importDemos` reads it).
#[wasm_bindgen(js_name = _importDemosArrays)]
pub fn import_demos_arrays(name: &str, bytes: &[u8]) -> Result<js_sys::Object, JsError> {
    check_size(name, bytes)?;
    let set = match Format::detect(name, bytes) {
        Some(Format::Csv) => from_csv(name, bytes)?,
        Some(Format::Mat) => from_mat(name, bytes)?,
        // Not read by the package (its reader would put both modules over their size budget,
        // README, Size): the CLI reads them (`mkt fit --demos`, docs/rtde-import.md).
        Some(Format::Rtde) => {
            return Err(js_error(format!(
                "{name}: a UR RTDE recording; the package does not read these: import it with `mkt fit --demos` (docs/rtde-import.md) or convert it to CSV t,x,y,z"
            )))
        }
        Some(Format::Json) => return Err(js_error(format!("_importDemosArrays: {name} is a JSON file; importDemos reads it"))),
        None => return Err(ImportError::UnknownFormat { file: name.to_owned() }.into()),
    };
    let demos = set.demos();
    let lengths: Vec<u32> = demos.iter().map(|d| d.len() as u32).collect();
    let times: Vec<f64> = demos.iter().flat_map(|d| d.t.iter().copied()).collect();
    let points: Vec<f64> = demos.iter().flat_map(|d| d.x.row_iter().flat_map(|r| r.iter().copied().collect::<Vec<_>>())).collect();
    let out = js_sys::Object::new();
    let fields: [(&str, JsValue); 6] = [
        ("name", set.name.as_str().into()),
        ("dim", set.dim().into()),
        ("lengths", js_sys::Uint32Array::from(&lengths[..]).into()),
        ("points", js_sys::Float64Array::from(&points[..]).into()),
        ("times", js_sys::Float64Array::from(&times[..]).into()),
        ("dt", set.dt.map_or(JsValue::UNDEFINED, JsValue::from)),
    ];
    for (key, value) in fields {
        // Setting a field on a fresh plain object cannot fail.
        let _ = js_sys::Reflect::set(&out, &key.into(), &value);
    }
    Ok(out)
}
