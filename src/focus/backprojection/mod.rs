//! # Time-domain backprojection
//!
//! The exact reference focuser of MODEL.md §7: every pixel of the zero-Doppler grid is the
//! coherent sum, over the pulses whose main lobe sees it, of the range-compressed pulse read
//! at the pixel's exact two-way delay along the strategy's **estimated** track, times the
//! conjugate carrier phase (the time-domain matched filter, slow but exact):
//!
//! `I(x_k, r_j) = S(r_j) Σ_p w_p · s_p(2 R_p / c) · exp(+j4π f0 R_p / c)`,
//! `R_p = |P̂(t_p) − X(x_k, r_j)|`, computed in f64 (MODEL.md §2).
//!
//! No MoCo approximation is made: the track enters only through `R_p`, so the two-step
//! residual `dy sin θ · φ²/2` of MODEL.md §6 does not exist here.
//!
//! **Grid.** The pixels are the range-Doppler output's (MODEL.md §2): row `k` at
//! `x = v k / PRF`, columns `j` the swath's range bins of [`super::range_doppler::swath_columns`]
//! at spacing `c / (2 fs)`, so the same quality code scores both. Pixel `(k, j)` is the
//! ground point `X = (v k / PRF, sqrt(r_j² − H²), 0)`, at zero Doppler and slant range `r_j` from
//! the nominal track; the ground plane `z = 0` is the one the second-order MoCo assumes too.
//!
//! **Range data.** Each pulse's range spectrum is zero-padded to `UPSAMPLE = 8` times its
//! length and inverse transformed (scaled `1 / n_rg`, so that every 8th sample is a fast-time
//! sample of `range_compression::to_fast_time`). The data are baseband and the range
//! filter is zero outside `|f_τ| ≤ B/2`, so the zeros go in at Nyquist, the spectral minimum.
//! The pixel's delay is then read from the 8× data by an [`Interpolation`]:
//! - **cubic Lagrange** (four taps, the default of both paths). For a tone at `ν` cycles per
//!   upsampled sample the error at fractional offset `a` is `|(a+1)a(a−1)(a−2)| (2πν)⁴ / 24`
//!   to leading order, largest at `a = ½`: `(9/16)(2πν)⁴/24`. At the band edge
//!   `ν = B / (2 · 8 fs)` (0.052 for the default scene) that is −71.4 dB; the test
//!   `cubic_interpolation_on_8x_data_meets_its_error_bound` measures it.
//! - **linear** (two taps, the only one before issue 23, kept in the reference path): gain
//!   `≈ exp(j2πνa) (1 − (2πν)² a(1 − a)/2)`, worst error `(πν)²/2 = −37.5 dB` at the band edge
//!   (at `a = ½`), mean gain loss over offsets `(2πν)²/12`, below 0.03 dB averaged over a
//!   uniform band; the part that changes from pulse to pulse is under −48 dB and adds
//!   incoherently across the aperture (`linear_interpolation_on_8x_data_meets_its_error_bound`).
//!
//! **Two paths.** [`focus`] runs the fast path ([`fast`]: tiles of pixels, f32 offsets from
//! f64 tile centres, vectorised over pixels); [`focus_reference`] runs the slow exact one
//! ([`reference`](mod@reference): one pixel-pulse at a time, every range and phase in f64,
//! libm `sin_cos`), which the tests compare the fast path against. Both share this module's
//! grid, regions and weights, so they differ in the sums and in the range upsampling: the
//! reference upsamples by the exact transforms, the fast path (and FFBP) by
//! [`upsample::Upsampler::band_limited`]'s FIR interpolator where the range band allows
//! (design error −90 dB). On every chip of `ideal`, `paper` and `terrain` the two differ by
//! −89.6 to −93.5 dB relative L2 (both cubic); the fast image differs from the linear one of
//! before issue 23 by −48.0 dB, that interpolator's own error
//! (`tests/backprojection_fast.rs`).
//!
//! **Factorised.** [`focus_ffbp`] forms the same grid, regions, weights and scale by fast
//! factorised backprojection ([`ffbp`]: recursive subaperture merging, azimuth-only
//! interpolation of demodulated subimages), compared with [`focus`] in `tests/ffbp.rs`.
//!
//! **Weights.** The data already carry the two-way pattern `G(u)`. A pulse contributes if
//! `|u| ≤ 1`, `u = La sin φ / λ`, `sin φ = (x_pixel − x_apc) / R`: the processed Doppler band
//! `|f| ≤ 2v/La` of the range-Doppler focuser, pulse `p` mapping to `f = 2 v sin φ / λ`. It is
//! weighted by `W_a(f / B_a) = W_a(u / 2)`, the azimuth window the RDA applies in Doppler, times
//! `cos^{3/2} φ`: the RDA's stationary-phase spectrum has the amplitude `1 / sqrt(|dφ/dt|)`
//! and `df = K_a cos³φ dt`, so an unweighted sum over pulses would weight the band by an extra
//! `cos^{−3/2} φ` relative to the RDA's; the factor `cos^{3/2} φ` removes it (`1 − 10⁻³` at
//! the band edge: it matters only for exact agreement).
//!
//! **Squint** (`radar.squint_deg`): `u = (La/λ)(sin φ − sin θ_sq)` about the squinted beam
//! centre and `W_a(u/2)` centred on the centroid; which pulses see which pixels, and with
//! what weight, is decided in one place (`Projector::beam_u` and its neighbours).
//!
//! **Body-fixed antenna** (`radar.antenna_steering = "body"`, echo.rs "Body-fixed antenna"):
//! [`focus_pointed`] takes the antenna's axis `â_p` at each pulse as the strategy believes it
//! (the body x axis turned by the strategy's **own** attitude estimate,
//! `fusion::lever_arm`; never the truth but for `truth`), and every pixel-pulse pair takes
//! `u = (La/λ)(ŝ · â_p − sin θ_sq)` with `ŝ` the unit line of sight from the estimated APC to
//! the pixel: exactly the echo's pattern, so `|u| ≤ 1` selects the pulses the beam really
//! lit when the attitude estimate is right. The leads that pre-select pulses are the lobe's
//! widened by the attitude bound (`Scene::lobe_sine_span`), conservative. The fast kernels'
//! `u` is a function of the lead and range alone; rather than reach into them, a pointed
//! image runs the slow exact path ([`reference`](mod@reference), cubic), so it is exact by
//! construction and slower (4.7×, "Cost").
//!
//! **Scale.** The sum over pulses is `PRF` times a slow-time integral; the RDA's azimuth
//! compression gives, by stationary phase, `sqrt(K_a)` times the same integral, `K_a = 2 v² /
//! (λ r)` the azimuth FM rate at range `r`. Hence `S(r_j) = sqrt(K_a(r_j)) / PRF`, with `v` the
//! nominal speed: a target of amplitude σ has the same `peak_db` in both images (to a few
//! hundredths of a dB). The peak **phase** is zero at the target for BP (the carrier term is
//! exactly removed); the RDA's stationary-phase constant `−π/4` is compensated in
//! [`super::range_doppler`], so the two agree. At a pixel off the target both carry the same phase
//! `4π (r_j − R0) / λ` of the zero-Doppler grid.
//!
//! **Region.** `processing.bp_region = "chips"` (the default) forms only a rectangle about each
//! [`ChipCentre`] it is given and leaves the other pixels zero; `"full"` forms the whole grid,
//! in blocks of rows so that the upsampled data in memory stay bounded (FFBP holds no block's
//! upsampled data, `ffbp`, and takes longer blocks). The centres are the
//! caller's: `pipeline::form_image` takes them from the range-Doppler image it forms first
//! along the **same estimated track**, where the scorer's own peak search finds each target.
//! The focuser never sees a target, so what the truth says cannot decide which pixels it
//! forms (issue 15: with `imu/bp` the IMU's velocity drift moves late targets by 38 m).
//!
//! **Chip size.** The half-sizes are `± bp_chip_azimuth_m × ± bp_chip_range_m`, each raised to
//! at least `(chip_size / 2 + CHIP_MARGIN_SAMPLES)` grid spacings ([`chip_half_sizes_m`]): the
//! scorer cuts `chip_size` samples about the peak it finds (`chip_size / 2` before it,
//! `chip_size / 2 − 1` after), and the margin lets the backprojected peak fall a sample or two
//! from the range-Doppler peak that placed the chip without cutting the scorer's chip. At the
//! default grid (0.25 m × 0.833 m, `chip_size` 64) the floor is 8.5 m × 28.3 m, so the default
//! 40 m × 20 m chips form 40 m × 28.3 m: 321 × 70 pixels each, against 321 × 51 for
//! 40 m × 20 m (+37 %).
//!
//! **Cost.** `O(pixels × pulses in the aperture)`: about `2 r λ / (La · v/PRF)` pulses per
//! pixel (2100 at 10 km for the default scene); the seven default chips of `paper.toml` are
//! 3.28·10⁸ pixel-pulse pairs. The pairs actually summed (`|u| ≤ 1`) are counted and reported
//! as `timings_s.bp_pixel_pulses`, the seconds as `timings_s.bp_focus`. Measured on one
//! thread of the shared two-core machine (`cargo run --release --example bp_throughput`,
//! one `ideal` chip, upsampling included, machine idle): the fast path 2.5·10⁸ pairs per
//! CPU-second, the reference 2.6·10⁷, 9.6× slower (README, "Backprojection").
//!
//! Assumptions: stop and go; targets on the ground plane `z = 0` (a target above it is imaged
//! with a small, motion-dependent error); the estimated track's `x` is the along-track
//! coordinate of the APC at each pulse (no monotonicity is assumed).
//!
//! ## References
//! - Cumming & Wong, *Digital Processing of SAR Data* (2005), §3.3 (stationary phase), ch. 6
//!   (the RDA this is checked against).
//! - MODEL.md §2, §6, §7.

