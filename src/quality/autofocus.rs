//! # Autofocus scored against the truth
//!
//! An autofocus method ([`crate::focus::autofocus`]) estimates the residual phase error from
//! the image alone. Here, after the fact and for the report only, its estimate is set beside
//! the **true** residual phase the data carry: that of MoCo for a broadside target at the
//! reference range, `−4π/λ [Δr(t; P) − Δr(t; P̂)]` (the same `Δr` as [`crate::moco`]), `P` the
//! true and `P̂` the estimated track, plus the phase injected into the echo by the test hook
//! ([`crate::scene::injection`], 0 unless set). Both series have their constant and linear term
//! removed per covered stretch (what no method can observe: a linear phase only moves the
//! targets). Then
//!
//! - `true_residual_rms_rad`: the RMS of the detrended true residual: before autofocus;
//! - `corrected_residual_rms_rad`: the RMS of (true residual − estimate), detrended: what the
//!   image still carries after the correction `exp(−jφ̂)`.
//!
//! Both RMS are over the method's covered stretches (where its scatterers see slow time).

use crate::focus::autofocus::AutofocusEstimate;
use crate::moco::los_error_m;
use crate::numerics::series::{detrend, stretches};
use crate::scene::{Autofocus, Scene};
use crate::trajectory::{Track, nominal_position_m};
use serde::Serialize;
use std::f64::consts::PI;

/// Most points per series in the report.
pub const REPORT_MAX_POINTS: usize = 2000;

/// What autofocus estimated; reported per autofocus strategy (`report.json`, `autofocus`).
#[derive(Debug, Clone, Serialize)]
pub struct AutofocusReport {
    /// `pga`, `md` or `me`.
    pub method: String,
    /// What the method does, in a sentence.
    pub description: String,
    /// Iterations run (PGA and map-drift loops; minimum entropy's L-BFGS iterations).
    pub iterations: usize,
    /// Whether the method's own stopping rule was met.
    pub converged: bool,
    /// Per iteration: the RMS of the update over the covered stretches, rad (PGA, map drift);
    /// the image entropy at the start and after each stage (minimum entropy).
    pub update_rms_rad: Vec<f64>,
    /// Scatterers used in the last iteration (minimum entropy: range bins).
    pub scatterers: usize,
    /// Wall time of the method, s.
    pub seconds: f64,
    /// Connected stretches of slow time the scatterers cover, `[start, end]` in s.
    pub segments_s: Vec<[f64; 2]>,
    /// What autofocus cannot observe, and how both series were treated for it.
    pub note: String,
    /// Slow time of the series below, s (covered stretches only, decimated).
    pub t_s: Vec<f64>,
    /// The estimated phase error `φ̂(t)`, constant and linear term per stretch removed, rad.
    pub estimated_phase_rad: Vec<f64>,
    /// The true residual phase (MoCo's plus any injected), likewise detrended per stretch, rad.
    pub true_residual_phase_rad: Vec<f64>,
    /// RMS of the true residual (detrended) before autofocus, rad.
    pub true_residual_rms_rad: f64,
    /// RMS of (true residual − estimate) over the covered stretches: what is left after the
    /// correction, rad.
    pub corrected_residual_rms_rad: f64,
}

/// One sentence per method, for the report.
pub fn description(method: Autofocus) -> &'static str {
    match method {
        Autofocus::None => "no autofocus",
        Autofocus::Pga => {
            "stripmap phase gradient autofocus: blockwise scatterer selection (one per 2-D \
             neighbourhood, range bins by energy), centre shift, one window from the summed \
             intensities' contiguous -10 dB extent, dechirped phase history, ML \
             phase-difference kernel with per-scatterer linear terms estimated jointly, \
             correction in slow time, an update kept only if it lowers the image entropy"
        }
        Autofocus::MapDrift => {
            "multi-aperture map drift: overlapping slow-time subapertures, the azimuth \
             misregistration of neighbouring subaperture images (intensity cross-correlation \
             over the selected range bins) gives the change of the phase gradient, integrated \
             twice; iterated, correction in slow time"
        }
        Autofocus::MinimumEntropy => {
            "minimum entropy: the phase as a cubic B-spline in slow time (knots an aperture/2 \
             apart, then an aperture/12), chosen by L-BFGS (argmin) with the exact gradient to \
             minimise the entropy of the selected range bins, correction in slow time"
        }
    }
}

