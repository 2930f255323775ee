//! CSV: one demo per file, header `t,x,y[,z]` (`t` optional).

use super::ImportError;
use crate::demos::DemoSet;

/// Reads one demo from CSV.
///
/// # Errors
/// [`ImportError::Csv`] naming the line.
pub fn from_csv(source: &str, _bytes: &[u8]) -> Result<DemoSet, ImportError> {
    Err(ImportError::Csv { file: source.to_owned(), line: 1, reason: "CSV import is not built yet".into() })
}
