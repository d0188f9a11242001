//! # Tests of the fusions against the least-squares and Kalman/RTS theory (MODEL.md §9)

use super::*;
use crate::numerics::sampling::{pulse_times_s, sample_times_s};
use crate::numerics::stats::mean_std;
use crate::scene::{AltimeterConfig, GeostarConfig, ImuConfig, RandomKind};
use crate::sensors::simulate;
use crate::trajectory::TrueTrajectory;
use rayon::prelude::*;
use std::sync::OnceLock;

mod inertial;
mod rts;

// The seed scenario (MODEL.md §1, §9).
const DURATION_S: f64 = 30.0;
const SPEED_MPS: f64 = 150.0;
const ALTITUDE_M: f64 = 5000.0;
const PRF_HZ: f64 = 600.0;
const R_REF_M: f64 = 10_000.0;
const GEOSTAR_VAR_M2: f64 = 10.0;
const IMU_RANDOM_STD_M: f64 = 0.1;
const IMU_CORRELATION_S: f64 = 10.0;
/// The default, smooth second-order Gauss-Markov error (MODEL.md §4).
const IMU_KIND: RandomKind = RandomKind::GaussMarkov;
const DEGREE: usize = 2;
const N_SEEDS: u64 = 1000;

fn seed_truth() -> TrueTrajectory {
    let model = crate::scene::seed_model();
    TrueTrajectory::new(&model, SPEED_MPS, ALTITUDE_M, DURATION_S, 0).unwrap()
}

fn seed_configs() -> (ImuConfig, GeostarConfig, AltimeterConfig) {
    (
        ImuConfig {
            rate_hz: 50.0,
            systematic_m: [[0.0; 3], [0.0, 0.1, 0.01], [0.0; 3]],
            random_std_m: IMU_RANDOM_STD_M,
            random_kind: IMU_KIND,
            random_correlation_s: IMU_CORRELATION_S,
            inertial: None,
        },
        GeostarConfig {
            rate_hz: 5.0,
            variance_m2: GEOSTAR_VAR_M2,
        },
        AltimeterConfig {
            rate_hz: 5.0,
            std_m: 1.0,
        },
    )
}

fn pulses() -> Vec<f64> {
    pulse_times_s((DURATION_S * PRF_HZ) as usize + 1, PRF_HZ)
}

fn geostar_epochs() -> Vec<f64> {
    sample_times_s(DURATION_S, 5.0)
}

/// The fusion settings of sensors `(imu, g, a)` at polynomial degree `degree`.
fn config_of(
    degree: usize,
    (imu, g, a): &(ImuConfig, GeostarConfig, AltimeterConfig),
) -> FusionConfig {
    FusionConfig {
        degree,
        sensors: SensorModel::new(imu, g, a),
    }
}

fn run(strategy: Navigation, nav: &NavLog, t: &[f64]) -> EstimatedTrack {
    let config = config_of(DEGREE, &seed_configs());
    estimate(strategy, nav, t, SPEED_MPS, ALTITUDE_M, &config).unwrap()
}

/// Per seed: (imu y MS, fused y MS, fused y error at t = 0, 15, 30 s).
struct Mc {
    imu_ms: Vec<f64>,
    fused_ms: Vec<f64>,
    fused_err: Vec<[f64; 3]>,
}

fn monte_carlo() -> &'static Mc {
    static MC: OnceLock<Mc> = OnceLock::new();
    MC.get_or_init(|| {
        let truth = seed_truth();
        let (imu, g, a) = seed_configs();
        let t = pulses();
        let true_track = truth.sample(&t);
        let mid = t.len() / 2;
        let last = t.len() - 1;
        let rows: Vec<(f64, f64, [f64; 3])> = (0..N_SEEDS)
            .into_par_iter()
            .map(|seed| {
                let nav = simulate(&truth, DURATION_S, &imu, &g, &a, seed).unwrap();
                let e_imu = run(Navigation::Imu, &nav, &t);
                let e_fused = run(Navigation::ImuGeostar, &nav, &t);
                let r_imu =
                    nav_rms(&e_imu.track, &true_track, R_REF_M, SPEED_MPS, ALTITUDE_M).unwrap();
                let r_fused =
                    nav_rms(&e_fused.track, &true_track, R_REF_M, SPEED_MPS, ALTITUDE_M).unwrap();
                let err = |i: usize| e_fused.track.position_m[i][1] - true_track.position_m[i][1];
                (
                    r_imu.y.powi(2),
                    r_fused.y.powi(2),
                    [err(0), err(mid), err(last)],
                )
            })
            .collect();
        Mc {
            imu_ms: rows.iter().map(|r| r.0).collect(),
            fused_ms: rows.iter().map(|r| r.1).collect(),
            fused_err: rows.iter().map(|r| r.2).collect(),
        }
    })
}

