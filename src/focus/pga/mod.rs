//! # Phase gradient autofocus adapted to stripmap (`+pga`)
//!
//! The residual phase error left by motion compensation with an imperfect track is, to first
//! order, a function of slow time `φ(t)` common to all targets (MODEL.md §6, §9): every target
//! sees the part of it that falls inside its own synthetic aperture `T` (3.5 s at 10 km for the
//! default radar). PGA (Wahl et al. 1994) estimates it from the image itself:
//!
//! 1. **Phase-history domain.** Each range bin of the zero-Doppler image is taken back to slow
//!    time by undoing the range-Doppler azimuth matched filter `exp(+j4π r f0 D(f_η)/c)`
//!    (unit modulus in band, [`crate::focus::range_doppler`] step 6). This is the series the
//!    focuser applied second-order MoCo to, so a correction there acts in slow time, exactly
//!    where the error arose; it is kept, and every iteration recompresses it with the current
//!    estimate folded in (`× exp(−jφ̂(t))`). Correcting the image instead (in Doppler) would put
//!    each target's `φ(t)` at the wrong Doppler for every other target of a stripmap image.
//! 2. **Selection, blockwise along azimuth** ([`crate::focus::autofocus::selection`]). The
//!    image is cut into blocks of one aperture; in each, range bins by energy (within 30 dB,
//!    at most 48), each at its brightest row, which must be its row's maximum over one
//!    aperture, and one scatterer per 2-D neighbourhood (±16 range bins, ±16 rows): one
//!    target, one history, never its own range sidelobes. On clutter this is the standard
//!    range-bin selection by energy.
//! 3. **Centre shift, window, dechirp.** Each scatterer's row is circularly shifted so its peak
//!    sits at zero and windowed by a rectangle. Its half-width is 4× the −10 dB half-extent of
//!    the **sum over the scatterers** of their centre-shifted intensities (Wahl et al. 1994),
//!    measured **contiguously** from the peak (the first row each side below a tenth of it),
//!    within ±16 and ±256 rows: the window shrinks as the image focuses, Wahl's iteration.
//!    The windowed row is taken back to slow time as in 1 and multiplied by
//!    `exp(+j4π (√(r² + v²τ²) − r)/λ)`. What is left over `|τ| ≤ T/2` is the
//!    antenna pattern times `exp(jφ(t_p + τ))`, on the pulse grid: the Doppler-to-slow-time map
//!    `t = t_p − (r/v) s/√(1 − s²)`, `s = λ f_η/(2v)`, is done by the transform itself.
//! 4. **Phase gradient, ML kernel with stripmap linear terms.** On a grid of `PRF/100` steps
//!    (the phase errors of navigation are far slower), each scatterer gives the phase
//!    differences `p_n(k) = h_n*(k) h_n(k+1)`. In spotlight PGA all scatterers share one
//!    aperture and the ML kernel `arg Σ_n p_n(k)` (Jakowatz et al. 1996) is the estimate; in
//!    stripmap every scatterer carries its own unknown linear phase (its centre shift, i.e. its
//!    azimuth position), which would put steps into `Σ_n` wherever a scatterer enters or leaves.
//!    So the gradient `γ(k)` and one phase step `β_n` per scatterer are estimated jointly, by
//!    alternating `γ(k) = arg Σ_n p_n(k) e^{−jβ_n}` and `β_n = arg Σ_k p_n(k) e^{−jγ(k)}`: the
//!    blocks are stitched through the overlap of neighbouring scatterers' apertures.
//! 5. **What cannot be observed.** A constant and a linear phase over each connected stretch of
//!    coverage (a linear phase only moves the targets, and their true positions are unknown).
//!    The estimate has them removed per stretch (least squares); between stretches it is
//!    filled by cubic Hermite interpolation (value and slope continuous), where it focuses
//!    nothing.
//! 6. **Guard.** The integrated update is added to the running `φ̂` only if the image it
//!    gives is sharper: lower entropy `−Σ p ln p`, `p = |s|²/Σ|s|²`, over the whole image (the
//!    method computes it itself; it needs no truth). Otherwise a half and then a quarter of
//!    the update are tried (a backtracking line search on the entropy as merit function,
//!    Nocedal & Wright ch. 3); if none sharpens, the update is rejected (its entry in
//!    `update_rms_rad` is 0, `converged` stays false) and the loop ends. 1–6 repeat until an
//!    applied update's RMS falls below 0.01 rad (at most 8 iterations).
//!
//! ## Clutter: why the window is the ensemble's and contiguous
//!
//! With the window taken per scatterer as the *farthest* row within ±256 still above −10 dB
//! of its peak, PGA diverged on the dense random scene of `tests/autofocus_methods.rs` (seed
//! 1, `imu+geostar`: residual 8.73 → 55.1 rad after the first iteration, 49.7 after eight).
//! In clutter some neighbour within ±256 rows is always above −10 dB, so the windows were
//! ±216 rows on average (most at the ±256 cap), while the defocused responses were ±5 rows
//! (the summed intensity's −10 dB half-extent). Each window held several other scatterers. A
//! neighbour `δt` away, dechirped about the wrong centre, is a tone of `K_a δt` Hz where
//! its own aperture is, i.e. at `τ ≈ δt`: together the neighbours look like a residual chirp
//! of rate `K_a` over the edges of every history, where the selected scatterer's two-way
//! pattern is weak. The gradient estimate is biased toward that chirp, a large quadratic
//! (seed 1's first update was +101 rad at the ends and −57 rad in the middle of the stretch,
//! against a true residual of −18 and +12). With the contiguous ensemble window (±20 rows on
//! that image, ±16 once focused) the first update leaves 0.29 rad and the loop stops at 0.23
//! rad, where the guard rejects a further 0.03-rad update. On the point scenes the window
//! hardly changes (the −10 dB extent of an isolated target is contiguous; ±16 to ±28 rows
//! either way), and no result moved by more than 0.002 rad (README, "Autofocus compared").
//!
//! Phase curvature autofocus (Wahl, Jakowatz, Thompson, Ghiglia 1994), which needs no `β_n`,
//! would not have helped: the bias is in the histories themselves, and the neighbours' chirp
//! has a curvature of its own. Once each window holds one scatterer, the joint `γ`/`β_n`
//! estimate stitches the overlapping stripmap histories as it does on the point scenes.
//!
//! The estimate never reads the true track; nothing here can. How it compares with the true
//! residual phase is scored afterwards, by [`crate::quality::autofocus`].
//!
//! ## Assumptions and limits
//! - Broadside zero-Doppler image whose azimuth response is the range-Doppler one (the matched
//!   filter above); the azimuth window is left in place (it commutes with a slowly varying
//!   slow-time phase to the stationary-phase approximation).
//! - The error is common to the targets: the aperture-dependent two-step residual
//!   (`dy sin θ φ²/2`, MODEL.md §6) differs from target to target and is only averaged, and the
//!   small change of `sin θ` across the swath is ignored.
//! - Phase only: a range walk of the envelope (e.g. the IMU's metre drift within an aperture,
//!   or no MoCo at all in `none+pga`) is not corrected, and those images stay unfocused.
//! - Stretches with no bright scatterer get no information; targets there keep their focus.
//! - On clutter a window still holds what lies within ±16 rows of its peak: on the test scene
//!   the estimate stops about 0.2 rad RMS from the truth.
//!
//! ## References
//! - D. E. Wahl, P. H. Eichel, D. C. Ghiglia, C. V. Jakowatz, "Phase gradient autofocus — a
//!   robust tool for high resolution SAR phase correction", IEEE TAES 30(3), 1994 (the window
//!   from the summed centre-shifted intensity, shrinking with each iteration).
//! - D. E. Wahl, C. V. Jakowatz, P. A. Thompson, D. C. Ghiglia, "New approach to strip-map
//!   SAR autofocus", IEEE DSP Workshop 1994 (phase curvature autofocus).
//! - J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006, ch. 3
//!   (backtracking line search).
//! - C. V. Jakowatz, D. E. Wahl, "Eigenvector method for maximum-likelihood estimation of
//!   phase errors in SAR imagery", JOSA A 10(12), 1993; Jakowatz et al., *Spotlight-Mode SAR*,
//!   1996, ch. 4 (the ML phase-difference kernel).
//! - D. G. Thompson, J. S. Bates, D. V. Arnold, D. G. Long, "Extending the phase gradient
//!   autofocus algorithm for low-altitude stripmap mode SAR", IEEE RSC 1999; H. J. Callow,
//!   M. P. Hayes, P. T. Gough, "Stripmap phase gradient autofocus", OCEANS 2003 (stripmap PGA
//!   in the phase-history domain).

