//! The reason of a serde_json error, for the messages of every JSON reader (demonstrations,
//! models, transfer tasks), which give the line and column themselves.

/// The reason of a serde_json error without its trailing ` at line L column C` (the messages
/// that carry it give the line and column themselves, once).
pub(crate) fn json_reason(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&suffix).map_or(text.clone(), str::to_owned)
}
