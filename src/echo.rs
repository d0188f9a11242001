//! # Echo synthesis: point-target raw data along the true track
//!
//! The baseband echo of pulse `k` at fast time `τ` is, summed over the targets (MODEL.md §3),
//!
//! `s(τ, t_k) = Σ σ_n G(u) rect((τ − 2R/c)/Tp) exp(jπ Kr (τ − 2R/c)²) exp(−j4π f0 R / c)`,
//!
//! with `R = |P(t_k) − T_n|` the exact 3-D range from the **true** antenna position (stop and go),
//! `G(u) = sinc²(u)` the two-way pattern, `u = La (sin φ − sin θ_sq) / λ`, and
//! `sin φ = (x_T − x_P) / R` the along-track direction cosine of the line of sight. Only the
//! main lobe `|u| ≤ 1` is simulated.
//!
//! **Squint** (`radar.squint_deg = θ_sq`, forward positive): the beam centre is the line of
//! sight with `sin φ = sin θ_sq`, seen at Doppler `f_dc = 2 v sin θ_sq / λ`. The pattern is
//! taken in sine space (the form of an electronically steered aperture; for a rotated one it
//! holds to first order in `φ − θ_sq` with `La` replaced by `La cos θ_sq`): `u = La (f_η −
//! f_dc) / (2v)`, so the Doppler spectrum is the broadside one moved to `f_dc`, and the
//! processed band `4v/La` and its theory are unchanged. A target at closest-approach range
//! `R0` is at beam centre `R0 tan θ_sq` before its zero-Doppler point, at slant range
//! `R0 / cos θ_sq`; the raw window is widened for it (`Scene::recorded_range_m`).
//!
//! **Body-fixed antenna** (`radar.antenna_steering = "body"`): the antenna's length axis is
//! the body's x axis turned by the **true** attitude at each pulse, `â(t) = R(t) x̂ = (cos θ
//! cos ψ, cos θ sin ψ, −sin θ)` (`trajectory::attitude::body_x_axis`), and the pattern is
//! taken about it:
//!
//! `u = (La/λ) (ŝ · â(t) − sin θ_sq)`, `ŝ = (T − P(t)) / R` the unit line of sight APC → target,
//!
//! i.e. `ŝ · â = (dx a_x + dy a_y + dz a_z) / R`. At zero attitude `â = (1, 0, 0)` and
//! `ŝ · â = dx / R = sin φ`: the expression above, bit for bit (`dx·1 + dy·0 + dz·0 = dx`
//! exactly), and the zero-Doppler path never forms it at all. A constant yaw ψ (no pitch) at
//! look angle θ_l (`sin θ_l = sqrt(1 − (H/R)²)` on flat ground) puts the beam centre
//! (`ŝ · â = sin θ_sq = 0`) at `ŝ_x cos ψ + ŝ_y sin ψ = 0` with `ŝ_x² + ŝ_y² = sin² θ_l`, so
//! `ŝ_x = −sin ψ sin θ_l` exactly: the centroid `−2 v sin ψ sin θ_l / λ` depends on range, and
//! is not `2 v sin ψ / λ` (that is the centroid of a mounting squint ψ, a rotation in the slant
//! plane). A pitch θ (positive tips the nose down, `R_y`) gives `ŝ_x = −tan θ cos θ_l` at the
//! beam centre (`ŝ_x cos θ − ŝ_z sin θ = 0`, `ŝ_z = −H/R = −cos θ_l`): it looks back.
//!
//! Two paths produce the same samples:
//! - [`direct`]: the reference. It visits every sample of every pulse for every target and
//!   evaluates the phase from scratch with f64 `sin_cos`. Slow and obviously right.
//! - [`synthesize`]: the fast path. It visits only the samples under each pulse and advances the
//!   chirp phase by a second-order recurrence in f64 (`z ← z·w`, `w ← w·q`, exact in exact
//!   arithmetic because the chirp phase is quadratic in the sample index); rounding error grows
//!   at most quadratically in the sample count, which for a few thousand samples is below
//!   `1e-9` rad (tested against [`direct`]).
//!
//! Scenes with distributed surfaces (or `echo.method = "nufft"`) take a third path,
//! [`nufft`]: one type-1 NUFFT per pulse over every scatterer in the beam.
//!
//! Samples are accumulated in f64 and stored as `Complex<f32>`; the carrier phase
//! `4π f0 R / c` (about 4·10⁶ rad at 10 km) is formed in f64 before conversion (MODEL.md §2).