use super::Slc;
use super::autofocus::selection;
use super::autofocus::slow_time::{Geometry, Rows, range_of};
use super::autofocus::{AutofocusEstimate, to_pulses};
use crate::numerics::fft::{FftPair, bin_frequency_hz};
use crate::numerics::series::{detrended_rms, stretches};
use crate::scene::{Autofocus, Scene};
use num_complex::{Complex32, Complex64};
use rayon::prelude::*;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// PGA iterations at most.
pub const MAX_ITERATIONS: usize = 8;
/// Stop when the RMS of an iteration's update is below this, rad.
pub const CONVERGED_RMS_RAD: f64 = 0.01;
/// Fractions of an update tried in turn by the guard (module docs, step 6).
const GUARD_STEPS: [f64; 3] = [1.0, 0.5, 0.25];
/// Samples per chunk of the entropy sum.
const ENTROPY_CHUNK: usize = 1 << 14;
/// Window: this many times the −10 dB half-extent each side, within these bounds (rows).
const WINDOW_EXTENT_FACTOR: usize = 4;
const WINDOW_MIN_ROWS: usize = 32;
const WINDOW_MAX_ROWS: usize = 512;
/// Estimation grid rate, Hz: phase errors from navigation vary over seconds.
const GRID_RATE_HZ: f64 = 100.0;
/// A grid point counts as covered where a scatterer is inside this fraction of its half
/// aperture (`|u| ≤ 0.75`, two-way pattern above −10 dB in amplitude).
const COVERAGE_FRACTION: f64 = 0.75;

