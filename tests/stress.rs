//! The stress scene (`scenes/stress.toml`, issue 20): C band, a 0.5 m antenna, 15° squint,
//! 300 MHz at 2 km. Each focuser's per-target IRW, PSLR and peak phase are printed against
//! exact backprojection at the near, centre and far targets;
//! - ω-K, exact for a straight track, stays within 2 % (IRW) and 0.5 dB (PSLR) of theory;
//! - the RDA and the CSA fall short by what their two documented approximations predict
//!   (docs/focusers.md, "Stress"): SRC evaluated at the reference range and the range-Doppler
//!   phase kept to second order in `f_τ`. Those two leave the residual phase
//!   `Φ(f_τ, f_η) = −(4π R0 / c)[√((f0 + f_τ)² − (c f_η / 2v)²) − f0 D − f_τ / D] − π f_τ² / K_src(R_ref)`
//!   on the target's processed 2-D band. The prediction is the chip that band times `exp(jΦ)`
//!   forms on the focuser's own grid, scored by the same scorer (`tests/support/band_prediction.rs`),
//!   so range and azimuth IRW, PSLR and the peak phase are predicted together, the azimuth cut
//!   through the range-Doppler coupling included. Every shortfall (focuser minus BP) must lie
//!   within a factor 2 of the predicted one (prediction minus the error-free prediction), or
//!   within a resolution of it where the shortfall is small: 0.3 % of IRW, 0.5 dB of PSLR (the
//!   issue's at-theory tolerance), 3° of phase. The error-free prediction must itself be at
//!   theory (2 %, 0.5 dB).
//!
//! The scene's scorer rule `quality.pslr_below_theory_db` is raised to 3 dB here: the RDA's and
//! the CSA's residual lowers the far target's azimuth sidelobes by about 1.1 dB from theory
//! (0.9 dB from BP), and the test reads the PSLR it gets. That loss is the documented
//! approximations': the 2-D prediction gives −0.90 dB from the error-free chip against −0.93
//! (RDA) and −0.89 dB (CSA) measured from BP. The run takes about 45 s on the shared machine.

use sarmoco::pipeline::RunResult;
use sarmoco::quality::TargetQuality;
use sarmoco::scene;

mod support {
    pub mod band_prediction;
    pub mod runs;
}
use support::band_prediction::{predicted_measurement, rda_residual_rad};
use support::runs::{run, targets, wrap_deg};

/// The metrics the test reads, in its order: IRW range and azimuth (m), PSLR range and
/// azimuth (dB).
const METRICS: [&str; 4] = ["IRW rg", "IRW az", "PSLR rg", "PSLR az"];

fn value(q: &TargetQuality, what: &str) -> f64 {
    let v = match what {
        "IRW rg" => q.irw_range_m,
        "IRW az" => q.irw_azimuth_m,
        "PSLR rg" => q.pslr_range_db,
        _ => q.pslr_azimuth_db,
    };
    v.unwrap_or_else(|| panic!("{}: no {what} ({:?})", q.name, q.reason))
}

/// `a` against `b`: an IRW as a percentage, a PSLR as a difference in dB.
fn shortfall(what: &str, a: &TargetQuality, b: &TargetQuality) -> f64 {
    if what.starts_with("IRW") {
        100.0 * (value(a, what) / value(b, what) - 1.0)
    } else {
        value(a, what) - value(b, what)
    }
}

/// The predicted chips of each target on strategy `name`'s grid: with the RDA's residual
/// phase and without error.
fn predictions(
    r: &RunResult,
    scene: &scene::Scene,
    name: &str,
) -> Vec<(TargetQuality, TargetQuality)> {
    let grid = &r
        .strategies
        .iter()
        .find(|s| s.name == name)
        .expect("the strategy ran")
        .slc
        .grid;
    (0..scene.targets.len())
        .map(|i| {
            let r0 = scene.closest_range_m(&scene.targets[i]);
            let residual = |ft: f64, fe: f64| rda_residual_rad(scene, r0, ft, fe);
            let with = predicted_measurement(scene, grid, i, &r.theory, &residual).quality;
            let without = predicted_measurement(scene, grid, i, &r.theory, &|_, _| 0.0).quality;
            (with, without)
        })
        .collect()
}

