//! # Scene: files, overrides and validation
//!
//! A scene is a TOML file (MODEL.md §10 gives the default X-band values). It is read in three
//! steps, and only the last one produces a [`Scene`]:
//! 1. the text is parsed into a TOML tree, and `--set KEY=VALUE` overrides are applied to the
//!    tree by dotted path (`radar.prf_hz`, `targets.0.amplitude`);
//! 2. the tree is deserialised into [`raw::RawScene`] with `deny_unknown_fields`, so a misspelt
//!    key is an error that names it;
//! 3. [`validate()`] checks every value once, fills the defaults and derives the data grid.
//!
//! Every error names the key and says how to fix it. Nothing after validation re-checks input.

pub mod attitude;
pub mod echo_key;
pub mod injection;
pub mod memory;
pub mod motion;
pub mod raw;
pub mod sensors;
pub mod strategy;
pub mod surface;
pub mod topography;
mod types;
pub mod validate;

pub use attitude::{AngleSinusoid, AngleTurbulence, AttitudeModel, LeverArmAttitude};
pub use echo_key::EchoKey;
pub use injection::{PhaseErrorInjection, PhaseErrorKind};
#[cfg(test)]
pub(crate) use motion::seed_model;
pub use motion::{MotionModel, Sinusoid, Turbulence};
pub use sensors::{
    AltimeterConfig, GeostarConfig, ImuConfig, ImuGrade, InertialErrors, InertialKeys, RandomKind,
    RdssConfig,
};
use std::path::Path;
pub use strategy::{Autofocus, Navigation, Strategy};
pub use types::*;
pub use validate::validate;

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
        "extended",
        "the paper's motion over builtin:fields: ~1 million scatterers, 5 corner reflectors",
        include_str!("../../scenes/extended.toml"),
    ),
    (
        "terrain",
        "the paper's motion over a 300 m hill: targets on its top, flanks, feet and the flat",
        include_str!("../../scenes/terrain.toml"),
    ),
    (
        "stress",
        "C band, 0.5 m antenna, 15 deg squint: where the RDA and CSA fall short and w-K does not",
        include_str!("../../scenes/stress.toml"),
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
    /// How scoring judges focus (`[quality]`).
    pub quality: QualityRules,
    pub motion: MotionModel,
    /// The body's true attitude (`[attitude]`, [`attitude`]); the lever arm is
    /// `platform.lever_arm_m`.
    pub attitude: AttitudeModel,
    pub nav: Option<NavSensors>,
    pub fusion_degree: usize,
    /// The test hook `fusion.lever_arm_attitude` ([`LeverArmAttitude`]).
    pub lever_arm_attitude: LeverArmAttitude,
    pub strategies: Vec<String>,
    pub targets: Vec<Target>,
    /// Distributed surfaces (`[[surfaces]]`, [`surface`]); empty for point-target scenes.
    pub surfaces: Vec<surface::Surface>,
    /// The terrain (`[topography]`, [`topography`]): the truth the echo sees. The processor
    /// sees `processing.dem` only.
    pub topography: topography::HeightField,
    /// How the echo is synthesised (`[echo]`).
    pub echo: surface::EchoSettings,
    /// Windows of the image-domain coherence, `[azimuth, range]` pixels
    /// (`quality.coherence_window`, default 16 × 16).
    pub coherence_window: [usize; 2],
    /// The local frame on WGS-84 (`[geo]`, defaults in README "Scene reference"): where the
    /// SICD and CPHD files put the scene, and RDSS's origin.
    pub geo: crate::geodesy::LocalFrame,
}

/// The navigation sensors of a scene with motion (MODEL.md §4).
#[derive(Debug, Clone)]
pub struct NavSensors {
    pub imu: ImuConfig,
    pub geostar: GeostarConfig,
    pub altimeter: AltimeterConfig,
    /// `Some` with `geostar.model = "rdss"` (the two-satellite RDSS and the `[geo]` origin).
    pub rdss: Option<RdssConfig>,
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
    /// The raw grid: the fast-time window spans every echo from slant range
    /// `near_range_m − D − G` to `far_range_m + D + G` in full (half a pulse either side),
    /// rounded up to a 5-smooth length so that the range FFTs stay fast. `D` is the motion
    /// bound and `G` the guard ([`Self::raw_margin_m`]): a target anywhere in the swath moves
    /// by at most `D` in slant range under the motion, so its echo is recorded whole unless its
    /// range migration carries it out, which validation refuses.
    pub fn data_grid(&self) -> DataGrid {
        let fs = self.radar.sample_rate_hz;
        let tp = self.radar.pulse_len_s;
        let (near_m, far_m) = self.recorded_range_m();
        let tau0 = 2.0 * near_m / C_MPS - 0.5 * tp;
        let tau1 = 2.0 * far_m / C_MPS + 0.5 * tp;
        let needed = (((tau1 - tau0) * fs).ceil() as usize).saturating_add(1);
        DataGrid {
            n_az: self.n_pulses(),
            n_rg: next_smooth(needed),
            prf_hz: self.radar.prf_hz,
            sample_rate_hz: fs,
            fast_time_start_s: tau0,
        }
    }

