//! # True attitude and the lever arm it turns
//!
//! The body's roll, pitch and yaw over the flight ([`crate::scene::AttitudeModel`]: sinusoids
//! evaluated exactly at any time, plus turbulence drawn once as a cubic spline through a
//! second-order Gauss-Markov series, exactly as the motion's, [`super`]), and the rotations
//! that carry the lever arm from the body frame to the local frame.
//!
//! - Body → local is `R = R_z(ψ) R_y(θ) R_x(φ)` (z-y-x, yaw-pitch-roll; conventions in
//!   [`crate::scene::attitude`]). [`body_to_local`] builds it, [`euler_of`] inverts it.
//! - The APC's offset from its zero-attitude position is `(R − I) L` ([`lever_arm_offset_m`];
//!   why `− I`: the nominal track is the APC's at zero attitude, scene module doc).
//! - An attitude estimate with the psi-angle error `δψ` of an INS (Groves §5.6, §14.2:
//!   `Ĉ = (I + [δψ×]) C`, small `δψ`) is `Ĉ = exp([δψ×]) C`: [`with_attitude_error`] forms it
//!   exactly as a rotation (Rodrigues' formula), so the estimate is a proper attitude whose
//!   first-order error is `δψ`.
//! - The turbulence of roll, pitch and yaw has ChaCha8 streams of its own
//!   (`STREAM_ATTITUDE`), distinct from the motion's: adding attitude to a scene leaves the
//!   motion's draws, and so the reference point's track, unchanged.
//!
//! ## References
//! - Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation Systems*,
//!   2nd ed., Artech House 2013, §2.2 (Euler angles, z-y-x), §5.6, §14.2 (attitude error).

use super::{TrajectoryError, check_finite, check_turbulence, turbulence_spline};
use crate::numerics::spline::CubicSpline;
use crate::scene::AttitudeModel;

/// ChaCha8 streams of the attitude's turbulence: roll, pitch, yaw.
const STREAM_ATTITUDE: [u64; 3] = [0x7501, 0x7502, 0x7503];

/// A 3 × 3 matrix, row-major.
pub type Matrix3 = [[f64; 3]; 3];

/// The true attitude `(φ, θ, ψ)` (roll, pitch, yaw) over the flight.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueAttitude {
    model: AttitudeModel,
    duration_s: f64,
    turbulence: [Option<CubicSpline>; 3],
}

impl TrueAttitude {
    /// Checks the model and draws its turbulence (if any) from `seed`.
    pub fn new(model: &AttitudeModel, duration_s: f64, seed: u64) -> Result<Self, TrajectoryError> {
        check_finite("platform.duration_s", duration_s)?;
        for (axis, terms) in [
            ("roll", &model.roll),
            ("pitch", &model.pitch),
            ("yaw", &model.yaw),
        ] {
            for (i, s) in terms.iter().enumerate() {
                check_finite(
                    &format!("attitude.{axis}[{i}].amplitude_rad"),
                    s.amplitude_rad,
                )?;
                check_finite(
                    &format!("attitude.{axis}[{i}].frequency_hz"),
                    s.frequency_hz,
                )?;
                check_finite(&format!("attitude.{axis}[{i}].phase_rad"), s.phase_rad)?;
            }
        }
        let mut turbulence: [Option<CubicSpline>; 3] = [None, None, None];
        for axis in 0..3 {
            let Some(turb) = &model.turbulence[axis] else {
                continue;
            };
            check_turbulence(
                (format!("attitude.turbulence_std_rad[{axis}]"), turb.std_rad),
                (
                    "attitude.turbulence_correlation_s".into(),
                    turb.correlation_s,
                ),
            )?;
            turbulence[axis] = Some(turbulence_spline(
                turb.std_rad,
                turb.correlation_s,
                duration_s,
                seed,
                STREAM_ATTITUDE[axis],
            )?);
        }
        Ok(Self {
            model: model.clone(),
            duration_s,
            turbulence,
        })
    }

    /// Roll, pitch and yaw at `t_s`, rad. Turbulence holds its end values outside the flight.
    pub fn angles_rad(&self, t_s: f64) -> [f64; 3] {
        let terms = [&self.model.roll, &self.model.pitch, &self.model.yaw];
        let t_clamped = t_s.clamp(0.0, self.duration_s);
        std::array::from_fn(|axis| {
            terms[axis].iter().map(|s| s.value_rad(t_s)).sum::<f64>()
                + self.turbulence[axis]
                    .as_ref()
                    .map_or(0.0, |sp| sp.eval(t_clamped))
        })
    }

