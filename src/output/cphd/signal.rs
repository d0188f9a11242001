//! # The CPHD signal: raw echoes to compensated FX-domain phase history, and back
//!
//! CPHD's FX domain (CPHD 1.0.1 D&I §2, §4) holds, per vector, the signal as a function of
//! transmit frequency `fx`, after the phase of the SRP's echo has been removed. A point
//! scatterer whose time of arrival exceeds the SRP's by `ΔTOA` has, with `Global/SGN = −1`,
//! `s(fx) = A · exp(−j 2π fx ΔTOA)`.
//!
//! sarmoco's `raw.npy` is the baseband echo of MODEL.md §3 before range compression: pulse `k`,
//! sample `j` at fast time `τ_j = τ0 + j / fs`, demodulated by `exp(−j2π f0 t)`. A target at
//! delay `τd` gives `p(τ − τd) exp(−j2π f0 τd)` with `p(τ) = exp(jπ Kr τ²)`, `|τ| ≤ Tp/2`.
//! Vector `k` of the CPHD is, for FFT bin `m` at baseband frequency `f_m` (wrapped to
//! `[−fs/2, fs/2)`, [`crate::numerics::fft::bin_frequency_hz`]) inside the band:
//!
//! ```text
//! X_k[m] = Σ_j raw[k, j] exp(−j2π m j / N)                      (unnormalised FFT, N = n_rg)
//! s_k(f_m) = X_k[m] / P[m] · exp(+j2π ((f0 + f_m) τ_srp(k) − f_m τ0))
//! ```
//!
//! - **The reference waveform** `P` is the FFT of the transmitted chirp sampled on the echo's
//!   own clock and centred on index 0: `p[i mod N] = exp(jπ Kr (i/fs)²)` for every integer `i`
//!   with `|i/fs| ≤ Tp/2` (the replica of range compression, MODEL.md §7 step 1). Dividing by
//!   it (`conj(P)/|P|²`, the equalised matched filter without a window) leaves
//!   `X_k[m] / P[m] = exp(−j2π f_m (τd − τ0)) exp(−j2π f0 τd)`: a unit-gain, range-compressed
//!   spectrum whose point response is the uniform sinc. The processor applies its own weighting.
//! - **Compensation to the SRP:** `τ_srp(k) = (|TxPos − SRPPos| + |RcvPos − SRPPos|) / c`, from
//!   the PVP positions as written (the navigation the file carries, [`super::pvp`]), so that
//!   `s_k(fx) = exp(−j2π fx (τd − τ_srp))`. The echo itself was made along the true track; a
//!   processor that believes the PVPs sees exactly the navigation error of that track.
//! - **Samples kept:** the bins `f_m = q · fs/N` with `|f_m| ≤ B/2`, in increasing frequency:
//!   `q = q_lo … q_hi`. So `SC0 = f0 + q_lo fs/N`, `SCSS = fs/N`, and `FX1`, `FX2` are the first
//!   and last sample's frequency. Outside the band the chirp has no energy to divide.
//! - **Precision:** the FFT and every phase in f64, rounded to `Complex<f32>` (CF8) once at the
//!   end, so a reader that repeats the transform in f64 agrees to float32 rounding.
//!
//! [`Compensation::uncompensate_row`] inverts the transform (zero outside the band) for `focus --cphd`; the
//! band-limited echo it returns focuses as `raw.npy` does, because range compression keeps the
//! same band. [`compensate_row_direct`] is the slow exact reference: the DFT summed per kept bin.
//!
//! ## References
//! - NGA.STND.0068-1_1.0.1, *CPHD Design & Implementation Description Document* (2018), §2
//!   (signal phase, SGN, ΔTOA) and §4 (FX-domain vectors, SC0/SCSS, FX1/FX2).
//! - Cumming & Wong, *Digital Processing of SAR Data* (2005), §3.4 (matched filtering in the
//!   frequency domain).

use crate::focus::range_compression::replica_taps;
use crate::scene::{DataGrid, Radar};
use num_complex::{Complex32, Complex64};
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

