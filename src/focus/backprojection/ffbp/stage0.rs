//! # FFBP's first stage on the fast exact kernel
//!
//! A stage-0 subimage is the exact backprojection of a few pulses onto coarse rows `x_0 + i
//! Δx_0`, demodulated by `exp(−jk R_s(X))` (parent module doc). This forms it with the fast
//! exact path's per-pixel loop ([`crate::focus::backprojection::fast`]: f64 tile centres,
//! exact f32 range offsets, cubic reads of the 8× data, polynomial `exp(j2πt)`, vectorised
//! over pixels), then demodulates each row in f64, vectorised over its columns
//! ([`crate::numerics::phasor::cos_sin`]: `k R_s` reaches 4·10⁵ rad, reduced to 10⁻¹¹ rad;
//! one pixel at a time this was about a tenth of stage 0 on the whole `paper` grid, perf).
//!
//! **Tiles.** The subimages' rows lie on multiples of `Δx_0` (`footprint` in the parent), so
//! a tile's pixel offsets from its centre do not depend on which rows it covers: one tile is
//! built per group of [`TILE_COLS`] columns and `rows_per_tile` rows and moved along track
//! from row block to row block. The last block of a subimage takes a tile of as many rows as
//! it has left (tiles of every height up to `rows_per_tile` are built once per region): full
//! blocks there formed 10 % more pixels than the subimages hold on the whole `paper` grid
//! (82 299 rows used, 90 400 formed, in rows of the five row blocks' stage-0 subimages).
//!
//! **How many rows.** The loop's per-pulse constants (f64 centre range, series and weight
//! checks) cost about as much as a few dozen pixels, so a tile must hold many: one row of 16
//! columns (the layout before, when the tile's along-track extent was held to the exact path's
//! 3.75 m, one row at `Δx_0 ≈ 9.6 m`) spent half of stage 0 outside the pixel loop. The
//! exact path's f32 bound (its module doc: `R − R_c` within `3·2⁻²⁴ |δ|`) comes from the
//! roundings of `n = 2 a·δ + |δ|²`, each at most `2⁻²⁴` of the sum of the terms' magnitudes,
//! `2(|a_x||δ_x| + |a_y||δ_y|) + |δ|²` on flat ground, divided by `2 R_c`. For the pulses whose
//! main lobe reaches the tile `|a_x| / R_c ≤ s = ((1 + |u_c|)/(La/λ))(1 + |δ|/R_c) + x_half /
//! r_min` (0.034 at the default scene), while `|a_y| ≤ R_c`, so `|δ|` may be replaced by
//! `B = x_half s + y_half + |δ|² / (2 r_min)` ([`bound_length_m`]): a subimage row's along-track
//! offset enters scaled by `s`, not one for one. [`rows_per_tile`] takes the most rows (up to
//! [`fast::TILE_ROWS`]) with `B` no larger than the exact path's own tile's `|δ|` (16 × 16
//! output pixels, 6.5 m on the wide chip of `examples/ffbp_ratio.rs`), so the exact path's
//! bound, −64 dB, holds unchanged. There that is 16 rows of 8 columns (`Δx_0` 9.67 m,
//! `x_half` 72.5 m, `y_half` 3.37 m, `s` 0.0335, `B` 6.06 m): 128 pixels per tile, and stage 0 of `examples/ffbp_ratio.rs` ran 1.8×
//! faster than with tiles of one row of 16 (README, "Backprojection", the `/ffbp` paragraphs).
//! The AVX2 loop's range series and weight quadratic are checked per pulse and tile on the
//! tile's own `|δ|` (`fast::range_series_allowed`, `fast::weight_quadratic`) and fall back to
//! the exact quotient and the table where the larger tile needs it.
//!
//! The reference is [`super::reference::stage0_row`] (f64, libm, one pixel-pulse at a time).

use super::Subimage;
use super::merge::Columns;
use crate::focus::backprojection::fast::{self, SimdPath, Tile, TileSums};
use crate::focus::backprojection::{Prepared, Projector};
use crate::numerics::phasor::cos_sin;

/// Columns per stage-0 tile (module doc, "Tiles").
pub(crate) const TILE_COLS: usize = 8;

/// The length that takes the place of `|δ|` in the exact path's f32 bound (module doc,
/// "Tiles"), for a tile of along-track half span `x_half_m` and ground-range half span
/// `y_half_m` on flat ground, at slant ranges of at least `r_min_m`, from pulses with
/// `|a_x| / R_c ≤ s`: `x_half s + y_half + (x_half² + y_half²) / (2 r_min)`.
pub(crate) fn bound_length_m(x_half_m: f64, y_half_m: f64, s: f64, r_min_m: f64) -> f64 {
    x_half_m * s + y_half_m + (x_half_m * x_half_m + y_half_m * y_half_m) / (2.0 * r_min_m)
}

/// The largest ground-range half span of the region's columns cut into groups of `cols`.
fn y_half_m(ground: &[Option<f64>], cols: usize) -> f64 {
    fast::split(ground.len(), cols)
        .into_iter()
        .map(|g| {
            let ys: Vec<f64> = ground[g].iter().flatten().copied().collect();
            match (ys.first(), ys.last()) {
                (Some(a), Some(b)) => 0.5 * (b - a).abs(),
                _ => 0.0,
            }
        })
        .fold(0.0, f64::max)
}

