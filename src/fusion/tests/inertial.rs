//! # Tests of the inertial error-state smoother ([`crate::fusion::inertial_rts`])
//!
//! Its discretisation against the closed forms the simulator is tested against
//! (`sensors::inertial` module docs), the composition that makes a pulse a free node, and the
//! fast pulse evaluation against the exact smoother with every pulse a node.

use super::*;
use crate::fusion::inertial_rts::{AxisAid, ErrorStateModel, smooth};
use crate::scene::{ImuGrade, InertialErrors};
use crate::sensors::inertial::{GRAVITY_MPS2, Mechanisation};

const LEVEL: [f64; 3] = [0.0, 0.0, GRAVITY_MPS2];
// State indices (module docs): δr 0..3, δv 3..6, δψ 6..9, b 9..12, ε 12..15, s 15..18.
const Y: usize = 1;
const PSI_X: usize = 6;
const EPS_X: usize = 12;
const BA_Y: usize = 10;

fn spec_with(f: impl FnOnce(&mut InertialErrors)) -> InertialErrors {
    let mut e = InertialErrors::ZERO;
    f(&mut e);
    e
}

/// Over 30 s of level flight in one step, the transition's cross-track responses are the
/// closed forms with Schuler: to a gyro bias on roll `−R (t − sin(ω_s t)/ω_s)` per rad/s, to
/// a roll tilt `−R (1 − cos ω_s t)`, to a cross-track accelerometer bias
/// `(1 − cos ω_s t)/ω_s²`; and 1500 steps of 20 ms compose to the same matrix.
#[test]
fn transition_matches_the_schuler_closed_forms_and_composes() {
    let mech = Mechanisation::earth();
    let model = ErrorStateModel::new(&InertialErrors::ZERO, &mech);
    let (w, t) = (mech.schuler_rad_s, 30.0);
    let r_m = GRAVITY_MPS2 / (w * w);
    let (phi, _) = model.transition(LEVEL, t);
    let cases = [
        (EPS_X, -r_m * (t - (w * t).sin() / w), "gyro bias ε_x"),
        (PSI_X, -r_m * (1.0 - (w * t).cos()), "roll tilt"),
        (
            BA_Y,
            (1.0 - (w * t).cos()) / (w * w),
            "accelerometer bias b_y",
        ),
    ];
    for (col, want, what) in cases {
        let got = phi[(Y, col)];
        let rel = (got / want - 1.0).abs();
        println!("Φ(30 s)[δy, {what}] = {got:.9e}, closed form {want:.9e} (rel {rel:.1e})");
        assert!(rel < 1e-9, "{what}: {got} against {want} (rel {rel:e})");
    }
    let (step_phi, step_q) = model.transition(LEVEL, 0.02);
    let (mut p, mut q) = (step_phi, step_q);
    for _ in 1..1500 {
        p = step_phi * p;
        q = step_phi * q * step_phi.transpose() + step_q;
    }
    let scale = phi.abs().max();
    let d = (p - phi).abs().max() / scale;
    assert!(
        d < 1e-10,
        "1500 steps of 20 ms differ from one 30 s step by {d:e}"
    );
    let (_, q_one) = model.transition(LEVEL, t);
    let dq = (q - q_one).abs().max();
    assert!(
        dq <= 1e-12 * q_one.abs().max(),
        "Q composes with error {dq:e}"
    );
}