/// The FX samples kept of an `n_rg`-point range FFT (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FxGrid {
    pub n_rg: usize,
    /// Baseband bin number `q` (frequency `q · df`) of the first sample kept.
    pub q_lo: i64,
    pub n_samples: usize,
    pub df_hz: f64,
    pub carrier_hz: f64,
    pub fast_time_start_s: f64,
}

impl FxGrid {
    pub fn of(radar: &Radar, grid: &DataGrid) -> Self {
        let n = grid.n_rg;
        let df_hz = grid.sample_rate_hz / n as f64;
        let half = 0.5 * radar.bandwidth_hz / df_hz;
        // Bins of `[−N/2, N/2)` within ±B/2 (B < fs, so the band does not wrap).
        let q_lo = (-half).ceil().max(-((n / 2) as f64)) as i64;
        let q_hi = half.floor().min(((n - 1) / 2) as f64) as i64;
        Self {
            n_rg: n,
            q_lo,
            n_samples: (q_hi - q_lo + 1).max(0) as usize,
            df_hz,
            carrier_hz: radar.carrier_hz,
            fast_time_start_s: grid.fast_time_start_s,
        }
    }
    /// The FFT bin of sample `i`.
    pub fn bin(&self, i: usize) -> usize {
        (self.q_lo + i as i64).rem_euclid(self.n_rg as i64) as usize
    }
    /// Baseband frequency `f_m` of sample `i`.
    pub fn baseband_hz(&self, i: usize) -> f64 {
        (self.q_lo + i as i64) as f64 * self.df_hz
    }
    /// `SC0`: the transmit frequency of sample 0.
    pub fn sc0_hz(&self) -> f64 {
        self.carrier_hz + self.baseband_hz(0)
    }
    /// `FX2`: the transmit frequency of the last sample.
    pub fn fx2_hz(&self) -> f64 {
        self.carrier_hz + self.baseband_hz(self.n_samples - 1)
    }
}

/// `P`: the FFT of the replica `exp(jπ Kr τ²)`, `|τ| ≤ Tp/2`, centred on index 0, in f64.
pub fn reference_spectrum(radar: &Radar, grid: &DataGrid) -> Vec<Complex64> {
    let mut p = vec![Complex64::new(0.0, 0.0); grid.n_rg];
    for (idx, z) in replica_taps(radar, grid) {
        p[idx] += z;
    }
    FftPlanner::<f64>::new()
        .plan_fft_forward(grid.n_rg)
        .process(&mut p);
    p
}

/// The transform of the module docs for one data grid, planned once.
pub struct Compensation {
    pub fx: FxGrid,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// `P[bin(i)]` for every kept sample `i`.
    reference: Vec<Complex64>,
}

impl Compensation {
    pub fn new(radar: &Radar, grid: &DataGrid) -> Self {
        let fx = FxGrid::of(radar, grid);
        let p = reference_spectrum(radar, grid);
        let reference = (0..fx.n_samples).map(|i| p[fx.bin(i)]).collect();
        let mut planner = FftPlanner::<f64>::new();
        Self {
            fx,
            forward: planner.plan_fft_forward(grid.n_rg),
            inverse: planner.plan_fft_inverse(grid.n_rg),
            reference,
        }
    }

    /// `exp(+j2π ((f0 + f_m) τ_srp − f_m τ0))` for sample `i`.
    fn srp_phasor(&self, i: usize, toa_srp_s: f64) -> Complex64 {
        let f = self.fx.baseband_hz(i);
        let cycles = (self.fx.carrier_hz + f) * toa_srp_s - f * self.fx.fast_time_start_s;
        Complex64::from_polar(1.0, 2.0 * PI * cycles)
    }

    /// Vector `out` (`n_samples`) of the raw pulse `raw_row` (`n_rg`), compensated to an SRP
    /// whose two-way time of arrival is `toa_srp_s`.
    pub fn compensate_row(&self, raw_row: &[Complex32], toa_srp_s: f64, out: &mut [Complex32]) {
        let mut x: Vec<Complex64> = raw_row
            .iter()
            .map(|s| Complex64::new(s.re as f64, s.im as f64))
            .collect();
        self.forward.process(&mut x);
        for (i, o) in out.iter_mut().enumerate() {
            let v = x[self.fx.bin(i)] / self.reference[i] * self.srp_phasor(i, toa_srp_s);
            *o = Complex32::new(v.re as f32, v.im as f32);
        }
    }

