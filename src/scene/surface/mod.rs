//! # Distributed surfaces: reflectivity maps turned into many scatterers
//!
//! A `[[surfaces]]` entry lays a reflectivity map on the ground (on `[topography]`, `z = 0`
//! without it; the lattice and its cell areas stay those of the flat ground, MODEL.md §2–3):
//! pixel `[row, col]` covers `x ∈ origin_x + row·dx + [0, dx)`, `y ∈ origin_y + col·dy + [0, dy)`
//! (rows along track, columns across track). A map value `v` stands for the backscatter
//! `σ⁰_dB(v) = low + v (high − low)` (`sigma0_db = [low, high]`: linear in dB, so 0 is `low`
//! and 1 is `high`; values outside `[0, 1]` extrapolate), `σ⁰ = 10^(σ⁰_dB/10)` m²/m².
//!
//! **Scatterers.** The ground resolution cell is `δ_az × δ_gr`, with `δ_az = La/2` (the
//! stripmap azimuth resolution) and `δ_gr = c/(2B) / sin θ` (the slant resolution on the
//! ground at the map centre's off-nadir angle, `sin θ = y/r`; across a map of a few hundred
//! metres it changes by a few per cent). With `n = scatterers_per_cell`, the map is covered by
//! a lattice of cells `δ_az/√n × δ_gr/√n` (rounded so that a whole number of them spans the
//! map), and each lattice cell holds one scatterer, **jittered uniformly within its cell**,
//! with the σ⁰ of the map pixel under the cell's centre and mean power `σ⁰ × (cell area)`: the
//! expected power per unit area is `σ⁰`. Stratified positions (one per lattice cell, not
//! uniform over the map) keep the local sum `Σ |h(p − x_n)|²` of the response's power over the
//! scatterers nearly constant; with positions uniform over the map that sum fluctuates by
//! `1/√(n · A_eff)` (the response's effective area `A_eff ≈ 2.25` cells for the uniform
//! window) and the intensity's std/mean comes out near 1.1 instead of 1 at `n = 4` (measured
//! before this choice: 1.08 and 1.10).
//! - `speckle = true` (default): the complex amplitude is circular Gaussian with that power
//!   (MODEL.md §3), and the focused intensity over a uniform area is exponential.
//! - `speckle = false`: amplitude `√(σ⁰ × cell area)` exactly, with a uniform random phase:
//!   every scatterer of a uniform patch has the same power, and the mean level still follows
//!   σ⁰ (tested to 0.3 dB). The focused intensity is still a random-phase sum over the
//!   response's neighbouring cells with positions jittered over whole cells, so at one
//!   scatterer per cell its std/mean stays close to speckle's 1 (measured 0.97).
//!
//! Point targets keep their `amplitude` `σ` (`|a|² = σ²` m²), so a corner reflector's
//! signal-to-clutter ratio against `σ⁰ · (cell area)` is known.
//!
//! **Reproducible:** every map row draws from its own ChaCha8 stream of the scene seed
//! (`set_stream`), so the set does not depend on the thread count; `sarmoco simulate` records
//! the map and seed, which regenerate it exactly.
//!
//! `map` reads the files (8/16-bit grey PNG, float32 `.npy`), `builtin` draws the built-in
//! maps, and validation here checks every key (exit 2, naming the key and the file).

mod builtin;
pub(crate) mod map;

use super::{Scene, SceneError};
use num_complex::Complex;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

pub use builtin::BUILTIN_MAPS;

/// `[[surfaces]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSurface {
    pub reflectivity: String,
    pub origin_m: [f64; 2],
    pub pixel_m: [f64; 2],
    pub sigma0_db: [f64; 2],
    pub scatterers_per_cell: Option<f64>,
    pub speckle: Option<bool>,
}

/// `[echo]` as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEchoSettings {
    pub tolerance: Option<f64>,
    pub method: Option<String>,
}

/// Which echo path synthesises the raw data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EchoMethod {
    /// Point-target scenes: the time-domain path; scenes with surfaces: the NUFFT.
    Auto,
    /// The time-domain phase-recurrence path (`echo::synthesize`), point targets only.
    Time,
    /// One type-1 NUFFT per pulse (`echo::nufft`), for every scatterer and point target.
    Nufft,
}

