//! The stress scene (`scenes/stress.toml`, issue 20): C band, a 0.5 m antenna, 15° squint,
//! 300 MHz at 2 km. Each focuser's per-target IRW, PSLR and peak phase are printed against
//! exact backprojection at the near, centre and far targets;
//! - ω-K, exact for a straight track, stays within 2 % (IRW) and 0.5 dB (PSLR) of theory;
//! - the RDA and the CSA fall short by what their two documented approximations predict
//!   (docs/focusers.md, "Stress"): SRC evaluated at the reference range and the range-Doppler
//!   phase kept to second order in `f_τ`. The prediction is the response of the processed
//!   2-D band with the residual phase those two leave,
//!   `Φ(f_τ, f_η) = −(4π R0 / c)[√((f0 + f_τ)² − (c f_η / 2v)²) − f0 D − f_τ / D] − π f_τ² / K_src(R_ref)`,
//!   its range cut the transform of the band summed over Doppler and its azimuth cut the
//!   transform over Doppler summed over range frequency. Each range shortfall and the
//!   peak phase (focuser minus BP)
//!   must lie within a factor 2 of the predicted one (focuser's prediction minus the
//!   prediction without error), or within a resolution of it where the shortfall is small:
//!   0.3 % of IRW, 0.5 dB of PSLR (the at-theory tolerance), 3° of phase. The
//!   azimuth cut is printed and held within 3 % and 1 dB of BP: the approximations reach it
//!   only through the range-Doppler coupling, which the separable prediction does not
//!   resolve.
//!
//! The scene's scorer rule `quality.pslr_below_theory_db` is raised to 3 dB here: the RDA's
//! residual lowers some azimuth sidelobes by about 1 dB, and the test reads the PSLR it gets.
//! The run takes about a minute on the shared machine.

use num_complex::Complex;
use sarmoco::numerics::sinc::sinc;
use sarmoco::quality::{CutMetrics, TargetQuality, theory_cut};
use sarmoco::scene::{self, C_MPS, Scene};
use std::f64::consts::PI;

mod support {
    pub mod runs;
}
use support::runs::{run, targets, wrap_deg};

/// Samples per axis of the predicted 2-D band.
const N: usize = 384;

/// The predicted range and azimuth cuts, and the peak phase (rad), of a target at `r0_m`
/// focused with the RDA's approximations (`with_error`) or exactly.
fn predicted(scene: &Scene, r0_m: f64, with_error: bool) -> (CutMetrics, CutMetrics, f64) {
    let f0 = scene.radar.carrier_hz;
    let b = scene.radar.bandwidth_hz;
    let v = scene.platform.speed_mps;
    let la = scene.radar.antenna_length_m;
    let lambda = scene.radar.wavelength_m();
    let r_ref = scene.swath.reference_range_m();
    let fdc = scene.radar.doppler_centroid_hz(v);
    let ba = scene.azimuth_band_hz();
    let d_c = scene.radar.squint_cos();
    let f_tau = |i: usize| -0.5 * b + (i as f64 + 0.5) * b / N as f64;
    let f_eta = |k: usize| fdc - 0.5 * ba + (k as f64 + 0.5) * ba / N as f64;
    let phase = |ft: f64, fe: f64| {
        if !with_error {
            return 0.0;
        }
        let a = C_MPS * fe / (2.0 * v);
        let d = (1.0 - (lambda * fe / (2.0 * v)).powi(2)).sqrt();
        let g = ((f0 + ft).powi(2) - a * a).sqrt();
        let inv_ksrc = C_MPS * r_ref * fe * fe / (2.0 * v * v * f0.powi(3) * d.powi(3));
        -(4.0 * PI * r0_m / C_MPS) * (g - f0 * d - ft / d) - PI * ft * ft * inv_ksrc
    };
    let pattern = |fe: f64| sinc(la * (fe - fdc) / (2.0 * v)).powi(2);
    let mut band = vec![Complex::new(0.0, 0.0); N * N];
    for k in 0..N {
        for i in 0..N {
            band[k * N + i] = Complex::from_polar(pattern(f_eta(k)), phase(f_tau(i), f_eta(k)));
        }
    }
    let range_sum: Vec<Complex<f64>> = (0..N)
        .map(|i| (0..N).map(|k| band[k * N + i]).sum())
        .collect();
    let doppler_sum: Vec<Complex<f64>> = (0..N)
        .map(|k| band[k * N..(k + 1) * N].iter().sum())
        .collect();
    let at = |sums: &[Complex<f64>], lo: f64, width: f64, f: f64| {
        let i = (((f - lo) / width * N as f64).floor() as usize).min(N - 1);
        sums[i]
    };
    let range = theory_cut(
        &|f| at(&range_sum, -0.5 * b, b, f),
        b,
        0.5 * C_MPS * d_c,
        None,
    )
    .expect("a measurable predicted range cut");
    let azimuth = theory_cut(&|f| at(&doppler_sum, -0.5 * ba, ba, f), ba, v, None)
        .expect("a measurable predicted azimuth cut");
    let peak: Complex<f64> = band.iter().sum();
    (range, azimuth, peak.arg())
}

