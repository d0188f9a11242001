//! # The echo of many scatterers: one type-1 NUFFT per pulse, along the true track
//!
//! **Signal model** (MODEL.md §3, and README "Extended scenes: the NUFFT echo"). Pulse `k`'s
//! echo is the sum over scatterers `n` of `c_n · p(τ − 2R_n/c)`, with
//! - `R_n = |P(t_k) − T_n|` the exact 3-D range from the **true** APC (stop and go),
//! - `c_n = a_n G(u_n) exp(−j4π f0 R_n / c)`: the complex amplitude (`a_n = σ` for a point
//!   target), the two-way pattern `G(u) = sinc²(u)`, `u = La (x_T − x_P) / (λ R)`, only
//!   `|u| ≤ 1` (the main lobe to its first nulls), and the carrier phase, all as
//!   `echo::direct`;
//! - `p` the transmitted chirp **as a band-limited signal on the sample clock**: the chirp
//!   sampled at the integer sample offsets about its centre (the range compressor's replica,
//!   `exp(jπ Kr τ²)` for `|τ| ≤ Tp/2`), delayed by the fractional number of samples
//!   `t_n = (2R_n/c − τ0) fs` by periodic band-limited (DFT) interpolation over the `N = n_rg`
//!   samples of the window.
//!
//! In the frequency domain that is one type-1 NUFFT per pulse:
//! `S_m = P_m · Σ_n c_n exp(−j2π m t_n / N)`, `s = IDFT(S) / N`, with `P` the replica's DFT
//! and `m` the signed bin index (−N/2 … N/2 − 1, FFT order). [`crate::numerics::nufft`]
//! evaluates the sum at `echo.tolerance`.
//!
//! **How it differs from `echo::direct`.** `direct` samples the continuous chirp at
//! `τ_j − 2R/c`; its spectrum beyond ±fs/2 (the chirp's Fresnel tails and the rect's edges,
//! small for fs = 1.2 B but not zero) aliases back into the band, and a sample enters or
//! leaves the rect as the delay crosses it. Here the chirp's spectrum is what the sampled
//! replica has inside ±fs/2 — nothing beyond ±fs/2 exists — and the delay is a pure phase
//! ramp on it: the echo of an ideal anti-alias receiver whose transmitted pulse is the
//! replica. For a delay on a sample the two agree exactly; otherwise they differ by the
//! aliased tails, and the NUFFT echo's range-compressed response is exactly the range window's
//! (the matched filter is built from the same replica). The periodic interpolation wraps, so
//! every echo must lie inside the window — validation guarantees that for point targets and
//! for surfaces (`scene::surface`).
//!
//! **The beam.** Scatterers are sorted by `x`; pulse `k` visits only those with
//! `|x − x_P| ≤ X`, `X = r tan(asin(λ/La)) + 1 m` at `r` the recorded window's far range plus
//! the motion bound: every scatterer the main lobe can reach from the true APC (the 1 m margin
//! holds the rounding of that bound), and then applies the exact test `|u| ≤ 1`. A squinted or
//! body-fixed antenna's window is its lobe's (`Scene::aperture_leads_m`, widened by the
//! attitude bound), and its `u` the one of echo.rs, "Body-fixed antenna": `R ŝ · â` in place
//! of `dx`, the antenna's axis `â` per pulse given by the caller.
//!
//! [`direct_rows`] is the slow reference beside the fast path: the same model with the sum
//! `Σ_n c_n exp(−j2π m t_n / N)` evaluated term by term.

use crate::numerics::fused::madd;
use crate::numerics::nufft::{self, Nufft1};
use crate::numerics::phasor::{cos_sin, cos_sin_with};
use crate::numerics::sinc::{sinc_main_lobe, sinc_main_lobe_with};
use crate::scene::surface::{self, Scatterer};
use crate::scene::{C_MPS, DataGrid, Scene};
use num_complex::{Complex, Complex32};
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

type C64 = Complex<f64>;