fn mean(v: &[f64]) -> f64 {
    mean_std(v).0
}

/// [`gm_residual_variance`] of the scenario's IMU random error, at its degree.
fn gm_residual(kind: RandomKind, epochs: &[f64], eval: &[f64], std_m: f64, tau_s: f64) -> Vec<f64> {
    gm_residual_variance(kind, std_m, tau_s, epochs, DEGREE, eval).expect("an identifiable fit")
}

/// [`gm_residual_variance`] in its analytic cases. White noise at the epochs themselves is
/// ordinary least squares: the residual at epoch `i` has variance `σ² (1 − h_i)`, `h_i` the
/// leverage, so the mean over the epochs is `σ² (n − p)/n`. A process whose correlation time
/// is 10⁶ times the flight is nearly a constant, which the polynomial absorbs: the residual
/// of the second-order kind, `ρ(s) = 1 − s²/(2τ²) + O(s³/τ³)`, is then of order
/// `σ² (T/τ)³ ≈ 10⁻¹⁸ σ²`.
#[test]
fn gm_residual_variance_meets_its_analytic_cases() {
    let epochs = geostar_epochs();
    let (n, p) = (epochs.len() as f64, (DEGREE + 1) as f64);
    let sigma2 = IMU_RANDOM_STD_M.powi(2);
    let white = gm_residual(RandomKind::White, &epochs, &epochs, IMU_RANDOM_STD_M, 1.0);
    let lev = ls_leverage(&epochs, DEGREE, &epochs).unwrap();
    let worst = white
        .iter()
        .zip(&lev)
        .map(|(v, h)| (v - sigma2 * (1.0 - h)).abs())
        .fold(0.0, f64::max);
    let (mean_white, ols) = (mean(&white), sigma2 * (n - p) / n);
    println!(
        "white noise at the {n} epochs: mean residual variance {mean_white:.8} m², OLS \
         σ²(n − p)/n = {ols:.8} m²; worst epoch differs by {worst:.1e} m²"
    );
    assert!(
        worst < 1e-12 * sigma2,
        "white noise: residual variance differs from σ²(1 − h) by {worst:e} m² at some epoch"
    );
    let flat = gm_residual(
        IMU_KIND,
        &epochs,
        &pulses(),
        IMU_RANDOM_STD_M,
        1e6 * DURATION_S,
    );
    let largest = flat.iter().copied().fold(0.0, f64::max);
    println!("τ = 10⁶ T: largest residual variance {largest:.1e} m² (σ² = {sigma2} m²)");
    assert!(
        largest.abs() < 1e-12 * sigma2,
        "a nearly constant process leaves {largest:e} m², expected ≈ 0"
    );
    assert!(
        gm_residual_variance(IMU_KIND, 0.1, 10.0, &epochs[..DEGREE], DEGREE, &epochs).is_none(),
        "a fit with fewer epochs than coefficients must be refused"
    );
}

/// Test 1: the same seed reproduces everything; another seed does not.
#[test]
fn same_seed_same_results_other_seed_differs() {
    let truth = seed_truth();
    let (imu, g, a) = seed_configs();
    let t = pulses();
    let nav1 = simulate(&truth, DURATION_S, &imu, &g, &a, 42).unwrap();
    let nav2 = simulate(&truth, DURATION_S, &imu, &g, &a, 42).unwrap();
    let nav3 = simulate(&truth, DURATION_S, &imu, &g, &a, 43).unwrap();
    assert_eq!(nav1, nav2);
    assert_ne!(nav1.imu, nav3.imu);
    assert_ne!(nav1.geostar_xy_m, nav3.geostar_xy_m);
    assert_ne!(nav1.altimeter_z_m, nav3.altimeter_z_m);
    for st in Navigation::ALL {
        if st == Navigation::Truth {
            continue;
        }
        let e1 = run(st, &nav1, &t);
        let e2 = run(st, &nav2, &t);
        let e3 = run(st, &nav3, &t);
        assert_eq!(e1, e2, "strategy {st} is not reproducible");
        let random = st != Navigation::None;
        assert_eq!(e1 != e3, random, "strategy {st}: seed dependence is wrong");
    }
}

