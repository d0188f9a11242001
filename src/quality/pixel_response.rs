//! # The azimuth response of a target through the pixels the processor forms
//!
//! [`super::moco_residual`] predicts the response of a target as
//! `R(Δx) = Σ_k w_k e^{jψ_k} e^{j4π sin φ_k Δx/λ}`: the pixel `Δx` beside the target is
//! assumed to differ from it only by the flat-ground linear phase. On a slope that is not
//! so: the pixel the processor forms at `(x_T + Δx, r_T)` is the **DEM point** there, at
//! another height (0.36 m per metre along track on the `terrain` scene's steep flank), and
//! under the motion its line of sight, and so what MoCo applied for it, differ from the
//! target's by more than the linear phase. This module sums the exact response instead.
//!
//! ## Derivation
//!
//! Pixel `p(Δx) = (x_T + Δx, y, h(x_T + Δx, y))` with `y² + (H − h)² = r_T²` on the
//! processor's DEM: the same fixed point as `focus::backprojection::terrain` (and the flat
//! point `(x, sqrt(r_T² − H²), 0)` on a flat DEM). The range-compressed echo of `T` in pulse
//! `k` is `G(u_k^T) s_r(τ − 2|P_k − T|/c) e^{−jk|P_k − T|}`, `k = 4π/λ`, `P` the **true**
//! track, `G = sinc²` the two-way pattern from the true APC (echo.rs). The processor forms
//! pixel `p` by reading each pulse at the range it believes, `ρ_k(p)`, and multiplying by
//! `e^{+jkρ_k(p)}` (backprojection, MODEL.md §7) or the equivalent matched filter, so
//!
//! `R(Δx) = Σ_k w_k(p) exp(jk [ρ_k(p) − |P_k − T|])`,
//!
//! up to the range IRF `s_r(ρ_k(p) − |P_k − T|)`, which changes across the aperture by at
//! most `Δx sin φ_max` (2.6 cm at `Δx` = 2 m, against a 1 m range cell) and is left out.
//! Writing `ρ_k(p) = |P_nom,k − p| + a_k(p)`, with `a_k` the MoCo the processor applied for
//! that pixel, this is the form of the brief:
//! `exp(jk[(|P_nom,k − p| − |P_nom,k − T|) − (δ_k(T) − (a_k(p) − a_k(T)))])`, with
//! `δ_k(T) = |P_k − T| − |P_nom,k − T| − a_k(T)` the residual of `moco_residual`.
//! Along the nominal track `|P_nom − p| = sqrt((x_T + Δx − v t_k)² + r_T²)` whatever the
//! height (the grid is zero-Doppler in slant range), so **with no motion the height drops
//! out and `R` is the flat IRF on every slope**; the slope acts only through `a_k(p)`.
//! - backprojection (`bp`, `ffbp`): `ρ_k(p) = |P̂_k − p|`, the exact range from the estimated
//!   track, the pixel's own;
//! - frequency-domain focusers with SATA: `a_k(p) = |P̂_k − T| − |P_nom,k − T|`, the target's
//!   own LOS error for every pixel. SATA corrects the **data**: at each time–frequency point
//!   it applies the residual of the target whose energy lies there (`moco::aperture`), so an
//!   ideal SATA turns `T`'s echo into its nominal-track echo, and the nominal matched filter
//!   then gives every pixel the response of that echo (measured on one range bin:
//!   `tests/sata_slope.rs`, the direct per-target correction). With the truth track this is
//!   the flat IRF on every slope; the pixels' own heights, which backprojection meets, do not
//!   enter;
//! - other frequency-domain MoCo: `a_k = 0` (`none`), `Δr_ref(t_k)` (`first`), `Δr(t_k; r_T)`
//!   (`second`), the same for every pixel of the range bin.
//!
//! The weight is the processor's: `w_k(p) = G(u_k^T) W_a(u_k^p / 2) cos^{3/2} φ_k^p` for
//! `|u_k^p| ≤ 1`, with `u^p = (La/λ)(sin φ^p − sin θ_sq)` of the pixel from the track the
//! processor uses (the estimated one in backprojection, the nominal one otherwise), as
//! `focus::backprojection` weights (module doc there, "Weights").
//!
//! ## The PSLR, as the scorer measures it
//!
//! [`predicted_pslr_azimuth_db`] samples `R` on the image's own rows about the target (the
//! chip of `QualityConfig::chip_size` rows the scorer cuts), upsamples them by the scorer's
//! FFT zero-padding (`chip::upsample_chip`), centres the cut on its peak and measures it
//! with the scorer's `cut::analyse_cut` (MODEL.md §8). The slow exact reference
//! [`predicted_pslr_azimuth_db_reference`] evaluates `R` directly on the upsampled grid
//! instead; the two agree to the upsampling's accuracy (0.05 dB, MODEL.md §8;
//! `tests/pixel_response.rs`).
//!
//! Assumptions: broadside or squinted stripmap with the beam yaw-steered to the nominal
//! zero Doppler (MODEL.md §3); stop-and-go; no layover; the scorer's azimuth cut lies at the
//! target's slant range (its peak is within 0.05 range cells of it, README "Terrain").

