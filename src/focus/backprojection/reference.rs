//! # Backprojection, the slow exact reference path
//!
//! The inner loop of `focus::backprojection` as it was before issue 23, kept so that the fast
//! path ([`super::fast`]) has something exact to be compared against (the RustFFT habit): one
//! pixel-pulse at a time, the range `R = |P̂(t_p) − X|` by an f64 square root, the carrier
//! `exp(+j4π f0 R / c)` by libm's f64 `sin_cos`, the weight `W_a(u/2) cos^{3/2} φ` by linear
//! interpolation in a 4096-point table, sums in f64 (parent module doc, MODEL.md §2, §7).
//!
//! The one thing that may be chosen is how a pulse is read between its upsampled samples
//! ([`Interpolation`]): `Linear` is the focuser before issue 23, `Cubic` the fast path's
//! four-tap Lagrange, so that a comparison of the two paths measures only the fast path's
//! own approximations.

use super::{Interpolation, Prepared, Projector, Region, interpolate_cubic, interpolate_linear};
use num_complex::{Complex, Complex32};
use rayon::prelude::*;

/// Sums `region` into `out` (`[rows][cols]` row-major, already zero) and returns the number of
/// pixel-pulse pairs summed.
pub(crate) fn sum(
    projector: &Projector,
    prepared: &Prepared,
    region: &Region,
    interpolation: Interpolation,
    out: &mut [Complex32],
) -> u64 {
    // One monomorphised loop per interpolator, so that each is inlined as before issue 23.
    match interpolation {
        Interpolation::Linear => sum_with(projector, prepared, region, out, interpolate_linear),
        Interpolation::Cubic => sum_with(projector, prepared, region, out, interpolate_cubic),
    }
}

fn sum_with(
    projector: &Projector,
    prepared: &Prepared,
    region: &Region,
    out: &mut [Complex32],
    read: impl Fn(&[Complex32], f64) -> Complex32 + Sync,
) -> u64 {
    let width = region.cols.len();
    let window_len = prepared.window_len;
    out.par_chunks_mut(width)
        .enumerate()
        .map_init(
            || vec![Complex::<f64>::new(0.0, 0.0); width],
            |acc, (i, row)| {
                let x = projector.x_m(region.rows.start + i);
                acc.iter_mut().for_each(|a| *a = Complex::new(0.0, 0.0));
                let mut pairs = 0u64;
                for p in prepared.p0..prepared.p1 {
                    let apc = &projector.track_m[p];
                    let dx = x - apc[0];
                    if dx.abs() > projector.half_aperture_m {
                        continue;
                    }
                    let q = p - prepared.p0;
                    let data = &prepared.pulses[q * window_len..(q + 1) * window_len];
                    for (j, a) in acc.iter_mut().enumerate() {
                        // The pixel on flat ground or on the DEM (`terrain`); z − 0 is exact, so
                        // flat ground sums the same bits as before the DEM.
                        let Some([y, z]) = prepared.point(i, j) else {
                            continue;
                        };
                        let (dy, dz) = (y - apc[1], apc[2] - z);
                        let r = (dx * dx + dy * dy + dz * dz).sqrt();
                        // `apc[2] − z` is `dz` above; the line of sight's is `z − apc[2]`.
                        let u = projector.beam_u_at(p, [dx, dy, -dz], r);
                        if u.abs() > 1.0 {
                            continue;
                        }
                        pairs += 1;
                        let s = read(data, projector.sample_at(prepared, r));
                        let w = projector.weight(u);
                        let (sin, cos) = (projector.carrier_rad_per_m * r).sin_cos();
                        let z = Complex::new(s.re as f64, s.im as f64) * Complex::new(cos, sin);
                        *a += z * w;
                    }
                }
                for ((o, a), g) in row.iter_mut().zip(acc.iter()).zip(&prepared.col_scale) {
                    *o = Complex32::new((a.re * g) as f32, (a.im * g) as f32);
                }
                pairs
            },
        )
        .sum()
}
