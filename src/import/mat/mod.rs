//! MATLAB v5 `.mat` files in the three layouts demonstration data comes in.
//!
//! | layout | variables | demo `i` | time |
//! | --- | --- | --- | --- |
//! | LASA Handwriting | `demos` (1×N cell of structs), `dt` (1×1) | `demos{i}.pos` (D×T) | `demos{i}.t` (1×T) |
//! | PbDlib 2Dletters | `demos` (1×N cell of structs) | `demos{i}.pos` (D×T) | none: the sample index |
//! | ds-opt 3D | `data` (N×1 cell), `dt` (1×1) | rows 1–3 of `data{i}` (6×T: position, velocity) | `t_k = k·dt` |
//!
//! D is 2 or 3. Also accepted: `demos` as a 1×N struct array, `pos` stored T×D (when it has 2 or 3
//! columns but not 2 or 3 rows), `data{i}` of 2 or 3 rows (position only) or 4 rows (2D
//! position and velocity). Other fields (`vel`, `acc`, per-demo `dt`) are ignored.
//!
//! # Why a reader of our own
//! `matfile` (0.5) reads numeric arrays only and skips cells and structs; `matrw` (0.1) reads them
//! but unwraps zlib errors, panics on unexpected element types and inflates without a size limit.
//! So [`reader`] implements exactly the subset needed, hardened against malformed input.
//!
//! # The subset of MAT v5 that is read (MathWorks, "MAT-File Format", `matfile_format.pdf`)
//! - **Header**, 128 bytes: 116 bytes of text, 8 bytes of subsystem offset, a 2-byte version
//!   (0x0100) and the 2-byte endian indicator: `IM` in a little-endian file, `MI` in a big-endian
//!   one. All later integers use that byte order. v4 files (zero first bytes) and v7.3 files
//!   (HDF5) are refused with a hint to re-save with `-v7`.
//! - **Data elements**: an 8-byte tag (u32 type, u32 byte count), the data, padding to 8 bytes.
//!   A *small element* packs the tag into 4 bytes (count in the upper 16 bits, type in the lower)
//!   followed by up to 4 data bytes. Top-level elements are `miMATRIX` (14) or `miCOMPRESSED` (15,
//!   zlib data holding one `miMATRIX`, not padded), read with `miniz_oxide`.
//! - **`miMATRIX`**: array flags (miUINT32 ×2: class in the low byte, complex bit 0x0800),
//!   dimensions (miINT32 ×n), name (miINT8), then by class:
//!   numeric (double, single, int8–uint64): the real part, in any numeric data type, then the
//!   imaginary part when complex; **cell**: one `miMATRIX` per element in column-major order;
//!   **struct**: the field name length (miINT32), the NUL-padded names (miINT8), then one
//!   `miMATRIX` per field for each element. Other classes (char, sparse, object) are skipped.
//!
//! # Hardening
//! Every length and offset is checked against the bytes present, element counts must match the
//! dimensions, nesting is limited to [`reader::MAX_DEPTH`] and the decoded size to
//! [`reader::MAX_DECODED_BYTES`] (decompression bombs). Errors name the byte offset.

mod reader;

use self::reader::{Value, Variable};
use super::input::{check_size, demos_error, stem, ImportError};
use crate::demos::{DemoSet, RawDemo};

/// The layouts accepted, quoted in errors about missing variables.
const LAYOUTS: &str = "accepted layouts: LASA Handwriting (`demos`, a 1×N cell of structs with `pos` D×T and `t` 1×T, plus `dt`), \
PbDlib 2Dletters (`demos`, a 1×N cell of structs with `pos` D×T) and ds-opt (`data`, an N×1 cell of 6×T arrays whose rows 1-3 are positions, plus `dt`)";

/// Reads demonstrations from a MAT v5 file in one of the LASA, PbDlib 2Dletters or ds-opt layouts.
///
/// # Errors
/// [`ImportError::Mat`] naming the byte offset for a truncated or corrupted file, or the
/// variable (`demos{3}.pos`) for a layout problem; [`ImportError::Demos`] when the demos
/// themselves are not usable (NaN, too short, times not increasing).
pub fn from_mat(source: &str, bytes: &[u8]) -> Result<DemoSet, ImportError> {
    check_size(source, bytes)?;
    let fail = |reason: String| ImportError::Mat { file: source.to_owned(), reason };
    let variables = reader::parse(bytes).map_err(|e| {
        fail(format!("{e}; the file is not a readable MAT v5 file: check that it was copied whole, or re-save it with save(file, '-v7')"))
    })?;
    let find = |name: &str| variables.iter().find(|v| v.name == name).map(|v| &v.value);
    let dt = find("dt").map(sampling_period).transpose().map_err(fail)?;
    let raw = if let Some(demos) = find("demos") {
        demos_of_structs(demos).map_err(fail)?
    } else if let Some(data) = find("data") {
        demos_of_matrices(data).map_err(fail)?
    } else {
        return Err(fail(format!("{}; {LAYOUTS}", found(&variables))));
    };
    DemoSet::new(stem(source), dt, raw).map_err(demos_error(source))
}

