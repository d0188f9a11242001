//! Autofocus `+pga` (issue 4) against the physics: a known quadratic phase error injected
//! through the IMU is estimated and removed, and on the seed scenario PGA improves what the
//! paper's IMU+GEOSTAR fusion leaves (MODEL.md §9: about 0.9 rad of QPE over 1.5 s, 1σ).
//! Focus is judged by azimuth IRW and peak level, and PSLR only next to truth (the PSLR trap,
//! MODEL.md §8).

use num_complex::Complex;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::quality::autofocus::AutofocusReport;
use sarmoco::quality::{self, TargetStatus};
use sarmoco::scene::{self, Scene};
use std::f64::consts::PI;

fn run(scene: &Scene, list: &[&str]) -> RunResult {
    let names: Vec<String> = list.iter().map(|s| s.to_string()).collect();
    pipeline::run(scene, &names, &Silent).expect("the scene runs")
}

fn by_name<'a>(r: &'a RunResult, n: &str) -> &'a pipeline::StrategyOutcome {
    r.strategies.iter().find(|s| s.name == n).unwrap()
}

/// The sinc²-weighted azimuth response (uniform window over `4v/La`) with a quadratic phase
/// of `edge_rad` at the band edge, i.e. at the main-lobe aperture edge.
fn qpe_cut(scene: &Scene, edge_rad: f64) -> quality::CutMetrics {
    let v = scene.platform.speed_mps;
    let la = scene.radar.antenna_length_m;
    let band = scene.azimuth_band_hz();
    let w = move |f: f64| {
        Complex::from_polar(
            sinc(la * f / (2.0 * v)).powi(2),
            edge_rad * (2.0 * f / band).powi(2),
        )
    };
    quality::theory_cut(&w, band, v, None).expect("a measurable response")
}

/// A quadratic phase error of π at the main-lobe aperture edge, from the IMU's cross-track
/// systematic coefficient `c2` alone (every other error off, no true motion). Over the
/// aperture of a target at `t_n`, `c2 t²` is `c2 (t_n + τ)²`: a linear term (an azimuth
/// shift) plus `c2 τ²`, which gives `φe = 4π/λ · c2 (T/2)² sin θ` at `τ = T/2`.
#[test]
fn pga_removes_a_known_quadratic_phase_error() {
    let base = scene::load("paper", &[]).unwrap();
    let lambda = base.radar.wavelength_m();
    let r = base.swath.reference_range_m();
    let h = base.platform.altitude_m;
    let sin_theta = (r * r - h * h).sqrt() / r;
    let aperture_s = 2.0 * base.half_aperture_m(r) / base.platform.speed_mps;
    let edge_rad = PI;
    let c2 = edge_rad * lambda / (4.0 * PI * (aperture_s / 2.0).powi(2) * sin_theta);
    eprintln!("aperture T = {aperture_s:.3} s at {r} m: c2 = {c2:.6} m/s² for φe = π");
    let set: Vec<String> = [
        "imu.random_std_m=0".to_string(),
        "geostar.variance_m2=0".into(),
        "altimeter.std_m=0".into(),
        "motion.cross_track=[]".into(),
        format!("imu.systematic_cross_track_m=[0.0, 0.0, {c2}]"),
    ]
    .to_vec();
    let scene = scene::load("paper", &set).unwrap();
    let result = run(&scene, &["imu", "imu+pga", "truth"]);
    let (imu, pga, truth) = (
        by_name(&result, "imu"),
        by_name(&result, "imu+pga"),
        by_name(&result, "truth"),
    );
    let af: &AutofocusReport = pga.autofocus.as_ref().expect("+pga reports its estimate");
    eprintln!(
        "PGA: {} iterations (updates {:.3?} rad), {} scatterers; true residual RMS {:.3} rad, \
         estimate − truth RMS {:.4} rad (bound π/16 = {:.3})",
        af.iterations,
        af.update_rms_rad,
        af.scatterers,
        af.true_residual_rms_rad,
        af.corrected_residual_rms_rad,
        PI / 16.0
    );
    // A QPE of π at the edge, detrended over a stretch of one aperture, has an RMS of
    // π·sqrt(4/45) ≈ 0.94 rad; the stretches here are one to three apertures long.
    assert!(
        af.true_residual_rms_rad > 0.5,
        "the injected error should be visible: true residual RMS {:.3} rad",
        af.true_residual_rms_rad
    );
    // Measured 0.070 rad: the bound π/16 is nearly three times that.
    assert!(
        af.corrected_residual_rms_rad < PI / 16.0,
        "PGA leaves {:.4} rad RMS against the true residual, bound π/16 = {:.4} rad",
        af.corrected_residual_rms_rad,
        PI / 16.0
    );

    // Before PGA: the IRW broadening the injected QPE predicts for the sinc²-weighted band.
    let ideal = qpe_cut(&scene, 0.0);
    let with_qpe = qpe_cut(&scene, edge_rad);
    let mean_irw = |s: &pipeline::StrategyOutcome| {
        s.measurements
            .iter()
            .map(|m| m.quality.irw_azimuth_m.expect("measurable"))
            .sum::<f64>()
            / s.measurements.len() as f64
    };
    let (irw_imu, irw_truth) = (mean_irw(imu), mean_irw(truth));
    eprintln!(
        "mean azimuth IRW: imu {irw_imu:.4} m (QPE π predicts {:.4} m), imu+pga {:.4} m, \
         truth {irw_truth:.4} m",
        with_qpe.irw_m,
        mean_irw(pga)
    );
    // Measured 1.1 % above the prediction (the band's QPE alone, not the rest of the chain).
    assert!(
        (irw_imu / with_qpe.irw_m - 1.0).abs() < 0.025,
        "imu mean azimuth IRW {irw_imu:.4} m, the injected QPE predicts {:.4} m (±2.5 %)",
        with_qpe.irw_m
    );
    assert!(with_qpe.irw_m > 1.05 * ideal.irw_m);

    // π/8 of QPE alone costs about 2 dB of PSLR here (MODEL.md §8: −39.6 → −37.6 dB), π/16
    // only half a dB (the lift grows as the square of the phase). PGA's residual is no pure
    // QPE: its 0.070 rad RMS lifted the PSLR by up to 0.65 dB, more than π/16 of QPE does,
    // so the PSLR bound below is the π/8 lift, three times the lift measured.
    let eighth = qpe_cut(&scene, PI / 8.0);
    let sixteenth = qpe_cut(&scene, PI / 16.0);
    let lift_db = eighth.pslr_db - ideal.pslr_db;
    eprintln!(
        "theory: PSLR {:.2} dB ideal, {:.2} dB with π/8 of QPE (lift {lift_db:.2} dB), {:.2} dB \
         with π/16 (lift {:.2} dB)",
        ideal.pslr_db,
        eighth.pslr_db,
        sixteenth.pslr_db,
        sixteenth.pslr_db - ideal.pslr_db
    );
    assert!(
        (ideal.pslr_db + 39.6).abs() < 0.05 && (eighth.pslr_db + 37.6).abs() < 0.05,
        "sinc²-weighted PSLR {:.3} dB ideal and {:.3} dB with π/8, MODEL.md §8 −39.6 and −37.6 \
         (± 0.05, their rounding)",
        ideal.pslr_db,
        eighth.pslr_db
    );

    for (m, t) in pga.measurements.iter().zip(&truth.measurements) {
        let (m, t) = (&m.quality, &t.quality);
        let n = &m.name;
        assert_eq!(m.status, TargetStatus::Ok, "{n} after PGA: {:?}", m.reason);
        let (irw, irw_t) = (m.irw_azimuth_m.unwrap(), t.irw_azimuth_m.unwrap());
        let (pslr, pslr_t) = (m.pslr_azimuth_db.unwrap(), t.pslr_azimuth_db.unwrap());
        eprintln!(
            "{n}: azimuth IRW {irw:.4} m (truth {irw_t:.4}), PSLR {pslr:.2} dB (truth {pslr_t:.2})"
        );
        // Measured within 0.07 %.
        assert!(
            (irw / irw_t - 1.0).abs() < 0.003,
            "{n}: azimuth IRW after PGA {irw:.4} m, truth {irw_t:.4} m (±0.3 %)"
        );
        assert!(
            (pslr - pslr_t).abs() <= lift_db,
            "{n}: azimuth PSLR after PGA {pslr:.2} dB, truth {pslr_t:.2} dB (±{lift_db:.2} dB, the \
             lift from π/8 of QPE)"
        );
    }
}