/// The scene's scatterers: its point targets (amplitude `σ`, real) and every surface's.
pub fn scene_scatterers(scene: &Scene) -> Vec<Scatterer> {
    let mut out: Vec<Scatterer> = scene
        .targets
        .iter()
        .filter(|t| t.amplitude > 0.0)
        .map(|t| Scatterer {
            position_m: t.position_m,
            amplitude: C64::new(t.amplitude, 0.0),
        })
        .collect();
    out.extend(surface::scatterers(scene));
    out
}

/// The per-pulse constants both paths share.
struct Model {
    grid: DataGrid,
    /// `La / λ`.
    u_per_sin: f64,
    /// `La sin θ_sq / λ`: the beam centre's `u` offset (0 at broadside; echo.rs, "Squint").
    u_centre: f64,
    /// `−4π f0 / c`, rad per metre.
    carrier_rad_per_m: f64,
    /// `2 fs / c`, samples per metre of range.
    samples_per_m: f64,
    /// `τ0 fs`.
    start_samples: f64,
    /// The beam's window in `x_scatterer − x_APC`, m: `(lowest, highest)`.
    window_m: (f64, f64),
    /// The replica's DFT `P_m / N` (FFT order): the IDFT's scale folded in.
    replica: Vec<C64>,
}

impl Model {
    fn new(scene: &Scene) -> Self {
        let grid = scene.data_grid();
        let n = grid.n_rg;
        let fs = grid.sample_rate_hz;
        let kr = scene.radar.chirp_rate_hz_per_s();
        let half_tp = 0.5 * scene.radar.pulse_len_s;
        // The replica exactly as range compression samples it (`focus::range_compression`),
        // in f64.
        let mut replica = vec![C64::new(0.0, 0.0); n];
        let half_len = (half_tp * fs).floor() as isize;
        for m in -half_len..=half_len {
            let tau = m as f64 / fs;
            if tau.abs() > half_tp {
                continue;
            }
            replica[m.rem_euclid(n as isize) as usize] += C64::from_polar(1.0, PI * kr * tau * tau);
        }
        FftPlanner::new().plan_fft_forward(n).process(&mut replica);
        let scale = 1.0 / n as f64;
        replica.iter_mut().for_each(|v| *v *= scale);
        let (_, far_m) = scene.recorded_range_m();
        // The leads at the nearest and farthest range any echo comes from (`r tan φ` is
        // monotonic in r), a metre wider either side.
        let near_m = scene.swath.near_range_m - scene.motion_bound_m();
        let (near_lo, near_hi) = scene.aperture_leads_m(near_m);
        let (far_lo, far_hi) = scene.aperture_leads_m(far_m + scene.motion_bound_m());
        let window_m = (near_lo.min(far_lo) - 1.0, near_hi.max(far_hi) + 1.0);
        let u_per_sin = scene.radar.antenna_length_m / scene.radar.wavelength_m();
        Self {
            grid,
            u_per_sin,
            u_centre: u_per_sin * scene.radar.squint_sin(),
            carrier_rad_per_m: -4.0 * PI * scene.radar.carrier_hz / C_MPS,
            samples_per_m: 2.0 * fs / C_MPS,
            start_samples: grid.fast_time_start_s * fs,
            window_m,
            replica,
        }
    }

    /// Scatterer `s` seen from `apc`: its coefficient `c_n` and delay `t_n` in samples, or
    /// `None` outside the main lobe.
    #[inline(always)]
    fn term(&self, apc: &[f64; 3], axis: Option<&[f64; 3]>, s: &Scatterer) -> Option<(C64, f64)> {
        let dx = s.position_m[0] - apc[0];
        let dy = s.position_m[1] - apc[1];
        let dz = s.position_m[2] - apc[2];
        let range_m = (dx * dx + dy * dy + dz * dz).sqrt();
        // A body-fixed antenna's `R ŝ · â` in place of `dx` (echo.rs, "Body-fixed antenna").
        let along = match axis {
            None => dx,
            Some(a) => dx * a[0] + dy * a[1] + dz * a[2],
        };
        // `(La/λ)(sin φ − sin θ_sq)`, written so that at broadside (`u_centre` = 0) it is the
        // broadside expression bit for bit.
        let u = (self.u_per_sin * along - self.u_centre * range_m) / range_m;
        if u.abs() > 1.0 {
            return None;
        }
        // sinc²(u) on the main lobe, as a polynomial (no division: `numerics::sinc`).
        let lobe = sinc_main_lobe(u);
        let gain = lobe * lobe;
        let (c, sn) = cos_sin(self.carrier_rad_per_m * range_m);
        let coef = s.amplitude * C64::new(gain * c, gain * sn);
        Some((coef, range_m * self.samples_per_m - self.start_samples))
    }

