//! # The true attitude and the lever arm as the scene describes them
//!
//! `[attitude]` gives the body's roll `φ`, pitch `θ` and yaw `ψ` about its level, nominal
//! orientation, each a sum of sinusoids `A sin(2π f t + φ₀)` plus an optional turbulence part
//! (a stationary second-order Gauss-Markov process, as `[motion]`'s). `platform.lever_arm_m`
//! is the antenna phase centre (APC) relative to the navigation reference point (the IMU), in
//! the body frame. [`crate::trajectory::attitude`] draws the attitude and rotates the arm.
//!
//! ## Frames and the rotation convention
//! - The local frame is MODEL.md §2's: `x` along the nominal track, `y` horizontal
//!   cross-track toward the scene, `z` up (right-handed).
//! - The body frame coincides with it at zero attitude: `x_b` forward (the nose), `y_b`
//!   toward the antenna's side (the scene), `z_b` up.
//! - Body → local is the z-y-x (yaw-pitch-roll) sequence `R = R_z(ψ) R_y(θ) R_x(φ)`, each a
//!   right-handed rotation about the local axis named: positive roll turns `y_b` toward `z`
//!   (the antenna side rises), positive pitch turns `z_b` toward `x` (the nose drops), positive
//!   yaw turns `x_b` toward `y` (the nose swings toward the scene).
//!
//! ## The lever arm and the nominal track
//! The nominal track `(v t, 0, H)` and `platform.altitude_m` are the APC's at zero attitude,
//! as before attitude was modelled. The reference point therefore flies
//! `P_ref(t) = P_nom(t) − L + d(t)` (`d` from `[motion]`, which now describes the reference
//! point's deviation), and the APC `P(t) = P_ref(t) + R(t) L = P_nom(t) + d(t) + (R(t) − I) L`.
//! The code carries every reference-point position shifted by `+L` (the APC it would give at
//! zero attitude), so that the constant cancels exactly and the arm enters as `(R − I) L`
//! only: with no attitude every track is the same, bit for bit, whatever the arm.

use super::motion::TURBULENCE_BOUND_SIGMAS;

/// The largest attitude magnitude per axis that validation accepts, degrees: the bound
/// `Σ|A| + 4σ` of each angle must stay below it. Beyond it the aircraft is manoeuvring, not
/// flying a SAR leg, and the inertial model's level-flight assumption (body axes ≈ local
/// axes, [`crate::sensors::inertial`]) no longer holds.
pub const MAX_ATTITUDE_DEG: f64 = 30.0;

/// Which attitude the navigated strategies turn the lever arm with (`fusion.lever_arm_attitude`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LeverArmAttitude {
    /// Each strategy its own estimate: the IMU's attitude for `imu` and the fusions, zero
    /// (the arm unrotated) for `none` and `geostar`, which have no attitude sensor.
    #[default]
    Estimated,
    /// The test hook: every strategy but `truth` takes the attitude as zero, i.e. ignores it,
    /// so the image shows what an unmodelled lever arm costs (`tests/lever_arm.rs`).
    Level,
}

impl LeverArmAttitude {
    pub fn name(self) -> &'static str {
        match self {
            LeverArmAttitude::Estimated => "estimated",
            LeverArmAttitude::Level => "level",
        }
    }
}

/// One sinusoidal attitude term `A sin(2π f t + φ₀)`, radians.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleSinusoid {
    pub amplitude_rad: f64,
    pub frequency_hz: f64,
    pub phase_rad: f64,
}

impl AngleSinusoid {
    pub fn value_rad(&self, t_s: f64) -> f64 {
        self.amplitude_rad
            * (2.0 * std::f64::consts::PI * self.frequency_hz * t_s + self.phase_rad).sin()
    }
}

