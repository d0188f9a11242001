//! # `slc.json`: an SLC's grid, its theory's inputs and how it is scored
//!
//! Format `sarmoco-slc-1`, written by `focus` (and by `run` as `slc_S.json`) and read by
//! `score`; a minimal one describes an image from another processor (README, "Scoring an
//! image from another processor").

use super::{Keys, ProductError, SLC_NPY, read_json_object, write_json_value};
use crate::focus::ImageGrid;
use crate::output::OutputError;
use crate::quality::QualityConfig;
use crate::quality::theory::{Gains, ResponseModel};
use crate::scene::QualityRules;
use serde_json::{Value, json};
use std::path::Path;

/// What `slc.json` says about an SLC: its grid, what its theory is computed from, how targets
/// are measured, and (when sarmoco wrote it) where it came from.
#[derive(Debug, Clone)]
pub struct SlcMeta {
    pub grid: ImageGrid,
    pub response: ResponseModel,
    pub quality: QualityConfig,
    pub strategy: String,
    /// The report's `scene` section (sarmoco's own SLCs), passed through by `score`.
    pub scene: Option<Value>,
    /// Needed only to score the navigation error (`score --truth`).
    pub altitude_m: Option<f64>,
    pub reference_range_m: Option<f64>,
    /// The estimated track the image was focused along, next to the SLC.
    pub track_file: Option<String>,
    pub slc_file: String,
    /// Digests of the files beside it (`slc.npy`, `track.csv`), by file name
    /// ([`crate::output::digest`]); `focus` writes them, `score` checks those given.
    pub digests: std::collections::BTreeMap<String, String>,
}

/// The defaults a minimal `slc.json` gets: the scene defaults of `processing`.
pub const DEFAULT_CHIP_SIZE: usize = 64;
pub const DEFAULT_UPSAMPLE: usize = 16;
pub const DEFAULT_SEARCH_AZIMUTH_M: f64 = 100.0;
pub const DEFAULT_SEARCH_RANGE_M: f64 = 30.0;

impl SlcMeta {
    /// What a scene's strategy image says about itself.
    pub fn of_scene(
        scene: &crate::scene::Scene,
        strategy: &str,
        grid: ImageGrid,
        slc_file: &str,
        track_file: Option<&str>,
    ) -> Self {
        Self {
            grid,
            response: ResponseModel::of(scene),
            quality: crate::pipeline::quality_config(scene),
            strategy: strategy.to_string(),
            scene: serde_json::to_value(crate::output::report::scene_summary(scene)).ok(),
            altitude_m: Some(scene.platform.altitude_m),
            reference_range_m: Some(scene.swath.reference_range_m()),
            track_file: track_file.map(str::to_string),
            slc_file: slc_file.to_string(),
            digests: Default::default(),
        }
    }
}

/// Writes `slc.json` (format `sarmoco-slc-1`; `run` writes it as `slc_S.json`).
pub fn write_slc_json(path: &Path, meta: &SlcMeta) -> Result<(), OutputError> {
    write_json_value(path, &slc_json(meta))
}

/// `slc.json`'s document.
pub fn slc_json(meta: &SlcMeta) -> Value {
    let g = &meta.grid;
    let r = &meta.response;
    let q = &meta.quality;
    let mut doc = json!({
        "format": "sarmoco-slc-1",
        "file": meta.slc_file,
        "strategy": meta.strategy,
        "dtype": "complex64",
        "shape": [g.n_az, g.n_rg],
        "rows": "azimuth: row k is at along-track x_m = azimuth_origin_m + k * azimuth_spacing_m (zero-Doppler time t = x / speed_mps)",
        "columns": "slant range: column j is at range_origin_m + j * range_spacing_m",
        "n_az": g.n_az,
        "n_rg": g.n_rg,
        "azimuth_origin_m": g.azimuth_origin_m,
        "azimuth_spacing_m": g.azimuth_spacing_m,
        "range_origin_m": g.range_origin_m,
        "range_spacing_m": g.range_spacing_m,
        "sample_00": { "x_m": g.azimuth_origin_m, "slant_range_m": g.range_origin_m },
        "speed_mps": r.speed_mps,
        "bandwidth_hz": r.bandwidth_hz,
        "azimuth_band_hz": r.azimuth_band_hz,
        "antenna_length_m": r.antenna_length_m,
        "range_window": r.range_window.to_string(),
        "azimuth_window": r.azimuth_window.to_string(),
        "chip_size": q.chip_size,
        "upsample": q.upsample,
        "search_azimuth_m": q.search_azimuth_m,
        "search_range_m": q.search_range_m,
        "irw_tolerance": q.rules.irw_tolerance,
        "mainlobe_tolerance": q.rules.mainlobe_tolerance,
        "pslr_below_theory_db": q.rules.pslr_below_theory_db,
    });
    let m = doc.as_object_mut().expect("an object");
    if let Some(s) = &meta.scene {
        if let Some(name) = s.get("name") {
            m.insert("scene".into(), name.clone());
        }
        m.insert("scene_summary".into(), s.clone());
    }
    if let Some(g) = &r.gains {
        m.insert("gains".into(), json!(g));
    }
    if let Some(h) = meta.altitude_m {
        m.insert("altitude_m".into(), json!(h));
    }
    if let Some(rr) = meta.reference_range_m {
        m.insert("reference_range_m".into(), json!(rr));
    }
    if let Some(t) = &meta.track_file {
        m.insert("track_file".into(), json!(t));
    }
    if !meta.digests.is_empty() {
        m.insert("digests".into(), json!(meta.digests));
    }
    doc
}