/// `measured` (focuser minus BP) against `predicted` (prediction minus exact): within a
/// factor 2, or within `resolution` of it (the scorer's and the prediction's own accuracy: a
/// small predicted shortfall cannot be held to a ratio).
fn check(label: &str, what: &str, measured: f64, predicted: f64, resolution: f64, unit: &str) {
    let ratio = measured / predicted;
    let within_factor = predicted.abs() > resolution && (0.5..=2.0).contains(&ratio);
    assert!(
        within_factor || (measured - predicted).abs() <= resolution,
        "{label}: {what} shortfall {measured:+.3}{unit}, predicted {predicted:+.3}{unit} \
         (ratio {ratio:.2}: bound 0.5 to 2, or within {resolution}{unit})"
    );
}

#[test]
fn stress_scene_wk_stays_at_theory_and_rda_csa_fall_short_as_predicted() {
    let scene = scene::load("stress", &["quality.pslr_below_theory_db=3".into()]).unwrap();
    let list = ["truth", "truth/csa", "truth/wk", "truth/bp"];
    let r = run(&scene, &list);
    let th = &r.theory;
    let bp = targets(&r, "truth/bp");
    let value = |q: &TargetQuality, what: &str| match what {
        "IRW rg" => q.irw_range_m.unwrap(),
        "IRW az" => q.irw_azimuth_m.unwrap(),
        "PSLR rg" => q.pslr_range_db.unwrap(),
        _ => q.pslr_azimuth_db.unwrap(),
    };
    for s in list {
        for (i, (q, b)) in targets(&r, s).iter().zip(&bp).enumerate() {
            let label = format!("stress {s} {}", q.name);
            let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
            eprintln!(
                "{label}: IRW rg {:.4} m ({:+.2} % of theory, {:+.2} % of BP) az {:.4} m \
                 ({:+.2} %, {:+.2} %); PSLR rg {:.2} dB ({:+.2} of theory, {:+.2} of BP) az \
                 {:.2} dB ({:+.2}, {:+.2}); peak phase {phase:+.2}° from BP",
                value(q, "IRW rg"),
                100.0 * (value(q, "IRW rg") / th.irw_range_m - 1.0),
                100.0 * (value(q, "IRW rg") / value(b, "IRW rg") - 1.0),
                value(q, "IRW az"),
                100.0 * (value(q, "IRW az") / th.irw_azimuth_m - 1.0),
                100.0 * (value(q, "IRW az") / value(b, "IRW az") - 1.0),
                value(q, "PSLR rg"),
                value(q, "PSLR rg") - th.pslr_range_db,
                value(q, "PSLR rg") - value(b, "PSLR rg"),
                value(q, "PSLR az"),
                value(q, "PSLR az") - th.pslr_azimuth_db,
                value(q, "PSLR az") - value(b, "PSLR az"),
            );
            match s {
                "truth/wk" | "truth/bp" => {
                    for (what, t) in [("IRW rg", th.irw_range_m), ("IRW az", th.irw_azimuth_m)] {
                        let d = value(q, what) / t - 1.0;
                        assert!(
                            d.abs() <= 0.02,
                            "{label}: {what} {:+.3} % from theory (bound 2 %)",
                            100.0 * d
                        );
                    }
                    for (what, t) in [
                        ("PSLR rg", th.pslr_range_db),
                        ("PSLR az", th.pslr_azimuth_db),
                    ] {
                        let d = value(q, what) - t;
                        assert!(
                            d.abs() <= 0.5,
                            "{label}: {what} {d:+.3} dB from theory (bound 0.5 dB)"
                        );
                    }
                }
                _ => {
                    let r0 = scene.closest_range_m(&scene.targets[i]);
                    let (rg, az, ph) = predicted(&scene, r0, true);
                    let (rg0, az0, ph0) = predicted(&scene, r0, false);
                    let pred = [
                        ("IRW rg", 100.0 * (rg.irw_m / rg0.irw_m - 1.0)),
                        ("IRW az", 100.0 * (az.irw_m / az0.irw_m - 1.0)),
                        ("PSLR rg", rg.pslr_db - rg0.pslr_db),
                        ("PSLR az", az.pslr_db - az0.pslr_db),
                    ];
                    let phase_pred = wrap_deg(ph - ph0);
                    eprintln!(
                        "{label}: predicted shortfall IRW rg {:+.2} % az {:+.2} %, PSLR rg \
                         {:+.2} az {:+.2} dB, phase {phase_pred:+.2}°",
                        pred[0].1, pred[1].1, pred[2].1, pred[3].1
                    );
                    for (what, p) in pred {
                        if what.ends_with("az") {
                            // The approximations are range-frequency phase errors: in the
                            // azimuth cut they act only through the range-Doppler coupling,
                            // which the separable prediction does not resolve (it predicts
                            // −0.2 to −0.6 dB where −0.9 to +0.5 dB is measured). Bounded
                            // by the squint tolerances, not predicted.
                            let (m, bound, unit) = if what.starts_with("IRW") {
                                (100.0 * (value(q, what) / value(b, what) - 1.0), 3.0, " %")
                            } else {
                                (value(q, what) - value(b, what), 1.0, " dB")
                            };
                            assert!(
                                m.abs() <= bound,
                                "{label}: {what} {m:+.3}{unit} from BP (bound {bound}{unit})"
                            );
                            continue;
                        }
                        let (m, res, unit) = if what.starts_with("IRW") {
                            (100.0 * (value(q, what) / value(b, what) - 1.0), 0.3, " %")
                        } else {
                            (value(q, what) - value(b, what), 0.5, " dB")
                        };
                        check(&label, what, m, p, res, unit);
                    }
                    check(&label, "peak phase", phase, phase_pred, 3.0, "°");
                }
            }
        }
    }
}