/// The random attitude part of one axis: a stationary critically damped second-order
/// Gauss-Markov process, 1σ `std_rad`, autocorrelation `e⁻¹` at lag `correlation_s` (as
/// [`super::Turbulence`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleTurbulence {
    pub std_rad: f64,
    pub correlation_s: f64,
}

/// The true attitude model, roll, pitch and yaw (module doc). The default is no attitude:
/// the body stays level.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AttitudeModel {
    pub roll: Vec<AngleSinusoid>,
    pub pitch: Vec<AngleSinusoid>,
    pub yaw: Vec<AngleSinusoid>,
    /// Optional turbulence on roll, pitch, yaw.
    pub turbulence: [Option<AngleTurbulence>; 3],
}

impl AttitudeModel {
    /// Whether any attitude is modelled: without it the body is level at every time and the
    /// lever arm never moves the APC.
    pub fn is_present(&self) -> bool {
        !(self.roll.is_empty() && self.pitch.is_empty() && self.yaw.is_empty())
            || self.turbulence.iter().any(Option::is_some)
    }

    /// Per axis (roll, pitch, yaw), a bound on `|angle(t)|`, rad: `Σ|A_i|` plus
    /// [`TURBULENCE_BOUND_SIGMAS`] standard deviations, as [`super::MotionModel::axis_bounds_m`].
    pub fn axis_bounds_rad(&self) -> [f64; 3] {
        let terms = [&self.roll, &self.pitch, &self.yaw];
        std::array::from_fn(|axis| {
            let sines: f64 = terms[axis].iter().map(|s| s.amplitude_rad.abs()).sum();
            let random = self.turbulence[axis]
                .as_ref()
                .map_or(0.0, |t| TURBULENCE_BOUND_SIGMAS * t.std_rad);
            sines + random
        })
    }

    /// A bound on how far the attitude moves the APC, `|(R − I) L| ≤ |L| α`, m: `R` is a
    /// rotation by some angle `α` about some axis, `|(R − I) L| = 2 |L_⊥| sin(α/2) ≤ |L| α`,
    /// and the angle of a product of rotations is at most the sum of theirs, so
    /// `α ≤ |φ| + |θ| + |ψ|` ([`Self::axis_bounds_rad`]). Also `|(R − I) L| ≤ 2 |L|`.
    /// Exactly 0 without attitude or arm.
    pub fn lever_arm_bound_m(&self, lever_arm_m: [f64; 3]) -> f64 {
        let arm_m = lever_arm_m.iter().map(|c| c * c).sum::<f64>().sqrt();
        if arm_m == 0.0 || !self.is_present() {
            return 0.0;
        }
        let alpha: f64 = self.axis_bounds_rad().iter().sum();
        arm_m * alpha.min(2.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lever_arm_bound_is_the_arm_times_the_summed_angles() {
        let model = AttitudeModel {
            roll: vec![AngleSinusoid {
                amplitude_rad: 0.02,
                frequency_hz: 0.5,
                phase_rad: 0.0,
            }],
            yaw: vec![AngleSinusoid {
                amplitude_rad: -0.01,
                frequency_hz: 0.1,
                phase_rad: 1.0,
            }],
            turbulence: [
                None,
                Some(AngleTurbulence {
                    std_rad: 0.001,
                    correlation_s: 2.0,
                }),
                None,
            ],
            ..AttitudeModel::default()
        };
        let b = model.axis_bounds_rad();
        assert_eq!(b, [0.02, 0.004, 0.01], "axis bounds {b:?}");
        // |L| = 2 m, α ≤ 0.034 rad.
        let d = model.lever_arm_bound_m([0.0, 1.2, -1.6]);
        assert!(
            (d - 2.0 * 0.034).abs() < 1e-12,
            "bound {d} m, expected 0.068 m"
        );
        assert_eq!(
            AttitudeModel::default().lever_arm_bound_m([1.0, 0.0, 0.0]),
            0.0
        );
        assert_eq!(model.lever_arm_bound_m([0.0; 3]), 0.0);
    }
}