/// Reads `slc.json`. Required: `n_az`, `n_rg`, `azimuth_origin_m`, `azimuth_spacing_m`,
/// `range_origin_m`, `range_spacing_m`, `speed_mps`, `bandwidth_hz`, `azimuth_band_hz`;
/// everything else has a default (README, "The minimal slc.json").
pub fn read_slc_json(path: &Path) -> Result<SlcMeta, ProductError> {
    let doc = read_json_object(path)?;
    let k = Keys::new(path, &doc);
    let grid = ImageGrid {
        n_az: k.usize("n_az", "rows of the image, azimuth")?,
        n_rg: k.usize("n_rg", "columns of the image, slant range")?,
        azimuth_origin_m: k.f64("azimuth_origin_m", "along-track x of row 0, m")?,
        azimuth_spacing_m: k.positive("azimuth_spacing_m", "along-track row spacing, m")?,
        range_origin_m: k.positive("range_origin_m", "slant range of column 0, m")?,
        range_spacing_m: k.positive("range_spacing_m", "slant-range column spacing, m")?,
    };
    if grid.n_az == 0 || grid.n_rg == 0 {
        return Err(ProductError::new(
            path,
            "n_az, n_rg: an empty image: give the image's shape",
        ));
    }
    if let Some(Value::Array(shape)) = doc.get("shape") {
        let s: Vec<Option<u64>> = shape.iter().map(Value::as_u64).collect();
        if s != [Some(grid.n_az as u64), Some(grid.n_rg as u64)] {
            return Err(ProductError::new(
                path,
                format!(
                    "shape {} disagrees with n_az = {}, n_rg = {}: make them agree",
                    Value::Array(shape.clone()),
                    grid.n_az,
                    grid.n_rg
                ),
            ));
        }
    }
    if let Some(d) = k.opt_str("dtype")?
        && d != "complex64"
    {
        return Err(ProductError::new(
            path,
            format!("dtype: {d:?}: sarmoco reads complex64 images only"),
        ));
    }
    let response = ResponseModel {
        bandwidth_hz: k.positive("bandwidth_hz", "range bandwidth of the image, Hz")?,
        azimuth_band_hz: k.positive("azimuth_band_hz", "processed Doppler band, Hz")?,
        speed_mps: k.positive("speed_mps", "platform speed: Doppler Hz to along-track m")?,
        antenna_length_m: match k.opt_f64("antenna_length_m")? {
            Some(la) if la > 0.0 => Some(la),
            Some(la) => {
                return Err(k.err(
                    "antenna_length_m",
                    format!("{la} must be positive, or null for no antenna pattern"),
                ));
            }
            None => None,
        },
        range_window: k.window("range_window")?,
        azimuth_window: k.window("azimuth_window")?,
        gains: read_gains(&k)?,
    };
    let quality = QualityConfig {
        chip_size: k.opt_usize("chip_size")?.unwrap_or(DEFAULT_CHIP_SIZE),
        upsample: k.opt_usize("upsample")?.unwrap_or(DEFAULT_UPSAMPLE),
        search_azimuth_m: k
            .opt_f64("search_azimuth_m")?
            .unwrap_or(DEFAULT_SEARCH_AZIMUTH_M),
        search_range_m: k
            .opt_f64("search_range_m")?
            .unwrap_or(DEFAULT_SEARCH_RANGE_M),
        rules: QualityRules {
            irw_tolerance: k
                .opt_f64("irw_tolerance")?
                .unwrap_or(QualityRules::default().irw_tolerance),
            mainlobe_tolerance: k
                .opt_f64("mainlobe_tolerance")?
                .unwrap_or(QualityRules::default().mainlobe_tolerance),
            pslr_below_theory_db: k
                .opt_f64("pslr_below_theory_db")?
                .unwrap_or(QualityRules::default().pslr_below_theory_db),
        },
        keep_chip: true,
        deskew: None,
    };
    let rules = &quality.rules;
    if !(rules.irw_tolerance > 0.0 && rules.mainlobe_tolerance > 0.0) {
        return Err(k.err(
            "irw_tolerance/mainlobe_tolerance",
            "must be positive fractions, e.g. 0.10",
        ));
    }
    if rules.pslr_below_theory_db.is_nan() || rules.pslr_below_theory_db < 0.0 {
        return Err(k.err(
            "pslr_below_theory_db",
            "must be a non-negative number of dB",
        ));
    }
    if !(16..=256).contains(&quality.chip_size) {
        return Err(k.err("chip_size", "must be between 16 and 256 samples"));
    }
    if !(1..=64).contains(&quality.upsample) {
        return Err(k.err("upsample", "must be between 1 and 64"));
    }
    if !(quality.search_azimuth_m > 0.0 && quality.search_range_m > 0.0) {
        return Err(k.err("search_azimuth_m/search_range_m", "must be positive, m"));
    }
    Ok(SlcMeta {
        grid,
        response,
        quality,
        strategy: k.opt_str("strategy")?.unwrap_or("image").to_string(),
        scene: doc.get("scene_summary").cloned(),
        altitude_m: k.opt_f64("altitude_m")?,
        reference_range_m: k.opt_f64("reference_range_m")?,
        track_file: k.opt_str("track_file")?.map(str::to_string),
        slc_file: k.opt_str("file")?.unwrap_or(SLC_NPY).to_string(),
        digests: read_digests(path, &doc)?,
    })
}

