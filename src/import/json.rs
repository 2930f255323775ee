//! The demonstration-set JSON of `shared/data/json`:
//! `{"name": ..., "dt": seconds|null, "demos": [{"t": [...], "x": [[x, y], ...]}, ...]}`.

use serde::{Deserialize, Serialize};

use super::input::{check_size, demos_error, stem, strip_bom, ImportError};
use crate::demos::{DemoSet, RawDemo};

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct JsonSet {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    source: Option<String>,
    #[serde(default)]
    license: Option<String>,
    #[serde(default)]
    dt: Option<f64>,
    demos: Vec<JsonDemo>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct JsonDemo {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    t: Option<Vec<f64>>,
    x: Vec<Vec<f64>>,
}

/// Reads a demonstration-set JSON document.
///
/// # Errors
/// [`ImportError::Json`] with the line and column for syntax and shape errors,
/// [`ImportError::Demos`] when the demos themselves are not usable.
pub fn from_json(source: &str, bytes: &[u8]) -> Result<DemoSet, ImportError> {
    check_size(source, bytes)?;
    let set: JsonSet = serde_json::from_slice(strip_bom(bytes)).map_err(|e| ImportError::Json {
        file: source.to_owned(),
        line: e.line(),
        column: e.column(),
        reason: format!(
            "{}; expected {{\"name\": ..., \"dt\": seconds or null, \"demos\": [{{\"t\": [...], \"x\": [[x, y], ...]}}]}}",
            crate::json_reason::json_reason(&e)
        ),
    })?;
    let raw = set.demos.into_iter().map(|d| RawDemo { t: d.t, x: d.x }).collect();
    DemoSet::new(set.name.unwrap_or_else(|| stem(source)), set.dt, raw).map_err(demos_error(source))
}

/// Writes a set in the same JSON schema (with explicit `t`).
pub fn to_json(set: &DemoSet) -> String {
    let out = JsonSet {
        name: Some(set.name.clone()),
        source: None,
        license: None,
        dt: set.dt,
        demos: set
            .demos()
            .iter()
            .map(|d| JsonDemo { t: Some(d.t.clone()), x: d.x.row_iter().map(|r| r.iter().copied().collect()).collect() })
            .collect(),
    };
    serde_json::to_string(&out).expect("a demo set of finite numbers always serialises")
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn reads_the_shared_schema_and_round_trips() {
        let doc = br#"{"name": "L", "source": "s", "license": "GPL-3.0", "dt": null,
                       "demos": [{"x": [[0, 0], [1, 2], [2, 3]]}, {"t": [0, 1], "x": [[0, 1], [1, 1]]}]}"#;
        let set = from_json("L.json", doc).unwrap();
        assert_eq!((set.len(), set.dim(), set.name.as_str()), (2, 2, "L"));
        let again = from_json("again.json", to_json(&set).as_bytes()).unwrap();
        assert_eq!(again, set);
    }

    #[test]
    fn errors_name_the_place() {
        let err = from_json("bad.json", b"{\"demos\": [ {\"x\": [[0, 0], [1]] } ]}").unwrap_err();
        assert!(err.to_string().starts_with("bad.json: demo 0, sample 1"), "{err}");
        let err = from_json("bad.json", b"{\"demos\": [\n  {\"x\": 3}]}").unwrap_err();
        assert!(matches!(err, ImportError::Json { line: 2, .. }), "{err}");
        assert!(matches!(from_json("e.json", b"  "), Err(ImportError::Empty { .. })));
    }
}
