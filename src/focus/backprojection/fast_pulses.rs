//! # The fast exact path's pulse loop over one tile
//!
//! [`add_pulses`]: for each pulse that may see a tile, the per-pulse constants of the
//! per-pixel loop ([`super::fast::PulseConsts`]: the f64 tile-centre range and its phase,
//! the range series and weight checks of `super::fast`'s module doc), then that loop
//! ([`super::fast::accumulate_on`]) into the tile's [`TileSums`]. The exact path
//! (`fast::sum_on`) and FFBP's first stage (`ffbp/stage0.rs`) both run it.

use super::fast::{
    PulseConsts, SimdPath, Tile, accumulate_on, range_series_allowed, weight_quadratic,
};
use super::{Prepared, Projector};
use std::f64::consts::TAU;
use std::ops::Range;

/// A tile's running sums, one entry per (padded) pixel: `Σ w s e^{j2πt}` and the pulses whose
/// main lobe saw the pixel.
pub(crate) struct TileSums {
    pub(crate) re: Vec<f32>,
    pub(crate) im: Vec<f32>,
    pub(crate) count: Vec<f32>,
}

impl TileSums {
    /// Zero sums for `tile`.
    pub(crate) fn new(tile: &Tile) -> Self {
        let n = tile.pixels.dx.len();
        Self {
            re: vec![0.0; n],
            im: vec![0.0; n],
            count: vec![0.0; n],
        }
    }
}

/// Adds the pulses `pulses` (a subrange of `prepared.p0..prepared.p1`) to a tile's sums, those
/// that may see it: the carrier is `exp(+j4π f0 R / c)` of each pixel's own range (the tile
/// centre's integer cycles dropped, which changes no phase). The tile is taken `shift_x_m`
/// further along track than it was built (its pixels' offsets from its centre are unchanged),
/// so that FFBP's first stage builds one tile per column group and moves it from row to row.
///
/// The per-pulse constants are compiled for AVX2 where the per-pixel loop runs on AVX2 or
/// AVX-512F: baseline x86-64 has no `roundsd`, so `floor`, `round` and `ceil` were calls into
/// libm, some 2 % of FFBP's time on the whole `paper` grid (perf). The same operations, so the
/// same bits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_pulses(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    tile: &Tile,
    shift_x_m: f64,
    table: &[f32],
    pulses: Range<usize>,
    sums: &mut TileSums,
) {
    #[cfg(target_arch = "x86_64")]
    if path != SimdPath::Portable && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe {
            return add_pulses_avx2(
                path, projector, prepared, tile, shift_x_m, table, pulses, sums,
            );
        }
    }
    add_pulses_portable(
        path, projector, prepared, tile, shift_x_m, table, pulses, sums,
    );
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn add_pulses_avx2(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    tile: &Tile,
    shift_x_m: f64,
    table: &[f32],
    pulses: Range<usize>,
    sums: &mut TileSums,
) {
    add_pulses_portable(
        path, projector, prepared, tile, shift_x_m, table, pulses, sums,
    );
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_pulses_portable(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    tile: &Tile,
    shift_x_m: f64,
    table: &[f32],
    pulses: Range<usize>,
    sums: &mut TileSums,
) {
    let window_len = prepared.window_len;
    let cycles_per_m = projector.carrier_rad_per_m / TAU;
    let [xc, yc, zc] = tile.centre_m;
    let xc = xc + shift_x_m;
    let x_span_m = (tile.x_span_m.0 + shift_x_m, tile.x_span_m.1 + shift_x_m);
    for p in pulses {
        let apc = &projector.track_m[p];
        // The smallest |dx| over the tile's rows: skip pulses that see none of them.
        let (lo, hi) = (x_span_m.0 - apc[0], x_span_m.1 - apc[0]);
        if !projector.leads_meet(lo, hi) {
            continue;
        }
        let (ax, ay, az) = (xc - apc[0], yc - apc[1], zc - apc[2]);
        let rc2 = ax * ax + ay * ay + az * az;
        let rc = rc2.sqrt();
        // Every pixel has |u| ≥ (La/λ) min|dx| / (R_c + max|δ|) at broadside: skip if that
        // exceeds 1 (with squint, the same bound about the beam centre).
        if !projector.lobe_may_reach(lo, hi, rc, tile.half_diagonal_m) {
            continue;
        }
        let pos = projector.sample_at(prepared, rc);
        let base = pos.floor();
        let cycles = rc * cycles_per_m;
        let consts = PulseConsts {
            ax: ax as f32,
            ay: ay as f32,
            az: az as f32,
            rc: rc as f32,
            rc2: rc2 as f32,
            inv_rc: (1.0 / rc) as f32,
            u_per_sin: projector.u_per_sin as f32,
            u_centre: projector.u_centre as f32,
            base: base as i32,
            pos_frac: (pos - base) as f32,
            samples_per_m: projector.samples_per_m() as f32,
            cycles_frac: (cycles - cycles.round()) as f32,
            cycles_per_m: cycles_per_m as f32,
            last_tap: window_len as i32 - 4,
            table_scale: 0.5 * (table.len() - 1) as f32,
            range_series: range_series_allowed(rc, tile.half_diagonal_m, cycles_per_m),
            weight_quadratic: weight_quadratic(
                &projector.quadratic_table,
                projector.u_per_sin * ax / rc - projector.u_centre,
                projector.u_per_sin
                    * (0.5 * (x_span_m.1 - x_span_m.0) + ax.abs() * tile.half_diagonal_m / rc)
                    / (rc - tile.half_diagonal_m).max(f64::MIN_POSITIVE),
            ),
        };
        let q = p - prepared.p0;
        let data = &prepared.pulses[q * window_len..(q + 1) * window_len];
        accumulate_on(
            path,
            &tile.pixels,
            &consts,
            data,
            table,
            &mut sums.re,
            &mut sums.im,
            &mut sums.count,
        );
    }
}
