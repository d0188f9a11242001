//! # Aperture-dependent MoCo: SATA, subaperture correction after two-step MoCo
//!
//! Two-step MoCo ([`super::FirstOrder`], [`super::SecondOrder`]) corrects, for every range bin
//! `r`, the line-of-sight error of the estimated track towards the point at **beam centre**
//! (broadside) on the reference surface. A target is seen across the beam at squint angles
//! `φ`; this module removes what the beam-centre correction leaves, as the subaperture
//! topography- and aperture-dependent algorithm (SATA) of Prats, Reigber and Mallorqui (IEEE
//! GRSL 2005) does, in the range-Doppler focuser after RCMC and second-order MoCo.
//!
//! ## The residual
//!
//! Nominal track `P_nom(t) = (v t, 0, H)`, estimated `P̂(t)`. For the range bin at closest
//! slant range `r` and the surface height `h` there (0 today: the flat reference surface), the
//! ground range is `g = sqrt(r² − (H − h)²)`. The target seen from `P_nom(t)` at squint `φ`
//! (`sin φ = (x_T − v t) / R`, so `x_T = v t + r tan φ`) is `T(t, φ) = (v t + r tan φ, g, h)`,
//! at nominal range `|P_nom − T| = r / cos φ`. Second-order MoCo has applied the beam-centre
//! LOS error `Δr(t; r) = |P̂ − C| − r`, `C = (v t, g, h)` (MODEL.md §6); the target needs
//! `|P̂ − T| − r / cos φ`. The residual range is
//!
//! `δr(t, φ; r, h) = [|P̂(t) − T(t, φ)| − r / cos φ] − [|P̂(t) − C(t)| − r]`,
//!
//! evaluated exactly ([`ApertureResidual::residual_m`]). With `d = P̂ − P_nom` its linear form
//! is `δr ≈ (dy sin θ − dz cos θ)(1 − cos φ) − dx sin φ ≈ dy sin θ · φ²/2 − dx φ` (MODEL.md §6
//! gives the first term), and the correction multiplies by `exp(+j4π δr / λ)`, the sign of
//! every MoCo step.
//!
//! Since `T = C + (r tan φ, 0, 0)`, `|P̂ − T|² = |P̂ − C|² − 2 (x̂ − v t) r tan φ + r² tan² φ`:
//! one square root per sample and angle once `|P̂ − C|²` is known.
//!
//! ## Doppler ↔ angle, and the subapertures
//!
//! After RCMC a target's energy lies in its range bin at every Doppler; by stationary phase the
//! azimuth frequency `f_η` of the range-Doppler data at slow time `t` belongs to the target seen
//! at `sin φ = λ f_η / (2v)` (Cumming & Wong ch. 4, on the nominal straight track). So `δr` is a
//! function of the time–frequency point `(t, f_η)`, not of either alone, and SATA corrects it in
//! subapertures:
//!
//! 1. the processed band `|f_η| ≤ B_a / 2` is covered by `N + 1` subapertures centred at
//!    `f_i = −B_a/2 + i B_a/N`, with triangular weights `w_i(f) = max(0, 1 − |f − f_i| / Δ)`,
//!    `Δ = B_a / N`: a partition of unity inside the band (`Σ w_i = 1`), zero outside it, where
//!    the azimuth matched filter zeroes the data anyway;
//! 2. each weighted subaperture (its `2Δ` support plus a margin of `Δ/8` on each side for the
//!    correction's own bandwidth, `L` bins) is taken back to azimuth time by an `L`-point IFFT
//!    (all subapertures in one batched call): `L` samples at
//!    the pulses `k_m = m n_az / L` of the whole record, where the track is interpolated
//!    linearly between pulses;
//! 3. each sample is multiplied by `exp(+j4π δr(t_m, φ_i; r, h) / λ)`, `φ_i` the angle of the
//!    subaperture's centre (f32 phasors: `ψ` is a few radians); forward `L`-point FFT, `1/L`
//!    (carried by the weights);
//! 4. the corrected subapertures are summed into the row.
//!
//! A target at Doppler `f` between two centres receives `w_i e^{jψ_i} + w_{i+1} e^{jψ_{i+1}}`,
//! `ψ = 4π δr / λ`: the linear interpolation of the phasors of the two nearest angles. Its
//! phase error is at most `Δ² |∂²ψ/∂f²| / 8` and its amplitude loss `(ψ_{i+1} − ψ_i)² / 8`
//! (the derivatives in `f` at fixed `t`). For `ψ ≈ ψ_e (2 f / B_a)²` (the `φ²` term, `ψ_e` its
//! value at the band edge) the phase error is `ψ_e / N²`: 5·10⁻⁴ rad for the seed's
//! `ψ_e ≈ 0.5 rad` and `N = 32` ([`SUBAPERTURES`]). The work, `(N + 1) L` samples per range
//! bin with `L ≈ 2.25 B_a n_az / (N PRF)`, is about 2.3 times the band's bins whatever `N`.
//!
//! **References.** [`Sata::apply_reference`] is the exact-per-bin operator, every Doppler bin
//! its own angle and every pulse its own time sample (the limit `N → n_az`), `O(n_az²)`; the
//! physical reference is the direct per-target time-domain correction, which
//! `tests/aperture_moco.rs` computes from the track on a synthetic range bin (measured: two-step
//! leaves 2.5·10⁻² of it, SATA 2.7·10⁻⁴ with `N = 32`, falling as `1/N²` from 1.4·10⁻² at
//! `N = 4`, against the bound 1.1·10⁻³; the exact-per-bin operator 1.5·10⁻⁴, its
//! stationary-phase error `|∂²ψ/∂f²| K_a / 4π`), and backprojection on the paper scene.
//!
//! ## Limits
//!
//! - **Time–frequency mapping.** The correction at time `t` is taken to act on the target seen
//!   at that time; on a target's chirp (azimuth FM rate `K_a = 2 v² / (λ r)`) the weight
//!   `w_i(f)` acts as the time window `w_i(−(t − t_T) K_a)` to within the stationary-phase
//!   spread `sqrt(K_a)` (12 Hz at 10 km). What that leaves multiplies the small phase step
//!   `ψ_{i+1} − ψ_i`, not `ψ`: measured, it does not limit `N` up to 64 (`Δ = 7.8 Hz`).
//! - **Largest track-deviation frequency.** A subaperture is sampled in time at
//!   `L · PRF / n_az ≈ 2.25 Δ` (15.6 Hz·2.25 = 35 Hz here), and the correction's own spectrum
//!   must fit in the `Δ/8` margin on each side of the triangle (2 Hz). A deviation at
//!   frequency `f_m` makes `ψ` oscillate with an instantaneous-frequency excursion of about
//!   `ψ_m f_m` (`ψ_m` its amplitude at the band edge, Carson's bandwidth `2 (ψ_m + 1) f_m`),
//!   so SATA holds while `(ψ_m + 1) f_m ≲ Δ / 8`: `f_m ≲ 1.3 Hz` for `ψ_m = 0.5 rad` and
//!   `N = 32`, more with fewer subapertures (`Δ` grows), half of it with the DEM's `N = 64`.
//!   The seed's 0.1 and 0.4 Hz pass.
//!   Vibration-like motion is beyond it: it needs a per-pulse correction (PTA) or
//!   backprojection.
//! - **Doppler ↔ angle under uncompensated motion** (Perna et al. 2013). The mapping
//!   `sin φ = λ f / (2v)` is the nominal track's. A LOS velocity `δv` still in the data (the
//!   estimated track's error, and the residual's own `dδr/dt`) shifts a target's Doppler by
//!   `−2 δv / λ`, so its angle by `δφ = −δv / (v cos φ)`, and the correction read there is off
//!   by `(∂ψ/∂φ) δφ`. On flat ground `∂ψ/∂φ ≈ (4π/λ) dy sin θ · φ`: with the truth track `δv`
//!   is below 1 mm/s here (below 10⁻⁴ rad); with a navigation error of `δv = 0.1 m/s` it is
//!   0.02 rad at the band edge for `dy = 5 m`, small beside that error's own phase. On a DEM
//!   it is not small: `C(t)` sweeps the hill, so `dδr_X/dt` carries `−(∂ε/∂h) h'(v t) v`
//!   (`∂ε/∂h ≈ (dy cos θ + dz sin θ) / (r sin θ)`, ε the LOS error to a DEM point), about
//!   1 cm/s, a 1 Hz Doppler shift; and at fixed `t`, `∂ψ/∂x_T = (4π/λ)(∂ε/∂h) h'(x_T)` grows
//!   with the **target's** along-track slope. On the `terrain` scene's flank (slope 0.364) the
//!   phase error this predicts along the aperture is 0.023 rad RMS, 0.055 rad at most, the
//!   shape SATA then leaves (`tests/sata_slope.rs`). So on a DEM the correction of subaperture
//!   `f_i` at time `t` is taken at the DEM point whose **actual** Doppler in the data,
//!   `(2v/λ) sin φ_X − (2/λ) dδr_X/dt`, is `f_i`: the fixed point of
//!   `sin φ ← sin φ_i + (dδr_X/dt)(φ) / v`, [`DOPPLER_STEPS`] steps from the estimated track and
//!   the processor's DEM only (`aperture/dem.rs`; [`residual_on_dem_m`] is its slow reference).
//!   Measured on one range bin at `N = 64` (azimuth PSLR, the ideal −39.58 dB): flank-early
//!   −37.81 → −39.82 dB, in-band error 1.03·10⁻² → 5.8·10⁻³; foot-early −38.97 → −39.26;
//!   foot-late −39.13 → −39.37; level targets unchanged to 0.01 dB. The flat DEM keeps the
//!   nominal mapping (bit for bit: there the shift is `dy`'s own, below 10⁻⁴ rad).
//! - **What is left on the steep flank, and `N` on a DEM.** With the Doppler mapping the
//!   flank reads −40.06, −40.56, −39.82, −39.31 dB for `N` = 16, 32, 64, 128 (one range bin,
//!   ideal −39.58), in-band error 2.8·10⁻², 8.7·10⁻³, 5.8·10⁻³, 7.9·10⁻³, against 2·10⁻⁴ on
//!   level ground. The exact-per-bin operator on the DEM (every bin its own angle, every pulse
//!   its own time, computed once with [`residual_on_dem_m`], not kept as a test: 3 minutes)
//!   reads −39.53 dB with an in-band error of 5.6·10⁻³ (nominal mapping: −37.64 dB,
//!   1.02·10⁻²): so at `N = 32` the interpolation of `ψ` between subapertures adds a ripple
//!   (`Δ² |∂²ψ/∂f²| / 8`, about 3·10⁻³ rad for the hill's curvature), and at `N = 64` SATA is
//!   at that limit, hence [`SUBAPERTURES_ON_DEM`]. The limit's own error is the operator's:
//!   a phase `ψ(t, f)` applied across the chirp's time–frequency spread, whose
//!   stationary-phase term `−K_a (∂ψ/∂f)² / 4π` (0.02 rad here) accounts for part of it
//!   (pre-compensating it there takes the error to 4.3·10⁻³; tried, not kept).
//! - Only the residual's phase is corrected: `δr` is millimetres, far below a range cell, so
//!   its range migration is not.
//! - The surface height `h` enters as an argument (0, the flat reference) when the DEM is
//!   flat. With a DEM (`processing.dem`) both points of `δr` lie on it: `C` at each time
//!   sample is the DEM point of the range bin at that pulse, `(v t, y, h(v t, y))` with
//!   `y² + (H − h)² = r²` (the point second-order MoCo uses, [`super::los_error_on_dem_m`]),
//!   and the target seen at squint `φ` is the DEM point of the same range bin at
//!   `x_T = v t + r tan φ`, still at nominal range `r / cos φ`. On a hill the height under the
//!   beam changes across the aperture (by 41 m over ±270 m at the top of the default 300 m
//!   hill), which a beam-centre height cannot hold: this is the topography- and
//!   aperture-dependent part of the residual. It costs `1 + DOPPLER_STEPS` DEM points per
//!   subaperture and time sample (`(N + 1) L` each per range bin; the target is the one whose
//!   actual Doppler is the subaperture's, above), so the flat DEM keeps the one-square-root
//!   form. Measured on the whole `terrain` scene (README "Terrain", "Cost on a DEM"): SATA
//!   takes 4.7 times the two-step focus on the DEM, 2.4–2.9 times with the nominal mapping.
//!   [`Sata::apply_reference`] is the flat-surface reference.

