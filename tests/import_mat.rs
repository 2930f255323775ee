//! The `.mat` importer on small files built here by `support/mat_writer.rs` in the three layouts
//! (LASA, PbDlib 2Dletters, ds-opt), and on malformed ones.

mod support;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use mkt_gmm::demos::{DemoSet, RawDemo};
use mkt_gmm::import::{from_mat, import_bytes, ImportError};
use support::mat_writer::{
    cell, compress_element, header, mat_file, matrix_element, num, record, scalar, Options, Storage, COMPRESSED, M, PLAIN,
};

const ALL_OPTIONS: [Options; 4] =
    [PLAIN, COMPRESSED, Options { big_endian: true, compressed: false }, Options { big_endian: true, compressed: true }];

/// Demo `d` of a small 2D set: T = 5 + d samples on a curve, column-major 2×T.
fn pos(d: usize) -> (Vec<f64>, usize) {
    let t = 5 + d;
    let data = (0..t).flat_map(|k| [k as f64 * 0.5 - d as f64, (k as f64).sin() + 0.25 * d as f64]).collect();
    (data, t)
}

fn times(d: usize, dt: f64) -> Vec<f64> {
    (0..5 + d).map(|k| k as f64 * dt * (1.0 + 0.1 * d as f64)).collect()
}

fn rows_of(column_major: &[f64], rows: usize) -> Vec<Vec<f64>> {
    column_major.chunks(rows).map(|c| c[..rows.min(c.len())].to_vec()).collect()
}

fn lasa_like(n: usize, dt: f64) -> Vec<(&'static str, M)> {
    let demos = (0..n)
        .map(|d| {
            let (p, t) = pos(d);
            let tt = times(d, dt);
            record(&[
                ("pos", num(2, t as i32, p.clone())),
                ("t", num(1, t as i32, tt)),
                ("vel", num(2, t as i32, vec![0.0; 2 * t])),
                ("acc", num(2, t as i32, vec![0.0; 2 * t])),
                ("dt", scalar(dt)),
            ])
        })
        .collect();
    vec![("dt", scalar(dt)), ("demos", cell(1, n as i32, demos))]
}

fn expected_lasa(n: usize, dt: f64) -> DemoSet {
    let raw = (0..n).map(|d| RawDemo { t: Some(times(d, dt)), x: rows_of(&pos(d).0, 2) }).collect();
    DemoSet::new("shape", Some(dt), raw).unwrap()
}

#[test]
fn lasa_layout_reads_pos_t_and_dt_in_every_encoding() {
    for options in ALL_OPTIONS {
        let bytes = mat_file(&lasa_like(3, 0.01), options);
        let set = from_mat("dir/shape.mat", &bytes).unwrap_or_else(|e| panic!("{options:?}: {e}"));
        assert_eq!(set, expected_lasa(3, 0.01), "{options:?}");
    }
}

#[test]
fn pbdlib_layout_has_no_time_so_the_sample_index_is_used() {
    let demos: Vec<M> = (0..4).map(|d| record(&[("pos", num(2, pos(d).1 as i32, pos(d).0)), ("vel", num(2, 1, vec![0.0, 0.0]))])).collect();
    for options in ALL_OPTIONS {
        let set = from_mat("W.mat", &mat_file(&[("demos", cell(1, 4, demos.clone()))], options)).unwrap();
        assert_eq!((set.name.as_str(), set.len(), set.dim(), set.dt), ("W", 4, 2, None));
        for (d, demo) in set.demos().iter().enumerate() {
            assert_eq!(demo.t, (0..5 + d).map(|k| k as f64).collect::<Vec<_>>());
            assert_eq!(demo.x, DemoSet::new("", None, vec![RawDemo { t: None, x: rows_of(&pos(d).0, 2) }]).unwrap().demos()[0].x);
        }
    }
}

/// ds-opt: `data{i}` is 6×T (position rows, then velocity rows) and `t_k = k·dt`.
/// Per demo, per sample, the position.
type Positions = Vec<Vec<Vec<f64>>>;

