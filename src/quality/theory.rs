//! # Theoretical impulse response of a spectral weighting
//!
//! The compressed response of a band `B` weighted by `W(f)` is `h(t) = ∫ W(f) e^{j2πft} df`
//! over `|f| ≤ B/2` (MODEL.md §8, "Theory"). It is computed here by a midpoint Riemann sum over
//! `THEORY_BAND_SAMPLES` spectral samples, zero-padded `THEORY_OVERSAMPLE` times and inverse
//! FFT'd. The sum makes `h` periodic with period `THEORY_BAND_SAMPLES / B`; at 4096 samples the
//! aliased sidelobe energy is below 10⁻⁴ of the total, which moves even the ISLR "to infinity"
//! by less than 0.005 dB. At 32 samples per `1/B` the cubic crossing search puts IRW within
//! 10⁻⁵ and the parabolic sidelobe refinement PSLR within 10⁻³ dB.

use num_complex::Complex;
use rustfft::FftPlanner;

use super::Theory;
use super::cut::{CutMetrics, analyse_cut};
use crate::focus::range_compression;
use crate::numerics::fft::bin_frequency_hz;
use crate::numerics::sinc::sinc;
use crate::numerics::window::Window;
use crate::scene::Scene;
use serde::Serialize;

/// Spectral samples across the band.
pub const THEORY_BAND_SAMPLES: usize = 4096;
/// Time samples per `1/B`.
pub const THEORY_OVERSAMPLE: usize = 32;

/// A theoretical power cut: `|h|²` normalised to a peak-free scale (`|h(0)|² = 1` for a unit
/// weight), centred on its middle sample, and its spacing in metres.
#[derive(Debug, Clone)]
pub struct ResponseCut {
    pub power: Vec<f64>,
    pub spacing_m: f64,
}

/// `|h(t)|²` of `weight(f_hz)` over `|f| ≤ band_hz / 2`, with time mapped to metres by
/// `metres_per_second` (c/2 for range delay, the platform speed for azimuth slow time).
///
/// Scale: `h` is the Riemann sum times `df = B / N`, so a unit weight gives `|h(0)|² = 1`
/// whatever `N`; weights and their peak losses compare on the same scale.
pub fn impulse_response_power(
    weight: &dyn Fn(f64) -> Complex<f64>,
    band_hz: f64,
    metres_per_second: f64,
) -> Result<ResponseCut, String> {
    if !(band_hz.is_finite() && band_hz > 0.0) {
        return Err(format!("band {band_hz} Hz is not a positive number"));
    }
    if !(metres_per_second.is_finite() && metres_per_second > 0.0) {
        return Err(format!(
            "metres per second {metres_per_second} is not a positive number"
        ));
    }
    let n_band = THEORY_BAND_SAMPLES;
    let n_fft = n_band * THEORY_OVERSAMPLE;
    let df = band_hz / n_band as f64;
    let mut spectrum = vec![Complex::new(0.0, 0.0); n_fft];
    for k in 0..n_band {
        // Bin m holds frequency (m + ½)·df; the half-bin offset is a pure phase ramp in time.
        let m = k as isize - (n_band / 2) as isize;
        let f_hz = (m as f64 + 0.5) * df;
        let w = weight(f_hz);
        if !(w.re.is_finite() && w.im.is_finite()) {
            return Err(format!("weight at {f_hz} Hz is not finite"));
        }
        spectrum[m.rem_euclid(n_fft as isize) as usize] = w * df / band_hz;
    }
    FftPlanner::new()
        .plan_fft_inverse(n_fft)
        .process(&mut spectrum);
    // Centre t = 0 on the middle sample.
    spectrum.rotate_right(n_fft / 2);
    let dt_s = 1.0 / (n_fft as f64 * df);
    Ok(ResponseCut {
        power: spectrum.iter().map(|s| s.norm_sqr()).collect(),
        spacing_m: dt_s * metres_per_second,
    })
}

/// IRW, PSLR, ISLR and main-lobe width of the impulse response of `weight(f_hz)` over
/// `|f| ≤ band_hz / 2` (zero outside), in metres through `metres_per_second`.
///
/// `islr_half_extent_m = None` takes ±10 resolution cells of `1/B` each, i.e.
/// `10 · metres_per_second / band_hz`: the definition that reproduces MODEL.md §8's table.
/// For a uniform band this is what `analyse_cut`'s own default gives; for weighted bands the
/// band is known here, so the cell is not inferred from the IRW.
pub fn theory_cut(
    weight: &dyn Fn(f64) -> Complex<f64>,
    band_hz: f64,
    metres_per_second: f64,
    islr_half_extent_m: Option<f64>,
) -> Result<CutMetrics, String> {
    let cut = impulse_response_power(weight, band_hz, metres_per_second)?;
    let extent_m =
        islr_half_extent_m.unwrap_or(super::cut::ISLR_CELLS * metres_per_second / band_hz);
    analyse_cut(&cut.power, cut.spacing_m, Some(extent_m))
}