/// The process noise over 30 s against the random walks' closed forms (no Schuler they are
/// `q t³/3` for VRW and `g² q_ψ t⁵/20` for ARW on roll; Schuler changes them by
/// `O(ω_s² t²)` ≈ 1e-3): the same laws the simulator's 1000-seed test checks.
#[test]
fn process_noise_matches_the_random_walk_laws() {
    let mech = Mechanisation::earth();
    let (q_v, q_psi) = (0.03 / 60.0, 0.1f64.to_radians() / 60.0);
    let spec = spec_with(|e| {
        e.accel_vrw_mps_per_sqrt_s = [q_v, 0.0, 0.0];
        e.gyro_arw_rad_per_sqrt_s = [q_psi, 0.0, 0.0];
    });
    let model = ErrorStateModel::new(&spec, &mech);
    let t = 30.0;
    let (_, q) = model.transition(LEVEL, t);
    let bound = 2.0 * (mech.schuler_rad_s * t).powi(2);
    for (i, want, what) in [
        (0, q_v * q_v * t.powi(3) / 3.0, "VRW var δx"),
        (
            Y,
            (GRAVITY_MPS2 * q_psi).powi(2) * t.powi(5) / 20.0,
            "ARW var δy",
        ),
        (PSI_X, q_psi * q_psi * t, "ARW var δψ_x"),
    ] {
        let rel = (q[(i, i)] / want - 1.0).abs();
        println!(
            "Q(30 s) {what} = {:.6e}, law {want:.6e} (rel {rel:.1e})",
            q[(i, i)]
        );
        assert!(
            rel < bound,
            "{what}: {} against {want} (rel {rel:e} > {bound:e})",
            q[(i, i)]
        );
    }
}

/// The pipeline's fast pulse evaluation (Hermite between 20 ms nodes) against the exact
/// smoother with all pulse times as nodes, on the seed motion with a tactical IMU over 6 s:
/// means within 1e-6 m (the random walks' in-cell share, module docs), 1σ within 1 %.
#[test]
fn fast_pulse_evaluation_matches_the_exact_smoother() {
    const T_S: f64 = 6.0;
    let spec = ImuGrade::Tactical.preset().to_si();
    let model = crate::scene::seed_model();
    let truth = TrueTrajectory::new(&model, SPEED_MPS, ALTITUDE_M, T_S, 0).unwrap();
    let (mut imu, g, a) = seed_configs();
    imu.inertial = Some(spec);
    let nav = simulate(&truth, T_S, &imu, &g, &a, 7).unwrap();
    let t = pulse_times_s((T_S * PRF_HZ) as usize + 1, PRF_HZ);
    let ms = |track: &Track, t_s: &[f64]| interpolate_cubic(track, t_s).unwrap();
    let imu_g = ms(&nav.imu, &nav.geostar_t_s);
    let imu_a = ms(&nav.imu, &nav.altimeter_t_s);
    let zx: Vec<f64> = (0..nav.geostar_t_s.len())
        .map(|i| nav.geostar_xy_m[i][0] - imu_g.position_m[i][0])
        .collect();
    let zy: Vec<f64> = (0..nav.geostar_t_s.len())
        .map(|i| nav.geostar_xy_m[i][1] - imu_g.position_m[i][1])
        .collect();
    let zz: Vec<f64> = (0..nav.altimeter_t_s.len())
        .map(|i| nav.altimeter_z_m[i] - imu_a.position_m[i][2])
        .collect();
    let aids = [
        AxisAid {
            t_s: &nav.geostar_t_s,
            z_m: &zx,
            variance_m2: g.variance_m2,
        },
        AxisAid {
            t_s: &nav.geostar_t_s,
            z_m: &zy,
            variance_m2: g.variance_m2,
        },
        AxisAid {
            t_s: &nav.altimeter_t_s,
            z_m: &zz,
            variance_m2: a.std_m * a.std_m,
        },
    ];
    let m = ErrorStateModel::new(&spec, &Mechanisation::earth());
    let fast = smooth(&m, &nav.imu, &aids, &t, false).unwrap();
    let exact = smooth(&m, &nav.imu, &aids, &t, true).unwrap();
    let (mut d_mean, mut d_sigma) = (0.0f64, 0.0f64);
    for i in 0..t.len() {
        for k in 0..3 {
            d_mean = d_mean.max((fast.error_m[i][k] - exact.error_m[i][k]).abs());
            d_sigma = d_sigma.max((fast.sigma_m[i][k] / exact.sigma_m[i][k] - 1.0).abs());
        }
    }
    println!(
        "fast against exact over {} pulses: max |Δ mean| {d_mean:.2e} m, max |Δσ/σ| {d_sigma:.2e}",
        t.len()
    );
    assert!(d_mean < 1e-6, "means differ by up to {d_mean:e} m");
    assert!(d_sigma < 0.01, "1σ differs by up to {d_sigma:e} relative");
}
