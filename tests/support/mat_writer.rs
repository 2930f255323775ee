//! A tiny MAT v5 writer for the tests: numeric arrays, cells and structs, little- or big-endian,
//! optionally zlib-compressed (`miCOMPRESSED`, via `miniz_oxide`), laid out as MATLAB's `save`
//! does (MathWorks, "MAT-File Format"): 128-byte header, then one `miMATRIX` element per
//! variable, names of up to 4 bytes and the struct field name length as small data elements.
#![allow(dead_code)]

/// How the real part of a numeric array is stored (MATLAB stores integer-valued doubles in the
/// smallest integer type that holds them when it compresses).
#[derive(Clone, Copy, Debug)]
pub enum Storage {
    Double,
    Single,
    Int16,
    Uint8,
}

/// A MATLAB array to write. Data is column-major.
#[derive(Clone, Debug)]
pub enum M {
    Num { dims: Vec<i32>, data: Vec<f64>, storage: Storage },
    Cell { dims: Vec<i32>, items: Vec<M> },
    Struct { dims: Vec<i32>, fields: Vec<String>, elements: Vec<Vec<M>> },
    Char(String),
}

/// A real double matrix `rows × cols` from column-major data.
pub fn num(rows: i32, cols: i32, data: Vec<f64>) -> M {
    M::Num { dims: vec![rows, cols], data, storage: Storage::Double }
}

/// A 1×1 double.
pub fn scalar(v: f64) -> M {
    num(1, 1, vec![v])
}

/// A 1×1 struct.
pub fn record(fields: &[(&str, M)]) -> M {
    M::Struct {
        dims: vec![1, 1],
        fields: fields.iter().map(|(n, _)| (*n).to_owned()).collect(),
        elements: vec![fields.iter().map(|(_, v)| v.clone()).collect()],
    }
}

/// A `rows × cols` cell.
pub fn cell(rows: i32, cols: i32, items: Vec<M>) -> M {
    M::Cell { dims: vec![rows, cols], items }
}

/// Byte order and compression of a file.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub big_endian: bool,
    pub compressed: bool,
}

pub const PLAIN: Options = Options { big_endian: false, compressed: false };
pub const COMPRESSED: Options = Options { big_endian: false, compressed: true };

struct W {
    be: bool,
}

impl W {
    fn u32(&self, v: u32) -> [u8; 4] {
        if self.be {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    }

    /// A data element: tag, data, padding to 8 bytes; a small element when it fits in 4 bytes.
    fn element(&self, ty: u32, data: &[u8], allow_small: bool) -> Vec<u8> {
        let mut out = Vec::new();
        if allow_small && data.len() <= 4 && !data.is_empty() {
            out.extend(self.u32(((data.len() as u32) << 16) | ty));
            out.extend(data);
            out.resize(8, 0);
            return out;
        }
        out.extend(self.u32(ty));
        out.extend(self.u32(data.len() as u32));
        out.extend(data);
        out.resize(out.len().next_multiple_of(8), 0);
        out
    }

    fn values(&self, data: &[f64], storage: Storage) -> (u32, Vec<u8>) {
        let mut out = Vec::new();
        let ty = match storage {
            Storage::Double => 9,
            Storage::Single => 7,
            Storage::Int16 => 3,
            Storage::Uint8 => 2,
        };
        for &v in data {
            match storage {
                Storage::Double => out.extend(if self.be { v.to_be_bytes() } else { v.to_le_bytes() }),
                Storage::Single => out.extend(if self.be { (v as f32).to_be_bytes() } else { (v as f32).to_le_bytes() }),
                Storage::Int16 => out.extend(if self.be { (v as i16).to_be_bytes() } else { (v as i16).to_le_bytes() }),
                Storage::Uint8 => out.push(v as u8),
            }
        }
        (ty, out)
    }

    /// A whole `miMATRIX` element (tag included).
    fn matrix(&self, name: &str, value: &M) -> Vec<u8> {
        let (class, dims): (u32, Vec<i32>) = match value {
            M::Num { dims, .. } => (6, dims.clone()),
            M::Cell { dims, .. } => (1, dims.clone()),
            M::Struct { dims, .. } => (2, dims.clone()),
            M::Char(s) => (4, vec![1, s.len() as i32]),
        };
        let mut body = Vec::new();
        let mut flags = self.u32(class).to_vec();
        flags.extend(self.u32(0));
        body.extend(self.element(6, &flags, false));
        let dim_bytes: Vec<u8> = dims.iter().flat_map(|&d| self.u32(d as u32)).collect();
        body.extend(self.element(5, &dim_bytes, false));
        body.extend(self.element(1, name.as_bytes(), true));
        match value {
            M::Num { data, storage, .. } => {
                let (ty, bytes) = self.values(data, *storage);
                body.extend(self.element(ty, &bytes, true));
            }
            M::Cell { items, .. } => items.iter().for_each(|item| body.extend(self.matrix("", item))),
            M::Struct { fields, elements, .. } => {
                let len = fields.iter().map(|f| f.len() + 1).max().unwrap_or(1).next_multiple_of(8);
                body.extend(self.element(5, &self.u32(len as u32), true));
                let mut names = Vec::new();
                for f in fields {
                    let mut n = f.as_bytes().to_vec();
                    n.resize(len, 0);
                    names.extend(n);
                }
                body.extend(self.element(1, &names, false));
                for element in elements {
                    element.iter().for_each(|v| body.extend(self.matrix("", v)));
                }
            }
            M::Char(s) => {
                let chars: Vec<u8> = s.bytes().flat_map(|b| if self.be { [0, b] } else { [b, 0] }).collect();
                body.extend(self.element(4, &chars, true));
            }
        }
        self.element(14, &body, false)
    }
}

/// The 128-byte header.
pub fn header(big_endian: bool) -> Vec<u8> {
    let mut h = b"MATLAB 5.0 MAT-file, written by the mkt-gmm tests".to_vec();
    h.resize(116, b' ');
    h.extend([0u8; 8]);
    if big_endian {
        h.extend([0x01, 0x00, b'M', b'I']);
    } else {
        h.extend([0x00, 0x01, b'I', b'M']);
    }
    h
}

/// The `miMATRIX` element (with tag) of one variable.
pub fn matrix_element(name: &str, value: &M, big_endian: bool) -> Vec<u8> {
    W { be: big_endian }.matrix(name, value)
}

/// Wraps element bytes in a `miCOMPRESSED` element (not padded, as MATLAB writes it).
pub fn compress_element(element: &[u8], big_endian: bool) -> Vec<u8> {
    let w = W { be: big_endian };
    let z = miniz_oxide::deflate::compress_to_vec_zlib(element, 6);
    let mut out = w.u32(15).to_vec();
    out.extend(w.u32(z.len() as u32));
    out.extend(z);
    out
}

/// A whole file with these variables.
pub fn mat_file(variables: &[(&str, M)], options: Options) -> Vec<u8> {
    let mut out = header(options.big_endian);
    for (name, value) in variables {
        let element = matrix_element(name, value, options.big_endian);
        out.extend(if options.compressed { compress_element(&element, options.big_endian) } else { element });
    }
    out
}
