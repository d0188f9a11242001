//! # Reading and checking `[topography]` and DEM files
//!
//! A height source is `"builtin:hill"`, a float32 `.npy` (heights in metres, finite) or a
//! 16-bit greyscale PNG (`L16`: `z = offset + scale · v / 65535`, the scale and offset keys
//! given). An 8-bit PNG is refused: 256 levels over a few hundred metres are metre steps.
//! Every error names the key the user set and the fix (exit 2).

use super::{HeightField, HeightGrid};
use crate::scene::{Scene, SceneError};
use serde::Deserialize;
use std::path::Path;

/// `[topography]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTopography {
    pub height: String,
    pub origin_m: Option<[f64; 2]>,
    pub pixel_m: Option<[f64; 2]>,
    pub height_scale_m: Option<f64>,
    pub height_offset_m: Option<f64>,
    pub hill_height_m: Option<f64>,
    pub hill_width_m: Option<f64>,
    pub hill_centre_m: Option<[f64; 2]>,
}

/// The keys of one height source, under a prefix (`topography.` or `processing.dem_`).
pub(super) struct SourceKeys<'a> {
    /// The key naming the source (`topography.height`, `processing.dem`).
    pub source_key: &'a str,
    /// Prefix of the grid keys: `topography.` or `processing.dem_`.
    pub prefix: &'a str,
    pub origin_m: Option<[f64; 2]>,
    pub pixel_m: Option<[f64; 2]>,
    pub height_scale_m: Option<f64>,
    pub height_offset_m: Option<f64>,
}

fn bad(key: String, message: String) -> SceneError {
    SceneError::new(key, message)
}

/// Reads the grid file `src` of a height source (`.npy` or 16-bit PNG) and checks its keys.
pub(super) fn load_grid(src: &str, keys: &SourceKeys) -> Result<HeightGrid, SceneError> {
    let p = keys.prefix;
    let in_file = format!(" (heights {src})");
    let lower = src.to_ascii_lowercase();
    if !(lower.ends_with(".npy") || lower.ends_with(".png")) {
        return Err(bad(
            keys.source_key.to_string(),
            format!(
                "'{src}' is neither builtin:hill nor a .npy or .png file: give a float32 .npy \
                 of heights in metres, a 16-bit greyscale PNG or builtin:hill"
            ),
        ));
    }
    let origin_m = keys.origin_m.ok_or_else(|| {
        bad(
            format!("{p}origin_m"),
            format!("is missing{in_file}: give the grid's [x, y] corner in metres"),
        )
    })?;
    let pixel_m = keys.pixel_m.ok_or_else(|| {
        bad(
            format!("{p}pixel_m"),
            format!("is missing{in_file}: give the pixel size [dx, dy] in metres"),
        )
    })?;
    for (name, v) in [("origin_m", origin_m), ("pixel_m", pixel_m)] {
        if let Some(b) = v.iter().find(|x| !x.is_finite()) {
            return Err(bad(
                format!("{p}{name}"),
                format!("holds {b}{in_file}: give finite numbers"),
            ));
        }
    }
    if pixel_m.iter().any(|&d| d <= 0.0) {
        return Err(bad(
            format!("{p}pixel_m"),
            format!("is {pixel_m:?}{in_file}: both pixel sizes must be greater than zero"),
        ));
    }
    let (rows, cols, heights_m) = if lower.ends_with(".npy") {
        for name in ["height_scale_m", "height_offset_m"] {
            let set = if name == "height_scale_m" {
                keys.height_scale_m.is_some()
            } else {
                keys.height_offset_m.is_some()
            };
            if set {
                return Err(bad(
                    format!("{p}{name}"),
                    format!(
                        "applies to a 16-bit PNG only{in_file}: a .npy holds heights in \
                         metres; remove the key"
                    ),
                ));
            }
        }
        let m = crate::scene::surface::map::read_npy(src)
            .map_err(|m| bad(keys.source_key.to_string(), m))?;
        let h: Vec<f64> = m.values.iter().map(|&v| v as f64).collect();
        (m.rows, m.cols, h)
    } else {
        // A .png (the extension was checked above).
        let scale = keys.height_scale_m.ok_or_else(|| {
            bad(
                format!("{p}height_scale_m"),
                format!(
                    "is missing{in_file}: a PNG's heights are height_offset_m + \
                     height_scale_m · v / 65535; give the scale in metres"
                ),
            )
        })?;
        let offset = keys.height_offset_m.unwrap_or(0.0);
        for (name, v) in [("height_scale_m", scale), ("height_offset_m", offset)] {
            if !v.is_finite() || v.abs() > 1e5 {
                return Err(bad(
                    format!("{p}{name}"),
                    format!("is {v}{in_file}: give a finite height within ±100 km"),
                ));
            }
        }
        let (rows, cols, v) = read_png16(src).map_err(|m| bad(keys.source_key.to_string(), m))?;
        let h: Vec<f64> = v
            .into_iter()
            .map(|v| offset + scale * v as f64 / 65535.0)
            .collect();
        (rows, cols, h)
    };
    if rows == 0 || cols == 0 {
        return Err(bad(
            keys.source_key.to_string(),
            format!("heights {src} are empty ({rows} × {cols}): give a grid with pixels"),
        ));
    }
    if let Some(i) = heights_m
        .iter()
        .position(|h: &f64| !h.is_finite() || h.abs() > 1e5)
    {
        return Err(bad(
            keys.source_key.to_string(),
            format!(
                "heights {src} hold {} m at row {}, column {}: every height must be finite and \
                 within ±100 km",
                heights_m[i],
                i / cols,
                i % cols
            ),
        ));
    }
    Ok(HeightGrid {
        rows,
        cols,
        heights_m,
        origin_m,
        pixel_m,
    })
}

