//! A bounds-checked reader for the subset of MAT v5 that demonstration files use.
//!
//! See the parent module's docs for the layout. Every read goes through [`Cursor`], which checks
//! each length against the bytes that are really there before slicing, and every allocation is
//! sized by data already present (never by a count read from the file alone). Limits:
//!
//! - nesting of cells and structs: [`MAX_DEPTH`] levels;
//! - bytes produced by zlib plus values decoded: [`MAX_DECODED_BYTES`] in total per file, so a
//!   decompression bomb stops with an error instead of exhausting memory;
//! - dimensions: their product must not overflow and must equal the number of values stored.

use std::fmt;

/// Deepest nesting of cells and structs accepted (LASA needs 3: cell → struct → matrix).
pub(crate) const MAX_DEPTH: usize = 16;

/// Most bytes one file may decode to: decompressed zlib output plus 8 bytes per numeric value
/// and per array node (256 MiB; a LASA shape decodes to under 1 MiB).
pub(crate) const MAX_DECODED_BYTES: usize = 256 * 1024 * 1024;

/// Longest struct field name accepted (MATLAB's `namelengthmax` is 63, plus a NUL).
const MAX_FIELD_NAME_LEN: usize = 256;

/// Bytes charged to the budget for each array node (cell, struct, matrix) and struct element:
/// about what one takes in memory, so that many tiny or empty arrays also meet the limit.
const NODE_COST: usize = 128;

// Data types of data elements (MAT-File Format, Table 1-1).
const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;

/// Array flag bit: the array has an imaginary part.
const FLAG_COMPLEX: u32 = 0x0800;

/// Where and why the bytes are not a readable MAT v5 file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ParseError {
    /// Byte offset of the problem: in the file, or in the decompressed data of `inflated_from`.
    pub(crate) offset: usize,
    /// File offset of the `miCOMPRESSED` element whose decompressed data holds `offset`.
    pub(crate) inflated_from: Option<usize>,
    /// What is wrong.
    pub(crate) reason: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.inflated_from {
            None => write!(f, "byte {}: {}", self.offset, self.reason),
            Some(at) => write!(f, "byte {} of the compressed variable at byte {at}: {}", self.offset, self.reason),
        }
    }
}

/// MATLAB array class (MAT-File Format, Table 1-3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Class {
    Cell,
    Struct,
    Object,
    Char,
    Sparse,
    Double,
    Single,
    Int8,
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Int64,
    Uint64,
    Other(u8),
}

impl Class {
    fn from_code(code: u8) -> Self {
        match code {
            1 => Self::Cell,
            2 => Self::Struct,
            3 => Self::Object,
            4 => Self::Char,
            5 => Self::Sparse,
            6 => Self::Double,
            7 => Self::Single,
            8 => Self::Int8,
            9 => Self::Uint8,
            10 => Self::Int16,
            11 => Self::Uint16,
            12 => Self::Int32,
            13 => Self::Uint32,
            14 => Self::Int64,
            15 => Self::Uint64,
            c => Self::Other(c),
        }
    }

    fn is_numeric(self) -> bool {
        matches!(
            self,
            Self::Double
                | Self::Single
                | Self::Int8
                | Self::Uint8
                | Self::Int16
                | Self::Uint16
                | Self::Int32
                | Self::Uint32
                | Self::Int64
                | Self::Uint64
        )
    }

    /// MATLAB's name for the class, as `class(x)` prints it.
    pub(crate) fn name(self) -> String {
        match self {
            Self::Cell => "cell",
            Self::Struct => "struct",
            Self::Object => "object",
            Self::Char => "char",
            Self::Sparse => "sparse",
            Self::Double => "double",
            Self::Single => "single",
            Self::Int8 => "int8",
            Self::Uint8 => "uint8",
            Self::Int16 => "int16",
            Self::Uint16 => "uint16",
            Self::Int32 => "int32",
            Self::Uint32 => "uint32",
            Self::Int64 => "int64",
            Self::Uint64 => "uint64",
            Self::Other(c) => return format!("class {c}"),
        }
        .to_owned()
    }
}