/// The echo settings (`[echo]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EchoSettings {
    /// Relative accuracy asked of the NUFFT (`echo.tolerance`, default 1e-6).
    pub tolerance: f64,
    pub method: EchoMethod,
}

impl Default for EchoSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-6,
            method: EchoMethod::Auto,
        }
    }
}

/// A reflectivity map: `rows × cols` values, row-major, rows along track.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectivityMap {
    pub rows: usize,
    pub cols: usize,
    pub values: Vec<f32>,
}

/// A validated surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// `reflectivity` as written (a path made absolute against the scene file, or `builtin:…`).
    pub source: String,
    pub map: Arc<ReflectivityMap>,
    pub origin_m: [f64; 2],
    pub pixel_m: [f64; 2],
    pub sigma0_db: [f64; 2],
    pub scatterers_per_cell: f64,
    pub speckle: bool,
}

impl Surface {
    /// `σ⁰` (linear, m²/m²) of map value `v`.
    pub fn sigma0(&self, v: f64) -> f64 {
        let [lo, hi] = self.sigma0_db;
        10f64.powf((lo + v * (hi - lo)) / 10.0)
    }
}

/// One scatterer: ground position and complex amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scatterer {
    pub position_m: [f64; 3],
    pub amplitude: Complex<f64>,
}

/// Bytes one scatterer takes in memory.
pub const SCATTERER_BYTES: f64 = std::mem::size_of::<Scatterer>() as f64;

/// The ground resolution cell area `δ_az · δ_gr` at cross-track position `y_m`, m².
pub fn cell_area_m2(scene: &Scene, y_m: f64) -> f64 {
    let h = scene.platform.altitude_m;
    let r = (y_m * y_m + h * h).sqrt();
    let sin_theta = (y_m / r).max(1e-6);
    0.5 * scene.radar.antenna_length_m * scene.radar.slant_resolution_m() / sin_theta
}

/// The scatterer lattice of a surface: spacings `[s_x, s_y]`, m, and cell counts
/// `[n_x, n_y]` over the map (module notes).
fn lattice(scene: &Scene, s: &Surface) -> ([f64; 2], [usize; 2]) {
    let extent = [
        s.map.rows as f64 * s.pixel_m[0],
        s.map.cols as f64 * s.pixel_m[1],
    ];
    let y_mid = s.origin_m[1] + 0.5 * extent[1];
    let h = scene.platform.altitude_m;
    let sin_theta = y_mid / (y_mid * y_mid + h * h).sqrt();
    let cell = [
        0.5 * scene.radar.antenna_length_m,
        scene.radar.slant_resolution_m() / sin_theta,
    ];
    let per_axis = s.scatterers_per_cell.sqrt();
    let spacing = [cell[0] / per_axis, cell[1] / per_axis];
    let count = [
        ((extent[0] / spacing[0]).round() as usize).max(1),
        ((extent[1] / spacing[1]).round() as usize).max(1),
    ];
    // Spread the cells over the map exactly.
    (
        [extent[0] / count[0] as f64, extent[1] / count[1] as f64],
        count,
    )
}

/// The number of scatterers of every surface (what the memory estimate counts).
pub fn expected_count(scene: &Scene) -> f64 {
    scene
        .surfaces
        .iter()
        .map(|s| {
            let (_, [nx, ny]) = lattice(scene, s);
            nx as f64 * ny as f64
        })
        .sum()
}

/// The scatterers of every surface, drawn from the scene seed (see the module notes), in
/// surface and lattice order.
pub fn scatterers(scene: &Scene) -> Vec<Scatterer> {
    let mut out = Vec::new();
    for (index, s) in scene.surfaces.iter().enumerate() {
        let (spacing, [nx, ny]) = lattice(scene, s);
        let rows: Vec<Vec<Scatterer>> = (0..nx)
            .into_par_iter()
            .map(|ix| lattice_row(scene, index, s, ix, spacing, ny))
            .collect();
        out.reserve(nx * ny);
        for r in rows {
            out.extend(r);
        }
    }
    out
}