use super::range_compression::RangeSpectrum;
use super::range_doppler::swath_columns;
use super::{ImageGrid, Slc};
use crate::scene::{BpRegion, C_MPS, Scene};
use num_complex::Complex32;
use rustfft::FftPlanner;
use std::f64::consts::PI;
use std::ops::Range;

mod beam;
pub mod fast;
mod fast_avx2;
mod fast_avx512;
mod fast_pulses;
pub mod ffbp;
mod prepare;
pub(crate) use prepare::Prepared;
pub mod reference;
pub mod terrain;
pub mod upsample;
pub use beam::focus_pointed;
pub use upsample::upsample_pulse;

/// Range upsampling factor of the compressed pulses before interpolation.
pub const UPSAMPLE: usize = 8;
/// Rows per block in the `full` region: bounds the upsampled data held at once (about
/// `(rows + aperture) × swath samples × 8` complex values, ~210 MB for the default scene).
/// Each block upsamples the pulses of its rows and of an aperture beside them, and FFBP's
/// subimages cover a block plus an interpolation margin of about 100 m each side, so longer
/// blocks repeat less: 4096 rows (1024 m) cut FFBP's stage-0 pairs on the whole `paper` grid
/// by a third against 1024 rows (README, "Backprojection", the `/ffbp` cost). FFBP now takes
/// [`FFBP_BLOCK_ROWS`].
const FULL_BLOCK_ROWS: usize = 4096;
/// Rows per block of the `full` region for FFBP, which holds no upsampled data for a block
/// (its subapertures upsample their own pulses, `ffbp`, "Range data"): its memory is the
/// subimages' and the block's output, and each block repeats its subimages' interpolation
/// margins and upsamples an aperture's pulses at each end again. `paper`'s 18 000 rows are one
/// block: 15 % fewer stage-0 pixel-pulses computed than in 4096-row blocks (5.48·10⁸ against
/// 6.39·10⁸, counted once in `fast::add_pulses`, not kept) and each pulse upsampled once
/// instead of 1.4 times, in some 590 MB for the whole run (`/usr/bin/time`; the `truth`
/// range-Doppler run takes 573 MB).
const FFBP_BLOCK_ROWS: usize = 32_768;
/// Entries of the azimuth weight table over `u ∈ [−1, 1]`.
const WEIGHT_TABLE: usize = 4096;

