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
//! pulses exactly (f64 tile centres and exact f32 offsets, cubic reads of the 8× data, the per-pixel-pulse
//! weight `W_a(u/2) cos^{3/2} φ` and `|u| ≤ 1` of the exact path, so the aperture weighting
//! is exact). Each later stage merges [`FfbpSettings::merge`] neighbouring subimages: at each
//! parent sample `X`, `Ĩ_P(X) = Σ_c Ĩ_c(X) exp(j k (R_c(X) − R_P(X)))`, the child read by an
//! [`FfbpSettings::taps`]-tap Kaiser-windowed sinc (`β =` [`FfbpSettings::kaiser_beta`],
//! weights normalised to unit DC gain); the ranges in f64. Merging stops when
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
//! **Kernels** ([`FfbpKernels`]). By default stage 0 runs on the fast exact path's
//! vectorised per-pixel loop (`ffbp/stage0.rs`: f64 tile centres, exact f32 offsets, tiles of
//! many subimage rows within the same error bound) and the merges on a vectorised row kernel (`ffbp/merge.rs`: taps from a table,
//! f64 ranges, polynomial phasors); `ffbp/reference.rs` keeps the f64 loops they
//! replaced, and `tests/ffbp.rs` compares the two on every chip of `ideal` (−92.3 dB).
//!
//! **Cost.** A stage with subapertures of `L` pulses holds `N_pulses / L` subimages of
//! about `A / Δx_s` rows (`A` the footprint, about the aperture) by `N_cols` columns: the
//! phase band gives `N_pulses N_cols · 2 q A (v/PRF) / (λ r_min)` samples, the same at every
//! stage, the envelope band `N_pulses N_cols · 2 q A (B/c)(λ/La) / L`, which shrinks as the
//! subapertures lengthen. Stage 0 sums `first_pulses` pulses per sample (the pairs it
//! counts), each merge reads `merge` children per sample with `taps` taps, two f64 ranges and
//! one phasor. At the default scene the envelope band (0.013 cycles/m) equals the phase band
//! of 16 pulses, so stage 0's pairs fall only from 0.026 to 0.016 per pulse and metre as
//! `first_pulses` goes from 16 to 4, while the early merges' samples grow as `1 / L`: on the
//! wide chip of `examples/ffbp_ratio.rs` 16 and 8 pulses tie, 4 is slower (with merges of 2
//! or 4), so the defaults stay. Stage 0's tiles hold up to 16 rows × 8 columns
//! (`ffbp/stage0.rs`, "How many rows"), not one row of 16, which made stage 0 1.8× faster on
//! that chip. What is left there (wall-clock probes, one thread): the exact path's upsampling
//! in `Projector::prepare` 0.16 s, stage 0 0.06 s, merges 0.04 s, so the upsampling, shared
//! with exact BP, now bounds the ratio to exact BP below 8×; on the whole `paper` grid (perf)
//! stage 0 is 38 % of the run, the merges 24 %, the upsampling 21 %. Measured in README,
//! "Backprojection" (the `/ffbp` paragraphs).
//!
//! Assumptions: those of the exact path (parent module doc: stop and go, ground plane
//! `z = 0`); the track's along-track coordinate advances by about `v / PRF` per pulse, which
//! sets the subapertures' lengths in the band above.
//! Memory: one stage's subimages of one region (a `full` region is a row block).

mod merge;
pub(crate) mod reference;
mod stage0;

use super::fast::{self, SimdPath};
use super::{Prepared, Projector, Region};
use crate::scene::C_MPS;
use merge::{Columns, Interpolator, ParentRow, Scratch};
use num_complex::Complex32;
use rayon::prelude::*;

/// Which kernels form the subimages and the merges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FfbpKernels {
    /// Stage 0 on the fast exact kernel, merges vectorised (`ffbp/stage0.rs`, `ffbp/merge.rs`).
    Vectorised,
    /// The slow exact loops they are checked against (`ffbp/reference.rs`).
    Reference,
}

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
    /// Which kernels run.
    pub kernels: FfbpKernels,
}

impl Default for FfbpSettings {
    fn default() -> Self {
        Self {
            first_pulses: 16,
            merge: 2,
            oversampling: 2.0,
            taps: 8,
            kaiser_beta: 6.0,
            kernels: FfbpKernels::Vectorised,
        }
    }
}

/// One demodulated subimage: rows `x_0 + i Δx`, the region's columns, `[row][col]` real and
/// imaginary parts apart (so that the merges' loops vectorise).
pub(crate) struct Subimage {
    pub(crate) centre_m: [f64; 3],
    pub(crate) x0_m: f64,
    pub(crate) dx_m: f64,
    pub(crate) n_rows: usize,
    pub(crate) re: Vec<f32>,
    pub(crate) im: Vec<f32>,
}