    /// The motion bound `D`, metres: `|P(t) − P_nom(t)| ≤ D` for the true APC (4σ for
    /// turbulence), so no slant range moves by more: the reference point's deviation bound
    /// ([`MotionModel::deviation_bound_m`]) plus the lever arm's
    /// ([`AttitudeModel::lever_arm_bound_m`], exactly 0 without attitude or arm), by the
    /// triangle inequality.
    pub fn motion_bound_m(&self) -> f64 {
        self.motion.deviation_bound_m() + self.attitude.lever_arm_bound_m(self.platform.lever_arm_m)
    }

    /// The guard `G` of the raw window, metres: one slant-range resolution cell `c / (2B)`.
    /// The window's edges fall on samples and an echo's first and last samples are decided by
    /// the last bits of its f64 delay, so an echo that ends exactly at the window's edge could
    /// lose a sample; the bound `r − D … sqrt(r² + X²) + D` on a target's ranges also leaves
    /// out terms of order `D (λ/La)² / 2` (millimetres). One resolution cell holds both, with
    /// room, and costs a couple of samples.
    pub fn raw_guard_m(&self) -> f64 {
        self.radar.slant_resolution_m()
    }

    /// The raw window's margin beyond the swath on either side, `D + G`, metres.
    pub fn raw_margin_m(&self) -> f64 {
        self.motion_bound_m() + self.raw_guard_m()
    }

    /// The slant ranges whose echoes the raw window is guaranteed to hold whole:
    /// `[near_range_m − D − G, far_range_m + D + G]`. The grid's smooth-length rounding may
    /// record more at the far end; no rule relies on that slack.
    ///
    /// With a squint (`radar.squint_deg ≠ 0`) the far end is widened by the far target's
    /// range walk: the main lobe sees it out to `R_far / cos φ_edge`, where `sin φ_edge =
    /// |sin θ_sq| + λ/La` is the lobe edge farthest from zero Doppler (about `R0 / cos θ_sq`
    /// plus the lobe's half width). The near end stays at the swath's near range: the image is
    /// formed on the zero-Doppler grid, whose columns are the record's.
    pub fn recorded_range_m(&self) -> (f64, f64) {
        let margin_m = self.raw_margin_m();
        let far_m = if self.broadside_lobe() {
            self.swath.far_range_m
        } else {
            let (lead_lo, lead_hi) = self.aperture_leads_m(self.swath.far_range_m);
            let lead = lead_lo.abs().max(lead_hi.abs());
            self.swath.far_range_m.hypot(lead)
        };
        (self.swath.near_range_m - margin_m, far_m + margin_m)
    }

    /// The along-track leads `x_T − x_APC` over which the main lobe (`|u| ≤ 1`, echo.rs) sees
    /// a target at closest-approach range `r_m`, lowest first: `r tan φ` for
    /// `sin φ = sin θ_sq ∓ λ/La`. At broadside `(−X, X)`, `X` = [`Self::half_aperture_m`]
    /// (the same bits).
    ///
    /// With a body-fixed antenna the lobe is the one the attitude bound allows
    /// ([`Self::lobe_sine_span`]).
    pub fn aperture_leads_m(&self, r_m: f64) -> (f64, f64) {
        if self.broadside_lobe() {
            let half = self.half_aperture_m(r_m);
            return (-half, half);
        }
        let lead = |sin_phi: f64| {
            let s = sin_phi.clamp(-0.999, 0.999);
            r_m * s / (1.0 - s * s).sqrt()
        };
        let (lo, hi) = self.lobe_sine_span();
        (lead(lo), lead(hi))
    }

    /// Whether the main lobe is the broadside one, `|ŝ_x| ≤ λ/La` (no squint, zero-Doppler
    /// steering): where every expression is the one of before squint, bit for bit.
    pub fn broadside_lobe(&self) -> bool {
        self.radar.squint_deg == 0.0 && self.radar.antenna_steering == AntennaSteering::ZeroDoppler
    }

