//! # Point-target image quality
//!
//! Measures the impulse response of point targets in a focused image and compares it with the
//! response that theory gives for the processed spectral weighting (MODEL.md §8).
//!
//! Steps for each target ([`measure_target`]):
//! 1. find the peak of |s| near the expected zero-Doppler position, in pixels nearer to this
//!    target than to any other (so a neighbour's brighter response is never taken);
//! 2. cut a `chip_size`² chip centred on it, shifted inward at the image edges;
//! 3. upsample the complex chip 16× by 2-D FFT zero-padding, cut at the spectral minimum of
//!    each axis ([`chip`]);
//! 4. analyse the range and azimuth cuts through the upsampled peak ([`analyse_cut`]) and the
//!    2-D ISLR of the chip.
//!
//! ## Assumptions
//! - The image is on the zero-Doppler grid of MODEL.md §2, row-major `[azimuth][range]`,
//!   with positive spacings on both axes; maths is in f64 though samples are `Complex<f32>`.
//! - The target's spectrum is one contiguous band per axis inside the sampled band, so
//!   FFT interpolation of a 64² chip is accurate (the sidelobes of a 1.2×-oversampled sinc at
//!   the chip edge are about −38 dB; their truncation moves IRW by < 0.1 %).
//! - The response is near-separable, so the peak is refined along the two cuts independently.
//!
//! ## ISLR extent
//! MODEL.md §8 quotes the 1-D ISLR "within ±10 resolution cells, null-to-null". Numerically
//! (see the `theory_reproduces_the_reference_table` test) the table is reproduced when the
//! sidelobe energy is summed within ±10·(1/B) of the peak, `B` the processed bandwidth, i.e.
//! ±10 `c/(2B)` in range and ±10 `v/B_a` in azimuth, whatever the weighting. ±10 null-to-null
//! widths, ±10 IRW or the whole response do not (Hamming: −34.9, −36.1 and −34.4 dB against
//! the table's −36.8). [`Theory`] carries that extent per axis and [`measure_target`] applies
//! it to the measured cuts, so that measured and theoretical ISLR compare like with like.
//!
//! ## The PSLR trap
//! A defocused main lobe swallows its first sidelobes, so the PSLR measured outside the first
//! nulls can look better than a focused one's. A target whose IRW or null-to-null main lobe is
//! wider than theory's by more than its tolerance, whose PSLR is more than a set margin below
//! theory's, or whose 2-D ISLR is above 0 dB is reported [`TargetStatus::Defocused`] with its
//! PSLR and ISLR withheld (`defocus`, the `[quality]` rules).
//!
//! ## Peak loss and noise
//! With the processing's gains ([`theory::Gains`]) each target has a theoretical peak, and
//! `peak_loss_db` is that minus the measured one; [`noise_floor_db`] measures the image's
//! noise floor, and each target's `image_snr_db` is its peak over it.
//!
//! ## References
//! - MODEL.md §8 (quantities, reference table), §9 (quadratic phase error).
//! - Cumming & Wong, *Digital Processing of SAR Data*, §2.5 (IRW, PSLR, ISLR).
//! - Carrara, Goodman & Majewski, *Spotlight SAR*, §3.5 and app. D.

pub mod autofocus;
pub mod chip;
pub mod cut;
mod defocus;
pub mod deskew;
mod image;
pub mod image_domain;
pub mod moco_residual;
pub mod pixel_response;
pub mod theory;

pub use cut::{CutMetrics, ISLR_CELLS, analyse_cut};
use defocus::defocus_reasons;
pub use image::{
    NOISE_MIN_PIXELS, entropy_and_contrast, image_contrast, image_entropy, noise_floor_db,
};
pub use theory::{ResponseCut, impulse_response_power, theory_cut};

use std::cell::RefCell;

use num_complex::Complex;
use rustfft::FftPlanner;
use serde::Serialize;

use crate::scene::{C_MPS, ExpectedTarget, QualityRules};
use cut::analyse_cut_detail;
use theory::Gains;

pub use crate::focus::ImageGrid;

