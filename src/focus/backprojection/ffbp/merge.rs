//! # FFBP merges, the vectorised kernel
//!
//! One child subimage read at one azimuth `x` and added, rotated, into a parent row (parent
//! module doc): `Ĩ_P(x, y_j) += exp(jk(R_c − R_P)) Σ_n w_n Ĩ_c(x_{i+n}, y_j)`, the same sum as
//! [`super::reference::add_child`], reorganised so that it vectorises over the row's columns:
//! - **Taps from a table.** The Kaiser-windowed sinc's weights depend only on the fractional
//!   part `a` of the read position. [`Interpolator`] tabulates them at `a = s / STEPS`
//!   ([`STEPS`] = 1024) and interpolates linearly between entries: the error is at most
//!   `(1/STEPS)² / 8 · max|w''|`, with `|w''| ≤ π²` for a sinc, below 1.2·10⁻⁶ (−118 dB)
//!   of a unit weight. Each entry is normalised to unit DC gain, so their linear blend is too.
//! - **Sums over taps** in f32 over the child's contiguous rows (one row per tap, shared by the
//!   whole parent row), columns innermost, four rows per pass so that the row being summed is
//!   loaded and stored once per four taps.
//! - **Phase** `k (R_c − R_P)`. The ranges reach 10⁴ m and their difference, metres to some
//!   10² m, must hold to about 10⁻⁵ m, which took two f64 square roots per column and an f64
//!   phasor of a phase of 10⁴–10⁶ rad. Instead [`ParentRow`] holds, per column, `R_P` (in
//!   turns, `R_P k/2π`) and `1/R_P²`, shared by every child read into the row, and each child
//!   adds `n = R_c² − R_P² = a + b y_j`, whose `a` and `b` are formed once per read from the two
//!   centres and `x`, factored so that no large squares cancel (`y_j` the column's ground
//!   range, `z = 0`). With `e = n / R_P²`, `R_c − R_P = R_P (√(1 + e) − 1) = R_P Σ b_m e^m`
//!   ([`SERIES`], `b_1 … b_5`): the truncation is at most `R_P |b_6| |e|⁶ / (1 − |e|)`, bounded
//!   per read from the row's largest `|n|` and smallest `R_P` (`Phase::choose`); the read
//!   takes the series only if that bound is within 10⁻⁸ turns, else the two square roots and
//!   [`crate::numerics::phasor::cos_sin`] as before (and always at the output, where the phase
//!   is `k R_c` itself). The phase in turns is reduced to `[−1/2, 1/2]` in f64 (exactly),
//!   rounded to f32 (3·10⁻⁸ turns, 2·10⁻⁷ rad) and its phasor formed by f32 polynomials
//!   (quarter turns, degrees 9 and 8), eight columns per instruction instead of four: worst
//!   1.8·10⁻⁷ against f64 `sin_cos` (test below).
//!
//! The loops are plain Rust over structure-of-arrays rows with no branch, so LLVM vectorises
//! them; on x86-64 they are compiled for AVX-512F or AVX2+FMA where the CPU has it and run
//! portable elsewhere (as `numerics::phasor`). Rust contracts no multiply-add, so the paths
//! give the same bits. A read covers a range of the row's columns, so that the caller can
//! keep the child rows it reads in cache over several parent rows (`super`, "Cost").

use super::{FfbpSettings, Subimage, reference::sinc_weights};
use crate::numerics::phasor::cos_sin;

/// Fractional positions tabulated per unit of the read position.
pub const STEPS: usize = 1024;

/// The azimuth interpolator's weights, tabulated (module doc).
#[derive(Debug, Clone)]
pub(crate) struct Interpolator {
    taps: usize,
    /// `(STEPS + 1) × taps`: the weights at `a = s / STEPS`, first tap at `−taps/2 + 1`.
    table: Vec<f32>,
}