pub mod nufft;

use crate::numerics::sinc::sinc;
use crate::scene::{C_MPS, DataGrid, Scene};
use num_complex::{Complex, Complex32};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Raw echo data: `[n_az][n_rg]` row-major on the scene's [`DataGrid`].
#[derive(Debug, Clone)]
pub struct RawEcho {
    pub grid: DataGrid,
    pub data: Vec<Complex32>,
}

/// One target as the echo stage needs it.
#[derive(Debug, Clone, Copy)]
struct EchoTarget {
    position_m: [f64; 3],
    amplitude: f64,
}

/// The antenna's length axis `â` at each pulse, unit vectors in the local frame, for a
/// body-fixed antenna (module doc, "Body-fixed antenna"); `None` is the zero-Doppler antenna,
/// `â = x̂` whatever the attitude.
pub type AntennaAxes<'a> = Option<&'a [[f64; 3]]>;

/// Geometry of one pulse–target pair: the amplitude `σ G(u)`, the delay `2R/c` and the carrier
/// phase `−4π f0 R / c`. `None` when the target is outside the main lobe. `axis` is the
/// body-fixed antenna's `â` at the pulse (`None`: zero-Doppler steering).
#[inline]
fn pulse_target(
    scene: &Scene,
    apc_m: &[f64; 3],
    axis: Option<&[f64; 3]>,
    target: &EchoTarget,
) -> Option<(f64, f64, f64)> {
    let dx = target.position_m[0] - apc_m[0];
    let dy = target.position_m[1] - apc_m[1];
    let dz = target.position_m[2] - apc_m[2];
    let range_m = (dx * dx + dy * dy + dz * dz).sqrt();
    // Off the (squinted) beam centre in sine space: `sin θ_sq` is exactly 0 at broadside, so
    // there the expression is the broadside one bit for bit. A body-fixed antenna takes the
    // line of sight's cosine to its turned axis, `ŝ · â`, in place of `dx / R`.
    let along_axis = match axis {
        None => dx / range_m,
        Some(a) => (dx * a[0] + dy * a[1] + dz * a[2]) / range_m,
    };
    let u = scene.radar.antenna_length_m * (along_axis - scene.radar.squint_sin())
        / scene.radar.wavelength_m();
    if u.abs() > 1.0 {
        return None;
    }
    let gain = sinc(u).powi(2);
    let delay_s = 2.0 * range_m / C_MPS;
    let carrier_rad = -4.0 * PI * scene.radar.carrier_hz * range_m / C_MPS;
    Some((target.amplitude * gain, delay_s, carrier_rad))
}

fn echo_targets(scene: &Scene) -> Vec<EchoTarget> {
    scene
        .targets
        .iter()
        .filter(|t| t.amplitude > 0.0)
        .map(|t| EchoTarget {
            position_m: t.position_m,
            amplitude: t.amplitude,
        })
        .collect()
}

fn check_track(scene: &Scene, grid: &DataGrid, apc_m: &[[f64; 3]], axes: AntennaAxes) {
    assert_eq!(
        apc_m.len(),
        grid.n_az,
        "echo: the true track has {} positions but the scene has {} pulses",
        apc_m.len(),
        grid.n_az
    );
    if let Some(axes) = axes {
        assert_eq!(
            axes.len(),
            grid.n_az,
            "echo: {} antenna axes for {} pulses",
            axes.len(),
            grid.n_az
        );
    }
    debug_assert!(scene.targets.iter().all(|t| t.amplitude.is_finite()));
}

/// Fast time of sample `j`, the one expression both paths use.
#[inline]
fn fast_time_s(grid: &DataGrid, j: usize) -> f64 {
    grid.fast_time_start_s + j as f64 / grid.sample_rate_hz
}

/// The slow reference: every target into every sample, the phase computed from scratch.
/// `apc_m[k]` is the true antenna position at pulse `k`; the zero-Doppler antenna.
pub fn direct(scene: &Scene, apc_m: &[[f64; 3]]) -> RawEcho {
    direct_pointed(scene, apc_m, None)
}

