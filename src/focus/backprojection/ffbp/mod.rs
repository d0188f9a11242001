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
//! many subimage rows within the same error bound) and the merges on a vectorised row kernel
//! (`ffbp/merge.rs`: taps from a table, `R_c − R_P` by a bounded series from `R_c² − R_P²`,
//! f32 phasors of the f64-reduced phase); `ffbp/reference.rs` keeps the f64 loops they
//! replaced, and `tests/ffbp.rs` compares the two on every chip of `ideal` (−92.4 dB).
//!
//! **Range data.** FFBP is given the region's window (`Projector::plan`) but not its
//! upsampled pulses: each stage-0 subaperture upsamples its own `first_pulses` pulses over that
//! window as it is formed (`Tree::leaf`, `Projector::upsample_into`, the same samples as
//! `Projector::prepare`'s, bit for bit), into buffers its worker reuses. A region's pulses
//! belong to one subaperture each, so the work is `prepare`'s, but no array of the block's
//! windows (some 200 MB for a 4096-row block of `paper`) is ever faulted in, and the few
//! windows a subaperture reads stay in cache while it is formed; `full` regions can then be
//! long (`FFBP_BLOCK_ROWS`), which repeats fewer margins and upsamples each pulse once.
//!
//! **Order.** The subimages are formed depth first (`Tree`): a parent as soon as its
//! children exist, whose buffers then go back to a pool for the next, so that a few of each
//! stage are alive at a time instead of a whole stage, and buffers are reused rather than
//! faulted in afresh. The grouping is the stage-by-stage one's (`merge^s` consecutive
//! stage-0 subapertures per subimage of stage `s`), so the sums are the same.
//!
//! **Cost.** A stage with subapertures of `L` pulses holds `N_pulses / L` subimages of
//! about `A / Δx_s` rows (`A` the footprint, about the aperture) by `N_cols` columns: the
//! phase band gives `N_pulses N_cols · 2 q A (v/PRF) / (λ r_min)` samples, the same at every
//! stage, the envelope band `N_pulses N_cols · 2 q A (B/c)(λ/La) / L`, which shrinks as the
//! subapertures lengthen. Stage 0 sums `first_pulses` pulses per sample (the pairs it
//! counts), each merge reads `merge` children per sample with `taps` taps, an f64 series for
//! the range difference and an f32 phasor. At the default scene the envelope band (0.013
//! cycles/m) equals the phase band of 16 pulses, so stage 0's pairs fall only from 0.026 to
//! 0.016 per pulse and metre as `first_pulses` goes from 16 to 4, while the early merges'
//! samples grow as `1 / L`: on the wide chip of `examples/ffbp_ratio.rs` 16 and 8 pulses
//! tie, 4 is slower (with merges of 2 or 4), so the defaults stay. Stage 0's tiles hold up to 16 rows × 8 columns
//! (`ffbp/stage0.rs`, "How many rows"), not one row of 16, which made stage 0 1.8× faster on
//! that chip. With the merges' series phase and f32 phasors (`ffbp/merge.rs`) the merges
//! fell from 24 % of the whole `paper` grid's run (perf, before the FIR upsampling) to 14 %
//! (perf of 2026-12-24, load 3.3, before `main`'s AVX-512F loop), and stage 0 was 53 % of
//! it, its pixel loop 47 %: the envelope band, which sets stage 0's rows, is what is left to
//! remove (Ulander's polar subimages, README). The merges run over `MERGE_ROWS` (8) parent
//! rows at a time, `MERGE_COLS` (256) columns at a time (`Tree::add_children_blocked`), so that
//! on wide grids the child rows they read stay in cache from one parent row to the next; at
//! `paper`'s 488 columns 128, 256 and whole rows measured the same within the machine's noise
//! (`examples/ffbp_whole.rs`, interleaved in one process, minima within 4 %). Measured in README,
//! "Backprojection" (the `/ffbp` paragraphs).
//!
//! Assumptions: those of the exact path (parent module doc: stop and go, ground plane
//! `z = 0`); the track's along-track coordinate advances by about `v / PRF` per pulse, which
//! sets the subapertures' lengths in the band above.
//! Memory: per thread at work, the subimages along one branch of the merge tree of one
//! region (a `full` region is a block of up to 32 768 rows, `FFBP_BLOCK_ROWS`), one
//! subaperture's upsampled pulses (above), and the last stage's subimages.