/// How targets are measured.
#[derive(Debug, Clone, PartialEq)]
pub struct QualityConfig {
    /// Chip side, pixels (MODEL.md §8: at least 32, 64 is better).
    pub chip_size: usize,
    /// Upsampling factor per axis.
    pub upsample: usize,
    /// Half-width of the peak search in azimuth: IMU-only errors shift targets by tens of m.
    pub search_azimuth_m: f64,
    /// Half-width of the peak search in slant range.
    pub search_range_m: f64,
    /// When a target is reported defocused.
    pub rules: QualityRules,
    /// Return the upsampled chip (4 MB at 64² × 16²); sweeps that only need numbers turn it off.
    pub keep_chip: bool,
    /// A squinted image's chip is deskewed before its cuts ([`deskew`]); `None` at broadside.
    pub deskew: Option<deskew::Deskew>,
}

impl Default for QualityConfig {
    fn default() -> Self {
        Self {
            chip_size: 64,
            upsample: 16,
            search_azimuth_m: 50.0,
            search_range_m: 20.0,
            rules: QualityRules::default(),
            keep_chip: true,
            deskew: None,
        }
    }
}

/// Theoretical response of the processed weighting in range and azimuth (MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Theory {
    pub irw_range_m: f64,
    pub irw_azimuth_m: f64,
    pub pslr_range_db: f64,
    pub pslr_azimuth_db: f64,
    pub islr_range_db: f64,
    pub islr_azimuth_db: f64,
    pub mainlobe_width_range_m: f64,
    pub mainlobe_width_azimuth_m: f64,
    /// ±extent of the 1-D ISLR: 10 resolution cells `c/(2B)`.
    pub islr_half_extent_range_m: f64,
    /// ±extent of the 1-D ISLR: 10 resolution cells `v/B_a`.
    pub islr_half_extent_azimuth_m: f64,
    /// The processing's gains, when known: the theoretical peak of each target and the
    /// predicted noise floor ([`Gains`]).
    pub gains: Option<Gains>,
    /// The predicted noise floor, 10·log10 of the noise power per pixel in the image's scale,
    /// when the raw data carry noise (`noise.snr_db`) and the gains are known.
    pub noise_floor_db: Option<f64>,
}

impl Theory {
    /// 20·log10 of the peak a perfectly focused `target` has, when its amplitude and the
    /// gains are known.
    pub fn peak_db(&self, target: &ExpectedTarget) -> Option<f64> {
        let (g, a) = (self.gains?, target.amplitude?);
        finite(20.0 * g.peak(a, target.slant_range_m).log10())
    }
}

impl Theory {
    /// Theory from the range weighting over `range_band_hz` (time mapped by c/2) and the
    /// azimuth weighting (window × antenna pattern) over `azimuth_band_hz` (slow time mapped
    /// by `platform_speed_mps`). Weights take frequency in Hz, zero frequency at band centre.
    pub fn from_weights(
        range_weight: &dyn Fn(f64) -> Complex<f64>,
        range_band_hz: f64,
        azimuth_weight: &dyn Fn(f64) -> Complex<f64>,
        azimuth_band_hz: f64,
        platform_speed_mps: f64,
    ) -> Result<Self, String> {
        let range_mps = C_MPS / 2.0;
        let extent_range_m = ISLR_CELLS * range_mps / range_band_hz;
        let extent_azimuth_m = ISLR_CELLS * platform_speed_mps / azimuth_band_hz;
        let rg = theory_cut(range_weight, range_band_hz, range_mps, Some(extent_range_m))
            .map_err(|e| format!("range theory: {e}"))?;
        let az = theory_cut(
            azimuth_weight,
            azimuth_band_hz,
            platform_speed_mps,
            Some(extent_azimuth_m),
        )
        .map_err(|e| format!("azimuth theory: {e}"))?;
        Ok(Self {
            irw_range_m: rg.irw_m,
            irw_azimuth_m: az.irw_m,
            pslr_range_db: rg.pslr_db,
            pslr_azimuth_db: az.pslr_db,
            islr_range_db: rg.islr_db,
            islr_azimuth_db: az.islr_db,
            mainlobe_width_range_m: rg.mainlobe_width_m,
            mainlobe_width_azimuth_m: az.mainlobe_width_m,
            islr_half_extent_range_m: extent_range_m,
            islr_half_extent_azimuth_m: extent_azimuth_m,
            gains: None,
            noise_floor_db: None,
        })
    }
}

/// Whether a target's metrics can be taken at face value.
#[derive(Serialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
pub enum TargetStatus {
    Ok,
    /// Main lobe measurable but much wider than theory: PSLR and ISLR withheld.
    Defocused,
    /// No main lobe could be measured: every metric is null.
    Unmeasurable,
}