impl Interpolator {
    pub(crate) fn new(settings: &FfbpSettings) -> Self {
        let taps = settings.taps;
        let mut table = vec![0.0f32; (STEPS + 1) * taps];
        let mut w = vec![0.0f64; taps];
        for s in 0..=STEPS {
            // t = (taps/2 − 1) + a puts the first tap at index 0.
            let a = s as f64 / STEPS as f64;
            let first = sinc_weights((taps / 2 - 1) as f64 + a.min(1.0 - 1e-12), settings, &mut w);
            debug_assert_eq!(first, 0);
            // At a = 1 the read sits on tap taps/2: the same as a = 0 one tap later.
            if s == STEPS {
                w.iter_mut().for_each(|v| *v = 0.0);
                w[taps / 2] = 1.0;
            }
            for (d, v) in table[s * taps..(s + 1) * taps].iter_mut().zip(&w) {
                *d = *v as f32;
            }
        }
        Self { taps, table }
    }

    /// The first tap's index and the `taps` weights of a read at fractional index `t`.
    fn weights(&self, t: f64, out: &mut [f32]) -> isize {
        let i0 = t.floor();
        let pos = (t - i0) * STEPS as f64;
        let s = (pos as usize).min(STEPS - 1);
        let b = (pos - s as f64) as f32;
        let (lo, hi) = (
            &self.table[s * self.taps..(s + 1) * self.taps],
            &self.table[(s + 1) * self.taps..(s + 2) * self.taps],
        );
        for ((o, &l), &h) in out.iter_mut().zip(lo).zip(hi) {
            *o = l + b * (h - l);
        }
        i0 as isize - (self.taps / 2) as isize + 1
    }
}

/// A subimage's columns: ground `y` (0 inside the nadir) and 1 where the pixel exists.
pub(crate) struct Columns {
    pub(crate) y_m: Vec<f64>,
    pub(crate) valid: Vec<f32>,
    /// The smallest and largest `y` of the existing pixels.
    y_span_m: (f64, f64),
}

impl Columns {
    pub(crate) fn new(ground: &[Option<f64>]) -> Self {
        let ys = ground.iter().flatten();
        Self {
            y_m: ground.iter().map(|y| y.unwrap_or(0.0)).collect(),
            valid: ground
                .iter()
                .map(|y| if y.is_some() { 1.0 } else { 0.0 })
                .collect(),
            y_span_m: (
                ys.clone().copied().fold(f64::INFINITY, f64::min),
                ys.copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        }
    }
}

/// One parent row: its centre `P`, azimuth `x` and, per column, `R_P` in cycles (`R_P k/2π`)
/// and `1 / R_P²` (module doc, "Phase"), shared by every child read into the row.
pub(crate) struct ParentRow {
    centre_m: [f64; 3],
    x_m: f64,
    r_cycles: Vec<f64>,
    inv_r2_per_m2: Vec<f64>,
    /// The smallest `R_P` over the row, m.
    r_min_m: f64,
}

impl ParentRow {
    pub(crate) fn new(width: usize) -> Self {
        Self {
            centre_m: [0.0; 3],
            x_m: 0.0,
            r_cycles: vec![0.0; width],
            inv_r2_per_m2: vec![0.0; width],
            r_min_m: 0.0,
        }
    }

