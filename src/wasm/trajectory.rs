//! Trajectory text for downloads: the core's trajectory JSON (`TrajectoryJson`, the format of
//! `mkt reproduce` and of `mkt ur5 path --trajectory`) and its CSV form
//! (`TrajectoryJson::to_csv`, readable by `importDemos`).

use wasm_bindgen::prelude::*;

use super::{check_finite, check_output_size, js_error, whole_number, JsError};
use crate::gmr::TrajectoryJson;

/// Checks the shapes and values and builds the core's trajectory document.
fn trajectory(what: &str, t: &[f64], x: &[f64], dim: usize, covariance: Option<&[f64]>) -> Result<TrajectoryJson, JsError> {
    if !(1..=3).contains(&dim) {
        return Err(js_error(format!("{what}: dim is {dim}; give the number of axes, 2 (x, y) or 3 (x, y, z)")));
    }
    if Some(x.len()) != t.len().checked_mul(dim) {
        return Err(js_error(format!(
            "{what}: x holds {} numbers; it must hold t.length × dim = {} × {dim} (row-major)",
            x.len(),
            t.len()
        )));
    }
    check_output_size(what, x.len().checked_mul(32))?;
    check_finite(&format!("{what}: t"), t, 1)?;
    check_finite(&format!("{what}: x"), x, dim)?;
    let covariance = match covariance {
        None => None,
        Some(c) => {
            if Some(c.len()) != t.len().checked_mul(dim * dim) {
                return Err(js_error(format!(
                    "{what}: covariance holds {} numbers; it must hold t.length × dim × dim = {} × {dim} × {dim} (row-major)",
                    c.len(),
                    t.len()
                )));
            }
            check_finite(&format!("{what}: covariance"), c, dim * dim)?;
            Some(c.chunks(dim * dim).map(|m| m.chunks(dim).map(<[f64]>::to_vec).collect()).collect())
        }
    };
    Ok(TrajectoryJson { t: t.to_vec(), x: x.chunks(dim).map(<[f64]>::to_vec).collect(), covariance, beta: None })
}

/// A trajectory as the core's trajectory JSON text, `{"t": [n], "x": [n × D], "covariance"?:
/// [n × D × D]}` (what `mkt reproduce` writes and `mkt ur5 path --trajectory` reads).
///
/// `t`: n times; `x`: row-major n × `dim` positions; `covariance` (optional): row-major
/// n × dim × dim. Throws on lengths that do not match or non-finite values.
#[wasm_bindgen(js_name = trajectoryJson)]
pub fn trajectory_json(
    t: &[f64],
    x: &[f64],
    #[wasm_bindgen(unchecked_param_type = "2 | 3")] dim: JsValue,
    covariance: Option<Vec<f64>>,
) -> Result<String, JsError> {
    let dim = whole_number("trajectoryJson: dim", &dim)?;
    let doc = trajectory("trajectoryJson", t, x, dim, covariance.as_deref())?;
    serde_json::to_string_pretty(&doc).map_err(js_error)
}

/// A trajectory as CSV text: header `t,x,y[,z]`, one row per time, numbers in shortest
/// round-trip form (`importDemos` reads it back exactly). `t`: n times; `x`: row-major n × `dim`.
#[wasm_bindgen(js_name = trajectoryCsv)]
pub fn trajectory_csv(t: &[f64], x: &[f64], #[wasm_bindgen(unchecked_param_type = "2 | 3")] dim: JsValue) -> Result<String, JsError> {
    let dim = whole_number("trajectoryCsv: dim", &dim)?;
    Ok(trajectory("trajectoryCsv", t, x, dim, None)?.to_csv())
}