/// Measured quality of one target. `None` is a value that could not be measured or, for a
/// defocused target, would mislead; it is never NaN or infinite.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct TargetQuality {
    pub name: String,
    pub status: TargetStatus,
    pub reason: Option<String>,
    pub irw_range_m: Option<f64>,
    pub irw_azimuth_m: Option<f64>,
    pub pslr_range_db: Option<f64>,
    pub pslr_azimuth_db: Option<f64>,
    pub islr_range_db: Option<f64>,
    pub islr_azimuth_db: Option<f64>,
    pub islr_2d_db: Option<f64>,
    /// Null-to-null main-lobe width of the range cut, m (theory: `mainlobe_width_range_m`).
    pub mainlobe_range_m: Option<f64>,
    /// Null-to-null main-lobe width of the azimuth cut, m.
    pub mainlobe_azimuth_m: Option<f64>,
    /// Measured minus expected along-track position (geolocation error, MODEL.md §8).
    pub peak_offset_azimuth_m: Option<f64>,
    /// Measured minus expected slant range.
    pub peak_offset_range_m: Option<f64>,
    /// 20·log10 |s| at the refined peak, in the image's own scale.
    pub peak_db: Option<f64>,
    /// The theoretical peak of this target minus the measured one, dB ([`Theory::peak_db`]):
    /// 0 for a perfectly focused target, positive for lost signal.
    pub peak_loss_db: Option<f64>,
    /// The peak over the image's measured noise floor ([`noise_floor_db`]), dB.
    pub image_snr_db: Option<f64>,
    /// Phase of the upsampled peak sample.
    pub peak_phase_rad: Option<f64>,
    pub peak_azimuth_m: Option<f64>,
    pub peak_slant_range_m: Option<f64>,
    /// The target's true height z, m; set by the pipeline ([`moco_residual::annotate`]). These
    /// five are left out of the JSON when unset (an SLC scored by `sarmoco score` has no track),
    /// and are not sweep metrics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// The MoCo residual phase predicted at the target, constant and linear terms removed
    /// ([`moco_residual`]): RMS and peak over the aperture, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_moco_residual_rad: Option<moco_residual::ResidualPhase>,
    /// The peak loss and azimuth IRW that residual predicts ([`moco_residual`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_peak_loss_db: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_irw_azimuth_m: Option<f64>,
    /// The azimuth PSLR of the exact response through the processor's pixels on its DEM
    /// ([`pixel_response`]), as the scorer measures it, dB; only for focused (`ok`) targets.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_pslr_azimuth_db: Option<f64>,
}

impl TargetQuality {
    /// A target with no main lobe to measure: every metric `None`, and why.
    pub fn unmeasurable(name: &str, reason: impl Into<String>) -> Self {
        Self {
            name: name.to_string(),
            status: TargetStatus::Unmeasurable,
            reason: Some(reason.into()),
            irw_range_m: None,
            irw_azimuth_m: None,
            pslr_range_db: None,
            pslr_azimuth_db: None,
            islr_range_db: None,
            islr_azimuth_db: None,
            islr_2d_db: None,
            mainlobe_range_m: None,
            mainlobe_azimuth_m: None,
            peak_offset_azimuth_m: None,
            peak_offset_range_m: None,
            peak_db: None,
            peak_loss_db: None,
            image_snr_db: None,
            peak_phase_rad: None,
            peak_azimuth_m: None,
            peak_slant_range_m: None,
            height_m: None,
            predicted_moco_residual_rad: None,
            predicted_peak_loss_db: None,
            predicted_irw_azimuth_m: None,
            predicted_pslr_azimuth_db: None,
        }
    }
}

/// The upsampled chip, rotated circularly so that its peak sample sits at `(n_az/2, n_rg/2)`.
#[derive(Debug, Clone, PartialEq)]
pub struct UpsampledChip {
    pub n_az: usize,
    pub n_rg: usize,
    pub azimuth_spacing_m: f64,
    pub range_spacing_m: f64,
    /// |s|² normalised to the peak sample = 1, row-major `[az][rg]`.
    pub power: Vec<f32>,
    /// Power through the peak along range, peak = 1 at index `n_rg/2`.
    pub range_cut: Vec<f64>,
    /// Power through the peak along azimuth, peak = 1 at index `n_az/2`.
    pub azimuth_cut: Vec<f64>,
}

/// A target's quality and, if it was formed and asked for, its upsampled chip.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub quality: TargetQuality,
    pub chip: Option<UpsampledChip>,
}