/// [`direct`] with the antenna's axis `axes[k]` at pulse `k` (module doc, "Body-fixed
/// antenna"; `None`: zero-Doppler steering).
pub fn direct_pointed(scene: &Scene, apc_m: &[[f64; 3]], axes: AntennaAxes) -> RawEcho {
    let grid = scene.data_grid();
    check_track(scene, &grid, apc_m, axes);
    let targets = echo_targets(scene);
    let kr = scene.radar.chirp_rate_hz_per_s();
    let half_tp = 0.5 * scene.radar.pulse_len_s;
    let mut data = vec![Complex32::new(0.0, 0.0); grid.n_az * grid.n_rg];
    data.par_chunks_mut(grid.n_rg)
        .enumerate()
        .for_each(|(k, row)| {
            for target in &targets {
                let axis = axes.map(|a| &a[k]);
                let Some((amp, delay_s, carrier_rad)) =
                    pulse_target(scene, &apc_m[k], axis, target)
                else {
                    continue;
                };
                for (j, sample) in row.iter_mut().enumerate() {
                    let rel = fast_time_s(&grid, j) - delay_s;
                    if rel.abs() > half_tp {
                        continue;
                    }
                    let phase = PI * kr * rel * rel + carrier_rad;
                    let (s, c) = phase.sin_cos();
                    *sample += Complex32::new((amp * c) as f32, (amp * s) as f32);
                }
            }
        });
    RawEcho { grid, data }
}

/// The fast path, used by the pipeline: same samples as [`direct`], by phase recurrence over
/// the samples under each pulse only.
pub fn synthesize(scene: &Scene, apc_m: &[[f64; 3]]) -> RawEcho {
    synthesize_pointed(scene, apc_m, None)
}

/// [`synthesize`] with the antenna's axis `axes[k]` at pulse `k` (the same samples as
/// [`direct_pointed`]).
pub fn synthesize_pointed(scene: &Scene, apc_m: &[[f64; 3]], axes: AntennaAxes) -> RawEcho {
    let grid = scene.data_grid();
    check_track(scene, &grid, apc_m, axes);
    let targets = echo_targets(scene);
    let kr = scene.radar.chirp_rate_hz_per_s();
    let half_tp = 0.5 * scene.radar.pulse_len_s;
    let dt = 1.0 / grid.sample_rate_hz;
    let n_rg = grid.n_rg;
    let mut data = crate::numerics::fft::zeroed(grid.n_az * n_rg);
    data.par_chunks_mut(n_rg).enumerate().for_each_init(
        || vec![Complex::<f64>::new(0.0, 0.0); n_rg],
        |acc, (k, row)| {
            acc.iter_mut().for_each(|a| *a = Complex::new(0.0, 0.0));
            for target in &targets {
                let axis = axes.map(|a| &a[k]);
                let Some((amp, delay_s, carrier_rad)) =
                    pulse_target(scene, &apc_m[k], axis, target)
                else {
                    continue;
                };
                // Sample indices with |τ_j − 2R/c| ≤ Tp/2: a contiguous run. Estimate its ends,
                // then settle each by one step with the same test `direct` applies.
                let inside = |j: usize| (fast_time_s(&grid, j) - delay_s).abs() <= half_tp;
                let to_index = |tau: f64| (tau - grid.fast_time_start_s) * grid.sample_rate_hz;
                let last = n_rg as f64 - 1.0;
                let mut j_lo = to_index(delay_s - half_tp).ceil().clamp(0.0, last) as usize;
                let mut j_hi = to_index(delay_s + half_tp).floor().clamp(0.0, last) as usize;
                if j_lo > 0 && inside(j_lo - 1) {
                    j_lo -= 1;
                }
                if !inside(j_lo) {
                    j_lo += 1;
                }
                if j_hi + 1 < n_rg && inside(j_hi + 1) {
                    j_hi += 1;
                }
                if j_hi > 0 && !inside(j_hi) {
                    j_hi -= 1;
                }
                if j_lo > j_hi || !inside(j_lo) || !inside(j_hi) {
                    continue;
                }
                let rel0 = fast_time_s(&grid, j_lo) - delay_s;
                chirp_into(
                    &mut acc[j_lo..=j_hi],
                    amp,
                    PI * kr * dt * dt,
                    2.0 * PI * kr * rel0 * dt,
                    PI * kr * rel0 * rel0 + carrier_rad,
                );
            }
            for (out, a) in row.iter_mut().zip(acc.iter()) {
                *out = Complex32::new(a.re as f32, a.im as f32);
            }
        },
    );
    RawEcho { grid, data }
}