    /// [`Self::term`] for the `L` scatterers of `cols` from `start` at once, as straight-line
    /// loops over lanes that the compiler vectorises (no early exit; lanes from `len` on are
    /// marked outside, and read the columns' padding). Writes each lane's coefficient (zero
    /// outside the main lobe) and fine-grid coordinate; returns how many lanes are inside.
    ///
    /// Without `FUSED`, the same operations in the same order as `term`, so the same bits.
    /// With it (the AVX2+FMA path), every multiply-add of the range, the pattern, the phasor
    /// and the coefficient is one FMA ([`madd`]): a third fewer instructions in the loop that
    /// was three fifths of the echo's, each rounding once instead of twice.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the hot loop's inputs, each a borrow: no struct
    fn terms<const L: usize, const FUSED: bool>(
        &self,
        apc: &[f64; 3],
        axis: Option<&[f64; 3]>,
        cols: &Columns,
        start: usize,
        len: usize,
        fine: &FineGrid,
        out: &mut Lanes<L>,
    ) -> u64 {
        let mut d = [[0.0f64; L]; 3];
        let lanes = start..start + L;
        for (axis, d) in d.iter_mut().enumerate() {
            for (d, p) in d.iter_mut().zip(&cols.position_m[axis][lanes.clone()]) {
                *d = p - apc[axis];
            }
        }
        // `R ŝ · â` of a body-fixed antenna, as `term` forms it; `dx` itself otherwise.
        let along: [f64; L] = match axis {
            None => d[0],
            Some(a) => std::array::from_fn(|i| d[0][i] * a[0] + d[1][i] * a[1] + d[2][i] * a[2]),
        };
        let amp_re = &cols.amplitude_re[lanes.clone()];
        let amp_im = &cols.amplitude_im[lanes];
        let mut range_m = [0.0f64; L];
        let mut u = [0.0f64; L];
        let m = madd::<FUSED>;
        for i in 0..L {
            let squared = if FUSED {
                m(d[0][i], d[0][i], m(d[1][i], d[1][i], d[2][i] * d[2][i]))
            } else {
                d[0][i] * d[0][i] + d[1][i] * d[1][i] + d[2][i] * d[2][i]
            };
            range_m[i] = squared.sqrt();
            // `(La/λ)(sin φ − sin θ_sq)` as `term` forms it (the same bits unfused).
            u[i] = m(-self.u_centre, range_m[i], self.u_per_sin * along[i]) / range_m[i];
        }
        let mut inside = [false; L];
        for i in 0..L {
            let s = sinc_main_lobe_with::<FUSED>(u[i]);
            let gain = s * s;
            let (c, sn) = cos_sin_with::<FUSED>(self.carrier_rad_per_m * range_m[i]);
            inside[i] = u[i].abs() <= 1.0 && i < len;
            // A lane outside the lobe spreads a zero: `acc + k·0` is `acc` to the bit, so
            // the grid is what skipping it would leave, without a branch per lane.
            let keep = if inside[i] { 1.0 } else { 0.0 };
            // `a_n · (gain cos, gain sin)` as `C64`'s product computes it, on split parts.
            let (kr, ki) = (keep * gain * c, keep * gain * sn);
            out.coef_re[i] = m(amp_re[i], kr, -(amp_im[i] * ki));
            out.coef_im[i] = m(amp_re[i], ki, amp_im[i] * kr);
            out.g[i] = fine.coordinate(m(range_m[i], self.samples_per_m, -self.start_samples));
        }
        inside.iter().filter(|&&b| b).count() as u64
    }

    /// Indices of the scatterers (sorted by x) inside the beam window of `apc`.
    fn window(&self, x_m: &[f64], apc: &[f64; 3]) -> std::ops::Range<usize> {
        let lo = x_m.partition_point(|&x| x < apc[0] + self.window_m.0);
        let hi = x_m.partition_point(|&x| x <= apc[0] + self.window_m.1);
        lo..hi.max(lo)
    }
}

