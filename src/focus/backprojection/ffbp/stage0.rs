//! # FFBP's first stage on the fast exact kernel
//!
//! A stage-0 subimage is the exact backprojection of a few pulses onto coarse rows `x_0 + i
//! Δx_0`, demodulated by `exp(−jk R_s(X))` (parent module doc). This forms it with the fast
//! exact path's per-pixel loop ([`crate::focus::backprojection::fast`]: f64 tile centres,
//! exact f32 range offsets, cubic reads of the 8× data, polynomial `exp(j2πt)`, vectorised
//! over pixels), then demodulates each pixel in f64 ([`crate::numerics::phasor::cos_sin`]:
//! `k R_s` reaches 4·10⁵ rad, reduced to 10⁻¹¹ rad).
//!
//! **Tiles.** The subimages' rows lie on multiples of `Δx_0` (`footprint` in the parent), so
//! a tile's pixel offsets from its centre do not depend on which rows it covers: one tile is
//! built per group of [`fast::TILE_COLS`] columns and `rows_per_tile` rows and moved along
//! track from row block to row block. `rows_per_tile` keeps the tile's along-track extent
//! within the exact path's, `(TILE_ROWS − 1)` output rows, so that the f32 error bound of the
//! exact path's module doc (rounding at most `3·2⁻²⁴ |δ|`) holds with the same `|δ|`; at the
//! default grid `Δx_0 ≈ 9.6 m`, so a tile is one row of 16 columns (|δ| ≤ 6.3 m). Rows past
//! the subimage's last, in its last block, are formed and dropped.
//!
//! The reference is [`super::reference::stage0_row`] (f64, libm, one pixel-pulse at a time).

use super::Subimage;
use crate::focus::backprojection::fast::{self, SimdPath, Tile, TileSums};
use crate::focus::backprojection::{Prepared, Projector};
use crate::numerics::phasor::cos_sin;

/// The tiles of a stage whose rows are `dx_m` apart: `(rows per tile, one tile per column
/// group, built at rows 0, dx, …)`.
pub(crate) fn templates(
    projector: &Projector,
    prepared: &Prepared,
    dx_m: f64,
) -> (usize, Vec<Tile>) {
    let extent_m = (fast::TILE_ROWS - 1) as f64 * projector.grid.azimuth_spacing_m;
    let rows = ((extent_m / dx_m).floor() as usize + 1).clamp(1, fast::TILE_ROWS);
    let xs: Vec<f64> = (0..rows).map(|a| a as f64 * dx_m).collect();
    let tiles = fast::split(prepared.ground.len(), fast::TILE_COLS)
        .into_iter()
        .filter_map(|cols| {
            Tile::at(&xs, 0..rows, cols, |_, j| {
                prepared.ground[j].map(|y| [y, 0.0])
            })
        })
        .collect();
    (rows, tiles)
}

/// Fills `sub` (its rows `x0_m + i dx_m`, zero data) with the demodulated backprojection of
/// pulses `p0..p1` about its centre; returns the pixel-pulse pairs summed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn form(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    pulses: (usize, usize),
    rows_per_tile: usize,
    tiles: &[Tile],
    table: &[f32],
    sub: &mut Subimage,
) -> u64 {
    let width = prepared.ground.len();
    let k = projector.carrier_rad_per_m;
    let c = sub.centre_m;
    let mut pairs = 0.0f64;
    for block in (0..sub.n_rows).step_by(rows_per_tile) {
        let shift_m = sub.x0_m + block as f64 * sub.dx_m;
        for tile in tiles {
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
            for a in 0..rows_per_tile.min(sub.n_rows - block) {
                pairs += sums.count[a * tile_width..(a + 1) * tile_width]
                    .iter()
                    .map(|&n| n as f64)
                    .sum::<f64>();
                let i = block + a;
                let x = sub.x0_m + i as f64 * sub.dx_m;
                let base = (x - c[0]) * (x - c[0]) + c[2] * c[2];
                for (b, j) in tile.cols.clone().enumerate() {
                    let Some(y) = prepared.ground[j] else {
                        continue;
                    };
                    let rs = (base + (y - c[1]) * (y - c[1])).sqrt();
                    let (cos, sin) = cos_sin(-k * rs);
                    let (cos, sin) = (cos as f32, sin as f32);
                    let (re, im) = (sums.re[a * tile_width + b], sums.im[a * tile_width + b]);
                    sub.re[i * width + j] = re * cos - im * sin;
                    sub.im[i * width + j] = re * sin + im * cos;
                }
            }
        }
    }
    pairs as u64
}