use super::chip::upsample_chip;
use super::cut::analyse_cut;
use crate::focus::ImageGrid;
use crate::moco::MocoGeometry;
use crate::numerics::sinc::sinc;
use crate::scene::{Focuser, MocoOrder, Scene, Target};
use num_complex::Complex;
use rustfft::FftPlanner;
use std::f64::consts::PI;

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// One pulse that sees the target: its index, `|P_k − T|`, the echo's gain `G(u_k^T)` and the
/// target's LOS error `|P̂_k − T| − |P_nom,k − T|` (SATA's ideal `a_k`, module doc).
#[derive(Debug, Clone, Copy)]
struct Pulse {
    k: usize,
    true_range_m: f64,
    gain: f64,
    target_los_error_m: f64,
}

/// How the processor forms a pixel's range history (module doc, the list of `ρ_k(p)`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Believed {
    /// Backprojection: `|P̂_k − p|`.
    Pixel,
    /// SATA in a frequency-domain focuser: `|P_nom,k − p|` plus the target's LOS error.
    TargetCorrected,
    /// Other frequency-domain MoCo: `|P_nom,k − p|` plus what it applied for the range bin.
    RangeBin,
}

/// `R(Δx)` of one target (module doc), ready to evaluate at any `Δx`.
pub struct PixelResponse<'a> {
    scene: &'a Scene,
    geometry: &'a MocoGeometry,
    /// `x_T`, m.
    x_m: f64,
    /// `r_T`, the target's closest-approach slant range from the nominal track, m.
    r_m: f64,
    believed: Believed,
    pulses: Vec<Pulse>,
}

impl<'a> PixelResponse<'a> {
    /// The response of `target` in the image of `focuser` along `geometry` (the strategy's
    /// estimate and the processor's DEM); `true_m` is the true APC per pulse.
    pub fn new(
        scene: &'a Scene,
        focuser: Focuser,
        geometry: &'a MocoGeometry,
        true_m: &[[f64; 3]],
        target: &Target,
    ) -> Self {
        let lambda = scene.radar.wavelength_m();
        let u_per_sin = scene.radar.antenna_length_m / lambda;
        let t = &target.position_m;
        let n = true_m.len().min(geometry.estimated_m.len());
        // The echo's pattern from the true APC (echo.rs, `pulse_target`).
        let pulses = (0..n)
            .filter_map(|k| {
                let true_range_m = dist(&true_m[k], t);
                let u =
                    u_per_sin * ((t[0] - true_m[k][0]) / true_range_m - scene.radar.squint_sin());
                (u.abs() <= 1.0).then(|| Pulse {
                    k,
                    true_range_m,
                    gain: sinc(u).powi(2),
                    target_los_error_m: dist(&geometry.estimated_m[k], t)
                        - dist(&geometry.nominal_m(k), t),
                })
            })
            .collect();
        Self {
            scene,
            geometry,
            x_m: t[0],
            r_m: scene.closest_range_m(target),
            believed: if matches!(focuser, Focuser::Backprojection | Focuser::Ffbp) {
                Believed::Pixel
            } else if scene.processing.moco == MocoOrder::Sata {
                Believed::TargetCorrected
            } else {
                Believed::RangeBin
            },
            pulses,
        }
    }

    /// The pixel `p(Δx)` on the processor's DEM: `None` inside the nadir.
    pub fn pixel_m(&self, dx_m: f64) -> Option<[f64; 3]> {
        let x = self.x_m + dx_m;
        self.geometry
            .dem
            .ground_point(x, self.r_m, self.geometry.altitude_m)
            .map(|(y, z)| [x, y, z])
    }