/// One selected scatterer: range bin, peak row, and its phase differences on the grid.
struct Scatterer {
    /// First grid index of `products`.
    g0: usize,
    /// `h*(g) h(g+1)` on the estimation grid.
    products: Vec<Complex64>,
    /// Grid range `[c0, c1)` inside `COVERAGE_FRACTION` of its aperture.
    covered: (usize, usize),
}

/// The scatterer's dechirped phase history and its products on the grid (module docs, step 3).
#[allow(clippy::too_many_arguments)]
fn history(
    image: &[Complex32],
    n_az: usize,
    j: usize,
    k_p: usize,
    r_m: f64,
    geo: &Geometry,
    fft: &(
        std::sync::Arc<dyn rustfft::Fft<f64>>,
        std::sync::Arc<dyn rustfft::Fft<f64>>,
    ),
    grid_step: usize,
    half_w: usize,
) -> Option<Scatterer> {
    let row = &image[j * n_az..(j + 1) * n_az];
    let n_h = fft.0.len();
    let half_w = half_w as isize;
    let mut buf = vec![Complex64::new(0.0, 0.0); n_h];
    for d in -half_w..=half_w {
        let k = k_p as isize + d;
        if k < 0 || k >= n_az as isize {
            continue;
        }
        let s = row[k as usize];
        buf[d.rem_euclid(n_h as isize) as usize] = Complex64::new(s.re as f64, s.im as f64);
    }
    fft.0.process(&mut buf);
    for (b, s) in buf.iter_mut().enumerate() {
        match geo.filter_phase_rad(r_m, bin_frequency_hz(b, n_h, geo.prf_hz)) {
            Some(p) => *s *= Complex64::from_polar(1.0, -p),
            None => *s = Complex64::new(0.0, 0.0),
        }
    }
    fft.1.process(&mut buf);
    let half_ap = geo.half_aperture_s(r_m);
    let v = geo.speed_mps;
    let k_dechirp = 4.0 * PI / geo.wavelength_m;
    // h(τ) at pulse k_p + i, dechirped; only |τ| ≤ T/2 is the scatterer's.
    let at = |k: usize| -> Option<Complex64> {
        let i = k as isize - k_p as isize;
        let tau = i as f64 / geo.prf_hz;
        if tau.abs() > half_ap || i.unsigned_abs() >= n_h / 2 {
            return None;
        }
        let s = buf[i.rem_euclid(n_h as isize) as usize];
        Some(
            s * Complex64::from_polar(
                1.0,
                k_dechirp * ((r_m * r_m + v * v * tau * tau).sqrt() - r_m),
            ),
        )
    };
    let t_p = k_p as f64 / geo.prf_hz;
    let grid_dt = grid_step as f64 / geo.prf_hz;
    let g_lo = ((t_p - half_ap) / grid_dt).ceil().max(0.0) as usize;
    let g_hi = ((t_p + half_ap) / grid_dt).floor() as usize;
    let mut products = Vec::new();
    for g in g_lo..g_hi {
        let (a, b) = (at(g * grid_step), at((g + 1) * grid_step));
        let (Some(a), Some(b)) = (a, b) else {
            if products.is_empty() {
                continue;
            }
            break;
        };
        if (g + 1) * grid_step >= n_az {
            break;
        }
        products.push(a.conj() * b);
    }
    if products.is_empty() {
        return None;
    }
    let cov_half = COVERAGE_FRACTION * half_ap;
    let c0 = ((t_p - cov_half) / grid_dt).ceil().max(0.0) as usize;
    let c1 = ((t_p + cov_half) / grid_dt).floor().max(0.0) as usize + 1;
    Some(Scatterer {
        g0: g_lo,
        products,
        covered: (c0, c1),
    })
}

