//! The CSV and MAT readers from JS (robot module): the package's `importDemos` reads JSON in
//! the start module and hands other files to [`import_demos_json`], whose result it reads back
//! as JSON (exact: the JSON keeps every float bit for bit). The robot module reads no JSON, so
//! it carries no JSON parser (serde_json's reader and float parser: 15 KB of the module
//! gzipped).

use wasm_bindgen::prelude::*;

use super::{js_error, JsError};
use crate::import::{check_size, from_csv, from_mat, Format, ImportError};

/// Reads demonstrations from the bytes of a CSV or MAT file (as `importDemos`: `name` is the
/// file name, whose extension picks the format when the content does not) and returns them as
/// demonstration-set JSON (with explicit `t`). Throws as `importDemos`; a JSON file is refused
/// (the start module's `importDemos` reads it).
#[wasm_bindgen(js_name = _importDemosJson)]
pub fn import_demos_json(name: &str, bytes: &[u8]) -> Result<String, JsError> {
    check_size(name, bytes)?;
    let set = match Format::detect(name, bytes) {
        Some(Format::Csv) => from_csv(name, bytes)?,
        Some(Format::Mat) => from_mat(name, bytes)?,
        Some(Format::Json) => return Err(js_error(format!("_importDemosJson: {name} is a JSON file; importDemos reads it"))),
        None => return Err(ImportError::UnknownFormat { file: name.to_owned() }.into()),
    };
    Ok(crate::import::to_json(&set))
}