/// Independent recurrences interleaved by [`chirp_into`]: a single one is a chain of dependent
/// complex multiplications, latency-bound; four keep the multipliers busy.
const CHAINS: usize = 4;

/// `out[m] += amp · exp(j φ(m))` with `φ(m) = α m² + β m + φ0`, by phase recurrence.
///
/// The samples `m ≡ r (mod L)` (`L` = [`CHAINS`]) form their own quadratic in `n = (m − r)/L`,
/// `φ = α L² n² + (2αrL + βL) n + φ(r)`, so chain `r` obeys `z_{n+1} = z_n w_n`,
/// `w_{n+1} = w_n Q` with `Q = exp(j 2αL²)`, each started from the exact phases. In f64 the
/// recurrence's error grows by about 10⁻¹⁶ per step: far below f32 samples over a pulse's
/// thousands of samples (the fast/direct test bounds it).
#[inline]
fn chirp_into(out: &mut [Complex<f64>], amp: f64, alpha: f64, beta: f64, phi0: f64) {
    let phase = |m: f64| alpha * m * m + beta * m + phi0;
    let l = CHAINS as f64;
    let q = Complex::from_polar(1.0, 2.0 * alpha * l * l);
    let mut z: [Complex<f64>; CHAINS] =
        std::array::from_fn(|r| Complex::from_polar(amp, phase(r as f64)));
    let mut w: [Complex<f64>; CHAINS] = std::array::from_fn(|r| {
        let r = r as f64;
        Complex::from_polar(1.0, alpha * (2.0 * r * l + l * l) + beta * l)
    });
    let mut blocks = out.chunks_exact_mut(CHAINS);
    for block in &mut blocks {
        for r in 0..CHAINS {
            block[r] += z[r];
            z[r] *= w[r];
            w[r] *= q;
        }
    }
    for (a, zr) in blocks.into_remainder().iter_mut().zip(&z) {
        *a += zr;
    }
}

/// Adds complex white Gaussian noise of power `10^(−snr_db/10)` per sample (MODEL.md §3), from
/// a generator seeded by `seed` with one stream per pulse, so the result does not depend on the
/// thread count.
pub fn add_noise(echo: &mut RawEcho, snr_db: f64, seed: u64) {
    let sigma = (10f64.powf(-snr_db / 10.0) / 2.0).sqrt();
    let n_rg = echo.grid.n_rg;
    echo.data
        .par_chunks_mut(n_rg)
        .enumerate()
        .for_each(|(k, row)| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6563_686f_6e6f_6973);
            rng.set_stream(k as u64);
            for s in row.iter_mut() {
                let re: f64 = StandardNormal.sample(&mut rng);
                let im: f64 = StandardNormal.sample(&mut rng);
                *s += Complex32::new((sigma * re) as f32, (sigma * im) as f32);
            }
        });
}

/// Multiplies every pulse `k` by `exp(+j φ(t_k))`, `t_k = k / PRF`: a phase error common to
/// the targets that depends on slow time only (the autofocus test hook,
/// [`crate::scene::injection`]). Does nothing where `φ` is 0 everywhere, so that echoes without
/// injection stay bit for bit what they were.
pub fn inject_phase_error(raw: &mut RawEcho, phase_rad: impl Fn(f64) -> f64 + Sync) {
    let (n_az, n_rg, prf_hz) = (raw.grid.n_az, raw.grid.n_rg, raw.grid.prf_hz);
    let phases: Vec<f64> = (0..n_az).map(|k| phase_rad(k as f64 / prf_hz)).collect();
    if phases.iter().all(|&p| p == 0.0) {
        return;
    }
    raw.data
        .par_chunks_mut(n_rg)
        .zip(phases.par_iter())
        .for_each(|(row, &p)| {
            let z = Complex::from_polar(1.0, p);
            let z = Complex32::new(z.re as f32, z.im as f32);
            row.iter_mut().for_each(|s| *s *= z);
        });
}
