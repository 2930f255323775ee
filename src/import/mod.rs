//! Importers: bytes in, a validated [`DemoSet`] out.
//!
//! The core never opens files: the CLI reads them, the browser hands over an `ArrayBuffer`, and
//! both call [`import_bytes`] with a `source` name used in error messages. Formats:
//!
//! | format | detected by | layout |
//! | --- | --- | --- |
//! | JSON | a first non-blank byte `{` or `[`, or `.json` | `{"name", "dt": s\|null, "demos": [{"t"?: [...], "x": [[x, y(, z)], ...]}]}` |
//! | RTDE | a first line of space-separated RTDE field names with `timestamp` (whatever the name) | one demo per file: UR RTDE recorder output, `timestamp` and `actual_TCP_pose_0..5` or `actual_q_0..5` ([`rtde`]) |
//! | CSV  | `.csv`, or a first line like `t,x,y` | one demo per file, header `t,x,y[,z]` (`t` optional) |
//! | MAT  | the MAT v5 header (whatever the name), or `.mat` | LASA (`demos{i}.pos`, `.t`, `dt`), PbDlib 2Dletters (`demos{i}.pos`), ds-opt 3D (`data{i}` 6×T, `dt`) |
//!
//! Content signatures win over the name (see [`Format::detect`]). Inputs larger than
//! [`MAX_INPUT_BYTES`] are refused before anything is parsed.

mod csv;
mod input;
mod json;
mod mat;
pub mod rtde;

pub use self::csv::from_csv;
pub(crate) use self::input::check_size;
use self::input::strip_bom;
pub use self::input::{ImportError, MAX_INPUT_BYTES};
pub use self::json::{from_json, to_json};
pub use self::mat::from_mat;
pub use self::rtde::{from_rtde, RtdeOptions};

use crate::demos::DemoSet;

/// A file format the importers understand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Demonstration-set JSON.
    Json,
    /// One demo per CSV file.
    Csv,
    /// MATLAB v5 `.mat`.
    Mat,
    /// A UR RTDE recorder file (space-separated, `timestamp` …), one demo per file.
    Rtde,
}

impl Format {
    /// Tells the format of a file called `source` from its content, then from its name.
    ///
    /// 1. Signatures that text cannot have: a MAT v5 header (the endian indicator `IM`/`MI` at
    ///    bytes 126-127 after version 0x0100, or the `MATLAB 5.0`/`MATLAB 7.3` text that opens
    ///    every MAT file) means MAT; so a misnamed `.mat` file is still read right.
    /// 2. Text whose first character (after a UTF-8 byte-order mark and blanks) is `{` or `[`
    ///    is JSON: no CSV header starts that way.
    /// 3. Text whose first line is an RTDE recorder header (space-separated field names, one of
    ///    them `timestamp`, no comma) is RTDE, whatever its name (the recorder writes `.csv`).
    /// 4. The extension (`.json`, `.csv`, `.mat`, any case).
    /// 5. Text whose first line is a header of letters and commas (`t,x,y`) is CSV.
    ///
    /// Anything else (binary data without a known name) is `None`.
    pub fn detect(source: &str, bytes: &[u8]) -> Option<Self> {
        if is_mat(bytes) {
            return Some(Self::Mat);
        }
        let text = strip_bom(bytes);
        let first = text.iter().position(|b| !b.is_ascii_whitespace()).map(|i| &text[i..]).unwrap_or_default();
        if matches!(first.first(), Some(b'{' | b'[')) {
            return Some(Self::Json);
        }
        if rtde::is_rtde(first) {
            return Some(Self::Rtde);
        }
        let lower = source.trim_end().to_ascii_lowercase();
        for (extension, format) in [(".json", Self::Json), (".csv", Self::Csv), (".mat", Self::Mat)] {
            if lower.ends_with(extension) {
                return Some(format);
            }
        }
        let first_line = first.split(|&b| b == b'\n').next().unwrap_or_default();
        let header_like = first_line.contains(&b',')
            && first_line.iter().all(|&b| b.is_ascii_alphabetic() || b",\"' \t\r".contains(&b))
            && first_line.iter().any(u8::is_ascii_alphabetic);
        header_like.then_some(Self::Csv)
    }
}