/// Linear interpolation of `data` at fractional index `pos`; zero outside the samples.
#[inline]
pub fn interpolate_linear(data: &[Complex32], pos: f64) -> Complex32 {
    if pos.is_nan() || pos < 0.0 {
        return Complex32::new(0.0, 0.0);
    }
    let i = pos as usize;
    if i + 1 >= data.len() {
        return Complex32::new(0.0, 0.0);
    }
    let a = (pos - i as f64) as f32;
    data[i] * (1.0 - a) + data[i + 1] * a
}

/// How the reference path reads a pulse between its upsampled samples (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Two taps, as before issue 23.
    Linear,
    /// Four-tap Lagrange (taps at −1, 0, 1, 2 about the sample below), as the fast path.
    Cubic,
}

/// Cubic Lagrange interpolation of `data` at fractional index `pos` (f64 weights); zero
/// where a tap falls outside the samples.
#[inline]
pub fn interpolate_cubic(data: &[Complex32], pos: f64) -> Complex32 {
    if pos.is_nan() || pos < 1.0 {
        return Complex32::new(0.0, 0.0);
    }
    let i = pos as usize;
    if i + 2 >= data.len() {
        return Complex32::new(0.0, 0.0);
    }
    let a = pos - i as f64;
    let (am1, am2, ap1) = (a - 1.0, a - 2.0, a + 1.0);
    let c = [
        -a * am1 * am2 / 6.0,
        ap1 * am1 * am2 / 2.0,
        -ap1 * a * am2 / 2.0,
        ap1 * a * am1 / 6.0,
    ];
    let mut re = 0.0f64;
    let mut im = 0.0f64;
    for (k, w) in c.iter().enumerate() {
        let s = data[i + k - 1];
        re += w * s.re as f64;
        im += w * s.im as f64;
    }
    Complex32::new(re as f32, im as f32)
}