    /// The inverse of [`Self::compensate_row`]: the band-limited raw pulse (`n_rg`) whose
    /// in-band spectrum the vector `signal` holds, zero outside the band.
    pub fn uncompensate_row(&self, signal: &[Complex32], toa_srp_s: f64, out: &mut [Complex32]) {
        let mut x = vec![Complex64::new(0.0, 0.0); self.fx.n_rg];
        for (i, s) in signal.iter().enumerate() {
            let s = Complex64::new(s.re as f64, s.im as f64);
            x[self.fx.bin(i)] = s * self.reference[i] / self.srp_phasor(i, toa_srp_s);
        }
        self.inverse.process(&mut x);
        // The inverse FFT is unnormalised: divide by N here.
        let scale = 1.0 / self.fx.n_rg as f64;
        for (o, v) in out.iter_mut().zip(&x) {
            *o = Complex32::new((v.re * scale) as f32, (v.im * scale) as f32);
        }
    }
}

/// The slow exact reference of [`Compensation::compensate_row`]: each kept bin's DFT summed
/// directly, `O(n_rg · n_samples)`, with the replica's spectrum summed directly too.
pub fn compensate_row_direct(
    radar: &Radar,
    grid: &DataGrid,
    raw_row: &[Complex32],
    toa_srp_s: f64,
) -> Vec<Complex64> {
    let fx = FxGrid::of(radar, grid);
    let (n, fs) = (grid.n_rg, grid.sample_rate_hz);
    let kr = radar.chirp_rate_hz_per_s();
    let half_tp = 0.5 * radar.pulse_len_s;
    let reach = (half_tp * fs).floor() as i64;
    (0..fx.n_samples)
        .map(|i| {
            let m = fx.bin(i) as f64;
            let dft: Complex64 = raw_row
                .iter()
                .enumerate()
                .map(|(j, s)| {
                    let w = Complex64::from_polar(1.0, -2.0 * PI * m * j as f64 / n as f64);
                    Complex64::new(s.re as f64, s.im as f64) * w
                })
                .sum();
            let p: Complex64 = (-reach..=reach)
                .filter(|ii| (*ii as f64 / fs).abs() <= half_tp)
                .map(|ii| {
                    let tau = ii as f64 / fs;
                    let idx = ii.rem_euclid(n as i64) as f64;
                    Complex64::from_polar(1.0, PI * kr * tau * tau - 2.0 * PI * m * idx / n as f64)
                })
                .sum();
            let f = fx.baseband_hz(i);
            let cycles = (fx.carrier_hz + f) * toa_srp_s - f * grid.fast_time_start_s;
            dft / p * Complex64::from_polar(1.0, 2.0 * PI * cycles)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::C_MPS;

    /// The ideal scene: only its radar and fast-time grid are used.
    fn small() -> crate::scene::Scene {
        crate::scene::load("ideal", &[]).expect("built in")
    }

    /// One point echo at delay `τd`, as MODEL.md §3 writes it (unit amplitude).
    fn point_echo(scene: &crate::scene::Scene, tau_d_s: f64) -> Vec<Complex32> {
        let g = scene.data_grid();
        let r = &scene.radar;
        (0..g.n_rg)
            .map(|j| {
                let tau = g.fast_time_start_s + j as f64 / g.sample_rate_hz - tau_d_s;
                if tau.abs() > 0.5 * r.pulse_len_s {
                    return Complex32::new(0.0, 0.0);
                }
                let phase =
                    PI * r.chirp_rate_hz_per_s() * tau * tau - 2.0 * PI * r.carrier_hz * tau_d_s;
                let z = Complex64::from_polar(1.0, phase);
                Complex32::new(z.re as f32, z.im as f32)
            })
            .collect()
    }

    #[test]
    fn the_fast_transform_is_the_direct_dft_to_float32_rounding() {
        let scene = small();
        let g = scene.data_grid();
        let comp = Compensation::new(&scene.radar, &g);
        let tau_d = 2.0 * 10_003.7 / C_MPS;
        let raw = point_echo(&scene, tau_d);
        let toa_srp = 2.0 * 10_000.0 / C_MPS;
        let mut fast = vec![Complex32::new(0.0, 0.0); comp.fx.n_samples];
        comp.compensate_row(&raw, toa_srp, &mut fast);
        let slow = compensate_row_direct(&scene.radar, &g, &raw, toa_srp);
        // The direct DFT sums N terms in f64: its own error is ~N·1e-16, far below f32's 2^-24.
        let worst = fast
            .iter()
            .zip(&slow)
            .map(|(a, b)| (Complex64::new(a.re as f64, a.im as f64) - b).norm() / b.norm())
            .fold(0.0, f64::max);
        assert!(
            worst < 2.0f64.powi(-23),
            "fast vs direct: worst relative difference {worst:e}, bound 2^-23"
        );
    }

    #[test]
    fn a_point_echo_becomes_the_phase_ramp_of_its_delta_toa_and_inverts() {
        let scene = small();
        let g = scene.data_grid();
        let comp = Compensation::new(&scene.radar, &g);
        // On sample 700: the echo is the replica's samples delayed by 700, so that the
        // division by the replica's spectrum is exact (at a fractional delay the chirp's end
        // samples differ). The carrier phase is MODEL.md §3's.
        let tau_d = g.fast_time_start_s + 700.0 / g.sample_rate_hz;
        let r = &scene.radar;
        let half = (0.5 * r.pulse_len_s * g.sample_rate_hz).floor() as i64;
        let carrier = Complex64::from_polar(1.0, -2.0 * PI * r.carrier_hz * tau_d);
        let mut raw = vec![Complex32::new(0.0, 0.0); g.n_rg];
        for i in -half..=half {
            let tau = i as f64 / g.sample_rate_hz;
            let z = Complex64::from_polar(1.0, PI * r.chirp_rate_hz_per_s() * tau * tau) * carrier;
            raw[(700 + i) as usize] = Complex32::new(z.re as f32, z.im as f32);
        }
        let toa_srp = tau_d - 3.0e-7;
        let mut s = vec![Complex32::new(0.0, 0.0); comp.fx.n_samples];
        comp.compensate_row(&raw, toa_srp, &mut s);
        let mut worst = 0.0f64;
        for (i, v) in s.iter().enumerate() {
            let fx = comp.fx.sc0_hz() + i as f64 * comp.fx.df_hz;
            let want = Complex64::from_polar(1.0, -2.0 * PI * fx * (tau_d - toa_srp));
            worst = worst.max((Complex64::new(v.re as f64, v.im as f64) - want).norm());
        }
        // The echo's samples are f32: 2^-24 each, summed over 900 chirp samples and divided by
        // |P| ≥ ~15 at the band edge.
        assert!(
            worst < 1e-5,
            "|s(fx) − exp(−j2π fx ΔTOA)| = {worst:e}, bound 1e-5"
        );
        let mut back = vec![Complex32::new(0.0, 0.0); g.n_rg];
        comp.uncompensate_row(&s, toa_srp, &mut back);
        // Band-limited: the round trip keeps the in-band spectrum, so compress again and compare.
        let mut again = vec![Complex32::new(0.0, 0.0); comp.fx.n_samples];
        comp.compensate_row(&back, toa_srp, &mut again);
        let rt = s
            .iter()
            .zip(&again)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0f32, f32::max);
        assert!(rt < 1e-5, "round trip through the raw domain: {rt:e}");
        assert!(comp.fx.sc0_hz() >= scene.radar.carrier_hz - 0.5 * scene.radar.bandwidth_hz);
        assert!(comp.fx.fx2_hz() <= scene.radar.carrier_hz + 0.5 * scene.radar.bandwidth_hz);
    }
}
