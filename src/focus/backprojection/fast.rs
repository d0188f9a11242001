//! # Backprojection, the fast path
//!
//! The same sum as [`super::reference`] (parent module doc: weights, scale, phase), reorganised
//! so that it vectorises over pixels:
//!
//! - **Tiles.** A region is cut into tiles of at most [`TILE_ROWS`] × [`TILE_COLS`] pixels
//!   (4 m × 13.3 m at the default grid), each with an f64 centre `X_c`. For every pulse that may
//!   see the tile, the centre's range `R_c = |X_c − P̂|`, its fast-time index and its carrier
//!   phase are formed **in f64** (they reach 10⁴ m, 10⁴ samples and 10⁶ cycles, MODEL.md §2);
//!   each pixel then needs only its **offset** from them, which f32 holds.
//! - **Range, exactly.** With `a = X_c − P̂` and the pixel's offset `δ = X − X_c`,
//!   `R² = R_c² + 2 a·δ + |δ|²`, so `R − R_c = n / (R_c + sqrt(R_c² + n))`, `n = 2 a·δ + |δ|²`.
//!   No expansion is made: the formula is exact, and the square root in the denominator only
//!   needs relative precision. In f32 the error of `n` is at most three roundings of
//!   `2 R_c |δ|`, so that of `R − R_c` is at most `3 · 2⁻²⁴ |δ|` (1.2 µm at the tile's largest
//!   `|δ|`, 6.9 m at the default grid), and the phase `2π (2/λ)(R − R_c)` adds one rounding of
//!   up to 450 cycles: together at most about `6·10⁻⁴` rad (−64 dB). The roundings vary from
//!   pulse to pulse and pixel to pixel, so the image's error is well below that (the test
//!   `fast_path_matches_the_reference_on_every_chip` measures it on every chip of `ideal` and
//!   `paper`; `the_loop_follows_an_f64_evaluation_of_the_same_sum` per pixel-pulse).
//! - **Phase.** `exp(j2π t)` of the pixel's phase in cycles `t` (the centre's fractional
//!   cycles plus the offset's), reduced to a quarter turn and evaluated by Taylor polynomials
//!   (degree 9 for sin, 8 for cos: truncation below 3·10⁻⁸ on `[−π/4, π/4]`).
//! - **Profiles.** Cubic Lagrange on the 8× data (parent module doc, −71.4 dB at the band
//!   edge), taps gathered per pixel.
//! - **Weights.** `W_a(u/2) cos^{3/2} φ` from a [`FAST_WEIGHT_TABLE`]-point table, nearest
//!   entry (error below `|dW/du| / 32767`, under −90 dB for the windows of `numerics::window`),
//!   zero for `|u| > 1` as in the reference. The AVX2 loop instead takes, per pulse and tile,
//!   the quadratic through three table nodes about the tile's `u` where it is within 10⁻⁵ of
//!   the table over the tile ([`weight_quadratic`]), which spares the gather.
//! - **Sums** in f32 per pixel over the pulses (2100 terms: the rounding stays below 10⁻⁵ of
//!   the sum), scaled by `sqrt(K_a)/PRF` in f64 at the end.
//!
//! **Vectorisation.** The per-pixel loop is plain Rust over structure-of-arrays tiles, with no
//! branch and no bounds check, so LLVM vectorises it, gathers included; it runs where the CPU
//! has neither of the two loops written in intrinsics. With AVX2 + FMA the loop is
//! `backprojection::fast_avx2`'s, eight pixels per step, and with AVX-512F
//! `backprojection::fast_avx512`'s, sixteen: each pixel's four taps by one load and a
//! transpose instead of gathers, FMAs, two passes per tile, the weight from a quadratic where
//! [`weight_quadratic`] allows, and `R − R_c` from a series where [`range_series_allowed`].
//! Their sums agree with the portable ones within the loop's error bound (test
//! `every_simd_path_gives_the_portable_sums`). [`SimdPath::best`] gives the measured speeds.
//!
//! **Memory.** Per tile: seven f32 arrays of at most 256 pixels; per region: the parent's
//! upsampled window (bounded by its row blocks), and the weight table (128 kB).