/// A rectangle of the output grid: rows (azimuth) and columns (range) of the image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Region {
    pub rows: Range<usize>,
    pub cols: Range<usize>,
}

/// Where a chip is centred on the zero-Doppler grid. The caller finds it in an image of its
/// own (see the module doc); the focuser reads nothing else about where targets are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChipCentre {
    /// Along-track position, m (the grid's azimuth axis).
    pub azimuth_m: f64,
    /// Slant range from the nominal track, m.
    pub slant_range_m: f64,
}

/// Grid samples added to the scorer's half chip on each side: one because the backprojected
/// peak's brightest sample may be the neighbour of the range-Doppler one that centred the chip
/// (their sub-sample peaks agree to a fraction of a cell, but can fall either side of a
/// sample), one more because a defocused main lobe places its brightest sample less sharply
/// (on the paper scene with `imu` the two peaks differ by at most 0.4 azimuth and 0.03 range
/// cells).
pub const CHIP_MARGIN_SAMPLES: usize = 2;

/// The half-sizes (azimuth m, range m) of a chip on `grid`: the scene's `bp_chip_azimuth_m`
/// and `bp_chip_range_m`, each raised to at least the scorer's half chip plus the margin,
/// `(chip_size / 2 + CHIP_MARGIN_SAMPLES)` grid spacings.
pub fn chip_half_sizes_m(scene: &Scene, grid: &ImageGrid) -> (f64, f64) {
    let floor_samples = (scene.processing.chip_size / 2 + CHIP_MARGIN_SAMPLES) as f64;
    (
        scene
            .processing
            .bp_chip_azimuth_m
            .max(floor_samples * grid.azimuth_spacing_m),
        scene
            .processing
            .bp_chip_range_m
            .max(floor_samples * grid.range_spacing_m),
    )
}

