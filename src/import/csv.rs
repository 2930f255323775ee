//! CSV: one demo per file, a header naming the columns, then one sample per line.
//!
//! The header is `t,x,y` or `t,x,y,z`, or the same without `t` (then the sample index is the
//! time). Names are ASCII-case-insensitive and may carry spaces (`T, X, Y`); columns may come in any
//! order. Cells are trimmed; blank lines (empty or only spaces) are skipped; a UTF-8 byte-order mark is ignored. Several
//! files make one set: the caller joins them with [`DemoSet::concat`].

use super::{check_size, demos_error, stem, strip_bom, ImportError};
use crate::demos::{DemoSet, RawDemo, MIN_SAMPLES_PER_DEMO};

/// The header forms quoted in errors.
const EXPECTED_HEADER: &str = "`t,x,y` or `t,x,y,z` (or `x,y` / `x,y,z` without time)";

/// Which column holds what.
#[derive(Debug)]
struct Columns {
    t: Option<usize>,
    axes: Vec<usize>,
    names: Vec<String>,
}

/// Reads one demo from CSV.
///
/// # Errors
/// [`ImportError::Csv`] naming the line (and column) of a bad header, a ragged row, a cell that is
/// not a number, or too few rows; [`ImportError::Demos`] for NaN/Inf values or times that do not
/// increase.
pub fn from_csv(source: &str, bytes: &[u8]) -> Result<DemoSet, ImportError> {
    check_size(source, bytes)?;
    let fail = |line: u64, reason: String| ImportError::Csv { file: source.to_owned(), line, reason };
    let text = strip_bom(bytes);
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).trim(csv::Trim::All).from_reader(text);
    let mut records = reader.byte_records().filter(|r| r.as_ref().map_or(true, |r| !(r.len() == 1 && r[0].is_empty())));
    // The line from the byte offset, past the blank lines the csv crate skipped before the
    // record (its own line count leaves them out).
    let line_at = |p: Option<&csv::Position>| {
        p.map_or(0, |p| {
            let start = usize::try_from(p.byte()).unwrap_or(usize::MAX).min(text.len());
            let first = text[start..].iter().position(|b| !matches!(b, b'\r' | b'\n')).map_or(text.len(), |i| start + i);
            1 + text[..first].iter().filter(|&&b| b == b'\n').count() as u64
        })
    };
    let line_of = |r: &csv::ByteRecord| line_at(r.position());
    let csv_error = |e: csv::Error| fail(line_at(e.position()), format!("{e}; save the file as comma-separated UTF-8 text"));

    let header = match records.next() {
        Some(r) => r.map_err(csv_error)?,
        None => return Err(fail(1, format!("no header; the first line must be {EXPECTED_HEADER}"))),
    };
    let columns = parse_header(&header).map_err(|reason| fail(line_of(&header), reason))?;

    let mut t = Vec::new();
    let mut x = Vec::new();
    let mut last_line = line_of(&header);
    for record in records {
        let record = record.map_err(csv_error)?;
        let line = line_of(&record);
        last_line = line;
        if record.len() != columns.names.len() {
            return Err(fail(
                line,
                format!(
                    "{} cells, but the header `{}` has {}; give every row one value per column",
                    record.len(),
                    columns.names.join(","),
                    columns.names.len()
                ),
            ));
        }
        let cell = |i: usize| -> Result<f64, ImportError> {
            let text = String::from_utf8_lossy(&record[i]);
            text.parse::<f64>().map_err(|_| {
                let shown =
                    if text.is_empty() { "an empty cell".to_owned() } else { format!("`{}`", text.chars().take(40).collect::<String>()) };
                fail(
                    line,
                    format!(
                        "column {} (`{}`): {shown} is not a number; write decimal numbers such as 0.25 or -1.5e-3",
                        i + 1,
                        columns.names[i]
                    ),
                )
            })
        };
        if let Some(c) = columns.t {
            t.push(cell(c)?);
        }
        x.push(columns.axes.iter().map(|&c| cell(c)).collect::<Result<Vec<f64>, _>>()?);
    }
    if x.len() < MIN_SAMPLES_PER_DEMO {
        return Err(fail(
            last_line,
            format!("{} data row(s) after the header; a demonstration needs at least {MIN_SAMPLES_PER_DEMO} samples", x.len()),
        ));
    }
    let raw = RawDemo { t: columns.t.map(|_| t), x };
    DemoSet::new(stem(source), None, vec![raw]).map_err(demos_error(source))
}