pub(crate) use super::fast_pulses::{TileSums, add_pulses};
use super::{Prepared, Projector, Region};
use num_complex::Complex32;
use rayon::prelude::*;
use std::f64::consts::TAU;
use std::ops::Range;

/// Rows (azimuth) per tile.
pub const TILE_ROWS: usize = 16;
/// Columns (range) per tile.
pub const TILE_COLS: usize = 16;
/// Pixels are padded to a multiple of this (the widest vector, 16 f32).
const LANES: usize = 16;
/// Entries of the fast path's weight table over `u ∈ [−1, 1]`.
pub const FAST_WEIGHT_TABLE: usize = 1 << 15;
/// Entries of the table [`weight_quadratic`] reads its nodes from (`Projector`'s
/// `quadratic_table`). Its entries are exact samples of the weight like the large table's, so
/// the quadratic and its check need no finer nodes than the tile's reach (about 16 entries
/// here), and 16 kB stay in the first cache levels beside the pulses' data, where the large
/// table's 128 kB did not: four reads of it per pulse and tile were 6 % of the loop's time.
pub const QUADRATIC_TABLE: usize = 1 << 12;
/// `1.5 · 2²³`: adding and subtracting it rounds an f32 of magnitude below 2²² to an integer
/// (round to nearest), without a library call.
const ROUNDER: f32 = 12_582_912.0;

/// `0..n` cut into `ceil(n / max)` near-equal ranges.
pub(crate) fn split(n: usize, max: usize) -> Vec<Range<usize>> {
    let parts = n.div_ceil(max).max(1);
    (0..parts)
        .map(|i| i * n / parts..(i + 1) * n / parts)
        .filter(|r| !r.is_empty())
        .collect()
}

/// A tile's pixels as f32 offsets from its centre, padded to a multiple of 16 (the widest vector) with invalid pixels.
#[derive(Debug, Clone, Default)]
pub struct TilePixels {
    /// Along-track offset `x − x_c`, m.
    pub dx: Vec<f32>,
    /// Ground cross-track offset `y − y_c`, m.
    pub dy: Vec<f32>,
    /// Height offset `z − z_c`, m (0 on flat ground).
    pub dz: Vec<f32>,
    /// `|δ|²`, m² (formed in f64).
    pub d2: Vec<f32>,
    /// 1 for a pixel to form, 0 for padding and pixels inside the nadir.
    pub valid: Vec<f32>,
}

/// What the per-pixel loop needs of one pulse, for one tile.
#[derive(Debug, Clone, Copy)]
pub struct PulseConsts {
    /// `X_c − P̂` along track and across, m, and `R_c`, `R_c²`.
    pub ax: f32,
    pub ay: f32,
    /// `z_c − ẑ`, m.
    pub az: f32,
    pub rc: f32,
    pub rc2: f32,
    /// `1 / R_c`.
    pub inv_rc: f32,
    /// `La / λ`.
    pub u_per_sin: f32,
    /// The squinted beam centre's `u` (`Projector::beam_u`; 0 at broadside).
    pub u_centre: f32,
    /// Index of the upsampled sample at or below the centre's delay, and the fraction above.
    pub base: i32,
    pub pos_frac: f32,
    /// `2 U fs / c`, upsampled samples per metre of one-way range.
    pub samples_per_m: f32,
    /// The centre's carrier phase in cycles, less the nearest integer.
    pub cycles_frac: f32,
    /// `2 f0 / c`, cycles per metre of one-way range.
    pub cycles_per_m: f32,
    /// The largest first-tap index that leaves four taps in the pulse's window.
    pub last_tap: i32,
    /// `(FAST_WEIGHT_TABLE − 1) / 2`: table index per unit of `u + 1`.
    pub table_scale: f32,
    /// Whether the AVX2 loop may form `R − R_c` from its series in `x = n / R_c²` to `x³`
    /// instead of the exact quotient: [`range_series_allowed`]. The portable loop ignores it.
    pub range_series: bool,
    /// Where the AVX2 loop may take the weight from a quadratic in `u − u_expand` instead of
    /// the table: `[u_expand, w₀, w₁, w₂]` ([`weight_quadratic`]); `None` keeps the table. The
    /// portable loop ignores it.
    pub weight_quadratic: Option<[f32; 4]>,
}