/// The window half-width, rows (module docs, step 3): the centre-shifted intensities of the
/// picks summed (Wahl et al. 1994), the contiguous −10 dB half-extent of that sum about its
/// peak, times [`WINDOW_EXTENT_FACTOR`], within the window bounds. Contiguous and over the
/// ensemble, so that on clutter a neighbour above −10 dB does not widen the window to take it
/// in.
fn window_half_rows(image: &[Complex32], n_az: usize, picks: &[selection::Pick]) -> usize {
    let reach = WINDOW_MAX_ROWS / 2;
    let mut sum = vec![0.0f64; 2 * reach + 1];
    for p in picks {
        let row = &image[p.j * n_az..(p.j + 1) * n_az];
        for (i, acc) in sum.iter_mut().enumerate() {
            let k = p.k as isize + i as isize - reach as isize;
            if k >= 0 && (k as usize) < n_az {
                *acc += row[k as usize].norm_sqr() as f64;
            }
        }
    }
    let floor = 0.1 * sum[reach];
    let extent = (1..=reach)
        .find(|&d| sum[reach - d] < floor && sum[reach + d] < floor)
        .unwrap_or(reach);
    (WINDOW_EXTENT_FACTOR * extent).clamp(WINDOW_MIN_ROWS / 2, reach)
}