/// The optional `gains` object of `slc.json` ([`Gains`]): sarmoco writes it for its own
/// images, so that `score` gives their peak loss and noise floor as `run` does.
fn read_gains(k: &Keys<'_>) -> Result<Option<Gains>, ProductError> {
    let Some(v) = k.map.get("gains") else {
        return Ok(None);
    };
    let Value::Object(m) = v else {
        return Err(k.err("gains", "must be an object (sarmoco writes it), or absent"));
    };
    let g = Keys {
        path: k.path,
        map: m,
        prefix: format!("{}gains.", k.prefix),
    };
    Ok(Some(Gains {
        range_peak: g.positive("range_peak", "compressed peak of a unit chirp")?,
        range_noise_power: g.positive("range_noise_power", "range noise power gain")?,
        azimuth_band_integral_hz: g
            .positive("azimuth_band_integral_hz", "azimuth weighting integral, Hz")?,
        azimuth_noise_power: g.positive("azimuth_noise_power", "azimuth noise power gain")?,
        wavelength_m: g.positive("wavelength_m", "carrier wavelength, m")?,
        speed_mps: g.positive("speed_mps", "platform speed, m/s")?,
        raw_noise_power: g.opt_f64("raw_noise_power")?,
    }))
}

/// The optional `digests` object of a stage JSON: file name → digest string.
pub fn read_digests(
    path: &Path,
    doc: &serde_json::Map<String, Value>,
) -> Result<std::collections::BTreeMap<String, String>, ProductError> {
    let mut out = std::collections::BTreeMap::new();
    match doc.get("digests") {
        None | Some(Value::Null) => {}
        Some(Value::Object(m)) => {
            for (name, v) in m {
                let Some(d) = v.as_str() else {
                    return Err(ProductError::new(
                        path,
                        format!("digests.{name}: {v} is not a string"),
                    ));
                };
                out.insert(name.clone(), d.to_string());
            }
        }
        Some(v) => {
            return Err(ProductError::new(
                path,
                format!("digests: {v} is not an object of file name → digest"),
            ));
        }
    }
    Ok(out)
}