/// Maps the header's names to columns; a reason with the expected header otherwise.
fn parse_header(header: &csv::ByteRecord) -> Result<Columns, String> {
    let names: Vec<String> = header.iter().map(|n| String::from_utf8_lossy(n).trim().to_ascii_lowercase()).collect();
    let shown = names.join(",");
    if names.iter().any(|n| n.parse::<f64>().is_ok()) {
        return Err(format!("the first line `{shown}` holds numbers, not a header; add a first line {EXPECTED_HEADER}"));
    }
    let position = |wanted: &str| -> Result<Option<usize>, String> {
        let mut found = names.iter().enumerate().filter(|(_, n)| *n == wanted).map(|(i, _)| i);
        let first = found.next();
        if found.next().is_some() {
            return Err(format!("the header `{shown}` names `{wanted}` twice; expected {EXPECTED_HEADER}"));
        }
        Ok(first)
    };
    if let Some(unknown) = names.iter().find(|n| !["t", "x", "y", "z"].contains(&n.as_str())) {
        return Err(format!("the header `{shown}` has an unknown column `{unknown}`; expected {EXPECTED_HEADER}"));
    }
    let (t, x, y, z) = (position("t")?, position("x")?, position("y")?, position("z")?);
    let (Some(x), Some(y)) = (x, y) else {
        return Err(format!("the header `{shown}` lacks `x` or `y`; expected {EXPECTED_HEADER}"));
    };
    let axes = [Some(x), Some(y), z].into_iter().flatten().collect();
    Ok(Columns { t, axes, names })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos::DemoError;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn reads_headers_in_any_case_order_and_spacing() {
        let set = from_csv("dir/demo1.csv", b"\xEF\xBB\xBF T , X,Y\n0,1,2\n\n0.5, 3 ,4\n").unwrap();
        assert_eq!((set.name.as_str(), set.dim(), set.len()), ("demo1", 2, 1));
        assert_eq!(set.demos()[0].t, vec![0.0, 0.5]);
        assert_eq!(set.demos()[0].x.row(1).iter().copied().collect::<Vec<_>>(), vec![3.0, 4.0]);

        let set = from_csv("a.csv", b"z,y,x\n1,2,3\n4,5,6\n7,8,9\n").unwrap();
        assert_eq!(set.dim(), 3);
        assert_eq!(set.demos()[0].t, vec![0.0, 1.0, 2.0], "no t column: the sample index");
        assert_eq!(set.demos()[0].x.row(0).iter().copied().collect::<Vec<_>>(), vec![3.0, 2.0, 1.0], "columns reordered to x, y, z");
    }

    fn csv_err(text: &str) -> (u64, String) {
        match from_csv("d.csv", text.as_bytes()) {
            Err(ImportError::Csv { line, reason, .. }) => (line, reason),
            other => panic!("expected a CSV error for {text:?}, got {other:?}"),
        }
    }

    #[test]
    fn header_errors_say_what_is_expected() {
        for text in ["0,1,2\n1,2,3\n", "t,x\n0,1\n1,2\n", "t,x,y,w\n0,1,2,3\n", "t,x,x,y\n0,1,2,3\n", "x;y\n1;2\n"] {
            let (line, reason) = csv_err(text);
            assert!(reason.contains("`t,x,y`"), "{text:?}: {reason}");
            assert!(line <= 1, "{text:?}: line {line}");
        }
    }

    #[test]
    fn header_names_ignore_ascii_case_only_and_are_quoted_as_written() {
        // Only t, x, y, z in any ASCII case name columns; other letters are not case-folded (no
        // Unicode case tables in the WebAssembly module), so an error quotes them as written.
        let (_, reason) = csv_err("T,X,Y,Ÿ\n0,1,2,3\n");
        assert!(reason.contains("unknown column `Ÿ`") && reason.contains("`t,x,y,Ÿ`"), "{reason}");
    }

    #[test]
    fn row_errors_name_line_and_column() {
        let (line, reason) = csv_err("t,x,y\n0,1,2\n1,2\n2,3,4\n");
        assert_eq!(line, 3);
        assert!(reason.contains("2 cells") && reason.contains("has 3"), "{reason}");

        let (line, reason) = csv_err("t,x,y\n0,1,2\n\n1,abc,3\n");
        assert_eq!(line, 4);
        assert!(reason.contains("column 2 (`x`)") && reason.contains("`abc`"), "{reason}");

        let (line, _) = csv_err("t,x,y\r\n0,1,2\r\n\r\n  \r\n\r\n1,2\r\n");
        assert_eq!(line, 6, "blank lines and CRLF count as lines");

        let (_, reason) = csv_err("x,y\n1,2\n3,\n");
        assert!(reason.contains("column 2 (`y`): an empty cell"), "{reason}");

        let (line, reason) = csv_err("t,x,y\n0,1,2\n");
        assert_eq!(line, 2);
        assert!(reason.contains("1 data row(s)"), "{reason}");
    }

    #[test]
    fn non_finite_values_are_named_by_demo_validation() {
        let err = from_csv("n.csv", b"t,x,y\n0,1,2\n1,NaN,2\n").unwrap_err();
        assert!(matches!(&err, ImportError::Demos { error: DemoError::NonFinite { sample: 1, field: "x", .. }, .. }), "{err}");
        assert!(err.to_string().starts_with("n.csv: demo 0, sample 1: x is NaN"), "{err}");
        let err = from_csv("n.csv", b"t,x,y\n0,1,2\ninf,1,2\n").unwrap_err();
        assert!(matches!(err, ImportError::Demos { error: DemoError::NonFinite { field: "t", .. }, .. }), "{err}");
    }

    #[test]
    fn invalid_utf8_and_quotes_do_not_break_it() {
        assert!(matches!(from_csv("b.csv", b"t,x,y\n0,\xff,1\n1,2,3\n"), Err(ImportError::Csv { line: 2, .. })));
        let set = from_csv("q.csv", b"\"t\",\"x\",\"y\"\n\"0\",\"1\",\"2\"\n1,2,3\n").unwrap();
        assert_eq!(set.demos()[0].len(), 2);
    }
}