    /// `R(Δx)` (module doc); zero where the pixel does not exist.
    pub fn at(&self, dx_m: f64) -> Complex<f64> {
        let Some(p) = self.pixel_m(dx_m) else {
            return Complex::new(0.0, 0.0);
        };
        let radar = &self.scene.radar;
        let k_rad_per_m = 4.0 * PI / radar.wavelength_m();
        let u_per_sin = radar.antenna_length_m / radar.wavelength_m();
        let window = &self.scene.processing.azimuth_window;
        let mut sum = Complex::new(0.0, 0.0);
        for pulse in &self.pulses {
            let nominal = self.geometry.nominal_m(pulse.k);
            let (believed_m, apc) = if self.believed == Believed::Pixel {
                let est = &self.geometry.estimated_m[pulse.k];
                (dist(est, &p), *est)
            } else {
                let applied = match (self.believed, self.scene.processing.moco) {
                    (Believed::TargetCorrected, _) => pulse.target_los_error_m,
                    (_, MocoOrder::None) => 0.0,
                    (_, MocoOrder::First) => self.geometry.reference_los_error_m(pulse.k),
                    _ => self.geometry.los_error_m(pulse.k, self.r_m),
                };
                (dist(&nominal, &p) + applied, nominal)
            };
            let sin_phi = (p[0] - apc[0]) / dist(&apc, &p);
            let u = u_per_sin * (sin_phi - radar.squint_sin());
            if u.abs() > 1.0 {
                continue;
            }
            let w = pulse.gain
                * window.weight((0.5 * u).clamp(-0.5, 0.5))
                * (1.0 - sin_phi * sin_phi).powf(0.75);
            sum += Complex::from_polar(w, k_rad_per_m * (believed_m - pulse.true_range_m));
        }
        sum
    }
}

/// PSLR of a power cut centred on its peak by circular rotation, as the scorer centres its
/// periodic upsampled cut (`quality::measure`).
fn pslr_of(values: &[Complex<f64>], spacing_m: f64) -> Result<f64, String> {
    let n = values.len();
    let power: Vec<f64> = values.iter().map(|v| v.norm_sqr()).collect();
    let peak = (0..n).fold(0, |b, i| if power[i] > power[b] { i } else { b });
    let centre = n / 2;
    let cut: Vec<f64> = (0..n).map(|i| power[(peak + n + i - centre) % n]).collect();
    analyse_cut(&cut, spacing_m, None).map(|m| m.pslr_db)
}

/// The azimuth PSLR of `response` as the scorer measures it (module doc): `chip` rows of
/// `grid` about the target, upsampled `factor` times by FFT zero-padding, dB.
pub fn predicted_pslr_azimuth_db(
    response: &PixelResponse,
    grid: &ImageGrid,
    chip: usize,
    factor: usize,
) -> Result<f64, String> {
    let spacing = grid.azimuth_spacing_m;
    let row = ((response.x_m - grid.azimuth_origin_m) / spacing).round();
    let first = row - (chip / 2) as f64;
    let samples: Vec<Complex<f64>> = (0..chip)
        .map(|i| {
            let x = grid.azimuth_origin_m + (first + i as f64) * spacing;
            response.at(x - response.x_m)
        })
        .collect();
    let up = upsample_chip(&samples, chip, 1, factor, &mut FftPlanner::new());
    // One range sample upsampled `factor` times is constant along range: take column 0.
    let cut: Vec<Complex<f64>> = up.iter().step_by(factor).copied().collect();
    pslr_of(&cut, spacing / factor as f64)
}

/// The slow exact reference of [`predicted_pslr_azimuth_db`]: `R` evaluated directly at
/// `chip · factor` points `spacing/factor` apart centred on the target, no interpolation.
pub fn predicted_pslr_azimuth_db_reference(
    response: &PixelResponse,
    grid: &ImageGrid,
    chip: usize,
    factor: usize,
) -> Result<f64, String> {
    let step = grid.azimuth_spacing_m / factor as f64;
    let n = chip * factor;
    let values: Vec<Complex<f64>> = (0..n)
        .map(|i| response.at((i as f64 - (n / 2) as f64) * step))
        .collect();
    pslr_of(&values, step)
}