/// A decoded MATLAB array. Element order is MATLAB's column-major order.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// A numeric array, its real part converted to `f64`.
    Numeric { class: Class, dims: Vec<usize>, real: Vec<f64>, complex: bool },
    /// A cell array.
    Cell { dims: Vec<usize>, items: Vec<Value> },
    /// A struct array: `elements[i][f]` is field `fields[f]` of element `i`.
    Struct { dims: Vec<usize>, fields: Vec<String>, elements: Vec<Vec<Value>> },
    /// An array of a class the importers do not read (char, sparse, object, ...), skipped whole.
    Unsupported { class: Class, dims: Vec<usize> },
}

impl Value {
    /// The array's dimensions.
    pub(crate) fn dims(&self) -> &[usize] {
        match self {
            Self::Numeric { dims, .. } | Self::Cell { dims, .. } | Self::Struct { dims, .. } | Self::Unsupported { dims, .. } => dims,
        }
    }

    /// The array's class.
    pub(crate) fn class(&self) -> Class {
        match self {
            Self::Numeric { class, .. } | Self::Unsupported { class, .. } => *class,
            Self::Cell { .. } => Class::Cell,
            Self::Struct { .. } => Class::Struct,
        }
    }

    /// "double 2×1000", "cell 1×7", "struct 1×1 with fields pos, vel".
    pub(crate) fn describe(&self) -> String {
        let size = self.dims().iter().map(usize::to_string).collect::<Vec<_>>().join("×");
        let mut text = format!("{} {size}", self.class().name());
        if let Self::Numeric { complex: true, .. } = self {
            text.insert_str(0, "complex ");
        }
        if let Self::Struct { fields, .. } = self {
            if fields.is_empty() {
                text.push_str(" with no fields");
            } else {
                text.push_str(" with fields ");
                text.push_str(&fields.join(", "));
            }
        }
        text
    }
}

/// A top-level variable.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Variable {
    pub(crate) name: String,
    pub(crate) value: Value,
}

/// What is left of the decoding allowance for one file.
#[derive(Debug)]
struct Budget {
    remaining: usize,
}

impl Budget {
    fn charge(&mut self, bytes: usize, at: &Cursor<'_>, offset: usize) -> Result<(), ParseError> {
        match self.remaining.checked_sub(bytes) {
            Some(left) => {
                self.remaining = left;
                Ok(())
            }
            None => Err(at.error(
                offset,
                format!("the file decodes to more than {MAX_DECODED_BYTES} bytes; it is corrupted or far larger than a demonstration set"),
            )),
        }
    }
}

/// A bounded view of a byte buffer (the file, or one decompressed variable).
#[derive(Debug, Clone, Copy)]
struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
    end: usize,
    big_endian: bool,
    inflated_from: Option<usize>,
}

/// One data element: its type, its data bytes and where they start.
#[derive(Debug, Clone, Copy)]
struct Element<'a> {
    ty: u32,
    data: &'a [u8],
    /// Offset of the tag in the cursor's buffer.
    at: usize,
    /// Offset of the first data byte.
    data_at: usize,
}

impl<'a> Cursor<'a> {
    fn error(&self, offset: usize, reason: impl Into<String>) -> ParseError {
        ParseError { offset, inflated_from: self.inflated_from, reason: reason.into() }
    }

    fn remaining(&self) -> usize {
        self.end.saturating_sub(self.pos)
    }

    fn u32_from(&self, b: [u8; 4]) -> u32 {
        if self.big_endian {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        }
    }

    /// The 4 bytes at `at`, which must lie before `self.end`.
    fn u32_at(&self, at: usize, what: &str) -> Result<u32, ParseError> {
        let bytes = at
            .checked_add(4)
            .filter(|&e| e <= self.end)
            .and_then(|e| self.buf.get(at..e))
            .ok_or_else(|| self.error(at, format!("the file ends inside {what} (truncated)")))?;
        Ok(self.u32_from([bytes[0], bytes[1], bytes[2], bytes[3]]))
    }