fn lattice_row(
    scene: &Scene,
    index: usize,
    s: &Surface,
    ix: usize,
    spacing: [f64; 2],
    ny: usize,
) -> Vec<Scatterer> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(scene.seed ^ 0x7375_7266_6163_6573);
    rng.set_stream(((index as u64) << 40) | ix as u64);
    let area = spacing[0] * spacing[1];
    let row = ((ix as f64 + 0.5) * spacing[0] / s.pixel_m[0]) as usize;
    let row = row.min(s.map.rows - 1);
    (0..ny)
        .map(|iy| {
            let col =
                (((iy as f64 + 0.5) * spacing[1] / s.pixel_m[1]) as usize).min(s.map.cols - 1);
            let v = s.map.values[row * s.map.cols + col] as f64;
            let power = s.sigma0(v) * area;
            let x = s.origin_m[0] + (ix as f64 + rng.random::<f64>()) * spacing[0];
            let y = s.origin_m[1] + (iy as f64 + rng.random::<f64>()) * spacing[1];
            let amplitude = if s.speckle {
                let re: f64 = StandardNormal.sample(&mut rng);
                let im: f64 = StandardNormal.sample(&mut rng);
                Complex::new(re, im) * (0.5 * power).sqrt()
            } else {
                let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
                Complex::from_polar(power.sqrt(), phase)
            };
            Scatterer {
                // On the terrain (`[topography]`; 0 when flat).
                position_m: [x, y, scene.topography.height_m(x, y)],
                amplitude,
            }
        })
        .collect()
}

/// Makes every `surfaces[i].reflectivity` path of a scene tree absolute against `base`, the
/// scene file's folder, so that a tree recorded by `sarmoco simulate` still finds its maps.
pub fn resolve_paths(tree: &mut toml::Table, base: &Path) {
    let Some(toml::Value::Array(list)) = tree.get_mut("surfaces") else {
        return;
    };
    for item in list {
        let Some(toml::Value::String(r)) = item.get_mut("reflectivity") else {
            continue;
        };
        if r.starts_with("builtin:") || Path::new(r.as_str()).is_absolute() {
            continue;
        }
        *r = base.join(r.as_str()).to_string_lossy().to_string();
    }
}

/// The `[echo]` settings.
pub fn validate_echo(raw: &RawEchoSettings) -> Result<EchoSettings, SceneError> {
    let d = EchoSettings::default();
    let tolerance = raw.tolerance.unwrap_or(d.tolerance);
    if !(tolerance.is_finite() && (1e-14..=1e-1).contains(&tolerance)) {
        return Err(SceneError::new(
            "echo.tolerance",
            format!("is {tolerance}: give a relative accuracy from 1e-14 to 0.1 (1e-6 is usual)"),
        ));
    }
    let method = match raw.method.as_deref().unwrap_or("auto") {
        "auto" => EchoMethod::Auto,
        "time" => EchoMethod::Time,
        "nufft" => EchoMethod::Nufft,
        other => {
            return Err(SceneError::new(
                "echo.method",
                format!("'{other}' is not an echo method: use auto, time or nufft"),
            ));
        }
    };
    Ok(EchoSettings { tolerance, method })
}