/// What the theoretical point-target response depends on (MODEL.md §8): the spectral
/// weighting in range and azimuth, and the speed that turns Doppler into metres. A scene gives
/// all of it ([`ResponseModel::of`]); an outside image gives it in its `slc.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseModel {
    pub bandwidth_hz: f64,
    pub azimuth_band_hz: f64,
    pub speed_mps: f64,
    /// The antenna length of the two-way pattern `sinc²(La f_η / (2v))` over the azimuth
    /// band; `None` for an image whose azimuth spectrum is the window alone.
    pub antenna_length_m: Option<f64>,
    pub range_window: Window,
    pub azimuth_window: Window,
    /// The processing's gains, when they are known (sarmoco's own images): they give each
    /// target's theoretical peak and the image's noise floor.
    pub gains: Option<Gains>,
}

impl ResponseModel {
    pub fn of(scene: &Scene) -> Self {
        Self {
            // A squinted image's zero-Doppler range band is `B / cos θ_sq` (the exact mapping
            // stretches it, docs/focusers.md "Squint"; 1.0 and so `B` at broadside).
            bandwidth_hz: scene.radar.bandwidth_hz / scene.radar.squint_cos(),
            azimuth_band_hz: scene.azimuth_band_hz(),
            speed_mps: scene.platform.speed_mps,
            antenna_length_m: Some(scene.radar.antenna_length_m),
            range_window: scene.processing.range_window.clone(),
            azimuth_window: scene.processing.azimuth_window.clone(),
            gains: Some(Gains::of(scene)),
        }
    }
}

/// What the processing does to a target's amplitude and to the receiver noise (MODEL.md §8,
/// "peak loss"; README, "Noise, peak loss and image SNR").
///
/// A target of amplitude `σ` at slant range `r`, perfectly focused, peaks at
///
/// `A = σ · g_r · I_a / sqrt(K_a(r))`,   `K_a = 2 v² / (λ r)`,
///
/// with `g_r` the compressed peak of a unit chirp (range filter and the range IFFT's `1/N`),
/// and `I_a = ∫ W_a(f/B_a) G(f) df` over the processed band `|f| ≤ B_a/2`, `G` the two-way
/// pattern `sinc²(La f / 2v)`: by stationary phase the azimuth spectrum of the pulses has the
/// amplitude `σ g_r G(f) PRF / sqrt(K_a)` per Doppler bin, and the matched filter (`W_a`, the
/// azimuth IFFT's `1/N_az`) sums it over the bins, `PRF / N_az` apart (Cumming & Wong §3.3,
/// §6.4). The pulses that see the target are the ones whose Doppler is in the band. Receiver
/// noise of power `σ_n²` per raw sample comes out with the power
/// `σ_n² · (Σ_k |H_k|² / N) · (Σ_b W_a(f_b / B_a)² / N_az)` per pixel: every other step
/// (MoCo, SRC, RCMC on band-limited data) keeps its power.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gains {
    /// `g_r`: the compressed peak of a unit-amplitude chirp, samples.
    pub range_peak: f64,
    /// `Σ_k |H_k|² / N`: range compression's output noise power per unit input power.
    pub range_noise_power: f64,
    /// `I_a = ∫ W_a G df` over the processed band, Hz.
    pub azimuth_band_integral_hz: f64,
    /// `Σ_b W_a(f_b / B_a)² / N_az` over the Doppler bins of the band.
    pub azimuth_noise_power: f64,
    pub wavelength_m: f64,
    pub speed_mps: f64,
    /// Noise power per raw sample, `10^(−snr_db/10)` for a unit target (`noise.snr_db`);
    /// `None` without receiver noise.
    pub raw_noise_power: Option<f64>,
}

/// Spectral samples of the azimuth band integral (midpoint rule; the weighting is smooth, so
/// the sum converges far below 10⁻⁶).
const GAIN_BAND_SAMPLES: usize = 8192;