/// The scatterers sorted by x as columns (one load per lane, where an array of `Scatterer`s
/// would take one per lane and coordinate), padded with [`PAD_LANES`] copies of the last so
/// that a full set of lanes can always be read.
struct Columns {
    position_m: [Vec<f64>; 3],
    amplitude_re: Vec<f64>,
    amplitude_im: Vec<f64>,
    /// The scatterers, without the padding.
    len: usize,
}

/// Lanes of padding after the last scatterer: the widest `terms` reads.
const PAD_LANES: usize = 8;

impl Columns {
    fn new(sorted: &[Scatterer]) -> Self {
        let padded = |f: &dyn Fn(&Scatterer) -> f64| -> Vec<f64> {
            let mut v: Vec<f64> = sorted.iter().map(f).collect();
            v.extend(std::iter::repeat_n(
                v.last().copied().unwrap_or(0.0),
                PAD_LANES,
            ));
            v
        };
        Self {
            position_m: [0, 1, 2].map(|axis| padded(&|s: &Scatterer| s.position_m[axis])),
            amplitude_re: padded(&|s: &Scatterer| s.amplitude.re),
            amplitude_im: padded(&|s: &Scatterer| s.amplitude.im),
            len: sorted.len(),
        }
    }

    fn x_m(&self) -> &[f64] {
        &self.position_m[0][..self.len]
    }
}

/// Scatterers sorted by x (the beam window is a contiguous run of them).
pub fn sorted_by_x(mut scatterers: Vec<Scatterer>) -> Vec<Scatterer> {
    scatterers.sort_by(|a, b| a.position_m[0].total_cmp(&b.position_m[0]));
    scatterers
}

/// What a NUFFT echo did: scatterer-pulses visited inside the main lobe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NufftStats {
    pub illuminated_scatterer_pulses: u64,
}

/// The raw echo of `sorted` (scatterers sorted by x, [`sorted_by_x`]) along `apc_m` (one APC
/// per pulse), by one NUFFT per pulse at `tolerance`.
pub fn synthesize(
    scene: &Scene,
    apc_m: &[[f64; 3]],
    axes: super::AntennaAxes,
    sorted: &[Scatterer],
    tolerance: f64,
) -> (super::RawEcho, NufftStats) {
    let model = Model::new(scene);
    let cols = Columns::new(sorted);
    let grid = model.grid;
    assert_eq!(apc_m.len(), grid.n_az, "echo: one APC per pulse");
    assert!(
        axes.is_none_or(|a| a.len() == grid.n_az),
        "echo: one axis per pulse"
    );
    let n = grid.n_rg;
    let mut planner = FftPlanner::new();
    let plan = Nufft1::new(n, tolerance, &mut planner);
    let ifft = planner.plan_fft_inverse(n);
    let mut data = crate::numerics::fft::zeroed(grid.n_az * n);
    let visited: u64 = data
        .par_chunks_mut(n)
        .enumerate()
        .map_init(
            || Workspace::new(&plan, &ifft),
            |ws, (k, row)| {
                let axis = axes.map(|a| &a[k]);
                let count = ws.pulse(&model, &plan, &ifft, &apc_m[k], axis, &cols);
                for (o, v) in row.iter_mut().zip(&ws.spectrum) {
                    *o = Complex32::new(v.re as f32, v.im as f32);
                }
                count
            },
        )
        .sum();
    (
        super::RawEcho { grid, data },
        NufftStats {
            illuminated_scatterer_pulses: visited,
        },
    )
}

/// One worker's buffers: the NUFFT's fine grid, the spectrum (then the row), the IFFT scratch.
struct Workspace {
    fine: Vec<C64>,
    spectrum: Vec<C64>,
    scratch: Vec<C64>,
}

impl Workspace {
    fn new(plan: &Nufft1, ifft: &Arc<dyn Fft<f64>>) -> Self {
        Self {
            fine: plan.new_grid(),
            spectrum: vec![C64::new(0.0, 0.0); plan.n_modes()],
            scratch: vec![C64::new(0.0, 0.0); ifft.get_inplace_scratch_len()],
        }
    }

