//! # The scene file as written
//!
//! The scene file as written (TOML), before validation. Every key is public interface: the
//! names here are the names users write. Optional keys carry their defaults in
//! `scene::validate`, which is the only place that turns these into a [`super::Scene`].

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub name: Option<String>,
    pub seed: Option<u64>,
    /// Strategies to run, e.g. `["none", "imu", "imu+geostar", "truth"]`.
    pub strategies: Option<Vec<String>>,
    pub radar: RawRadar,
    pub platform: RawPlatform,
    pub swath: RawSwath,
    #[serde(default)]
    pub processing: RawProcessing,
    #[serde(default)]
    pub noise: RawNoise,
    #[serde(default)]
    pub quality: RawQuality,
    pub motion: Option<RawMotion>,
    pub attitude: Option<RawAttitude>,
    pub imu: Option<RawImu>,
    pub geostar: Option<RawGeostar>,
    pub altimeter: Option<RawAltimeter>,
    pub geo: Option<RawGeo>,
    #[serde(default)]
    pub fusion: RawFusion,
    #[serde(default)]
    pub targets: Vec<RawTarget>,
    #[serde(default)]
    pub surfaces: Vec<super::surface::RawSurface>,
    #[serde(default)]
    pub echo: super::surface::RawEchoSettings,
    pub topography: Option<super::topography::RawTopography>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRadar {
    pub carrier_hz: f64,
    pub bandwidth_hz: f64,
    pub sample_rate_hz: f64,
    pub pulse_len_s: f64,
    pub prf_hz: f64,
    pub antenna_length_m: f64,
    pub allow_azimuth_aliasing: Option<bool>,
    pub squint_deg: Option<f64>,
    pub antenna_steering: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlatform {
    pub speed_mps: f64,
    pub altitude_m: f64,
    pub duration_s: f64,
    /// The APC from the navigation reference point, body frame `[x, y, z]`, m.
    pub lever_arm_m: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSwath {
    pub near_range_m: f64,
    pub far_range_m: f64,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProcessing {
    pub range_window: Option<String>,
    pub azimuth_window: Option<String>,
    pub range_filter: Option<String>,
    pub upsample: Option<i64>,
    pub rcmc_taps: Option<i64>,
    pub moco: Option<String>,
    pub focuser: Option<String>,
    pub src: Option<bool>,
    pub chip_size: Option<i64>,
    pub search_azimuth_m: Option<f64>,
    pub search_range_m: Option<f64>,
    pub bp_region: Option<String>,
    pub bp_chip_azimuth_m: Option<f64>,
    pub bp_chip_range_m: Option<f64>,
    pub azimuth_qpe_rad: Option<f64>,
    /// `"estimate"`, `"zero"` or a number in Hz.
    pub doppler_centroid: Option<toml::Value>,
    pub azimuth_phase_error: Option<String>,
    pub azimuth_phase_error_rad: Option<f64>,
    pub azimuth_phase_error_cycles: Option<f64>,
    pub map_drift_subapertures: Option<i64>,
    pub dem: Option<String>,
    pub dem_origin_m: Option<[f64; 2]>,
    pub dem_pixel_m: Option<[f64; 2]>,
    pub dem_height_scale_m: Option<f64>,
    pub dem_height_offset_m: Option<f64>,
    pub dem_error_std_m: Option<f64>,
    pub dem_error_correlation_m: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawQuality {
    pub irw_tolerance: Option<f64>,
    pub mainlobe_tolerance: Option<f64>,
    pub pslr_below_theory_db: Option<f64>,
    /// Extended scenes: the coherence window `[azimuth, range]`, pixels.
    pub coherence_window: Option<[i64; 2]>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNoise {
    pub snr_db: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSinusoid {
    pub amplitude_m: f64,
    pub frequency_hz: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMotion {
    #[serde(default)]
    pub cross_track: Vec<RawSinusoid>,
    #[serde(default)]
    pub along_track: Vec<RawSinusoid>,
    #[serde(default)]
    pub vertical: Vec<RawSinusoid>,
    /// Coloured (first-order Gauss-Markov) turbulence per axis, 1σ in metres.
    pub turbulence_std_m: Option<[f64; 3]>,
    pub turbulence_correlation_s: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAngleSinusoid {
    pub amplitude_rad: f64,
    pub frequency_hz: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

/// `[attitude]`: roll, pitch and yaw of the body (`scene::attitude`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAttitude {
    #[serde(default)]
    pub roll: Vec<RawAngleSinusoid>,
    #[serde(default)]
    pub pitch: Vec<RawAngleSinusoid>,
    #[serde(default)]
    pub yaw: Vec<RawAngleSinusoid>,
    /// Second-order Gauss-Markov turbulence per axis (roll, pitch, yaw), 1σ in rad.
    pub turbulence_std_rad: Option<[f64; 3]>,
    pub turbulence_correlation_s: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawImu {
    pub rate_hz: f64,
    pub systematic_cross_track_m: Option<Vec<f64>>,
    pub systematic_along_track_m: Option<Vec<f64>>,
    pub systematic_vertical_m: Option<Vec<f64>>,
    pub random_std_m: Option<f64>,
    pub random_kind: Option<String>,
    pub random_correlation_s: Option<f64>,
    /// `"polynomial"` (default) or `"inertial"`.
    pub model: Option<String>,
    /// `"navigation"`, `"tactical"` or `"consumer"`: a preset of the inertial keys below.
    pub grade: Option<String>,
    /// The inertial model's per-axis errors `[x, y, z]`, each overriding the grade's value.
    pub accel_bias_ug: Option<Vec<f64>>,
    pub accel_scale_factor_ppm: Option<Vec<f64>>,
    pub accel_vrw_mps_per_rth: Option<Vec<f64>>,
    pub gyro_bias_deg_per_h: Option<Vec<f64>>,
    pub gyro_arw_deg_per_rth: Option<Vec<f64>>,
    pub initial_attitude_error_deg: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeostar {
    pub rate_hz: f64,
    /// Required by the `position` model, ignored by `rdss`.
    pub variance_m2: Option<f64>,
    /// `"position"` (default) or `"rdss"`.
    pub model: Option<String>,
    pub range_std_m: Option<f64>,
    pub ephemeris_std_m: Option<f64>,
    pub satellite_lon_deg: Option<Vec<f64>>,
    pub station_lat_deg: Option<f64>,
    pub station_lon_deg: Option<f64>,
    pub station_height_m: Option<f64>,
}

/// The scene's geographic origin (used by `geostar.model = "rdss"`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeo {
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    pub height_m: Option<f64>,
    pub heading_deg: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAltimeter {
    pub rate_hz: f64,
    pub std_m: f64,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFusion {
    pub degree: Option<i64>,
    /// The test hook `"estimated"` (default) or `"level"` (`scene::attitude`).
    pub lever_arm_attitude: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTarget {
    pub name: Option<String>,
    pub position_m: [f64; 3],
    pub amplitude: Option<f64>,
    /// Put the target on `[topography]`: its z becomes the terrain height at (x, y).
    pub on_terrain: Option<bool>,
}
