//! CSV: one demo per file, a header naming the columns, then one sample per line.
//!
//! The header is `t,x,y` or `t,x,y,z`, or the same without `t` (then the sample index is the
//! time). Names are ASCII-case-insensitive and may carry spaces (`T, X, Y`); columns may come in
//! any order. Cells are trimmed and hold numbers in the syntax of Rust's `f64::from_str` (`1.5`,
//! `-2e-3`, `.5`, `nan`: [`number`]); blank lines (empty or only spaces) are skipped; a UTF-8
//! byte-order mark is ignored. Several files make one set: the caller joins them with
//! [`DemoSet::concat`].

use super::input::{check_size, demos_error, stem, strip_bom, ImportError};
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
            number(&record[i]).ok_or_else(|| {
                let text = String::from_utf8_lossy(&record[i]);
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

/// The number a cell holds, in the syntax of the standard library's `f64::from_str`: an
/// optional sign, then `inf`, `infinity` or `nan` (any ASCII case), or digits with an optional
/// point (`1`, `1.5`, `.5`, `5.`, `007`) and an optional exponent (`e-3`, `E+7`); values beyond
/// `f64::MAX` are infinite, as there. `None` for anything else.
///
/// The decimal is rewritten as JSON's integer-and-exponent form `[-]digits e power`: the digits
/// without leading or trailing zeros (so none after the 768th significant digit is a zero: the
/// parser's big-decimal path would count such zeros as a nonzero remainder and round a halfway
/// value up), the power corrected for the fraction's digits and the zeros taken off (an exponent
/// too long for `i64` saturates far beyond any `f64`). serde_json reads it, whose parser (with
/// its `float_roundtrip` feature) rounds correctly as the standard library's does: the JSON import
/// already links it, while the standard library's would add its code and 10 KB of tables to the
/// WebAssembly package (README, Size). `tests::numbers_read_as_the_standard_library_reads_them`
/// and the property tests after it compare the two bit for bit.
pub(super) fn number(cell: &[u8]) -> Option<f64> {
    /// Where an exponent saturates: past any f64 (±1e±400 and beyond), with room for the shift
    /// by a 64 MiB cell's digit count.
    const POWER_LIMIT: i64 = 1_000_000_000_000;
    let (negative, body) = match cell {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        rest => (false, rest),
    };
    let signed = |v: f64| if negative { -v } else { v };
    if body.eq_ignore_ascii_case(b"nan") {
        return Some(signed(f64::NAN));
    }
    if body.eq_ignore_ascii_case(b"inf") || body.eq_ignore_ascii_case(b"infinity") {
        return Some(signed(f64::INFINITY));
    }
    let digits = |s: &[u8]| s.iter().position(|b| !b.is_ascii_digit()).unwrap_or(s.len());
    let (integer, rest) = body.split_at(digits(body));
    let (fraction, exponent) = match rest {
        [b'.', rest @ ..] => rest.split_at(digits(rest)),
        rest => (&rest[..0], rest),
    };
    if integer.is_empty() && fraction.is_empty() {
        return None;
    }
    let (power_negative, power) = match exponent {
        [] => (false, exponent),
        [b'e' | b'E', b'-', power @ ..] => (true, power),
        [b'e' | b'E', b'+', power @ ..] | [b'e' | b'E', power @ ..] => (false, power),
        _ => return None,
    };
    if !exponent.is_empty() && (power.is_empty() || digits(power) != power.len()) {
        return None;
    }
    let power = power.iter().fold(0i64, |p, &b| (p * 10 + i64::from(b - b'0')).min(POWER_LIMIT));
    let mut json = Vec::with_capacity(cell.len() + 24);
    if negative {
        json.push(b'-');
    }
    let start = json.len();
    json.extend(integer.iter().chain(fraction).copied().skip_while(|&b| b == b'0'));
    let trailing = json[start..].iter().rev().take_while(|&&b| b == b'0').count();
    json.truncate(json.len() - trailing);
    if json.len() == start {
        return Some(signed(0.0));
    }
    let shift = trailing as i64 - fraction.len() as i64;
    json.extend_from_slice(format!("e{}", if power_negative { shift - power } else { shift + power }).as_bytes());
    // serde_json refuses only a decimal beyond f64::MAX here (it reads underflow as zero).
    Some(serde_json::from_slice::<f64>(&json).unwrap_or(signed(f64::INFINITY)))
}

/// Maps the header's names to columns; a reason with the expected header otherwise.
fn parse_header(header: &csv::ByteRecord) -> Result<Columns, String> {
    let names: Vec<String> = header.iter().map(|n| String::from_utf8_lossy(n).trim().to_ascii_lowercase()).collect();
    let shown = names.join(",");
    if names.iter().any(|n| number(n.as_bytes()).is_some()) {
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

    /// `number` and `str::parse::<f64>` agree on `text`: the same value, bit for bit (the sign of
    /// a NaN too), or both refuse it.
    fn reads_as_std(text: &str) -> Result<(), String> {
        let (ours, std) = (number(text.as_bytes()), text.parse::<f64>().ok());
        if ours.map(f64::to_bits) == std.map(f64::to_bits) {
            Ok(())
        } else {
            Err(format!("{text:?}: number gives {ours:?}, f64::from_str {std:?}"))
        }
    }

    #[test]
    fn numbers_read_as_the_standard_library_reads_them() {
        let cases = [
            "0",
            "-0",
            "+0",
            "1",
            "-1.5",
            "+2.25",
            ".5",
            "-.5",
            "5.",
            "5.e3",
            "007",
            "-007.50",
            "1e5",
            "1E+5",
            "2.5e-3",
            "1e400",
            "-1e400",
            "1e-400",
            "0e99999",
            "1e99999999999999999999",
            "4.9406564584124654e-324",
            "2.2250738585072011e-308",
            "1.7976931348623157e308",
            "1.7976931348623159e308",
            "0.1",
            "0.30000000000000004",
            "123456789012345678901234567890",
            "nan",
            "NaN",
            "-nan",
            "+NAN",
            "inf",
            "-inf",
            "+Infinity",
            "INFINITY",
            "",
            "+",
            "-",
            ".",
            "e5",
            ".e5",
            "1e",
            "1e+",
            "1.2.3",
            "1_000",
            "0x10",
            "1,5",
            "1 ",
            " 1",
            "in",
            "infinit",
            "nana",
            "--1",
            "+-1",
            "1e5.5",
            "١",
        ];
        for text in cases {
            reads_as_std(text).unwrap();
        }
        // 2⁵³ + 1, halfway between two doubles (ties to even: 2⁵³), spelt with more than 768
        // significant digits, all zeros after the 16th (serde_json's big-decimal path rounded
        // these up while the zeros were left on).
        for zeros in [752, 753, 800, 2000] {
            let tail = "0".repeat(zeros);
            reads_as_std(&format!("9007199254740993{tail}e-{zeros}")).unwrap();
            reads_as_std(&format!("9007199254740993{tail}.0000000000e-{zeros}")).unwrap();
            reads_as_std(&format!("0.{tail}9007199254740993e{}", zeros + 16)).unwrap();
            reads_as_std(&format!("-9007199254740993{tail}E-{zeros}")).unwrap();
        }
    }

    proptest::proptest! {
        #[test]
        fn decimals_read_as_the_standard_library_reads_them(
            text in r"[+-]?[0-9]{0,30}(\.[0-9]{0,30})?([eE][+-]?[0-9]{1,5})?"
        ) {
            reads_as_std(&text).map_err(proptest::test_runner::TestCaseError::fail)?;
        }

        #[test]
        fn halfway_values_with_long_zero_tails_read_as_the_standard_library_reads_them(
            e in 53u32..63,
            k in 0u64..(1 << 52),
            zeros in 700usize..900,
            point in proptest::bool::ANY,
        ) {
            // Halfway between the doubles 2^e + k ulp and 2^e + (k + 1) ulp: an integer here.
            let ulp = 1u64 << (e - 52);
            let halfway = (1u64 << e) + k * ulp + ulp / 2;
            let text = format!("{halfway}{}{}e-{zeros}", "0".repeat(zeros), if point { ".000" } else { "" });
            reads_as_std(&text).map_err(proptest::test_runner::TestCaseError::fail)?;
        }

        #[test]
        fn any_text_reads_as_the_standard_library_reads_it(text in r"[0-9eE.+\-a-zA-Z ]{0,12}") {
            reads_as_std(&text).map_err(proptest::test_runner::TestCaseError::fail)?;
        }
    }

    #[test]
    fn invalid_utf8_and_quotes_do_not_break_it() {
        assert!(matches!(from_csv("b.csv", b"t,x,y\n0,\xff,1\n1,2,3\n"), Err(ImportError::Csv { line: 2, .. })));
        let set = from_csv("q.csv", b"\"t\",\"x\",\"y\"\n\"0\",\"1\",\"2\"\n1,2,3\n").unwrap();
        assert_eq!(set.demos()[0].len(), 2);
    }
}