/// Image entropy `−Σ p ln p`, `p = |s|²/Σ|s|²` (nats): lower is sharper. PGA's guard
/// (module docs, step 6). Summed in fixed chunks, in order, so that the guard's decisions do
/// not depend on how the threads shared the work (same scene and seed, same numbers).
fn entropy_nats(image: &[Complex32]) -> f64 {
    let partial: Vec<(f64, f64)> = image
        .par_chunks(ENTROPY_CHUNK)
        .map(|chunk| {
            chunk.iter().fold((0.0, 0.0), |(t, q), s| {
                let p = s.norm_sqr() as f64;
                (t + p, q + if p > 0.0 { p * p.ln() } else { 0.0 })
            })
        })
        .collect();
    let (total, plogp) = partial
        .iter()
        .fold((0.0, 0.0), |(t, q), &(a, b)| (t + a, q + b));
    if total > 0.0 {
        total.ln() - plogp / total
    } else {
        0.0
    }
}

/// Joint ML estimate of the gradient `γ(g)` and each scatterer's phase step (module docs,
/// step 4). Returns `γ` per grid interval (0 where nothing is seen).
fn joint_gradient(scatterers: &[Scatterer], n_grid: usize) -> Vec<f64> {
    let mut beta: Vec<Complex64> = scatterers
        .iter()
        .map(|s| {
            let m: Complex64 = s.products.iter().sum();
            if m.norm() > 0.0 {
                (m / m.norm()).conj()
            } else {
                Complex64::new(1.0, 0.0)
            }
        })
        .collect();
    let mut gamma = vec![Complex64::new(1.0, 0.0); n_grid];
    for _sweep in 0..300 {
        let mut sum = vec![Complex64::new(0.0, 0.0); n_grid];
        for (s, b) in scatterers.iter().zip(&beta) {
            for (i, p) in s.products.iter().enumerate() {
                sum[s.g0 + i] += p * b;
            }
        }
        for (g, s) in gamma.iter_mut().zip(&sum) {
            *g = if s.norm() > 0.0 {
                (s / s.norm()).conj()
            } else {
                Complex64::new(1.0, 0.0)
            };
        }
        let mut change = 0.0f64;
        for (s, b) in scatterers.iter().zip(beta.iter_mut()) {
            let m: Complex64 = s
                .products
                .iter()
                .enumerate()
                .map(|(i, p)| p * gamma[s.g0 + i])
                .sum();
            if m.norm() > 0.0 {
                let nb = (m / m.norm()).conj();
                change = change.max((nb * b.conj()).arg().abs());
                *b = nb;
            }
        }
        if change < 1e-9 {
            break;
        }
    }
    gamma.iter().map(|g| -g.arg()).collect()
}

/// Phase gradient autofocus, stripmap (module docs). Reads only the image and the radar.
pub fn pga(slc: Slc, scene: &Scene) -> Result<(Slc, AutofocusEstimate), String> {
    pga_observed(slc, scene, &mut |_| {})
}