    /// Reads the next data element (tag + data) and moves past it and its padding.
    fn element(&mut self) -> Result<Element<'a>, ParseError> {
        let at = self.pos;
        let first = self.u32_at(at, "a data element tag")?;
        if first >> 16 != 0 {
            // Small data element: size in the upper 16 bits, type in the lower, data in 4 bytes.
            let (ty, size) = (first & 0xffff, (first >> 16) as usize);
            if size > 4 {
                return Err(self.error(at, format!("a small data element declares {size} bytes; at most 4 fit")));
            }
            let data_at = at + 4;
            if data_at + 4 > self.end {
                return Err(self.error(at, "the file ends inside a small data element (truncated)"));
            }
            self.pos = data_at + 4;
            return Ok(Element { ty, data: &self.buf[data_at..data_at + size], at, data_at });
        }
        let ty = first;
        let size = self.u32_at(at + 4, "a data element tag")? as usize;
        let data_at = at + 8;
        let data_end = data_at.checked_add(size).filter(|&e| e <= self.end).ok_or_else(|| {
            self.error(at, format!("a data element declares {size} bytes but only {} remain (truncated or corrupted)", self.end - data_at))
        })?;
        // Elements are padded to 8 bytes, except compressed ones; a missing pad at the very end
        // of the enclosing data is tolerated.
        self.pos = if ty == MI_COMPRESSED { data_end } else { data_end.next_multiple_of(8).min(self.end) };
        Ok(Element { ty, data: &self.buf[data_at..data_end], at, data_at })
    }

    /// A cursor over the data of `element`.
    fn inside(&self, element: &Element<'a>) -> Self {
        Self { pos: element.data_at, end: element.data_at + element.data.len(), ..*self }
    }
}

/// Parses a whole MAT v5 file into its top-level variables.
pub(crate) fn parse(bytes: &[u8]) -> Result<Vec<Variable>, ParseError> {
    let big_endian = header(bytes)?;
    let mut budget = Budget { remaining: MAX_DECODED_BYTES };
    let mut file = Cursor { buf: bytes, pos: 128, end: bytes.len(), big_endian, inflated_from: None };
    let mut variables = Vec::new();
    while file.remaining() > 0 {
        let element = file.element()?;
        match element.ty {
            MI_MATRIX => variables.push(matrix(file.inside(&element), 0, &mut budget)?),
            MI_COMPRESSED => {
                let inflated = inflate(&file, &element, &mut budget)?;
                let mut inner = Cursor { buf: &inflated, pos: 0, end: inflated.len(), big_endian, inflated_from: Some(element.at) };
                let matrix_element = inner.element()?;
                if matrix_element.ty != MI_MATRIX {
                    return Err(inner
                        .error(0, format!("the compressed data holds an element of type {}, expected miMATRIX (14)", matrix_element.ty)));
                }
                variables.push(matrix(inner.inside(&matrix_element), 0, &mut budget)?);
            }
            ty => {
                return Err(file.error(
                    element.at,
                    format!("a top-level element of type {ty}; a MAT file holds only miMATRIX (14) and miCOMPRESSED (15)"),
                ))
            }
        }
    }
    Ok(variables)
}

/// Checks the 128-byte header; returns `true` for a big-endian file.
fn header(bytes: &[u8]) -> Result<bool, ParseError> {
    let at_start = |reason: String| ParseError { offset: 0, inflated_from: None, reason };
    if bytes.starts_with(b"MATLAB 7.3 MAT-file") {
        return Err(at_start(
            "this is a MAT v7.3 (HDF5) file, which is not supported; re-save it in MATLAB with save(file, 'demos', '-v7')".into(),
        ));
    }
    if bytes.len() < 128 {
        return Err(at_start(format!("{} bytes is shorter than the 128-byte MAT v5 header (truncated)", bytes.len())));
    }
    let big_endian = match &bytes[126..128] {
        b"IM" => false,
        b"MI" => true,
        _ => {
            return Err(ParseError {
                offset: 126,
                inflated_from: None,
                reason: "no MAT v5 endian indicator ('IM' or 'MI'); this is not a MATLAB v5/v7 MAT-file".into(),
            })
        }
    };
    let version = if big_endian { u16::from_be_bytes([bytes[124], bytes[125]]) } else { u16::from_le_bytes([bytes[124], bytes[125]]) };
    if version != 0x0100 {
        return Err(ParseError {
            offset: 124,
            inflated_from: None,
            reason: format!("MAT version 0x{version:04x}, expected 0x0100 (MAT v5/v7); re-save the file with save(file, '-v7')"),
        });
    }
    if bytes[..4] == [0; 4] {
        return Err(at_start("the header starts with zero bytes, as a MAT v4 file does; re-save the file with save(file, '-v7')".into()));
    }
    Ok(big_endian)
}

