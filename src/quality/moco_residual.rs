//! # The MoCo residual predicted at each target, and what it does to the image
//!
//! Scoring knows the truth, so it can say what motion compensation left at every target: the
//! exact line-of-sight residual between the target's true geometry and what MoCo applied
//! (at the processor's DEM height, along the strategy's estimated track), as a phase
//! `ψ_k = (4π/λ) δr_k` over the pulses `k` whose main lobe (`|u| ≤ 1`) sees it:
//!
//! `δr_k = [|P(t_k) − T| − |P_nom(t_k) − T|] − a_k`,
//!
//! `P` the true track, `T` the target's true position. What was applied, `a_k`, depends on the
//! focuser and the MoCo order (MODEL.md §6, `moco`):
//! - frequency-domain focusers (RDA, CSA, ω-K): nothing (`none`), `Δr_ref(t_k)` (`first`), or
//!   `Δr(t_k; r_T)` (`second`) to the beam-centre DEM point of the target's range bin at each
//!   pulse, `C_k = (v t_k, y, h)` with `y² + (H − h)² = r_T²` on the DEM;
//! - SATA (`sata`) and backprojection (`bp`, `ffbp`): `|P̂ − X| − |P_nom − X|` to the DEM point
//!   `X` at the target's own zero-Doppler position `(x_T, r_T)`, what SATA approximates in
//!   subapertures and backprojection applies exactly (so their prediction leaves out SATA's
//!   interpolation error).
//!
//! A target on the DEM with the true track has `ψ = 0` in SATA and backprojection; on flat
//! ground with a flat DEM, `second` leaves the aperture-dependent `dy sin θ · φ²/2` (MODEL.md
//! §6); a target `Δz` above the DEM leaves the LOS-angle error of issue 18.
//!
//! **Reported** (`predicted_moco_residual_rad`): the RMS and the peak `|ψ|` over the aperture
//! after a least-squares fit of a constant and a line in `t` is removed (unweighted, over the
//! pulses with `|u| ≤ 1`): a constant does not defocus and a line only moves the target
//! (MODEL.md §9, "linear error").
//!
//! **Predicted response.** The azimuth response with the residual is, by stationary phase
//! (pulse `k` ↔ Doppler `2 v sin φ_k / λ`, Cumming & Wong §4), the sum
//! `R(Δx) = Σ_k w_k e^{j ψ_k} e^{j 4π sin φ_k Δx / λ}` with the processed weighting
//! `w_k = G(u_k) W_a(u_k / 2)` (the two-way pattern `sinc²(u)` times the azimuth window, as the
//! focusers weight it): its peak against `Σ w_k` is the predicted peak loss, and its −3 dB
//! width over that of `ψ = 0` the predicted IRW broadening (`predicted_peak_loss_db`,
//! `predicted_irw_azimuth_m`, the latter scaled to the theory's IRW). `R` is evaluated on a grid
//! of `IRW/64` about its peak, with the crossings interpolated linearly; the peak is searched
//! over ±50 m first, on an `IRW/4` grid.
//!
//! **Predicted PSLR** (`predicted_pslr_azimuth_db`): not from this `R`, whose pixels differ
//! from the target only by the flat linear phase, but from the exact response through the
//! processor's own pixels on its DEM ([`super::pixel_response`]), which on an along-track
//! slope differs from it in backprojection; with SATA in a frequency-domain focuser it is the
//! response of the target's own corrected echo (the flat IRF with the truth track). Only for targets that focused (`ok`): where the measured PSLR is
//! withheld, so is the predicted one.

use super::pixel_response::{PixelResponse, predicted_pslr_azimuth_db};
use super::{ImageGrid, QualityConfig, TargetQuality, TargetStatus};
use crate::moco::MocoGeometry;
use crate::numerics::sinc::sinc;
use crate::scene::{C_MPS, Focuser, MocoOrder, Scene, Target};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// `predicted_moco_residual_rad` of a target (module doc).
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct ResidualPhase {
    /// RMS of the residual phase over the aperture, constant and linear terms removed, rad.
    pub rms: f64,
    /// Its largest magnitude, rad.
    pub peak: f64,
}

/// The prediction at one target (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    pub residual: ResidualPhase,
    pub peak_loss_db: f64,
    /// The predicted IRW over that without residual (1 when focused).
    pub irw_ratio: f64,
}