impl Subimage {
    /// A zero subimage whose data reuse the buffers of `pool` where it has some.
    fn zero(
        centre_m: [f64; 3],
        (x0_m, n_rows): (f64, usize),
        dx_m: f64,
        width: usize,
        pool: &Pool,
    ) -> Self {
        Self {
            centre_m,
            x0_m,
            dx_m,
            n_rows,
            re: pool.zeroed(n_rows * width),
            im: pool.zeroed(n_rows * width),
        }
    }
}

/// The data buffers of subimages already merged, for the next stages' (each stage holds about
/// as many samples as the last). Fresh pages cost the kernel a fault and a clearing each, some
/// tenth of a whole-grid run before; a reused buffer costs one `memset`.
#[derive(Default)]
struct Pool(std::sync::Mutex<Vec<Vec<f32>>>);

impl Pool {
    fn zeroed(&self, n: usize) -> Vec<f32> {
        let mut v = self
            .0
            .lock()
            .map(|mut p| p.pop())
            .ok()
            .flatten()
            .unwrap_or_default();
        v.clear();
        v.resize(n, 0.0);
        v
    }

    fn recycle(&self, subimages: impl IntoIterator<Item = Subimage>) {
        if let Ok(mut p) = self.0.lock() {
            for s in subimages {
                p.push(s.re);
                p.push(s.im);
            }
        }
    }
}

/// The subimages' geometry over one region (module doc: spacing, footprint, centre).
struct Plan<'a> {
    projector: &'a Projector<'a>,
    settings: FfbpSettings,
    /// `L_s / (λ r_min)` per pulse, and the envelope band `(B / c) sin φ_max`, cycles/m.
    band_per_pulse: f64,
    envelope_band: f64,
    /// The region's rows' along-track extent, with the interpolators' margin.
    x_lo_m: f64,
    x_hi_m: f64,
}