/// The rectangles that `scene.processing.bp_region` asks for on `grid`: one per chip centre
/// (`chips`, half-sizes [`chip_half_sizes_m`], clipped to the grid; empty ones dropped) or
/// row blocks of the whole grid (`full`, the centres unused).
pub fn regions(scene: &Scene, grid: &ImageGrid, centres: &[ChipCentre]) -> Vec<Region> {
    regions_in_blocks(scene, grid, centres, FULL_BLOCK_ROWS)
}

/// [`regions`] with `full` cut into blocks of at most `block_rows` rows.
fn regions_in_blocks(
    scene: &Scene,
    grid: &ImageGrid,
    centres: &[ChipCentre],
    block_rows: usize,
) -> Vec<Region> {
    match scene.processing.bp_region {
        BpRegion::Full => (0..grid.n_az)
            .step_by(block_rows)
            .map(|k0| Region {
                rows: k0..(k0 + block_rows).min(grid.n_az),
                cols: 0..grid.n_rg,
            })
            .collect(),
        BpRegion::Chips => {
            let (half_az_m, half_rg_m) = chip_half_sizes_m(scene, grid);
            let span = |centre: f64, half: f64, origin: f64, spacing: f64, n: usize| {
                let lo = ((centre - half - origin) / spacing).floor().max(0.0) as usize;
                let hi = (((centre + half - origin) / spacing).ceil() + 1.0).max(0.0) as usize;
                lo.min(n)..hi.min(n)
            };
            centres
                .iter()
                .map(|c| Region {
                    rows: span(
                        c.azimuth_m,
                        half_az_m,
                        grid.azimuth_origin_m,
                        grid.azimuth_spacing_m,
                        grid.n_az,
                    ),
                    cols: span(
                        c.slant_range_m,
                        half_rg_m,
                        grid.range_origin_m,
                        grid.range_spacing_m,
                        grid.n_rg,
                    ),
                })
                .filter(|r| !r.rows.is_empty() && !r.cols.is_empty())
                .collect()
        }
    }
}

/// The image grid of [`focus`]: the range-Doppler output's, the pulses' rows and the swath's
/// range columns of [`swath_columns`] (MODEL.md §2).
pub fn output_grid(spectrum: &RangeSpectrum, scene: &Scene) -> ImageGrid {
    let data_grid = spectrum.grid;
    let (first, last) = swath_columns(
        scene,
        data_grid.n_rg,
        data_grid.fast_time_start_s,
        data_grid.sample_rate_hz,
    );
    ImageGrid {
        n_az: data_grid.n_az,
        n_rg: last - first + 1,
        azimuth_origin_m: 0.0,
        azimuth_spacing_m: scene.platform.speed_mps / data_grid.prf_hz,
        range_origin_m: data_grid.slant_range_m(first as f64),
        range_spacing_m: data_grid.range_spacing_m(),
    }
}

/// Focuses range spectra by backprojection along `track_m` (one estimated APC per pulse) onto
/// the range-Doppler output grid ([`output_grid`]), in chips about `centres` or over the whole
/// grid as `processing.bp_region` says; see the module doc for the weights, scale and phase.
/// The fast path ([`fast`]).
pub fn focus(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    track_m: &[[f64; 3]],
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
) -> Result<Slc, String> {
    focus_counted(spectrum, scene, track_m, centres, planner).map(|(slc, _)| slc)
}

/// [`focus`], and the number of pixel-pulse pairs it summed (those with `|u| ≤ 1`).
pub fn focus_counted(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    track_m: &[[f64; 3]],
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
) -> Result<(Slc, u64), String> {
    focus_with(spectrum, scene, track_m, centres, planner, Path::Fast)
}

/// The image of [`focus`] formed by fast factorised backprojection ([`ffbp`]) with `settings`,
/// and the stage-0 pixel-pulse pairs it summed.
pub fn focus_ffbp(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    track_m: &[[f64; 3]],
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
    settings: &ffbp::FfbpSettings,
) -> Result<(Slc, u64), String> {
    focus_with(
        spectrum,
        scene,
        track_m,
        centres,
        planner,
        Path::Ffbp(*settings, scene.radar.bandwidth_hz),
    )
}

