//! # Type-1 non-uniform FFT with the exponential-of-semicircle kernel
//!
//! Computes, for `M` modes and points `x_n` (radians, any real value, taken modulo 2π) with
//! strengths `c_n`,
//!
//! `F_k = Σ_n c_n exp(−i k x_n)`,  `k = −⌊M/2⌋ … ⌈M/2⌉ − 1`,
//!
//! returned in FFT order (mode `k ≥ 0` at index `k`, mode `k < 0` at index `M + k`), the order
//! of an unnormalised forward DFT's bins (MODEL.md §2). [`direct`] is the naive `O(N M)` sum
//! beside it; the tests compare the two.
//!
//! The method (Barnett, Magland & af Klinteberg, *A parallel non-uniform fast Fourier transform
//! library based on an "exponential of semicircle" kernel*, SIAM J. Sci. Comput. 41, 2019,
//! §2–3, the FINUFFT paper):
//! 1. **Spread** every point onto a periodic fine grid of `n_f = σ M` points (`σ = 2`,
//!    rounded up to a 5-smooth length) with the kernel
//!    `φ(z) = exp(β (√(1 − z²) − 1))`, `|z| ≤ 1`, over `w` grid points (`z = 2 (l − g) / w`,
//!    `g = x n_f / 2π` the point's grid coordinate);
//! 2. **FFT** the fine grid (rustfft, forward, unnormalised);
//! 3. **Correct**: keep the `M` central modes and divide each by the kernel's Fourier
//!    transform `ψ̂(k) = w ∫₀¹ φ(z) cos(π k w z / n_f) dz`, evaluated once per plan by
//!    Gauss–Legendre quadrature. By Poisson summation `Σ_l φ(2(l − g)/w) e^{−2πikl/n_f} ≈
//!    ψ̂(k) e^{−ikx}`; the aliasing and truncation errors are of order `e^{−β(1 − 1/σ)·…}`,
//!    which the paper's choice below holds near the requested tolerance.
//!
//! **Parameters from the tolerance ε** (the paper's §3.1 and its recommendation for `σ = 2`,
//! `β = 2.30 w`): the paper's width `⌈log10(1/ε)⌉ + 1` lands the relative L2 error near ε
//! (measured here: 7.4e-4, 8.5e-7 and 1.2e-9 at 1e-3, 1e-6, 1e-9), so sarmoco takes one point
//! more, `w = ⌈log10(1/ε)⌉ + 2` (at least 3, at most 16), and the relative L2 error
//! `‖F − F_exact‖ / ‖F_exact‖` is then below ε for random points and strengths (tested at
//! 1e-3, 1e-6 and 1e-9).
//!
//! Everything is f64: a caller asking for 1e-9 needs more than f32's 6e-8.

use num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

type C64 = Complex<f64>;

/// A type-1 plan for `n_modes` modes at a requested tolerance. Cheap to share between threads;
/// each thread keeps its own fine grid ([`Nufft1::new_grid`]).
#[derive(Clone)]
pub struct Nufft1 {
    n_modes: usize,
    n_fine: usize,
    width: usize,
    beta: f64,
    /// `1 / ψ̂(k)` per output index (FFT order).
    correction: Vec<f64>,
    /// The kernel as piecewise polynomials, [`KernelPoly`].
    poly: KernelPoly,
    fft: Arc<dyn Fft<f64>>,
    fft_scratch_len: usize,
}

impl std::fmt::Debug for Nufft1 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Nufft1")
            .field("n_modes", &self.n_modes)
            .field("n_fine", &self.n_fine)
            .field("width", &self.width)
            .field("beta", &self.beta)
            .finish()
    }
}

/// The kernel width `w` (grid points) for a tolerance: `⌈log10(1/ε)⌉ + 2`, one more than the
/// paper's (see the module notes).
pub fn width_for(tolerance: f64) -> usize {
    let digits = (1.0 / tolerance.clamp(1e-15, 0.1)).log10().ceil();
    (digits as usize + 2).clamp(3, 16)
}

