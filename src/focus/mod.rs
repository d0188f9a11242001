//! # Focusing: from raw echoes to a zero-Doppler single-look complex image
//!
//! - [`range_compression`]: the range matched filter (MODEL.md §7 step 1), shared by all
//!   strategies;
//! - [`range_doppler`]: azimuth FFT, SRC, RCMC, second-order MoCo and azimuth compression
//!   (MODEL.md §7 steps 2–6, Cumming & Wong ch. 6);
//! - [`chirp_scaling`]: the chirp scaling algorithm (Cumming & Wong ch. 7), no interpolation;
//! - [`omega_k`]: the ω-K algorithm with Stolt interpolation (Cumming & Wong ch. 8);
//! - `frequency_domain`: what those two share with the range-Doppler focuser's passes;
//! - [`backprojection`]: time-domain backprojection along the estimated track, the exact
//!   reference (MODEL.md §7), on the same grid;
//! - [`doppler_centroid`]: the Doppler centroid estimated from the data (ACCC), for
//!   `processing.doppler_centroid = "estimate"`;
//! - [`rcmc`]: the windowed-sinc interpolator;
//! - [`pga`]: phase gradient autofocus on the focused image (`+pga`);
//! - [`autofocus`]: what every autofocus method shares, map drift (`+md`) and minimum
//!   entropy (`+me`).
//!
//! The FFT plans, transposes and phasors they share are in [`crate::numerics`].
//!
//! Every image is on the zero-Doppler grid of MODEL.md §2: row `k` at along-track position
//! `x = v t_k`, column `j` at slant range `range_origin_m + j · range_spacing_m`.
//!
//! **Squint** (`radar.squint_deg`, docs/focusers.md): every focuser processes the Doppler band
//! about the centroid [`doppler_centroid_hz`], with the azimuth FFT's bins unwrapped about it
//! ([`unwrapped_dopplers_hz`]), and still places each target at its **zero-Doppler**
//! position (closest approach), so that the images of all focusers overlay and the scorer
//! searches where it always has.

pub mod autofocus;
pub mod backprojection;
pub mod chirp_scaling;
pub mod doppler_centroid;
pub(crate) mod frequency_domain;
pub mod omega_k;
pub mod pga;
pub mod range_compression;
pub mod range_doppler;
pub mod rcmc;

use crate::numerics::fft::bin_frequency_hz;
use crate::scene::Scene;
use num_complex::Complex32;
use serde::Serialize;

/// The Doppler centroid the focusers process about, Hz, as `processing.doppler_centroid`
/// sets it: by default (`"nominal"`) `2 v sin θ_sq / λ` from the radar's known squint
/// (`radar.squint_deg`; C&W eq. 4.33); `"zero"`; a given number. `"estimate"` is resolved from
/// the data before focusing ([`doppler_centroid::resolve`] puts the estimate in the scene the
/// focusers see); where no data are at hand (a product's metadata before any image) it is the
/// nominal centroid, the estimate's own prior (its ambiguity number comes from it).
pub fn doppler_centroid_hz(scene: &Scene) -> f64 {
    use crate::scene::DopplerCentroid;
    match scene.processing.doppler_centroid {
        DopplerCentroid::Nominal | DopplerCentroid::Estimate => {
            scene.radar.doppler_centroid_hz(scene.platform.speed_mps)
        }
        DopplerCentroid::Zero => 0.0,
        DopplerCentroid::Hz(hz) => hz,
    }
}

/// The absolute Doppler of each of the `n_az` azimuth FFT bins, unwrapped about the centroid
/// `centroid_hz`: bin `b` at `f_b + m PRF`, the alias in `[f_dc − PRF/2, f_dc + PRF/2)`
/// (`f_b` = [`bin_frequency_hz`]). The sampled spectrum of a beam centred on `f_dc` and
/// narrower than the PRF is the continuous one at these frequencies (C&W §5.4), so the exact
/// 2-D spectrum forms (`D(f_η)`, SRC, Stolt) hold at them. At zero centroid, the bins' own
/// frequencies, bit for bit.
pub fn unwrapped_dopplers_hz(n_az: usize, prf_hz: f64, centroid_hz: f64) -> Vec<f64> {
    (0..n_az)
        .map(|b| {
            let f = bin_frequency_hz(b, n_az, prf_hz);
            if centroid_hz == 0.0 {
                return f;
            }
            let m = ((centroid_hz - f) / prf_hz + 0.5).floor();
            f + m * prf_hz
        })
        .collect()
}

/// The grid of a focused image, row-major `[azimuth][range]`. Row `k` is at along-track
/// `x = azimuth_origin_m + k · azimuth_spacing_m`; column `j` at slant range
/// `range_origin_m + j · range_spacing_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImageGrid {
    pub n_az: usize,
    pub n_rg: usize,
    pub azimuth_origin_m: f64,
    pub azimuth_spacing_m: f64,
    pub range_origin_m: f64,
    pub range_spacing_m: f64,
}

/// A single-look complex image.
#[derive(Debug, Clone)]
pub struct Slc {
    pub grid: ImageGrid,
    pub data: Vec<Complex32>,
}
