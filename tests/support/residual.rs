//! The azimuth response that two-step MoCo along the true track predicts (MODEL.md §6), shared
//! by the test crates that check it (`paper.rs`, `focusers.rs`).
#![allow(dead_code)]

use num_complex::Complex;
use sarmoco::moco;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline;
use sarmoco::quality;
use sarmoco::scene::Scene;
use sarmoco::trajectory::nominal_position_m;

pub fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The predicted azimuth response of target `i` after MoCo along the true track: the
/// transform of the processed weighting times the phase that MoCo leaves (MODEL.md §6).
/// `moco_range_m(r_target)` is the range at which the applied correction is evaluated: the
/// target's own range for two-step MoCo, the reference range for first order only.
pub fn predicted_azimuth_cut(
    scene: &Scene,
    i: usize,
    moco_range_m: &dyn Fn(f64) -> f64,
) -> quality::CutMetrics {
    let (truth, _, _) = pipeline::true_motion(scene).unwrap();
    let t = &scene.targets[i];
    let r0 = scene.closest_range_m(t);
    let v = scene.platform.speed_mps;
    let h = scene.platform.altitude_m;
    let lambda = scene.radar.wavelength_m();
    let la = scene.radar.antenna_length_m;
    let band = scene.azimuth_band_hz();
    let window = scene.processing.azimuth_window.clone();
    let r_moco = moco_range_m(r0);
    // Residual range error at slow time t: true range change minus the applied correction.
    let residual_m = |time: f64| {
        let p = truth.apc_position_m(time);
        let n = nominal_position_m(time, v, h);
        (dist(&p, &t.position_m) - dist(&n, &t.position_m)) - moco::los_error_m(&p, &n, r_moco)
    };
    // Doppler f ↔ slow time by stationary phase on the nominal geometry:
    // f = 2v sin φ / λ, sin φ = (x_T − v t)/R, so v t = x_T − R0 tan φ.
    let weight = move |f: f64| {
        let s = f * lambda / (2.0 * v);
        let time = (t.position_m[0] - r0 * s / (1.0 - s * s).sqrt()) / v;
        let phase = -4.0 * std::f64::consts::PI * residual_m(time) / lambda;
        let amp = window.weight(f / band) * sinc(la * f / (2.0 * v)).powi(2);
        Complex::from_polar(amp, phase)
    };
    quality::theory_cut(&weight, band, v, None).expect("a measurable predicted response")
}
