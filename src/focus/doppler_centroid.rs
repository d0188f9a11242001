//! # Doppler-centroid estimation from the data: the ACCC (Madsen 1989)
//!
//! `processing.doppler_centroid = "estimate"`: the frequency-domain focusers process about a
//! centroid measured on the data, not taken from the known geometry.
//!
//! **The estimator.** For a stationary azimuth signal `s(η)` sampled at the PRF, the lag-one
//! autocorrelation is the power spectrum's first Fourier coefficient (Wiener–Khinchin):
//! `R(1) = Σ_k s(k+1) s*(k) ∝ ∫ P(f) exp(j2π f / PRF) df`. For a spectrum symmetric about
//! `f_dc` on the PRF circle its phase is `2π f_dc / PRF`, so
//!
//! `f_dc = PRF / (2π) · arg Σ_k s(k+1) s*(k)`   (Madsen, IEEE TAES 25(2), 1989; C&W §12.3)
//!
//! — the **fractional** centroid, within `[−PRF/2, PRF/2)`, summed over every range bin and
//! pulse pair of a block: the *average cross-correlation coefficient* (ACCC) estimator. It is
//! the power-weighted circular mean of the Doppler spectrum, so the slow exact reference
//! ([`power_spectrum_centroid_reference`]) takes each range bin's zero-padded DFT and sums
//! `|S(f_b)|² exp(j2π f_b / PRF)` over its bins: the same number, by the identity above.
//!
//! **Where.** On the range-compressed data after **first-order MoCo** along the strategy's
//! estimated track (when `processing.moco` is not `"none"`), which is where the focusers'
//! azimuth processing starts (`range_doppler` pass 1): the platform's LOS motion, a Doppler
//! shift of hundreds of Hz on the paper's track, is then removed, and what is left is the
//! pattern's centroid as the focuser sees it (plus what the strategy's navigation error
//! leaves). Second-order MoCo's range-dependent remainder is not applied: its Doppler is the
//! time derivative of a decimetre-scale differential LOS, a few Hz at most. The estimate
//! therefore depends on the strategy and is made per strategy.
//!
//! **Blocks.** The swath's columns (`range_doppler::swath_columns`) are split into
//! [`RANGE_BLOCKS`] equal range blocks and the pulse pairs into azimuth blocks of
//! [`AZIMUTH_BLOCK_PULSES`] pairs (0.85 s at 600 Hz, about half a 10 km aperture, so a block
//! sees the whole beam of the targets in it and its pattern-weighted spectrum). Each block
//! reports its own centroid and its correlation coefficient `|Σ s(k+1) s*(k)| / Σ (|s(k)|² +
//! |s(k+1)|²)/2` (1 for a pure tone, near 0 for noise); the per-range profile sums over
//! azimuth, the per-azimuth profile over range. The focusers take **one** value, the total sum
//! over every block (the energy-weighted ACCC): they process a range-invariant centroid.
//!
//! **Ambiguity number.** The ACCC only sees `f_dc` modulo the PRF. The integer `m` in
//! `f_dc = f_frac + m · PRF` is taken from the **nominal geometry**, the centroid of the known
//! mounting squint `2 v sin θ_sq / λ` (`radar.squint_deg`): the alias of `f_frac` nearest to
//! it. That is right while the true centroid lies within ±PRF/2 of the nominal one (an attitude
//! or crab error below about `PRF λ / (4 v)`, 3.6° at the default X band). A real processor
//! resolves `m` from the data too — by the multi-look cross-correlation (MLCC, Wong & Cumming
//! 1996) or multi-look beat frequency (MLBF) methods, which exploit the range-frequency
//! dependence of the Doppler — and neither is built here.
//!
//! **No signal.** A block with no energy (or an exactly zero correlation) has no phase: it
//! reports `null`, never NaN. If the whole swath has none, [`estimate`] is an error that names
//! `processing.doppler_centroid` and the way out.
//!
//! **A body-fixed antenna** (`radar.antenna_steering = "body"`, where `"estimate"` is the
//! default) yawed by a constant `ψ` in straight flight does **not** have the centroid `2 v sin
//! ψ / λ` of a mounting squint `ψ`: its beam centre has `ŝ_x = −sin ψ sin θ_l` (echo.rs,
//! "Body-fixed antenna"), so `f_dc(R) = −2 v sin ψ sin θ_l(R) / λ`, range dependent (−2° on
//! `ideal`: 288.6 Hz at 9.82 km to 292.0 Hz at 10.18 km, against 335.3 Hz for a 2° squint).
//! The focusers still take the **one** swath value (290.3 Hz there): the swath's edges are
//! then 1.7 Hz, `δu = δf La / 2v = 0.0068`, off their own centre. The processed band's edges
//! are the pattern's nulls, so the energy cut is `∫₀^δu sinc²(1 − e) de ≈ δu³/3` (10⁻⁷) and
//! the window taken `δu` off centre moves the peak at second order in `δu`: below 10⁻³ dB,
//! and every target of `tests/body_steering.rs` is at theory at both edges. A range-varying
//! centroid would matter for larger yaw or pitch spreads across wider swaths (the spread is
//! `2 v sin ψ Δ(sin θ_l) / λ`); it is not built. The ambiguity number still comes from the
//! mounting squint alone, so `|f_dc − 2 v sin θ_sq / λ|` must stay below `PRF / 2`: a yaw
//! below about `asin(PRF λ / (4 v sin θ_l))`, 2.07° at 10 km on `ideal` (the −2° of the test is
//! 8 Hz inside it). The estimator is
//! tested on a mounting squint (`tests/doppler_centroid.rs`) and on a yawed body-fixed
//! antenna (`tests/body_steering.rs`).

