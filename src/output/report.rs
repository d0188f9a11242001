//! # `report.json` and `report.md`
//!
//! `report.json` and `report.md`.
//!
//! `report.json` is the product's API; its names are fixed (README, "Reading the report"):
//! top level `scene`, `theory`, `strategies`, `timings_s`; per strategy `name`, `targets`,
//! `entropy`, `contrast`; per target the metrics of [`crate::quality::TargetQuality`]. A value
//! that could not be measured is `null`, never a made-up number, and the target's `status` and
//! `reason` say why. With navigation sensors, `geostar` sets GEOSTAR's fixes against their
//! predicted error ([`GeostarReport`]).

use super::{OutputError, write_atomic};
use crate::focus::ImageGrid;
use crate::pipeline::RunResult;
use crate::quality::autofocus::AutofocusReport;
use crate::quality::{TargetQuality, TargetStatus, Theory};
use crate::scene::{AntennaSteering, Focuser, MocoOrder, Scene};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub sarmoco_version: String,
    pub scene: SceneSummary,
    pub theory: Theory,
    pub strategies: Vec<StrategyReport>,
    /// GEOSTAR's fixes: measured against predicted error (scenes with sensors only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geostar: Option<GeostarReport>,
    pub timings_s: BTreeMap<String, f64>,
}

/// A pair of per-axis values in the local frame, m; `null` when not finite.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct XyReport {
    pub x: Option<f64>,
    pub y: Option<f64>,
}

impl XyReport {
    pub fn new([x, y]: [f64; 2]) -> Self {
        Self {
            x: finite(x),
            y: finite(y),
        }
    }
}

/// A GEOSTAR fix the ground station dropped.
#[derive(Debug, Clone, Serialize)]
pub struct FailedFixReport {
    pub t_s: f64,
    pub reason: String,
}

/// GEOSTAR's fixes at their own epochs (before any interpolation to the pulses): the
/// predicted 1σ next to the measured RMS error, per local axis.
#[derive(Debug, Clone, Serialize)]
pub struct GeostarReport {
    /// `position` (white noise on x, y) or `rdss` (two-satellite ranging, `sensors::rdss`).
    pub model: String,
    /// `sqrt(variance_m2)` (`position`), or the RMS over the fixes of the linearised 1σ from
    /// ranging and altimeter noise (`rdss`).
    pub geostar_predicted_std_m: XyReport,
    /// RMS of fix − true antenna at the fix epochs.
    pub geostar_rms_error_m: XyReport,
    pub predicted_xy_correlation: Option<f64>,
    pub measured_xy_correlation: Option<f64>,
    pub fixes: usize,
    pub failed_fixes: usize,
    pub failures: Vec<FailedFixReport>,
}

