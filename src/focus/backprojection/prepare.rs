//! # One region's data: the pulses that see it, upsampled over its range window
//!
//! Parent module doc, "Range data" and "Region": for each region, the pulses whose lead may
//! reach its pixels, each range-compressed pulse upsampled 8× (`super::upsample`) over the
//! fast-time window of its nearest and farthest pixel from those pulses, plus two original
//! samples for the interpolators' neighbours. On a DEM the window is widened by twice the
//! estimated track's largest deviation (`super::terrain`).
//!
//! The spectra are read out of the column-major data a block of [`PREPARE_PULSES`] at a time
//! into a buffer each worker keeps, and the window's array is the previous region's where it
//! is large enough (the upsampler writes every sample), so that no fresh array of the region's
//! size has its pages cleared by the kernel on every region.
//!
//! [`Projector::plan`] is the same without the upsampling, and [`Projector::upsample_into`]
//! upsamples any run of pulses over a plan's window: FFBP upsamples each subaperture's pulses
//! itself (`ffbp`, "Range data").

use super::{Projector, Region, UPSAMPLE};
use crate::numerics::fft::transpose_columns;
use crate::scene::C_MPS;
use num_complex::Complex32;
use rayon::prelude::*;

/// The largest `|f_s| / n` of the bins flagged in band (`RangeSpectrum::in_band`; the others
/// are zero): the band [`upsample::Upsampler::band_limited`] designs for.
pub(super) fn largest_band(in_band: &[bool]) -> f64 {
    let n = in_band.len();
    in_band
        .iter()
        .enumerate()
        .filter(|(_, b)| **b)
        .map(|(f, _)| {
            let fs = if f < n / 2 {
                f as f64
            } else {
                n as f64 - f as f64
            };
            fs / n as f64
        })
        .fold(0.0, f64::max)
}

/// Pulses per worker task of [`Projector::prepare`]: the spectra of a block are transposed
/// together (the column-major data's blocks, `numerics::fft::BLOCK_ROWS`).
const PREPARE_PULSES: usize = crate::numerics::fft::BLOCK_ROWS;

/// One region's share of the data: the pulses that may see it, upsampled, over the fast-time
/// window its pixels need.
#[derive(Clone)]
pub(crate) struct Prepared {
    /// Pulses `p0..p1` of the track.
    pub(crate) p0: usize,
    pub(crate) p1: usize,
    /// Upsampled samples per pulse kept, from upsampled sample `s_lo`.
    pub(crate) window_len: usize,
    pub(crate) s_lo: usize,
    /// `[pulse − p0][window]`, the compressed pulses upsampled by [`UPSAMPLE`].
    pub(crate) pulses: Vec<Complex32>,
    /// Ground coordinate `y` of each region column (`None` inside the nadir), on `z = 0`.
    pub(crate) ground: Vec<Option<f64>>,
    /// With a DEM that is not flat: each region pixel's point `[y, z]` on the DEM
    /// (`[row][col]`, [`terrain`]); `None` on flat ground, where [`Self::ground`] holds.
    pub(crate) terrain: Option<Vec<Option<[f64; 2]>>>,
    /// Columns per region row.
    pub(crate) width: usize,
    /// `sqrt(K_a(r_j)) / PRF` per region column (module doc, "Scale").
    pub(crate) col_scale: Vec<f64>,
}

/// What one thread needs to upsample pulses into a window ([`Projector::upsample_into`]): the
/// upsampler's buffers and the spectra transposed out of the column-major data.
pub(crate) type UpsampleWork = (super::upsample::UpsampleScratch, Vec<Complex32>);