    /// Sets the row's columns `cols` to parent centre `p` at azimuth `x`.
    pub(crate) fn set(
        &mut self,
        columns: &Columns,
        p: [f64; 3],
        x: f64,
        k: f64,
        cols: std::ops::Range<usize>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            unsafe { return self.set_avx512(columns, p, x, k, cols) };
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            unsafe { return self.set_avx2(columns, p, x, k, cols) };
        }
        self.set_portable(columns, p, x, k, cols);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn set_avx512(
        &mut self,
        columns: &Columns,
        p: [f64; 3],
        x: f64,
        k: f64,
        cols: std::ops::Range<usize>,
    ) {
        self.set_portable(columns, p, x, k, cols);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn set_avx2(
        &mut self,
        columns: &Columns,
        p: [f64; 3],
        x: f64,
        k: f64,
        cols: std::ops::Range<usize>,
    ) {
        self.set_portable(columns, p, x, k, cols);
    }

    #[inline(always)]
    fn set_portable(
        &mut self,
        columns: &Columns,
        p: [f64; 3],
        x: f64,
        k: f64,
        cols: std::ops::Range<usize>,
    ) {
        let cycles_per_m = k / std::f64::consts::TAU;
        let base = (x - p[0]) * (x - p[0]) + p[2] * p[2];
        let (rc, inv, ys) = (
            &mut self.r_cycles[cols.clone()],
            &mut self.inv_r2_per_m2[cols.clone()],
            &columns.y_m[cols.clone()],
        );
        let width = rc.len();
        let (inv, ys) = (&mut inv[..width], &ys[..width]);
        for j in 0..width {
            let dy = ys[j] - p[1];
            let r2 = base + dy * dy;
            rc[j] = r2.sqrt() * cycles_per_m;
            inv[j] = 1.0 / r2;
        }
        // The nearest existing column's range, from the span of their `y`.
        let (y_lo, y_hi) = columns.y_span_m;
        let dy_min = (y_lo - p[1]).max(p[1] - y_hi).max(0.0);
        (self.centre_m, self.x_m) = (p, x);
        self.r_min_m = (base + dy_min * dy_min).sqrt();
    }
}

/// The series `(R_c − R_P)/R_P = √(1 + e) − 1 = Σ_{m ≥ 1} b_m e^m`, `e = (R_c² − R_P²)/R_P²`,
/// through `e⁵`, innermost first (module doc, "Phase").
const SERIES: [f64; 5] = [7.0 / 256.0, -5.0 / 128.0, 1.0 / 16.0, -1.0 / 8.0, 1.0 / 2.0];
/// `|b_6|`, the first neglected coefficient.
const SERIES_NEXT: f64 = 21.0 / 1024.0;
/// The largest truncation error of the series allowed, cycles: 6·10⁻⁸ rad.
const SERIES_TOLERANCE_CYCLES: f64 = 1e-8;

/// How a child's rotation is formed at one read.
#[derive(Clone, Copy)]
enum Phase {
    /// `R_c − R_P` by the series from `n = R_c² − R_P² = a + b y` (module doc, "Phase").
    Series { a_m2: f64, b_m: f64 },
    /// `R_c` by its square root, the phase `k (R_c − R_P)` or `k R_c` reduced in f64.
    Exact,
}

impl Phase {
    /// The series' coefficients for child centre `c` under `parent`, if its truncation error
    /// over the row stays within [`SERIES_TOLERANCE_CYCLES`]: with `|e| ≤ ε = n_max / R_min²`,
    /// the error of `R_c − R_P` is at most `(n_max / R_min) |b_6| ε⁵ / (1 − ε)`.
    fn choose(c: [f64; 3], parent: &ParentRow, columns: &Columns, k: f64) -> Self {
        let (p, x) = (parent.centre_m, parent.x_m);
        // n = (x − c_x)² − (x − p_x)² + (y − c_y)² − (y − p_y)² + c_z² − p_z², factored so that
        // no large squares cancel.
        let a_m2 = (p[0] - c[0]) * (2.0 * x - c[0] - p[0]) - (p[1] - c[1]) * (c[1] + p[1])
            + (c[2] - p[2]) * (c[2] + p[2]);
        let b_m = 2.0 * (p[1] - c[1]);
        let (y_lo, y_hi) = columns.y_span_m;
        let n_max = (a_m2 + b_m * y_lo).abs().max((a_m2 + b_m * y_hi).abs());
        let r_min = parent.r_min_m;
        let eps = n_max / (r_min * r_min);
        let bound_cycles =
            (n_max / r_min) * SERIES_NEXT * eps.powi(5) / (1.0 - eps) * k / std::f64::consts::TAU;
        if eps < 0.5 && bound_cycles <= SERIES_TOLERANCE_CYCLES {
            Phase::Series { a_m2, b_m }
        } else {
            Phase::Exact
        }
    }
}

/// Per-thread buffers of [`add_child`].
pub(crate) struct Scratch {
    w: Vec<f32>,
    /// The taps that fall on the child: weight and child row (kept here, not allocated per
    /// read: a `Vec` per read had the two workers meet in the allocator's lock, perf).
    rows: Vec<(f32, usize)>,
    re: Vec<f32>,
    im: Vec<f32>,
    cos: Vec<f32>,
    sin: Vec<f32>,
    zeros: Vec<f64>,
}

impl Scratch {
    pub(crate) fn new(taps: usize, width: usize) -> Self {
        Self {
            w: vec![0.0; taps],
            rows: Vec::with_capacity(taps),
            re: vec![0.0; width],
            im: vec![0.0; width],
            cos: vec![0.0; width],
            sin: vec![0.0; width],
            zeros: vec![0.0; width],
        }
    }
}

/// Adds `child` read at azimuth `x` into columns `cols` of the row `(out_re, out_im)`, rotated
/// by `exp(jk(R_c − R_P))` per column, with `R_P` from `parent` (its row at `x`, set over
/// `cols`), or by `exp(jk R_c)` at the output (`parent = None`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_child(
    child: &Subimage,
    x: f64,
    columns: &Columns,
    cols: std::ops::Range<usize>,
    k: f64,
    parent: Option<&ParentRow>,
    interpolator: &Interpolator,
    scratch: &mut Scratch,
    out_re: &mut [f32],
    out_im: &mut [f32],
) {
    let taps = interpolator.taps;
    let t = (x - child.x0_m) / child.dx_m;
    let half = (taps / 2) as f64;
    if t < -half || t > child.n_rows as f64 - 1.0 + half {
        return;
    }
    let first = interpolator.weights(t, &mut scratch.w);
    let width = columns.y_m.len();
    assert!(
        parent.is_none_or(|p| p.r_cycles.len() == width && p.x_m == x)
            && out_re.len() == width
            && out_im.len() == width
            && child.re.len() == child.n_rows * width
            && child.im.len() == child.n_rows * width
            && cols.end <= width
            && scratch.re.len() >= cols.len(),
        "ffbp merge: rows of different widths"
    );
    let phase = match parent {
        Some(p) => Phase::choose(child.centre_m, p, columns, k),
        None => Phase::Exact,
    };
    let read = Read {
        child,
        first,
        x,
        columns,
        cols,
        k,
        parent,
        phase,
    };
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked just above.
        unsafe { return add_child_avx512(&read, scratch, out_re, out_im) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        unsafe { return add_child_avx2(&read, scratch, out_re, out_im) };
    }
    add_child_portable(&read, scratch, out_re, out_im);
}

/// One read of a child at azimuth `x`, its taps from `first` (the weights in the scratch).
struct Read<'a> {
    child: &'a Subimage,
    first: isize,
    x: f64,
    columns: &'a Columns,
    /// The row's columns read and added.
    cols: std::ops::Range<usize>,
    k: f64,
    parent: Option<&'a ParentRow>,
    phase: Phase,
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn add_child_avx512(
    read: &Read,
    scratch: &mut Scratch,
    out_re: &mut [f32],
    out_im: &mut [f32],
) {
    add_child_portable(read, scratch, out_re, out_im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn add_child_avx2(
    read: &Read,
    scratch: &mut Scratch,
    out_re: &mut [f32],
    out_im: &mut [f32],
) {
    add_child_portable(read, scratch, out_re, out_im);
}

/// `(cos 2πt, sin 2πt)` in f32 for `|t| ≤ 1/2`: quarter turns, then Taylor polynomials on
/// `[−π/4, π/4]` (degree 9 and 8: truncation below 3·10⁻⁸), signs and swaps by bit masks.
#[inline(always)]
fn cos_sin_turns_f32(t: f32) -> (f32, f32) {
    const ROUNDER: f32 = 12_582_912.0; // 1.5 · 2²³
    let shifted = 4.0 * t + ROUNDER;
    let y = (t - 0.25 * (shifted - ROUNDER)) * std::f32::consts::TAU;
    let y2 = y * y;
    let s =
        y * (1.0 + y2 * (-1.0 / 6.0 + y2 * (1.0 / 120.0 + y2 * (-1.0 / 5040.0 + y2 / 362_880.0))));
    let c = 1.0 + y2 * (-0.5 + y2 * (1.0 / 24.0 + y2 * (-1.0 / 720.0 + y2 * (1.0 / 40_320.0))));
    let quadrant = shifted.to_bits();
    // Quadrant 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
    let odd = 0u32.wrapping_sub(quadrant & 1);
    let (s_bits, c_bits) = (s.to_bits(), c.to_bits());
    let sin_bits = (s_bits & !odd) | (c_bits & odd);
    let cos_bits = (c_bits & !odd) | (s_bits & odd);
    let sin_flip = (quadrant & 2) << 30;
    let cos_flip = ((quadrant ^ (quadrant >> 1)) & 1) << 31;
    (
        f32::from_bits(cos_bits ^ cos_flip),
        f32::from_bits(sin_bits ^ sin_flip),
    )
}

/// The loops (module doc); lengths checked by the caller.
#[inline(always)]
fn add_child_portable(read: &Read, scratch: &mut Scratch, out_re: &mut [f32], out_im: &mut [f32]) {
    let Read {
        child,
        first,
        x,
        columns,
        ref cols,
        k,
        parent,
        phase,
    } = *read;
    let stride = columns.y_m.len();
    let (c0, width) = (cols.start, cols.len());
    let (v_re, v_im) = (&mut scratch.re[..width], &mut scratch.im[..width]);
    // The taps that fall on the child, four at a time so that `v` is loaded and stored once
    // per four rows.
    let rows = &mut scratch.rows;
    rows.clear();
    rows.extend((scratch.w.iter().enumerate()).filter_map(|(n, &w)| {
        let i = first + n as isize;
        (i >= 0 && (i as usize) < child.n_rows).then_some((w, i as usize))
    }));
    if rows.is_empty() {
        return;
    }
    let row = |i: usize| {
        let at = i * stride + c0..i * stride + c0 + width;
        (&child.re[at.clone()], &child.im[at])
    };
    v_re.fill(0.0);
    v_im.fill(0.0);
    let mut quads = rows.chunks_exact(4);
    for q in &mut quads {
        let [(w0, i0), (w1, i1), (w2, i2), (w3, i3)] = [q[0], q[1], q[2], q[3]];
        let (r0, r1, r2, r3) = (row(i0), row(i1), row(i2), row(i3));
        for j in 0..width {
            v_re[j] += (w0 * r0.0[j] + w1 * r1.0[j]) + (w2 * r2.0[j] + w3 * r3.0[j]);
            v_im[j] += (w0 * r0.1[j] + w1 * r1.1[j]) + (w2 * r2.1[j] + w3 * r3.1[j]);
        }
    }
    for &(w, i) in quads.remainder() {
        let (c_re, c_im) = row(i);
        for j in 0..width {
            v_re[j] += w * c_re[j];
            v_im[j] += w * c_im[j];
        }
    }
    let (ys, valid) = (&columns.y_m[cols.clone()], &columns.valid[cols.clone()]);
    let (ys, valid) = (&ys[..width], &valid[..width]);
    let (out_re, out_im) = (&mut out_re[cols.clone()], &mut out_im[cols.clone()]);
    let (out_re, out_im) = (&mut out_re[..width], &mut out_im[..width]);
    let (cos, sin) = (&mut scratch.cos[..width], &mut scratch.sin[..width]);
    match (phase, parent) {
        (Phase::Series { a_m2, b_m }, Some(p)) => {
            // The phase in turns, reduced to [−1/2, 1/2] in f64 (in `sin` for now), then the
            // f32 phasor eight columns at a time.
            const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
            let (rc, inv) = (&p.r_cycles[cols.clone()], &p.inv_r2_per_m2[cols.clone()]);
            let (rc, inv) = (&rc[..width], &inv[..width]);
            for j in 0..width {
                let e = (a_m2 + b_m * ys[j]) * inv[j];
                let s = SERIES[1..].iter().fold(SERIES[0], |s, b| s * e + b);
                let t = rc[j] * (s * e);
                sin[j] = (t - ((t + ROUNDER) - ROUNDER)) as f32;
            }
            for j in 0..width {
                (cos[j], sin[j]) = cos_sin_turns_f32(sin[j]);
            }
        }
        _ => {
            let c = child.centre_m;
            let base = (x - c[0]) * (x - c[0]) + c[2] * c[2];
            let tau = std::f64::consts::TAU;
            let zeros = &scratch.zeros[..width];
            let rp = parent.map_or(zeros, |p| &p.r_cycles[cols.clone()]);
            let rp = &rp[..width];
            for j in 0..width {
                let dy = ys[j] - c[1];
                let (c, s) = cos_sin(k * (base + dy * dy).sqrt() - tau * rp[j]);
                (cos[j], sin[j]) = (c as f32, s as f32);
            }
        }
    }
    for j in 0..width {
        let (c, s) = (cos[j] * valid[j], sin[j] * valid[j]);
        out_re[j] += v_re[j] * c - v_im[j] * s;
        out_im[j] += v_re[j] * s + v_im[j] * c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::focus::backprojection::ffbp::reference;
    use rand::{Rng, SeedableRng};

    /// The vectorised merge against the reference on a random child: the same sums to f32
    /// rounding, the table's error (below 1.2·10⁻⁶) and the phasors' (below 3·10⁻⁷), for a
    /// parent 5 m away (the series), one 3 km away (the series' bound fails: square roots)
    /// and the output (`None`).
    #[test]
    fn the_merge_kernel_follows_the_reference() {
        let settings = FfbpSettings::default();
        let interpolator = Interpolator::new(&settings);
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let width = 37;
        let ground: Vec<Option<f64>> = (0..width)
            .map(|j| (j != 3).then_some(8400.0 + 0.83 * j as f64))
            .collect();
        let columns = Columns::new(&ground);
        let n_rows = 20;
        let child = Subimage {
            centre_m: [101.3, -2.1, 5003.0],
            x0_m: 40.0,
            dx_m: 3.7,
            n_rows,
            re: (0..n_rows * width)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect(),
            im: (0..n_rows * width)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect(),
        };
        let k = 4.0 * std::f64::consts::PI / 0.03125;
        let mut scratch = Scratch::new(settings.taps, width);
        let mut row = ParentRow::new(width);
        for (parent, series) in [
            (Some([96.0, -1.7, 5001.0]), true),
            (Some([3096.0, -1.7, 5001.0]), false),
            (None, false),
        ] {
            let (mut worst, mut norm) = (0.0f64, 0.0f64);
            for s in 0..200 {
                // From before the first row to past the last, where taps fall off the child.
                let x = 20.0 + s as f64 * 0.53;
                let (mut re, mut im) = (vec![0.0f32; width], vec![0.0f32; width]);
                let (mut re_ref, mut im_ref) = (vec![0.0f32; width], vec![0.0f32; width]);
                let parent_row = parent.map(|p| {
                    row.set(&columns, p, x, k, 0..width);
                    let phase = Phase::choose(child.centre_m, &row, &columns, k);
                    assert_eq!(matches!(phase, Phase::Series { .. }), series, "{p:?}");
                    &row
                });
                add_child(
                    &child,
                    x,
                    &columns,
                    0..width,
                    k,
                    parent_row,
                    &interpolator,
                    &mut scratch,
                    &mut re,
                    &mut im,
                );
                reference::add_child(
                    &child,
                    x,
                    &ground,
                    k,
                    parent,
                    &settings,
                    &mut re_ref,
                    &mut im_ref,
                );
                for j in 0..width {
                    let d = ((re[j] - re_ref[j]) as f64).hypot((im[j] - im_ref[j]) as f64);
                    worst = worst.max(d);
                    norm = norm.max((re_ref[j] as f64).hypot(im_ref[j] as f64));
                }
            }
            let rel_db = 20.0 * (worst / norm).log10();
            eprintln!(
                "merge kernel − reference, parent {parent:?}: worst {rel_db:.1} dB of the largest value"
            );
            assert!(
                rel_db < -100.0,
                "merge kernel − reference, parent {parent:?}: worst {rel_db:.1} dB of the largest \
                 value (bound −100 dB)"
            );
        }
    }

    /// A read over a range of the row's columns (the caller's column blocks) gives those
    /// columns of the whole-row read, bit for bit, and leaves the others alone.
    #[test]
    fn a_read_over_some_columns_is_those_columns_of_the_whole_row() {
        let settings = FfbpSettings::default();
        let interpolator = Interpolator::new(&settings);
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let width = 45;
        let ground: Vec<Option<f64>> = (0..width)
            .map(|j| (j != 20).then_some(8400.0 + 0.83 * j as f64))
            .collect();
        let columns = Columns::new(&ground);
        let n_rows = 16;
        let mut random =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
        let child = Subimage {
            centre_m: [101.3, -2.1, 5003.0],
            x0_m: 40.0,
            dx_m: 3.7,
            n_rows,
            re: random(n_rows * width),
            im: random(n_rows * width),
        };
        let k = 4.0 * std::f64::consts::PI / 0.03125;
        let mut scratch = Scratch::new(settings.taps, width);
        let (mut whole, mut part) = (ParentRow::new(width), ParentRow::new(width));
        for parent in [Some([96.0, -1.7, 5001.0]), None] {
            for x in [41.0, 60.3, 95.0] {
                let (mut re, mut im) = (vec![0.0f32; width], vec![0.0f32; width]);
                let row = parent.map(|p| {
                    whole.set(&columns, p, x, k, 0..width);
                    &whole
                });
                add_child(
                    &child,
                    x,
                    &columns,
                    0..width,
                    k,
                    row,
                    &interpolator,
                    &mut scratch,
                    &mut re,
                    &mut im,
                );
                for cols in [0..16, 16..32, 32..width, 7..8] {
                    let (mut pre, mut pim) = (vec![0.0f32; width], vec![0.0f32; width]);
                    let row = parent.map(|p| {
                        part.set(&columns, p, x, k, cols.clone());
                        &part
                    });
                    add_child(
                        &child,
                        x,
                        &columns,
                        cols.clone(),
                        k,
                        row,
                        &interpolator,
                        &mut scratch,
                        &mut pre,
                        &mut pim,
                    );
                    for j in 0..width {
                        let (want_re, want_im) = if cols.contains(&j) {
                            (re[j], im[j])
                        } else {
                            (0.0, 0.0)
                        };
                        assert!(
                            pre[j].to_bits() == want_re.to_bits()
                                && pim[j].to_bits() == want_im.to_bits(),
                            "parent {parent:?}, x {x}, columns {cols:?}: column {j} is ({}, {}), the whole \
                             row's read gives ({want_re}, {want_im})",
                            pre[j],
                            pim[j]
                        );
                    }
                }
            }
        }
    }

    /// The f32 phasor of turns against f64 `sin_cos` over `[−1/2, 1/2]`: the polynomials'
    /// truncation (3·10⁻⁸) and f32 rounding of `t` and of the sums, a few 10⁻⁷.
    #[test]
    fn the_f32_phasor_follows_sin_cos() {
        let mut worst = 0.0f64;
        for i in 0..=100_000 {
            let t = -0.5 + i as f64 / 100_000.0;
            let (cos, sin) = cos_sin_turns_f32(t as f32);
            let (s, c) = (std::f64::consts::TAU * t).sin_cos();
            worst = worst.max((cos as f64 - c).hypot(sin as f64 - s));
        }
        eprintln!("f32 phasor − sin_cos: worst {worst:.2e}");
        assert!(
            worst < 5e-7,
            "f32 phasor − sin_cos: worst {worst:.2e} (bound 5e-7)"
        );
    }
}