use super::range_compression::RangeSpectrum;
use super::range_doppler::swath_columns;
use crate::moco::MocoGeometry;
use crate::numerics::fft::bin_frequency_hz;
use crate::scene::{C_MPS, Scene};
use num_complex::{Complex32, Complex64};
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use serde::Serialize;
use std::f64::consts::PI;
use std::ops::Range;
use std::sync::Arc;

/// Range blocks across the swath (fewer when the swath has fewer columns).
pub const RANGE_BLOCKS: usize = 8;

/// Pulse pairs per azimuth block.
pub const AZIMUTH_BLOCK_PULSES: usize = 512;

/// The lag-one correlation sum of a block and its energy.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Correlation {
    /// `Σ s(k+1) s*(k)` over the block's pulse pairs and range bins.
    pub lag_one: Complex64,
    /// `Σ (|s(k)|² + |s(k+1)|²) / 2` over the same pairs: `|lag_one| ≤ energy`.
    pub energy: f64,
}

impl Correlation {
    fn add(&mut self, other: &Correlation) {
        self.lag_one += other.lag_one;
        self.energy += other.energy;
    }

    /// The fractional centroid `PRF/(2π) · arg lag_one`, Hz in `(−PRF/2, PRF/2]`; `None`
    /// without energy or correlation (module doc, "No signal").
    pub fn fractional_hz(&self, prf_hz: f64) -> Option<f64> {
        (self.energy > 0.0 && self.lag_one.norm() > 0.0)
            .then(|| prf_hz / (2.0 * PI) * self.lag_one.arg())
    }

    /// `|lag_one| / energy`, in `[0, 1]`; 0 without energy.
    pub fn coefficient(&self) -> f64 {
        if self.energy > 0.0 {
            self.lag_one.norm() / self.energy
        } else {
            0.0
        }
    }
}

fn widen(v: Complex32) -> Complex64 {
    Complex64::new(v.re as f64, v.im as f64)
}

