//! `imu+geostar-rts` with the inertial error state (issue 19): on `paper` with
//! `imu.model = "inertial"` and the tactical grade, the error-state Kalman/RTS smoother
//! (`fusion::inertial_rts`) against the paper's degree-2 least squares.
//!
//! (a) That `imu+geostar` leaves the gyro bias's cubic of the predicted size is
//! `tests/inertial_paper.rs`. Here, navigation only (no echo, no focusing), over seeds:
//! (b) the smoother's cross-track RMS error is below the least-squares one, and (c) its
//! reported 1σ is honest: the RMS over seeds and pulses of error/σ is 1 for a consistent
//! filter.
//!
//! ## The bounds, from theory
//! The smoothed error is a Gaussian process whose covariance the filter reports; if the
//! model is right, `E[(e/σ)²] = 1` at every pulse. The pooled mean square over one seed's
//! pulses is a weighted sum of χ²₁ variables with about `ν` effective degrees of freedom per
//! seed: the error is dominated by a few slow modes (the diffuse initial position and
//! velocity, the acceleration-like biases) plus the GEOSTAR noise the smoother leaves between
//! them, so `ν` is a few. Over `S` seeds the mean square has relative std `√(2/(ν S))`; the
//! test measures `ν` from the per-seed mean squares themselves (`ν̂ = 2 m²/var`) and prints it,
//! and the bound `[0.8, 1.2]` on the RMS of the issue is then about ±4σ at `S` = 50 for
//! `ν` ≈ 3 (σ of the RMS ≈ `½ √(2/(ν S))` = 0.05).
//!
//! One design choice makes the filter slightly pessimistic: it does not know the presets'
//! levelling (initial tilt = the tilt that cancels the horizontal accelerometer bias), so its
//! prior on the horizontal acceleration error is √2 wider than the truth's (which is 0).

use sarmoco::pipeline::{draw_true_motion, estimate, simulate_nav};
use sarmoco::scene::{self, Navigation};

/// Seeds of the consistency test (the 50).
const N_SEEDS: u64 = 50;

struct SeedResult {
    seed: u64,
    /// Cross-track RMS error of `imu+geostar` and `imu+geostar-rts`, m.
    ls_rms_y_m: f64,
    rts_rms_y_m: f64,
    /// Mean over pulses of (error/σ)² per axis x, y, z for the smoother.
    rts_ms_ratio: [f64; 3],
}