/// "found variables `a` (double 1×1), `b` (cell 1×3)".
fn found(variables: &[Variable]) -> String {
    if variables.is_empty() {
        return "the file holds no variables".into();
    }
    let list: Vec<String> = variables.iter().map(|v| format!("`{}` ({})", v.name, v.value.describe())).collect();
    format!("found variables {} but neither `demos` nor `data`", list.join(", "))
}

/// `dt`: one real positive number (checked by [`DemoSet::new`]).
fn sampling_period(value: &Value) -> Result<f64, String> {
    match value {
        Value::Numeric { real, complex: false, .. } if real.len() == 1 => Ok(real[0]),
        other => Err(format!("`dt` is {}; expected a real 1×1 sampling period in seconds", other.describe())),
    }
}

/// LASA and PbDlib: `demos{i}.pos` (D×T) and the optional `demos{i}.t`.
fn demos_of_structs(demos: &Value) -> Result<Vec<RawDemo>, String> {
    let expected = "expected a 1×N cell of structs with field `pos` (D×T positions)";
    let mut raw = Vec::new();
    match demos {
        Value::Cell { items, .. } => {
            for (i, item) in items.iter().enumerate() {
                let place = format!("demos{{{}}}", i + 1);
                match item {
                    Value::Struct { fields, elements, .. } if elements.len() == 1 => {
                        raw.push(demo_of_struct(&place, fields, &elements[0])?)
                    }
                    other => return Err(format!("`{place}` is {}; {expected}", other.describe())),
                }
            }
        }
        Value::Struct { fields, elements, .. } => {
            for (i, element) in elements.iter().enumerate() {
                raw.push(demo_of_struct(&format!("demos({})", i + 1), fields, element)?);
            }
        }
        other => return Err(format!("`demos` is {}; {expected}", other.describe())),
    }
    Ok(raw)
}

fn demo_of_struct(place: &str, fields: &[String], values: &[Value]) -> Result<RawDemo, String> {
    let field = |name: &str| fields.iter().position(|f| f == name).and_then(|i| values.get(i));
    let pos = field("pos").ok_or_else(|| {
        let have = if fields.is_empty() { "no fields".to_owned() } else { format!("fields {}", fields.join(", ")) };
        format!("`{place}` has {have} but no `pos`; each demo needs `pos`, a D×T matrix of positions (D = 2 or 3)")
    })?;
    let x = positions(&format!("{place}.pos"), pos, false)?;
    let t = match field("t") {
        None => None,
        Some(Value::Numeric { real, .. }) if real.is_empty() => None,
        Some(Value::Numeric { dims, real, complex: false, .. }) if is_vector(dims) => {
            if real.len() != x.len() {
                return Err(format!(
                    "`{place}.t` has {} time stamps for {} samples in `{place}.pos`; give one per column of `pos`",
                    real.len(),
                    x.len()
                ));
            }
            Some(real.clone())
        }
        Some(other) => return Err(format!("`{place}.t` is {}; expected a real 1×T vector of time stamps", other.describe())),
    };
    Ok(RawDemo { t, x })
}

/// ds-opt: `data{i}`, position rows first (then velocity rows).
fn demos_of_matrices(data: &Value) -> Result<Vec<RawDemo>, String> {
    match data {
        Value::Cell { items, .. } => items
            .iter()
            .enumerate()
            .map(|(i, item)| positions(&format!("data{{{}}}", i + 1), item, true).map(|x| RawDemo { t: None, x }))
            .collect(),
        other => Err(format!("`data` is {}; expected an N×1 cell of 6×T arrays (rows 1-3 position, rows 4-6 velocity)", other.describe())),
    }
}

fn is_vector(dims: &[usize]) -> bool {
    dims.len() == 2 && (dims[0] == 1 || dims[1] == 1)
}

/// The samples of a real 2-D matrix of positions, one row of the result per sample.
///
/// A D×T matrix (D = 2 or 3 rows) is read column by column; a T×D one (2 or 3 columns) row by
/// row. With `with_velocity`, 4 or 6 rows mean D position rows followed by D velocity rows.
fn positions(place: &str, value: &Value, with_velocity: bool) -> Result<Vec<Vec<f64>>, String> {
    let (dims, real) = match value {
        Value::Numeric { dims, real, complex: false, .. } if dims.len() == 2 => (dims, real),
        other => return Err(format!("`{place}` is {}; expected a real D×T matrix of positions (D = 2 or 3)", other.describe())),
    };
    let (rows, cols) = (dims[0], dims[1]);
    // Column-major storage: element (r, c) is real[r + c * rows].
    let (dim, samples, transposed) = match rows {
        2 | 3 => (rows, cols, false),
        4 | 6 if with_velocity => (rows / 2, cols, false),
        _ if (2..=3).contains(&cols) && !with_velocity => (cols, rows, true),
        _ => {
            let wanted = if with_velocity { "6×T (rows 1-3 position, 4-6 velocity), 4×T, 3×T or 2×T" } else { "D×T with D = 2 or 3" };
            return Err(format!("`{place}` is {rows}×{cols}; expected {wanted}"));
        }
    };
    Ok((0..samples).map(|s| (0..dim).map(|a| if transposed { real[s + a * rows] } else { real[a + s * rows] }).collect()).collect())
}