/// Test 2: IMU-only cross-track RMS is the systematic drift's RMS (with the GM variance).
#[test]
fn imu_only_rms_is_the_drift_rms() {
    let t = pulses();
    let drift_ms = mean(
        &t.iter()
            .map(|&t| (0.1 * t + 0.01 * t * t).powi(2))
            .collect::<Vec<_>>(),
    );
    // The GM error is independent of the drift and adds its variance.
    let expected = (drift_ms + IMU_RANDOM_STD_M.powi(2)).sqrt();
    let mc = monte_carlo();
    let measured = mean(&mc.imu_ms).sqrt();
    println!(
        "imu cross-track RMS over {N_SEEDS} seeds: {measured:.4} m; analytic drift RMS \
         {:.4} m, with GM {expected:.4} m (MODEL.md §9 says 5.7 m)",
        drift_ms.sqrt()
    );
    assert!(
        (measured - expected).abs() < 0.02 * expected,
        "imu RMS {measured:.4} m, expected {expected:.4} m ± 2 %"
    );
}

/// Test 3: IMU+GEOSTAR cross-track RMS and pointwise std against LS theory.
#[test]
fn imu_geostar_rms_and_std_follow_the_leverage_formula() {
    let t = pulses();
    let epochs = geostar_epochs();
    let ls_rms = ls_theory_rms_m(&epochs, DEGREE, GEOSTAR_VAR_M2, &t);
    let brief_expected = (ls_rms.powi(2) + IMU_RANDOM_STD_M.powi(2)).sqrt();
    // Exact: LS noise plus the part of the GM error the quadratic does not absorb.
    let gm_res = gm_residual(IMU_KIND, &epochs, &t, IMU_RANDOM_STD_M, IMU_CORRELATION_S);
    let exact = (ls_rms.powi(2) + mean(&gm_res)).sqrt();
    let mc = monte_carlo();
    let measured = mean(&mc.fused_ms).sqrt();
    println!(
        "imu+geostar cross-track RMS over {N_SEEDS} seeds: {measured:.4} m; LS theory \
         {ls_rms:.4} m; sqrt(ls² + σ_rand²) = {brief_expected:.4} m; exact with GM residual \
         {exact:.4} m"
    );
    assert!(
        (measured - brief_expected).abs() < 0.10 * brief_expected,
        "imu+geostar RMS {measured:.4} m, expected {brief_expected:.4} m ± 10 %"
    );
    // The per-seed MS is a quadratic form in ~3 Gaussian coefficients: relative std ≈ 0.8,
    // so the pooled RMS has relative std ≈ 0.4/√N ≈ 1.3 % at N = 1000; allow 4σ.
    assert!(
        (measured - exact).abs() < 0.05 * exact,
        "imu+geostar RMS {measured:.4} m, expected exact theory {exact:.4} m ± 5 %"
    );

    let eval = [t[0], t[t.len() / 2], t[t.len() - 1]];
    let lev = ls_leverage(&epochs, DEGREE, &eval).unwrap();
    let gm_pt = gm_residual(
        IMU_KIND,
        &epochs,
        &eval,
        IMU_RANDOM_STD_M,
        IMU_CORRELATION_S,
    );
    // Sample std over N seeds has relative std 1/√(2N) ≈ 2.2 %; allow 4σ.
    let tol = 4.0 / (2.0 * N_SEEDS as f64).sqrt();
    for (j, label) in ["start", "mid-flight", "end"].iter().enumerate() {
        let errs: Vec<f64> = mc.fused_err.iter().map(|e| e[j]).collect();
        let m = mean(&errs);
        let std =
            (errs.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (errs.len() - 1) as f64).sqrt();
        let ls_std = (GEOSTAR_VAR_M2 * lev[j]).sqrt();
        let expected = (GEOSTAR_VAR_M2 * lev[j] + gm_pt[j]).sqrt();
        println!(
            "fused error std at {label} (t = {:.1} s): {std:.4} m; leverage σ·sqrt(h) = \
             {ls_std:.4} m; with GM residual {expected:.4} m",
            eval[j]
        );
        assert!(
            (std - expected).abs() < tol * expected,
            "fused error std at {label}: {std:.4} m, expected {expected:.4} m ± {:.1} %",
            100.0 * tol
        );
    }
}