/// The true residual phase per pulse (module docs): MoCo's at the reference range plus the
/// injected phase. `track` is the estimate MoCo used and `true_track` the true APC, both at
/// the pulse times.
pub fn true_residual_phase_rad(
    scene: &Scene,
    track: &Track,
    true_track: &Track,
) -> Result<Vec<f64>, String> {
    let n = true_track.position_m.len();
    if track.position_m.len() != n {
        return Err(format!(
            "autofocus: the estimated track has {} positions, the true track {n}",
            track.position_m.len()
        ));
    }
    let prf = scene.radar.prf_hz;
    let v = scene.platform.speed_mps;
    let h = scene.platform.altitude_m;
    let r_ref = scene.swath.reference_range_m();
    let k = 4.0 * PI / scene.radar.wavelength_m();
    Ok((0..n)
        .map(|i| {
            let t = i as f64 / prf;
            let nom = nominal_position_m(t, v, h);
            let p = true_track.position_m[i];
            -k * (los_error_m(&p, &nom, r_ref) - los_error_m(&track.position_m[i], &nom, r_ref))
                + scene.injected_phase_rad(t)
        })
        .collect())
}

/// The report: the estimate next to the true residual phase, both detrended per covered
/// stretch (module docs).
pub fn score(
    estimate: &AutofocusEstimate,
    scene: &Scene,
    track: &Track,
    true_track: &Track,
) -> Result<AutofocusReport, String> {
    let n = estimate.phase_rad.len();
    if true_track.position_m.len() != n {
        return Err(format!(
            "autofocus: the true track has {} positions, the image {n} rows",
            true_track.position_m.len()
        ));
    }
    let prf = scene.radar.prf_hz;
    let mut est = estimate.phase_rad.clone();
    let mut tru = true_residual_phase_rad(scene, track, true_track)?;
    let segments = stretches(&estimate.covered);
    let (mut ss_d, mut ss_t, mut count) = (0.0, 0.0, 0usize);
    for &(a, b) in &segments {
        detrend(&mut est[a..b]);
        detrend(&mut tru[a..b]);
        for i in a..b {
            ss_d += (tru[i] - est[i]).powi(2);
            ss_t += tru[i] * tru[i];
        }
        count += b - a;
    }
    let rms = |ss: f64| {
        if count > 0 {
            (ss / count as f64).sqrt()
        } else {
            0.0
        }
    };
    let idx: Vec<usize> = segments.iter().flat_map(|&(a, b)| a..b).collect();
    let step = idx.len().div_ceil(REPORT_MAX_POINTS).max(1);
    let picked: Vec<usize> = idx.iter().copied().step_by(step).collect();
    Ok(AutofocusReport {
        method: estimate.method.name().to_string(),
        description: description(estimate.method).to_string(),
        iterations: estimate.iterations,
        converged: estimate.converged,
        update_rms_rad: estimate.update_rms_rad.clone(),
        scatterers: estimate.scatterers,
        seconds: estimate.seconds,
        segments_s: segments
            .iter()
            .map(|&(a, b)| [a as f64 / prf, (b - 1) as f64 / prf])
            .collect(),
        note: "autofocus cannot observe a constant or a linear phase over a connected stretch \
               of coverage (a linear phase only moves targets): both series have them removed \
               per stretch by least squares; outside the stretches nothing is estimated"
            .to_string(),
        t_s: picked.iter().map(|&i| i as f64 / prf).collect(),
        estimated_phase_rad: picked.iter().map(|&i| est[i]).collect(),
        true_residual_phase_rad: picked.iter().map(|&i| tru[i]).collect(),
        true_residual_rms_rad: rms(ss_t),
        corrected_residual_rms_rad: rms(ss_d),
    })
}
