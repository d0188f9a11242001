//! # Fast factorised backprojection (FFBP)
//!
//! Recursive subaperture merging after Ulander, Hellsten and Stenström (IEEE TAES 39(3),
//! 2003), on the same output grid, weights, scale and phase as exact backprojection (parent
//! module doc, MODEL.md §7) and along the same **estimated** track.
//!
//! **Subimages.** The image is built from subimages, each the backprojection of one
//! subaperture (consecutive pulses) with centre `P_s`, the mean of its estimated APCs. A
//! subimage keeps the output grid's **range columns** (each a ground line `y = y_j`, `z = 0`)
//! and samples azimuth on a coarse uniform grid `x = x_0 + i Δx_s`. It is stored
//! **demodulated**, `Ĩ_s(X) = I_s(X) exp(−j k R_s(X))`, `R_s(X) = |X − P_s|`, `k = 4π/λ`:
//! along `x` its phase then varies only as `k (R_p − R_s) ≈ −k (x_p − x_s)(x − x_s)/R`
//! over the subaperture's pulses, a band of `±L_s / (λ r)` cycles per metre for a subaperture
//! `L_s` metres long at range `r`, plus the range envelope's drift across the column,
//! `±(B / c) sin φ_max` (`sin φ_max = λ / La`, the processed beam). So
//! `Δx_s = 1 / (2 q (L_s/(λ r_min) + B sin φ_max / c))` with oversampling `q`
//! ([`FfbpSettings::oversampling`]), `r_min` the region's nearest column. Because the columns
//! never change, every interpolation is one-dimensional, in azimuth, with weights shared by
//! the whole row.
//!
//! **Factorisation.** Stage 0 backprojects subapertures of [`FfbpSettings::first_pulses`]
//! pulses exactly (f64 range and carrier, cubic reads of the 8× data, the per-pixel-pulse
//! weight `W_a(u/2) cos^{3/2} φ` and `|u| ≤ 1` of the exact path, so the aperture weighting
//! is exact). Each later stage merges [`FfbpSettings::merge`] neighbouring subimages: at each
//! parent sample `X`, `Ĩ_P(X) = Σ_c Ĩ_c(X) exp(j k (R_c(X) − R_P(X)))`, the child read by an
//! [`FfbpSettings::taps`]-tap Kaiser-windowed sinc (`β =` [`FfbpSettings::kaiser_beta`],
//! weights normalised to unit DC gain); the phase difference in f64. Merging stops when
//! the next stage's `Δx` would be finer than the output's `v / PRF`; the last subimages
//! are then read at the output rows and remodulated, `I(X) = S(r_j) Σ_c Ĩ_c(X) exp(j k
//! R_c(X))`.
//!
//! **Error mechanism.** The only approximation beyond exact BP is the azimuth interpolation
//! of the demodulated subimages, once per stage: the windowed sinc's passband ripple and
//! aliasing at `q`-fold oversampling, and the neglected parts of the band above (the
//! demodulation phase's curvature `k (x − x_s)² L_s / r²`-order terms and the hard `|u| ≤ 1`
//! edge of each pixel's aperture, which is a step in `x` at the edge of a subimage's
//! footprint). They add over stages; the image-wide difference from exact BP and the
//! per-target IRW, PSLR and phase differences are measured in `tests/ffbp.rs`.
//!
//! **Cost.** A stage with subapertures of `L` pulses holds `N_pulses / L` subimages of
//! about `A / Δx_s` rows (`A` the footprint, about the aperture) by `N_cols` columns: the
//! phase band gives `N_pulses N_cols · 2 q A (v/PRF) / (λ r_min)` samples, the same at every
//! stage, the envelope band `N_pulses N_cols · 2 q A (B/c)(λ/La) / L`, which shrinks as the
//! subapertures lengthen. Stage 0 sums `first_pulses`
//! pulses per sample (the pairs it counts), each merge reads `merge` children per sample with
//! `taps` taps, two f64 ranges and one `sin_cos`. Measured (README, "Factorised backprojection"): 1.9× faster
//! than the fast exact path on a 1601 × 70 chip, not yet the 10×.
//!
//! Assumptions: those of the exact path (parent module doc: stop and go, ground plane
//! `z = 0`); the track's along-track coordinate advances by about `v / PRF` per pulse, which
//! sets the subapertures' lengths in the band above.
//! Memory: one stage's subimages of one region (a `full` region is a row block).

use super::{Prepared, Projector, Region, interpolate_cubic};
use crate::scene::C_MPS;
use num_complex::{Complex, Complex32};
use rayon::prelude::*;

/// The factorisation and interpolation settings (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FfbpSettings {
    /// Pulses per stage-0 subaperture.
    pub first_pulses: usize,
    /// Subimages merged per stage.
    pub merge: usize,
    /// Azimuth oversampling of every subimage over its band.
    pub oversampling: f64,
    /// Taps of the windowed-sinc azimuth interpolator (even).
    pub taps: usize,
    /// Kaiser shape parameter of the interpolator's window.
    pub kaiser_beta: f64,
}