/// [`pga`], handing the running estimate to `observe` after every iteration (a caller's
/// observer, e.g. a test scoring each iteration against a truth the method never sees).
pub fn pga_observed(
    slc: Slc,
    scene: &Scene,
    observe: &mut dyn FnMut(&AutofocusEstimate),
) -> Result<(Slc, AutofocusEstimate), String> {
    let geo = Geometry::new(scene);
    let (n_az, n_rg) = (slc.grid.n_az, slc.grid.n_rg);
    if n_az < 4 || n_rg < 1 {
        return Err(format!("autofocus: the image is only {n_az}×{n_rg}"));
    }
    let mut planner = FftPlanner::<f32>::new();
    let az = FftPair::new(&mut planner, n_az);
    let rows = Rows::from_image(&slc, &geo, &az);
    drop(slc);
    let r_ref = scene.swath.reference_range_m();
    let aperture_rows = (2.0 * geo.half_aperture_s(r_ref) * geo.prf_hz).round() as usize;
    let block = aperture_rows.clamp(16, n_az);
    let n_h = (aperture_rows + WINDOW_MAX_ROWS + 64).next_power_of_two();
    let mut planner64 = FftPlanner::<f64>::new();
    let fft = (
        planner64.plan_fft_forward(n_h),
        planner64.plan_fft_inverse(n_h),
    );
    let grid_step = ((geo.prf_hz / GRID_RATE_HZ).round() as usize).max(1);
    let n_grid = (n_az - 1) / grid_step + 1;

    let mut phase_grid = vec![0.0f64; n_grid];
    let mut phase_pulse = vec![0.0f64; n_az];
    let mut covered_grid = vec![false; n_grid];
    // φ̂ = 0 gives the input image back, as `[rg][az]` rows.
    let mut image = rows.compress(&phase_pulse, &geo, &az);
    let mut entropy = entropy_nats(&image);
    let (mut iterations, mut converged, mut updates, mut n_scat) = (0, false, Vec::new(), 0);
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let picks = selection::select(&image, n_az, n_rg, block);
        let half_w = window_half_rows(&image, n_az, &picks);
        let scatterers: Vec<Scatterer> = picks
            .par_iter()
            .filter_map(|&selection::Pick { j, k }| {
                history(
                    &image,
                    n_az,
                    j,
                    k,
                    range_of(&rows.grid, j),
                    &geo,
                    &fft,
                    grid_step,
                    half_w,
                )
            })
            .collect();
        n_scat = scatterers.len();
        if scatterers.is_empty() {
            break;
        }
        covered_grid = vec![false; n_grid];
        for s in &scatterers {
            for c in covered_grid
                .iter_mut()
                .take(s.covered.1.min(n_grid))
                .skip(s.covered.0)
            {
                *c = true;
            }
        }
        let gamma = joint_gradient(&scatterers, n_grid);
        let mut update = vec![0.0f64; n_grid];
        for g in 1..n_grid {
            update[g] = update[g - 1] + gamma[g - 1];
        }
        let rms = detrended_rms(&mut update, &stretches(&covered_grid));
        // The guard (module docs, step 6): the update, or a half or a quarter of it, must
        // sharpen the image; otherwise it is rejected and the loop ends.
        let mut accepted = None;
        for step in GUARD_STEPS {
            let trial: Vec<f64> = phase_grid
                .iter()
                .zip(&update)
                .map(|(p, u)| p + step * u)
                .collect();
            let trial_pulse = to_pulses(&trial, grid_step, n_az);
            let trial_image = rows.compress(&trial_pulse, &geo, &az);
            let e = entropy_nats(&trial_image);
            if e < entropy {
                accepted = Some((step, trial, trial_pulse, trial_image, e));
                break;
            }
        }
        let Some((step, trial, trial_pulse, trial_image, e)) = accepted else {
            updates.push(0.0);
            break;
        };
        updates.push(step * rms);
        (phase_grid, phase_pulse, image, entropy) = (trial, trial_pulse, trial_image, e);
        observe(&AutofocusEstimate {
            method: Autofocus::Pga,
            phase_rad: phase_pulse.clone(),
            covered: (0..n_az)
                .map(|k| covered_grid[(k / grid_step).min(n_grid - 1)])
                .collect(),
            iterations,
            converged: false,
            update_rms_rad: updates.clone(),
            scatterers: n_scat,
            seconds: 0.0,
        });
        if step * rms < CONVERGED_RMS_RAD {
            converged = true;
            break;
        }
    }
    let covered: Vec<bool> = (0..n_az)
        .map(|k| covered_grid[(k / grid_step).min(n_grid - 1)])
        .collect();
    Ok((
        rows.to_slc(&image),
        AutofocusEstimate {
            method: Autofocus::Pga,
            phase_rad: phase_pulse,
            covered,
            iterations,
            converged,
            update_rms_rad: updates,
            scatterers: n_scat,
            seconds: 0.0,
        },
    ))
}