/// The mode index of output position `j` (FFT order).
#[inline]
pub fn mode_of(j: usize, n_modes: usize) -> i64 {
    // Modes −⌊M/2⌋ … ⌈M/2⌉ − 1: index j < ⌈M/2⌉ is mode j, the rest are negative.
    let half_up = n_modes.div_ceil(2);
    if j < half_up {
        j as i64
    } else {
        j as i64 - n_modes as i64
    }
}

/// Smallest 5-smooth integer `≥ n` (a fast rustfft length).
fn next_smooth(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Gauss–Legendre nodes and weights on `[0, 1]` (`q` points), by Newton's iteration on the
/// Legendre polynomial from the Chebyshev initial guesses.
fn gauss_legendre_unit(q: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(q);
    let mut weights = Vec::with_capacity(q);
    for i in 0..q {
        let mut x = (PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_q(x) and its derivative by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for n in 2..=q {
                let n = n as f64;
                let p2 = ((2.0 * n - 1.0) * x * p1 - (n - 1.0) * p0) / n;
                p0 = p1;
                p1 = p2;
            }
            let p = if q == 0 { 1.0 } else { p1 };
            let pm1 = if q == 1 { 1.0 } else { p0 };
            dp = q as f64 * (x * p - pm1) / (x * x - 1.0);
            let step = p / dp;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        // Map [−1, 1] to [0, 1].
        nodes.push(0.5 * (x + 1.0));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    (nodes, weights)
}

impl Nufft1 {
    /// A plan for `n_modes` modes at relative tolerance `tolerance` (clamped to 1e-15 … 0.1).
    pub fn new(n_modes: usize, tolerance: f64, planner: &mut FftPlanner<f64>) -> Self {
        let width = width_for(tolerance);
        let beta = 2.30 * width as f64;
        let n_fine = next_smooth((2 * n_modes).max(2 * width));
        let (nodes, weights) = gauss_legendre_unit(4 * width + 16);
        let w = width as f64;
        let correction = (0..n_modes)
            .map(|j| {
                let k = mode_of(j, n_modes) as f64;
                let psi: f64 = nodes
                    .iter()
                    .zip(&weights)
                    .map(|(&z, &q)| q * kernel(beta, z) * (PI * k * w * z / n_fine as f64).cos())
                    .sum::<f64>()
                    * w;
                1.0 / psi
            })
            .collect();
        let fft = planner.plan_fft_forward(n_fine);
        let fft_scratch_len = fft.get_inplace_scratch_len();
        Self {
            n_modes,
            n_fine,
            width,
            beta,
            correction,
            poly: KernelPoly::new(beta, width),
            fft,
            fft_scratch_len,
        }
    }

    pub fn n_modes(&self) -> usize {
        self.n_modes
    }
    pub fn n_fine(&self) -> usize {
        self.n_fine
    }
    /// Kernel width `w`, grid points.
    pub fn width(&self) -> usize {
        self.width
    }

    /// A zeroed fine grid: `PAD` guard points, the `n_f` grid, `PAD` guard points, then the
    /// FFT's scratch space. Spreading writes into the guards instead of wrapping index by
    /// index; [`Self::finish`] folds them back (the grid is periodic).
    pub fn new_grid(&self) -> Vec<C64> {
        vec![C64::new(0.0, 0.0); self.n_fine + 2 * PAD + self.fft_scratch_len]
    }

    /// Spreads one point (`x` radians, strength `c`) onto `grid` (from [`Self::new_grid`]).
    #[inline]
    pub fn spread(&self, grid: &mut [C64], x: f64, c: C64) {
        let n_f = self.n_fine;
        let mut g = x.rem_euclid(2.0 * PI) * (n_f as f64 / (2.0 * PI));
        // rem_euclid can round up to 2π itself.
        if g >= n_f as f64 {
            g -= n_f as f64;
        }
        self.spread_grid(grid, g, c);
    }

    /// Spreads one point given by its fine-grid coordinate `g` (`x n_f / 2π`, in `[0, n_f)`).
    /// The kernel's `w` values come from its piecewise polynomials (`KernelPoly`), `L`
    /// lanes at a time (`w` rounded up to 4, so that the Horner pass vectorises).
    #[inline(always)]
    pub fn spread_grid(&self, grid: &mut [C64], g: f64, c: C64) {
        match self.poly.lanes {
            4 => self.spread_lanes::<4>(grid, g, c),
            8 => self.spread_lanes::<8>(grid, g, c),
            12 => self.spread_lanes::<12>(grid, g, c),
            _ => self.spread_lanes::<16>(grid, g, c),
        }
    }

    /// [`Self::spread_grid`] with AVX2 and FMA: the Horner pass on four lanes per vector,
    /// fused (so the last bits of f64 differ from the portable path's), and the complex
    /// accumulation two grid points per vector. For `5 ≤ w ≤ 8` (tolerances 1e-3 to 1e-6) the
    /// Horner pass runs in f32, eight lanes per vector (`spread_f32_avx2`).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA (`is_x86_feature_detected!`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub unsafe fn spread_grid_avx2(&self, grid: &mut [C64], g: f64, c: C64) {
        // SAFETY: the caller guarantees the features; the lanes' count matches the table.
        unsafe {
            match self.poly.lanes {
                4 => self.spread_vectors_avx2::<1>(grid, g, c),
                8 => self.spread_f32_avx2(grid, g, c),
                12 => self.spread_vectors_avx2::<3>(grid, g, c),
                _ => self.spread_vectors_avx2::<4>(grid, g, c),
            }
        }
    }

    /// Four points at once with AVX2 and FMA: the four Horner passes interleaved (their
    /// chains are independent, so the FMA unit is kept busy instead of waiting on one chain's
    /// latency), then the four accumulations in order — every grid point receives the same sums
    /// in the same order as four calls of [`Self::spread_grid_avx2`], so the result is the
    /// same to the bit.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA (`is_x86_feature_detected!`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub unsafe fn spread4_grid_avx2(&self, grid: &mut [C64], g: &[f64; 4], c: &[C64; 4]) {
        // SAFETY: the caller guarantees the features; the lanes' count matches the table.
        unsafe {
            match self.poly.lanes {
                4 => self.spread4_vectors_avx2::<1>(grid, g, c),
                8 => self.spread4_f32_avx2(grid, g, c),
                12 => self.spread4_vectors_avx2::<3>(grid, g, c),
                _ => self.spread4_vectors_avx2::<4>(grid, g, c),
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn spread4_vectors_avx2<const Q: usize>(
        &self,
        grid: &mut [C64],
        g: &[f64; 4],
        c: &[C64; 4],
    ) {
        use std::arch::x86_64::*;
        let half = 0.5 * self.width as f64;
        let l0 = g.map(|g| (g - half).ceil());
        let t = [0, 1, 2, 3].map(|p| _mm256_set1_pd(2.0 * (l0[p] - (g[p] - half)) - 1.0));
        let mut acc = [[_mm256_setzero_pd(); Q]; 4];
        for coef in &self.poly.coef_paired {
            for q in 0..Q {
                // SAFETY: 4 Q ≤ MAX_LANES values per row.
                let k = unsafe { _mm256_loadu_pd(coef.as_ptr().add(4 * q)) };
                for (a, t) in acc.iter_mut().zip(&t) {
                    a[q] = _mm256_fmadd_pd(a[q], *t, k);
                }
            }
        }
        for p in 0..4 {
            let start = (l0[p] as i64 + PAD as i64) as usize;
            let cell = &mut grid[start..start + 4 * Q];
            let strength = _mm256_set_pd(c[p].im, c[p].re, c[p].im, c[p].re);
            let ptr = cell.as_mut_ptr() as *mut f64;
            for (q, a) in acc[p].iter().enumerate() {
                // `a` is [v0 v2 v1 v3] (`coef_paired`): in-lane unpacks give [v0 v0 v1 v1]
                // and [v2 v2 v3 v3], where a cross-lane permute would cost more.
                let lo = _mm256_unpacklo_pd(*a, *a);
                let hi = _mm256_unpackhi_pd(*a, *a);
                // SAFETY: `cell` holds 4 Q complex values, 8 Q f64, from `ptr`.
                unsafe {
                    let ptr = ptr.add(8 * q);
                    _mm256_storeu_pd(ptr, _mm256_fmadd_pd(lo, strength, _mm256_loadu_pd(ptr)));
                    let ptr = ptr.add(4);
                    _mm256_storeu_pd(ptr, _mm256_fmadd_pd(hi, strength, _mm256_loadu_pd(ptr)));
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn spread_vectors_avx2<const Q: usize>(&self, grid: &mut [C64], g: f64, c: C64) {
        use std::arch::x86_64::*;
        let half = 0.5 * self.width as f64;
        let l0 = (g - half).ceil();
        let delta = l0 - (g - half);
        let t = _mm256_set1_pd(2.0 * delta - 1.0);
        let mut acc = [_mm256_setzero_pd(); Q];
        for coef in &self.poly.coef_paired {
            for (q, a) in acc.iter_mut().enumerate() {
                // SAFETY: 4 Q ≤ MAX_LANES values per row.
                let k = unsafe { _mm256_loadu_pd(coef.as_ptr().add(4 * q)) };
                *a = _mm256_fmadd_pd(*a, t, k);
            }
        }
        // The same bounds as the portable path; the slice is checked.
        let start = (l0 as i64 + PAD as i64) as usize;
        let cell = &mut grid[start..start + 4 * Q];
        let strength = _mm256_set_pd(c.im, c.re, c.im, c.re);
        let ptr = cell.as_mut_ptr() as *mut f64;
        for (q, a) in acc.iter().enumerate() {
            // [v0 v0 v1 v1] and [v2 v2 v3 v3] against [re im re im] (Complex is repr(C)),
            // by in-lane unpacks of [v0 v2 v1 v3] (`coef_paired`).
            let lo = _mm256_unpacklo_pd(*a, *a);
            let hi = _mm256_unpackhi_pd(*a, *a);
            // SAFETY: `cell` holds 4 Q complex values, 8 Q f64, from `ptr`.
            unsafe {
                let p = ptr.add(8 * q);
                _mm256_storeu_pd(p, _mm256_fmadd_pd(lo, strength, _mm256_loadu_pd(p)));
                let p = p.add(4);
                _mm256_storeu_pd(p, _mm256_fmadd_pd(hi, strength, _mm256_loadu_pd(p)));
            }
        }
    }

    /// The one-point path for `5 ≤ w ≤ 8`: the kernel's eight values by one f32 Horner pass
    /// (eight lanes in one vector, half the FMAs of two f64 vectors), widened to f64 for the
    /// accumulation, which stays f64. The fit's coefficients are below 0.87 in magnitude and
    /// the kernel at most 1, so the f32 pass adds at most about `2⁻²⁴ · Σ|c_m|`: 7.6e-8
    /// absolute at `w = 8` (checked over `t ∈ [−1, 1]`), which with the fit's own 1.6e-8 stays
    /// a tenth below the 1e-6 that `w = 8` serves. The offset `t` is formed in f64 and only
    /// then rounded (to 6e-8 of its `[−1, 1]` range), so the delay keeps its f64 precision.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn spread_f32_avx2(&self, grid: &mut [C64], g: f64, c: C64) {
        // SAFETY: the caller guarantees the features.
        unsafe { self.spread_f32_points_avx2::<1>(grid, &[g], &[c]) }
    }

    /// [`Self::spread_f32_avx2`] for four points, their Horner passes interleaved, then the
    /// accumulations in order: the same bits as four one-point calls.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn spread4_f32_avx2(&self, grid: &mut [C64], g: &[f64; 4], c: &[C64; 4]) {
        // SAFETY: the caller guarantees the features.
        unsafe { self.spread_f32_points_avx2::<4>(grid, g, c) }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn spread_f32_points_avx2<const P: usize>(
        &self,
        grid: &mut [C64],
        g: &[f64; P],
        c: &[C64; P],
    ) {
        use std::arch::x86_64::*;
        let half = 0.5 * self.width as f64;
        let l0 = g.map(|g| (g - half).ceil());
        let mut t = [_mm256_setzero_ps(); P];
        for (t, (l0, g)) in t.iter_mut().zip(l0.iter().zip(g)) {
            *t = _mm256_set1_ps((2.0 * (l0 - (g - half)) - 1.0) as f32);
        }
        let mut acc = [_mm256_setzero_ps(); P];
        for coef in &self.poly.coef_paired_f32 {
            // SAFETY: a row holds eight f32.
            let k = unsafe { _mm256_loadu_ps(coef.as_ptr()) };
            for (a, t) in acc.iter_mut().zip(&t) {
                *a = _mm256_fmadd_ps(*a, *t, k);
            }
        }
        for p in 0..P {
            let start = (l0[p] as i64 + PAD as i64) as usize;
            let cell = &mut grid[start..start + 8];
            let strength = _mm256_set_pd(c[p].im, c[p].re, c[p].im, c[p].re);
            let ptr = cell.as_mut_ptr() as *mut f64;
            let halves = [
                _mm256_castps256_ps128(acc[p]),
                _mm256_extractf128_ps::<1>(acc[p]),
            ];
            for (q, h) in halves.iter().enumerate() {
                // Each half is `[v0 v2 v1 v3]` of its four (`coef_paired_f32`); widened, the
                // in-lane unpacks give `[v0 v0 v1 v1]` and `[v2 v2 v3 v3]`.
                let a = _mm256_cvtps_pd(*h);
                let lo = _mm256_unpacklo_pd(a, a);
                let hi = _mm256_unpackhi_pd(a, a);
                // SAFETY: `cell` holds 8 complex values, 16 f64, from `ptr`.
                unsafe {
                    let ptr = ptr.add(8 * q);
                    _mm256_storeu_pd(ptr, _mm256_fmadd_pd(lo, strength, _mm256_loadu_pd(ptr)));
                    let ptr = ptr.add(4);
                    _mm256_storeu_pd(ptr, _mm256_fmadd_pd(hi, strength, _mm256_loadu_pd(ptr)));
                }
            }
        }
    }

    #[inline(always)]
    fn spread_lanes<const L: usize>(&self, grid: &mut [C64], g: f64, c: C64) {
        let half = 0.5 * self.width as f64;
        let l0 = (g - half).ceil();
        // δ ∈ [0, 1]: where the first grid point falls in the kernel's first unit interval.
        let delta = l0 - (g - half);
        let t = 2.0 * delta - 1.0;
        let mut acc = [0.0f64; L];
        for coef in &self.poly.coef {
            for (a, k) in acc.iter_mut().zip(coef) {
                *a = *a * t + k;
            }
        }
        // l0 ≥ −w/2 > −PAD for g ≥ 0, and l0 + L ≤ n_f + w/2 + 4 < n_f + PAD for g < n_f;
        // the lanes beyond w carry zeros.
        let start = (l0 as i64 + PAD as i64) as usize;
        let cell = &mut grid[start..start + L];
        for (a, &v) in cell.iter_mut().zip(&acc) {
            *a += c * v;
        }
    }

    /// FFTs the spread grid and writes the `M` corrected modes to `out` (FFT order). The grid
    /// is left zeroed for the next use.
    pub fn finish(&self, grid: &mut [C64], out: &mut [C64]) {
        assert_eq!(out.len(), self.n_modes, "nufft: output length");
        let n_f = self.n_fine;
        // Fold the guards onto the periodic grid, then shift the grid to the front.
        for i in 0..PAD {
            let lo = grid[i];
            grid[i + n_f] += lo;
            let hi = grid[PAD + n_f + i];
            grid[PAD + i] += hi;
        }
        grid.copy_within(PAD..PAD + n_f, 0);
        grid[n_f..n_f + 2 * PAD]
            .iter_mut()
            .for_each(|v| *v = C64::new(0.0, 0.0));
        let (data, rest) = grid.split_at_mut(n_f);
        let scratch = &mut rest[2 * PAD..];
        self.fft.process_with_scratch(data, scratch);
        for (j, o) in out.iter_mut().enumerate() {
            let k = mode_of(j, self.n_modes);
            let idx = if k >= 0 {
                k as usize
            } else {
                (n_f as i64 + k) as usize
            };
            *o = data[idx] * self.correction[j];
        }
        data.iter_mut().for_each(|v| *v = C64::new(0.0, 0.0));
    }

    /// The whole transform of a point set.
    pub fn execute(&self, x: &[f64], c: &[C64], out: &mut [C64]) {
        assert_eq!(x.len(), c.len(), "nufft: points and strengths");
        let mut grid = self.new_grid();
        for (&xn, &cn) in x.iter().zip(c) {
            self.spread(&mut grid, xn, cn);
        }
        self.finish(&mut grid, out);
    }
}

/// Guard points either side of the fine grid (more than half the widest kernel plus the
/// lanes' rounding).
const PAD: usize = 24;
/// Kernel values evaluated at once: the widest kernel, rounded up to a multiple of 4.
const MAX_LANES: usize = 16;

/// The kernel as `w` polynomials, one per unit interval: value `i` of a point whose first
/// grid point lies `δ` into the first interval is `φ(2(i + δ)/w − 1) = p_i(2δ − 1)`. Each
/// `p_i` interpolates `φ` at `w + 2` Chebyshev points (degree `w + 1`; FINUFFT's Horner
/// tables, Barnett et al. 2019 §4.1, use a degree or a few above `w`), converted to monomials
/// in `t = 2δ − 1 ∈ [−1, 1]` so that all `w` values come from one Horner pass that vectorises.
/// The fit's error stays a tenth below the tolerance each width serves (tested; the outer
/// intervals hold the square root's branch point at their ends, which sets it: degree `w + 4`
/// left 1.49e-8 at `w = 8` and `w + 1` leaves 1.59e-8, and the NUFFT's error against the
/// direct sum is the same to three digits, 1.070e-7 at 1e-6), and the NUFFT tests go through
/// this path down to 1e-9. Each degree fewer is one FMA row fewer per point in the spreading
/// loop, the echo's hottest.
#[derive(Debug, Clone)]
struct KernelPoly {
    /// `coef[m][i]`: coefficient of `t^m` in `p_i`, highest degree first.
    coef: Vec<[f64; MAX_LANES]>,
    /// `coef` with lanes `4q + 1` and `4q + 2` swapped, so that a vector of four values comes
    /// out of the Horner pass as `[v0 v2 v1 v3]`, which two in-lane unpacks turn into the
    /// complex pairs `[v0 v0 v1 v1]`, `[v2 v2 v3 v3]` (the same values: the same bits).
    coef_paired: Vec<[f64; MAX_LANES]>,
    /// The first eight lanes of `coef_paired` in f32: the AVX2 path's table for `w ≤ 8`.
    coef_paired_f32: Vec<[f32; 8]>,
    /// Lanes evaluated per point: `w` rounded up to a multiple of 4.
    lanes: usize,
}

impl KernelPoly {
    fn new(beta: f64, width: usize) -> Self {
        let degree = width + 1;
        let n = degree + 1;
        let w = width as f64;
        // Chebyshev coefficients a_m of each p_i from its values at the Chebyshev points.
        let nodes: Vec<f64> = (0..n)
            .map(|j| (PI * (j as f64 + 0.5) / n as f64).cos())
            .collect();
        // Monomial coefficients of T_m: t_coef[m][p].
        let mut t_coef = vec![vec![0.0f64; n]; n];
        t_coef[0][0] = 1.0;
        if n > 1 {
            t_coef[1][1] = 1.0;
        }
        for m in 2..n {
            for p in 0..n {
                let up = if p > 0 {
                    2.0 * t_coef[m - 1][p - 1]
                } else {
                    0.0
                };
                t_coef[m][p] = up - t_coef[m - 2][p];
            }
        }
        let mut mono = vec![[0.0f64; MAX_LANES]; n];
        #[allow(clippy::needless_range_loop)] // `i` is the lane of every row of `mono`
        for i in 0..width {
            let values: Vec<f64> = nodes
                .iter()
                .map(|&t| kernel(beta, 2.0 * (i as f64 + 0.5 * (t + 1.0)) / w - 1.0))
                .collect();
            for (m, t_m) in t_coef.iter().enumerate() {
                let a = values
                    .iter()
                    .enumerate()
                    .map(|(j, v)| v * (PI * m as f64 * (j as f64 + 0.5) / n as f64).cos())
                    .sum::<f64>()
                    * if m == 0 { 1.0 } else { 2.0 }
                    / n as f64;
                for (row, t) in mono.iter_mut().zip(t_m) {
                    row[i] += a * t;
                }
            }
        }
        mono.reverse();
        // Lanes 1 and 2 of every group of four swapped: the AVX2 paths' layout.
        let coef_paired: Vec<[f64; MAX_LANES]> = mono
            .iter()
            .map(|row| {
                let mut r = *row;
                for q in (0..MAX_LANES).step_by(4) {
                    r.swap(q + 1, q + 2);
                }
                r
            })
            .collect();
        let coef_paired_f32 = coef_paired
            .iter()
            .map(|row| std::array::from_fn(|i| row[i] as f32))
            .collect();
        Self {
            coef: mono,
            coef_paired,
            coef_paired_f32,
            lanes: width.div_ceil(4) * 4,
        }
    }

    /// All `w` kernel values at `t = 2δ − 1` (the lanes beyond `w` are zero); the tests' check
    /// of the fit ([`Nufft1::spread_grid`] inlines the same pass).
    #[cfg(test)]
    #[inline(always)]
    fn eval(&self, t: f64, out: &mut [f64; MAX_LANES]) {
        let mut acc = [0.0f64; MAX_LANES];
        for c in &self.coef {
            for (a, k) in acc.iter_mut().zip(c) {
                *a = *a * t + k;
            }
        }
        *out = acc;
    }
}

/// The exponential-of-semicircle kernel `exp(β (√(1 − z²) − 1))`, zero for `|z| > 1`.
#[inline]
pub fn kernel(beta: f64, z: f64) -> f64 {
    let s = 1.0 - z * z;
    if s <= 0.0 {
        0.0
    } else {
        (beta * (s.sqrt() - 1.0)).exp()
    }
}

/// The slow exact reference: `F_k = Σ_n c_n exp(−i k x_n)` by direct summation, f64
/// `sin_cos` for every term, in FFT order.
pub fn direct(x: &[f64], c: &[C64], n_modes: usize) -> Vec<C64> {
    (0..n_modes)
        .map(|j| {
            let k = mode_of(j, n_modes) as f64;
            x.iter()
                .zip(c)
                .map(|(&xn, &cn)| cn * C64::from_polar(1.0, -k * xn))
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests;