//! ## References
//!
//! - P. Prats, A. Reigber, J. J. Mallorqui, "Topography-dependent motion compensation for
//!   repeat-pass interferometric SAR systems", IEEE GRSL 2(2), 2005 (SATA).
//! - K. A. C. de Macedo, R. Scheiber, "Precise topography- and aperture-dependent motion
//!   compensation for airborne SAR", IEEE GRSL 2(2), 2005 (PTA).
//! - P. Prats et al., "Comparison of topography- and aperture-dependent motion compensation
//!   algorithms for airborne SAR", IEEE GRSL 4(3), 2007.
//! - S. Perna et al., 2013, on the azimuth-to-frequency mapping under residual motion (as
//!   cited by issue 18; the limit above is derived here, not taken from the paper).
//! - Cumming & Wong, *Digital Processing of SAR Data*, ch. 4 (azimuth signal, stationary
//!   phase).

mod dem;

pub use dem::{DOPPLER_STEPS, residual_on_dem_m};

use super::MocoGeometry;
use crate::numerics::fft::FftPair;
use crate::scene::C_MPS;
use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Subapertures across the processed band (`N`): the interpolation error falls as `1/N²`
/// (module doc) while the work, `(N + 1) L ≈ 2.5 × (band bins)`, hardly changes with `N`.
pub const SUBAPERTURES: usize = 32;

