//! # The predicted image of a point target from its processed 2-D band and a residual phase
//!
//! For `tests/stress.rs` (issue 20): the RDA and the CSA leave a residual phase `Φ(f_τ, f_η)`
//! on a target's 2-D spectrum (SRC at `R_ref` and the cubic term, docs/focusers.md "Stress").
//! The shortfall it causes is predicted by forming the chip those focusers would form if `Φ`
//! were their only error, and scoring it with the same scorer as the image
//! ([`sarmoco::quality::measure_target`], with the scene's deskew and rules). So range and
//! azimuth IRW, PSLR and the peak phase are all predicted consistently, including what `Φ`
//! does to the azimuth cut through the range-Doppler coupling.
//!
//! The band is the one the focusers process, sampled at `N × N` midpoints:
//! `|f_τ| ≤ B/2` weighted by `processing.range_window`, `|f_η − f_dc| ≤ B_a/2` weighted by
//! `processing.azimuth_window` times the echo's two-way pattern (MODEL.md §3, squinted as in
//! docs/focusers.md) at the look angle of each `(f_τ, f_η)` and the stationary-phase amplitude
//! of the azimuth chirp (below). A target at `(x_T, R0)` focused by the RDA
//! sits in the range-Doppler domain at `r = R0` with range frequency `f_τ / D` (its RCMC
//! scales the delay `2R0/(cD)` onto `R0`) and carrier phase `exp(+j4π (r − R0) f0 D / c)` (the
//! azimuth matched filter's, C&W eq. 6.26); so its image on the focuser's grid `(x_m, r_j)` is
//!
//! `I(x, r) = Σ_{f_τ, f_η} A(f_τ, f_η) e^{jΦ} exp(j2π f_η (x − x_T)/v) exp(j(4π/c)(f0 D + f_τ/D)(r − R0))`
//!
//! evaluated pixel by pixel (Horner along each frequency axis; the sum's alias periods, 185 m
//! of range and 48 m of azimuth at N = 512 on `stress`, are far beyond the chip). `Φ = 0`
//! gives the same focuser without error, and the shortfall is the difference of the two
//! scores, as the measured one is the focuser's minus backprojection's.
#![allow(dead_code)]

use num_complex::{Complex, Complex32};
use sarmoco::focus::ImageGrid;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline;
use sarmoco::quality::{Measurement, Theory, measure_target};
use sarmoco::scene::{C_MPS, Scene};
use std::f64::consts::PI;

/// Samples per axis of the band.
pub const N: usize = 512;
/// Pixels per side of the predicted image: the scorer's 64² chip and its peak search fit.
const SIDE: usize = 128;

/// The residual phase that SRC at `R_ref` and the linear-FM model of the range-Doppler signal
/// leave on a target at `r0_m`, rad: `Φ = −(4π R0/c)[√((f0+f_τ)² − (c f_η/2v)²) − f0 D − f_τ/D]
/// − π f_τ² / K_src(R_ref)`, `1/K_src = c R f_η² / (2 v² f0³ D³)` (docs/focusers.md).
pub fn rda_residual_rad(scene: &Scene, r0_m: f64, f_tau_hz: f64, f_eta_hz: f64) -> f64 {
    let f0 = scene.radar.carrier_hz;
    let v = scene.platform.speed_mps;
    let r_ref = scene.swath.reference_range_m();
    let a = C_MPS * f_eta_hz / (2.0 * v);
    let d = (1.0 - (a / f0).powi(2)).sqrt();
    let g = ((f0 + f_tau_hz).powi(2) - a * a).sqrt();
    let inv_ksrc = C_MPS * r_ref * f_eta_hz * f_eta_hz / (2.0 * v * v * f0.powi(3) * d.powi(3));
    -(4.0 * PI * r0_m / C_MPS) * (g - f0 * d - f_tau_hz / d) - PI * f_tau_hz * f_tau_hz * inv_ksrc
}