mod merge;
pub(crate) mod reference;
mod stage0;

use super::fast::{self, SimdPath};
use super::prepare::UpsampleWork;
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
/// as many samples as the last) and the next region's (the caller keeps one pool over all
/// the regions of an image). Fresh pages cost the kernel a fault and a clearing each, some
/// tenth of a whole-grid run before; a reused buffer costs one `memset`.
#[derive(Default)]
pub(crate) struct Pool(std::sync::Mutex<Vec<Vec<f32>>>);

impl Pool {
    /// `n` zeros in the smallest buffer that holds them, else in the largest, grown.
    fn zeroed(&self, n: usize) -> Vec<f32> {
        let take = |p: &mut Vec<Vec<f32>>| {
            let fits = (0..p.len()).filter(|&i| p[i].capacity() >= n);
            let best = fits
                .min_by_key(|&i| p[i].capacity())
                .or_else(|| (0..p.len()).max_by_key(|&i| p[i].capacity()))?;
            Some(p.swap_remove(best))
        };
        let mut v = self
            .0
            .lock()
            .ok()
            .and_then(|mut p| take(&mut p))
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
    pool: &Pool,
    out: &mut [Complex32],
) -> u64 {
    let width = region.cols.len();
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
    let rows_per_tile = stage0::rows_per_tile(projector, prepared, dx0, r_min);
    // Merging stages while the merged subimage is still coarser than the output rows.
    let merge = settings.merge.max(2);
    let (mut stages, mut pulses, mut n) = (0u32, l0, spans.len());
    while n > 1 && plan.spacing(pulses * merge) > d_out {
        (stages, pulses, n) = (stages + 1, pulses * merge, n.div_ceil(merge));
    }
    let tree = Tree {
        plan: &plan,
        prepared,
        columns: &columns,
        interpolator: &interpolator,
        vectorised,
        merge,
        rows_per_tile,
        tiles: (1..=rows_per_tile)
            .map(|rows| stage0::templates(prepared, dx0, rows))
            .collect(),
        table: fast::weight_table_f32(projector),
        path: SimdPath::best(),
        pool,
        windows: std::sync::Mutex::new(Vec::new()),
    };
    let level: Vec<(Subimage, (usize, usize), u64)> = spans
        .par_chunks(merge.pow(stages))
        .map(|leaves| tree.build(leaves, stages))
        .collect();
    let pairs = level.iter().map(|s| s.2).sum();

    // Final stage: every remaining subimage read at the output rows and remodulated.
    let last: Vec<&Subimage> = level.iter().map(|s| &s.0).collect();
    out.par_chunks_mut(width * MERGE_ROWS)
        .enumerate()
        .for_each_init(
            || {
                let n = width * MERGE_ROWS;
                (vec![0.0f32; n], vec![0.0f32; n], tree.buffers())
            },
            |(re, im, buf), (b, rows)| {
                let n = rows.len();
                let (re, im) = (&mut re[..n], &mut im[..n]);
                re.fill(0.0);
                im.fill(0.0);
                let xs =
                    (0..n / width).map(|a| projector.x_m(region.rows.start + b * MERGE_ROWS + a));
                tree.add_children_blocked(&last, xs, None, re, im, buf);
                for (row, (re, im)) in rows
                    .chunks_mut(width)
                    .zip(re.chunks(width).zip(im.chunks(width)))
                {
                    for (((o, &a), &b), g) in
                        row.iter_mut().zip(re).zip(im).zip(&prepared.col_scale)
                    {
                        *o = Complex32::new((a as f64 * g) as f32, (b as f64 * g) as f32);
                    }
                }
            },
        );
    pool.recycle(level.into_iter().map(|s| s.0));
    pairs
}

/// Parent rows per task of a merge, and columns per pass over them (`Tree::add_children_blocked`):
/// the children's rows that eight parent rows read over 256 columns are some 48 kB.
const MERGE_ROWS: usize = 8;
const MERGE_COLS: usize = 256;

/// The subimages of one region, formed depth first (each merged as soon as its children are
/// formed, their buffers then reused), so that a few stages' subimages are alive at a time.
struct Tree<'a> {
    plan: &'a Plan<'a>,
    prepared: &'a Prepared,
    columns: &'a Columns,
    interpolator: &'a Interpolator,
    vectorised: bool,
    merge: usize,
    rows_per_tile: usize,
    /// Stage 0's tiles of `1 + i` rows at `i`: the last row block of a subimage takes as many
    /// rows as it has left.
    tiles: Vec<Vec<fast::Tile>>,
    table: Vec<f32>,
    path: SimdPath,
    pool: &'a Pool,
    /// Stage 0's copies of the region's plan holding a subaperture's upsampled pulses, and
    /// upsampling buffers, one set per worker at work.
    windows: std::sync::Mutex<Vec<(Prepared, UpsampleWork)>>,
}