/// Subapertures on a DEM that is not flat: there `ψ` follows the terrain across the beam
/// (`∂²ψ/∂f²` from the hill's curvature), and 32 leave an interpolation ripple on the steep
/// flank (Limits, "What is left on the steep flank"); 64 reach the exact-per-bin limit there,
/// for the same work (`(N + 1) L` hardly changes with `N`).
pub const SUBAPERTURES_ON_DEM: usize = 64;

/// The subaperture count for the processor's DEM: [`SUBAPERTURES`] on flat ground (whose
/// numbers stay bit for bit), [`SUBAPERTURES_ON_DEM`] otherwise.
pub fn subapertures_for(dem: &crate::scene::topography::Dem) -> usize {
    if dem.is_flat() {
        SUBAPERTURES
    } else {
        SUBAPERTURES_ON_DEM
    }
}

/// The residual of two-step MoCo along the estimated track (module doc).
#[derive(Debug, Clone)]
pub struct ApertureResidual {
    estimated_m: Vec<[f64; 3]>,
    speed_mps: f64,
    altitude_m: f64,
    prf_hz: f64,
}

impl ApertureResidual {
    pub fn new(g: &MocoGeometry) -> Self {
        Self {
            estimated_m: g.estimated_m.clone(),
            speed_mps: g.speed_mps,
            altitude_m: g.altitude_m,
            prf_hz: g.prf_hz,
        }
    }

