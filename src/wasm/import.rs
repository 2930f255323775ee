//! The CSV and MAT readers from JS (robot module): the package's `importDemos` reads JSON in
//! the start module and hands other files to [`import_demos_json`], whose result it reads back
//! as JSON (exact: the JSON keeps every float bit for bit).

use wasm_bindgen::prelude::*;

use super::JsError;

/// Reads demonstrations from the bytes of a file in any supported format (as `importDemos`:
/// `name` is the file name, whose extension picks the format when the content does not) and
/// returns them as demonstration-set JSON (with explicit `t`). Throws as `importDemos`.
#[wasm_bindgen(js_name = _importDemosJson)]
pub fn import_demos_json(name: &str, bytes: &[u8]) -> Result<String, JsError> {
    let set = crate::import::import_bytes(name, bytes)?;
    Ok(crate::import::to_json(&set))
}
