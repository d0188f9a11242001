//! NumPy `.npy` (format version 1.0) for complex64 arrays, written by hand: the format is a
//! 10-byte preamble, a Python-dict header padded to a multiple of 64 bytes, and the raw
//! little-endian data (numpy's `NEP 1`). That is less code than any crate's adapter, and it
//! needs no array type.

use super::{OutputError, write_atomic_with};
use num_complex::Complex32;
use std::io::Write;
use std::path::Path;

/// The `.npy` header for a C-ordered complex64 array of `shape`.
pub fn header(shape: &[usize]) -> Vec<u8> {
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
    let mut dict = format!("{{'descr': '<c8', 'fortran_order': False, 'shape': {dims}, }}");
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
        w.write_all(&header(shape))?;
        let mut buf = Vec::with_capacity(8 * 4096);
        for chunk in data.chunks(4096) {
            buf.clear();
            for z in chunk {
                buf.extend_from_slice(&z.re.to_le_bytes());
                buf.extend_from_slice(&z.im.to_le_bytes());
            }
            w.write_all(&buf)?;
        }
        Ok(())
    })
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
}