impl Gains {
    /// The gains of a scene's processing: its range filter on its raw grid, its azimuth
    /// window and antenna pattern over its processed band, on its Doppler grid.
    pub fn of(scene: &Scene) -> Self {
        let grid = scene.data_grid();
        let mut planner = FftPlanner::new();
        let range = range_compression::gains(
            &scene.radar,
            &scene.processing.range_window,
            scene.processing.range_filter,
            &grid,
            &mut planner,
        );
        let ba = scene.azimuth_band_hz();
        let v = scene.platform.speed_mps;
        let la = scene.radar.antenna_length_m;
        let window = &scene.processing.azimuth_window;
        let df = ba / GAIN_BAND_SAMPLES as f64;
        let integral: f64 = (0..GAIN_BAND_SAMPLES)
            .map(|i| {
                let f = -0.5 * ba + (i as f64 + 0.5) * df;
                window.weight(f / ba) * sinc(la * f / (2.0 * v)).powi(2) * df
            })
            .sum();
        let n_az = grid.n_az;
        let noise: f64 = (0..n_az)
            .map(|b| bin_frequency_hz(b, n_az, grid.prf_hz))
            .filter(|f| f.abs() <= 0.5 * ba)
            .map(|f| window.weight(f / ba).powi(2))
            .sum::<f64>()
            / n_az as f64;
        Self {
            range_peak: range.peak,
            range_noise_power: range.noise_power,
            azimuth_band_integral_hz: integral,
            azimuth_noise_power: noise,
            wavelength_m: scene.radar.wavelength_m(),
            speed_mps: v,
            raw_noise_power: scene.noise.snr_db.map(|snr| 10f64.powf(-snr / 10.0)),
        }
    }

    /// The azimuth FM rate `K_a = 2 v² / (λ r)` at slant range `r`, Hz/s.
    pub fn azimuth_fm_rate_hz_per_s(&self, slant_range_m: f64) -> f64 {
        2.0 * self.speed_mps * self.speed_mps / (self.wavelength_m * slant_range_m)
    }

    /// The peak `|s|` of a perfectly focused target of `amplitude` at `slant_range_m`.
    pub fn peak(&self, amplitude: f64, slant_range_m: f64) -> f64 {
        amplitude * self.range_peak * self.azimuth_band_integral_hz
            / self.azimuth_fm_rate_hz_per_s(slant_range_m).sqrt()
    }

    /// The image's noise power per pixel, when the raw data carry noise.
    pub fn noise_floor_power(&self) -> Option<f64> {
        self.raw_noise_power
            .map(|p| p * self.range_noise_power * self.azimuth_noise_power)
    }

    /// The processing gain, image SNR over raw per-sample SNR of the same target, in range
    /// (`g_r² / Σ|H|²/N`) and in azimuth at `slant_range_m`.
    pub fn snr_gain(&self, slant_range_m: f64) -> (f64, f64) {
        let range = self.range_peak.powi(2) / self.range_noise_power;
        let azimuth = self.azimuth_band_integral_hz.powi(2)
            / (self.azimuth_fm_rate_hz_per_s(slant_range_m) * self.azimuth_noise_power);
        (range, azimuth)
    }
}

/// The theoretical point-target response of a [`ResponseModel`] (MODEL.md §8): in range,
/// the range window over `B`; in azimuth, the azimuth window times the two-way pattern
/// `sinc²(u)`, `u = La f_η / (2v)`, over the processed band `4v/La`.
pub fn theory_of(model: &ResponseModel) -> Result<Theory, String> {
    let b = model.bandwidth_hz;
    let ba = model.azimuth_band_hz;
    let v = model.speed_mps;
    let rw = &model.range_window;
    let aw = &model.azimuth_window;
    let pattern = |f: f64| match model.antenna_length_m {
        Some(la) => sinc(la * f / (2.0 * v)).powi(2),
        None => 1.0,
    };
    Theory::from_weights(
        &|f: f64| Complex::new(rw.weight(f / b), 0.0),
        b,
        &|f: f64| Complex::new(aw.weight(f / ba) * pattern(f), 0.0),
        ba,
        v,
    )
    .map(|t| Theory {
        gains: model.gains,
        noise_floor_db: model
            .gains
            .and_then(|g| g.noise_floor_power())
            .map(|p| 10.0 * p.log10())
            .filter(|v| v.is_finite()),
        ..t
    })
    .and_then(|t| {
        // The report prints theory next to every measurement: never a non-finite number.
        let values = [
            t.irw_range_m,
            t.irw_azimuth_m,
            t.pslr_range_db,
            t.pslr_azimuth_db,
            t.islr_range_db,
            t.islr_azimuth_db,
            t.mainlobe_width_range_m,
            t.mainlobe_width_azimuth_m,
            t.islr_half_extent_range_m,
            t.islr_half_extent_azimuth_m,
        ];
        if values.iter().all(|x| x.is_finite()) {
            Ok(t)
        } else {
            Err(format!(
                "the theoretical response is not finite ({t:?}): the weighting has no main lobe"
            ))
        }
    })
}