    /// Pulse echo into `self.spectrum` (as time samples, f64). Returns the scatterers visited
    /// inside the main lobe.
    fn pulse(
        &mut self,
        model: &Model,
        plan: &Nufft1,
        ifft: &Arc<dyn Fft<f64>>,
        apc: &[f64; 3],
        axis: Option<&[f64; 3]>,
        cols: &Columns,
    ) -> u64 {
        let count = spread_pulse(model, plan, &mut self.fine, apc, axis, cols);
        plan.finish(&mut self.fine, &mut self.spectrum);
        for (v, p) in self.spectrum.iter_mut().zip(&model.replica) {
            *v *= p;
        }
        ifft.process_with_scratch(&mut self.spectrum, &mut self.scratch);
        count
    }
}

/// Spreads every scatterer of `apc`'s beam onto `fine`; returns how many were inside the main
/// lobe. The loop is compiled twice: for the x86-64 baseline, and with AVX2 and FMA where the
/// CPU has them (chosen at run time, as `numerics::phasor` and `focus::backprojection::fast`
/// do), so that the kernel's Horner pass and the rounding it needs (`floor`, `ceil`: library
/// calls on the baseline) run as vector instructions. FMA fuses the multiply-adds of the Horner
/// pass and of the scatterers' terms ([`Model::terms`]), so the two paths differ in the last
/// bits of f64, far below `echo.tolerance`; one machine always takes the same path.
fn spread_pulse(
    model: &Model,
    plan: &Nufft1,
    fine: &mut [C64],
    apc: &[f64; 3],
    axis: Option<&[f64; 3]>,
    cols: &Columns,
) -> u64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        return unsafe { spread_pulse_avx2(model, plan, fine, apc, axis, cols) };
    }
    spread_pulse_portable(model, plan, fine, apc, axis, cols)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn spread_pulse_avx2(
    model: &Model,
    plan: &Nufft1,
    fine: &mut [C64],
    apc: &[f64; 3],
    axis: Option<&[f64; 3]>,
    cols: &Columns,
) -> u64 {
    // SAFETY: this function's own features are the kernel's.
    spread_pulse_with::<true>(model, plan, fine, apc, axis, cols, |fine, g, coef| unsafe {
        plan.spread4_grid_avx2(fine, g, coef)
    })
}

fn spread_pulse_portable(
    model: &Model,
    plan: &Nufft1,
    fine: &mut [C64],
    apc: &[f64; 3],
    axis: Option<&[f64; 3]>,
    cols: &Columns,
) -> u64 {
    spread_pulse_with::<false>(model, plan, fine, apc, axis, cols, |fine, g, coef| {
        for p in 0..4 {
            plan.spread_grid(fine, g[p], coef[p]);
        }
    })
}

#[inline(always)]
fn spread_pulse_with<const FUSED: bool>(
    model: &Model,
    plan: &Nufft1,
    fine: &mut [C64],
    apc: &[f64; 3],
    axis: Option<&[f64; 3]>,
    cols: &Columns,
    spread4: impl Fn(&mut [C64], &[f64; 4], &[C64; 4]),
) -> u64 {
    // Points go to the grid four at a time, in order (see `Nufft1::spread4_grid_avx2`).
    let fine_grid = FineGrid::new(plan, model.grid.n_rg);
    let mut count = 0u64;
    const LANES: usize = 8;
    let mut lanes = Lanes::<LANES> {
        coef_re: [0.0; LANES],
        coef_im: [0.0; LANES],
        g: [0.0; LANES],
    };
    let window = model.window(cols.x_m(), apc);
    for start in window.clone().step_by(LANES) {
        let len = (window.end - start).min(LANES);
        count += model.terms::<LANES, FUSED>(apc, axis, cols, start, len, &fine_grid, &mut lanes);
        for q in 0..LANES / 4 {
            let four = 4 * q..4 * q + 4;
            let coef =
                [0, 1, 2, 3].map(|p| C64::new(lanes.coef_re[4 * q + p], lanes.coef_im[4 * q + p]));
            spread4(fine, lanes.g[four].try_into().expect("four lanes"), &coef);
        }
    }
    count
}

