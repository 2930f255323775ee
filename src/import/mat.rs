//! MATLAB v5 `.mat` files (LASA, PbDlib 2Dletters, ds-opt 3D).

use super::ImportError;
use crate::demos::DemoSet;

/// Reads demonstrations from a MAT v5 file.
///
/// # Errors
/// [`ImportError::Mat`].
pub fn from_mat(source: &str, _bytes: &[u8]) -> Result<DemoSet, ImportError> {
    Err(ImportError::Mat { file: source.to_owned(), reason: "MAT import is not built yet".into() })
}