    /// The estimated APC at the fractional pulse `k`, linear between pulses (the track moves
    /// by `a Δt² / 8`, below a micrometre, between the seed's pulses), clamped to the record.
    pub fn estimated_at_m(&self, k: f64) -> [f64; 3] {
        let last = self.estimated_m.len() - 1;
        let k = k.clamp(0.0, last as f64);
        let i = (k.floor() as usize).min(last.saturating_sub(1));
        let u = k - i as f64;
        let (a, b) = (self.estimated_m[i], self.estimated_m[(i + 1).min(last)]);
        [
            a[0] + u * (b[0] - a[0]),
            a[1] + u * (b[1] - a[1]),
            a[2] + u * (b[2] - a[2]),
        ]
    }

    /// `δr(t, φ; r, h)` of the module doc, metres, at the fractional pulse `k`, for the target
    /// seen at `tan φ = tan_squint` in the range bin at closest range `r_m`, on the surface at
    /// height `height_m`. Zero at `φ = 0` by construction.
    pub fn residual_m(&self, k: f64, r_m: f64, tan_squint: f64, height_m: f64) -> f64 {
        let p = self.estimated_at_m(k);
        let x_nom = self.speed_mps * k / self.prf_hz;
        let dz = self.altitude_m - height_m;
        let ground_m = (r_m * r_m - dz * dz).max(0.0).sqrt();
        let dist = |t: [f64; 3]| {
            ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2)).sqrt()
        };
        let at_angle = dist([x_nom + r_m * tan_squint, ground_m, height_m])
            - r_m * (1.0 + tan_squint * tan_squint).sqrt();
        let at_centre = dist([x_nom, ground_m, height_m]) - r_m;
        at_angle - at_centre
    }
}

/// One subaperture: `L` consecutive Doppler bins from the signed bin `start`, their weights
/// (zero outside the triangle and outside the processed band) and the angle at its centre.
#[derive(Debug, Clone)]
struct Subaperture {
    start: isize,
    weights: Vec<f32>,
    /// First and one-past-last index of the nonzero weights.
    support: (usize, usize),
    tan_squint: f64,
    sin_squint: f64,
}

