//! # Scene: files, overrides and validation
//!
//! A scene is a TOML file (MODEL.md §10 gives the default X-band values). It is read in three
//! steps, and only the last one produces a [`Scene`]:
//! 1. the text is parsed into a TOML tree, and `--set KEY=VALUE` overrides are applied to the
//!    tree by dotted path (`radar.prf_hz`, `targets.0.amplitude`);
//! 2. the tree is deserialised into [`raw::RawScene`] with `deny_unknown_fields`, so a misspelt
//!    key is an error that names it;
//! 3. [`validate`] checks every value once, fills the defaults and derives the data grid.
//!
//! Every error names the key and says how to fix it. Nothing after validation re-checks input.

pub mod raw;
mod types;
pub mod validate;

pub use types::*;
pub use validate::validate;

use crate::trajectory::MotionModel;
use std::path::Path;

/// The built-in scenes, embedded in the binary so that `sarmoco run NAME` needs no files.
pub const BUILTIN_SCENES: &[(&str, &str, &str)] = &[
    (
        "ideal",
        "straight track, three point targets across the swath; the focusing reference",
        include_str!("../../scenes/ideal.toml"),
    ),
    (
        "paper",
        "the seed paper: 30 s, metre-scale cross-track motion, IMU / GEOSTAR / altimeter",
        include_str!("../../scenes/paper.toml"),
    ),
    (
        "bench",
        "4096 pulses x 4096 range samples, for timing by hand",
        include_str!("../../scenes/bench.toml"),
    ),
];

/// The scene `sarmoco run` runs when none is named.
pub const DEFAULT_SCENE: &str = "paper";

/// A scene input error: the key it concerns and what to do about it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct SceneError {
    pub key: String,
    pub message: String,
}

impl SceneError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// The validated scene. Everything downstream takes it as correct.
#[derive(Debug, Clone)]
pub struct Scene {
    pub name: String,
    pub seed: u64,
    pub radar: Radar,
    pub platform: Platform,
    pub swath: Swath,
    pub processing: Processing,
    pub noise: Noise,
    pub motion: MotionModel,
    pub nav: Option<NavSensors>,
    pub fusion_degree: usize,
    pub strategies: Vec<String>,
    pub targets: Vec<Target>,
}

/// The navigation sensors of a scene with motion (MODEL.md §4).
#[derive(Debug, Clone)]
pub struct NavSensors {
    pub imu: crate::sensors::ImuConfig,
    pub geostar: crate::sensors::GeostarConfig,
    pub altimeter: crate::sensors::AltimeterConfig,
}

/// The recorded raw-data grid (MODEL.md §2): pulse `k` at `t_k = k / prf_hz`; fast-time sample
/// `j` at `fast_time_start_s + j / sample_rate_hz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataGrid {
    pub n_az: usize,
    pub n_rg: usize,
    pub prf_hz: f64,
    pub sample_rate_hz: f64,
    pub fast_time_start_s: f64,
}

impl DataGrid {
    pub fn range_spacing_m(&self) -> f64 {
        C_MPS / (2.0 * self.sample_rate_hz)
    }
    /// Slant range of column `j`: `r_j = c (τ0 + j / fs) / 2` (MODEL.md §2).
    pub fn slant_range_m(&self, j: f64) -> f64 {
        0.5 * C_MPS * (self.fast_time_start_s + j / self.sample_rate_hz)
    }
    pub fn pulse_time_s(&self, k: usize) -> f64 {
        k as f64 / self.prf_hz
    }
}

impl Scene {
    /// The raw grid: the fast-time window spans every echo from `near_range_m` to
    /// `far_range_m` in full (half a pulse either side), rounded up to a 5-smooth length so
    /// that the range FFTs stay fast.
    pub fn data_grid(&self) -> DataGrid {
        let fs = self.radar.sample_rate_hz;
        let tp = self.radar.pulse_len_s;
        let tau0 = 2.0 * self.swath.near_range_m / C_MPS - 0.5 * tp;
        let tau1 = 2.0 * self.swath.far_range_m / C_MPS + 0.5 * tp;
        let needed = ((tau1 - tau0) * fs).ceil() as usize + 1;
        DataGrid {
            n_az: self.n_pulses(),
            n_rg: next_smooth(needed),
            prf_hz: self.radar.prf_hz,
            sample_rate_hz: fs,
            fast_time_start_s: tau0,
        }
    }

    /// Pulses in the flight: `t_k = k / PRF` for `t_k < duration_s`.
    pub fn n_pulses(&self) -> usize {
        ((self.platform.duration_s * self.radar.prf_hz) - 1e-9)
            .ceil()
            .max(1.0) as usize
    }

    /// Processed azimuth (Doppler) band: the two-way main lobe to its first nulls,
    /// `|f_η| ≤ 2 v / La` (MODEL.md §3), so `B_a = 4 v / La`.
    pub fn azimuth_band_hz(&self) -> f64 {
        4.0 * self.platform.speed_mps / self.radar.antenna_length_m
    }

    /// Closest-approach slant range of a target (MODEL.md §2).
    pub fn closest_range_m(&self, t: &Target) -> f64 {
        let [_, y, z] = t.position_m;
        (y * y + (self.platform.altitude_m - z).powi(2)).sqrt()
    }

