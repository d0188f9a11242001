//! # NumPy `.npy` for complex64 arrays (and float64 tables)
//!
//! NumPy `.npy` (format version 1.0) for complex64 arrays, and float64 ones for the scatterer
//! table `scatterers.npy`, written by hand: the format is a
//! 10-byte preamble, a Python-dict header padded to a multiple of 64 bytes, and the raw
//! little-endian data (numpy's `NEP 1`). The reader parses the header as the Python literal it
//! is (versions 1.0 to 3.0, `parse_header`) and refuses anything numpy would not write for a
//! C-ordered 2-D complex64 array. That is less code than any crate's adapter, and it needs no
//! array type.

use super::{OutputError, write_atomic_with};
#[cfg(test)]
use crate::numerics::npy_header::parse_header;
use crate::numerics::npy_header::{Shape, split};
use num_complex::Complex32;
use std::io::Write;
use std::path::Path;

/// The `.npy` header for a C-ordered complex64 array of `shape`.
pub fn header(shape: &[usize]) -> Vec<u8> {
    header_of("<c8", shape)
}

/// The `.npy` header for a C-ordered array of `shape` whose values numpy calls `descr`.
fn header_of(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    // Magic (6) + version (2) + header length (2) + dict + '\n' is a multiple of 64.
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = Vec::with_capacity(10 + dict.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes a complex64 array of `shape` (row-major) to `path`, atomically.
pub fn write_complex64(
    path: &Path,
    shape: &[usize],
    data: &[Complex32],
) -> Result<(), OutputError> {
    write_array(path, "<c8", shape, data, |buf, z| {
        buf.extend_from_slice(&z.re.to_le_bytes());
        buf.extend_from_slice(&z.im.to_le_bytes());
    })
}

/// Writes a float64 array of `shape` (row-major) to `path`, atomically.
pub fn write_float64(path: &Path, shape: &[usize], data: &[f64]) -> Result<(), OutputError> {
    write_array(path, "<f8", shape, data, |buf, v| {
        buf.extend_from_slice(&v.to_le_bytes())
    })
}

/// Writes `data` as an array of `shape` whose values numpy calls `descr`, each value's
/// little-endian bytes from `put`, atomically.
fn write_array<T>(
    path: &Path,
    descr: &str,
    shape: &[usize],
    data: &[T],
    put: impl Fn(&mut Vec<u8>, &T),
) -> Result<(), OutputError> {
    let count: usize = shape.iter().product();
    if count != data.len() {
        return Err(OutputError::new(
            path,
            format!(
                "shape {shape:?} holds {count} values, data has {}",
                data.len()
            ),
        ));
    }
    write_atomic_with(path, |w| {
        w.write_all(&header_of(descr, shape))?;
        let mut buf = Vec::with_capacity(8 * 4096);
        for chunk in data.chunks(4096) {
            buf.clear();
            for v in chunk {
                put(&mut buf, v);
            }
            w.write_all(&buf)?;
        }
        Ok(())
    })
}

/// What to do about a file sarmoco cannot read.
const FIX: &str = "write it with numpy.save(path, a.astype(numpy.complex64))";

/// Reads a C-ordered 2-D complex64 array, strictly: format version 1.0, 2.0 or 3.0, a header
/// dict as numpy writes it (`parse_header`) with `descr` `'<c8'`, `fortran_order` False and a
/// `shape` of two dimensions, and exactly `product(shape)` values after the header. The error
/// says what the file holds instead and how to write it (without the path: the caller names
/// the file).
pub fn read_complex64(path: &Path) -> Result<(Vec<usize>, Vec<Complex32>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read it ({e})"))?;
    decode(&bytes)
}

/// [`read_complex64`] of the file's bytes.
fn decode(bytes: &[u8]) -> Result<(Vec<usize>, Vec<Complex32>), String> {
    let fix = FIX;
    let (header, end) = split(bytes, fix)?;
    let descr = header
        .descr
        .ok_or_else(|| format!("has no 'descr' in its .npy header: {fix}"))?;
    if descr != "<c8" {
        let what = match descr.as_str() {
            "<c16" => " (complex128)",
            ">c16" => " (big-endian complex128)",
            "<f4" => " (float32, real)",
            "<f8" => " (float64, real)",
            ">c8" => " (big-endian complex64)",
            _ => "",
        };
        return Err(format!(
            "has dtype '{descr}'{what}, not complex64 ('<c8'): {fix}"
        ));
    }
    match header.fortran_order {
        None => return Err(format!("has no 'fortran_order' in its .npy header: {fix}")),
        Some(true) => {
            return Err(format!(
                "is Fortran-ordered; sarmoco reads C (row-major) order: {fix} after numpy.ascontiguousarray"
            ));
        }
        Some(false) => {}
    }
    let Shape {
        dims: shape,
        text: shape_text,
    } = header
        .shape
        .ok_or_else(|| format!("has no 'shape' in its .npy header: {fix}"))?;
    if shape.len() != 2 {
        return Err(format!(
            "has shape {shape_text}, a {}-D array; sarmoco reads 2-D arrays (rows, columns): \
             reshape it, then {fix}",
            shape.len()
        ));
    }
    let count = shape
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| format!("has an impossible shape {shape_text}"))?;
    let data = &bytes[end..];
    if Some(data.len()) != count.checked_mul(8) {
        return Err(format!(
            "holds {} bytes of data, but its shape {shape_text} of complex64 needs {}: the file is \
             truncated or padded; write it again",
            data.len(),
            count.saturating_mul(8)
        ));
    }
    let values = data
        .chunks_exact(8)
        .map(|c| {
            Complex32::new(
                f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
                f32::from_le_bytes([c[4], c[5], c[6], c[7]]),
            )
        })
        .collect();
    Ok((shape, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_64_byte_aligned_and_well_formed() {
        for shape in [vec![3usize, 5], vec![1], vec![18000, 482]] {
            let h = header(&shape);
            assert_eq!(h.len() % 64, 0, "{shape:?}: header length {}", h.len());
            assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
            let len = u16::from_le_bytes([h[8], h[9]]) as usize;
            assert_eq!(len + 10, h.len());
            let text = std::str::from_utf8(&h[10..]).unwrap();
            assert!(text.contains("'descr': '<c8'"), "{text}");
            assert!(text.ends_with('\n'));
        }
    }

    #[test]
    fn reads_back_what_it_writes() {
        let dir = std::env::temp_dir().join(format!("sarmoco-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.npy");
        let data: Vec<Complex32> = (0..15)
            .map(|i| Complex32::new(i as f32 * 0.1, -(i as f32) / 3.0))
            .collect();
        write_complex64(&path, &[3, 5], &data).unwrap();
        let (shape, back) = read_complex64(&path).unwrap();
        assert_eq!(shape, vec![3, 5]);
        assert_eq!(back, data);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A `.npy` file of format `version` whose header is `dict`, padded as numpy pads it,
    /// followed by the complex64 values `k - k i` for `k` in `0..n`.
    fn npy(version: u8, dict: &str, n: usize) -> Vec<u8> {
        let preamble = if version == 1 { 10 } else { 12 };
        let mut text = dict.to_string();
        while !(preamble + text.len() + 1).is_multiple_of(64) {
            text.push(' ');
        }
        text.push('\n');
        let mut out = b"\x93NUMPY".to_vec();
        out.extend([version, 0]);
        if version == 1 {
            out.extend((text.len() as u16).to_le_bytes());
        } else {
            out.extend((text.len() as u32).to_le_bytes());
        }
        out.extend(text.as_bytes());
        for k in 0..n {
            out.extend((k as f32).to_le_bytes());
            out.extend((-(k as f32)).to_le_bytes());
        }
        out
    }

    fn values(n: usize) -> Vec<Complex32> {
        (0..n)
            .map(|k| Complex32::new(k as f32, -(k as f32)))
            .collect()
    }

    #[test]
    fn the_writers_own_header_decodes() {
        let mut bytes = header(&[2, 3]);
        bytes.extend(npy(1, "{}", 6).split_off(64));
        assert_eq!(decode(&bytes).unwrap(), (vec![2, 3], values(6)));
    }

    #[test]
    fn headers_in_any_python_spelling_are_read() {
        for dict in [
            "{'descr': '<c8', 'fortran_order': False, 'shape': (2, 3), }",
            // Keys reordered, no trailing comma.
            "{'shape': (2, 3), 'fortran_order': False, 'descr': '<c8'}",
            // White space anywhere between tokens, tabs and newlines too.
            "{ 'descr' :'<c8' ,'fortran_order':False,\t'shape':( 2 ,3 , ) ,\n}",
            "{\"descr\": \"<c8\", \"fortran_order\": False, \"shape\": (2, 3)}",
            // Python 2's numpy wrote long integers.
            "{'descr': '<c8', 'fortran_order': False, 'shape': (2L, 3L), }",
        ] {
            for version in [1, 2, 3] {
                let got = decode(&npy(version, dict, 6));
                assert_eq!(
                    got,
                    Ok((vec![2, 3], values(6))),
                    "version {version}: {dict}"
                );
            }
        }
    }

    fn dims(shape: &str) -> Result<Vec<usize>, String> {
        let dict = format!("{{'descr': '<c8', 'fortran_order': False, 'shape': {shape}}}");
        parse_header(&dict).map(|h| h.shape.unwrap().dims)
    }

    #[test]
    fn shape_tuples_parse_as_python_reads_them() {
        assert_eq!(dims("()"), Ok(vec![]));
        assert_eq!(dims("(5,)"), Ok(vec![5]));
        assert_eq!(dims("( 5 , )"), Ok(vec![5]));
        assert_eq!(dims("(3, 4)"), Ok(vec![3, 4]));
        assert_eq!(dims("(3, 4,)"), Ok(vec![3, 4]));
        assert_eq!(dims("(1, 2, 3)"), Ok(vec![1, 2, 3]));
        for (bad, says) in [
            ("(5)", "is a number, not a tuple"),
            ("(3,,4)", "expected a dimension or ')' at byte"),
            ("(,)", "expected a dimension or ')' at byte"),
            ("[3, 4]", "expected the shape tuple's '('"),
            ("(-1, 4)", "expected a dimension or ')' at byte"),
            ("(3.0, 4)", "expected ',' or ')' in the shape tuple"),
            ("(0x3, 4)", "'0x3' at byte"),
            ("(3, 4", "expected ',' or ')' in the shape tuple at byte"),
            ("(99999999999999999999999, 1)", "is not a whole number"),
        ] {
            let e = dims(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    /// The error for header `dict` over `n` values, checked to be one line with the fix.
    fn refused(version: u8, dict: &str, n: usize) -> String {
        let e = decode(&npy(version, dict, n)).unwrap_err();
        assert!(!e.contains('\n') && e.contains(FIX), "{dict}: {e}");
        e
    }

    #[test]
    fn other_dtypes_are_refused_by_name() {
        for (descr, says) in [
            (
                ">c8",
                "has dtype '>c8' (big-endian complex64), not complex64 ('<c8')",
            ),
            (
                "<c16",
                "has dtype '<c16' (complex128), not complex64 ('<c8')",
            ),
            (">c16", "has dtype '>c16' (big-endian complex128)"),
            ("<f4", "has dtype '<f4' (float32, real)"),
            ("|u1", "has dtype '|u1', not complex64"),
        ] {
            let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': (2, 3), }}");
            let e = refused(1, &dict, 6);
            assert!(e.contains(says), "{e}");
        }
        let e = refused(
            1,
            "{'descr': [('re', '<f4'), ('im', '<f4')], 'shape': (2, 3)}",
            6,
        );
        assert!(e.contains("a structured dtype is not read"), "{e}");
    }

    #[test]
    fn fortran_order_and_other_ranks_are_refused() {
        let e = refused(
            1,
            "{'descr': '<c8', 'fortran_order': True, 'shape': (2, 3), }",
            6,
        );
        assert!(e.contains("is Fortran-ordered"), "{e}");
        for (shape, n) in [("(6,)", 6), ("()", 1), ("(1, 2, 3)", 6)] {
            let dict = format!("{{'descr': '<c8', 'fortran_order': False, 'shape': {shape}, }}");
            let e = refused(3, &dict, n);
            assert!(e.contains(&format!("has shape {shape}, a ")), "{e}");
            assert!(
                e.contains("sarmoco reads 2-D arrays (rows, columns)"),
                "{e}"
            );
        }
        let e = decode(&npy(
            1,
            "{'descr': '<c8', 'fortran_order': False, 'shape': (2, 3)}",
            5,
        ))
        .unwrap_err();
        assert!(
            e.contains("holds 40 bytes of data, but its shape (2, 3)"),
            "{e}"
        );
    }

    #[test]
    fn a_key_inside_a_string_is_not_a_key() {
        // A substring search for 'shape' finds the one inside descr's string and reads (1, 1),
        // whose 8 bytes this file holds; the first comma ends its descr at '<c8'. Read as a
        // dict, the descr is the whole string and the shape (2, 3).
        let dict =
            "{'descr': \"<c8', 'shape': (1, 1), '\", 'fortran_order': False, 'shape': (2, 3)}";
        let e = refused(1, dict, 1);
        assert!(e.contains("has dtype '<c8', 'shape': (1, 1), ''"), "{e}");
        let dict = "{'descr': '<c8', 'fortran_order': False, 'shape': (2, 3), 'x': 'shape'}";
        assert!(refused(1, dict, 6).contains("key 'x': numpy writes only descr"));
    }

    #[test]
    fn malformed_headers_are_refused_in_one_line() {
        for (dict, says) in [
            (
                "",
                "expected the header dict's '{' at byte 52, found the end",
            ),
            ("'descr': '<c8'", "expected the header dict's '{'"),
            ("{'descr': '<c8', 'descr': '<c8'}", "key 'descr' twice"),
            (
                "{'descr': '<c8' 'shape': (2, 3)}",
                "expected ',' or '}' after a value",
            ),
            (
                "{descr: '<c8'}",
                "expected a key in quotes at byte 1, found 'd'",
            ),
            ("{'descr': '<c8}", "is not closed"),
            ("{'descr': '<\\x63\\x38'}", "has escapes"),
            ("{'fortran_order': false}", "is 'false', not True or False"),
            (
                "{'descr': '<c8', 'fortran_order': False, 'shape': (2, 3)} x",
                "text after the dict",
            ),
            (
                "{'descr': '<c8', 'shape': (2, 3)}",
                "has no 'fortran_order'",
            ),
            (
                "{'fortran_order': False, 'shape': (2, 3)}",
                "has no 'descr'",
            ),
            ("{'descr': '<c8', 'fortran_order': False}", "has no 'shape'"),
        ] {
            let e = refused(2, dict, 6);
            assert!(e.contains(says), "{dict}: {e}");
        }
        let e = decode(b"\x93NUMPY\x02\x00\x10\x00").unwrap_err();
        assert!(e.contains("truncated .npy header"), "{e}");
        let e = decode(b"\x93NUMPY\x04\x00\x10\x00").unwrap_err();
        assert!(e.contains("version 4, not 1, 2 or 3"), "{e}");
    }
}