impl Projector<'_> {
    /// The pulses that may see `region`, upsampled over the fast-time window its pixels need;
    /// `None` when no pulse or no sample does. `recycled` is a previous region's
    /// [`Prepared::pulses`], whose allocation is reused (left empty).
    pub(super) fn prepare(
        &self,
        region: &Region,
        recycled: &mut Vec<Complex32>,
    ) -> Option<Prepared> {
        let mut prepared = self.plan(region)?;
        // Upsampled compressed pulses p0..p1, the window s_lo..s_hi of each. The spectra are
        // transposed out of the column-major data a block of pulses at a time, into a buffer
        // each worker keeps, rather than all at once: the whole region's spectra would be a
        // fresh array larger than the upsampled windows (24 MB on the default chip), whose
        // pages the kernel must clear. The windows' own array is the previous region's where
        // it is large enough: the upsampler writes every sample, so it is not cleared first.
        let window_len = prepared.window_len;
        let len = (prepared.p1 - prepared.p0) * window_len;
        let mut pulses = std::mem::take(recycled);
        if pulses.capacity() >= len {
            pulses.resize(len, Complex32::new(0.0, 0.0));
        } else {
            pulses = zeroed_samples(len);
        }
        let p0 = prepared.p0;
        let plan = &prepared;
        pulses
            .par_chunks_mut(PREPARE_PULSES * window_len)
            .enumerate()
            .for_each_init(
                || self.upsample_work(),
                |work, (b, dst)| {
                    let q0 = p0 + b * PREPARE_PULSES;
                    self.upsample_into(plan, q0, dst, work);
                },
            );
        prepared.pulses = pulses;
        Some(prepared)
    }

    /// A buffer set for [`Self::upsample_into`].
    pub(crate) fn upsample_work(&self) -> UpsampleWork {
        (self.upsampler.scratch(), Vec::new())
    }

    /// Upsamples pulses `q0..q0 + dst.len() / window_len` over `plan`'s window into `dst`,
    /// `[pulse − q0][window]` (`plan` from [`Self::plan`]: only its window is used).
    pub(crate) fn upsample_into(
        &self,
        plan: &Prepared,
        q0: usize,
        dst: &mut [Complex32],
        (work, rows): &mut UpsampleWork,
    ) {
        let (n_rg, n_az) = (self.spectrum.grid.n_rg, self.spectrum.grid.n_az);
        let window_len = plan.window_len;
        let q1 = q0 + dst.len() / window_len;
        rows.resize((q1 - q0) * n_rg, Complex32::new(0.0, 0.0));
        transpose_columns(&self.spectrum.data, rows, n_rg, n_az, q0..q1);
        for (i, d) in dst.chunks_mut(window_len).enumerate() {
            self.upsampler
                .window(&rows[i * n_rg..(i + 1) * n_rg], plan.s_lo, d, work);
        }
    }

    /// [`Self::prepare`] without the upsampling: the pulses that may see `region`, the
    /// fast-time window its pixels need, its columns' ground and scale; [`Prepared::pulses`]
    /// is left empty (FFBP upsamples each subaperture's pulses as it forms it, `ffbp`).
    pub(crate) fn plan(&self, region: &Region) -> Option<Prepared> {
        let (x0, x1) = (self.x_m(region.rows.start), self.x_m(region.rows.end - 1));
        let ground: Vec<Option<f64>> = region
            .cols
            .clone()
            .map(|j| self.ground_m(self.r_m(j)))
            .collect();
        let valid: Vec<f64> = ground.iter().flatten().copied().collect();
        let (&y0, &y1) = (valid.first()?, valid.last()?);
        // Pulses that may see some pixel of the region.
        let sees = |p: &usize| {
            let x = self.track_m[*p][0];
            x >= x0 - self.leads_m.1 && x <= x1 - self.leads_m.0
        };
        let n_az = self.spectrum.grid.n_az;
        let p0 = (0..n_az).find(sees)?;
        let p1 = (0..n_az).rev().find(sees).unwrap_or(p0) + 1;

        // Fast-time window in the upsampled samples: the nearest and farthest pixel over
        // those pulses, plus two original samples for the interpolators' neighbours.
        let (mut r_min, mut r_max) = (f64::INFINITY, 0.0f64);
        for apc in &self.track_m[p0..p1] {
            let dist = |x: f64, y: f64| {
                ((x - apc[0]).powi(2) + (y - apc[1]).powi(2) + apc[2].powi(2)).sqrt()
            };
            r_min = r_min.min(dist(apc[0].clamp(x0, x1), y0.max(apc[1].min(y1))));
            let far_x = if (apc[0] - x0).abs() > (apc[0] - x1).abs() {
                x0
            } else {
                x1
            };
            r_max = r_max.max(dist(far_x, y1)).max(dist(far_x, y0));
        }
        // On a DEM, pixels sit off the plane z = 0 at the same nominal ranges; from the
        // estimated track their ranges differ by at most twice its deviation (`terrain`).
        let terrain = (!self.dem.is_flat()).then(|| self.terrain_points(region));
        if terrain.is_some() {
            let slack_m = 2.0 * self.largest_deviation_m(p0..p1);
            r_min -= slack_m;
            r_max += slack_m;
        }
        let to_sample =
            |r: f64| (2.0 * r / C_MPS - self.fast_time_start_s) * self.upsampled_rate_hz;
        let n_up = self.spectrum.grid.n_rg * UPSAMPLE;
        let s_lo = ((to_sample(r_min).floor() as isize) - 2 * UPSAMPLE as isize).max(0) as usize;
        let s_hi =
            ((to_sample(r_max).ceil() as isize + 2 * UPSAMPLE as isize).max(0) as usize).min(n_up);
        if s_lo >= s_hi {
            return None;
        }
        let col_scale = region
            .cols
            .clone()
            .map(|j| {
                let ka = 2.0 * self.speed_mps.powi(2) / (self.wavelength_m * self.r_m(j));
                ka.sqrt() / self.prf_hz
            })
            .collect();
        Some(Prepared {
            p0,
            p1,
            window_len: s_hi - s_lo,
            s_lo,
            pulses: Vec::new(),
            ground,
            terrain,
            width: region.cols.len(),
            col_scale,
        })
    }
}

/// `n` zero samples from the allocator's zeroed pages, not written by this thread: the
/// upsampled window of a `full` row block is some 2·10⁸ bytes, and `vec![Complex32::ZERO; n]`
/// writes them all on one core before the parallel upsampling overwrites every sample
/// (perf of `run paper --strategies truth/ffbp --set processing.bp_region=full`: 9 % of the
/// run). `vec![0.0f32; 2n]` asks for zeroed memory instead (`calloc`), whose pages are
/// cleared as the workers first touch them.
fn zeroed_samples(n: usize) -> Vec<Complex32> {
    let floats = vec![0.0f32; 2 * n];
    if floats.capacity() != 2 * n {
        return vec![Complex32::new(0.0, 0.0); n];
    }
    let mut floats = std::mem::ManuallyDrop::new(floats);
    // SAFETY: `Complex32` is `repr(C)` `{re: f32, im: f32}`: the same alignment as `f32` and
    // twice its size, so `2n` zero floats (capacity exactly `2n`, checked) are `n` zero
    // samples, and the allocation's layout (`8n` bytes, align 4) is the one `Vec<Complex32>`
    // of capacity `n` frees.
    unsafe { Vec::from_raw_parts(floats.as_mut_ptr() as *mut Complex32, n, n) }
}