/// The weight over the `u` a tile covers as one quadratic, `w₀ + w₁ d + w₂ d²`, `d = u −
/// u_expand`, if it is within `10⁻⁵` of the table there; `None` otherwise.
///
/// The tile's pixels lie within `D` of the tile centre's `u_c` ([`PulseConsts`]: `u = (La/λ)
/// X/R − u_centre`, so `|u − u_c| ≤ (La/λ)(x_half + |a_x| h / R_c) / (R_c − h)` for along-track
/// half span `x_half` and largest offset `h`). The quadratic interpolates the table at the nodes
/// `e − H, e, e + H` nearest `u_c` (`H` nodes ≥ `D`); its error there is `W''' (d + D)d(d − D)/6`
/// (`W'''` the weight's third derivative), at most `0.064 |W'''| D³` at `d = ±D/√3` and
/// `0.0625 |W'''| D³` at `d = D/2`: it is measured at the node `e + H/2` and must be below 10⁻⁵
/// (−100 dB of the weight; the loop's own bound is 6·10⁻⁴).
/// It replaces the table's nearest entry, whose own error is `|W'| / (n − 1)`, and the gather
/// that reads it, a quarter of the loop's time on Zen 3.
#[inline(always)]
pub fn weight_quadratic(table: &[f32], u_centre_of_tile: f64, reach_u: f64) -> Option<[f32; 4]> {
    let n = table.len();
    let scale = 0.5 * (n as f64 - 1.0);
    let h = 2 * ((reach_u * scale / 2.0).ceil() as usize).max(1);
    if !(u_centre_of_tile.is_finite() && reach_u.is_finite()) || 2 * h + 1 > n {
        return None;
    }
    let e = (((u_centre_of_tile + 1.0) * scale).round().max(0.0) as usize).clamp(h, n - 1 - h);
    let node_u = |i: usize| i as f64 / scale - 1.0;
    let d = h as f64 / scale;
    let (lo, mid, hi) = (table[e - h] as f64, table[e] as f64, table[e + h] as f64);
    let w1 = (hi - lo) / (2.0 * d);
    let w2 = (hi - 2.0 * mid + lo) / (2.0 * d * d);
    let half = 0.5 * d;
    let error = (mid + w1 * half + w2 * half * half - table[e + h / 2] as f64).abs();
    (error < 1e-5).then(|| [node_u(e) as f32, mid as f32, w1 as f32, w2 as f32])
}

/// Whether the series `R − R_c = (n / 2R_c)(1 − x/4 + x²/8 − 5x³/64)`, `x = n / R_c²`, is exact
/// enough for a tile of largest offset `half_diagonal_m` seen from `R_c = rc_m`: its truncation,
/// `R_c · 7x⁵/256` with `|x| ≤ (2 R_c |δ| + |δ|²) / R_c²`, must stay below 10⁻⁵ rad of carrier phase
/// (`2π · cycles_per_m` per metre), a sixtieth of the loop's f32 bound (module doc).
pub fn range_series_allowed(rc_m: f64, half_diagonal_m: f64, cycles_per_m: f64) -> bool {
    let x = (2.0 * rc_m * half_diagonal_m + half_diagonal_m * half_diagonal_m) / (rc_m * rc_m);
    TAU * cycles_per_m * rc_m * 7.0 / 256.0 * x.powi(5) < 1e-5
}

/// The code path of [`accumulate_on`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdPath {
    Portable,
    Avx2,
    Avx512,
}

impl SimdPath {
    /// The fastest path this CPU runs: the AVX-512F intrinsics (`backprojection::fast_avx512`), else
    /// the AVX2 + FMA ones (`backprojection::fast_avx2`), else portable. On this project's AMD EPYC
    /// with AVX-512 (`cargo run --release --example bp_throughput -- 3`, one thread, load
    /// average 4.6) they gave 6.68·10⁸ and 4.61·10⁸ pixel-pulses per CPU-second, and LLVM's
    /// own AVX-512 build of the portable loop, which `Avx512` ran before, 2.18·10⁸.
    pub fn best() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return SimdPath::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return SimdPath::Avx2;
            }
        }
        SimdPath::Portable
    }

    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            SimdPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// Adds one pulse's contribution to a tile's sums: `acc += w · s(pos) · exp(j2π t)` per pixel,