/// Decompresses a `miCOMPRESSED` element within what is left of the budget.
fn inflate(file: &Cursor<'_>, element: &Element<'_>, budget: &mut Budget) -> Result<Vec<u8>, ParseError> {
    use miniz_oxide::inflate::{decompress_to_vec_zlib_with_limit, TINFLStatus};
    match decompress_to_vec_zlib_with_limit(element.data, budget.remaining) {
        Ok(out) => {
            budget.charge(out.len(), file, element.at)?;
            Ok(out)
        }
        Err(e) if e.status == TINFLStatus::HasMoreOutput => Err(file.error(
            element.at,
            format!("the compressed variable inflates to more than {MAX_DECODED_BYTES} bytes in all; the file is corrupted or not a demonstration set"),
        )),
        Err(e) => Err(file.error(element.at, format!("the compressed variable is not valid zlib data ({:?}); the file is corrupted or truncated", e.status))),
    }
}

/// Parses the data of a `miMATRIX` element: flags, dimensions, name, then the class's parts.
fn matrix(mut cur: Cursor<'_>, depth: usize, budget: &mut Budget) -> Result<Variable, ParseError> {
    let start = cur.pos;
    if depth > MAX_DEPTH {
        return Err(cur.error(start, format!("cells and structs nest deeper than {MAX_DEPTH} levels")));
    }
    budget.charge(NODE_COST, &cur, start)?;
    if cur.remaining() == 0 {
        // An empty miMATRIX element stands for an empty 0×0 double array.
        return Ok(Variable {
            name: String::new(),
            value: Value::Numeric { class: Class::Double, dims: vec![0, 0], real: Vec::new(), complex: false },
        });
    }

    let flags = cur.element()?;
    if flags.ty != MI_UINT32 || flags.data.len() != 8 {
        return Err(cur.error(
            flags.at,
            format!("array flags must be 8 bytes of miUINT32 (6), found type {} with {} bytes", flags.ty, flags.data.len()),
        ));
    }
    let word = cur.u32_from([flags.data[0], flags.data[1], flags.data[2], flags.data[3]]);
    let class = Class::from_code((word & 0xff) as u8);
    let complex = word & FLAG_COMPLEX != 0;

    let dims_element = cur.element()?;
    if dims_element.ty != MI_INT32 || !dims_element.data.len().is_multiple_of(4) || dims_element.data.is_empty() {
        return Err(cur.error(
            dims_element.at,
            format!("dimensions must be miINT32 (5) values, found type {} with {} bytes", dims_element.ty, dims_element.data.len()),
        ));
    }
    let mut dims = Vec::with_capacity(dims_element.data.len() / 4);
    for chunk in dims_element.data.chunks_exact(4) {
        let d = cur.u32_from([chunk[0], chunk[1], chunk[2], chunk[3]]) as i32;
        let d = usize::try_from(d).map_err(|_| cur.error(dims_element.at, format!("negative dimension {d}")))?;
        dims.push(d);
    }
    let count = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d)).ok_or_else(|| {
        cur.error(dims_element.at, format!("dimensions {dims:?} multiply to more elements than can exist; the file is corrupted"))
    })?;

    let name_element = cur.element()?;
    if name_element.ty != MI_INT8 && name_element.ty != MI_UINT8 {
        return Err(cur.error(name_element.at, format!("the array name must be miINT8 (1) text, found type {}", name_element.ty)));
    }
    let name = String::from_utf8_lossy(name_element.data).trim_end_matches('\0').to_owned();

    let value = match class {
        c if c.is_numeric() => {
            let real = numeric_part(&mut cur, count, budget, "real part")?;
            if complex {
                // The imaginary part is checked like the real one, then dropped: positions are real.
                numeric_part(&mut cur, count, budget, "imaginary part")?;
            }
            Value::Numeric { class, dims, real, complex }
        }
        Class::Cell => {
            check_room(&cur, count, 1, "cell")?;
            let mut items = Vec::new();
            for _ in 0..count {
                items.push(child(&mut cur, depth, budget)?.value);
            }
            Value::Cell { dims, items }
        }
        Class::Struct => {
            let fields = field_names(&mut cur)?;
            check_room(&cur, count, fields.len(), "struct")?;
            // A struct without fields stores nothing per element: charge the elements up front.
            budget.charge(count.saturating_mul(NODE_COST), &cur, start)?;
            let mut elements = Vec::new();
            for _ in 0..count {
                let mut values = Vec::new();
                for _ in 0..fields.len() {
                    values.push(child(&mut cur, depth, budget)?.value);
                }
                elements.push(values);
            }
            Value::Struct { dims, fields, elements }
        }
        _ => Value::Unsupported { class, dims },
    };
    Ok(Variable { name, value })
}