/// The residual phase `ψ_k` at `target` over its aperture, with each pulse's weight and
/// `sin φ_k` (module doc): `(t_k, ψ_k, w_k, sin φ_k)`.
pub fn residual_phase(
    scene: &Scene,
    focuser: Focuser,
    geometry: &MocoGeometry,
    true_m: &[[f64; 3]],
    target: &Target,
) -> Vec<(f64, f64, f64, f64)> {
    let [x_t, _, _] = target.position_m;
    let r_t = scene.closest_range_m(target);
    let h = scene.platform.altitude_m;
    let lambda = scene.radar.wavelength_m();
    let u_per_sin = scene.radar.antenna_length_m / lambda;
    let dist = |a: &[f64; 3], b: &[f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let exact = matches!(focuser, Focuser::Backprojection | Focuser::Ffbp)
        || scene.processing.moco == MocoOrder::Sata;
    let dem_point = geometry
        .dem
        .ground_point(x_t, r_t, h)
        .map(|(y, z)| [x_t, y, z]);
    let window = &scene.processing.azimuth_window;
    let n = true_m.len().min(geometry.estimated_m.len());
    (0..n)
        .filter_map(|k| {
            let nominal = geometry.nominal_m(k);
            let sin_phi = (x_t - nominal[0]) / dist(&nominal, &target.position_m);
            // Off the (squinted) beam centre, as the echo's pattern (echo.rs, "Squint").
            let u = u_per_sin * (sin_phi - scene.radar.squint_sin());
            if u.abs() > 1.0 {
                return None;
            }
            let truth = dist(&true_m[k], &target.position_m) - dist(&nominal, &target.position_m);
            let applied = if exact {
                dem_point.map_or(0.0, |x| {
                    dist(&geometry.estimated_m[k], &x) - dist(&nominal, &x)
                })
            } else {
                match scene.processing.moco {
                    MocoOrder::None => 0.0,
                    MocoOrder::First => geometry.reference_los_error_m(k),
                    _ => geometry.los_error_m(k, r_t),
                }
            };
            let psi = 4.0 * PI * (truth - applied) / lambda;
            let w = sinc(u).powi(2) * window.weight((0.5 * u).clamp(-0.5, 0.5));
            Some((k as f64 / scene.radar.prf_hz, psi, w, sin_phi))
        })
        .collect()
}

/// RMS and peak of `ψ` after the least-squares constant and line in `t` (module doc).
pub fn detrended(samples: &[(f64, f64, f64, f64)]) -> ResidualPhase {
    let n = samples.len() as f64;
    if samples.is_empty() {
        return ResidualPhase {
            rms: 0.0,
            peak: 0.0,
        };
    }
    let mean_t = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let mean_p = samples.iter().map(|s| s.1).sum::<f64>() / n;
    let stt: f64 = samples.iter().map(|s| (s.0 - mean_t).powi(2)).sum();
    let stp: f64 = samples
        .iter()
        .map(|s| (s.0 - mean_t) * (s.1 - mean_p))
        .sum();
    let slope = if stt > 0.0 { stp / stt } else { 0.0 };
    let rest: Vec<f64> = samples
        .iter()
        .map(|s| s.1 - mean_p - slope * (s.0 - mean_t))
        .collect();
    ResidualPhase {
        rms: (rest.iter().map(|r| r * r).sum::<f64>() / n).sqrt(),
        peak: rest.iter().fold(0.0, |m, r| m.max(r.abs())),
    }
}

/// `|R(Δx)|` of the module doc.
fn response(
    samples: &[(f64, f64, f64, f64)],
    k_rad_per_m: f64,
    dx_m: f64,
    with_phase: bool,
) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for &(_, psi, w, s) in samples {
        let phase = k_rad_per_m * s * dx_m + if with_phase { psi } else { 0.0 };
        re += w * phase.cos();
        im += w * phase.sin();
    }
    (re * re + im * im).sqrt()
}