/// SATA for one focus: the subapertures, their FFT plans and the track's geometry at the
/// subapertures' time samples, built once and applied to every range bin.
pub struct Sata {
    n_az: usize,
    len: usize,
    pair: FftPair,
    subapertures: Vec<Subaperture>,
    residual: ApertureResidual,
    wavenumber_rad_per_m: f64,
    /// Surface height of the residual's geometry (0: the flat reference surface).
    height_m: f64,
    /// A DEM that is not flat, and the nominal along-track position of every time sample.
    dem: Option<crate::scene::topography::Dem>,
    nominal_x_m: Vec<f64>,
    /// Per time sample `m` (pulse `k_m = m n_az / L`): `x̂ − v t`, `ŷ`, `ẑ`.
    offset_x_m: Vec<f64>,
    cross_m: Vec<f64>,
    up_m: Vec<f64>,
    /// On a DEM: the track one pulse either side of each time sample, for the residual's rate,
    /// and the Doppler mapping's fixed-point steps ([`dem`]).
    around: Vec<dem::Around>,
    doppler_steps: usize,
    /// The processed band's half-width, the PRF and λ (for the reference).
    band_half_hz: f64,
    prf_hz: f64,
    wavelength_m: f64,
}

/// A worker's buffers for [`Sata::apply`].
pub struct SataScratch {
    buf: Vec<Complex32>,
    fft: Vec<Complex32>,
    /// `ψ` per time sample, f32: it is a few radians (f32 keeps it to 10⁻⁶ rad below 10 rad),
    /// not the 10⁶ rad of the focusers' absolute phases.
    phases: Vec<f32>,
    centre_m2: Vec<f64>,
    centre_m: Vec<f64>,
    /// On a DEM: `|P̂ − C| − r` one pulse either side of each time sample.
    centre_around_m: Vec<[f64; 2]>,
}

impl Sata {
    /// The plan for `n_az` pulses at `prf_hz`, the processed band `band_hz` (`B_a`), with
    /// `subapertures` (`N`) triangles, on the surface at `height_m`.
    pub fn new(
        g: &MocoGeometry,
        n_az: usize,
        band_hz: f64,
        subapertures: usize,
        height_m: f64,
        planner: &mut FftPlanner<f32>,
    ) -> Self {
        assert!(subapertures >= 1, "sata: at least one subaperture");
        let prf = g.prf_hz;
        let df = prf / n_az as f64;
        let half = 0.5 * band_hz;
        let delta_hz = band_hz / subapertures as f64;
        let support_bins = (2.0 * delta_hz / df).ceil() as usize + 1;
        // The margin, Δ/8 on each side, holds the correction's own spectrum (δr varies at the
        // motion's frequencies) spilling past the triangle's feet (module doc, Limits).
        let margin = (support_bins / 16).max(4);
        let len = fast_len(support_bins + 2 * margin).min(n_az);
        let lambda = C_MPS / g.carrier_hz;
        let subs = (0..=subapertures)
            .map(|i| {
                let centre_hz = -half + i as f64 * delta_hz;
                let start = (centre_hz / df).round() as isize - (len / 2) as isize;
                let weights: Vec<f32> = (0..len)
                    .map(|q| {
                        let f = (start + q as isize) as f64 * df;
                        if f.abs() > half {
                            return 0.0;
                        }
                        ((1.0 - (f - centre_hz).abs() / delta_hz).max(0.0) / len as f64) as f32
                    })
                    .collect();
                let first = weights.iter().position(|&w| w != 0.0).unwrap_or(0);
                let last = weights.iter().rposition(|&w| w != 0.0).map_or(0, |l| l + 1);
                let s = lambda * centre_hz / (2.0 * g.speed_mps);
                Subaperture {
                    start,
                    weights,
                    support: (first, last),
                    tan_squint: s / (1.0 - s * s).sqrt(),
                    sin_squint: s,
                }
            })
            .collect();
        let residual = ApertureResidual::new(g);
        let step = n_az as f64 / len as f64;
        let (mut offset_x_m, mut cross_m, mut up_m) = (Vec::new(), Vec::new(), Vec::new());
        let mut around = Vec::new();
        for m in 0..len {
            let k = m as f64 * step;
            let p = residual.estimated_at_m(k);
            offset_x_m.push(p[0] - g.speed_mps * k / prf);
            cross_m.push(p[1]);
            up_m.push(p[2]);
            if !g.dem.is_flat() {
                around.push(dem::Around::new(&residual, k));
            }
        }
        Self {
            n_az,
            len,
            pair: FftPair::new(planner, len),
            subapertures: subs,
            residual,
            wavenumber_rad_per_m: 4.0 * PI / lambda,
            height_m,
            dem: (!g.dem.is_flat()).then(|| g.dem.clone()),
            nominal_x_m: (0..len)
                .map(|m| g.speed_mps * m as f64 * step / prf)
                .collect(),
            offset_x_m,
            cross_m,
            up_m,
            around,
            doppler_steps: DOPPLER_STEPS,
            band_half_hz: half,
            prf_hz: prf,
            wavelength_m: lambda,
        }
    }

