//! # Reading reflectivity maps
//!
//! `reflectivity` is one of:
//! - `builtin:NAME` ([`super::builtin`]);
//! - a path ending in `.png`: an 8- or 16-bit greyscale PNG (`L8` or `L16`, no alpha), read
//!   with the `image` crate; value `v / 255` or `v / 65535`;
//! - a path ending in `.npy`: a C-ordered 2-D float32 (`<f4`) array, header read by
//!   `numerics::npy_header` (the SLC reader's parser); values as stored, finite.
//!
//! Rows run along track, columns across track. Every error names the file.

use super::ReflectivityMap;
use super::builtin;
use crate::numerics::npy_header::{Shape, split};

/// Reads the map `src` names. The error (without the key, which the caller adds) names the
/// file and the fix.
pub fn load(src: &str) -> Result<ReflectivityMap, String> {
    if let Some(name) = src.strip_prefix("builtin:") {
        return match name {
            "fields" => Ok(ReflectivityMap {
                rows: builtin::FIELDS_ROWS,
                cols: builtin::FIELDS_COLS,
                values: builtin::fields(),
            }),
            other => {
                let names: Vec<&str> = builtin::BUILTIN_MAPS.iter().map(|(n, _)| *n).collect();
                let hint = crate::scene::closest_key(other, &names)
                    .map(|c| format!("did you mean builtin:{c}? "))
                    .unwrap_or_default();
                Err(format!(
                    "'{src}' is not a built-in map: {hint}the built-in maps are {}",
                    names
                        .iter()
                        .map(|n| format!("builtin:{n}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            }
        };
    }
    let lower = src.to_ascii_lowercase();
    let map = if lower.ends_with(".png") {
        read_png(src)?
    } else if lower.ends_with(".npy") {
        read_npy(src)?
    } else {
        return Err(format!(
            "'{src}' is neither builtin:NAME nor a .png or .npy file: give a greyscale PNG, a \
             float32 .npy or builtin:fields"
        ));
    };
    if map.rows == 0 || map.cols == 0 {
        return Err(format!(
            "map {src} is empty ({} × {}): give a map with pixels",
            map.rows, map.cols
        ));
    }
    Ok(map)
}

/// Reads and decodes the PNG `src`; the errors name it as `noun` and end with `fix`.
pub(crate) fn decode_png(
    src: &str,
    noun: &str,
    fix: &str,
) -> Result<::image::DynamicImage, String> {
    let bytes = std::fs::read(src).map_err(|e| format!("cannot read {noun} {src} ({e})"))?;
    ::image::load_from_memory_with_format(&bytes, ::image::ImageFormat::Png)
        .map_err(|e| format!("{noun} {src} is not a readable PNG ({e}): {fix}"))
}

fn read_png(src: &str) -> Result<ReflectivityMap, String> {
    let img = decode_png(src, "map", "write an 8- or 16-bit greyscale PNG")?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let values: Vec<f32> = match img {
        ::image::DynamicImage::ImageLuma8(g) => {
            g.into_raw().into_iter().map(|v| v as f32 / 255.0).collect()
        }
        ::image::DynamicImage::ImageLuma16(g) => g
            .into_raw()
            .into_iter()
            .map(|v| v as f32 / 65535.0)
            .collect(),
        other => {
            return Err(format!(
                "map {src} is a {:?} PNG, not 8- or 16-bit greyscale: convert it (e.g. \
                 `convert in.png -colorspace Gray -depth 16 out.png`)",
                other.color()
            ));
        }
    };
    Ok(ReflectivityMap {
        rows: h,
        cols: w,
        values,
    })
}

pub(crate) fn read_npy(src: &str) -> Result<ReflectivityMap, String> {
    let fix = "write it with numpy.save(path, a.astype(numpy.float32))";
    let bytes = std::fs::read(src).map_err(|e| format!("cannot read map {src} ({e})"))?;
    let (header, end) = split(&bytes, fix).map_err(|m| format!("map {src} {m}"))?;
    if header.descr.as_deref() != Some("<f4") {
        return Err(format!(
            "map {src} has dtype {:?}, not float32 ('<f4'): {fix}",
            header.descr.unwrap_or_default()
        ));
    }
    if header.fortran_order != Some(false) {
        return Err(format!(
            "map {src} is not C-ordered: {fix} after numpy.ascontiguousarray"
        ));
    }
    let Some(Shape { dims, text }) = header.shape else {
        return Err(format!("map {src} has no shape in its header: {fix}"));
    };
    if dims.len() != 2 {
        return Err(format!(
            "map {src} has shape {text}; a map is 2-D (rows along track, columns across)"
        ));
    }
    let count = dims[0].saturating_mul(dims[1]);
    let data = &bytes[end..];
    if Some(data.len()) != count.checked_mul(4) {
        return Err(format!(
            "map {src} holds {} bytes of data, but shape {text} of float32 needs {}: write it again",
            data.len(),
            count.saturating_mul(4)
        ));
    }
    let values: Vec<f32> = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!(
            "map {src} holds {} at row {}, column {}: every value must be finite",
            values[i],
            i / dims[1],
            i % dims[1]
        ));
    }
    Ok(ReflectivityMap {
        rows: dims[0],
        cols: dims[1],
        values,
    })
}