/// Peak position and −3 dB width of `|R|` (module doc), m; `irw_m` sets the grids.
fn peak_and_width(
    samples: &[(f64, f64, f64, f64)],
    k: f64,
    irw_m: f64,
    with_phase: bool,
) -> (f64, f64) {
    let coarse = irw_m / 4.0;
    let steps = (50.0 / coarse).ceil() as i64;
    let at = |x: f64| response(samples, k, x, with_phase);
    // The coarse grid by phasor rotation: each step multiplies every term by its own
    // `e^{j k s coarse}`, a complex product where a `sincos` per term and point was a third
    // of a paper run's time. It only picks the coarse cell (rounding ~1e-13 after the ~900
    // steps); the values used below are evaluated exactly.
    let (mut best_x, mut best) = (0.0, at(0.0));
    let x0 = -(steps as f64) * coarse;
    let mut terms: Vec<(f64, f64)> = samples
        .iter()
        .map(|&(_, psi, w, s)| {
            let phase = k * s * x0 + if with_phase { psi } else { 0.0 };
            (w * phase.cos(), w * phase.sin())
        })
        .collect();
    let turns: Vec<(f64, f64)> = samples
        .iter()
        .map(|&(_, _, _, s)| ((k * s * coarse).cos(), (k * s * coarse).sin()))
        .collect();
    let mut coarse_best = (0.0, f64::NEG_INFINITY);
    for i in -steps..=steps {
        let (mut re, mut im) = (0.0, 0.0);
        for (z, d) in terms.iter_mut().zip(&turns) {
            re += z.0;
            im += z.1;
            *z = (z.0 * d.0 - z.1 * d.1, z.0 * d.1 + z.1 * d.0);
        }
        let v = (re * re + im * im).sqrt();
        if v > coarse_best.1 {
            coarse_best = (i as f64 * coarse, v);
        }
    }
    let v = at(coarse_best.0);
    if v > best {
        (best_x, best) = (coarse_best.0, v);
    }
    let fine = irw_m / 64.0;
    for i in -8..=8 {
        let x = best_x + i as f64 * fine;
        let v = at(x);
        if v > best {
            (best_x, best) = (x, v);
        }
    }
    let half = best / 2f64.sqrt();
    let crossing = |dir: f64| {
        let mut prev = (best_x, best);
        for i in 1..=(64 * 40) {
            let x = best_x + dir * i as f64 * fine;
            let v = at(x);
            if v < half {
                let a = (prev.1 - half) / (prev.1 - v);
                return prev.0 + a * (x - prev.0);
            }
            prev = (x, v);
        }
        prev.0
    };
    (best, crossing(1.0) - crossing(-1.0))
}

/// The prediction at `target` (module doc) along the estimate `geometry` and the true track.
pub fn predict(
    scene: &Scene,
    focuser: Focuser,
    geometry: &MocoGeometry,
    true_m: &[[f64; 3]],
    target: &Target,
    irw_m: f64,
) -> Prediction {
    let samples = residual_phase(scene, focuser, geometry, true_m, target);
    let k = 4.0 * PI * scene.radar.carrier_hz / C_MPS;
    let (peak0, width0) = peak_and_width(&samples, k, irw_m, false);
    let (peak, width) = peak_and_width(&samples, k, irw_m, true);
    Prediction {
        residual: detrended(&samples),
        peak_loss_db: 20.0 * (peak0 / peak).log10(),
        irw_ratio: width / width0,
    }
}

/// Sets `height_m` and the predictions of every measured target of `scene` (matched by name),
/// the PSLR through `grid`'s rows as `config` cuts them ([`super::pixel_response`]).
pub fn annotate<'a>(
    measured: impl Iterator<Item = &'a mut TargetQuality>,
    scene: &Scene,
    focuser: Focuser,
    (estimated_m, true_m): (&[[f64; 3]], &[[f64; 3]]),
    irw_azimuth_m: f64,
    (grid, config): (&ImageGrid, &QualityConfig),
) {
    let geometry = MocoGeometry::new(scene, estimated_m.to_vec());
    // One target per task: each prediction sums over its own aperture's pulses.
    let mut measured: Vec<&mut TargetQuality> = measured.collect();
    measured.par_iter_mut().for_each(|q| {
        let Some(t) = scene.targets.iter().find(|t| t.name == q.name) else {
            return;
        };
        let p = predict(scene, focuser, &geometry, true_m, t, irw_azimuth_m);
        let ok = |v: f64| v.is_finite().then_some(v);
        q.height_m = Some(t.position_m[2]);
        q.predicted_moco_residual_rad =
            (p.residual.rms.is_finite() && p.residual.peak.is_finite()).then_some(p.residual);
        q.predicted_peak_loss_db = ok(p.peak_loss_db);
        q.predicted_irw_azimuth_m = ok(p.irw_ratio * irw_azimuth_m);
        // Withheld where the measured PSLR is: a defocused response's "sidelobes" are its
        // own main lobe's shoulders (the PSLR trap, MODEL.md §8).
        if q.status == TargetStatus::Ok {
            let response = PixelResponse::new(scene, focuser, &geometry, true_m, t);
            q.predicted_pslr_azimuth_db =
                predicted_pslr_azimuth_db(&response, grid, config.chip_size, config.upsample)
                    .ok()
                    .and_then(ok);
        }
    });
}