/// Rows per stage-0 tile at row spacing `dx_m` (module doc, "Tiles"): the most, up to
/// [`fast::TILE_ROWS`], whose [`bound_length_m`] stays within the `|δ|` of the exact path's
/// own tile (`TILE_ROWS × fast::TILE_COLS` output pixels), so that its error bound holds.
pub(crate) fn rows_per_tile(
    projector: &Projector,
    prepared: &Prepared,
    dx_m: f64,
    r_min_m: f64,
) -> usize {
    let exact_x_half = 0.5 * (fast::TILE_ROWS - 1) as f64 * projector.grid.azimuth_spacing_m;
    let exact_delta = exact_x_half.hypot(y_half_m(&prepared.ground, fast::TILE_COLS));
    let y_half = y_half_m(&prepared.ground, TILE_COLS);
    let sin_max = (1.0 + projector.u_centre.abs()) / projector.u_per_sin;
    let fits = |rows: usize| {
        let x_half = 0.5 * (rows - 1) as f64 * dx_m;
        let reach = x_half.hypot(y_half);
        let s = sin_max * (1.0 + reach / r_min_m) + x_half / r_min_m;
        bound_length_m(x_half, y_half, s, r_min_m) <= exact_delta
    };
    (1..=fast::TILE_ROWS).rev().find(|&r| fits(r)).unwrap_or(1)
}

/// The tiles of a stage whose rows are `dx_m` apart, `rows` rows of [`TILE_COLS`] columns each,
/// one per column group, built at rows 0, dx, ….
pub(crate) fn templates(prepared: &Prepared, dx_m: f64, rows: usize) -> Vec<Tile> {
    let xs: Vec<f64> = (0..rows).map(|a| a as f64 * dx_m).collect();
    fast::split(prepared.ground.len(), TILE_COLS)
        .into_iter()
        .filter_map(|cols| {
            Tile::at(&xs, 0..rows, cols, |_, j| {
                prepared.ground[j].map(|y| [y, 0.0])
            })
        })
        .collect()
}

/// Fills `sub` (its rows `x0_m + i dx_m`, zero data) with the demodulated backprojection of
/// pulses `p0..p1` about its centre; returns the pixel-pulse pairs summed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn form(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    columns: &Columns,
    pulses: (usize, usize),
    rows_per_tile: usize,
    tiles: &[Vec<Tile>],
    table: &[f32],
    sub: &mut Subimage,
) -> u64 {
    let width = prepared.ground.len();
    let k = projector.carrier_rad_per_m;
    let mut pairs = 0.0f64;
    for block in (0..sub.n_rows).step_by(rows_per_tile) {
        let shift_m = sub.x0_m + block as f64 * sub.dx_m;
        let rows = rows_per_tile.min(sub.n_rows - block);
        for tile in &tiles[rows - 1] {
            let mut sums = TileSums::new(tile);
            fast::add_pulses(
                path,
                projector,
                prepared,
                tile,
                shift_m,
                table,
                pulses.0..pulses.1,
                &mut sums,
            );
            let tile_width = tile.cols.len();
            for a in 0..rows {
                let sums_row = a * tile_width..(a + 1) * tile_width;
                pairs += sums.count[sums_row.clone()]
                    .iter()
                    .map(|&n| n as f64)
                    .sum::<f64>();
                let sub_row = (block + a) * width;
                let cols = sub_row + tile.cols.start..sub_row + tile.cols.end;
                sub.re[cols.clone()].copy_from_slice(&sums.re[sums_row.clone()]);
                sub.im[cols].copy_from_slice(&sums.im[sums_row]);
            }
        }
        for i in block..block + rows {
            let row = i * width..(i + 1) * width;
            let d = Demodulation {
                columns,
                centre_m: sub.centre_m,
                x_m: sub.x0_m + i as f64 * sub.dx_m,
                k,
            };
            demodulate(&d, &mut sub.re[row.clone()], &mut sub.im[row]);
        }
    }
    pairs as u64
}

/// One row to demodulate: `exp(−jk R_s)` with `R_s = |X − centre|` at `X = (x, y_j, 0)`.
struct Demodulation<'a> {
    columns: &'a Columns,
    centre_m: [f64; 3],
    x_m: f64,
    k: f64,
}

/// Multiplies the row by its `exp(−jk R_s)`, `R_s` the columns' f64 ranges, and zeroes the
/// columns inside the nadir; vectorised over the row.
fn demodulate(d: &Demodulation, re: &mut [f32], im: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked just above.
        unsafe { return demodulate_avx512(d, re, im) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        unsafe { return demodulate_avx2(d, re, im) };
    }
    demodulate_portable(d, re, im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn demodulate_avx512(d: &Demodulation, re: &mut [f32], im: &mut [f32]) {
    demodulate_portable(d, re, im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn demodulate_avx2(d: &Demodulation, re: &mut [f32], im: &mut [f32]) {
    demodulate_portable(d, re, im);
}

#[inline(always)]
fn demodulate_portable(d: &Demodulation, re: &mut [f32], im: &mut [f32]) {
    let Demodulation {
        columns,
        centre_m: c,
        x_m: x,
        k,
    } = *d;
    let width = re.len();
    let (ys, valid, im) = (
        &columns.y_m[..width],
        &columns.valid[..width],
        &mut im[..width],
    );
    let base = (x - c[0]) * (x - c[0]) + c[2] * c[2];
    for j in 0..width {
        let dy = ys[j] - c[1];
        let (cos, sin) = cos_sin(-k * (base + dy * dy).sqrt());
        let (cos, sin) = (cos as f32 * valid[j], sin as f32 * valid[j]);
        let (a, b) = (re[j], im[j]);
        re[j] = a * cos - b * sin;
        im[j] = a * sin + b * cos;
    }
}
