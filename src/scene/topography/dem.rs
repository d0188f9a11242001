//! # The processor's DEM
//!
//! What MoCo and focusing believe the terrain to be (`processing.dem`), kept apart from the
//! scene's truth (`[topography]`): they are handed a [`Dem`], never `Scene::topography`.
//!
//! - `"flat"` (default): `z = 0`, the processing of before terrain existed, bit for bit;
//! - `"scene"`: a copy of the scene's own terrain, a perfect DEM;
//! - a path: a DEM file of the formats of `[topography]` (float32 `.npy` or 16-bit PNG), with
//!   its own `processing.dem_origin_m`, `dem_pixel_m` and, for a PNG, `dem_height_scale_m`,
//!   `dem_height_offset_m`.
//!
//! **DEM error** (`processing.dem_error_std_m`, default 0; `processing.dem_error_correlation_m`,
//! default 200 m): a seeded, smooth, zero-mean random field `e(x, y)` added to the DEM. It is a
//! Gaussian random field with covariance `σ² exp(−d² / (2 L²))` (`L` the correlation length),
//! drawn by spectral synthesis (Shinozuka): `e = σ sqrt(2/M) Σ_m cos(k_m · p + φ_m)`, `M =`
//! [`ERROR_MODES`] wavevectors `k_m ~ N(0, I / L²)` and phases uniform on `[0, 2π)`, from the
//! scene seed (ChaCha8). It is sampled on a grid of spacing `L / 4` over the flight and the
//! swath's ground ranges, and the samples are then shifted and scaled to mean 0 and standard
//! deviation exactly `σ`, so that a sweep over `σ` varies the size of one error pattern and
//! nothing else; between samples it is bilinear (below 1 % of `σ` error at `L/4`, since the
//! field's curvature is `σ / L²`).

use super::load::{SourceKeys, check_below_platform, load_grid};
use super::{HeightField, HeightGrid};
use crate::scene::raw::RawProcessing;
use crate::scene::{Scene, SceneError};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use std::sync::Arc;

/// Wavevectors of the DEM error's spectral synthesis (module doc).
pub const ERROR_MODES: usize = 256;
/// Default correlation length of the DEM error, m.
pub const DEFAULT_ERROR_CORRELATION_M: f64 = 200.0;

/// Where the processor's DEM comes from.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum DemSource {
    #[default]
    Flat,
    Scene,
    /// A DEM file (the path as resolved against the scene file).
    File(String),
}

/// The processor's DEM: heights, plus the seeded error field (module doc). `Debug` leaves the
/// error's samples out: the seed, `error_std_m` and `error_correlation_m` determine them.
#[derive(Clone, PartialEq, Default)]
pub struct Dem {
    pub source: DemSource,
    pub field: Arc<HeightField>,
    /// `processing.dem_error_std_m` and `dem_error_correlation_m`.
    pub error_std_m: f64,
    pub error_correlation_m: f64,
    error: Option<Arc<HeightGrid>>,
}

impl std::fmt::Debug for Dem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dem")
            .field("source", &self.source)
            .field("field", &self.field)
            .field("error_std_m", &self.error_std_m)
            .field("error_correlation_m", &self.error_correlation_m)
            .finish()
    }
}

impl Dem {
    /// True when the DEM is `z = 0` everywhere: MoCo and focusing then run their flat-ground
    /// code, unchanged.
    pub fn is_flat(&self) -> bool {
        self.field.is_flat() && self.error.is_none()
    }

    /// The DEM's height at ground position `(x, y)`, m.
    pub fn height_m(&self, x: f64, y: f64) -> f64 {
        let e = self.error.as_ref().map_or(0.0, |g| g.height_m(x, y));
        self.field.height_m(x, y) + e
    }

    /// The DEM point `(y, z)` at zero Doppler and slant range `r_m` from the nominal track at
    /// `(x_m, 0, altitude_m)` ([`super::ground_point`]); `None` inside the nadir.
    pub fn ground_point(&self, x_m: f64, r_m: f64, altitude_m: f64) -> Option<(f64, f64)> {
        super::ground_point(|x, y| self.height_m(x, y), x_m, r_m, altitude_m)
    }

    /// [`Self::ground_point`] warm-started from the ground range of a point nearby.
    pub fn ground_point_from(
        &self,
        x_m: f64,
        r_m: f64,
        altitude_m: f64,
        y_start_m: f64,
    ) -> Option<(f64, f64)> {
        super::ground_point_from(|x, y| self.height_m(x, y), x_m, r_m, altitude_m, y_start_m)
    }

    /// A short description for reports: `flat`, `scene`, the file, and the error if any.
    pub fn describe(&self) -> String {
        let base = match &self.source {
            DemSource::Flat => "flat".to_string(),
            DemSource::Scene => "scene".to_string(),
            DemSource::File(p) => p.clone(),
        };
        if self.error_std_m > 0.0 {
            format!(
                "{base} + error {} m std, {} m correlation",
                self.error_std_m, self.error_correlation_m
            )
        } else {
            base
        }
    }
}