    /// The along-track direction cosines `ŝ_x` of the lines of sight the main lobe may reach,
    /// lowest first: `sin θ_sq ∓ λ/La` with the zero-Doppler antenna (`â = x̂`).
    ///
    /// With a body-fixed antenna, `â = R x̂ = (cos θ cos ψ, cos θ sin ψ, −sin θ)` (pitch θ,
    /// yaw ψ; roll turns about x̂ and leaves it), and the lobe is `|ŝ · â − sin θ_sq| ≤ λ/La`.
    /// Writing `ŝ · â = ŝ_x a_x + q` with `|q| ≤ |(a_y, a_z)| = sqrt(1 − a_x²)` (Cauchy–Schwarz,
    /// `|(ŝ_y, ŝ_z)| ≤ 1`) gives `ŝ_x a_x ∈ [sin θ_sq − λ/La − m, sin θ_sq + λ/La + m]`, `m =
    /// sqrt(1 − a_min²)`, for every `a_x ∈ [a_min, 1]`, `a_min = cos θ_b cos ψ_b` from the
    /// attitude's bounds ([`AttitudeModel::axis_bounds_rad`]): a conservative span (a 2° yaw
    /// bound widens the lobe by ±0.035 each side).
    pub fn lobe_sine_span(&self) -> (f64, f64) {
        let width = self.radar.wavelength_m() / self.radar.antenna_length_m;
        let centre = self.radar.squint_sin();
        if self.radar.antenna_steering == AntennaSteering::ZeroDoppler {
            return (centre - width, centre + width);
        }
        let [_, pitch_b, yaw_b] = self
            .attitude
            .axis_bounds_rad()
            .map(|b| b.min(std::f64::consts::FRAC_PI_2));
        let a_min = (pitch_b.cos() * yaw_b.cos()).max(1e-3);
        let m = (1.0 - a_min * a_min).max(0.0).sqrt();
        let (lo, hi) = (centre - width - m, centre + width + m);
        let lo = if lo < 0.0 { lo / a_min } else { lo };
        let hi = if hi > 0.0 { hi / a_min } else { hi };
        (lo.max(-0.999), hi.min(0.999))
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

/// Smallest `n' ≥ n` whose only prime factors are 2, 3 and 5. Enumerates `5^c 3^b 2^a`
/// directly (O(log³ n)), so it never counts up through a long gap between smooth numbers;
/// saturates at `usize::MAX`.
pub fn next_smooth(n: usize) -> usize {
    let n = n.max(1) as u128;
    let mut best = u128::MAX;
    let mut p5: u128 = 1;
    loop {
        let mut p35 = p5;
        loop {
            let mut m = p35;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            if p35 >= n {
                break;
            }
            p35 *= 3;
        }
        if p5 >= n {
            break;
        }
        p5 *= 5;
    }
    best.min(usize::MAX as u128) as usize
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
    from_tree(load_tree(name_or_path, overrides)?).map_err(|e| mark_override(e, overrides))
}

/// The folder a scene file's relative paths (`surfaces[i].reflectivity`) are taken against:
/// the file's own, or none for a built-in scene.
fn scene_dir(name_or_path: &str) -> Option<std::path::PathBuf> {
    if BUILTIN_SCENES.iter().any(|(n, _, _)| *n == name_or_path) {
        return None;
    }
    Path::new(name_or_path).parent().map(Path::to_path_buf)
}

/// Parses, overrides and validates scene text. An error caused by a `--set` override says so.
pub fn from_str(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    parse_and_validate(text, overrides).map_err(|e| mark_override(e, overrides))
}

/// The scene tree of a built-in name or path after the `--set` overrides, before validation:
/// what `sarmoco simulate` records in `raw.json` so that `focus` rebuilds the same scene.
pub fn load_tree(name_or_path: &str, overrides: &[String]) -> Result<toml::Table, SceneError> {
    let (_, text) = scene_text(name_or_path)?;
    let mut tree = parse_tree(&text, overrides).map_err(|e| mark_override(e, overrides))?;
    if let Some(dir) = scene_dir(name_or_path) {
        surface::resolve_paths(&mut tree, &dir);
        topography::resolve_paths(&mut tree, &dir);
    }
    Ok(tree)
}

/// Validates a scene tree (as [`load_tree`] gives it).
pub fn from_tree(tree: toml::Table) -> Result<Scene, SceneError> {
    validate(to_raw(tree)?)
}

fn parse_and_validate(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    from_tree(parse_tree(text, overrides)?)
}

fn parse_tree(text: &str, overrides: &[String]) -> Result<toml::Table, SceneError> {
    let mut tree: toml::Table = toml::from_str(text).map_err(|e| {
        let at = e
            .span()
            .map(|s| {
                let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                format!(" (line {line})")
            })
            .unwrap_or_default();
        SceneError::new(
            "scene file",
            format!(
                "is not valid TOML{at}: {}",
                e.message().trim().replace('\n', " ")
            ),
        )
    })?;
    for o in overrides {
        apply_override(&mut tree, o)?;
    }
    Ok(tree)
}

/// `targets[0].amplitude` → `targets.0.amplitude`: the `--set` spelling of a key.
fn dotted(key: &str) -> String {
    key.replace('[', ".").replace(']', "")
}

/// Appends "(from --set K=V)" to an error whose key an override set (or lies under one).
fn mark_override(mut e: SceneError, overrides: &[String]) -> SceneError {
    let key = dotted(&e.key);
    let hit = overrides.iter().rev().find(|o| {
        let Some((k, _)) = o.split_once('=') else {
            return false;
        };
        let k = dotted(k.trim());
        !k.is_empty()
            && (k == key || key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{key}.")))
    });
    if let Some(o) = hit {
        e.message = format!("{} (from --set {})", e.message, o.trim());
    }
    e
}

/// Edit (Levenshtein) distance between two keys, for "did you mean".
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diag + usize::from(ca != *cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo: within
/// a third of the word's length (at least 1, at most 3 edits), or `word` contains it.
pub fn closest_key<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).clamp(1, 3);
    candidates
        .iter()
        .map(|c| (edit_distance(word, c), *c))
        .filter(|(d, c)| *d <= limit || (c.len() >= 4 && word.contains(c)))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// serde prints a float in full (`1e300` as 301 digits); backticked numbers longer than 16
/// characters are shortened to exponent form.
fn short_numbers(text: &str) -> String {
    text.split('`')
        .enumerate()
        .map(|(i, part)| match part.parse::<f64>() {
            Ok(v) if i % 2 == 1 && part.len() > 16 => format!("{v:e}"),
            _ => part.to_string(),
        })
        .collect::<Vec<_>>()
        .join("`")
}

/// The backticked names in serde's "unknown field `x`, expected one of `a`, `b`" text.
fn backticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

fn to_raw(tree: toml::Table) -> Result<raw::RawScene, SceneError> {
    let value = toml::Value::Table(tree);
    serde_path_to_error::deserialize::<_, raw::RawScene>(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        let mut inner = inner.trim().replace('\n', " ");
        // toml appends " in `a.b`"; the key is named in front already.
        if let Some(i) = inner.rfind(" in `").filter(|_| inner.ends_with('`')) {
            inner.truncate(i);
        }
        let parent = if path == "." { String::new() } else { path };
        let join = |field: &str| {
            if parent.is_empty() {
                field.to_string()
            } else {
                format!("{parent}.{field}")
            }
        };
        if let Some(rest) = inner.strip_prefix("unknown field ") {
            // serde_path_to_error's path already ends in the unknown key.
            let names = backticked(rest);
            let (word, valid) = names.split_first().map_or(("", &[][..]), |(w, v)| (*w, v));
            let key = if parent.is_empty() || parent.ends_with(word) {
                if parent.is_empty() {
                    word.to_string()
                } else {
                    parent.clone()
                }
            } else {
                join(word)
            };
            let section = key.rsplit_once('.').map(|(s, _)| s).unwrap_or("");
            let valid_text = if valid.is_empty() {
                "none".to_string()
            } else {
                valid.join(", ")
            };
            let hint = match closest_key(word, valid) {
                Some(c) => format!(
                    "did you mean {}? ",
                    if section.is_empty() {
                        c.to_string()
                    } else {
                        format!("{section}.{c}")
                    }
                ),
                None => String::new(),
            };
            let place = if section.is_empty() {
                "at the top level".to_string()
            } else {
                format!("in {section}")
            };
            return SceneError::new(
                key,
                format!("unknown key: {hint}the keys {place} are {valid_text}"),
            );
        }
        if let Some(rest) = inner.strip_prefix("missing field ") {
            let field = backticked(rest)
                .first()
                .copied()
                .unwrap_or(rest)
                .to_string();
            return SceneError::new(
                join(&field),
                "is required and missing: add it (README.md, \"Scene reference\")",
            );
        }
        let key = if parent.is_empty() {
            "scene".to_string()
        } else {
            parent
        };
        let message = match inner.strip_prefix("invalid type: ") {
            Some(rest) => format!("has the wrong type: {}", short_numbers(rest)),
            None => short_numbers(&inner),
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
            // An index below a key the scene leaves to its default: the list does not exist
            // yet, and creating a table `{"0": …}` would be refused as the wrong type.
            if !t.contains_key(part) && parts[depth + 1].parse::<usize>().is_ok() {
                return Err(SceneError::new(
                    key,
                    format!(
                        "{} is not set in this scene, so it has no item {} to change: set the \
                         whole list, e.g. --set {}=[…]",
                        parts[..=depth].join("."),
                        parts[depth + 1],
                        parts[..=depth].join(".")
                    ),
                ));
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