    /// The same plan with `steps` fixed-point steps of the Doppler mapping on a DEM instead of
    /// [`DOPPLER_STEPS`] (0: the nominal mapping `sin φ = λ f / (2v)`); for the measurements of
    /// `tests/sata_slope.rs`. No effect on a flat DEM.
    pub fn with_doppler_steps(mut self, steps: usize) -> Self {
        self.doppler_steps = steps;
        self
    }

    /// The subaperture transform length `L`.
    pub fn transform_len(&self) -> usize {
        self.len
    }

    /// A worker's buffers.
    pub fn scratch(&self) -> SataScratch {
        let fft_len = self
            .pair
            .forward
            .get_inplace_scratch_len()
            .max(self.pair.inverse.get_inplace_scratch_len());
        let all = self.len * self.subapertures.len();
        SataScratch {
            buf: vec![Complex32::new(0.0, 0.0); all],
            fft: vec![Complex32::new(0.0, 0.0); fft_len],
            phases: vec![0.0f32; all],
            centre_m2: vec![0.0; self.len],
            centre_m: vec![0.0; self.len],
            centre_around_m: vec![[0.0; 2]; if self.dem.is_some() { self.len } else { 0 }],
        }
    }

    /// Corrects one range bin's azimuth spectrum (`row[b]` at Doppler bin `b`, FFT order,
    /// after RCMC and second-order MoCo) for the aperture-dependent residual at closest range
    /// `r_m` (module doc, steps 1–4). Bins outside the processed band come out zero.
    pub fn apply(&self, row: &mut [Complex32], r_m: f64, s: &mut SataScratch) {
        assert_eq!(
            row.len(),
            self.n_az,
            "sata: the row has {} bins, the plan {}",
            row.len(),
            self.n_az
        );
        let l = self.len;
        // Every subaperture's weighted bins, one after the other, so that each FFT direction
        // is one call over all of them; the weights carry the 1/L of the IFFT–FFT pair.
        s.buf.fill(Complex32::new(0.0, 0.0));
        for (sub, buf) in self.subapertures.iter().zip(s.buf.chunks_exact_mut(l)) {
            let (lo, hi) = sub.support;
            for_each_bin(self.n_az, sub.start + lo as isize, hi - lo, |q, b| {
                buf[lo + q] = row[b] * sub.weights[lo + q];
            });
        }
        self.pair
            .inverse
            .process_with_scratch(&mut s.buf, &mut s.fft);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.phases_avx2(r_m, s) };
        } else {
            self.phases(r_m, s);
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.phases(r_m, s);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { rotate_small_avx2(&mut s.buf, &s.phases) };
        } else {
            rotate_small(&mut s.buf, &s.phases);
        }
        #[cfg(not(target_arch = "x86_64"))]
        rotate_small(&mut s.buf, &s.phases);
        self.pair
            .forward
            .process_with_scratch(&mut s.buf, &mut s.fft);
        row.fill(Complex32::new(0.0, 0.0));
        for (sub, buf) in self.subapertures.iter().zip(s.buf.chunks_exact(l)) {
            for_each_bin(self.n_az, sub.start, l, |q, b| row[b] += buf[q]);
        }
    }

    /// [`Self::phases`] compiled for AVX2 (four square roots per instruction); the same
    /// operations, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn phases_avx2(&self, r_m: f64, s: &mut SataScratch) {
        self.phases(r_m, s);
    }

    /// `ψ = 4π δr / λ` at every subaperture's time samples for the range bin at `r_m`, into
    /// `s.phases` (module doc: `|P̂ − T|² = |P̂ − C|² − 2 (x̂ − v t) r tan φ + r² tan² φ`).
    #[inline(always)]
    fn phases(&self, r_m: f64, s: &mut SataScratch) {
        let dz = self.altitude_m() - self.height_m;
        let ground_m = (r_m * r_m - dz * dz).max(0.0).sqrt();
        if let Some(dem) = &self.dem {
            return self.phases_on_dem(dem, r_m, (ground_m, self.height_m), s);
        }
        // |P̂ − C|² and |P̂ − C| − r per time sample: shared by every subaperture.
        if self.dem.is_none() {
            for (((c2, c), (&y, &z)), &dx) in s
                .centre_m2
                .iter_mut()
                .zip(s.centre_m.iter_mut())
                .zip(self.cross_m.iter().zip(&self.up_m))
                .zip(&self.offset_x_m)
            {
                *c2 = dx * dx + (y - ground_m).powi(2) + (z - self.height_m).powi(2);
                *c = c2.sqrt() - r_m;
            }
        }
        let k = self.wavenumber_rad_per_m;
        for (sub, phases) in self
            .subapertures
            .iter()
            .zip(s.phases.chunks_exact_mut(self.len))
        {
            let t = sub.tan_squint;
            let (a, b2) = (-2.0 * r_m * t, r_m * r_m * t * t);
            // r / cos φ, less the r that `c` already carries.
            let nominal_m = r_m * (1.0 + t * t).sqrt();
            for (((p, &c2), &c), &dx) in phases
                .iter_mut()
                .zip(&s.centre_m2)
                .zip(&s.centre_m)
                .zip(&self.offset_x_m)
            {
                // δr = (|P̂ − T| − r/cos φ) − (|P̂ − C| − r).
                let at_angle = (c2 + a * dx + b2).max(0.0).sqrt() - nominal_m;
                *p = (k * (at_angle - c)) as f32;
            }
        }
    }

    /// [`Self::phases`] on a DEM that is not flat: `C` and `T` are DEM points, `T` the one
    /// whose Doppler in the data is the subaperture's ([`dem`], module doc); `flat` is the
    /// flat-surface point, used inside the nadir.
    fn phases_on_dem(
        &self,
        dem: &crate::scene::topography::Dem,
        r_m: f64,
        flat: (f64, f64),
        s: &mut SataScratch,
    ) {
        let bin = dem::BinOnDem {
            dem,
            r_m,
            altitude_m: self.altitude_m(),
            flat,
            speed_mps: self.residual.speed_mps,
        };
        let apc = |m: usize| {
            [
                self.nominal_x_m[m] + self.offset_x_m[m],
                self.cross_m[m],
                self.up_m[m],
            ]
        };
        // Every DEM point is warm-started from one nearby (`dem` module doc).
        let mut y_centre = None;
        for (m, c) in s.centre_m.iter_mut().enumerate() {
            let centre = bin.point_near_m(self.nominal_x_m[m], y_centre);
            y_centre = Some(centre[1]);
            *c = dem::dist(&apc(m), &centre) - r_m;
            if self.doppler_steps > 0 {
                s.centre_around_m[m] = self.around[m].centres_near_m(&bin, centre[1]);
            }
        }
        let k = self.wavenumber_rad_per_m;
        for (sub, phases) in self
            .subapertures
            .iter()
            .zip(s.phases.chunks_exact_mut(self.len))
        {
            let mut y_previous = None;
            for (m, p) in phases.iter_mut().enumerate() {
                let x_nom = self.nominal_x_m[m];
                let mut tan = sub.tan_squint;
                let mut x = bin.point_near_m(x_nom + r_m * tan, y_previous);
                y_previous = Some(x[1]);
                for _ in 0..self.doppler_steps {
                    let rate = bin.residual_rate_mps(&self.around[m], s.centre_around_m[m], &x);
                    tan = bin.step_tan(sub.sin_squint, rate);
                    x = bin.point_near_m(x_nom + r_m * tan, Some(x[1]));
                }
                let at_angle = bin.at_point_m(&apc(m), &x, tan);
                *p = (k * (at_angle - s.centre_m[m])) as f32;
            }
        }
    }

    fn altitude_m(&self) -> f64 {
        self.residual.altitude_m
    }

    /// The slow exact-per-bin reference of [`Self::apply`]: every Doppler bin `f` of the
    /// processed band is its own subaperture, at `sin φ = λ f / (2v)`, and every pulse `k` its
    /// own time sample: `y(k) = (1/n) Σ_f S(f) e^{j2π f k / n} e^{j4π δr(k, φ(f)) / λ}`, then
    /// `out = FFT(y)`. `O(n_az × band bins)` per range bin, in f64; for tests.
    pub fn apply_reference(&self, row: &[Complex32], r_m: f64) -> Vec<Complex32> {
        let n = self.n_az;
        let bins: Vec<(usize, f64)> = (0..n)
            .filter_map(|b| {
                let f = crate::numerics::fft::bin_frequency_hz(b, n, self.prf_hz);
                (f.abs() <= self.band_half_hz).then(|| {
                    let s = self.wavelength_m * f / (2.0 * self.residual.speed_mps);
                    (b, s / (1.0 - s * s).sqrt())
                })
            })
            .collect();
        let time: Vec<Complex<f64>> = (0..n)
            .map(|k| {
                let mut acc = Complex::new(0.0, 0.0);
                for &(b, tan_squint) in &bins {
                    let phase = 2.0 * PI * ((b * k) % n) as f64 / n as f64
                        + self.wavenumber_rad_per_m
                            * self
                                .residual
                                .residual_m(k as f64, r_m, tan_squint, self.height_m);
                    let s = row[b];
                    acc += Complex::new(s.re as f64, s.im as f64) * Complex::from_polar(1.0, phase);
                }
                acc / n as f64
            })
            .collect();
        (0..n)
            .map(|b| {
                let mut acc = Complex::new(0.0, 0.0);
                for (k, y) in time.iter().enumerate() {
                    acc +=
                        y * Complex::from_polar(1.0, -2.0 * PI * ((b * k) % n) as f64 / n as f64);
                }
                Complex32::new(acc.re as f32, acc.im as f32)
            })
            .collect()
    }
}