/// Test 4: with noise-free aids and no IMU random error, the fit removes a quadratic drift on
/// every axis exactly (up to the spline's O(h⁴) error of the true motion, ~0.03 µm).
#[test]
fn noise_free_fit_recovers_the_truth() {
    let truth = seed_truth();
    let (mut imu, mut g, mut a) = seed_configs();
    imu.systematic_m = [[1.5, -0.2, 0.003], [0.0, 0.1, 0.01], [-2.0, 0.05, -0.02]];
    imu.random_std_m = 0.0;
    g.variance_m2 = 0.0;
    a.std_m = 0.0;
    let t = pulses();
    let nav = simulate(&truth, DURATION_S, &imu, &g, &a, 9).unwrap();
    let est = run(Navigation::ImuGeostar, &nav, &t);
    let true_track = truth.sample(&t);
    let max_err = est
        .track
        .position_m
        .iter()
        .zip(&true_track.position_m)
        .flat_map(|(e, p)| (0..3).map(move |k| (e[k] - p[k]).abs()))
        .fold(0.0, f64::max);
    assert!(
        max_err < 1e-6,
        "noise-free fusion max error {max_err:e} m, expected < 1e-6 m"
    );
    let fit = est.fit.unwrap();
    for axis in 0..3 {
        for (k, (&c, &c_true)) in fit.coefficients_m[axis]
            .iter()
            .zip(&imu.systematic_m[axis])
            .enumerate()
        {
            assert!(
                (c - c_true).abs() < 1e-9,
                "axis {axis} coefficient c{k}: fitted {c}, expected {c_true}"
            );
        }
    }
}

/// Test 7: a degree the epochs cannot support is an error naming the keys to change.
#[test]
fn too_few_epochs_is_an_error_naming_the_keys() {
    let truth = seed_truth();
    let (imu, mut g, a) = seed_configs();
    g.rate_hz = 0.05; // epochs at 0 and 20 s only
    let nav = simulate(&truth, DURATION_S, &imu, &g, &a, 1).unwrap();
    let t = pulses();
    let err = estimate(
        Navigation::ImuGeostar,
        &nav,
        &t,
        SPEED_MPS,
        ALTITUDE_M,
        &config_of(2, &(imu.clone(), g.clone(), a.clone())),
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("fusion.degree") && msg.contains("geostar.rate_hz"),
        "message does not name the keys: {msg}"
    );
    assert!(matches!(
        err,
        FusionError::TooFewEpochs {
            epochs: 2,
            degree: 2,
            ..
        }
    ));
    // Degree 1 fits two epochs.
    assert!(
        estimate(
            Navigation::ImuGeostar,
            &nav,
            &t,
            SPEED_MPS,
            ALTITUDE_M,
            &config_of(1, &(imu.clone(), g.clone(), a.clone()))
        )
        .is_ok()
    );
    assert_eq!(ls_theory_rms_m(&[0.0, 20.0], 2, 10.0, &t), f64::INFINITY);
    let no_truth = estimate(
        Navigation::Truth,
        &nav,
        &t,
        SPEED_MPS,
        ALTITUDE_M,
        &config_of(2, &(imu, g, a)),
    );
    assert_eq!(no_truth.unwrap_err(), FusionError::MissingTruth);
}

/// Per seed of a Kalman/RTS Monte Carlo: cross-track mean squares of LS and RTS, the
/// largest |RTS − LS| over pulses and axes, and the mean of (err/σ)² per axis.
struct RtsRow {
    ls_ms: f64,
    rts_ms: f64,
    max_diff_m: f64,
    z2: [f64; 3],
    /// Mean over pulses of the reported cross-track variance σ_y², m².
    sigma_ms: f64,
}

/// The LS leverage is `(p)/n` on average and `(d+1)²/n` at the ends (Legendre sum
/// `Σ (2k+1) P_k(±1)² / n`), the closed forms behind MODEL.md §9's numbers.
#[test]
fn leverage_matches_its_closed_forms() {
    let epochs = geostar_epochs();
    let n = epochs.len() as f64;
    let dense: Vec<f64> = (0..=30_000).map(|i| i as f64 * 1e-3).collect();
    let lev = ls_leverage(&epochs, 2, &dense).unwrap();
    let mean_lev = mean(&lev);
    assert!(
        (mean_lev * n / 3.0 - 1.0).abs() < 0.02,
        "mean leverage {mean_lev:.5}, expected ≈ 3/n = {:.5}",
        3.0 / n
    );
    let end = lev[lev.len() - 1];
    assert!(
        (end * n / 9.0 - 1.0).abs() < 0.05,
        "end leverage {end:.5}, expected ≈ 9/n = {:.5}",
        9.0 / n
    );
    let mid = lev[lev.len() / 2];
    assert!(
        (mid * n / 2.25 - 1.0).abs() < 0.05,
        "mid leverage {mid:.5}, expected ≈ 2.25/n = {:.5}",
        2.25 / n
    );
}