/// Which sum [`focus_with`] runs.
enum Path {
    Fast,
    Reference(Interpolation),
    /// FFBP with its settings and the radar bandwidth, Hz.
    Ffbp(ffbp::FfbpSettings, f64),
}

/// The slow exact reference of [`focus`] ([`reference`](mod@reference)) with the given
/// interpolation: the image and the pixel-pulse pairs summed. `Interpolation::Linear` is the focuser as it was
/// before issue 23.
pub fn focus_reference(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    track_m: &[[f64; 3]],
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
    interpolation: Interpolation,
) -> Result<(Slc, u64), String> {
    focus_with(
        spectrum,
        scene,
        track_m,
        centres,
        planner,
        Path::Reference(interpolation),
    )
}

fn focus_with<'a>(
    spectrum: &'a RangeSpectrum,
    scene: &'a Scene,
    track_m: &'a [[f64; 3]],
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
    path: Path,
) -> Result<(Slc, u64), String> {
    focus_on(spectrum, scene, track_m, None, centres, planner, path)
}

fn focus_on<'a>(
    spectrum: &'a RangeSpectrum,
    scene: &'a Scene,
    track_m: &'a [[f64; 3]],
    axes: Option<&'a [[f64; 3]]>,
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
    path: Path,
) -> Result<(Slc, u64), String> {
    let data_grid = spectrum.grid;
    if track_m.len() != data_grid.n_az {
        return Err(format!(
            "backprojection: the track has {} positions but the data have {} pulses",
            track_m.len(),
            data_grid.n_az
        ));
    }
    let grid = output_grid(spectrum, scene);
    // The reference keeps the exact transforms of the range upsampling (`upsample`), so that
    // the comparison with it covers the fast paths' FIR interpolator too.
    let fir = !matches!(path, Path::Reference(_));
    let mut projector = Projector::new(scene, spectrum, track_m, &grid, planner, fir);
    projector.axes = axes;
    let mut image = vec![Complex32::new(0.0, 0.0); grid.n_az * grid.n_rg];
    let mut pairs = 0u64;
    let mut recycled = Vec::new();
    // FFBP's subimage buffers, kept from region to region: fresh ones for every row block of
    // a `full` image had the kernel clear their pages, 11 % of that run (perf).
    let pool = ffbp::Pool::default();
    let ffbp_path = matches!(path, Path::Ffbp(..));
    // FFBP upsamples each subaperture's pulses as it forms it, so its memory does not grow
    // with the block's pulses and it takes longer blocks (`FFBP_BLOCK_ROWS`).
    let block_rows = if ffbp_path {
        FFBP_BLOCK_ROWS
    } else {
        FULL_BLOCK_ROWS
    };
    for region in regions_in_blocks(scene, &grid, centres, block_rows) {
        let width = region.cols.len();
        // A region that is the whole grid (FFBP's one block of `paper`) is summed in place: a
        // block of its size and the copy into the image would cost a fresh array's pages.
        let whole = region.rows.len() == grid.n_az && width == grid.n_rg;
        let mut block = if whole {
            Vec::new()
        } else {
            vec![Complex32::new(0.0, 0.0); region.rows.len() * width]
        };
        let out: &mut [Complex32] = if whole { &mut image } else { &mut block };
        let prepared = if ffbp_path {
            projector.plan(&region)
        } else {
            projector.prepare(&region, &mut recycled)
        };
        if let Some(prepared) = prepared {
            pairs += match &path {
                Path::Fast => fast::sum(&projector, &prepared, &region, out),
                Path::Reference(interpolation) => {
                    reference::sum(&projector, &prepared, &region, *interpolation, out)
                }
                Path::Ffbp(settings, bandwidth_hz) => ffbp::sum(
                    &projector,
                    &prepared,
                    &region,
                    *bandwidth_hz,
                    settings,
                    &pool,
                    out,
                ),
            };
            recycled = prepared.pulses;
        }
        if whole {
            continue;
        }
        for (i, k) in region.rows.clone().enumerate() {
            let start = k * grid.n_rg + region.cols.start;
            image[start..start + width].copy_from_slice(&block[i * width..(i + 1) * width]);
        }
    }
    Ok((Slc { grid, data: image }, pairs))
}

