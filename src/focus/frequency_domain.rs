//! # The frequency-domain focusers' shared passes
//!
//! Range-Doppler ([`super::range_doppler`]), chirp scaling ([`super::chirp_scaling`]) and ω-K
//! ([`super::omega_k`]) run through the same three passes over the same workspace buffer
//! (`range_doppler`'s module doc describes them), with the same first-order MoCo and azimuth
//! FFT in pass 1, the same second-order MoCo, azimuth window and azimuth IFFT in pass 3, and
//! the same SLC grid. They differ in three places, which a [`Variant`] supplies:
//!
//! - **pass 1**, in the 2-D frequency domain `[f_τ][f_η]`: a phase quadratic in `f_τ` per
//!   Doppler bin ([`Variant::pass1`]), formed by the same recurrence as the RDA's SRC and bulk
//!   RCMC;
//! - **pass 2**, per Doppler row ([`Variant::range_row`]): from that row's `n_rg`
//!   range-frequency samples to its swath bins in the range-Doppler domain, range-compressed
//!   and migration-corrected;
//! - **pass 3**, a phase per `(r, f_η)` that turns the variant's range-Doppler data into the
//!   RDA's (`exp(−j4π r f0 D / c)` at a target's own bin `r`), affine and quadratic in `r`
//!   ([`Variant::pre_azimuth`]): applied before second-order MoCo (which needs the RDA's
//!   azimuth-time signal), or merged with the RDA's azimuth matched filter without it.
//!
//! So each variant reuses the RDA's MoCo, matched filter and azimuth window exactly, and the
//! images are scored identically. The RDA itself runs its own code path, unchanged.

use crate::numerics::fft::FftPair;
use crate::numerics::phasor::{Phasors, rotate_affine};
use num_complex::Complex32;

/// What every pass shares: the grid and the geometry, per call.
pub(crate) struct Shared<'a> {
    pub n_rg: usize,
    pub fs_hz: f64,
    pub speed_mps: f64,
    pub carrier_hz: f64,
    pub reference_range_m: f64,
    /// Fast time of range sample 0, s.
    pub fast_time_start_s: f64,
    /// Absolute Doppler of each azimuth bin, unwrapped about the centroid, Hz
    /// ([`super::unwrapped_dopplers_hz`]).
    pub dopplers_hz: &'a [f64],
    /// The Doppler centroid the band is processed about, Hz ([`super::doppler_centroid_hz`]).
    pub doppler_centroid_hz: f64,
    /// First range column of the image.
    pub first: usize,
    /// Secondary range compression on (`processing.src`).
    pub src: bool,
    /// The variant applies its [`Variant::pre_azimuth`] phase itself at the end of pass 2
    /// (second-order MoCo runs and [`Variant::pre_azimuth_in_pass2`]), so pass 3 does not.
    pub pre_azimuth_in_pass2: bool,
    /// The range FFT pair.
    pub range: &'a FftPair,
}

/// A pass-2 worker's buffers.
pub(crate) struct RowScratch {
    pub fft: Vec<Complex32>,
    pub phases: Vec<f64>,
    pub buf: Vec<Complex32>,
}

/// The pass-3 phase `α r + β + γ (r − R_ref)²` of one Doppler bin, rad (`r` in metres).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct RangePhase {
    pub alpha_rad_per_m: f64,
    pub beta_rad: f64,
    pub gamma_rad_per_m2: f64,
}