/// The fast path: the lag-one correlation along azimuth of the columns `cols` of `rows`, a
/// row-major `[pulse][n_rg]` block, over its consecutive pulse pairs.
pub fn lag_one(rows: &[Complex32], n_rg: usize, cols: Range<usize>) -> Correlation {
    let mut c = Correlation::default();
    for (a, b) in rows.chunks_exact(n_rg).zip(rows.chunks_exact(n_rg).skip(1)) {
        for j in cols.clone() {
            let (a, b) = (widen(a[j]), widen(b[j]));
            c.lag_one += b * a.conj();
            c.energy += 0.5 * (a.norm_sqr() + b.norm_sqr());
        }
    }
    c
}

/// The slow exact reference of [`lag_one`]: per column, the power spectrum `|S(f_b)|²` of the
/// `2N`-point zero-padded DFT (direct sum, `O(N²)`), and its circular first moment
/// `Σ_b |S(f_b)|² exp(j2π b / 2N) / 2N` — the linear lag-one correlation by Wiener–Khinchin
/// (the padding makes the circular lag the linear one). The energy is the time-domain sum.
pub fn power_spectrum_centroid_reference(
    rows: &[Complex32],
    n_rg: usize,
    cols: Range<usize>,
) -> Correlation {
    let n = rows.len() / n_rg;
    let m = 2 * n;
    let mut c = Correlation::default();
    for j in cols {
        let s: Vec<Complex64> = (0..n).map(|k| widen(rows[k * n_rg + j])).collect();
        for b in 0..m {
            let spectrum: Complex64 = s
                .iter()
                .enumerate()
                .map(|(k, &v)| {
                    v * Complex64::from_polar(1.0, -2.0 * PI * (b * k) as f64 / m as f64)
                })
                .sum();
            let bin = Complex64::from_polar(1.0, 2.0 * PI * b as f64 / m as f64);
            c.lag_one += spectrum.norm_sqr() * bin / m as f64;
        }
        for k in 1..n {
            c.energy += 0.5 * (s[k - 1].norm_sqr() + s[k].norm_sqr());
        }
    }
    c
}

/// The alias of `fractional_hz` nearest to `nominal_hz` (module doc, "Ambiguity number"):
/// `(f_frac + m PRF, m)`.
pub fn unwrap_about(fractional_hz: f64, nominal_hz: f64, prf_hz: f64) -> (f64, i64) {
    let m = ((nominal_hz - fractional_hz) / prf_hz).round();
    (fractional_hz + m * prf_hz, m as i64)
}

/// One range block's estimate, over every azimuth block.
#[derive(Debug, Clone, Serialize)]
pub struct RangeBlock {
    /// The block's centre slant range.
    pub range_m: f64,
    /// Its centroid, unwrapped about the nominal one; `null` without signal.
    pub hz: Option<f64>,
    pub coefficient: f64,
    /// The block's share of the swath's energy: a block that holds no scatterer of its own
    /// sees only the range sidelobes of its neighbours' migration curves, cut at its edge,
    /// and its centroid is biased toward the part of the aperture nearest to it.
    pub energy_share: f64,
}

/// One azimuth block's estimate, over every range block.
#[derive(Debug, Clone, Serialize)]
pub struct AzimuthBlock {
    /// The along-track position of the block's centre pulse, `v t`.
    pub azimuth_m: f64,
    pub hz: Option<f64>,
    pub coefficient: f64,
    pub energy_share: f64,
}

/// What [`estimate`] measured.
#[derive(Debug, Clone, Serialize)]
pub struct CentroidEstimate {
    /// The centroid the focusers take: `fractional_hz + ambiguity · PRF`.
    pub doppler_centroid_hz: f64,
    /// The ACCC over the whole swath and flight, within ±PRF/2.
    pub fractional_hz: f64,
    /// The ambiguity number, from the nominal centroid.
    pub ambiguity: i64,
    /// The nominal centroid, from the known squint.
    pub nominal_hz: f64,
    /// The whole data's correlation coefficient.
    pub coefficient: f64,
    pub range_blocks: Vec<RangeBlock>,
    pub azimuth_blocks: Vec<AzimuthBlock>,
}