/// Everything one pixel-pulse sum needs, computed once per image.
pub(crate) struct Projector<'a> {
    spectrum: &'a RangeSpectrum,
    pub(crate) track_m: &'a [[f64; 3]],
    /// A body-fixed antenna's axis per pulse, as the strategy believes it (`None`: the
    /// zero-Doppler antenna; module doc, "Body-fixed antenna").
    pub(crate) axes: Option<&'a [[f64; 3]]>,
    grid: ImageGrid,
    altitude_m: f64,
    /// `La / λ`: `u = (La / λ) sin φ − u_centre`.
    pub(crate) u_per_sin: f64,
    /// `(La / λ) sin θ_sq`: the squinted beam centre's `u` (0 at broadside).
    pub(crate) u_centre: f64,
    /// The leads `x_pixel − x_APC` a pixel of the grid may be seen over, lowest first, with a
    /// margin: `(−half_aperture_m, half_aperture_m)` at broadside.
    pub(crate) leads_m: (f64, f64),
    /// `4π f0 / c`, rad per metre of one-way range.
    pub(crate) carrier_rad_per_m: f64,
    /// Sample rate of the upsampled pulses, `U fs`.
    upsampled_rate_hz: f64,
    fast_time_start_s: f64,
    /// `W_a(u/2) cos^{3/2} φ` at `u = −1 + 2 i / (WEIGHT_TABLE − 1)`.
    weights: Vec<f64>,
    /// The weight at [`fast::QUADRATIC_TABLE`] points, for [`fast::weight_quadratic`].
    pub(crate) quadratic_table: Vec<f32>,
    /// Half the along-track span a pixel at the far edge is seen over, with a margin.
    pub(crate) half_aperture_m: f64,
    speed_mps: f64,
    prf_hz: f64,
    pub(crate) wavelength_m: f64,
    window: crate::numerics::window::Window,
    upsampler: upsample::Upsampler,
    /// The processor's DEM (`processing.dem`), never the scene's terrain.
    dem: &'a crate::scene::topography::Dem,
}

impl<'a> Projector<'a> {
    fn new(
        scene: &'a Scene,
        spectrum: &'a RangeSpectrum,
        track_m: &'a [[f64; 3]],
        grid: &ImageGrid,
        planner: &mut FftPlanner<f32>,
        fir: bool,
    ) -> Self {
        let lambda = scene.radar.wavelength_m();
        let n_rg = spectrum.grid.n_rg;
        let upsampler = if fir {
            upsample::Upsampler::band_limited(
                n_rg,
                UPSAMPLE,
                prepare::largest_band(&spectrum.in_band),
                planner,
            )
        } else {
            upsample::Upsampler::new(n_rg, UPSAMPLE, planner)
        };
        let la = scene.radar.antenna_length_m;
        let window = scene.processing.azimuth_window.clone();
        let mut projector = Self {
            spectrum,
            track_m,
            axes: None,
            grid: *grid,
            altitude_m: scene.platform.altitude_m,
            u_per_sin: la / lambda,
            u_centre: la / lambda * scene.radar.squint_sin(),
            leads_m: (0.0, 0.0),
            carrier_rad_per_m: 4.0 * PI * scene.radar.carrier_hz / C_MPS,
            upsampled_rate_hz: spectrum.grid.sample_rate_hz * UPSAMPLE as f64,
            fast_time_start_s: spectrum.grid.fast_time_start_s,
            weights: Vec::new(),
            quadratic_table: Vec::new(),
            // The estimated track may sit metres off the nominal one: 2 % and 20 m of margin
            // on the nominal half-aperture; the |u| ≤ 1 test per pulse is the exact limit.
            half_aperture_m: 1.02
                * scene.half_aperture_m(
                    grid.range_origin_m + grid.n_rg as f64 * grid.range_spacing_m + 50.0,
                )
                + 20.0,
            speed_mps: scene.platform.speed_mps,
            prf_hz: spectrum.grid.prf_hz,
            wavelength_m: lambda,
            window,
            upsampler,
            dem: &scene.processing.dem,
        };
        projector.weights = projector.weight_table(WEIGHT_TABLE);
        projector.quadratic_table = projector
            .weight_table(fast::QUADRATIC_TABLE)
            .into_iter()
            .map(|w| w as f32)
            .collect();
        projector.leads_m = if scene.broadside_lobe() {
            (-projector.half_aperture_m, projector.half_aperture_m)
        } else {
            // The squinted (or attitude-widened) lobe at the grid's nearest and farthest
            // ranges, with the same 2 % and 20 m of margin for an estimated track off the
            // nominal one.
            let r_near = grid.range_origin_m - 50.0;
            let r_far = grid.range_origin_m + grid.n_rg as f64 * grid.range_spacing_m + 50.0;
            let (a, b) = (
                scene.aperture_leads_m(r_near),
                scene.aperture_leads_m(r_far),
            );
            let (lo, hi) = (a.0.min(b.0), a.1.max(b.1));
            (lo - 0.02 * lo.abs() - 20.0, hi + 0.02 * hi.abs() + 20.0)
        };
        // Only a symmetric bound is used outside this module (FFBP's footprint, the
        // reference's first test): the widest lead.
        projector.half_aperture_m = projector.leads_m.0.abs().max(projector.leads_m.1);
        projector
    }