/// Validates `[[surfaces]]` against a scene whose other parts are valid: the keys, the map
/// (read here, so a bad file stops the run before any computing) and its place in the swath.
pub fn validate_surfaces(scene: &Scene, raw: &[RawSurface]) -> Result<Vec<Surface>, SceneError> {
    let mut out = Vec::with_capacity(raw.len());
    for (i, r) in raw.iter().enumerate() {
        let key = format!("surfaces[{i}]");
        let src = &r.reflectivity;
        let in_file = format!(" (map {src})");
        for (name, v) in [
            ("origin_m", r.origin_m.as_slice()),
            ("pixel_m", r.pixel_m.as_slice()),
            ("sigma0_db", r.sigma0_db.as_slice()),
        ] {
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(SceneError::new(
                    format!("{key}.{name}"),
                    format!("holds {bad}{in_file}: give finite numbers"),
                ));
            }
        }
        if r.pixel_m.iter().any(|&p| p <= 0.0) {
            return Err(SceneError::new(
                format!("{key}.pixel_m"),
                format!(
                    "is {:?}{in_file}: both pixel sizes must be greater than zero",
                    r.pixel_m
                ),
            ));
        }
        if r.sigma0_db[0] > r.sigma0_db[1] {
            return Err(SceneError::new(
                format!("{key}.sigma0_db"),
                format!(
                    "is {:?}{in_file}: give [low, high] with low ≤ high (map 0 is low, 1 is high)",
                    r.sigma0_db
                ),
            ));
        }
        let n_cell = r.scatterers_per_cell.unwrap_or(4.0);
        if !(n_cell.is_finite() && n_cell > 0.0 && n_cell <= 1e4) {
            return Err(SceneError::new(
                format!("{key}.scatterers_per_cell"),
                format!(
                    "is {n_cell}{in_file}: give a number of scatterers per ground resolution \
                     cell greater than 0 (4 is usual, at most 10000)"
                ),
            ));
        }
        let map = map::load(src).map_err(|m| SceneError::new(format!("{key}.reflectivity"), m))?;
        let surface = Surface {
            source: src.clone(),
            map: Arc::new(map),
            origin_m: r.origin_m,
            pixel_m: r.pixel_m,
            sigma0_db: r.sigma0_db,
            scatterers_per_cell: n_cell,
            speckle: r.speckle.unwrap_or(true),
        };
        check_placement(scene, &surface, &key, &in_file)?;
        out.push(surface);
    }
    Ok(out)
}

/// The map must lie inside the swath (every pixel's closest-approach slant range within
/// `[near, far]`), on the imaged side, fully illuminated along track, and with its echoes
/// recorded whole (the far edge's range migration inside the window, as for point targets).
fn check_placement(scene: &Scene, s: &Surface, key: &str, in_file: &str) -> Result<(), SceneError> {
    let h = scene.platform.altitude_m;
    let y0 = s.origin_m[1];
    let y1 = y0 + s.map.cols as f64 * s.pixel_m[1];
    let x0 = s.origin_m[0];
    let x1 = x0 + s.map.rows as f64 * s.pixel_m[0];
    let near = scene.swath.near_range_m;
    let far = scene.swath.far_range_m;
    let r0 = (y0 * y0 + h * h).sqrt();
    let r1 = (y1 * y1 + h * h).sqrt();
    if y0 <= 0.0 || r0 < near || r1 > far {
        return Err(SceneError::new(
            format!("{key}.origin_m"),
            format!(
                "places the map{in_file} ({} × {} pixels) at y = {y0:.1} … {y1:.1} m, slant \
                 range {r0:.1} … {r1:.1} m, outside the swath [{near}, {far}] m: move it \
                 (origin_m, pixel_m) or widen the swath",
                s.map.rows, s.map.cols
            ),
        ));
    }
    let track_end_m = scene.platform.speed_mps * (scene.n_pulses() - 1) as f64 / scene.radar.prf_hz;
    let half = scene.half_aperture_m(r1);
    if x0 - half < 0.0 || x1 + half > track_end_m {
        return Err(SceneError::new(
            format!("{key}.origin_m"),
            format!(
                "places the map{in_file} at x = {x0:.1} … {x1:.1} m, not fully illuminated: \
                 the main-lobe aperture spans ± {half:.1} m and the flight covers [0, \
                 {track_end_m:.1}] m; keep the map within x ∈ [{half:.1}, {:.1}] m or \
                 lengthen platform.duration_s",
                track_end_m - half
            ),
        ));
    }
    let migration_m = (r1 * r1 + half * half).sqrt() - r1;
    let reach_m = r1 + migration_m + scene.motion_bound_m();
    let (_, window_far_m) = scene.recorded_range_m();
    if reach_m > window_far_m {
        return Err(SceneError::new(
            format!("{key}.origin_m"),
            format!(
                "places the map's far edge{in_file} at slant range {r1:.2} m, whose echoes \
                 reach {reach_m:.2} m (range migration {migration_m:.2} m plus the motion \
                 bound), beyond the recorded window's far end {window_far_m:.2} m: move the \
                 map {:.2} m inward or raise swath.far_range_m",
                reach_m - window_far_m
            ),
        ));
    }
    Ok(())
}