    /// The attitude at each of `t_s`.
    pub fn sample(&self, t_s: &[f64]) -> Vec<[f64; 3]> {
        t_s.iter().map(|&t| self.angles_rad(t)).collect()
    }
}

fn mat_mul(a: &Matrix3, b: &Matrix3) -> Matrix3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn mat_vec(a: &Matrix3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// The body → local rotation `R = R_z(ψ) R_y(θ) R_x(φ)` of `[φ, θ, ψ]` (module doc).
pub fn body_to_local(angles_rad: [f64; 3]) -> Matrix3 {
    let [(sr, cr), (sp, cp), (sy, cy)] = angles_rad.map(f64::sin_cos);
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

/// The z-y-x Euler angles `[φ, θ, ψ]` of a rotation (the inverse of [`body_to_local`] for
/// `|θ| < 90°`): `θ = −asin R₃₁`, `φ = atan2(R₃₂, R₃₃)`, `ψ = atan2(R₂₁, R₁₁)`.
pub fn euler_of(r: &Matrix3) -> [f64; 3] {
    let pitch = (-r[2][0]).atan2(r[2][1].hypot(r[2][2]));
    [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
}

/// The body's x axis in the local frame, `R x̂ = (cos θ cos ψ, cos θ sin ψ, −sin θ)` (the
/// first column of [`body_to_local`]; roll turns about it and leaves it): the length axis of
/// a body-fixed antenna (`radar.antenna_steering = "body"`, echo.rs "Body-fixed antenna").
/// Exactly `(1, 0, 0)` at zero angles.
pub fn body_x_axis(angles_rad: [f64; 3]) -> [f64; 3] {
    let r = body_to_local(angles_rad);
    [r[0][0], r[1][0], r[2][0]]
}

/// The APC's offset `(R − I) L` from its zero-attitude position, m (module doc). Exactly 0
/// for zero angles.
pub fn lever_arm_offset_m(angles_rad: [f64; 3], lever_arm_m: [f64; 3]) -> [f64; 3] {
    let rl = mat_vec(&body_to_local(angles_rad), lever_arm_m);
    std::array::from_fn(|i| rl[i] - lever_arm_m[i])
}

/// The attitude an INS with psi-angle error `δψ` (local frame, rad) reports for the true
/// attitude `angles_rad`: the Euler angles of `exp([δψ×]) R` (module doc).
pub fn with_attitude_error(angles_rad: [f64; 3], delta_psi_rad: [f64; 3]) -> [f64; 3] {
    let [a, b, c] = delta_psi_rad;
    let k = [[0.0, -c, b], [c, 0.0, -a], [-b, a, 0.0]];
    let k2 = mat_mul(&k, &k);
    let alpha = (a * a + b * b + c * c).sqrt();
    // Rodrigues: I + (sin α / α) K + ((1 − cos α) / α²) K², with the series below 1e-4 rad
    // (the next terms are α⁴/120 and α⁴/720 of the first two, below 1e-18).
    let (s, q) = if alpha < 1e-4 {
        (1.0 - alpha * alpha / 6.0, 0.5 - alpha * alpha / 24.0)
    } else {
        (alpha.sin() / alpha, (1.0 - alpha.cos()) / (alpha * alpha))
    };
    let rot: Matrix3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| f64::from(u8::from(i == j)) + s * k[i][j] + q * k2[i][j])
    });
    euler_of(&mat_mul(&rot, &body_to_local(angles_rad)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{AngleSinusoid, AngleTurbulence};

    #[test]
    fn each_elementary_rotation_turns_the_axes_as_documented() {
        let d = 0.3f64;
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-15);
        // Positive roll lifts y_b toward z; positive pitch drops the nose; positive yaw swings
        // the nose toward the scene (+y).
        let y_b = mat_vec(&body_to_local([d, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        assert!(close(y_b, [0.0, d.cos(), d.sin()]), "roll: y_b = {y_b:?}");
        let nose = mat_vec(&body_to_local([0.0, d, 0.0]), [1.0, 0.0, 0.0]);
        assert!(
            close(nose, [d.cos(), 0.0, -d.sin()]),
            "pitch: x_b = {nose:?}"
        );
        let nose = mat_vec(&body_to_local([0.0, 0.0, d]), [1.0, 0.0, 0.0]);
        assert!(close(nose, [d.cos(), d.sin(), 0.0]), "yaw: x_b = {nose:?}");
    }

    #[test]
    fn euler_angles_come_back_and_zero_attitude_moves_no_arm() {
        let angles = [0.2, -0.35, 1.1];
        let back = euler_of(&body_to_local(angles));
        for i in 0..3 {
            assert!(
                (back[i] - angles[i]).abs() < 1e-14,
                "axis {i}: {back:?} vs {angles:?}"
            );
        }
        assert_eq!(lever_arm_offset_m([0.0; 3], [0.3, -1.0, 2.0]), [0.0; 3]);
        assert_eq!(
            with_attitude_error(angles, [0.0; 3]).map(|a| (a * 1e12).round()),
            angles.map(|a| (a * 1e12).round())
        );
    }

    #[test]
    fn a_vertical_arm_under_roll_moves_the_apc_across_track_by_l_sin_phi() {
        // L = 1 m below the reference point, roll φ: (R − I) L = (0, sin φ, 1 − cos φ).
        let phi = 1f64.to_radians();
        let o = lever_arm_offset_m([phi, 0.0, 0.0], [0.0, 0.0, -1.0]);
        let expected = [0.0, phi.sin(), 1.0 - phi.cos()];
        for i in 0..3 {
            assert!(
                (o[i] - expected[i]).abs() < 1e-16,
                "offset {o:?}, expected {expected:?}"
            );
        }
    }

    #[test]
    fn a_small_attitude_error_at_level_attitude_is_the_euler_error() {
        // At level attitude δψ is, to first order, the roll, pitch and yaw errors themselves;
        // the second-order remainder is below |δψ|² = 1e-6 rad.
        let e = with_attitude_error([0.0; 3], [1e-3, -5e-4, 2e-4]);
        for (i, want) in [1e-3, -5e-4, 2e-4].into_iter().enumerate() {
            assert!(
                (e[i] - want).abs() < 1e-6,
                "axis {i}: {} rad, expected {want}",
                e[i]
            );
        }
    }

    #[test]
    fn an_attitude_error_is_a_rotation_by_delta_psi() {
        // Away from level the Euler-angle error is δψ to first order, with a remainder of
        // order |δψ| (|φ| + |θ| + |ψ|) (the Euler-rate matrix differs from I by the angles),
        // and the estimate is exactly the rotation exp([δψ×]) R: turning it back by −δψ
        // gives the truth.
        let angles = [0.02, -0.01, 0.015];
        let dpsi = [1e-3, -1e-3, 8.7e-3];
        let est = with_attitude_error(angles, dpsi);
        let bound = 9e-3 * 0.045 + 1e-4;
        for i in 0..3 {
            let err = est[i] - angles[i];
            assert!(
                (err - dpsi[i]).abs() < bound,
                "axis {i}: error {err} rad, δψ {} rad, bound {bound}",
                dpsi[i]
            );
        }
        let back = with_attitude_error(est, dpsi.map(|d| -d));
        for i in 0..3 {
            assert!(
                (back[i] - angles[i]).abs() < 1e-15,
                "axis {i}: {back:?} vs {angles:?}"
            );
        }
    }

    #[test]
    fn attitude_turbulence_is_seeded_and_on_its_own_streams() {
        let model = AttitudeModel {
            roll: vec![AngleSinusoid {
                amplitude_rad: 0.01,
                frequency_hz: 0.5,
                phase_rad: 0.0,
            }],
            turbulence: [
                Some(AngleTurbulence {
                    std_rad: 1e-3,
                    correlation_s: 1.0,
                }),
                None,
                None,
            ],
            ..AttitudeModel::default()
        };
        let a = TrueAttitude::new(&model, 10.0, 7).unwrap();
        let b = TrueAttitude::new(&model, 10.0, 7).unwrap();
        let c = TrueAttitude::new(&model, 10.0, 8).unwrap();
        assert_eq!(a.angles_rad(3.3), b.angles_rad(3.3));
        assert_ne!(a.angles_rad(3.3), c.angles_rad(3.3));
        // Without turbulence, the sinusoid exactly.
        let plain = TrueAttitude::new(
            &AttitudeModel {
                turbulence: [None, None, None],
                ..model
            },
            10.0,
            7,
        )
        .unwrap();
        let want = 0.01 * (2.0 * std::f64::consts::PI * 0.5 * 3.3).sin();
        assert_eq!(plain.angles_rad(3.3), [want, 0.0, 0.0]);
    }
}
