//! # SATA on a DEM: the residual at the point whose Doppler in the data is the subaperture's
//!
//! On a DEM both points of the residual lie on it ([`super`], Limits): `C(t)`, the DEM point
//! of the range bin at the pulse, and the target. The nominal mapping takes the target of
//! subaperture `f_i` at time `t` to be the DEM point `X(t, φ_i) = (v t + r tan φ_i, y, h)`,
//! `sin φ_i = λ f_i / (2v)`. That is its Doppler on the nominal track only. After two-step MoCo
//! the echo of a point `X` is `exp(−j k [|P_nom(t) − X| + δr_X(t)])`, `k = 4π/λ`, with
//! `δr_X(t) = [|P̂ − X| − |P_nom − X|] − [|P̂ − C(t)| − r]`, so its instantaneous Doppler is
//!
//! `f_X(t) = (2v/λ) sin φ_X − (2/λ) dδr_X/dt` (stationary phase, Cumming & Wong ch. 4;
//! `sin φ_X = (x_X − v t) / |P_nom − X|`).
//!
//! On a hill `C(t)` sweeps the slope as the beam moves, and `dδr_X/dt` carries
//! `−(∂ε/∂h) h'(v t) v` (ε the LOS error to a DEM point, `∂ε/∂h ≈ (dy cos θ + dz sin θ) /
//! (r sin θ)`): millimetres to centimetres per second here, a Doppler shift of about 1 Hz.
//! The nominal mapping then reads the correction of the point `δx ≈ r (dδr/dt) / v` away,
//! and, at fixed `t`, `ψ` changes along track by `(4π/λ)(∂ε/∂h) h'(x_T)`: an error that
//! grows with the **target's** along-track slope and does not shrink with `N`.
//!
//! The correction here takes the point whose actual Doppler is `f_i`: the fixed point of
//! `sin φ ← sin φ_i + (dδr_X/dt)(φ) / v`, from `φ_i`, with [`DOPPLER_STEPS`] steps per time
//! sample. `dδr_X/dt` is the central difference of `δr_X` at the fixed point `X` over one pulse
//! either side (the estimated track is linear between pulses; the difference of two
//! millimetre residuals computed in f64 is good to 10⁻⁶ m/s). Each step costs one DEM point
//! per subaperture and time sample, the two `C(t ± 1/PRF)` are shared by the subapertures;
//! the fast path warm-starts every DEM point from one nearby (the previous time sample's, the
//! previous step's, `C(t)`'s), the reference starts each from the flat point.
//! [`residual_on_dem_m`] is the slow reference: the same fixed point, iterated to convergence,
//! each term from the track and the DEM directly.

use super::ApertureResidual;
use crate::scene::topography::Dem;

/// Fixed-point steps of the Doppler mapping per time sample (module doc). Each step leaves the
/// contraction factor (about 10⁻², measured) times the previous shift: on the `terrain`
/// scene's flank the mapping moves `ψ` by up to 0.076 rad, one step leaves 5·10⁻⁴ rad of it
/// and two 3.5·10⁻⁶ rad (`tests`, `dem_mapping_matches_its_reference`).
pub const DOPPLER_STEPS: usize = 2;

/// The estimated APC one pulse either side of a time sample, and the nominal along-track
/// positions there: what the residual's rate needs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Around {
    before_m: [f64; 3],
    after_m: [f64; 3],
    x_before_m: f64,
    x_after_m: f64,
    /// `1 / (t_after − t_before)`, 0 for a one-pulse record.
    inv_dt_per_s: f64,
}

impl Around {
    pub(super) fn new(residual: &ApertureResidual, k: f64) -> Self {
        let last = (residual.estimated_m.len() - 1) as f64;
        let (lo, hi) = ((k - 1.0).max(0.0), (k + 1.0).min(last));
        let x = |k: f64| residual.speed_mps * k / residual.prf_hz;
        Self {
            before_m: residual.estimated_at_m(lo),
            after_m: residual.estimated_at_m(hi),
            x_before_m: x(lo),
            x_after_m: x(hi),
            inv_dt_per_s: if hi > lo {
                residual.prf_hz / (hi - lo)
            } else {
                0.0
            },
        }
    }

    /// The centre terms `|P̂ − C| − r` at the two sides, for [`BinOnDem::residual_rate_mps`].
    pub(super) fn centres_m(&self, bin: &BinOnDem) -> [f64; 2] {
        [
            bin.centre_m(&self.before_m, self.x_before_m),
            bin.centre_m(&self.after_m, self.x_after_m),
        ]
    }

    /// [`Self::centres_m`] with the DEM points warm-started from the ground range `y_m` of
    /// `C` at the time sample itself (0.25 m along track away).
    pub(super) fn centres_near_m(&self, bin: &BinOnDem, y_m: f64) -> [f64; 2] {
        let at = |apc: &[f64; 3], x: f64| dist(apc, &bin.point_near_m(x, Some(y_m))) - bin.r_m;
        [
            at(&self.before_m, self.x_before_m),
            at(&self.after_m, self.x_after_m),
        ]
    }
}

pub(super) fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// What one range bin's geometry on the DEM needs: the DEM, the range, the altitude, the
/// flat-surface point used inside the nadir, and the speed.
pub(super) struct BinOnDem<'a> {
    pub dem: &'a Dem,
    pub r_m: f64,
    pub altitude_m: f64,
    pub flat: (f64, f64),
    pub speed_mps: f64,
}

