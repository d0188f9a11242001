//! # Chirp scaling algorithm (CSA)
//!
//! Cumming & Wong ch. 7 (C&W eqs. 7.17–7.34), on the range-compressed spectra that every
//! strategy shares, through the range-Doppler focuser's three passes, workspace, MoCo and
//! grid (`focus::frequency_domain`); **no interpolation**: range cell migration is corrected
//! by phase multiplies alone.
//!
//! The data are already range-compressed, and the CSA needs a range chirp to scale, so pass 1
//! puts one back: in the 2-D frequency domain, after first-order MoCo and the azimuth FFT,
//! every range frequency is multiplied by `exp(−jπ f_τ² / K)` with `K = Kr`, the transmitted
//! chirp rate. The data are then the raw data's 2-D spectrum (up to the range filter's window
//! and equalisation), occupying the same `Tp` of fast time, which the raw record holds. Then:
//!
//! 1. (pass 2) range IFFT → range-Doppler domain. A target at `R0` is a chirp of rate
//!    `K_m = K / (1 − K / K_src)`, `1/K_src = c R f_η² / (2 v² f0³ D³)` (C&W eq. 7.18), centred
//!    at its migrated delay `2 R0 / (c D)`, `D = D(f_η)` as in the RDA;
//! 2. chirp scaling: multiply by `exp(jπ K_m C_s (τ − τ_ref)²)`, `C_s = 1/D − 1`,
//!    `τ_ref = 2 R_ref / (c D)` (C&W eq. 7.30, broadside `D_ref = 1`): every target's chirp
//!    is moved to `2 R0 / c + 2 R_ref (1/D − 1) / c`, the reference range's migration, and its
//!    rate becomes `K_m (1 + C_s) = K_m / D`; a phase `Δθ = (4π K_m / c²)(1 − D)(R0 − R_ref)² /
//!    D²` is left (the completing-the-square remainder, C&W eq. 7.33);
//! 3. range FFT; range compression, SRC and bulk RCMC together: multiply by
//!    `exp(+jπ D f_τ² / K_m) exp(+j2π f_τ · 2 R_ref (1/D − 1) / c)` (C&W eq. 7.32); range IFFT
//!    (the three range transforms are scaled `1/n_rg²` in all);
//! 4. (pass 3) the residual phase `exp(−jΔθ(r))` and the RDA's azimuth matched filter
//!    (C&W eq. 7.34), second-order MoCo between the two when it runs (after range compression
//!    and RCMC, back in azimuth time, as the RDA does it, MODEL.md §6).
//!
//! **Approximations** (C&W §7.3.4, §7.6): `K_m` (the SRC) is evaluated at `R_ref` for every
//! range; the range-Doppler signal is taken as linear FM (the cubic and higher terms of
//! `sqrt((f0 + f_τ)² − (c f_η / 2v)²)` in `f_τ` are ignored, as by the RDA's SRC); the scaled
//! chirp's band is `B / D` (a stretch below 4·10⁻⁴ at the default band edge). On the default
//! broadside geometry each is a small fraction of a radian; the stress scene shows where they
//! are not (docs/focusers.md).
//!
//! **Squint**: the Doppler bins are unwrapped about the centroid (`focus` module doc), and
//! every step above holds at the absolute Doppler. `D_ref = 1` is kept under squint: the
//! targets are registered at their zero-Doppler ranges, as by the other focusers (C&W's
//! `D_ref = D(f_dc)` would register them at `R0 / D_ref`); the scaled band is then `B / D`,
//! the zero-Doppler band of the exact mapping.
//!
//! Assumptions: the Doppler band within the PRF about the centroid, the stop-and-go model, the raw
//! record holding every target's chirp (it was sized for the raw echoes, which have the same
//! extent).

use super::Slc;
use super::frequency_domain::{RangePhase, RowScratch, Shared, Variant};
use super::range_compression::RangeSpectrum;
use super::range_doppler::{FocusWorkspace, focus_variant};
use crate::moco::MocoGeometry;
use crate::numerics::fft::bin_frequency_hz;
use crate::numerics::phasor::cos_sin;
use crate::scene::{C_MPS, Scene};
use num_complex::Complex32;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The CSA's parameters.
pub struct ChirpScaling {
    /// The range chirp rate `K` that pass 1 restores, Hz/s.
    pub chirp_rate_hz_per_s: f64,
}

impl ChirpScaling {
    pub fn new(scene: &Scene) -> Self {
        Self {
            chirp_rate_hz_per_s: scene.radar.chirp_rate_hz_per_s(),
        }
    }