/// The predicted image of target `index` (its expected position) on a `SIDE²` window of
/// `grid` (the focuser's own grid: the same spacings and sub-pixel offsets) about it, with the
/// residual `phase(f_τ, f_η)`, scored by [`measure_target`] as the pipeline scores the image.
pub fn predicted_measurement(
    scene: &Scene,
    grid: &ImageGrid,
    index: usize,
    theory: &Theory,
    phase: &dyn Fn(f64, f64) -> f64,
) -> Measurement {
    let expected = pipeline::expected_targets(scene);
    let target = &expected[index];
    let (x_t, r0) = (target.azimuth_m, target.slant_range_m);
    let f0 = scene.radar.carrier_hz;
    let b = scene.radar.bandwidth_hz;
    let v = scene.platform.speed_mps;
    let la = scene.radar.antenna_length_m;
    let fdc = sarmoco::focus::doppler_centroid_hz(scene);
    let ba = scene.azimuth_band_hz();
    let (df_tau, df_eta) = (b / N as f64, ba / N as f64);
    let f_tau = |i: usize| -0.5 * b + (i as f64 + 0.5) * df_tau;
    let f_eta = |k: usize| fdc - 0.5 * ba + (k as f64 + 0.5) * df_eta;
    let (rw, aw) = (
        &scene.processing.range_window,
        &scene.processing.azimuth_window,
    );

    // The window: SIDE pixels of the focuser's grid, the target's pixel in the middle.
    let k_t = ((x_t - grid.azimuth_origin_m) / grid.azimuth_spacing_m).round() as i64;
    let j_t = ((r0 - grid.range_origin_m) / grid.range_spacing_m).round() as i64;
    let half = (SIDE / 2) as i64;
    let window = ImageGrid {
        n_az: SIDE,
        n_rg: SIDE,
        azimuth_origin_m: grid.azimuth_origin_m + (k_t - half) as f64 * grid.azimuth_spacing_m,
        azimuth_spacing_m: grid.azimuth_spacing_m,
        range_origin_m: grid.range_origin_m + (j_t - half) as f64 * grid.range_spacing_m,
        range_spacing_m: grid.range_spacing_m,
    };
    let x_of = |m: usize| window.azimuth_origin_m + m as f64 * window.azimuth_spacing_m - x_t;
    let r_of = |j: usize| window.range_origin_m + j as f64 * window.range_spacing_m - r0;

    // Range stage, per Doppler bin k: P_k(r) = Σ_i A e^{jΦ} exp(j(4π/c)(f0 D + f_τ/D) r).
    let mut profiles = vec![Complex::new(0.0, 0.0); N * SIDE];
    let mut terms = vec![Complex::new(0.0, 0.0); N];
    for k in 0..N {
        let fe = f_eta(k);
        let Some(d) =
            sarmoco::focus::range_doppler::migration_factor(fe, scene.radar.wavelength_m(), v)
        else {
            continue;
        };
        let window_az = aw.weight((fe - fdc) / ba);
        for (i, t) in terms.iter_mut().enumerate() {
            let ft = f_tau(i);
            // The echo's two-way pattern is fixed in angle (the carrier's λ): at frequency
            // f0 + f_τ, Doppler f_η looks along sin φ = c f_η / (2v (f0 + f_τ)), so the
            // pattern's centre in Doppler moves by f_dc f_τ / f0 across the range band. The
            // stationary-phase amplitude of the azimuth chirp is 1/√|φ''|, φ'' ∝ (f0 + f_τ) cos³φ.
            let sin_phi = C_MPS * fe / (2.0 * v * (f0 + ft));
            let cos_phi = (1.0 - sin_phi * sin_phi).sqrt();
            let u = la * (sin_phi - scene.radar.squint_sin()) / scene.radar.wavelength_m();
            let amplitude = window_az * rw.weight(ft / b) * sinc(u).powi(2)
                / ((1.0 + ft / f0) * cos_phi.powi(3)).sqrt();
            *t = Complex::from_polar(amplitude, phase(ft, fe));
        }
        for j in 0..SIDE {
            let r = r_of(j);
            let w = Complex::from_polar(1.0, 4.0 * PI * df_tau * r / (C_MPS * d));
            // Σ_i t_i w^i by Horner, from the last term down.
            let sum = terms
                .iter()
                .rev()
                .fold(Complex::new(0.0, 0.0), |acc, t| acc * w + t);
            let start = 4.0 * PI * (f0 * d + f_tau(0) / d) * r / C_MPS;
            profiles[k * SIDE + j] = sum * Complex::from_polar(1.0, start);
        }
    }
    // Azimuth stage: I(x, r) = Σ_k P_k(r) exp(j2π f_η x / v).
    let mut image = vec![Complex32::new(0.0, 0.0); SIDE * SIDE];
    for m in 0..SIDE {
        let t = x_of(m) / v;
        let w = Complex::from_polar(1.0, 2.0 * PI * df_eta * t);
        let start = Complex::from_polar(1.0, 2.0 * PI * f_eta(0) * t);
        for j in 0..SIDE {
            let sum = (0..N).rev().fold(Complex::new(0.0, 0.0), |acc, k| {
                acc * w + profiles[k * SIDE + j]
            });
            let s = sum * start / (N * N) as f64;
            image[m * SIDE + j] = Complex32::new(s.re as f32, s.im as f32);
        }
    }
    let one = [target.clone()];
    measure_target(
        &image,
        &window,
        &one,
        0,
        theory,
        &pipeline::quality_config(scene),
    )
}