/// `measured` (focuser minus BP) against `predicted` (prediction minus exact): within a
/// factor 2, or within `resolution` of it (the scorer's and the prediction's own accuracy: a
/// small predicted shortfall cannot be held to a ratio). A miss is added to `failures`, so
/// that every target's every line is printed before the test fails.
fn check(
    failures: &mut Vec<String>,
    label: &str,
    what: &str,
    [measured, predicted]: [f64; 2],
    resolution: f64,
    unit: &str,
) {
    let ratio = measured / predicted;
    let within_factor = predicted.abs() > resolution && (0.5..=2.0).contains(&ratio);
    if !(within_factor || (measured - predicted).abs() <= resolution) {
        failures.push(format!(
            "{label}: {what} shortfall {measured:+.3}{unit}, predicted {predicted:+.3}{unit} \
             (ratio {ratio:.2}: bound 0.5 to 2, or within {resolution}{unit})"
        ));
    }
}

#[test]
fn stress_scene_wk_stays_at_theory_and_rda_csa_fall_short_as_predicted() {
    let scene = scene::load("stress", &["quality.pslr_below_theory_db=3".into()]).unwrap();
    let list = ["truth", "truth/csa", "truth/wk", "truth/bp"];
    let r = run(&scene, &list);
    let th = &r.theory;
    let bp = targets(&r, "truth/bp");
    let mut failures = Vec::new();
    for s in list {
        let predicted = (!matches!(s, "truth/wk" | "truth/bp")).then(|| predictions(&r, &scene, s));
        for (i, (q, b)) in targets(&r, s).iter().zip(&bp).enumerate() {
            let label = format!("stress {s} {}", q.name);
            let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
            eprintln!(
                "{label}: IRW rg {:.4} m ({:+.2} % of theory, {:+.2} % of BP) az {:.4} m \
                 ({:+.2} %, {:+.2} %); PSLR rg {:.2} dB ({:+.2} of theory, {:+.2} of BP) az \
                 {:.2} dB ({:+.2}, {:+.2}); peak phase {phase:+.2}° from BP",
                value(q, "IRW rg"),
                100.0 * (value(q, "IRW rg") / th.irw_range_m - 1.0),
                shortfall("IRW rg", q, b),
                value(q, "IRW az"),
                100.0 * (value(q, "IRW az") / th.irw_azimuth_m - 1.0),
                shortfall("IRW az", q, b),
                value(q, "PSLR rg"),
                value(q, "PSLR rg") - th.pslr_range_db,
                shortfall("PSLR rg", q, b),
                value(q, "PSLR az"),
                value(q, "PSLR az") - th.pslr_azimuth_db,
                shortfall("PSLR az", q, b),
            );
            let Some(predicted) = &predicted else {
                // ω-K and backprojection: at theory.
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
                continue;
            };
            let (with, without) = &predicted[i];
            // The predictor itself: without error its chip is at theory, as BP's is.
            for what in METRICS {
                let (d, bound) = if what.starts_with("IRW") {
                    let t = if what.ends_with("rg") {
                        th.irw_range_m
                    } else {
                        th.irw_azimuth_m
                    };
                    (100.0 * (value(without, what) / t - 1.0), 2.0)
                } else {
                    let t = if what.ends_with("rg") {
                        th.pslr_range_db
                    } else {
                        th.pslr_azimuth_db
                    };
                    (value(without, what) - t, 0.5)
                };
                assert!(
                    d.abs() <= bound,
                    "{label}: the error-free predicted chip's {what} is {d:+.3} from theory \
                     (bound {bound})"
                );
            }
            let pred = METRICS.map(|what| shortfall(what, with, without));
            let exact = METRICS.map(|what| shortfall(what, without, b));
            eprintln!(
                "{label}: error-free prediction against BP: IRW rg {:+.2} % az {:+.2} %, PSLR \
                 rg {:+.2} az {:+.2} dB",
                exact[0], exact[1], exact[2], exact[3]
            );
            let phase_pred =
                wrap_deg(with.peak_phase_rad.unwrap() - without.peak_phase_rad.unwrap());
            eprintln!(
                "{label}: predicted IRW rg {:.4} m az {:.4} m, PSLR rg {:.2} az {:.2} dB; \
                 shortfall IRW rg {:+.2} % az {:+.2} %, PSLR rg {:+.2} az {:+.2} dB, phase \
                 {phase_pred:+.2}°",
                value(with, "IRW rg"),
                value(with, "IRW az"),
                value(with, "PSLR rg"),
                value(with, "PSLR az"),
                pred[0],
                pred[1],
                pred[2],
                pred[3],
            );
            for (what, p) in METRICS.into_iter().zip(pred) {
                let (res, unit) = if what.starts_with("IRW") {
                    (0.3, " %")
                } else {
                    (0.5, " dB")
                };
                let measured = shortfall(what, q, b);
                check(&mut failures, &label, what, [measured, p], res, unit);
            }
            check(
                &mut failures,
                &label,
                "peak phase",
                [phase, phase_pred],
                3.0,
                "°",
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