impl BinOnDem<'_> {
    /// The DEM point of the range bin at along-track `x_m`.
    pub fn point_m(&self, x_m: f64) -> [f64; 3] {
        let (y, z) = self
            .dem
            .ground_point(x_m, self.r_m, self.altitude_m)
            .unwrap_or(self.flat);
        [x_m, y, z]
    }

    /// [`Self::point_m`] warm-started from the ground range `y_start_m` of a point nearby, if
    /// any (`topography::ground_point_from`).
    pub fn point_near_m(&self, x_m: f64, y_start_m: Option<f64>) -> [f64; 3] {
        let Some(y0) = y_start_m else {
            return self.point_m(x_m);
        };
        let (y, z) = self
            .dem
            .ground_point_from(x_m, self.r_m, self.altitude_m, y0)
            .unwrap_or(self.flat);
        [x_m, y, z]
    }

    /// `|P̂ − X| − r / cos φ` for the DEM point `x` of the range bin at `tan φ` from the APC's
    /// nominal position.
    pub fn at_point_m(&self, apc_m: &[f64; 3], x: &[f64; 3], tan_squint: f64) -> f64 {
        dist(apc_m, x) - self.r_m * (1.0 + tan_squint * tan_squint).sqrt()
    }

    /// `|P̂ − C| − r` for the APC `apc_m` and the nominal along-track position `x_nom_m`.
    pub fn centre_m(&self, apc_m: &[f64; 3], x_nom_m: f64) -> f64 {
        dist(apc_m, &self.point_m(x_nom_m)) - self.r_m
    }

    /// `|P̂ − X| − |P_nom − X|` less the centre term `centre_m`: `δr_X` at one time.
    fn residual_at_m(&self, apc_m: &[f64; 3], x_nom_m: f64, x: &[f64; 3], centre_m: f64) -> f64 {
        dist(apc_m, x) - dist(&[x_nom_m, 0.0, self.altitude_m], x) - centre_m
    }

    /// `dδr_X/dt` at the fixed point `x` (central difference, module doc); `centres` are the
    /// centre terms at the two sides of `around`.
    pub fn residual_rate_mps(&self, around: &Around, centres: [f64; 2], x: &[f64; 3]) -> f64 {
        let before = self.residual_at_m(&around.before_m, around.x_before_m, x, centres[0]);
        let after = self.residual_at_m(&around.after_m, around.x_after_m, x, centres[1]);
        (after - before) * around.inv_dt_per_s
    }

    /// One step of the Doppler mapping: from `tan φ` of the current point `x` to the next
    /// `tan φ`, for the subaperture at `sin φ_i = sin_squint`.
    pub fn step_tan(&self, sin_squint: f64, rate_mps: f64) -> f64 {
        let s = (sin_squint + rate_mps / self.speed_mps).clamp(-0.999, 0.999);
        s / (1.0 - s * s).sqrt()
    }

    /// `|P̂ − X| − r / cos φ`, the target's half of `δr`, for `X` at `tan φ` from `x_nom_m`
    /// (at nominal range `r / cos φ`, a DEM point of the range bin).
    pub fn at_angle_m(&self, apc_m: &[f64; 3], x_nom_m: f64, tan_squint: f64) -> f64 {
        self.at_point_m(
            apc_m,
            &self.point_m(x_nom_m + self.r_m * tan_squint),
            tan_squint,
        )
    }
}

/// The slow reference of the DEM path (module doc): `δr`, metres, at the fractional pulse `k`
/// for the subaperture at `tan φ_i = tan_squint` in the range bin at `r_m`, on `dem`, the
/// mapping's fixed point taken with `steps` steps (`None`: until `sin φ` moves by less than
/// 10⁻¹⁴, at most 100 steps). Every term from the track and the DEM, nothing cached.
pub fn residual_on_dem_m(
    residual: &ApertureResidual,
    dem: &Dem,
    k: f64,
    r_m: f64,
    tan_squint: f64,
    steps: Option<usize>,
) -> f64 {
    let h = residual.altitude_m;
    let bin = BinOnDem {
        dem,
        r_m,
        altitude_m: h,
        flat: ((r_m * r_m - h * h).max(0.0).sqrt(), 0.0),
        speed_mps: residual.speed_mps,
    };
    let apc = residual.estimated_at_m(k);
    let x_nom = residual.speed_mps * k / residual.prf_hz;
    let around = Around::new(residual, k);
    let centres = around.centres_m(&bin);
    let sin_i = tan_squint / (1.0 + tan_squint * tan_squint).sqrt();
    let mut tan = tan_squint;
    for _ in 0..steps.unwrap_or(100) {
        let x = bin.point_m(x_nom + r_m * tan);
        let next = bin.step_tan(sin_i, bin.residual_rate_mps(&around, centres, &x));
        let moved = (next / (1.0 + next * next).sqrt() - tan / (1.0 + tan * tan).sqrt()).abs();
        tan = next;
        if steps.is_none() && moved < 1e-14 {
            break;
        }
    }
    bin.at_angle_m(&apc, x_nom, tan) - bin.centre_m(&apc, x_nom)
}