/// A 16-bit greyscale PNG: `(rows, cols, values)`.
fn read_png16(src: &str) -> Result<(usize, usize, Vec<u16>), String> {
    let img = crate::scene::surface::map::decode_png(
        src,
        "heights file",
        "write a 16-bit greyscale PNG",
    )?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    match img {
        ::image::DynamicImage::ImageLuma16(g) => Ok((h, w, g.into_raw())),
        other => Err(format!(
            "heights {src} are a {:?} PNG, not 16-bit greyscale (L16): convert it (e.g. \
             `convert in.png -colorspace Gray -depth 16 out.png`), or give a float32 .npy",
            other.color()
        )),
    }
}

/// The built-in hill's keys are refused on a file source, and the grid keys on the hill.
fn check_unused(raw: &RawTopography) -> Result<(), SceneError> {
    let hill = raw.height.starts_with("builtin:");
    let set = |name: &str| match name {
        "origin_m" => raw.origin_m.is_some(),
        "pixel_m" => raw.pixel_m.is_some(),
        "height_scale_m" => raw.height_scale_m.is_some(),
        "height_offset_m" => raw.height_offset_m.is_some(),
        "hill_height_m" => raw.hill_height_m.is_some(),
        "hill_width_m" => raw.hill_width_m.is_some(),
        _ => raw.hill_centre_m.is_some(),
    };
    let (unused, why) = if hill {
        (
            &["origin_m", "pixel_m", "height_scale_m", "height_offset_m"][..],
            "builtin:hill is analytic, it has no grid",
        )
    } else {
        (
            &["hill_height_m", "hill_width_m", "hill_centre_m"][..],
            "it applies to height = \"builtin:hill\" only",
        )
    };
    match unused.iter().find(|n| set(n)) {
        Some(n) => Err(bad(
            format!("topography.{n}"),
            format!("is set, but {why}: remove it"),
        )),
        None => Ok(()),
    }
}