    /// `W_a(u/2) cos^{3/2} φ` at `n` points `u = −1 + 2 i / (n − 1)` (module doc, "Weights").
    pub(crate) fn weight_table(&self, n: usize) -> Vec<f64> {
        let sin_per_u = 1.0 / self.u_per_sin;
        (0..n)
            .map(|i| {
                let u = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
                let sin_phi = (u + self.u_centre) * sin_per_u;
                let cos2 = (1.0 - sin_phi * sin_phi).max(0.0);
                // W_a at f/B_a = (2 v sin φ / λ) / (4 v / La) = u / 2; the window is zero
                // beyond ±½, so the band edge u = ±1 keeps its edge value.
                self.window.weight((0.5 * u).clamp(-0.5, 0.5)) * cos2.powf(0.75)
            })
            .collect()
    }

    pub(crate) fn x_m(&self, k: usize) -> f64 {
        self.grid.azimuth_origin_m + k as f64 * self.grid.azimuth_spacing_m
    }

    pub(crate) fn r_m(&self, j: usize) -> f64 {
        self.grid.range_origin_m + j as f64 * self.grid.range_spacing_m
    }

    /// Ground coordinate of a pixel at slant range `r` from the nominal track; `None` inside
    /// the nadir.
    fn ground_m(&self, r: f64) -> Option<f64> {
        let g2 = r * r - self.altitude_m * self.altitude_m;
        (g2 > 0.0).then(|| g2.sqrt())
    }

    /// The reference weight: linear interpolation in the [`WEIGHT_TABLE`]-point table.
    #[inline]
    pub(crate) fn weight(&self, u: f64) -> f64 {
        let p = (u + 1.0) * 0.5 * (WEIGHT_TABLE - 1) as f64;
        let i = (p as usize).min(WEIGHT_TABLE - 2);
        let a = p - i as f64;
        self.weights[i] * (1.0 - a) + self.weights[i + 1] * a
    }

    /// Fractional index into a region's upsampled window of the two-way delay of range `r`.
    #[inline]
    pub(crate) fn sample_at(&self, prepared: &Prepared, r: f64) -> f64 {
        (2.0 * r / C_MPS - self.fast_time_start_s) * self.upsampled_rate_hz - prepared.s_lo as f64
    }

    /// Upsampled samples per metre of one-way range, `2 U fs / c`.
    pub(crate) fn samples_per_m(&self) -> f64 {
        2.0 * self.upsampled_rate_hz / C_MPS
    }
}