fn run_seed(seed: u64) -> SeedResult {
    let sets: Vec<String> = [
        "imu.model=inertial".to_string(),
        "imu.grade=tactical".to_string(),
        format!("seed={seed}"),
    ]
    .to_vec();
    let scene = scene::load("paper", &sets).unwrap();
    let (truth, pulse_t_s, true_track) = draw_true_motion(&scene).unwrap();
    let nav = simulate_nav(&scene, &truth).unwrap();
    let est = |s| estimate(s, &scene, nav.as_ref(), &truth, &pulse_t_s).unwrap();
    let ls = est(Navigation::ImuGeostar);
    let rts = est(Navigation::ImuGeostarRts);
    let sigma = rts.sigma_m.as_ref().expect("the smoother reports its 1σ");
    let n = pulse_t_s.len() as f64;
    let rms_y = |track: &[[f64; 3]]| {
        (track
            .iter()
            .zip(&true_track.position_m)
            .map(|(e, t)| (e[1] - t[1]).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    };
    let mut ms = [0.0; 3];
    for ((e, t), s) in rts
        .track
        .position_m
        .iter()
        .zip(&true_track.position_m)
        .zip(sigma)
    {
        for a in 0..3 {
            assert!(s[a] > 0.0 && s[a].is_finite(), "σ = {} on axis {a}", s[a]);
            ms[a] += ((e[a] - t[a]) / s[a]).powi(2) / n;
        }
    }
    SeedResult {
        seed,
        ls_rms_y_m: rms_y(&ls.track.position_m),
        rts_rms_y_m: rms_y(&rts.track.position_m),
        rts_ms_ratio: ms,
    }
}

fn mean(v: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = v.clone().count() as f64;
    v.sum::<f64>() / n
}

#[test]
fn inertial_rts_beats_the_ls_fit_and_reports_an_honest_sigma() {
    let results: Vec<SeedResult> = (1..=N_SEEDS).map(run_seed).collect();
    for r in &results {
        println!(
            "seed {:3}: cross-track RMS imu+geostar {:.4} m, imu+geostar-rts {:.4} m; \
             mean (e/σ)² x {:.3} y {:.3} z {:.3}",
            r.seed,
            r.ls_rms_y_m,
            r.rts_rms_y_m,
            r.rts_ms_ratio[0],
            r.rts_ms_ratio[1],
            r.rts_ms_ratio[2]
        );
    }
    let s = results.len() as f64;
    let ls = mean(results.iter().map(|r| r.ls_rms_y_m));
    let rts = mean(results.iter().map(|r| r.rts_rms_y_m));
    let wins = results
        .iter()
        .filter(|r| r.rts_rms_y_m < r.ls_rms_y_m)
        .count();
    let ratio: [f64; 3] =
        std::array::from_fn(|a| mean(results.iter().map(|r| r.rts_ms_ratio[a])).sqrt());
    // Effective degrees of freedom per seed of the y mean square: ν̂ = 2 m² / var.
    let m_y = ratio[1] * ratio[1];
    let var_y = results
        .iter()
        .map(|r| (r.rts_ms_ratio[1] - m_y).powi(2))
        .sum::<f64>()
        / (s - 1.0);
    let nu = 2.0 * m_y * m_y / var_y;
    let sigma_rms = 0.5 * (2.0 / (nu * s)).sqrt();
    println!(
        "{} seeds: mean cross-track RMS imu+geostar {ls:.4} m, imu+geostar-rts {rts:.4} m \
         (ratio {:.3}; the smoother lower on {wins}/{} seeds); RMS of error/σ x {:.3}, y {:.3}, \
         z {:.3}; y: ν̂ = {nu:.2} effective degrees of freedom per seed, so the RMS has σ ≈ \
         {sigma_rms:.3}",
        results.len(),
        rts / ls,
        results.len(),
        ratio[0],
        ratio[1],
        ratio[2]
    );
    assert!(
        rts < ls,
        "imu+geostar-rts's mean cross-track RMS {rts} m is not below imu+geostar's {ls} m"
    );
    assert!(
        (0.8..=1.2).contains(&ratio[1]),
        "cross-track RMS of error/σ = {} over {} seeds, outside [0.8, 1.2]",
        ratio[1],
        results.len()
    );
}

/// `sarmoco nav`'s library path with the inertial IMU: every strategy navigates, the
/// smoother's 1σ is there for the plot, and the figure's data builds (`nav` no longer
/// refuses the inertial IMU).
#[test]
fn nav_runs_and_plots_the_inertial_rts() {
    let sets = [
        "imu.model=inertial".to_string(),
        "imu.grade=tactical".to_string(),
    ];
    let scene = scene::load("paper", &sets).unwrap();
    let navigated = sarmoco::navigation::navigate(&scene, &Navigation::ALL).unwrap();
    let (_, rts, rms) = navigated
        .estimates
        .iter()
        .find(|(s, _, _)| *s == Navigation::ImuGeostarRts)
        .expect("imu+geostar-rts is navigated");
    let sigma = rts.sigma_m.as_ref().expect("the smoother reports its 1σ");
    assert_eq!(sigma.len(), rts.track.t_s.len());
    println!("seed 1: imu+geostar-rts navigation RMS {rms:?}");
    sarmoco::output::navplot::NavigationPlot::from_navigated(&scene, &navigated).unwrap();
}