/// The exact LOS error of a pure cross-track offset matches its linear form −dy sin θ.
#[test]
fn los_error_of_a_cross_track_offset() {
    let t = pulses();
    let truth = Track {
        t_s: t.clone(),
        position_m: t
            .iter()
            .map(|&t| nominal_position_m(t, SPEED_MPS, ALTITUDE_M))
            .collect(),
    };
    let mut est = truth.clone();
    for p in &mut est.position_m {
        p[1] += 0.01;
    }
    let r = nav_rms(&est, &truth, R_REF_M, SPEED_MPS, ALTITUDE_M).unwrap();
    let sin_theta = (R_REF_M.powi(2) - ALTITUDE_M.powi(2)).sqrt() / R_REF_M;
    assert!(
        (r.los - 0.01 * sin_theta).abs() < 1e-7,
        "LOS RMS {} m, expected dy·sin θ = {} m",
        r.los,
        0.01 * sin_theta
    );
    assert!((r.y - 0.01).abs() < 1e-12 && r.x == 0.0 && r.z == 0.0);
}

/// [`gm_residual_variance`] against a Monte Carlo of the process itself: the sensors' exact
/// second-order Gauss-Markov series at the IMU rate, fitted at the GEOSTAR epochs (every
/// tenth sample) by an independent least-squares solve (SVD, monomials in scaled time), its
/// residual mean square over the IMU samples. Seeds are independent, so the SE is
/// std/√N; the residual MS has a relative std of about 0.7 per seed.
#[test]
fn gm_residual_variance_matches_a_monte_carlo_of_the_process() {
    use crate::numerics::gauss_markov::gauss_markov2_series;
    use nalgebra::{DMatrix, DVector};
    use rand::SeedableRng;
    const SEEDS: u64 = 20_000;
    let imu_t = sample_times_s(DURATION_S, 50.0);
    let epochs = geostar_epochs();
    let step = 10; // 50 Hz samples per 5 Hz epoch
    assert_eq!((imu_t.len() - 1) / step + 1, epochs.len());
    let theory = mean(&gm_residual(
        IMU_KIND,
        &epochs,
        &imu_t,
        IMU_RANDOM_STD_M,
        IMU_CORRELATION_S,
    ));
    let u = |t: f64| (2.0 * t - DURATION_S) / DURATION_S;
    let x = DMatrix::from_fn(epochs.len(), DEGREE + 1, |i, k| u(epochs[i]).powi(k as i32));
    let svd = x.svd(true, true);
    let per_seed: Vec<f64> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let e = gauss_markov2_series(
                imu_t.len(),
                1.0 / 50.0,
                IMU_RANDOM_STD_M,
                IMU_CORRELATION_S,
                &mut rng,
            );
            let y = DVector::from_iterator(epochs.len(), e.iter().step_by(step).copied());
            let coef = svd.solve(&y, 1e-12).unwrap();
            let fit = |t: f64| {
                (0..=DEGREE)
                    .map(|k| coef[k] * u(t).powi(k as i32))
                    .sum::<f64>()
            };
            mean(
                &imu_t
                    .iter()
                    .zip(&e)
                    .map(|(&t, &v)| (v - fit(t)).powi(2))
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let (ms, std) = mean_std(&per_seed);
    let se = std.unwrap() / (SEEDS as f64).sqrt();
    println!(
        "GM residual after the degree-{DEGREE} fit, {SEEDS} seeds: mean square {ms:.7} ± \
         {se:.7} m², gm_residual_variance {theory:.7} m² ({:+.2} SE)",
        (ms - theory) / se
    );
    assert!(
        (ms - theory).abs() < 4.0 * se,
        "GM residual mean square {ms:.7} m² by Monte Carlo, gm_residual_variance gives \
         {theory:.7} m² (4 SE = {:.7} m²)",
        4.0 * se
    );
}