impl Default for FfbpSettings {
    fn default() -> Self {
        Self {
            first_pulses: 16,
            merge: 2,
            oversampling: 2.0,
            taps: 8,
            kaiser_beta: 6.0,
        }
    }
}

/// One demodulated subimage: rows `x_0 + i Δx`, the region's columns.
struct Subimage {
    centre_m: [f64; 3],
    x0_m: f64,
    dx_m: f64,
    n_rows: usize,
    data: Vec<Complex32>,
}

/// Modified Bessel function `I_0` by its power series (converges for every `x` used here).
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term) = (1.0, 1.0);
    let q = 0.25 * x * x;
    for k in 1..50 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// The first tap and the `taps` weights of a Kaiser-windowed sinc read at fractional index `t`.
fn sinc_weights(t: f64, settings: &FfbpSettings, out: &mut [f64]) -> isize {
    let half = (settings.taps / 2) as isize;
    let i0 = t.floor() as isize;
    let first = i0 - half + 1;
    let norm = bessel_i0(settings.kaiser_beta);
    let mut total = 0.0;
    for (n, w) in out.iter_mut().enumerate() {
        let d = t - (first + n as isize) as f64;
        let s = if d.abs() < 1e-12 {
            1.0
        } else {
            (std::f64::consts::PI * d).sin() / (std::f64::consts::PI * d)
        };
        let z = d / half as f64;
        let win = if z.abs() >= 1.0 {
            0.0
        } else {
            bessel_i0(settings.kaiser_beta * (1.0 - z * z).sqrt()) / norm
        };
        *w = s * win;
        total += *w;
    }
    out.iter_mut().for_each(|w| *w /= total);
    first
}

fn distance(a: [f64; 3], x: f64, y: f64) -> f64 {
    ((x - a[0]).powi(2) + (y - a[1]).powi(2) + a[2].powi(2)).sqrt()
}

