//! # Motion compensation, two-step
//!
//! The reference track is the nominal straight track `P_nom(t) = (v t, 0, H)`. For a target at
//! broadside the line-of-sight error of the **estimated** track `P̂` is (MODEL.md §6)
//!
//! `Δr(t; r) = |P̂(t) − T(r)| − |P_nom(t) − T(r)|`, with `T(r) = (v t, sqrt(r² − H²), 0)`,
//!
//! evaluated exactly (its linear form is `−dy sin θ + dz cos θ`).
//!
//! - **First order** ([`FirstOrder`]): range-invariant, at the reference range `r_ref` (swath
//!   centre). Per pulse, after range compression, the range spectrum is multiplied by
//!   `exp(+j4π (f0 + f_τ) Δr_ref(t) / c)`, which removes the phase error and the envelope shift
//!   at `r_ref` together. It must be pulse by pulse: the seed's motion moves the LOS by up to
//!   0.3 λ between pulses, so its raw azimuth phase is aliased.
//! - **Second order** ([`SecondOrder`]): the range-dependent rest,
//!   `exp(+j4π [Δr(t; r) − Δr_ref(t)] / λ)` per range bin `r`. The range-Doppler focuser applies it
//!   after RCMC, back in azimuth time (the accurate order of MODEL.md §6), so that the
//!   correction meets each target in the range bin it has been migrated to.
//!
//! **Topography** (`processing.dem`): with a DEM that is not flat, `T(r)` is the DEM point at
//! zero Doppler and slant range `r` from the nominal track at each pulse,
//! `T = (v t, y, h(v t, y))` with `y² + (H − h)² = r²`
//! ([`crate::scene::topography::ground_point`]), for the first-order reference range and every
//! second-order range bin alike: the LOS angle `θ` then follows the terrain's height, and the
//! `dy sin θ − dz cos θ` error of an elevated target is corrected (issue 18). Each DEM point
//! costs a few height lookups per pulse and bin, so the flat DEM keeps the one-square-root
//! path below, bit for bit.
//!
//! **Squint** (`radar.squint_deg = θ_sq`): the beam centre looks `θ_sq` ahead, so the LOS
//! of both steps is the squinted one: `T(r)` is the point of closest-approach range `r` at
//! `x = v t + r tan θ_sq` (`MocoGeometry::los_error_m`), evaluated exactly per pulse. An
//! along-track error `dx` then enters the LOS too, as `−dx sin θ_sq`. The range-dependent
//! step keys it by the zero-Doppler range of the bin, the range the focusers' RCMC has moved
//! each target to.
//!
//! Assumptions: targets on the DEM (on `z = 0` without one) for the second-order geometry; the
//! correction uses the LOS at beam centre, so an aperture-dependent residual of about
//! `dy sin θ · φ²/2` is left (MODEL.md §6), which [`aperture`] (SATA, `processing.moco =
//! "sata"`) removes after second order; along-track errors enter only through `Δr`, they are
//! not resampled out.

pub mod aperture;

use crate::numerics::phasor::{Phasors, rotate};
use crate::scene::{C_MPS, Scene};
use num_complex::Complex32;
use std::f64::consts::PI;