/// The built-in hill of `[topography]` (module doc of the parent for its defaults).
fn hill(raw: &RawTopography, scene: &Scene) -> Result<HeightField, SceneError> {
    let name = raw.height.trim_start_matches("builtin:");
    if name != "hill" {
        return Err(bad(
            "topography.height".into(),
            format!(
                "'{}' is not a built-in terrain: use builtin:hill",
                raw.height
            ),
        ));
    }
    let height_m = raw.hill_height_m.unwrap_or(300.0);
    if !height_m.is_finite() || height_m.abs() > 1e4 {
        return Err(bad(
            "topography.hill_height_m".into(),
            format!("is {height_m}: give a finite height within ±10 km (300 is usual)"),
        ));
    }
    let width_m = raw.hill_width_m.unwrap_or(500.0);
    if !(width_m.is_finite() && width_m > 0.0 && width_m <= 1e6) {
        return Err(bad(
            "topography.hill_width_m".into(),
            format!(
                "is {width_m}: give the Gaussian's standard width in metres, > 0 (500 is usual)"
            ),
        ));
    }
    let h = scene.platform.altitude_m;
    let r = scene.swath.reference_range_m();
    let track_m = scene.platform.speed_mps * scene.platform.duration_s;
    let centre_m = raw
        .hill_centre_m
        .unwrap_or([0.5 * track_m, (r * r - h * h).max(0.0).sqrt()]);
    if let Some(b) = centre_m.iter().find(|v| !v.is_finite()) {
        return Err(bad(
            "topography.hill_centre_m".into(),
            format!("holds {b}: give finite [x, y] metres"),
        ));
    }
    Ok(HeightField::Hill {
        centre_m,
        height_m,
        width_m,
    })
}

/// Validates `[topography]` against a scene whose radar and platform are valid: the terrain
/// must stay below the platform.
pub fn validate_topography(
    raw: Option<&RawTopography>,
    scene: &Scene,
) -> Result<HeightField, SceneError> {
    let Some(raw) = raw else {
        return Ok(HeightField::Flat);
    };
    check_unused(raw)?;
    let field = if raw.height.starts_with("builtin:") {
        hill(raw, scene)?
    } else {
        HeightField::Grid(load_grid(
            &raw.height,
            &SourceKeys {
                source_key: "topography.height",
                prefix: "topography.",
                origin_m: raw.origin_m,
                pixel_m: raw.pixel_m,
                height_scale_m: raw.height_scale_m,
                height_offset_m: raw.height_offset_m,
            },
        )?)
    };
    check_below_platform(&field, scene, "topography.height")?;
    Ok(field)
}

/// Terrain within half the altitude of the platform: above that the geometry (and the
/// swath's near range) stop making sense for a side-looking radar.
pub(super) fn check_below_platform(
    field: &HeightField,
    scene: &Scene,
    key: &str,
) -> Result<(), SceneError> {
    let top = field.max_height_m();
    let limit = 0.5 * scene.platform.altitude_m;
    if top > limit {
        return Err(bad(
            key.into(),
            format!(
                "reaches {top:.1} m, above half the platform altitude ({limit:.1} m): lower \
                 the terrain or raise platform.altitude_m"
            ),
        ));
    }
    Ok(())
}

/// Makes `topography.height` and `processing.dem` file paths absolute against `base`, the
/// scene file's folder (as `surface::resolve_paths` does for maps).
pub fn resolve_paths(tree: &mut toml::Table, base: &Path) {
    let fix = |v: Option<&mut toml::Value>| {
        let Some(toml::Value::String(s)) = v else {
            return;
        };
        let keep = s.starts_with("builtin:")
            || matches!(s.as_str(), "flat" | "scene")
            || Path::new(s.as_str()).is_absolute();
        if !keep {
            *s = base.join(s.as_str()).to_string_lossy().to_string();
        }
    };
    if let Some(toml::Value::Table(t)) = tree.get_mut("topography") {
        fix(t.get_mut("height"));
    }
    if let Some(toml::Value::Table(t)) = tree.get_mut("processing") {
        fix(t.get_mut("dem"));
    }
}