    /// The range-Doppler chirp rate `K_m` at the reference range (C&W eq. 7.18), with SRC
    /// unless `processing.src = false`.
    pub(crate) fn modified_rate_hz_per_s(&self, shared: &Shared, doppler_hz: f64, d: f64) -> f64 {
        let inv_ksrc = if shared.src {
            C_MPS * shared.reference_range_m * doppler_hz * doppler_hz
                / (2.0 * shared.speed_mps.powi(2) * shared.carrier_hz.powi(3) * d.powi(3))
        } else {
            0.0
        };
        1.0 / (1.0 / self.chirp_rate_hz_per_s - inv_ksrc)
    }
}

/// Focuses the shared range spectra by chirp scaling along an estimated track, with the same
/// two-step MoCo as [`super::range_doppler::focus_estimated`].
pub fn focus_estimated(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    estimate: Option<&MocoGeometry>,
    workspace: &mut FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Slc {
    let csa = ChirpScaling::new(scene);
    focus_variant(spectrum, scene, estimate, &csa, workspace, planner)
}

impl Variant for ChirpScaling {
    fn pass1(&self, _shared: &Shared, migration: &[Option<f64>]) -> Option<Vec<(f64, f64)>> {
        // exp(−jπ f_τ² / K) on every carried Doppler row: the range chirp back.
        let q = PI / self.chirp_rate_hz_per_s;
        Some(
            migration
                .iter()
                .map(|d| (0.0, d.map_or(0.0, |_| q)))
                .collect(),
        )
    }

    fn range_row(
        &self,
        shared: &Shared,
        b: usize,
        d: f64,
        row: &mut [Complex32],
        out: &mut [Complex32],
        scratch: &mut RowScratch,
    ) {
        let n = shared.n_rg;
        let fs = shared.fs_hz;
        let r_ref = shared.reference_range_m;
        let km = self.modified_rate_hz_per_s(shared, shared.dopplers_hz[b], d);
        let cs = 1.0 / d - 1.0;
        shared
            .range
            .inverse
            .process_with_scratch(row, &mut scratch.fft);
        // Chirp scaling, in fast time: sample i is at τ0 + i/fs, its phase
        // A (i/fs − τ_ref)² with τ_ref from the record's start.
        let tau_ref = 2.0 * r_ref / (C_MPS * d) - shared.fast_time_start_s;
        let a = PI * km * cs;
        rotate_quadratic(
            row,
            a / (fs * fs),
            -2.0 * a * tau_ref / fs,
            a * tau_ref * tau_ref,
        );
        shared
            .range
            .forward
            .process_with_scratch(row, &mut scratch.fft);
        // Range compression with SRC (rate K_m / D) and the bulk RCMC to R_ref's migration:
        // q f² + l f, over the two runs of the FFT order (non-negative, then negative
        // frequencies), each quadratic in the bin index.
        let quadratic = PI * d / km;
        let linear = 2.0 * PI * 2.0 * r_ref * cs / C_MPS;
        let df = fs / n as f64;
        let positive = n.div_ceil(2);
        let (low, high) = row.split_at_mut(positive);
        for (run, f_start) in [(low, 0.0), (high, bin_frequency_hz(positive, n, fs))] {
            rotate_quadratic(
                run,
                quadratic * df * df,
                (2.0 * quadratic * f_start + linear) * df,
                quadratic * f_start * f_start + linear * f_start,
            );
        }
        shared
            .range
            .inverse
            .process_with_scratch(row, &mut scratch.fft);
        let scale = 1.0 / (n as f32 * n as f32);
        for (o, s) in out.iter_mut().zip(&row[shared.first..]) {
            *o = s * scale;
        }
        if shared.pre_azimuth_in_pass2 {
            // exp(−jΔθ(r)) on the swath's bins, r = r_first + i Δr: γ (x0 + i Δr)², x0 =
            // r_first − R_ref, as a quadratic in i.
            let gamma = self.pre_azimuth(shared, b, d).gamma_rad_per_m2;
            let dr = C_MPS / (2.0 * fs);
            let x0 = 0.5 * C_MPS * (shared.fast_time_start_s + shared.first as f64 / fs) - r_ref;
            rotate_quadratic(out, gamma * dr * dr, 2.0 * gamma * x0 * dr, gamma * x0 * x0);
        }
    }

    fn pre_azimuth_in_pass2(&self) -> bool {
        true
    }

    fn pre_azimuth(&self, shared: &Shared, b: usize, d: f64) -> RangePhase {
        // exp(−jΔθ), Δθ = (4π K_m / c²)(1 − D)(r − R_ref)² / D² (C&W eq. 7.33).
        let km = self.modified_rate_hz_per_s(shared, shared.dopplers_hz[b], d);
        RangePhase {
            alpha_rad_per_m: 0.0,
            beta_rad: 0.0,
            gamma_rad_per_m2: -4.0 * PI * km * (1.0 - d) / (C_MPS * C_MPS * d * d),
        }
    }

    fn scratch_len(&self, _shared: &Shared) -> (usize, usize) {
        (0, 0)
    }
}

/// Independent phasor recurrences in [`rotate_quadratic`]: one per lane, so that the loop
/// vectorises.
pub const LANES: usize = 8;
/// Samples between exact restarts of [`rotate_quadratic`]'s recurrences.
pub const RESTART: usize = 256;

/// `row[i] *= exp(j(a i² + b i + c))`, the phase in f64. The fast form of
/// [`crate::numerics::phasor::rotate`] with the
/// phases `a i² + b i + c` (the slow reference, compared in the tests): eight recurrences, lane
/// `l` over samples `l, l + 8, …`, whose step `exp(j(a(16 i + 64) + 8 b))` advances by
/// `exp(j 128 a)` per group, restarted every [`RESTART`] samples from
/// [`crate::numerics::phasor::cos_sin`] (3·10⁻⁹; the per-group curvature from libm). Each f64
/// multiplication adds about 10⁻¹⁶, and a step's 3·10⁻⁹ grows into at most 10⁻⁷ of phase over
/// the 32 steps to the next restart: below the f32 rounding (6·10⁻⁸ relative) that every
/// sample then takes, to within a factor 2.
///
/// On x86-64 with AVX2 the same arithmetic runs in 256-bit registers
/// (`rotate_quadratic_avx2`): the same IEEE operations in the same order, without FMA, so both
/// paths give the same bits (the unit test compares them), at under half the cost.
pub fn rotate_quadratic(row: &mut [Complex32], a: f64, b: f64, c: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { rotate_quadratic_avx2(row, a, b, c) };
        return;
    }
    rotate_quadratic_portable(row, a, b, c);
}