/// Multiplies `samples[i]` by `exp(j phases[i])` for the small f32 phases of the residual,
/// eight to a vector: the f32 counterpart of [`crate::numerics::phasor::cis`] (the quadrant
/// from the rounding constant `1.5·2²³`, a two-part π/2, Taylor polynomials of degree 9 and 8
/// on `[−π/4, π/4]`, truncation below 4·10⁻⁸); the f32 reduction loses about `|φ|·2⁻²⁴`,
/// 10⁻⁶ at 10 rad, which the residual's phases (a few radians) do not reach.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_small_avx2(samples: &mut [Complex32], phases: &[f32]) {
    rotate_small(samples, phases);
}

#[inline(always)]
fn rotate_small(samples: &mut [Complex32], phases: &[f32]) {
    const ROUNDER: f32 = 12_582_912.0; // 1.5 · 2²³
    const PI_2_HI: f32 = 1.570_796_4;
    const PI_2_LO: f32 = -4.371_139e-8;
    for (z, &phase) in samples.iter_mut().zip(phases) {
        let shifted = phase * std::f32::consts::FRAC_2_PI + ROUNDER;
        let q = shifted - ROUNDER;
        let quadrant = shifted.to_bits();
        let y = (phase - q * PI_2_HI) - q * PI_2_LO;
        let y2 = y * y;
        let sn = y
            * (1.0
                + y2 * (-1.0 / 6.0
                    + y2 * (1.0 / 120.0 + y2 * (-1.0 / 5040.0 + y2 * (1.0 / 362_880.0)))));
        let c = 1.0 + y2 * (-0.5 + y2 * (1.0 / 24.0 + y2 * (-1.0 / 720.0 + y2 * (1.0 / 40_320.0))));
        // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
        let odd = 0u32.wrapping_sub(quadrant & 1);
        let (s_bits, c_bits) = (sn.to_bits(), c.to_bits());
        let sin_bits = (s_bits & !odd) | (c_bits & odd);
        let cos_bits = (c_bits & !odd) | (s_bits & odd);
        let sin_flip = (quadrant & 2) << 30;
        let cos_flip = ((quadrant ^ (quadrant >> 1)) & 1) << 31;
        let (cos, sin) = (
            f32::from_bits(cos_bits ^ cos_flip),
            f32::from_bits(sin_bits ^ sin_flip),
        );
        *z = Complex32::new(z.re * cos - z.im * sin, z.re * sin + z.im * cos);
    }
}

/// Calls `f(q, b)` for the `count` consecutive Doppler bins from the signed bin `start`, `b`
/// the bin's index in the `n`-point FFT order (at most one wrap, since `count ≤ n`).
#[inline]
fn for_each_bin(n: usize, start: isize, count: usize, mut f: impl FnMut(usize, usize)) {
    let b0 = start.rem_euclid(n as isize) as usize;
    let first = count.min(n - b0);
    for q in 0..first {
        f(q, b0 + q);
    }
    for q in first..count {
        f(q, q - first);
    }
}

/// The smallest `2^a 3^b 5^c ≥ n`: rustfft's fastest sizes.
fn fast_len(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1;
    while p5 < best {
        let mut p3 = p5;
        while p3 < best {
            let mut p = p3;
            while p < n {
                p *= 2;
            }
            best = best.min(p);
            p3 *= 3;
        }
        p5 *= 5;
    }
    best
}

#[cfg(test)]
mod tests;