impl GeostarReport {
    pub fn new(g: &crate::sensors::GeostarSummary) -> Self {
        Self {
            model: g.model.to_string(),
            geostar_predicted_std_m: XyReport::new(g.predicted_std_m),
            geostar_rms_error_m: XyReport::new(g.rms_error_m),
            predicted_xy_correlation: finite(g.predicted_correlation),
            measured_xy_correlation: finite(g.measured_correlation),
            fixes: g.fixes,
            failed_fixes: g.failed.len(),
            failures: g
                .failed
                .iter()
                .map(|f| FailedFixReport {
                    t_s: f.t_s,
                    reason: f.reason.clone(),
                })
                .collect(),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct SceneSummary {
    pub name: String,
    pub seed: u64,
    pub carrier_hz: f64,
    pub wavelength_m: f64,
    pub bandwidth_hz: f64,
    pub sample_rate_hz: f64,
    pub pulse_len_s: f64,
    pub prf_hz: f64,
    pub antenna_length_m: f64,
    /// `radar.squint_deg`, the mounting squint of the beam centre, forward positive; absent
    /// at broadside (0), so broadside reports are unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub squint_deg: Option<f64>,
    /// `radar.antenna_steering` where it is not the default `"zero-doppler"` (so reports of
    /// yaw-steered scenes are unchanged): `"body"`, the beam fixed to the airframe.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub antenna_steering: Option<&'static str>,
    pub speed_mps: f64,
    pub altitude_m: f64,
    pub duration_s: f64,
    pub near_range_m: f64,
    pub far_range_m: f64,
    pub reference_range_m: f64,
    pub azimuth_band_hz: f64,
    pub range_window: String,
    pub azimuth_window: String,
    pub moco: String,
    /// The processor's DEM (`processing.dem`, with its error if any).
    pub dem: String,
    pub focuser: String,
    pub rcmc_taps: usize,
    pub src: bool,
    pub upsample: usize,
    pub n_pulses: usize,
    pub n_range_samples: usize,
    /// `noise.snr_db`: the raw per-sample SNR of a unit target; `null` without noise.
    pub snr_db: Option<f64>,
    /// `processing.azimuth_qpe_rad`: the injected azimuth QPE at the band edges, rad.
    pub azimuth_qpe_rad: f64,
    /// `processing.azimuth_phase_error*`, e.g. `"quadratic, 3.1416 rad"`; absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_phase_error: Option<String>,
    /// The defocus rules of `[quality]`.
    pub quality: QualityRulesSummary,
    pub targets: Vec<TargetSummary>,
}

/// The `[quality]` settings a report was scored with.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct QualityRulesSummary {
    pub irw_tolerance: f64,
    pub mainlobe_tolerance: f64,
    pub pslr_below_theory_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TargetSummary {
    pub name: String,
    pub position_m: [f64; 3],
    pub amplitude: f64,
    pub slant_range_m: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct StrategyReport {
    pub name: String,
    /// RMS navigation error of the strategy's track against the truth at the pulse times.
    pub nav_rms_error_m: NavRmsReport,
    /// With `[attitude]` only: the attitude RMS error per axis and the lever arm's LOS
    /// contribution (`fusion::AttitudeError`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attitude_error: Option<AttitudeErrorReport>,
    /// `null` when not finite (an image without energy), never a made-up number.
    pub entropy: Option<f64>,
    pub contrast: Option<f64>,
    /// The image's measured noise floor, dB in its own scale (`null` for an image with no
    /// formed pixel); each target's `image_snr_db` is its peak over it.
    pub noise_floor_db: Option<f64>,
    pub image_grid: ImageGrid,
    pub targets: Vec<TargetQuality>,
    pub files: BTreeMap<String, String>,
    /// What autofocus estimated, for `+pga`, `+md` and `+me` strategies only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub autofocus: Option<AutofocusReport>,
    /// Scenes with surfaces: the image-domain scores against `reference`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub image_quality: Option<super::image_quality::ImageQualityReport>,
    /// The Doppler centroid the image was processed about (mode, value used and, for
    /// `"estimate"`, the estimate per range and azimuth block), when `processing.doppler_centroid`
    /// is not the default: a default report is the one of before the key.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub doppler_centroid_hz: Option<crate::focus::doppler_centroid::CentroidUsed>,
}

/// A strategy's attitude error: RMS of estimate − truth per axis over the pulses, rad, and
/// the RMS LOS error at the reference range the lever arm alone contributes, m; `null` when
/// not finite.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct AttitudeErrorReport {
    pub roll_rms_rad: Option<f64>,
    pub pitch_rms_rad: Option<f64>,
    pub yaw_rms_rad: Option<f64>,
    pub lever_arm_los_rms_m: Option<f64>,
}

impl AttitudeErrorReport {
    pub fn new(e: &crate::fusion::AttitudeError) -> Self {
        Self {
            roll_rms_rad: finite(e.rms_rad[0]),
            pitch_rms_rad: finite(e.rms_rad[1]),
            yaw_rms_rad: finite(e.rms_rad[2]),
            lever_arm_los_rms_m: finite(e.lever_arm_los_rms_m),
        }
    }
}

/// Per-axis RMS navigation error and the LOS error at the reference range, m; `null` when
/// not finite.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct NavRmsReport {
    pub x: Option<f64>,
    pub y: Option<f64>,
    pub z: Option<f64>,
    pub los: Option<f64>,
}

pub fn moco_name(m: MocoOrder) -> &'static str {
    match m {
        MocoOrder::None => "none",
        MocoOrder::First => "first",
        MocoOrder::Second => "second",
        MocoOrder::Sata => "sata",
    }
}

pub fn focuser_name(f: Focuser) -> &'static str {
    f.name()
}