impl Tree<'_> {
    /// The subimage of the stage-0 subapertures `leaves` after `stages` merges (`merge^stages`
    /// leaves, fewer at the end), its pulse span and its stage-0 pairs.
    fn build(&self, leaves: &[(usize, usize)], stages: u32) -> (Subimage, (usize, usize), u64) {
        let plan = self.plan;
        let width = self.columns.y_m.len();
        let span = (leaves[0].0, leaves[leaves.len() - 1].1);
        let pulses = plan.settings.first_pulses.max(1) * self.merge.pow(stages);
        let dx = plan.spacing(pulses);
        let mut sub = Subimage::zero(
            plan.centre(span),
            plan.footprint(span, dx),
            dx,
            width,
            self.pool,
        );
        if stages == 0 {
            let pairs = self.leaf(span, &mut sub);
            return (sub, span, pairs);
        }
        let children: Vec<(Subimage, (usize, usize), u64)> = leaves
            .par_chunks(self.merge.pow(stages - 1))
            .map(|c| self.build(c, stages - 1))
            .collect();
        let (x0, c) = (sub.x0_m, sub.centre_m);
        let kids: Vec<&Subimage> = children.iter().map(|s| &s.0).collect();
        sub.re
            .par_chunks_mut(width * MERGE_ROWS)
            .zip(sub.im.par_chunks_mut(width * MERGE_ROWS))
            .enumerate()
            .for_each_init(
                || self.buffers(),
                |buf, (b, (re, im))| {
                    let xs = (0..re.len() / width).map(|a| x0 + (b * MERGE_ROWS + a) as f64 * dx);
                    self.add_children_blocked(&kids, xs, Some(c), re, im, buf);
                },
            );
        let pairs = children.iter().map(|s| s.2).sum();
        self.pool.recycle(children.into_iter().map(|s| s.0));
        (sub, span, pairs)
    }

    /// Fills the stage-0 subimage `sub` of pulses `span`; returns its pairs. The pulses are
    /// upsampled here, over the region's window (`Projector::upsample_into`, the same samples
    /// as `Projector::prepare`'s): a subaperture's few windows stay in cache while it is
    /// formed, and no block-sized array of them is ever held.
    fn leaf(&self, span: (usize, usize), sub: &mut Subimage) -> u64 {
        let projector = self.plan.projector;
        let plan = self.prepared;
        // A worker's copy of the plan (cloned once, its pulses empty) holds this span's pulses.
        let (mut local, mut work) = self
            .windows
            .lock()
            .ok()
            .and_then(|mut w| w.pop())
            .unwrap_or_else(|| (plan.clone(), projector.upsample_work()));
        (local.p0, local.p1) = span;
        local.pulses.resize(
            (span.1 - span.0) * plan.window_len,
            Complex32::new(0.0, 0.0),
        );
        projector.upsample_into(plan, span.0, &mut local.pulses, &mut work);
        let pairs = self.leaf_on(&local, span, sub);
        if let Ok(mut w) = self.windows.lock() {
            w.push((local, work));
        }
        pairs
    }

    fn leaf_on(&self, prepared: &Prepared, span: (usize, usize), sub: &mut Subimage) -> u64 {
        let projector = self.plan.projector;
        if self.vectorised {
            return stage0::form(
                self.path,
                projector,
                prepared,
                self.columns,
                span,
                self.rows_per_tile,
                &self.tiles,
                &self.table,
                sub,
            );
        }
        let width = self.columns.y_m.len();
        let mut pairs = 0;
        for i in 0..sub.n_rows {
            let x = sub.x0_m + i as f64 * sub.dx_m;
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
    }

    /// Per-thread buffers of [`Tree::add_children`].
    fn buffers(&self) -> (Scratch, ParentRow) {
        let width = self.columns.y_m.len();
        (
            Scratch::new(self.plan.settings.taps, width),
            ParentRow::new(width),
        )
    }

    /// Parent rows at `xs` (`re`, `im` their data, row after row): every child read at each and
    /// added, rotated by `exp(jk(R_c − R_P))` (or `exp(jk R_c)` at the output, `parent =
    /// None`), [`MERGE_COLS`] columns at a time over all the rows, so that the child rows
    /// those rows read stay in the first cache level from one parent row to the next.
    fn add_children_blocked(
        &self,
        children: &[&Subimage],
        xs: impl Iterator<Item = f64> + Clone,
        parent: Option<[f64; 3]>,
        re: &mut [f32],
        im: &mut [f32],
        buf: &mut (Scratch, ParentRow),
    ) {
        let width = self.columns.y_m.len();
        for c0 in (0..width).step_by(MERGE_COLS) {
            let cols = c0..(c0 + MERGE_COLS).min(width);
            for (x, (re, im)) in xs
                .clone()
                .zip(re.chunks_mut(width).zip(im.chunks_mut(width)))
            {
                let children = children.iter().copied();
                self.add_children(children, x, parent, cols.clone(), re, im, buf);
            }
        }
    }

    /// One parent row at `x`, its columns `cols`: every child read there and added, rotated
    /// by `exp(jk(R_c − R_P))` (or `exp(jk R_c)` at the output, `parent = None`).
    #[allow(clippy::too_many_arguments)]
    fn add_children<'s>(
        &self,
        children: impl Iterator<Item = &'s Subimage>,
        x: f64,
        parent: Option<[f64; 3]>,
        cols: std::ops::Range<usize>,
        re: &mut [f32],
        im: &mut [f32],
        (scratch, row): &mut (Scratch, ParentRow),
    ) {
        let k = self.plan.projector.carrier_rad_per_m;
        let parent_row = match parent {
            Some(p) if self.vectorised => {
                row.set(self.columns, p, x, k, cols.clone());
                Some(&*row)
            }
            _ => None,
        };
        for child in children {
            if self.vectorised {
                merge::add_child(
                    child,
                    x,
                    self.columns,
                    cols.clone(),
                    k,
                    parent_row,
                    self.interpolator,
                    scratch,
                    re,
                    im,
                );
            } else if cols.start == 0 {
                // The reference reads whole rows: once per row, at its first column block.
                let settings = &self.plan.settings;
                let ground = &self.prepared.ground;
                reference::add_child(child, x, ground, k, parent, settings, re, im);
            }
        }
    }
}
