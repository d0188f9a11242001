//! # Which pulses see which pixels, and with what weight
//!
//! The beam of backprojection's sums (module doc, "Weights" and "Squint"): the beam
//! coordinate `u` of a pixel seen from a pulse, and the cheap tests that skip pulses which see
//! none of a block of pixels. At broadside every expression is the one of before squint, bit
//! for bit; with `radar.squint_deg` they are taken about the squinted beam centre, `u =
//! (La/λ)(sin φ − sin θ_sq)` (echo.rs, "Squint"). A body-fixed antenna's pattern is taken
//! about each pulse's believed axis, `u = (La/λ)(ŝ · â_p − sin θ_sq)` ([`focus_pointed`],
//! parent module doc "Body-fixed antenna").

use super::{
    ChipCentre, Interpolation, Path, Projector, RangeSpectrum, Scene, Slc, focus_counted, focus_on,
};
use rustfft::FftPlanner;

impl Projector<'_> {
    /// Which pulses see which pixels, and what weight (MODEL.md §3, echo.rs "Squint"): the
    /// beam coordinate `u = (La/λ)(dx/R) − u_centre` of a pixel at lead `dx = x_pixel −
    /// x_APC` and range `R`, the pulse counting where `|u| ≤ 1`, weighted by
    /// [`Self::weight`]. At broadside the expression is the broadside one bit for bit.
    #[inline]
    pub(crate) fn beam_u(&self, dx_m: f64, range_m: f64) -> f64 {
        self.u_per_sin * dx_m / range_m - self.u_centre
    }

    /// The beam coordinate of pulse `p` seeing a pixel along the line of sight `(dx, dy, dz)`
    /// (pixel − APC, metres) of length `range_m`: [`Self::beam_u`] with the zero-Doppler
    /// antenna; with a body-fixed one `u = (La/λ)(ŝ · â_p) − u_centre`, `ŝ = (dx, dy, dz) / R`
    /// (module doc, "Body-fixed antenna"), the echo's own expression.
    #[inline]
    pub(crate) fn beam_u_at(&self, p: usize, los_m: [f64; 3], range_m: f64) -> f64 {
        match self.axes {
            None => self.beam_u(los_m[0], range_m),
            Some(axes) => {
                let a = &axes[p];
                let along = los_m[0] * a[0] + los_m[1] * a[1] + los_m[2] * a[2];
                self.u_per_sin * along / range_m - self.u_centre
            }
        }
    }

    /// Whether a pulse may see a pixel whose lead lies in `[lo, hi]` (the cheap test on the
    /// leads alone, [`Self::leads_m`]).
    #[inline]
    pub(crate) fn leads_meet(&self, lo: f64, hi: f64) -> bool {
        lo <= self.leads_m.1 && hi >= self.leads_m.0
    }

    /// Whether the main lobe may reach a pixel whose lead lies in `[lo, hi]` and whose range
    /// lies in `rc ± slack_m`: `|u| ≤ 1` for some of them. At broadside the test of before
    /// squint, `(La/λ) min|dx| ≤ rc + slack`.
    #[inline]
    pub(crate) fn lobe_may_reach(&self, lo: f64, hi: f64, rc: f64, slack_m: f64) -> bool {
        if self.u_centre == 0.0 {
            let min_dx = if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                -hi
            } else {
                0.0
            };
            return self.u_per_sin * min_dx <= rc + slack_m;
        }
        let (r_lo, r_hi) = ((rc - slack_m).max(1.0), rc + slack_m);
        let sin_lo = (lo / r_lo).min(lo / r_hi);
        let sin_hi = (hi / r_lo).max(hi / r_hi);
        self.u_per_sin * sin_lo - self.u_centre <= 1.0
            && self.u_per_sin * sin_hi - self.u_centre >= -1.0
    }
}

/// [`focus_counted`] for a body-fixed antenna whose length axis the strategy believes to be
/// `axes[p]` at pulse `p` (module doc, "Body-fixed antenna"), by the slow exact path; `None`
/// is [`focus_counted`] itself.
pub fn focus_pointed(
    spectrum: &RangeSpectrum,
    scene: &Scene,
    track_m: &[[f64; 3]],
    axes: Option<&[[f64; 3]]>,
    centres: &[ChipCentre],
    planner: &mut FftPlanner<f32>,
) -> Result<(Slc, u64), String> {
    let Some(axes) = axes else {
        return focus_counted(spectrum, scene, track_m, centres, planner);
    };
    if axes.len() != track_m.len() {
        return Err(format!(
            "backprojection: {} antenna axes for {} track positions",
            axes.len(),
            track_m.len()
        ));
    }
    let path = Path::Reference(Interpolation::Cubic);
    focus_on(spectrum, scene, track_m, Some(axes), centres, planner, path)
}
