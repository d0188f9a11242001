//! # FFBP kernels, the slow exact reference
//!
//! The two kernels of [`super`] as first written, plain f64 loops one sample at a time, kept so
//! that the vectorised ones ([`super::stage0`], [`super::merge`]) have something to be compared
//! against (the RustFFT habit; `FfbpKernels::Reference` runs the whole FFBP on them):
//! - [`stage0_row`]: one subimage row by exact backprojection, every range by an f64 square
//!   root, the demodulated carrier `exp(jk(R_p − R_s))` by libm's `sin_cos`, cubic reads of
//!   the 8× data with f64 weights, the weight `W_a(u/2) cos^{3/2} φ` by the reference table
//!   (parent module doc, MODEL.md §7), sums in f64;
//! - [`add_child`]: one child read at one azimuth by the Kaiser-windowed sinc whose weights are
//!   computed afresh ([`sinc_weights`], Bessel series), rotated by `exp(jk(R_c − R_P))` from
//!   two f64 square roots and libm's `sin_cos`.

use super::{FfbpSettings, Subimage};
use crate::focus::backprojection::{Prepared, Projector, interpolate_cubic};
use num_complex::{Complex, Complex32};

/// Modified Bessel function `I_0` by its power series (converges for every `x` used here).
pub(crate) fn bessel_i0(x: f64) -> f64 {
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

/// The first tap and the `taps` weights of a Kaiser-windowed sinc read at fractional index `t`,
/// normalised to unit DC gain.
pub(crate) fn sinc_weights(t: f64, settings: &FfbpSettings, out: &mut [f64]) -> isize {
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

/// `|X − a|` for the ground point `X = (x, y, 0)`.
pub(crate) fn distance(a: [f64; 3], x: f64, y: f64) -> f64 {
    ((x - a[0]).powi(2) + (y - a[1]).powi(2) + a[2].powi(2)).sqrt()
}

/// Row `x` of the stage-0 subimage of pulses `p0..p1` with centre `centre`, demodulated by
/// `exp(−jk R_s(X))`, into `(re, im)` (one value per column); returns the pairs summed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stage0_row(
    projector: &Projector,
    prepared: &Prepared,
    pulses: (usize, usize),
    centre: [f64; 3],
    x: f64,
    re: &mut [f32],
    im: &mut [f32],
) -> u64 {
    let k = projector.carrier_rad_per_m;
    let h = projector.half_aperture_m;
    let mut pairs = 0u64;
    for (j, y) in prepared.ground.iter().enumerate() {
        let Some(y) = *y else { continue };
        let rc = distance(centre, x, y);
        let mut acc = Complex::<f64>::new(0.0, 0.0);
        for p in pulses.0..pulses.1 {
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
            let pulse = &prepared.pulses[q * prepared.window_len..(q + 1) * prepared.window_len];
            let s = interpolate_cubic(pulse, projector.sample_at(prepared, r));
            let (sin, cos) = (k * (r - rc)).sin_cos();
            acc += Complex::new(s.re as f64, s.im as f64)
                * Complex::new(cos, sin)
                * projector.weight(u);
        }
        re[j] = acc.re as f32;
        im[j] = acc.im as f32;
    }
    pairs
}

/// Adds `child` read at azimuth `x` into `(re, im)` (one value per column), rotated by
/// `exp(j k (R_child − R_parent))`, or by `exp(j k R_child)` at the output (`parent = None`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_child(
    child: &Subimage,
    x: f64,
    ground: &[Option<f64>],
    k: f64,
    parent: Option<[f64; 3]>,
    settings: &FfbpSettings,
    re: &mut [f32],
    im: &mut [f32],
) {
    let t = (x - child.x0_m) / child.dx_m;
    let half = (settings.taps / 2) as f64;
    if t < -half || t > child.n_rows as f64 - 1.0 + half {
        return;
    }
    let mut w = vec![0.0; settings.taps];
    let first = sinc_weights(t, settings, &mut w);
    let width = ground.len();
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
    for (j, y) in ground.iter().enumerate() {
        let Some(y) = *y else { continue };
        let mut v = Complex32::new(0.0, 0.0);
        for &(i, wn) in &taps {
            v += Complex32::new(child.re[i * width + j], child.im[i * width + j]) * wn;
        }
        let rc = distance(child.centre_m, x, y);
        let phase = match parent {
            Some(p) => k * (rc - distance(p, x, y)),
            None => k * rc,
        };
        let (sin, cos) = phase.sin_cos();
        let z = v * Complex32::new(cos as f32, sin as f32);
        re[j] += z.re;
        im[j] += z.im;
    }
}