thread_local! {
    // Sweeps call this thousands of times per thread; plans for the same sizes are reused.
    static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Measures `targets[index]` in `image` (MODEL.md §8). Never panics; failures come back as
/// [`TargetStatus::Unmeasurable`] with a reason.
pub fn measure_target(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    targets: &[ExpectedTarget],
    index: usize,
    theory: &Theory,
    config: &QualityConfig,
) -> Measurement {
    let Some(target) = targets.get(index) else {
        return Measurement {
            quality: TargetQuality::unmeasurable(
                "",
                format!(
                    "target index {index} is out of range ({} targets)",
                    targets.len()
                ),
            ),
            chip: None,
        };
    };
    match measure(image, grid, targets, index, theory, config) {
        Ok(m) => m,
        Err((reason, chip)) => Measurement {
            quality: TargetQuality::unmeasurable(&target.name, reason),
            chip: chip.map(|c| *c),
        },
    }
}

/// Why a target could not be measured, and its chip if one was formed (boxed: it is 4 MB of
/// heap behind a fat header, and the `Ok` path should not carry its size).
type Failure = (String, Option<Box<UpsampledChip>>);

fn measure(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    targets: &[ExpectedTarget],
    index: usize,
    theory: &Theory,
    config: &QualityConfig,
) -> Result<Measurement, Failure> {
    let fail = |s: String| (s, None);
    let target = &targets[index];
    validate(image, grid, target, config).map_err(fail)?;
    let (n_az, n_rg) = (grid.n_az, grid.n_rg);
    let n = config.chip_size;
    if n_az < n || n_rg < n {
        return Err(fail(format!(
            "chip does not fit: image is {n_az}×{n_rg}, chip is {n}×{n}"
        )));
    }

    let (peak_k, peak_j) = search_peak(image, grid, targets, index, config)?;

    let k0 = peak_k.saturating_sub(n / 2).min(n_az - n);
    let j0 = peak_j.saturating_sub(n / 2).min(n_rg - n);
    let mut chip = Vec::with_capacity(n * n);
    for k in k0..k0 + n {
        let row = &image[k * n_rg + j0..k * n_rg + j0 + n];
        chip.extend(row.iter().map(|s| Complex::new(s.re as f64, s.im as f64)));
    }
    if chip.iter().any(|s| !(s.re.is_finite() && s.im.is_finite())) {
        return Err(fail("chip holds non-finite samples".into()));
    }

    let u = config.upsample;
    let up_n = n * u;
    let up = PLANNER.with(|p| match &config.deskew {
        Some(d) => deskew::upsample_deskewed(&chip, n, u, grid, d, &mut p.borrow_mut()),
        None => chip::upsample_chip(&chip, n, n, u, &mut p.borrow_mut()),
    });
    let power: Vec<f64> = up.iter().map(|s| s.norm_sqr()).collect();
    let (peak_flat, peak_power) = power.iter().copied().enumerate().fold(
        (0, 0.0),
        |best, (i, p)| if p > best.1 { (i, p) } else { best },
    );
    if !(peak_power > 0.0 && peak_power.is_finite()) {
        return Err(fail("no signal in the upsampled chip".into()));
    }
    let (pq, pr) = (peak_flat / up_n, peak_flat % up_n);
    let centre = up_n / 2;
    // Circular index that puts the peak at `centre`; the interpolant is periodic on the chip.
    let wrap = |peak: usize, i: usize| (peak + up_n + i - centre) % up_n;
    let range_cut: Vec<f64> = (0..up_n)
        .map(|i| power[pq * up_n + wrap(pr, i)] / peak_power)
        .collect();
    let azimuth_cut: Vec<f64> = (0..up_n)
        .map(|i| power[wrap(pq, i) * up_n + pr] / peak_power)
        .collect();
    let daz_up_m = grid.azimuth_spacing_m / u as f64;
    let drg_up_m = grid.range_spacing_m / u as f64;

    let chip_out = config.keep_chip.then(|| {
        let mut chip_power = Vec::with_capacity(up_n * up_n);
        let first = wrap(pr, 0);
        for i in 0..up_n {
            let row = &power[wrap(pq, i) * up_n..(wrap(pq, i) + 1) * up_n];
            let normalise = |p: &f64| (p / peak_power) as f32;
            chip_power.extend(row[first..].iter().map(normalise));
            chip_power.extend(row[..first].iter().map(normalise));
        }
        Box::new(UpsampledChip {
            n_az: up_n,
            n_rg: up_n,
            azimuth_spacing_m: daz_up_m,
            range_spacing_m: drg_up_m,
            power: chip_power,
            range_cut: range_cut.clone(),
            azimuth_cut: azimuth_cut.clone(),
        })
    });

    let rg = match analyse_cut_detail(&range_cut, drg_up_m, Some(theory.islr_half_extent_range_m)) {
        Ok(d) => d,
        Err(e) => return Err((format!("range cut: {e}"), chip_out)),
    };
    let az = match analyse_cut_detail(
        &azimuth_cut,
        daz_up_m,
        Some(theory.islr_half_extent_azimuth_m),
    ) {
        Ok(d) => d,
        Err(e) => return Err((format!("azimuth cut: {e}"), chip_out)),
    };

    // 2-D ISLR over the whole chip, main lobe = rectangle of the two cuts' first nulls.
    let (mut inside, mut total) = (0.0, 0.0);
    for q in 0..up_n {
        let cq = (q + up_n + centre - pq) % up_n;
        let in_az = (az.null_left..=az.null_right).contains(&cq);
        for r in 0..up_n {
            let p = power[q * up_n + r];
            total += p;
            if in_az && (rg.null_left..=rg.null_right).contains(&((r + up_n + centre - pr) % up_n))
            {
                inside += p;
            }
        }
    }
    let islr_2d_db = finite(10.0 * ((total - inside) / inside).log10());

    // Refined peak: sub-sample offsets from each cut's parabola; the refined peak power is
    // the product of the two refinements, exact for a separable response.
    let peak_q = pq as f64 + (az.peak_pos - centre as f64);
    let peak_r = pr as f64 + (rg.peak_pos - centre as f64);
    let peak_azimuth_m =
        grid.azimuth_origin_m + (k0 as f64 + peak_q / u as f64) * grid.azimuth_spacing_m;
    let peak_slant_range_m =
        grid.range_origin_m + (j0 as f64 + peak_r / u as f64) * grid.range_spacing_m;
    let refined_power = peak_power * rg.metrics.peak_power * az.metrics.peak_power;
    let peak_db = finite(10.0 * refined_power.log10());
    let mut quality = TargetQuality {
        name: target.name.clone(),
        status: TargetStatus::Ok,
        reason: None,
        irw_range_m: finite(rg.metrics.irw_m),
        irw_azimuth_m: finite(az.metrics.irw_m),
        pslr_range_db: finite(rg.metrics.pslr_db),
        pslr_azimuth_db: finite(az.metrics.pslr_db),
        islr_range_db: finite(rg.metrics.islr_db),
        islr_azimuth_db: finite(az.metrics.islr_db),
        islr_2d_db,
        mainlobe_range_m: finite(rg.metrics.mainlobe_width_m),
        mainlobe_azimuth_m: finite(az.metrics.mainlobe_width_m),
        peak_offset_azimuth_m: finite(peak_azimuth_m - target.azimuth_m),
        peak_offset_range_m: finite(peak_slant_range_m - target.slant_range_m),
        peak_db,
        peak_loss_db: theory
            .peak_db(target)
            .zip(peak_db)
            .and_then(|(t, m)| finite(t - m)),
        image_snr_db: None,
        peak_phase_rad: finite(up[peak_flat].arg()),
        peak_azimuth_m: finite(peak_azimuth_m),
        peak_slant_range_m: finite(peak_slant_range_m),
        height_m: None,
        predicted_moco_residual_rad: None,
        predicted_peak_loss_db: None,
        predicted_irw_azimuth_m: None,
        predicted_pslr_azimuth_db: None,
    };

    let why = defocus_reasons(
        &[("range", &rg.metrics), ("azimuth", &az.metrics)],
        islr_2d_db,
        theory,
        &config.rules,
    );
    if !why.is_empty() {
        quality.status = TargetStatus::Defocused;
        quality.reason = Some(format!(
            "defocused: {}. PSLR and ISLR withheld: a swallowed sidelobe makes them look better",
            why.join("; ")
        ));
        quality.pslr_range_db = None;
        quality.pslr_azimuth_db = None;
        quality.islr_range_db = None;
        quality.islr_azimuth_db = None;
        quality.islr_2d_db = None;
    }
    Ok(Measurement {
        quality,
        chip: chip_out.map(|c| *c),
    })
}

fn validate(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    target: &ExpectedTarget,
    config: &QualityConfig,
) -> Result<(), String> {
    if grid.n_az.checked_mul(grid.n_rg) != Some(image.len()) {
        return Err(format!(
            "image holds {} samples but the grid is {}×{}",
            image.len(),
            grid.n_az,
            grid.n_rg
        ));
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(grid.azimuth_spacing_m) && positive(grid.range_spacing_m)) {
        return Err("grid spacings must be positive".into());
    }
    if !(grid.azimuth_origin_m.is_finite() && grid.range_origin_m.is_finite()) {
        return Err("grid origin is not finite".into());
    }
    if !(target.azimuth_m.is_finite() && target.slant_range_m.is_finite()) {
        return Err("expected target position is not finite".into());
    }
    if config.chip_size < 8 || config.upsample == 0 {
        return Err(format!(
            "chip_size {} must be at least 8 and upsample {} at least 1",
            config.chip_size, config.upsample
        ));
    }
    if !(positive(config.search_azimuth_m) && positive(config.search_range_m)) {
        return Err("search half-widths must be positive".into());
    }
    Ok(())
}

/// Where scoring finds `targets[index]` in `image`: the brightest pixel of its search box
/// (MODEL.md §8 step 1), as (row, column), or why there is none. What the search looks at is
/// exactly what [`measure_target`] scores, so a focuser that forms only part of an image can
/// use it to place that part.
pub fn find_peak(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    targets: &[ExpectedTarget],
    index: usize,
    config: &QualityConfig,
) -> Result<(usize, usize), String> {
    let target = targets
        .get(index)
        .ok_or_else(|| format!("target index {index} is out of range"))?;
    validate(image, grid, target, config)?;
    search_peak(image, grid, targets, index, config).map_err(|(reason, _)| reason)
}

/// Brightest pixel within the search box that is nearer to `targets[index]` than to any other
/// target, distance measured in units of the search half-widths.
fn search_peak(
    image: &[Complex<f32>],
    grid: &ImageGrid,
    targets: &[ExpectedTarget],
    index: usize,
    config: &QualityConfig,
) -> Result<(usize, usize), Failure> {
    let target = &targets[index];
    let span = |centre: f64, half: f64, origin: f64, step: f64, len: usize| {
        let lo = ((centre - half - origin) / step).ceil().max(0.0);
        let hi = ((centre + half - origin) / step)
            .floor()
            .min(len as f64 - 1.0);
        (lo <= hi).then_some((lo as usize, hi as usize))
    };
    let (sa, sr) = (config.search_azimuth_m, config.search_range_m);
    let (Some((k_lo, k_hi)), Some((j_lo, j_hi))) = (
        span(
            target.azimuth_m,
            sa,
            grid.azimuth_origin_m,
            grid.azimuth_spacing_m,
            grid.n_az,
        ),
        span(
            target.slant_range_m,
            sr,
            grid.range_origin_m,
            grid.range_spacing_m,
            grid.n_rg,
        ),
    ) else {
        return Err((
            "search window lies outside the image: the expected position is off the grid".into(),
            None,
        ));
    };
    let distance2 = |t: &ExpectedTarget, x: f64, r: f64| {
        ((x - t.azimuth_m) / sa).powi(2) + ((r - t.slant_range_m) / sr).powi(2)
    };
    // Power in f64: |s|² of an f32 sample overflows f32 above |s| ≈ 1.8e19, and the search
    // must not depend on the image's scale.
    let power = |s: &Complex<f32>| (s.re as f64).powi(2) + (s.im as f64).powi(2);
    let mut best: Option<(usize, usize, f64)> = None;
    for k in k_lo..=k_hi {
        let x = grid.azimuth_origin_m + k as f64 * grid.azimuth_spacing_m;
        for j in j_lo..=j_hi {
            let p = power(&image[k * grid.n_rg + j]);
            if !p.is_finite() || best.is_some_and(|b| p <= b.2) {
                continue;
            }
            let r = grid.range_origin_m + j as f64 * grid.range_spacing_m;
            let own = distance2(target, x, r);
            let nearer_other = targets
                .iter()
                .enumerate()
                .any(|(i, t)| i != index && distance2(t, x, r) < own);
            if !nearer_other {
                best = Some((k, j, p));
            }
        }
    }
    match best {
        Some((k, j, p)) if p > 0.0 => Ok((k, j)),
        _ => Err(("no signal in the search window".into(), None)),
    }
}

#[cfg(test)]
mod tests;