/// What [`Model::terms`] gives per lane: the coefficient `c_n` (zero outside the main lobe)
/// and the fine-grid coordinate of the delay.
struct Lanes<const L: usize> {
    coef_re: [f64; L],
    coef_im: [f64; L],
    g: [f64; L],
}

/// Delay in samples to the NUFFT's fine-grid coordinate, periodic in the window's `N`
/// samples.
struct FineGrid {
    to_fine: f64,
    n_fine: f64,
    per_n_fine: f64,
}

impl FineGrid {
    fn new(plan: &Nufft1, n_samples: usize) -> Self {
        Self {
            to_fine: plan.n_fine() as f64 / n_samples as f64,
            n_fine: plan.n_fine() as f64,
            per_n_fine: 1.0 / plan.n_fine() as f64,
        }
    }

    /// The coordinate in `[0, n_f)` (`rem_euclid` is a libm `fmod` call; this is a few
    /// instructions that vectorise, and exact to rounding).
    #[inline(always)]
    fn coordinate(&self, delay_samples: f64) -> f64 {
        let x = delay_samples * self.to_fine;
        // A product, not a quotient (a division per point showed in the profile): where it
        // rounds across an integer the wraps below put `g` back into `[0, n_f)`.
        let mut g = x - (x * self.per_n_fine).floor() * self.n_fine;
        if g >= self.n_fine {
            g -= self.n_fine;
        }
        if g < 0.0 {
            g += self.n_fine;
        }
        g
    }
}

/// The fast path's rows for `pulses` in f64, before the conversion to `Complex<f32>` (for
/// tests at tolerances below f32's precision).
pub fn nufft_rows(
    scene: &Scene,
    apc_m: &[[f64; 3]],
    axes: super::AntennaAxes,
    sorted: &[Scatterer],
    pulses: &[usize],
    tolerance: f64,
) -> Vec<Vec<C64>> {
    let model = Model::new(scene);
    let cols = Columns::new(sorted);
    let n = model.grid.n_rg;
    let mut planner = FftPlanner::new();
    let plan = Nufft1::new(n, tolerance, &mut planner);
    let ifft = planner.plan_fft_inverse(n);
    pulses
        .par_iter()
        .map(|&k| {
            let mut ws = Workspace::new(&plan, &ifft);
            ws.pulse(&model, &plan, &ifft, &apc_m[k], axes.map(|a| &a[k]), &cols);
            ws.spectrum
        })
        .collect()
}

/// The slow reference for `pulses`: every scatterer of the main lobe (all of `scatterers`,
/// tested with `|u| ≤ 1`, no window), the spectrum `Σ_n c_n exp(−j2π m t_n / N)` summed term
/// by term ([`nufft::direct`]), then the same replica and IDFT. f64 rows.
pub fn direct_rows(
    scene: &Scene,
    apc_m: &[[f64; 3]],
    axes: super::AntennaAxes,
    scatterers: &[Scatterer],
    pulses: &[usize],
) -> Vec<Vec<C64>> {
    let model = Model::new(scene);
    let n = model.grid.n_rg;
    let ifft = FftPlanner::new().plan_fft_inverse(n);
    pulses
        .par_iter()
        .map(|&k| {
            let (x, c): (Vec<f64>, Vec<C64>) = scatterers
                .iter()
                .filter_map(|s| model.term(&apc_m[k], axes.map(|a| &a[k]), s))
                .map(|(coef, t)| (2.0 * PI * t / n as f64, coef))
                .unzip();
            let mut spectrum = nufft::direct(&x, &c, n);
            for (v, p) in spectrum.iter_mut().zip(&model.replica) {
                *v *= p;
            }
            ifft.process(&mut spectrum);
            spectrum
        })
        .collect()
}

/// Whether a scene's echo goes through this path: it has surfaces, or asks for it.
pub fn uses_nufft(scene: &Scene) -> bool {
    use crate::scene::surface::EchoMethod;
    match scene.echo.method {
        EchoMethod::Nufft => true,
        EchoMethod::Time => false,
        EchoMethod::Auto => !scene.surfaces.is_empty(),
    }
}