pub fn scene_summary(scene: &Scene) -> SceneSummary {
    let grid = scene.data_grid();
    SceneSummary {
        name: scene.name.clone(),
        seed: scene.seed,
        carrier_hz: scene.radar.carrier_hz,
        wavelength_m: scene.radar.wavelength_m(),
        bandwidth_hz: scene.radar.bandwidth_hz,
        sample_rate_hz: scene.radar.sample_rate_hz,
        pulse_len_s: scene.radar.pulse_len_s,
        prf_hz: scene.radar.prf_hz,
        antenna_length_m: scene.radar.antenna_length_m,
        squint_deg: (scene.radar.squint_deg != 0.0).then_some(scene.radar.squint_deg),
        antenna_steering: (scene.radar.antenna_steering != AntennaSteering::ZeroDoppler)
            .then(|| scene.radar.antenna_steering.name()),
        speed_mps: scene.platform.speed_mps,
        altitude_m: scene.platform.altitude_m,
        duration_s: scene.platform.duration_s,
        near_range_m: scene.swath.near_range_m,
        far_range_m: scene.swath.far_range_m,
        reference_range_m: scene.swath.reference_range_m(),
        azimuth_band_hz: scene.azimuth_band_hz(),
        range_window: scene.processing.range_window.to_string(),
        azimuth_window: scene.processing.azimuth_window.to_string(),
        moco: moco_name(scene.processing.moco).to_string(),
        dem: scene.processing.dem.describe(),
        focuser: scene
            .processing
            .focusers
            .iter()
            .map(|&f| focuser_name(f))
            .collect::<Vec<_>>()
            .join(","),
        rcmc_taps: scene.processing.rcmc_taps,
        src: scene.processing.src,
        upsample: scene.processing.upsample,
        n_pulses: grid.n_az,
        n_range_samples: grid.n_rg,
        snr_db: scene.noise.snr_db,
        azimuth_qpe_rad: scene.processing.azimuth_qpe_rad,
        azimuth_phase_error: injection_summary(scene),
        quality: QualityRulesSummary {
            irw_tolerance: scene.quality.irw_tolerance,
            mainlobe_tolerance: scene.quality.mainlobe_tolerance,
            pslr_below_theory_db: scene.quality.pslr_below_theory_db,
        },
        targets: scene
            .targets
            .iter()
            .map(|t| TargetSummary {
                name: t.name.clone(),
                position_m: t.position_m,
                amplitude: t.amplitude,
                slant_range_m: scene.closest_range_m(t),
            })
            .collect(),
    }
}

/// Builds the report. `files` maps strategy name → (kind → file name) of what was written.
pub fn build(
    scene: &Scene,
    result: &RunResult,
    files: &BTreeMap<String, BTreeMap<String, String>>,
    extra_timings_s: &[(String, f64)],
) -> Report {
    let mut timings_s: BTreeMap<String, f64> = result.timings_s.iter().cloned().collect();
    for (k, v) in extra_timings_s {
        *timings_s.entry(k.clone()).or_insert(0.0) += v;
    }
    Report {
        sarmoco_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: scene_summary(scene),
        theory: result.theory,
        strategies: result
            .strategies
            .iter()
            .enumerate()
            .map(|(i, s)| StrategyReport {
                name: s.name.clone(),
                nav_rms_error_m: NavRmsReport {
                    x: finite(s.nav_rms.x),
                    y: finite(s.nav_rms.y),
                    z: finite(s.nav_rms.z),
                    los: finite(s.nav_rms.los),
                },
                attitude_error: s.attitude_error.as_ref().map(AttitudeErrorReport::new),
                entropy: finite(s.entropy),
                contrast: finite(s.contrast),
                noise_floor_db: s.noise_floor_db,
                image_grid: s.slc.grid,
                targets: s.measurements.iter().map(|m| m.quality.clone()).collect(),
                files: files.get(&s.name).cloned().unwrap_or_default(),
                autofocus: s.autofocus.clone(),
                image_quality: super::image_quality::for_strategy(scene, result, i),
                doppler_centroid_hz: (scene.processing.doppler_centroid
                    != crate::scene::DopplerCentroid::default_for(&scene.radar))
                .then(|| s.doppler_centroid.clone()),
            })
            .collect(),
        geostar: result.geostar.as_ref().map(GeostarReport::new),
        timings_s,
    }
}