/// and `count += 1` where the pixel is inside the pulse's main lobe (`|u| ≤ 1`), on `path`
/// (which must be [`SimdPath::available`]; a path that is not falls back to portable).
///
/// `data` is the pulse's upsampled window; `table` the weights (see [`PulseConsts`]). Panics
/// if the slices' lengths disagree or `consts.last_tap + 3` is outside `data`.
#[allow(clippy::too_many_arguments)]
pub fn accumulate_on(
    path: SimdPath,
    px: &TilePixels,
    consts: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    let n = px.dx.len();
    assert!(
        px.dy.len() == n
            && px.dz.len() == n
            && px.d2.len() == n
            && px.valid.len() == n
            && acc_re.len() == n
            && acc_im.len() == n
            && count.len() == n,
        "accumulate: tile arrays of different lengths"
    );
    assert!(
        consts.last_tap >= 0 && (consts.last_tap as usize) + 3 < data.len() && !table.is_empty(),
        "accumulate: last tap {} outside a window of {} samples",
        consts.last_tap,
        data.len()
    );
    #[cfg(target_arch = "x86_64")]
    match path {
        // SAFETY: each arm runs only where the CPU has the features, checked by `available`.
        SimdPath::Avx512 if path.available() => unsafe {
            return accumulate_avx512(px, consts, data, table, acc_re, acc_im, count);
        },
        SimdPath::Avx2 if path.available() => unsafe {
            return accumulate_avx2(px, consts, data, table, acc_re, acc_im, count);
        },
        _ => {}
    }
    let _ = path;
    accumulate_portable(px, consts, data, table, acc_re, acc_im, count);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn accumulate_avx512(
    px: &TilePixels,
    consts: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    if px.dx.len().is_multiple_of(16) {
        // SAFETY: the CPU has AVX-512F (this function's feature); `accumulate_on` checked the
        // lengths and the last tap, and the length is a multiple of 16.
        unsafe { super::fast_avx512::accumulate(px, consts, data, table, acc_re, acc_im, count) };
        return;
    }
    accumulate_portable(px, consts, data, table, acc_re, acc_im, count);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn accumulate_avx2(
    px: &TilePixels,
    consts: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    if px.dx.len().is_multiple_of(8) {
        // SAFETY: the CPU has AVX2 and FMA (this function's features); `accumulate_on` checked
        // the lengths and the last tap, and the length is a multiple of 8.
        unsafe { super::fast_avx2::accumulate(px, consts, data, table, acc_re, acc_im, count) };
        return;
    }
    accumulate_portable(px, consts, data, table, acc_re, acc_im, count);
}

/// The per-pixel loop (module doc). The caller has checked the lengths, so that every index
/// below is in bounds: pixel arrays all of length `n`, taps clamped to `0..=last_tap` with
/// `last_tap + 3 < data.len()`, table index clamped to the table.
#[inline(always)]
fn accumulate_portable(
    px: &TilePixels,
    c: &PulseConsts,
    data: &[Complex32],
    table: &[f32],
    acc_re: &mut [f32],
    acc_im: &mut [f32],
    count: &mut [f32],
) {
    let n = px.dx.len();
    let (dx, dy, dz) = (&px.dx[..n], &px.dy[..n], &px.dz[..n]);
    let (d2, valid) = (&px.d2[..n], &px.valid[..n]);
    let (acc_re, acc_im, count) = (&mut acc_re[..n], &mut acc_im[..n], &mut count[..n]);
    let last_entry = table.len() as i32 - 1;
    let rounder_bits = ROUNDER.to_bits() as i32;
    // The taps as 64-bit words, re in the low half: one gather per tap instead of two.
    let words = data.as_ptr() as *const u64;
    const S3: f32 = -1.0 / 6.0;
    const S5: f32 = 1.0 / 120.0;
    const S7: f32 = -1.0 / 5040.0;
    const S9: f32 = 1.0 / 362_880.0;
    const C2: f32 = -0.5;
    const C4: f32 = 1.0 / 24.0;
    const C6: f32 = -1.0 / 720.0;
    const C8: f32 = 1.0 / 40_320.0;
    for i in 0..n {
        // Range offset from the centre, exactly (module doc).
        let num = 2.0 * (c.ax * dx[i] + c.ay * dy[i] + c.az * dz[i]) + d2[i];
        let dr = num / (c.rc + (c.rc2 + num).sqrt());
        // Beam position and weight; zero outside the main lobe. Integers come from the bits
        // of `x + ROUNDER` (round to nearest), not from `as i32`, whose saturating semantics
        // LLVM does not vectorise; a NaN gives some integer, which the clamps make safe.
        // `1 / (R_c + δr) ≈ (1 − δr / R_c) / R_c`: relative error `(δr / R_c)²`, below 10⁻⁶,
        // and `u` only picks the weight and the lobe's edge.
        let u = c.u_per_sin * (c.ax + dx[i]) * (c.inv_rc * (1.0 - dr * c.inv_rc)) - c.u_centre;
        let inside = u.abs() <= 1.0;
        // 32-bit indices, widened only at the load, so that the gathers take 32-bit lanes.
        let entry = (((u + 1.0) * c.table_scale + ROUNDER).to_bits() as i32 - rounder_bits)
            .clamp(0, last_entry) as u32;
        // SAFETY: `entry` is clamped to the table.
        let w_table = unsafe { *table.get_unchecked(entry as usize) };
        let mask = if inside { valid[i] } else { 0.0 };
        let w = w_table * mask;
        // Fast-time position: the sample below and the fraction above it.
        let pos = c.pos_frac + dr * c.samples_per_m;
        let shifted = pos - 0.5 + ROUNDER;
        let a = pos - (shifted - ROUNDER);
        let below = shifted.to_bits() as i32 - rounder_bits;
        let first = (c.base + below - 1).clamp(0, c.last_tap) as u32;
        // SAFETY: `first + 3 ≤ last_tap + 3 < data.len()`; `Complex32` is `repr(C)` `{re, im}`,
        // 8 bytes, read unaligned.
        let taps = unsafe {
            [
                words.add(first as usize).read_unaligned(),
                words.add(first as usize + 1).read_unaligned(),
                words.add(first as usize + 2).read_unaligned(),
                words.add(first as usize + 3).read_unaligned(),
            ]
        };
        // `re` is the word's first four bytes: its low half on a little-endian CPU.
        let little = cfg!(target_endian = "little");
        let re = |w: u64| f32::from_bits(if little { w as u32 } else { (w >> 32) as u32 });
        let im = |w: u64| f32::from_bits(if little { (w >> 32) as u32 } else { w as u32 });
        let (am1, am2, ap1) = (a - 1.0, a - 2.0, a + 1.0);
        let l0 = -a * am1 * am2 * (1.0 / 6.0);
        let l1 = ap1 * am1 * am2 * 0.5;
        let l2 = -ap1 * a * am2 * 0.5;
        let l3 = ap1 * a * am1 * (1.0 / 6.0);
        let s_re = l0 * re(taps[0]) + l1 * re(taps[1]) + l2 * re(taps[2]) + l3 * re(taps[3]);
        let s_im = l0 * im(taps[0]) + l1 * im(taps[1]) + l2 * im(taps[2]) + l3 * im(taps[3]);
        // Carrier exp(j2π t): quarter turns q, the rest y in [−π/4, π/4].
        let t = c.cycles_frac + dr * c.cycles_per_m;
        let q_shifted = 4.0 * t + ROUNDER;
        let y = (t - 0.25 * (q_shifted - ROUNDER)) * std::f32::consts::TAU;
        let y2 = y * y;
        let sin_y = y * (1.0 + y2 * (S3 + y2 * (S5 + y2 * (S7 + y2 * S9))));
        let cos_y = 1.0 + y2 * (C2 + y2 * (C4 + y2 * (C6 + y2 * C8)));
        // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
        let quadrant = q_shifted.to_bits() as i32;
        let odd = quadrant & 1 != 0;
        let (cos0, sin0) = if odd { (sin_y, cos_y) } else { (cos_y, sin_y) };
        let cos_t = if (quadrant ^ (quadrant >> 1)) & 1 != 0 {
            -cos0
        } else {
            cos0
        };
        let sin_t = if quadrant & 2 != 0 { -sin0 } else { sin0 };
        acc_re[i] += w * (s_re * cos_t - s_im * sin_t);
        acc_im[i] += w * (s_re * sin_t + s_im * cos_t);
        count[i] += mask;
    }
}

/// One tile: its rows and columns (region-relative, or a subimage's for FFBP) and its pixels.
pub(crate) struct Tile {
    pub(crate) rows: Range<usize>,
    pub(crate) cols: Range<usize>,
    /// `[x_c, y_c, z_c]`, m.
    pub(super) centre_m: [f64; 3],
    /// Along-track extent of its rows, m.
    pub(super) x_span_m: (f64, f64),
    /// The largest `|δ|`, m.
    pub(super) half_diagonal_m: f64,
    pub(super) pixels: TilePixels,
}

impl Tile {
    /// `None` when every pixel is inside the nadir.
    fn new(
        projector: &Projector,
        prepared: &Prepared,
        region: &Region,
        rows: Range<usize>,
        cols: Range<usize>,
    ) -> Option<Tile> {
        let xs: Vec<f64> = rows
            .clone()
            .map(|k| projector.x_m(region.rows.start + k))
            .collect();
        let first_row = rows.start;
        Tile::at(&xs, rows, cols, |a, j| prepared.point(first_row + a, j))
    }

    /// The tile of rows at along-track positions `xs` (one per row of `rows`) and columns
    /// `cols`, pixel `(a, j)` (`a` counted from the tile's first row, `j` in `cols`) at
    /// `point(a, j) = [y, z]` (`None` inside the nadir); `None` when every pixel is.
    pub(crate) fn at(
        xs: &[f64],
        rows: Range<usize>,
        cols: Range<usize>,
        point: impl Fn(usize, usize) -> Option<[f64; 2]>,
    ) -> Option<Tile> {
        // Each pixel's [y, z], on flat ground or on the DEM (`super::terrain`).
        let points: Vec<Vec<Option<[f64; 2]>>> = (0..xs.len())
            .map(|a| cols.clone().map(|j| point(a, j)).collect())
            .collect();
        let span = |axis: usize| {
            points
                .iter()
                .flatten()
                .flatten()
                .fold(None, |acc: Option<(f64, f64)>, p| {
                    let v = p[axis];
                    Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                })
        };
        let (y_lo, y_hi) = span(0)?;
        let (z_lo, z_hi) = span(1)?;
        let x_span_m = (xs[0], xs[xs.len() - 1]);
        let centre_m = [
            0.5 * (x_span_m.0 + x_span_m.1),
            0.5 * (y_lo + y_hi),
            0.5 * (z_lo + z_hi),
        ];
        let width = cols.len();
        let n = (xs.len() * width).div_ceil(LANES) * LANES;
        let mut pixels = TilePixels {
            dx: vec![0.0; n],
            dy: vec![0.0; n],
            dz: vec![0.0; n],
            d2: vec![0.0; n],
            valid: vec![0.0; n],
        };
        let mut half_diagonal_m = 0.0f64;
        for (a, &x) in xs.iter().enumerate() {
            for (b, p) in points[a].iter().enumerate() {
                let Some([y, z]) = p else { continue };
                let i = a * width + b;
                let (dx, dy, dz) = (x - centre_m[0], y - centre_m[1], z - centre_m[2]);
                // On flat ground dz = 0 and these are the bits of the plane's offsets.
                let d2 = dx * dx + dy * dy + dz * dz;
                pixels.dx[i] = dx as f32;
                pixels.dy[i] = dy as f32;
                pixels.dz[i] = dz as f32;
                pixels.d2[i] = d2 as f32;
                pixels.valid[i] = 1.0;
                half_diagonal_m = half_diagonal_m.max(d2.sqrt());
            }
        }
        Some(Tile {
            rows,
            cols,
            centre_m,
            x_span_m,
            half_diagonal_m,
            pixels,
        })
    }
}

/// The [`FAST_WEIGHT_TABLE`]-point weight table of the per-pixel loop.
pub(crate) fn weight_table_f32(projector: &Projector) -> Vec<f32> {
    projector
        .weight_table(FAST_WEIGHT_TABLE)
        .into_iter()
        .map(|w| w as f32)
        .collect()
}

/// Sums `region` into `out` (`[rows][cols]` row-major, already zero) tile by tile, in
/// parallel, and returns the number of pixel-pulse pairs summed.
pub(crate) fn sum(
    projector: &Projector,
    prepared: &Prepared,
    region: &Region,
    out: &mut [Complex32],
) -> u64 {
    sum_on(SimdPath::best(), projector, prepared, region, out)
}

/// [`sum`] on a given code path.
///
/// **Loop order.** A pulse's upsampled window comes from the last-level cache when every tile
/// runs through all of the region's pulses before the next tile starts (2,083 pulses × the
/// window is 10 MB on the default chip). The tiles are therefore grouped into units that share
/// their columns, and so the part of each window they read: one [`TILE_COLS`]-column group,
/// up to [`TILES_PER_UNIT`] tiles along track. A unit runs over the pulses in blocks of
/// [`PULSE_BLOCK`], every tile of the unit taking the whole block before the next block, so
/// that the block's windows stay in L2 while the unit's tiles read them. Each pixel still sums
/// its pulses in increasing order, so the sums are those of the tile-by-tile order bit for bit.
pub(crate) fn sum_on(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    region: &Region,
    out: &mut [Complex32],
) -> u64 {
    let table = weight_table_f32(projector);
    let row_tiles = split(region.rows.len(), TILE_ROWS);
    let mut units: Vec<Vec<Tile>> = Vec::new();
    for cols in split(region.cols.len(), TILE_COLS) {
        for run in split(row_tiles.len(), TILES_PER_UNIT) {
            let tiles: Vec<Tile> = row_tiles[run]
                .iter()
                .filter_map(|rows| {
                    Tile::new(projector, prepared, region, rows.clone(), cols.clone())
                })
                .collect();
            if !tiles.is_empty() {
                units.push(tiles);
            }
        }
    }
    let sums: Vec<Vec<TileSums>> = units
        .par_iter()
        .map(|tiles| unit_sums(path, projector, prepared, tiles, &table))
        .collect();
    let width = region.cols.len();
    let mut pairs = 0.0f64;
    for (tile, s) in units.iter().flatten().zip(sums.iter().flatten()) {
        pairs += s.count.iter().map(|&c| c as f64).sum::<f64>();
        let tile_width = tile.cols.len();
        for (a, k) in tile.rows.clone().enumerate() {
            for (b, j) in tile.cols.clone().enumerate() {
                let i = a * tile_width + b;
                let g = prepared.col_scale[j];
                out[k * width + j] =
                    Complex32::new((s.re[i] as f64 * g) as f32, (s.im[i] as f64 * g) as f32);
            }
        }
    }
    pairs as u64
}

/// Tiles along track per unit of [`sum_on`]: enough to reuse each pulse block many times,
/// few enough that a region still splits into several units per thread.
const TILES_PER_UNIT: usize = 8;
/// Pulses per block of [`sum_on`]: a block's windows over one column group (about 1.3 kB per
/// pulse at the default grid) stay well inside a 512 kB L2.
const PULSE_BLOCK: usize = 64;

/// One unit's sums over every pulse that may see its tiles, pulse block by pulse block.
fn unit_sums(
    path: SimdPath,
    projector: &Projector,
    prepared: &Prepared,
    tiles: &[Tile],
    table: &[f32],
) -> Vec<TileSums> {
    let mut sums: Vec<TileSums> = tiles.iter().map(TileSums::new).collect();
    let mut start = prepared.p0;
    while start < prepared.p1 {
        let end = (start + PULSE_BLOCK).min(prepared.p1);
        for (tile, s) in tiles.iter().zip(&mut sums) {
            add_pulses(path, projector, prepared, tile, 0.0, table, start..end, s);
        }
        start = end;
    }
    sums
}