/// `true` for bytes that open with a MAT v5 (or v7.3) header.
fn is_mat(bytes: &[u8]) -> bool {
    if bytes.starts_with(b"MATLAB 5.0 MAT-file") || bytes.starts_with(b"MATLAB 7.3 MAT-file") {
        return true;
    }
    match bytes.get(124..128) {
        Some([0, 1, b'I', b'M'] | [1, 0, b'M', b'I']) => bytes[..4] != [0; 4],
        _ => false,
    }
}

/// Reads demonstrations from the bytes of a file called `source`, in any supported format.
///
/// # Errors
/// An [`ImportError`] that names `source`, the place in it and a fix.
pub fn import_bytes(source: &str, bytes: &[u8]) -> Result<DemoSet, ImportError> {
    import_bytes_with(source, bytes, &RtdeOptions::default())
}

/// [`import_bytes`], with the robot and TCP that joint-only RTDE recordings are read with.
///
/// # Errors
/// As [`import_bytes`].
pub fn import_bytes_with(source: &str, bytes: &[u8], rtde: &RtdeOptions) -> Result<DemoSet, ImportError> {
    check_size(source, bytes)?;
    match Format::detect(source, bytes) {
        Some(Format::Json) => from_json(source, bytes),
        Some(Format::Csv) => from_csv(source, bytes),
        Some(Format::Mat) => from_mat(source, bytes),
        Some(Format::Rtde) => from_rtde(source, bytes, rtde),
        None => Err(ImportError::UnknownFormat { file: source.to_owned() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn mat_header(indicator: &[u8; 4]) -> Vec<u8> {
        let mut h = b"not the usual text".to_vec();
        h.resize(124, b' ');
        h.extend(indicator);
        h
    }

    #[test]
    fn content_signatures_win_over_the_name() {
        let mat = mat_header(&[0, 1, b'I', b'M']);
        for name in ["a.mat", "a.json", "a.csv", "a"] {
            assert_eq!(Format::detect(name, &mat), Some(Format::Mat), "{name}");
        }
        assert_eq!(Format::detect("a", &mat_header(&[1, 0, b'M', b'I'])), Some(Format::Mat), "big-endian header");
        assert_eq!(Format::detect("a", b"MATLAB 7.3 MAT-file, Platform"), Some(Format::Mat), "v7.3, refused later with a hint");
        for json in [&b"{\"demos\": []}"[..], b"\xEF\xBB\xBF \n [1]", b"  {"] {
            assert_eq!(Format::detect("a.csv", json), Some(Format::Json), "{json:?}");
        }
    }

    #[test]
    fn names_then_a_csv_header_decide_the_rest() {
        assert_eq!(Format::detect("dir/A.JSON", b"oops"), Some(Format::Json));
        assert_eq!(Format::detect("demo.Csv ", b"0,1,2"), Some(Format::Csv));
        assert_eq!(Format::detect("x.mat", b"\0\0\0\0garbage"), Some(Format::Mat));
        assert_eq!(Format::detect("demo", b"\xEF\xBB\xBFt,x,y\r\n0,1,2"), Some(Format::Csv));
        assert_eq!(Format::detect("demo", b" \"T\", \"X\", \"Y\"\n"), Some(Format::Csv));
        for unknown in [&b"0,1,2\n"[..], b"\x00\x01\x02", b"hello world", b"\xff\xfe,x"] {
            assert_eq!(Format::detect("demo", unknown), None, "{unknown:?}");
        }
        assert_eq!(import_bytes("demo", b"\x00\x01\x02"), Err(ImportError::UnknownFormat { file: "demo".into() }));
    }

    #[test]
    fn json_with_a_byte_order_mark_imports() {
        let set = import_bytes("a", b"\xEF\xBB\xBF{\"demos\": [{\"x\": [[0, 0], [1, 1]]}]}").unwrap();
        assert_eq!(set.len(), 1);
    }
}
