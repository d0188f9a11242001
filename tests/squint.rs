//! Squint (`radar.squint_deg`, issue 20): at 10° on the `ideal` geometry every focuser (RDA,
//! CSA, ω-K and exact backprojection) focuses every target at theory, IRW within 3 % and PSLR
//! within 0.5 dB (the bounds), and the frequency-domain images overlay the
//! backprojected one: the same zero-Doppler peak position and peak phase.
//!
//! The squinted beam sees a target at closest-approach range `R0` from `R0 tan θ_sq` (1.76 km
//! at 10 km) before its zero-Doppler point, so the flight is lengthened and the targets moved
//! along track until the main lobe sees all of them inside it (scene validation checks it).
//! Each test prints every measured value.

use sarmoco::pipeline::RunResult;
use sarmoco::scene::{self, Scene};

mod support {
    pub mod runs;
}
use support::runs::{assert_deviations_within, focused_deviations, run, targets, wrap_deg};

/// The `ideal` scene's radar, platform and swath at `squint_deg`, with its three targets at
/// the same slant ranges, moved along track so that the squinted main lobe sees each of them
/// whole within the flight.
pub fn squinted_ideal(squint_deg: f64, extra: &[&str]) -> Scene {
    let mut set: Vec<String> = vec![
        format!("radar.squint_deg={squint_deg}"),
        "platform.duration_s=16".into(),
        "targets=[{name = \"near\", position_m = [2150.0, 8486.607, 0.0]}, \
         {name = \"centre\", position_m = [2250.0, 8660.254, 0.0]}, \
         {name = \"far\", position_m = [2350.0, 8833.035, 0.0]}]"
            .into(),
    ];
    set.extend(extra.iter().map(|s| s.to_string()));
    scene::load("ideal", &set).expect("the squinted ideal scene validates")
}

/// Every target of `strategy` at theory (IRW within 3 %, PSLR within 0.5 dB) and on
/// `truth/bp`'s peak (phase within 5°, position within a tenth of a resolution cell).
fn assert_at_theory_and_on_bp(label: &str, r: &RunResult, strategy: &str) {
    let th = &r.theory;
    let bp = targets(r, "truth/bp");
    for (q, b) in targets(r, strategy).iter().zip(&bp) {
        let n = &q.name;
        let ([irw_rg, irw_az], [pslr_rg, pslr_az]) =
            focused_deviations(&format!("{label} {strategy} {n}"), q, th);
        let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
        let d_az = q.peak_offset_azimuth_m.unwrap() - b.peak_offset_azimuth_m.unwrap();
        let d_rg = q.peak_offset_range_m.unwrap() - b.peak_offset_range_m.unwrap();
        eprintln!(
            "{label} {strategy} {n}: IRW rg {:+.3} % az {:+.3} % of theory; PSLR rg {:.2} dB \
             ({pslr_rg:+.3}) az {:.2} dB ({pslr_az:+.3}); against BP: PSLR rg {:+.3} az \
             {:+.3} dB, phase {phase:+.3}°, peak {:+.3} dB, position az {d_az:+.4} m \
             rg {d_rg:+.4} m",
            100.0 * irw_rg,
            100.0 * irw_az,
            q.pslr_range_db.unwrap(),
            q.pslr_azimuth_db.unwrap(),
            q.pslr_range_db.unwrap() - b.pslr_range_db.unwrap(),
            q.pslr_azimuth_db.unwrap() - b.pslr_azimuth_db.unwrap(),
            q.peak_db.unwrap() - b.peak_db.unwrap(),
        );
        assert_deviations_within(
            &format!("{label} {strategy} {n}"),
            ([irw_rg, irw_az], [pslr_rg, pslr_az]),
            0.03,
            0.5,
        );
        if strategy != "truth/bp" {
            assert!(
                phase.abs() <= 5.0,
                "{label} {strategy} {n}: peak phase {phase:+.3}° from BP's (bound 5°)"
            );
            // A tenth of the resolution cell: the images overlay.
            for (what, d, cell) in [
                ("azimuth", d_az, th.irw_azimuth_m),
                ("range", d_rg, th.irw_range_m),
            ] {
                assert!(
                    d.abs() <= 0.1 * cell,
                    "{label} {strategy} {n}: {what} peak {d:+.4} m from BP's (bound {:.3} m)",
                    0.1 * cell
                );
            }
        }
    }
}

#[test]
fn ten_degree_squint_every_focuser_meets_theory_and_overlays_bp() {
    let scene = squinted_ideal(10.0, &[]);
    let list = ["truth", "truth/csa", "truth/wk", "truth/bp"];
    let r = run(&scene, &list);
    for s in list {
        assert_at_theory_and_on_bp("10° squint", &r, s);
    }
}