/// On the seed scenario, PGA on top of IMU+GEOSTAR improves the targets' mean azimuth IRW and
/// mean peak level on every one of five seeds.
#[test]
fn pga_improves_imu_geostar_on_the_seed_scenario() {
    for seed in 1..=5u64 {
        let scene = scene::load("paper", &[format!("seed={seed}")]).unwrap();
        let result = run(&scene, &["imu+geostar", "imu+geostar+pga"]);
        let (a, b) = (
            by_name(&result, "imu+geostar"),
            by_name(&result, "imu+geostar+pga"),
        );
        let n = a.measurements.len() as f64;
        let (mut irw, mut peak) = ([0.0f64; 2], [0.0f64; 2]);
        for (ma, mb) in a.measurements.iter().zip(&b.measurements) {
            let (qa, qb) = (&ma.quality, &mb.quality);
            // An unmeasurable target counts with the widest main lobe the search could hold.
            let wide = 2.0 * scene.processing.search_azimuth_m;
            irw[0] += qa.irw_azimuth_m.unwrap_or(wide) / n;
            peak[0] += qa.peak_db.unwrap_or(f64::NEG_INFINITY) / n;
            irw[1] += qb
                .irw_azimuth_m
                .unwrap_or_else(|| panic!("seed {seed}, {}: {:?}", qb.name, qb.reason))
                / n;
            peak[1] += qb.peak_db.unwrap() / n;
        }
        let af = b.autofocus.as_ref().unwrap();
        eprintln!(
            "seed {seed}: mean azimuth IRW imu+geostar {:.4} m, +pga {:.4} m; mean peak {:.2} dB, \
             +pga {:.2} dB; PGA {} iterations, estimate − truth RMS {:.3} rad of {:.3}",
            irw[0],
            irw[1],
            peak[0],
            peak[1],
            af.iterations,
            af.corrected_residual_rms_rad,
            af.true_residual_rms_rad
        );
        assert!(
            irw[1] < irw[0],
            "seed {seed}: mean azimuth IRW +pga {:.4} m, imu+geostar {:.4} m",
            irw[1],
            irw[0]
        );
        assert!(
            peak[1] > peak[0],
            "seed {seed}: mean peak +pga {:.2} dB, imu+geostar {:.2} dB",
            peak[1],
            peak[0]
        );
    }
}