/// A block's starting phasors and steps, lane `l` at sample `i0 + l`: by the branch-free
/// polynomials of `phasor::cos_sin` (3·10⁻⁹), which vectorise (sixteen libm calls per restart
/// cost as much as the block's recurrences).
#[inline(always)]
fn restart(i0: usize, a: f64, b: f64, c: f64) -> [[f64; LANES]; 4] {
    let index = |l: usize| (i0 + l) as f64;
    let now: [(f64, f64); LANES] = std::array::from_fn(|l| {
        let i = index(l);
        cos_sin(a * i * i + b * i + c)
    });
    let step: [(f64, f64); LANES] =
        std::array::from_fn(|l| cos_sin(a * (16.0 * index(l) + 64.0) + 8.0 * b));
    [
        now.map(|p| p.0),
        now.map(|p| p.1),
        step.map(|p| p.0),
        step.map(|p| p.1),
    ]
}

/// `z *= (re + j im)` in f32, the order [`rotate_quadratic_avx2`] keeps.
#[inline(always)]
fn times(z: &mut Complex32, re: f64, im: f64) {
    let (re, im) = (re as f32, im as f32);
    *z = Complex32::new(z.re * re - z.im * im, z.re * im + z.im * re);
}

fn rotate_quadratic_portable(row: &mut [Complex32], a: f64, b: f64, c: f64) {
    let (curv_im, curv_re) = (2.0 * a * (LANES * LANES) as f64).sin_cos();
    for (block, chunk) in row.chunks_mut(RESTART).enumerate() {
        let [mut now_re, mut now_im, mut step_re, mut step_im] = restart(block * RESTART, a, b, c);
        for group in chunk.chunks_mut(LANES) {
            for (l, z) in group.iter_mut().enumerate() {
                times(z, now_re[l], now_im[l]);
            }
            for l in 0..LANES {
                let (x, y) = (now_re[l], now_im[l]);
                now_re[l] = x * step_re[l] - y * step_im[l];
                now_im[l] = x * step_im[l] + y * step_re[l];
                let (x, y) = (step_re[l], step_im[l]);
                step_re[l] = x * curv_re - y * curv_im;
                step_im[l] = x * curv_im + y * curv_re;
            }
        }
    }
}