/// Estimates the Doppler centroid of `spectrum` (the range spectra, `[f_τ][t]`), after
/// first-order MoCo along `first_order` when given (module doc).
pub fn estimate(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    first_order: Option<&MocoGeometry>,
    planner: &mut FftPlanner<f32>,
) -> Result<CentroidEstimate, String> {
    let grid = spectrum.grid;
    let (n_az, n_rg, prf_hz) = (grid.n_az, grid.n_rg, grid.prf_hz);
    let (first, last) = swath_columns(scene, n_rg, grid.fast_time_start_s, grid.sample_rate_hz);
    let width = last + 1 - first;
    let n_range = RANGE_BLOCKS.min(width);
    let range_cols: Vec<Range<usize>> = (0..n_range)
        .map(|b| first + b * width / n_range..first + (b + 1) * width / n_range)
        .collect();
    let n_pairs = n_az.saturating_sub(1);
    let n_azimuth = n_pairs.div_ceil(AZIMUTH_BLOCK_PULSES);
    let ifft = planner.plan_fft_inverse(n_rg);
    let blocks: Vec<Vec<Correlation>> = (0..n_azimuth)
        .into_par_iter()
        .map(|a| {
            let k0 = a * AZIMUTH_BLOCK_PULSES;
            let k_end = (k0 + AZIMUTH_BLOCK_PULSES + 1).min(n_az);
            let rows = compressed_pulses(spectrum, scene, first_order, k0..k_end, &ifft);
            range_cols
                .iter()
                .map(|cols| lag_one(&rows, n_rg, cols.clone()))
                .collect()
        })
        .collect();

    let nominal_hz = scene.radar.doppler_centroid_hz(scene.platform.speed_mps);
    let unwrap = |c: &Correlation| {
        c.fractional_hz(prf_hz)
            .map(|f| unwrap_about(f, nominal_hz, prf_hz).0)
    };
    let mut total = Correlation::default();
    blocks.iter().flatten().for_each(|c| total.add(c));
    let share = |c: &Correlation| {
        if total.energy > 0.0 {
            c.energy / total.energy
        } else {
            0.0
        }
    };
    let range_blocks = range_cols
        .iter()
        .enumerate()
        .map(|(b, cols)| {
            let mut c = Correlation::default();
            blocks.iter().for_each(|row| c.add(&row[b]));
            RangeBlock {
                range_m: grid.slant_range_m(0.5 * (cols.start + cols.end - 1) as f64),
                hz: unwrap(&c),
                coefficient: c.coefficient(),
                energy_share: share(&c),
            }
        })
        .collect();
    let azimuth_blocks = blocks
        .iter()
        .enumerate()
        .map(|(a, row)| {
            let mut c = Correlation::default();
            row.iter().for_each(|r| c.add(r));
            let pairs = AZIMUTH_BLOCK_PULSES.min(n_pairs - a * AZIMUTH_BLOCK_PULSES);
            let centre = a * AZIMUTH_BLOCK_PULSES + pairs / 2;
            AzimuthBlock {
                azimuth_m: scene.platform.speed_mps * centre as f64 / prf_hz,
                hz: unwrap(&c),
                coefficient: c.coefficient(),
                energy_share: share(&c),
            }
        })
        .collect();
    let fractional_hz = total.fractional_hz(prf_hz).ok_or_else(|| {
        "processing.doppler_centroid = \"estimate\" found no signal in the swath to estimate \
         the Doppler centroid from: set processing.doppler_centroid to \"zero\" or a number in Hz"
            .to_string()
    })?;
    let (doppler_centroid_hz, ambiguity) = unwrap_about(fractional_hz, nominal_hz, prf_hz);
    Ok(CentroidEstimate {
        doppler_centroid_hz,
        fractional_hz,
        ambiguity,
        nominal_hz,
        coefficient: total.coefficient(),
        range_blocks,
        azimuth_blocks,
    })
}