impl Plan<'_> {
    /// Row spacing of a subimage of `pulses` pulses.
    fn spacing(&self, pulses: usize) -> f64 {
        let band = pulses as f64 * self.band_per_pulse + self.envelope_band;
        1.0 / (2.0 * self.settings.oversampling * band)
    }

    /// First row and row count of the subimage of pulses `p0..p1` at spacing `dx`: the span
    /// its pulses' beams cover, cut to the region's rows and margin, on multiples of `dx`.
    fn footprint(&self, (p0, p1): (usize, usize), dx: f64) -> (f64, usize) {
        let h = self.projector.half_aperture_m;
        let xs = self.projector.track_m[p0..p1].iter().map(|p| p[0]);
        let a = xs.clone().fold(f64::INFINITY, f64::min) - h;
        let b = xs.fold(f64::NEG_INFINITY, f64::max) + h;
        let a = a.max(self.x_lo_m);
        let b = b.min(self.x_hi_m);
        let i0 = (a / dx).floor();
        let n = if b < a {
            0
        } else {
            ((b / dx).ceil() - i0) as usize + 1
        };
        (i0 * dx, n)
    }

    /// The mean APC of pulses `p0..p1`.
    fn centre(&self, (p0, p1): (usize, usize)) -> [f64; 3] {
        let mut c = [0.0; 3];
        for p in &self.projector.track_m[p0..p1] {
            for (ci, v) in c.iter_mut().zip(p) {
                *ci += v;
            }
        }
        c.map(|v| v / (p1 - p0) as f64)
    }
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
    let mut plan = Plan {
        projector,
        settings: *settings,
        band_per_pulse: projector.speed_mps / projector.prf_hz / (projector.wavelength_m * r_min),
        envelope_band: bandwidth_hz / C_MPS / projector.u_per_sin,
        x_lo_m: 0.0,
        x_hi_m: 0.0,
    };
    // Every subimage is kept over the region's rows plus a margin for the interpolators of
    // the later stages (the coarsest spacing's taps, twice).
    let margin_m = (settings.taps as f64 + 2.0) * plan.spacing(settings.first_pulses);
    plan.x_lo_m = projector.x_m(region.rows.start) - margin_m;
    plan.x_hi_m = projector.x_m(region.rows.end - 1) + margin_m;
    let vectorised = settings.kernels == FfbpKernels::Vectorised;
    let columns = Columns::new(&prepared.ground);
    let interpolator = Interpolator::new(settings);

    // Stage 0: exact backprojection of short subapertures onto coarse rows.
    let l0 = settings.first_pulses.max(1);
    let spans: Vec<(usize, usize)> = (prepared.p0..prepared.p1)
        .step_by(l0)
        .map(|p| (p, (p + l0).min(prepared.p1)))
        .collect();
    let dx0 = plan.spacing(l0);
    let table = fast::weight_table_f32(projector);
    let rows_per_tile = stage0::rows_per_tile(projector, prepared, dx0, r_min);
    let tiles = stage0::templates(prepared, dx0, rows_per_tile);
    let path = SimdPath::best();
    let pool = Pool::default();
    let stage0: Vec<(Subimage, u64)> = spans
        .par_iter()
        .map(|&span| {
            let mut sub = Subimage::zero(
                plan.centre(span),
                plan.footprint(span, dx0),
                dx0,
                width,
                &pool,
            );
            let pairs = if vectorised {
                stage0::form(
                    path,
                    projector,
                    prepared,
                    &columns,
                    span,
                    rows_per_tile,
                    &tiles,
                    &table,
                    &mut sub,
                )
            } else {
                let mut pairs = 0;
                for i in 0..sub.n_rows {
                    let x = sub.x0_m + i as f64 * dx0;
                    let rows = i * width..(i + 1) * width;
                    pairs += reference::stage0_row(
                        projector,
                        prepared,
                        span,
                        sub.centre_m,
                        x,
                        &mut sub.re[rows.clone()],
                        &mut sub.im[rows],
                    );
                }
                pairs
            };
            (sub, pairs)
        })
        .collect();
    let pairs: u64 = stage0.iter().map(|s| s.1).sum();
    let mut level: Vec<(Subimage, (usize, usize))> = stage0
        .into_iter()
        .zip(spans)
        .map(|((s, _), span)| (s, span))
        .collect();

    // One parent row at `x`: every child read there and added, rotated by exp(jk(R_c − R_P))
    // (or exp(jk R_c) at the output, `parent = None`).
    let add_children = |children: &[(Subimage, (usize, usize))],
                        x: f64,
                        parent: Option<[f64; 3]>,
                        re: &mut [f32],
                        im: &mut [f32],
                        (scratch, row): &mut (Scratch, ParentRow)| {
        let parent_row = match parent {
            Some(p) if vectorised => {
                row.set(&columns, p, x, k);
                Some(&*row)
            }
            _ => None,
        };
        for (child, _) in children {
            if vectorised {
                merge::add_child(
                    child,
                    x,
                    &columns,
                    k,
                    parent_row,
                    &interpolator,
                    scratch,
                    re,
                    im,
                );
            } else {
                reference::add_child(child, x, &prepared.ground, k, parent, settings, re, im);
            }
        }
    };
    let buffers = || (Scratch::new(settings.taps, width), ParentRow::new(width));

    // Merging stages while the merged subimage is still coarser than the output rows.
    let merge = settings.merge.max(2);
    let mut pulses = l0;
    while level.len() > 1 && plan.spacing(pulses * merge) > d_out {
        pulses *= merge;
        let dx = plan.spacing(pulses);
        let next = level
            .par_chunks(merge)
            .map(|children| {
                let span = (children[0].1.0, children[children.len() - 1].1.1);
                let mut sub = Subimage::zero(
                    plan.centre(span),
                    plan.footprint(span, dx),
                    dx,
                    width,
                    &pool,
                );
                let (x0, c) = (sub.x0_m, sub.centre_m);
                sub.re
                    .par_chunks_mut(width)
                    .zip(sub.im.par_chunks_mut(width))
                    .enumerate()
                    .for_each_init(buffers, |buf, (i, (re, im))| {
                        add_children(children, x0 + i as f64 * dx, Some(c), re, im, buf)
                    });
                (sub, span)
            })
            .collect();
        pool.recycle(std::mem::replace(&mut level, next).into_iter().map(|s| s.0));
    }

    // Final stage: every remaining subimage read at the output rows and remodulated.
    out.par_chunks_mut(width).enumerate().for_each_init(
        || (vec![0.0f32; width], vec![0.0f32; width], buffers()),
        |(re, im, buf), (i, row)| {
            re.fill(0.0);
            im.fill(0.0);
            let x = projector.x_m(region.rows.start + i);
            add_children(&level, x, None, re, im, buf);
            for (((o, &a), &b), g) in row.iter_mut().zip(&*re).zip(&*im).zip(&prepared.col_scale) {
                *o = Complex32::new((a as f64 * g) as f32, (b as f64 * g) as f32);
            }
        },
    );
    pairs
}