/// [`rotate_quadratic_portable`] with each group's eight lanes in two pairs of 256-bit f64
/// registers (the phasors and steps) and its eight samples in two f32 registers.
///
/// # Safety
/// AVX2 is available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rotate_quadratic_avx2(row: &mut [Complex32], a: f64, b: f64, c: f64) {
    use std::arch::x86_64::*;
    let (curv_im, curv_re) = (2.0 * a * (LANES * LANES) as f64).sin_cos();
    let (cr, ci) = (_mm256_set1_pd(curv_re), _mm256_set1_pd(curv_im));
    // x · s − y · t and x · t + y · s, the portable order.
    let turn = |x: __m256d, y: __m256d, s: __m256d, t: __m256d| {
        (
            _mm256_sub_pd(_mm256_mul_pd(x, s), _mm256_mul_pd(y, t)),
            _mm256_add_pd(_mm256_mul_pd(x, t), _mm256_mul_pd(y, s)),
        )
    };
    for (block, chunk) in row.chunks_mut(RESTART).enumerate() {
        let mut p = restart(block * RESTART, a, b, c);
        // SAFETY: AVX2 is enabled for this function. The f64 loads and stores read and write
        // lanes 0..4 and 4..8 of the eight-lane arrays; group `g` is eight whole samples of
        // `chunk` (`chunks_exact_mut`), sixteen f32, loaded and stored as two halves of eight.
        unsafe {
            let load = |v: &[f64; LANES]| {
                [
                    _mm256_loadu_pd(v.as_ptr()),
                    _mm256_loadu_pd(v.as_ptr().add(4)),
                ]
            };
            let (mut nr, mut ni) = (load(&p[0]), load(&p[1]));
            let (mut sr, mut si) = (load(&p[2]), load(&p[3]));
            let mut groups = chunk.chunks_exact_mut(LANES);
            for group in &mut groups {
                let z8 = group.as_mut_ptr().cast::<f32>();
                for h in 0..2 {
                    // The four phasors as f32, each twice: (re, re) and (im, im) per sample.
                    let re = _mm256_cvtpd_ps(nr[h]);
                    let im = _mm256_cvtpd_ps(ni[h]);
                    let re2 = _mm256_set_m128(_mm_unpackhi_ps(re, re), _mm_unpacklo_ps(re, re));
                    let im2 = _mm256_set_m128(_mm_unpackhi_ps(im, im), _mm_unpacklo_ps(im, im));
                    let z = _mm256_loadu_ps(z8.add(8 * h));
                    let swapped = _mm256_permute_ps(z, 0xB1);
                    // (re·zr − im·zi, re·zi + im·zr): addsub subtracts in even lanes.
                    let out = _mm256_addsub_ps(_mm256_mul_ps(z, re2), _mm256_mul_ps(swapped, im2));
                    _mm256_storeu_ps(z8.add(8 * h), out);
                    (nr[h], ni[h]) = turn(nr[h], ni[h], sr[h], si[h]);
                    (sr[h], si[h]) = turn(sr[h], si[h], cr, ci);
                }
            }
            _mm256_storeu_pd(p[0].as_mut_ptr(), nr[0]);
            _mm256_storeu_pd(p[0].as_mut_ptr().add(4), nr[1]);
            _mm256_storeu_pd(p[1].as_mut_ptr(), ni[0]);
            _mm256_storeu_pd(p[1].as_mut_ptr().add(4), ni[1]);
            for (l, z) in groups.into_remainder().iter_mut().enumerate() {
                times(z, p[0][l], p[1][l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::phasor::rotate;

    /// The recurrence against the exact phases, for the CSA's own coefficient sizes (a chirp
    /// scaling phase of a fraction of a radian per sample², a range-compression phase of
    /// hundreds of radians at the band edge) and a row long enough for many restarts.
    #[test]
    fn quadratic_rotation_matches_the_exact_phases() {
        let n = 4099;
        let row: Vec<Complex32> = (0..n)
            .map(|i| Complex32::new((i as f32 * 0.37).sin(), (i as f32 * 0.11).cos()))
            .collect();
        for (a, b, c) in [
            (3.1e-5, -0.27, 812.5),
            (2.2e-4, 1.9, -3.0e4),
            (0.0, 0.5, 0.0),
        ] {
            let mut fast = row.clone();
            rotate_quadratic(&mut fast, a, b, c);
            let mut slow = row.clone();
            let phases: Vec<f64> = (0..n)
                .map(|i| {
                    let i = i as f64;
                    a * i * i + b * i + c
                })
                .collect();
            rotate(&mut slow, &phases);
            let mut portable = row.clone();
            rotate_quadratic_portable(&mut portable, a, b, c);
            assert!(
                portable
                    .iter()
                    .zip(&fast)
                    .all(|(p, f)| p.re.to_bits() == f.re.to_bits()
                        && p.im.to_bits() == f.im.to_bits()),
                "a {a}, b {b}, c {c}: the dispatched path differs from the portable one"
            );
            let worst = fast
                .iter()
                .zip(&slow)
                .map(|(f, s)| (f - s).norm())
                .fold(0.0f32, f32::max);
            // Both round to f32: a few 10⁻⁷ of a unit sample.
            assert!(
                worst < 1e-6,
                "a {a}, b {b}, c {c}: worst difference {worst:.2e} from the exact phases"
            );
        }
    }
}