/// A measured number, or `None` (`null` in JSON, "—" in Markdown) when it is not finite: a
/// report never holds NaN or infinity, and never a made-up zero in their place.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

pub fn write_json(path: &Path, report: &Report) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(report).map_err(|e| OutputError::new(path, e))?;
    write_atomic(path, format!("{text}\n").as_bytes())
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => "—".to_string(),
    }
}

fn status_name(s: TargetStatus) -> &'static str {
    match s {
        TargetStatus::Ok => "ok",
        TargetStatus::Defocused => "defocused",
        TargetStatus::Unmeasurable => "unmeasurable",
    }
}

/// The human-readable report: theory, then every strategy's targets next to it, then a
/// strategy × target comparison of the headline metrics.
pub fn markdown(report: &Report) -> String {
    let s = &report.scene;
    let t = &report.theory;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# sarmoco report: scene `{}` (seed {})\n",
        s.name, s.seed
    );
    let _ = writeln!(md, "{}\n", radar_line(s));
    let _ = writeln!(
        md,
        "Theory (from the actual spectral weighting; azimuth includes the two-way antenna \
         pattern over the processed band {:.1} Hz):\n",
        s.azimuth_band_hz
    );
    let _ = writeln!(
        md,
        "| axis | IRW (m) | main lobe, null to null (m) | PSLR (dB) | ISLR (dB) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    let _ = writeln!(
        md,
        "| range | {:.4} | {:.4} | {:.2} | {:.2} |",
        t.irw_range_m, t.mainlobe_width_range_m, t.pslr_range_db, t.islr_range_db
    );
    let _ = writeln!(
        md,
        "| azimuth | {:.4} | {:.4} | {:.2} | {:.2} |\n",
        t.irw_azimuth_m, t.mainlobe_width_azimuth_m, t.pslr_azimuth_db, t.islr_azimuth_db
    );
    let _ = writeln!(
        md,
        "A target is reported defocused (PSLR and ISLR withheld) when its IRW is more than {:.0} % \
         or its main lobe more than {:.0} % wider than theory, its PSLR more than {} dB below \
         theory, or its 2-D ISLR above 0 dB. Predicted noise floor: {} dB (image scale).\n",
        100.0 * s.quality.irw_tolerance,
        100.0 * s.quality.mainlobe_tolerance,
        s.quality.pslr_below_theory_db,
        fmt_opt(t.noise_floor_db, 2)
    );
    if let Some(g) = &report.geostar {
        let _ = writeln!(
            md,
            "GEOSTAR (`{}` model) at its {} fixes{}: predicted 1σ x {} m, y {} m (x–y \
             correlation {}); measured RMS error x {} m, y {} m (correlation {}).\n",
            g.model,
            g.fixes,
            if g.failed_fixes > 0 {
                format!(" ({} dropped: {})", g.failed_fixes, g.failures[0].reason)
            } else {
                String::new()
            },
            fmt_opt(g.geostar_predicted_std_m.x, 3),
            fmt_opt(g.geostar_predicted_std_m.y, 3),
            fmt_opt(g.predicted_xy_correlation, 3),
            fmt_opt(g.geostar_rms_error_m.x, 3),
            fmt_opt(g.geostar_rms_error_m.y, 3),
            fmt_opt(g.measured_xy_correlation, 3),
        );
    }
    for st in &report.strategies {
        let n = &st.nav_rms_error_m;
        let _ = writeln!(
            md,
            "## Strategy `{}`\n\nentropy {}, contrast {}, noise floor {} dB; navigation RMS \
             error x {} m, y {} m, z {} m, LOS at the reference range {} m\n",
            st.name,
            fmt_opt(st.entropy, 4),
            fmt_opt(st.contrast, 3),
            fmt_opt(st.noise_floor_db, 2),
            fmt_opt(n.x, 3),
            fmt_opt(n.y, 3),
            fmt_opt(n.z, 3),
            fmt_opt(n.los, 3)
        );
        if let Some(a) = &st.attitude_error {
            let _ = writeln!(
                md,
                "attitude RMS error roll {} mrad, pitch {} mrad, yaw {} mrad; lever arm's LOS \
                 error {} mm RMS\n",
                fmt_opt(a.roll_rms_rad.map(|v| v * 1e3), 3),
                fmt_opt(a.pitch_rms_rad.map(|v| v * 1e3), 3),
                fmt_opt(a.yaw_rms_rad.map(|v| v * 1e3), 3),
                fmt_opt(a.lever_arm_los_rms_m.map(|v| v * 1e3), 3)
            );
        }
        let _ = writeln!(
            md,
            "| target | status | IRW rg (m) | IRW az (m) | main lobe rg (m) | main lobe az (m) | \
             PSLR rg (dB) | PSLR az (dB) | ISLR rg (dB) | ISLR az (dB) | ISLR 2-D (dB) | \
             offset az (m) | offset rg (m) | peak (dB) | peak loss (dB) | SNR (dB) |"
        );
        let _ = writeln!(
            md,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        let _ = writeln!(
            md,
            "| *theory* | | {:.4} | {:.4} | {:.4} | {:.4} | {:.2} | {:.2} | {:.2} | {:.2} | | 0 | 0 \
             | | 0 | |",
            t.irw_range_m,
            t.irw_azimuth_m,
            t.mainlobe_width_range_m,
            t.mainlobe_width_azimuth_m,
            t.pslr_range_db,
            t.pslr_azimuth_db,
            t.islr_range_db,
            t.islr_azimuth_db
        );
        for q in &st.targets {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                q.name,
                status_name(q.status),
                fmt_opt(q.irw_range_m, 4),
                fmt_opt(q.irw_azimuth_m, 4),
                fmt_opt(q.mainlobe_range_m, 4),
                fmt_opt(q.mainlobe_azimuth_m, 4),
                fmt_opt(q.pslr_range_db, 2),
                fmt_opt(q.pslr_azimuth_db, 2),
                fmt_opt(q.islr_range_db, 2),
                fmt_opt(q.islr_azimuth_db, 2),
                fmt_opt(q.islr_2d_db, 2),
                fmt_opt(q.peak_offset_azimuth_m, 3),
                fmt_opt(q.peak_offset_range_m, 3),
                fmt_opt(q.peak_db, 2),
                fmt_opt(q.peak_loss_db, 2),
                fmt_opt(q.image_snr_db, 1),
            );
        }
        let notes: Vec<String> = st
            .targets
            .iter()
            .filter_map(|q| q.reason.as_ref().map(|r| format!("- `{}`: {r}", q.name)))
            .collect();
        if !notes.is_empty() {
            let _ = writeln!(md, "\n{}", notes.join("\n"));
        }
        md.push_str(&super::residual_table::markdown(
            &st.targets,
            &report.scene.dem,
        ));
        if let Some(d) = &st.doppler_centroid_hz {
            md.push_str(&centroid_line(d));
        }
        if let Some(a) = &st.autofocus {
            let _ = writeln!(
                md,
                "\nAutofocus ({}): {} iteration(s){}, {} scatterers, {:.2} s; true residual phase \
                 RMS {:.3} rad, after correction {:.3} rad (constant and linear term per \
                 covered stretch removed: autofocus cannot observe them).",
                a.method,
                a.iterations,
                if a.converged { ", converged" } else { "" },
                a.scatterers,
                a.seconds,
                a.true_residual_rms_rad,
                a.corrected_residual_rms_rad
            );
        }
        md.push('\n');
    }
    if report.strategies.len() > 1 {
        let names: Vec<&str> = report.strategies[0]
            .targets
            .iter()
            .map(|q| q.name.as_str())
            .collect();
        let _ = writeln!(
            md,
            "## Strategies side by side: azimuth IRW (m) / azimuth peak offset (m) / peak loss (dB) \
             / status\n"
        );
        let _ = writeln!(md, "| strategy | {} |", names.join(" | "));
        let _ = writeln!(md, "|---|{}", "---|".repeat(names.len()));
        for st in &report.strategies {
            let cells: Vec<String> = st
                .targets
                .iter()
                .map(|q| {
                    format!(
                        "{} / {} / {} / {}",
                        fmt_opt(q.irw_azimuth_m, 3),
                        fmt_opt(q.peak_offset_azimuth_m, 2),
                        fmt_opt(q.peak_loss_db, 2),
                        status_name(q.status)
                    )
                })
                .collect();
            let _ = writeln!(md, "| `{}` | {} |", st.name, cells.join(" | "));
        }
        md.push('\n');
    }
    md.push_str(&super::autofocus_table::markdown(report));
    let _ = writeln!(md, "## Timings (s)\n");
    for (k, v) in &report.timings_s {
        if k == "bp_pixel_pulses" || k == "echo_scatterer_pulses" {
            // A count (pixel-pulse or illuminated scatterer-pulse pairs), not seconds.
            let _ = writeln!(md, "- {k}: {v:.4e} pairs");
        } else {
            let _ = writeln!(md, "- {k}: {v:.3}");
        }
    }
    md
}