    /// Half the along-track span over which the main lobe (`|u| ≤ 1`) sees a target at slant
    /// range `r_m`: `r tan(asin(λ / La))`.
    pub fn half_aperture_m(&self, r_m: f64) -> f64 {
        let s = (self.radar.wavelength_m() / self.radar.antenna_length_m).min(0.999);
        r_m * s / (1.0 - s * s).sqrt()
    }
}

/// Smallest `n' ≥ n` whose only prime factors are 2, 3 and 5.
pub fn next_smooth(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Finds a scene's text: a built-in name, or else a file path.
pub fn scene_text(name_or_path: &str) -> Result<(String, String), SceneError> {
    if let Some((name, _, text)) = BUILTIN_SCENES.iter().find(|(n, _, _)| *n == name_or_path) {
        return Ok((name.to_string(), text.to_string()));
    }
    let path = Path::new(name_or_path);
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((name_or_path.to_string(), text)),
        Err(e) => {
            let names: Vec<&str> = BUILTIN_SCENES.iter().map(|(n, _, _)| *n).collect();
            Err(SceneError::new(
                "SCENE",
                format!(
                    "'{name_or_path}' is neither a built-in scene ({}) nor a readable file ({e})",
                    names.join(", ")
                ),
            ))
        }
    }
}

/// Parses, overrides and validates a scene given by built-in name or path.
pub fn load(name_or_path: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    let (_, text) = scene_text(name_or_path)?;
    from_str(&text, overrides)
}

/// Parses, overrides and validates scene text.
pub fn from_str(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    let mut tree: toml::Table = toml::from_str(text).map_err(|e| {
        SceneError::new(
            "scene file",
            format!("is not valid TOML: {}", e.message().trim()),
        )
    })?;
    for o in overrides {
        apply_override(&mut tree, o)?;
    }
    let raw = to_raw(tree, overrides)?;
    validate(raw)
}

fn to_raw(tree: toml::Table, overrides: &[String]) -> Result<raw::RawScene, SceneError> {
    let value = toml::Value::Table(tree);
    serde_path_to_error::deserialize::<_, raw::RawScene>(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        let inner = inner.trim();
        let key = if path == "." {
            "scene".to_string()
        } else {
            path
        };
        let from_set = overrides
            .iter()
            .any(|o| o.split('=').next().map(str::trim) == Some(key.as_str()));
        let message = if let Some(rest) = inner.strip_prefix("unknown field ") {
            format!(
                "unknown key {}{}",
                rest.replace("expected one of", "; the keys here are"),
                if from_set { " (from --set)" } else { "" }
            )
        } else if let Some(rest) = inner.strip_prefix("missing field ") {
            format!("the required key {rest} is missing: add it")
        } else {
            format!("{inner}{}", if from_set { " (from --set)" } else { "" })
        };
        SceneError::new(key, message)
    })
}

/// Applies one `KEY=VALUE` override to the TOML tree. The value is read as TOML (number,
/// boolean, array) when it parses as such, and as a plain string otherwise.
pub fn apply_override(tree: &mut toml::Table, spec: &str) -> Result<(), SceneError> {
    let Some((key, value)) = spec.split_once('=') else {
        return Err(SceneError::new(
            "--set",
            format!("'{spec}' is not KEY=VALUE: write e.g. --set radar.prf_hz=800"),
        ));
    };
    let key = key.trim();
    let value = value.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(SceneError::new(
            "--set",
            format!("'{spec}' has an empty key: write e.g. --set radar.prf_hz=800"),
        ));
    }
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let parts: Vec<&str> = key.split('.').collect();
    let mut root = toml::Value::Table(std::mem::take(tree));
    let result = set_path(&mut root, &parts, 0, parsed, key);
    if let toml::Value::Table(t) = root {
        *tree = t;
    }
    result
}

fn set_path(
    node: &mut toml::Value,
    parts: &[&str],
    depth: usize,
    value: toml::Value,
    key: &str,
) -> Result<(), SceneError> {
    let part = parts[depth];
    let last = depth + 1 == parts.len();
    match node {
        toml::Value::Table(t) => {
            if last {
                t.insert(part.to_string(), value);
                return Ok(());
            }
            let child = t
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_path(child, parts, depth + 1, value, key)
        }
        toml::Value::Array(a) => {
            let idx: usize = part.parse().map_err(|_| {
                SceneError::new(
                    key,
                    format!(
                        "'{part}' is not an index: address list items by number, \
                         e.g. targets.0.amplitude"
                    ),
                )
            })?;
            let len = a.len();
            let item = a.get_mut(idx).ok_or_else(|| {
                SceneError::new(
                    key,
                    format!("index {idx} is out of range: the list has {len} items"),
                )
            })?;
            if last {
                *item = value;
                return Ok(());
            }
            set_path(item, parts, depth + 1, value, key)
        }
        _ => Err(SceneError::new(
            key,
            format!(
                "'{}' is a value, not a table: --set cannot go below it",
                parts[..depth].join(".")
            ),
        )),
    }
}