/// Exact LOS error `|P̂ − T(r)| − |P_nom − T(r)|` for a broadside ground target at slant
/// range `r_m` (MODEL.md §6).
#[inline]
pub fn los_error_m(estimated_m: &[f64; 3], nominal_m: &[f64; 3], r_m: f64) -> f64 {
    let h = nominal_m[2];
    let ground_m = (r_m * r_m - h * h).max(0.0).sqrt();
    let target = [nominal_m[0], ground_m, 0.0];
    let dist = |p: &[f64; 3]| {
        let d = [p[0] - target[0], p[1] - target[1], p[2] - target[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    dist(estimated_m) - dist(nominal_m)
}

/// Exact LOS error `|P̂ − T| − |P_nom − T|` to the DEM point `T` at zero Doppler and slant
/// range `r_m` from `nominal_m` (module doc, "Topography"); the flat-ground form inside the
/// nadir.
pub fn los_error_on_dem_m(
    estimated_m: &[f64; 3],
    nominal_m: &[f64; 3],
    r_m: f64,
    dem: &crate::scene::topography::Dem,
) -> f64 {
    let Some((y, z)) = dem.ground_point(nominal_m[0], r_m, nominal_m[2]) else {
        return los_error_m(estimated_m, nominal_m, r_m);
    };
    let target = [nominal_m[0], y, z];
    let dist = |p: &[f64; 3]| {
        let d = [p[0] - target[0], p[1] - target[1], p[2] - target[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    dist(estimated_m) - dist(nominal_m)
}

/// The estimated track's geometry, as the two MoCo steps need it.
#[derive(Debug, Clone)]
pub struct MocoGeometry {
    /// Estimated APC at each pulse.
    pub estimated_m: Vec<[f64; 3]>,
    pub speed_mps: f64,
    pub altitude_m: f64,
    pub prf_hz: f64,
    pub reference_range_m: f64,
    pub carrier_hz: f64,
    /// `Δr_ref(t_k)`, cached: both steps need it for every pulse.
    reference_los_m: Vec<f64>,
    /// The processor's DEM (`processing.dem`; flat by default).
    pub dem: crate::scene::topography::Dem,
    /// `tan θ_sq` of the radar's squint (`radar.squint_deg`; 0 at broadside): the beam
    /// centre's target for range `r` is `r tan θ_sq` ahead of the APC (module doc, "Squint").
    pub squint_tan: f64,
}

impl MocoGeometry {
    pub fn new(scene: &Scene, estimated_m: Vec<[f64; 3]>) -> Self {
        let mut g = Self {
            estimated_m,
            speed_mps: scene.platform.speed_mps,
            altitude_m: scene.platform.altitude_m,
            prf_hz: scene.radar.prf_hz,
            reference_range_m: scene.swath.reference_range_m(),
            carrier_hz: scene.radar.carrier_hz,
            reference_los_m: Vec::new(),
            dem: scene.processing.dem.clone(),
            squint_tan: scene.radar.squint_tan(),
        };
        g.reference_los_m = (0..g.estimated_m.len())
            .map(|k| g.los_error_m(k, g.reference_range_m))
            .collect();
        g
    }

    pub fn nominal_m(&self, k: usize) -> [f64; 3] {
        [
            self.speed_mps * k as f64 / self.prf_hz,
            0.0,
            self.altitude_m,
        ]
    }

    /// `Δr(t_k; r)`, to the DEM point of range `r` (module doc).
    pub fn los_error_m(&self, k: usize, r_m: f64) -> f64 {
        if self.squint_tan != 0.0 {
            return self.squinted_los_error_m(k, r_m);
        }
        if self.dem.is_flat() {
            return los_error_m(&self.estimated_m[k], &self.nominal_m(k), r_m);
        }
        los_error_on_dem_m(&self.estimated_m[k], &self.nominal_m(k), r_m, &self.dem)
    }

    /// `Δr(t_k; r)` along the squinted beam centre: to the point of closest-approach range `r`
    /// (on the DEM, or `z = 0` inside the nadir or on flat ground) `r tan θ_sq` ahead of the
    /// nominal APC.
    fn squinted_los_error_m(&self, k: usize, r_m: f64) -> f64 {
        let nominal = self.nominal_m(k);
        let x = nominal[0] + r_m * self.squint_tan;
        let h = nominal[2];
        let flat = || ((r_m * r_m - h * h).max(0.0).sqrt(), 0.0);
        let (y, z) = if self.dem.is_flat() {
            flat()
        } else {
            self.dem.ground_point(x, r_m, h).unwrap_or_else(flat)
        };
        let dist =
            |p: &[f64; 3]| ((p[0] - x).powi(2) + (p[1] - y).powi(2) + (p[2] - z).powi(2)).sqrt();
        dist(&self.estimated_m[k]) - dist(&nominal)
    }

    /// `Δr_ref(t_k)` at the reference range.
    pub fn reference_los_error_m(&self, k: usize) -> f64 {
        self.reference_los_m[k]
    }

    /// True when the estimated track is the nominal one, so MoCo has nothing to do.
    pub fn is_nominal(&self) -> bool {
        (0..self.estimated_m.len()).all(|k| self.estimated_m[k] == self.nominal_m(k))
    }
}

/// First-order MoCo of the range-Doppler focuser's transposed array `[f_τ][t]` (one pulse per
/// sample): pulse `k` of the row at range frequency `f_τ` times
/// `exp(+j4π (f0 + f_τ) Δr_ref(t_k) / c)`. The phase is affine in `f_τ`, so from one row to
/// the next (`row_spacing_hz` apart) it advances by `4π Δf Δr_ref(t_k) / c`, and the focuser
/// forms each row's phasors by recurrence ([`crate::numerics::phasor::rotate_affine`]).
pub struct FirstOrder<'a> {
    geometry: &'a MocoGeometry,
    step: Phasors,
}

impl<'a> FirstOrder<'a> {
    pub fn new(geometry: &'a MocoGeometry, row_spacing_hz: f64) -> Self {
        let rad_per_m = 4.0 * PI * row_spacing_hz / C_MPS;
        let steps: Vec<f64> = geometry
            .reference_los_m
            .iter()
            .map(|dr| rad_per_m * dr)
            .collect();
        Self {
            geometry,
            step: Phasors::exact(&steps),
        }
    }

    /// The exact phases of the row at range frequency `range_frequency_hz`, into `phases`
    /// (one per pulse).
    pub fn phases(&self, range_frequency_hz: f64, phases: &mut [f64]) {
        let g = self.geometry;
        assert_eq!(
            phases.len(),
            g.reference_los_m.len(),
            "moco: the estimated track has {} positions, the data {} pulses",
            g.reference_los_m.len(),
            phases.len()
        );
        let rad_per_m = 4.0 * PI * (g.carrier_hz + range_frequency_hz) / C_MPS;
        for (p, &dr) in phases.iter_mut().zip(&g.reference_los_m) {
            *p = rad_per_m * dr;
        }
    }

    /// The phasors' advance from one row to the next.
    pub fn step(&self) -> &Phasors {
        &self.step
    }
}

/// Second-order MoCo phase: `+4π [Δr(t_k; r) − Δr_ref(t_k)] / λ` for a range bin at `r_m`.
///
/// For the broadside ground target `T(r) = (x_nom, g, 0)`, `g = sqrt(r² − H²)`, the estimated
/// range is `|P̂ − T|² = r² + A_k − 2 ŷ_k g` with `A_k = (x̂ − x_nom)² + ŷ² + ẑ² − H²`, so one
/// square root per sample gives `Δr` exactly (the same value as [`los_error_m`]).
pub struct SecondOrder {
    carrier_hz: f64,
    altitude_m: f64,
    /// `A_k`, `ŷ_k` and `Δr_ref(t_k)` per pulse, laid out for a vectorised loop.
    offset_m2: Vec<f64>,
    cross_m: Vec<f64>,
    reference_los_m: Vec<f64>,
    /// With a DEM that is not flat, the geometry itself: each bin's DEM point per pulse.
    terrain: Option<MocoGeometry>,
}

impl SecondOrder {
    pub fn new(g: &MocoGeometry) -> Self {
        let h2 = g.altitude_m * g.altitude_m;
        let offset_m2 = (0..g.estimated_m.len())
            .map(|k| {
                let p = &g.estimated_m[k];
                let dx = p[0] - g.speed_mps * k as f64 / g.prf_hz;
                dx * dx + p[1] * p[1] + p[2] * p[2] - h2
            })
            .collect();
        Self {
            carrier_hz: g.carrier_hz,
            altitude_m: g.altitude_m,
            offset_m2,
            cross_m: g.estimated_m.iter().map(|p| p[1]).collect(),
            reference_los_m: g.reference_los_m.clone(),
            // The squinted LOS (and any DEM) takes the exact per-pulse form.
            terrain: (!g.dem.is_flat() || g.squint_tan != 0.0).then(|| g.clone()),
        }
    }

    /// Multiplies one range bin's azimuth-time series (`series[k]` for pulse `k`) by the
    /// second-order correction for slant range `r_m`; `phases` is the caller's buffer,
    /// `series.len()` long.
    pub fn apply_with(&self, series: &mut [Complex32], r_m: f64, phases: &mut [f64]) {
        assert_eq!(
            series.len(),
            self.offset_m2.len(),
            "moco: the series has {} pulses, the track {}",
            series.len(),
            self.offset_m2.len()
        );
        let scale = 4.0 * PI * self.carrier_hz / C_MPS;
        if let Some(g) = &self.terrain {
            for (k, p) in phases.iter_mut().enumerate() {
                *p = scale * (g.los_error_m(k, r_m) - self.reference_los_m[k]);
            }
            return rotate(series, phases);
        }
        let h = self.altitude_m;
        let ground_m = (r_m * r_m - h * h).max(0.0).sqrt();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.phases_avx2(ground_m, scale, phases) };
            return rotate(series, phases);
        }
        self.phases(ground_m, scale, phases);
        rotate(series, phases);
    }

    /// [`Self::phases`] compiled for AVX2 (four square roots per instruction); the same
    /// operations, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn phases_avx2(&self, ground_m: f64, scale: f64, phases: &mut [f64]) {
        self.phases(ground_m, scale, phases);
    }

    /// The phase per pulse for the range bin whose ground range is `ground_m`.
    #[inline(always)]
    fn phases(&self, ground_m: f64, scale: f64, phases: &mut [f64]) {
        let h = self.altitude_m;
        let r2 = ground_m * ground_m + h * h;
        let r = r2.sqrt();
        for (((p, &a), &y), &reference) in phases
            .iter_mut()
            .zip(&self.offset_m2)
            .zip(&self.cross_m)
            .zip(&self.reference_los_m)
        {
            let los_m = (r2 + a - 2.0 * y * ground_m).max(0.0).sqrt() - r;
            *p = scale * (los_m - reference);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-square-root form of the second-order phase equals the exact `los_error_m`.
    #[test]
    fn second_order_phase_matches_the_exact_los_error() {
        let (v, h, prf, f0) = (150.0, 5000.0, 600.0, 9.6e9);
        let estimated: Vec<[f64; 3]> = (0..64)
            .map(|k| {
                let t = k as f64 / prf;
                [
                    v * t + 0.3 * (7.0 * t).sin(),
                    4.0 * (3.0 * t).cos(),
                    h - 1.5 * t,
                ]
            })
            .collect();
        let r_ref = 10_000.0;
        let mut g = MocoGeometry {
            estimated_m: estimated,
            speed_mps: v,
            altitude_m: h,
            prf_hz: prf,
            reference_range_m: r_ref,
            carrier_hz: f0,
            reference_los_m: Vec::new(),
            dem: Default::default(),
            squint_tan: 0.0,
        };
        g.reference_los_m = (0..64).map(|k| g.los_error_m(k, r_ref)).collect();
        let r = 8_900.0;
        let mut series = vec![Complex32::new(1.0, 0.0); 64];
        let mut phases = vec![0.0; series.len()];
        SecondOrder::new(&g).apply_with(&mut series, r, &mut phases);
        let scale = 4.0 * PI * f0 / C_MPS;
        for (k, s) in series.iter().enumerate() {
            let want = scale * (g.los_error_m(k, r) - g.reference_los_error_m(k));
            let got = (s.im as f64).atan2(s.re as f64);
            let diff = (got - want).rem_euclid(2.0 * PI);
            let diff = diff.min(2.0 * PI - diff);
            assert!(
                diff < 1e-5,
                "pulse {k}: phase {got:.6} rad, exact {want:.6} rad"
            );
        }
    }
}
