//! What every reader shares: the input limit, the error that names the file and the place, the
//! checks before parsing and the set's default name.

use crate::demos::DemoError;

/// Largest input accepted by the importers: 64 MiB (a LASA shape is 0.35 MB).
pub const MAX_INPUT_BYTES: usize = 64 * 1024 * 1024;

/// Why bytes could not be read as demonstrations. `file` is the file name (or a label).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// The input is empty.
    #[error("{file}: the file is empty; give a JSON, CSV or .mat file with demonstrations")]
    Empty {
        /// File name.
        file: String,
    },
    /// The input exceeds [`MAX_INPUT_BYTES`].
    #[error("{file}: {bytes} bytes is over the {limit}-byte input limit; split the demonstrations into smaller files or resample them")]
    TooLarge {
        /// File name.
        file: String,
        /// Its size.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// The format could not be told from the name or content.
    #[error("{file}: unknown format; use a .json, .csv or .mat file")]
    UnknownFormat {
        /// File name.
        file: String,
    },
    /// Syntax or shape error in JSON.
    #[error("{file}: line {line}, column {column}: {reason}")]
    Json {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Error in a CSV file.
    #[error("{file}: line {line}: {reason}")]
    Csv {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Error in a MAT file.
    #[error("{file}: {reason}")]
    Mat {
        /// File name.
        file: String,
        /// What is wrong, where (byte offset or variable) and how to fix it.
        reason: String,
    },
    /// The file parsed, but its demonstrations are not usable.
    #[error("{file}: {error}")]
    Demos {
        /// File name.
        file: String,
        /// What is wrong with the demonstrations.
        error: DemoError,
    },
}

/// The bytes without a leading UTF-8 byte-order mark.
pub(crate) fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// Refuses empty and oversized inputs before any parsing.
pub(crate) fn check_size(source: &str, bytes: &[u8]) -> Result<(), ImportError> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(ImportError::Empty { file: source.to_owned() });
    }
    if bytes.len() > MAX_INPUT_BYTES {
        return Err(ImportError::TooLarge { file: source.to_owned(), bytes: bytes.len(), limit: MAX_INPUT_BYTES });
    }
    Ok(())
}

/// The file stem of `source`, used as the set's name when the file has none.
pub(crate) fn stem(source: &str) -> String {
    let base = source.rsplit(['/', '\\']).next().unwrap_or(source);
    base.rsplit_once('.').map_or(base, |(s, _)| s).to_owned()
}

/// Wraps a [`DemoError`] with the file name.
pub(crate) fn demos_error(source: &str) -> impl Fn(DemoError) -> ImportError + '_ {
    move |error| ImportError::Demos { file: source.to_owned(), error }
}