/// Fails early when `count × per` sub-arrays cannot fit in the bytes left (each needs an 8-byte tag).
fn check_room(cur: &Cursor<'_>, count: usize, per: usize, what: &str) -> Result<(), ParseError> {
    let needed = count.saturating_mul(per);
    if needed > cur.remaining() / 8 {
        return Err(cur.error(
            cur.pos,
            format!("the {what} dimensions call for {needed} arrays but only {} bytes remain (truncated or corrupted)", cur.remaining()),
        ));
    }
    Ok(())
}

/// A nested `miMATRIX` element (a cell's item or a struct's field).
fn child(cur: &mut Cursor<'_>, depth: usize, budget: &mut Budget) -> Result<Variable, ParseError> {
    let element = cur.element()?;
    if element.ty != MI_MATRIX {
        return Err(cur.error(element.at, format!("a cell or struct holds an element of type {}, expected miMATRIX (14)", element.ty)));
    }
    matrix(cur.inside(&element), depth + 1, budget)
}

/// The field name length and the NUL-padded field names of a struct.
fn field_names(cur: &mut Cursor<'_>) -> Result<Vec<String>, ParseError> {
    let len_element = cur.element()?;
    if len_element.ty != MI_INT32 || len_element.data.len() != 4 {
        return Err(cur.error(len_element.at, "a struct's field name length must be one miINT32 (5) value"));
    }
    let d = len_element.data;
    let len = cur.u32_from([d[0], d[1], d[2], d[3]]) as usize;
    let names = cur.element()?;
    if names.ty != MI_INT8 && names.ty != MI_UINT8 {
        return Err(cur.error(names.at, format!("struct field names must be miINT8 (1) text, found type {}", names.ty)));
    }
    if names.data.is_empty() {
        return Ok(Vec::new());
    }
    if len == 0 || len > MAX_FIELD_NAME_LEN || !names.data.len().is_multiple_of(len) {
        return Err(cur.error(
            len_element.at,
            format!(
                "struct field names take {} bytes, which is not a whole number of {len}-byte names (at most {MAX_FIELD_NAME_LEN})",
                names.data.len()
            ),
        ));
    }
    Ok(names
        .data
        .chunks_exact(len)
        .map(|chunk| String::from_utf8_lossy(chunk.split(|&b| b == 0).next().unwrap_or(chunk)).into_owned())
        .collect())
}

/// Reads one numeric data element holding exactly `count` values, converted to `f64`.
fn numeric_part(cur: &mut Cursor<'_>, count: usize, budget: &mut Budget, what: &str) -> Result<Vec<f64>, ParseError> {
    let element = cur.element()?;
    let width = match element.ty {
        MI_INT8 | MI_UINT8 => 1,
        MI_INT16 | MI_UINT16 => 2,
        MI_INT32 | MI_UINT32 | MI_SINGLE => 4,
        MI_DOUBLE | MI_INT64 | MI_UINT64 => 8,
        ty => return Err(cur.error(element.at, format!("the {what} of a numeric array has data type {ty}, which is not numeric"))),
    };
    let stored = element.data.len() / width;
    if !element.data.len().is_multiple_of(width) || stored != count {
        return Err(cur.error(
            element.at,
            format!("the {what} holds {} bytes of {width}-byte values, but the dimensions call for {count} values", element.data.len()),
        ));
    }
    budget.charge(count.saturating_mul(8), cur, element.at)?;
    let be = cur.big_endian;
    let value = |c: &[u8]| -> f64 {
        let mut b = [0u8; 8];
        b[..c.len()].copy_from_slice(c);
        if be {
            b[..c.len()].reverse();
        }
        // `b[..width]` now holds the value in little-endian order.
        match element.ty {
            MI_INT8 => f64::from(b[0] as i8),
            MI_UINT8 => f64::from(b[0]),
            MI_INT16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
            MI_UINT16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
            MI_INT32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            MI_UINT32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            MI_SINGLE => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            MI_INT64 => i64::from_le_bytes(b) as f64,
            MI_UINT64 => u64::from_le_bytes(b) as f64,
            _ => f64::from_le_bytes(b),
        }
    };
    Ok(element.data.chunks_exact(width).map(value).collect())
}