/// Pulses `pulses` range-compressed in the time domain, `[pulse][n_rg]`: each pulse's range
/// spectrum times the first-order MoCo phase `exp(+j4π (f0 + f_τ) Δr_ref(t_k) / c)` (MODEL.md
/// §6, evaluated exactly in f64 per sample), then the range IFFT (unnormalised: the ACCC's
/// phase does not depend on a scale).
fn compressed_pulses(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    first_order: Option<&MocoGeometry>,
    pulses: Range<usize>,
    ifft: &Arc<dyn Fft<f32>>,
) -> Vec<Complex32> {
    let grid = spectrum.grid;
    let n_rg = grid.n_rg;
    let k0 = pulses.start;
    let mut rows = spectrum.pulses(pulses);
    let mut scratch = vec![Complex32::new(0.0, 0.0); ifft.get_inplace_scratch_len()];
    for (p, row) in rows.chunks_exact_mut(n_rg).enumerate() {
        if let Some(g) = first_order {
            let dr_m = g.reference_los_error_m(k0 + p);
            for (j, v) in row.iter_mut().enumerate() {
                if !spectrum.in_band[j] {
                    continue;
                }
                let f_hz = scene.radar.carrier_hz + bin_frequency_hz(j, n_rg, grid.sample_rate_hz);
                let (s, c) = (4.0 * PI * f_hz * dr_m / C_MPS).sin_cos();
                *v *= Complex32::new(c as f32, s as f32);
            }
        }
        ifft.process_with_scratch(row, &mut scratch);
    }
    rows
}

/// The centroid an image is processed about, and how it was decided: the report's
/// `doppler_centroid_hz`.
#[derive(Debug, Clone, Serialize)]
pub struct CentroidUsed {
    /// `"nominal"`, `"estimate"`, `"zero"` or `"hz"` (`processing.doppler_centroid`).
    pub mode: &'static str,
    /// The value the focusers took, Hz.
    pub used_hz: f64,
    /// What the data gave, for `"estimate"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<CentroidEstimate>,
}

/// The scene the focusers should see for an image of `spectrum` along the estimated track
/// `track_m`, and the centroid it fixes: for `processing.doppler_centroid = "estimate"`, a copy
/// whose centroid is the [`estimate`] from the data after first-order MoCo along `track_m`
/// (under the focusers' own rule for when MoCo runs); otherwise `scene` itself.
pub fn resolve<'a>(
    scene: &'a Scene,
    spectrum: &RangeSpectrum,
    track_m: &[[f64; 3]],
    planner: &mut FftPlanner<f32>,
) -> Result<(std::borrow::Cow<'a, Scene>, CentroidUsed), String> {
    use crate::scene::DopplerCentroid as Mode;
    let mode = scene.processing.doppler_centroid;
    let name = match mode {
        Mode::Nominal => "nominal",
        Mode::Estimate => "estimate",
        Mode::Zero => "zero",
        Mode::Hz(_) => "hz",
    };
    if mode != Mode::Estimate {
        let used_hz = super::doppler_centroid_hz(scene);
        let used = CentroidUsed {
            mode: name,
            used_hz,
            estimate: None,
        };
        return Ok((std::borrow::Cow::Borrowed(scene), used));
    }
    let geometry = MocoGeometry::new(scene, track_m.to_vec());
    let (first_order, _, _) = super::range_doppler::moco_steps(scene, Some(&geometry));
    let measured = estimate(spectrum, scene, first_order, planner)?;
    let mut resolved = scene.clone();
    resolved.processing.doppler_centroid = Mode::Hz(measured.doppler_centroid_hz);
    let used = CentroidUsed {
        mode: name,
        used_hz: measured.doppler_centroid_hz,
        estimate: Some(measured),
    };
    Ok((std::borrow::Cow::Owned(resolved), used))
}