/// Sums `region` into `out` (`[rows][cols]` row-major, already zero) by FFBP and returns the
/// number of stage-0 pixel-pulse pairs summed (those with `|u| ≤ 1`).
pub(crate) fn sum(
    projector: &Projector,
    prepared: &Prepared,
    region: &Region,
    bandwidth_hz: f64,
    settings: &FfbpSettings,
    out: &mut [Complex32],
) -> u64 {
    let width = region.cols.len();
    let k = projector.carrier_rad_per_m;
    let d_out = projector.grid.azimuth_spacing_m;
    let r_min = projector.r_m(region.cols.start).max(1.0);
    let lambda_r = projector.wavelength_m * r_min;
    let envelope_band = bandwidth_hz / C_MPS / projector.u_per_sin;
    let pulse_step_m = projector.speed_mps / projector.prf_hz;
    let spacing = |pulses: usize| {
        let band = pulses as f64 * pulse_step_m / lambda_r + envelope_band;
        1.0 / (2.0 * settings.oversampling * band)
    };
    let h = projector.half_aperture_m;
    let (x_lo, x_hi) = (
        projector.x_m(region.rows.start),
        projector.x_m(region.rows.end - 1),
    );
    // Every subimage is kept over the region's rows plus a margin for the interpolators of
    // the later stages (the coarsest spacing's taps, twice).
    let margin_m = (settings.taps as f64 + 2.0) * spacing(settings.first_pulses);
    let footprint = |p0: usize, p1: usize, dx: f64| -> (f64, usize) {
        let xs: Vec<f64> = (p0..p1).map(|p| projector.track_m[p][0]).collect();
        let a = xs.iter().cloned().fold(f64::INFINITY, f64::min) - h;
        let b = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + h;
        let a = a.max(x_lo - margin_m);
        let b = b.min(x_hi + margin_m);
        let i0 = (a / dx).floor();
        let n = if b < a {
            0
        } else {
            ((b / dx).ceil() - i0) as usize + 1
        };
        (i0 * dx, n)
    };
    let centre = |p0: usize, p1: usize| {
        let mut c = [0.0; 3];
        for p in p0..p1 {
            for (ci, v) in c.iter_mut().zip(projector.track_m[p]) {
                *ci += v;
            }
        }
        c.map(|v| v / (p1 - p0) as f64)
    };

    // Stage 0: exact backprojection of short subapertures onto coarse rows.
    let l0 = settings.first_pulses.max(1);
    let spans: Vec<(usize, usize)> = (prepared.p0..prepared.p1)
        .step_by(l0)
        .map(|p| (p, (p + l0).min(prepared.p1)))
        .collect();
    let dx0 = spacing(l0);
    let stage0: Vec<(Subimage, u64, (usize, usize))> = spans
        .par_iter()
        .map(|&(p0, p1)| {
            let c = centre(p0, p1);
            let (x0, n_rows) = footprint(p0, p1, dx0);
            let mut data = vec![Complex32::new(0.0, 0.0); n_rows * width];
            let mut pairs = 0u64;
            for i in 0..n_rows {
                let x = x0 + i as f64 * dx0;
                let row = &mut data[i * width..(i + 1) * width];
                for (o, y) in row.iter_mut().zip(&prepared.ground) {
                    let Some(y) = *y else { continue };
                    let rc = distance(c, x, y);
                    let mut acc = Complex::<f64>::new(0.0, 0.0);
                    for p in p0..p1 {
                        let apc = projector.track_m[p];
                        let dxp = x - apc[0];
                        if dxp.abs() > h {
                            continue;
                        }
                        let r = distance(apc, x, y);
                        let u = projector.beam_u(dxp, r);
                        if u.abs() > 1.0 {
                            continue;
                        }
                        pairs += 1;
                        let q = p - prepared.p0;
                        let pulse = &prepared.pulses
                            [q * prepared.window_len..(q + 1) * prepared.window_len];
                        let s = interpolate_cubic(pulse, projector.sample_at(prepared, r));
                        let (sin, cos) = (k * (r - rc)).sin_cos();
                        acc += Complex::new(s.re as f64, s.im as f64)
                            * Complex::new(cos, sin)
                            * projector.weight(u);
                    }
                    *o = Complex32::new(acc.re as f32, acc.im as f32);
                }
            }
            let sub = Subimage {
                centre_m: c,
                x0_m: x0,
                dx_m: dx0,
                n_rows,
                data,
            };
            (sub, pairs, (p0, p1))
        })
        .collect();
    let pairs: u64 = stage0.iter().map(|s| s.1).sum();
    let mut level: Vec<(Subimage, (usize, usize))> =
        stage0.into_iter().map(|(s, _, span)| (s, span)).collect();

    // Merging stages while the merged subimage is still coarser than the output rows.
    let merge = settings.merge.max(2);
    let mut pulses = l0;
    while level.len() > 1 && spacing(pulses * merge) > d_out {
        pulses *= merge;
        let dx = spacing(pulses);
        level = level
            .par_chunks(merge)
            .map(|children| {
                let span = (children[0].1.0, children[children.len() - 1].1.1);
                let c = centre(span.0, span.1);
                let (x0, n_rows) = footprint(span.0, span.1, dx);
                let mut data = vec![Complex32::new(0.0, 0.0); n_rows * width];
                let mut w = vec![0.0; settings.taps];
                for i in 0..n_rows {
                    let x = x0 + i as f64 * dx;
                    let row = &mut data[i * width..(i + 1) * width];
                    for (child, _) in children {
                        add_child(
                            child,
                            x,
                            &prepared.ground,
                            k,
                            Some(c),
                            settings,
                            &mut w,
                            row,
                        );
                    }
                }
                (
                    Subimage {
                        centre_m: c,
                        x0_m: x0,
                        dx_m: dx,
                        n_rows,
                        data,
                    },
                    span,
                )
            })
            .collect();
    }

    // Final stage: every remaining subimage read at the output rows and remodulated.
    out.par_chunks_mut(width).enumerate().for_each(|(i, row)| {
        let x = projector.x_m(region.rows.start + i);
        let mut w = vec![0.0; settings.taps];
        for (child, _) in &level {
            add_child(child, x, &prepared.ground, k, None, settings, &mut w, row);
        }
        for (o, g) in row.iter_mut().zip(&prepared.col_scale) {
            *o *= *g as f32;
        }
    });
    pairs
}

/// Adds `child` read at azimuth `x` into `row` (one value per column), rotated by
/// `exp(j k (R_child − R_parent))`, or by `exp(j k R_child)` at the output (`parent = None`).
#[allow(clippy::too_many_arguments)]
fn add_child(
    child: &Subimage,
    x: f64,
    ground: &[Option<f64>],
    k: f64,
    parent: Option<[f64; 3]>,
    settings: &FfbpSettings,
    w: &mut [f64],
    row: &mut [Complex32],
) {
    let t = (x - child.x0_m) / child.dx_m;
    let half = (settings.taps / 2) as f64;
    if t < -half || t > child.n_rows as f64 - 1.0 + half {
        return;
    }
    let first = sinc_weights(t, settings, w);
    let width = row.len();
    let taps: Vec<(usize, f32)> = w
        .iter()
        .enumerate()
        .filter_map(|(n, &wn)| {
            let i = first + n as isize;
            (i >= 0 && (i as usize) < child.n_rows).then_some((i as usize, wn as f32))
        })
        .collect();
    if taps.is_empty() {
        return;
    }
    for (j, (o, y)) in row.iter_mut().zip(ground).enumerate() {
        let Some(y) = *y else { continue };
        let mut v = Complex32::new(0.0, 0.0);
        for &(i, wn) in &taps {
            v += child.data[i * width + j] * wn;
        }
        let rc = distance(child.centre_m, x, y);
        let phase = match parent {
            Some(p) => k * (rc - distance(p, x, y)),
            None => k * rc,
        };
        let (sin, cos) = phase.sin_cos();
        *o += v * Complex32::new(cos as f32, sin as f32);
    }
}