fn ds_opt_like(n: usize, dt: f64) -> (Vec<(&'static str, M)>, Positions) {
    let mut items = Vec::new();
    let mut positions = Vec::new();
    for d in 0..n {
        let t = 4 + d;
        let p: Vec<Vec<f64>> = (0..t).map(|k| vec![k as f64, -(k as f64) * 0.5, d as f64 + 0.125 * k as f64]).collect();
        let column_major = p.iter().flat_map(|q| q.iter().copied().chain([9.0, 9.0, 9.0])).collect();
        items.push(num(6, t as i32, column_major));
        positions.push(p);
    }
    (vec![("data", cell(n as i32, 1, items)), ("dt", scalar(dt))], positions)
}

#[test]
fn ds_opt_layout_takes_rows_1_to_3_and_k_times_dt() {
    let (vars, positions) = ds_opt_like(3, 0.02);
    for options in ALL_OPTIONS {
        let set = from_mat("pick.mat", &mat_file(&vars, options)).unwrap();
        let raw = positions.iter().map(|p| RawDemo { t: None, x: p.clone() }).collect();
        assert_eq!(set, DemoSet::new("pick", Some(0.02), raw).unwrap(), "{options:?}");
        assert_eq!(set.demos()[1].t[3], 3.0 * 0.02);
    }
}

#[test]
fn other_storage_types_struct_arrays_and_transposed_pos_are_read() {
    // Integer-valued positions stored as uint8/int16/single, as MATLAB does when it compresses.
    let data = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    for storage in [Storage::Uint8, Storage::Int16, Storage::Single] {
        let p = M::Num { dims: vec![2, 3], data: data.clone(), storage };
        let set = from_mat("s.mat", &mat_file(&[("demos", cell(1, 1, vec![record(&[("pos", p)])]))], COMPRESSED)).unwrap();
        assert_eq!(set.demos()[0].x.row(2).iter().copied().collect::<Vec<_>>(), vec![5.0, 6.0], "{storage:?}");
    }
    // `demos` as a 1×2 struct array instead of a cell.
    let array = M::Struct {
        dims: vec![1, 2],
        fields: vec!["pos".into()],
        elements: vec![vec![num(2, 3, data.clone())], vec![num(2, 2, vec![0.0, 1.0, 2.0, 3.0])]],
    };
    let set = from_mat("s.mat", &mat_file(&[("demos", array)], PLAIN)).unwrap();
    assert_eq!((set.len(), set.demos()[1].len()), (2, 2));
    // pos stored T×D (5×2): read row by row.
    let tall = num(5, 2, vec![0.0, 1.0, 2.0, 3.0, 4.0, 10.0, 11.0, 12.0, 13.0, 14.0]);
    let set = from_mat("s.mat", &mat_file(&[("demos", cell(1, 1, vec![record(&[("pos", tall)])]))], PLAIN)).unwrap();
    assert_eq!(set.demos()[0].x.row(3).iter().copied().collect::<Vec<_>>(), vec![3.0, 13.0]);
}

#[test]
fn detection_reads_a_mat_file_whatever_its_name() {
    let bytes = mat_file(&lasa_like(2, 0.1), COMPRESSED);
    let from_name = import_bytes("shape.mat", &bytes).unwrap();
    for name in ["shape", "shape.json", "shape.csv", "shape.MAT", "dir/shape.Mat "] {
        assert_eq!(import_bytes(name, &bytes).as_ref(), Ok(&from_name), "{name}");
    }
}

fn mat_reason(bytes: &[u8]) -> String {
    match from_mat("bad.mat", bytes) {
        Err(ImportError::Mat { file, reason }) => {
            assert_eq!(file, "bad.mat");
            reason
        }
        other => panic!("expected a MAT error, got {other:?}"),
    }
}

#[test]
fn every_truncation_is_an_error_and_says_where() {
    for options in [PLAIN, COMPRESSED, Options { big_endian: true, compressed: false }] {
        let bytes = mat_file(&lasa_like(2, 0.01), options);
        for cut in 1..bytes.len() {
            let err = from_mat("cut.mat", &bytes[..cut]).expect_err("a truncated file must not import");
            assert!(matches!(err, ImportError::Mat { .. }), "{options:?} cut at {cut}: {err}");
        }
    }
    // The message gives the offset of the element that runs past the end.
    let bytes = mat_file(&lasa_like(2, 0.01), PLAIN);
    let dt_len = matrix_element("dt", &scalar(0.01), false).len();
    let reason = mat_reason(&bytes[..bytes.len() - 3]);
    assert!(reason.starts_with(&format!("byte {}: ", 128 + dt_len)) && reason.contains("truncated"), "{reason}");
    let reason = mat_reason(&bytes[..100]);
    assert!(reason.contains("128-byte MAT v5 header"), "{reason}");
    let bytes = mat_file(&lasa_like(2, 0.01), COMPRESSED);
    let reason = mat_reason(&bytes[..bytes.len() - 10]);
    assert!(reason.contains("byte ") && reason.contains("truncated"), "{reason}");
}

#[test]
fn wrong_magic_and_versions_are_refused_with_a_fix() {
    let good = mat_file(&lasa_like(1, 0.01), PLAIN);
    let mut bad = good.clone();
    bad[126..128].copy_from_slice(b"XX");
    let reason = mat_reason(&bad);
    assert!(reason.starts_with("byte 126: ") && reason.contains("not a MATLAB v5"), "{reason}");
    let mut v4 = good.clone();
    v4[..4].fill(0);
    assert!(mat_reason(&v4).contains("MAT v4"));
    let mut version = good.clone();
    version[124..126].copy_from_slice(&[0x00, 0x02]);
    assert!(mat_reason(&version).contains("re-save"));
    let mut hdf5 = b"MATLAB 7.3 MAT-file, Platform: GLNXA64".to_vec();
    hdf5.resize(512, 0);
    assert!(mat_reason(&hdf5).contains("v7.3 (HDF5)"));
    // Not a MAT file at all, under a .mat name.
    assert!(matches!(import_bytes("x.mat", &[7u8; 300]), Err(ImportError::Mat { .. })));
}

/// A file whose only variable is the raw `element` bytes.
fn with_element(element: &[u8]) -> Vec<u8> {
    let mut out = header(false);
    out.extend(element);
    out
}

#[test]
fn bad_tag_sizes_are_refused() {
    let element = matrix_element("demos", &cell(1, 1, vec![record(&[("pos", num(2, 2, vec![0.0; 4]))])]), false);
    // Top-level size far past the end.
    let mut huge = element.clone();
    huge[4..8].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    let reason = mat_reason(&with_element(&huge));
    assert!(reason.starts_with("byte 128: ") && reason.contains("declares 4294967280 bytes"), "{reason}");
    // A small data element that claims 7 bytes (at most 4 fit): the name tag at offset 8+16+16.
    let mut small = element.clone();
    let name_at = 8 + 16 + 16;
    small[name_at..name_at + 4].copy_from_slice(&((7u32 << 16) | 1).to_le_bytes());
    let reason = mat_reason(&with_element(&small));
    assert!(reason.contains(&format!("byte {}: a small data element declares 7", 128 + name_at)), "{reason}");
    // Array flags of the wrong length.
    let mut flags = element.clone();
    flags[12..16].copy_from_slice(&4u32.to_le_bytes());
    assert!(mat_reason(&with_element(&flags)).contains("array flags"));
    // A compressed element holding garbage.
    let mut z = compress_element(&element, false);
    let n = z.len();
    z[n - 6] ^= 0xFF;
    assert!(mat_reason(&with_element(&z)).contains("zlib"));
}

#[test]
fn absurd_dimensions_are_refused_without_allocating() {
    let big = i32::MAX;
    for (value, expect) in [
        (M::Num { dims: vec![big, big], data: vec![1.0, 2.0], storage: Storage::Double }, "dimensions call for"),
        (M::Num { dims: vec![big, big, big], data: vec![1.0], storage: Storage::Double }, "multiply to more elements"),
        (M::Num { dims: vec![2, -3], data: vec![1.0], storage: Storage::Double }, "negative dimension"),
        (M::Cell { dims: vec![big, big], items: vec![scalar(1.0)] }, "only"),
        (M::Struct { dims: vec![1, big], fields: vec!["pos".into()], elements: vec![vec![scalar(1.0)]] }, "only"),
        (M::Struct { dims: vec![big, big], fields: vec![], elements: vec![] }, "decodes to more than"),
    ] {
        for options in [PLAIN, COMPRESSED] {
            let reason = mat_reason(&mat_file(&[("demos", value.clone())], options));
            // With a 32-bit usize (wasm32) the element count itself overflows first.
            let overflow = cfg!(target_pointer_width = "32") && reason.contains("multiply to more elements");
            assert!((reason.contains(expect) || overflow) && reason.starts_with("byte "), "{options:?}: {reason}");
        }
    }
}

#[test]
fn deep_nesting_is_refused() {
    let mut value = scalar(1.0);
    for _ in 0..40 {
        value = cell(1, 1, vec![value]);
    }
    assert!(mat_reason(&mat_file(&[("demos", value)], COMPRESSED)).contains("nest deeper"));
}

#[test]
fn wrong_variables_list_what_was_found_and_what_is_accepted() {
    let reason = mat_reason(&mat_file(&[("foo", scalar(1.0)), ("bar", cell(1, 2, vec![scalar(1.0), scalar(2.0)]))], COMPRESSED));
    assert!(reason.contains("`foo` (double 1×1), `bar` (cell 1×2)"), "{reason}");
    assert!(reason.contains("LASA") && reason.contains("2Dletters") && reason.contains("ds-opt"), "{reason}");
    assert!(mat_reason(&header(false)).contains("no variables"));
}

#[test]
fn layout_errors_name_the_variable() {
    let demos = |items: Vec<M>| mat_file(&[("demos", cell(1, items.len() as i32, items))], PLAIN);
    let good = record(&[("pos", num(2, 2, vec![0.0, 0.0, 1.0, 1.0]))]);
    let reason = mat_reason(&demos(vec![good.clone(), record(&[("vel", num(2, 2, vec![0.0; 4]))])]));
    assert!(reason.starts_with("`demos{2}` has fields vel but no `pos`"), "{reason}");
    let reason = mat_reason(&demos(vec![record(&[("pos", cell(1, 1, vec![scalar(1.0)]))])]));
    assert!(reason.starts_with("`demos{1}.pos` is cell 1×1; expected a real D×T matrix"), "{reason}");
    let reason = mat_reason(&demos(vec![record(&[("pos", M::Char("abc".into()))])]));
    assert!(reason.starts_with("`demos{1}.pos` is char 1×3"), "{reason}");
    let reason = mat_reason(&demos(vec![record(&[("pos", num(5, 5, vec![0.0; 25]))])]));
    assert!(reason.contains("is 5×5; expected D×T"), "{reason}");
    let reason = mat_reason(&demos(vec![record(&[("pos", num(2, 3, vec![0.0; 6])), ("t", num(1, 2, vec![0.0, 1.0]))])]));
    assert!(reason.contains("`demos{1}.t` has 2 time stamps for 3 samples"), "{reason}");
    let reason = mat_reason(&demos(vec![scalar(3.0)]));
    assert!(reason.starts_with("`demos{1}` is double 1×1"), "{reason}");
    let reason = mat_reason(&mat_file(&[("demos", scalar(1.0))], PLAIN));
    assert!(reason.starts_with("`demos` is double 1×1"), "{reason}");
    let reason = mat_reason(&mat_file(&[("data", cell(1, 1, vec![num(5, 2, vec![0.0; 10])]))], PLAIN));
    assert!(reason.starts_with("`data{1}` is 5×2; expected 6×T"), "{reason}");
    let reason = mat_reason(&mat_file(&[("dt", num(1, 2, vec![0.1, 0.2])), ("demos", cell(1, 1, vec![good]))], PLAIN));
    assert!(reason.starts_with("`dt` is double 1×2"), "{reason}");
}

#[test]
fn unusable_demos_are_reported_by_demo_validation() {
    let nan = record(&[("pos", num(2, 2, vec![0.0, f64::NAN, 1.0, 1.0]))]);
    let err = from_mat("n.mat", &mat_file(&[("demos", cell(1, 1, vec![nan]))], COMPRESSED)).unwrap_err();
    assert!(err.to_string().starts_with("n.mat: demo 0, sample 0: y is NaN"), "{err}");
    let good = record(&[("pos", num(2, 2, vec![0.0, 0.0, 1.0, 1.0]))]);
    let err = from_mat("n.mat", &mat_file(&[("dt", scalar(-1.0)), ("demos", cell(1, 1, vec![good]))], PLAIN)).unwrap_err();
    assert!(err.to_string().starts_with("n.mat: dt is -1"), "{err}");
}

#[test]
fn a_decompression_bomb_stops_at_the_size_limit() {
    // 300 MiB of zeros deflate to about 300 KB; the reader must stop inflating at its 256 MiB
    // budget instead of producing them all.
    let zeros = vec![0u8; 300 << 20];
    let z = miniz_oxide::deflate::compress_to_vec_zlib(&zeros, 1);
    drop(zeros);
    let mut element = 15u32.to_le_bytes().to_vec();
    element.extend((z.len() as u32).to_le_bytes());
    element.extend(&z);
    let reason = mat_reason(&with_element(&element));
    assert!(reason.starts_with("byte 128: ") && reason.contains("inflates to more than 268435456 bytes"), "{reason}");
}

#[test]
fn the_size_limit_counts_all_variables_and_decoded_values() {
    // One variable of 10 Mi uint8 zeros inflates to 10 MiB and decodes to 80 MiB of f64: each
    // alone is fine, but three exceed the 256 MiB budget of a file.
    let n = 10 << 20;
    let value = M::Num { dims: vec![1, n], data: vec![0.0; n as usize], storage: Storage::Uint8 };
    let variable = compress_element(&matrix_element("x", &value, false), false);
    let mut file = header(false);
    file.extend(&variable);
    assert!(mat_reason(&file).contains("`x` (double 1×10485760)"), "one variable is within the limit");
    file.extend(&variable);
    file.extend(&variable);
    let reason = mat_reason(&file);
    assert!(reason.contains("decodes to more than 268435456 bytes"), "{reason}");
}
