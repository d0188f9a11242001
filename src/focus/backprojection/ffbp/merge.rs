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
//!   whole parent row), columns innermost.
//! - **Phase** `k (R_c − R_P)` with both ranges by f64 square roots per column (they reach
//!   10⁴ m; their difference, some 10² m, must hold to 10⁻⁵ m), `exp(jφ)` by
//!   [`crate::numerics::phasor::cos_sin`] (3·10⁻⁹, no libm call), then rounded to f32.
//!
//! Both loops are plain Rust over structure-of-arrays rows with no branch, so LLVM vectorises
//! them; on x86-64 they are compiled for AVX2+FMA where the CPU has it and run portable
//! elsewhere (as `numerics::phasor`; the Zen3 machine of issue 23 has no AVX-512). Rust
//! contracts no multiply-add, so the paths give the same bits.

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
}

impl Columns {
    pub(crate) fn new(ground: &[Option<f64>]) -> Self {
        Self {
            y_m: ground.iter().map(|y| y.unwrap_or(0.0)).collect(),
            valid: ground
                .iter()
                .map(|y| if y.is_some() { 1.0 } else { 0.0 })
                .collect(),
        }
    }

    /// `|X − a|` at each column of row `x`, into `out`.
    pub(crate) fn ranges(&self, a: [f64; 3], x: f64, out: &mut [f64]) {
        let base = (x - a[0]) * (x - a[0]) + a[2] * a[2];
        for (o, &y) in out.iter_mut().zip(&self.y_m) {
            let dy = y - a[1];
            *o = (base + dy * dy).sqrt();
        }
    }
}

/// Per-thread buffers of [`add_child`].
pub(crate) struct Scratch {
    w: Vec<f32>,
    re: Vec<f32>,
    im: Vec<f32>,
}

impl Scratch {
    pub(crate) fn new(taps: usize, width: usize) -> Self {
        Self {
            w: vec![0.0; taps],
            re: vec![0.0; width],
            im: vec![0.0; width],
        }
    }
}

/// Adds `child` read at azimuth `x` into `(out_re, out_im)`, rotated by
/// `exp(jk(R_c − parent_range_m))` per column (`parent_range_m` all zero at the output).
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_child(
    child: &Subimage,
    x: f64,
    columns: &Columns,
    k: f64,
    parent_range_m: &[f64],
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
        parent_range_m.len() == width
            && out_re.len() == width
            && out_im.len() == width
            && child.re.len() == child.n_rows * width
            && child.im.len() == child.n_rows * width,
        "ffbp merge: rows of different widths"
    );
    let read = Read {
        child,
        first,
        x,
        columns,
        k,
        parent_range_m,
    };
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
    k: f64,
    parent_range_m: &'a [f64],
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

/// The two loops (module doc); lengths checked by the caller.
#[inline(always)]
fn add_child_portable(read: &Read, scratch: &mut Scratch, out_re: &mut [f32], out_im: &mut [f32]) {
    let Read {
        child,
        first,
        x,
        columns,
        k,
        parent_range_m,
    } = *read;
    let width = columns.y_m.len();
    let (v_re, v_im) = (&mut scratch.re[..width], &mut scratch.im[..width]);
    v_re.fill(0.0);
    v_im.fill(0.0);
    let mut any = false;
    for (n, &w) in scratch.w.iter().enumerate() {
        let i = first + n as isize;
        if i < 0 || i as usize >= child.n_rows {
            continue;
        }
        any = true;
        let i = i as usize;
        let (c_re, c_im) = (
            &child.re[i * width..(i + 1) * width],
            &child.im[i * width..(i + 1) * width],
        );
        for j in 0..width {
            v_re[j] += w * c_re[j];
            v_im[j] += w * c_im[j];
        }
    }
    if !any {
        return;
    }
    let c = child.centre_m;
    let base = (x - c[0]) * (x - c[0]) + c[2] * c[2];
    let (ys, valid) = (&columns.y_m[..width], &columns.valid[..width]);
    let (rp, out_re, out_im) = (
        &parent_range_m[..width],
        &mut out_re[..width],
        &mut out_im[..width],
    );
    for j in 0..width {
        let dy = ys[j] - c[1];
        let rc = (base + dy * dy).sqrt();
        let (cos, sin) = cos_sin(k * (rc - rp[j]));
        let (cos, sin) = (cos as f32 * valid[j], sin as f32 * valid[j]);
        out_re[j] += v_re[j] * cos - v_im[j] * sin;
        out_im[j] += v_re[j] * sin + v_im[j] * cos;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::focus::backprojection::ffbp::reference;
    use rand::{Rng, SeedableRng};

    /// The vectorised merge against the reference on a random child: the same sums to f32
    /// rounding, the table's error (below 1.2·10⁻⁶) and the polynomial phasor's (3·10⁻⁹).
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
        let parent = [96.0, -1.7, 5001.0];
        let k = 4.0 * std::f64::consts::PI / 0.03125;
        let mut scratch = Scratch::new(settings.taps, width);
        let (mut worst, mut norm) = (0.0f64, 0.0f64);
        for s in 0..200 {
            // From before the first row to past the last, where taps fall off the child.
            let x = 20.0 + s as f64 * 0.53;
            let (mut re, mut im) = (vec![0.0f32; width], vec![0.0f32; width]);
            let (mut re_ref, mut im_ref) = (vec![0.0f32; width], vec![0.0f32; width]);
            let mut rp = vec![0.0; width];
            columns.ranges(parent, x, &mut rp);
            add_child(
                &child,
                x,
                &columns,
                k,
                &rp,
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
                Some(parent),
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
        eprintln!("merge kernel − reference: worst {rel_db:.1} dB of the largest value");
        assert!(
            rel_db < -100.0,
            "merge kernel − reference: worst {rel_db:.1} dB of the largest value (bound −100 dB)"
        );
    }
}