/// What a frequency-domain focuser does differently from the RDA.
pub(crate) trait Variant: Sync {
    /// Pass 1's phase per Doppler bin `(linear, quadratic)`: `linear·f_τ − quadratic·f_τ²`
    /// (the RDA's convention), or `None` for no pass-1 phase.
    fn pass1(&self, shared: &Shared, migration: &[Option<f64>]) -> Option<Vec<(f64, f64)>>;
    /// Pass 2 for Doppler bin `b` (migration factor `d`): `row` holds its `n_rg` range
    /// frequencies in FFT order (and may be overwritten); `out` receives the `out.len()` range
    /// bins from column `shared.first` on, in the range-Doppler domain, scaled as the RDA's
    /// (`1/n_rg` per range IFFT).
    fn range_row(
        &self,
        shared: &Shared,
        b: usize,
        d: f64,
        row: &mut [Complex32],
        out: &mut [Complex32],
        scratch: &mut RowScratch,
    );
    /// Pass-3 phase of bin `b` (migration factor `d`) that turns this variant's range-Doppler
    /// data into the RDA's.
    fn pre_azimuth(&self, shared: &Shared, b: usize, d: f64) -> RangePhase;
    /// Whether the variant's `range_row` applies the [`Self::pre_azimuth`] phase to its output
    /// when [`Shared::pre_azimuth_in_pass2`] says so: on the row while it is in cache, instead
    /// of a pass of its own over pass 3's rows before second-order MoCo.
    fn pre_azimuth_in_pass2(&self) -> bool {
        false
    }
    /// Length of the pass-2 `phases` and `buf` scratch.
    fn scratch_len(&self, shared: &Shared) -> (usize, usize);
}

/// A pass-3 phase over the swath's range bins, per Doppler bin, applied by recurrence along
/// `r` (affine part: a constant step; quadratic part: a step that advances by
/// `exp(j 2γ Δr²)` per bin), restarted exactly every `period` bins of the swath whatever the
/// blocks, as the RDA's matched filter is, so that the image does not depend on the
/// partition.
pub(crate) struct RecurrentPhase {
    phase: Vec<RangePhase>,
    curvature: Phasors,
    reference_range_m: f64,
    range_spacing_m: f64,
    period: usize,
}

/// A worker's state for [`RecurrentPhase`].
pub(crate) struct RecurrentState {
    phases: Vec<f64>,
    now: Phasors,
    step: Phasors,
}

impl RecurrentState {
    pub fn new(n: usize) -> Self {
        Self {
            phases: vec![0.0; n],
            now: Phasors::ones(n),
            step: Phasors::ones(n),
        }
    }
}

impl RecurrentPhase {
    pub fn new(
        phase: Vec<RangePhase>,
        reference_range_m: f64,
        range_spacing_m: f64,
        period: usize,
    ) -> Self {
        let curvature = Phasors::exact(
            &phase
                .iter()
                .map(|p| 2.0 * p.gamma_rad_per_m2 * range_spacing_m * range_spacing_m)
                .collect::<Vec<_>>(),
        );
        Self {
            phase,
            curvature,
            reference_range_m,
            range_spacing_m,
            period,
        }
    }

    /// Multiplies the `[r][f_η]` rows of `block` (swath bins `i0, i0 + 1, …`, bin `i` at range
    /// `r_of(i)`) by `weights · exp(j phase)`.
    pub fn apply(
        &self,
        block: &mut [Complex32],
        i0: usize,
        r_of: impl Fn(usize) -> f64,
        weights: Option<&[f32]>,
        state: &mut RecurrentState,
    ) {
        let n = self.phase.len();
        let dr = self.range_spacing_m;
        for (di, row) in block.chunks_exact_mut(n).enumerate() {
            let i = i0 + di;
            if di == 0 || i.is_multiple_of(self.period) {
                let restart = i / self.period * self.period;
                let r = r_of(restart);
                let x = r - self.reference_range_m;
                for (p, c) in state.phases.iter_mut().zip(&self.phase) {
                    *p = c.alpha_rad_per_m * r + c.beta_rad + c.gamma_rad_per_m2 * x * x;
                }
                state.now.set(&state.phases);
                for (p, c) in state.phases.iter_mut().zip(&self.phase) {
                    *p = c.alpha_rad_per_m * dr + c.gamma_rad_per_m2 * dr * (2.0 * x + dr);
                }
                state.step.set(&state.phases);
                for _ in restart..i {
                    state.now.advance(&state.step);
                    state.step.advance(&self.curvature);
                }
            }
            rotate_affine(row, weights, &mut state.now, &state.step);
            state.step.advance(&self.curvature);
        }
    }
}