/// The report's line on the Doppler centroid an image was processed about.
fn centroid_line(d: &crate::focus::doppler_centroid::CentroidUsed) -> String {
    let mut line = format!(
        "\nDoppler centroid (`{}`): processed about {:.2} Hz",
        d.mode, d.used_hz
    );
    if let Some(e) = &d.estimate {
        let blocks: Vec<String> = e
            .range_blocks
            .iter()
            .map(|b| format!("{:.0} m: {}", b.range_m, fmt_opt(b.hz, 2)))
            .collect();
        let _ = write!(
            line,
            "; ACCC {:.2} Hz + {} PRF (ambiguity from the nominal {:.2} Hz), coefficient {:.3}; \
             per range block (Hz): {}",
            e.fractional_hz,
            e.ambiguity,
            e.nominal_hz,
            e.coefficient,
            blocks.join(", ")
        );
    }
    line.push_str(".\n");
    line
}

pub fn write_markdown(path: &Path, report: &Report) -> Result<(), OutputError> {
    write_atomic(path, markdown(report).as_bytes())
}

/// report.md's line of radar, platform and processing settings (the squint and the antenna
/// steering only when they are not the defaults, so default reports are unchanged).
fn radar_line(s: &SceneSummary) -> String {
    format!(
        "X = {:.3} GHz, B = {:.1} MHz, fs = {:.1} MHz, PRF = {} Hz{}, v = {} m/s, H = {} m, \
         {} pulses × {} samples; windows range `{}`, azimuth `{}`; MoCo `{}`, focuser `{}`.",
        s.carrier_hz / 1e9,
        s.bandwidth_hz / 1e6,
        s.sample_rate_hz / 1e6,
        s.prf_hz,
        s.squint_deg
            .map_or(String::new(), |q| format!(", squint {q}°"))
            + &s.antenna_steering
                .map_or(String::new(), |a| format!(", antenna steering `{a}`")),
        s.speed_mps,
        s.altitude_m,
        s.n_pulses,
        s.n_range_samples,
        s.range_window,
        s.azimuth_window,
        s.moco,
        s.focuser
    )
}

/// `processing.azimuth_phase_error*` in words, `None` without injection.
fn injection_summary(scene: &Scene) -> Option<String> {
    use crate::scene::PhaseErrorKind;
    let inj = &scene.processing.azimuth_phase_error;
    match inj.kind {
        PhaseErrorKind::None => None,
        PhaseErrorKind::Sinusoid => Some(format!(
            "sinusoid, {} rad, {} cycles per aperture",
            inj.amplitude_rad, inj.cycles_per_aperture
        )),
        k => Some(format!("{}, {} rad", k.name(), inj.amplitude_rad)),
    }
}

#[cfg(test)]
mod tests;
