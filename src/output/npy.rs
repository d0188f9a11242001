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

/// Reads a C-ordered complex64 array, strictly: format version 1.0, 2.0 or 3.0, `descr`
/// `'<c8'`, `fortran_order` False, and exactly `product(shape)` values after the header.
/// The error says what the file holds instead and how to write it (without the path: the
/// caller names the file).
pub fn read_complex64(path: &Path) -> Result<(Vec<usize>, Vec<Complex32>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read it ({e})"))?;
    let fix = "write it with numpy.save(path, a.astype(numpy.complex64))";
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(format!(
            "is not a NumPy .npy file (no \\x93NUMPY magic): {fix}"
        ));
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(format!("has .npy format version {v}, not 1, 2 or 3: {fix}")),
    };
    let end = start
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| format!("has a truncated .npy header: {fix}"))?;
    let header = std::str::from_utf8(&bytes[start..end])
        .map_err(|_| format!("has a .npy header that is not text: {fix}"))?;
    let descr = dict_value(header, "descr")
        .ok_or_else(|| format!("has no 'descr' in its .npy header: {fix}"))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != "<c8" {
        let what = match descr {
            "<c16" => " (complex128)",
            "<f4" => " (float32, real)",
            "<f8" => " (float64, real)",
            ">c8" => " (big-endian complex64)",
            _ => "",
        };
        return Err(format!(
            "has dtype '{descr}'{what}, not complex64 ('<c8'): {fix}"
        ));
    }
    if dict_value(header, "fortran_order").is_some_and(|v| v != "False") {
        return Err(format!(
            "is Fortran-ordered; sarmoco reads C (row-major) order: {fix} after numpy.ascontiguousarray"
        ));
    }
    let shape_text = dict_value(header, "shape")
        .ok_or_else(|| format!("has no 'shape' in its .npy header: {fix}"))?;
    let shape: Vec<usize> = shape_text
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("has an unreadable shape {shape_text} in its .npy header: {fix}"))?;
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

/// The text of `key`'s value in a .npy header dict: up to the next top-level comma.
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let at = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = header[at + key.len() + 2..]
        .trim_start()
        .strip_prefix(':')?
        .trim_start();
    let mut depth = 0usize;
    for (i, c) in rest.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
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
}