/// The error field's samples on its grid (module doc): `L/4` spacing over `x ∈ [−2L, track +
/// 2L]` and `y ∈ [0, far ground range + 2L]`.
fn error_grid(scene: &Scene, std_m: f64, corr_m: f64) -> HeightGrid {
    let step = 0.25 * corr_m;
    let track_m = scene.platform.speed_mps * scene.platform.duration_s;
    let (_, far_m) = scene.recorded_range_m();
    let far_ground_m = far_m;
    let x0 = -2.0 * corr_m;
    let rows = (((track_m + 4.0 * corr_m) / step).ceil() as usize + 1).clamp(2, 200_000);
    let cols = (((far_ground_m + 2.0 * corr_m) / step).ceil() as usize + 1).clamp(2, 200_000);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(scene.seed ^ 0x6465_6d5f_6572_726f);
    let modes: Vec<(f64, f64, f64)> = (0..ERROR_MODES)
        .map(|_| {
            let kx: f64 = StandardNormal.sample(&mut rng);
            let ky: f64 = StandardNormal.sample(&mut rng);
            let phase = std::f64::consts::TAU * rng.random::<f64>();
            (kx / corr_m, ky / corr_m, phase)
        })
        .collect();
    let mut heights_m: Vec<f64> = (0..rows * cols)
        .map(|i| {
            let (x, y) = (x0 + (i / cols) as f64 * step, (i % cols) as f64 * step);
            modes
                .iter()
                .map(|(kx, ky, p)| (kx * x + ky * y + p).cos())
                .sum()
        })
        .collect();
    let n = heights_m.len() as f64;
    let mean = heights_m.iter().sum::<f64>() / n;
    let std = (heights_m.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / n).sqrt();
    let scale = if std > 0.0 { std_m / std } else { 0.0 };
    heights_m.iter_mut().for_each(|h| *h = (*h - mean) * scale);
    // Sample (i, j) belongs to the pixel centre at (x0 + i step, j step).
    HeightGrid {
        rows,
        cols,
        heights_m,
        origin_m: [x0 - 0.5 * step, -0.5 * step],
        pixel_m: [step, step],
    }
}

/// `processing.dem*` against a scene whose topography is valid.
pub fn validate_dem(pr: &RawProcessing, scene: &Scene) -> Result<Dem, SceneError> {
    let name = pr.dem.as_deref().unwrap_or("flat");
    let file_keys = [
        ("dem_origin_m", pr.dem_origin_m.is_some()),
        ("dem_pixel_m", pr.dem_pixel_m.is_some()),
        ("dem_height_scale_m", pr.dem_height_scale_m.is_some()),
        ("dem_height_offset_m", pr.dem_height_offset_m.is_some()),
    ];
    let (source, field) = match name {
        "flat" | "scene" => {
            if let Some((k, _)) = file_keys.iter().find(|(_, set)| *set) {
                return Err(SceneError::new(
                    format!("processing.{k}"),
                    format!(
                        "is set, but processing.dem = \"{name}\" reads no file: remove it, or \
                         give processing.dem a DEM file"
                    ),
                ));
            }
            if name == "flat" {
                (DemSource::Flat, HeightField::Flat)
            } else {
                (DemSource::Scene, scene.topography.clone())
            }
        }
        path => {
            let grid = load_grid(
                path,
                &SourceKeys {
                    source_key: "processing.dem",
                    prefix: "processing.dem_",
                    origin_m: pr.dem_origin_m,
                    pixel_m: pr.dem_pixel_m,
                    height_scale_m: pr.dem_height_scale_m,
                    height_offset_m: pr.dem_height_offset_m,
                },
            )
            .map_err(|e| {
                if e.key == "processing.dem" && !path.contains('.') {
                    SceneError::new(
                        e.key,
                        format!("'{path}' is not a DEM: use flat, scene or a .npy/.png file"),
                    )
                } else {
                    e
                }
            })?;
            let field = HeightField::Grid(grid);
            check_below_platform(&field, scene, "processing.dem")?;
            (DemSource::File(path.to_string()), field)
        }
    };
    let std_m = pr.dem_error_std_m.unwrap_or(0.0);
    if !(std_m.is_finite() && (0.0..=1000.0).contains(&std_m)) {
        return Err(SceneError::new(
            "processing.dem_error_std_m",
            format!("is {std_m}: give a standard deviation from 0 to 1000 m"),
        ));
    }
    let corr_m = pr
        .dem_error_correlation_m
        .unwrap_or(DEFAULT_ERROR_CORRELATION_M);
    if !(corr_m.is_finite() && (50.0..=1e5).contains(&corr_m)) {
        return Err(SceneError::new(
            "processing.dem_error_correlation_m",
            format!("is {corr_m}: give a correlation length from 50 m to 100 km (200 is usual)"),
        ));
    }
    let error = (std_m > 0.0).then(|| Arc::new(error_grid(scene, std_m, corr_m)));
    if (!field.is_flat() || error.is_some())
        && let Some(s) = scene.strategies.iter().find(|s| s.ends_with("/ffbp"))
    {
        return Err(SceneError::new(
            "processing.dem",
            format!(
                "is not flat, but strategy '{s}' uses ffbp, whose subimages lie on flat ground \
                 lines: use bp (exact backprojection onto the DEM), or processing.dem = \"flat\""
            ),
        ));
    }
    Ok(Dem {
        source,
        field: Arc::new(field),
        error_std_m: std_m,
        error_correlation_m: corr_m,
        error,
    })
}
